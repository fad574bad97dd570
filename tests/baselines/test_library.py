"""The DMP library of the bimanual paper (issue 11): shapes, bad input, REPS on the model."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest

import lfd_gym  # noqa: F401
from baselines.box_model import fit_box_model
from baselines.experiments.boxlift_phases import demonstrations
from baselines.library import (
    DIST_CAP,
    GOAL_COST,
    GOAL_SIGMA,
    N_BASIS,
    TIP_COLUMNS,
    TRANSITIONS,
    DMPLibrary,
    TipDistances,
    _dim_kinds,
    enforce_contacts,
    from_frame,
    name_phases,
    palm_gap,
    rollout_model,
    to_frame,
)
from lfd_gym.envs.box_lift import OBJECTS, TABLE_HEIGHT

KINDS = ["right-first", "left-first"]
GEOMETRY = {"half_width": OBJECTS["box"].half_width,
            "grasp_z": TABLE_HEIGHT + OBJECTS["box"].grasp_height}  # fmt: skip


@pytest.fixture(scope="module")
def setup():
    d = demonstrations(1, hold_time=3.0)
    demos = d["right-first"] + d["left-first"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model, feats = fit_box_model([x.observations for x in demos],
                                     [x.actions for x in demos], n_phases=5)  # fmt: skip
    env = gym.make("lfd_gym/BoxLift-v0")
    starts = []
    lib = DMPLibrary(model, feats, demos, KINDS, GEOMETRY, seed=0).imitate()
    for i in range(3):
        obs, _ = env.reset(seed=50 + i)
        starts.append(lib.state_of(obs))
    return model, feats, demos, lib, starts, env


def test_phase_names_and_imitation_shapes(setup):
    _, _, _, lib, starts, _ = setup
    assert sorted(lib.names) == [1, 2, 3, 4, 5]
    assert sorted(lib.names.values()) == [0, 1, 2, 3, 4]
    assert set(lib.primitives) == set(TRANSITIONS)
    for t, p in lib.primitives.items():
        n_dims = 10 if t == (3, 4) else 4
        assert p.goal.shape == (n_dims,) and p.weights.shape == (n_dims, N_BASIS)
    # imitation goals: the frame's origin, 3->4 10 cm above it
    np.testing.assert_array_equal(lib.primitives[(1, 2)].goal, np.zeros(4))
    np.testing.assert_allclose(lib.primitives[(3, 4)].goal[[2, 6]], 0.10)
    acts = lib.plan((1, 2), *starts[0])
    assert acts.shape == (lib.primitives[(1, 2)].n_steps - 1, 10)
    assert np.abs(acts).max() <= 1.0
    np.testing.assert_array_equal(acts[:, 5:9], 0.0)  # the left hand holds its target
    np.testing.assert_array_equal(acts[:, [4, 9]], -1.0)  # fingers open
    p = lib.primitives[(1, 5)]
    batch = lib.plan((1, 5), *starts[0], goal=np.zeros((7, 4)), weights=p.weights[None])
    assert batch.shape == (7, p.n_steps - 1, 10)
    np.testing.assert_allclose(batch[0], lib.plan((1, 5), *starts[0]))


def test_task_frame_round_trip_and_face():
    frame = np.array([0.5, -0.1, 0.85, 0.3])
    poses = np.array([[0.6, 0.0, 0.9, 0.1], [0.4, -0.3, 0.8, -0.2]])
    np.testing.assert_allclose(from_frame(to_frame(poses, frame), frame), poses)
    # a point 1 m along the frame's x axis
    np.testing.assert_allclose(from_frame(np.array([1.0, 0, 0, 0]), frame)[:2],
                               frame[:2] + np.array([np.cos(0.3), np.sin(0.3)]))  # fmt: skip


def test_approach_frame_is_on_the_hands_face(setup):
    _, _, _, lib, starts, env = setup
    state, targets, _ = starts[0]
    box = state[:2]
    for t, hand in (((1, 2), 0), ((1, 5), 1)):
        f = lib.frames_for(t, state, targets)[0]
        # right hand on the -y face, left on the +y face (box frame), 18 cm from the centre
        q = state[3:7]
        yaw = np.arctan2(2 * (q[0] * q[3] + q[1] * q[2]), 1 - 2 * (q[2] ** 2 + q[3] ** 2))
        ey = np.array([-np.sin(yaw), np.cos(yaw)])
        side = (f[:2] - box) @ ey
        assert side == pytest.approx(-0.18 if hand == 0 else 0.18, abs=1e-6)
        assert f[3] == pytest.approx(yaw)


def test_fingertip_distances_are_features_of_the_palms_and_the_box(setup):
    """Issue 22: the forward model's fingertip distances follow the palm's gap to the face.

    On the demonstrations the derived distances reproduce the recorded ones (RMS below 5 mm),
    and a roll-out keeps them in the env's range [0, DIST_CAP]: at the cap while the palm is
    more than 10 cm from its face. The linear dynamics alone (no ``derive``) end the same
    imitated approach centimetres away from them."""
    _, _, _, lib, starts, _ = setup
    S = np.concatenate(lib.states)
    cols = list(TIP_COLUMNS[0] + TIP_COLUMNS[1])
    derived = lib.derive(S.copy())
    assert np.sqrt(np.mean(np.square(derived[:, cols] - S[:, cols]))) < 0.005
    np.testing.assert_array_equal(np.delete(derived, cols, axis=1), np.delete(S, cols, axis=1))
    s0, targets, closure = starts[0]
    acts = lib.plan((1, 2), s0, targets, closure)
    kw = dict(stochastic=True, rng=np.random.default_rng(0))
    s, _ = rollout_model(lib.model, np.repeat(s0[None], 8, 0), np.repeat(acts[None], 8, 0),
                         lib.names[1], derive=lib.derive, **kw)  # fmt: skip
    tips = s[:, 1:, list(TIP_COLUMNS[0])]
    assert tips.min() >= 0.0 and tips.max() <= DIST_CAP
    far = palm_gap(s[:, 1:], 0, lib.geometry) > 0.1
    assert far.any() and np.all(tips[far] == DIST_CAP)
    free, _ = rollout_model(lib.model, s0[None], acts[None], lib.names[1], **kw)
    # the linear dynamics alone disagree with the geometry by centimetres at the approach's end
    # (the zero-prior model of issue 22 drove them below 0; this fixture's ends 5 cm out)
    lin, geo = free[0, -1, list(TIP_COLUMNS[0])].min(), s[:, -1, list(TIP_COLUMNS[0])].min(1)
    assert np.abs(lin - geo).min() > 0.02


def test_palm_gap_of_a_box_face_and_of_a_round_object():
    state = np.zeros(45)
    state[0:3] = [0.6, 0.0, 0.8]
    state[3] = 1.0  # identity quaternion: the box frame is the world's
    state[7:10] = [0.6, -0.25, 0.85]  # right palm 25 cm on -y
    state[10:13] = [0.65, 0.30, 0.85]  # left palm 30 cm on +y, 5 cm along x
    box = {"half_width": 0.18, "grasp_z": 0.85}
    assert palm_gap(state, 0, box) == pytest.approx(0.07)
    assert palm_gap(state, 1, box) == pytest.approx(0.12)
    drum = {**box, "half_width": 0.15, "round": True}
    assert palm_gap(state, 1, drum) == pytest.approx(np.hypot(0.05, 0.30) - 0.15)
    # issue 22: bounded faces (half extents given): in front of the face the plane's gap as
    # before, above the box or beside its end the distance to the face's nearest edge
    bounded = {**box, "half_length": 0.13, "half_height": 0.10}
    assert palm_gap(state, 0, bounded) == pytest.approx(0.07)
    high = state.copy()
    high[9] = 0.8 + 0.10 + 0.20  # the right palm 20 cm above the box's top
    assert palm_gap(high, 0, box) == pytest.approx(0.07)  # the plane alone: blind to it
    assert palm_gap(high, 0, bounded) == pytest.approx(np.hypot(0.07, 0.20))
    high[8] = -0.17  # 1 cm inside the face's plane, still 20 cm above the top
    assert palm_gap(high, 0, bounded) == pytest.approx(0.20)
    beside = state.copy()
    beside[7] = 0.6 + 0.13 + 0.05  # 5 cm past the box's end along x
    assert palm_gap(beside, 0, bounded) == pytest.approx(np.hypot(0.07, 0.05))
    drum_b = {**drum, "half_height": 0.09}
    up = state.copy()
    up[12] = 0.8 + 0.09 + 0.10
    assert palm_gap(up, 1, drum_b) == pytest.approx(np.hypot(np.hypot(0.05, 0.30) - 0.15, 0.10))
    with pytest.raises(ValueError, match="offsets"):
        TipDistances(np.zeros((2, 4)))
    with pytest.raises(ValueError, match="fingertip column 34"):
        TipDistances.fit(np.zeros((3, 45)), box)


def test_contact_constraints_push_but_never_pull_the_object():
    """Issue 22: the roll-out's contact constraints (``enforce_contacts``): a palm moved into
    its face pushes the box by the penetration, a single touching palm cannot drag it back,
    with both palms on it the fitted step stands, and a palm beside the face pushes nothing."""
    box = {"half_width": 0.18, "grasp_z": 0.85, "half_length": 0.13, "half_height": 0.10}
    prev = np.zeros(45)
    prev[0:3] = [0.6, 0.0, 0.8]
    prev[3] = 1.0
    prev[7:10] = [0.6, -0.185, 0.85]  # right palm 5 mm off its (-y) face
    prev[10:13] = [0.6, 0.40, 0.85]  # left palm 22 cm off its face
    tips = np.array([True, False])  # the right hand is on the box (phase 2)
    gap = 0.001
    # a push: the right palm 3 cm further (+y), the fitted step moves the box 1 cm only
    s = prev.copy()
    s[8] += 0.03
    s[1] += 0.01
    enforce_contacts(s, prev, box, gap, tips)
    assert palm_gap(s, 0, box) == pytest.approx(gap)
    assert s[1] == pytest.approx(0.03 - 0.005 + gap)
    assert s[0] == pytest.approx(0.6)
    # a pull: the right palm retreats 3 cm and the fitted step takes the box with it
    s = prev.copy()
    s[8] -= 0.03
    s[1] -= 0.02
    enforce_contacts(s, prev, box, gap, tips)
    assert s[1] == pytest.approx(0.0)
    # along the face the fitted step stands (the constraint is on the normal only)
    s = prev.copy()
    s[0] += 0.01
    enforce_contacts(s, prev, box, gap, tips)
    assert s[0:2] == pytest.approx([0.61, 0.0])
    # both palms on it (a grasp): the fitted step toward either palm stands
    both = prev.copy()
    both[11] = 0.185
    s = both.copy()
    s[8] -= 0.02
    s[11] -= 0.02
    s[1] -= 0.02
    enforce_contacts(s, both, box, gap, np.array([True, True]))
    assert s[1] == pytest.approx(-0.02)
    # a palm beyond the face's end pushes nothing, however far "inside" its plane
    s = prev.copy()
    s[7] = 0.6 + 0.13 + 0.02
    s[8] = -0.10
    enforce_contacts(s, prev, box, gap, tips)
    assert s[0:2] == pytest.approx([0.6, 0.0])
    # a round object: pushed along the palm's line to its centre
    drum = {"half_width": 0.15, "grasp_z": 0.85, "round": True}
    s = prev.copy()
    s[7:9] = [0.6 + 0.12 * np.sin(0.3), -0.12 * np.cos(0.3)]  # 3 cm inside, at 0.3 rad
    enforce_contacts(s, prev, drum, gap, np.array([False, False]))
    assert palm_gap(s, 0, drum) == pytest.approx(gap)
    push = s[0:2] - prev[0:2]
    assert np.arctan2(-push[0], push[1]) == pytest.approx(0.3)


def test_bad_input(setup):
    model, feats, demos, lib, starts, _ = setup
    with pytest.raises(ValueError, match="transition"):
        lib.plan((4, 1), *starts[0])
    with pytest.raises(ValueError, match="variant"):
        lib.learn("greedy", starts)
    with pytest.raises(ValueError, match="start_states"):
        lib.learn("map", [])
    with pytest.raises(ValueError, match="goal_episodes"):
        lib.learn("map", starts, goal_episodes=1)
    with pytest.raises(ValueError, match="explore"):
        lib.learn("map", starts, explore="demonstrated")
    with pytest.raises(ValueError, match="kinds"):
        name_phases([np.zeros(5, dtype=int)], ["both-first"])
    with pytest.raises(ValueError, match="geometry"):
        DMPLibrary(model, feats, demos, KINDS, {"half_width": 0.18})
    with pytest.raises(ValueError, match="demos and kinds"):
        DMPLibrary(model, feats, demos, KINDS[:1], GEOMETRY)


def test_reps_on_the_model_improves_the_transition_likelihood(setup, tmp_path):
    model, feats, demos, lib, starts, _ = setup
    before = lib.model_score("map", starts)
    learned = DMPLibrary(model, feats, demos, KINDS, GEOMETRY, seed=1)
    learned.learn("map", starts[:2], goal_updates=2, goal_episodes=20, weight_updates=2,
                  weight_episodes=20)  # fmt: skip
    after = learned.model_score("map", starts)
    first = [(1, 2), (1, 5)]  # same start states for both libraries
    assert sum(after[t] for t in first) > sum(before[t] for t in first) + 1.0
    assert sum(after.values()) > sum(before.values())
    for t in TRANSITIONS:  # the mean return of REPS's samples never falls far
        h = learned.primitives[t].history
        assert len(h) == 4 and h[-1] >= h[0] - 0.5
    # the same library loaded from its file scores the same: its goal cost is still taken
    # about the imitated goals (REPS's start), not about the learned ones
    path = str(tmp_path / "learned.npz")
    learned.save(path)
    loaded = DMPLibrary(model, feats, demos, KINDS, GEOMETRY, seed=1).load_primitives(path)
    assert loaded.model_score("map", starts) == pytest.approx(after, abs=1e-9)
    assert set(loaded.primitives) == set(TRANSITIONS)
    # issue 22: REPS explores the positions and closures; the yaw keeps the imitation
    for t, p in learned.primitives.items():
        free = learned.explored(t)
        np.testing.assert_array_equal(p.goal[~free], lib.primitives[t].goal[~free])
        np.testing.assert_array_equal(p.weights[~free], lib.primitives[t].weights[~free])
        assert np.abs(p.goal[free] - lib.primitives[t].goal[free]).max() > 1e-4
        assert np.abs(p.weights[free] - lib.primitives[t].weights[free]).max() > 1e-3


def test_a_yaw_turns_the_hand_about_its_palm_centre():
    """Issue 22, why REPS does not explore the yaw: turning both hands by 0.4 rad moves their
    palm centres (the model's hand positions) by under 2 mm, where one position step moves a
    target 25 mm."""
    env = gym.make("lfd_gym/BoxLift-v0")
    obs, _ = env.reset(seed=3)
    palms, targets = obs[13:19].copy(), obs[27:35].copy()
    a = np.zeros(10, dtype=np.float32)
    a[[3, 8]] = [1.0, -1.0]  # yaw steps of 0.05 rad
    a[[4, 9]] = -1.0  # fingers open, as at reset
    for _ in range(8):
        obs, *_ = env.step(a)
    env.close()
    np.testing.assert_allclose(obs[[30, 34]] - targets[[3, 7]], [0.4, -0.4], atol=1e-6)
    assert np.abs(obs[13:19] - palms).max() < 0.002


def test_reps_leaves_the_yaw_and_the_model_cannot_score_the_lifts(setup):
    """Issue 22: no DMP's yaw is explored; in the lift, which the demonstrations never turn,
    turning either hand by 0.4 rad changes the (zero-prior) model's 3->4 return by the goal
    cost alone (to 0.02), where raising the lift goal by 5 cm does change it."""
    _, _, demos, lib, starts, _ = setup
    for t in TRANSITIONS:
        assert lib.explored(t).tolist() == [k != "yaw" for k in _dim_kinds(t)], t
    # measured on the model in which the cause was found (the zero dynamics prior): under the
    # pooled prior a phase-3 yaw step borrows the approaches' position effect it is collinear
    # with there (R^2 = 1, results/boxlift_explore), no more a real effect of the yaw
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model, feats = fit_box_model([x.observations for x in demos],
                                     [x.actions for x in demos], n_phases=5,
                                     dynamics_prior="zero")  # fmt: skip
    lib = DMPLibrary(model, feats, demos, KINDS, GEOMETRY, seed=0).imitate()
    lib._g0 = lib._imitated_goals()
    t = (3, 4)
    chain = [lib._end_state((2, 3), *lib._end_state((1, 2), *s)) for s in starts]
    g0 = lib.primitives[t].goal
    goals = np.repeat(g0[None], 4, axis=0)
    goals[1, 3] += 0.4  # the right hand's yaw
    goals[2, 7] -= 0.4  # the left hand's
    goals[3, [2, 6]] += 0.05  # both hands 5 cm higher
    r = lib._returns(t, chain, goals, lib.primitives[t].weights[None], "map")
    cost = GOAL_COST * (0.4 / GOAL_SIGMA["yaw"]) ** 2
    assert r[1] == pytest.approx(r[0] - cost, abs=0.02)
    assert r[2] == pytest.approx(r[0] - cost, abs=0.02)
    assert abs(r[3] - r[0] + 2 * GOAL_COST * (0.05 / GOAL_SIGMA["pos"]) ** 2) > 0.5
