"""Child-humanoid walk with continuous joint targets: ``lfd_gym/WalkJoint-v0`` (deep RL)."""

from __future__ import annotations

from typing import Any

import numpy as np

from lfd_gym.envs.child_humanoid import JointTargetControl
from lfd_gym.envs.walk import GOAL_CELL, WalkBase, _clip_cell, cell_index
from lfd_gym.teachers import WalkTeacher

#: Joints the agent commands by default: those the walk keyframes move, plus knees and ankles.
DEFAULT_WALK_JOINTS: tuple[str, ...] = (
    "torso_roll",
    "l_hip_pitch", "r_hip_pitch", "l_hip_roll", "r_hip_roll",
    "l_knee", "r_knee", "l_ankle_pitch", "r_ankle_pitch", "l_ankle_roll", "r_ankle_roll",
)  # fmt: skip

_UPRIGHT_LIMIT = np.radians(20.0)  # rad, the fall angle of Walk-v0 (head roll/pitch/yaw)


class WalkJointEnv(JointTargetControl, WalkBase):
    """Child-humanoid walk with normalised joint-position targets (for deep RL).

    ## Description
    The scene, servo gains, sensors, state grid, fall test and supported condition of
    ``Walk-v0`` (see ``WalkEnv``), with a continuous action: position targets for
    ``controlled_joints`` every ``control_dt`` seconds; the other joints are held at the
    home posture of Table II. Episodes last 1.6 s (``max_episode_steps`` = 80 at the default
    0.02 s control period). While supported the reactive leg controller drives the joints (as in
    ``Walk-v0``) and the action has no effect.

    ## Action Space
    ``Box(-1, 1, (len(controlled_joints),), float32)``: -1 and +1 are the lower and upper limits
    of each joint's range in the MJCF (``env.unwrapped.joint_low/high``); the default joints are
    torso_roll, l/r_hip_pitch, l/r_hip_roll, l/r_knee, l/r_ankle_pitch, l/r_ankle_roll. An action
    outside the box raises ``ValueError`` (nothing is clipped).

    ## Observation Space
    As ``Walk-v0``: ``Box(-inf, inf, (63,), float64)``.

    ## Sensor trace
    The channels of ``Walk-v0``. ``info["sensor_trace"]`` of every reset and step has shape
    (``max_trace_samples``, 7) = (4, 7) at the default ``control_dt``: its first
    ``info["sensor_trace_len"]`` rows are the samples recorded, 4 in a step and 1 at a reset,
    the rows after them 0.0 (``lfd_gym.wrappers.TRACE_PAD``).

    ## Rewards
    ``reward = reward_forward + reward_upright + reward_success + reward_ctrl`` with
    ``reward_type="dense"``:
    ``reward_forward = forward_weight * (x_head(t) - x_head(t - control_dt)) / control_dt``
    (forward head speed, m/s),
    ``reward_upright = upright_weight * (1 - max(|roll|, |pitch|) / 20 deg)`` of the head (1 when
    level, 0 at the fall angle),
    ``reward_success = 1`` while the head is in the goal cell s_19 of ``Walk-v0`` and upright,
    ``reward_ctrl = -ctrl_cost_weight * ||a_t - a_{t-1}||^2``. With ``reward_type="sparse"`` only
    ``reward_success``. Each term is in ``info["reward_<term>"]``.

    ## Starting State
    As ``Walk-v0``.

    ## Episode End
    Terminates on a fall (a head Euler angle beyond +-20 degrees, the fail test of ``Walk-v0``);
    otherwise the registered ``TimeLimit`` (80 steps = 1.6 s) truncates. A physics blow-up
    truncates with ``info["physics_error"]``. ``info["is_success"]``: at the goal at this step.

    ## Progress
    ``info["task_progress"]`` (graded, in [0, 1], 1 on success; ``lfd_gym.scores`` normalises
    it): the fraction of the way from the head's reset x to the goal cell's near edge walked
    while upright (after a fall, the value before it); y and z are not graded.

    ## Arguments
    | kwarg | default | meaning |
    |---|---|---|
    | ``supported`` | False | teacher's assistance and the reactive leg controller |
    | ``teacher`` | None | a fixed ``WalkTeacher``; None draws one per episode |
    | ``controlled_joints`` | the 11 leg and torso-roll joints | joints in the action |
    | ``control_dt`` | 0.02 | s, a multiple of ``sensor_dt`` |
    | ``reward_type`` | "dense" | "dense" or "sparse" |
    | ``forward_weight`` | 1.0 | weight of the forward head speed |
    | ``upright_weight`` | 0.1 | weight of the upright term |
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
        teacher: WalkTeacher | None = None,
        controlled_joints: tuple[str, ...] = DEFAULT_WALK_JOINTS,
        control_dt: float = 0.02,
        reward_type: str = "dense",
        forward_weight: float = 1.0,
        upright_weight: float = 0.1,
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
        self._init_joint_control(
            controlled_joints,
            reward_type,
            forward_weight=forward_weight,
            upright_weight=upright_weight,
            ctrl_cost_weight=ctrl_cost_weight,
        )
        self._prev_head_x = 0.0
        self._dt = self.dt

    def reset_model(self) -> np.ndarray:
        obs = super().reset_model()
        self._prev_head_x = float(self._xpos[self._head_id, 0])
        return obs

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        a = self._action_array(action)
        # while supported the reactive controller drives the joints; the action has no effect
        trace, error = self._advance(
            (lambda: None) if self.supported else lambda: self._command_action(a)
        )
        _, fell, cell = self._step_outcome()
        fell = fell and error is None
        # not fell: every sample of the step, the last (now) included, was upright
        success = error is None and not fell and cell == GOAL_CELL
        terms = {"reward_success": float(success)}
        x = float(self._xpos[self._head_id, 0])
        change = self._action_change_cost(a)
        if self.reward_type == "dense":
            terms["reward_forward"] = self.forward_weight * (x - self._prev_head_x) / self._dt
            roll, pitch = self._head_roll_pitch()
            tilt = max(abs(roll), abs(pitch))
            terms["reward_upright"] = self.upright_weight * (1.0 - tilt / _UPRIGHT_LIMIT)
            terms["reward_ctrl"] = -self.ctrl_cost_weight * change
        self._prev_head_x = x
        reward = float(sum(terms.values()))
        info = self._step_info(
            trace, error, **terms, is_success=success, state_index=cell_index(_clip_cell(cell))
        )
        return self._get_obs(), reward, fell, error is not None, info
