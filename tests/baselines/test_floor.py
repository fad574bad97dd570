"""The oracle floor under the learning-speed tables, and the greedy-evaluation protocol."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from baselines.experiments.floor import (
    Oracle,
    best_oracle,
    exploration_weights,
    simulate_oracle,
    streak_episodes,
)
from baselines.experiments.learning_speed import improvement_over
from baselines.qlearning import QLearning


class _KeyframeStub(gym.Env):
    """Two keyframe decisions of Discrete(3); success iff the keyframes were (1, 1), or (2, 0)
    from an even reset seed. State = decision index x last keyframe."""

    action_space = gym.spaces.Discrete(3)
    observation_space = gym.spaces.Box(-1.0, 1.0, (1,))
    decision_times = (0.0, 0.6)
    n_states = 7

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self._even = seed is not None and seed % 2 == 0
        self._seq = []
        return np.zeros(1, dtype=np.float32), {"state_index": 0, "is_success": False}

    def step(self, action):
        self._seq.append(int(action))
        done = len(self._seq) == 2
        ok = done and (self._seq == [1, 1] or (self._even and self._seq == [2, 0]))
        s = 1 + 3 * (len(self._seq) - 1) + int(action) if not done else 0
        return np.zeros(1, dtype=np.float32), float(ok), done, False, {
            "state_index": min(s, 6), "is_success": ok,
        }  # fmt: skip


def test_streak_formula_matches_the_dynamic_programme_and_a_bernoulli_simulation():
    for p in (0.2, 4 / 9, 0.9):
        uncapped = streak_episodes(p, 3)
        assert streak_episodes(p, 3, 100_000) == pytest.approx(uncapped, rel=1e-9)
    assert streak_episodes(4 / 9, 3) == pytest.approx(18.703125)  # the (1-p^3)/((1-p)p^3)
    rng = np.random.default_rng(0)
    p, n, cap, runs = 4 / 9, 3, 40, 20_000
    episodes = np.empty(runs)
    for r in range(runs):
        streak = played = 0
        while streak < n and played < cap:
            streak = streak + 1 if rng.random() < p else 0
            played += 1
        episodes[r] = played
    se = episodes.std() / np.sqrt(runs)
    assert abs(episodes.mean() - streak_episodes(p, n, cap)) < 4 * se
    assert streak_episodes(p, n, cap) < streak_episodes(p, n)  # the cap lowers the mean
    assert streak_episodes(1.0, 3, 40) == 3.0 and streak_episodes(0.0, 3, 40) == 40.0
    with pytest.raises(ValueError, match="p must"):
        streak_episodes(1.5, 3)
    with pytest.raises(ValueError, match="n_consecutive"):
        streak_episodes(0.5, 0)


def test_exploration_weights_are_epsilon_greedy_over_sequences():
    w = exploration_weights(3, 2, 0.5)
    assert w.shape == (9, 9)
    np.testing.assert_allclose(w.sum(axis=1), 1.0)
    assert w[4, 4] == pytest.approx((2 / 3) ** 2)  # greedy (1, 1) played as is
    assert w[4, 0] == pytest.approx((1 / 6) ** 2)  # both keyframes explored away to (0, 0)


def test_best_oracle_on_a_stub_counts_the_other_winners_of_exploration():
    gym.register("FloorStub-v0", entry_point=_KeyframeStub)
    try:
        oracle = best_oracle("FloorStub-v0", 40)
    finally:
        gym.registry.pop("FloorStub-v0")
    # greedy (1, 1): (2/3)^2; plus exploring into (2, 0) from the even resets: (1/6)^2 / 2
    assert oracle.sequence == (1, 1)
    even = np.mean(np.random.SeedSequence(12345).generate_state(40) % 2 == 0)
    assert oracle.p_exploring == pytest.approx((2 / 3) ** 2 + even * (1 / 6) ** 2)
    assert oracle.p_greedy == 1.0
    assert set(oracle.winners) == {(1, 1), (2, 0)}
    lo, hi = oracle.p_interval("exploring")
    assert lo < oracle.p_exploring < hi


def test_simulated_oracle_runs_agree_with_the_formula():
    env = _KeyframeStub()
    oracle = Oracle((1, 1), 4 / 9, 1.0, 0, ())
    ep = np.array([
        simulate_oracle(env, oracle, seed=s, n_consecutive=3, max_episodes=40) for s in range(3000)
    ])  # fmt: skip
    # seeds are random, so (2, 0) also wins from about half the resets
    p = (2 / 3) ** 2 + 0.5 * (1 / 6) ** 2
    assert abs(ep.mean() - streak_episodes(p, 3, 40)) < 4 * ep.std() / np.sqrt(len(ep))
    greedy = [
        simulate_oracle(env, oracle, seed=s, n_consecutive=3, max_episodes=40, convergence="greedy")
        for s in range(20)
    ]
    assert greedy == [3] * 20  # the greedy keyframes always win: 3 learning episodes


def test_greedy_convergence_keeps_the_learning_episodes_and_changes_only_the_stopping_rule():
    env = _KeyframeStub()
    a = QLearning(7, 3, seed=3).run(env, n_consecutive=3, max_episodes=40)
    b = QLearning(7, 3, seed=3).run(env, n_consecutive=3, max_episodes=40, convergence="greedy")
    k = min(a.episodes, b.episodes)
    np.testing.assert_array_equal(a.returns[:k], b.returns[:k])
    assert len(b.eval_successes) == b.episodes and len(a.eval_successes) == 0
    if b.converged:
        assert b.eval_successes[-3:].all()
    with pytest.raises(ValueError, match="convergence"):
        QLearning(7, 3, seed=0).run(env, n_consecutive=3, max_episodes=5, convergence="eval")


def test_greedy_convergence_is_faster_on_average_on_the_stub():
    env = _KeyframeStub()
    runs = {
        c: [
            QLearning(7, 3, seed=s).run(env, n_consecutive=3, max_episodes=40, convergence=c)
            for s in range(60)
        ]
        for c in ("exploring", "greedy")
    }
    mean = {c: np.mean([r.episodes for r in rs]) for c, rs in runs.items()}
    assert mean["greedy"] < mean["exploring"]


def test_probability_of_improvement_and_mann_whitney():
    base = np.array([20.0, 22, 24, 26, 28])
    p_imp, p_value = improvement_over(base, base - 10)
    assert p_imp == 1.0 and p_value < 0.05
    p_imp, p_value = improvement_over(base, base.copy())
    assert p_imp == pytest.approx(0.5) and p_value > 0.5


def test_streak_distribution_and_the_probability_of_a_low_ten_run_average():
    from baselines.experiments.floor import prob_mean_at_most, streak_pmf

    pmf = streak_pmf(4 / 9, 3, 40)
    assert pmf.sum() == pytest.approx(1.0) and pmf[:3].sum() == 0.0
    assert (np.arange(41) * pmf).sum() == pytest.approx(streak_episodes(4 / 9, 3, 40))
    assert pmf[3] == pytest.approx((4 / 9) ** 3)
    rng = np.random.default_rng(1)
    draws = rng.choice(41, size=(40_000, 10), p=pmf).mean(axis=1)
    exact = prob_mean_at_most(pmf, 10, 14.3)
    assert abs((draws <= 14.3).mean() - exact) < 0.01
    assert prob_mean_at_most(pmf, 10, 40.0) == pytest.approx(1.0)


def test_floor_module_doctests():
    import doctest

    import baselines.experiments.floor as floor

    assert doctest.testmod(floor).failed == 0
