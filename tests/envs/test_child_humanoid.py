"""The humanoid task base (lfd_gym.envs.child_humanoid): a new task is one small class."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces
from gymnasium.utils.env_checker import check_env

import lfd_gym  # noqa: F401  (registers the ids)
from lfd_gym.envs.child_humanoid import ChildHumanoidEnv, SensorChannel

HUMANOID_IDS = (
    "lfd_gym/SitUp-v0",
    "lfd_gym/SitUpJoint-v0",
    "lfd_gym/Walk-v0",
    "lfd_gym/WalkJoint-v0",
)


class _HoldStill(ChildHumanoidEnv):
    """A toy third task: lie on the sit-up bed and hold the home posture (reward: head still)."""

    _SCENE = "sit_up.xml"
    _CHANNELS = (SensorChannel("torso_pitch", "enc_torso_pitch", 0),)
    _OBS_EXTRA = 1  # head height (m)
    end_time = 0.2

    def __init__(self, *, reset_noise_scale: float = 0.01) -> None:
        super().__init__(
            control_dt=0.02,
            supported=False,
            teacher=None,
            reset_noise_scale=reset_noise_scale,
            render_mode=None,
            width=64,
            height=64,
        )
        self.action_space = spaces.Discrete(1)

    def _task_obs(self) -> tuple[np.ndarray, ...]:
        return (np.array([self.head_height()]),)

    def step(self, action: int) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        self._check_action(action)
        trace, error = self._advance(lambda: None)
        reward = -float(np.linalg.norm(self.head_gyro()))
        info = self._step_info(trace, error, reward_still=reward, is_success=error is None)
        return self._get_obs(), reward, False, error is not None, info


def test_a_third_task_is_one_small_class():
    env = _HoldStill()
    assert env.observation_space.shape == (60 + 1,)
    assert env.sensor_names == ("torso_pitch",)
    check_env(env, skip_render_check=True)
    obs, info = env.reset(seed=0)
    # every trace has max_trace_samples rows, the first sensor_trace_len of them recorded
    assert env.max_trace_samples == 4 and info["sensor_trace"].shape == (4, 1)
    assert info["sensor_trace_len"] == 1 and (info["sensor_trace"][1:] == 0.0).all()
    assert not info["is_success"]
    np.testing.assert_allclose(obs[-1], 0.0)  # t = 0 at the reset (no lead-in)
    head = env.head_height()
    for k in range(1, 4):
        obs, reward, terminated, truncated, info = env.step(0)
        assert info["sensor_trace"].shape == (4, 1)  # 0.02 s of 0.005 s samples
        assert info["sensor_trace_len"] == 4 and np.isfinite(info["sensor_trace"]).all()
        assert obs[-2] == env.head_height() and obs[-1] == pytest.approx(0.02 * k / 0.2)
        assert reward <= 0.0 and info["reward_still"] == reward
    assert abs(env.head_height() - head) < 0.01  # it holds still on the bed
    env.close()
    with pytest.raises(TypeError, match="suported"):
        _HoldStill(suported=True)  # type: ignore[call-arg]


@pytest.mark.parametrize("env_id", HUMANOID_IDS)
def test_a_misspelt_kwarg_is_a_type_error(env_id):
    with pytest.raises(TypeError, match="suported"):
        gym.make(env_id, suported=True)


@pytest.mark.parametrize("env_id", HUMANOID_IDS)
@pytest.mark.parametrize(
    ("kwarg", "value", "error"),
    [
        ("supported", 1, TypeError),
        ("reset_noise_scale", -0.1, ValueError),
        ("reset_noise_scale", float("nan"), ValueError),
    ],
)
def test_shared_arguments_are_checked_by_the_base(env_id, kwarg, value, error):
    with pytest.raises(error, match=kwarg):
        gym.make(env_id, **{kwarg: value})


def test_servo_helpers_keep_the_damping_ratio():
    env = _HoldStill()
    m = env.model
    a = m.actuator("torso_pitch").id
    kp, kv = m.actuator_gainprm[a, 0], -m.actuator_biasprm[a, 2]
    env._set_servo_stiffness("torso_pitch", 4.0 * kp)
    assert m.actuator_gainprm[a, 0] == 4.0 * kp and m.actuator_biasprm[a, 1] == -4.0 * kp
    np.testing.assert_allclose(-m.actuator_biasprm[a, 2], 2.0 * kv)  # kv ~ sqrt(kp)
    env._free_servo("torso_pitch")
    assert m.actuator_gainprm[a, 0] == 0.0 and not m.actuator_biasprm[a, 1:3].any()
    env.close()
