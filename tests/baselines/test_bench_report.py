"""The report's vectorised bootstrap agrees with rliable's."""

from __future__ import annotations

import numpy as np
import pytest

from baselines.bench.report import _rliable, iqm_ci, poi_ci


def test_iqm_ci_matches_rliable():
    library, metrics = _rliable()
    x = np.random.default_rng(1).beta(2, 3, size=40)
    ours = iqm_ci(x, reps=4000, seed=0)
    np.random.seed(0)  # noqa: NPY002 - rliable resamples with NumPy's global generator
    point, ci = library.get_interval_estimates(
        {"x": x[:, None]}, lambda s: np.array([metrics.aggregate_iqm(s)]), reps=4000
    )
    assert ours[0] == pytest.approx(point["x"][0])
    assert ours[1] == pytest.approx(ci["x"][0, 0], abs=0.02)
    assert ours[2] == pytest.approx(ci["x"][1, 0], abs=0.02)
    assert ours[1] < ours[0] < ours[2]


def test_poi_ci_matches_rliable():
    library, metrics = _rliable()
    rng = np.random.default_rng(2)
    x = rng.integers(0, 5, size=30) / 4.0  # ties, as success rates have
    y = rng.integers(0, 4, size=25) / 4.0
    ours = poi_ci(x, y, reps=3000, seed=0)
    np.random.seed(0)  # noqa: NPY002 - rliable resamples with NumPy's global generator
    point, ci = library.get_interval_estimates(
        {"p": [x[:, None], y[:, None]]},
        lambda a, b: np.array([metrics.probability_of_improvement(a, b)]),
        reps=3000,
    )
    assert ours[0] == pytest.approx(point["p"][0])
    # by hand: P(X > Y) + P(X = Y) / 2 over all pairs
    gt = (x[:, None] > y[None, :]).mean() + 0.5 * (x[:, None] == y[None, :]).mean()
    assert ours[0] == pytest.approx(gt)
    assert ours[1] == pytest.approx(ci["p"][0, 0], abs=0.03)
    assert ours[2] == pytest.approx(ci["p"][1, 0], abs=0.03)


def test_identical_scores_have_no_improvement():
    x = np.full(10, 0.5)
    assert poi_ci(x, x, reps=100) == (0.5, 0.5, 0.5)
    assert iqm_ci(x, reps=100) == (0.5, 0.5, 0.5)
