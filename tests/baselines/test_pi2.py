"""Tests of baselines.pi2 (PI², PI^BB, the kinematic simulation stage) and baselines.costs
(MSA / MCA, Eqs. (5)-(6) of the apple paper)."""

from __future__ import annotations

import numpy as np
import pytest

from baselines.costs import cost_scales, cost_terms, mca_cost, msa_cost
from baselines.dmp import DMP, minimum_jerk_reach
from baselines.pi2 import (
    PI2,
    optimise_kinematic,
    pi2_sample,
    pi2_update,
    pi2_update_loop,
    probability_weights,
)

N = 24  # via points, the paper
T = 46.0  # s


@pytest.fixture
def demo() -> np.ndarray:
    return minimum_jerk_reach([600.0, -300.0, 400.0], [1000.0, 100.0, 900.0], N, arc=[0, 80, 120])


@pytest.fixture
def basis() -> tuple[np.ndarray, np.ndarray]:
    return DMP(2, duration=1.0, n_steps=N).features()  # (psi, phi), each (N, 10)


def _tracking_problem(phi: np.ndarray, seed: int = 42):
    """Quadratic per-step cost q(i) = (φ_i · (θ_d − θ*_d))², one column per row d."""
    target = np.random.default_rng(seed).normal(0.0, 50.0, (2, 10))

    def cost_fn(thetas: np.ndarray) -> np.ndarray:  # (K, D, B) -> (K, N, D)
        return (((thetas - target) @ phi.T) ** 2).swapaxes(1, 2)

    def J(theta: np.ndarray) -> float:
        return float(cost_fn(theta[None]).sum())

    return cost_fn, J


# --------------------------------------------------------------------------- probability weights


def test_probability_weights():
    S = np.array([3.0, 1.0, 2.0, 1.0 + 1e-3])
    P = probability_weights(S, h=10.0)
    np.testing.assert_allclose(P.sum(), 1.0)
    assert P.argmax() == 1
    np.testing.assert_allclose(P[1] / P[0], np.exp(10.0))  # best / worst = e^h
    np.testing.assert_allclose(probability_weights(np.full(5, 7.0)), np.full(5, 0.2))
    np.testing.assert_allclose(probability_weights(S, h=0.0), np.full(4, 0.25))


# --------------------------------------------------------------------------- update


@pytest.mark.parametrize("variant", ["pi2", "pibb"])
@pytest.mark.parametrize("per_dim", [False, True])
def test_vectorised_update_equals_plain_loop(basis, variant, per_dim):
    psi, phi = basis
    rng = np.random.default_rng(7)
    eps = pi2_sample(np.zeros((3, 10)), 10, 20.0, rng)
    costs = rng.random((10, N, 3) if per_dim else (10, N))
    fast = pi2_update(eps, costs, phi, psi, variant=variant)
    slow = pi2_update_loop(eps, costs, phi, psi, variant=variant)
    assert np.abs(fast - slow).max() <= 1e-12 * np.abs(slow).max()


def test_pi2_update_projects_noise_on_the_basis(basis):
    # One roll-out, one time step with g = e_0: δθ is ε's component along e_0, time-averaged.
    psi, phi = np.eye(3)[:1], np.eye(3)[:1]
    eps = np.array([[[2.0, -1.0, 5.0]]])
    delta = pi2_update(eps, np.zeros((1, 1)), phi, psi)
    np.testing.assert_allclose(delta, [[2.0, 0.0, 0.0]])


def test_pi2_decreases_a_quadratic_cost_by_over_90_percent(basis):
    psi, phi = basis
    cost_fn, J = _tracking_problem(phi)
    learner = PI2(np.zeros((2, 10)), seed=0, phi=phi, psi=psi, noise_std=5.0)
    learner.run(cost_fn, 100)
    assert J(learner.theta) < 0.1 * J(np.zeros((2, 10)))


def test_pibb_decreases_a_quadratic_cost_by_over_90_percent(basis):
    psi, phi = basis
    cost_fn, J = _tracking_problem(phi)
    learner = PI2(np.zeros((2, 10)), seed=0, noise_std=5.0, variant="pibb")
    curve = learner.run(cost_fn, 100)
    assert J(learner.theta) < 0.1 * J(np.zeros((2, 10)))
    assert curve[-10:].mean() < 0.1 * curve[:10].mean()


def test_learner_equals_plain_loop_for_the_same_seed(basis):
    psi, phi = basis
    cost_fn, _ = _tracking_problem(phi)
    learner = PI2(np.zeros((2, 10)), seed=3, phi=phi, psi=psi, noise_std=5.0)
    rng = np.random.default_rng(3)
    theta = np.zeros((2, 10))
    for _ in range(5):
        learner.step(cost_fn)
        eps = pi2_sample(theta, 10, 5.0, rng)
        theta = theta + pi2_update_loop(eps, cost_fn(theta + eps), phi, psi)
    assert np.abs(learner.theta - theta).max() <= 1e-12 * np.abs(theta).max()


def test_ask_tell_is_step(basis):
    psi, phi = basis
    cost_fn, _ = _tracking_problem(phi)
    a = PI2(np.zeros((2, 10)), seed=11, phi=phi, psi=psi)
    b = PI2(np.zeros((2, 10)), seed=11, phi=phi, psi=psi)
    for _ in range(3):
        a.step(cost_fn)
        b.tell(cost_fn(b.ask()))
    np.testing.assert_array_equal(a.theta, b.theta)
    assert a.iteration == 3
    with pytest.raises(RuntimeError, match="ask"):
        b.tell(cost_fn(np.zeros((10, 2, 10))))


# --------------------------------------------------------------------------- simulation stage


def test_kinematic_vectorised_equals_loop_backend(demo):
    goal = demo[-1] + np.array([6.0, -6.0, 6.0])
    fast = optimise_kinematic(demo, goal, "mca", 3, seed=5, duration=T)
    slow = optimise_kinematic(demo, goal, "mca", 3, seed=5, duration=T, backend="loop")
    # Relative to the weights (~1e5 mm): the loop integrates each roll-out step by step, the
    # vectorised code uses the exact affine map; the ~1e-13 relative rounding difference in the
    # positions is amplified where the goal errors (~1e-3 mm) are normalised by their maxima.
    scale = np.abs(fast.weights_learned).max()
    assert np.abs(fast.weights_learned - slow.weights_learned).max() <= 1e-12 * scale
    np.testing.assert_allclose(fast.cost_curve, slow.cost_curve, rtol=1e-9)


@pytest.mark.parametrize("cost", ["msa", "mca"])
def test_kinematic_run_improves_cost_and_goal(demo, cost):
    goal = demo[-1] + np.array([6.0, -6.0, 6.0])
    res = optimise_kinematic(demo, goal, cost, 300, seed=0, duration=T)
    change = res.percent_change
    assert res.cost_curve.shape == (301,)
    assert res.cost_curve[-1] < 0.7 * res.cost_curve[0]
    assert change["total"] < -30.0 and change["distance_to_goal"] < -90.0
    before, after = res.goal_distance
    assert after < 0.1 * before
    # The reported terms are the curve's end points.
    np.testing.assert_allclose(res.terms_learned["total"].sum(), res.cost_curve[-1])
    again = optimise_kinematic(demo, goal, cost, 300, seed=0, duration=T)
    np.testing.assert_array_equal(again.weights_learned, res.weights_learned)
    other = optimise_kinematic(demo, goal, cost, 300, seed=1, duration=T)
    assert not np.array_equal(other.weights_learned, res.weights_learned)


def test_kinematic_initial_trajectory_is_the_lfd_dmp(demo):
    res = optimise_kinematic(demo, demo[-1], "msa", 1, seed=0, duration=T)
    Y, _, _ = DMP(3, duration=T, n_steps=N).imitate(demo).rollout()
    np.testing.assert_allclose(res.trajectory_initial, Y, rtol=1e-12)


# --------------------------------------------------------------------------- costs


@pytest.fixture
def batch(demo):
    rng = np.random.default_rng(0)
    trajs = demo + rng.normal(0.0, 2.0, (10, N, 3))
    accs = rng.normal(0.0, 1.0, (10, N, 3))
    goal = demo[-1] + 5.0
    return trajs, accs, demo, goal


@pytest.mark.parametrize("kind", ["msa", "mca"])
def test_normalised_terms_lie_in_unit_interval_with_maximum_one(batch, kind):
    trajs, accs, demo, goal = batch
    terms = cost_terms(trajs, demo, goal, kind=kind, accelerations=accs, dt=2.0)
    n = trajs.shape[1]
    # Per-sample normalised quantities (undo the 1/N of the summed terms) are in [0, 1] and
    # reach 1 on every axis.
    for per_sample in (terms.acceleration * n, terms.demo * n, terms.goal[:, -1]):
        assert per_sample.min() >= 0.0 and per_sample.max() <= 1.0 + 1e-15
        np.testing.assert_allclose(per_sample.max(axis=tuple(range(per_sample.ndim - 1))), 1.0)
    for total in terms.sums().values():
        assert total.shape == (10, 3)
    sums = terms.sums()
    for key in ("distance_to_goal", "distance_to_demo", "acceleration"):
        assert np.all((sums[key] >= 0) & (sums[key] <= 1.0 + 1e-15))
    assert np.all(terms.goal[:, :-1] == 0)


def test_msa_equals_eq_5(batch):
    trajs, accs, demo, goal = batch
    a_max = np.abs(accs).max(axis=(0, 1))
    pg_max = np.abs(trajs[:, -1] - goal).max(axis=0)
    pd_max = np.abs(trajs - demo).max(axis=(0, 1))
    eq5 = (
        (accs**2).sum(axis=1) / (N * a_max**2)
        + (trajs[:, -1] - goal) ** 2 / pg_max**2
        + ((trajs - demo) ** 2).sum(axis=1) / (N * pd_max**2)
    )
    np.testing.assert_allclose(msa_cost(trajs, demo, goal, accelerations=accs).sum(axis=1), eq5)


def test_mca_equals_eq_6(batch):
    trajs, accs, demo, goal = batch
    dt = T / (N - 1)
    jerk = np.diff(accs, axis=1) / dt
    da_max = np.abs(jerk).max(axis=(0, 1))
    pg_max = np.abs(trajs[:, -1] - goal).max(axis=0)
    pd_max = np.abs(trajs - demo).max(axis=(0, 1))
    eq6 = (
        (jerk**2).sum(axis=1) / (N * da_max**2)
        + (trajs[:, -1] - goal) ** 2 / pg_max**2
        + ((trajs - demo) ** 2).sum(axis=1) / (N * pd_max**2)
    )
    q = mca_cost(trajs, demo, goal, accelerations=accs, dt=dt)
    np.testing.assert_allclose(q.sum(axis=1), eq6)
    # Normalised: independent of the time unit dt.
    np.testing.assert_allclose(mca_cost(trajs, demo, goal, accelerations=accs, dt=1.0), q)


def test_costs_with_own_scales_equal_batch_costs_and_are_unit_free(batch):
    trajs, _, demo, goal = batch
    scales = cost_scales(trajs, demo, goal, kind="msa", dt=2.0)
    q = msa_cost(trajs, demo, goal, dt=2.0)
    np.testing.assert_allclose(msa_cost(trajs, demo, goal, dt=2.0, scales=scales), q)
    # Metres instead of millimetres: same normalised cost.
    np.testing.assert_allclose(msa_cost(trajs / 1e3, demo / 1e3, goal / 1e3, dt=2.0), q)
    # A subset on the whole batch's scale costs the same as inside the batch.
    np.testing.assert_allclose(msa_cost(trajs[:3], demo, goal, dt=2.0, scales=scales), q[:3])
    wider = scales.maximum(cost_scales(trajs * 2, demo, goal, kind="msa", dt=2.0))
    assert np.all(wider.acceleration >= scales.acceleration)


def test_exact_batch_gives_zero_not_nan(demo):
    trajs = np.repeat(demo[None], 4, axis=0)
    q = msa_cost(trajs, demo, demo[-1], accelerations=np.zeros_like(trajs))
    np.testing.assert_array_equal(q, 0.0)


# --------------------------------------------------------------------------- bad input


def test_bad_inputs_raise_value_errors_naming_the_argument(demo, basis):
    psi, phi = basis
    goal = demo[-1]
    bad_demo = demo.copy()
    bad_demo[3, 1] = np.nan
    cases = [
        (lambda: optimise_kinematic(demo[:1], goal[:], seed=0), "demo must have at least 2"),
        (lambda: optimise_kinematic(bad_demo, goal, seed=0), "demo must be finite"),
        (lambda: optimise_kinematic(demo, goal[:2], seed=0), r"goal must have shape \(n_dims,\)"),
        (lambda: optimise_kinematic(demo, goal, "msd", seed=0), "cost must be one of"),
        (lambda: optimise_kinematic(demo, goal, seed=0, noise_std=0.0), "noise_std must be"),
        (lambda: optimise_kinematic(demo, goal, seed=0, n_rollouts=0), "n_rollouts must be"),
        (lambda: optimise_kinematic(demo, goal, n_iterations=-1, seed=0), "n_iterations must"),
        (lambda: PI2(np.zeros((2, 10)), seed=0, phi=phi, psi=psi, noise_std=-1), "noise_std"),
        (lambda: PI2(np.zeros((2, 10)), seed=0, phi=phi, psi=psi, n_rollouts=0), "n_rollouts"),
        (lambda: PI2(np.zeros((2, 10)), seed=0), "needs phi and psi"),
        (lambda: PI2(np.zeros((2, 10)), seed=0, variant="cem"), "variant must be one of"),
        (lambda: PI2(np.zeros((2, 9)), seed=0, phi=phi, psi=psi), r"n_params=9"),
        (lambda: msa_cost(np.zeros((5, N, 3)), demo[:, :2], goal), r"demo must have shape"),
        (lambda: msa_cost(np.zeros((5, N, 3)), demo, goal[:2]), r"goal must have shape"),
        (lambda: mca_cost(np.full((5, N, 3), np.nan), demo, goal), "trajs must be finite"),
        (lambda: msa_cost(np.zeros((5, 1, 3)), demo[:1], goal), r"n_steps >= 2"),
    ]
    for call, match in cases:
        with pytest.raises(ValueError, match=match):
            call()
    learner = PI2(np.zeros((2, 10)), seed=0, phi=phi, psi=psi)
    learner.ask()
    with pytest.raises(ValueError, match="costs must have n_rollouts = 10"):
        learner.tell(np.zeros((9, N)))
    with pytest.raises(ValueError, match="costs must have n_steps = 24"):
        learner.tell(np.zeros((10, N - 1)))
    with pytest.raises(ValueError, match="costs must be finite"):
        learner.tell(np.full((10, N), np.nan))
