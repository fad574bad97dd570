"""Demonstrations in the action space of every id: (observation, action) pairs from its teacher.

``lfd_gym.demos.collect(id, n, seed, supported=True)`` records what a teacher *does to* the robot
(forces in the physics, a kinesthetic guidance); the recorded action is what the robot does
meanwhile (the home posture, "keep the posture"). :func:`action_demos` turns each id's own
demonstration into the actions that would command it, then replays them (the learner's
condition by default) and records the (observation, action) pairs as a ``DemoSet``:

* ``SitUp-v0``, ``Walk-v0``: the keyframe teacher. From the supported (kinesthetic)
  demonstration, the action of step t is the keyframe (Table III) nearest, over all 26 encoder
  angles, to the posture the teacher moved the robot into by the end of step t; for
  ``SitUp-v0`` action 2 ("keep the posture", whose target is the posture at the start of the
  step) competes too.
* ``SitUpJoint-v0``, ``WalkJoint-v0``: the kinesthetic joint path. The action of step t is the
  normalised joint target (q − mid) / half-range of the controlled joints' encoder angles q at
  the end of step t in the supported demonstration, clipped to [−1, 1].
* ``BoxLift-v0``: the box teacher (``lfd_gym.box_teacher``): its impedance-target changes,
  ``teaching_action()``, already in action space.
* ``AppleReach-v0``: the human wrist paths of ``lfd_gym.human_demos``, moved to the robot's
  start and the apple, as the Cartesian commands of
  ``lfd_gym.apple_teacher.WristPathFollower`` (closed loop).

Episode i of a set uses the i-th reset seed of ``np.random.SeedSequence(seed)`` (as ``collect``):
the supported demonstration and its replay start from the same reset (same joint noise, same
object or apple pose), so the replay differs from the demonstration only by the missing teacher.
Replayed open-loop action sequences that run out before the episode ends hold their last action.
``condition="demonstrated"`` replays in the supported condition (teacher present; for
``WalkJoint-v0`` the action has no effect there, the reactive controller drives the joints; for
``AppleReach-v0`` the teacher steadies the apple), ``"learner"`` (default) in the unsupported one.

``Demo.teacher`` of each episode holds the demonstrator's parameters, and
:func:`action_demos_with_references` also returns the *recorded trajectory* each replay should
pass through (encoder angles of the demonstration, the demonstration's observations for the
box, the retargeted wrist path for the apple), as :func:`tracked` reads it from a replay's
observations.

Written by hand: the conversion is this project's (the papers' teachers act on the robot, not on
its action space).
"""

from __future__ import annotations

import re
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

import lfd_gym
from lfd_gym.apple_teacher import WristPathFollower
from lfd_gym.demos import Demo, DemoSet, _as_policy, _record_episode
from lfd_gym.wrappers import make_traced

__all__ = ["CONDITIONS", "SOURCES", "action_demos", "action_demos_with_references", "tracked"]

CONDITIONS = ("learner", "demonstrated")
_N_JOINTS = 26  # encoder angles at the start of the humanoid observations
#: What the actions of each id are (the ``DemoSet.source`` of :func:`action_demos`).
SOURCES: dict[str, str] = {
    "lfd_gym/SitUp-v0": "keyframe nearest to the kinesthetic demonstration's posture",
    "lfd_gym/Walk-v0": "keyframe nearest to the kinesthetic demonstration's posture",
    "lfd_gym/SitUpJoint-v0": "kinesthetic joint path as normalised joint targets",
    "lfd_gym/WalkJoint-v0": "kinesthetic joint path as normalised joint targets",
    "lfd_gym/BoxLift-v0": "box teacher's impedance-target changes",
    "lfd_gym/AppleReach-v0": "human wrist path (retargeted) as Cartesian commands",
}


def _full_id(env_id: object) -> str:
    """``"lfd_gym/<name>"`` for ``"<name>"`` or ``"lfd_gym/<name>"``; ValueError otherwise."""
    if isinstance(env_id, str):
        full = env_id if env_id.startswith("lfd_gym/") else f"lfd_gym/{env_id}"
        if full in lfd_gym.REGISTERED_IDS:
            return full
    names = ", ".join(i.removeprefix("lfd_gym/") for i in lfd_gym.REGISTERED_IDS)
    raise ValueError(f"env_id must be one of the lfd-gym ids ({names}), got {env_id!r}")


def _base_id(full: str) -> str:
    """The v0 id of a task (``"lfd_gym/BoxLift-v1"`` -> ``"lfd_gym/BoxLift-v0"``): a later
    version changes rewards, success or progress, never the demonstrator or the actions."""
    return re.sub(r"-v\d+$", "-v0", full)


def tracked(env_id: str, observations: np.ndarray) -> np.ndarray:
    """The quantity a replay of ``env_id`` should reproduce, read from observations.

    Humanoid ids: the 26 encoder angles (rad) for the keyframe ids, the controlled joints' for
    the joint ids; ``BoxLift-v0``: the whole observation; ``AppleReach-v0``: the grasp-site
    position (m, observation 12-14). Shape (n_steps + 1, k).
    """
    full = _full_id(env_id)
    base = _base_id(full)
    obs = np.asarray(observations, dtype=float)
    if base in ("lfd_gym/SitUp-v0", "lfd_gym/Walk-v0"):
        return obs[:, :_N_JOINTS]
    if base in ("lfd_gym/SitUpJoint-v0", "lfd_gym/WalkJoint-v0"):
        env = make_traced(full, None)
        idx = env.unwrapped._act_idx
        env.close()
        return obs[:, idx]
    if base == "lfd_gym/AppleReach-v0":
        return obs[:, 12:15]
    return obs


def _keyframe_actions(env: Any, demo: Demo) -> list[int]:
    """Per step, the action whose target is nearest the posture at the end of the step."""
    n_actions = int(env.action_space.n)
    q = demo.observations[:, :_N_JOINTS]
    out = []
    for t in range(demo.n_steps):
        candidates = list(env._keyframes)
        if n_actions > len(candidates):  # SitUp-v0's action 2: the posture at the step's start
            candidates.append(q[t])
        out.append(int(np.argmin([np.linalg.norm(q[t + 1] - c) for c in candidates])))
    return out


def _joint_target_actions(env: Any, demo: Demo) -> list[np.ndarray]:
    """Per step, the normalised target of the controlled joints' angles at the step's end."""
    q = demo.observations[1:, :_N_JOINTS][:, env._act_idx]
    a = np.clip((q - env._act_mid) / env._act_half, -1.0, 1.0).astype(np.float32)
    return list(a)


def _open_loop(actions: list[Any]) -> Callable[[np.ndarray, dict], Any]:
    """``policy(obs, info)`` playing ``actions``, then holding the last one."""

    def policy(obs: np.ndarray, info: dict) -> Any:
        return actions[min(int(info.get("_step", 0)), len(actions) - 1)]

    return policy


def _check_args(env_id: object, n_episodes: object, seed: object, condition: object) -> str:
    full = _full_id(env_id)
    if (
        isinstance(n_episodes, bool)
        or not isinstance(n_episodes, int | np.integer)
        or n_episodes < 1
    ):
        raise ValueError(f"n_episodes must be a positive integer, got {n_episodes!r}")
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer):
        raise ValueError(f"seed must be an integer, got {seed!r}")
    if condition not in CONDITIONS:
        raise ValueError(f"condition must be one of {CONDITIONS}, got {condition!r}")
    return full


def action_demos_with_references(
    env_id: str,
    n_episodes: int,
    seed: int = 0,
    condition: str = "learner",
    *,
    env_kwargs: dict[str, Any] | None = None,
    episodes: Sequence[int] | None = None,
) -> tuple[DemoSet, list[np.ndarray]]:
    """:func:`action_demos`, and per episode the recorded trajectory its replay should follow.

    ``episodes`` (indices below ``n_episodes``) records only those episodes of the set, each
    exactly as in the whole set (a grid cell needs one demonstration, not ten).

    Returns
    -------
    demos : DemoSet
    references : list of array, shape (n_ref_steps + 1, k)
        Humanoid and box ids: :func:`tracked` of the supported demonstration's observations;
        ``AppleReach-v0``: the retarget wrist path at the reset and after each control step
        (m; :attr:`WristPathFollower.reference`).
    """
    full = _check_args(env_id, n_episodes, seed, condition)
    extra = dict(env_kwargs or {})
    if "supported" in extra:
        raise ValueError("env_kwargs must not set supported: condition chooses it")
    chosen = list(range(n_episodes)) if episodes is None else [int(i) for i in episodes]
    if not chosen or any(not 0 <= i < n_episodes for i in chosen):
        raise ValueError(f"episodes must be indices in [0, {n_episodes}), got {episodes!r}")
    kwargs = {**extra, **({"supported": True} if condition == "demonstrated" else {})}
    env = make_traced(full, None, **kwargs)
    seeds = np.random.SeedSequence(int(seed)).generate_state(n_episodes)
    unwrapped = env.unwrapped
    demos: list[Demo] = []
    references: list[np.ndarray] = []
    try:
        if _base_id(full) == "lfd_gym/AppleReach-v0":
            for i in chosen:
                s = seeds[i]
                follower = WristPathFollower(
                    i, int(s), control_dt=unwrapped.dt,
                    max_linear_speed=unwrapped.max_linear_speed,
                    max_angular_speed=unwrapped.max_angular_speed,
                )  # fmt: skip
                demo = _record_episode(env, follower, int(s))
                assert follower.demo is not None and follower.reference is not None
                demo.teacher = {"demonstrator": follower.demo.demonstrator,
                                "pose": follower.demo.pose, "demo_seed": int(s)}  # fmt: skip
                demos.append(demo)
                references.append(follower.reference)
        else:
            teacher_env = make_traced(full, None, **extra, supported=True)
            try:
                teach = _as_policy(None, teacher_env)  # the teacher's teaching_action()
                source = [_record_episode(teacher_env, teach, int(seeds[i])) for i in chosen]
            finally:
                teacher_env.close()
            for demo in source:
                if _base_id(full) in ("lfd_gym/SitUp-v0", "lfd_gym/Walk-v0"):
                    actions: list[Any] = _keyframe_actions(unwrapped, demo)
                elif _base_id(full) == "lfd_gym/BoxLift-v0":
                    actions = list(demo.actions)
                else:
                    actions = _joint_target_actions(unwrapped, demo)
                replay = _record_episode(env, _open_loop(actions), demo.seed)
                replay.teacher = demo.teacher
                demos.append(replay)
                references.append(tracked(full, demo.observations))
        result = DemoSet(
            env_id=full,
            env_kwargs=kwargs,
            sensor_names=tuple(unwrapped.sensor_names),
            sensor_dt=float(unwrapped.sensor_dt),
            demos=demos,
            seed=int(seed),
            source=f"action_demos: {SOURCES[_base_id(full)]} ({condition} condition)",
        )
    finally:
        env.close()
    return result, references


def action_demos(
    env_id: str,
    n_episodes: int,
    seed: int = 0,
    condition: str = "learner",
    *,
    env_kwargs: dict[str, Any] | None = None,
) -> DemoSet:
    """Demonstrations of ``env_id`` as (observation, action) pairs in its own action space.

    Parameters
    ----------
    env_id : str
        An lfd-gym id, with or without the ``lfd_gym/`` prefix (``"SitUp-v0"``).
    n_episodes : int
        Number of demonstrations (>= 1). ``AppleReach-v0`` cycles through the six human
        demonstrations (A-side, A-front, ..., C-front), each recorded for the episode's apple.
    seed : int
        Seeds the episodes as ``collect`` does (and the human recordings of the apple).
    condition : {"learner", "demonstrated"}
        Where the actions are replayed and the observations recorded: the learner's
        (unsupported) env, or the demonstrated (supported) one.
    env_kwargs : dict, optional
        Further kwargs of the id (``randomize_apple=False``, ``controlled_joints``), for both
        the demonstration and the replay; ``supported`` is ``condition``'s.

    Returns
    -------
    DemoSet
        ``env_kwargs`` ``{}`` or ``{"supported": True}``; ``Demo.actions`` in the id's action
        space; ``Demo.observations`` as that condition's env returned them;
        ``Demo.teacher`` the demonstrator's parameters; ``source`` says what the actions are
        (the module table). Saved, loaded and exported to Minari as every ``DemoSet``.

    Raises
    ------
    ValueError
        An unknown id, a non-positive ``n_episodes``, a non-integer ``seed`` or an unknown
        ``condition``, each named.
    """
    demos, _ = action_demos_with_references(
        env_id, n_episodes, seed, condition, env_kwargs=env_kwargs
    )
    return demos
