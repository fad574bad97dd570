"""The walk task: supported walks succeed, learnable but not trivial, failures look different."""

from __future__ import annotations

import itertools

import gymnasium as gym
import numpy as np
import pytest

import lfd_gym  # noqa: F401  (registers the ids)
from lfd_gym.demos import collect
from lfd_gym.envs.child_humanoid import JOINT_NAMES
from lfd_gym.envs.walk import (
    GOAL_CELL,
    WALK_KEYFRAMES,
    WALK_PTS_CONFIG,
    WalkEnv,
    cell_index,
    paper_keyframe,
)
from lfd_gym.teachers import WalkTeacher
from lfd_gym.wrappers import valid_trace


def _episode(env: WalkEnv, actions, seed: int):
    env.reset(seed=seed)
    total, info, steps = 0.0, {}, 0
    for a in actions:
        _, reward, terminated, truncated, info = env.step(int(a))
        total += reward
        steps += 1
        if terminated or truncated:
            break
    assert terminated and not truncated
    return info, total, steps


def _supported_walk(env: WalkEnv, seed: int):
    env.reset(seed=seed)
    terminated = truncated = False
    while not (terminated or truncated):
        _, _, terminated, truncated, info = env.step(env.teaching_action())
    return info, len(env.step_times())


@pytest.fixture(scope="module")
def open_loop_wins() -> list[tuple[int, ...]]:
    env = WalkEnv()
    return [
        seq
        for seq in itertools.product(range(3), repeat=4)
        if _episode(env, seq, 0)[0]["is_success"]
    ]


def test_sensor_names_follow_table_one():
    env = WalkEnv()
    assert env.sensor_names == (
        "torso_roll", "right_hip_pitch", "left_hip_pitch", "right_hip_roll", "left_hip_roll",
        "left_leg_force_z", "right_leg_force_z",
    )  # fmt: skip
    assert [label for _, _, label in WALK_PTS_CONFIG] == list("0123456")
    assert [(w, n) for w, n, _ in WALK_PTS_CONFIG] == [(8, 6)] * 5 + [(8, 8)] * 2
    assert env.pts_config == WALK_PTS_CONFIG


def test_scene_timestep_and_home_posture():
    env = WalkEnv()
    m = env.model
    assert m.opt.timestep <= 0.002
    assert env.sensor_dt / m.opt.timestep == pytest.approx(round(env.sensor_dt / m.opt.timestep))
    assert m.nu == len(JOINT_NAMES)
    env.reset(seed=0)
    q = np.degrees(env.joint_angles())
    assert q[JOINT_NAMES.index("l_hip_yaw")] == pytest.approx(48.0, abs=1.0)
    assert q[JOINT_NAMES.index("r_hip_yaw")] == pytest.approx(48.0, abs=1.0)
    supported = WalkEnv(supported=True)
    supported.reset(seed=0)
    q = np.degrees(supported.joint_angles())
    assert q[JOINT_NAMES.index("l_shoulder_pitch")] == pytest.approx(-30.0, abs=1.0)
    assert q[JOINT_NAMES.index("r_elbow")] == pytest.approx(45.0, abs=1.0)


def test_keyframes_follow_table_three():
    assert [k["torso_roll"] for k in WALK_KEYFRAMES] == [-8.0, 8.0, -8.0]
    assert [k["l_hip_pitch"] for k in WALK_KEYFRAMES] == [-2.4, 19.8, -2.4]
    assert [k["r_hip_pitch"] for k in WALK_KEYFRAMES] == [11.0, -2.4, 25.6]
    for k in WALK_KEYFRAMES:
        assert (k["hip_roll"], k["hip_yaw"], k["shoulder_roll"]) == (8.0, 48.0, 30.0)
        assert k["shoulder_pitch"] == k["elbow"] == k["torso_pitch"] == 0.0
    target = np.degrees(paper_keyframe(WALK_KEYFRAMES[2]))
    assert target[JOINT_NAMES.index("r_hip_pitch")] == pytest.approx(25.6)
    assert target[JOINT_NAMES.index("l_hip_roll")] == pytest.approx(8.0)
    assert target[JOINT_NAMES.index("l_knee")] == 0.0


def test_state_grid_ordering_start_and_goal():
    assert cell_index((0, 0, 0)) == 0 and cell_index((0, 0, 1)) == 1
    assert cell_index((3, 2, 1)) == 23
    assert cell_index(GOAL_CELL) == 19 and GOAL_CELL == (3, 0, 1)
    env = WalkEnv()
    _, info = env.reset(seed=0)
    assert info["state_index"] == 1 and env.n_states == 24 and env.goal_state == 19
    x, y, z = env.head_position()
    assert -0.1 <= x < 0.05 and -0.25 <= y < -1 / 12 and z >= 0.75  # cell (0, 0, 1)


def test_supported_teacher_walks_three_steps_to_the_goal_seven_of_ten():
    env = WalkEnv(supported=True)
    results = [_supported_walk(env, seed) for seed in range(10)]
    assert sum(info["is_success"] and steps >= 3 for info, steps in results) >= 7


def test_teacher_varies_between_demonstrations():
    env = WalkEnv(supported=True)
    params = [env.reset(seed=seed)[1]["teacher"] for seed in range(5)]
    assert len({round(p["onset"], 6) for p in params}) == 5
    assert len({round(p["max_force"], 6) for p in params}) == 5
    assert len({round(p["period"], 6) for p in params}) == 5


def test_fixed_teacher_is_used_and_bad_teacher_rejected():
    env = WalkEnv(supported=True, teacher=WalkTeacher(onset=0.12))
    _, info = env.reset(seed=0)
    assert info["teacher"]["onset"] == 0.12
    with pytest.raises(TypeError, match="teacher"):
        WalkEnv(teacher="a person")
    with pytest.raises(ValueError, match="first"):
        WalkTeacher(first="both")


def test_collect_records_supported_walks_with_motion_segments():
    demos = collect("lfd_gym/Walk-v0", 2, seed=3, supported=True)
    assert demos.sensor_names[0] == "torso_roll" and len(demos) == 2
    for d in demos:
        assert d.full_trace.shape[1] == 7 and d.step_lengths[0] == 1
        assert set(d.actions.tolist()) == {0}
        start, stop = d.segment
        assert start == max(0, round(d.teacher["onset"] / demos.sensor_dt) - 20)
        assert start < stop <= len(d.full_trace)


def test_open_loop_keyframe_sequences_one_to_eight_reach_the_goal(open_loop_wins):
    assert 1 <= len(open_loop_wins) <= 8
    assert (0, 0, 0, 0) not in open_loop_wins


def test_reward_is_eq2_without_subgoal_term(open_loop_wins):
    env = WalkEnv()
    info, total, _ = _episode(env, open_loop_wins[0], 0)
    assert info["is_success"] and total == 1.0 and info["reward_goal"] == 1.0
    assert info["state_index"] == 19 and info["failure"] is None
    env.reset(seed=0)
    _, reward, terminated, _, info = env.step(open_loop_wins[0][0])
    assert reward == 0.0 and not terminated and info["reward_goal"] == 0.0
    losers = [s for s in itertools.product(range(3), repeat=4) if s not in open_loop_wins]
    info, total, _ = _episode(env, losers[0], 0)
    assert not info["is_success"] and total in (0.0, -1.0)


def test_fall_or_leaving_the_grid_ends_with_minus_one():
    env = WalkEnv()
    rewards = []
    for seq in itertools.product(range(3), repeat=2):
        info, total, steps = _episode(env, (*seq, *seq), 1)
        if info["failure"] is not None:
            assert total == -1.0 and info["reward_goal"] == -1.0
            assert info["failure"] in ("fell", "left_grid")
        rewards.append(total)
    assert -1.0 in rewards


def test_command_noise_makes_most_noisy_walks_fail(open_loop_wins):
    env = WalkEnv(command_noise_deg=10.0)
    wins = [_episode(env, open_loop_wins[0], seed)[0]["is_success"] for seed in range(20)]
    failures = 20 - sum(wins)
    assert failures >= 10
    with pytest.raises(ValueError, match="command_noise_deg"):
        WalkEnv(command_noise_deg=-1.0)


def test_motion_segment_ends_after_the_third_step(open_loop_wins):
    env = WalkEnv()
    env.reset(seed=0)
    traces = [valid_trace(env.reset(seed=0)[1])]
    for a in open_loop_wins[0]:
        _, _, terminated, _, info = env.step(a)
        traces.append(valid_trace(info))
        if terminated:
            break
    trace = np.concatenate(traces)
    start, stop = env.motion_segment(trace)
    assert start == 0
    if len(env.step_times()) >= 3:
        end = env.step_times()[2][1]
        assert stop == min(len(trace), round((end + 0.1) / env.sensor_dt) + 1)


@pytest.mark.parametrize(
    "kwargs",
    [{"command_noise_deg": float("nan")}, {"reset_noise_scale": -1.0}],
)
def test_bad_kwargs_raise_value_error_naming_them(kwargs):
    (name,) = kwargs
    with pytest.raises(ValueError, match=name):
        WalkEnv(**kwargs)


@pytest.mark.slow
def test_uniform_random_policy_succeeds_in_1_to_15_percent():
    env = WalkEnv()
    rng = np.random.default_rng(0)
    wins = sum(
        _episode(env, rng.integers(3, size=4), int(seed))[0]["is_success"] for seed in range(500)
    )
    assert 5 <= wins <= 75


def test_walk_joint_dense_and_sparse_rewards():
    dense = gym.make("lfd_gym/WalkJoint-v0")
    sparse = gym.make("lfd_gym/WalkJoint-v0", reward_type="sparse")
    for env in (dense, sparse):
        env.reset(seed=0)
    a = dense.unwrapped.home_action()
    _, r_dense, _, _, info_d = dense.step(a)
    _, r_sparse, _, _, info_s = sparse.step(a)
    assert r_sparse == 0.0 and "reward_forward" not in info_s and "reward_success" in info_s
    assert r_dense == pytest.approx(
        info_d["reward_forward"]
        + info_d["reward_upright"]
        + info_d["reward_success"]
        + info_d["reward_ctrl"]
    )
    assert info_d["reward_upright"] > 0.0
    for kwargs, name in (
        ({"reward_type": "shaped"}, "reward_type"),
        ({"controlled_joints": ("l_wing",)}, "controlled_joints"),
        ({"forward_weight": -1.0}, "forward_weight"),
    ):
        with pytest.raises(ValueError, match=name):
            gym.make("lfd_gym/WalkJoint-v0", **kwargs)


def test_walk_joint_terminates_on_a_fall():
    env = gym.make("lfd_gym/WalkJoint-v0")
    env.reset(seed=0)
    u = env.unwrapped
    lean = u.home_action().copy()
    lean[u.controlled_joints.index("torso_roll")] = 1.0  # throw the chest to one side
    lean[u.controlled_joints.index("l_hip_roll")] = 1.0
    for _ in range(80):
        _, _, terminated, truncated, info = env.step(lean)
        if terminated or truncated:
            break
    assert terminated and not truncated and not info["is_success"]


def _euler_reference(quats: np.ndarray) -> np.ndarray:
    """The fall test written with arctan2/arcsin, as ``head_euler`` computes the angles."""
    w, x, y, z = quats.T
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    pitch = np.arcsin(np.clip(2 * (w * y - x * z), -1, 1))
    return np.max(np.abs([roll, pitch, yaw]), axis=0) > np.radians(20.0)


def test_per_sample_fall_and_grid_monitor_matches_the_euler_angle_test():
    from lfd_gym.envs.walk import _first_failure, _first_failure_numpy, _tilted

    rng = np.random.default_rng(0)
    # rotations of 0-40 degrees about random axes: about half beyond 20 degrees in some angle
    angle = rng.uniform(0.0, np.radians(40.0), size=(4000, 1))
    axis = rng.normal(size=(4000, 3))
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    quats = np.hstack([np.cos(angle / 2), np.sin(angle / 2) * axis])
    quats = np.vstack([quats, -quats[:50], rng.normal(size=(500, 4))])  # sign flip, big angles
    quats /= np.linalg.norm(quats, axis=1, keepdims=True)
    expected = _euler_reference(quats)
    assert 0.2 < expected.mean() < 0.8
    np.testing.assert_array_equal(_tilted(quats), expected)
    inside = np.tile([0.0, -0.2, 0.8], (len(quats), 1))
    for k in range(0, len(quats), 97):  # chunks as a step would record them
        q = quats[k : k + 8]
        want = np.flatnonzero(expected[k : k + 8])
        got = _first_failure(q, inside[: len(q)])
        assert got == _first_failure_numpy(q, inside[: len(q)])
        assert got[0] == (want[0] if want.size else -1)
        assert got[2] == bool(want.size)
    level = np.tile([1.0, 0.0, 0.0, 0.0], (3, 1))
    for pos, first in (([0.2, 0.0, 0.8], -1), ([0.5, 0.0, 0.8], 0), ([0.0, -0.26, 0.8], 0),
                       ([0.0, 0.0, 0.49], 0), ([-0.1, -0.25, 0.5], -1)):  # fmt: skip
        rows = np.array([pos, [0.0, 0.0, 0.8], [0.0, 0.0, 0.8]])
        assert _first_failure(level, rows) == (first, False, False)
        assert _first_failure_numpy(level, rows) == (first, False, False)


def test_paper_state_aliases_the_winning_walks_and_timed_state_separates_them(open_loop_wins):
    """Documented in WalkEnv: every winner visits s_7 at t = 0.4 s and t = 0.8 s with different
    keyframes there, so no stationary policy on the 24 paper states walks."""
    paper, timed = WalkEnv(), WalkEnv(timed_state=True)
    assert paper.n_states == 24 and timed.n_states == 120
    for seq in open_loop_wins:
        visits = []
        for env in (paper, timed):
            _, info = env.reset(seed=0)
            states = [info["state_index"]]
            for a in seq:
                _, _, terminated, _, info = env.step(a)
                states.append(info["state_index"])
                if terminated:
                    break
            visits.append(states)
            assert info["is_success"] and states[-1] % 24 == env.goal_state == 19
        assert visits[0][1] == visits[0][2] == cell_index((1, 0, 1)) and seq[1] != seq[2]
        assert visits[1] == [s + 24 * k for k, s in enumerate(visits[0])]
        assert len(set(visits[1])) == len(visits[1])
    with pytest.raises(TypeError, match="timed_state"):
        WalkEnv(timed_state="yes")
