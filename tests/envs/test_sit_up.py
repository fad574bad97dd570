"""The sit-up task: learnable but not trivial, supported demonstrations succeed, physics stable."""

from __future__ import annotations

import itertools

import gymnasium as gym
import numpy as np
import pytest

import lfd_gym  # noqa: F401  (registers the ids)
from lfd_gym.envs.sit_up import SITUP_PTS_CONFIG, SitUpEnv
from lfd_gym.teachers import SitUpTeacher


def _episode(env, actions, seed):
    env.reset(seed=seed)
    total = 0.0
    for a in actions:
        _, reward, terminated, truncated, info = env.step(a)
        total += reward
    assert terminated and not truncated
    return info, total


def test_sensor_names_follow_table_one():
    env = SitUpEnv()
    assert env.sensor_names == (
        "left_arm_force_x", "right_arm_force_x", "left_leg_force_x", "right_leg_force_x",
        "left_hip_pitch", "right_hip_pitch", "left_shoulder_pitch", "right_shoulder_pitch",
        "torso_pitch", "head_inertial_pitch", "head_gyro_y",
    )  # fmt: skip
    assert [label for _, _, label in SITUP_PTS_CONFIG] == [*"012345678", "a", "b"]
    assert len(SITUP_PTS_CONFIG) == len(env.sensor_names)


def test_model_is_child_sized():
    env = SitUpEnv()
    m = env.model
    assert m.body_subtreemass[m.body("pelvis").id] == pytest.approx(22.0, abs=1.0)
    assert m.opt.timestep <= 0.002
    assert m.nu == 26


def test_supported_teacher_demonstrations_succeed_nine_of_ten():
    env = SitUpEnv(supported=True)
    successes = [_episode(env, (2, 2), seed)[0]["is_success"] for seed in range(10)]
    assert sum(successes) >= 9


def test_teacher_varies_between_demonstrations():
    env = SitUpEnv(supported=True)
    params = []
    for seed in range(5):
        _, info = env.reset(seed=seed)
        params.append(info["teacher"])
    onsets = {round(p["onset"], 6) for p in params}
    forces = {round(p["max_force"], 6) for p in params}
    assert len(onsets) == 5 and len(forces) == 5


def test_open_loop_keyframe_sequences_one_to_three_succeed_unsupported():
    env = SitUpEnv()
    wins = [
        seq
        for seq in itertools.product(range(3), repeat=2)
        if _episode(env, seq, 0)[0]["is_success"]
    ]
    assert 1 <= len(wins) <= 3
    # the supported motion cannot simply be replayed: the same keep-posture actions fail alone
    assert (2, 2) not in wins


def test_uniform_random_policy_succeeds_in_5_to_40_percent():
    env = SitUpEnv()
    rng = np.random.default_rng(0)
    wins = sum(
        _episode(env, rng.integers(3, size=2), int(seed))[0]["is_success"] for seed in range(200)
    )
    assert 10 <= wins <= 80


def test_reward_is_eq2_without_subgoal_term():
    env = SitUpEnv()
    info, total = _episode(env, (1, 1), 0)
    assert info["is_success"] and total == 1.0 and info["reward_goal"] == 1.0
    info, total = _episode(env, (0, 0), 0)
    assert not info["is_success"] and total == -1.0
    env.reset(seed=0)
    _, reward, terminated, _, info = env.step(1)
    assert reward == 0.0 and not terminated and info["reward_goal"] == 0.0


def test_state_index_distinguishes_stages_and_goal():
    env = SitUpEnv()
    _, info = env.reset(seed=0)
    start = info["state_index"]
    assert 0 <= start < 27
    _, _, _, _, info = env.step(1)
    mid = info["state_index"]
    assert 27 <= mid < 54
    _, _, _, _, info = env.step(1)
    goal = info["state_index"]
    assert 54 <= goal < env.n_states and goal != start + 54
    info2, _ = _episode(env, (0, 0), 0)
    assert info2["state_index"] != goal


def test_fixed_teacher_is_used():
    teacher = SitUpTeacher(onset=0.12)
    env = SitUpEnv(supported=True, teacher=teacher)
    _, info = env.reset(seed=0)
    assert info["teacher"]["onset"] == 0.12


@pytest.mark.parametrize(
    "kwargs",
    [{"move_duration": 0.0}, {"move_duration": float("nan")}, {"reset_noise_scale": -1.0}],
)
def test_bad_kwargs_raise_value_error_naming_them(kwargs):
    (name,) = kwargs
    with pytest.raises(ValueError, match=name):
        SitUpEnv(**kwargs)


def test_sit_up_joint_dense_and_sparse_rewards():
    dense = gym.make("lfd_gym/SitUpJoint-v0")
    sparse = gym.make("lfd_gym/SitUpJoint-v0", reward_type="sparse")
    for env in (dense, sparse):
        env.reset(seed=0)
    a = dense.unwrapped.home_action()
    _, r_dense, _, _, info_d = dense.step(a)
    _, r_sparse, _, _, info_s = sparse.step(a)
    assert r_sparse == 0.0 and set(info_s) >= {"reward_success"} and "reward_height" not in info_s
    assert r_dense == pytest.approx(
        info_d["reward_height"] + info_d["reward_success"] + info_d["reward_ctrl"]
    )
    with pytest.raises(ValueError, match="reward_type"):
        gym.make("lfd_gym/SitUpJoint-v0", reward_type="shaped")
    with pytest.raises(ValueError, match="controlled_joints"):
        gym.make("lfd_gym/SitUpJoint-v0", controlled_joints=("l_wing",))


def test_sit_up_joint_can_sit_by_commanding_the_keyframe():
    env = gym.make("lfd_gym/SitUpJoint-v0")
    u = env.unwrapped
    env.reset(seed=0)
    target = np.radians([8.0, -88.0, -88.0, 45.0, 45.0, 88.0, 88.0, 0.0, 0.0])
    action = ((target - u._act_mid) / u._act_half).astype(np.float32)
    for _ in range(60):
        _, _, _, truncated, info = env.step(action)
    assert truncated and info["is_success"]


@pytest.mark.slow
@pytest.mark.parametrize("env_id", ["lfd_gym/SitUp-v0", "lfd_gym/SitUpJoint-v0"])
def test_no_instability_in_1000_random_episodes(env_id):
    env = gym.make(env_id)
    env.action_space.seed(0)
    for seed in range(1000):
        env.reset(seed=seed)
        done = False
        while not done:
            _, _, terminated, truncated, info = env.step(env.action_space.sample())
            assert "physics_error" not in info, info["physics_error"]
            done = terminated or truncated
        warnings = [w.number for w in env.unwrapped.data.warning]
        assert sum(warnings) == 0, warnings
    env.close()
