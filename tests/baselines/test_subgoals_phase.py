"""The fifth sub-goal index (g_phase) of the sit-up separation analysis."""

from __future__ import annotations

import numpy as np
import pytest

from baselines.experiments import subgoals


@pytest.mark.slow
def test_situp_analysis_scores_g_phase_out_of_sample():
    from baselines.experiments import situp_subgoals

    table, calib = situp_subgoals.analyse(n_supported=3, n_unsupported=2, seed=0)
    assert table.g_phase.between(0.0, 1.0).all()
    assert (table.group == "supported").sum() == 2
    summary = subgoals.summarise(table)
    assert "g_phase_mean" in summary
    text = subgoals.markdown("t", table, summary, calib, "")
    assert "| group | g_pts | g_E | g_T | g_phase | n |" in text
    rows = [line for line in text.splitlines() if line.startswith("| supported |")]
    assert rows and all(line.count("|") == 11 for line in rows[-2:])  # 10 columns per motion
    sep = subgoals.separation(table, "supported", "unsupported-fail")
    assert set(sep) == set(subgoals.INDICES) and np.isfinite(sep["g_phase"])


def test_g_phase_is_what_the_wrapper_reports_at_the_last_step():
    import gymnasium as gym

    import lfd_gym  # noqa: F401
    import reward_shaping
    from lfd_gym.demos import collect

    supported = collect("lfd_gym/SitUp-v0", 2, 0, supported=True)
    motion = collect("lfd_gym/SitUp-v0", 1, 1, policy=[0, 1])
    g = subgoals.phase_subgoals([("unsupported-fail", motion)], supported, seed=0)
    env = reward_shaping.make("phase-likelihood", gym.make("lfd_gym/SitUp-v0"), reference=supported)
    env.reset(seed=motion[0].seed)
    for action in motion[0].actions:
        _, _, terminated, truncated, info = env.step(int(action))
        if terminated or truncated:
            break
    assert g[("unsupported-fail", 0)] == pytest.approx(info["subgoal"], abs=1e-9)
