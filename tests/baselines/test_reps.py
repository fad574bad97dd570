"""Episodic REPS: the KL bound, the dual's gradient, improvement on a quadratic bandit, errors."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import approx_fprime

from baselines.reps import REPS, reps_dual, reps_weights


def kl_to_uniform(p: np.ndarray) -> float:
    nz = p > 0
    return float(p[nz] @ np.log(len(p) * p[nz]))


@pytest.mark.parametrize("epsilon", [0.1, 0.5, 1.0, 2.0])
@pytest.mark.parametrize("seed", range(3))
def test_weights_meet_the_kl_bound(epsilon, seed):
    rng = np.random.default_rng(seed)
    returns = rng.normal(0.0, 1.0, 100) * 10.0 ** rng.uniform(-3, 3)  # any scale
    p, eta = reps_weights(returns, epsilon)
    assert p.sum() == pytest.approx(1.0)
    assert kl_to_uniform(p) == pytest.approx(epsilon, abs=1e-3)
    assert np.isfinite(eta) and eta > 0
    # better returns get more weight
    order = np.argsort(returns)
    assert (np.diff(p[order]) >= 0).all()


def test_dual_gradient_is_analytic_and_right():
    rng = np.random.default_rng(0)
    r = rng.normal(size=30)
    r -= r.max()
    for eta in (0.05, 0.3, 2.0):
        g, dg = reps_dual(eta, r, 0.5)
        num = approx_fprime([eta], lambda x: reps_dual(x[0], r, 0.5)[0], 1e-7)[0]
        assert dg == pytest.approx(num, rel=1e-4)


def test_equal_returns_and_an_unreachable_bound():
    p, eta = reps_weights(np.full(10, 3.0), 0.5)
    np.testing.assert_allclose(p, 0.1)
    assert eta == np.inf
    # log(4 / 1) = 1.386 < 5: the bound cannot be met; nearly all weight on the best sample
    p, _ = reps_weights([0.0, 1.0, 2.0, 3.0], 5.0)
    assert p[3] > 0.99


def test_update_improves_the_expected_return_on_a_quadratic_bandit():
    rng = np.random.default_rng(0)
    target = np.array([1.0, -2.0, 0.5])

    def expected_return(mean, cov):  # E[-||theta - target||^2] under N(mean, cov)
        return -float(((mean - target) ** 2).sum() + np.trace(cov))

    mean, cov = np.zeros(3), np.eye(3)
    reps = REPS(epsilon=0.5)
    values = [expected_return(mean, cov)]
    for _ in range(10):
        params = rng.multivariate_normal(mean, cov, size=50)
        returns = -((params - target) ** 2).sum(axis=1)
        mean, cov = reps.update(params, returns)
        assert reps.kl_ == pytest.approx(0.5, abs=1e-3)
        values.append(expected_return(mean, cov))
    assert values[-1] > -0.2 and values[0] < -6.0
    assert (np.diff(values) > 0).sum() >= 8


def test_update_is_the_weighted_maximum_likelihood_gaussian():
    rng = np.random.default_rng(1)
    params = rng.normal(size=(40, 2))
    returns = rng.normal(size=40)
    reps = REPS(0.5)
    mean, cov = reps.update(params, returns)
    p = reps.weights(returns)
    np.testing.assert_allclose(mean, np.average(params, axis=0, weights=p))
    np.testing.assert_allclose(cov, np.cov(params.T, aweights=p, bias=True))


@pytest.mark.parametrize("epsilon", [0.0, -0.5, float("nan"), float("inf"), "x"])
def test_non_positive_epsilon_is_rejected(epsilon):
    with pytest.raises(ValueError, match="epsilon"):
        REPS(epsilon=epsilon)
    with pytest.raises(ValueError, match="epsilon"):
        reps_weights([0.0, 1.0], epsilon)


def test_bad_returns_and_params():
    reps = REPS()
    with pytest.raises(ValueError, match="returns"):
        reps.weights([1.0])
    with pytest.raises(ValueError, match="returns"):
        reps.weights([1.0, np.nan])
    with pytest.raises(ValueError, match="params"):
        reps.update(np.zeros((3, 2)), [0.0, 1.0])
