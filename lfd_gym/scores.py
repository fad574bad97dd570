"""Normalised scores: an episode's graded progress between a random policy and the demonstrator.

Every lfd-gym id reports ``info["task_progress"]`` in [0, 1] (:mod:`lfd_gym.envs.task_progress`;
1 on success). The progress of an episode's last step, normalised as D4RL normalises returns
(Fu et al. 2020, Section 5; their ``get_normalized_score`` without the factor 100)::

    score = (progress - REF_RANDOM[id]) / (REF_DEMONSTRATOR[id] - REF_RANDOM[id])

is 0 for a uniform random policy and 1 for the task's own demonstrator, and can leave [0, 1]
(below a random policy, beyond the demonstrator). The reference values are the mean final
progress of :data:`REF_EPISODES` episodes on reset seeds ``0 .. REF_EPISODES - 1``, measured by
:func:`measure_reference` (``python -m baselines.experiments.score_reference`` writes them with
their ``meta.json`` to ``results/score_reference/``; a test checks the constants against a fresh
measurement):

* random: ``env.action_space.sample()`` every step, the space seeded with the episode's seed, in
  the learner's condition (the id's defaults);
* demonstrator: the id's teacher in the demonstrated condition (``supported=True``, the action
  of ``teaching_action()``: the keyframe teacher, the kinesthetic joint teacher, the box
  teacher); ``AppleReach-v0`` has no teacher: the human wrist demonstrations of
  ``lfd_gym.human_demos`` followed as its Cartesian commands in the learner's condition
  (``lfd_gym.demos.action_demos(id, REF_EPISODES, seed=0)``: its own reset seeds), their
  actions replayed. ``AppleReach-v1``: the same demonstrations followed in the demonstrated
  condition (``supported=True``: the teacher steadies the apple; ``condition="demonstrated"``),
  so that on every v1 id the score's 1 is the task done with the teacher's support (in the
  learner's condition the wrist paths lose the fruit on 5 of 8 resets, and v1 zeroes the
  progress of a lost fruit).

Constants as D4RL ships ``REF_MIN_SCORE`` / ``REF_MAX_SCORE``: a score does not depend on
running the references again; the reference command records the versions they were made with.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np

__all__ = [
    "REF_DEMONSTRATOR",
    "REF_EPISODES",
    "REF_RANDOM",
    "episode_progress",
    "measure_reference",
    "normalized_score",
]

#: Episodes (reset seeds 0 .. REF_EPISODES - 1) of each reference measurement.
REF_EPISODES = 20

#: Mean final ``task_progress`` of a uniform random policy, per id.
REF_RANDOM: dict[str, float] = {
    "lfd_gym/SitUp-v0": 0.37476064095049605,
    "lfd_gym/SitUpJoint-v0": 0.2546651324623375,
    "lfd_gym/Walk-v0": 0.1613219119560509,
    "lfd_gym/WalkJoint-v0": 0.04081083699748862,
    "lfd_gym/BoxLift-v0": 0.04320137055357617,
    "lfd_gym/AppleReach-v0": 0.17860079635889684,
    # v1 (results/score_reference_v1): a random policy's falls end at progress 0
    "lfd_gym/WalkJoint-v1": 0.0,
    "lfd_gym/AppleReach-v1": 0.017210556107502707,
    "lfd_gym/BoxLift-v1": 0.04320137055357617,
}

#: Mean final ``task_progress`` of the id's demonstrator, per id.
REF_DEMONSTRATOR: dict[str, float] = {
    "lfd_gym/SitUp-v0": 1.0,
    "lfd_gym/SitUpJoint-v0": 1.0,
    "lfd_gym/Walk-v0": 1.0,
    "lfd_gym/WalkJoint-v0": 1.0,
    "lfd_gym/BoxLift-v0": 1.0,
    "lfd_gym/AppleReach-v0": 0.6987885468107942,
    # v1 (results/score_reference_v1): the task done in the demonstrated condition
    "lfd_gym/WalkJoint-v1": 1.0,
    "lfd_gym/AppleReach-v1": 0.9311638507324556,
    "lfd_gym/BoxLift-v1": 1.0,
}


def _check_id(env_id: str) -> str:
    if not isinstance(env_id, str) or env_id not in REF_RANDOM:
        raise ValueError(
            f"env_id: expected one of {sorted(REF_RANDOM)} (an lfd-gym id with reference "
            f"scores), got {env_id!r}"
        )
    return env_id


def normalized_score(env_id: str, progress: float | np.ndarray) -> float | np.ndarray:
    """``progress`` (an episode's final ``info["task_progress"]``, or an array of them) as the
    normalised score of ``env_id``: 0 for the random policy, 1 for the demonstrator."""
    low, high = REF_RANDOM[_check_id(env_id)], REF_DEMONSTRATOR[env_id]
    value = np.asarray(progress, dtype=float)
    if not np.all(np.isfinite(value)):
        raise ValueError(f"progress: expected finite numbers in [0, 1], got {progress!r}")
    out = (value - low) / (high - low)
    return float(out) if out.ndim == 0 else out


def episode_progress(env: gym.Env, act: Any, seed: int) -> tuple[float, bool]:
    """Run one episode from ``reset(seed=seed)`` with ``act(obs, info, t) -> action``; return its
    last ``info["task_progress"]`` and ``is_success``."""
    obs, info = env.reset(seed=seed)
    done, t = False, 0
    while not done:
        obs, _, terminated, truncated, info = env.step(act(obs, info, t))
        done, t = terminated or truncated, t + 1
    return float(info["task_progress"]), bool(info.get("is_success", False))


def measure_reference(env_id: str, episodes: int = REF_EPISODES) -> dict[str, Any]:
    """Measure ``env_id``'s reference progress (see the module docstring).

    Returns ``{"random": mean, "demonstrator": mean, "random_progress": [...],
    "demonstrator_progress": [...], "random_success": k, "demonstrator_success": k,
    "demonstrator_kind": str}``.
    """
    import lfd_gym  # registers the ids

    if not isinstance(episodes, int) or isinstance(episodes, bool) or episodes < 1:
        raise ValueError(f"episodes: expected a positive int, got {episodes!r}")
    if env_id not in lfd_gym.REGISTERED_IDS:
        raise ValueError(f"env_id: expected one of {list(lfd_gym.REGISTERED_IDS)}, got {env_id!r}")
    env = gym.make(env_id)
    has_teacher = hasattr(env.unwrapped, "teaching_action")
    random, random_ok = [], 0
    for seed in range(episodes):
        env.action_space.seed(seed)
        p, ok = episode_progress(env, lambda o, i, t: env.action_space.sample(), seed)
        random.append(p)
        random_ok += ok
    env.close()
    demo, demo_ok = [], 0
    if has_teacher:
        kind = "teacher (supported=True, teaching_action)"
        env = gym.make(env_id, supported=True)
        for seed in range(episodes):
            p, ok = episode_progress(env, lambda o, i, t: env.unwrapped.teaching_action(), seed)
            demo.append(p)
            demo_ok += ok
        env.close()
    else:
        from lfd_gym.demos import action_demos

        condition = "learner" if env_id in lfd_gym.ENV_IDS else "demonstrated"
        kind = (
            "human wrist demonstrations followed as Cartesian commands "
            f"(lfd_gym.demos.action_demos, {condition} condition), replayed"
        )
        demos = action_demos(env_id, episodes, seed=0, condition=condition)
        env = gym.make(env_id, **({"supported": True} if condition == "demonstrated" else {}))
        for d in demos:
            actions = np.asarray(d.actions)
            p, ok = episode_progress(
                env, lambda o, i, t, a=actions: a[min(t, len(a) - 1)], int(d.seed)
            )
            if ok != bool(d.success):
                raise RuntimeError(f"{env_id}: the replay of demonstration seed {d.seed} differs")
            demo.append(p)
            demo_ok += ok
        env.close()
    out = {
        "random": float(np.mean(random)),
        "demonstrator": float(np.mean(demo)),
        "random_progress": random,
        "demonstrator_progress": demo,
        "random_success": int(random_ok),
        "demonstrator_success": int(demo_ok),
        "demonstrator_kind": kind,
        "episodes": episodes,
    }
    if not math.isfinite(out["demonstrator"]) or out["demonstrator"] <= out["random"]:
        raise RuntimeError(f"{env_id}: the demonstrator does not beat a random policy: {out}")
    return out
