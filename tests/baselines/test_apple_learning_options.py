"""Tests of the apple-learning options of issue 14: the units of PI²'s exploration noise
(``baselines.pi2.noise_scale``), the strict grasp test (``StrictGraspTest``) and the grasp
planner's clearance term (``gripper_gap``, ``finger_clearance``)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from baselines.apple_stages import (
    ArmExecutor,
    GraspTarget,
    StrictGraspTest,
    finger_clearance,
    gripper_gap,
)
from baselines.dmp import ALPHA_V, BETA_V, DMP, minimum_jerk_reach
from baselines.pi2 import (
    PI2,
    noise_scale,
    optimise_kinematic,
    pi2_sample,
    pi2_update,
    pi2_update_loop,
)

N = 24
T = 46.0
APPLE = np.array([0.9, 0.0, 0.85])
UP, APPROACH = np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0])


@pytest.fixture
def demo() -> np.ndarray:
    return minimum_jerk_reach([600.0, -300.0, 400.0], [1000.0, 100.0, 900.0], N, arc=[0, 80, 120])


# --------------------------------------------------------------------------- noise units


def test_displacement_units_move_the_path_by_sigma_per_weight():
    dmp = DMP(3, duration=T, n_steps=N)
    scale = noise_scale(dmp, "displacement")
    zero = dmp.rollout(np.zeros((3, 10)))[0]
    for b in range(10):
        W = np.zeros((3, 10))
        W[1, b] = 20.0 * scale[b]  # a one-sigma change of weight b, sigma = 20 mm
        dY = dmp.rollout(W)[0] - zero
        np.testing.assert_allclose(np.abs(dY[:, 1]).max(), 20.0, rtol=1e-9)
        np.testing.assert_array_equal(dY[:, [0, 2]], 0.0)


def test_weight_units_move_the_path_by_under_sigma_over_the_spring():
    # sigma = 20 on a weight moves the path by at most 20 / (alpha_v beta_v) = 0.128 mm
    dmp = DMP(1, duration=T, n_steps=N)
    assert noise_scale(dmp, "weight") is None
    peak = np.abs(dmp.linear_map().position).max(axis=0)
    assert np.all(20.0 * peak < 20.0 / (ALPHA_V * BETA_V))
    assert 20.0 * peak.max() > 0.01  # but not nothing


def test_weight_units_are_the_old_default_bit_for_bit(demo):
    goal = np.array([950.0, 50.0, 880.0])
    default = optimise_kinematic(demo, goal, n_iterations=30, seed=3)
    named = optimise_kinematic(demo, goal, n_iterations=30, seed=3, noise_units="weight")
    np.testing.assert_array_equal(default.weights_learned, named.weights_learned)
    # The same run written with the isotropic API only (no noise_scale anywhere).
    dmp = DMP(3, duration=T, n_steps=N).imitate(demo).configure(goal=goal)
    psi, phi = dmp.features()
    learner = PI2(dmp.weights, seed=np.random.default_rng(3), phi=phi, psi=psi, noise_std=20.0)
    assert learner.noise_scale is None
    thetas = learner.ask()
    np.testing.assert_array_equal(
        thetas, dmp.weights + 20.0 * np.random.default_rng(3).standard_normal((10, 3, 10))
    )


def test_scaled_update_equals_plain_loop_and_unit_scale_equals_isotropic():
    psi, phi = DMP(2, duration=1.0, n_steps=N).features()
    rng = np.random.default_rng(0)
    scale = rng.uniform(0.5, 50.0, 10)
    eps = pi2_sample(np.zeros((2, 10)), 10, 2.0, rng, scale)
    np.testing.assert_allclose(eps.std(axis=(0, 1)) / scale, 2.0, rtol=0.6)
    costs = rng.uniform(0.0, 1.0, (10, N, 2))
    fast = pi2_update(eps, costs, phi, psi, noise_scale=scale)
    slow = pi2_update_loop(eps, costs, phi, psi, noise_scale=scale)
    np.testing.assert_allclose(fast, slow, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(
        pi2_update(eps, costs, phi, psi, noise_scale=np.ones(10)),
        pi2_update(eps, costs, phi, psi),
        rtol=1e-12,
    )


def test_displacement_noise_of_2_mm_moves_the_learned_path_more_than_20_on_weights(demo):
    goal = np.array([950.0, 50.0, 880.0])

    def moved(**kw) -> float:
        r = optimise_kinematic(demo, goal, n_iterations=200, seed=0, **kw)
        return float(np.abs(r.trajectory_learned - r.trajectory_initial).max())

    assert moved(noise_std=2.0, noise_units="displacement") > 10 * moved(noise_std=20.0)


def test_bad_noise_units_raise(demo):
    with pytest.raises(ValueError, match="noise_units must be one of"):
        optimise_kinematic(demo, demo[-1], n_iterations=2, seed=0, noise_units="mm")
    with pytest.raises(ValueError, match="noise_scale"):
        PI2(np.zeros((1, 4)), seed=0, noise_scale=np.array([1.0, -1.0, 1.0, 1.0]),
            variant="pibb")  # fmt: skip


# --------------------------------------------------------------------------- strict test


def test_strict_test_rules():
    test = StrictGraspTest()
    good = dict(success=True, touched_early=False, stem_attached=True, close_distance=0.0015,
                close_angle=math.radians(3.0))  # fmt: skip
    assert test.passed(**good)
    assert not test.passed(**{**good, "close_distance": 0.003})
    assert StrictGraspTest(position_tolerance=0.005).passed(**{**good, "close_distance": 0.003})
    assert not test.passed(**{**good, "close_angle": math.radians(15.0)})
    assert not test.passed(**{**good, "touched_early": True})
    assert not test.passed(**{**good, "stem_attached": False})
    assert not test.passed(**{**good, "success": False})
    assert not test.passed(**{**good, "close_distance": math.nan})
    with pytest.raises(ValueError, match="position_tolerance"):
        StrictGraspTest(position_tolerance=0.0)


@pytest.mark.slow
def test_strict_test_separates_a_good_from_a_sloppy_grasp_the_env_test_accepts():
    ex = ArmExecutor()  # T = 46 s, the paper's
    target = GraspTarget(APPLE, UP, APPROACH)
    y0 = ex.home_mm()
    u = np.linspace(0.0, 1.0, N)[:, None]
    u = u * u * (3 - 2 * u)
    good = ex.execute(y0 + u * (target.goal_mm - y0), target)
    short = target.goal_mm - 5.0 * APPROACH  # stops 5 mm short, as the LfD DMPs do
    sloppy = ex.execute(y0 + u * (short - y0), target)
    assert good.success and sloppy.success  # the env's 2 cm test accepts both
    assert good.close_distance < 0.001 and 0.004 < sloppy.close_distance < 0.006
    assert good.strict_success and not sloppy.strict_success


# --------------------------------------------------------------------------- clearance


def test_gap_is_the_jaws_play_at_the_grasp_and_clearance_zero_far_away():
    target = GraspTarget(APPLE, UP, APPROACH)
    g = target.goal_mm
    np.testing.assert_allclose(gripper_gap(g, target), 55.0 - 40.0)  # palm 55 mm behind
    far = g + np.array([[-400.0, 0.0, 0.0], [-300.0, 200.0, -100.0], [-250.0, 0.0, 0.0]])
    assert np.all(gripper_gap(far, target) > 100.0)
    np.testing.assert_array_equal(finger_clearance(far, target), 0.0)
    np.testing.assert_array_equal(finger_clearance(np.stack([far[0], g]), target), 0.0)


def test_clearance_grows_inside_the_margin():
    target = GraspTarget(APPLE, UP, APPROACH)
    closing = target.rotation()[:, 1]
    # Grasp site moved by e along the closing axis: one finger's inner face is 62 - e mm from
    # the centre, gap min(15 (the palm), 22 - e), cost (10 - gap)^2 under the 10 mm margin.
    e = np.array([0.0, 10.0, 12.0, 16.0, 20.0, 30.0])
    P = target.goal_mm + e[:, None] * closing
    np.testing.assert_allclose(gripper_gap(P, target), np.minimum(15.0, 22.0 - e), atol=1e-9)
    cost = finger_clearance(P[:, None, :], target)[:, 0]  # one sample each: no segment
    np.testing.assert_allclose(cost, np.maximum(10.0 - (22.0 - e), 0.0) ** 2, atol=1e-9)
    assert cost[0] == cost[1] == cost[2] == 0.0 and np.all(np.diff(cost[2:]) > 0)
    # A segment from the grasp pose to 136 mm aside (both ends clear) passes through
    # a finger between its ends: the segment's worst point is charged.
    a, b = target.goal_mm, target.goal_mm + 136.0 * closing
    np.testing.assert_allclose(gripper_gap(np.stack([a, b]), target), [15.0, 22.0], atol=1e-9)
    assert finger_clearance(np.stack([a, b]), target)[1] > 100.0


# --------------------------------------------------------------------------- commands


@pytest.mark.slow
def test_noise_units_command_writes_table_figure_and_meta(tmp_path):
    from baselines.experiments.apple import noise_units

    sweep = {"weight": (20.0,), "displacement": (2.0, 20.0)}
    table = noise_units(sweep, [0], 0, 10, str(tmp_path), quiet=True)
    assert len(table) == 3 * 2 * 4  # (units, sigma) x costs x terms
    md = (tmp_path / "noise_units.md").read_text()
    assert md.count("| displacement | 20 | MSA |") == 1 and "| paper | 20 | MCA |" in md
    meta = json.loads((tmp_path / "meta.json").read_text())
    assert meta["sweep"] == {"weight": [20.0], "displacement": [2.0, 20.0]}
    assert meta["default_noise_units"] == "weight"
    for name in ("noise_units.csv", "noise_units.png", "runs.csv"):
        assert (tmp_path / name).stat().st_size > 0
