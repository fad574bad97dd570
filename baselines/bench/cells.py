"""Running one cell: train a learner under a shaping, evaluate it along the way, return a row.

Every learner is evaluated the same way: ``eval_episodes`` episodes of the *unshaped* task (the
same env id and kwargs, so returns are comparable across shapings) on the fixed seeds
``eval_seed, eval_seed + 1, ...`` (disjoint from training seeds, which the config keeps below
``eval_seed``), with the deterministic policy (greedy Q, SB3 ``deterministic=True``, behaviour
cloning's prediction; the random learner stays random, seeded), at step 0 and at ``eval_points``
evenly spaced budgets (an SB3 model unchanged since the last point, e.g. SAC before
``learning_starts``, keeps that point's result instead of replaying the same deterministic
episodes). The row holds that learning curve, the final success rate and return, the training
episodes and environment steps to the first successful training episode, the normalised area
under the success curve (trapezoid over the budget, in [0, 1]), the wall time and the CPU time
of the cell's process (which a loaded machine does not inflate). Behaviour cloning's budget and
curve are in gradient steps (it takes no environment step); ``bc`` and ``sac-demo`` read the
task's action-space demonstrations (:func:`action_demos`), ``sac-demo`` with their rewards
relabelled by the cell's shaping (:mod:`baselines.demo_replay`).

Seeding is per cell: everything random derives from ``cell.seed`` (learner, training resets),
so a cell gives the same result in any worker, with any number of workers, on either backend.
"""

from __future__ import annotations

import functools
import itertools
import time
import traceback
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np

from baselines.bench.config import Cell
from lfd_gym.wrappers import make_traced

__all__ = ["TIMING_METRICS", "applicability", "run_cell"]

Policy = Callable[[Any, dict[str, Any]], Any]
#: Learners that learn from the action-space demonstrations (:func:`action_demos`).
_DEMO_LEARNERS = ("bc", "sac-demo")


@functools.lru_cache(maxsize=8)
def action_demos(task: str, n_demos: int, demo_seed: int) -> Any:
    """The task's ``n_demos`` action-space demonstrations from ``demo_seed`` in the learner's
    condition (``lfd_gym.demos.action_demos``), made once per process (the seeds of a grid
    share them)."""
    from lfd_gym.demos import action_demos as make

    return make(task, n_demos, seed=demo_seed, condition="learner")


def applicability(cell: Cell, space: gym.Space, has_state_index: bool) -> str | None:
    """Why ``cell``'s learner does not apply to the task, or None if it does."""
    if cell.learner == "qlearning":
        if type(space).__name__ != "Discrete":
            return f"tabular Q-learning needs a Discrete action space, not {type(space).__name__}"
        if not has_state_index:
            return "tabular Q-learning needs info['state_index'] (env.unwrapped.n_states)"
        return None
    if cell.learner == "random":
        return None
    if cell.foreign and cell.learner in _DEMO_LEARNERS:
        return f"{cell.learner} needs action-space demonstrations, which a Gymnasium id lacks"
    if cell.learner == "bc":
        if cell.shaping != "none":
            return "behaviour cloning uses no reward: it runs with shaping none only"
        if type(space).__name__ not in ("Box", "Discrete"):
            return f"behaviour cloning needs a Box or Discrete action space, not {space}"
        return None
    if cell.learner in ("pi2", "reps"):
        from baselines.bench.episodic import space_reason

        return space_reason(cell.learner, space)
    from baselines.sb3 import action_space_reason

    return action_space_reason(cell.learner, space)


def checkpoints(steps: int, points: int) -> list[int]:
    """Budgets at which the curve is evaluated: 0 and ``points`` evenly spaced ones."""
    return [0] + [round(steps * k / points) for k in range(1, points + 1)]


#: The metrics of a row that measure the machine, not the learning (a rerun of a cell gives the
#: same row but these).
TIMING_METRICS = ("cpu_time_s", "eval_cpu_time_s")
#: CPU seconds spent in :func:`evaluate` since :func:`run_cell` began its cell (one cell at a
#: time runs in a process: a pool worker's or the caller's); the row's ``eval_cpu_time_s``.
_EVAL_CPU_S = [0.0]


def evaluate(env: gym.Env, policy: Policy, seeds: list[int]) -> tuple[float, float, float]:
    """Success rate, mean return and mean final ``info["task_progress"]`` (NaN where an env
    reports none, as a Gymnasium MuJoCo id) of ``policy`` over one episode per seed."""
    c0 = time.process_time()
    try:
        return _evaluate(env, policy, seeds)
    finally:
        _EVAL_CPU_S[0] += time.process_time() - c0


def _evaluate(env: gym.Env, policy: Policy, seeds: list[int]) -> tuple[float, float, float]:
    successes, returns, progress = [], [], []
    for seed in seeds:
        obs, info = env.reset(seed=seed)
        total, done = 0.0, False
        while not done:
            obs, r, terminated, truncated, info = env.step(policy(obs, info))
            total += float(r)
            done = terminated or truncated
        successes.append(bool(info.get("is_success", False)))
        returns.append(total)
        progress.append(float(info.get("task_progress", np.nan)))
    return float(np.mean(successes)), float(np.mean(returns)), float(np.mean(progress))


def _shaped(cell: Cell, env: gym.Env, ref: dict[str, Any] | None, gamma: float) -> gym.Env:
    """``env`` in the cell's shaping: the task's cached medoid reference and scales, except for
    ``phase-likelihood``, which fits its STARHMM on the cell's supported demonstrations
    (``n_demos`` from ``demo_seed``, as ``baselines.experiments.learning_speed`` does). A
    Gymnasium task has no supported demonstrations: its phase model is fitted on the medoid of
    its demonstrating policy's episodes (its cached reference)."""
    from baselines.sb3 import DemoShaping

    medoid = ref is not None and (cell.shaping != "phase-likelihood" or cell.foreign)
    return DemoShaping(
        env,
        cell.shaping,
        mode=cell.mode,
        gamma=gamma,
        n_demos=cell.n_demos,
        demo_seed=cell.demo_seed,
        reference=ref["reference"] if medoid else None,
        scales=None if ref is None else ref["scales"],
        **cell.shaping_kwargs,
    )


class _Tracker:
    """Training episodes and steps, and when the first successful training episode ended."""

    def __init__(self) -> None:
        self.steps = 0
        self.episodes = 0
        self.first_success: tuple[int, int] | None = None  # (episodes, steps)

    def episode_end(self, success: bool) -> None:
        self.episodes += 1
        if success and self.first_success is None:
            self.first_success = (self.episodes, self.steps)


def _run_qlearning(cell: Cell, ref: Any, eval_env: gym.Env, seeds: list[int]) -> tuple:
    from baselines.qlearning import GAMMA, QLearning

    kw = dict(cell.learner_kwargs)
    n_consecutive = int(kw.pop("n_consecutive", 3))
    convergence = kw.pop("convergence", "exploring")
    env = _shaped(cell, make_traced(cell.task, cell.sensors, **cell.task_kwargs), ref, GAMMA)
    learner = QLearning(env.unwrapped.n_states, int(env.action_space.n), seed=cell.seed, **kw)
    greedy: Policy = lambda obs, info: int(np.argmax(learner.q[int(info["state_index"])]))  # noqa: E731
    marks = checkpoints(cell.steps, cell.eval_points)
    curve = [(0, *evaluate(eval_env, greedy, seeds))]
    track, streak, converged, k = _Tracker(), 0, False, 1
    # the same episode seeds as QLearning.run (prefix of one SeedSequence stream), and with
    # convergence="greedy" the same evaluation seeds: one greedy episode after each learning
    # episode on the shaped env, not counted in the budget, whose successes make the streak
    ep_seeds = np.random.SeedSequence(cell.seed).generate_state(cell.steps)
    eval_seeds = np.random.SeedSequence([cell.seed, 1]).generate_state(cell.steps)
    while track.steps < cell.steps and not converged:
        _, ok = learner.episode(_Counting(env, track), seed=int(ep_seeds[track.episodes]))
        track.episode_end(ok)
        if convergence == "greedy":
            ok = learner.episode(env, seed=int(eval_seeds[track.episodes - 1]), learn=False)[1]
        streak = streak + 1 if ok else 0
        converged = streak >= n_consecutive  # the paper's protocol: the run is over
        while k < len(marks) and (track.steps >= marks[k] or converged):
            curve.append((marks[k], *evaluate(eval_env, greedy, seeds)))
            k += 1
    while k < len(marks):  # budget ended within an episode boundary's rounding
        curve.append((marks[k], *evaluate(eval_env, greedy, seeds)))
        k += 1
    env.close()
    return curve, track, {"converged": converged}, greedy


class _Counting(gym.Wrapper):
    """Counts steps into a :class:`_Tracker` (for learners that run whole episodes)."""

    def __init__(self, env: gym.Env, track: _Tracker) -> None:
        super().__init__(env)
        self._track = track

    def step(self, action: Any) -> tuple:
        self._track.steps += 1
        return self.env.step(action)


def _run_random(cell: Cell, ref: Any, eval_env: gym.Env, seeds: list[int]) -> tuple:
    env = _shaped(cell, make_traced(cell.task, cell.sensors, **cell.task_kwargs), ref, 0.99)
    env.action_space.seed(cell.seed)
    eval_space = eval_env.action_space
    eval_space.seed(cell.seed + 1)
    policy: Policy = lambda obs, info: eval_space.sample()  # noqa: E731
    marks = checkpoints(cell.steps, cell.eval_points)
    curve = [(0, *evaluate(eval_env, policy, seeds))]
    track, k = _Tracker(), 1
    ep_seeds = np.random.SeedSequence(cell.seed).generate_state(cell.steps)
    env.reset(seed=int(ep_seeds[0]))
    while track.steps < cell.steps:
        _, _, terminated, truncated, info = env.step(env.action_space.sample())
        track.steps += 1
        if terminated or truncated:
            track.episode_end(bool(info.get("is_success", False)))
            env.reset(seed=int(ep_seeds[min(track.episodes, cell.steps - 1)]))
        while k < len(marks) and track.steps >= marks[k]:
            curve.append((marks[k], *evaluate(eval_env, policy, seeds)))
            k += 1
    env.close()
    return curve, track, {}, policy


class _StepIndex(gym.Wrapper):
    """Puts the number of steps taken since the reset in ``info["step_index"]`` (for the
    open-loop policies of PI² and REPS, whose action depends on the time step only)."""

    def reset(self, **kwargs: Any) -> tuple:
        obs, info = self.env.reset(**kwargs)
        self._t = 0
        return obs, {**info, "step_index": 0}

    def step(self, action: Any) -> tuple:
        obs, r, terminated, truncated, info = self.env.step(action)
        self._t += 1
        return obs, r, terminated, truncated, {**info, "step_index": self._t}


class OpenLoopPolicy:
    """The final mean action sequence of PI² or REPS as a ``policy(obs, info)``.

    The action of step t is ``actions[t]``; t is ``info["step_index"]`` where the env is wrapped
    by :class:`_StepIndex`, else the number of calls since :meth:`fresh` made this copy (one
    episode from its reset, as the site films it).
    """

    def __init__(self, actions: np.ndarray) -> None:
        self.actions = actions
        self._t = 0

    def fresh(self) -> OpenLoopPolicy:
        """A copy whose own step count starts at 0 (for one new episode)."""
        return OpenLoopPolicy(self.actions)

    def __call__(self, obs: Any, info: dict[str, Any]) -> np.ndarray:
        t = info.get("step_index", self._t)
        self._t = t + 1
        return self.actions[min(t, len(self.actions) - 1)]


def _init_demo(cell: Cell) -> np.ndarray:
    """The demonstration a demo-started episodic learner imitates: episode ``seed % n_demos`` of
    ``lfd_gym.demos.action_demos(task, n_demos, demo_seed)`` (the learner's condition, the
    cell's task kwargs), so that the seeds of a row start from the demonstrations in turn, as
    the apple paper learns one DMP per demonstration."""
    from lfd_gym.action_space_demos import action_demos_with_references
    from lfd_gym.demos import check_action_demos

    demos, _ = action_demos_with_references(
        cell.task, cell.n_demos, cell.demo_seed, "learner", env_kwargs=cell.task_kwargs,
        episodes=[cell.seed % cell.n_demos],
    )  # fmt: skip
    env = gym.make(cell.task, **cell.task_kwargs)
    check_action_demos(demos, env.action_space, name="the init demonstration")
    env.close()
    return np.asarray(demos[0].actions)


def _run_episodic(cell: Cell, ref: Any, eval_env: gym.Env, seeds: list[int]) -> tuple:
    """PI² or REPS over an open-loop DMP policy (:mod:`baselines.bench.episodic`)."""
    from baselines.bench.episodic import EpisodicSearch, run_episode

    env = _shaped(cell, gym.make(cell.task, **cell.task_kwargs), ref, 0.99)
    horizon = env.spec.max_episode_steps
    search = EpisodicSearch(
        cell.learner, env.action_space, horizon, cell.learner_kwargs, cell.seed,
        demo_actions=_init_demo(cell) if cell.learner_kwargs.get("init") == "demo" else None,
    )  # fmt: skip
    mean = search.mean_actions()
    indexed = _StepIndex(eval_env)
    policy: Policy = lambda obs, info: mean[info["step_index"]]  # noqa: E731
    marks = checkpoints(cell.steps, cell.eval_points)
    curve = [(0, *evaluate(indexed, policy, seeds))]
    track, k, iterations = _Tracker(), 1, 0
    evaluated = {0: curve[0][1:]}  # iterations -> evaluation: an unchanged mean is evaluated once

    def point(mark: int) -> tuple:
        if iterations not in evaluated:
            evaluated[iterations] = tuple(evaluate(indexed, policy, seeds))
        return (mark, *evaluated[iterations])

    counted = _Counting(env, track)
    ep_seeds = np.random.SeedSequence(cell.seed).generate_state(cell.steps)
    while track.steps < cell.steps:
        batch, rewards, failed = search.ask(), [], []
        for actions in batch:
            if track.steps >= cell.steps:
                break  # the budget is spent: an unfinished iteration makes no update
            rollout = run_episode(counted, actions, int(ep_seeds[track.episodes]))
            track.episode_end(rollout.success)
            rewards.append(rollout.rewards)
            failed.append(rollout.failed)
            if len(rewards) == len(batch):  # update before a checkpoint at the same step
                search.tell(rewards, failed)
                mean[:] = search.mean_actions()
                iterations += 1
            while k < len(marks) and track.steps >= marks[k]:
                curve.append(point(marks[k]))
                k += 1
    while k < len(marks):  # pragma: no cover - the loop above reaches every mark
        curve.append(point(marks[k]))
        k += 1
    env.close()
    return curve, track, {"iterations": iterations}, OpenLoopPolicy(mean.copy())


def _run_bc(cell: Cell, ref: Any, eval_env: gym.Env, seeds: list[int]) -> tuple:
    """Behaviour cloning (:mod:`baselines.bc`): the curve's x is gradient steps; no
    environment step is taken, so ``train_steps`` and ``train_episodes`` are 0."""
    from baselines.bc import BehaviourCloning

    demos = action_demos(cell.task, cell.n_demos, cell.demo_seed)
    kw = dict(cell.learner_kwargs)
    if "hidden" in kw:
        kw["hidden"] = tuple(kw["hidden"])
    bc = BehaviourCloning(
        demos, eval_env.observation_space, eval_env.action_space, seed=cell.seed, **kw
    )
    marks = checkpoints(cell.steps, cell.eval_points)
    curve = [(0, *evaluate(eval_env, bc, seeds))]
    for before, mark in itertools.pairwise(marks):
        bc.train(mark - before)
        curve.append((mark, *evaluate(eval_env, bc, seeds)))
    extra = {
        "gradient_steps": bc.gradient_steps,
        "demo_pairs": bc.n_pairs,
        "train_loss": bc.training_loss(),
    }
    return curve, _Tracker(), extra, bc


def _fingerprint(model: Any, vecnorm: Any) -> bytes:
    """A digest of everything an SB3 model's deterministic evaluation depends on: the policy's
    parameters and buffers and, with ``VecNormalize``, its observation statistics."""
    import hashlib

    h = hashlib.blake2b(digest_size=16)
    for name, tensor in model.policy.state_dict().items():
        h.update(name.encode())
        h.update(tensor.detach().cpu().numpy().tobytes())
    if vecnorm is not None:
        rms = vecnorm.obs_rms
        for k in sorted(rms) if isinstance(rms, dict) else [None]:
            r = rms if k is None else rms[k]
            h.update(np.asarray(r.mean, dtype=np.float64).tobytes())
            h.update(np.asarray(r.var, dtype=np.float64).tobytes())
    return h.digest()


def _run_sb3(
    cell: Cell, ref: Any, eval_env: gym.Env, seeds: list[int], tensorboard: str | None
) -> tuple:
    from stable_baselines3.common.callbacks import BaseCallback

    from baselines.sb3 import DEMO_ALGOS, DeterministicPolicy, make_model

    model = make_model(
        cell.learner,
        cell.task,
        seed=cell.seed,
        env_kwargs=cell.task_kwargs,
        sensors=cell.sensors,
        wrap=lambda env, gamma: _shaped(cell, env, ref, gamma),
        overrides=cell.learner_kwargs,
        tensorboard_log=tensorboard,
    )
    extra: dict[str, Any] = {}
    if cell.learner in DEMO_ALGOS:
        from baselines.demo_replay import add_demonstrations

        demos = action_demos(cell.task, cell.n_demos, cell.demo_seed)
        env = _shaped(cell, make_traced(cell.task, cell.sensors, **cell.task_kwargs), ref,
                      model.gamma)  # fmt: skip
        try:  # the rewards of the cell's own shaping (baselines.demo_replay)
            extra["demo_transitions"] = add_demonstrations(model, demos, env)
        finally:
            env.close()
    vecnorm = model.get_vec_normalize_env()
    predict = DeterministicPolicy(model)  # model.predict(obs, deterministic=True), leaner

    def policy(obs: Any, info: dict[str, Any]) -> Any:
        if vecnorm is not None:
            obs = vecnorm.normalize_obs(obs)
        action = predict(obs)
        return action.item() if isinstance(eval_env.action_space, gym.spaces.Discrete) else action

    last: list[Any] = [None, None]  # the fingerprint last evaluated and its result

    def evaluated() -> tuple[float, float]:
        """``evaluate`` of the model as it is now; a model unchanged since the last point (SAC,
        TD3, DQN before ``learning_starts``) keeps that point's result without re-running its
        deterministic episodes on the same seeds (issue 21: the same numbers, fewer steps)."""
        key = _fingerprint(model, vecnorm)
        if key != last[0]:
            last[:] = [key, evaluate(eval_env, policy, seeds)]
        return last[1]

    marks = checkpoints(cell.steps, cell.eval_points)
    curve = [(0, *evaluated())]
    track = _Tracker()

    class _Curve(BaseCallback):
        k = 1

        def _on_step(self) -> bool:
            track.steps = self.num_timesteps
            for info in self.locals["infos"]:
                if "episode" in info:  # Monitor marks the end of an episode
                    track.episode_end(bool(info.get("is_success", False)))
            while self.k < len(marks) and self.num_timesteps >= marks[self.k]:
                curve.append((marks[self.k], *evaluated()))
                self.k += 1
            return True

    callback = _Curve()
    name = cell.label.replace(" ", "_").replace("=", "")
    model.learn(total_timesteps=cell.steps, callback=callback, tb_log_name=name)
    while callback.k < len(marks):  # the last rollout may stop short of the budget by rounding
        curve.append((marks[callback.k], *evaluated()))
        callback.k += 1
    model.get_env().close()
    return curve, track, extra, policy


def _score_bounds(cell: Cell, ref: dict[str, Any] | None) -> dict[str, Any]:
    """What the cell's normalised score's 0 and 1 are: for an lfd-gym id, the final task
    progress of a random policy and of the demonstrator (``lfd_gym.scores``, ``score_of:
    "progress"``); for a Gymnasium MuJoCo task (no success test), the returns of a random
    policy and of the demonstrating policy (``baselines.bench.reference.
    build_foreign_reference``, ``score_of: "return"``) and that policy."""
    if not cell.foreign:
        from lfd_gym.scores import REF_DEMONSTRATOR, REF_RANDOM

        if cell.task not in REF_RANDOM or cell.task_kwargs:  # references are of the defaults
            return {}
        return {
            "score_of": "progress",
            "score_random": REF_RANDOM[cell.task],
            "score_teacher": REF_DEMONSTRATOR[cell.task],
        }
    if ref is None:
        return {}
    info = ref["info"]
    return {
        "score_of": "return",
        "score_random": info["score_random"],
        "score_teacher": info["score_teacher"],
        "reference_policy": info["policy"],
    }


def _finite(value: float) -> float | None:
    """``value``, or None for NaN (the store's JSON holds no NaN)."""
    return None if np.isnan(value) else float(value)


def versions() -> dict[str, str]:
    """Versions of what a result depends on (``baselines.results.versions``)."""
    from baselines.results import versions as _versions

    return _versions()


def run_cell(payload: dict[str, Any]) -> dict[str, Any]:
    """Run one cell; return its store row (``status`` done or failed, never raises).

    ``payload``: ``cell`` (a :class:`Cell`), ``reference`` (the task's cached reference dict or
    None), ``tensorboard`` (a directory or None), ``git_revision``, and optionally
    ``keep_policy``: if true, a done row also holds ``policy``, the trained learner's evaluation
    policy ``policy(obs, info) -> action`` (deterministic, as evaluated; in-process callers only,
    e.g. ``lfd-bench site`` re-running the best cell to film it; the store never sees it).
    """
    cell: Cell = payload["cell"]
    row: dict[str, Any] = {
        "experiment": cell.experiment,
        "key": cell.key,
        "task": cell.task,
        "shaping": cell.shaping,
        "mode": cell.mode,
        "learner": cell.learner,
        "seed": cell.seed,
        "config": cell.resolved(),
        "git_revision": payload.get("git_revision"),
    }
    t0, c0 = time.perf_counter(), time.process_time()
    _EVAL_CPU_S[0] = 0.0
    try:
        import torch

        torch.set_num_threads(1)  # one core per cell: the pool provides the parallelism
        import lfd_gym  # noqa: F401

        ref = payload.get("reference")
        seeds = [cell.eval_seed + i for i in range(cell.eval_episodes)]
        eval_env = make_traced(cell.task, cell.sensors, **cell.task_kwargs)
        if cell.learner == "qlearning":
            curve, track, extra, policy = _run_qlearning(cell, ref, eval_env, seeds)
        elif cell.learner == "random":
            curve, track, extra, policy = _run_random(cell, ref, eval_env, seeds)
        elif cell.learner in ("pi2", "reps"):
            curve, track, extra, policy = _run_episodic(cell, ref, eval_env, seeds)
        elif cell.learner == "bc":
            curve, track, extra, policy = _run_bc(cell, ref, eval_env, seeds)
        else:
            tb = payload.get("tensorboard")
            curve, track, extra, policy = _run_sb3(cell, ref, eval_env, seeds, tb)
        eval_env.close()
        steps = np.array([c[0] for c in curve], dtype=float)
        success = np.array([c[1] for c in curve])
        auc = float(np.trapezoid(success, steps / cell.steps))
        first = track.first_success
        row.update(
            status="done",
            metrics={
                "success_rate": curve[-1][1],
                "return": curve[-1][2],
                "progress": _finite(curve[-1][3]),
                "auc": auc,
                "train_steps": track.steps,
                "train_episodes": track.episodes,
                "episodes_to_first_success": None if first is None else first[0],
                "steps_to_first_success": None if first is None else first[1],
                "cpu_time_s": time.process_time() - c0,
                "eval_cpu_time_s": _EVAL_CPU_S[0],  # of cpu_time_s: the evaluation points
                **extra,
                **_score_bounds(cell, ref),
            },
            curve=[[int(s), float(sr), float(r), _finite(p)] for s, sr, r, p in curve],
        )
        if payload.get("keep_policy"):
            row["policy"] = policy
    except Exception:
        row.update(status="failed", traceback=traceback.format_exc())
    row["wall_time_s"] = time.perf_counter() - t0
    row["versions"] = versions()
    row["finished"] = time.time()
    return row
