"""Sensor-trace wrappers and helpers: ``SensorTrace`` for any MuJoCo env, the valid rows.

``SensorTrace`` gives any Gymnasium ``MujocoEnv`` (Hopper-v5, Humanoid-v5, a user's own) the
sensor-trace contract of this project (``sensor_names``, ``sensor_dt``, ``max_trace_samples``,
``info["sensor_trace"]`` with a sample per physics sub-step and ``info["sensor_trace_len"]``), so
that the demonstration-based shapings, ``demos.collect`` and ``lfd-bench`` work on it;
``make_traced`` is ``gym.make`` plus that wrapper where needed.

The contract: ``info["sensor_trace"]`` of every ``reset`` and ``step`` has the same shape,
``(max_trace_samples, len(sensor_names))``; its first ``info["sensor_trace_len"]`` rows are the
samples the call recorded (1 after ``reset``, the lead-in plus a step on the sit-up's first
step, fewer when a physics blow-up cut the step short), the rows after them ``TRACE_PAD``
(0.0: not NaN, so that two equal infos compare equal under Gymnasium's ``data_equivalence``;
only ``sensor_trace_len`` says which rows are samples). One shape is what Gymnasium's
``SyncVectorEnv`` and ``AsyncVectorEnv`` need: they stack every array-valued info key into one
array shaped by the first environment's value, so traces of different lengths
in one vector step would either raise (``could not broadcast input array from shape (4,7) into
shape (1,7)``) or, worse, be broadcast (a one-row reset trace silently copied over every row of
a step's slot). So any vector env of lfd-gym ids stacks the traces safely, also one built by
hand (``gym.vector.SyncVectorEnv([lambda: gym.make(id)] * n)``) or with Gymnasium's explicit
``"sync"``/``"async"`` modes. ``valid_trace(info)`` gives one env's recorded rows,
``unpad_traces(info)`` those of every sub-env of a vector env.

``PadSensorTrace`` padded the traces of an env before the envs did it themselves; it is kept for
old call sites and changes nothing on an lfd-gym env (it re-pads only to another
``max_samples``, or for an env that still reports unpadded traces).

Hand-written because it is the sensor-trace contract of this project; everything else is
Gymnasium's (and MuJoCo's ``mj_step``). The shaping wrappers (``reward_shaping``) read the valid
rows of the trace and pass the info on unchanged.

Example
-------
>>> import gymnasium as gym
>>> import lfd_gym
>>> from lfd_gym.wrappers import unpad_traces, valid_trace
>>> env = gym.make("lfd_gym/Walk-v0")
>>> _, info = env.reset(seed=0)
>>> info["sensor_trace"].shape, info["sensor_trace_len"], valid_trace(info).shape
((80, 7), 1, (1, 7))
>>> envs = gym.vector.SyncVectorEnv([lambda: gym.make("lfd_gym/Walk-v0")] * 2)
>>> _, info = envs.reset(seed=0)
>>> info["sensor_trace"].shape, [t.shape for t in unpad_traces(info)]
((2, 80, 7), [(1, 7), (1, 7)])
"""

from __future__ import annotations

from collections.abc import Sequence
from types import MethodType
from typing import Any

import gymnasium as gym
import numpy as np

from lfd_gym.envs.sampling import TRACE_PAD

__all__ = [
    "DEFAULT_SENSORS",
    "TRACE_PAD",
    "PadSensorTrace",
    "SensorTrace",
    "make_traced",
    "unpad_traces",
    "valid_trace",
]


def valid_trace(info: dict[str, Any]) -> np.ndarray:
    """The samples one ``reset`` or ``step`` recorded: ``info["sensor_trace"]``'s valid rows.

    ``info["sensor_trace"][:info["sensor_trace_len"]]`` (a view); the whole trace when the info
    has no ``sensor_trace_len`` (an env that reports unpadded traces).

    Raises
    ------
    KeyError
        If the info has no ``sensor_trace``.
    ValueError
        If the trace is not 2-D or ``sensor_trace_len`` is not a row count of it.
    """
    if "sensor_trace" not in info:
        raise KeyError("info has no 'sensor_trace' (the sensor-trace contract)")
    trace = np.asarray(info["sensor_trace"])
    if trace.ndim != 2:
        raise ValueError(
            f"info['sensor_trace'] must have shape (rows, n_channels), got {trace.shape} (for a "
            "vector env's info use unpad_traces)"
        )
    n = info.get("sensor_trace_len")
    if n is None:
        return trace
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or not 0 <= n <= len(trace):
        raise ValueError(f"info['sensor_trace_len'] must be an int in [0, {len(trace)}], got {n!r}")
    return trace[: int(n)]


class PadSensorTrace(gym.Wrapper, gym.utils.RecordConstructorArgs):
    """Kept for old call sites: pad ``info["sensor_trace"]`` to ``max_samples`` rows.

    The lfd-gym envs and :class:`SensorTrace` report every trace padded to
    ``max_trace_samples`` rows with ``info["sensor_trace_len"]`` (see the module docstring), so
    on them this wrapper returns the info unchanged. It re-pads (the valid rows, ``TRACE_PAD``
    after them) only for another ``max_samples`` or an env that still reports unpadded traces.

    Parameters
    ----------
    env : gymnasium.Env
        An lfd-gym task (or a wrapper of one): its unwrapped env has ``sensor_names`` and
        ``max_trace_samples``.
    max_samples : int, optional
        Rows of every padded trace; default ``env.unwrapped.max_trace_samples``. A step that
        records more rows raises ``ValueError`` (nothing is cut off).

    Notes
    -----
    Rows past ``info["sensor_trace_len"]`` are ``TRACE_PAD`` (0.0). The observation, reward and
    every other info key pass through unchanged.
    """

    def __init__(self, env: gym.Env, max_samples: int | None = None) -> None:
        gym.utils.RecordConstructorArgs.__init__(self, max_samples=max_samples)
        super().__init__(env)
        base = env.unwrapped
        if not hasattr(base, "sensor_names"):
            raise TypeError(
                f"env must be an lfd-gym task with sensor_names, got {type(base).__name__}"
            )
        if max_samples is None:
            max_samples = getattr(base, "max_trace_samples", None)
        if isinstance(max_samples, bool) or not isinstance(max_samples, int | np.integer):
            raise TypeError(f"max_samples must be a positive int, got {max_samples!r}")
        if max_samples < 1:
            raise ValueError(f"max_samples must be a positive int, got {max_samples}")
        self.max_samples = int(max_samples)
        self._n_channels = len(base.sensor_names)

    def _pad(self, info: dict[str, Any]) -> dict[str, Any]:
        rows = np.shape(info["sensor_trace"])[0]
        if "sensor_trace_len" in info and rows == self.max_samples:
            return info  # padded by the env already
        trace = np.asarray(valid_trace(info), dtype=np.float64)
        k = trace.shape[0]
        if k > self.max_samples:
            raise ValueError(
                f"sensor_trace has {k} rows, more than max_samples={self.max_samples}; "
                "pass a larger max_samples to PadSensorTrace"
            )
        padded = np.full((self.max_samples, self._n_channels), TRACE_PAD)
        padded[:k] = trace
        return {**info, "sensor_trace": padded, "sensor_trace_len": k}

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        return obs, self._pad(info)

    def step(self, action: Any) -> tuple[Any, Any, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        return obs, reward, terminated, truncated, self._pad(info)


def unpad_traces(info: dict[str, Any]) -> list[np.ndarray]:
    """Per-environment sensor traces (the valid rows) of a vector env's (or one env's) info.

    Parameters
    ----------
    info : dict
        The info of a vector step or reset of lfd-gym envs (``sensor_trace`` shape
        ``(n_envs, max_trace_samples, C)``, ``sensor_trace_len`` shape ``(n_envs,)``), or of one
        env (shape ``(max_trace_samples, C)``).

    Returns
    -------
    traces : list of arrays
        ``trace[:sensor_trace_len]`` for each environment (one element for a single env).
    """
    if "sensor_trace_len" not in info:
        raise KeyError(
            "info has no 'sensor_trace_len': the envs report unpadded traces (wrap each in "
            "PadSensorTrace)"
        )
    traces = np.asarray(info["sensor_trace"])
    lengths = np.atleast_1d(np.asarray(info["sensor_trace_len"]))
    if traces.ndim == 2:
        traces = traces[None]
    return [traces[i, : int(n)] for i, n in enumerate(lengths)]


# ----------------------------------------------------------------------------- SensorTrace
def _encoders(*joints: str) -> tuple[str, ...]:
    """Joint encoders: the positions, then the velocities, of ``joints``."""
    return tuple(f"qpos:{j}" for j in joints) + tuple(f"qvel:{j}" for j in joints)


_HUMANOID_JOINTS = (
    "abdomen_y", "abdomen_z", "abdomen_x", "right_hip_x", "right_hip_z", "right_hip_y",
    "right_knee", "left_hip_x", "left_hip_z", "left_hip_y", "left_knee", "right_shoulder1",
    "right_shoulder2", "right_elbow", "left_shoulder1", "left_shoulder2", "left_elbow",
)  # fmt: skip

#: Default sensor specs per Gymnasium MuJoCo id: the encoders (position and velocity) of every
#: actuated joint, in actuator order, what a robot measures without external motion capture
#: (none of these models has MJCF ``<sensor>`` elements). Any other ``MujocoEnv`` gets the same
#: rule, computed from its model: actuated joints' encoders, then its MJCF sensors.
DEFAULT_SENSORS: dict[str, tuple[str, ...]] = {
    "Hopper-v5": _encoders("thigh_joint", "leg_joint", "foot_joint"),
    "Walker2d-v5": _encoders(
        "thigh_joint",
        "leg_joint",
        "foot_joint",
        "thigh_left_joint",
        "leg_left_joint",
        "foot_left_joint",
    ),
    "HalfCheetah-v5": _encoders("bthigh", "bshin", "bfoot", "fthigh", "fshin", "ffoot"),
    "Ant-v5": _encoders(
        "hip_4", "ankle_4", "hip_1", "ankle_1", "hip_2", "ankle_2", "hip_3", "ankle_3"
    ),
    "Humanoid-v5": _encoders(*_HUMANOID_JOINTS),
    "HumanoidStandup-v5": _encoders(*_HUMANOID_JOINTS),
}

_SPEC_FORMS = (
    "'qpos:<joint>' or 'qpos:<joint>:<i>' (joint position, all or component i), "
    "'qvel:<joint>' or 'qvel:<joint>:<i>' (joint velocity), "
    "'xpos:<body>' or 'xpos:<body>:<x|y|z>' (body position in the world frame, m), "
    "'xquat:<body>' or 'xquat:<body>:<w|x|y|z>' (body orientation), "
    "'sensor:<name>' or '<name>' (an MJCF <sensor> of the model; '<name>:<i>' one component)"
)
_AXES = {"xpos": "xyz", "xquat": "wxyz"}


def _default_specs(env: Any) -> tuple[str, ...]:
    """Actuated joints' encoders (actuator order, each joint once), then the MJCF sensors."""
    import mujoco

    model = env.model
    joints: list[str] = []
    for a in range(model.nu):
        if model.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT:
            name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, model.actuator_trnid[a, 0])
            if name and name not in joints:
                joints.append(name)
    sensors = [
        mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_SENSOR, i) for i in range(model.nsensor)
    ]
    return _encoders(*joints) + tuple(f"sensor:{n}" for n in sensors if n)


def _parse_spec(model: Any, spec: Any) -> list[tuple[str, str, int]]:
    """Channels of one spec: ``(channel name, source, flat index into the source array)``.

    Sources: ``qpos``, ``qvel``, ``xpos`` (``data.xpos`` flattened), ``xquat``, ``sensordata``.
    """
    import mujoco

    def bad(why: str) -> ValueError:
        return ValueError(f"sensors: bad entry {spec!r} ({why}); allowed forms: {_SPEC_FORMS}")

    if not isinstance(spec, str) or not spec:
        raise bad("not a non-empty string")
    parts = spec.split(":")
    kind = parts[0] if len(parts) > 1 else "sensor"
    names = parts[1:] if len(parts) > 1 else parts
    if kind not in ("qpos", "qvel", "xpos", "xquat", "sensor") or not 1 <= len(names) <= 2:
        # a bare MJCF sensor name with one component: '<name>:<i>'
        if len(parts) == 2 and parts[1].isdigit() and kind not in _AXES:
            kind, names = "sensor", parts
        else:
            raise bad("unknown form")
    name, part = names[0], names[1] if len(names) == 2 else None
    if kind in ("qpos", "qvel"):
        j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
        if j < 0:
            raise bad(f"the model has no joint {name!r}")
        jtype = int(model.jnt_type[j])
        if kind == "qpos":
            start = int(model.jnt_qposadr[j])
            width = {0: 7, 1: 4}.get(jtype, 1)  # free, ball, slide/hinge
        else:
            start = int(model.jnt_dofadr[j])
            width = {0: 6, 1: 3}.get(jtype, 1)
        labels = [str(i) for i in range(width)]
        source = kind
    elif kind in _AXES:
        b = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
        if b < 0:
            raise bad(f"the model has no body {name!r}")
        width = len(_AXES[kind])
        start, labels, source = b * width, list(_AXES[kind]), kind
    else:
        s = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, name)
        if s < 0:
            raise bad(f"the model has no MJCF sensor {name!r}")
        start, width = int(model.sensor_adr[s]), int(model.sensor_dim[s])
        labels, source = [str(i) for i in range(width)], "sensordata"
    if part is None:
        idx = list(range(width))
    elif part in labels:
        idx = [labels.index(part)]
    else:
        raise bad(f"component {part!r} is not one of {', '.join(labels)}")
    if len(idx) == 1 and width == 1:
        return [(spec, source, start)]
    base = spec if part is None else spec.rsplit(":", 1)[0]
    return [(f"{base}:{labels[i]}", source, start + i) for i in idx]


class SensorTrace(gym.Wrapper, gym.utils.RecordConstructorArgs):
    """Give any Gymnasium ``MujocoEnv`` the sensor-trace contract, sampled every physics sub-step.

    The phase transfer sequence paper records the robot's internal sensors at a fixed rate
    (Section IV: 0.005 s) and its RSST change scores (Algorithm 1) need windows of many samples
    per decision, so the trace must hold every physics sub-step, not one sample per env step.
    This wrapper replaces the env's ``_step_mujoco_simulation(ctrl, n_frames)`` (the frame-skip
    loop of ``MujocoEnv.do_simulation``) by ``n_frames`` calls of the env's own one with one
    frame each, sampling after each. ``mj_step`` with ``nstep=k`` is k single ``mj_step`` calls,
    and what Gymnasium v5 does after the loop (``mj_rnePostConstraint``, which only computes
    derived quantities) is kept, so the observations, rewards and dynamics are those of the bare
    env (``tests/envs/test_sensor_trace.py`` checks bit-identical rollouts).

    After wrapping, ``env.unwrapped`` carries the contract: ``sensor_names`` (one name per
    channel), ``sensor_dt`` (the model's timestep, s) and ``max_trace_samples`` (the frame
    skip); ``info["sensor_trace"]`` of a step and of ``reset`` has shape
    ``(frame_skip, n_channels)``, with ``info["sensor_trace_len"]`` valid rows: ``frame_skip``
    after a step, 1 after ``reset`` (the rows after them ``TRACE_PAD``; ``valid_trace(info)``).

    Pickle and ``copy.deepcopy`` of the wrapped env are exact: the sub-step loop is a method of
    this wrapper installed on the env (not a closure), so a copy samples its own ``MjData``, and
    the wrapper carries the env's ``MjModel``, ``MjData``, generator and spec over (Gymnasium's
    MuJoCo envs pickle by their constructor arguments, ``EzPickle``: alone they would come back
    fresh, at their initial state).

    Parameters
    ----------
    env : gymnasium.Env
        A (wrapped) ``gymnasium.envs.mujoco.MujocoEnv`` without the contract yet.
    sensors : sequence of str, optional
        Channel specs, in order; default :data:`DEFAULT_SENSORS` for the env's id, else the
        encoders of the actuated joints and the model's MJCF sensors. Forms:

        ==============================  ==================================================
        ``qpos:<joint>[:<i>]``          joint position (rad or m; free joint 7, ball 4)
        ``qvel:<joint>[:<i>]``          joint velocity (rad/s or m/s; free 6, ball 3)
        ``xpos:<body>[:x|y|z]``         body origin in the world frame (m)
        ``xquat:<body>[:w|x|y|z]``      body orientation (unit quaternion)
        ``sensor:<name>`` / ``<name>``  an MJCF ``<sensor>`` (``<name>:<i>`` one component)
        ==============================  ==================================================

        A spec with several components gives one channel each (``xpos:torso:x``, ...). Body
        readouts and MJCF sensors of a sample are computed on a scratch copy of the state
        (``mj_kinematics`` or ``mj_forward``), so they describe the state reached by that
        sub-step and never touch the env's ``MjData``.

    Raises
    ------
    TypeError
        If the env is not a ``MujocoEnv`` or already has ``sensor_names``.
    ValueError
        If a spec is malformed or names nothing in the model (the message names the entry and
        lists the allowed forms).

    Example
    -------
    >>> import gymnasium as gym
    >>> from lfd_gym.wrappers import SensorTrace
    >>> env = SensorTrace(gym.make("Hopper-v5"), sensors=["qpos:thigh_joint", "xpos:torso:z"])
    >>> _, info = env.reset(seed=0)
    >>> env.unwrapped.sensor_names, info["sensor_trace"].shape, info["sensor_trace_len"]
    (('qpos:thigh_joint', 'xpos:torso:z'), (4, 2), 1)
    >>> info = env.step(env.action_space.sample())[-1]
    >>> info["sensor_trace"].shape, info["sensor_trace_len"], env.unwrapped.sensor_dt
    ((4, 2), 4, 0.002)
    """

    def __init__(self, env: gym.Env, sensors: Sequence[str] | None = None) -> None:
        import mujoco
        from gymnasium.envs.mujoco.mujoco_env import MujocoEnv

        gym.utils.RecordConstructorArgs.__init__(
            self, sensors=None if sensors is None else list(sensors)
        )
        super().__init__(env)
        base = env.unwrapped
        if not isinstance(base, MujocoEnv):
            raise TypeError(
                f"env must be a gymnasium.envs.mujoco.MujocoEnv, got {type(base).__name__}"
            )
        if hasattr(base, "sensor_names"):
            raise TypeError(
                f"env {type(base).__name__} already has sensor_names (an lfd-gym task or an env "
                "wrapped in SensorTrace twice); use it as it is"
            )
        if sensors is None:
            spec_id = env.spec.id if env.spec is not None else None
            specs: tuple[str, ...] = DEFAULT_SENSORS.get(spec_id, None) or _default_specs(base)
        elif isinstance(sensors, str) or not isinstance(sensors, Sequence) or not sensors:
            raise ValueError(
                f"sensors must be None or a non-empty list of specs, got {sensors!r}; allowed "
                f"forms: {_SPEC_FORMS}"
            )
        else:
            specs = tuple(sensors)
        model = base.model
        channels = [c for spec in specs for c in _parse_spec(model, spec)]
        names = [c[0] for c in channels]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ValueError(f"sensors: channel {dup[0]!r} is listed twice in {list(specs)}")
        self.sensors = specs
        self._gather = {
            src: (
                np.array([i for i, c in enumerate(channels) if c[1] == src]),
                np.array([c[2] for c in channels if c[1] == src]),
            )
            for src in dict.fromkeys(c[1] for c in channels)
        }
        self._needs = (
            "forward"
            if "sensordata" in self._gather
            else "kinematics"
            if {"xpos", "xquat"} & set(self._gather)
            else None
        )
        self._scratch = mujoco.MjData(model) if self._needs else None
        self._pending: list[np.ndarray] = []
        # The env's own sub-step, as a function of the env: a bound method would pickle by
        # name, and the name is about to be the instance attribute set here.
        own = base.__dict__.get("_step_mujoco_simulation")  # None: the class's method
        if own is not None and not isinstance(own, MethodType):
            raise TypeError(
                "SensorTrace: the env's _step_mujoco_simulation is already replaced by "
                f"{own!r}; wrap the env before patching it"
            )
        self._one_frame = None if own is None else own.__func__
        self._names = tuple(names)
        self._install(base)

    def _install(self, base: Any) -> None:
        """Put the contract on the env: the sub-step loop and its three attributes."""
        base._step_mujoco_simulation = self._step_each_frame  # instance attribute: this env
        base.sensor_names = self._names
        base.sensor_dt = float(base.model.opt.timestep)
        base.max_trace_samples = int(base.frame_skip)

    def __getstate__(self) -> dict[str, Any]:
        """The wrapper's state plus the env's simulation state (``MjModel``, ``MjData``, the
        generator, the spec): Gymnasium's MuJoCo envs pickle by their constructor arguments
        (``EzPickle``), so a copy of the env alone would be a fresh one, at its initial state
        and without the contract."""
        base = self.env.unwrapped
        base.np_random  # noqa: B018 (creates the generator if there is none yet)
        state = self.__dict__.copy()
        state["_env_state"] = {
            "model": base.model,
            "data": base.data,
            "np_random": base._np_random,
            "np_random_seed": base._np_random_seed,
            "spec": base.spec,
        }
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        saved = state.pop("_env_state")
        self.__dict__.update(state)
        base = self.env.unwrapped
        if base.data is not saved["data"]:  # rebuilt from its constructor arguments
            base.model, base.data = saved["model"], saved["data"]
            renderer = getattr(base, "mujoco_renderer", None)
            if renderer is not None:
                renderer.close()
                renderer.model, renderer.data = base.model, base.data
            base._np_random, base._np_random_seed = saved["np_random"], saved["np_random_seed"]
            base.spec = saved["spec"]
            self._install(base)

    def _step_each_frame(self, ctrl: Any, n_frames: int) -> None:
        """The env's ``_step_mujoco_simulation`` while wrapped: ``n_frames`` sub-steps of one
        frame each, sampled after each."""
        base = self.env.unwrapped
        one_frame = self._one_frame or type(base)._step_mujoco_simulation
        for _ in range(int(n_frames)):
            one_frame(base, ctrl, 1)
            self._pending.append(self._sample())

    def _sample(self) -> np.ndarray:
        """One row of every channel, of the current state of the env's ``MjData``."""
        import mujoco

        base = self.env.unwrapped
        model, data = base.model, base.data
        if self._needs == "forward":
            scratch = self._scratch
            mujoco.mj_copyData(scratch, model, data)
            mujoco.mj_forward(model, scratch)
        elif self._needs == "kinematics":
            scratch = self._scratch
            scratch.qpos[:] = data.qpos
            scratch.mocap_pos[:] = data.mocap_pos
            scratch.mocap_quat[:] = data.mocap_quat
            mujoco.mj_kinematics(model, scratch)
        row = np.empty(len(base.sensor_names))
        for src, (cols, idx) in self._gather.items():
            if src in ("qpos", "qvel"):
                row[cols] = getattr(data, src)[idx]
            else:
                row[cols] = getattr(self._scratch, src).ravel()[idx]
        return row

    def _trace(self) -> dict[str, Any]:
        """The info entries of the samples taken since the last call (padded, and their count)."""
        rows, self._pending = self._pending, []
        base = self.env.unwrapped
        n, k = len(base.sensor_names), len(rows)
        if k > base.max_trace_samples:
            raise ValueError(
                f"{type(base).__name__} stepped {k} frames in one step, more than its "
                f"frame_skip ({base.max_trace_samples} = max_trace_samples)"
            )
        trace = np.full((base.max_trace_samples, n), TRACE_PAD)
        if k:
            trace[:k] = rows
        return {"sensor_trace": trace, "sensor_trace_len": k}

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        self._pending = [self._sample()]
        return obs, {**info, **self._trace()}

    def step(self, action: Any) -> tuple[Any, Any, bool, bool, dict[str, Any]]:
        self._pending = []
        obs, reward, terminated, truncated, info = self.env.step(action)
        return obs, reward, terminated, truncated, {**info, **self._trace()}


def make_traced(env_id: str, sensors: Sequence[str] | None = None, **kwargs: Any) -> gym.Env:
    """``gym.make(env_id, **kwargs)``, wrapped in :class:`SensorTrace` unless it has the contract.

    Parameters
    ----------
    env_id : str
        An lfd-gym task (it records its own sensors: ``sensors`` must be None) or any registered
        Gymnasium id whose env is a ``MujocoEnv`` (``"Hopper-v5"``).
    sensors : sequence of str, optional
        :class:`SensorTrace`'s specs (default: :data:`DEFAULT_SENSORS` or the model's rule).
    **kwargs
        Passed to ``gym.make``.

    Raises
    ------
    ValueError
        If ``sensors`` is given for an env that records its own sensors.
    """
    env = gym.make(env_id, **kwargs)
    if hasattr(env.unwrapped, "sensor_names"):
        if sensors is not None:
            env.close()
            raise ValueError(
                f"sensors: {env_id} records its own sensors ({len(env.unwrapped.sensor_names)} "
                "channels); give sensors only for a Gymnasium MuJoCo id such as Hopper-v5"
            )
        return env
    return SensorTrace(env, sensors)
