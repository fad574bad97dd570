"""lfd_gym/BoxLift-v0: the bimanual box lift of the STARHMM / REPS paper (Section IV)."""

from __future__ import annotations

from itertools import groupby

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import lfd_gym  # noqa: F401 - registers the ids
from lfd_gym.box_teacher import BoxLiftTeacher
from lfd_gym.demos import collect
from lfd_gym.envs.box_lift import (
    OBJECT_MAX_YAW,
    OBJECT_REGION_HIGH,
    OBJECT_REGION_LOW,
    OBJECTS,
    TABLE_HEIGHT,
    phase_of_contacts,
    phases_of,
)

ENV = "lfd_gym/BoxLift-v0"
#: The paper's contact test (Section IV-A): a point is in contact "if it was within 1cm of the
#: other object". A literal, not the env's constant: the test below is its oracle.
_CONTACT_M = 0.01
_OPEN = np.array([0.0, 0.0, 0.0, 0.0, -1.0] * 2)  # hold the targets, fingers open


def _runs(labels: np.ndarray) -> list[int]:
    return [int(k) for k, _ in groupby(labels)]


def _drive_right(env: gym.Env, target: np.ndarray, n_steps: int) -> dict:
    """Move the right palm's target towards ``target`` (m) at <= half the step limit."""
    u = env.unwrapped
    info: dict = {}
    for _ in range(n_steps):
        a = _OPEN.copy()
        a[0:3] = np.clip((target - u.desired_poses()[0, :3]) / u.position_step, -0.5, 0.5)
        _, _, _, _, info = env.step(a)
    return info


@pytest.mark.slow
@pytest.mark.parametrize(
    ("demonstration", "sequence"), [("right-first", [1, 2, 3, 4]), ("left-first", [1, 5, 3, 4])]
)
def test_both_demonstrations_succeed_through_exactly_their_phases(demonstration, sequence):
    demos = collect(ENV, 10, 11, supported=True, demonstration=demonstration, hold_time=1.0)
    for demo in demos:
        assert demo.success and demo.terminated and not demo.truncated
        assert _runs(phases_of(demo.observations)) == sequence
        assert (demo.step_lengths[1:] == 20).all()  # 10 Hz decisions, 5 ms samples
        assert np.abs(demo.actions).max() <= 1.0
    # every demonstration varies (timing drawn from its seed)
    assert len({round(d.teacher["onset"], 9) for d in demos}) == 10
    assert {d.teacher["first_hand"] for d in demos} == {float(demonstration == "left-first")}


def test_phase_labels_match_info_and_an_independent_distance_test():
    env = gym.make(ENV, supported=True, hold_time=0.5)
    u = env.unwrapped
    m, d = u.model, u.data
    obs, info = env.reset(seed=5)
    hand = {k: [g for g in range(m.ngeom) if m.geom(g).name.startswith(f"{k}_")
                and m.geom_contype[g]] for k in ("right", "left")}  # fmt: skip
    obj = [g for g in range(m.ngeom) if m.geom_bodyid[g] == m.body("object").id]
    done, seen = False, set()
    while not done:
        obs, _, term, trunc, info = env.step(u.teaching_action())
        done = term or trunc
        assert info["phase"] == phases_of(obs[None])[0]
        near = {
            k: min(mujoco.mj_geomDistance(m, d, g, o, 1.0, None) for g in gs for o in obj)
            < _CONTACT_M
            for k, gs in hand.items()
        }
        table = min(mujoco.mj_geomDistance(m, d, m.geom("table").id, o, 1.0, None) for o in obj)
        expected = {(False, False): 1, (True, False): 2, (False, True): 5}.get(
            (near["right"], near["left"]), 3 if table < _CONTACT_M else 4
        )
        assert info["phase"] == expected
        seen.add(expected)
    assert seen == {1, 2, 3, 4} and info["is_success"]


def test_phase_of_contacts_table():
    c = np.zeros((6, 13))
    c[:, 12] = 1.0
    c[1, 3] = c[2, 8] = 1.0  # right ring finger; left index finger
    c[3, [5, 11]] = 1.0  # both palms, on the table
    c[4, [0, 6]] = 1.0
    c[4, 12] = 0.0  # both thumbs, lifted
    assert phase_of_contacts(c).tolist() == [1, 2, 5, 3, 4, 1]
    with pytest.raises(ValueError, match="observations"):
        phases_of(np.zeros((3, 120)))


def test_held_box_rests_on_the_hands_and_the_default_hold_is_15_s():
    env = gym.make(ENV, supported=True, hold_time=3.0)
    u = env.unwrapped
    assert gym.make(ENV).unwrapped.hold_time == 15.0
    assert gym.registry[ENV].max_episode_steps * u.dt >= 15.0 + 10.0
    env.reset(seed=3)
    lifted = []
    for _ in range(400):
        _, _, term, trunc, info = env.step(u.teaching_action())
        if info["phase"] == 4:
            lifted.append(u.object_support_forces())
        if term or trunc:
            break
    assert info["is_success"] and len(lifted) >= 10
    weight = OBJECTS["box"].mass * 9.81
    hands, table = np.array(lifted[-5:]).T
    np.testing.assert_allclose(hands, weight, rtol=0.05)
    assert np.all(table == 0.0)
    assert info["box_height"] > 0.05


def test_cartesian_impedance_stiffness_is_1500_n_per_m():
    env = gym.make(ENV)
    u = env.unwrapped
    m, d = u.model, u.data
    env.reset(seed=0)
    env.step(_OPEN)
    site = int(u._palm_site[0])
    p0 = u.hand_positions()[0]
    mujoco.mj_applyFT(m, d, np.array([0.0, 0.0, 15.0]), np.zeros(3), d.site_xpos[site].copy(),
                      int(m.site_bodyid[site]), d.qfrc_applied)  # fmt: skip
    for _ in range(15):
        env.step(_OPEN)
    dz = u.hand_positions()[0, 2] - p0[2]
    assert 15.0 / dz == pytest.approx(1500.0, rel=0.05)


def test_random_policy_is_stable_and_never_lifts_the_box():
    env = gym.make(ENV, max_episode_steps=60)
    for ep in range(4):
        env.action_space.seed(ep)
        env.reset(seed=ep)
        done = False
        while not done:
            obs, _, term, trunc, info = env.step(env.action_space.sample())
            done = term or trunc
            assert "physics_error" not in info and np.isfinite(obs).all()
            # a random push may tilt the box (its centre rises a little), never lift it
            assert info["phase"] != 4 and info["box_height"] < 0.05
        assert trunc and not term


def test_open_loop_replay_needs_the_demonstrated_placement():
    demo = collect(ENV, 1, 0, supported=True, hold_time=1.0)[0]
    assert demo.success
    env = gym.make(ENV, hold_time=1.0, max_episode_steps=demo.n_steps)

    def replay(**reset_kwargs) -> bool:
        env.reset(**reset_kwargs)
        for a in demo.actions:
            _, _, term, trunc, info = env.step(a)
            if term or trunc:
                break
        return bool(info["is_success"])

    assert replay(seed=demo.seed)  # same seed: the box where it was demonstrated
    start = env.unwrapped._object_start[:2]
    rng = np.random.default_rng(0)
    moved = []
    while len(moved) < 4:  # placements >= 15 cm from the demonstrated one
        xy = rng.uniform(OBJECT_REGION_LOW, OBJECT_REGION_HIGH)
        if np.linalg.norm(xy - start) >= 0.15:
            moved.append((*xy, rng.uniform(-OBJECT_MAX_YAW, OBJECT_MAX_YAW)))
    successes = sum(replay(seed=demo.seed, options={"object_pose": p}) for p in moved)
    assert successes <= 1  # fails for most displaced boxes


def test_task_motor_primitives_move_both_hands_10_cm():
    env = gym.make(ENV, supported=True, hold_time=30.0)
    u = env.unwrapped
    env.reset(seed=2)
    while u.data.time < u.teacher.lift_time - 1e-9:  # squeezed, not yet lifted: phase 3
        _, _, _, _, info = env.step(u.teaching_action())
    assert info["phase"] == 3
    before = u.desired_poses()
    actions = u.task_primitive("raise")
    assert actions.shape == (10, 10)
    for a in actions:
        _, _, _, _, info = env.step(a)
    hold = actions[-1] * np.array([0, 0, 0, 0, 1] * 2)  # targets still, fingers as they are
    for _ in range(5):
        _, _, _, _, info = env.step(hold)
    np.testing.assert_allclose(u.desired_poses()[:, 2] - before[:, 2], 0.10, atol=1e-9)
    np.testing.assert_allclose(u.desired_poses()[:, :2], before[:, :2], atol=1e-9)
    assert info["phase"] == 4 and info["box_height"] > 0.07
    y0 = u.object_position()[1]
    for a in u.task_primitive("move-left", duration=1.5):
        env.step(a)
    np.testing.assert_allclose(u.desired_poses()[:, 1] - before[:, 1], 0.10, atol=1e-9)
    assert u.object_position()[1] - y0 > 0.08  # the held box went left with the hands
    with pytest.raises(ValueError, match="name"):
        u.task_primitive("spin")
    with pytest.raises(ValueError, match="duration"):
        u.task_primitive("raise", duration=0.1)


@pytest.mark.parametrize("task", ["grasp", "lift", "move-left"])
def test_reward_is_the_sum_of_the_task_terms(task):
    env = gym.make(ENV, task=task)
    u = env.unwrapped
    env.reset(seed=1)
    env.action_space.seed(1)
    y = u.object_position()[1]
    for _ in range(3):
        _, reward, _, _, info = env.step(env.action_space.sample())
        terms = {k: v for k, v in info.items() if k.startswith("reward_")}
        assert reward == pytest.approx(sum(terms.values()))
        assert "reward_ctrl" in terms
        if task == "lift":
            assert terms["reward_height"] == pytest.approx(10.0 * info["box_height"])
            assert terms["reward_centre"] == pytest.approx(-abs(u.object_position()[1]))
        if task == "move-left":
            assert terms["reward_left"] == pytest.approx(10.0 * (u.object_position()[1] - y))
            y = u.object_position()[1]
        if task == "grasp":
            assert set(terms) == {"reward_reach", "reward_hold", "reward_success", "reward_ctrl"}


@pytest.mark.parametrize("name", sorted(OBJECTS))
def test_every_object_builds_and_rests_on_the_table(name):
    env = gym.make(ENV, object=name)
    u = env.unwrapped
    _, info = env.reset(seed=4)
    p0 = u.object_position()
    for _ in range(5):
        _, _, _, _, info = env.step(_OPEN)
    assert info["phase"] == 1 and "physics_error" not in info
    assert np.linalg.norm(u.object_position() - p0) < 2e-3
    assert u.object_position()[2] == pytest.approx(
        TABLE_HEIGHT + OBJECTS[name].half_height, abs=2e-3
    )


def test_objects_differ_as_the_paper_says():
    assert len(OBJECTS) >= 7  # the box and at least six more
    # pushed by one hand at its grasp height, the bottle topples and the box slides
    for name, topples in (("bottle", True), ("box", False)):
        o = OBJECTS[name]
        env = gym.make(ENV, object=name)
        u = env.unwrapped
        env.reset(seed=0, options={"object_pose": (0.55, 0.0, 0.0)})
        z = TABLE_HEIGHT + o.grasp_height
        _drive_right(env, np.array([0.50, -o.half_width - 0.08, z]), 40)
        p0 = u.object_position()
        _drive_right(env, np.array([0.50, -o.half_width + 0.10, z]), 40)
        assert (u.object_tilt() > np.radians(45.0)) == topples
        if not topples:
            assert u.object_position()[1] - p0[1] > 0.05 and u.object_tilt() < 0.1
    # the low-friction metal box slips out of the grasp that lifts the cardboard box
    for name, lifts in (("box", True), ("metal_box", False)):
        demo = collect(ENV, 1, 1, supported=True, object=name, hold_time=1.0)[0]
        assert demo.success == lifts
        assert (4 in phases_of(demo.observations)) == lifts


@pytest.mark.parametrize(("demonstration", "sign"), [("right-first", 1.0), ("left-first", -1.0)])
def test_a_pushing_teacher_slides_the_box_toward_the_other_hand(demonstration, sign):
    """``demonstration_push``: after its contact the first hand pushes 3 cm into its face (the
    right hand's face is at -y, so it pushes toward +y, the left hand toward -y); the
    demonstration still runs through its phases and succeeds; 0 is the default's demonstration."""
    kw = {"supported": True, "demonstration": demonstration, "hold_time": 1.0}
    pushed = collect(ENV, 1, 11, demonstration_push=0.03, **kw)[0]
    plain = collect(ENV, 1, 11, **kw)[0]
    zero = collect(ENV, 1, 11, demonstration_push=0.0, **kw)[0]
    np.testing.assert_array_equal(zero.observations, plain.observations)
    for demo in (pushed, plain):
        assert demo.success
        assert _runs(phases_of(demo.observations)) == [1, 2 if sign > 0 else 5, 3, 4]
    first = 2 if sign > 0 else 5
    for demo, low, high in ((pushed, 0.015, 0.03), (plain, -0.001, 0.001)):
        y = demo.observations[phases_of(demo.observations) == first, 1]
        assert low <= sign * (y[-1] - y[0]) <= high  # m the box slid in the first hand's phase
    assert pushed.teacher["push"] == 0.03 and plain.teacher["push"] == 0.0


def test_arguments_are_checked():
    for kwargs, word in (
        ({"object": "cup"}, "object"), ({"task": "push"}, "task"),
        ({"demonstration": "both"}, "demonstration"), ({"hold_time": 0.0}, "hold_time"),
        ({"demonstration_push": -0.01}, "demonstration_push"),
        ({"demonstration_push": float("nan")}, "demonstration_push"),
        ({"demonstration_push": "3 cm"}, "demonstration_push"),
    ):  # fmt: skip
        with pytest.raises(ValueError, match=word):
            gym.make(ENV, **kwargs)
    env = gym.make(ENV)
    with pytest.raises(ValueError, match="object_pose"):
        env.reset(seed=0, options={"object_pose": (1.5, 0.0, 0.0)})
    with pytest.raises(ValueError, match="options"):
        env.reset(seed=0, options={"box": 1})
    env.reset(seed=0)
    with pytest.raises(RuntimeError, match="supported"):
        env.unwrapped.teaching_action()
    with pytest.raises(ValueError, match="demonstration"):
        BoxLiftTeacher.sample("both", np.random.default_rng(0))


def test_sensor_trace_channels_and_observation():
    env = gym.make(ENV)
    u = env.unwrapped
    names = u.sensor_names
    assert len(names) == len(set(names)) == 86
    for side in ("right", "left"):
        assert f"{side}_wrist_force_z" in names and f"{side}_tau_thumb_dip" in names
        assert sum(n.startswith(f"{side}_enc_") for n in names) == 22  # 7 arm + 15 finger
    obs, info = env.reset(seed=0)
    assert obs.shape == (121,) and info["phase"] == 1
    np.testing.assert_allclose(obs[0:3], u.object_position())
    np.testing.assert_allclose(obs[13:19], u.hand_positions().ravel())
    np.testing.assert_allclose(obs[37:67], u.finger_angles().ravel())
    # the wrist F/T sensor carries the (untared) hand: about 1.5 kg
    trace = info["sensor_trace"][0]
    f = trace[[names.index(f"right_wrist_force_{a}") for a in "xyz"]]
    assert np.linalg.norm(f) == pytest.approx(1.5 * 9.81, rel=0.05)
