"""Human wrist demonstrations of the apple reach (lfd_gym.human_demos)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lfd_gym.human_demos import (
    DEMONSTRATORS,
    TRACKER_FROM_ROBOT,
    TRACKER_ORIENTATION_NOISE_DEG,
    TRACKER_POSITION_NOISE,
    _quat_to_matrix,
    _rotvec_to_matrix,
    human_demonstrations,
    record_reach,
)
from lfd_gym.smoothing import resample_demo


@pytest.fixture(scope="module")
def demos():
    return human_demonstrations(seed=0)


def test_six_demonstrations_of_24_points_in_robot_base_mm(demos):
    assert [d.name for d in demos] == [
        "A-side", "A-front", "B-side", "B-front", "C-side", "C-front",
    ]  # fmt: skip
    for d in demos:
        assert d.trajectory.shape == (24, 3) and np.isfinite(d.trajectory).all()
        # mm: from the rest position beside the hip to about 10 cm short of the apple centre
        reach = np.linalg.norm(d.trajectory[-1] - d.trajectory[0])
        assert 400.0 < reach < 800.0
        to_apple = np.linalg.norm(d.trajectory[-1] - d.apple_position)
        assert 80.0 < to_apple < 130.0
        start, stop = d.segment
        assert 0 < start < stop < len(d.t)  # rest before, pause after


def test_same_seed_same_demonstrations_other_seed_other(demos):
    again = human_demonstrations(seed=0)
    other = human_demonstrations(seed=1)
    for a, b, c in zip(demos, again, other, strict=True):
        np.testing.assert_array_equal(a.trajectory, b.trajectory)
        np.testing.assert_array_equal(a.wrist_tracker, b.wrist_tracker)
        assert not np.array_equal(a.trajectory, c.trajectory)


def _peak_time(demo) -> float:
    speed = np.linalg.norm(np.diff(demo.trajectory, axis=0), axis=1)
    return (np.argmax(speed) + 0.5) / len(speed)


def test_demonstrators_differ_in_duration_peak_velocity_and_curvature(demos):
    fronts = [d for d in demos if d.pose == "front"]
    durations = [d.duration for d in fronts]
    assert max(durations) - min(durations) > 0.3  # s (the people: 0.95 .. 1.45 s)
    peaks = [_peak_time(d) for d in fronts]
    assert len(set(np.round(peaks, 3))) == 3
    # Curvature: largest distance of the path from the chord, relative to the chord.
    dev = []
    for d in fronts:
        Y, chord = d.trajectory, d.trajectory[-1] - d.trajectory[0]
        u = chord / np.linalg.norm(chord)
        off = (Y - Y[0]) - np.outer((Y - Y[0]) @ u, u)
        dev.append(np.linalg.norm(off, axis=1).max() / np.linalg.norm(chord))
    assert max(dev) > 1.5 * min(dev)
    # Each person's duration is their own (+-5 % per trial), less the slow start and end that
    # the 5 %-of-peak-speed segmentation cuts off.
    for d in demos:
        person = next(p for p in DEMONSTRATORS if p.name == d.demonstrator)
        assert 0.75 < d.duration / person.duration < 1.0


def test_side_and_front_demonstrations_approach_from_perpendicular_directions(demos):
    for side, front in zip(demos[::2], demos[1::2], strict=True):
        assert abs(side.approach[1]) > 0.9 and abs(front.approach[0]) > 0.9
        assert abs(side.approach @ front.approach) < 0.45
        # the last path segment heads along the recorded approach direction
        step = side.trajectory[-1] - side.trajectory[-4]
        assert step @ side.approach > 0.8 * np.linalg.norm(step)


def test_tracker_noise_has_the_documented_statistics():
    rng_a, rng_b = np.random.default_rng(3), np.random.default_rng(3)
    noisy = record_reach(DEMONSTRATORS[1], "front", rng_a)
    clean = record_reach(DEMONSTRATORS[1], "front", rng_b, position_noise=0.0,
                         orientation_noise_deg=0.0)  # fmt: skip
    np.testing.assert_array_equal(noisy.clean_wrist_tracker, clean.wrist_tracker)
    residual = noisy.wrist_tracker - clean.wrist_tracker  # m, transmitter frame
    n = len(residual)
    np.testing.assert_allclose(residual.std(axis=0), TRACKER_POSITION_NOISE, rtol=0.2)
    assert np.abs(residual.mean(axis=0)).max() < 4 * TRACKER_POSITION_NOISE / math.sqrt(n)
    # Orientation: the rotation between the noisy and clean readings, about each axis.
    R_noisy = _quat_to_matrix(noisy.quat_tracker)
    R_clean = _quat_to_matrix(clean.quat_tracker)
    D = R_noisy @ np.swapaxes(R_clean, 1, 2)
    angles = np.degrees(np.stack([D[:, 2, 1] - D[:, 1, 2], D[:, 0, 2] - D[:, 2, 0],
                                  D[:, 1, 0] - D[:, 0, 1]], 1) / 2)  # fmt: skip
    np.testing.assert_allclose(angles.std(axis=0), TRACKER_ORIENTATION_NOISE_DEG, rtol=0.2)
    # Robot-base coordinates: the tracker transform undone.
    R, o = TRACKER_FROM_ROBOT
    np.testing.assert_allclose(clean.wrist_robot, 1000 * (clean.wrist_tracker @ R.T + o))
    # The 7th-degree polynomial removes most of the noise: over the same segment, the 24
    # points are within 1 mm of those of the noise-free recording (noise 0.8 mm per sample).
    start, stop = noisy.segment
    clean_mm = 1000 * (noisy.clean_wrist_tracker @ R.T + o)
    smooth_clean = resample_demo(noisy.t[start:stop], clean_mm[start:stop], 24, 7)
    assert np.abs(noisy.trajectory - smooth_clean).max() < 1.0


def test_rotation_helpers_are_consistent():
    v = np.random.default_rng(0).normal(0, 0.5, (5, 3))
    R = _rotvec_to_matrix(v)
    np.testing.assert_allclose(R @ np.swapaxes(R, 1, 2), np.broadcast_to(np.eye(3), R.shape),
                               atol=1e-12)  # fmt: skip
    np.testing.assert_allclose(np.linalg.det(R), 1.0)


def test_re_exported_from_lfd_gym_demos():
    from lfd_gym import demos as demos_module

    assert demos_module.human_demonstrations is human_demonstrations


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"position_noise": -1e-3}, "position_noise"),
        ({"orientation_noise_deg": float("nan")}, "orientation_noise_deg"),
        ({"apple_position": [0.9, 0.0]}, "apple_position"),
        ({"apple_position": [0.9, np.nan, 0.8]}, "apple_position"),
    ],
)
def test_bad_arguments_raise_value_errors_naming_them(kwargs, match):
    with pytest.raises(ValueError, match=match):
        human_demonstrations(0, **kwargs)


def test_bad_pose_and_seed():
    with pytest.raises(ValueError, match="pose"):
        record_reach(DEMONSTRATORS[0], "above", np.random.default_rng(0))
    with pytest.raises(ValueError, match="seed"):
        human_demonstrations(seed=1.5)
