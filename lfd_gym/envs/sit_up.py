"""Child-humanoid sit-up: ``lfd_gym/SitUp-v0`` (the paper's keyframe protocol).

Paper: "Phase Transfer Sequence Learning for Humanoids' Whole Body Motor Control in
Nonstationary Environments", Sections III-IV, Tables I and III, Fig. 4. ``SitUpJoint-v0`` (the
continuous-action variant for deep RL) lives in ``sit_up_joint.py`` and shares the scene, sensors,
supported condition and success test defined here.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

from lfd_gym.envs.child_humanoid import (
    JOINT_NAMES,
    ChildHumanoidEnv,
    SensorChannel,
    check_seconds,
    keyframe_targets,
)
from lfd_gym.envs.task_progress import fraction_toward
from lfd_gym.teachers import SitUpTeacher

#: Sensor trace of the sit-up (Table I, sit-up rows, in the table's order).
SITUP_CHANNELS: tuple[SensorChannel, ...] = (
    SensorChannel("left_arm_force_x", "l_arm_force", 0),
    SensorChannel("right_arm_force_x", "r_arm_force", 0),
    SensorChannel("left_leg_force_x", "l_leg_force", 0),
    SensorChannel("right_leg_force_x", "r_leg_force", 0),
    SensorChannel("left_hip_pitch", "enc_l_hip_pitch", 0),
    SensorChannel("right_hip_pitch", "enc_r_hip_pitch", 0),
    SensorChannel("left_shoulder_pitch", "enc_l_shoulder_pitch", 0),
    SensorChannel("right_shoulder_pitch", "enc_r_shoulder_pitch", 0),
    SensorChannel("torso_pitch", "enc_torso_pitch", 0),
    SensorChannel("head_inertial_pitch", "head_quat", -1),
    SensorChannel("head_gyro_y", "head_gyro", 1),
)

#: RSST window rows w, columns n and label per channel (Table I, sit-up, simulation column;
#: the same as reward_shaping.pts.SITUP_PTS_CONFIG, a test keeps the two equal).
SITUP_PTS_CONFIG: tuple[tuple[int, int, str], ...] = (
    (8, 8, "0"), (6, 6, "1"), (8, 8, "2"), (8, 6, "3"), (10, 10, "4"), (10, 10, "5"),
    (10, 10, "6"), (10, 10, "7"), (10, 10, "8"), (8, 4, "a"), (16, 4, "b"),
)  # fmt: skip

#: Sit-up keyframes of Table III (degrees). Action 2 ("no action") keeps the current posture.
SITUP_KEYFRAMES: tuple[dict[str, float], ...] = (
    {"torso_pitch": 0.0, "hip_pitch": 0.0, "hip_roll": 0.0, "hip_yaw": 0.0,
     "shoulder_pitch": 0.0, "shoulder_roll": 30.0, "elbow": 45.0},
    {"torso_pitch": 8.0, "hip_pitch": 88.0, "hip_roll": 0.0, "hip_yaw": 0.0,
     "shoulder_pitch": -88.0, "shoulder_roll": 30.0, "elbow": 45.0},
)  # fmt: skip

# Sitting posture (the goal state s_g): head upright, hips flexed, head raised.
_SIT_HEAD_PITCH = (-0.35, 0.52)  # rad, inertial head pitch (about -20 to +30 degrees)
_SIT_HIP_PITCH = 1.22  # rad (70 degrees), both hip pitch encoders at least this
_SIT_HEAD_RISE = 0.25  # m, head at least this far above its lying height
_SEGMENT_MARGIN = 0.1  # s, recorded before the motion starts and after it ends
#: Joint targets (rad) of the home keyframe (Table III sit-up action 0).
HOME_TARGETS = keyframe_targets(SITUP_KEYFRAMES[0])
# Joints freed (no position control) and compliant in the supported condition (Section IV).
_FREED = ("l_shoulder_pitch", "r_shoulder_pitch", "l_hip_pitch", "r_hip_pitch")
_COMPLIANT = ("torso_pitch",)
_COMPLIANT_KP = 15.0  # N m / rad, torque-controlled torso pitch while supported
# State discretisation (the paper: head Euler angles, shoulder and hip pitch encoders).
_HEAD_PITCH_BINS = np.radians([-60.0, -20.0])  # lying | rising | upright
_HIP_PITCH_BINS = np.radians([30.0, 75.0])
_SHOULDER_PITCH_BINS = np.radians([-60.0, -20.0])


class SitUpBase(ChildHumanoidEnv):
    """Scene, sensors, supported condition and success test shared by the sit-up ids."""

    _SCENE = "sit_up.xml"
    _CHANNELS = SITUP_CHANNELS
    _TEACHER = SitUpTeacher
    pts_config = SITUP_PTS_CONFIG
    #: s at the start of each episode, before the first action takes effect (Section IV-A).
    lead_in: float = _SEGMENT_MARGIN
    #: s, the end time t_e of the paper's protocol (after the lead-in).
    end_time: float = 1.2

    def _home_posture(self) -> np.ndarray:
        return HOME_TARGETS

    def _configure_servos(self) -> None:
        """Supported condition: shoulder and hip pitch freed, torso pitch torque-controlled."""
        if not self.supported:
            return
        for name in _FREED:
            self._free_servo(name)
        for name in _COMPLIANT:
            self._set_servo_stiffness(name, _COMPLIANT_KP)

    def _init_task(self) -> None:
        self._lying_head_height = 0.0
        self._lying_pitch = self._lying_hips = 0.0
        self._hip_adr = self._qpos_adr[[JOINT_NAMES.index(f"{s}_hip_pitch") for s in "lr"]]

    def _reset_task(self) -> None:
        self._lying_head_height = self.head_height()
        self._lying_pitch = self.head_pitch()
        self._lying_hips = min(self._qpos.take(self._hip_adr).tolist())

    def task_progress(self) -> float:
        """Mean of the three conditions of :meth:`is_sitting`, each as the fraction of the way
        from the lying posture of the reset to its threshold (``fraction_toward``): head pitch
        into its window, the lower hip pitch up to 70 degrees, the head 0.25 m above its lying
        height. 1 exactly when sitting."""
        hips = min(self._qpos.take(self._hip_adr).tolist())
        rise = self.head_height() - self._lying_head_height
        return (
            fraction_toward(self.head_pitch(), self._lying_pitch, *_SIT_HEAD_PITCH)
            + fraction_toward(hips, self._lying_hips, low=_SIT_HIP_PITCH)
            + fraction_toward(rise, 0.0, low=_SIT_HEAD_RISE)
        ) / 3.0

    # ------------------------------------------------------------------ task readouts
    def is_sitting(self) -> bool:
        """True in the sitting posture (the goal state s_g)."""
        pitch = self.head_pitch()
        hips = min(self._qpos.take(self._hip_adr).tolist())
        rise = self.head_height() - self._lying_head_height
        return bool(
            _SIT_HEAD_PITCH[0] <= pitch <= _SIT_HEAD_PITCH[1]
            and hips >= _SIT_HIP_PITCH
            and rise >= _SIT_HEAD_RISE
        )

    def posture_index(self) -> int:
        """Discretised posture: head pitch x hip pitch x shoulder pitch, 3 bins each (0..26)."""
        head = int(np.digitize(self.head_euler()[1], _HEAD_PITCH_BINS))
        hip = int(
            np.digitize(
                0.5 * (self.joint_angle("l_hip_pitch") + self.joint_angle("r_hip_pitch")),
                _HIP_PITCH_BINS,
            )
        )
        sh = int(
            np.digitize(
                0.5 * (self.joint_angle("l_shoulder_pitch") + self.joint_angle("r_shoulder_pitch")),
                _SHOULDER_PITCH_BINS,
            )
        )
        return head * 9 + hip * 3 + sh

    def motion_segment(self, trace: np.ndarray) -> tuple[int, int]:
        """``(start, stop)`` samples of the motion in an episode's whole trace.

        As in Section IV-A of the paper, from 0.1 s before the motion starts (the teacher's lift
        onset when supported; the first action, after the lead-in, otherwise) to
        0.1 s after the sitting posture is first reached in the trace (head inertial pitch and
        both hip pitch encoders in the goal ranges), or the whole trace when it never is.
        """
        lead = round(_SEGMENT_MARGIN / self.sensor_dt)
        onset = self.teacher.onset if self.teacher is not None else self.lead_in
        start = max(0, round(onset / self.sensor_dt) - lead)
        names = self.sensor_names
        pitch = trace[:, names.index("head_inertial_pitch")]
        hips = np.minimum(
            trace[:, names.index("left_hip_pitch")], trace[:, names.index("right_hip_pitch")]
        )
        sitting = (
            (pitch >= _SIT_HEAD_PITCH[0]) & (pitch <= _SIT_HEAD_PITCH[1]) & (hips >= _SIT_HIP_PITCH)
        )
        hits = np.flatnonzero(sitting[start:])
        stop = len(trace) if hits.size == 0 else min(len(trace), start + hits[0] + lead + 1)
        return start, stop

    # ------------------------------------------------------------------ episode
    def _get_reset_info(self) -> dict[str, Any]:
        return {**super()._get_reset_info(), "sitting": self.is_sitting()}


class SitUpEnv(SitUpBase):
    """Child-humanoid sit-up on a bed, the paper's keyframe protocol.

    ## Description
    The robot (our child humanoid, 1.04 m, 21.6 kg) lies supine on a bed with both ankles
    strapped to it and must sit up by 1.2 s. It chooses one of the sit-up keyframes of Table III
    at t = 0.0 s and t = 0.6 s; the position controller moves the joints to the chosen keyframe
    along a minimum-jerk profile of ``move_duration`` seconds. Each episode starts with a 0.1 s
    lead-in at the home posture before t = 0 (the paper records the sensors from 0.1 s before the
    motion; RSST needs past windows before the first change), so the first step covers 0.7 s of
    physics and the episode 1.3 s; ``task_time()`` is the paper's t. In the *supported* condition
    (``supported=True``) a teacher lifts the robot by both lower arms while the shoulder and hip
    pitch joints are freed and the torso pitch is torque-controlled (compliant, 15 N m/rad), the
    rest held at home, as in Section IV of the paper.

    ## Action Space
    ``Discrete(3)``:

    | action | meaning (Table III, degrees) |
    |---|---|
    | 0 | home: torso pitch 0, hip pitch 0, shoulder pitch 0, shoulder roll 30, elbow 45 |
    | 1 | sit-up: torso pitch 8, hip pitch 88, shoulder pitch -88, shoulder roll 30, elbow 45 |
    | 2 | no action: keep the current posture (the encoder angles become the targets) |

    Hip roll/yaw and all other joints are 0 in both keyframes.

    ## Observation Space
    ``Box(-inf, inf, (60,), float64)``: 26 encoder angles (rad, ``JOINT_NAMES`` order), 26 joint
    velocities (rad/s), head IMU quaternion (w, x, y, z), head gyro (rad/s), and t / 1.2 s.
    The paper's discrete state is ``info["state_index"]`` (``n_states`` = 81): decision stage
    (t = 0.0, 0.6, 1.2 s) x head inertial pitch (3 bins) x mean hip pitch (3 bins) x mean shoulder
    pitch (3 bins).

    ## Sensor trace
    ``sensor_names`` are the 11 sit-up rows of Table I (force x at the four limb roots, hip and
    shoulder pitch encoders, torso pitch encoder, head inertial pitch, head gyro y), sampled every
    ``sensor_dt = 0.005`` s. ``info["sensor_trace"]`` of every reset and step has shape
    (140, 11) (``max_trace_samples``): its first ``info["sensor_trace_len"]`` rows are the
    samples recorded, 140 in the first step (lead-in included), 120 in the second and 1 at a
    reset, the rows after them 0.0 (so that vector envs stack the traces;
    ``lfd_gym.wrappers.valid_trace(info)`` gives the samples).
    ``pts_config`` gives Table I's RSST windows (w, n) and labels.

    ## Rewards
    Eq. (2) of the paper without the sub-goal term (add one with ``reward_shaping.make``):
    ``reward_goal`` = +1 if the robot sits at t_e = 1.2 s, -1 if it does not, 0 at t = 0.6 s;
    a physics blow-up gives -1. ``info["reward_goal"]`` holds the term.

    ## Starting State
    Lying at the home keyframe, each joint perturbed by U(-``reset_noise_scale``, +) rad.

    ## Episode End
    Terminates after the second decision (t = 1.2 s). Truncates, with ``info["physics_error"]``,
    if MuJoCo reports an instability. ``info["is_success"]``: sitting at 1.2 s (head inertial
    pitch in [-0.35, 0.52] rad, about -20 to 30 degrees; both hip pitch encoders >= 1.22 rad,
    about 70 degrees; head >= 0.25 m above its lying height).

    ## Progress
    ``info["task_progress"]`` (graded, in [0, 1], 1 exactly when sitting; ``lfd_gym.scores``
    normalises it): the mean of the sitting test's three conditions, each as the fraction of
    the way from the lying posture of the reset to its threshold (head pitch into its window,
    the lower hip pitch to 70 degrees, the head 0.25 m up).

    ## Arguments
    | kwarg | default | meaning |
    |---|---|---|
    | ``supported`` | False | teacher's assistance in the physics |
    | ``teacher`` | None | a fixed ``SitUpTeacher``; None draws one per episode |
    | ``move_duration`` | 0.9 | s, duration of a keyframe move |
    | ``reset_noise_scale`` | 0.01 | rad, uniform joint noise at reset |
    | ``render_mode``, ``width``, ``height`` | None, 480, 480 | rendering |

    ## Version History
    * v0: initial version. Issue 19 (same id, same results): ``info["sensor_trace"]`` padded to
      a fixed shape with ``info["sensor_trace_len"]``; pickle and deepcopy exact. Later (same
      id: the same observations, rewards, flags and recorded rows): the padding rows are 0.0,
      not NaN, so that equal infos compare equal under Gymnasium's ``data_equivalence``.
    """

    #: Decision times t_j (s) of the paper's protocol.
    decision_times: tuple[float, ...] = (0.0, 0.6)

    def __init__(
        self,
        *,
        supported: bool = False,
        teacher: SitUpTeacher | None = None,
        move_duration: float = 0.9,
        reset_noise_scale: float = 0.01,
        render_mode: str | None = None,
        width: int = 480,
        height: int = 480,
    ) -> None:
        self.move_duration = check_seconds("move_duration", move_duration)
        super().__init__(
            control_dt=0.6,
            supported=supported,
            teacher=teacher,
            reset_noise_scale=reset_noise_scale,
            render_mode=render_mode,
            width=width,
            height=height,
        )
        self.action_space = spaces.Discrete(3)
        self.n_states = 3 * 27
        self._stage = 0
        self._keyframes = tuple(keyframe_targets(k) for k in SITUP_KEYFRAMES)

    def teaching_action(self) -> int:
        """Action while a teacher moves the robot: 2, keep the current posture."""
        return 2

    def state_index(self) -> int:
        """The paper's discrete state: stage * 27 + posture (0 .. n_states - 1)."""
        return self._stage * 27 + self.posture_index()

    def reset_model(self) -> np.ndarray:
        self._stage = 0
        return super().reset_model()

    def _target(self, action: int) -> np.ndarray:
        """Joint targets of an action: a keyframe, or the current encoder angles for action 2."""
        return self._keyframes[action] if action < 2 else self.joint_angles()

    def _get_reset_info(self) -> dict[str, Any]:
        return {**super()._get_reset_info(), "state_index": self.state_index()}

    def step(self, action: int) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        a = int(self._check_action(action))
        trace, error = self._advance(lambda: self._start_move(self._target(a), self.move_duration))
        self._stage += 1
        done = self._stage >= len(self.decision_times)
        success = done and error is None and self.is_sitting()
        reward = 1.0 if success else (-1.0 if (done or error) else 0.0)
        info = self._step_info(
            trace,
            error,
            reward_goal=reward,
            is_success=success,
            sitting=self.is_sitting(),
            state_index=self.state_index(),
        )
        return self._get_obs(), reward, done and error is None, error is not None, info
