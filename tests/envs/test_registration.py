"""Every registered id (v0, v1): conformance, determinism, vector envs, rendering, bad input."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import lfd_gym
from lfd_gym import ENV_IDS, REGISTERED_IDS
from lfd_gym.wrappers import valid_trace


def test_env_ids_are_registered():
    assert "lfd_gym/SitUp-v0" in ENV_IDS
    assert set(ENV_IDS) < set(REGISTERED_IDS) and "lfd_gym/BoxLift-v1" in REGISTERED_IDS
    for env_id in REGISTERED_IDS:
        assert env_id in gym.registry
        assert gym.registry[env_id].max_episode_steps is not None


def test_make_without_import_uses_module_prefix():
    env = gym.make("lfd_gym:lfd_gym/SitUp-v0")
    assert env.unwrapped.__class__.__name__ == "SitUpEnv"
    env.close()


@pytest.mark.parametrize("env_id", REGISTERED_IDS)
@pytest.mark.parametrize("supported", [False, True])
def test_gymnasium_and_sb3_check_env(env_id, supported):
    env = gym.make(env_id, supported=supported)
    check_env(env.unwrapped, skip_render_check=True)
    sb3_check_env(env.unwrapped, warn=False)
    env.close()


def _rollout(env_id: str, seed: int, n_steps: int = 6):
    env = gym.make(env_id)
    rng = np.random.default_rng(seed)
    env.action_space.seed(seed)
    obs, info = env.reset(seed=seed)
    out = [(obs, info["sensor_trace"])]
    for _ in range(n_steps):
        action = env.action_space.sample()
        obs, reward, terminated, truncated, info = env.step(action)
        out.append((obs, reward, terminated, truncated, info))
        if terminated or truncated:
            obs, info = env.reset(seed=int(rng.integers(1 << 30)))
            out.append((obs, info["sensor_trace"]))
    env.close()
    return out


def _assert_same(a, b):
    if isinstance(a, dict):
        assert a.keys() == b.keys()
        for k in a:
            _assert_same(a[k], b[k])
    elif isinstance(a, tuple | list):
        assert len(a) == len(b)
        for x, y in zip(a, b, strict=True):
            _assert_same(x, y)
    else:
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("env_id", REGISTERED_IDS)
def test_same_seed_and_actions_give_identical_rollouts(env_id):
    _assert_same(_rollout(env_id, 3), _rollout(env_id, 3))


@pytest.mark.parametrize("env_id", REGISTERED_IDS)
def test_sensor_trace_contract(env_id):
    env = gym.make(env_id)
    u = env.unwrapped
    assert isinstance(u.sensor_names, tuple) and all(isinstance(n, str) for n in u.sensor_names)
    assert u.sensor_dt == pytest.approx(0.005)
    k = round(u.dt / u.sensor_dt)
    lead = round(getattr(u, "lead_in", 0.0) / u.sensor_dt)
    assert u.max_trace_samples == k + lead  # the first step, lead-in included, is the longest
    shape = (u.max_trace_samples, len(u.sensor_names))  # of every trace, reset and step alike
    _, info = env.reset(seed=0)
    for first in (None, True, False):
        if first is not None:
            _, _, _, _, info = env.step(env.action_space.sample())
        n = 1 if first is None else k + lead * first
        assert info["sensor_trace"].shape == shape and info["sensor_trace"].dtype == np.float64
        assert info["sensor_trace_len"] == n and type(info["sensor_trace_len"]) is int
        assert np.isfinite(info["sensor_trace"][:n]).all()
        assert (info["sensor_trace"][n:] == 0.0).all()
        assert valid_trace(info).shape == (n, len(u.sensor_names))
    assert isinstance(info["is_success"], bool)
    env.close()


@pytest.mark.parametrize("env_id", REGISTERED_IDS)
def test_async_vector_env_runs(env_id):
    # Gymnasium's explicit async mode with plain sub-envs; their traces stack because every
    # trace has the same shape (tests/envs/test_vector_handmade.py runs hand-built vector envs
    # through autoresets).
    envs = gym.make_vec(env_id, num_envs=2, vectorization_mode="async")
    obs, _ = envs.reset(seed=[0, 1])
    assert obs.shape[0] == 2
    envs.single_action_space.seed(0)
    for _ in range(3):
        obs, reward, terminated, truncated, info = envs.step(envs.action_space.sample())
    assert np.isfinite(obs).all() and reward.shape == (2,)
    assert info["sensor_trace"].shape[:2] == (2, envs.get_attr("max_trace_samples")[0])
    envs.close()


@pytest.mark.parametrize("env_id", REGISTERED_IDS)
def test_rgb_array_render_is_headless(env_id):
    env = gym.make(env_id, render_mode="rgb_array", width=96, height=64)
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (64, 96, 3) and frame.dtype == np.uint8
    assert frame.std() > 1.0  # a real picture, not a blank buffer
    env.close()


@pytest.mark.parametrize("env_id", REGISTERED_IDS)
def test_bad_actions_raise_value_error_naming_the_space(env_id):
    env = gym.make(env_id)
    env.reset(seed=0)
    space = env.action_space
    bad = [np.nan, "left"]
    if isinstance(space, gym.spaces.Discrete):
        bad += [3, -1, 1.5, np.array([0, 1])]
    else:
        n = space.shape[0]
        bad += [np.full(n, 1.5), np.zeros(n + 1), np.full(n, np.nan)]
    for action in bad:
        with pytest.raises(ValueError, match="action"):
            env.step(action)
    env.close()


@pytest.mark.parametrize("env_id", REGISTERED_IDS)
def test_unknown_kwarg_raises_type_error(env_id):
    with pytest.raises(TypeError):
        gym.make(env_id, suported=True)


@pytest.mark.parametrize("env_id", REGISTERED_IDS)
def test_physics_blow_up_truncates_cleanly(env_id):
    env = gym.make(env_id)
    env.reset(seed=0)
    env.unwrapped.data.qvel[:] = 1e12  # an exploding state
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    assert truncated and not terminated
    assert "physics_error" in info and "MuJoCo" in info["physics_error"]
    assert np.isfinite(obs).all()
    assert np.isfinite(valid_trace(info)).all()
    env.close()


def test_version_is_exposed():
    assert lfd_gym.__version__ == "0.1.0"


def test_sample_clock_divides_exactly_or_names_the_argument():
    from lfd_gym.envs.sampling import sample_clock

    assert sample_clock(0.00125, 0.005, 0.4) == (4, 80)
    assert sample_clock(0.001, 0.005, 0.02) == (5, 4)
    with pytest.raises(ValueError, match=r"sensor_dt=0\.005"):
        sample_clock(0.002, 0.005, 0.02)
    with pytest.raises(ValueError, match=r"control_dt=0\.012"):
        sample_clock(0.001, 0.005, 0.012)
    with pytest.raises(ValueError, match=r"control_dt=0\.001"):
        sample_clock(0.001, 0.005, 0.001)
