"""Tests of baselines.dmp: Eqs. (1)-(4) of the apple paper, imitation, rollouts, linear map."""

from __future__ import annotations

import numpy as np
import pytest

from baselines.dmp import (
    ALPHA_S,
    DMP,
    dmp_imitate,
    dmp_linear_map,
    dmp_rollout,
    gaussian_basis,
    minimum_jerk_reach,
    phase,
    resample_demo,
)

T = 46.0  # s, the paper's trajectory duration
N = 24  # via points, the paper


@pytest.fixture
def demo() -> np.ndarray:
    """A 3-D rest-to-rest reach in mm (robot-base coordinates), 24 samples."""
    return minimum_jerk_reach([600.0, -300.0, 400.0], [1000.0, 100.0, 900.0], N, arc=[0, 80, 120])


def test_reproduces_demonstration_within_one_percent_of_range(demo):
    # Bound: 10 Gaussians, least squares, 24 samples: max error < 1% of each axis' range
    # (measured 0.2-0.45%); RMS error < 0.25%.
    dmp = DMP(3, duration=T, n_steps=N).imitate(demo)
    Y, _, _ = dmp.rollout()
    span = np.ptp(demo, axis=0)
    assert np.all(np.abs(Y - demo).max(axis=0) < 0.01 * span)
    assert np.all(np.sqrt(((Y - demo) ** 2).mean(axis=0)) < 0.0025 * span)
    np.testing.assert_array_equal(Y[0], demo[0])


def test_least_squares_fits_better_than_lwr(demo):
    errors = {}
    for regression in ("least_squares", "lwr"):
        Y, _, _ = DMP(3, duration=T, n_steps=N).imitate(demo, regression=regression).rollout()
        errors[regression] = np.abs(Y - demo).max()
    assert errors["least_squares"] < errors["lwr"] < 0.1 * np.ptp(demo, axis=0).min()


def test_converges_to_moved_goal(demo):
    dmp = DMP(3, duration=T, n_steps=N).imitate(demo)
    shift = np.array([50.0, -40.0, 30.0])
    dmp.configure(goal=dmp.goal + shift)
    # Integrate to 4 T (τ stays 1/T): f ∝ s vanishes and the critically damped spring settles.
    Y, Yd, _ = dmp.rollout(duration=4 * T, n_steps=4 * (N - 1) + 1)
    assert np.abs(Y[-1] - dmp.goal).max() < 1e-3
    assert np.abs(Yd[-1]).max() < 1e-4
    # Already at t = T the goal is reached to within 0.1% of the reach (~700 mm).
    assert np.linalg.norm(Y[N - 1] - dmp.goal) < 0.7


def test_zero_weights_give_a_critically_damped_approach_without_overshoot():
    Y, Yd, _ = dmp_rollout(
        np.zeros((2, 10)), [0.0, 1.0], [1.0, -1.0], duration=1.0, n_steps=200, tau=1.0 / 0.25
    )
    progress = (Y - Y[0]) / (np.array([1.0, -1.0]) - Y[0])
    assert np.all(np.diff(progress, axis=0) >= -1e-12)
    assert np.all(progress <= 1.0 + 1e-12)
    np.testing.assert_allclose(Y[-1], [1.0, -1.0], atol=1e-6)


def test_batched_rollout_equals_loop_of_single_rollouts(demo):
    dmp = DMP(3, duration=T, n_steps=N).imitate(demo)
    W = dmp.weights + np.random.default_rng(0).normal(0.0, 20.0, (7, 3, 10))
    Yb, Ydb, Yddb = dmp.rollout(W)
    assert Yb.shape == (7, N, 3)
    for k in range(7):
        Y, Yd, Ydd = dmp.rollout(W[k])
        np.testing.assert_allclose(Yb[k], Y, rtol=1e-13, atol=0)
        np.testing.assert_allclose(Ydb[k], Yd, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(Yddb[k], Ydd, rtol=1e-12, atol=1e-12)


def test_linear_map_equals_integration(demo):
    dmp = DMP(3, duration=T, n_steps=N).imitate(demo).configure(goal=demo[-1] + 10.0)
    W = dmp.weights + np.random.default_rng(1).normal(0.0, 20.0, (5, 3, 10))
    Y, _, Ydd = dmp.rollout(W)
    Yl, Yddl = dmp.linear_map()(W)
    assert np.abs(Yl - Y).max() < 1e-12 * np.abs(Y).max()
    assert np.abs(Yddl - Ydd).max() < 1e-12 * np.abs(Ydd).max()


def test_accelerations_follow_eq_1(demo):
    # p̈ = τ² (α_v (β_v (g − p) − ṗ / τ) + f(s)) at every sample.
    dmp = DMP(3, duration=T, n_steps=N).imitate(demo)
    Y, Yd, Ydd = dmp.rollout()
    _, phi = dmp.features()
    tau = 1.0 / T
    expected = tau**2 * (25.0 * (6.25 * (dmp.goal - Y) - Yd / tau) + phi @ dmp.weights.T)
    np.testing.assert_allclose(Ydd, expected, rtol=1e-10, atol=1e-12)


def test_time_scale_invariance(demo):
    # With τ = 1/T the weights and the positions do not depend on the duration.
    w1, _, _ = dmp_imitate(demo, duration=1.0)
    w46, _, _ = dmp_imitate(demo, duration=T)
    np.testing.assert_allclose(w46, w1, rtol=1e-9)
    Y1, _, _ = dmp_rollout(w1, demo[0], demo[-1], duration=1.0, n_steps=N)
    Y46, _, _ = dmp_rollout(w1, demo[0], demo[-1], duration=T, n_steps=N)
    np.testing.assert_allclose(Y46, Y1, rtol=1e-12)


def test_phase_and_basis():
    s = phase(np.array([0.0, T]), 1.0 / T)
    np.testing.assert_allclose(s, [1.0, np.exp(-ALPHA_S)])
    centers, widths = gaussian_basis(10)
    np.testing.assert_allclose(centers[[0, -1]], [1.0, np.exp(-ALPHA_S)])
    assert np.all(np.diff(centers) < 0) and np.all(widths > 0)


def test_two_sample_demonstration_is_accepted():
    w, y0, g = dmp_imitate(np.array([[0.0], [1.0]]), duration=1.0)
    assert w.shape == (1, 10) and np.all(np.isfinite(w)) and g[0] == 1.0 and y0[0] == 0.0


def test_resample_demo_recovers_a_seventh_degree_polynomial():
    t = np.linspace(0.0, 2.0, 137)
    coef = np.random.default_rng(3).normal(size=(8, 2))
    Y = np.polynomial.polynomial.polyval(t, coef).T
    noisy = Y + np.random.default_rng(4).normal(0.0, 1e-9, Y.shape)
    out = resample_demo(t, noisy, n_steps=24)
    expected = np.polynomial.polynomial.polyval(np.linspace(0.0, 2.0, 24), coef).T
    np.testing.assert_allclose(out, expected, atol=1e-6)


@pytest.mark.parametrize(
    ("Y", "match"),
    [
        (np.zeros((1, 3)), "Y must have at least 2 samples"),
        (np.array([[0.0, 1.0], [np.nan, 2.0], [1.0, 3.0]]), "Y must be finite"),
        (np.zeros((4, 2, 2)), r"Y must have shape \(n_steps, n_dims\)"),
    ],
)
def test_imitate_rejects_bad_demonstrations(Y, match):
    with pytest.raises(ValueError, match=match):
        dmp_imitate(Y, duration=1.0)


def test_bad_arguments_name_themselves(demo):
    with pytest.raises(ValueError, match=r"Y must have shape \(n_steps, 2\)"):
        DMP(2, duration=T, n_steps=N).imitate(demo)
    with pytest.raises(ValueError, match=r"goal must have shape \(n_dims,\) = \(3,\)"):
        dmp_rollout(np.zeros((3, 10)), demo[0], demo[-1, :2], duration=T, n_steps=N)
    with pytest.raises(ValueError, match="duration must be a positive"):
        dmp_imitate(demo, duration=0.0)
    with pytest.raises(ValueError, match="regression must be one of"):
        dmp_imitate(demo, duration=T, regression="gp")
    with pytest.raises(ValueError, match="n_steps must be at least 2"):
        dmp_linear_map(demo[0], demo[-1], duration=T, n_steps=1)
