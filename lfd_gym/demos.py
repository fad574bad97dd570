"""Demonstrations: collect, segment, save and load sensor traces of taught (or learned) motions.

``collect(env_or_id, n_episodes, seed, policy=None, sensors=None, **env_kwargs)`` runs episodes
of a task (by default in the condition given by ``env_kwargs``, e.g. ``supported=True`` for the
teacher's demonstrations) and records, per episode, the whole sensor trace, the actions,
observations and rewards, and the success flag. The demonstrator is the task's teacher, or any
policy: a scripted controller ``policy(obs) -> action``, an SB3 model's ``predict`` (which
returns ``(action, state)``), or an open-loop action sequence; the env may be any Gymnasium
MuJoCo id (``"Hopper-v5"``), which ``lfd_gym.wrappers.SensorTrace`` gives the sensor trace.

Each ``Demo`` also stores the motion segment of the paper (Section IV-A: "from
0.1 s before the interaction to 0.1 s after"), computed by the task's ``motion_segment``;
``Demo.sensor_trace`` is that segment.

Files: ``DemoSet.save(path)`` writes one ``.npz`` holding the arrays and a JSON metadata record
(schema version ``SCHEMA_VERSION``); ``DemoSet.load(path)`` validates it and raises
``DemoFileError`` saying which file and why when it is corrupt, truncated, of another schema
version or inconsistent. ``to_minari``/``from_minari`` (extra ``lfd-gym[minari]``) write and read
Minari datasets offline by building ``EpisodeBuffer`` objects directly (Minari's DataCollector
would pull in jax).
"""

from __future__ import annotations

import inspect
import json
import os
import tempfile
import zipfile
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np

from lfd_gym._optional import optional_import
from lfd_gym.progress import progress
from lfd_gym.wrappers import TRACE_PAD, SensorTrace, make_traced, valid_trace

SCHEMA_VERSION = 1

Policy = Callable[..., Any]


class DemoFileError(ValueError):
    """A demonstration file is missing pieces, corrupt, truncated or of another schema."""


@dataclass
class Demo:
    """One recorded episode.

    Attributes
    ----------
    full_trace : array, shape (n_samples, n_channels)
        Every sensor sample of the episode (reset sample first), ``sensor_dt`` apart.
    step_lengths : array of int, shape (n_steps + 1,)
        Samples contributed by the reset (1) and by each step.
    segment : tuple of int
        ``(start, stop)`` sample indices of the motion segment in ``full_trace``.
    actions : array, shape (n_steps,) + action_shape
    observations : array, shape (n_steps + 1, obs_dim)
    rewards : array, shape (n_steps,)
    terminated, truncated : bool
        How the episode ended.
    success : bool
        ``info["is_success"]`` of the last step.
    seed : int
        Seed passed to ``reset``.
    teacher : dict or None
        The teacher's parameters in the supported condition.
    """

    full_trace: np.ndarray
    step_lengths: np.ndarray
    segment: tuple[int, int]
    actions: np.ndarray
    observations: np.ndarray
    rewards: np.ndarray
    terminated: bool
    truncated: bool
    success: bool
    seed: int
    teacher: dict[str, float] | None = None

    @property
    def sensor_trace(self) -> np.ndarray:
        """The motion segment of the trace, shape (stop - start, n_channels)."""
        start, stop = self.segment
        return self.full_trace[start:stop]

    @property
    def n_steps(self) -> int:
        """Number of env steps."""
        return len(self.rewards)

    def step_traces(self) -> list[np.ndarray]:
        """The trace split as the env returned it: reset sample, then each step's samples."""
        return np.split(self.full_trace, np.cumsum(self.step_lengths)[:-1])


@dataclass
class DemoSet:
    """Demonstrations of one task under one set of env kwargs.

    Iterating yields ``Demo`` objects; ``len`` is the number of episodes. ``sensors`` are the
    ``SensorTrace`` specs of a Gymnasium MuJoCo env (None for an lfd-gym task, which records its
    own sensors). ``source`` says what the actions are when they are not what the robot did
    under the teacher (``action_demos``: the teacher's demonstration in action space).
    """

    env_id: str
    env_kwargs: dict[str, Any]
    sensor_names: tuple[str, ...]
    sensor_dt: float
    demos: list[Demo] = field(default_factory=list)
    seed: int | None = None
    sensors: tuple[str, ...] | None = None
    source: str | None = None

    def __len__(self) -> int:
        return len(self.demos)

    def __iter__(self) -> Iterator[Demo]:
        return iter(self.demos)

    def __getitem__(self, i: int) -> Demo:
        return self.demos[i]

    @property
    def successes(self) -> np.ndarray:
        """Success flag per demonstration, shape (n_demos,)."""
        return np.array([d.success for d in self.demos], dtype=bool)

    def summary(self) -> str:
        """A short human-readable summary (one line per demonstration)."""
        lines = [
            f"{self.env_id} {self.env_kwargs}: {len(self)} demos, "
            f"{int(self.successes.sum())} successful, {len(self.sensor_names)} sensor channels "
            f"every {self.sensor_dt} s",
        ]
        for i, d in enumerate(self.demos):
            start, stop = d.segment
            lines.append(
                f"  demo {i:2d}: success={d.success!s:5} return={d.rewards.sum():+.2f} "
                f"segment {start * self.sensor_dt:.3f}-{stop * self.sensor_dt:.3f} s "
                f"({stop - start} samples)"
            )
        return "\n".join(lines)

    # ------------------------------------------------------------------ files
    def _metadata(self) -> dict[str, Any]:
        try:
            json.dumps(self.env_kwargs)
        except TypeError as exc:
            raise ValueError(
                f"env_kwargs must be JSON-serialisable to be saved, got {self.env_kwargs!r}"
            ) from exc
        return {
            "schema_version": SCHEMA_VERSION,
            "format": "lfd_gym.DemoSet",
            "env_id": self.env_id,
            "env_kwargs": self.env_kwargs,
            "sensor_names": list(self.sensor_names),
            "sensor_dt": self.sensor_dt,
            "seed": self.seed,
            "sensors": None if self.sensors is None else list(self.sensors),
            "source": self.source,
            "demos": [
                {
                    "segment": list(map(int, d.segment)),
                    "terminated": bool(d.terminated),
                    "truncated": bool(d.truncated),
                    "success": bool(d.success),
                    "seed": int(d.seed),
                    "teacher": d.teacher,
                }
                for d in self.demos
            ],
        }

    def save(self, path: str | os.PathLike) -> None:
        """Write the set to ``path`` (``.npz``), atomically (temporary file, then rename)."""
        path = os.fspath(path)
        arrays: dict[str, np.ndarray] = {
            "metadata": np.array(json.dumps(self._metadata())),
        }
        for i, d in enumerate(self.demos):
            arrays[f"demo{i}/full_trace"] = d.full_trace
            arrays[f"demo{i}/step_lengths"] = d.step_lengths
            arrays[f"demo{i}/actions"] = d.actions
            arrays[f"demo{i}/observations"] = d.observations
            arrays[f"demo{i}/rewards"] = d.rewards
        directory = os.path.dirname(os.path.abspath(path))
        fd, tmp = tempfile.mkstemp(suffix=".npz", dir=directory)
        try:
            with os.fdopen(fd, "wb") as f:
                np.savez_compressed(f, **arrays)
            os.replace(tmp, path)
        except BaseException:
            if os.path.exists(tmp):
                os.unlink(tmp)
            raise

    @classmethod
    def load(cls, path: str | os.PathLike) -> DemoSet:
        """Read a set written by ``save``; raise ``DemoFileError`` saying why it cannot."""
        path = os.fspath(path)
        if not os.path.exists(path):
            raise FileNotFoundError(f"demonstration file {path!r} does not exist")
        try:
            with np.load(path, allow_pickle=False) as z:
                files = {k: z[k] for k in z.files}
        except (zipfile.BadZipFile, EOFError, OSError, ValueError) as exc:
            raise DemoFileError(
                f"{path!r} is not a readable lfd_gym demonstration file (corrupt or truncated "
                f"npz): {exc}"
            ) from exc
        if "metadata" not in files:
            raise DemoFileError(f"{path!r} has no 'metadata' record: not an lfd_gym DemoSet")
        try:
            meta = json.loads(str(files["metadata"]))
        except json.JSONDecodeError as exc:
            raise DemoFileError(f"{path!r} has corrupt JSON metadata: {exc}") from exc
        version = meta.get("schema_version")
        if version != SCHEMA_VERSION:
            raise DemoFileError(
                f"{path!r} has schema version {version!r}; this lfd-gym reads version "
                f"{SCHEMA_VERSION}"
            )
        n_channels = len(meta["sensor_names"])
        demos = []
        for i, dm in enumerate(meta["demos"]):
            keys = ("full_trace", "step_lengths", "actions", "observations", "rewards")
            missing = [k for k in keys if f"demo{i}/{k}" not in files]
            if missing:
                raise DemoFileError(f"{path!r}: demo {i} lacks the arrays {missing}")
            arr = {k: files[f"demo{i}/{k}"] for k in keys}
            trace = arr["full_trace"]
            n_steps = len(arr["rewards"])
            problems = []
            if trace.ndim != 2 or trace.shape[1] != n_channels:
                problems.append(f"full_trace has shape {trace.shape}, expected (k, {n_channels})")
            if arr["step_lengths"].shape != (n_steps + 1,) or arr["step_lengths"].sum() != len(
                trace
            ):
                problems.append("step_lengths do not add up to the trace length")
            if len(arr["actions"]) != n_steps or len(arr["observations"]) != n_steps + 1:
                problems.append(
                    f"{len(arr['actions'])} actions and {len(arr['observations'])} observations "
                    f"for {n_steps} rewards"
                )
            start, stop = dm["segment"]
            if not 0 <= start < stop <= len(trace):
                problems.append(f"segment {dm['segment']} outside the trace of {len(trace)}")
            if problems:
                raise DemoFileError(f"{path!r}: demo {i} is inconsistent: {'; '.join(problems)}")
            demos.append(
                _demo_from_record(
                    dm,
                    full_trace=trace,
                    step_lengths=arr["step_lengths"],
                    actions=arr["actions"],
                    observations=arr["observations"],
                    rewards=arr["rewards"],
                )
            )
        return cls._from_metadata(meta, demos)

    @classmethod
    def _from_metadata(cls, meta: dict[str, Any], demos: list[Demo]) -> DemoSet:
        return cls(
            env_id=meta["env_id"],
            env_kwargs=meta["env_kwargs"],
            sensor_names=tuple(meta["sensor_names"]),
            sensor_dt=float(meta["sensor_dt"]),
            demos=demos,
            seed=meta["seed"],
            sensors=None if meta.get("sensors") is None else tuple(meta["sensors"]),
            source=meta.get("source"),
        )

    # ------------------------------------------------------------------ minari
    def to_minari(self, dataset_id: str, **kwargs: Any) -> Any:
        """Write the set as a local Minari dataset and return it (needs ``lfd-gym[minari]``).

        Per step, ``infos`` hold ``sensor_trace`` padded with ``TRACE_PAD`` (0.0, as the envs
        pad) to the longest step (shape (n_steps + 1, k_max, n_channels)) and
        ``sensor_trace_len``, the rows each step recorded, which alone ``from_minari`` reads; the
        metadata of this set goes in the dataset description as JSON, so ``from_minari``
        restores it exactly.
        ``kwargs`` go to ``minari.create_dataset_from_buffers`` (``author``, ...).
        """
        minari = _import_minari()
        from minari.data_collector import EpisodeBuffer

        buffers = []
        for i, d in enumerate(self.demos):
            steps = d.step_traces()
            k_max = max(len(s) for s in steps)
            padded = np.full((len(steps), k_max, len(self.sensor_names)), TRACE_PAD)
            for j, s in enumerate(steps):
                padded[j, : len(s)] = s
            term = np.zeros(d.n_steps, dtype=bool)
            trunc = np.zeros(d.n_steps, dtype=bool)
            if d.n_steps:
                term[-1], trunc[-1] = d.terminated, d.truncated
            buffers.append(
                EpisodeBuffer(
                    id=i,
                    seed=int(d.seed),
                    observations=d.observations,
                    actions=d.actions,
                    rewards=d.rewards,
                    terminations=term,
                    truncations=trunc,
                    infos={
                        "sensor_trace": padded,
                        "sensor_trace_len": np.asarray(d.step_lengths, dtype=np.int64),
                    },
                )
            )
        kwargs.setdefault("author", "lfd-gym")
        kwargs.setdefault("algorithm_name", "lfd_gym.demos.collect")
        kwargs.setdefault("code_permalink", "lfd_gym/demos.py")
        env = make_traced(self.env_id, self.sensors, **self.env_kwargs)
        try:
            return minari.create_dataset_from_buffers(
                dataset_id,
                buffers,
                env=env,
                description=json.dumps(self._metadata()),
                **kwargs,
            )
        finally:
            env.close()

    @classmethod
    def from_minari(cls, dataset: Any) -> DemoSet:
        """Read a dataset written by ``to_minari`` (a ``MinariDataset`` or its id)."""
        minari = _import_minari()
        if isinstance(dataset, str):
            dataset = minari.load_dataset(dataset)
        try:
            meta = json.loads(dataset.storage.metadata["description"])
        except (KeyError, TypeError, json.JSONDecodeError) as exc:
            raise DemoFileError(
                f"Minari dataset {dataset.spec.dataset_id!r} was not written by DemoSet.to_minari"
            ) from exc
        if meta.get("schema_version") != SCHEMA_VERSION:
            raise DemoFileError(
                f"Minari dataset {dataset.spec.dataset_id!r} has schema version "
                f"{meta.get('schema_version')!r}; this lfd-gym reads {SCHEMA_VERSION}"
            )
        demos = []
        for ep, dm in zip(dataset.iterate_episodes(), meta["demos"], strict=True):
            lengths = np.asarray(ep.infos["sensor_trace_len"], dtype=np.int64)
            padded = np.asarray(ep.infos["sensor_trace"])
            trace = np.concatenate([padded[j, :n] for j, n in enumerate(lengths)])
            demos.append(
                _demo_from_record(
                    dm,
                    full_trace=trace,
                    step_lengths=lengths,
                    actions=np.asarray(ep.actions),
                    observations=np.asarray(ep.observations),
                    rewards=np.asarray(ep.rewards),
                )
            )
        return cls._from_metadata(meta, demos)


def _demo_from_record(record: dict[str, Any], **arrays: np.ndarray) -> Demo:
    """A ``Demo`` from its JSON metadata record and its arrays."""
    start, stop = record["segment"]
    return Demo(
        segment=(int(start), int(stop)),
        terminated=bool(record["terminated"]),
        truncated=bool(record["truncated"]),
        success=bool(record["success"]),
        seed=int(record["seed"]),
        teacher=record["teacher"],
        **arrays,
    )


def _import_minari() -> Any:
    return optional_import("minari", extra="minari", feature="Minari support")


def _takes_info(policy: Callable[..., Any]) -> bool:
    """Whether ``policy`` has two required positional parameters: ``policy(obs, info)``."""
    try:
        params = inspect.signature(policy).parameters.values()
    except (TypeError, ValueError):  # builtins without a signature: call with obs only
        return False
    positional = [
        p
        for p in params
        if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD) and p.default is p.empty
    ]
    return len(positional) >= 2


def _as_policy(policy: Policy | Sequence[Any] | None, env: gym.Env) -> Callable[..., Any]:
    """``policy(obs, info) -> action`` from what :func:`collect` accepts."""
    if policy is None:
        unwrapped = env.unwrapped
        if not hasattr(unwrapped, "teaching_action"):
            raise ValueError(
                f"policy is required for {env.spec.id if env.spec else env}: it has no "
                "teaching_action() (pass policy=model.predict, a controller obs -> action, or "
                "a sequence of actions)"
            )
        return lambda obs, info: unwrapped.teaching_action()
    if callable(policy):
        with_info = _takes_info(policy)

        def closed_loop(obs: np.ndarray, info: dict) -> Any:
            out = policy(obs, info) if with_info else policy(obs)
            # SB3's predict returns (action, recurrent state); an action is never a tuple
            return out[0] if isinstance(out, tuple) and len(out) == 2 else out

        return closed_loop
    if isinstance(policy, str) or not isinstance(policy, Sequence | np.ndarray):
        raise ValueError(
            f"policy must be None, a callable obs -> action (or (action, state), as SB3's "
            f"predict), or a sequence of actions; got {type(policy).__name__}"
        )
    actions = list(policy)

    def open_loop(obs: np.ndarray, info: dict) -> Any:
        step = int(info.get("_step", 0))
        if step >= len(actions):
            raise ValueError(f"policy: the open-loop sequence of {len(actions)} actions ran out")
        return actions[step]

    return open_loop


def collect(
    env_or_id: str | gym.Env,
    n_episodes: int,
    seed: int,
    policy: Policy | Sequence[Any] | None = None,
    *,
    sensors: Sequence[str] | None = None,
    show_progress: bool = False,
    **env_kwargs: Any,
) -> DemoSet:
    """Run ``n_episodes`` of a task and record them as demonstrations.

    Parameters
    ----------
    env_or_id : str or gymnasium.Env
        A registered id: an lfd-gym task (``"lfd_gym/SitUp-v0"``) or any Gymnasium MuJoCo id
        (``"Hopper-v5"``, wrapped in ``lfd_gym.wrappers.SensorTrace``); or an env already made
        (it is used as it is, wrapped in ``SensorTrace`` if it lacks ``sensor_names``, and not
        closed).
    n_episodes : int
        Number of episodes (>= 1).
    seed : int
        Seeds the episodes: episode i resets with the i-th seed of
        ``np.random.SeedSequence(seed)``.
    policy : callable, sequence or None
        The demonstrator: ``policy(obs) -> action``; ``policy(obs) -> (action, state)``
        (SB3's ``model.predict``; pass ``functools.partial(model.predict, deterministic=True)``
        for the deterministic policy, and normalise ``obs`` yourself if the model was trained
        under ``VecNormalize``); ``policy(obs, info) -> action`` (a callable with two required
        positional parameters, e.g. a controller reading the info); a sequence of actions
        played open loop; or None for the task's ``teaching_action()`` (what the robot does
        while the teacher moves it).
    sensors : sequence of str, optional
        ``SensorTrace`` specs for a Gymnasium MuJoCo id (default: its ``DEFAULT_SENSORS``).
    show_progress : bool
        A progress bar over the episodes (on a terminal only, never in CI; ``lfd_gym.progress``).
    **env_kwargs
        Passed to ``gym.make`` (``supported=True`` for the teacher's demonstrations).

    Returns
    -------
    DemoSet
    """
    if not isinstance(n_episodes, int | np.integer) or n_episodes < 1:
        raise ValueError(f"n_episodes must be a positive integer, got {n_episodes!r}")
    if not isinstance(seed, int | np.integer):
        raise ValueError(f"seed must be an integer, got {seed!r}")
    own = isinstance(env_or_id, str)
    if own:
        env = make_traced(env_or_id, sensors, **env_kwargs)
    elif isinstance(env_or_id, gym.Env):
        if env_kwargs:
            raise ValueError(
                f"env_kwargs {sorted(env_kwargs)} apply to an env id, not to an env already made"
            )
        env = env_or_id
        if not hasattr(env.unwrapped, "sensor_names"):
            env = SensorTrace(env, sensors)
        elif sensors is not None:
            raise ValueError("sensors: the env already records its sensors (sensor_names)")
    else:
        raise ValueError(
            f"env_or_id must be a registered id (str) or a gymnasium.Env, got {env_or_id!r}"
        )
    env_id = env_or_id if own else (env.spec.id if env.spec is not None else type(env).__name__)
    try:
        act = _as_policy(policy, env)
        seeds = np.random.SeedSequence(int(seed)).generate_state(n_episodes)
        episodes = progress(seeds, desc=env_id, unit="episode", quiet=not show_progress)
        demos = [_record_episode(env, act, int(s)) for s in episodes]
        unwrapped = env.unwrapped
        traced = _find_sensor_trace(env)
        return DemoSet(
            env_id=env_id,
            env_kwargs=dict(env_kwargs),
            sensor_names=tuple(unwrapped.sensor_names),
            sensor_dt=float(unwrapped.sensor_dt),
            demos=demos,
            seed=int(seed),
            sensors=None if traced is None else tuple(traced.sensors),
        )
    finally:
        if own:
            env.close()


def _find_sensor_trace(env: gym.Env) -> Any:
    """The ``SensorTrace`` among ``env``'s wrappers, or None."""
    while isinstance(env, gym.Wrapper):
        if isinstance(env, SensorTrace):
            return env
        env = env.env
    return None


def _record_episode(env: gym.Env, policy: Policy, seed: int) -> Demo:
    obs, info = env.reset(seed=seed)
    traces, observations, actions, rewards = [valid_trace(info)], [obs], [], []
    terminated = truncated = False
    step = 0
    while not (terminated or truncated):
        action = policy(obs, {**info, "_step": step})
        obs, reward, terminated, truncated, info = env.step(action)
        traces.append(valid_trace(info))
        observations.append(obs)
        actions.append(action)
        rewards.append(reward)
        step += 1
    full = np.concatenate(traces)
    unwrapped = env.unwrapped
    segment = (
        unwrapped.motion_segment(full) if hasattr(unwrapped, "motion_segment") else (0, len(full))
    )
    teacher = getattr(unwrapped, "teacher", None)
    return Demo(
        full_trace=full,
        step_lengths=np.array([len(t) for t in traces], dtype=np.int64),
        segment=(int(segment[0]), int(segment[1])),
        actions=np.asarray(actions),
        observations=np.asarray(observations),
        rewards=np.asarray(rewards, dtype=np.float64),
        terminated=bool(terminated),
        truncated=bool(truncated),
        success=bool(info.get("is_success", False)),
        seed=seed,
        teacher=teacher.params() if teacher is not None else None,
    )


def check_action_demos(demos: object, action_space: gym.Space, name: str = "demos") -> DemoSet:
    """Return ``demos`` if it is a usable set of (observation, action) pairs for ``action_space``.

    Raises ``ValueError`` naming ``name`` and the expected form when it is not a ``DemoSet``,
    is empty (no episode, or no step), holds an action of another shape than the space's (one
    per step, ``action_space.shape``), a NaN or infinite action or observation, or an action
    outside the space.
    """
    if not isinstance(demos, DemoSet):
        raise ValueError(f"{name} must be a DemoSet (lfd_gym.demos.action_demos), got {demos!r}")
    if len(demos) == 0 or all(d.n_steps == 0 for d in demos):
        raise ValueError(f"{name} is empty: a DemoSet with at least one step is needed")
    shape = tuple(action_space.shape or ())
    for i, d in enumerate(demos):
        actions = np.asarray(d.actions)
        if actions.shape != (d.n_steps, *shape):
            raise ValueError(
                f"{name}[{i}].actions has shape {actions.shape}; expected (n_steps, *action "
                f"shape) = ({d.n_steps}, {', '.join(map(str, shape))}) for {action_space}"
            )
        for what, arr in (("actions", actions), ("observations", d.observations)):
            if np.asarray(arr).dtype.kind in "fc" and not np.all(np.isfinite(arr)):
                raise ValueError(f"{name}[{i}].{what} holds NaN or infinite values")
        outside = [t for t, a in enumerate(actions) if not action_space.contains(
            np.asarray(a, dtype=action_space.dtype))]  # fmt: skip
        if outside:
            raise ValueError(
                f"{name}[{i}].actions[{outside[0]}] = {actions[outside[0]]!r} is not in the "
                f"action space {action_space}"
            )
    return demos


def main(argv: Sequence[str] | None = None) -> None:
    """Command line: collect demonstrations of a task, print a summary, optionally save them."""
    import argparse

    import lfd_gym  # noqa: F401  (registers the ids)

    parser = argparse.ArgumentParser(
        prog="python -m lfd_gym.demos", description="Collect demonstrations of an lfd-gym task."
    )
    parser.add_argument("env_id", help="registered id, e.g. lfd_gym/SitUp-v0")
    parser.add_argument("--episodes", type=int, default=10, help="number of episodes")
    parser.add_argument("--seed", type=int, default=0, help="seed of the episode seeds")
    parser.add_argument("--supported", action="store_true", help="the teacher's condition")
    parser.add_argument("--out", default=None, help="save the DemoSet to this .npz file")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)
    kwargs = {"supported": True} if args.supported else {}
    demos = collect(args.env_id, args.episodes, args.seed, show_progress=not args.quiet, **kwargs)
    print(demos.summary())
    if args.out:
        demos.save(args.out)
        print(f"saved to {args.out}")


if __name__ == "__main__":
    main()


def __getattr__(name: str) -> Any:
    """Lazy re-exports: the apple task's human demonstrations (``lfd_gym.human_demos``) and
    ``action_demos`` (``lfd_gym.action_space_demos.action_demos``: demonstrations of any id as
    (observation, action) pairs in its own action space), which import this module."""
    if name in ("HumanDemo", "human_demonstrations"):
        from lfd_gym import human_demos

        return getattr(human_demos, name)
    if name == "action_demos":
        from lfd_gym import action_space_demos

        return action_space_demos.action_demos
    raise AttributeError(f"module 'lfd_gym.demos' has no attribute {name!r}")
