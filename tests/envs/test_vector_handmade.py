"""Vector envs built by hand, the way CleanRL's scripts build them, stack the sensor traces.

``gym.vector.SyncVectorEnv([make_env(id) for _ in range(2)])`` and ``AsyncVectorEnv`` with plain
thunks (``gym.make``, then ``RecordEpisodeStatistics``, ``ClipAction`` for Box actions,
``NormalizeObservation``, ``NormalizeReward``) used to crash as soon as one sub-env reset while
the other stepped (``could not broadcast input array from shape (4,7) into shape (1,7)``: a
reset's trace had 1 row, a step's k). Every env now pads its traces to ``max_trace_samples``
rows (issue 19). The two sub-envs get different episode lengths (``max_episode_steps`` 1 and 3),
so that their autoresets fall on different steps; the valid rows of every sub-env's trace are
compared with a single env run through the same resets.
"""

from __future__ import annotations

from collections.abc import Callable

import gymnasium as gym
import numpy as np
import pytest

import lfd_gym
from lfd_gym.wrappers import unpad_traces, valid_trace

LIMITS = (1, 3)  # max_episode_steps of sub-env 0 and 1: their autoresets do not coincide
SEEDS = (0, 1)
N_STEPS = 8  # vector steps: each sub-env autoresets at least twice


def make_env(env_id: str, max_episode_steps: int) -> gym.Env:
    """CleanRL's ``make_env`` body (ppo_continuous_action.py) for one lfd-gym id."""
    env = gym.make(env_id, max_episode_steps=max_episode_steps)
    env = gym.wrappers.RecordEpisodeStatistics(env)
    if isinstance(env.action_space, gym.spaces.Box):
        env = gym.wrappers.ClipAction(env)
    env = gym.wrappers.NormalizeObservation(env)
    return gym.wrappers.NormalizeReward(env, gamma=0.99)


def thunks(env_id: str) -> list[Callable[[], gym.Env]]:
    return [lambda limit=limit: make_env(env_id, limit) for limit in LIMITS]


def vector_run(envs: gym.vector.VectorEnv, actions: np.ndarray) -> tuple[list, np.ndarray]:
    """Per sub-env, the valid trace of the reset and of every step; the autoreset steps."""
    _, info = envs.reset(seed=list(SEEDS))
    k, n = envs.get_attr("max_trace_samples")[0], len(envs.get_attr("sensor_names")[0])
    traces = [[t] for t in unpad_traces(info)]
    lengths, episodes = [info["sensor_trace_len"]], 0
    for a in actions:
        _, _, terminated, truncated, info = envs.step(a)
        assert info["sensor_trace"].shape == (len(SEEDS), k, n)
        assert info["sensor_trace_len"].shape == (len(SEEDS),)
        for i, t in enumerate(unpad_traces(info)):
            traces[i].append(t)
            assert (info["sensor_trace"][i, len(t) :] == 0.0).all()
        lengths.append(info["sensor_trace_len"])
        episodes += int(info.get("_episode", np.zeros(len(SEEDS), bool)).sum())
    assert episodes >= 2 * len(SEEDS)  # RecordEpisodeStatistics saw the episodes end
    return traces, np.array(lengths)


def single_run(env_id: str, limit: int, seed: int, actions: list) -> list[np.ndarray]:
    """One plain env through Gymnasium's next-step autoreset: the step after an episode's end
    is an unseeded reset."""
    env = gym.make(env_id, max_episode_steps=limit)
    space = env.action_space
    if isinstance(space, gym.spaces.Box):  # ClipAction's clip (its own space is unbounded)
        actions = [np.clip(a, space.low, space.high) for a in actions]
    _, info = env.reset(seed=seed)
    out, done = [valid_trace(info)], False
    for a in actions:
        if done:
            _, info = env.reset()
            done = False
        else:
            *_, terminated, truncated, info = env.step(a)
            done = terminated or truncated
        out.append(valid_trace(info))
    env.close()
    return out


@pytest.mark.parametrize("env_id", lfd_gym.ENV_IDS)
def test_cleanrl_style_sync_and_async_vector_envs_stack_the_traces(env_id):
    sync = gym.vector.SyncVectorEnv(thunks(env_id))
    sync.action_space.seed(3)
    actions = [sync.action_space.sample() for _ in range(N_STEPS)]
    try:
        traces, lengths = vector_run(sync, actions)
    finally:
        sync.close()
    # autoresets happened, on different steps for the two sub-envs (a one-row reset trace
    # stacked beside a step's rows)
    resets = lengths[1:] == 1
    assert (resets.sum(axis=0) >= 2).all()
    assert (resets[:, 0] != resets[:, 1]).any()
    for i, (limit, seed) in enumerate(zip(LIMITS, SEEDS, strict=True)):
        want = single_run(env_id, limit, seed, [a[i] for a in actions])
        assert [t.shape for t in traces[i]] == [t.shape for t in want]
        assert all(np.array_equal(a, b) for a, b in zip(traces[i], want, strict=True))

    asynchronous = gym.vector.AsyncVectorEnv(thunks(env_id))
    try:
        got, got_lengths = vector_run(asynchronous, actions)
    finally:
        asynchronous.close()
    assert all(not p.is_alive() for p in asynchronous.processes)  # no leftover processes
    assert np.array_equal(got_lengths, lengths)
    for a, b in zip(got, traces, strict=True):
        assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))
