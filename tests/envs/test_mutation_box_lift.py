"""BoxLift-v0's phases, contact features and reward terms against hand-made oracles.

Written for the survivors of ``python benchmarks/mutation.py`` in ``lfd_gym/envs/box_lift.py``
(``benchmarks/mutation_verdicts_box_lift.py`` lists them). Every expected value comes from the
env's manual (``BoxLiftEnv``'s "Phases", "Rewards" and "Episode End" sections, the numbers
written out as literals) or from MuJoCo state the test sets itself (the object's free joint in
``data.qpos``, then ``mj_forward``; palm sites read through MuJoCo's named access), never from
the constants or helpers under test. The reward terms are read from ``BoxLiftEnv._reward``,
called with the phase, distances and state the test chose, so that each term is checked alone
(``step`` sums them and moves the physics).
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from lfd_gym.envs.box_lift import BoxLiftEnv, phase_of_contacts

#: The default object, "box": 26 x 36 x 20 cm (manual, "Objects"): half width along the grasp
#: axis y and half height, m.
HALF_WIDTH = 0.18
HALF_HEIGHT = 0.10
#: Table top (manual, "Description": "top at z = 0.75 m").
TABLE_TOP = 0.75
REST_Z = TABLE_TOP + HALF_HEIGHT  # the box centre resting on the table
#: The manual's "Arguments" defaults.
CTRL_COST_WEIGHT = 0.001
REACH_WEIGHT = 1.0
HOLD_REWARD = 1.0
SUCCESS_BONUS = 10.0
HEIGHT_WEIGHT = 10.0
LEFT_WEIGHT = 10.0
#: The paper's contact test: within 1 cm (manual, "Observation Space").
CONTACT = 0.01
FAR = 0.1  # m, the cap of every distance
NO_ACTION = np.zeros(10)


def _env(task: str, **kwargs: object) -> BoxLiftEnv:
    """A BoxLift-v0 env of ``task`` reset with the box at (0.55, 0.0) m, yaw 0."""
    env = BoxLiftEnv(task=task, **kwargs)
    env.reset(seed=0, options={"object_pose": (0.55, 0.0, 0.0)})
    return env


def _place_object(env: BoxLiftEnv, y: float, z: float, x: float = 0.55) -> None:
    """Set the object's free joint to (x, y, z), upright, at rest, and recompute the state."""
    m, d = env.model, env.data
    adr = int(m.jnt_qposadr[m.joint("object").id])
    d.qpos[adr : adr + 7] = [x, y, z, 1.0, 0.0, 0.0, 0.0]
    d.qvel[:] = 0.0
    mujoco.mj_forward(m, d)
    assert d.body("object").xpos.tolist() == [x, y, z]


def _far_dists(table: float = 0.0) -> tuple[np.ndarray, float]:
    """Distances with every hand geom at the 0.1 m cap and the object ``table`` m above it."""
    return np.full((2, 16), FAR), table


def _contacts(*indices: int) -> np.ndarray:
    """A contact-feature vector (13,) with ones at ``indices``."""
    c = np.zeros(13)
    c[list(indices)] = 1.0
    return c


# ---- phases -----------------------------------------------------------------------------------
#: (contact indices, phase) from the manual's "Phases" and the feature layout 97-109 of the
#: observation (right thumb..little, palm; left thumb..little, palm; table).
PHASE_CASES: list[tuple[tuple[int, ...], int]] = [
    ((), 1),
    ((12,), 1),
    *[((i, 12), 2) for i in range(6)],
    *[((i,), 2) for i in range(6)],  # one hand on an object off the table: 2 (manual)
    *[((i, 12), 5) for i in range(6, 12)],
    *[((i,), 5) for i in range(6, 12)],
    ((0, 6, 12), 3),
    ((5, 11, 12), 3),
    ((0, 6), 4),
    ((5, 11), 4),
    ((0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11), 4),
]


def test_phase_reads_each_contact_feature_of_the_given_vector():
    """``BoxLiftEnv.phase(contacts)`` labels the given vector, not the env's state (at the reset
    no hand touches: phase 1), and every one of the six features of a hand (thumb..palm) alone
    makes that hand touch: right 2, left 5, both 3 on the table and 4 off it."""
    env = _env("grasp")
    assert env.phase() == 1  # the reset: both palms 0.39 m from the box's faces
    for indices, expected in PHASE_CASES:
        assert env.phase(_contacts(*indices)) == expected, indices


def test_phase_of_contacts_takes_one_vector_and_any_batch_shape():
    """``phase_of_contacts`` on shape (..., 13): a single vector (shape (13,)) gives a scalar
    label, a 3-D batch (2, n, 13) the labels of each vector, as the manual's table."""
    for indices, expected in PHASE_CASES:
        assert int(phase_of_contacts(_contacts(*indices))) == expected, indices
    batch = np.array([_contacts(*i) for i, _ in PHASE_CASES])
    n = len(PHASE_CASES)
    expected = np.array([p for _, p in PHASE_CASES])
    stacked = np.stack([batch, batch[::-1]])  # (2, n, 13)
    assert stacked.shape == (2, n, 13)
    np.testing.assert_array_equal(phase_of_contacts(stacked), np.stack([expected, expected[::-1]]))


# ---- contact features -------------------------------------------------------------------------
def test_finger_contacts_read_the_given_distances_and_any_of_three_segments():
    """``finger_contacts(dists)`` is computed from ``dists``: a finger touches when any one of
    its three segments (proximal, middle, distal: columns 3 f .. 3 f + 2) is within 1 cm, the
    palm is column 15, the table feature is the object-to-table distance."""
    env = _env("grasp")
    np.testing.assert_array_equal(
        env.finger_contacts((np.zeros((2, 16)), 0.0)), np.ones(13)
    )  # at the reset no hand touches, so this comes from the given distances
    np.testing.assert_array_equal(env.finger_contacts(_far_dists(FAR)), np.zeros(13))
    for side in (0, 1):
        for finger in range(5):
            for seg in range(3):
                hands, table = _far_dists(FAR)
                hands[side, 3 * finger + seg] = 0.0
                expected = np.zeros(13)
                expected[6 * side + finger] = 1.0
                got = env.finger_contacts((hands, table))
                np.testing.assert_array_equal(got, expected, err_msg=f"{side} {finger} {seg}")
        hands, table = _far_dists(FAR)
        hands[side, 15] = 0.0
        np.testing.assert_array_equal(env.finger_contacts((hands, table)), _contacts(6 * side + 5))
    np.testing.assert_array_equal(env.finger_contacts(_far_dists(0.0)), _contacts(12))


def test_contact_at_exactly_1_cm_is_no_contact():
    """The contact test is strict: a geom 1 cm from the object (exactly 0.01 m) does not touch,
    one a float below it does, for every hand geom and the table. (The distances of
    ``object_distances`` rely on it: a finger segment whose bounding sphere is 1 cm away gets
    that lower bound, and must not count as touching.)"""
    env = _env("grasp")
    np.testing.assert_array_equal(
        env.finger_contacts((np.full((2, 16), CONTACT), CONTACT)), np.zeros(13)
    )
    below = float(np.nextafter(CONTACT, 0.0))
    np.testing.assert_array_equal(
        env.finger_contacts((np.full((2, 16), below), below)), np.ones(13)
    )


# ---- rewards ----------------------------------------------------------------------------------
@pytest.mark.parametrize("task", ["grasp", "lift", "move-left"])
def test_control_cost_is_minus_weight_times_the_squared_action(task):
    """``reward_ctrl = -ctrl_cost_weight |a|^2`` in every task: a = 0.5 in all ten entries gives
    -0.001 * 2.5 = -0.0025; a = 0 gives 0."""
    env = _env(task)
    terms, *_ = env._reward(np.full(10, 0.5), 1, _far_dists(), True)
    assert terms["reward_ctrl"] == pytest.approx(-CTRL_COST_WEIGHT * 2.5, rel=1e-12)
    terms, *_ = env._reward(NO_ACTION, 1, _far_dists(), True)
    assert terms["reward_ctrl"] == 0.0


def test_grasp_reach_term_is_minus_the_palms_distances_to_the_faces():
    """``reward_reach = -reach_weight (d_right + d_left)``, d the palm's distance from the box
    centre less the half width 0.18 m: at the reset the palms are 0.569 m from the centre each
    (0.389 m from the faces), so the term is about -0.78; and with the box moved 5 cm left."""
    env = _env("grasp")
    for y in (0.0, 0.05):
        _place_object(env, y, REST_Z)
        d = env.data
        centre = d.body("object").xpos
        expected = -REACH_WEIGHT * sum(
            max(float(np.linalg.norm(d.site(f"{s}_palm").xpos - centre)) - HALF_WIDTH, 0.0)
            for s in ("right", "left")
        )
        terms, *_ = env._reward(NO_ACTION, 1, _far_dists(), True)
        assert terms["reward_reach"] == pytest.approx(expected, rel=1e-12)
        assert -0.85 < expected < -0.7


def test_grasp_hold_reward_is_paid_in_phase_4_only():
    """``reward_hold = hold_reward`` (1.0) in phase 4, 0 in phases 1, 2, 3 and 5."""
    env = _env("grasp")
    for phase in (1, 2, 3, 5):
        terms, success, fallen, _ = env._reward(NO_ACTION, phase, _far_dists(), True)
        assert terms["reward_hold"] == 0.0, phase
        assert not success and not fallen
    terms, *_ = env._reward(NO_ACTION, 4, _far_dists(), True)
    assert terms["reward_hold"] == HOLD_REWARD


def test_grasp_succeeds_on_the_150th_step_in_phase_4_and_pays_the_bonus_then():
    """The grasp task succeeds once phase 4 has been held for ``hold_time`` = 15 s: 150 steps
    of 0.1 s. Steps 1-149 in phase 4 are no success and pay ``reward_success`` 0, the 150th is
    a success paying ``success_bonus`` = 10; a step outside phase 4 starts the hold again."""
    env = _env("grasp")
    terms, success, *_ = env._reward(NO_ACTION, 3, _far_dists(), True)
    assert not success and terms["reward_success"] == 0.0
    for step in range(1, 150):
        terms, success, *_ = env._reward(NO_ACTION, 4, _far_dists(), True)
        assert not success and terms["reward_success"] == 0.0, step
    terms, success, *_ = env._reward(NO_ACTION, 4, _far_dists(), True)
    assert success and terms["reward_success"] == SUCCESS_BONUS
    terms, success, *_ = env._reward(NO_ACTION, 2, _far_dists(), True)  # hold broken
    assert not success and terms["reward_success"] == 0.0
    terms, success, *_ = env._reward(NO_ACTION, 4, _far_dists(), True)
    assert not success and terms["reward_success"] == 0.0


@pytest.mark.parametrize("task", ["grasp", "lift", "move-left"])
def test_an_object_15_cm_below_its_rest_has_fallen_and_5_cm_has_not(task):
    """The fall flag (returned by ``_reward``, it terminates the episode): the object centre
    more than 10 cm below its resting height (``_FALLEN``'s comment: "this far below the table
    top has left the table"). h = -0.15 m has fallen, h = -0.05 m has not, and neither counts
    after a physics error (``ok`` False). The returned height is h."""
    env = _env(task)
    for h, fell in ((-0.15, True), (-0.05, False), (0.0, False)):
        _place_object(env, 0.0, REST_Z + h)
        _, _, fallen, height = env._reward(NO_ACTION, 1, _far_dists(), True)
        assert fallen is fell, h
        assert height == pytest.approx(h, abs=1e-12)
        _, _, fallen, _ = env._reward(NO_ACTION, 1, _far_dists(), False)
        assert fallen is False


def test_a_box_pushed_off_the_table_ends_the_episode():
    """An object 15 cm below the table top, beside the table (x = 1.3 m, past its far edge at
    1.0 m), falls further during a step: ``step`` terminates."""
    env = _env("lift")
    _place_object(env, 0.0, TABLE_TOP - 0.15, x=1.3)
    *_, terminated, truncated, _ = env.step(np.zeros(10, dtype=np.float32))
    assert terminated and not truncated


def test_move_left_succeeds_at_exactly_10_cm_left_on_the_table():
    """``"move-left"`` succeeds with the object 10 cm left of its start (start y = 0, now
    y = 0.10 m exactly: "10 cm left", so >=) and on the table (the 1 cm contact test of the
    object-to-table distance, strict as the contact feature: 0.01 m is off the table)."""
    env = _env("move-left")
    _place_object(env, 0.10, REST_Z)
    dists = env.object_distances()
    assert abs(dists[1]) < 1e-9  # resting on the table top
    _, success, *_ = env._reward(NO_ACTION, 1, dists, True)
    assert success is True
    _, success, *_ = env._reward(NO_ACTION, 1, (dists[0], CONTACT), True)
    assert success is False
    _, success, *_ = env._reward(NO_ACTION, 1, (dists[0], float(np.nextafter(CONTACT, 0))), True)
    assert success is True
    _place_object(env, float(np.nextafter(0.10, 0.0)), REST_Z)
    _, success, *_ = env._reward(NO_ACTION, 1, env.object_distances(), True)
    assert success is False


def test_move_left_terms_are_the_leftward_travel_and_minus_the_height():
    """``"move-left"``: ``reward_left = left_weight (y_t - y_{t-1})`` and ``reward_height =
    -height_weight max(h, 0)``, the only terms besides ``reward_ctrl``. The box 3 cm left of its
    start and 2 cm up: 0.3 and -0.2; then 1 cm further left and 2 cm below its rest: 0.1 and 0."""
    env = _env("move-left")
    _place_object(env, 0.03, REST_Z + 0.02)
    terms, *_ = env._reward(NO_ACTION, 1, _far_dists(), True)
    assert set(terms) == {"reward_left", "reward_height", "reward_ctrl"}
    assert terms["reward_left"] == pytest.approx(LEFT_WEIGHT * 0.03, rel=1e-9)
    assert terms["reward_height"] == pytest.approx(-HEIGHT_WEIGHT * 0.02, rel=1e-9)
    _place_object(env, 0.04, REST_Z - 0.02)
    terms, *_ = env._reward(NO_ACTION, 1, _far_dists(), True)
    assert terms["reward_left"] == pytest.approx(LEFT_WEIGHT * 0.01, rel=1e-9)
    assert terms["reward_height"] == 0.0
    assert math.isclose(sum(terms.values()), LEFT_WEIGHT * 0.01, rel_tol=1e-9)
