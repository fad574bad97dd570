"""Bimanual box lift with two light-weight arms and five-fingered hands: ``lfd_gym/BoxLift-v0``.

Paper: *Towards Learning Hierarchical Skills for Multi-Phase Manipulation Tasks* (the STARHMM /
REPS bimanual paper), Section IV: two KUKA light-weight arms with five-fingered DLR hands under
Cartesian impedance control grasp a box too large for one hand with both hands and lift it;
two kinesthetic demonstrations (right hand first, left hand first) sampled at 10 Hz show five
phases (Fig. 3). This module builds that world for the learners of the sequencing issue: the
paper's state features, the phase ground truth, the two demonstrations (``lfd_gym.box_teacher``)
and the two task motor primitives.

What is hand-written here and why: the scene assembly (``mujoco.MjSpec`` attaches one arm model
twice and builds the object from the documented constants of ``OBJECTS``), the contact-phase
labelling (the paper's 1 cm contact test on ``mujoco.mj_geomDistance``, behind a bounding-sphere
pre-test so that only geoms near the object are measured: the env stays near raw ``mj_step``
throughput, ``benchmarks/env_step.py``), the home-posture inverse kinematics (once per
environment) and the sensor-recording loop of the lfd-gym sensor-trace contract. The Cartesian
impedance controller is MuJoCo's: position actuators with a site transmission and a reference
site (see ``BoxLiftEnv``), so no control law runs in Python between physics steps. MuJoCo's
collision margin/gap (inactive contacts within 1 cm) would have been the native contact test,
but in MuJoCo 4.0.1 a margin made the contacts active (the box floated 1 cm above the table).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np
from gymnasium import spaces
from gymnasium.envs.mujoco import MujocoEnv

from lfd_gym.box_teacher import DEMONSTRATIONS, BoxLiftTeacher, TeachingScene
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

SIDES: tuple[str, ...] = ("right", "left")
#: Arm axes of each side (KUKA LWR A1..A7).
ARM_JOINTS: tuple[str, ...] = ("a1", "a2", "a3", "a4", "a5", "a6", "a7")
#: Fingers of each hand, in the order of every per-finger array.
FINGERS: tuple[str, ...] = ("thumb", "index", "middle", "ring", "little")
#: Flexion joints of each finger.
FINGER_JOINTS: tuple[str, ...] = ("mcp", "pip", "dip")
#: Finger joint ranges (rad): closure c in [0, 1] commands c times the upper end of each.
_FINGER_MAX = np.radians([80.0, 90.0, 70.0] * 5)
TASKS: tuple[str, ...] = ("grasp", "lift", "move-left")
#: Discount factors the paper uses for the tasks (Section IV-C); for learners, not the env.
TASK_GAMMA: dict[str, float] = {"grasp": 0.99, "lift": 0.99, "move-left": 0.95}
#: Task motor primitives of Section IV-C: both hands 10 cm left, both hands 10 cm up.
TASK_PRIMITIVES: dict[str, np.ndarray] = {
    "move-left": np.array([0.0, 0.10, 0.0]),
    "raise": np.array([0.0, 0.0, 0.10]),
}

TABLE_HEIGHT = 0.75  # m, world z of the table top
#: Reset region of the object centre (m, world x, y: 50 cm x 50 cm as in the paper) and yaw.
OBJECT_REGION_LOW = np.array([0.30, -0.25])
OBJECT_REGION_HIGH = np.array([0.80, 0.25])
OBJECT_MAX_YAW = math.radians(20.0)  # rad, |yaw| on reset
#: Workspace box of the impedance targets (m): targets are held inside it (documented clamp).
TARGET_LOW = np.array([0.10, -0.75, TABLE_HEIGHT + 0.005])
TARGET_HIGH = np.array([1.00, 0.75, 1.30])
TARGET_MAX_YAW = math.radians(60.0)  # rad
CONTACT_DISTANCE = 0.01  # m, the paper's contact test ("within 1cm of the other object")
_SITE = mujoco.mjtObj.mjOBJ_SITE
_FAR = 0.1  # m, distances are computed up to this (features capped there)
_FALLEN = 0.10  # m, an object centre this far below the table top has left the table
#: Arm postures (deg) the home inverse kinematics starts from (elbow out); mirrored for the left.
_IK_GUESS = {"right": [0, -30, 0, 90, 0, -60, 0], "left": [0, -30, 0, 90, 0, -60, 0]}


@dataclass(frozen=True)
class ObjectSpec:
    """One object of the ``object=`` kwarg (the paper's Fig. 5 generalisation objects).

    Attributes
    ----------
    shape : str
        ``"box"`` (size = half extents x, y, z) or ``"cylinder"`` (size = radius, half height).
    size : tuple of float
        m. A box's y axis is the grasp axis: the hands take the faces at -y and +y.
    mass : float
        kg.
    friction : float
        Sliding friction coefficient of the object's surface; the object's geoms have the
        higher contact priority, so it is the coefficient of every contact of the object
        (hand-object and object-table).
    neck : tuple of float or None
        A bottle's neck (radius, half height) on top of the cylinder.
    grasp : float or None
        Height (m above the table) at which the teacher grasps; default mid-height, at most
        10 cm.
    description : str
    """

    shape: str
    size: tuple[float, ...]
    mass: float
    friction: float
    neck: tuple[float, float] | None = None
    grasp: float | None = None
    description: str = ""

    @property
    def half_width(self) -> float:
        """Half the width along the grasp axis (m)."""
        return self.size[1] if self.shape == "box" else self.size[0]

    @property
    def half_height(self) -> float:
        """Half the height of the main body (m); the centre rests this high above the table."""
        return self.size[2] if self.shape == "box" else self.size[1]

    @property
    def grasp_height(self) -> float:
        """Height of the grasp above the table top (m): ``grasp``, else mid-height (<= 10 cm)."""
        return self.grasp if self.grasp is not None else min(self.half_height, 0.10)


#: The objects. Every box is wider (y) than a hand's span (the hand is 8.4 cm wide, its
#: fingers 9.5 cm long): too large for one hand, as in the paper.
OBJECTS: dict[str, ObjectSpec] = {
    "box": ObjectSpec("box", (0.13, 0.18, 0.10), 1.0, 0.6,
                      description="cardboard box 26 x 36 x 20 cm, 1.0 kg (the task's box)"),
    "small_box": ObjectSpec("box", (0.10, 0.15, 0.08), 0.6, 0.6,
                            description="cardboard box 20 x 30 x 16 cm, 0.6 kg"),
    "wide_box": ObjectSpec("box", (0.12, 0.22, 0.09), 1.2, 0.6,
                           description="cardboard box 24 x 44 x 18 cm, 1.2 kg"),
    "tall_box": ObjectSpec("box", (0.10, 0.16, 0.15), 1.0, 0.6,
                           description="cardboard box 20 x 32 x 30 cm, 1.0 kg"),
    "heavy_box": ObjectSpec("box", (0.13, 0.18, 0.10), 2.5, 0.6,
                            description="the box filled: 26 x 36 x 20 cm, 2.5 kg"),
    "metal_box": ObjectSpec("box", (0.13, 0.18, 0.10), 1.5, 0.15,
                            description="metal box 26 x 36 x 20 cm, 1.5 kg, friction 0.15 "
                            "(metal on metal, the paper's green box)"),
    "bottle": ObjectSpec("cylinder", (0.055, 0.12), 1.0, 0.9, neck=(0.018, 0.04), grasp=0.14,
                         description="bottle, 11 cm diameter, 24 cm + 8 cm neck, 1.0 kg, "
                         "friction 0.9, grasped 14 cm high: pushed there it topples rather "
                         "than slides"),
    "drum": ObjectSpec("cylinder", (0.15, 0.09), 0.8, 0.5,
                       description="round tin, 30 cm diameter, 18 cm high, 0.8 kg"),
}  # fmt: skip

# Geom codes for the contact test.
_OTHER, _OBJECT, _TABLE = 0, 1, 2
_HAND = 3  # + 6 * side + part (part 0..4 fingers, 5 palm)


def phase_of_contacts(contacts: np.ndarray) -> np.ndarray:
    """The paper's phase (Fig. 3) from contact features, ``array, shape (..., 13)`` as in the
    observation (indices 97-109): 1 none, 2 right hand, 5 left hand, 3 both hands with the
    object on the table, 4 both hands with the object off the table."""
    c = np.asarray(contacts) > 0
    right, left, table = c[..., 0:6].any(axis=-1), c[..., 6:12].any(axis=-1), c[..., 12]
    both = right & left
    return np.where(both, np.where(table, 3, 4), np.where(right, 2, np.where(left, 5, 1)))


def phases_of(observations: np.ndarray) -> np.ndarray:
    """Phase labels of recorded observations, ``array, shape (n, 121) -> (n,)`` (e.g. a
    ``Demo.observations``: the labels of a demonstration at 10 Hz, the reset's first)."""
    obs = np.asarray(observations)
    if obs.ndim != 2 or obs.shape[1] != 121:
        raise ValueError(f"observations must have shape (n, 121), got {obs.shape}")
    return phase_of_contacts(obs[:, 97:110])


def _sensor_names(m: mujoco.MjModel) -> tuple[str, ...]:
    """One name per sensordata channel (3-axis sensors get _x, _y, _z), the clock left out."""
    names: list[str] = []
    for i in range(m.nsensor - 1):
        name, dim = m.sensor(i).name, int(m.sensor_dim[i])
        names += [name] if dim == 1 else [f"{name}_{ax}" for ax in "xyz"[:dim]]
    return tuple(names)


class BoxLiftEnv(ExactCopy, MujocoEnv):
    """Grasp a box with both hands and lift it: two 7-axis arms, five-fingered hands.

    ## Description
    Our own MJCF (``assets/box_lift.xml``, ``assets/box_lift_arm.xml``): two arms of the KUKA
    LWR 4+'s kinematics (7 axes, link offsets 0.31/0.40/0.39/0.078 m, LWR joint ranges and
    torque limits 176/176/100/100/100/38/38 N m) hanging from an overhead frame (bases at
    (0.35, -+0.19, 1.66) m, A1 vertical, so that the whole object region is within reach),
    over a table (top at z = 0.75 m), each with a five-fingered DLR/HIT-II-like hand
    (thumb and four fingers, three flexion joints each; 1.5 kg). World frame: x away from the
    robot, y to its left, z up. An object (``object=``, default a 26 x 36 x 20 cm, 1.0 kg
    cardboard box, too wide for one hand) stands on the table.

    **Cartesian impedance.** Each palm is held by six MuJoCo ``position`` actuators with a site
    transmission (site ``<side>_palm``, reference site ``<side>_ref`` = the home pose): per
    axis of the reference frame F = K (x_d - x) - D xdot, mapped to joint torques by the palm
    Jacobian (tau = J^T F) inside MuJoCo, with K = 1500 N/m, D = 80 N s/m (|F| <= 200 N) in
    translation and 60 N m/rad, 3 N m s/rad (|M| <= 20 N m) in rotation; gravity compensated;
    each arm axis has a weak spring (0.3 N m/rad) to the home posture (the redundant axis'
    null-space posture) and the LWR torque limits clamp the sum. Rotation targets are yaw
    about the vertical; roll and pitch are held at the home orientation (palm vertical,
    fingers forward). Finger joints are position-servoed (3 N m/rad, <= 1.5 N m).

    ## Action Space
    ``Box(-1, 1, (10,), float32)``, held for ``control_dt = 0.1`` s (10 Hz, the paper's rate);
    per hand, right (0-4) then left (5-9):

    | index | meaning | scale |
    |---|---|---|
    | 0-2, 5-7 | change of the palm's desired position, world x, y, z | x ``position_step`` m |
    | 3, 8 | change of the palm's desired yaw | x ``yaw_step`` rad |
    | 4, 9 | finger closure c = (a + 1) / 2: each finger joint's target is c x its range | |

    Desired positions are held inside the workspace box x 0.10..1.00, y -0.75..0.75,
    z 0.755..1.30 m and yaws within +-60 deg (the only clamp). Actions outside the box raise
    ``ValueError``.

    ## Observation Space
    ``Box(-inf, inf, (121,), float64)``, the paper's state (Section IV-A):

    | index | meaning |
    |---|---|
    | 0-2, 3-6 | object centre (m) and orientation (quaternion w, x, y, z) |
    | 7-9, 10-12 | object linear (m/s) and angular (rad/s) velocity |
    | 13-15, 16-18 | right and left palm positions (m) |
    | 19, 20 | right and left palm yaw (rad) |
    | 21-23, 24-26 | right and left palm velocities (m/s) |
    | 27-30, 31-34 | right and left impedance targets (x, y, z m, yaw rad) |
    | 35, 36 | right and left closure commands (0..1) |
    | 37-51, 52-66 | right and left finger joint angles (rad; thumb..little x mcp, pip, dip) |
    | 67-81, 82-96 | right and left finger joint torques (N m) |
    | 97-101, 102 | right fingers touching the object (thumb..little), right palm (0/1) |
    | 103-107, 108 | the same for the left hand |
    | 109 | object touching the table (0/1) |
    | 110-114, 115-119 | right and left fingertip-to-object distances (m, 0 in contact, capped
    at 0.1) |
    | 120 | object-to-table distance (m, signed, capped at 0.1) |

    Contact is the paper's test: a geom within ``CONTACT_DISTANCE`` = 1 cm of the other
    (``mujoco.mj_geomDistance``; the measured check in ``tests/envs/test_box_lift.py`` compares
    it with a brute-force test of every hand geom). Measured stiffness of the palm in free
    space: 15 N / 10.0 mm = 1490-1500 N/m per axis (the test asserts 1500 +- 5 %).

    ## Sensor trace
    ``sensor_names``: per side (right then left) the 7 arm encoders (rad), 15 finger encoders
    (rad), 15 finger joint torques (N m, the servo torque at the joint), the wrist force (N)
    and torque (N m) in the flange frame (untared), every ``sensor_dt = 0.005`` s (physics
    step 2.5 ms). ``info["sensor_trace"]`` of every reset and step has shape (20, 86)
    (``max_trace_samples``): its first ``info["sensor_trace_len"]`` rows are the samples
    recorded (20 in a step, fewer after a physics blow-up, 1 at a reset), the rows after them
    0.0 (``lfd_gym.wrappers.TRACE_PAD``).

    ## Phases
    ``info["phase"]`` (ground truth for evaluation; no learner needs it), the paper's Fig. 3:
    1 no hand touches the object; 2 the right hand touches it, it touches the table; 5 the left
    hand does; 3 both hands touch it and it touches the table; 4 both hands touch it and it is
    off the table (lifted). A hand touches if any of its geoms is within 1 cm; the arms reach
    the object from opposite sides, so two touching hands are on opposite faces (not tested
    separately). One hand on an object off the table (it falls) counts as 2 or 5.
    ``phases_of(observations)`` recovers the labels from the observations' contact features.

    ## Rewards
    ``reward`` = the sum of the task's terms, each in ``info["reward_<term>"]``, plus
    ``reward_ctrl = -ctrl_cost_weight |a|^2``. Let h = object height gain over its resting
    height (m), y the object's y (m, table centre 0, + left), d_hand the palm's distance from the
    object centre less the object's half width (>= 0).

    * ``"grasp"``: ``reward_reach = -reach_weight (d_right + d_left)``, ``reward_hold =
      hold_reward`` in phase 4, ``reward_success = success_bonus`` on success.
    * ``"lift"`` (paper: final box height, penalty on left-right deviation from the table
      centre; gamma 0.99): ``reward_height = height_weight h``, ``reward_centre =
      -centre_weight |y|``.
    * ``"move-left"`` (paper: move the box left quickly, penalty on its height; gamma 0.95):
      ``reward_left = left_weight (y_t - y_{t-1})``, ``reward_height = -height_weight h``.

    ``TASK_GAMMA`` holds the paper's discount factors.

    ## Demonstrations
    ``supported=True`` is kinesthetic teaching: ``teaching_action()`` returns the change of the
    impedance targets a person guiding both arms makes this step (``lfd_gym.box_teacher``:
    first hand to the object, then the second, squeeze, lift 10-14 cm, hold), so
    ``lfd_gym.demos.collect(ENV, n, seed, supported=True, demonstration="right-first")``
    records the paper's demonstrations at 10 Hz (phases 1-2-3-4; "left-first": 1-5-3-4), each
    with its own timing, speeds and grasp offsets drawn from its seed. The physics is the same
    as without the teacher. ``phases_of(demo.observations)`` gives the phase labels. The task
    motor primitives of Section IV-C (both hands 10 cm left, both 10 cm up) are
    ``task_primitive("move-left" | "raise")``, action sequences.

    ## Objects
    ``object=`` one of ``OBJECTS`` (the paper's Fig. 5 test): ``"box"`` (26 x 36 x 20 cm,
    1.0 kg, friction 0.6), ``"small_box"``, ``"wide_box"``, ``"tall_box"``, ``"heavy_box"``
    (2.5 kg), ``"metal_box"`` (1.5 kg, friction 0.15: slips out of the squeeze, as the
    paper's metal-on-metal box), ``"bottle"`` (11 cm diameter, 32 cm high, grasped 14 cm high:
    pushed there it topples rather than slides) and ``"drum"`` (a round tin, 30 cm across);
    sizes, masses and frictions in ``ObjectSpec.description``.

    ## Starting State
    Both arms at the home posture (palms at (0.45, -+0.56, 0.88) m, facing each other, outside
    the object region), fingers open, at rest. The object stands upright at a uniform position
    in the 50 x 50 cm region x 0.30..0.80, y -0.25..0.25 m with yaw U(-20, 20) deg
    (``reset(options={"object_pose": (x, y, yaw)})`` sets it, within the region).

    ## Episode End
    ``info["is_success"]``: ``"grasp"``: phase 4 held for ``hold_time`` s (15 s as the paper's
    "lifting the box from the table with both hands for more than 15 seconds"); ``"lift"``:
    phase 4 with h >= 5 cm; ``"move-left"``: the object 10 cm left of its start, on the table.
    Terminates on success (``terminate_on_success``) or when the object falls off the table.
    The registered ``TimeLimit`` is 400 steps = 40 s (the demonstrations take about 10 s plus
    the hold); a physics blow-up truncates with ``info["physics_error"]``.

    ## Progress
    ``info["task_progress"]`` (graded, in [0, 1], 1 on success; ``lfd_gym.scores`` normalises
    it): per hand 1 while it touches the object, else half its palm's way from the reset to the
    object; ``"grasp"``: the mean of both hands and the fraction of ``hold_time`` held in phase
    4; ``"lift"``: of both hands and, in phase 4, the fraction of the 5 cm; ``"move-left"``: the
    fraction of the 10 cm to the left while the object is on the table.

    ## Arguments
    | kwarg | default | meaning |
    |---|---|---|
    | ``supported`` | False | kinesthetic teaching: a teacher guides the arms |
    | ``demonstration`` | "right-first" | which hand the teacher brings first (or "left-first") |
    | ``demonstration_push`` | 0.0 | m the teacher's first hand pushes into the face (0: touch) |
    | ``task`` | "grasp" | ``"grasp"``, ``"lift"`` or ``"move-left"`` |
    | ``object`` | "box" | a key of ``OBJECTS`` |
    | ``hold_time`` | 15.0 | s in phase 4 for the grasp task's success |
    | ``position_step``, ``yaw_step`` | 0.025, 0.05 | m, rad per step at action 1 |
    | ``terminate_on_success`` | True | |
    | ``reach_weight``, ``hold_reward``, ``success_bonus`` | 1.0, 1.0, 10.0 | grasp terms |
    | ``height_weight``, ``centre_weight``, ``left_weight`` | 10.0, 1.0, 10.0 | lift, move-left |
    | ``ctrl_cost_weight`` | 0.001 | |
    | ``render_mode``, ``width``, ``height``, ``camera_name`` | None, 480, 480, "front" | |

    Cameras: ``"front"`` (across the table, towards the robot: its right hand on the image's
    left), ``"oblique"`` and ``"top"``.

    ## Version History
    * v0: initial version. Issue 19 (same id, same results): ``info["sensor_trace"]`` padded to
      a fixed shape with ``info["sensor_trace_len"]``; pickle and deepcopy exact. Later (same
      id: the same observations, rewards, flags and recorded rows): the padding rows are 0.0,
      not NaN, so that equal infos compare equal under Gymnasium's ``data_equivalence``.
    * Superseded by ``lfd_gym/BoxLift-v1`` (its reward, success test and progress have the task
      as their optimum: ``lfd_gym.exploits``, ``results/exploits``). This id stays registered
      and steps bit for bit as before, so that the results made on it reproduce; Gymnasium
      warns that it is out of date.
    """

    metadata = {"render_modes": ["human", "rgb_array", "depth_array"]}  # noqa: RUF012
    #: seconds between two recorded sensor samples
    sensor_dt: float = 0.005
    #: seconds per decision (the paper's 10 Hz)
    control_dt: float = 0.1

    def __init__(
        self,
        *,
        supported: bool = False,
        demonstration: str = "right-first",
        demonstration_push: float = 0.0,
        task: str = "grasp",
        object: str = "box",
        hold_time: float = 15.0,
        position_step: float = 0.025,
        yaw_step: float = 0.05,
        terminate_on_success: bool = True,
        reach_weight: float = 1.0,
        hold_reward: float = 1.0,
        success_bonus: float = 10.0,
        height_weight: float = 10.0,
        centre_weight: float = 1.0,
        left_weight: float = 10.0,
        ctrl_cost_weight: float = 0.001,
        render_mode: str | None = None,
        width: int = 480,
        height: int = 480,
        camera_name: str = "front",
    ) -> None:
        for name, value in (("supported", supported),
                            ("terminate_on_success", terminate_on_success)):  # fmt: skip
            if not isinstance(value, bool | np.bool_):
                raise TypeError(f"{name} must be a bool, got {value!r}")
        if demonstration not in DEMONSTRATIONS:
            raise ValueError(
                f"demonstration must be one of {DEMONSTRATIONS}, got {demonstration!r}"
            )
        if not (
            isinstance(demonstration_push, int | float | np.floating)
            and np.isfinite(demonstration_push)
            and 0.0 <= demonstration_push <= 0.1
        ):
            raise ValueError(
                f"demonstration_push must be a number of m in [0, 0.1], got {demonstration_push!r}"
            )
        if task not in TASKS:
            raise ValueError(f"task must be one of {TASKS}, got {task!r}")
        if object not in OBJECTS:
            raise ValueError(f"object must be one of {tuple(OBJECTS)}, got {object!r}")
        for name, value in (("hold_time", hold_time), ("position_step", position_step),
                            ("yaw_step", yaw_step)):  # fmt: skip
            if not (np.isfinite(value) and value > 0.0):
                raise ValueError(f"{name} must be a positive finite number, got {value!r}")
        for name, value in (
            ("reach_weight", reach_weight), ("hold_reward", hold_reward),
            ("success_bonus", success_bonus), ("height_weight", height_weight),
            ("centre_weight", centre_weight), ("left_weight", left_weight),
            ("ctrl_cost_weight", ctrl_cost_weight),
        ):  # fmt: skip
            if not (np.isfinite(value) and value >= 0.0):
                raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
        self.object_name = object
        self.object_spec = OBJECTS[object]
        obs_space = spaces.Box(-np.inf, np.inf, shape=(121,), dtype=np.float64)
        super().__init__(
            os.path.join(ASSET_DIR, "box_lift.xml"),
            frame_skip=1,
            observation_space=obs_space,
            render_mode=render_mode,
            width=width,
            height=height,
            camera_name=camera_name,
        )
        m = self.model
        self._substeps, self._samples_per_step = sample_clock(
            float(m.opt.timestep), self.sensor_dt, self.control_dt
        )
        self.frame_skip = self._substeps * self._samples_per_step
        #: The most rows one step's ``info["sensor_trace"]`` can have.
        self.max_trace_samples = self._samples_per_step
        self.metadata = {**self.metadata, "render_fps": round(1.0 / self.dt)}
        self.action_space = spaces.Box(-1.0, 1.0, shape=(10,), dtype=np.float32)

        self.supported = bool(supported)
        self.demonstration = demonstration
        self.demonstration_push = float(demonstration_push)
        self.task = task
        self.hold_time = float(hold_time)
        self.position_step = float(position_step)
        self.yaw_step = float(yaw_step)
        self._step_scale = np.array([position_step] * 3 + [yaw_step])
        self._des_low = np.r_[TARGET_LOW, -TARGET_MAX_YAW]
        self._des_high = np.r_[TARGET_HIGH, TARGET_MAX_YAW]
        self.terminate_on_success = bool(terminate_on_success)
        self.reach_weight = float(reach_weight)
        self.hold_reward = float(hold_reward)
        self.success_bonus = float(success_bonus)
        self.height_weight = float(height_weight)
        self.centre_weight = float(centre_weight)
        self.left_weight = float(left_weight)
        self.ctrl_cost_weight = float(ctrl_cost_weight)
        self._index_model()
        self._home_qpos = self._home_posture()

        # Episode state.
        self.teacher: BoxLiftTeacher | None = None
        self._desired = self._home.copy()
        self._closure = np.zeros(2)
        self._options: dict[str, Any] | None = None
        self._object_start = np.zeros(3)
        self._object_yaw0 = 0.0
        self._lifted_time = 0.0
        self._prev_y = 0.0
        self._clock_start = 0.0
        self._contacts = np.zeros(13)

    # ------------------------------------------------------------------ model
    def _initialize_simulation(self) -> tuple[mujoco.MjModel, mujoco.MjData]:
        """Compile the scene: two attached arms and the object built from ``OBJECTS``."""
        spec = mujoco.MjSpec.from_file(self.fullpath)
        arm_path = os.path.join(ASSET_DIR, "box_lift_arm.xml")
        for side in SIDES:
            arm = mujoco.MjSpec.from_file(arm_path)
            spec.frame(f"{side}_mount").attach_body(arm.body("base"), f"{side}_", "")
        o = self.object_spec
        body = spec.worldbody.add_body(name="object", pos=[0.55, 0.0, TABLE_HEIGHT + o.half_height])
        body.add_freejoint(name="object")
        common = {
            "contype": 1, "conaffinity": 0, "condim": 3, "priority": 1,
            "friction": [o.friction, 0.005, 0.0001], "solref": [0.005, 1.0],
        }  # fmt: skip
        if o.shape == "box":
            body.add_geom(name="object", type=mujoco.mjtGeom.mjGEOM_BOX, size=list(o.size),
                          mass=o.mass, rgba=[0.78, 0.62, 0.40, 1.0] if o.friction > 0.3
                          else [0.25, 0.55, 0.35, 1.0], **common)  # fmt: skip
        else:
            neck_mass = 0.1 * o.mass if o.neck else 0.0
            body.add_geom(name="object", type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                          size=[o.size[0], o.size[1], 0.0], mass=o.mass - neck_mass,
                          rgba=[0.30, 0.50, 0.75, 1.0], **common)  # fmt: skip
            if o.neck:
                body.add_geom(name="object_neck", type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                              size=[o.neck[0], o.neck[1], 0.0], mass=neck_mass,
                              pos=[0.0, 0.0, o.size[1] + o.neck[1]],
                              rgba=[0.30, 0.50, 0.75, 1.0], **common)  # fmt: skip
        spec.add_sensor(name="clock", type=mujoco.mjtSensor.mjSENS_CLOCK)
        model = spec.compile()
        model.vis.global_.offwidth = max(model.vis.global_.offwidth, self.width)
        model.vis.global_.offheight = max(model.vis.global_.offheight, self.height)
        return model, mujoco.MjData(model)

    def _index_model(self) -> None:
        m = self.model
        jid = {s: [m.joint(f"{s}_{j}").id for j in ARM_JOINTS] for s in SIDES}
        self._arm_qpos = {s: m.jnt_qposadr[jid[s]].copy() for s in SIDES}
        self._arm_dof = {s: m.jnt_dofadr[jid[s]].copy() for s in SIDES}
        fj = [f"{f}_{j}" for f in FINGERS for j in FINGER_JOINTS]
        self._finger_act = np.array(
            [[m.actuator(f"{s}_{n}").id for n in fj] for s in SIDES]
        )  # (2, 15)
        self._imp_act = np.array(
            [[m.actuator(f"{s}_{a}").id for a in ("x", "y", "z", "rx", "ry", "rz")] for s in SIDES]
        )
        self._imp_lin, self._imp_rot = self._imp_act[:, :3], self._imp_act[:, 3:]
        self._palm_site = np.array([m.site(f"{s}_palm").id for s in SIDES])
        self._ref_site = np.array([m.site(f"{s}_ref").id for s in SIDES])
        self._ref_rot = np.array([m.site_quat[r] for r in self._ref_site])
        ref_mats = []
        for r in self._ref_site:
            mat = np.zeros(9)
            mujoco.mju_quat2Mat(mat, m.site_quat[r])
            ref_mats.append(mat.reshape(3, 3))
        self._ref_mat = np.array(ref_mats)  # world <- ref (the ref sites sit in the world body)
        self._ref_pos = m.site_pos[self._ref_site].copy()
        #: A yaw of the palm about world z is a rotation about this axis of the reference frame.
        self._yaw_axis = np.array([R.T @ np.array([0.0, 0.0, 1.0]) for R in self._ref_mat])
        self._home = np.array([[*p, 0.0] for p in self._ref_pos])  # (2, 4): x, y, z, yaw
        sensor_adr = {m.sensor(i).name: int(m.sensor_adr[i]) for i in range(m.nsensor)}
        self._enc_adr = np.array([[sensor_adr[f"{s}_enc_{n}"] for n in fj] for s in SIDES]).ravel()
        self._tau_adr = np.array([[sensor_adr[f"{s}_tau_{n}"] for n in fj] for s in SIDES]).ravel()
        if m.sensor(m.nsensor - 1).name != "clock" or m.nsensordata != 87:
            raise RuntimeError("box_lift: the sensors must be 86 channels then the clock")
        self._sensor_names = _sensor_names(m)
        obj = m.joint("object").id
        self._obj_qpos = int(m.jnt_qposadr[obj])
        self._obj_dof = int(m.jnt_dofadr[obj])
        self._obj_body = m.body("object").id
        code = np.full(m.ngeom, _OTHER, dtype=np.int64)
        self._obj_geoms = [int(g) for g in range(m.ngeom) if m.geom_bodyid[g] == self._obj_body]
        code[self._obj_geoms] = _OBJECT
        code[m.geom("table").id] = _TABLE
        hand_geoms = []
        for k, s in enumerate(SIDES):
            for i, f in enumerate(FINGERS):
                for seg in ("prox", "mid", "tip"):
                    hand_geoms.append(m.geom(f"{s}_{f}_{seg}").id)
                    code[hand_geoms[-1]] = _HAND + 6 * k + i
            hand_geoms.append(m.geom(f"{s}_palm").id)
            code[hand_geoms[-1]] = _HAND + 6 * k + 5
        self._geom_code = code
        self._hand_geom_arr = np.array(hand_geoms)
        self._hand_rbound = m.geom_rbound[self._hand_geom_arr].copy()
        #: fingertips and palms: their distances are observation features
        self._feature_geom = np.zeros(32, dtype=bool)
        self._feature_geom[[*range(2, 15, 3), 15, *range(18, 31, 3), 31]] = True
        self._table_geom = int(m.geom("table").id)
        self._enc_tau_adr = np.r_[self._enc_adr, self._tau_adr]
        self._palm_site_ids = [int(i) for i in self._palm_site]
        self._vel6 = np.zeros(6)
        self._ref_block = np.zeros((6, 6))
        self._ref_block[:3, :3], self._ref_block[3:, 3:] = self._ref_mat[0].T, self._ref_mat[1].T
        self._bind_views()  # _sensordata, _warning_counts: views of self.data (_mj_views)
        self._obs = np.zeros(121)

    def _mj_views(self) -> dict[str, Any]:
        """Views of MjData arrays read in the hot loop (``ExactCopy`` rebuilds them on a copy's
        ``MjData``)."""
        return {
            "_sensordata": self.data.sensordata,
            "_warning_counts": self.data.warning.number[WARNING_SLICE],
        }

    def _home_posture(self) -> dict[str, np.ndarray]:
        """Arm angles (rad) that put each palm on its reference site (damped least squares).

        Solved once on a scratch ``MjData`` from ``_IK_GUESS``, with a null-space pull to the
        guess; also sets the arms' spring references (``qpos_spring``) to it.
        """
        m = self.model
        d = mujoco.MjData(m)
        jp, jr = np.zeros((3, m.nv)), np.zeros((3, m.nv))
        out = {}
        for k, side in enumerate(SIDES):
            qadr, dadr = self._arm_qpos[side], self._arm_dof[side]
            jnt = [m.joint(f"{side}_{j}").id for j in ARM_JOINTS]
            lo, hi = m.jnt_range[jnt, 0] + 0.05, m.jnt_range[jnt, 1] - 0.05
            guess = np.radians(_IK_GUESS[side])
            d.qpos[qadr] = guess
            site, ref = self._palm_site[k], self._ref_site[k]
            q_ref, q_site, err_rot = np.zeros(4), np.zeros(4), np.zeros(3)
            for _ in range(300):
                mujoco.mj_kinematics(m, d)
                mujoco.mj_comPos(m, d)
                mujoco.mju_mat2Quat(q_ref, d.site_xmat[ref])
                mujoco.mju_mat2Quat(q_site, d.site_xmat[site])
                mujoco.mju_subQuat(err_rot, q_ref, q_site)
                err = np.r_[d.site_xpos[ref] - d.site_xpos[site],
                            d.site_xmat[site].reshape(3, 3) @ err_rot]  # fmt: skip
                mujoco.mj_jacSite(m, d, jp, jr, site)
                J = np.r_[jp, jr][:, dadr]
                dq = J.T @ np.linalg.solve(J @ J.T + 1e-4 * np.eye(6), err)
                null = np.eye(7) - np.linalg.pinv(J) @ J
                q = d.qpos[qadr] + dq + null @ (0.1 * (guess - d.qpos[qadr]))
                d.qpos[qadr] = np.clip(q, lo, hi)
            if float(np.linalg.norm(err)) > 1e-6:
                raise RuntimeError(f"box_lift: no home posture for the {side} arm ({err})")
            out[side] = d.qpos[qadr].copy()
            m.qpos_spring[qadr] = out[side]
        return out

    # ------------------------------------------------------------------ contract
    @property
    def sensor_names(self) -> tuple[str, ...]:
        """Names of the sensor-trace channels (86: see the manual)."""
        return self._sensor_names

    # ------------------------------------------------------------------ readouts
    def object_position(self) -> np.ndarray:
        """Object centre (m, world)."""
        return self.data.xpos[self._obj_body].copy()

    def object_yaw(self) -> float:
        """Object yaw about world z (rad; the heading of its x axis)."""
        R = self.data.xmat[self._obj_body]
        return math.atan2(R[3], R[0])

    def object_tilt(self) -> float:
        """Angle (rad) between the object's z axis and the vertical (a toppled bottle: ~pi/2)."""
        return math.acos(min(1.0, max(-1.0, float(self.data.xmat[self._obj_body][8]))))

    def box_height(self) -> float:
        """Height gain of the object centre over its resting height on the table (m)."""
        z = float(self.data.xpos[self._obj_body][2])
        return z - (TABLE_HEIGHT + self.object_spec.half_height)

    def hand_positions(self) -> np.ndarray:
        """Palm positions, ``array, shape (2, 3)`` (right, left; m, world)."""
        return self.data.site_xpos[self._palm_site].copy()

    def hand_yaws(self) -> np.ndarray:
        """Palm yaws (rad; heading of the fingers' direction), right and left."""
        x = self.data.site_xmat[self._palm_site]
        return np.arctan2(x[:, 3], x[:, 0])

    def finger_angles(self) -> np.ndarray:
        """Finger joint encoders (rad), ``array, shape (2, 15)``."""
        return self.data.sensordata[self._enc_adr].reshape(2, 15)

    def finger_torques(self) -> np.ndarray:
        """Finger joint torques (N m), ``array, shape (2, 15)``."""
        return self.data.sensordata[self._tau_adr].reshape(2, 15)

    def desired_poses(self) -> np.ndarray:
        """Impedance targets (x, y, z m, yaw rad), ``array, shape (2, 4)`` (right, left)."""
        return self._desired.copy()

    def object_distances(self) -> tuple[np.ndarray, float]:
        """``(hands, table)``: signed distances (m, < 0 in penetration) from each hand geom to
        the object, ``array, shape (2, 16)`` (right, left; thumb, index, middle, ring, little
        x proximal, middle, distal segment, then the palm), capped at 0.1 m; and from the
        object to the table top.

        Exact (``mujoco.mj_geomDistance``, the nearest object geom) for the fingertips and
        palms within 0.1 m and for every geom whose bounding sphere comes within 1 cm of an
        object geom's; other finger segments get the bounding-sphere gap, a lower bound that
        is > 1 cm (so the contact features are exact).
        """
        m, d = self.model, self.data
        hg = self._hand_geom_arr
        hands = np.full(32, _FAR)
        table = _FAR
        for og in self._obj_geoms:
            gap = (
                np.sqrt(np.square(d.geom_xpos[hg] - d.geom_xpos[og]).sum(axis=1))
                - self._hand_rbound
                - m.geom_rbound[og]
            )
            exact = ((gap < CONTACT_DISTANCE) | (self._feature_geom & (gap < _FAR))).nonzero()[0]
            for i in exact.tolist():
                gap[i] = mujoco.mj_geomDistance(m, d, int(hg[i]), og, _FAR, None)
            hands = np.minimum(hands, gap)
            table = min(table, mujoco.mj_geomDistance(m, d, self._table_geom, og, _FAR, None))
        return np.minimum(hands, _FAR).reshape(2, 16), float(table)

    def finger_contacts(self, dists: tuple[np.ndarray, float] | None = None) -> np.ndarray:
        """Contact features, shape (13,): per hand (right, left) thumb..little and the palm
        within 1 cm of the object (0/1); last, the object within 1 cm of the table top."""
        hands, table = self.object_distances() if dists is None else dists
        near = hands < CONTACT_DISTANCE
        seg = near[:, :15].reshape(2, 5, 3)
        out = np.empty(13)
        out[:12].reshape(2, 6)[:, :5] = seg[:, :, 0] | seg[:, :, 1] | seg[:, :, 2]
        out[:12].reshape(2, 6)[:, 5] = near[:, 15]
        out[12] = table < CONTACT_DISTANCE
        return out

    def fingertip_distances(self, dists: tuple[np.ndarray, float] | None = None) -> np.ndarray:
        """Distances (m, >= 0) from the 10 fingertips (right thumb..little, left ...) to the
        object, capped at 0.1 m."""
        hands, _ = self.object_distances() if dists is None else dists
        return np.maximum(hands[:, 2:15:3].ravel(), 0.0)

    def phase(self, contacts: np.ndarray | None = None) -> int:
        """The paper's phase (Fig. 3) from the contact features: 1, 2, 3, 4 or 5."""
        c = self.finger_contacts() if contacts is None else contacts
        right, left, table = c[0:6].any(), c[6:12].any(), c[12] > 0
        if right and left:
            return 3 if table else 4
        if right:
            return 2
        return 5 if left else 1

    def object_support_forces(self, by_part: bool = False) -> tuple[float, ...]:
        """``(hands, table)``: upward force (N, world z) the hands and the table exert on the
        object now, summed over the active contacts (``mj_contactForce``); with ``by_part``,
        ``(palms, fingers, table)``."""
        m, d = self.model, self.data
        palms = fingers = table = 0.0
        f = np.zeros(6)
        for i in range(d.ncon):
            con = d.contact[i]
            if con.efc_address < 0:
                continue
            c0, c1 = self._geom_code[con.geom[0]], self._geom_code[con.geom[1]]
            if _OBJECT not in (c0, c1):
                continue
            mujoco.mj_contactForce(m, d, i, f)
            # The contact frame's rows are world axes of the frame; the force is on geom 1
            # from geom 0 along +normal (frame row 0).
            fz = float(con.frame.reshape(3, 3).T[2] @ f[:3])
            fz = fz if c1 == _OBJECT else -fz
            other = c0 if c1 == _OBJECT else c1
            if other == _TABLE:
                table += fz
            elif other >= _HAND and (other - _HAND) % 6 == 5:
                palms += fz
            elif other >= _HAND:
                fingers += fz
        return (palms, fingers, table) if by_part else (palms + fingers, table)

    # ------------------------------------------------------------------ physics loop
    def _apply_targets(self) -> None:
        """Write the impedance targets and finger targets into ``data.ctrl``."""
        ctrl, des = self.data.ctrl, self._desired
        # ref-frame position (R^T (p - p_ref)) and rotation vector (yaw about the ref's z image)
        ctrl[self._imp_lin] = (self._ref_block @ (des[:, :3] - self._ref_pos).ravel()).reshape(2, 3)
        ctrl[self._imp_rot] = des[:, 3:4] * self._yaw_axis
        ctrl[self._finger_act] = self._closure[:, None] * _FINGER_MAX

    def _simulate(self, n_samples: int) -> tuple[np.ndarray, str | None]:
        """Advance ``n_samples`` sensor periods; return the trace and any physics error."""
        m, d = self.model, self.data
        raw = np.empty((n_samples, m.nsensordata))
        substeps, sensordata = self._substeps, self._sensordata
        for i in range(n_samples):
            mujoco.mj_step(m, d, substeps)
            raw[i] = sensordata
        error = self._physics_error()
        if error is not None:
            # MuJoCo resets the state (its clock included) on a bad qpos/qvel/qacc: keep the
            # samples before the clock fell behind.
            expected = self._clock_start + self.sensor_dt * np.arange(1, n_samples + 1)
            behind = np.flatnonzero(raw[:, -1] < expected - 0.5 * self.sensor_dt)
            raw = raw[: int(behind[0]) if behind.size else n_samples]
        self._clock_start = d.time
        return raw[:, :-1], error

    def _physics_error(self) -> str | None:
        return instability_error(self._warning_counts, self.data.time)

    def _check_action(self, action: object) -> np.ndarray:
        """Return ``action`` as float64; ``ValueError`` naming the space unless it is in it."""
        return check_box_action(action, self.action_space)

    # ------------------------------------------------------------------ teaching
    def teaching_scene(self) -> TeachingScene:
        """What the kinesthetic teacher sees now (``lfd_gym.box_teacher``)."""
        o = self.object_spec
        return TeachingScene(
            time=float(self.data.time),
            object_position=self.object_position(),
            object_yaw=self.object_yaw(),
            half_width=o.half_width,
            grasp_height=o.grasp_height,
            table_height=TABLE_HEIGHT,
            round_object=o.shape != "box",
            desired=self._desired.copy(),
            home=self._home.copy(),
        )

    def teaching_action(self) -> np.ndarray:
        """The action the teacher's guidance amounts to this step (``supported=True`` only)."""
        if self.teacher is None:
            raise RuntimeError("teaching_action() needs supported=True (a kinesthetic teacher)")
        a = self.teacher.action(
            self.teaching_scene(), self.control_dt, self.position_step, self.yaw_step
        )
        return a.astype(np.float32)

    def task_primitive(self, name: str, duration: float = 1.0) -> np.ndarray:
        """Actions of a task motor primitive (Section IV-C): ``"move-left"`` moves both hands'
        targets 10 cm left (+y), ``"raise"`` 10 cm up, along minimum-jerk profiles over
        ``duration`` s, holding the yaw and the current closure.

        Returns
        -------
        array, shape (round(duration / control_dt), 10)
        """
        if name not in TASK_PRIMITIVES:
            raise ValueError(f"name must be one of {tuple(TASK_PRIMITIVES)}, got {name!r}")
        n = round(duration / self.control_dt)
        if n < 1 or not np.isclose(n * self.control_dt, duration):
            raise ValueError(f"duration must be a positive multiple of {self.control_dt} s")
        tau = np.arange(n + 1) / n
        s = tau**3 * (10.0 + tau * (-15.0 + 6.0 * tau))
        steps = np.diff(s)[:, None] * TASK_PRIMITIVES[name][None, :] / self.position_step
        if np.abs(steps).max() > 1.0:
            raise ValueError(f"duration={duration} s is too short for the action's step limit")
        a = np.zeros((n, 10))
        for k in (0, 1):
            a[:, 5 * k : 5 * k + 3] = steps
            a[:, 5 * k + 4] = 2.0 * self._closure[k] - 1.0
        return a

    # ------------------------------------------------------------------ episode
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset; ``options={"object_pose": (x, y, yaw)}`` places the object (m, m, rad)."""
        if options is not None:
            unknown = set(options) - {"object_pose"}
            if unknown:
                raise ValueError(
                    f"options {sorted(unknown)} not understood; expected 'object_pose'"
                )
        self._options = options
        return super().reset(seed=seed, options=options)

    def _object_pose(self) -> tuple[float, float, float]:
        rng = self.np_random
        x, y = rng.uniform(OBJECT_REGION_LOW, OBJECT_REGION_HIGH)
        yaw = float(rng.uniform(-OBJECT_MAX_YAW, OBJECT_MAX_YAW))
        opts = self._options or {}
        if "object_pose" in opts:
            pose = np.asarray(opts["object_pose"], dtype=np.float64)
            ok = (
                pose.shape == (3,)
                and np.isfinite(pose).all()
                and (pose[:2] >= OBJECT_REGION_LOW - 1e-9).all()
                and (pose[:2] <= OBJECT_REGION_HIGH + 1e-9).all()
                and abs(pose[2]) <= OBJECT_MAX_YAW + 1e-9
            )
            if not ok:
                raise ValueError(
                    "options['object_pose'] must be (x, y, yaw) with x, y (m) in "
                    f"{OBJECT_REGION_LOW.tolist()} .. {OBJECT_REGION_HIGH.tolist()} and |yaw| <= "
                    f"{OBJECT_MAX_YAW:.4f} rad, got {opts['object_pose']!r}"
                )
            x, y, yaw = (float(v) for v in pose)
        return float(x), float(y), yaw

    def reset_model(self) -> np.ndarray:
        m, d = self.model, self.data
        x, y, yaw = self._object_pose()
        qpos = self.init_qpos.copy()
        for side in SIDES:
            qpos[self._arm_qpos[side]] = self._home_qpos[side]
        z = TABLE_HEIGHT + self.object_spec.half_height
        qpos[self._obj_qpos : self._obj_qpos + 7] = [x, y, z, math.cos(yaw / 2), 0, 0,
                                                     math.sin(yaw / 2)]  # fmt: skip
        d.qpos[:] = qpos
        d.qvel[:] = 0.0
        self._desired = self._home.copy()
        self._closure = np.zeros(2)
        self._apply_targets()
        mujoco.mj_forward(m, d)
        self._clock_start = float(d.time)
        self._object_start = np.array([x, y, z])
        self._object_yaw0 = yaw
        self._lifted_time = 0.0
        self._prev_y = y
        self.teacher = None
        if self.supported:
            self.teacher = BoxLiftTeacher.sample(self.demonstration, self.np_random)
            self.teacher.max_speed = 0.9 * self.position_step / self.control_dt
            self.teacher.max_yaw_rate = 0.9 * self.yaw_step / self.control_dt
            self.teacher.push = self.demonstration_push
        dists = self.object_distances()
        self._contacts = self.finger_contacts(dists)
        self._reach0 = self.palm_reach()
        self._progress_left = 0.0
        return self._get_obs(self._contacts, dists)

    def palm_reach(self) -> np.ndarray:
        """Each palm's distance from the object's centre less its half width (m, >= 0; right,
        left), the grasp task's ``reward_reach`` distances."""
        pos = self.data.xpos[self._obj_body]
        reach = np.sqrt(np.square(self.data.site_xpos[self._palm_site] - pos).sum(axis=1))
        return np.maximum(reach - self.object_spec.half_width, 0.0)

    def task_progress(self, phase: int | None = None, on_table: bool = True) -> float:
        """Graded progress towards the task's success test, in [0, 1] (1 on success).

        Per hand, 1 while it touches the object (the phase's contact test), else half the
        fraction of its palm's way from the reset to the object (``palm_reach``,
        ``fraction_toward``). ``"grasp"``: the mean of the two hands' values and the fraction
        of ``hold_time`` held in phase 4; ``"lift"``: of the two hands' and, in phase 4, the
        fraction of the 5 cm height; ``"move-left"``: the fraction of the 10 cm to the left
        while the object is on the table (off it, the value it had when it last was).
        """
        phase = self.phase(self._contacts) if phase is None else phase
        if self.task == "move-left":
            if on_table:
                dy = float(self.data.xpos[self._obj_body, 1]) - float(self._object_start[1])
                self._progress_left = fraction_toward(dy, 0.0, low=0.10)
            return self._progress_left
        touch = (phase in (2, 3, 4), phase in (5, 3, 4))
        hands = sum(
            1.0 if t else 0.5 * fraction_toward(r, r0, high=0.0)
            for t, r, r0 in zip(
                touch, self.palm_reach().tolist(), self._reach0.tolist(), strict=True
            )
        )
        if self.task == "grasp":
            held = self._lifted_time >= self.hold_time - 1e-9  # the success test's own rounding
            third = 1.0 if held else self._lifted_time / self.hold_time
        else:
            h = float(self.data.xpos[self._obj_body, 2]) - (
                TABLE_HEIGHT + self.object_spec.half_height
            )
            third = fraction_toward(h, 0.0, low=0.05) if phase == 4 else 0.0
        return (hands + third) / 3.0

    def _get_reset_info(self) -> dict[str, Any]:
        return {
            "sensor_trace": pad_trace(self._sensordata[None, :-1].copy(), self.max_trace_samples),
            "sensor_trace_len": 1,
            "is_success": False,
            "task_progress": self.task_progress(),
            "phase": self.phase(self._contacts),
            "object_pose": np.array([*self._object_start[:2], self._object_yaw0]),
        }

    def _get_obs(self, contacts: np.ndarray, dists: tuple[np.ndarray, float]) -> np.ndarray:
        d, o = self.data, self._obs
        b = self._obj_body
        o[0:3] = d.xpos[b]
        o[3:7] = d.xquat[b]
        o[7:10] = d.qvel[self._obj_dof : self._obj_dof + 3]
        o[10:13] = d.qvel[self._obj_dof + 3 : self._obj_dof + 6]
        o[13:19] = d.site_xpos[self._palm_site].ravel()
        x = d.site_xmat[self._palm_site]
        o[19] = math.atan2(x[0, 3], x[0, 0])
        o[20] = math.atan2(x[1, 3], x[1, 0])
        vel = self._vel6
        for k, site in enumerate(self._palm_site_ids):
            mujoco.mj_objectVelocity(self.model, d, _SITE, site, vel, 0)
            o[21 + 3 * k : 24 + 3 * k] = vel[3:]
        o[27:35] = self._desired.ravel()
        o[35:37] = self._closure
        o[37:97] = d.sensordata[self._enc_tau_adr]
        o[97:110] = contacts
        o[110:120] = self.fingertip_distances(dists)
        o[120] = dists[1]
        return o.copy()

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        a = self._check_action(action).reshape(2, 5)
        des = self._desired
        np.clip(des + a[:, :4] * self._step_scale, self._des_low, self._des_high, out=des)
        self._closure = 0.5 * (a[:, 4] + 1.0)
        self._apply_targets()
        trace, error = self._simulate(self._samples_per_step)
        dists = self.object_distances()
        contacts = self.finger_contacts(dists)
        self._contacts = contacts
        phase = self.phase(contacts)
        terms, success, fallen, height = self._reward(a.ravel(), phase, dists, error is None)
        info: dict[str, Any] = {
            "sensor_trace": pad_trace(trace, self.max_trace_samples),
            "sensor_trace_len": len(trace),
            **terms,
            "is_success": success,
            "task_progress": self.task_progress(phase, dists[1] < CONTACT_DISTANCE),
            "phase": phase,
            "box_height": height,
            "lifted_time": self._lifted_time,
        }
        terminated = (success and self.terminate_on_success) or fallen
        if error is not None:
            info["physics_error"] = error
        if self.render_mode == "human":
            self.render()
        reward = float(sum(terms.values()))
        return self._get_obs(contacts, dists), reward, terminated, error is not None, info

    def _reward(
        self, a: np.ndarray, phase: int, dists: tuple, ok: bool
    ) -> tuple[dict[str, float], bool, bool, float]:
        """Reward terms of the task (see the manual), success and object-fallen flags, and the
        object's height gain (m)."""
        pos = self.data.xpos[self._obj_body]
        h = float(pos[2]) - (TABLE_HEIGHT + self.object_spec.half_height)
        fallen = ok and h < -_FALLEN
        self._lifted_time = self._lifted_time + self.control_dt if (ok and phase == 4) else 0.0
        terms: dict[str, float] = {}
        if self.task == "grasp":
            success = ok and self._lifted_time >= self.hold_time - 1e-9
            terms["reward_reach"] = -self.reach_weight * float(self.palm_reach().sum())
            terms["reward_hold"] = self.hold_reward if phase == 4 else 0.0
            terms["reward_success"] = self.success_bonus if success else 0.0
        elif self.task == "lift":
            success = ok and phase == 4 and h >= 0.05
            terms["reward_height"] = self.height_weight * h
            terms["reward_centre"] = -self.centre_weight * abs(float(pos[1]))
        else:
            y = float(pos[1])
            success = ok and y - self._object_start[1] >= 0.10 and dists[1] < CONTACT_DISTANCE
            terms["reward_left"] = self.left_weight * (y - self._prev_y)
            terms["reward_height"] = -self.height_weight * max(h, 0.0)
            self._prev_y = y
        terms["reward_ctrl"] = -self.ctrl_cost_weight * float(a @ a)
        return terms, bool(success), bool(fallen), h


#: Registered horizon of the box ids (``max_episode_steps``): 40 s at 10 Hz.
BOX_HORIZON = 400
#: m: a palm this far from its face earns ``1 - tanh(1) = 0.24`` of its hand's reach stage.
_REACH_SCALE = 0.2


class BoxLiftV1Env(BoxLiftEnv):
    """``lfd_gym/BoxLift-v1``: ``BoxLift-v0``'s world, tasks and success tests under a staged,
    bounded, non-negative reward whose optimum is the task.

    Everything of ``BoxLiftEnv`` (scene, control, observation, phases, success tests,
    demonstrations) is as documented there, except the rewards, the end of an episode on
    success and the progress of a fallen object.

    ## Rewards
    Every step pays a stage value ``reward_stage`` in [0, 1] of the state after the step, built
    on the five contact phases (Fig. 3), as ManiSkill's staged dense rewards and robosuite's
    ``TwoArmLift`` (reach, then grasp, then lift; each stage's value above every value of the
    stages before it). Per hand, ``hand = 1`` while it touches the object, else
    ``0.5 (1 - tanh(d / 0.2 m))`` with d its palm's ``palm_reach`` distance; ``hands`` is the
    mean of the two.

    * ``"grasp"``: ``0.5 hands`` outside phase 4 (0.5 in phase 3: both hands on the object,
      the object on the table); in phase 4 (lifted with both hands)
      ``0.5 + 0.25 min(h / 5 cm, 1) + 0.25 min(t_held / hold_time, 1)``, so the height counts
      only in the grasped phase and a hold that is broken starts its last quarter again.
    * ``"lift"``: ``0.5 hands`` outside phase 4, ``0.5 + 0.5 min(h / 5 cm, 1)`` in it.
    * ``"move-left"`` (the paper: move the box left quickly, no height): ``0.25 hands +
      0.75 Phi``, with ``Phi = clip(dy / 10 cm, 0, 1)`` of the object's leftward travel while it
      is on the table (0 while it is off it): a potential of the state, paid at every step, so
      travel made on the way to a fall is not kept: a fall ends the payments.

    ``reward_success`` on the step that meets the task's success test (then the episode
    terminates, with ``terminate_on_success``): ``horizon - t``, the stage value 1 for every
    step left to the ``horizon`` (t: steps since the reset, this one included), so a success
    is worth at least holding it to the horizon (Gymnasium's rule for early termination,
    settled the other way round by robosuite's fixed horizon). Without ``terminate_on_success``
    a success step pays its stage value only. The object falling off the table terminates with
    0 for that step: every step of any continuation pays more than 0 (``1 - tanh`` > 0), so a
    fall is strictly worse than continuing. No term is negative (no control cost).
    ``info["reward_stage"]`` and ``info["reward_success"]`` hold the terms.

    ## Progress
    As ``BoxLift-v0``, but 0 once the object has fallen (a knock-off is no progress).

    ## Arguments
    Those of ``BoxLift-v0`` without its reward weights (``reach_weight``, ``hold_reward``,
    ``success_bonus``, ``height_weight``, ``centre_weight``, ``left_weight``,
    ``ctrl_cost_weight``), and ``horizon`` (default 400, the registered ``max_episode_steps``:
    set it to the ``TimeLimit`` you use).

    ## Version History
    * v1: the staged reward, success worth the rest of the horizon, a fall worth nothing, the
      progress of a fallen object 0 (the task-design issue's exploit suite,
      ``lfd_gym.exploits``: on v0 a dip before the 15 s hold ends out-scored the grasp, and a
      box held 3-4 cm up out-scored the lift).
    * v0: ``BoxLiftEnv``.
    """

    def __init__(self, *, horizon: int = BOX_HORIZON, **kwargs: Any) -> None:
        refuse_kwargs(
            kwargs,
            {
                "reach_weight",
                "hold_reward",
                "success_bonus",
                "height_weight",
                "centre_weight",
                "left_weight",
                "ctrl_cost_weight",
            },
            "BoxLift-v1 (its reward has no weights; see the manual)",
        )
        check_horizon(horizon)
        super().__init__(**kwargs)
        self.horizon = int(horizon)
        self._t = 0
        self._fallen = False

    def reset_model(self) -> np.ndarray:
        self._t = 0
        self._fallen = False
        return super().reset_model()

    def hands_stage(self, phase: int) -> float:
        """The mean over the two hands of 1 (touching) or ``0.5 (1 - tanh(d / 0.2 m))``."""
        touch = (phase in (2, 3, 4), phase in (5, 3, 4))
        reach = self.palm_reach()
        return 0.5 * sum(
            1.0 if t else 0.5 * (1.0 - math.tanh(d / _REACH_SCALE))
            for t, d in zip(touch, reach.tolist(), strict=True)
        )

    def _reward(
        self, a: np.ndarray, phase: int, dists: tuple, ok: bool
    ) -> tuple[dict[str, float], bool, bool, float]:
        """v1's terms (see the manual); success, fall and height as ``BoxLift-v0``'s tests."""
        _, success, fallen, h = super()._reward(a, phase, dists, ok)
        self._t += 1
        self._fallen = self._fallen or fallen
        hands = self.hands_stage(phase)
        lift = min(max(h, 0.0) / 0.05, 1.0)
        if fallen:
            stage = 0.0
        elif self.task == "grasp":
            held = min(self._lifted_time / self.hold_time, 1.0)
            stage = 0.5 + 0.25 * lift + 0.25 * held if phase == 4 else 0.5 * hands
        elif self.task == "lift":
            stage = 0.5 + 0.5 * lift if phase == 4 else 0.5 * hands
        else:
            on_table = dists[1] < CONTACT_DISTANCE
            dy = float(self.data.xpos[self._obj_body, 1]) - float(self._object_start[1])
            stage = 0.25 * hands + 0.75 * (min(max(dy / 0.10, 0.0), 1.0) if on_table else 0.0)
        bonus = (
            float(max(self.horizon - self._t, 0)) if success and self.terminate_on_success else 0.0
        )
        return {"reward_stage": stage, "reward_success": bonus}, success, fallen, h

    def task_progress(self, phase: int | None = None, on_table: bool = True) -> float:
        """``BoxLift-v0``'s progress, 0 once the object has fallen off the table."""
        progress = super().task_progress(phase, on_table)
        return 0.0 if self._fallen else progress
