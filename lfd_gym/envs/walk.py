"""Child-humanoid walk: ``lfd_gym/Walk-v0`` (the paper's keyframe protocol).

Paper: "Phase Transfer Sequence Learning for Humanoids' Whole Body Motor Control in
Nonstationary Environments", Sections IV and IV-A-2, Tables I-III, Figs. 5 and 9-12.
``WalkJoint-v0`` (continuous joint targets for deep RL) lives in ``walk_joint.py`` and shares the
scene, servo gains, sensors, state grid, failure test and supported condition defined here.

What is this project's own and why it is hand-written: the keyframe execution (upper body leads,
legs follow), the reactive leg controller of the supported condition and the per-sample
grid/failure monitor are the task itself; everything else comes from Gymnasium and MuJoCo. The
monitor (fall and grid test on every sensor sample of a step) is one numba-compiled pass, since
a dozen numpy calls on a 4-sample step of ``WalkJoint-v0`` cost as much as a quarter of its
physics; ``_first_failure_numpy`` is the same test in numpy (fallback and test reference).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
from gymnasium import spaces

try:  # numba is a declared dependency; the numpy fallback gives the same answers.
    import numba
except ImportError:  # pragma: no cover
    numba = None

from lfd_gym.envs.child_humanoid import (
    JOINT_NAMES,
    ChildHumanoidEnv,
    SensorChannel,
    check_flag,
    check_nonnegative,
    keyframe_targets,
)
from lfd_gym.envs.task_progress import fraction_toward
from lfd_gym.teachers import WalkTeacher

#: Sensor trace of the walk (Table I, walk rows, in the table's order; labels 0-6).
WALK_CHANNELS: tuple[SensorChannel, ...] = (
    SensorChannel("torso_roll", "enc_torso_roll", 0),
    SensorChannel("right_hip_pitch", "enc_r_hip_pitch", 0),
    SensorChannel("left_hip_pitch", "enc_l_hip_pitch", 0),
    SensorChannel("right_hip_roll", "enc_r_hip_roll", 0),
    SensorChannel("left_hip_roll", "enc_l_hip_roll", 0),
    SensorChannel("left_leg_force_z", "l_leg_force", 2),
    SensorChannel("right_leg_force_z", "r_leg_force", 2),
)

#: RSST window rows w, columns n and label per channel (Table I, walk, simulation column; the
#: same as reward_shaping.pts.WALK_PTS_CONFIG, a test keeps the two equal).
WALK_PTS_CONFIG: tuple[tuple[int, int, str], ...] = (
    (8, 6, "0"), (8, 6, "1"), (8, 6, "2"), (8, 6, "3"), (8, 6, "4"), (8, 8, "5"), (8, 8, "6"),
)  # fmt: skip

#: Walk keyframes of Table III (degrees); the merged cells (torso pitch 0, hip roll 8, hip yaw 48,
#: shoulder pitch 0, shoulder roll 30, elbow 0, other joints 0) apply to all three actions.
_WALK_COMMON = {"torso_pitch": 0.0, "hip_roll": 8.0, "hip_yaw": 48.0,
                "shoulder_pitch": 0.0, "shoulder_roll": 30.0, "elbow": 0.0}  # fmt: skip
WALK_KEYFRAMES: tuple[dict[str, float], ...] = (
    {**_WALK_COMMON, "torso_roll": -8.0, "l_hip_pitch": -2.4, "r_hip_pitch": 11.0},
    {**_WALK_COMMON, "torso_roll": 8.0, "l_hip_pitch": 19.8, "r_hip_pitch": -2.4},
    {**_WALK_COMMON, "torso_roll": -8.0, "l_hip_pitch": -2.4, "r_hip_pitch": 25.6},
)

#: Home postures of Table II (degrees): "reactions" home (arms reaching forward to the teacher),
#: used when supported, and "reproduction" home (arms lowered), used for the unsupported learner.
TEACHING_HOME: dict[str, float] = {
    "torso_roll": 8.0, "hip_yaw": 48.0, "shoulder_pitch": -30.0, "shoulder_roll": 30.0,
    "elbow": 45.0,
}  # fmt: skip
REPRODUCTION_HOME: dict[str, float] = {"torso_roll": 8.0, "hip_yaw": 48.0, "shoulder_roll": 30.0}

#: Reaction postures of Table II (degrees): "right" steps the right leg forward (the reaction to a
#: pull on the left arm), "left" the left leg (a pull on the right arm).
_REACTION_COMMON = {"hip_roll": 8.0, "hip_yaw": 48.0, "shoulder_pitch": -30.0,
                    "shoulder_roll": 30.0, "elbow": 45.0}  # fmt: skip
REACTION_KEYFRAMES: dict[str, dict[str, float]] = {
    "right": {**_REACTION_COMMON, "torso_roll": -8.0, "l_hip_pitch": -2.4, "r_hip_pitch": 8.0},
    "left": {**_REACTION_COMMON, "torso_roll": 8.0, "l_hip_pitch": 8.0, "r_hip_pitch": -2.4},
}

# The tables give the torso roll in the paper's convention, which we read with the opposite sign
# of our MJCF's torso_roll (> 0 tilts our chest towards the robot's right): paper +8 degrees =
# chest tilted towards the robot's left. With this reading each reaction of Table II tilts the
# chest towards the stepping leg, so that, while the teacher holds the chest by the arms, the
# torso joint hikes that leg's hip (Fig. 5); the other reading lifts the wrong foot.
_PAPER_TORSO_ROLL_SIGN = -1.0


def paper_keyframe(angles_deg: dict[str, float]) -> np.ndarray:
    """Joint targets (rad) of a keyframe given in the paper's convention (Tables II and III).

    As ``keyframe_targets``, with the torso roll mapped by ``_PAPER_TORSO_ROLL_SIGN``.
    """
    angles = dict(angles_deg)
    if "torso_roll" in angles:
        angles["torso_roll"] = _PAPER_TORSO_ROLL_SIGN * angles["torso_roll"]
    return keyframe_targets(angles)


# Walk-specific servo stiffness (N m / rad), set over the shared defaults at construction (those
# were tuned for the sit-up; with their 70 N m/rad ankles the standing robot slowly tips over):
# stiffer ankles, the ankle roll stiffest so that the stance foot is a firm rocker, softer hips and
# torso roll. Tuned together with the keyframe timing below and the floor of walk.xml (a search
# over these constants only, scored by how many keyframe sequences walk; no reward involved)
# until a few of the 81 open-loop keyframe sequences reach the goal.
_WALK_KP: dict[str, float] = {
    "ankle_pitch": 131.0, "ankle_roll": 707.0, "hip_pitch": 91.7, "hip_roll": 93.5,
    "knee": 183.0, "torso_roll": 74.7,
}  # fmt: skip
# Keyframe execution: the upper body (torso, neck, arms) moves over _LEAN_DURATION from the
# decision; the legs start _STEP_DELAY later and move over _STEP_DURATION (weight shift, then step).
_LEAN_DURATION = 0.342  # s
_STEP_DELAY = 0.09  # s
_STEP_DURATION = 0.403  # s
_LEG_JOINTS = np.array([("hip" in j or "knee" in j or "ankle" in j) for j in JOINT_NAMES])

# State grid (Fig. 9): the head's absolute position, 4 x 3 x 2 cells over these ranges (m).
GRID_X = (-0.1, 0.5)
GRID_Y = (-0.25, 0.25)
GRID_Z = (0.5, 1.0)
GRID_SHAPE = (4, 3, 2)
#: The goal s_19 = cell (ix, iy, iz) = (3, 0, 1): 0.35-0.5 m ahead of the start column, in the
#: start's y row, head up. The robot starts in cell (0, 0, 1) = s_1.
GOAL_CELL = (3, 0, 1)
#: The goal cell's box (m): per axis (low, high) of the head position.
GOAL_BOX = tuple(
    (lo + (hi - lo) * i / n, lo + (hi - lo) * (i + 1) / n)
    for (lo, hi), i, n in zip((GRID_X, GRID_Y, GRID_Z), GOAL_CELL, GRID_SHAPE, strict=True)
)
_FAIL_ANGLE = math.radians(20.0)  # rad, |head roll|, |pitch| or |yaw| beyond this is a fall
_SIN_FAIL = math.sin(_FAIL_ANGLE)
_SEGMENT_MARGIN = 0.1  # s, recorded before the motion starts and after the third step ends

# Reactive leg controller (supported condition): a pull is seen as the difference of the two
# arms' vertical force at the shoulder force-torque sensors (low-pass filtered): pulling a hand
# up relieves that shoulder of part of the arm's weight.
_PULL_THRESHOLD = 12.0  # N, left-minus-right vertical arm force difference that is a pull
_PULL_FILTER = 0.04  # s, time constant of the first-order filter on the force difference
_REACTION_REFRACTORY = 0.25  # s, after a reaction starts, the earliest next one
# A reaction is a reflex, faster than a keyframe move: upper body over _REACTION_LEAN s, the
# legs _REACTION_DELAY s later over _REACTION_STEP s.
_REACTION_LEAN = 0.2  # s
_REACTION_DELAY = 0.05  # s
_REACTION_STEP = 0.25  # s


_GRID_LO = np.array([GRID_X[0], GRID_Y[0], GRID_Z[0]])
_GRID_SCALE = np.array(GRID_SHAPE) / np.array(
    [GRID_X[1] - GRID_X[0], GRID_Y[1] - GRID_Y[0], GRID_Z[1] - GRID_Z[0]]
)
_GRID_SHAPE = np.array(GRID_SHAPE, dtype=np.float64)
_GRID_LO_F, _GRID_SCALE_F = tuple(_GRID_LO.tolist()), tuple(_GRID_SCALE.tolist())  # as floats


def _clip_cell(cell: tuple[int, int, int]) -> tuple[int, int, int]:
    """The nearest grid cell to a raw cell (indices clipped into the 4 x 3 x 2 grid)."""
    ix, iy, iz = cell
    nx, ny, nz = GRID_SHAPE
    return (min(max(ix, 0), nx - 1), min(max(iy, 0), ny - 1), min(max(iz, 0), nz - 1))


def cell_index(cell: tuple[int, int, int]) -> int:
    """State index of a grid cell: ``(ix * 3 + iy) * 2 + iz`` (s_0 = (0,0,0), s_1 = (0,0,1))."""
    ix, iy, iz = cell
    return (ix * GRID_SHAPE[1] + iy) * GRID_SHAPE[2] + iz


def _fall_forms() -> np.ndarray:
    """Quadratic forms A_j (6, 4, 4) of the fall test on head quaternions q = (w, x, y, z).

    With v_j = q^T A_j q and the Euler angles of ``head_euler``: v_0 = sin(pitch) =
    2 (w y - x z), v_1 = 2 (w x + y z) and v_2 = 2 (w z + x y) (the numerators of roll and yaw);
    v_3 = s |q|^2, v_4 = t (|q|^2 - 2 (x^2 + y^2)), v_5 = t (|q|^2 - 2 (y^2 + z^2)) with
    s = sin(20 deg), t = tan(20 deg) (the denominators of roll and yaw, times t). An Euler angle
    is beyond 20 degrees exactly when |v_j| > v_{j+3}, j = 0, 1, 2 (a negative denominator, an
    angle past 90 degrees, always fails). 1 is written as |q|^2 so that every term is a form.
    """
    a = np.zeros((6, 4, 4))
    for j, pairs in enumerate(
        (((0, 2, 1.0), (1, 3, -1.0)), ((0, 1, 1.0), (2, 3, 1.0)), ((0, 3, 1.0), (1, 2, 1.0)))
    ):
        for i, k, sign in pairs:
            a[j, i, k] = a[j, k, i] = sign
    tan = math.tan(_FAIL_ANGLE)
    a[3] = np.eye(4) * math.sin(_FAIL_ANGLE)
    a[4] = np.diag([1.0, -1.0, -1.0, 1.0]) * tan
    a[5] = np.diag([1.0, 1.0, -1.0, -1.0]) * tan
    return a


# (4, 24): q @ _FALL_FORMS then a row-wise dot with q gives the six forms in two numpy calls.
_FALL_FORMS = _fall_forms().transpose(1, 0, 2).reshape(4, 24)


def _tilted(quats: np.ndarray) -> np.ndarray:
    """Per quaternion, whether any Euler angle (as ``head_euler``) is beyond 20 degrees."""
    v = ((quats @ _FALL_FORMS).reshape(-1, 6, 4) * quats[:, None, :]).sum(axis=2)
    return (np.abs(v[:, :3]) > v[:, 3:]).any(axis=1)


def _first_failure_numpy(quats: np.ndarray, pos: np.ndarray) -> tuple[int, bool, bool]:
    """``(i, fell_i, fell_any)``: the first sample that fell or left the grid (-1: none)."""
    tilted = _tilted(quats)
    u = (pos - _GRID_LO) * _GRID_SCALE  # floor(u) is the cell: out when u < 0 or u >= n
    bad = tilted | ((u < 0.0) | (u >= _GRID_SHAPE)).any(axis=1)
    if not bad.any():
        return -1, False, False
    i = int(bad.argmax())
    return i, bool(tilted[i]), bool(tilted.any())


_TAN_FAIL = math.tan(_FAIL_ANGLE)


def _first_failure_kernel(
    quats: np.ndarray, pos: np.ndarray, lo: np.ndarray, scale: np.ndarray, shape: np.ndarray
) -> tuple[int, bool, bool]:
    """As ``_first_failure_numpy``, one pass over the samples (compiled with numba)."""
    first, first_fell, any_fell = -1, False, False
    for i in range(quats.shape[0]):
        w, x, y, z = quats[i, 0], quats[i, 1], quats[i, 2], quats[i, 3]
        n2 = w * w + x * x + y * y + z * z
        fell = (
            abs(2.0 * (w * y - x * z)) > _SIN_FAIL * n2
            or abs(2.0 * (w * x + y * z)) > _TAN_FAIL * (n2 - 2.0 * (x * x + y * y))
            or abs(2.0 * (w * z + x * y)) > _TAN_FAIL * (n2 - 2.0 * (y * y + z * z))
        )
        out = False
        for j in range(3):
            u = (pos[i, j] - lo[j]) * scale[j]
            if u < 0.0 or u >= shape[j]:
                out = True
        any_fell = any_fell or fell
        if first < 0 and (fell or out):
            first, first_fell = i, fell
    return first, first_fell, any_fell


if numba is not None:
    _kernel = numba.njit(cache=True, nogil=True)(_first_failure_kernel)

    def _first_failure(quats: np.ndarray, pos: np.ndarray) -> tuple[int, bool, bool]:
        """``(i, fell_i, fell_any)``: the first sample that fell or left the grid (-1: none)."""
        return _kernel(quats, pos, _GRID_LO, _GRID_SCALE, _GRID_SHAPE)
else:  # pragma: no cover - numba is a declared dependency
    _first_failure = _first_failure_numpy


class WalkBase(ChildHumanoidEnv):
    """Scene, gains, sensors, state grid, failure test and supported condition of the walk ids.

    The head position sensor of the scene is monitored (``monitored("head_pos")``: recorded at
    every sample next to the trace), so the grid and fall tests check every sensor sample
    without a Python call per sample.
    """

    _SCENE = "walk.xml"
    _CHANNELS = WALK_CHANNELS
    _TEACHER = WalkTeacher
    _MONITORED = ("head_pos",)
    pts_config = WALK_PTS_CONFIG
    #: Decision times t_j (s) of the paper's protocol and the end time of an episode.
    decision_times: tuple[float, ...] = (0.0, 0.4, 0.8, 1.2)
    end_time: float = 1.6

    _OBS_EXTRA = 3  # the head position (m, world)

    def _home_posture(self) -> np.ndarray:
        return paper_keyframe(TEACHING_HOME if self.supported else REPRODUCTION_HOME)

    def _configure_servos(self) -> None:
        """Walk-specific position-servo stiffness over the shared defaults (``_WALK_KP``)."""
        for group, kp in _WALK_KP.items():
            for name in [group] if group in JOINT_NAMES else [f"l_{group}", f"r_{group}"]:
                self._set_servo_stiffness(name, kp)  # keeps dampratio = 1

    def _init_task(self) -> None:
        self._head_pos_part = self._monitor_index["head_pos"]
        self._reactions = {k: paper_keyframe(v) for k, v in REACTION_KEYFRAMES.items()}
        self._move_delay = np.where(_LEG_JOINTS, _STEP_DELAY, 0.0)
        self._move_span = np.where(_LEG_JOINTS, _STEP_DURATION, _LEAN_DURATION)
        self._react_delay = np.where(_LEG_JOINTS, _REACTION_DELAY, 0.0)
        self._react_span = np.where(_LEG_JOINTS, _REACTION_STEP, _REACTION_LEAN)
        self._steps: list[tuple[float, float]] = []
        self._reaction: dict[str, Any] = {}
        m = self.model
        self._arm_ft = [
            (m.site(f"{side}_arm_ft").id, self._sensor_slice(f"{side}_arm_force")) for side in "lr"
        ]

    # ------------------------------------------------------------------ keyframe execution
    def _start_keyframe(self, target: np.ndarray) -> None:
        """Move towards ``target``: upper body first, the legs ``_STEP_DELAY`` s later.

        Each joint follows a minimum-jerk profile from its current target (a move that is still
        running is taken over smoothly).
        """
        self._start_move(target, float(np.max(self._move_delay + self._move_span)))
        if np.any(np.abs(target - self._move_from)[_LEG_JOINTS] > np.radians(1.0)):
            start = float(self.data.time) + _STEP_DELAY
            self._steps.append((start, start + _STEP_DURATION))

    def _ctrl_schedule(self, n_samples: int) -> np.ndarray | None:
        """Joint targets for each of the next samples under the two-phase keyframe move."""
        if self._move_duration <= 0.0:
            return None
        t = self.data.time + self.sensor_dt * np.arange(n_samples)
        tau = (t[:, None] - self._move_t0 - self._move_delay) / self._move_span
        tau = np.clip(tau, 0.0, 1.0)
        s = tau**3 * (10.0 + tau * (-15.0 + 6.0 * tau))
        if t[0] - self._move_t0 >= self._move_duration:
            self._move_duration = 0.0
        return self._move_from + s * (self._move_to - self._move_from)

    # ------------------------------------------------------------------ per-sample monitor
    def _step_outcome(self) -> tuple[str | None, bool, tuple[int, int, int]]:
        """Why the last step failed (first failing sample), whether it fell, and the head's cell.

        Returns ``(failure, fell, cell)``: ``failure`` is None, ``"fell"`` (a head Euler angle
        beyond +-20 degrees) or ``"left_grid"``, whichever happened first; ``fell`` is True when
        a fall happened at any sample of the step; ``cell`` is the head's raw grid cell now.
        """
        rows = self._monitor_rows
        pos, quat = rows[:, self._head_pos_part], rows[:, :4]  # head_quat is monitored first
        cell = self._raw_cell()
        if not len(pos):
            return None, False, cell
        i, fell_i, fell = _first_failure(quat, pos)
        if i < 0:
            return None, False, cell
        return ("fell" if fell_i else "left_grid"), fell, cell

    # ------------------------------------------------------------------ task readouts
    def _raw_cell(self) -> tuple[int, int, int]:
        x, y, z = self._xpos[self._head_id].tolist()
        lo, scale = _GRID_LO_F, _GRID_SCALE_F
        return (
            math.floor((x - lo[0]) * scale[0]),
            math.floor((y - lo[1]) * scale[1]),
            math.floor((z - lo[2]) * scale[2]),
        )

    def head_cell(self) -> tuple[int, int, int]:
        """Grid cell (ix, iy, iz) of the head, clipped into the grid."""
        return _clip_cell(self._raw_cell())

    def in_grid(self) -> bool:
        """True while the head is inside the state grid."""
        return all(0 <= c < n for c, n in zip(self._raw_cell(), GRID_SHAPE, strict=True))

    def is_upright(self) -> bool:
        """True while every head Euler angle is within +-20 degrees (the paper's fail test)."""
        return bool(np.max(np.abs(self.head_euler())) <= _FAIL_ANGLE)

    def at_goal(self) -> bool:
        """True when the head is in the goal cell s_19 and the robot is upright."""
        return bool(self._raw_cell() == GOAL_CELL and self.is_upright())

    def state_index(self) -> int:
        """The paper's discrete state: the head's grid cell as ``cell_index`` (0 .. 23)."""
        return cell_index(self.head_cell())

    def motion_segment(self, trace: np.ndarray) -> tuple[int, int]:
        """``(start, stop)`` samples of the motion in an episode's whole trace.

        As in Section IV-A-2 of the paper: from 0.1 s before the motion starts (the teacher's
        first pull when supported, the first action at t = 0 otherwise) to 0.1 s after the robot
        finishes its third step (the third leg move, a keyframe or a reaction, has ended); the
        whole trace when the episode had fewer than three steps.
        """
        lead = round(_SEGMENT_MARGIN / self.sensor_dt)
        onset = self.teacher.onset if self.teacher is not None else 0.0
        start = max(0, round(onset / self.sensor_dt) - lead)
        if len(self._steps) < 3:
            return start, len(trace)
        end = self._steps[2][1] + _SEGMENT_MARGIN
        return start, int(min(len(trace), max(start + 1, round(end / self.sensor_dt) + 1)))

    def step_times(self) -> list[tuple[float, float]]:
        """Start and end time (s) of each leg move (keyframe or reaction) of this episode."""
        return list(self._steps)

    def _task_obs(self) -> tuple[np.ndarray, ...]:
        return (self._head_xpos,)

    # ------------------------------------------------------------------ supported condition
    def _reactive_controller(self) -> None:
        """Step forward with the leg opposite to a pulled-up arm (Section IV, Fig. 5, Table II).

        Reads only internal sensors: the two shoulder force-torque sensors, rotated into the
        world frame with the robot's own kinematics. A pull on the left arm lowers the left
        shoulder's vertical force relative to the right one; when the filtered difference
        passes ``-_PULL_THRESHOLD`` the right leg steps (the "right" reaction), past
        ``+_PULL_THRESHOLD`` the left leg. Reactions alternate sides and start at most every
        ``_REACTION_REFRACTORY`` s; each is a two-phase keyframe move to a Table II posture.
        """
        d, st = self.data, self._reaction
        fz = [float(d.site_xmat[s, 6:9] @ d.sensordata[f]) for s, f in self._arm_ft]
        alpha = self.sensor_dt / (_PULL_FILTER + self.sensor_dt)
        st["pull"] += alpha * ((fz[0] - fz[1]) - st["pull"])
        pull = st["pull"]
        side = "right" if pull < -_PULL_THRESHOLD else "left" if pull > _PULL_THRESHOLD else None
        t = float(d.time)
        if side is not None and side != st["last"] and t - st["t0"] >= _REACTION_REFRACTORY:
            st.update(last=side, t0=t, frm=st["ctrl"].copy(), to=self._reactions[side])
            self._steps.append((t + _REACTION_DELAY, t + _REACTION_DELAY + _REACTION_STEP))
        if st["to"] is not None:
            tau = np.clip((t - st["t0"] - self._react_delay) / self._react_span, 0.0, 1.0)
            s = tau**3 * (10.0 + tau * (-15.0 + 6.0 * tau))
            st["ctrl"] = st["frm"] + s * (st["to"] - st["frm"])
        d.ctrl[:] = st["ctrl"]

    def _physics_hook(self) -> Callable[[float], None] | None:
        """Per-sample callback of the supported condition: teacher forces and reactions."""
        if self.teacher is None:
            return None
        teacher, m, d = self.teacher, self.model, self.data

        def hook(t: float) -> None:
            teacher(m, d)
            self._reactive_controller()

        return hook

    # ------------------------------------------------------------------ episode
    def _reset_task(self) -> None:
        self._steps = []
        self._head_start = float(self._xpos[self._head_id, 0])
        self._progress = 0.0
        if self.teacher is not None:
            self._reaction = {"last": None, "t0": -np.inf, "frm": None, "to": None,
                              "ctrl": self._home_targets.copy(), "pull": 0.0}  # fmt: skip

    def _get_reset_info(self) -> dict[str, Any]:
        return {**super()._get_reset_info(), "state_index": self.state_index()}

    def task_progress(self) -> float:
        """The fraction of the way from the head's reset x to the goal cell's near edge (x of
        ``GOAL_BOX``, ``fraction_toward``) walked while upright (head angles within +-20
        degrees); once the robot is not upright, the value it had when it last was. 1 on
        success; y and z are not graded (the robot starts in the goal's row and height band),
        so a walk that drifts out of the goal's row can reach 1 without success."""
        if self.is_upright():
            x = float(self._xpos[self._head_id, 0])
            self._progress = fraction_toward(x, self._head_start, *GOAL_BOX[0])
        return self._progress


class WalkEnv(WalkBase):
    """Child-humanoid walk on a flat floor, the paper's keyframe protocol.

    ## Description
    The robot (our child humanoid, 1.04 m, 21.6 kg) stands in the walk home posture of Table II
    (torso roll 8 degrees, both hips turned out 48 degrees) and must walk its head into the goal
    cell s_19, 0.305-0.455 m ahead of its start, within 1.6 s. It chooses one of the three walk
    keyframes of Table III at t = 0.0, 0.4, 0.8 and 1.2 s. A keyframe is executed as weight
    shift, then step: the upper body (torso, neck, arms) moves to the keyframe along a
    minimum-jerk profile of 0.342 s from the decision, the legs 0.09 s later along one of 0.403 s
    (a move still running at the next decision is taken over smoothly). The walk sets its own
    servo stiffness over the shared defaults (ankle pitch 131, ankle roll 707, hip pitch 91.7,
    hip roll 93.5, knee 183, torso roll 74.7 N m/rad), and the floor of ``walk.xml`` has
    friction 0.708 with torsional friction (condim 4) so that the stance foot does not spin.
    These were tuned, with no reward involved, until a few keyframe sequences walk (see the
    tests). The tables' torso roll is read with the opposite sign of our MJCF's ``torso_roll``
    (``paper_keyframe``): each step tilts the chest towards the stepping leg.

    The walk is open loop and on a knife edge, as keyframe walking without feedback is: from
    seed 0, 5 of the 81 keyframe sequences reach the goal ((0, 1, 0, 0), (0, 1, 0, 1),
    (0, 1, 2, 0), (0, 1, 2, 1), (0, 1, 2, 2)); over reset seeds 0-19 (joint noise U(+-0.01) rad)
    they do so 10-19 times in 20, and N(0, 1 deg) noise on every joint target already makes
    most fail (gains and timing were searched for robustness to 2 deg noise without finding
    any; the head pitches forward by up to ~18 degrees of the 20-degree fail limit).

    In the *supported* condition (``supported=True``) a teacher (``WalkTeacher``) holds both
    lower arms, carries part of the robot's weight, leads it forward and sways it over the
    stance leg, and pulls one arm up at a time, alternately. The robot's reactive leg
    controller detects each pull from its two shoulder force-torque sensors (internal sensors
    only) and steps forward with the opposite leg: a quick two-phase move (0.2 s upper body,
    legs 0.05 s later over 0.25 s) to the reaction posture of Table II ("right" or "left").
    The robot starts in the Table II "reactions" home with both arms reaching forward; the
    controller drives the joints and the action has no effect (``teaching_action()`` returns
    0). ``step_times()`` lists the leg moves (steps) of the episode.

    ## Action Space
    ``Discrete(3)``, the walk keyframes of Table III (degrees):

    | joint | action 0 | action 1 | action 2 |
    |---|---|---|---|
    | torso roll | -8.0 | 8.0 | -8.0 |
    | hip pitch, left leg | -2.4 | 19.8 | -2.4 |
    | hip pitch, right leg | 11.0 | -2.4 | 25.6 |
    | hip roll, both legs | 8.0 | 8.0 | 8.0 |
    | hip yaw, both legs | 48.0 | 48.0 | 48.0 |
    | shoulder roll, both arms | 30.0 | 30.0 | 30.0 |
    | torso pitch, shoulder pitch, elbow, other joints | 0.0 | 0.0 | 0.0 |

    ## Observation Space
    ``Box(-inf, inf, (63,), float64)``: 26 encoder angles (rad, ``JOINT_NAMES`` order), 26 joint
    velocities (rad/s), head IMU quaternion (w, x, y, z), head gyro (rad/s), head position (m,
    world) and t / 1.6 s. The paper's discrete state is ``info["state_index"]`` (``n_states`` =
    24): the head's absolute position on a 4 x 3 x 2 grid over x [-0.1, 0.5], y [-0.25, 0.25],
    z [0.5, 1.0] m (Fig. 9; the paper's ranges, which fit our robot of the iCub's size), cell
    (ix, iy, iz) -> index ``(ix * 3 + iy) * 2 + iz`` so that s_0 = (0, 0, 0), s_1 = (0, 0, 1) and
    s_23 = (3, 2, 1) (the paper's "s_23 = {3, 0, 1}" does not fit any ordering of its
    s_0, s_1; we keep its s_19 as the goal). The robot stands with its head at
    (0.045, -0.13) m, at the front of cell (0, 0, 1) = s_1, with room for its sway to either
    side; the goal s_19 = (3, 0, 1) (x 0.35-0.5 m, y -0.25 to -0.083 m, head height 0.75-1 m) is
    straight ahead, in the start's y row. After the head has left the grid the index is that
    of the nearest cell.

    The paper's state is not Markov for our robot: every walk that reaches the goal has its
    head in cell (1, 0, 1) = s_7 both at t = 0.4 s and at t = 0.8 s (the first step is mostly a
    weight shift, the head moves about 2 cm), and needs keyframe 1 at the first visit and 0 or 2
    at the second. No stationary policy on the 24 states walks; an epsilon-greedy learner
    reaches the goal only when exploration picks the other keyframe the second time.
    ``timed_state=True`` (our addition, off by default) adds the decision index:
    ``state_index = stage * 24 + cell`` with stage = decisions taken (0 .. 4), ``n_states`` =
    120, ``goal_state`` the goal cell's index at stage 0 (compare ``state_index % 24``).

    ## Sensor trace
    ``sensor_names`` are the 7 walk rows of Table I (torso roll encoder, right and left hip pitch
    encoders, right and left hip roll encoders, left and right leg force z), sampled every
    ``sensor_dt = 0.005`` s. ``info["sensor_trace"]`` of every reset and step has shape (80, 7)
    (``max_trace_samples``): its first ``info["sensor_trace_len"]`` rows are the samples
    recorded, 80 in a step and 1 at a reset, the rows after them 0.0 (so that vector envs stack
    the traces; ``lfd_gym.wrappers.valid_trace(info)`` gives the samples).
    ``pts_config`` gives Table I's RSST windows (w, n) and labels 0-6.

    ## Rewards
    Eq. (2) of the paper without the sub-goal term (add one with ``reward_shaping.make``):
    ``reward_goal`` = +1 when the head is in the goal cell s_19 at a decision time (the end of a
    step), -1 when the robot fails (a head Euler angle beyond +-20 degrees) or its head leaves the
    grid at any sensor sample of the step, 0 otherwise; a physics blow-up gives -1.
    ``info["reward_goal"]`` holds the term.

    ## Starting State
    Standing in the Table II home ("reproduction" home: arms lowered; "reactions" home when
    supported), each joint perturbed by U(-``reset_noise_scale``, +) rad.

    ## Episode End
    Terminates at the goal, at a fall or when the head leaves the grid (at the end of that step;
    the step's trace is recorded whole), and after the fourth step (t = 1.6 s). Truncates, with
    ``info["physics_error"]``, if MuJoCo reports an instability. ``info["is_success"]``: the goal
    was reached. ``info["failure"]`` is None, ``"fell"`` or ``"left_grid"``.

    ## Progress
    ``info["task_progress"]`` (graded, in [0, 1], 1 on success; ``lfd_gym.scores`` normalises
    it): the fraction of the way from the head's reset x to the goal cell's near edge walked
    while upright (after a fall, the value before it); y and z are not graded.

    ## Arguments
    | kwarg | default | meaning |
    |---|---|---|
    | ``supported`` | False | teacher's assistance and the reactive leg controller |
    | ``teacher`` | None | a fixed ``WalkTeacher``; None draws one per episode |
    | ``command_noise_deg`` | 0.0 | std (deg) of Gaussian noise on every joint target of each |
    | | | chosen keyframe (the paper's failure generator, Section IV-A-2) |
    | ``timed_state`` | False | ``state_index`` = decisions taken x 24 + cell (120 states) |
    | ``reset_noise_scale`` | 0.01 | rad, uniform joint noise at reset |
    | ``render_mode``, ``width``, ``height`` | None, 480, 480 | rendering |

    ## Version History
    * v0: initial version. Issue 19 (same id, same results): ``info["sensor_trace"]`` padded to
      a fixed shape with ``info["sensor_trace_len"]``; pickle and deepcopy exact. Later (same
      id: the same observations, rewards, flags and recorded rows): the padding rows are 0.0,
      not NaN, so that equal infos compare equal under Gymnasium's ``data_equivalence``.
    """

    def __init__(
        self,
        *,
        supported: bool = False,
        teacher: WalkTeacher | None = None,
        command_noise_deg: float = 0.0,
        timed_state: bool = False,
        reset_noise_scale: float = 0.01,
        render_mode: str | None = None,
        width: int = 480,
        height: int = 480,
    ) -> None:
        self.command_noise_deg = check_nonnegative("command_noise_deg", command_noise_deg)
        self.timed_state = check_flag("timed_state", timed_state)
        self._stage = 0
        super().__init__(
            control_dt=0.4,
            supported=supported,
            teacher=teacher,
            reset_noise_scale=reset_noise_scale,
            render_mode=render_mode,
            width=width,
            height=height,
        )
        self.action_space = spaces.Discrete(3)
        n_cells = int(np.prod(GRID_SHAPE))
        self.n_states = n_cells * (len(self.decision_times) + 1 if self.timed_state else 1)
        self.goal_state = cell_index(GOAL_CELL)
        self._keyframes = tuple(paper_keyframe(k) for k in WALK_KEYFRAMES)

    def state_index(self) -> int:
        """The discrete state: the head's grid cell (0 .. 23), plus 24 x stage if timed."""
        return self._state_of(self._raw_cell())

    def _state_of(self, cell: tuple[int, int, int]) -> int:
        index = cell_index(_clip_cell(cell))
        if self.timed_state:
            index += int(np.prod(GRID_SHAPE)) * self._stage
        return index

    def teaching_action(self) -> int:
        """Action while the teacher walks the robot: 0 (the reactive controller drives it)."""
        return 0

    def reset_model(self) -> np.ndarray:
        self._stage = 0
        return super().reset_model()

    def _command(self, action: int) -> None:
        """Start the chosen keyframe (plus command noise); nothing while supported."""
        if self.supported:
            return
        target = self._keyframes[action]
        if self.command_noise_deg > 0.0:
            noise = self.np_random.normal(0.0, np.radians(self.command_noise_deg), target.shape)
            target = target + noise
        self._start_keyframe(target)

    def step(self, action: int) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        a = int(self._check_action(action))
        trace, error = self._advance(lambda: self._command(a))
        self._stage += 1
        failure, _, cell = self._step_outcome()
        # no failure: every sample of the step, the last (now) included, was upright
        success = error is None and failure is None and cell == GOAL_CELL
        done = success or failure is not None or self._stage >= len(self.decision_times)
        reward = 1.0 if success else (-1.0 if (failure or error) else 0.0)
        info = self._step_info(
            trace,
            error,
            reward_goal=reward,
            is_success=success,
            state_index=self._state_of(cell),
            failure=failure,
        )
        return self._get_obs(), reward, done and error is None, error is not None, info
