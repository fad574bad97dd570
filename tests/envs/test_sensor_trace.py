"""SensorTrace: any Gymnasium MujocoEnv gets the sensor-trace contract, its rollouts unchanged."""

from __future__ import annotations

import os
from typing import ClassVar

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.envs.mujoco.mujoco_env import MujocoEnv

import reward_shaping
from lfd_gym.demos import collect
from lfd_gym.wrappers import (
    DEFAULT_SENSORS,
    PadSensorTrace,
    SensorTrace,
    make_traced,
    unpad_traces,
)

_PENDULUM = os.path.join(os.path.dirname(__file__), "assets", "sensor_pendulum.xml")


class _Pendulum(MujocoEnv):
    """A user's own MujocoEnv with MJCF sensors (frame skip 3)."""

    metadata: ClassVar[dict] = {"render_modes": ["rgb_array"], "render_fps": 67}

    def __init__(self) -> None:
        space = gym.spaces.Box(-np.inf, np.inf, (2,), np.float64)
        super().__init__(_PENDULUM, 3, observation_space=space, width=64, height=64)

    def step(self, action):
        self.do_simulation(action, self.frame_skip)
        return self._get_obs(), 0.0, False, False, {}

    def reset_model(self):
        self.set_state(self.init_qpos + 0.3, self.init_qvel)
        return self._get_obs()

    def _get_obs(self):
        return np.concatenate([self.data.qpos, self.data.qvel])


def _rollout(env: gym.Env, seed: int, n: int) -> list:
    """(obs, reward, terminated, truncated) of a reset and ``n`` seeded random-action steps."""
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    out = [(obs, 0.0, False, False)]
    for _ in range(n):
        action = rng.uniform(-1.0, 1.0, env.action_space.shape)
        obs, reward, terminated, truncated, _ = env.step(action)
        out.append((obs, reward, terminated, truncated))
        if terminated or truncated:
            obs, _ = env.reset(seed=seed + len(out))
            out.append((obs, 0.0, False, False))
    return out


@pytest.mark.parametrize(
    ("env_id", "sensors"),
    [("Hopper-v5", None), ("Ant-v5", ["qpos:root", "xpos:torso", "qvel:hip_1"])],
)
def test_wrapped_and_bare_env_give_identical_rollouts(env_id, sensors):
    bare = _rollout(gym.make(env_id), 3, 150)
    wrapped = _rollout(SensorTrace(gym.make(env_id), sensors), 3, 150)
    assert len(bare) == len(wrapped)
    for (o1, r1, te1, tr1), (o2, r2, te2, tr2) in zip(bare, wrapped, strict=True):
        np.testing.assert_array_equal(o1, o2)  # bit-identical, not merely close
        assert (r1, te1, tr1) == (r2, te2, tr2)
    assert any(te for _, _, te, _ in bare) or env_id == "Ant-v5"  # Hopper falls: resets covered


def test_trace_has_a_sample_per_substep_matching_the_state():
    env = SensorTrace(gym.make("Hopper-v5"))
    base = env.unwrapped
    assert base.sensor_names == DEFAULT_SENSORS["Hopper-v5"]
    assert base.sensor_dt == base.model.opt.timestep == 0.002
    assert base.max_trace_samples == base.frame_skip == 4
    obs, info = env.reset(seed=0)
    # the reset's one sample, zero-padded to max_trace_samples rows like every trace
    assert info["sensor_trace"].shape == (4, 6) and info["sensor_trace_len"] == 1
    assert (info["sensor_trace"][1:] == 0.0).all()
    # Hopper's observation is qpos[1:] then qvel: thigh, leg, foot are obs[2:5], their
    # velocities obs[8:11]
    np.testing.assert_array_equal(info["sensor_trace"][0], np.r_[obs[2:5], obs[8:11]])
    previous = info["sensor_trace"][0]
    for _ in range(5):
        obs, _, _, _, info = env.step(np.full(3, 0.8))
        trace = info["sensor_trace"]
        assert trace.shape == (4, 6) and trace.dtype == np.float64
        assert info["sensor_trace_len"] == 4
        np.testing.assert_array_equal(trace[-1], np.r_[obs[2:5], obs[8:11]])
        # the sub-step samples lie between the steps' samples: every row differs
        assert not np.any(np.all(np.diff(np.vstack([previous, trace]), axis=0) == 0, axis=1))
        previous = trace[-1]


def test_mjcf_sensors_and_body_readouts_describe_the_state_after_each_substep():
    env = SensorTrace(_Pendulum(), ["angle", "qpos:hinge", "tip_pos", "xpos:link:z"])
    assert env.unwrapped.sensor_names == (
        "angle", "qpos:hinge", "tip_pos:0", "tip_pos:1", "tip_pos:2", "xpos:link:z",
    )  # fmt: skip
    env.reset(seed=0)
    for _ in range(4):
        trace = env.step(np.array([0.5]))[-1]["sensor_trace"]
        assert trace.shape == (3, 6)
        np.testing.assert_allclose(trace[:, 0], trace[:, 1])  # MJCF jointpos == qpos
        angle = trace[:, 1]
        # the tip of a 0.5 m link hinged at (0, 0, 1) about y: x = 0.5 cos, z = 1 - 0.5 sin
        np.testing.assert_allclose(trace[:, 2], 0.5 * np.cos(angle), atol=1e-12)
        np.testing.assert_allclose(trace[:, 4], 1.0 - 0.5 * np.sin(angle), atol=1e-12)
        np.testing.assert_allclose(trace[:, 5], 1.0)


def test_default_rule_for_a_users_env_is_actuated_encoders_then_mjcf_sensors():
    env = SensorTrace(_Pendulum())
    assert env.unwrapped.sensor_names == (
        "qpos:hinge", "qvel:hinge", "sensor:angle", "sensor:tip_pos:0", "sensor:tip_pos:1",
        "sensor:tip_pos:2",
    )  # fmt: skip


@pytest.mark.parametrize("env_id", sorted(DEFAULT_SENSORS))
def test_documented_defaults_are_the_actuated_joints_encoders(env_id):
    env = gym.make(env_id)
    from lfd_gym.wrappers import _default_specs

    assert DEFAULT_SENSORS[env_id] == _default_specs(env.unwrapped)
    env.close()


@pytest.mark.parametrize(
    ("spec", "why"),
    [
        ("qpos:no_such_joint", "no joint 'no_such_joint'"),
        ("xpos:torso:w", "component 'w'"),
        ("xquat:nobody", "no body"),
        ("imu", "no MJCF sensor 'imu'"),
        ("force:torso", "unknown form"),
        ("qpos:thigh_joint:1", "component '1'"),
        ("", "not a non-empty string"),
    ],
)
def test_bad_sensor_spec_names_the_entry_and_the_forms(spec, why):
    with pytest.raises(ValueError, match="allowed forms") as err:
        SensorTrace(gym.make("Hopper-v5"), [spec])
    assert repr(spec) in str(err.value) and why in str(err.value)


def test_wrong_envs_and_arguments_are_refused():
    import lfd_gym  # noqa: F401

    with pytest.raises(TypeError, match="already has sensor_names"):
        SensorTrace(gym.make("lfd_gym/Walk-v0"))
    with pytest.raises(TypeError, match="MujocoEnv"):
        SensorTrace(gym.make("CartPole-v1"))
    with pytest.raises(ValueError, match="non-empty list"):
        SensorTrace(gym.make("Hopper-v5"), "qpos:thigh_joint")
    with pytest.raises(ValueError, match="listed twice"):
        SensorTrace(gym.make("Hopper-v5"), ["qpos:thigh_joint", "qpos:thigh_joint"])
    with pytest.raises(ValueError, match="records its own sensors"):
        make_traced("lfd_gym/Walk-v0", ["qpos:x"])


@pytest.mark.parametrize("pad", [False, True])
def test_vector_envs_stack_the_traces_with_or_without_pad_sensor_trace(pad):
    def make() -> gym.Env:
        env = SensorTrace(gym.make("Hopper-v5"))
        return PadSensorTrace(env) if pad else env

    envs = gym.vector.SyncVectorEnv([make] * 2)
    _, info = envs.reset(seed=0)
    assert info["sensor_trace"].shape == (2, 4, 6)
    assert list(info["sensor_trace_len"]) == [1, 1]
    _, _, _, _, info = envs.step(np.zeros((2, 3)))
    assert list(info["sensor_trace_len"]) == [4, 4]
    assert [t.shape for t in unpad_traces(info)] == [(4, 6), (4, 6)]
    envs.close()


def _hopper_controller(obs: np.ndarray) -> np.ndarray:
    """A scripted PD controller pushing the hopper's joints towards a crouch."""
    return np.clip(-2.0 * (obs[2:5] - 0.3) - 0.2 * obs[8:11], -1.0, 1.0)


def test_collect_from_a_scripted_controller_and_a_predict_style_policy():
    demos = collect("Hopper-v5", 2, 0, policy=_hopper_controller)
    assert demos.sensors == demos.sensor_names == DEFAULT_SENSORS["Hopper-v5"]
    again = collect(
        "Hopper-v5", 2, 0, policy=lambda obs, state=None: (_hopper_controller(obs), state)
    )
    for a, b in zip(demos, again, strict=True):
        np.testing.assert_array_equal(a.full_trace, b.full_trace)
        assert a.full_trace.shape == (1 + 4 * a.n_steps, 6)
        np.testing.assert_array_equal(a.actions[0], _hopper_controller(a.observations[0]))
    custom = collect(SensorTrace(gym.make("Hopper-v5"), ["xpos:torso:z"]), 1, 0,
                     policy=_hopper_controller)  # fmt: skip
    assert custom.sensors == ("xpos:torso:z",) and custom[0].full_trace.shape[1] == 1
    assert 0.5 < custom[0].full_trace[0, 0] < 1.5  # the torso starts ~1.25 m up
    with pytest.raises(ValueError, match="policy is required"):
        collect("Hopper-v5", 1, 0)


@pytest.mark.slow
def test_every_shaping_steps_on_a_wrapped_gymnasium_env(tmp_path):
    demos = collect("Hopper-v5", 3, 0, policy=_hopper_controller, sensors=None)
    path = tmp_path / "hopper.npz"
    demos.save(path)
    from lfd_gym.demos import DemoSet

    assert DemoSet.load(path).sensor_names == demos.sensor_names
    env = reward_shaping.make("pts-lcs", SensorTrace(gym.make("Hopper-v5")), reference=demos[0])
    env.reset(seed=5)
    info = env.step(np.zeros(3))[-1]
    assert 0.0 <= info["subgoal"] <= 1.0
    for name in reward_shaping.SHAPINGS:
        ref = None if name == "none" else demos if name == "phase-likelihood" else demos[0]
        kwargs = {"n_phases": 2} if name == "phase-likelihood" else {}
        env = reward_shaping.make(name, SensorTrace(gym.make("Hopper-v5")), reference=ref,
                                  mode="potential", **kwargs)  # fmt: skip
        obs, _ = env.reset(seed=1)
        bare = gym.make("Hopper-v5")
        bare.reset(seed=1)
        for _ in range(20):
            action = _hopper_controller(obs)
            obs, reward, terminated, truncated, info = env.step(action)
            _, bare_reward, *_ = bare.step(action)
            assert np.isfinite(reward) and 0.0 <= info["subgoal"] <= 1.0
            # the shaping adds its term to the env's own, unchanged reward
            assert reward == pytest.approx(bare_reward + info["shaping"])
            if terminated or truncated:
                break
