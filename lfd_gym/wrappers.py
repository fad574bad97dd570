"""Sensor-trace wrappers: ``SensorTrace`` for any MuJoCo env, padding for vector envs.

``SensorTrace`` gives any Gymnasium ``MujocoEnv`` (Hopper-v5, Humanoid-v5, a user's own) the
sensor-trace contract of this project (``sensor_names``, ``sensor_dt``, ``info["sensor_trace"]``
with a sample per physics sub-step), so that the demonstration-based shapings, ``demos.collect``
and ``lfd-bench`` work on it; ``make_traced`` is ``gym.make`` plus that wrapper where needed.


``info["sensor_trace"]`` (the sensor-trace contract) has as many rows as the step recorded: 1
after ``reset``, the lead-in plus a step on the sit-up's first step, fewer when a physics blow-up
cut the step short. Gymnasium's ``SyncVectorEnv`` and ``AsyncVectorEnv`` stack every array-valued
info key into one array shaped by the first environment's value (they assume "all instances of
the np.array info are of the same shape"), so traces of different lengths in one vector step
either raise or, worse, are broadcast: a one-row reset trace is silently copied over all 80 rows
of a walk step's slot. ``PadSensorTrace`` makes every trace ``max_trace_samples`` rows long
(NaN padding) and records the true length, so that vector environments stack traces safely;
``unpad_traces`` gives the per-environment traces back.

Hand-written because it is the sensor-trace contract of this project; everything else is
Gymnasium's (and MuJoCo's ``mj_step``). Apply shaping wrappers (``reward_shaping``) inside
``PadSensorTrace``: they need the true trace.

Example
-------
>>> import gymnasium as gym
>>> import lfd_gym
>>> from lfd_gym.wrappers import PadSensorTrace, unpad_traces
>>> envs = gym.make_vec("lfd_gym/Walk-v0", 4)  # the registered vector entry point pads
>>> _, info = envs.reset(seed=0)
>>> [t.shape for t in unpad_traces(info)]
[(1, 7), (1, 7), (1, 7), (1, 7)]
>>> envs = gym.make_vec("lfd_gym/Walk-v0", 2, vectorization_mode="sync",
...                     wrappers=[PadSensorTrace])  # explicit mode: pad with the wrapper
>>> [t.shape for t in unpad_traces(envs.reset(seed=0)[1])]
[(1, 7), (1, 7)]
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np

__all__ = ["DEFAULT_SENSORS", "PadSensorTrace", "SensorTrace", "make_traced", "unpad_traces"]


class PadSensorTrace(gym.Wrapper):
    """Pad ``info["sensor_trace"]`` to a fixed number of rows; add ``info["sensor_trace_len"]``.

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
    Rows past ``info["sensor_trace_len"]`` are NaN. The observation, reward and every other
    info key pass through unchanged.
    """

    def __init__(self, env: gym.Env, max_samples: int | None = None) -> None:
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
        trace = np.asarray(info["sensor_trace"], dtype=np.float64)
        k = trace.shape[0]
        if k > self.max_samples:
            raise ValueError(
                f"sensor_trace has {k} rows, more than max_samples={self.max_samples}; "
                "pass a larger max_samples to PadSensorTrace"
            )
        padded = np.full((self.max_samples, self._n_channels), np.nan)
        padded[:k] = trace
        return {**info, "sensor_trace": padded, "sensor_trace_len": k}

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        return obs, self._pad(info)

    def step(self, action: Any) -> tuple[Any, Any, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        return obs, reward, terminated, truncated, self._pad(info)


def unpad_traces(info: dict[str, Any]) -> list[np.ndarray]:
    """Per-environment sensor traces of a vector env's (or one ``PadSensorTrace``'s) info.

    Parameters
    ----------
    info : dict
        The info of a vector step or reset whose environments are wrapped in
        ``PadSensorTrace`` (``sensor_trace`` shape ``(n_envs, max_samples, C)``), or of one
        wrapped environment (shape ``(max_samples, C)``).

    Returns
    -------
    traces : list of arrays
        ``trace[:sensor_trace_len]`` for each environment (one element for a single env).
    """
    if "sensor_trace_len" not in info:
        raise KeyError("info has no 'sensor_trace_len': wrap each env in PadSensorTrace")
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
    channel), ``sensor_dt`` (the model's timestep, s) and ``max_trace_samples`` (the frame skip,
    for ``PadSensorTrace``); ``info["sensor_trace"]`` of a step has shape
    ``(frame_skip, n_channels)``, of ``reset`` ``(1, n_channels)``.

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
    >>> env.unwrapped.sensor_names, info["sensor_trace"].shape
    (('qpos:thigh_joint', 'xpos:torso:z'), (1, 2))
    >>> info = env.step(env.action_space.sample())[-1]
    >>> info["sensor_trace"].shape, env.unwrapped.sensor_dt
    ((4, 2), 0.002)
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
        one_frame = base._step_mujoco_simulation  # the env's own (bound) sub-step

        def step_each_frame(ctrl: Any, n_frames: int) -> None:
            for _ in range(int(n_frames)):
                one_frame(ctrl, 1)
                self._pending.append(self._sample())

        base._step_mujoco_simulation = step_each_frame  # instance attribute: this env only
        base.sensor_names = tuple(names)
        base.sensor_dt = float(model.opt.timestep)
        base.max_trace_samples = int(base.frame_skip)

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

    def _trace(self) -> np.ndarray:
        rows, self._pending = self._pending, []
        n = len(self.env.unwrapped.sensor_names)
        return np.array(rows, dtype=np.float64).reshape(len(rows), n)

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        self._pending = [self._sample()]
        return obs, {**info, "sensor_trace": self._trace()}

    def step(self, action: Any) -> tuple[Any, Any, bool, bool, dict[str, Any]]:
        self._pending = []
        obs, reward, terminated, truncated, info = self.env.step(action)
        return obs, reward, terminated, truncated, {**info, "sensor_trace": self._trace()}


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
