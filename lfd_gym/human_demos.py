"""Human wrist demonstrations of the apple reach-to-grasp, as the apple paper recorded them.

The paper (*Integrating simulation with robotic learning from demonstration*, "Demonstration
phase" and "LfD phase"): three demonstrators stood in front of the tree, arms alongside the
body, at an arm's length from it, with a six-DOF magnetic tracker (FASTRAK) on the wrist; each
harvested the apple twice, "once to the side and once in front of the apple", and paused
between the reach-to-grasp and the detachment. "The demonstrated trajectories were transformed
to robot-base coordinates. The recorded movement was very noisy thus it was smoothed with a 7th
degree polynomial and resampled at constant intervals such that each trajectory was represented
by N = 24 points."

We have no recordings, so this module *generates* them from a human reaching model and a tracker
model, then processes them exactly as the paper did:

1. **Reaching model** (per demonstrator, :class:`Demonstrator`): the wrist moves from its rest
   position beside the hip to the grasp position as two overlapping minimum-jerk sub-movements
   (Flash & Hogan 1985; Flash & Henis 1991): a *transport* to a pre-grasp point short of the
   apple, bent by a smooth arc (``curvature``, peak deviation in m, in a plane at
   ``curvature_angle`` about the line), with its speed peak moved from mid-movement to
   ``peak_velocity_time`` by the time warp w(u) = u + c u (1 − u); and a *final approach* along
   the hand's approach direction (in front: towards the tree; to the side: across the tree's
   face, each rotated by the person's ``approach_yaw_*``/``approach_pitch`` deg), starting at
   ``approach_onset`` of the movement. Duration, curvature, peak-velocity time and approach
   direction differ between people; each trial perturbs them slightly (seeded).
   The wrist orientation turns from its rest orientation (hand down) to the grasp orientation
   with the transport's timing.
2. **Tracker model** (FASTRAK-like): 120 Hz; white Gaussian noise of 0.8 mm RMS on each position
   axis and 0.15 deg RMS about each orientation axis, in the transmitter's frame (the FASTRAK's
   static accuracy: 0.03 in RMS position, 0.15 deg RMS orientation); the recording runs from
   0.3 s before the reach to 0.4 s after the grasp (the pause before the detachment).
3. **Processing** (the paper's): transform to robot-base coordinates (mm), cut out the reach
   (wrist speed, from an 11-sample moving average, above 5 % of its peak), smooth each axis with a
   7th-degree polynomial and resample at N = 24 equal intervals
   (:func:`lfd_gym.smoothing.resample_demo`).

Everything is in the robot-base frame of ``lfd_gym/AppleReach-v0`` (x towards the tree, z up),
with the apple at its default position unless told otherwise. Written by hand: it is this
project's stand-in for the paper's data.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from lfd_gym.envs.apple_reach import DEFAULT_APPLE_POSITION, FLOOR_HEIGHT
from lfd_gym.smoothing import resample_demo

__all__ = [
    "DEMONSTRATORS",
    "POSES",
    "TRACKER_FROM_ROBOT",
    "Demonstrator",
    "HumanDemo",
    "human_demonstrations",
    "record_reach",
]

POSES = ("side", "front")
TRACKER_RATE = 120.0  # Hz, FASTRAK update rate with one receiver
TRACKER_POSITION_NOISE = 0.8e-3  # m RMS per axis
TRACKER_ORIENTATION_NOISE_DEG = 0.15  # deg RMS about each axis
N_POINTS = 24  # via points after resampling (the paper)
POLY_DEGREE = 7  # smoothing polynomial (the paper)
_REST_BEFORE = 0.3  # s recorded before the reach
_PAUSE_AFTER = 0.4  # s recorded after the grasp
_ONSET_THRESHOLD = 0.05  # fraction of peak speed that marks the reach's onset and end
_SMOOTHING_WINDOW = 11  # samples of the moving average used to find the reach (92 ms)
_WRIST_TO_APPLE = 0.10  # m, wrist to apple centre along the approach when grasping
_TRANSPORT_END = 0.85  # fraction of the movement at which the transport sub-movement ends

#: Pose of the tracker's transmitter in the robot-base frame (the lab calibration): rotation
#: (columns: the transmitter's axes in robot-base coordinates) and origin (m).
TRACKER_FROM_ROBOT: tuple[np.ndarray, np.ndarray] = (
    np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]),  # yawed +90 deg
    np.array([0.35, 0.55, 0.45]),  # 0.75 m above the floor
)


@dataclass(frozen=True)
class Demonstrator:
    """One person's body and reaching style (SI units; angles in degrees).

    Attributes
    ----------
    name : str
    shoulder_height : float
        Height of the right shoulder above the floor (m).
    arm_length : float
        Shoulder to wrist (m); the wrist rests this far below the shoulder.
    stand_distance : float
        Horizontal distance from the right shoulder to the apple, along x (m): "an arm's length".
    duration : float
        Reach-to-grasp duration (s).
    peak_velocity_time : float
        Time of the transport's speed peak as a fraction of its duration (0.5: symmetric).
    curvature : float
        Peak deviation of the transport path from the straight line (m).
    curvature_angle : float
        Direction of that deviation about the line (deg; 0: horizontal, 90: upwards).
    approach_yaw_side, approach_yaw_front : float
        Rotation of the final approach direction about the vertical (deg) in each pose.
    approach_pitch : float
        Upward tilt of the final approach direction (deg).
    approach_distance : float
        Length of the final approach sub-movement (m).
    approach_onset : float
        Start of the final approach as a fraction of the movement.
    """

    name: str
    shoulder_height: float
    arm_length: float
    stand_distance: float
    duration: float
    peak_velocity_time: float
    curvature: float
    curvature_angle: float
    approach_yaw_side: float
    approach_yaw_front: float
    approach_pitch: float
    approach_distance: float
    approach_onset: float


#: The three demonstrators (made-up people spanning adult sizes and reaching styles).
DEMONSTRATORS: tuple[Demonstrator, ...] = (
    Demonstrator("A", 1.42, 0.60, 0.55, 1.10, 0.42, 0.060, 60.0, 10.0, -5.0, 5.0, 0.08, 0.62),
    Demonstrator("B", 1.36, 0.57, 0.50, 1.45, 0.46, 0.035, 120.0, -8.0, 8.0, -4.0, 0.06, 0.55),
    Demonstrator("C", 1.47, 0.63, 0.60, 0.95, 0.38, 0.090, 20.0, 18.0, 0.0, 8.0, 0.10, 0.68),
)

# Per-trial variation (uniform, +- these): relative duration, relative curvature, peak time,
# approach direction (deg).
_TRIAL_DURATION = 0.05
_TRIAL_CURVATURE = 0.15
_TRIAL_PEAK = 0.02
_TRIAL_APPROACH_DEG = 3.0


@dataclass
class HumanDemo:
    """One recorded and processed reach-to-grasp.

    Attributes
    ----------
    demonstrator : str
    pose : {"side", "front"}
    t : array, shape (n_samples,)
        Tracker sample times (s), 120 Hz, from the start of the recording.
    wrist_tracker : array, shape (n_samples, 3)
        Recorded wrist positions in the transmitter frame (m), with tracker noise.
    quat_tracker : array, shape (n_samples, 4)
        Recorded wrist orientations (w, x, y, z) in the transmitter frame, with noise.
    wrist_robot : array, shape (n_samples, 3)
        The recording in robot-base coordinates (mm).
    segment : tuple of int
        ``(start, stop)`` samples of the reach-to-grasp in the recording.
    trajectory : array, shape (24, 3)
        The demonstration d(i) of Eqs. (5)-(6): the segment smoothed with a 7th-degree
        polynomial and resampled at 24 equal intervals, robot-base coordinates (mm).
    duration : float
        Duration of the segment (s); shorter than the movement by its slow start and end
        (below 5 % of the peak speed).
    approach : array, shape (3,)
        The hand's approach direction at the grasp (unit vector, robot base), from the last
        recorded orientation: the direction the robot's gripper should approach in.
    apple_position : array, shape (3,)
        Apple centre (mm, robot base).
    clean_wrist_tracker : array, shape (n_samples, 3)
        The same recording without tracker noise (m), for checks.
    """

    demonstrator: str
    pose: str
    t: np.ndarray = field(repr=False)
    wrist_tracker: np.ndarray = field(repr=False)
    quat_tracker: np.ndarray = field(repr=False)
    wrist_robot: np.ndarray = field(repr=False)
    segment: tuple[int, int]
    trajectory: np.ndarray = field(repr=False)
    duration: float
    approach: np.ndarray = field(repr=False)
    apple_position: np.ndarray = field(repr=False)
    clean_wrist_tracker: np.ndarray = field(repr=False)

    @property
    def name(self) -> str:
        """``"<demonstrator>-<pose>"``, e.g. ``"A-side"``."""
        return f"{self.demonstrator}-{self.pose}"


# --------------------------------------------------------------------------- reaching model


def _min_jerk(u: np.ndarray) -> np.ndarray:
    u = np.clip(u, 0.0, 1.0)
    return u**3 * (10.0 + u * (-15.0 + 6.0 * u))


def _warp_coefficient(peak: float) -> float:
    """c of w(u) = u + c u (1 − u) that puts the speed peak of s(w(u)) at ``peak``."""
    u = np.linspace(0.0, 1.0, 2001)

    def peak_of(c: float) -> float:
        s = _min_jerk(u + c * u * (1.0 - u))
        return float(u[np.argmax(np.gradient(s))])

    lo, hi = -0.9, 0.9  # peak_of is decreasing in c
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        if peak_of(mid) > peak:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def _rot_z(deg: float) -> np.ndarray:
    a = math.radians(deg)
    return np.array([[math.cos(a), -math.sin(a), 0.0], [math.sin(a), math.cos(a), 0.0],
                     [0.0, 0.0, 1.0]])  # fmt: skip


def _approach_direction(person: Demonstrator, pose: str, extra_yaw: float) -> np.ndarray:
    """Final approach direction (robot base): +x in front, +y from the side, person-rotated."""
    base = np.array([1.0, 0.0, 0.0]) if pose == "front" else np.array([0.0, 1.0, 0.0])
    yaw = person.approach_yaw_front if pose == "front" else -person.approach_yaw_side
    u = _rot_z(yaw + extra_yaw) @ base
    pitch = math.radians(person.approach_pitch)
    return np.array([u[0] * math.cos(pitch), u[1] * math.cos(pitch), math.sin(pitch)])


def _hand_frame(approach: np.ndarray) -> np.ndarray:
    """Wrist orientation at the grasp: x = approach, z = up (orthogonalised), y = z × x."""
    x = approach / np.linalg.norm(approach)
    z = np.array([0.0, 0.0, 1.0]) - x[2] * x
    z /= np.linalg.norm(z)
    return np.column_stack([x, np.cross(z, x), z])


def _rotvec_to_matrix(v: np.ndarray) -> np.ndarray:
    """Rotation matrices from rotation vectors, ``array, shape (n, 3) -> (n, 3, 3)``."""
    theta = np.linalg.norm(v, axis=1)
    safe = np.where(theta > 0, theta, 1.0)
    k = v / safe[:, None]
    K = np.zeros((len(v), 3, 3))
    K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -k[:, 2], k[:, 1], -k[:, 0]
    K[:, 1, 0], K[:, 2, 0], K[:, 2, 1] = k[:, 2], -k[:, 1], k[:, 0]
    s, c = np.sin(theta)[:, None, None], np.cos(theta)[:, None, None]
    return np.eye(3) + s * K + (1 - c) * (K @ K)


def _matrix_to_rotvec(R: np.ndarray) -> np.ndarray:
    """Rotation vectors of rotation matrices (angles below pi), ``(n, 3, 3) -> (n, 3)``."""
    cos = np.clip((np.trace(R, axis1=1, axis2=2) - 1.0) / 2.0, -1.0, 1.0)
    theta = np.arccos(cos)
    w = np.stack([R[:, 2, 1] - R[:, 1, 2], R[:, 0, 2] - R[:, 2, 0], R[:, 1, 0] - R[:, 0, 1]], 1)
    sin = np.sin(theta)
    scale = np.where(sin > 1e-12, theta / (2.0 * np.where(sin > 1e-12, sin, 1.0)), 0.5)
    return w * scale[:, None]


def _matrix_to_quat(R: np.ndarray) -> np.ndarray:
    """Unit quaternions (w, x, y, z), w >= 0, of rotation matrices, ``(n, 3, 3) -> (n, 4)``."""
    v = _matrix_to_rotvec(R)
    theta = np.linalg.norm(v, axis=1)
    axis = v / np.where(theta > 0, theta, 1.0)[:, None]
    return np.column_stack([np.cos(theta / 2), axis * np.sin(theta / 2)[:, None]])


def _quat_to_matrix(q: np.ndarray) -> np.ndarray:
    w, x, y, z = q.T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
    ], 1)  # fmt: skip


def _check_nonnegative(name: str, value: float) -> float:
    value = float(value)
    if not (np.isfinite(value) and value >= 0.0):
        raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
    return value


def record_reach(
    person: Demonstrator,
    pose: str,
    rng: np.random.Generator,
    *,
    apple_position: np.ndarray = DEFAULT_APPLE_POSITION,
    position_noise: float = TRACKER_POSITION_NOISE,
    orientation_noise_deg: float = TRACKER_ORIENTATION_NOISE_DEG,
    rate: float = TRACKER_RATE,
    n_points: int = N_POINTS,
    degree: int = POLY_DEGREE,
) -> HumanDemo:
    """Generate, record and process one reach-to-grasp of ``person`` (see the module docstring).

    Parameters
    ----------
    person : Demonstrator
    pose : {"side", "front"}
        Where the hand grasps the apple.
    rng : numpy.random.Generator
        Source of the per-trial variation and the tracker noise (drawn in that order, so a
        noise-free recording with the same generator state is the same movement).
    apple_position : array, shape (3,)
        Apple centre (m, robot base).
    position_noise : float
        Tracker position noise, m RMS per axis (>= 0; 0: an ideal tracker).
    orientation_noise_deg : float
        Tracker orientation noise, deg RMS about each axis (>= 0).
    rate : float
        Tracker sample rate (Hz).
    n_points, degree : int
        Resampling points and smoothing-polynomial degree (the paper: 24, 7).

    Returns
    -------
    HumanDemo
    """
    if not isinstance(person, Demonstrator):
        raise TypeError(f"person must be a Demonstrator, got {type(person).__name__}")
    if pose not in POSES:
        raise ValueError(f"pose must be one of {POSES}, got {pose!r}")
    position_noise = _check_nonnegative("position_noise", position_noise)
    orientation_noise = math.radians(
        _check_nonnegative("orientation_noise_deg", orientation_noise_deg)
    )
    rate = float(rate)
    if not (np.isfinite(rate) and rate > 0):
        raise ValueError(f"rate must be a positive number of Hz, got {rate!r}")
    apple = np.asarray(apple_position, dtype=float)
    if apple.shape != (3,) or not np.isfinite(apple).all():
        raise ValueError(f"apple_position must be a finite point of shape (3,), got {apple!r}")

    # Per-trial variation of the person's style.
    duration = person.duration * (1.0 + rng.uniform(-_TRIAL_DURATION, _TRIAL_DURATION))
    curvature = person.curvature * (1.0 + rng.uniform(-_TRIAL_CURVATURE, _TRIAL_CURVATURE))
    peak = person.peak_velocity_time + rng.uniform(-_TRIAL_PEAK, _TRIAL_PEAK)
    extra_yaw = rng.uniform(-_TRIAL_APPROACH_DEG, _TRIAL_APPROACH_DEG)

    # Geometry (robot base, m): right shoulder in front of the apple, wrist hanging below it.
    shoulder = np.array(
        [apple[0] - person.stand_distance, apple[1], FLOOR_HEIGHT + person.shoulder_height]
    )
    start = shoulder + np.array([0.03, -0.08, -person.arm_length])
    approach = _approach_direction(person, pose, extra_yaw)
    grasp = apple - _WRIST_TO_APPLE * approach
    pre = grasp - person.approach_distance * approach

    # Two overlapping minimum-jerk sub-movements, the transport time-warped and bent.
    n = round((_REST_BEFORE + duration + _PAUSE_AFTER) * rate) + 1
    t = np.arange(n) / rate
    tau = t - _REST_BEFORE
    t_transport = _TRANSPORT_END * duration
    u = np.clip(tau / t_transport, 0.0, 1.0)
    c = _warp_coefficient(peak)
    s1 = _min_jerk(u + c * u * (1.0 - u))
    line = pre - start
    e1 = np.cross(line, [0.0, 0.0, 1.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(e1, line / np.linalg.norm(line))
    ang = math.radians(person.curvature_angle)
    arc = curvature * (math.cos(ang) * e1 + math.sin(ang) * e2)
    t2 = person.approach_onset * duration
    s2 = _min_jerk((tau - t2) / (duration - t2))
    wrist = start + s1[:, None] * line + (64.0 * (u * (1.0 - u)) ** 3)[:, None] * arc
    wrist += s2[:, None] * (grasp - pre)

    # Orientation: from the rest orientation (fingers down, palm in) to the grasp orientation.
    R_rest = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])  # x (approach) down
    R_grasp = _hand_frame(approach)
    delta = _matrix_to_rotvec((R_grasp @ R_rest.T)[None])[0]
    R_wrist = _rotvec_to_matrix(s1[:, None] * delta) @ R_rest

    # Tracker: transmitter frame, noise, then back to robot-base coordinates (mm).
    R_tr, o_tr = TRACKER_FROM_ROBOT
    clean = (wrist - o_tr) @ R_tr
    noisy = clean + position_noise * rng.standard_normal(clean.shape)
    R_meas = R_tr.T @ R_wrist
    R_meas = _rotvec_to_matrix(orientation_noise * rng.standard_normal((n, 3))) @ R_meas
    quat = _matrix_to_quat(R_meas)
    robot_mm = 1000.0 * (noisy @ R_tr.T + o_tr)

    # The paper's processing: the reach segment, 7th-degree polynomial, 24 points.
    start_i, stop_i = _reach_segment(robot_mm)
    trajectory = resample_demo(t[start_i:stop_i], robot_mm[start_i:stop_i], n_points, degree)
    R_last = R_tr @ _quat_to_matrix(quat[stop_i - 1 : stop_i])[0]
    approach_measured = R_last[:, 0] / np.linalg.norm(R_last[:, 0])
    return HumanDemo(
        demonstrator=person.name,
        pose=pose,
        t=t,
        wrist_tracker=noisy,
        quat_tracker=quat,
        wrist_robot=robot_mm,
        segment=(start_i, stop_i),
        trajectory=trajectory,
        duration=float(t[stop_i - 1] - t[start_i]),
        approach=approach_measured,
        apple_position=1000.0 * apple,
        clean_wrist_tracker=clean,
    )


def _reach_segment(Y: np.ndarray) -> tuple[int, int]:
    """``(start, stop)``: where the 11-sample moving-average speed exceeds 5 % of its peak."""
    width = _SMOOTHING_WINDOW
    kernel = np.ones(width) / width
    smooth = np.column_stack([np.convolve(Y[:, d], kernel, mode="same") for d in range(3)])
    speed = np.linalg.norm(np.gradient(smooth, axis=0), axis=1)
    speed[: width // 2 + 1] = speed[-(width // 2 + 1) :] = 0.0  # the moving average's edges
    moving = np.flatnonzero(speed > _ONSET_THRESHOLD * speed.max())
    return int(moving[0]), int(moving[-1]) + 1


def human_demonstrations(
    seed: int = 0,
    *,
    apple_position: np.ndarray = DEFAULT_APPLE_POSITION,
    position_noise: float = TRACKER_POSITION_NOISE,
    orientation_noise_deg: float = TRACKER_ORIENTATION_NOISE_DEG,
    demonstrators: tuple[Demonstrator, ...] = DEMONSTRATORS,
) -> tuple[HumanDemo, ...]:
    """The paper's six demonstrations: each demonstrator once from the side, once in front.

    Parameters
    ----------
    seed : int
        Seed of the per-trial variation and the tracker noise (same seed, same demonstrations).
    apple_position : array, shape (3,)
        Apple centre (m, robot base); default ``AppleReach-v0``'s default apple.
    position_noise, orientation_noise_deg : float
        Tracker noise (see :func:`record_reach`).
    demonstrators : tuple of Demonstrator
        Default ``DEMONSTRATORS`` (A, B, C).

    Returns
    -------
    demos : tuple of HumanDemo
        In the order (A, side), (A, front), (B, side), (B, front), (C, side), (C, front).

    Examples
    --------
    >>> demos = human_demonstrations(seed=0)
    >>> [d.name for d in demos][:2], demos[0].trajectory.shape
    (['A-side', 'A-front'], (24, 3))
    """
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer):
        raise ValueError(f"seed must be an int, got {seed!r}")
    rng = np.random.default_rng(seed)
    return tuple(
        record_reach(
            person,
            pose,
            rng,
            apple_position=apple_position,
            position_noise=position_noise,
            orientation_noise_deg=orientation_noise_deg,
        )
        for person in demonstrators
        for pose in POSES
    )
