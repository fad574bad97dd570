"""Success, contact and fall tests checked against oracles that do not come from the env.

The hand-made mutation round of issue 34 (results/mutation/) found these tests missing: BoxLift's
``"lift"`` and ``"move-left"`` success, its 1 cm contact test at distances just inside and just
outside 1 cm, and WalkJoint's fall flag when the head leaves the grid and falls in one step.
Every expected value comes from the env's manual (the thresholds written out as literals, each
with the sentence it comes from) and from MuJoCo's own data (positions, quaternions and
``mujoco.mj_geomDistance``), never from the constants or helpers under test.
"""

from __future__ import annotations

import math

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import lfd_gym  # noqa: F401 - registers the ids
from lfd_gym.envs.walk import _first_failure, _first_failure_numpy

BOX = "lfd_gym/BoxLift-v0"
#: BoxLift's manual, "Episode End": ``"lift"``: phase 4 with h >= 5 cm.
LIFT_HEIGHT = 0.05  # m
#: BoxLift's manual, "Episode End": ``"move-left"``: the object 10 cm left of its start.
LEFT_DISTANCE = 0.10  # m
#: BoxLift's manual, "Observation Space" and the paper (Section IV-A, initialisation): a
#: point is in contact "if it was within 1cm of the other object".
CONTACT = 0.01  # m
_HOLD = np.array([0.0, 0.0, 0.0, 0.0, -1.0] * 2)  # targets held, fingers open


# ---- BoxLift, task="lift" ----------------------------------------------------------------------
def test_lift_succeeds_exactly_in_phase_4_at_5_cm_or_more():
    """The teacher grasps and lifts 10-14 cm: every step of phase 4 below 5 cm (the box rising
    through 1, 2, 4 cm) is no success, every step at 5 cm or more is one (held to the end)."""
    env = gym.make(BOX, supported=True, task="lift", terminate_on_success=False)
    u = env.unwrapped
    obs, _ = env.reset(seed=3)
    rest_z = obs[2]  # the object's centre at rest on the table (observation 2, m)
    below, above = [], []
    for _ in range(200):
        obs, _, terminated, truncated, info = env.step(u.teaching_action())
        h = obs[2] - rest_z
        if info["phase"] == 4 and h < LIFT_HEIGHT - 1e-6:
            below.append(h)
            assert not info["is_success"], h
        elif info["phase"] == 4 and h > LIFT_HEIGHT + 1e-6:
            above.append(h)
            assert info["is_success"], h
        elif info["phase"] != 4:
            assert not info["is_success"], info["phase"]
        assert not terminated and not truncated
    assert len(below) >= 2 and min(below) > 0.005  # lifted but not yet 5 cm: no success
    assert len(above) >= 20 and max(above) > 0.09  # the hold, 9-14 cm up: success every step


def test_lift_ends_the_episode_on_its_first_success():
    env = gym.make(BOX, supported=True, task="lift")
    u = env.unwrapped
    obs, _ = env.reset(seed=3)
    rest_z = obs[2]
    for _ in range(200):
        obs, _, terminated, _, info = env.step(u.teaching_action())
        if terminated:
            break
    assert info["is_success"] and terminated and info["phase"] == 4
    assert obs[2] - rest_z >= LIFT_HEIGHT


# ---- BoxLift, task="move-left" -----------------------------------------------------------------
def _move_box(env: gym.Env, dy: float, dz: float = 0.0) -> None:
    """Displace the free object by (0, dy, dz) m from where it rests (MuJoCo state, then the
    positions recomputed)."""
    u = env.unwrapped
    m, d = u.model, u.data
    adr = m.jnt_qposadr[m.body("object").jntadr[0]]
    d.qpos[adr + 1] += dy
    d.qpos[adr + 2] += dz
    mujoco.mj_forward(m, d)


@pytest.mark.parametrize(
    ("dy", "dz", "success"),
    [
        (LEFT_DISTANCE + 0.005, 0.0, True),  # 10.5 cm left, resting on the table
        (LEFT_DISTANCE - 0.005, 0.0, False),  # 9.5 cm left: not far enough
        (LEFT_DISTANCE + 0.005, 0.10, False),  # far enough, but in the air (> 5 cm up still)
    ],
)
def test_move_left_succeeds_10_cm_left_on_the_table(dy, dz, success):
    env = gym.make(BOX, task="move-left")
    obs, _ = env.reset(seed=0, options={"object_pose": (0.45, -0.2, 0.0)})
    start_y, rest_z = obs[1], obs[2]
    _move_box(env, dy, dz)
    obs, _, terminated, _, info = env.step(_HOLD)  # one step (0.1 s), the hands at home
    # the oracle: the object's displacement and height from the observation itself
    left, up = obs[1] - start_y, obs[2] - rest_z
    assert abs(left - dy) < 0.002  # the box stayed where it was put (no hand near it)
    assert (up < 0.001) if dz == 0.0 else (up > 0.04)
    assert bool(left >= LEFT_DISTANCE and up < CONTACT) is success
    assert info["is_success"] is success
    assert terminated is success


# ---- BoxLift, the 1 cm contact test and the phase it gives -------------------------------------
def _hand_distance(env: gym.Env, side: str) -> float:
    """Smallest distance (m) between any collision geom of ``side``'s hand and the object,
    brute force over every pair with ``mujoco.mj_geomDistance``."""
    m, d = env.unwrapped.model, env.unwrapped.data
    obj = [g for g in range(m.ngeom) if m.geom_bodyid[g] == m.body("object").id]
    hand = [
        g for g in range(m.ngeom) if m.geom(g).name.startswith(f"{side}_") and m.geom_contype[g]
    ]
    return min(mujoco.mj_geomDistance(m, d, g, o, 1.0, None) for g in hand for o in obj)


@pytest.mark.parametrize("gap", [0.0095, 0.0105])
def test_a_hand_touches_within_1_cm_of_the_object(gap):
    """The box slid (by MuJoCo state) toward the right palm until the nearest hand geom is
    ``gap`` from it: inside 1 cm the right hand touches (phase 2, box on the table), outside
    it does not (phase 1)."""
    env = gym.make(BOX)
    u = env.unwrapped
    env.reset(seed=0, options={"object_pose": (0.45, -0.2, 0.0)})
    for _ in range(3):  # the distance is linear in the slide along the face normal (-y)
        _move_box(env, -(_hand_distance(env, "right") - gap))
    assert _hand_distance(env, "right") == pytest.approx(gap, abs=1e-6)
    assert _hand_distance(env, "left") > 0.05
    contacts = u.finger_contacts()
    touching = gap < CONTACT
    assert bool(contacts[:6].any()) is touching
    assert not contacts[6:12].any() and contacts[12] == 1.0  # the box rests on the table
    assert u.phase() == (2 if touching else 1)


@pytest.mark.parametrize("gap", [0.0095, 0.0105])
def test_the_object_touches_the_table_within_1_cm(gap):
    """Raised by ``gap`` above its resting height (its bottom face then ``gap`` above the
    table top, by geometry: it rested on it), the object touches the table inside 1 cm."""
    env = gym.make(BOX)
    u = env.unwrapped
    obs, _ = env.reset(seed=0, options={"object_pose": (0.45, -0.2, 0.0)})
    _move_box(env, 0.0, gap)
    m, d = u.model, u.data
    table = mujoco.mj_geomDistance(m, d, m.geom("table").id, m.geom("object").id, 1.0, None)
    assert table == pytest.approx(gap, abs=1e-6)
    assert u.object_position()[2] - obs[2] == pytest.approx(gap, abs=1e-12)
    assert u.finger_contacts()[12] == (1.0 if gap < CONTACT else 0.0)


# ---- WalkJoint: leaving the grid and falling in one step ---------------------------------------
#: Walk-v0's manual: the state grid spans x in [-0.1, 0.5] m; a fall is a head Euler angle
#: beyond +-20 degrees.
GRID_X_HIGH = 0.5  # m
FALL_ANGLE = math.radians(20.0)


def _head_angles(q: np.ndarray) -> np.ndarray:
    """|roll|, |pitch|, |yaw| (rad) of a (w, x, y, z) quaternion, ZYX convention."""
    w, x, y, z = q
    return np.abs(
        [
            math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)),
            math.asin(max(-1.0, min(1.0, 2 * (w * y - x * z)))),
            math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)),
        ]
    )


def test_the_monitor_reports_a_fall_after_the_head_left_the_grid():
    """Per step, (first failing sample, whether it fell, whether any sample fell): a head that
    leaves the grid upright and then tilts 30 degrees fell in that step."""
    level = [1.0, 0.0, 0.0, 0.0]
    yawed = [math.cos(math.radians(15.0)), 0.0, 0.0, math.sin(math.radians(15.0))]  # 30 deg yaw
    quats = np.array([level, level, yawed, yawed])
    pos = np.array([[0.45, 0.0, 0.8], [0.55, 0.0, 0.8], [0.6, 0.0, 0.8], [0.65, 0.0, 0.8]])
    assert _first_failure(quats, pos) == (1, False, True)
    assert _first_failure_numpy(quats, pos) == (1, False, True)
    upright = np.array([level] * 4)
    assert _first_failure(upright, pos) == (1, False, False)
    assert _first_failure_numpy(upright, pos) == (1, False, False)


@pytest.mark.parametrize(("spin", "falls"), [(30.0, True), (0.0, False)])
def test_walk_joint_terminates_when_the_head_leaves_the_grid_and_falls_in_one_step(spin, falls):
    """The humanoid set (MuJoCo state) with its head 0.1 mm inside the grid's far edge, moving
    forward at 3 m/s and, in the first case, spinning about the vertical at 30 rad/s: its head
    leaves the grid at the step's first sample and turns past 20 degrees of yaw later in the
    same step. WalkJoint ends on a fall (not on leaving the grid)."""
    env = gym.make("lfd_gym/WalkJoint-v0")
    u = env.unwrapped
    m, d = u.model, u.data
    env.reset(seed=0)
    head = m.body("head").id
    root = m.jnt_qposadr[m.joint("root").id], m.jnt_dofadr[m.joint("root").id]
    d.qpos[root[0]] += GRID_X_HIGH - 1e-4 - d.xpos[head, 0]
    d.qvel[root[1]] = 3.0  # m/s forward
    d.qvel[root[1] + 5] = spin  # rad/s about the vertical
    mujoco.mj_forward(m, d)
    assert d.xpos[head, 0] < GRID_X_HIGH and _head_angles(d.xquat[head]).max() < FALL_ANGLE
    _, _, terminated, truncated, info = env.step(u.home_action())
    assert d.xpos[head, 0] > GRID_X_HIGH + 0.02  # out of the grid
    fell = bool(_head_angles(d.xquat[head]).max() > FALL_ANGLE)  # the last sample's angles
    assert fell is falls
    assert terminated is falls and not truncated and not info["is_success"]
