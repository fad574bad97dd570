"""PadSensorTrace: sensor traces of different lengths survive Gymnasium's vector envs intact."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import lfd_gym
from lfd_gym.wrappers import PadSensorTrace, unpad_traces

# Walk-v0 from seed 0: (0, 0, ...) falls in its second step; (0, 1, 2, 0) walks all four steps.
_SHORT, _LONG = (0, 0, 0, 0, 0), (0, 1, 2, 0, 0)


def _single_traces(actions, seed):
    """Traces of one unwrapped Walk-v0 with Gymnasium's autoreset (reset after termination)."""
    env = gym.make("lfd_gym/Walk-v0")
    _, info = env.reset(seed=seed)
    traces, done = [info["sensor_trace"]], False
    for a in actions:
        if done:
            _, info = env.reset()
            done = False
        else:
            _, _, terminated, truncated, info = env.step(a)
            done = terminated or truncated
        traces.append(info["sensor_trace"])
    return traces


def test_vector_env_without_padding_mangles_ragged_traces():
    """The failure this wrapper exists for: Gymnasium broadcasts a 1-row trace over 80 rows."""
    envs = gym.make_vec("lfd_gym/Walk-v0", 2, vectorization_mode="sync")
    envs.reset(seed=[0, 0])
    outcome = "no mismatch met"
    try:
        for a0, a1 in zip(_LONG, _SHORT, strict=True):
            _, _, _, _, info = envs.step(np.array([a0, a1]))
            rows = info["sensor_trace"][1]
            if (rows == rows[0]).all():  # env 1's reset sample copied over env 0's 80 rows
                outcome = "broadcast"
                break
    except ValueError:
        outcome = "raised"
    envs.close()
    assert outcome in ("broadcast", "raised")


@pytest.mark.parametrize("mode", ["sync", "async"])
def test_padded_vector_traces_equal_single_env_traces(mode):
    envs = gym.make_vec("lfd_gym/Walk-v0", 2, vectorization_mode=mode, wrappers=[PadSensorTrace])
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


@pytest.mark.parametrize("env_id", lfd_gym.ENV_IDS)
def test_padding_keeps_the_trace_and_its_length(env_id):
    env = PadSensorTrace(gym.make(env_id))
    u = env.unwrapped
    _, info = env.reset(seed=0)
    assert info["sensor_trace"].shape == (u.max_trace_samples, len(u.sensor_names))
    assert info["sensor_trace_len"] == 1 and np.isnan(info["sensor_trace"][1:]).all()
    _, _, _, _, info = env.step(env.action_space.sample())
    k = info["sensor_trace_len"]
    assert k == u.max_trace_samples  # the first step is the longest (lead-in included)
    assert np.isfinite(unpad_traces(info)[0]).all()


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
    "name,mode",
    [("pts-lcs", "paper"), ("phase-likelihood", "paper"), ("phase-likelihood", "potential")],
)
def test_shaping_inside_padding_sees_the_true_traces_in_a_vector_env(name, mode):
    """The documented order: shaping wrappers inside PadSensorTrace, so g uses unpadded traces."""
    import reward_shaping
    from lfd_gym.demos import collect

    reference = collect("lfd_gym/Walk-v0", 1, seed=0, supported=True)[0]

    def shaped(env):
        return PadSensorTrace(reward_shaping.make(name, env, reference=reference, mode=mode))

    envs = gym.make_vec("lfd_gym/Walk-v0", 2, vectorization_mode="sync", wrappers=[shaped])
    single = reward_shaping.make(name, gym.make("lfd_gym/Walk-v0"), reference=reference, mode=mode)
    envs.reset(seed=[0, 0])
    single.reset(seed=0)
    for a in _LONG[:3]:
        _, rewards, _, _, info = envs.step(np.array([a, a]))
        _, r, _, _, single_info = single.step(a)
        assert rewards[0] == rewards[1] == pytest.approx(r)
        assert info["subgoal"][0] == pytest.approx(single_info["subgoal"])
        assert np.array_equal(unpad_traces(info)[0], single_info["sensor_trace"])
    envs.close()
