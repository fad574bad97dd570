"""Env behaviours pinned against oracles set by hand (closing gaps found by mutation testing).

Each test sets the MuJoCo state itself (``data.qpos`` and ``mj_forward``, or the kinematic
readouts ``data.xquat`` / ``data.xpos`` the task tests read) and compares the env's answer with
the rule its manual states, computed here from literal numbers: which contact flag a contact
sets (with ``mujoco.mj_geomDistance`` as the oracle of what touches), the sit-up and upright
tests at their exact boundaries, the Walk grid's nearest cell outside the grid, a step that
leaves the grid without falling, the Walk episode's last decision, and a physics blow-up
reported in ``info["physics_error"]``.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from lfd_gym.envs.apple_reach import AppleReachEnv
from lfd_gym.envs.sit_up import SitUpEnv
from lfd_gym.envs.walk import WalkEnv, _tilted
from lfd_gym.envs.walk_joint import WalkJointEnv

# ---------------------------------------------------------------------------------- helpers


def _quat_with_pitch(target: float) -> np.ndarray:
    """A unit quaternion (w, 0, y, 0) whose z-y-x Euler pitch ``asin(2 (w y - x z))`` is
    exactly ``target`` in float arithmetic (a pure pitch: roll and yaw are 0).

    Starts from the half-angle quaternion and walks ``y`` by ulps until the pitch is exact.
    """
    w, y0 = math.cos(target / 2.0), math.sin(target / 2.0)
    for k in range(400):
        for sign in (1.0, -1.0):
            y = y0 + sign * k * math.ulp(y0)
            if math.asin(min(1.0, max(-1.0, 2.0 * w * y))) == target:
                return np.array([w, 0.0, y, 0.0])
    raise AssertionError(f"no quaternion with a pitch of exactly {target!r} found")


def _tilt_up(q: np.ndarray) -> np.ndarray:
    """``q`` with its y component one ulp larger (a pitch a hair further forward)."""
    return np.array([q[0], q[1], math.nextafter(q[2], math.inf), q[3]])


def _walk_cell_index(head: np.ndarray) -> int:
    """The Walk manual's state of a head position: its cell on the 4 x 3 x 2 grid over
    x [-0.1, 0.5], y [-0.25, 0.25], z [0.5, 1.0] m, the nearest cell outside the grid,
    index ``(ix * 3 + iy) * 2 + iz`` (literal numbers, not the module's constants)."""
    cells = []
    for p, lo, hi, n in zip(head, (-0.1, -0.25, 0.5), (0.5, 0.25, 1.0), (4, 3, 2), strict=True):
        width = (hi - lo) / n
        raw = math.floor((p - lo) / width)
        # the test places heads at least 1 cm from any cell boundary, so floor is unambiguous
        assert abs((p - lo) - round((p - lo) / width) * width) > 0.01, (p, lo, width)
        cells.append(min(max(raw, 0), n - 1))
    ix, iy, iz = cells
    return (ix * 3 + iy) * 2 + iz


# ---------------------------------------------------------------------------------- apple reach


@pytest.fixture(scope="module")
def apple() -> AppleReachEnv:
    env = AppleReachEnv(randomize_apple=False)
    env.reset(seed=0)
    return env


def _touching(env: AppleReachEnv, geom: str) -> dict[str, float]:
    """Signed distances (m, < 0: penetrating) from ``geom`` to the gripper and tree geoms."""
    m, d = env.model, env.data
    g = m.geom(geom).id
    others = ("apple", "finger_left", "finger_right", "palm", "twig", "trunk")
    return {
        o: mujoco.mj_geomDistance(m, d, g, m.geom(o).id, 0.5, None) for o in others if o != geom
    }


def _apple_at_geom(env: AppleReachEnv, geom: str, inset: float) -> None:
    """Put the apple (radius 0.04 m) against ``geom`` from the grasp site's side, ``inset``
    deep, fingers open, and forward the state."""
    m, d = env.model, env.data
    env.reset(seed=0)
    centre = d.geom_xpos[m.geom(geom).id].copy()
    towards = d.site_xpos[m.site("grasp").id] - centre
    towards /= np.linalg.norm(towards)
    half = {"finger_left": 0.006, "finger_right": 0.006, "palm": 0.015}[geom]  # the box's
    adr = m.jnt_qposadr[m.joint("apple").id]
    d.qpos[adr : adr + 3] = centre + towards * (half + 0.04 - inset)
    mujoco.mj_forward(m, d)


@pytest.mark.parametrize(
    ("geom", "expected"),
    [
        ("finger_left", [1.0, 0.0, 0.0, 0.0]),
        ("finger_right", [0.0, 1.0, 0.0, 0.0]),
        ("palm", [0.0, 0.0, 1.0, 0.0]),
    ],
)
def test_apple_contact_flags_name_the_one_geom_the_apple_touches(
    apple: AppleReachEnv, geom: str, expected: list[float]
) -> None:
    """The apple pressed 5 mm into one gripper geom only (``mj_geomDistance`` < 0 to it,
    > 0 to every other gripper and tree geom): the flags (left finger-apple, right
    finger-apple, palm-apple, arm-tree) are 1 for that pair and 0 else, as float64 0/1 both
    from ``contact_flags()`` and in the observation (indices 29-32). A single contact:
    the MuJoCo contact list holds exactly one."""
    _apple_at_geom(apple, geom, inset=0.005)
    dist = _touching(apple, "apple")
    assert dist[geom] == pytest.approx(-0.005, abs=5e-4)
    assert all(v > 0.005 for k, v in dist.items() if k != geom), dist
    assert apple.data.ncon == 1
    flags = apple.contact_flags()
    assert flags.dtype == np.float64 and flags.shape == (4,)
    assert flags.tolist() == expected
    assert apple._get_obs()[29:33].tolist() == expected


def test_apple_contact_flags_both_fingers_when_closed_on_the_apple(apple: AppleReachEnv) -> None:
    """Fingers closed to a 0.07 m opening around the apple (0.08 m across) at the grasp
    site: both finger flags are 1, the palm (clear of the apple) and tree flags 0, and the
    env calls it grasped."""
    m, d = apple.model, apple.data
    apple.reset(seed=0)
    for f in ("finger_left", "finger_right"):
        d.qpos[m.jnt_qposadr[m.joint(f).id]] = 0.035
    adr = m.jnt_qposadr[m.joint("apple").id]
    mujoco.mj_forward(m, d)
    d.qpos[adr : adr + 3] = d.site_xpos[m.site("grasp").id]
    mujoco.mj_forward(m, d)
    dist = _touching(apple, "apple")
    assert dist["finger_left"] < 0 and dist["finger_right"] < 0
    assert dist["palm"] > 0 and dist["twig"] > 0 and dist["trunk"] > 0
    flags = apple.contact_flags()
    assert flags.dtype == np.float64
    assert flags.tolist() == [1.0, 1.0, 0.0, 0.0]
    assert apple.is_grasped()


def test_apple_contact_flags_arm_tree_without_the_apple(apple: AppleReachEnv) -> None:
    """The twig (a tree geom, moved by its mocap body) pushed through the left finger, the
    apple left hanging 0.3 m away: only the arm-tree flag is 1, and no finger-apple flag."""
    m, d = apple.model, apple.data
    apple.reset(seed=0)
    twig = m.geom("twig").id
    mocap = m.body_mocapid[m.body("twig").id]
    shift = d.geom_xpos[m.geom("finger_left").id] - d.geom_xpos[twig]
    d.mocap_pos[mocap] += shift
    mujoco.mj_forward(m, d)
    assert mujoco.mj_geomDistance(m, d, twig, m.geom("finger_left").id, 0.5, None) < 0
    dist = _touching(apple, "apple")
    assert min(dist.values()) > 0.05, dist
    assert d.ncon >= 1
    flags = apple.contact_flags()
    assert flags.dtype == np.float64
    assert flags.tolist() == [0.0, 0.0, 0.0, 1.0]


# ---------------------------------------------------------------------------------- sit-up


def _sit_state(
    env: SitUpEnv, lying: float, pitch: float, hips: float, rise: float
) -> tuple[float, float, float]:
    """Set the readouts the sitting test reads: head orientation (``xquat``, a pure pitch),
    both hip pitch encoders (``qpos``) and head height (``xpos``, ``lying + rise``). Returns
    the pitch, hips and rise as set (the pitch and rise exact in float arithmetic)."""
    m, d = env.model, env.data
    head = m.body("head").id
    d.xquat[head] = _quat_with_pitch(pitch)
    for j in ("l_hip_pitch", "r_hip_pitch"):
        d.qpos[m.jnt_qposadr[m.joint(j).id]] = hips
    d.xpos[head, 2] = lying + rise
    return pitch, hips, float(d.xpos[head, 2]) - lying


def _seed_with_exact_rise(env: SitUpEnv, rise: float) -> float:
    """Reset with the first seed whose lying head height ``L`` has ``(L + rise) - L == rise``
    exactly in float arithmetic; return ``L`` (read from ``data.xpos`` after the reset)."""
    for seed in range(50):
        env.reset(seed=seed)
        lying = float(env.data.xpos[env.model.body("head").id, 2])
        if (lying + rise) - lying == rise:
            return lying
    raise AssertionError("no seed gives an exact rise")


@pytest.mark.parametrize(
    ("pitch", "hips", "rise", "sitting"),
    [
        (0.0, 1.3, 0.30, True),  # well inside every condition
        (-0.35, 1.3, 0.30, True),  # head pitch at the window's lower end (rad)
        (0.52, 1.3, 0.30, True),  # at its upper end
        (0.0, 1.22, 0.30, True),  # both hips at exactly 70 degrees (1.22 rad)
        (0.0, 1.3, 0.25, True),  # head exactly 0.25 m above its lying height
        (-0.36, 1.3, 0.30, False),  # head pitched too far back
        (0.53, 1.3, 0.30, False),  # leaning too far forward
        (0.0, 1.21, 0.30, False),  # hips not flexed enough
        (0.0, 1.3, 0.10, False),  # head only 0.1 m up (the lying height is about 0.39 m)
        (0.0, 1.3, 0.24, False),
    ],
)
def test_sitting_test_boundaries_are_inclusive(
    pitch: float, hips: float, rise: float, sitting: bool
) -> None:
    """The sitting posture (the manual's success test): head inertial pitch in the closed
    window [-0.35, 0.52] rad, both hip pitch encoders >= 1.22 rad and the head >= 0.25 m above
    its height at the reset; each boundary value itself counts as sitting. The rise is the
    head height minus the lying height (a head 0.1 m up is not sitting, whatever the lying
    height). States set by hand, values exact at the boundaries (checked)."""
    env = SitUpEnv()
    lying = _seed_with_exact_rise(env, 0.25)
    assert lying > 0.2
    got = _sit_state(env, lying, pitch, hips, rise)
    assert got[:2] == (pitch, hips) and got[2] == pytest.approx(rise, abs=1e-12)
    if rise == 0.25:
        assert got[2] == 0.25  # exactly on the boundary
    assert env.head_pitch() == pitch
    assert env.is_sitting() is sitting


def test_sit_up_step_info_reports_sitting() -> None:
    """``info["sitting"]`` of each step is a bool equal to the sitting test computed here from
    the MuJoCo state after the step (head pitch from ``xquat``, hip encoders, head height above
    its reset value; limits -0.35..0.52 rad, 1.22 rad, 0.25 m): False after the first sit-up
    keyframe (t = 0.6 s), True at the end of the sit-up (1, 1) from seed 0, False for (0, 0)."""
    env = SitUpEnv()
    m, d = env.model, env.data
    head = m.body("head").id
    hips_adr = [m.jnt_qposadr[m.joint(j).id] for j in ("l_hip_pitch", "r_hip_pitch")]

    def by_hand(lying: float) -> bool:
        w, x, y, z = d.xquat[head].tolist()
        pitch = math.asin(min(1.0, max(-1.0, 2.0 * (w * y - x * z))))
        hips = min(float(d.qpos[a]) for a in hips_adr)
        rise = float(d.xpos[head, 2]) - lying
        return -0.35 <= pitch <= 0.52 and hips >= 1.22 and rise >= 0.25

    seen = []
    for actions in ((1, 1), (0, 0)):
        env.reset(seed=0)
        lying = float(d.xpos[head, 2])
        for a in actions:
            _, _, _, _, info = env.step(a)
            assert type(info["sitting"]) is bool
            assert info["sitting"] == by_hand(lying)
            seen.append(info["sitting"])
    assert seen == [False, True, False, False]


# ---------------------------------------------------------------------------------- walk


def test_walk_upright_test_includes_exactly_20_degrees() -> None:
    """``is_upright``: every head Euler angle within +-20 degrees, inclusive. A head pitched
    exactly 20 degrees (``math.radians(20.0)``, roll and yaw 0, written to ``data.xquat``) is
    upright; one ulp further forward it is not."""
    env = WalkEnv()
    env.reset(seed=0)
    head = env.model.body("head").id
    q = _quat_with_pitch(math.radians(20.0))
    env.data.xquat[head] = q
    assert env.head_euler().tolist() == [0.0, math.radians(20.0), 0.0]
    assert env.is_upright() is True
    env.data.xquat[head] = _tilt_up(q)
    assert env.head_euler()[1] > math.radians(20.0)
    assert env.is_upright() is False


def test_walk_fall_form_is_strict_at_its_float_tie() -> None:
    """The numpy fall test (``_tilted``, the numba kernel's reference and fallback) calls a
    quaternion tilted only *beyond* 20 degrees: for q = (1, 0, y, 0) the pitch test compares
    2 w y with sin(20 deg) |q|^2; at the y where the two sides are equal in float arithmetic
    (found here by a search, 2 y == s + (s y) y with s = sin(20 deg)) it is not tilted, one ulp
    of y further it is."""
    s = math.sin(math.radians(20.0))
    y0 = math.tan(math.radians(10.0))  # the exact solution of 2 y = s (1 + y^2)
    ties = [
        y
        for k in range(-2000, 2000)
        if 2.0 * (y := y0 + k * 2.0**-55) == s + (s * y) * y  # the forms' order of operations
    ]
    assert ties, "no float tie found"
    y = ties[0]
    quats = np.array([[1.0, 0.0, y, 0.0], [1.0, 0.0, math.nextafter(y, math.inf), 0.0]])
    assert _tilted(quats).tolist() == [False, True]


# Head placements (root translations, m) and what they test: outside the grid on each side.
_HEAD_SHIFTS = [
    (0.50, 0.0, 0.0),  # x beyond 0.5 m: nearest column ix = 3
    (-0.35, 0.0, 0.0),  # x below -0.1 m: ix = 0
    # the others also move the head 5 cm back, off the column boundary at 0.05 m it starts by
    (-0.05, 0.40, 0.0),  # y beyond 0.25 m: iy = 2
    (-0.05, 0.25, 0.0),  # y in the last row (0.083-0.25 m): iy = 2, inside the grid
    (-0.05, -0.20, 0.0),  # y below -0.25 m: iy = 0
    (-0.05, 0.0, 0.20),  # z above 1.0 m: iz = 1
    (-0.05, 0.0, -0.20),  # z in the lower band (0.5-0.75 m): iz = 0, inside the grid
    (-0.05, 0.0, -0.45),  # z below 0.5 m: iz = 0
    (0.50, 0.40, 0.25),  # beyond every upper bound: cell (3, 2, 1) = s_23
]


@pytest.mark.parametrize("shift", _HEAD_SHIFTS)
def test_walk_state_of_a_head_outside_the_grid_is_the_nearest_cell(
    shift: tuple[float, float, float],
) -> None:
    """The robot translated bodily (free-joint ``qpos``, ``mj_forward``): ``state_index()`` and
    ``head_cell()`` give the manual's nearest grid cell of the head position, computed here
    from the grid's literal ranges (``_walk_cell_index``)."""
    env = WalkEnv()
    env.reset(seed=0)
    m, d = env.model, env.data
    d.qpos[:3] += shift
    mujoco.mj_forward(m, d)
    head = d.xpos[m.body("head").id].copy()
    expected = _walk_cell_index(head)
    assert env.state_index() == expected
    ix, iy, iz = env.head_cell()
    assert (ix * 3 + iy) * 2 + iz == expected


def test_walk_step_leaving_the_grid_upright_is_left_grid_not_fell() -> None:
    """Gravity off and the robot lifted 0.2 m (and moved 5 cm back), its head (upright) above
    the grid's 1.0 m top from the first sample on: the step fails as ``"left_grid"`` (not
    ``"fell"``), pays -1, terminates, and its state is the nearest cell, (0, 0, 1) = s_1."""
    env = WalkEnv()
    env.reset(seed=0)
    m, d = env.model, env.data
    m.opt.gravity[:] = 0.0
    d.qpos[0] -= 0.05  # off the column boundary at x = 0.05 m
    d.qpos[2] += 0.2
    mujoco.mj_forward(m, d)
    head = m.body("head").id
    assert d.xpos[head, 2] > 1.01 and env.is_upright()
    _, reward, terminated, truncated, info = env.step(0)
    assert info["failure"] == "left_grid"
    assert env.is_upright() and d.xpos[head, 2] > 1.0
    assert reward == -1.0 and terminated and not truncated and not info["is_success"]
    assert info["state_index"] == _walk_cell_index(d.xpos[head]) == 1


def test_walk_episode_ends_after_the_fourth_decision() -> None:
    """With gravity off the robot neither falls, leaves the grid nor reaches the goal under
    keyframe 0: steps 1-3 continue (reward 0), the fourth (t = 1.6 s, the manual's last
    decision) terminates without success or failure (reward 0, not truncated)."""
    env = WalkEnv()
    env.reset(seed=0)
    env.model.opt.gravity[:] = 0.0
    out = []
    for _ in range(4):
        _, reward, terminated, truncated, info = env.step(0)
        out.append((reward, terminated, truncated, info["failure"], info["is_success"]))
    assert out == [(0.0, False, False, None, False)] * 3 + [(0.0, True, False, None, False)]


@pytest.mark.parametrize("make", [WalkEnv, WalkJointEnv, SitUpEnv])
def test_physics_blow_up_is_reported_in_info(make: type) -> None:
    """A state with every joint velocity at 1e12 rad/s (set in ``data.qvel``) blows up in the
    next step: it truncates (not terminates) with ``info["physics_error"]`` naming the MuJoCo
    warning, and reward -1 for the keyframe envs (the manuals' physics blow-up)."""
    env = make()
    env.reset(seed=0)
    env.data.qvel[:] = 1e12
    action = 0 if make is not WalkJointEnv else env.home_action()
    _, reward, terminated, truncated, info = env.step(action)
    assert truncated and not terminated
    assert info["physics_error"].startswith("MuJoCo mjWARN_")
    if make is not WalkJointEnv:
        assert reward == -1.0
