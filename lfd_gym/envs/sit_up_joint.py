"""Child-humanoid sit-up with continuous joint targets: ``lfd_gym/SitUpJoint-v0`` (deep RL)."""

from __future__ import annotations

from typing import Any

import numpy as np

from lfd_gym.envs.child_humanoid import JointTargetControl
from lfd_gym.envs.sit_up import SitUpBase
from lfd_gym.teachers import SitUpTeacher

#: Joints the agent commands by default: the sagittal joints that the sit-up keyframes move.
DEFAULT_SITUP_JOINTS: tuple[str, ...] = (
    "torso_pitch",
    "l_shoulder_pitch", "r_shoulder_pitch", "l_elbow", "r_elbow",
    "l_hip_pitch", "r_hip_pitch", "l_knee", "r_knee",
)  # fmt: skip

_HEAD_RISE_SCALE = 0.31  # m, head rise of the sitting posture (normalises reward_height)


class SitUpJointEnv(JointTargetControl, SitUpBase):
    """Child-humanoid sit-up with normalised joint-position targets (for deep RL).

    ## Description
    The scene, sensors, supported condition and success test of ``SitUp-v0`` (see ``SitUpEnv``),
    with a continuous action: position targets for ``controlled_joints`` every ``control_dt``
    seconds; the other joints are held at the home keyframe. Episodes last 1.2 s
    (``max_episode_steps`` = 60 at the default 0.02 s control period) after the 0.1 s lead-in
    of ``SitUp-v0``, which the first step's trace includes.

    ## Action Space
    ``Box(-1, 1, (len(controlled_joints),), float32)``: -1 and +1 are the lower and upper limits
    of each joint's range in the MJCF (``env.unwrapped.joint_low/high``); the default joints are
    torso_pitch, l/r_shoulder_pitch, l/r_elbow, l/r_hip_pitch, l/r_knee. An action outside the box
    raises ``ValueError`` (nothing is clipped).

    ## Observation Space
    As ``SitUp-v0``: ``Box(-inf, inf, (60,), float64)``.

    ## Sensor trace
    The channels of ``SitUp-v0``. ``info["sensor_trace"]`` of every reset and step has shape
    (``max_trace_samples``, 11) = (24, 11) at the default ``control_dt``: its first
    ``info["sensor_trace_len"]`` rows are the samples recorded, 24 in the first step (lead-in
    included), 4 in each later one and 1 at a reset, the rows after them 0.0
    (``lfd_gym.wrappers.TRACE_PAD``).

    ## Rewards
    ``reward = reward_height + reward_success + reward_ctrl`` with ``reward_type="dense"``:
    ``reward_height = (head height - lying head height) / 0.31 m`` (about 1 when sitting),
    ``reward_success = 1`` while sitting (the goal posture of ``SitUp-v0``),
    ``reward_ctrl = -ctrl_cost_weight * ||a_t - a_{t-1}||^2``. With ``reward_type="sparse"``
    only ``reward_success``. Each term is in ``info["reward_<term>"]``.

    ## Starting State
    As ``SitUp-v0``.

    ## Episode End
    No termination; the registered ``TimeLimit`` (60 steps = 1.2 s) truncates. A physics blow-up
    truncates with ``info["physics_error"]``. ``info["is_success"]``: sitting at this step.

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
    | ``controlled_joints`` | the 9 sagittal joints | joints in the action |
    | ``control_dt`` | 0.02 | s, a multiple of ``sensor_dt`` |
    | ``reward_type`` | "dense" | "dense" or "sparse" |
    | ``ctrl_cost_weight`` | 0.01 | weight of the action-change penalty |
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
        teacher: SitUpTeacher | None = None,
        controlled_joints: tuple[str, ...] = DEFAULT_SITUP_JOINTS,
        control_dt: float = 0.02,
        reward_type: str = "dense",
        ctrl_cost_weight: float = 0.01,
        reset_noise_scale: float = 0.01,
        render_mode: str | None = None,
        width: int = 480,
        height: int = 480,
    ) -> None:
        super().__init__(
            control_dt=control_dt,
            supported=supported,
            teacher=teacher,
            reset_noise_scale=reset_noise_scale,
            render_mode=render_mode,
            width=width,
            height=height,
        )
        self._init_joint_control(controlled_joints, reward_type, ctrl_cost_weight=ctrl_cost_weight)

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        a = self._action_array(action)
        trace, error = self._advance(lambda: self._command_action(a))
        sitting = error is None and self.is_sitting()
        terms = {"reward_success": float(sitting)}
        change = self._action_change_cost(a)
        if self.reward_type == "dense":
            rise = self.head_height() - self._lying_head_height
            terms["reward_height"] = rise / _HEAD_RISE_SCALE
            terms["reward_ctrl"] = -self.ctrl_cost_weight * change
        reward = float(sum(terms.values()))
        info = self._step_info(trace, error, **terms, is_success=sitting, sitting=sitting)
        return self._get_obs(), reward, False, error is not None, info
