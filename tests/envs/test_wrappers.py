"""Padded sensor traces: traces of different lengths survive Gymnasium's vector envs intact.

The envs pad every trace themselves (issue 19); ``PadSensorTrace`` is kept for old call sites.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import lfd_gym
from lfd_gym.wrappers import PadSensorTrace, unpad_traces, valid_trace

# Walk-v0 from seed 0: (0, 0, ...) falls in its second step; (0, 1, 2, 0) walks all four steps.
_SHORT, _LONG = (0, 0, 0, 0, 0), (0, 1, 2, 0, 0)


def _single_traces(actions, seed):
    """Traces (valid rows) of one Walk-v0 with Gymnasium's autoreset (reset after termination)."""
    env = gym.make("lfd_gym/Walk-v0")
    _, info = env.reset(seed=seed)
    traces, done = [valid_trace(info)], False
    for a in actions:
        if done:
            _, info = env.reset()
            done = False
        else:
            _, _, terminated, truncated, info = env.step(a)
            done = terminated or truncated
        traces.append(valid_trace(info))
    return traces


@pytest.mark.parametrize("pad", [False, True], ids=["plain", "PadSensorTrace"])
@pytest.mark.parametrize("mode", ["sync", "async"])
def test_vector_traces_equal_single_env_traces(mode, pad):
    """Ragged traces (a reset's one sample beside a walk step's 80) stack in Gymnasium's explicit
    modes, with or without the old PadSensorTrace: every env pads its traces itself."""
    wrappers = [PadSensorTrace] if pad else None
    envs = gym.make_vec("lfd_gym/Walk-v0", 2, vectorization_mode=mode, wrappers=wrappers)
    _, info = envs.reset(seed=[0, 1])
    got = [[t] for t in unpad_traces(info)]
    for a0, a1 in zip(_LONG, _SHORT, strict=True):
        _, _, _, _, info = envs.step(np.array([a0, a1]))
        assert info["sensor_trace"].shape == (2, 80, 7)
        for i, t in enumerate(unpad_traces(info)):
            got[i].append(t)
    envs.close()
    want = [_single_traces(_LONG, 0), _single_traces(_SHORT, 1)]
    for g, w in zip(got, want, strict=True):
        assert [t.shape for t in g] == [t.shape for t in w]
        assert all(np.array_equal(a, b) for a, b in zip(g, w, strict=True))
    assert {t.shape[0] for t in got[1]} == {1, 80}  # the short walk was reset in between


class _LastInfo(gym.Wrapper):
    """Keeps the info its env returned last."""

    def reset(self, **kwargs):
        obs, self.info = self.env.reset(**kwargs)
        return obs, self.info

    def step(self, action):
        *out, self.info = self.env.step(action)
        return (*out, self.info)


@pytest.mark.parametrize("env_id", lfd_gym.ENV_IDS)
def test_pad_sensor_trace_is_a_no_op_on_the_padded_envs(env_id):
    inner = _LastInfo(gym.make(env_id))
    env = PadSensorTrace(inner)
    u = env.unwrapped
    env.action_space.seed(0)
    _, info = env.reset(seed=0)
    for step in range(2):
        assert info is inner.info  # passed on as the env made it
        assert info["sensor_trace"].shape == (u.max_trace_samples, len(u.sensor_names))
        if step == 0:
            assert info["sensor_trace_len"] == 1 and (info["sensor_trace"][1:] == 0.0).all()
        else:  # the first step is the longest (lead-in included)
            assert info["sensor_trace_len"] == u.max_trace_samples
            assert np.isfinite(unpad_traces(info)[0]).all()
        info = env.step(env.action_space.sample())[-1]


def test_pad_sensor_trace_pads_unpadded_traces_and_to_more_rows():
    env = PadSensorTrace(gym.make("lfd_gym/Walk-v0"), max_samples=100)
    _, info = env.reset(seed=0)
    assert info["sensor_trace"].shape == (100, 7) and info["sensor_trace_len"] == 1
    _, _, _, _, info = env.step(0)
    assert info["sensor_trace_len"] == 80 and (info["sensor_trace"][80:] == 0.0).all()
    assert valid_trace(info).shape == (80, 7)


def test_valid_trace_reads_the_valid_rows_and_names_bad_infos():
    trace = np.arange(6.0).reshape(3, 2)
    assert np.array_equal(valid_trace({"sensor_trace": trace, "sensor_trace_len": 2}), trace[:2])
    assert valid_trace({"sensor_trace": trace}) is trace  # unpadded (another env's contract)
    with pytest.raises(KeyError, match="sensor_trace"):
        valid_trace({})
    with pytest.raises(ValueError, match="unpad_traces"):
        valid_trace({"sensor_trace": np.zeros((2, 3, 2)), "sensor_trace_len": [1, 1]})
    for bad in (4, -1, 1.0, True):
        with pytest.raises(ValueError, match=r"sensor_trace_len.*\[0, 3\]"):
            valid_trace({"sensor_trace": trace, "sensor_trace_len": bad})


def test_bad_arguments_are_named():
    with pytest.raises(TypeError, match="max_samples"):
        PadSensorTrace(gym.make("lfd_gym/Walk-v0"), max_samples=2.5)
    with pytest.raises(ValueError, match="max_samples"):
        PadSensorTrace(gym.make("lfd_gym/Walk-v0"), max_samples=0)
    with pytest.raises(TypeError, match="sensor_names"):
        PadSensorTrace(gym.make("CartPole-v1"))
    env = PadSensorTrace(gym.make("lfd_gym/Walk-v0"), max_samples=10)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="max_samples=10"):
        env.step(0)
    with pytest.raises(KeyError, match="PadSensorTrace"):
        unpad_traces({"sensor_trace": np.zeros((1, 7))})


@pytest.mark.parametrize(
    "name,mode,pad",
    [
        ("pts-lcs", "paper", "outside"),
        ("pts-lcs", "paper", "none"),
        ("phase-likelihood", "paper", "inside"),
        ("phase-likelihood", "potential", "outside"),
    ],
)
def test_shaping_sees_the_true_traces_in_a_vector_env(name, mode, pad):
    """Shaping wrappers read the valid rows, so g is that of the single env wherever an old
    PadSensorTrace is, and without one."""
    import reward_shaping
    from lfd_gym.demos import collect

    reference = collect("lfd_gym/Walk-v0", 1, seed=0, supported=True)[0]

    def shaped(env):
        if pad == "inside":
            env = PadSensorTrace(env)
        env = reward_shaping.make(name, env, reference=reference, mode=mode)
        return PadSensorTrace(env) if pad == "outside" else env

    envs = gym.make_vec("lfd_gym/Walk-v0", 2, vectorization_mode="sync", wrappers=[shaped])
    single = reward_shaping.make(name, gym.make("lfd_gym/Walk-v0"), reference=reference, mode=mode)
    envs.reset(seed=[0, 0])
    single.reset(seed=0)
    for a in _LONG[:3]:
        _, rewards, _, _, info = envs.step(np.array([a, a]))
        _, r, _, _, single_info = single.step(a)
        assert rewards[0] == rewards[1] == pytest.approx(r)
        assert info["subgoal"][0] == pytest.approx(single_info["subgoal"])
        assert np.array_equal(unpad_traces(info)[0], valid_trace(single_info))
    envs.close()
