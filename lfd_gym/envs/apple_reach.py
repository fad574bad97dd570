"""Apple reach-to-grasp with a six-axis industrial arm: ``lfd_gym/AppleReach-v0``.

Paper: *Integrating simulation with robotic learning from demonstration* (the "apple paper"):
a Motoman UP6 learns a reach-to-grasp of an artificial apple from human wrist demonstrations,
first in simulation, then on the hardware. This module is the "hardware": our own MJCF of an arm
of the UP6's size and reach (``lfd_gym/assets/apple_reach.xml`` and its includes) with a
two-finger gripper, in front of an artificial tree from which the apple hangs by a breakable
stem. The learners (``baselines.apple_stages``) drive it through its Cartesian controller.

What is hand-written here and why: the damped-least-squares controller (a few lines around
``mujoco.mj_jacSite``), the stem-break test (the paper's "apples are connected to the
artificial tree such that pulling them from the branch detaches them"), and the sensor-recording
loop of the lfd-gym sensor-trace contract; the rest is MuJoCo and Gymnasium's ``MujocoEnv``.
The loop does a few scalar operations per sensor sample so that the environment runs at >= 90 %
of raw ``mj_step`` throughput (``benchmarks/env_step.py``).
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from typing import Any

import mujoco
import numpy as np
from gymnasium import spaces
from gymnasium.envs.mujoco import MujocoEnv

from lfd_gym.envs.child_humanoid import ASSET_DIR
from lfd_gym.envs.physics import (
    WARNING_SLICE,
    ExactCopy,
    check_box_action,
    check_horizon,
    instability_error,
    refuse_kwargs,
)
from lfd_gym.envs.sampling import pad_trace, sample_clock
from lfd_gym.envs.task_progress import fraction_toward

#: The arm's axes, in actuator order (S-L-U-R-B-T, as on the Motoman UP6).
ARM_JOINTS: tuple[str, ...] = ("s", "l", "u", "r", "b", "t")
#: Sensor-trace channels: joint encoders (rad), finger encoders (m), wrist force (N, sensor
#: frame) and torque (N m).
APPLE_REACH_SENSORS: tuple[str, ...] = (
    "enc_s", "enc_l", "enc_u", "enc_r", "enc_b", "enc_t",
    "enc_finger_left", "enc_finger_right",
    "wrist_force_x", "wrist_force_y", "wrist_force_z",
    "wrist_torque_x", "wrist_torque_y", "wrist_torque_z",
)  # fmt: skip

#: Home posture (rad): arm folded, gripper horizontal, grasp site at about (0.57, 0, 0.57) m.
HOME_QPOS = np.radians([0.0, -35.0, 80.0, 0.0, -45.0, 0.0])
FLOOR_HEIGHT = -0.30  # m, the floor in the robot-base frame (the arm stands on a pedestal)
#: Default apple: centre (m, robot-base frame; 1.15 m above the floor) and stem direction.
DEFAULT_APPLE_POSITION = np.array([0.90, 0.0, 0.85])
DEFAULT_STEM_DIRECTION = np.array([0.0, 0.0, 1.0])
#: Randomisation region of the apple centre (m, robot base; 1.0 to 1.3 m above the floor).
APPLE_REGION_LOW = np.array([0.80, -0.20, 0.70])
APPLE_REGION_HIGH = np.array([1.00, 0.20, 1.00])
STEM_MAX_TILT_DEG = 20.0  # deg, stem direction within this angle of vertical (uniform on the cap)

APPLE_RADIUS = 0.04  # m
_STEM_TOP = 0.07  # m, apple centre to stem-branch junction along the stem
_FINGER_OPEN = 0.062  # m, finger inner-face offset from the centre when fully open
_FINGER_SPEED = 0.1  # m/s, finger speed at |gripper command| = 1
_DROPPED_DISTANCE = 0.10  # m, a detached apple this far from the grasp site is lost
_SPEED_LIMITS = np.radians([140.0, 160.0, 170.0, 335.0, 340.0, 500.0])  # rad/s, UP6 axis speeds
_INV_SPEED_LIMITS = 1.0 / _SPEED_LIMITS
_INV_SPEED_LIMITS_LIST = _INV_SPEED_LIMITS.tolist()

# Contact codes of geoms (bit flags); a contact's code is the OR of its two geoms'.
_APPLE, _LEFT, _RIGHT, _PALM, _TREE = 1, 2, 4, 8, 16
_TREE_GEOMS = ("trunk", "branch_main", "branch_upper", "twig")


def _quat_z_to(direction: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of the smallest rotation taking +z to ``direction``."""
    s = direction / np.linalg.norm(direction)
    axis = np.cross([0.0, 0.0, 1.0], s)
    sin = np.linalg.norm(axis)
    angle = math.atan2(sin, s[2])
    if sin < 1e-12:
        return np.array([1.0, 0.0, 0.0, 0.0]) if s[2] > 0 else np.array([0.0, 1.0, 0.0, 0.0])
    q = np.zeros(4)
    mujoco.mju_axisAngle2Quat(q, axis / sin, angle)
    return q


class AppleReachEnv(ExactCopy, MujocoEnv):
    """Reach to grasp an apple hanging from a tree with a six-axis industrial arm.

    ## Description
    Our own MJCF of a six-axis arm of the Motoman UP6's size (S-L-U-R-B-T axes, wrist centre
    up to 1.38 m from the S axis; UP6 joint ranges and axis speeds, see
    ``assets/industrial_arm_body.xml``), its base at the origin of the robot-base frame (x
    towards the tree, z up) on a 0.30 m pedestal, with a two-finger parallel gripper and a
    wrist force-torque sensor. An apple (radius 4 cm, 0.2 kg) hangs from a twig of an
    artificial tree by a 3 cm stem. The arm must bring the gripper to a grasp pose around the
    apple and close the fingers on it without knocking the apple off or tearing out its stem
    (the stem must stay on the fruit for it to count, as the paper says).

    **Stem model.** A soft weld equality (``"stem"``, solref 0.01 s) holds the apple at the
    twig, anchored at the stem-branch junction; its constraint force gives the junction's load:
    the pull along the stem T (N) and the bending moment M about the junction (N m). It is
    tested every sensor sample (5 ms) at which anything touches anything (only a contact can
    load the junction beyond the apple's weight, 2 N and at most 0.05 N m; ``reset`` refuses
    thresholds below that). If ``T >= tear_force`` (25 N, a hard pull along the stem) the stem
    is torn out of the fruit: the apple comes off *without* its stem
    (``info["stem_intact"] = False``; the stem is left on the twig). Else if
    ``M >= detach_moment`` (0.6 N m, a bending or twisting load, the paper's "wrist motion that
    applies shear force against the peduncle") the abscission layer separates: the apple comes
    off *with* its stem (a harvest). Either way the env deactivates the weld
    (``data.eq_active``); ``reset`` re-attaches it. So a straight hard pull damages the fruit,
    a bend or twist of the grasped apple picks it, and a knock with the open gripper drops it.

    ## Action Space
    ``Box(-1, 1, (7,), float32)``, an end-effector command held for ``control_dt`` seconds:

    | index | meaning | scale |
    |---|---|---|
    | 0-2 | linear velocity of the grasp site, robot-base x, y, z | x ``max_linear_speed`` m/s |
    | 3-5 | angular velocity of the gripper, robot-base x, y, z | x ``max_angular_speed`` rad/s |
    | 6 | gripper: +1 closes, -1 opens (finger speed 0.1 m/s at +-1) | |

    **Controller.** Damped least squares on the grasp-site Jacobian ``J`` (6 x 6, arm joints
    s, l, u, r, b, t; ``mujoco.mj_jacSite``): ``qdot = J^T (J J^T + lambda^2 I)^-1 [v; w]``
    with ``lambda = ik_damping``, scaled down uniformly if any axis would exceed the UP6's
    axis speed (140, 160, 170, 335, 340, 500 deg/s). Each axis servo integrates ``qdot`` into
    its position reference (MuJoCo ``intvelocity``, kept within the joint range, so the arm
    stops at a joint limit) and tracks it stiffly; gravity is compensated. The Jacobian is
    evaluated once per step. Actions outside the box raise ``ValueError`` (nothing is clipped).

    ## Observation Space
    ``Box(-inf, inf, (35,), float64)``:

    | index | meaning |
    |---|---|
    | 0-5 | joint angles s, l, u, r, b, t (rad) |
    | 6-11 | joint velocities (rad/s) |
    | 12-14 | grasp-site position (m, robot base) |
    | 15-17, 18-20 | gripper approach axis and "up" axis (unit vectors, robot base) |
    | 21, 22 | finger opening (m, between the inner faces) and its rate (m/s) |
    | 23-25 | apple centre in the gripper frame (m: up, closing, approach) |
    | 26-28 | stem direction (apple -> branch) in the gripper frame |
    | 29-32 | contact flags: left finger-apple, right finger-apple, palm-apple, arm-tree |
    | 33, 34 | stem attached to the tree, stem intact on the fruit (1 / 0) |

    ## Sensor trace
    ``sensor_names`` = ``APPLE_REACH_SENSORS``: the six joint encoders (rad), the two finger
    encoders (m) and the wrist force (N) and torque (N m) in the sensor frame (the gripper
    body's: x the approach axis; untared, so it carries the gripper's 0.9 kg), every
    ``sensor_dt = 0.005`` s (physics step 1 ms). ``info["sensor_trace"]`` of every reset and
    step has shape ``(max_trace_samples, 14)``, ``max_trace_samples = control_dt / 0.005``: its
    first ``info["sensor_trace_len"]`` rows are the samples recorded (all of a step's, fewer
    after a physics blow-up, 1 at a reset), the rows after them 0.0
    (``lfd_gym.wrappers.TRACE_PAD``).

    ## Rewards
    ``reward = reward_reach + reward_orient + reward_grasp + reward_success + reward_damage +
    reward_ctrl``:
    ``reward_reach = -reach_weight * |p_grasp - p_apple|`` (m);
    ``reward_orient = -orient_weight * angle(gripper up, stem) / pi``;
    ``reward_grasp = grasp_reward`` while both fingers touch the apple and its stem is intact;
    ``reward_success = success_bonus`` on a success step;
    ``reward_damage = -damage_penalty`` when the fruit is lost (stem torn, or the apple off the
    tree and more than 0.1 m from the grasp site);
    ``reward_ctrl = -ctrl_cost_weight * |a|^2``. Each term is in ``info["reward_<term>"]``.

    ## Starting State
    Arm at ``HOME_QPOS`` (each axis perturbed by U(-``reset_noise_scale``, +) rad), gripper
    open, at rest. With ``randomize_apple=True`` the apple centre is uniform in the box
    x in [0.80, 1.00], y in [-0.20, 0.20], z in [0.70, 1.00] m (robot base; 1.0 to 1.3 m above
    the floor; reachable with the gripper horizontal from the front and from either side) and
    the stem direction uniform on the cap within 20 deg of vertical; otherwise the apple hangs
    at (0.90, 0.00, 0.85) m with a vertical stem.
    ``reset(options={"apple_position": p, "stem_direction": s})`` sets them (within the
    region, else ``ValueError``). ``info["apple_position"]``,
    ``info["stem_direction"]`` report them.

    ## Episode End
    ``info["is_success"]``: the grasp site within ``position_tolerance`` (0.02 m) of the apple
    centre, the gripper's up axis within ``orientation_tolerance_deg`` (25 deg) of the stem
    direction (the fingers close around the fruit's equator, a pose from which the wrist can
    twist the apple off), both fingers touching the apple and the stem intact on the fruit.
    Terminates on success (if ``terminate_on_success``) or when the fruit is lost. The
    registered ``TimeLimit`` (200 steps = 10 s) truncates; a physics blow-up truncates with
    ``info["physics_error"]``.

    ## Progress
    ``info["task_progress"]`` (graded, in [0, 1], 1 exactly on success; ``lfd_gym.scores``
    normalises it): the mean of the success test's three conditions, the grasp site's way from
    its reset distance to within ``position_tolerance`` of the apple, the orientation error's
    way to within ``orientation_tolerance``, and ``grasped``.

    ## Arguments
    | kwarg | default | meaning |
    |---|---|---|
    | ``supported`` | False | the teacher steadies the apple: the stem cannot break |
    | ``randomize_apple`` | True | random apple pose on reset (else the default apple) |
    | ``control_dt`` | 0.05 | s, a multiple of ``sensor_dt`` |
    | ``max_linear_speed`` | 0.25 | m/s at action 1 |
    | ``max_angular_speed`` | 1.0 | rad/s at action 1 |
    | ``ik_damping`` | 0.05 | lambda of the damped least squares |
    | ``position_tolerance`` | 0.02 | m, success |
    | ``orientation_tolerance_deg`` | 25.0 | deg, success |
    | ``tear_force`` | 25.0 | N, pull that tears the stem out of the fruit |
    | ``detach_moment`` | 0.6 | N m, bending moment that detaches the stem from the twig |
    | ``terminate_on_success`` | True | end the episode on success |
    | ``reach_weight``, ``orient_weight`` | 1.0, 0.5 | reward weights |
    | ``grasp_reward``, ``success_bonus``, ``damage_penalty`` | 1.0, 10.0, 10.0 | reward terms |
    | ``ctrl_cost_weight`` | 0.01 | weight of the action penalty |
    | ``reset_noise_scale`` | 0.01 | rad, uniform joint noise at reset |
    | ``render_mode``, ``width``, ``height``, ``camera_name`` | None, 480, 480, "side" | |

    ## Version History
    * v0: initial version. Issue 19 (same id, same results): ``info["sensor_trace"]`` padded to
      a fixed shape with ``info["sensor_trace_len"]``; pickle and deepcopy exact. Later (same
      id: the same observations, rewards, flags and recorded rows): the padding rows are 0.0,
      not NaN, so that equal infos compare equal under Gymnasium's ``data_equivalence``.
    * Superseded by ``lfd_gym/AppleReach-v1`` (its reward, success test and progress have the task
      as their optimum: ``lfd_gym.exploits``, ``results/exploits``). This id stays registered
      and steps bit for bit as before, so that the results made on it reproduce; Gymnasium
      warns that it is out of date.
    """

    metadata = {"render_modes": ["human", "rgb_array", "depth_array"]}  # noqa: RUF012
    #: seconds between two recorded sensor samples
    sensor_dt: float = 0.005

    def __init__(
        self,
        *,
        supported: bool = False,
        randomize_apple: bool = True,
        control_dt: float = 0.05,
        max_linear_speed: float = 0.25,
        max_angular_speed: float = 1.0,
        ik_damping: float = 0.05,
        position_tolerance: float = 0.02,
        orientation_tolerance_deg: float = 25.0,
        tear_force: float = 25.0,
        detach_moment: float = 0.6,
        terminate_on_success: bool = True,
        reach_weight: float = 1.0,
        orient_weight: float = 0.5,
        grasp_reward: float = 1.0,
        success_bonus: float = 10.0,
        damage_penalty: float = 10.0,
        ctrl_cost_weight: float = 0.01,
        reset_noise_scale: float = 0.01,
        render_mode: str | None = None,
        width: int = 480,
        height: int = 480,
        camera_name: str = "side",
    ) -> None:
        for name, value in (("supported", supported), ("randomize_apple", randomize_apple),
                            ("terminate_on_success", terminate_on_success)):  # fmt: skip
            if not isinstance(value, bool | np.bool_):
                raise TypeError(f"{name} must be a bool, got {value!r}")
        for name, value in (
            ("max_linear_speed", max_linear_speed), ("max_angular_speed", max_angular_speed),
            ("position_tolerance", position_tolerance), ("tear_force", tear_force),
            ("orientation_tolerance_deg", orientation_tolerance_deg),
            ("detach_moment", detach_moment), ("control_dt", control_dt),
        ):  # fmt: skip
            if not (np.isfinite(value) and value > 0.0):
                raise ValueError(f"{name} must be a positive finite number, got {value!r}")
        for name, value in (
            ("ik_damping", ik_damping), ("reach_weight", reach_weight),
            ("orient_weight", orient_weight), ("grasp_reward", grasp_reward),
            ("success_bonus", success_bonus), ("damage_penalty", damage_penalty),
            ("ctrl_cost_weight", ctrl_cost_weight), ("reset_noise_scale", reset_noise_scale),
        ):  # fmt: skip
            if not (np.isfinite(value) and value >= 0.0):
                raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
        obs_space = spaces.Box(-np.inf, np.inf, shape=(35,), dtype=np.float64)
        super().__init__(
            os.path.join(ASSET_DIR, "apple_reach.xml"),
            frame_skip=1,
            observation_space=obs_space,
            render_mode=render_mode,
            width=width,
            height=height,
            camera_name=camera_name,
        )
        m = self.model
        self._substeps, self._samples_per_step = sample_clock(
            float(m.opt.timestep), self.sensor_dt, control_dt
        )
        self.frame_skip = self._substeps * self._samples_per_step
        #: The most rows one step's ``info["sensor_trace"]`` can have.
        self.max_trace_samples = self._samples_per_step
        self.metadata = {**self.metadata, "render_fps": round(1.0 / self.dt)}
        self.action_space = spaces.Box(-1.0, 1.0, shape=(7,), dtype=np.float32)

        self.supported = bool(supported)
        self.randomize_apple = bool(randomize_apple)
        self.terminate_on_success = bool(terminate_on_success)
        self.max_linear_speed = float(max_linear_speed)
        self.max_angular_speed = float(max_angular_speed)
        self.ik_damping = float(ik_damping)
        self.position_tolerance = float(position_tolerance)
        self.orientation_tolerance = math.radians(orientation_tolerance_deg)
        self.tear_force = math.inf if self.supported else float(tear_force)
        self.detach_moment = math.inf if self.supported else float(detach_moment)
        self.reach_weight = float(reach_weight)
        self.orient_weight = float(orient_weight)
        self.grasp_reward = float(grasp_reward)
        self.success_bonus = float(success_bonus)
        self.damage_penalty = float(damage_penalty)
        self.ctrl_cost_weight = float(ctrl_cost_weight)
        self.reset_noise_scale = float(reset_noise_scale)

        # Indices into the model.
        self._arm_qpos = np.array([m.jnt_qposadr[m.joint(j).id] for j in ARM_JOINTS])
        self._arm_dof = np.array([m.jnt_dofadr[m.joint(j).id] for j in ARM_JOINTS])
        self.joint_low = m.jnt_range[[m.joint(j).id for j in ARM_JOINTS], 0].copy()
        self.joint_high = m.jnt_range[[m.joint(j).id for j in ARM_JOINTS], 1].copy()
        self._finger_qpos = np.array(
            [m.jnt_qposadr[m.joint(f).id] for f in ("finger_left", "finger_right")]
        )
        self._finger_dof = np.array(
            [m.jnt_dofadr[m.joint(f).id] for f in ("finger_left", "finger_right")]
        )
        apple_joint = m.joint("apple").id
        self._apple_qpos = int(m.jnt_qposadr[apple_joint])
        self._apple_dof = int(m.jnt_dofadr[apple_joint])
        self._apple_body = m.body("apple").id
        self._grasp_site = m.site("grasp").id
        self._twig_mocap = int(m.body_mocapid[m.body("twig").id])
        self._stem_eq = m.equality("stem").id
        if m.neq != 1 or self._stem_eq != 0:
            # The break test reads rows 0..5 of efc_force: equality rows come first, and the
            # stem weld must be the only equality constraint.
            raise RuntimeError("apple_reach.xml must hold exactly one equality, the stem weld")
        self._stem_geom = m.geom("stem").id
        self._stub_geom = m.geom("stem_stub").id
        self._stem_rgba = m.geom_rgba[self._stem_geom].copy()
        self._stub_rgba = m.geom_rgba[self._stub_geom].copy()
        self._arm_act = np.array([m.actuator(j).id for j in ARM_JOINTS])
        self._finger_act = np.array([m.actuator(f).id for f in ("finger_left", "finger_right")])
        if list(self._arm_act) + list(self._finger_act) != list(range(8)):
            raise RuntimeError("apple_reach.xml: actuators must be s, l, u, r, b, t, fingers")
        code = np.zeros(m.ngeom, dtype=np.int64)
        code[m.geom("apple").id] = _APPLE
        code[m.geom("finger_left").id] = _LEFT
        code[m.geom("finger_right").id] = _RIGHT
        code[m.geom("palm").id] = _PALM
        for g in _TREE_GEOMS:
            code[m.geom(g).id] = _TREE
        self._geom_code = code
        if m.nsensordata != len(APPLE_REACH_SENSORS) + 1:
            raise RuntimeError("apple_reach.xml sensors do not match APPLE_REACH_SENSORS")
        if list(self._arm_dof) != list(range(6)):
            raise RuntimeError("apple_reach.xml: the arm's joints must be the first six dofs")
        self._jac = np.zeros((6, m.nv))
        self._ik_y = np.empty(6)
        self._bind_views()  # _sensordata, _grasp_xpos, ...: views of self.data (_mj_views)
        self._obs = np.zeros(35)
        self._ik_reg = self.ik_damping**2 * np.eye(6)
        self._twist_scale = np.repeat([self.max_linear_speed, self.max_angular_speed], 3)

        # Episode state.
        self.stem_attached = True
        self.stem_intact = True
        self._stem_dir = DEFAULT_STEM_DIRECTION.copy()
        self._apple_start = DEFAULT_APPLE_POSITION.copy()
        self._options: Mapping[str, Any] | None = None
        self._break_time: float | None = None
        self._clock_start = 0.0

    def _mj_views(self) -> dict[str, Any]:
        """Views of MjData arrays of fixed size, read in the hot loop (``ExactCopy`` rebuilds
        them on a copy's ``MjData``)."""
        d = self.data
        return {
            "_sensordata": d.sensordata,
            "_warning_counts": d.warning.number[WARNING_SLICE],
            "_qpos_arm": d.qpos[:6],
            "_qvel_arm": d.qvel[:6],
            "_grasp_xpos": d.site_xpos[self._grasp_site],
            "_grasp_xmat": d.site_xmat[self._grasp_site].reshape(3, 3),
            "_apple_xpos": d.xpos[self._apple_body],
            "_apple_xmat": d.xmat[self._apple_body].reshape(3, 3),
        }

    # ------------------------------------------------------------------ contract
    @property
    def sensor_names(self) -> tuple[str, ...]:
        """Names of the sensor-trace channels (``APPLE_REACH_SENSORS``)."""
        return APPLE_REACH_SENSORS

    # ------------------------------------------------------------------ readouts
    def joint_angles(self) -> np.ndarray:
        """Encoder angles of the six axes (rad, ``ARM_JOINTS`` order)."""
        return self.data.qpos[self._arm_qpos].copy()

    def joint_velocities(self) -> np.ndarray:
        """Angular velocities of the six axes (rad/s)."""
        return self.data.qvel[self._arm_dof].copy()

    def grasp_position(self) -> np.ndarray:
        """Position of the grasp site, between the fingers (m, robot-base frame)."""
        return self.data.site_xpos[self._grasp_site].copy()

    def grasp_rotation(self) -> np.ndarray:
        """Gripper frame, ``array, shape (3, 3)``: columns up, closing, approach (robot base)."""
        return self.data.site_xmat[self._grasp_site].reshape(3, 3).copy()

    def apple_position(self) -> np.ndarray:
        """Centre of the apple (m, robot-base frame)."""
        return self.data.xpos[self._apple_body].copy()

    def stem_direction(self) -> np.ndarray:
        """Unit vector along the stem, from the apple towards the branch (the apple's z axis)."""
        return self.data.xmat[self._apple_body].reshape(3, 3)[:, 2].copy()

    def finger_opening(self) -> float:
        """Distance between the fingers' inner faces (m)."""
        return float(self.data.qpos[self._finger_qpos].sum())

    def contact_flags(self) -> np.ndarray:
        """Contacts now: left finger-apple, right finger-apple, palm-apple, arm-tree (0/1)."""
        d = self.data
        if d.ncon == 0:
            return np.zeros(4)
        g = d.contact.geom
        c = self._geom_code[g[:, 0]] | self._geom_code[g[:, 1]]
        return np.array([
            (c == _APPLE | _LEFT).any(), (c == _APPLE | _RIGHT).any(),
            (c == _APPLE | _PALM).any(), (c & _TREE).any(),
        ], dtype=np.float64)  # fmt: skip

    def grasp_errors(self) -> tuple[float, float]:
        """``(distance, angle)``: grasp site to apple centre (m), gripper up axis to stem (rad)."""
        ax, ay, az = self._apple_xpos.tolist()
        gx, gy, gz = self._grasp_xpos.tolist()
        R = self._grasp_xmat.ravel().tolist()  # row-major 3 x 3: the up axis is column 0
        A = self._apple_xmat.ravel().tolist()  # the stem is column 2
        cos = R[0] * A[2] + R[3] * A[5] + R[6] * A[8]
        dist = math.sqrt((ax - gx) ** 2 + (ay - gy) ** 2 + (az - gz) ** 2)
        return dist, math.acos(min(1.0, max(-1.0, cos)))

    def junction_load(self) -> tuple[float, float]:
        """``(pull, moment)`` on the stem-branch junction: N along the stem, N m (0 if off)."""
        if not self.stem_attached:
            return 0.0, 0.0
        f = self.data.efc_force[:6]
        # Rows 0-2: the force the apple exerts on the junction (world frame); rows 3-5 are
        # twice the moment (MuJoCo's weld uses the quaternion's vector part as the residual).
        pull = -float(f[:3] @ self._stem_dir)
        return pull, 0.5 * float(np.linalg.norm(f[3:6]))

    def is_grasped(self, flags: np.ndarray | None = None) -> bool:
        """Both fingers touch the apple."""
        flags = self.contact_flags() if flags is None else flags
        return bool(flags[0] and flags[1])

    # ------------------------------------------------------------------ controller
    def joint_velocity_command(self, twist: np.ndarray) -> np.ndarray:
        """Damped-least-squares joint velocities (rad/s) for a grasp-site twist ``[v; w]``.

        ``qdot = J^T (J J^T + lambda^2 I)^-1 twist`` with the 6 x 6 Jacobian of the grasp site
        over the arm axes (``mujoco.mj_jacSite``; the 6 x 6 system is solved by MuJoCo's
        Cholesky routines), scaled down uniformly to the axis speed limits.
        """
        jac = self._jac
        mujoco.mj_jacSite(self.model, self.data, jac[:3], jac[3:], self._grasp_site)
        J = jac[:, :6]  # the arm's dofs are the first six (checked in __init__)
        A = J @ J.T
        A += self._ik_reg
        mujoco.mju_cholFactor(A, 0.0)
        y = self._ik_y
        mujoco.mju_cholSolve(y, A, np.ascontiguousarray(twist, dtype=np.float64))
        qdot = J.T @ y
        excess = max(abs(q) * s for q, s in zip(qdot.tolist(), _INV_SPEED_LIMITS_LIST, strict=True))
        return qdot / excess if excess > 1.0 else qdot

    # ------------------------------------------------------------------ physics loop
    def _simulate(self, n_samples: int) -> tuple[np.ndarray, str | None]:
        """Advance ``n_samples`` sensor periods, testing the stem after each; return the trace.

        The stem test (see the manual) reads the weld's constraint force, rows 0-5 of
        ``efc_force``: rows 0-2 are the force the apple exerts on the junction (world frame),
        rows 3-5 twice the moment about it (MuJoCo's weld residual is the quaternion's vector
        part, half the rotation angle). Only a contact can load the junction beyond the apple's
        weight (the apple touches nothing but the gripper, the arm and the floor), so samples
        without any contact skip the test; ``reset`` tests the weight's load once.
        """
        m, d = self.model, self.data
        raw = np.empty((n_samples, m.nsensordata))
        substeps, sensordata = self._substeps, self._sensordata
        sx, sy, sz = self._stem_dir.tolist()
        tear, moment2 = self.tear_force, 4.0 * self.detach_moment**2
        attached = self.stem_attached
        for i in range(n_samples):
            mujoco.mj_step(m, d, substeps)
            raw[i] = sensordata
            if attached and d.ncon:
                fx, fy, fz, mx, my, mz = d.efc_force[:6].tolist()
                if -(fx * sx + fy * sy + fz * sz) >= tear:
                    self._break_stem(torn=True)
                    attached = False
                elif mx * mx + my * my + mz * mz >= moment2:
                    self._break_stem(torn=False)
                    attached = False
        error = self._physics_error()
        if error is not None:
            # MuJoCo resets the state (its clock included) on a bad qpos/qvel/qacc: keep the
            # samples before the clock fell behind.
            expected = self._clock_start + self.sensor_dt * np.arange(1, n_samples + 1)
            behind = np.flatnonzero(raw[:, -1] < expected - 0.5 * self.sensor_dt)
            raw = raw[: int(behind[0]) if behind.size else n_samples]
        self._clock_start = d.time
        return raw[:, :-1], error

    def _break_stem(self, *, torn: bool) -> None:
        m = self.model
        self.data.eq_active[self._stem_eq] = 0
        self.stem_attached = False
        self._break_time = float(self.data.time)
        if torn:
            self.stem_intact = False
            m.geom_rgba[self._stem_geom, 3] = 0.0
            m.geom_rgba[self._stub_geom, 3] = 1.0

    def _physics_error(self) -> str | None:
        return instability_error(self._warning_counts, self.data.time)

    def _check_action(self, action: object) -> np.ndarray:
        """Return ``action`` as float64; ``ValueError`` naming the space unless it is in it.

        Finite numbers of shape (7,) within [-1, 1] (NaN fails the bound test); nothing is
        clipped.
        """
        return check_box_action(action, self.action_space)

    # ------------------------------------------------------------------ episode
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset; ``options`` may set ``"apple_position"`` and ``"stem_direction"``."""
        if options is not None:
            unknown = set(options) - {"apple_position", "stem_direction"}
            if unknown:
                raise ValueError(
                    f"options {sorted(unknown)} not understood; expected 'apple_position' "
                    "and/or 'stem_direction'"
                )
        self._options = options
        return super().reset(seed=seed, options=options)

    def _apple_pose(self) -> tuple[np.ndarray, np.ndarray]:
        rng = self.np_random
        if self.randomize_apple:
            pos = rng.uniform(APPLE_REGION_LOW, APPLE_REGION_HIGH)
            cos_tilt = rng.uniform(math.cos(math.radians(STEM_MAX_TILT_DEG)), 1.0)
            azimuth = rng.uniform(0.0, 2.0 * math.pi)
            sin_tilt = math.sqrt(1.0 - cos_tilt * cos_tilt)
            stem = np.array([sin_tilt * math.cos(azimuth), sin_tilt * math.sin(azimuth), cos_tilt])
        else:
            pos, stem = DEFAULT_APPLE_POSITION.copy(), DEFAULT_STEM_DIRECTION.copy()
        opts = self._options or {}
        if "apple_position" in opts:
            pos = np.asarray(opts["apple_position"], dtype=np.float64)
            if (
                pos.shape != (3,)
                or not np.isfinite(pos).all()
                or (pos < APPLE_REGION_LOW - 1e-9).any()
                or (pos > APPLE_REGION_HIGH + 1e-9).any()
            ):
                raise ValueError(
                    f"options['apple_position'] must be a point (m) in the box "
                    f"{APPLE_REGION_LOW.tolist()} .. {APPLE_REGION_HIGH.tolist()}, got {pos}"
                )
        if "stem_direction" in opts:
            stem = np.asarray(opts["stem_direction"], dtype=np.float64)
            norm = float(np.linalg.norm(stem)) if stem.shape == (3,) else 0.0
            if not (np.isfinite(norm) and norm > 0) or (
                stem[2] / norm < math.cos(math.radians(STEM_MAX_TILT_DEG)) - 1e-9
            ):
                raise ValueError(
                    "options['stem_direction'] must be a vector of shape (3,) within "
                    f"{STEM_MAX_TILT_DEG} deg of vertical (+z), got {stem}"
                )
            stem = stem / norm
        return pos, stem

    def reset_model(self) -> np.ndarray:
        m, d = self.model, self.data
        pos, stem = self._apple_pose()
        quat = _quat_z_to(stem)
        qpos = self.init_qpos.copy()
        noise = self.np_random.uniform(-self.reset_noise_scale, self.reset_noise_scale, size=6)
        qpos[self._arm_qpos] = np.clip(HOME_QPOS + noise, self.joint_low, self.joint_high)
        qpos[self._finger_qpos] = _FINGER_OPEN
        qpos[self._apple_qpos : self._apple_qpos + 3] = pos
        qpos[self._apple_qpos + 3 : self._apple_qpos + 7] = quat
        d.qpos[:] = qpos
        d.qvel[:] = 0.0
        d.act[self._arm_act] = qpos[self._arm_qpos]
        d.act[self._finger_act] = _FINGER_OPEN
        d.ctrl[:] = 0.0
        d.mocap_pos[self._twig_mocap] = pos + _STEM_TOP * stem
        d.mocap_quat[self._twig_mocap] = quat
        d.eq_active[self._stem_eq] = 1
        m.geom_rgba[self._stem_geom] = self._stem_rgba
        m.geom_rgba[self._stub_geom] = self._stub_rgba
        self.stem_attached = True
        self.stem_intact = True
        self._break_time = None
        self._stem_dir = stem
        self._apple_start = pos
        mujoco.mj_forward(m, d)
        self._errors0 = self.grasp_errors()
        self._clock_start = float(d.time)
        pull, moment = self.junction_load()
        if pull >= self.tear_force or moment >= self.detach_moment:
            raise ValueError(
                f"tear_force={self.tear_force} N / detach_moment={self.detach_moment} N m are "
                f"below the hanging apple's own load ({pull:.2f} N, {moment:.3f} N m)"
            )
        return self._get_obs()

    def _get_reset_info(self) -> dict[str, Any]:
        return {
            "sensor_trace": pad_trace(self._sensordata[None, :-1].copy(), self.max_trace_samples),
            "sensor_trace_len": 1,
            "is_success": False,
            "task_progress": self.task_progress(False),
            "grasped": False,
            "stem_attached": True,
            "stem_intact": True,
            "apple_position": self._apple_start.copy(),
            "stem_direction": self._stem_dir.copy(),
        }

    def _get_obs(self, flags: np.ndarray | None = None) -> np.ndarray:
        d, o = self.data, self._obs
        R, p = self._grasp_xmat, self._grasp_xpos  # views of MjData (set in __init__)
        o[0:6] = self._qpos_arm
        o[6:12] = self._qvel_arm
        o[12:15] = p
        o[15:18] = R[:, 2]
        o[18:21] = R[:, 0]
        fq, fv = self._finger_qpos, self._finger_dof
        qpos, qvel = d.qpos, d.qvel
        o[21] = qpos[fq[0]] + qpos[fq[1]]
        o[22] = qvel[fv[0]] + qvel[fv[1]]
        o[23:26] = (self._apple_xpos - p) @ R
        o[26:29] = self._apple_xmat[:, 2] @ R
        o[29:33] = self.contact_flags() if flags is None else flags
        o[33] = float(self.stem_attached)
        o[34] = float(self.stem_intact)
        return o.copy()

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        a = self._check_action(action)
        d = self.data
        d.ctrl[:6] = self.joint_velocity_command(a[:6] * self._twist_scale)
        d.ctrl[6:8] = -a[6] * _FINGER_SPEED
        trace, error = self._simulate(self._samples_per_step)
        flags = self.contact_flags()
        dist, angle = self.grasp_errors()
        terms, grasped, success, lost = self._reward(a, flags, dist, angle, error is None)
        info: dict[str, Any] = {
            "sensor_trace": pad_trace(trace, self.max_trace_samples),
            "sensor_trace_len": len(trace),
            **terms,
            "is_success": success,
            "task_progress": self.task_progress(grasped, dist, angle),
            "grasped": grasped,
            "stem_attached": self.stem_attached,
            "stem_intact": self.stem_intact,
            "grasp_distance": dist,
            "grasp_angle": angle,
        }
        terminated = (success and self.terminate_on_success) or lost
        if error is not None:
            info["physics_error"] = error
        if self.render_mode == "human":
            self.render()
        reward = float(sum(terms.values()))
        return self._get_obs(flags), reward, terminated, error is not None, info

    def task_progress(
        self, grasped: bool, dist: float | None = None, angle: float | None = None
    ) -> float:
        """Graded progress towards the success test, in [0, 1]: the mean of its three
        conditions, the grasp site's way from the reset to within ``position_tolerance`` of the
        apple, its orientation error's way to within ``orientation_tolerance``
        (``fraction_toward``), and ``grasped`` (both fingers on the apple, stem intact). 1
        exactly on success."""
        if dist is None or angle is None:
            dist, angle = self.grasp_errors()
        d0, a0 = self._errors0
        return (
            fraction_toward(dist, d0, high=self.position_tolerance)
            + fraction_toward(angle, a0, high=self.orientation_tolerance)
            + float(grasped)
        ) / 3.0

    def _reward(
        self, a: np.ndarray, flags: np.ndarray, dist: float, angle: float, ok: bool
    ) -> tuple[dict[str, float], bool, bool, bool]:
        """Reward terms (see the manual), grasped, success and fruit-lost flags of this step."""
        grasped = ok and flags[0] > 0 and flags[1] > 0 and self.stem_intact
        success = bool(
            grasped and dist <= self.position_tolerance and angle <= self.orientation_tolerance
        )
        dropped = not self.stem_attached and dist > _DROPPED_DISTANCE
        lost = ok and (not self.stem_intact or dropped)
        terms = {
            "reward_reach": -self.reach_weight * dist,
            "reward_orient": -self.orient_weight * angle / math.pi,
            "reward_grasp": self.grasp_reward if grasped else 0.0,
            "reward_success": self.success_bonus if success else 0.0,
            "reward_damage": -self.damage_penalty if lost else 0.0,
            "reward_ctrl": -self.ctrl_cost_weight * float(a @ a),
        }
        return terms, bool(grasped), success, bool(lost)


#: Registered horizon of the apple ids (``max_episode_steps``): 10 s at 20 Hz.
APPLE_HORIZON = 200
#: m: the grasp site this far from the apple centre earns ``1 - tanh(1) = 0.24`` of the reach.
_REACH_SCALE = 0.1


class AppleReachV1Env(AppleReachEnv):
    """``lfd_gym/AppleReach-v1``: ``AppleReach-v0``'s arm, apple, controller and success test under
    a bounded, non-negative reward in which losing the fruit is worse than any grasp attempt.

    Everything of ``AppleReachEnv`` is as documented there except the following.

    ## Rewards
    Every step pays ``reward_stage = (reach + reach orient + grasped) / 3`` in [0, 1] of the state
    after the step: ``reach = 1 - tanh(|p_grasp - p_apple| / 0.1 m)``, ``orient = 1 -
    angle(gripper up, stem) / pi``, ``grasped`` 1 while both fingers touch the apple and its stem
    is intact (v0's three success conditions, staged as ManiSkill's dense rewards: the
    orientation counts as far as the gripper is near the apple, so an arm idle at its home
    pose, whose gripper already points along the stem, earns nearly nothing). On the
    success step ``reward_success = horizon - t`` (t: steps since the reset), the stage value 1
    for every step left to the ``horizon``: a success is worth at least holding it there. **A
    lost fruit** (stem torn, or the apple off the tree and more than 0.1 m from the grasp site)
    terminates with 0 for that step: every step of any continuation pays more than 0
    (``1 - tanh`` > 0), so a loss is strictly worse than continuing any grasp attempt, and no
    term is negative (v0 charged distance and control every step, so that losing the fruit
    early cost about what hovering beside it did). ``info["reward_stage"]`` and
    ``info["reward_success"]`` hold the terms.

    ## Progress
    ``(f_pos + f_pos f_orient + grasped) / 3`` with ``f_pos``, ``f_orient`` v0's fractions of
    the way to the position and orientation tolerances (``fraction_toward``): v0's mean of the
    success test's three conditions, the orientation staged behind the position as in the
    reward (v0 gave an idle arm 1/3); 1 exactly on success; **0 once the fruit is lost**.

    ## Arguments
    Those of ``AppleReach-v0`` without its reward weights (``reach_weight``,
    ``orient_weight``, ``grasp_reward``, ``success_bonus``, ``damage_penalty``,
    ``ctrl_cost_weight``), and ``horizon`` (default 200, the registered ``max_episode_steps``:
    set it to the ``TimeLimit`` you use).

    ## Version History
    * v1: the staged non-negative reward, success worth the rest of the horizon, a lost fruit
      worth nothing and its progress 0 (``lfd_gym.exploits``: on v0 pulling the fruit off
      scored about what hovering beside it did, with the same progress).
    * v0: ``AppleReachEnv``.
    """

    def __init__(self, *, horizon: int = APPLE_HORIZON, **kwargs: Any) -> None:
        refuse_kwargs(
            kwargs,
            {
                "reach_weight",
                "orient_weight",
                "grasp_reward",
                "success_bonus",
                "damage_penalty",
                "ctrl_cost_weight",
            },
            "AppleReach-v1 (its reward has no weights; see the manual)",
        )
        check_horizon(horizon)
        super().__init__(**kwargs)
        self.horizon = int(horizon)
        self._t = 0
        self._lost = False

    def reset_model(self) -> np.ndarray:
        self._t = 0
        self._lost = False
        return super().reset_model()

    def _reward(
        self, a: np.ndarray, flags: np.ndarray, dist: float, angle: float, ok: bool
    ) -> tuple[dict[str, float], bool, bool, bool]:
        """v1's terms (see the manual); grasped, success and loss as ``AppleReach-v0``'s tests."""
        _, grasped, success, lost = super()._reward(a, flags, dist, angle, ok)
        self._t += 1
        self._lost = self._lost or lost
        stage = 0.0
        if not lost:
            reach = 1.0 - math.tanh(dist / _REACH_SCALE)
            stage = (reach + reach * (1.0 - angle / math.pi) + float(grasped)) / 3.0
        bonus = 0.0
        if success and self.terminate_on_success:
            bonus = float(max(self.horizon - self._t, 0))
        return {"reward_stage": stage, "reward_success": bonus}, grasped, success, lost

    def task_progress(
        self, grasped: bool, dist: float | None = None, angle: float | None = None
    ) -> float:
        """The staged progress of the manual; 0 once the fruit is lost."""
        if self._lost:
            return 0.0
        if dist is None or angle is None:
            dist, angle = self.grasp_errors()
        d0, a0 = self._errors0
        f_pos = fraction_toward(dist, d0, high=self.position_tolerance)
        f_orient = fraction_toward(angle, a0, high=self.orientation_tolerance)
        return (f_pos + f_pos * f_orient + float(grasped)) / 3.0
