"""Oracles that the hand-made mutation round of issue 34 showed missing (results/mutation/).

Each test's expected value is computed by hand (or from first principles) in the test, never
by the constant or helper it checks: an IQM and its bootstrap on a four-value sample, the
store's import of skipped rows, and one Q-learning update of Eq. (1) of the phase transfer
sequence paper with its constants written out.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pandas as pd
import pytest

from baselines.bench.report import _iqm_from_counts, iqm_ci, summarise
from baselines.bench.store import Store
from baselines.qlearning import QLearning, q_update


# ---- the report's IQM and its bootstrap (baselines/bench/report.py) ---------------------------
@pytest.mark.parametrize(
    ("sample", "expected"),
    [
        # n = 8: int(0.25 * 8) = 2 cut from each end; sorted 0 1 2 3 5 7 10 100 -> (2+3+5+7)/4
        ([10.0, 0.0, 7.0, 1.0, 3.0, 100.0, 2.0, 5.0], 4.25),
        # n = 5: one cut from each end; sorted 1 2 4 8 16 -> (2+4+8)/3
        ([16.0, 1.0, 8.0, 2.0, 4.0], 14.0 / 3.0),
        # n = 4: one cut from each end -> (2+3)/2
        ([3.0, 9.0, 2.0, -1.0], 2.5),
        # n = 3 and 2: int(0.75) = int(0.5) = 0 cut, the plain mean
        ([1.0, 2.0, 6.0], 3.0),
        ([0.2, 0.6], 0.4),
        ([0.7], 0.7),
    ],
)
def test_iqm_point_estimate_by_hand(sample, expected):
    point, lo, hi = iqm_ci(np.array(sample), reps=200, seed=0)
    assert point == pytest.approx(expected, abs=1e-12)
    assert np.isfinite(lo) and np.isfinite(hi)
    assert min(sample) <= lo <= hi <= max(sample)


def test_iqm_of_each_bootstrap_resample_by_hand():
    # four resamples of a sample of four over the values 0, 1, 2, 3 (counts per value):
    values = np.array([0.0, 1.0, 2.0, 3.0])
    counts = np.array(
        [
            [4, 0, 0, 0],  # 0 0 0 0 -> middle two 0 0 -> 0
            [1, 1, 1, 1],  # 0 1 2 3 -> 1 2 -> 1.5
            [0, 2, 2, 0],  # 1 1 2 2 -> 1 2 -> 1.5
            [1, 0, 0, 3],  # 0 3 3 3 -> 3 3 -> 3
            [0, 0, 1, 3],  # 2 3 3 3 -> 3 3 -> 3
        ]
    )
    np.testing.assert_allclose(_iqm_from_counts(values, counts, 4), [0.0, 1.5, 1.5, 3.0, 3.0])
    # n = 5 (one cut from each end, three kept): 0 0 1 2 3 -> 0 1 2 -> 1; 1 1 1 3 3 -> 1 1 3
    counts5 = np.array([[2, 1, 1, 1], [0, 3, 0, 2]])
    np.testing.assert_allclose(_iqm_from_counts(values, counts5, 5), [1.0, 5.0 / 3.0])
    # one value: nothing cut, the value itself
    np.testing.assert_allclose(_iqm_from_counts(np.array([0.4]), np.array([[1], [1]]), 1), 0.4)


def test_iqm_ci_is_the_percentiles_of_the_hand_computed_resamples():
    values = np.array([0.0, 1.0, 2.0, 3.0])
    # 40 resamples: 10 each of IQM 0, 1.5, 1.5 (another draw), 3
    counts = np.array([[4, 0, 0, 0]] * 10 + [[1, 1, 1, 1]] * 10 + [[0, 2, 2, 0]] * 10
                      + [[1, 0, 0, 3]] * 10)  # fmt: skip
    iqms = np.repeat([0.0, 1.5, 1.5, 3.0], 10)
    x = np.array([0.0, 1.0, 2.0, 3.0])
    point, lo, hi = iqm_ci(x, reps=40, boot=(values, counts))
    assert point == 1.5
    assert (lo, hi) == (np.percentile(iqms, 2.5), np.percentile(iqms, 97.5))
    assert lo == 0.0 and hi == 3.0


def test_a_one_seed_group_has_the_degenerate_interval_of_its_score():
    """Decided: a group of one seed reports its score as the IQM and as both ends of the CI
    (every bootstrap resample of one value is that value), never NaN; the table's ``seeds``
    column says that the interval is no interval."""
    assert iqm_ci(np.array([0.35]), reps=500, seed=3) == (0.35, 0.35, 0.35)
    runs = pd.DataFrame(
        {
            "task": "t",
            "learner": "random",
            "condition": ["none"] * 4 + ["pts-lcs/paper"],
            "seed": [0, 1, 2, 3, 0],
            "success_rate": [0.0, 0.5, 1.0, 0.5, 0.25],
            "score": [0.0, 0.5, 1.0, 0.5, 0.25],
            "return": [0.0, 1.0, 2.0, 1.0, 0.5],
            "auc": [0.0, 0.5, 1.0, 0.5, 0.25],
            "steps_to_first_success": np.nan,
            "train_episodes": np.nan,
            "wall_time_s": 1.0,
            "score_random": np.nan,
            "score_teacher": np.nan,
        }
    )
    table = summarise(runs, reps=300).set_index("shaping")
    one = table.loc["pts-lcs/paper"]
    assert one.seeds == 1
    assert (one.iqm, one.iqm_low, one.iqm_high) == (0.25, 0.25, 0.25)
    four = table.loc["none"]
    assert four.seeds == 4 and four.iqm == pytest.approx(0.5)  # 0 .5 .5 1 -> .5 .5
    cols = ["iqm", "iqm_low", "iqm_high"]
    assert np.isfinite(table[cols].to_numpy(dtype=float)).all()
    assert (table.iqm_low <= table.iqm).all() and (table.iqm <= table.iqm_high).all()


# ---- the store's import (baselines/bench/store.py) --------------------------------------------
def _row(key: str, status: str) -> dict:
    return {"experiment": "e", "key": key, "status": status, "task": "t", "shaping": "none",
            "mode": "paper", "learner": "random", "seed": 0, "config": {"k": key},
            "metrics": {"success_rate": 1.0},
            "reason": "n/a" if status == "skipped" else None}  # fmt: skip


def test_import_rows_writes_done_and_skipped_once_and_never_failed(tmp_path):
    rows = [_row("d", "done"), _row("s", "skipped"), _row("f", "failed")]
    with Store(tmp_path / "a.sqlite") as store:
        assert store.import_rows(rows) == 2  # done and skipped; the failed cell runs again
        assert store.attempts("e") == {"d": ("done", 1), "s": ("skipped", 1)}
        assert store.import_rows(rows) == 0  # both held finished: nothing re-imported
        assert store.attempts("e") == {"d": ("done", 1), "s": ("skipped", 1)}
        assert store.import_rows([_row("s", "skipped")]) == 0
        assert store.import_rows(rows, keys={"f"}) == 0
        assert store.attempts("e")["s"] == ("skipped", 1)


# ---- Q-learning, Eq. (1) of the phase transfer sequence paper (baselines/qlearning.py) --------
def test_q_update_by_hand():
    # Q(s,a) <- (1 - alpha) Q(s,a) + alpha (r + lambda max Q(s^, .)), alpha 0.25, lambda 0.9
    q = np.array([[2.0, 0.0], [4.0, -1.0]])
    q_update(q, 0, 0, 1.0, 1, False, 0.25, 0.9)
    assert q[0, 0] == pytest.approx(0.75 * 2.0 + 0.25 * (1.0 + 0.9 * 4.0))  # 2.65
    q_update(q, 1, 1, 2.0, 0, True, 0.25, 0.9)  # terminal: no bootstrap
    assert q[1, 1] == pytest.approx(0.75 * -1.0 + 0.25 * 2.0)  # -0.25
    assert (q[0, 1], q[1, 0]) == (0.0, 4.0)  # the other entries untouched


class _Chain(gym.Env):
    """Two states: from 0, every action goes to 1 with reward 1; from 1, to the end with 2."""

    observation_space = gym.spaces.Discrete(2)
    action_space = gym.spaces.Discrete(2)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.s = 0
        return 0, {"state_index": 0}

    def step(self, action):
        if self.s == 0:
            self.s = 1
            return 1, 1.0, False, False, {"state_index": 1}
        return 1, 2.0, True, False, {"state_index": 1, "is_success": True}


def test_the_learner_applies_eq1_with_the_papers_constants():
    """The default learner is the paper's alpha = 0.25, lambda = 0.9 (Section III-A), written
    out here: two episodes of a two-state chain, whatever actions exploration picks."""
    learner = QLearning(2, 2, seed=0)
    env = _Chain()
    q = np.zeros((2, 2))
    for _ in range(2):
        before = learner.q.copy()
        learner.episode(env, seed=0)
        (a0,) = np.flatnonzero(learner.q[0] != before[0])  # the action exploration took
        (a1,) = np.flatnonzero(learner.q[1] != before[1])
        q[0, a0] = 0.75 * q[0, a0] + 0.25 * (1.0 + 0.9 * q[1].max())
        q[1, a1] = 0.75 * q[1, a1] + 0.25 * 2.0
        np.testing.assert_allclose(learner.q, q, rtol=0, atol=1e-12)
