"""Shaping on real sit-up traces: incremental = offline; PTS separates success from failure."""

from __future__ import annotations

import itertools

import gymnasium as gym
import numpy as np
import pytest

import lfd_gym  # noqa: F401
import reward_shaping
from lfd_gym.demos import collect
from lfd_gym.envs.sit_up import SITUP_PTS_CONFIG
from lfd_gym.wrappers import valid_trace
from reward_shaping import g_pts, select_reference
from reward_shaping.pts import PTSConfig, phase_transfer_sequence

CONFIG = PTSConfig.from_rows(SITUP_PTS_CONFIG)


@pytest.fixture(scope="module")
def supported():
    return collect("lfd_gym/SitUp-v0", 10, seed=0, supported=True)


def test_medoid_reference_is_a_successful_demo(supported):
    index = select_reference(supported, config=CONFIG)
    assert supported[index].success
    assert len(phase_transfer_sequence(supported[index].sensor_trace, CONFIG)) >= 5


def test_wrapper_subgoal_equals_offline_pts_on_the_whole_episode(supported):
    ref = supported[select_reference(supported, config=CONFIG)]
    o_r = phase_transfer_sequence(ref.sensor_trace, CONFIG)
    env = reward_shaping.make("pts-lcs", gym.make("lfd_gym/SitUp-v0"), reference=ref)
    _, info = env.reset(seed=3)
    traces = [valid_trace(info)]
    for a in (1, 1):
        _, reward, terminated, _, info = env.step(a)
        traces.append(valid_trace(info))
    whole = np.concatenate(traces)
    expected = g_pts(o_r, phase_transfer_sequence(whole, CONFIG))
    assert info["subgoal"] == expected
    assert terminated and info["is_success"] and 0.0 <= info["subgoal"] <= 1.0
    assert reward == pytest.approx(1.0 + info["shaping"])


def test_supported_demos_agree_more_with_the_reference_than_failed_sit_ups(supported):
    index = select_reference(supported, config=CONFIG)
    o_r = phase_transfer_sequence(supported[index].sensor_trace, CONFIG)
    taught = [
        g_pts(o_r, phase_transfer_sequence(d.sensor_trace, CONFIG))
        for i, d in enumerate(supported)
        if i != index
    ]
    failed = []
    for seq in itertools.product(range(3), repeat=2):
        (demo,) = collect("lfd_gym/SitUp-v0", 1, seed=1, policy=list(seq))
        if not demo.success:
            failed.append(g_pts(o_r, phase_transfer_sequence(demo.sensor_trace, CONFIG)))
    assert len(failed) >= 6
    assert np.mean(taught) > np.mean(failed) + 0.1
