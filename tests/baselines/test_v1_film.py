"""The v1 film's judgement of an episode (``baselines.experiments.v1_film``): a dive is a fall
with the head low, standing still lasts the horizon upright; frames are taken as asked."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import lfd_gym  # noqa: F401
from baselines.experiments.v1_film import _episode
from lfd_gym import exploits


def _policy(name: str, env: gym.Env):
    mode = exploits.modes_of("lfd_gym/WalkJoint-v1")[0]
    p = next(e for e in exploits.EXPLOITS if e.name == name)
    dummy = np.zeros((env.spec.max_episode_steps, *env.action_space.shape), np.float32)
    act = p.make(exploits.Episode(env, mode, 0, dummy, np.random.default_rng(0)))
    t = [0]

    def policy(obs, info):
        a = act(obs, info, t[0])
        t[0] += 1
        return a

    return policy


@pytest.fixture(scope="module")
def env():
    e = gym.make("lfd_gym/WalkJoint-v1", render_mode="rgb_array", width=64, height=64)
    yield e
    e.close()


def test_a_dive_is_filmed_as_a_fall_and_standing_still_as_upright(env):
    dive, frames = _episode(env, _policy("dive", env), 0, {0, 50, 100})
    assert dive["end"] == "fall" and dive["steps"] < 100 and dive["progress"] == 0.0
    assert len(frames) == 3 and frames[0].shape == (64, 64, 3)
    assert np.array_equal(frames[1], frames[2]) or dive["steps"] >= 50  # the last frame stands in
    still, frames = _episode(env, _policy("stand still", env), 0, {0, 100})
    assert still["end"] == "horizon" and still["steps"] == env.spec.max_episode_steps
    assert still["head_lowest_m"] > dive["head_lowest_m"]  # the dive ends with its head lower
    assert abs(still["forward_m"]) < 0.05
    assert not np.array_equal(frames[0], np.zeros_like(frames[0]))  # a rendered picture
