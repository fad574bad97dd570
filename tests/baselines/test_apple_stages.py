"""The apple paper's stages on the MuJoCo arm (baselines.apple_stages) and their commands."""

from __future__ import annotations

import json

import numpy as np
import pytest

from baselines.apple_stages import (
    TRACKING_TOLERANCE,
    ArmExecutor,
    GraspTarget,
    dmp_via_points,
    grasp_rotation,
    hardware_stage,
    measured_terms,
    retarget,
    simulation_stage,
)
from lfd_gym.envs.apple_reach import DEFAULT_APPLE_POSITION, DEFAULT_STEM_DIRECTION
from lfd_gym.human_demos import human_demonstrations


@pytest.fixture(scope="module")
def demos():
    return human_demonstrations(seed=0)


@pytest.fixture(scope="module")
def executor():
    return ArmExecutor()


@pytest.fixture(scope="module")
def y0(executor):
    return executor.home_mm()


def _target(demo) -> GraspTarget:
    return GraspTarget(DEFAULT_APPLE_POSITION, DEFAULT_STEM_DIRECTION, demo.approach)


def test_robot_start_is_the_grasp_site_at_home(y0):
    np.testing.assert_allclose(y0, [565.2, 0.0, 574.0], atol=0.5)  # mm


@pytest.mark.parametrize("name", ["C-side", "A-front"])
def test_arm_tracks_the_via_points_within_tolerance_and_grasps(executor, y0, demos, name):
    demo = next(d for d in demos if d.name == name)
    target = _target(demo)
    lfd = simulation_stage(demo.trajectory, y0, target.goal_mm, n_iterations=1, seed=0)
    run = executor.execute(lfd.trajectory_initial, target)
    np.testing.assert_allclose(run.measured[0], y0, atol=1e-6)
    assert run.tracking_error <= TRACKING_TOLERANCE  # mm, over the 24 via points
    assert run.success and run.stem_intact and not run.touched_early


def test_dmp_via_points_reproduce_the_kinematic_trajectories(demos, y0):
    demo = demos[1]
    goal = _target(demo).goal_mm
    res = simulation_stage(demo.trajectory, y0, goal, n_iterations=20, seed=3)
    np.testing.assert_allclose(dmp_via_points(res.weights_initial, y0, goal),
                               res.trajectory_initial, atol=1e-9)  # fmt: skip
    np.testing.assert_allclose(dmp_via_points(res.weights_learned, y0, goal),
                               res.trajectory_learned, atol=1e-9)  # fmt: skip


def test_simulation_stage_brings_the_dmp_to_the_robots_goal(demos, y0):
    demo = demos[1]
    goal = _target(demo).goal_mm
    res = simulation_stage(demo.trajectory, y0, goal, cost="msa", n_iterations=1000, seed=0)
    before, after = res.goal_distance
    assert after < 0.7 * before  # (5000 iterations: below 0.01 mm, results/apple/table1)
    np.testing.assert_allclose(res.trajectory_learned[0], y0)  # starts where the robot is


def test_retargeting_moves_the_goal_and_keeps_weights_and_start(demos, y0):
    demo = demos[1]
    res = simulation_stage(demo.trajectory, y0, _target(demo).goal_mm, n_iterations=2000,
                           seed=0)  # fmt: skip
    new = GraspTarget(np.array([0.82, 0.15, 0.75]), np.array([0.0, 0.0, 1.0]), demo.approach)
    via = retarget(res.weights_learned, y0, new)
    np.testing.assert_allclose(via[0], y0)
    old_end_error = np.linalg.norm(res.trajectory_learned[-1] - res.goal)
    assert np.linalg.norm(via[-1] - new.goal_mm) < old_end_error + 10.0  # mm


def test_grasp_rotation_puts_up_on_the_stem_and_approach_across_it():
    stem = np.array([0.2, 0.1, 1.0]) / np.linalg.norm([0.2, 0.1, 1.0])
    R = grasp_rotation(stem, np.array([1.0, 0.2, 0.3]))
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0)
    np.testing.assert_allclose(R[:, 0], stem)
    assert abs(R[:, 2] @ stem) < 1e-12
    with pytest.raises(ValueError, match="approach"):
        grasp_rotation(stem, 2 * stem)


def test_hardware_stage_learns_from_measured_trajectories(demos):
    short = ArmExecutor(duration=4.6)  # 0.2 s between via points: a quick check
    y0 = short.home_mm()
    demo = demos[1]
    target = _target(demo)
    res = simulation_stage(demo.trajectory, y0, target.goal_mm, n_iterations=50, seed=0,
                           duration=4.6)  # fmt: skip
    hw = hardware_stage(short, res.weights_learned, demo.trajectory, y0, target,
                        n_iterations=1, n_rollouts=3, seed=0)  # fmt: skip
    assert hw.rollouts.shape == (1, 3, 24, 3) and len(hw.executions) == 3
    assert np.isfinite(hw.rollout_costs).all()
    assert not np.array_equal(hw.weights_learned, hw.weights_initial)
    # The costs are those of the measured positions, not of the commanded via points.
    commanded = np.stack([e.via_points for e in hw.executions])
    assert not np.allclose(hw.rollouts[0], commanded)
    terms = measured_terms(hw.rollouts[0], demo.trajectory, target.goal_mm, cost="msa",
                           dt=0.2)  # fmt: skip
    assert set(terms) == {"distance_to_goal", "distance_to_demo", "acceleration", "total"}
    assert terms["total"].shape == (3,)


def test_bad_inputs_raise_value_errors_naming_the_argument(demos, y0, executor):
    demo = demos[1]
    goal = _target(demo).goal_mm
    bad_nan = demo.trajectory.copy()
    bad_nan[3, 1] = np.nan
    cases = [
        (lambda: simulation_stage(demo.trajectory[:1], y0, goal, seed=0), "demo"),
        (lambda: simulation_stage(bad_nan, y0, goal, seed=0), "demo"),
        (lambda: simulation_stage(demo.trajectory, y0, goal[:2], seed=0), "goal"),
        (lambda: simulation_stage(demo.trajectory[:, :2], y0, goal, seed=0), "goal"),
        (lambda: simulation_stage(demo.trajectory, y0, goal, seed=0, noise_std=0.0),
         "noise_std"),
        (lambda: simulation_stage(demo.trajectory, y0, goal, seed=0, n_rollouts=0),
         "n_rollouts"),
        (lambda: hardware_stage(executor, np.zeros((3, 10)), demo.trajectory, y0,
                                _target(demo), seed=0, noise_std=-1.0), "noise_std"),
        (lambda: hardware_stage(executor, np.zeros((3, 10)), demo.trajectory, y0,
                                _target(demo), seed=0, n_rollouts=0), "n_rollouts"),
        (lambda: hardware_stage(executor, np.zeros((3, 10)), demo.trajectory[:5], y0,
                                _target(demo), seed=0), "demo"),
        (lambda: executor.execute(demo.trajectory[:, :2], _target(demo)), "via_points_mm"),
        (lambda: ArmExecutor(duration=5.0), "duration"),
    ]  # fmt: skip
    for call, match in cases:
        with pytest.raises(ValueError, match=match):
            call()


def test_table1_command_writes_tables_and_meta(tmp_path):
    from baselines.experiments.apple import main

    main(["table1", "--iterations", "20", "--seeds", "0", "1", "--out", str(tmp_path)])
    md = (tmp_path / "table1.md").read_text()
    assert "agrees with paper's sign" in md and "-98.0" in md
    meta = json.loads((tmp_path / "meta.json").read_text())
    assert meta["seeds"] == [0, 1] and "table1" in meta["command"]
    assert (tmp_path / "table1.csv").exists() and (tmp_path / "runs.csv").exists()


@pytest.mark.slow
def test_success_command_on_one_apple(tmp_path):
    from baselines.experiments.apple import main

    main(["success", "--iterations", "50", "--apples", "1", "--demos", "A-front",
          "--out", str(tmp_path)])  # fmt: skip
    md = (tmp_path / "success.md").read_text()
    assert md.count("| A-front |") == 3
    assert json.loads((tmp_path / "meta.json").read_text())["seeds"] == [0, 10000]
