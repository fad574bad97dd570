"""lfd_gym/AppleReach-v0: controller, scripted grasp, stem model, randomisation, arguments.

The generic checks (Gymnasium and SB3 env checkers, determinism, vector envs, rendering, bad
actions, blow-ups) run for every id in tests/envs/test_registration.py.
"""

from __future__ import annotations

import math

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import lfd_gym  # noqa: F401
from lfd_gym.envs.apple_reach import (
    APPLE_REACH_SENSORS,
    APPLE_REGION_HIGH,
    APPLE_REGION_LOW,
    DEFAULT_APPLE_POSITION,
    STEM_MAX_TILT_DEG,
)

ENV_ID = "lfd_gym/AppleReach-v0"


def _rotvec(R: np.ndarray) -> np.ndarray:
    q = np.empty(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(R).ravel())
    v = np.empty(3)
    mujoco.mju_quat2Vel(v, q, 1.0)
    return v


def _grasp_frame(stem: np.ndarray, approach: np.ndarray) -> np.ndarray:
    a = approach - (approach @ stem) * stem
    a /= np.linalg.norm(a)
    return np.column_stack([stem, np.cross(a, stem), a])


def _scripted_grasp(env: gym.Env, seed: int = 0, approach=(1.0, 0.0, 0.0), options=None):
    """Pre-grasp 12 cm short of the apple, straight approach, close: Cartesian P control."""
    _, info = env.reset(seed=seed, options=options)
    u = env.unwrapped
    apple = info["apple_position"]
    R_goal = _grasp_frame(info["stem_direction"], np.asarray(approach))
    pre = apple - 0.12 * R_goal[:, 2]
    for k in range(190):
        target, grip = (pre, -1.0) if k < 50 else (apple, -1.0 if k < 90 else 1.0)
        v = 2.0 * (target - u.grasp_position()) / u.max_linear_speed
        w = 2.0 * _rotvec(R_goal @ u.grasp_rotation().T) / u.max_angular_speed
        a = np.clip(np.concatenate([v, w, [grip]]), -1, 1).astype(np.float32)
        _, reward, terminated, truncated, info = env.step(a)
        if terminated or truncated:
            break
    return info, reward, terminated


@pytest.mark.parametrize("approach", [(1.0, 0.0, 0.0), (0.0, 1.0, 0.0)])
def test_scripted_reach_with_the_ik_controller_grasps_the_default_apple(approach):
    env = gym.make(ENV_ID, randomize_apple=False)
    info, reward, terminated = _scripted_grasp(env, approach=approach)
    assert info["is_success"] and terminated
    assert info["grasped"] and info["stem_intact"]
    assert info["grasp_distance"] <= 0.02 and info["grasp_angle"] <= math.radians(25)
    assert info["reward_success"] == 10.0 and info["reward_damage"] == 0.0
    env.close()


def test_scripted_reach_succeeds_on_random_apples():
    env = gym.make(ENV_ID)
    assert all(_scripted_grasp(env, seed=s)[0]["is_success"] for s in range(4))
    env.close()


def _grasped_env(**kwargs):
    env = gym.make(ENV_ID, randomize_apple=False, terminate_on_success=False, **kwargs)
    info, _, _ = _scripted_grasp(env)
    assert info["is_success"]
    return env


def _move(env, action, n_steps):
    a = np.asarray(action, dtype=np.float32)
    out = []
    for _ in range(n_steps):
        out.append(env.unwrapped.step(a))  # past the TimeLimit on purpose
        if out[-1][2]:
            break
    return out


def test_pulling_hard_along_the_stem_tears_it_and_is_no_success():
    env = _grasped_env()
    steps = _move(env, [0, 0, -1, 0, 0, 0, 1], 10)  # down, along the (vertical) stem, 0.25 m/s
    _, reward, terminated, truncated, info = steps[-1]
    assert not info["stem_intact"] and not info["stem_attached"]
    assert not info["is_success"] and terminated and not truncated
    assert info["reward_damage"] == -10.0
    obs = steps[-1][0]
    assert obs[33] == 0.0 and obs[34] == 0.0  # stem flags in the observation
    u = env.unwrapped
    assert u.model.geom_rgba[u.model.geom("stem_stub").id, 3] == 1.0  # stem left on the twig
    env.reset(seed=0)  # a reset re-attaches the stem
    assert u.stem_intact and u.stem_attached and u.data.eq_active[0] == 1
    env.close()


def test_bending_the_stem_detaches_the_apple_with_its_stem_still_a_success():
    env = _grasped_env()
    steps = _move(env, [-1, 0, 0, 0, 0, 0, 1], 20)  # sideways: a bending load on the stem
    info = steps[-1][-1]
    assert not info["stem_attached"] and info["stem_intact"]
    assert info["is_success"] and info["grasp_distance"] < 0.02  # harvested, in the gripper
    env.close()


def test_supported_condition_holds_the_apple_on_the_tree():
    env = _grasped_env(supported=True)
    steps = _move(env, [0, 0, -1, 0, 0, 0, 1], 10)
    assert steps[-1][-1]["stem_attached"] and steps[-1][-1]["stem_intact"]
    env.close()


def test_randomisation_stays_in_its_documented_region():
    env = gym.make(ENV_ID)
    u = env.unwrapped
    tilts, positions = [], []
    for seed in range(300):
        _, info = env.reset(seed=seed)
        p, s = info["apple_position"], info["stem_direction"]
        np.testing.assert_allclose(u.apple_position(), p, atol=1e-9)
        np.testing.assert_allclose(u.stem_direction(), s, atol=1e-9)
        np.testing.assert_allclose(u.data.mocap_pos[0], p + 0.07 * s, atol=1e-9)  # twig
        positions.append(p)
        tilts.append(math.degrees(math.acos(s[2])))
    positions = np.array(positions)
    assert (positions >= APPLE_REGION_LOW).all() and (positions <= APPLE_REGION_HIGH).all()
    assert max(tilts) <= STEM_MAX_TILT_DEG
    # It fills the region: each coordinate spans most of its range, tilts most of the cap.
    span = (positions.max(0) - positions.min(0)) / (APPLE_REGION_HIGH - APPLE_REGION_LOW)
    assert (span > 0.9).all() and max(tilts) > 0.8 * STEM_MAX_TILT_DEG
    env.close()


def test_default_apple_and_reset_options():
    env = gym.make(ENV_ID, randomize_apple=False)
    _, info = env.reset(seed=5)
    np.testing.assert_allclose(info["apple_position"], DEFAULT_APPLE_POSITION)
    np.testing.assert_allclose(info["stem_direction"], [0, 0, 1])
    p, s = np.array([0.85, 0.1, 0.95]), np.array([0.1, 0.0, 1.0])
    _, info = env.reset(seed=0, options={"apple_position": p, "stem_direction": s})
    np.testing.assert_allclose(env.unwrapped.apple_position(), p, atol=1e-9)
    np.testing.assert_allclose(info["stem_direction"], s / np.linalg.norm(s))
    with pytest.raises(ValueError, match="apple_position"):
        env.reset(options={"apple_position": [2.0, 0.0, 0.9]})
    with pytest.raises(ValueError, match="stem_direction"):
        env.reset(options={"stem_direction": [1.0, 0.0, 0.2]})
    with pytest.raises(ValueError, match="not understood"):
        env.reset(options={"apple": p})
    env.close()


def test_controller_follows_a_cartesian_velocity_command():
    env = gym.make(ENV_ID, randomize_apple=False, reset_noise_scale=0.0)
    env.reset(seed=0)
    u = env.unwrapped
    p0, R0 = u.grasp_position(), u.grasp_rotation()
    a = np.array([0.4, 0.2, -0.2, 0, 0, 0, -1], dtype=np.float32)
    for _ in range(20):  # 1 s
        env.step(a)
    stop = np.zeros(7, dtype=np.float32)
    stop[6] = -1
    for _ in range(10):  # 0.5 s at rest: the servos catch up with their references (lag 60 ms)
        env.step(stop)
    moved = u.grasp_position() - p0
    expected = a[:3] * u.max_linear_speed * 1.0
    # open loop: the damped least squares and the once-per-step Jacobian lose a few per cent
    assert np.linalg.norm(moved - expected) < 0.06 * np.linalg.norm(expected)
    angle = np.linalg.norm(_rotvec(u.grasp_rotation() @ R0.T))
    assert angle < math.radians(1.0)  # no rotation commanded, none made
    env.close()


def test_sensor_trace_holds_encoders_and_wrist_force_torque():
    env = gym.make(ENV_ID)
    u = env.unwrapped
    assert u.sensor_names == APPLE_REACH_SENSORS and len(u.sensor_names) == 14
    _, info = env.reset(seed=0)
    np.testing.assert_allclose(info["sensor_trace"][0, :6], u.joint_angles())
    assert info["sensor_trace"].shape == (10, 14) and info["sensor_trace_len"] == 1
    obs, _, _, _, info = env.step(env.action_space.sample())
    assert info["sensor_trace"].shape == (10, 14) and info["sensor_trace_len"] == 10
    # MuJoCo reads the sensors at the start of the last 1 ms physics step of each sample.
    np.testing.assert_allclose(info["sensor_trace"][-1, :6], obs[:6], atol=1e-3 * 6)
    # At rest the wrist sensor carries the gripper's weight (0.9 kg) and nothing else.
    env.reset(seed=0)
    for _ in range(5):
        _, _, _, _, info = env.step(np.zeros(7, dtype=np.float32))
    force = info["sensor_trace"][-1, 8:11]
    assert np.linalg.norm(force) == pytest.approx(0.9 * 9.81, rel=0.05)
    env.close()


def test_reward_is_the_sum_of_its_terms():
    env = gym.make(ENV_ID)
    env.reset(seed=1)
    _, reward, _, _, info = env.step(env.action_space.sample())
    terms = [v for k, v in info.items() if k.startswith("reward_")]
    assert len(terms) == 6 and reward == pytest.approx(sum(terms))
    assert info["reward_reach"] == pytest.approx(-info["grasp_distance"])
    env.close()


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"control_dt": 0.012}, "control_dt"),
        ({"tear_force": -1.0}, "tear_force"),
        ({"detach_moment": 0.0}, "detach_moment"),
        ({"ik_damping": float("nan")}, "ik_damping"),
        ({"max_linear_speed": 0.0}, "max_linear_speed"),
    ],
)
def test_bad_arguments_raise_value_errors_naming_them(kwargs, match):
    with pytest.raises(ValueError, match=match):
        gym.make(ENV_ID, **kwargs)


def test_thresholds_below_the_apples_own_weight_are_refused():
    env = gym.make(ENV_ID, tear_force=1.0)
    with pytest.raises(ValueError, match="tear_force"):
        env.reset(seed=0)
