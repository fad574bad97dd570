"""The phase-likelihood reward as the fifth row of the sit-up and walk learning experiments."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from baselines.experiments import situp_table4, walk_learning
from baselines.experiments.learning_speed import Protocol, chosen_conditions, make_env


def test_every_learning_experiment_lists_the_fifth_condition():
    for module in (situp_table4, walk_learning):
        assert module.CONDITIONS[0] == "none"
        assert module.CONDITIONS[-1] == "phase-likelihood"
        assert len(module.CONDITIONS) == 5 == len(set(module.CONDITIONS))
    # the paper has no phase-likelihood row: nothing invented beside ours
    assert "phase-likelihood" not in situp_table4.PAPER_TABLE4
    assert "phase-likelihood" not in walk_learning.PAPER_WALK


def test_chosen_conditions_keep_the_baseline_and_the_order():
    all_ = situp_table4.CONDITIONS
    assert chosen_conditions(["phase-likelihood"], all_) == ("none", "phase-likelihood")
    assert chosen_conditions(["euclidean", "pts-lcs"], all_) == ("none", "pts-lcs", "euclidean")
    with pytest.raises(ValueError, match="conditions must be names of"):
        chosen_conditions(["magic"], all_)


def test_phase_likelihood_needs_the_demonstrations():
    protocol = Protocol("lfd_gym/SitUp-v0", 3, 40, 14)
    reference = np.repeat(np.eye(11), 20, axis=0)
    scales = {"c_euclidean": 1.0, "c_time_warping": 1.0}
    with pytest.raises(ValueError, match="demos must be the supported demonstrations"):
        make_env(protocol, "phase-likelihood", reference, scales)


def _row(table: pd.DataFrame, reward: str) -> pd.Series:
    rows = table[table.reward == reward]
    assert len(rows) == 1, table
    return rows.iloc[0]


@pytest.mark.slow
def test_situp_table4_gives_the_fifth_row_greedy_and_potential(tmp_path):
    out = tmp_path / "t4"
    situp_table4.main([
        "--runs", "2", "--workers", "1", "--supported", "3", "--oracle-runs", "0",
        "--floor-seeds", "1", "--conditions", "phase-likelihood", "--convergence", "greedy",
        "--mode", "potential", "--out", str(out), "--quiet",
    ])  # fmt: skip
    table = pd.read_csv(out / "table4.csv")
    assert list(table.reward) == ["none", "phase-likelihood"]
    row = _row(table, "phase-likelihood")
    assert row.runs == 2 and 1 <= row.average_episodes <= situp_table4.MAX_EPISODES
    assert np.isnan(row.paper_average)  # the paper has no such row
    runs = pd.read_csv(out / "runs.csv")
    assert sorted(runs[runs.condition == "phase-likelihood"].seed) == [0, 1]
    # the shaping paid something: some return differs from the unshaped run's
    shaped = runs[runs.condition == "phase-likelihood"].returns.tolist()
    assert shaped != runs[runs.condition == "none"].returns.tolist()
    text = (out / "table4.md").read_text()
    assert "| phase-likelihood |" in text and 'mode="potential"' in text
    meta = json.loads((out / "meta.json").read_text())
    assert meta["conditions"] == ["none", "phase-likelihood"]
    assert meta["convergence"] == "greedy" and meta["mode"] == "potential"
    assert meta["phase_model_demos"] >= 1


@pytest.mark.slow
def test_walk_learning_gives_the_fifth_row(tmp_path, monkeypatch):
    monkeypatch.setattr(walk_learning, "MAX_EPISODES", 3)  # a run is 3 episodes at most
    out = tmp_path / "walk"
    walk_learning.main([
        "--runs", "1", "--workers", "1", "--supported", "3", "--oracle-runs", "0",
        "--floor-seeds", "1", "--states", "timed", "--conditions", "phase-likelihood",
        "--out", str(out), "--quiet",
    ])  # fmt: skip
    table = pd.read_csv(out / "table.csv")
    assert list(table.reward) == ["none", "phase-likelihood"]
    row = _row(table, "phase-likelihood")
    assert row.runs == 1 and 1 <= row.average_episodes <= 3 and row.state == "timed"
    assert "| phase-likelihood |" in (out / "table.md").read_text()
