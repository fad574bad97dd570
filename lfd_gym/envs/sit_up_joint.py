"""Child-humanoid sit-up with continuous joint targets: ``lfd_gym/SitUpJoint-v0`` (deep RL)."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

from lfd_gym.envs.child_humanoid import JOINT_NAMES
from lfd_gym.envs.sit_up import HOME_TARGETS, SitUpBase
from lfd_gym.teachers import SitUpTeacher

#: Joints the agent commands by default: the sagittal joints that the sit-up keyframes move.
DEFAULT_SITUP_JOINTS: tuple[str, ...] = (
    "torso_pitch",
    "l_shoulder_pitch", "r_shoulder_pitch", "l_elbow", "r_elbow",
    "l_hip_pitch", "r_hip_pitch", "l_knee", "r_knee",
)  # fmt: skip

_HEAD_RISE_SCALE = 0.31  # m, head rise of the sitting posture (normalises reward_height)


class SitUpJointEnv(SitUpBase):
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
    * v0: initial version.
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
        unknown = [j for j in controlled_joints if j not in JOINT_NAMES]
        if unknown or not controlled_joints or len(set(controlled_joints)) < len(controlled_joints):
            raise ValueError(
                f"controlled_joints must be distinct names from {JOINT_NAMES}, "
                f"got {controlled_joints!r}"
            )
        if reward_type not in ("dense", "sparse"):
            raise ValueError(f"reward_type must be 'dense' or 'sparse', got {reward_type!r}")
        if not (np.isfinite(ctrl_cost_weight) and ctrl_cost_weight >= 0.0):
            raise ValueError(
                f"ctrl_cost_weight must be a finite number >= 0, got {ctrl_cost_weight}"
            )
        super().__init__(
            control_dt=control_dt,
            supported=supported,
            teacher=teacher,
            reset_noise_scale=reset_noise_scale,
            render_mode=render_mode,
            width=width,
            height=height,
        )
        self.controlled_joints = tuple(controlled_joints)
        self.reward_type = reward_type
        self.ctrl_cost_weight = float(ctrl_cost_weight)
        self._act_idx = np.array([JOINT_NAMES.index(j) for j in self.controlled_joints])
        self._act_mid = 0.5 * (self.joint_low + self.joint_high)[self._act_idx]
        self._act_half = 0.5 * (self.joint_high - self.joint_low)[self._act_idx]
        n = len(self.controlled_joints)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(n,), dtype=np.float32)
        self._prev_action = np.zeros(n)

    def home_action(self) -> np.ndarray:
        """The normalised action that holds the home keyframe."""
        return ((HOME_TARGETS[self._act_idx] - self._act_mid) / self._act_half).astype(np.float32)

    def teaching_action(self) -> np.ndarray:
        """Action while a teacher moves the robot: hold the home keyframe."""
        return self.home_action()

    def reset_model(self) -> np.ndarray:
        obs = super().reset_model()
        self._prev_action = self.home_action().astype(np.float64)
        return obs

    def _command(self, a: np.ndarray) -> None:
        target = self._ctrl_ref.copy()
        target[self._act_idx] = self._act_mid + a * self._act_half
        self._set_targets(target)

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        a = np.asarray(self._check_action(action), dtype=np.float64)
        trace, error = self._advance(lambda: self._command(a))
        sitting = error is None and self.is_sitting()
        terms = {"reward_success": float(sitting)}
        if self.reward_type == "dense":
            rise = self.head_height() - self._lying_head_height
            terms["reward_height"] = rise / _HEAD_RISE_SCALE
            change = float(np.sum((a - self._prev_action) ** 2))
            terms["reward_ctrl"] = -self.ctrl_cost_weight * change
        self._prev_action = a
        reward = float(sum(terms.values()))
        info: dict[str, Any] = {
            "sensor_trace": trace,
            **terms,
            "is_success": sitting,
            "sitting": sitting,
        }
        if error is not None:
            info["physics_error"] = error
        if self.render_mode == "human":
            self.render()
        return self._get_obs(), reward, False, error is not None, info
