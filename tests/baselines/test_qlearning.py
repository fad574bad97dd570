"""Tabular Q-learning (Eq. (1) of the phase transfer sequence paper) and its run protocol."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from baselines.qlearning import QLearning, epsilon_greedy, q_update


class _Chain(gym.Env):
    """Two decisions; only actions (1, 1) succeed (like the sit-up keyframes)."""

    observation_space = gym.spaces.Discrete(9)
    action_space = gym.spaces.Discrete(3)
    n_states = 9

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self._t, self._s = 0, 0
        return 0, {"state_index": 0}

    def step(self, action):
        self._t += 1
        if self._t == 1:
            self._first, self._s = int(action), 1 + int(action)
        else:
            self._s = 4 + int(action)
        done = self._t == 2
        success = done and self._first == 1 and int(action) == 1
        reward = (1.0 if success else -1.0) if done else 0.0
        return self._s, reward, done, False, {"state_index": self._s, "is_success": success}


def test_q_update_is_eq1():
    q = np.zeros((3, 2))
    q[2] = [0.5, 2.0]
    q_update(q, 0, 1, 1.0, 2, False, alpha=0.25, gamma=0.9)
    assert q[0, 1] == pytest.approx(0.25 * (1.0 + 0.9 * 2.0))
    q_update(q, 0, 1, -1.0, 2, True, alpha=0.25, gamma=0.9)  # terminal: no bootstrap
    assert q[0, 1] == pytest.approx(0.75 * 0.7 + 0.25 * -1.0)


def test_epsilon_greedy_breaks_ties_at_random_and_exploits():
    rng = np.random.default_rng(0)
    picks = {epsilon_greedy(np.zeros(3), 0.0, rng) for _ in range(200)}
    assert picks == {0, 1, 2}
    assert {epsilon_greedy(np.array([0.0, 1.0, 0.0]), 0.0, rng) for _ in range(50)} == {1}


def test_learns_the_chain_and_stops_after_three_successes():
    env = _Chain()
    episodes = []
    for seed in range(10):
        result = QLearning(9, 3, seed=seed).run(env, n_consecutive=3, max_episodes=200)
        assert result.converged and result.successes[-3:].all()
        assert result.returns[-1] == 1.0
        episodes.append(result.episodes)
    assert np.mean(episodes) < 60


def test_same_seed_same_run():
    a = QLearning(9, 3, seed=4).run(_Chain(), n_consecutive=3, max_episodes=50)
    b = QLearning(9, 3, seed=4).run(_Chain(), n_consecutive=3, max_episodes=50)
    np.testing.assert_array_equal(a.returns, b.returns)
    np.testing.assert_array_equal(a.q, b.q)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [({"alpha": 0.0}, "alpha"), ({"epsilon": 1.5}, "epsilon"), ({"gamma": float("nan")}, "gamma")],
)
def test_bad_hyperparameters(kwargs, name):
    with pytest.raises(ValueError, match=name):
        QLearning(9, 3, seed=0, **kwargs)
    with pytest.raises(ValueError, match="n_states"):
        QLearning(0, 3, seed=0)


def test_out_of_range_state_index_is_an_error():
    with pytest.raises(ValueError, match="state_index"):
        QLearning(2, 3, seed=0).run(_Chain(), n_consecutive=1, max_episodes=5)
