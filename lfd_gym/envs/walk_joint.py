"""Child-humanoid walk with continuous joint targets: ``lfd_gym/WalkJoint-v0`` (deep RL)."""

from __future__ import annotations

from typing import Any

import numpy as np

from lfd_gym.envs.child_humanoid import JointTargetControl
from lfd_gym.envs.physics import check_horizon
from lfd_gym.envs.walk import GOAL_BOX, GOAL_CELL, WalkBase, _clip_cell, cell_index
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
    * Superseded by ``lfd_gym/WalkJoint-v1`` (its reward, success test and progress have the task
      as their optimum: ``lfd_gym.exploits``, ``results/exploits``). This id stays registered
      and steps bit for bit as before, so that the results made on it reproduce; Gymnasium
      warns that it is out of date.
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

    def _advance_action(
        self, a: np.ndarray
    ) -> tuple[np.ndarray, str | None, bool, tuple[int, int, int]]:
        """One control step of action ``a``: ``(trace, error, fell, cell)`` (``fell`` only
        without a physics error; the head's raw grid cell after the step)."""
        # while supported the reactive controller drives the joints; the action has no effect
        trace, error = self._advance(
            (lambda: None) if self.supported else lambda: self._command_action(a)
        )
        _, fell, cell = self._step_outcome()
        return trace, error, fell and error is None, cell

    def _upright_reward(self) -> float:
        """``upright_weight (1 - max(|roll|, |pitch|) / 20 deg)`` of the head now."""
        roll, pitch = self._head_roll_pitch()
        tilt = max(abs(roll), abs(pitch))
        return self.upright_weight * (1.0 - tilt / _UPRIGHT_LIMIT)

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        a = self._action_array(action)
        trace, error, fell, cell = self._advance_action(a)
        # not fell: every sample of the step, the last (now) included, was upright
        success = error is None and not fell and cell == GOAL_CELL
        terms = {"reward_success": float(success)}
        x = float(self._xpos[self._head_id, 0])
        change = self._action_change_cost(a)
        if self.reward_type == "dense":
            terms["reward_forward"] = self.forward_weight * (x - self._prev_head_x) / self._dt
            terms["reward_upright"] = self._upright_reward()
            terms["reward_ctrl"] = -self.ctrl_cost_weight * change
        self._prev_head_x = x
        reward = float(sum(terms.values()))
        info = self._step_info(
            trace, error, **terms, is_success=success, state_index=cell_index(_clip_cell(cell))
        )
        return self._get_obs(), reward, fell, error is not None, info


#: Registered horizon of ``WalkJoint-v1`` (``max_episode_steps``): 2.0 s at 50 Hz (v0: 1.6 s).
#: The supported teacher's head enters the goal cell after 1.50-1.62 s and stays 0.4-0.56 s
#: (6 seeds), so its success (0.2 s held) fits; within v0's 1.6 s it would not.
WALK_JOINT_HORIZON = 100


class WalkJointV1Env(WalkJointEnv):
    """``lfd_gym/WalkJoint-v1``: ``WalkJoint-v0``'s scene, action and observation under a reward,
    success test and progress that a fall cannot game.

    Everything of ``WalkJointEnv`` is as documented there except the following.

    ## Rewards
    With ``reward_type="dense"``, per step while upright: ``reward_upright`` as v0 (in
    (0, ``upright_weight``]), ``reward_goal = 1`` while the head is in the goal cell s_19 and
    upright (v0's ``reward_success``), and ``reward_forward = forward_weight (Phi(x_t) -
    Phi(x_{t-1})) / control_dt`` with ``Phi(x) = clip(x - x_0, 0, x_far - x_0)`` of the head's x
    (``x_0`` at the reset, ``x_far`` the goal cell's far edge): forward progress as a potential
    difference (Ng et al. 1999), so that the forward terms of an episode sum to
    ``forward_weight Phi(x_T) / control_dt``. **A fall** terminates, as in v0, and its step
    pays ``reward_forward = -forward_weight Phi(x_{t-1}) / control_dt``: the forward credit of
    the episode is taken back, and no other term (the episode's forward terms sum to 0), so a
    fall is strictly worse than continuing upright (each upright step pays more than 0).
    **Success** terminates and pays ``reward_success = (horizon - t) (upright_weight + 1) +
    forward_weight (Phi(x_far) - Phi(x_t)) / control_dt``: the most that holding the goal to the
    ``horizon`` could pay. No control cost by default (``ctrl_cost_weight = 0``: a negative
    term would let an early fall end a run of costs). With ``reward_type="sparse"`` only
    ``reward_goal`` and ``reward_success``. Each term is in ``info["reward_<term>"]``.

    Gymnasium's locomotion envs settle the same question with ``healthy_reward`` and
    ``terminate_when_unhealthy`` (a constant paid while upright, lost with the fall); here the
    upright term is that healthy reward and the refund makes the forward credit go with it.

    ## Episode End
    Terminates on a fall (a head Euler angle beyond +-20 degrees, v0's test) or on success:
    the head in the goal cell s_19 and upright for ``success_hold`` s (default 0.2 s, 10 steps)
    in a row, so a head falling through the goal cell does not pass. The registered
    ``TimeLimit`` (100 steps = 2.0 s; v0: 80) truncates: the supported teacher's head enters
    the goal cell after 1.50-1.62 s, so v0's 1.6 s left no time to hold it. A physics blow-up
    truncates with ``info["physics_error"]``.

    ## Progress
    ``0.8 f + 0.2 held / success_hold`` while upright, with f v0's fraction of the way to the
    goal cell's near edge and ``held`` the time at the goal so far; 1 on success; **0 after a
    fall**.

    ## Arguments
    Those of ``WalkJoint-v0`` (``ctrl_cost_weight`` default 0.0 here), and ``success_hold``
    (s, a multiple of ``control_dt``, default 0.2) and ``horizon`` (default 100, the registered
    ``max_episode_steps``: set it to the ``TimeLimit`` you use).

    ## Version History
    * v1: forward credit as a potential taken back by a fall, success held for
      ``success_hold``, progress zeroed by a fall, no control cost, 2.0 s episodes (on v0 one
      constant "lean forward" posture fell after ~45 steps with a return of 16-20 and progress
      0.84-1.0, above the demonstration replayed in the learner's condition:
      ``lfd_gym.exploits``).
    * v0: ``WalkJointEnv``.
    """

    def __init__(
        self,
        *,
        ctrl_cost_weight: float = 0.0,
        success_hold: float = 0.2,
        horizon: int = WALK_JOINT_HORIZON,
        **kwargs: Any,
    ) -> None:
        super().__init__(ctrl_cost_weight=ctrl_cost_weight, **kwargs)
        check_horizon(horizon)
        hold_steps = round(float(success_hold) / self.dt) if np.isfinite(success_hold) else 0
        if hold_steps < 1 or not np.isclose(hold_steps * self.dt, success_hold):
            raise ValueError(
                f"success_hold must be a positive multiple of control_dt={self.dt} s, got "
                f"{success_hold!r}"
            )
        self.success_hold = float(success_hold)
        self.horizon = int(horizon)
        self._hold_steps = hold_steps
        self._held = 0
        self._t = 0
        self._phi = 0.0
        self._fallen = False

    def _potential(self, x: float) -> float:
        return min(max(x - self._head_start, 0.0), GOAL_BOX[0][1] - self._head_start)

    def reset_model(self) -> np.ndarray:
        obs = super().reset_model()
        self._held, self._t, self._phi, self._fallen = 0, 0, 0.0, False
        return obs

    def task_progress(self) -> float:
        """v0's fraction f while upright as ``0.8 f + 0.2 held / success_hold``; 1 on success;
        0 after a fall (see the manual)."""
        if self._fallen:
            return 0.0
        if self._held >= self._hold_steps:
            return 1.0
        f = super().task_progress()
        return 0.8 * f + 0.2 * self._held / self._hold_steps

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        a = self._action_array(action)
        trace, error, fell, cell = self._advance_action(a)
        self._t += 1
        goal = error is None and not fell and cell == GOAL_CELL
        self._held = self._held + 1 if goal else 0
        success = self._held >= self._hold_steps
        self._fallen = fell
        x = float(self._xpos[self._head_id, 0])
        phi = self._potential(x)
        terms = {"reward_goal": float(goal), "reward_success": 0.0}
        scale = self.forward_weight / self._dt
        if success:
            far = self._potential(GOAL_BOX[0][1])
            terms["reward_success"] = max(self.horizon - self._t, 0) * (
                self.upright_weight + 1.0
            ) + scale * (far - phi)
            if self.reward_type == "sparse":
                terms["reward_success"] = float(max(self.horizon - self._t, 0))
        if self.reward_type == "dense":
            if fell:
                terms["reward_forward"] = -scale * self._phi
                terms["reward_upright"] = 0.0
            else:
                terms["reward_forward"] = scale * (phi - self._phi)
                terms["reward_upright"] = self._upright_reward()
            terms["reward_ctrl"] = -self.ctrl_cost_weight * self._action_change_cost(a)
        else:
            self._action_change_cost(a)  # keeps the previous action, as v0
        self._phi = phi
        self._prev_head_x = x
        reward = float(sum(terms.values()))
        info = self._step_info(
            trace, error, **terms, is_success=success, state_index=cell_index(_clip_cell(cell))
        )
        return self._get_obs(), reward, fell or success, error is not None, info
