"""The shared experiment machinery: separations, verdicts and summaries behave as documented."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from baselines.experiments.learning_speed import bootstrap_ci, summarise, verdict
from baselines.experiments.subgoals import INDICES, separation


def _table(groups: dict[str, list[float]]) -> pd.DataFrame:
    rows = [
        {"group": g, "g_pts": v, "g_euclidean": 1.0 - v, "g_time_warping": 0.5}
        for g, values in groups.items()
        for v in values
    ]
    return pd.DataFrame(rows)


def test_separation_is_the_pairwise_ordering_fraction():
    table = _table({"supported": [0.8, 0.9], "unsupported": [0.1, 0.85, 0.2]})
    sep = separation(table, "supported", "unsupported")
    # pairs (a, b) with a > b: 0.8 beats 0.1, 0.2; 0.9 beats all three -> 5 of 6
    assert sep["g_pts"] == pytest.approx(5 / 6)
    assert sep["g_euclidean"] == pytest.approx(1 / 6)  # the reversed index
    assert sep["g_time_warping"] == 0.5  # ties count half
    assert np.isnan(separation(table, "supported", "unsupported-fail")["g_pts"])


def test_summary_counts_runs_and_verdicts_follow_the_ci():
    runs = pd.DataFrame({
        "condition": ["none"] * 4 + ["pts-lcs"] * 4,
        "episodes": [40, 40, 30, 38, 5, 6, 7, 40],
        "converged": [False, False, True, True, True, True, True, False],
    })  # fmt: skip
    summary = summarise(runs, ("none", "pts-lcs"), 14, {"none": (18.0, 10, 2)})
    none, pts = summary.iloc[0], summary.iloc[1]
    assert none.average_episodes == 37.0 and none.successful_runs == 2
    assert pts.runs_under_14 == 3 and pts.successful_runs == 3
    assert none.paper_average == 18.0 and np.isnan(pts.paper_average)
    assert pts.ci95_low <= pts.average_episodes <= pts.ci95_high
    assert verdict(pts, 37.0) == ("yes" if pts.ci95_high < 37.0 else "not significant")
    row = pd.Series({"ci95_low": 50.0, "ci95_high": 60.0})
    assert verdict(row, 40.0) == "no" and verdict(row, 55.0) == "not significant"
    assert verdict(row, 70.0) == "yes"
    assert bootstrap_ci(np.array([3.0, 3.0])) == (3.0, 3.0)


@pytest.mark.slow  # fits STARHMMs for g_phase
def test_walk_subgoal_groups_follow_outcomes_and_leave_out_the_reference():
    from baselines.experiments import walk_subgoals

    table, calib = walk_subgoals.analyse(n_supported=3, n_unsupported=2, n_noisy=2, seed=0)
    assert (table.group == "supported").sum() == 2  # the reference is not scored against itself
    unsupported = table[table.group != "supported"]
    assert len(unsupported) == 4 and unsupported.noisy.sum() == 2
    assert (unsupported.success == (unsupported.group == "unsupported")).all()
    assert table[list(INDICES)].stack().between(0, 1).all()  # g_phase included
    assert calib["successful_open_loop_sequences"] and calib["c_euclidean"] > 0
    assert len(calib["reference_pts"]) > 5


def test_mean_return_curves_hold_converged_runs_and_smooth():
    from baselines.experiments.learning_speed import mean_return_curves

    runs = pd.DataFrame({
        "condition": ["none", "none"],
        "returns": ["-1 -1 1 1 1", "-1 1 1"],  # the second converged after 3 episodes
    })  # fmt: skip
    raw = mean_return_curves(runs, window=1)[("none",)]
    np.testing.assert_allclose(raw, [-1.0, 0.0, 1.0, 1.0, 1.0])
    smooth = mean_return_curves(runs, window=3)[("none",)]
    np.testing.assert_allclose(smooth, [-2 / 3, 0.0, 2 / 3, 1.0, 1.0])


def test_shaped_env_discounts_with_the_learners_gamma():
    """Potential-based shaping is policy-invariant only with the learner's discount (0.9)."""
    from baselines.experiments.learning_speed import Protocol, make_env
    from baselines.qlearning import GAMMA

    reference = np.repeat(np.eye(11), 20, axis=0)  # a step in every channel: a non-empty PTS
    protocol = Protocol("lfd_gym/SitUp-v0", 3, 40, 14, mode="potential")
    scales = {"c_euclidean": 1.0, "c_time_warping": 1.0}
    for condition in ("none", "pts-lcs", "euclidean", "time-warping"):
        env = make_env(protocol, condition, reference, scales)
        assert env.gamma == GAMMA == 0.9 and env.mode == "potential"
        env.close()
