"""Shared base of the child-humanoid tasks (sit-up, walk).

The robot is our own MJCF model (``lfd_gym/assets/child_humanoid_*.xml``): a child-sized humanoid
about 1.04 m tall and 21.6 kg with the iCub-like joint set used by the phase-transfer-sequence
paper (torso pitch/roll/yaw, neck, shoulder pitch/roll/yaw, elbow, hip pitch/roll/yaw, knee, ankle
pitch/roll), one torque-limited position actuator per hinge and internal sensors only (joint
encoders, six-axis force-torque at the four limb roots, a head IMU).

This module holds what every humanoid task shares and nothing task-specific:

* the constructor: argument checks, the observation space, the sample clock, the servo and
  home-posture hooks (a task module sets class attributes and overrides a few small hooks, see
  ``ChildHumanoidEnv``; its registered classes keep their own typed kwargs and manual);
* the episode skeleton: reset to the home posture (the teacher drawn when supported), the
  lead-in before the first action, the observation (proprioception, head IMU, task extras,
  task time);
* the physics loop, which steps MuJoCo ``substeps`` times per sensor sample and records the
  task's sensor channels every ``sensor_dt`` seconds (the sensor-trace contract of lfd-gym:
  ``sensor_names``, ``sensor_dt`` and ``info["sensor_trace"]``, shape
  ``(max_trace_samples, len(sensor_names))`` at every reset and step, its first
  ``info["sensor_trace_len"]`` rows the samples recorded and the rest 0.0,
  ``lfd_gym.wrappers.TRACE_PAD``);
* the keyframe trajectory generator (minimum-jerk interpolation of joint targets, as the iCub's
  position controller moves a joint to a commanded angle);
* named physics readouts (``head_euler()``, ``head_height()``, ``joint_angles()``);
* detection of physics blow-ups, which end an episode with ``truncated=True`` and
  ``info["physics_error"]`` instead of raising or returning NaN.

The recording loop is hand-written (it is this project's own contract) and kept to a few vector
operations per sample so that an environment runs at >= 90 % of raw ``mj_step`` throughput
(``benchmarks/env_step.py``). For the same reason the per-step and per-reset bookkeeping avoids
numpy's slow paths on tiny arrays: ``take`` instead of fancy indexing, Python scalars for
bounds and warning counters, cached views of the ``MjData`` arrays, reused sample buffers and one
``mj_resetData`` per reset (``MujocoEnv.reset`` would add a second one). The views come from one
hook, ``_mj_views``, so that ``lfd_gym.envs.physics.ExactCopy`` rebuilds them on a pickled or
deep-copied env's own ``MjData``: copies continue exactly as the original would.
"""

from __future__ import annotations

import math
import operator
import os
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol

import mujoco
import numpy as np
from gymnasium import Env, spaces
from gymnasium.envs.mujoco import MujocoEnv
from gymnasium.spaces import Space

from lfd_gym.envs.physics import WARNING_SLICE, ExactCopy, instability_error
from lfd_gym.envs.sampling import pad_trace, sample_clock

ASSET_DIR = os.path.join(os.path.dirname(os.path.dirname(__file__)), "assets")

#: All actuated hinges of the child humanoid, in actuator order.
JOINT_NAMES: tuple[str, ...] = (
    "torso_pitch", "torso_roll", "torso_yaw",
    "neck_pitch", "neck_roll", "neck_yaw",
    "l_shoulder_pitch", "l_shoulder_roll", "l_shoulder_yaw", "l_elbow",
    "r_shoulder_pitch", "r_shoulder_roll", "r_shoulder_yaw", "r_elbow",
    "l_hip_pitch", "l_hip_roll", "l_hip_yaw", "l_knee", "l_ankle_pitch", "l_ankle_roll",
    "r_hip_pitch", "r_hip_roll", "r_hip_yaw", "r_knee", "r_ankle_pitch", "r_ankle_roll",
)  # fmt: skip


def check_flag(name: str, value: object) -> bool:
    """``value`` as a bool; ``TypeError`` naming ``name`` unless it is one (no truthy ints)."""
    if not isinstance(value, bool | np.bool_):
        raise TypeError(f"{name} must be a bool, got {value!r}")
    return bool(value)


def check_nonnegative(name: str, value: float) -> float:
    """``value`` as a float; ``ValueError`` naming ``name`` unless it is finite and >= 0."""
    if not (np.isfinite(value) and value >= 0.0):
        raise ValueError(f"{name} must be a finite number >= 0, got {value}")
    return float(value)


def check_seconds(name: str, value: float) -> float:
    """``value`` as a float; ``ValueError`` naming ``name`` unless it is finite and > 0."""
    if not (np.isfinite(value) and value > 0.0):
        raise ValueError(f"{name} must be a positive number of seconds, got {value}")
    return float(value)


def keyframe_targets(angles_deg: dict[str, float]) -> np.ndarray:
    """Joint-target vector (rad, actuator order) from a ``{joint: degrees}`` keyframe.

    Joints not named are 0. ``"l_/r_"``-less names such as ``"hip_pitch"`` set both sides.

    Parameters
    ----------
    angles_deg : dict
        Joint name (or side-less name) to angle in degrees.

    Returns
    -------
    targets : array, shape (26,)
    """
    out = np.zeros(len(JOINT_NAMES))
    for name, value in angles_deg.items():
        names = [name] if name in JOINT_NAMES else [f"l_{name}", f"r_{name}"]
        for n in names:
            if n not in JOINT_NAMES:
                raise ValueError(f"keyframe joint {name!r} is not one of {JOINT_NAMES}")
            out[JOINT_NAMES.index(n)] = np.radians(value)
    return out


def _range_view(array: np.ndarray, index: np.ndarray, what: str) -> np.ndarray:
    """``array[index]`` as a live view; ``RuntimeError`` unless ``index`` is a contiguous range."""
    start = int(index[0])
    if index.tolist() != list(range(start, start + len(index))):
        raise RuntimeError(f"the scene must store {what} contiguously, got addresses {index}")
    return array[start : start + len(index)]


def min_jerk(tau: float) -> float:
    """Minimum-jerk progress s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 for tau in [0, 1]."""
    tau = min(max(tau, 0.0), 1.0)
    return tau**3 * (10.0 + tau * (-15.0 + 6.0 * tau))


class Teacher(Protocol):
    """What a humanoid task needs of its teacher (``lfd_gym.teachers``)."""

    onset: float

    @classmethod
    def sample(cls, rng: np.random.Generator) -> Teacher: ...

    def begin(self, model: mujoco.MjModel, data: mujoco.MjData) -> None: ...

    def __call__(self, model: mujoco.MjModel, data: mujoco.MjData) -> None: ...

    def params(self) -> dict[str, Any]: ...


@dataclass(frozen=True)
class SensorChannel:
    """One channel of a task's sensor trace.

    Attributes
    ----------
    name : str
        Channel name exposed in ``env.unwrapped.sensor_names``.
    sensor : str
        Name of the MuJoCo sensor it is read from (``"head_quat"`` for the inertial pitch).
    component : int
        Component of that sensor (0 = x, 1 = y, 2 = z); -1 for the inertial pitch derived from
        the quaternion.
    """

    name: str
    sensor: str
    component: int


class ChildHumanoidEnv(ExactCopy, MujocoEnv):
    """Base class of the child-humanoid tasks; see the task classes for the manuals.

    A task sets the class attributes ``_SCENE`` (the MJCF file in ``assets/``), ``_CHANNELS``
    (the sensor trace), ``_TEACHER`` (the supported condition's teacher class), ``end_time`` and
    optionally ``_MONITORED``, ``_OBS_EXTRA``, ``lead_in``, ``pts_config``; it overrides the
    hooks it needs (``_home_posture``, ``_configure_servos``, ``_init_task``, ``_reset_task``,
    ``_task_obs``, ``_physics_hook``) and implements ``step`` (usually ``_advance`` then the
    reward terms). The constructor checks the arguments every humanoid task shares
    (``supported``, ``teacher``, ``reset_noise_scale``, ``control_dt`` through the sample clock);
    a registered class passes them on from its own typed kwargs.

    The observation is ``Box(-inf, inf, (60 + _OBS_EXTRA,), float64)``: 26 encoder angles (rad,
    ``JOINT_NAMES`` order), 26 joint velocities (rad/s), head IMU quaternion (w, x, y, z), head
    gyro (rad/s), the task's ``_task_obs()`` entries and ``task_time() / end_time``.
    """

    metadata = {"render_modes": ["human", "rgb_array", "depth_array"]}  # noqa: RUF012
    _SCENE: str = ""
    _CHANNELS: tuple[SensorChannel, ...] = ()
    #: The task's teacher class (supported condition), or None.
    _TEACHER: type[Teacher] | None = None
    #: MuJoCo sensors recorded at every sample besides the trace (``monitored()``); the head
    #: IMU quaternion always is.
    _MONITORED: tuple[str, ...] = ()
    #: Number of observation entries ``_task_obs()`` adds before the task time.
    _OBS_EXTRA: int = 0
    #: Table I's RSST windows (w, n) and labels of the sensor channels.
    pts_config: tuple[tuple[int, int, str], ...] = ()
    #: seconds between two recorded sensor samples (the paper's 0.005 s)
    sensor_dt: float = 0.005
    #: s of physics before the first action takes effect, recorded in the first step's trace
    lead_in: float = 0.0
    #: s, the task's episode length after the lead-in (the observation's time scale)
    end_time: float = 1.0
    _lead_in_pending: bool = False

    def __init__(
        self,
        *,
        control_dt: float,
        supported: bool,
        teacher: Teacher | None,
        reset_noise_scale: float,
        render_mode: str | None,
        width: int,
        height: int,
        camera_name: str = "side",
    ) -> None:
        self.supported = check_flag("supported", supported)
        kind = self._TEACHER
        if teacher is not None and (kind is None or not isinstance(teacher, kind)):
            expected = "no teacher" if kind is None else f"a {kind.__name__}"
            raise TypeError(f"teacher must be {expected} or None, got {type(teacher).__name__}")
        self.reset_noise_scale = check_nonnegative("reset_noise_scale", reset_noise_scale)
        self._fixed_teacher = teacher
        #: The teacher of the current episode (supported condition only), else None.
        self.teacher: Teacher | None = None
        model_path = os.path.join(ASSET_DIR, self._SCENE)
        obs_dim = 2 * len(JOINT_NAMES) + 4 + 3 + self._OBS_EXTRA + 1
        # frame_skip is set properly once the model's timestep is known (below).
        super().__init__(
            model_path,
            frame_skip=1,
            observation_space=spaces.Box(-np.inf, np.inf, shape=(obs_dim,), dtype=np.float64),
            render_mode=render_mode,
            width=width,
            height=height,
            camera_name=camera_name,
        )
        self._substeps, self._samples_per_step = sample_clock(
            float(self.model.opt.timestep), self.sensor_dt, control_dt
        )
        self.frame_skip = self._substeps * self._samples_per_step
        #: The most rows one step's ``info["sensor_trace"]`` can have (the lead-in included).
        self.max_trace_samples = self._samples_per_step + round(self.lead_in / self.sensor_dt)
        self.metadata = {**self.metadata, "render_fps": round(1.0 / self.dt)}

        m = self.model
        self._qpos_adr = np.array([m.jnt_qposadr[m.joint(j).id] for j in JOINT_NAMES])
        self._qvel_adr = np.array([m.jnt_dofadr[m.joint(j).id] for j in JOINT_NAMES])
        self.joint_low = m.jnt_range[[m.joint(j).id for j in JOINT_NAMES], 0].copy()
        self.joint_high = m.jnt_range[[m.joint(j).id for j in JOINT_NAMES], 1].copy()
        self._head_quat_adr = self._sensor_slice("head_quat")
        self._head_gyro_adr = self._sensor_slice("head_gyro")
        self._head_id = m.body("head").id
        # Sensor-trace extraction: which sensordata entries, and which need the pitch formula.
        cols: list[int] = []
        self._pitch_channels: list[int] = []
        for i, ch in enumerate(self._CHANNELS):
            adr = self._sensor_slice(ch.sensor)
            if ch.component < 0:
                self._pitch_channels.append(i)
                cols.append(adr.start)  # placeholder, overwritten from the quaternion
            else:
                cols.append(adr.start + ch.component)
        self._trace_cols = np.array(cols, dtype=np.intp)
        self._pitch_idx = np.array(self._pitch_channels, dtype=np.intp)
        self._quat_cols = np.arange(self._head_quat_adr.start, self._head_quat_adr.stop)
        # Monitored sensors: recorded at every sample next to the trace, not part of it.
        monitored = ("head_quat", *(n for n in self._MONITORED if n != "head_quat"))
        self._monitor_cols: dict[str, np.ndarray] = {}
        self._monitor_parts: list[tuple[str, slice]] = []  # columns of each in _monitor_all
        for name in monitored:
            sl = self._sensor_slice(name)
            start = sum(len(c) for c in self._monitor_cols.values())
            self._monitor_parts.append((name, slice(start, start + sl.stop - sl.start)))
            self._monitor_cols[name] = np.arange(sl.start, sl.stop)
        self._monitor_all = np.concatenate(list(self._monitor_cols.values()))
        self._monitor_index = dict(self._monitor_parts)
        self._no_monitor_rows = np.zeros((0, self._monitor_all.size))
        self._monitor_rows = self._no_monitor_rows  # (k, all monitored columns) of the last step
        # head quaternion (4) then head gyro (3), as one index (the observation's IMU part)
        self._obs_sensors = np.r_[
            self._quat_cols, np.arange(self._head_gyro_adr.start, self._head_gyro_adr.stop)
        ]
        self._bind_views()  # _qpos, _sensordata, ...: views of self.data (see _mj_views)
        self._obs_time = np.zeros(1)  # task_time() / end_time, written by _get_obs
        self._sample_buffers: dict[int, np.ndarray] = {}
        self._action_bounds: tuple[Space, list[float], list[float]] | None = None
        self._ctrl_ref = np.zeros(m.nu)
        self._move_from = np.zeros(m.nu)
        self._move_to = np.zeros(m.nu)
        self._move_t0 = 0.0
        self._move_duration = 0.0
        #: Joint targets (rad, actuator order) of the task's home posture.
        self._home_targets = np.array(self._home_posture(), dtype=np.float64)
        self._configure_servos()
        self._init_task()

    def _mj_views(self) -> dict[str, Any]:
        """Views of the MjData arrays the per-step code reads and writes (MuJoCo never
        reallocates them; ``ExactCopy`` rebuilds them on a copy's ``MjData``), and the
        instability counters since the last reset (``mj_resetData`` zeroes them)."""
        d = self.data
        return {
            "_qpos": d.qpos,
            "_qvel": d.qvel,
            "_sensordata": d.sensordata,
            "_xpos": d.xpos,
            "_xquat": d.xquat,
            "_ctrl": d.ctrl,
            "_head_xpos": d.xpos[self._head_id],
            # The observation's state part as three views (one concatenate per step, no
            # gathers): the scenes list the hinges in JOINT_NAMES order and the head gyro after
            # the quaternion.
            "_obs_state": (
                _range_view(d.qpos, self._qpos_adr, "the hinges' qpos"),
                _range_view(d.qvel, self._qvel_adr, "the hinges' qvel"),
                _range_view(d.sensordata, self._obs_sensors, "head_quat and head_gyro"),
            ),
            "_warnings": d.warning.number[WARNING_SLICE],
        }

    # ------------------------------------------------------------------ task hooks
    def _home_posture(self) -> np.ndarray:
        """Joint targets (rad, actuator order) of the home posture (``self.supported`` is set)."""
        return np.zeros(self.model.nu)

    def _configure_servos(self) -> None:
        """Change servo gains of the loaded model (``_set_servo_stiffness``, ``_free_servo``)."""

    def _init_task(self) -> None:
        """Task state and readout addresses, at the end of the constructor."""

    def _reset_task(self) -> None:
        """Task state at a reset, after the robot is at home (the teacher drawn)."""

    def _task_obs(self) -> tuple[np.ndarray, ...]:
        """The task's observation entries (``_OBS_EXTRA`` numbers in all)."""
        return ()

    def _physics_hook(self) -> Callable[[float], None] | None:
        """Per-sample callback of ``_simulate`` (default: the teacher's forces when supported)."""
        if self.teacher is None:
            return None
        teacher, m, d = self.teacher, self.model, self.data
        return lambda t: teacher(m, d)

    # ------------------------------------------------------------------ servos
    def _set_servo_stiffness(self, joint: str, kp: float) -> None:
        """Set the position servo of ``joint`` to stiffness ``kp`` (N m / rad), the damping
        scaled by sqrt(kp / old kp) so that its damping ratio is kept."""
        m = self.model
        a = m.actuator(joint).id
        old = m.actuator_gainprm[a, 0]
        m.actuator_gainprm[a, 0] = kp
        m.actuator_biasprm[a, 1] = -kp
        m.actuator_biasprm[a, 2] *= np.sqrt(kp / old)

    def _free_servo(self, joint: str) -> None:
        """Switch the position servo of ``joint`` off (no stiffness, no damping)."""
        m = self.model
        a = m.actuator(joint).id
        m.actuator_gainprm[a, 0] = 0.0
        m.actuator_biasprm[a, 1:3] = 0.0

    # ------------------------------------------------------------------ contract
    @property
    def sensor_names(self) -> tuple[str, ...]:
        """Names of the sensor-trace channels (the task's Table I rows)."""
        return tuple(ch.name for ch in self._CHANNELS)

    def task_time(self) -> float:
        """Seconds since the end of the lead-in (the paper's t; negative during the lead-in)."""
        return float(self.data.time) - self.lead_in

    # ------------------------------------------------------------------ readouts
    def _sensor_slice(self, name: str) -> slice:
        s = self.model.sensor(name)
        return slice(int(s.adr[0]), int(s.adr[0] + s.dim[0]))

    def joint_angles(self) -> np.ndarray:
        """Encoder angles of all 26 hinges (rad, ``JOINT_NAMES`` order)."""
        return self.data.qpos[self._qpos_adr].copy()

    def joint_velocities(self) -> np.ndarray:
        """Angular velocities of all 26 hinges (rad/s, ``JOINT_NAMES`` order)."""
        return self.data.qvel[self._qvel_adr].copy()

    def joint_angle(self, name: str) -> float:
        """Encoder angle of one hinge (rad)."""
        return float(self.data.qpos[self._qpos_adr[JOINT_NAMES.index(name)]])

    def head_quat(self) -> np.ndarray:
        """Head IMU orientation quaternion (w, x, y, z) in the world frame."""
        return self.data.sensordata[self._head_quat_adr].copy()

    def head_gyro(self) -> np.ndarray:
        """Head IMU angular velocity (rad/s) in the head frame."""
        return self.data.sensordata[self._head_gyro_adr].copy()

    def head_euler(self) -> np.ndarray:
        """Head roll, pitch, yaw (rad, intrinsic z-y-x) from the IMU quaternion.

        Pitch is 0 when the face looks at the horizon, -pi/2 lying supine, > 0 leaning forward.
        """
        w, x, y, z = self.data.xquat[self._head_id].tolist()
        roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
        pitch = math.asin(min(1.0, max(-1.0, 2.0 * (w * y - x * z))))
        yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
        return np.array([roll, pitch, yaw])

    def _head_roll_pitch(self) -> tuple[float, float]:
        """Head roll and pitch (rad), the first two of ``head_euler()``, as floats."""
        w, x, y, z = self._xquat[self._head_id].tolist()
        roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
        pitch = math.asin(min(1.0, max(-1.0, 2.0 * (w * y - x * z))))
        return roll, pitch

    def head_pitch(self) -> float:
        """Head inertial pitch (rad), the second of ``head_euler()``."""
        w, x, y, z = self._xquat[self._head_id].tolist()
        return math.asin(min(1.0, max(-1.0, 2.0 * (w * y - x * z))))

    def head_position(self) -> np.ndarray:
        """World position of the head body (m)."""
        return self.data.xpos[self._head_id].copy()

    def head_height(self) -> float:
        """Height of the head body above the floor (m)."""
        return float(self._xpos[self._head_id, 2])

    # ------------------------------------------------------------------ physics loop
    def _start_move(self, target: np.ndarray, duration: float) -> None:
        """Move the joint targets to ``target`` along a minimum-jerk profile of ``duration`` s."""
        self._move_from = self._ctrl_ref.copy()
        self._move_to = np.asarray(target, dtype=np.float64)
        self._move_t0 = float(self.data.time)
        self._move_duration = float(duration)

    def _set_targets(self, target: np.ndarray) -> None:
        """Set joint targets immediately (no interpolation)."""
        self._ctrl_ref = np.asarray(target, dtype=np.float64).copy()
        self._move_from = self._ctrl_ref
        self._move_to = self._ctrl_ref
        self._move_duration = 0.0
        self._ctrl[:] = self._ctrl_ref

    def _simulate(
        self, n_samples: int, external: Callable[[float], None] | None = None
    ) -> tuple[np.ndarray, str | None]:
        """Advance ``n_samples`` sensor periods; return the recorded trace and any physics error.

        ``external(t)`` (the teacher) is called before each sample to set applied forces.
        On a physics blow-up the trace holds the samples before it and the error names the
        MuJoCo warning.
        """
        m, d = self.model, self.data
        raw = self._sample_buffers.get(n_samples)
        if raw is None:  # one buffer per step length, reused (the results are copies)
            raw = self._sample_buffers[n_samples] = np.empty((n_samples, m.nsensordata))
        times: list[float] = []  # the clock after each sample (a list: cheaper than numpy here)
        record_time = times.append
        ctrl = self._ctrl_schedule(n_samples)
        t_start = d.time
        step, substeps, sensordata, d_ctrl = mujoco.mj_step, self._substeps, d.sensordata, d.ctrl
        if ctrl is None and external is None:  # the common case, kept free of branches
            for i in range(n_samples):
                step(m, d, substeps)
                raw[i] = sensordata
                record_time(d.time)
        else:
            for i in range(n_samples):
                if ctrl is not None:
                    d_ctrl[:] = ctrl[i]
                if external is not None:
                    external(d.time)
                step(m, d, substeps)
                raw[i] = sensordata
                record_time(d.time)
        # MuJoCo resets the state (time included) when it meets a bad qpos/qvel/qacc, so the
        # samples from a blow-up on are those whose clock fell behind; checking the warning
        # counters once per step keeps the per-sample loop lean.
        error = self._physics_error() if any(self._warnings.tolist()) else None
        if error is not None:
            expected = t_start + self.sensor_dt * np.arange(1, n_samples + 1)
            behind = np.flatnonzero(np.array(times) < expected - 0.5 * self.sensor_dt)
            n_samples = int(behind[0]) if behind.size else n_samples
            raw = raw[:n_samples]
        if ctrl is not None and n_samples:
            self._ctrl_ref = ctrl[n_samples - 1].copy()
        rows = self._monitor_rows = raw.take(self._monitor_all, axis=1)
        return self._channels_from_raw(raw.take(self._trace_cols, axis=1), rows), error

    def _clear_monitor(self) -> None:
        self._monitor_rows = self._no_monitor_rows

    def monitored(self, name: str) -> np.ndarray:
        """Per-sample values of a monitored sensor over the last step, shape (k, sensor dim).

        ``name`` is ``"head_quat"`` or one of the task's ``_MONITORED`` sensors; the rows are
        the samples of the last step's ``info["sensor_trace"]``, its ``sensor_trace_len`` valid
        rows (none after a reset).
        """
        part = self._monitor_index.get(name)
        if part is None:
            raise KeyError(f"{name!r} is not monitored; monitored: {tuple(self._monitor_index)}")
        return self._monitor_rows[:, part]

    def _ctrl_schedule(self, n_samples: int) -> np.ndarray | None:
        """Joint targets for each of the next ``n_samples`` periods (None: unchanged)."""
        if self._move_duration <= 0.0:
            return None
        t = self.data.time + self.sensor_dt * np.arange(n_samples)
        tau = np.clip((t - self._move_t0) / self._move_duration, 0.0, 1.0)
        s = tau**3 * (10.0 + tau * (-15.0 + 6.0 * tau))
        if tau[0] >= 1.0:
            self._move_duration = 0.0
        return self._move_from + s[:, None] * (self._move_to - self._move_from)

    def _channels_from_raw(self, raw: np.ndarray, quats: np.ndarray) -> np.ndarray:
        """Trace channels from raw sensor rows; the inertial pitch from the IMU quaternions
        (``quats[:, :4]``, w x y z)."""
        if self._pitch_idx.size and raw.shape[0]:
            w, x, y, z = quats[:, :4].T
            sin_pitch = 2.0 * (w * y - x * z)
            # np.clip's value, without its Python-level dispatch (the inputs are finite)
            np.minimum(np.maximum(sin_pitch, -1.0, out=sin_pitch), 1.0, out=sin_pitch)
            pitch = np.arcsin(sin_pitch, out=sin_pitch)
            if self._pitch_idx.size == 1:
                raw[:, self._pitch_channels[0]] = pitch
            else:
                raw[:, self._pitch_idx] = pitch[:, None]
        return raw

    def _current_sample(self) -> np.ndarray:
        """One sensor sample of the current state, shape (1, n_channels).

        Reads ``data.sensordata`` as it is: the state must be forwarded (``_reset_physics``
        ends with ``mj_forward``; ``mj_step`` leaves the sensors of its state).
        """
        raw = self._sensordata.take(self._trace_cols)[None, :]
        if not self._pitch_idx.size:
            return raw
        return self._channels_from_raw(raw, self._sensordata.take(self._quat_cols)[None, :])

    def _physics_error(self) -> str | None:
        """Name the MuJoCo instability warning raised since the last reset, if any."""
        return instability_error(self._warnings, self.data.time)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """``MujocoEnv.reset`` without its ``mj_resetData``: ``reset_model`` resets the data."""
        Env.reset(self, seed=seed)  # seeds np_random
        obs = self.reset_model()
        info = self._get_reset_info()
        if self.render_mode == "human":
            self.render()
        return obs, info

    def _reset_physics(self, qpos: np.ndarray, qvel: np.ndarray, ctrl: np.ndarray) -> None:
        mujoco.mj_resetData(self.model, self.data)
        self._qpos[:] = qpos
        self._qvel[:] = qvel
        self._set_targets(ctrl)
        mujoco.mj_forward(self.model, self.data)

    def _reset_to_home(self) -> None:
        """Start an episode at the home posture; draw this episode's teacher when supported.

        Every joint starts at ``_home_targets`` + U(-``reset_noise_scale``, +) rad (clipped into
        its range), at rest, with the home posture as the servo targets. In the supported
        condition the teacher is the fixed one given at construction, or one drawn with
        ``Teacher.sample(np_random)``, and takes hold of the robot.
        """
        noise = self.np_random.uniform(
            -self.reset_noise_scale, self.reset_noise_scale, size=len(JOINT_NAMES)
        )
        qpos = self.init_qpos.copy()
        # np.clip's value, without its Python-level dispatch (the bounds are finite)
        home = np.add(self._home_targets, noise, out=noise)
        np.maximum(home, self.joint_low, out=home)
        qpos[self._qpos_adr] = np.minimum(home, self.joint_high, out=home)
        self._reset_physics(qpos, self.init_qvel, self._home_targets)
        self._clear_monitor()
        self.teacher = None
        if self.supported and self._TEACHER is not None:
            self.teacher = self._fixed_teacher or self._TEACHER.sample(self.np_random)
            self.teacher.begin(self.model, self.data)

    def _advance(self, command: Callable[[], None]) -> tuple[np.ndarray, str | None]:
        """One env step: run ``command`` (it sets the joint targets), then simulate the step.

        The first step of an episode starts with the lead-in: ``lead_in`` seconds at the
        current targets before ``command`` runs (the sit-up paper records the sensors from
        0.1 s before the motion starts, and RSST needs past windows before the first change).
        """
        hook = self._physics_hook()
        head = None
        if self._lead_in_pending:
            self._lead_in_pending = False
            head, error = self._simulate(round(self.lead_in / self.sensor_dt), hook)
            if error is not None:
                return head, error
        command()
        trace, error = self._simulate(self._samples_per_step, hook)
        return (trace if head is None else np.concatenate([head, trace])), error

    def _get_obs(self) -> np.ndarray:
        self._obs_time[0] = (self.data.time - self.lead_in) / self.end_time  # task_time() scaled
        return np.concatenate((*self._obs_state, *self._task_obs(), self._obs_time))

    def reset_model(self) -> np.ndarray:
        self._reset_to_home()
        self._lead_in_pending = self.lead_in > 0.0
        self._reset_task()
        return self._get_obs()

    def _get_reset_info(self) -> dict[str, Any]:
        info: dict[str, Any] = {
            "sensor_trace": pad_trace(self._current_sample(), self.max_trace_samples),
            "sensor_trace_len": 1,
            "is_success": False,
            **self._progress_item(),
        }
        if self.teacher is not None:
            info["teacher"] = self.teacher.params()
        return info

    def _step_info(self, trace: np.ndarray, error: str | None, **items: Any) -> dict[str, Any]:
        """The info dict of a step (``sensor_trace``, padded, and ``sensor_trace_len`` first,
        ``physics_error`` when there was one); renders the frame in ``render_mode="human"``."""
        info: dict[str, Any] = {
            "sensor_trace": pad_trace(trace, self.max_trace_samples),
            "sensor_trace_len": len(trace),
            **items,
            **self._progress_item(),
        }
        if error is not None:
            info["physics_error"] = error
        if self.render_mode == "human":
            self.render()
        return info

    def task_progress(self) -> float:
        """Graded progress towards the success test, in [0, 1] (:mod:`lfd_gym.envs.task_progress`;
        each task defines it)."""
        raise NotImplementedError(f"{type(self).__name__} defines no task progress")

    def _progress_item(self) -> dict[str, float]:
        """``{"task_progress": ...}`` for the infos, or nothing for a task (a subclass of one's
        own) that defines no progress."""
        if type(self).task_progress is ChildHumanoidEnv.task_progress:
            return {}
        return {"task_progress": self.task_progress()}

    # ------------------------------------------------------------------ input checks
    def _check_action(self, action: object) -> np.ndarray:
        """Return ``action`` as an array; raise ``ValueError`` naming the space unless it is in it.

        Integer actions for ``Discrete`` spaces (a float such as 1.0 is refused rather than
        truncated); finite numbers of the right shape within the bounds for ``Box`` spaces
        (NaN fails the bound test). Nothing is clipped.
        """
        space = self.action_space
        arr = np.asarray(action)
        if isinstance(space, spaces.Box):
            if arr.shape == space.shape and arr.dtype.kind in "iuf":
                bounds = self._action_bounds
                if bounds is None or bounds[0] is not space:
                    low, high = space.low.ravel().tolist(), space.high.ravel().tolist()
                    bounds = self._action_bounds = (space, low, high)
                # Python floats: an exact comparison, cheaper than numpy on a dozen numbers;
                # NaN fails it.
                values = arr.ravel().tolist()
                if all(map(operator.le, bounds[1], values)) and all(
                    map(operator.le, values, bounds[2])
                ):
                    return arr
        elif arr.dtype.kind in "iu" and arr.shape == () and space.contains(arr):
            return arr
        if arr.shape != space.shape:
            raise ValueError(f"action of shape {arr.shape} does not match the action space {space}")
        raise ValueError(f"action {action!r} is not an element of the action space {space}")


class JointTargetControl:
    """Continuous joint-target actions of the ``*Joint-v0`` humanoid ids (for deep RL).

    Mixed into a ``ChildHumanoidEnv`` task: ``Box(-1, 1, (len(controlled_joints),), float32)``,
    where -1 and +1 are the lower and upper limits of each joint's MJCF range; the joints not
    controlled keep their current targets. ``_init_joint_control`` checks the shared kwargs.
    """

    controlled_joints: tuple[str, ...]
    reward_type: str
    _home_targets: np.ndarray
    joint_low: np.ndarray
    joint_high: np.ndarray
    _ctrl_ref: np.ndarray
    _move_from: np.ndarray
    _move_to: np.ndarray
    _move_duration: float
    _ctrl: np.ndarray

    def _init_joint_control(
        self, controlled_joints: tuple[str, ...], reward_type: str, **weights: float
    ) -> None:
        """Check and store ``controlled_joints``, ``reward_type`` and the reward weights.

        Each weight becomes an attribute of the same name; all must be finite and >= 0.
        """
        joints = tuple(controlled_joints)
        unknown = [j for j in joints if j not in JOINT_NAMES]
        if unknown or not joints or len(set(joints)) < len(joints):
            raise ValueError(
                f"controlled_joints must be distinct names from {JOINT_NAMES}, got {joints!r}"
            )
        if reward_type not in ("dense", "sparse"):
            raise ValueError(f"reward_type must be 'dense' or 'sparse', got {reward_type!r}")
        for name, value in weights.items():
            setattr(self, name, check_nonnegative(name, value))
        self.controlled_joints = joints
        self.reward_type = reward_type
        self._act_idx = np.array([JOINT_NAMES.index(j) for j in joints])
        self._act_mid = 0.5 * (self.joint_low + self.joint_high)[self._act_idx]
        self._act_half = 0.5 * (self.joint_high - self.joint_low)[self._act_idx]
        self.action_space = spaces.Box(-1.0, 1.0, shape=(len(joints),), dtype=np.float32)
        home = self._home_targets[self._act_idx]
        self._home_action = ((home - self._act_mid) / self._act_half).astype(np.float32)
        self._home_action64 = self._home_action.astype(np.float64)  # never written in place
        self._prev_action = np.zeros(len(joints))

    def reset_model(self) -> np.ndarray:
        obs = super().reset_model()  # type: ignore[misc]
        self._prev_action = self._home_action64
        return obs

    def home_action(self) -> np.ndarray:
        """The normalised action that holds the task's home posture."""
        return self._home_action.copy()

    def _action_array(self, action: object) -> np.ndarray:
        """``_check_action``'s array as float64 (the same object when it already is)."""
        arr = self._check_action(action)  # type: ignore[attr-defined]
        return arr if arr.dtype == np.float64 else arr.astype(np.float64)

    def teaching_action(self) -> np.ndarray:
        """Action while the teacher moves the robot: hold the home posture."""
        return self.home_action()

    def _joint_targets(self, action: np.ndarray) -> np.ndarray:
        """Joint targets (rad, actuator order) of a normalised action."""
        target = self._ctrl_ref.copy()
        target.put(self._act_idx, self._act_mid + action * self._act_half)
        return target

    def _command_action(self, action: np.ndarray) -> None:
        """Set the joint targets of a normalised action now (``_set_targets`` of
        ``_joint_targets``, without its copy)."""
        target = self._joint_targets(action)
        self._ctrl_ref = self._move_from = self._move_to = target
        self._move_duration = 0.0
        self._ctrl[:] = target

    def _action_change_cost(self, action: np.ndarray) -> float:
        """``||a_t - a_{t-1}||^2``, and remember ``a_t``."""
        diff = action - self._prev_action
        self._prev_action = action
        return float(np.dot(diff, diff))
