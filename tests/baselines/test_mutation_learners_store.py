"""Mutation-gap tests of Q-learning's greedy evaluation, the store's claims and the MDE's power.

Stub environments with hand-computable Q updates, a store in ``tmp_path`` with a controlled
clock, and the MDE at a power target below the test's own rejection rate. See
benchmarks/mutation_verdicts_rsst_learners_store.py.
"""

from __future__ import annotations

import types
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

from baselines.bench import store as store_module
from baselines.bench.power import mde
from baselines.bench.store import Store
from baselines.qlearning import QLearning


class _Chain(gym.Env):
    """``length`` steps from state 0; reward 1 for action 1, 0 for action 0; success iff every
    action was 1. Records the actions it was given."""

    def __init__(self, length: int) -> None:
        self.observation_space = gym.spaces.Discrete(1)
        self.action_space = gym.spaces.Discrete(2)
        self.length = length
        self.actions: list[Any] = []
        self._t = 0
        self._ok = True

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple:
        super().reset(seed=seed)
        self._t, self._ok = 0, True
        return 0, {"state_index": 0}

    def step(self, action: Any) -> tuple:
        self.actions.append(action)
        good = isinstance(action, int) and action == 1
        self._ok = self._ok and good
        self._t += 1
        done = self._t >= self.length
        info = {"state_index": 0, "is_success": bool(done and self._ok)}
        return 0, 1.0 if good else 0.0, done, False, info


def test_greedy_episode_takes_the_greedy_action_and_does_not_learn() -> None:
    """``episode(learn=False)``: every action is the table's argmax (epsilon 0), an int, and
    the table is unchanged: Q(0, 1) = 1 > Q(0, 0) = 0 gives 20 actions 1, return 20, success."""
    env = _Chain(20)
    learner = QLearning(1, 2, seed=3)
    learner.q[0] = [0.0, 1.0]
    total, ok = learner.episode(env, seed=5, learn=False)
    assert env.actions == [1] * 20
    assert all(type(a) is int for a in env.actions)
    assert total == 20.0 and ok is True
    np.testing.assert_array_equal(learner.q, [[0.0, 1.0]])


def test_greedy_convergence_evaluations_do_not_update_the_table() -> None:
    """``run(convergence="greedy")``: one learning episode of one step (reward 1 for either
    action below) updates one entry to alpha * 1 = 0.25 (Eq. (1), terminal, from 0); the greedy
    evaluation after it takes that action again and learns nothing, so the table holds exactly
    one 0.25 (an evaluation that learned would make it 0.4375, or add a second 0.25)."""

    class _OneStep(_Chain):
        def step(self, action: Any) -> tuple:
            self.actions.append(action)
            return 0, 1.0, True, False, {"state_index": 0, "is_success": True}

    env = _OneStep(1)
    learner = QLearning(1, 2, seed=11)
    result = learner.run(env, n_consecutive=1, max_episodes=1, convergence="greedy")
    assert result.episodes == 1 and result.converged
    np.testing.assert_array_equal(result.eval_successes, [True])
    assert sorted(result.q.ravel().tolist()) == [0.0, 0.25]
    assert len(env.actions) == 2 and env.actions[0] == env.actions[1]  # greedy repeats it


def test_mde_is_zero_below_the_tests_own_rejection_rate() -> None:
    """A power target of 0.02 is below the rejection rate at delta = 0 (about alpha = 0.05,
    ``P(|D0| > c)`` with c the 95 % quantile of ``|D0|``, counting both tails): the smallest
    delta reaching it is 0, so the bisection closes on 0 (to below 1e-12)."""
    r = np.random.default_rng(1).standard_normal(60)
    assert mde(r, 5, power=0.02) == pytest.approx(0.0, abs=1e-12)
    assert mde(r, 5, power=0.02, statistic="mean") == pytest.approx(0.0, abs=1e-12)


def _cell(key: str, status: str) -> dict[str, Any]:
    return {
        "experiment": "exp", "key": key, "status": status, "task": "t", "shaping": "none",
        "mode": "m", "learner": "qlearning", "seed": 0, "config": {},
    }  # fmt: skip


def test_claim_cell_done_and_written_cells_are_finished(tmp_path: Any) -> None:
    """A done (or skipped) cell is ``finished`` even when its attempts match the caller's; a
    failed cell written once (attempts 1) is ``finished`` for a caller who saw it absent (the
    default ``attempts=0``) and claimable for one who saw its attempts 1."""
    with Store(tmp_path / "s.sqlite") as st:
        st.write(_cell("d", "done"))
        st.write(_cell("s", "skipped"))
        st.write(_cell("f", "failed"))
        assert st.attempts("exp") == {"d": ("done", 1), "s": ("skipped", 1), "f": ("failed", 1)}
        assert st.claim_cell("exp", "d", attempts=1) == "finished"
        assert st.claim_cell("exp", "s", attempts=1) == "finished"
        assert st.claim_cell("exp", "f") == "finished"
        assert st.claim_cell("exp", "f", attempts=1) == "claimed"
        assert st.claim_cell("exp", "new") == "claimed"


def test_claim_judges_staleness_at_the_claims_own_time(
    tmp_path: Any, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A claim decides whether another owner's heartbeat is stale at the time it read when it
    started (``now``), not at a later reading of the clock: at now = 1050 a heartbeat of 1000
    is 50 s old, fresh for ``stale_after=100``, so the cell is ``busy`` although the clock
    reads 10**6 (stale) at any later call."""
    readings: list[float] = []

    def clock() -> float:
        t = readings.pop(0) if readings else 1e6
        return t

    monkeypatch.setattr(store_module, "time", types.SimpleNamespace(time=clock))
    path = tmp_path / "s.sqlite"
    with Store(path, owner="elsewhere:1:aaaa") as a, Store(path, owner="another:2:bbbb") as b:
        readings[:] = [1000.0]
        assert a.claim_cell("exp", "k", stale_after=100.0) == "claimed"
        assert a.claims("exp") == {"k": ("elsewhere:1:aaaa", 1000.0)}
        readings[:] = [1050.0]
        assert b.claim_cell("exp", "k", stale_after=100.0) == "busy"
        readings[:] = [1100.0]  # 100 s old: stale, taken over
        assert b.claim_cell("exp", "k", stale_after=100.0) == "taken"
        assert b.claims("exp") == {"k": ("another:2:bbbb", 1100.0)}
