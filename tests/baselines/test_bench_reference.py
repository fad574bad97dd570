"""The shaping reference of a task without Table I rows (the box lift) is built and finite."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import lfd_gym  # noqa: F401
from baselines.bench.reference import build_reference


@pytest.mark.slow
def test_boxlift_reference_is_finite():
    built = build_reference("lfd_gym/BoxLift-v0", 2, 0)
    assert built["reason"] is None
    ref = built["reference"]
    n_sensors = len(gym.make("lfd_gym/BoxLift-v0").unwrapped.sensor_names)
    assert ref.ndim == 2 and ref.shape[0] > 1 and ref.shape[1] == n_sensors
    assert np.all(np.isfinite(ref))
    assert set(built["scales"]) == {"c_euclidean", "c_time_warping"}
    assert all(np.isfinite(v) and v > 0 for v in built["scales"].values())
    assert built["info"]["reference_index"] in (0, 1) and built["info"]["n_demos"] == 2
