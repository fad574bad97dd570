"""The apple paper's learning stages: LfD, then simulation, then "hardware" (a MuJoCo arm).

*Integrating simulation with robotic learning from demonstration*, Fig. 2 ("The learning
process") and the Method section:

1. **LfD.** One DMP per robot-base axis (Eqs. (1)-(4), ``baselines.dmp``) learned from a human
   wrist demonstration (24 points, mm; ``lfd_gym.human_demos``); "the start and goal points of
   each axis were defined based on robot position": the start is the robot's grasp site at
   home, the goal the grasp position (the apple's centre, where the grasp site must be).
2. **Simulation** (:func:`simulation_stage`): the kinematic model, i.e. the DMP trajectory
   executed exactly, and 5000 PI² iterations of 10 roll-outs under the MSA (Eq. (5)) or MCA
   (Eq. (6)) cost (``baselines.pi2.optimise_kinematic``).
3. **Hardware** (:func:`hardware_stage`): ``lfd_gym/AppleReach-v0`` stands in for the Motoman.
   Each roll-out's DMP is sampled at the 24 via points and "sent to the robot": the arm follows
   them through its controller (:class:`ArmExecutor`), and "the robot's current position was
   sampled at constant time intervals of 2 sec" — here the grasp site at the 24 via-point times
   — and "these positions were used to compute the cost function and to accordingly update the
   DMP weights": the same MSA/MCA cost, with accelerations from finite differences of the
   measured positions. Two iterations of ten roll-outs, as in the paper.

**The robot's controller** (:class:`ArmExecutor`; the Motoman's role of moving through via
positions). Via point i is due at t_i = i T / 23 (T = 46 s: the paper's trajectory "contained
24 via positions and took about 46 sec"). Between via points the reference moves linearly; the
commanded grasp-site velocity is that segment's velocity plus ``track_gain`` (1/s) times the
position error, the gripper's orientation turns from its home orientation to the grasp
orientation (up axis along the stem, approach axis the demonstration's approach direction made
perpendicular to the stem) along a minimum-jerk profile over the first ``orient_fraction`` of
the movement, tracked with ``orient_gain`` (1/s). After the last via point the arm holds it and
closes the gripper for ``close_time`` s; success is ``info["is_success"]`` at the end. Commands
beyond the action box are clipped to it (the controller's speed limit). The robot starts at
home without reset noise, as an industrial arm does.

**Two success tests.** ``Execution.success`` is the env's ``info["is_success"]`` at the end
of the closing (grasp site within 2 cm of the apple centre, up axis within 25 deg of the stem,
both fingers on the apple, stem intact). It cannot tell a learned DMP from the LfD one: the
LfD DMPs already end within 9 mm. :class:`StrictGraspTest` (``Execution.strict_success``) is
the test a grasp engineer would sign off, judged *at the moment the fingers start to close*
(the end of the movement, before the fingers can drag the fruit to the centre): the grasp site
within 2 mm of the apple centre and the up axis within 10 deg of the stem; nothing touched the
apple before the fingers closed (no finger swept into it); and after the closing both fingers
hold it, the stem is intact and the apple still hangs from the tree (not knocked off: the
detachment is the next sub-movement). Why 2 mm: the apple's position is known exactly here
and the arm repeats to a fraction of a millimetre, so a larger error at the closing is the
motion plan's own (the DMP not reaching its goal), not the positioning's; an error along the
closing axis makes one finger arrive first and shove the fruit, one along the other axes closes
the fingers off the equator. 2 mm is 5 % of the apple's radius. The experiments also report
the verdict at 5, 10 and 20 mm, so a reader who would accept a coarser grasp can read it off.

**Clearance** (:func:`finger_clearance`): the grasp planner's cost term that keeps the open
gripper's fingers and palm a margin away from the apple while the hand approaches it.

**Retargeting** (:func:`retarget`): a DMP learned for one apple reaches another by moving its
goal to the new apple's grasp position (the weights and the start stay); the orientation target
follows the new stem.

Written by hand: the paper's procedure; PI², DMPs and costs come from ``baselines``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import gymnasium as gym
import mujoco
import numpy as np

import lfd_gym  # noqa: F401  (registers the ids)
from baselines.costs import COST_KINDS, CostScales, cost_scales, cost_terms
from baselines.dmp import DMP, _positive, _positive_int, _trajectory, _vector
from baselines.pi2 import (
    DEFAULT_NOISE_UNITS,
    N_ROLLOUTS,
    NOISE_STD,
    PI2,
    KinematicResult,
    noise_scale,
    optimise_kinematic,
)
from lfd_gym.apple_teacher import grasp_rotation

__all__ = [
    "DURATION",
    "ENV_ID",
    "ArmExecutor",
    "Execution",
    "GraspTarget",
    "HardwareResult",
    "StrictGraspTest",
    "dmp_via_points",
    "finger_clearance",
    "grasp_rotation",
    "gripper_gap",
    "hardware_stage",
    "measured_terms",
    "percent_change",
    "retarget",
    "simulation_stage",
]

ENV_ID = "lfd_gym/AppleReach-v0"
DURATION = 46.0  # s, the robot's 24-via-point trajectory (the paper)
N_POINTS = 24  # via points (the paper)
N_HARDWARE_ITERATIONS = 2  # PI² iterations on the robot (the paper)
CLOSE_TIME = 1.0  # s, gripper closing after the last via point
TRACK_GAIN = 2.0  # 1/s, position feedback of the via-point follower
ORIENT_GAIN = 2.0  # 1/s, orientation feedback
ORIENT_FRACTION = 0.5  # the grasp orientation is reached by this fraction of the movement
TRACKING_TOLERANCE = 5.0  # mm, |measured - via point| the follower keeps (tested)
STRICT_POSITION_TOLERANCE = 0.002  # m, grasp site to apple centre when the fingers close
STRICT_ORIENTATION_TOLERANCE_DEG = 10.0  # deg, up axis to stem when the fingers close
CLEARANCE_MARGIN = 10.0  # mm, free space kept between the apple and the open gripper
# The open gripper in the grasp-site frame (mm; axes up, closing, approach), from
# lfd_gym/assets/industrial_arm_body.xml: box centres and half sizes of both fingers (inner
# faces 62 mm from the centre when open, 12 x 30 x 100 mm) and the palm; the apple's radius.
_GRIPPER_BOXES_MM = np.array([
    [[0.0, 68.0, -5.0], [15.0, 6.0, 50.0]],  # finger (one side)
    [[0.0, -68.0, -5.0], [15.0, 6.0, 50.0]],  # finger (other side)
    [[0.0, 0.0, -70.0], [25.0, 75.0, 15.0]],  # palm
])  # fmt: skip
_APPLE_RADIUS_MM = 40.0


# --------------------------------------------------------------------------- targets


@dataclass(frozen=True)
class GraspTarget:
    """An apple to grasp and the direction to approach it from.

    Attributes
    ----------
    apple_position : array, shape (3,)
        Apple centre (m, robot base).
    stem_direction : array, shape (3,)
        Unit stem direction (apple -> branch).
    approach : array, shape (3,)
        Approach direction (the demonstration's), unit.
    """

    apple_position: np.ndarray
    stem_direction: np.ndarray
    approach: np.ndarray

    @property
    def goal_mm(self) -> np.ndarray:
        """The DMP goal: the grasp-site position at the grasp, the apple centre (mm)."""
        return 1000.0 * np.asarray(self.apple_position, dtype=float)

    def rotation(self) -> np.ndarray:
        """The gripper frame at the grasp (:func:`grasp_rotation`)."""
        return grasp_rotation(self.stem_direction, self.approach)


# --------------------------------------------------------------------------- the arm


def _rotvec(R: np.ndarray) -> np.ndarray:
    """Rotation vector (axis × angle) of a rotation matrix."""
    q = np.empty(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(R).ravel())
    v = np.empty(3)
    mujoco.mju_quat2Vel(v, q, 1.0)
    return v


def _rotation(rotvec: np.ndarray) -> np.ndarray:
    angle = float(np.linalg.norm(rotvec))
    if angle < 1e-12:
        return np.eye(3)
    q = np.empty(4)
    mujoco.mju_axisAngle2Quat(q, rotvec / angle, angle)
    R = np.empty(9)
    mujoco.mju_quat2Mat(R, q)
    return R.reshape(3, 3)


@dataclass
class Execution:
    """One trajectory executed on the arm.

    Attributes
    ----------
    via_points : array, shape (24, 3)
        The commanded via points (mm).
    measured : array, shape (24, 3)
        Grasp-site positions at the via-point times (mm): the trajectory the costs use.
    path : array, shape (n_steps + 1, 3)
        Grasp-site position after the reset and after every control step (mm).
    success : bool
        ``info["is_success"]`` at the end of the gripper closing.
    grasped, stem_attached, stem_intact : bool
        The env's flags at the end.
    touched_early : bool
        Whether the gripper or arm touched the apple before the gripper closed.
    grasp_distance, grasp_angle : float
        Final grasp-site to apple distance (m) and up-axis to stem angle (rad).
    close_distance, close_angle : float
        The same at the moment the fingers start to close (the end of the movement); NaN if
        the run stopped before.
    strict_success : bool
        :class:`StrictGraspTest` (the executor's) passed.
    """

    via_points: np.ndarray = field(repr=False)
    measured: np.ndarray = field(repr=False)
    path: np.ndarray = field(repr=False)
    success: bool
    grasped: bool
    stem_attached: bool
    stem_intact: bool
    touched_early: bool
    grasp_distance: float
    grasp_angle: float
    close_distance: float = math.nan
    close_angle: float = math.nan
    strict_success: bool = False

    @property
    def tracking_error(self) -> float:
        """Largest ``|measured - via point|`` over the 24 via points (mm)."""
        return float(np.linalg.norm(self.measured - self.via_points, axis=1).max())


@dataclass(frozen=True)
class StrictGraspTest:
    """A grasp test judged when the fingers close (see the module docstring for why).

    Attributes
    ----------
    position_tolerance : float
        m, grasp site to apple centre at the moment the fingers start to close (0.002).
    orientation_tolerance_deg : float
        deg, gripper up axis to stem at that moment (10).

    The test passes when the env's own success holds at the end, nothing touched the apple
    before the closing, the apple still hangs from the tree, and both errors at the closing are
    within their tolerances.
    """

    position_tolerance: float = STRICT_POSITION_TOLERANCE
    orientation_tolerance_deg: float = STRICT_ORIENTATION_TOLERANCE_DEG

    def __post_init__(self) -> None:
        _positive("position_tolerance", self.position_tolerance)
        _positive("orientation_tolerance_deg", self.orientation_tolerance_deg)

    def passed(
        self, *, success: bool, touched_early: bool, stem_attached: bool,
        close_distance: float, close_angle: float,
    ) -> bool:  # fmt: skip
        """Whether a grasp with these outcomes passes (NaN errors fail)."""
        return bool(
            success
            and not touched_early
            and stem_attached
            and close_distance <= self.position_tolerance
            and close_angle <= math.radians(self.orientation_tolerance_deg)
        )


class ArmExecutor:
    """Runs 24-via-point trajectories on ``lfd_gym/AppleReach-v0`` (the "hardware").

    Parameters
    ----------
    duration : float
        T (s): via point i is due at i T / (n_points - 1). ``T / (n_points - 1)`` must be a
        multiple of the env's ``control_dt`` (0.05 s).
    n_points : int
        Via points (24).
    close_time : float
        Gripper closing time after the last via point (s).
    track_gain, orient_gain : float
        Feedback gains (1/s) of position and orientation.
    orient_fraction : float
        Fraction of T over which the gripper turns to its grasp orientation.
    supported : bool
        The env's supported condition (the stem cannot break).
    strict_test : StrictGraspTest
        The test behind ``Execution.strict_success`` (default tolerances 2 mm, 10 deg).

    Examples
    --------
    >>> ex = ArmExecutor(duration=4.6)
    >>> target = GraspTarget(np.array([0.9, 0.0, 0.85]), np.array([0, 0, 1.0]), np.eye(3)[0])
    >>> y0 = ex.home_mm()
    >>> via = y0 + np.linspace(0.0, 1.0, 24)[:, None] * (target.goal_mm - y0)
    >>> run = ex.execute(via, target)
    >>> bool(run.measured.shape == (24, 3))
    True
    """

    def __init__(
        self,
        *,
        duration: float = DURATION,
        n_points: int = N_POINTS,
        close_time: float = CLOSE_TIME,
        track_gain: float = TRACK_GAIN,
        orient_gain: float = ORIENT_GAIN,
        orient_fraction: float = ORIENT_FRACTION,
        supported: bool = False,
        strict_test: StrictGraspTest | None = None,
    ) -> None:
        self.duration = _positive("duration", duration)
        self.n_points = _positive_int("n_points", n_points)
        if self.n_points < 2:
            raise ValueError(f"n_points must be at least 2, got {n_points}")
        self.close_time = float(close_time)
        if not (np.isfinite(self.close_time) and self.close_time >= 0):
            raise ValueError(f"close_time must be a finite number >= 0, got {close_time!r}")
        self.track_gain = _positive("track_gain", track_gain)
        self.orient_gain = _positive("orient_gain", orient_gain)
        self.orient_fraction = _positive("orient_fraction", orient_fraction)
        if strict_test is not None and not isinstance(strict_test, StrictGraspTest):
            raise TypeError(f"strict_test must be a StrictGraspTest, got {strict_test!r}")
        self.strict_test = strict_test or StrictGraspTest()
        self.env = gym.make(
            ENV_ID, supported=supported, reset_noise_scale=0.0, terminate_on_success=False
        ).unwrapped
        dt = self.env.dt
        per_via = self.duration / (self.n_points - 1) / dt
        if abs(per_via - round(per_via)) > 1e-9 or round(per_via) < 1:
            raise ValueError(
                f"duration / (n_points - 1) = {self.duration / (self.n_points - 1)} s must be a "
                f"multiple of the env's control_dt = {dt} s"
            )
        self._per_via = round(per_via)
        self._n_close = round(self.close_time / dt)

    def reset(self, target: GraspTarget | None = None, seed: int = 0) -> dict:
        """Reset the arm at home with ``target``'s apple (default apple if None)."""
        options = None
        if target is not None:
            options = {
                "apple_position": target.apple_position,
                "stem_direction": target.stem_direction,
            }
        self.env.randomize_apple = False
        _, info = self.env.reset(seed=seed, options=options)
        return info

    def home_mm(self) -> np.ndarray:
        """The grasp site at home (mm): the robot's start y0."""
        self.reset()
        return 1000.0 * self.env.grasp_position()

    def sample_targets(self, n: int, seed: int, approach: np.ndarray) -> list[GraspTarget]:
        """``n`` apples drawn from the env's randomisation region (reset seeds seed .. seed+n-1)."""
        n = _positive_int("n", n)
        self.env.randomize_apple = True
        targets = []
        for i in range(n):
            _, info = self.env.reset(seed=seed + i)
            targets.append(GraspTarget(info["apple_position"], info["stem_direction"],
                                       np.asarray(approach, dtype=float)))  # fmt: skip
        self.env.randomize_apple = False
        return targets

    def execute(self, via_points_mm: np.ndarray, target: GraspTarget) -> Execution:
        """Follow ``via_points_mm`` (shape (n_points, 3), mm) to ``target``, then close."""
        via_mm = _trajectory("via_points_mm", via_points_mm)
        if via_mm.shape != (self.n_points, 3):
            raise ValueError(
                f"via_points_mm must have shape ({self.n_points}, 3), got {via_mm.shape}"
            )
        env = self.env
        self.reset(target)
        via = via_mm / 1000.0
        h = self.duration / (self.n_points - 1)
        dt = env.dt
        R_home = env.grasp_rotation()
        turn = _rotvec(target.rotation() @ R_home.T)
        scale = np.array([env.max_linear_speed] * 3 + [env.max_angular_speed] * 3)
        n_move = self._per_via * (self.n_points - 1)
        path = [env.grasp_position()]
        measured = [path[0]]
        touched = False
        info: dict = {}
        close_distance = close_angle = math.nan
        for k in range(n_move + self._n_close):
            t = k * dt
            if k == n_move:  # the fingers start to close now
                close_distance, close_angle = env.grasp_errors()
            if k < n_move:
                i = k // self._per_via
                frac = (t - i * h) / h
                ref = via[i] + frac * (via[i + 1] - via[i])
                v = (via[i + 1] - via[i]) / h + self.track_gain * (ref - path[-1])
                tau = min(1.0, (t + dt) / (self.orient_fraction * self.duration))
                s = tau**3 * (10.0 + tau * (-15.0 + 6.0 * tau))
                grip = -1.0
            else:
                v = self.track_gain * (via[-1] - path[-1])
                s, grip = 1.0, 1.0
            R_ref = _rotation(s * turn) @ R_home
            w = self.orient_gain * _rotvec(R_ref @ env.grasp_rotation().T)
            a = np.clip(np.concatenate([v, w]) / scale, -1.0, 1.0)
            _, _, _, truncated, info = env.step(np.append(a, grip).astype(np.float32))
            path.append(env.grasp_position())
            if k < n_move:
                touched = touched or bool(env.contact_flags()[:3].any())
                if (k + 1) % self._per_via == 0:
                    measured.append(path[-1])
            if truncated:  # a physics blow-up: the arm stopped
                break
        measured += [path[-1]] * (self.n_points - len(measured))
        success = bool(info.get("is_success", False))
        strict = self.strict_test.passed(
            success=success, touched_early=touched, stem_attached=bool(env.stem_attached),
            close_distance=close_distance, close_angle=close_angle,
        )  # fmt: skip
        return Execution(
            via_points=via_mm,
            measured=1000.0 * np.array(measured),
            path=1000.0 * np.array(path),
            success=success,
            grasped=bool(info.get("grasped", False)),
            stem_attached=bool(env.stem_attached),
            stem_intact=bool(env.stem_intact),
            touched_early=touched,
            grasp_distance=float(info.get("grasp_distance", math.nan)),
            grasp_angle=float(info.get("grasp_angle", math.nan)),
            close_distance=float(close_distance),
            close_angle=float(close_angle),
            strict_success=strict,
        )


# --------------------------------------------------------------------------- clearance


def gripper_gap(positions_mm: np.ndarray, target: GraspTarget) -> np.ndarray:
    """Free space between the apple and the open gripper at grasp-site positions (mm).

    The apple centre is expressed in the grasp frame (``target.rotation()``; the controller has
    turned the gripper to it by mid-movement, and only the end of the path comes near the
    apple) and its distance to the nearest of the open gripper's boxes (both fingers, inner
    faces 62 mm from the centre, 12 x 30 x 100 mm, and the palm; from the MJCF) less the
    apple's radius (40 mm) is the gap: negative where a box would be inside the apple. At the
    grasp pose itself (the site at the centre) the gap is 15 mm: the palm is 55 mm behind the
    centre (the fingers' play is 22 mm on each side).

    Parameters
    ----------
    positions_mm : array, shape (..., 3)
        Grasp-site positions (mm, robot base), finite.
    target : GraspTarget

    Returns
    -------
    gap : array, shape (...)
        mm.
    """
    P = np.asarray(positions_mm, dtype=float)
    if P.ndim < 1 or P.shape[-1] != 3 or not np.all(np.isfinite(P)):
        raise ValueError(f"positions_mm must be finite with shape (..., 3), got shape {P.shape}")
    rel = (target.goal_mm - P) @ target.rotation()  # apple centre: up, closing, approach
    centres, halves = _GRIPPER_BOXES_MM[:, 0], _GRIPPER_BOXES_MM[:, 1]
    outside = np.maximum(np.abs(rel[..., None, :] - centres) - halves, 0.0)  # (..., 3 boxes, 3)
    return np.sqrt((outside**2).sum(axis=-1)).min(axis=-1) - _APPLE_RADIUS_MM


def finger_clearance(
    positions_mm: np.ndarray,
    target: GraspTarget,
    *,
    margin: float = CLEARANCE_MARGIN,
    n_sub: int = 8,
) -> np.ndarray:
    """Clearance cost of a grasp-site path: how far the open gripper intrudes on the apple.

    The grasp planner's term: ``max(0, margin − gap)²`` (mm²) with the gap of
    :func:`gripper_gap`, zero while the fingers and the palm keep ``margin`` mm from the apple's
    surface, growing quadratically inside the clearance. The arm moves linearly between via
    points, so sample i > 0 carries the worst of ``n_sub`` points on the segment from sample
    i − 1 to i (sample 0 its own). A margin under 15 mm costs nothing at the grasp pose.

    Parameters
    ----------
    positions_mm : array, shape (..., n_steps, 3)
        Grasp-site positions (mm, robot base) at the samples.
    target : GraspTarget
        The apple and the grasp orientation.
    margin : float
        mm of free space to keep (10), >= 0.
    n_sub : int
        Points per segment (8).

    Returns
    -------
    cost : array, shape (..., n_steps)
        mm².
    """
    P = np.asarray(positions_mm, dtype=float)
    if P.ndim < 2 or P.shape[-1] != 3 or P.shape[-2] < 1 or not np.all(np.isfinite(P)):
        raise ValueError(
            f"positions_mm must be finite with shape (..., n_steps, 3), got shape {P.shape}"
        )
    margin = float(margin)
    if not (np.isfinite(margin) and margin >= 0):
        raise ValueError(f"margin must be a finite number >= 0 (mm), got {margin!r}")
    n_sub = _positive_int("n_sub", n_sub)
    u = np.arange(1, n_sub + 1) / n_sub  # points on each segment, its end included
    prev = np.concatenate([P[..., :1, :], P[..., :-1, :]], axis=-2)
    pts = prev[..., None, :] + u[:, None] * (P - prev)[..., None, :]  # (..., N, n_sub, 3)
    gap = gripper_gap(pts, target)
    return (np.maximum(margin - gap, 0.0) ** 2).max(axis=-1)


# --------------------------------------------------------------------------- stages


def simulation_stage(
    demo: np.ndarray,
    y0: np.ndarray,
    goal: np.ndarray,
    *,
    cost: str = "msa",
    n_iterations: int = 5000,
    seed: int,
    duration: float = DURATION,
    n_rollouts: int = N_ROLLOUTS,
    noise_std: float = NOISE_STD,
    noise_units: str = DEFAULT_NOISE_UNITS,
    clearance: GraspTarget | None = None,
    clearance_margin: float = CLEARANCE_MARGIN,
) -> KinematicResult:
    """LfD and the simulation stage: ``optimise_kinematic`` from the robot's start and goal.

    Parameters
    ----------
    demo : array, shape (24, 3)
        The demonstration in robot-base coordinates (mm), e.g. ``HumanDemo.trajectory``.
    y0, goal : array, shape (3,)
        The robot's start (grasp site at home) and goal (the apple's grasp position), mm.
    cost : {"msa", "mca"}
    n_iterations : int
        PI² iterations (5000 in the paper).
    seed : int
    duration : float
        T (s).
    n_rollouts, noise_std
        PI² settings (10 roll-outs, σ = 20).
    noise_units : {"weight", "displacement"}
        Units of σ (``baselines.pi2.noise_scale``).
    clearance : GraspTarget, optional
        Add the grasp planner's clearance term for this apple (:func:`finger_clearance`,
        normalised and equally weighted like the paper's terms); default none (the paper).
    clearance_margin : float
        Its margin (mm).

    Returns
    -------
    KinematicResult
        ``weights_initial`` is the LfD DMP, ``weights_learned`` the DMP after simulation.
    """
    demo = _trajectory("demo", demo)
    return optimise_kinematic(
        demo, _vector("goal", goal, demo.shape[1]), cost, n_iterations, seed=seed,
        y0=_vector("y0", y0, demo.shape[1]), duration=duration, n_rollouts=n_rollouts,
        noise_std=noise_std, noise_units=noise_units,
        extra_cost=None if clearance is None else (
            lambda Y: finger_clearance(Y, clearance, margin=clearance_margin)
        ),
    )  # fmt: skip


def dmp_via_points(
    weights: np.ndarray, y0: np.ndarray, goal: np.ndarray, *, duration: float = DURATION
) -> np.ndarray:
    """The DMP's 24 via points (mm), shape (24, 3) (or a batch for batched weights)."""
    dmp = DMP(np.shape(weights)[-2], np.shape(weights)[-1], duration=duration, n_steps=N_POINTS)
    dmp.configure(y0=y0, goal=goal)
    return dmp.rollout(np.asarray(weights, dtype=float))[0]


def retarget(
    weights: np.ndarray, y0: np.ndarray, target: GraspTarget, *, duration: float = DURATION
) -> np.ndarray:
    """Via points (mm) of a learned DMP moved to a new apple: its goal becomes the new grasp
    position, weights and start unchanged."""
    return dmp_via_points(weights, y0, target.goal_mm, duration=duration)


@dataclass(frozen=True)
class HardwareResult:
    """Outcome of :func:`hardware_stage`.

    Attributes
    ----------
    cost : {"msa", "mca"}
    seed : int
    weights_initial, weights_learned : array, shape (3, n_basis)
        DMP weights before (after simulation) and after the robot iterations.
    rollouts : array, shape (n_iterations, n_rollouts, 24, 3)
        Measured trajectories of every roll-out (mm).
    rollout_costs : array, shape (n_iterations, n_rollouts)
        Their costs (Eq. (5)/(6) summed over axes, normalised per iteration).
    executions : list of Execution
        Every roll-out's execution, in order.
    """

    cost: str
    seed: int
    weights_initial: np.ndarray = field(repr=False)
    weights_learned: np.ndarray = field(repr=False)
    rollouts: np.ndarray = field(repr=False)
    rollout_costs: np.ndarray = field(repr=False)
    executions: list[Execution] = field(repr=False)


def hardware_stage(
    executor: ArmExecutor,
    weights: np.ndarray,
    demo: np.ndarray,
    y0: np.ndarray,
    target: GraspTarget,
    *,
    cost: str = "msa",
    n_iterations: int = N_HARDWARE_ITERATIONS,
    n_rollouts: int = N_ROLLOUTS,
    noise_std: float = NOISE_STD,
    noise_units: str = DEFAULT_NOISE_UNITS,
    seed: int,
) -> HardwareResult:
    """PI² on the MuJoCo arm: costs from the measured via-point positions.

    Parameters
    ----------
    executor : ArmExecutor
    weights : array, shape (3, n_basis)
        Start DMP weights (after the simulation stage).
    demo : array, shape (24, 3)
        The demonstration d(i) (mm).
    y0 : array, shape (3,)
        Robot start (mm).
    target : GraspTarget
        The apple (its centre is the goal g).
    cost : {"msa", "mca"}
    n_iterations : int
        Iterations on the arm (2 in the paper).
    n_rollouts : int
        Roll-outs per iteration (10).
    noise_std : float
        Exploration σ (20, as in simulation).
    noise_units : {"weight", "displacement"}
        Units of σ (``baselines.pi2.noise_scale``), as in simulation.
    seed : int

    Returns
    -------
    HardwareResult
    """
    if cost not in COST_KINDS:
        raise ValueError(f"cost must be one of {COST_KINDS}, got {cost!r}")
    n_iterations = _positive_int("n_iterations", n_iterations)
    n_rollouts = _positive_int("n_rollouts", n_rollouts)
    noise_std = _positive("noise_std", noise_std)
    demo = _trajectory("demo", demo)
    if demo.shape != (executor.n_points, 3):
        raise ValueError(f"demo must have shape ({executor.n_points}, 3), got {demo.shape}")
    weights = np.asarray(weights, dtype=float)
    if weights.ndim != 2 or weights.shape[0] != 3 or not np.isfinite(weights).all():
        raise ValueError(f"weights must be finite with shape (3, n_basis), got {weights.shape}")
    y0 = _vector("y0", y0, 3)
    goal = target.goal_mm
    dmp = DMP(3, weights.shape[1], duration=executor.duration, n_steps=executor.n_points)
    dmp.configure(y0=y0, goal=goal)
    psi, phi = dmp.features()
    learner = PI2(weights, seed=seed, phi=phi, psi=psi, n_rollouts=n_rollouts,
                  noise_std=noise_std, noise_scale=noise_scale(dmp, noise_units))  # fmt: skip
    dt = executor.duration / (executor.n_points - 1)
    rollouts = np.empty((n_iterations, n_rollouts, executor.n_points, 3))
    costs = np.empty((n_iterations, n_rollouts))
    executions: list[Execution] = []
    for it in range(n_iterations):
        via = dmp.rollout(learner.ask())[0]  # (K, 24, 3)
        for k in range(n_rollouts):
            run = executor.execute(via[k], target)
            executions.append(run)
            rollouts[it, k] = run.measured
        q = cost_terms(rollouts[it], demo, goal, kind=cost, dt=dt).total
        costs[it] = q.sum(axis=(1, 2))
        learner.tell(q)
    return HardwareResult(
        cost=cost,
        seed=int(seed),
        weights_initial=weights.copy(),
        weights_learned=learner.theta,
        rollouts=rollouts,
        rollout_costs=costs,
        executions=executions,
    )


def measured_terms(
    trajectories: np.ndarray,
    demo: np.ndarray,
    goal: np.ndarray,
    *,
    cost: str,
    dt: float,
    scales: CostScales | None = None,
) -> dict[str, np.ndarray]:
    """Table 1/2 terms of measured trajectories, each summed over samples and axes.

    Parameters
    ----------
    trajectories : array, shape (n, 24, 3)
        Measured positions (mm); accelerations by finite differences.
    demo : array, shape (24, 3)
    goal : array, shape (3,)
    cost : {"msa", "mca"}
    dt : float
        T / (N − 1) (s).
    scales : CostScales, optional
        Normalising maxima; default the maxima over ``trajectories``.

    Returns
    -------
    dict
        ``distance_to_goal``, ``distance_to_demo``, ``acceleration``, ``total``: arrays of
        shape (n,).
    """
    if scales is None:
        scales = cost_scales(trajectories, demo, goal, kind=cost, dt=dt)
    sums = cost_terms(trajectories, demo, goal, kind=cost, dt=dt, scales=scales).sums()
    return {k: v.sum(axis=1) for k, v in sums.items()}


def percent_change(before: float, after: float) -> float:
    """100 (after − before) / before (NaN when before is 0)."""
    return 100.0 * (after - before) / before if before > 0 else math.nan
