"""The references the runner builds with a learner, and the normalised score.

A task with a teacher gets its shaping reference from its supported demonstrations, built where
learners, runner and experiments all take it from: :mod:`baselines.references`
(``build_reference``, ``cached_reference``, ``cached_phase_traces``; still importable from here
under their old names); ``AppleReach-v0``, without a teacher in its physics, gets it from its human
demonstrations replayed through the env (``baselines.references.supported_demonstrations``).
A task with neither has no supported demonstrations: its shaping cells are skipped with that
reason.

A Gymnasium MuJoCo task (``Hopper-v5``, under ``lfd_gym.wrappers.SensorTrace``) has no teacher
either; its config names a demonstrating policy instead (issue 13: "references from the
demonstrations of a policy trained without shaping"). :func:`build_foreign_reference` trains it
once (an SB3 learner with the task's ``baselines/hyperparams`` entry, no shaping, seeded; the
model is saved under ``<store dir>/policies/`` and reused), collects ``n_demos`` episodes of its
deterministic policy from ``demo_seed``, and takes the same medoid and c^E, c^T. Such a task has
no success test either, so its normalised score is the evaluation return scaled between a
uniform random policy (0) and the demonstrating policy (1), both measured here on the cells'
evaluation seeds (``score_random``, ``score_teacher`` in the reference's info).
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from typing import Any

__all__ = ["build_foreign_reference", "normalised_score"]

#: Names that moved to :mod:`baselines.references`, still importable from here (on first use:
#: importing this module for :func:`normalised_score` loads no demonstrations or shapings).
_MOVED = ("build_reference", "cached_phase_traces", "cached_reference")


def __getattr__(name: str) -> Any:
    """:data:`_MOVED` names, from :mod:`baselines.references`."""
    if name in _MOVED:
        import baselines.references

        return getattr(baselines.references, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _policy_path(directory: str, task: str, policy: dict[str, Any], task_kwargs: dict) -> str:
    import hashlib
    import json

    tag = json.dumps([task, task_kwargs, policy], sort_keys=True)
    digest = hashlib.sha256(tag.encode()).hexdigest()[:10]
    name = f"{task.replace('/', '_')}-{policy['learner']}-{policy['steps']}-seed{policy['seed']}"
    return os.path.join(directory, f"{name}-{digest}")


def train_policy(
    task: str,
    policy: dict[str, Any],
    sensors: Any = None,
    task_kwargs: dict[str, Any] | None = None,
    cache_dir: str | None = None,
) -> tuple[Callable[[Any], Any], dict[str, Any]]:
    """The demonstrating policy ``obs -> action`` (deterministic) and how it was obtained.

    ``policy`` = ``{learner, steps, seed}``. With ``cache_dir`` the trained model (and its
    ``VecNormalize`` statistics) is saved there and loaded on the next call instead of trained.
    """
    import torch
    from stable_baselines3.common.vec_env import VecNormalize

    from baselines.sb3 import _algo_class, make_model

    torch.set_num_threads(1)  # as every cell: the result does not depend on the core count
    kwargs = dict(task_kwargs or {})
    path = _policy_path(cache_dir, task, policy, kwargs) if cache_dir else None
    info: dict[str, Any] = {"policy": dict(policy), "cached": False, "train_wall_time_s": 0.0}
    if path and os.path.exists(path + ".zip"):
        model = _algo_class(policy["learner"]).load(path + ".zip", device="cpu")
        vecnorm = (
            VecNormalize.load(path + "_vecnormalize.pkl", _dummy_venv(model))
            if os.path.exists(path + "_vecnormalize.pkl")
            else None
        )
        info["cached"] = True
    else:
        t0 = time.perf_counter()
        model = make_model(
            policy["learner"], task, seed=int(policy["seed"]), env_kwargs=kwargs, sensors=sensors
        )
        model.learn(total_timesteps=int(policy["steps"]))
        vecnorm = model.get_vec_normalize_env()
        info["train_wall_time_s"] = time.perf_counter() - t0
        if path:
            os.makedirs(os.path.dirname(path), exist_ok=True)
            model.save(path + ".zip")
            if vecnorm is not None:
                vecnorm.save(path + "_vecnormalize.pkl")
        model.get_env().close()
    if path:
        info["path"] = os.path.relpath(path + ".zip")

    def act(obs: Any) -> Any:
        if vecnorm is not None:
            obs = vecnorm.normalize_obs(obs)
        return model.predict(obs, deterministic=True)[0]

    return act, info


def _dummy_venv(model: Any) -> Any:
    """A VecEnv with the model's spaces, for ``VecNormalize.load`` (which wants one)."""
    import gymnasium as gym
    from stable_baselines3.common.vec_env import DummyVecEnv

    class _Spaces(gym.Env):
        observation_space = model.observation_space
        action_space = model.action_space

    return DummyVecEnv([_Spaces])


def build_foreign_reference(
    task: str,
    policy: dict[str, Any],
    n_demos: int,
    demo_seed: int,
    eval_seeds: list[int],
    *,
    sensors: Any = None,
    task_kwargs: dict[str, Any] | None = None,
    cache_dir: str | None = None,
) -> dict[str, Any]:
    """:func:`build_reference`'s dict for a Gymnasium MuJoCo task (see the module docstring).

    ``info`` holds the policy spec and where it was cached, the demonstrations' returns, and the
    score bounds ``score_random`` and ``score_teacher`` (mean returns on ``eval_seeds``).
    """
    from baselines.bench.cells import evaluate
    from baselines.references import medoid_and_scales, medoid_record
    from lfd_gym.demos import collect
    from lfd_gym.wrappers import make_traced

    c0, t0 = time.process_time(), time.perf_counter()
    kwargs = dict(task_kwargs or {})
    act, policy_info = train_policy(task, policy, sensors, kwargs, cache_dir)
    demos = collect(task, n_demos, demo_seed, policy=act, sensors=sensors, **kwargs)
    index, scales = medoid_and_scales(demos, None, all_count=True)
    env = make_traced(task, sensors, **kwargs)
    try:
        teacher = evaluate(env, lambda obs, info: act(obs), eval_seeds)[1]
        space = env.action_space
        space.seed(int(eval_seeds[0]))
        random = evaluate(env, lambda obs, info: space.sample(), eval_seeds)[1]
    finally:
        env.close()
    return medoid_record(
        demos,
        index,
        scales,
        demo_returns=[float(d.rewards.sum()) for d in demos],
        demo_steps=[int(d.n_steps) for d in demos],
        sensor_names=list(demos.sensor_names),
        score_random=float(random),
        score_teacher=float(teacher),
        eval_seeds=[int(eval_seeds[0]), len(eval_seeds)],
        build_cpu_time_s=time.process_time() - c0,
        build_wall_time_s=time.perf_counter() - t0,
        **policy_info,
    )


def normalised_score(ret: float, info: dict[str, Any]) -> float:
    """The return scaled between the random policy (0) and the demonstrating policy (1)."""
    low, high = info["score_random"], info["score_teacher"]
    if high == low:
        return float("nan")
    return (ret - low) / (high - low)
