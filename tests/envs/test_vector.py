"""``gym.make_vec(id, n)``: padded traces equal to the single-env traces, across autoresets.

Hand-built vector envs (CleanRL's way) are in ``test_vector_handmade.py``.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import lfd_gym  # noqa: F401  (registers the ids)
from lfd_gym import ENV_IDS
from lfd_gym.vector import PaddedVectorEntryPoint, make_padded_vec
from lfd_gym.wrappers import PadSensorTrace, unpad_traces, valid_trace

_SEEDS = (0, 1)
_LIMIT = 3  # max_episode_steps: every sub-env autoresets within the test's steps


def _single_env_run(env_id: str, seed: int, actions: list, **kwargs) -> list[tuple]:
    """One env, resetting as Gymnasium's next-step autoreset does: the step after an episode's
    end is a reset (no seed: the env's generator goes on), reported with reward 0."""
    env = gym.make(env_id, **kwargs)
    obs, info = env.reset(seed=seed)
    out = [(obs, 0.0, valid_trace(info))]
    done = False
    for a in actions:
        if done:
            obs, info = env.reset()
            reward, done = 0.0, False
        else:
            obs, reward, terminated, truncated, info = env.step(a)
            done = terminated or truncated
        out.append((obs, float(reward), valid_trace(info)))
    env.close()
    return out


def _vector_run(envs: gym.vector.VectorEnv, actions: list) -> list[list[tuple]]:
    obs, info = envs.reset(seed=list(_SEEDS))
    runs: list[list[tuple]] = [[] for _ in _SEEDS]
    resets = np.zeros(len(_SEEDS), dtype=int)
    rewards = np.zeros(len(_SEEDS))
    for step in range(len(actions) + 1):
        if step > 0:
            obs, rewards, terminated, truncated, info = envs.step(np.stack(actions[step - 1]))
            resets += terminated | truncated
        for i, trace in enumerate(unpad_traces(info)):
            runs[i].append((obs[i], float(rewards[i]), trace))
    assert (resets >= 1).all(), "every sub-env must pass through an autoreset"
    return runs


def _actions(space: gym.Space, n_steps: int) -> list[list]:
    space.seed(7)
    return [[space.sample() for _ in _SEEDS] for _ in range(n_steps)]


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_make_vec_default_mode_gives_single_env_traces_across_autoreset(env_id):
    envs = gym.make_vec(env_id, len(_SEEDS), max_episode_steps=_LIMIT)
    assert isinstance(envs, gym.vector.SyncVectorEnv)
    actions = _actions(envs.single_action_space, 2 * _LIMIT + 1)
    vector = _vector_run(envs, actions)
    envs.close()
    for i, seed in enumerate(_SEEDS):
        single = _single_env_run(env_id, seed, [a[i] for a in actions], max_episode_steps=_LIMIT)
        assert len(single) == len(vector[i])
        for (o1, r1, t1), (o2, r2, t2) in zip(single, vector[i], strict=True):
            np.testing.assert_array_equal(o1, o2)
            assert r1 == r2
            assert t1.shape == t2.shape  # ragged: 1 row after a reset, a step's rows otherwise
            np.testing.assert_array_equal(t1, t2)


def test_make_vec_passes_env_kwargs_and_rejects_typos():
    envs = gym.make_vec("lfd_gym/Walk-v0", 2, timed_state=True)
    assert all(e.unwrapped.n_states == 120 for e in envs.unwrapped.envs)
    envs.close()
    with pytest.raises(TypeError):
        gym.make_vec("lfd_gym/Walk-v0", 2, timed_stat=True)


def test_wrappers_argument_with_default_mode_gets_gymnasiums_message_and_the_fix_works():
    with pytest.raises(gym.error.Error, match="wrappers"):
        gym.make_vec("lfd_gym/SitUp-v0", 2, wrappers=[PadSensorTrace])
    # the fix shown in the README and lfd_gym.vector: name the mode (the envs pad their traces,
    # PadSensorTrace is no longer needed and changes nothing where old code still has it)
    for wrappers in ([gym.wrappers.RecordEpisodeStatistics], [PadSensorTrace]):
        envs = gym.make_vec("lfd_gym/SitUp-v0", 2, vectorization_mode="sync", wrappers=wrappers)
        _, info = envs.reset(seed=[0, 1])
        assert info["sensor_trace"].shape == (2, 140, 11)
        assert [t.shape for t in unpad_traces(info)] == [(1, 11), (1, 11)]
        envs.close()


def test_async_padded_vec_equals_sync():
    actions = _actions(gym.make("lfd_gym/SitUp-v0").action_space, 5)
    runs = []
    for mode in ("sync", "async"):
        envs = make_padded_vec("lfd_gym/SitUp-v0", 2, vectorization_mode=mode)
        runs.append(_vector_run(envs, actions))
        envs.close()
    for a, b in zip(*runs, strict=True):
        for (o1, r1, t1), (o2, r2, t2) in zip(a, b, strict=True):
            np.testing.assert_array_equal(o1, o2)
            assert r1 == r2
            np.testing.assert_array_equal(t1, t2)


def test_bad_vector_arguments_name_the_argument():
    with pytest.raises(ValueError, match="num_envs"):
        make_padded_vec("lfd_gym/SitUp-v0", 0)
    with pytest.raises(ValueError, match="vectorization_mode"):
        make_padded_vec("lfd_gym/SitUp-v0", 2, vectorization_mode="threads")


def test_every_id_has_the_padded_vector_entry_point_by_name():
    from gymnasium.envs.registration import load_env_creator

    for env_id in ENV_IDS:
        spec = gym.spec(env_id)
        assert isinstance(spec.vector_entry_point, str)  # specs serialise (Minari needs it)
        assert load_env_creator(spec.vector_entry_point) == PaddedVectorEntryPoint(env_id)
        assert spec.to_json()
    with pytest.raises(AttributeError):
        load_env_creator("lfd_gym.vector:Nothing_v0")


def test_module_doctests():
    import doctest

    import lfd_gym.vector
    import lfd_gym.wrappers

    for module in (lfd_gym.vector, lfd_gym.wrappers):
        result = doctest.testmod(module)
        assert result.attempted > 0 and result.failed == 0, module.__name__
