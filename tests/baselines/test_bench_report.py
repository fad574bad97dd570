"""The report's vectorised bootstrap agrees with rliable's."""

from __future__ import annotations

import numpy as np
import pytest

from baselines.bench.report import _rliable, iqm_ci, poi_ci


def test_iqm_ci_matches_rliable():
    library, metrics = _rliable()
    x = np.random.default_rng(1).beta(2, 3, size=40)
    ours = iqm_ci(x, reps=4000, seed=0)
    np.random.seed(0)  # noqa: NPY002 - rliable resamples with NumPy's global generator
    point, ci = library.get_interval_estimates(
        {"x": x[:, None]}, lambda s: np.array([metrics.aggregate_iqm(s)]), reps=4000
    )
    assert ours[0] == pytest.approx(point["x"][0])
    assert ours[1] == pytest.approx(ci["x"][0, 0], abs=0.02)
    assert ours[2] == pytest.approx(ci["x"][1, 0], abs=0.02)
    assert ours[1] < ours[0] < ours[2]


def test_poi_ci_matches_rliable():
    library, metrics = _rliable()
    rng = np.random.default_rng(2)
    x = rng.integers(0, 5, size=30) / 4.0  # ties, as success rates have
    y = rng.integers(0, 4, size=25) / 4.0
    ours = poi_ci(x, y, reps=3000, seed=0)
    np.random.seed(0)  # noqa: NPY002 - rliable resamples with NumPy's global generator
    point, ci = library.get_interval_estimates(
        {"p": [x[:, None], y[:, None]]},
        lambda a, b: np.array([metrics.probability_of_improvement(a, b)]),
        reps=3000,
    )
    assert ours[0] == pytest.approx(point["p"][0])
    # by hand: P(X > Y) + P(X = Y) / 2 over all pairs
    gt = (x[:, None] > y[None, :]).mean() + 0.5 * (x[:, None] == y[None, :]).mean()
    assert ours[0] == pytest.approx(gt)
    assert ours[1] == pytest.approx(ci["p"][0, 0], abs=0.03)
    assert ours[2] == pytest.approx(ci["p"][1, 0], abs=0.03)


def test_identical_scores_have_no_improvement():
    x = np.full(10, 0.5)
    assert poi_ci(x, x, reps=100) == (0.5, 0.5, 0.5)
    assert iqm_ci(x, reps=100) == (0.5, 0.5, 0.5)


def _store_row(key: str, seed: int, curve: list, metrics: dict) -> dict:
    return {"experiment": "g", "key": key, "status": "done", "task": "lfd_gym/BoxLift-v0",
            "shaping": "none", "mode": "paper", "learner": "ppo", "seed": seed,
            "config": {"k": key}, "metrics": metrics, "curve": curve,
            "wall_time_s": 1.0}  # fmt: skip


def test_the_score_of_an_lfd_gym_id_is_its_normalised_task_progress(tmp_path):
    """Two seeds that both fail (success 0) but get the box to different progress score apart;
    a row stored before the graded score (3-column curve, no score_of) keeps the success rate."""
    from baselines.bench.report import report
    from baselines.bench.store import Store
    from lfd_gym.scores import REF_DEMONSTRATOR, REF_RANDOM

    lo, hi = REF_RANDOM["lfd_gym/BoxLift-v0"], REF_DEMONSTRATOR["lfd_gym/BoxLift-v0"]
    bounds = {"score_of": "progress", "score_random": lo, "score_teacher": hi}
    rows = []
    for seed, final in ((0, 0.3), (1, 0.6)):
        curve = [[0, 0.0, -5.0, lo], [100, 0.0, -4.0, final]]
        m = {"success_rate": 0.0, "return": -4.0, "progress": final, "auc": 0.0,
             "train_steps": 100, "train_episodes": 1, "steps_to_first_success": None,
             "episodes_to_first_success": None, "cpu_time_s": 1.0, **bounds}  # fmt: skip
        rows.append(_store_row(f"k{seed}", seed, curve, m))
    old = {"success_rate": 0.5, "return": -4.0, "auc": 0.25, "train_steps": 100,
           "train_episodes": 1, "steps_to_first_success": None,
           "episodes_to_first_success": None, "cpu_time_s": 1.0}  # fmt: skip
    old_row = _store_row("old", 2, [[0, 0.0, -5.0], [100, 0.5, -4.0]], old)
    old_row["task"] = "lfd_gym/SitUp-v0"
    with Store(tmp_path / "s.sqlite") as store:
        store.write_many([*rows, old_row])
        table, text = report(store, "g", str(tmp_path / "out"), plots=False)
    box = table[table.task == "lfd_gym/BoxLift-v0"].iloc[0]
    want = [(0.3 - lo) / (hi - lo), (0.6 - lo) / (hi - lo)]
    assert box.score == pytest.approx(np.mean(want))
    assert box.success_rate == 0.0 and box.score_of == "progress"
    # the area under the score's curve: trapezoid from 0 (the random policy's progress)
    assert box.auc == pytest.approx(np.mean([w / 2 for w in want]))
    situp = table[table.task == "lfd_gym/SitUp-v0"].iloc[0]
    assert situp.score == 0.5 and situp.auc == 0.25
    assert "normalised between a uniform random policy (0: progress" in text


def test_the_report_measures_cpu_hours_per_task_beside_the_configs_statement(tmp_path):
    import json

    from baselines.bench.report import report
    from baselines.bench.store import Store

    rows = []
    for i, (task, cpu) in enumerate(
        (("lfd_gym/BoxLift-v0", 1800.0), ("lfd_gym/BoxLift-v0", 900.0), ("lfd_gym/SitUp-v0", 360.0))
    ):
        m = {"success_rate": 0.0, "return": 0.0, "auc": 0.0, "train_steps": 100,
             "train_episodes": 1, "steps_to_first_success": None,
             "episodes_to_first_success": None, "cpu_time_s": cpu}  # fmt: skip
        row = _store_row(f"c{i}", i, [[0, 0.0, 0.0], [100, 0.0, 0.0]], m)
        rows.append({**row, "task": task})
    with Store(tmp_path / "s.sqlite") as store:
        store.write_many(rows)
        store.set_experiment("g", {"experiment": "g", "cpu_hours": 2.5})
        _, text = report(store, "g", str(tmp_path / "out"), plots=False)
    meta = json.loads((tmp_path / "out" / "meta.json").read_text())
    assert meta["cpu_hours"]["per_task"] == {"lfd_gym/BoxLift-v0": 0.75, "lfd_gym/SitUp-v0": 0.1}
    assert meta["cpu_hours"]["measured"] == 0.85 and meta["cpu_hours"]["stated"] == 2.5
    assert "CPU hours of the 3 cells done: 0.85 (the config states 2.5 for the whole grid)" in text


def test_the_auc_comparison_and_the_discrimination_check(tmp_path):
    """Issue 21: a shaping that learns faster (higher AUC) but ends at the same final score has
    a degenerate P(improve) on the final score and not on the AUC; the check counts a shaping
    row as degenerate on the AUC only, and puts none's mean score against the 0.2-0.8 band."""
    import json

    from baselines.bench.report import report
    from baselines.bench.store import Store
    from lfd_gym.scores import REF_DEMONSTRATOR, REF_RANDOM

    lo, hi = REF_RANDOM["lfd_gym/BoxLift-v0"], REF_DEMONSTRATOR["lfd_gym/BoxLift-v0"]
    bounds = {"score_of": "progress", "score_random": lo, "score_teacher": hi}
    final = lo + 0.5 * (hi - lo)  # normalised score 0.5 at the end, every seed
    rows = []
    for shaping, mid_of in (("none", lambda s: 0.1 + 0.01 * s),
                            ("pts-lcs", lambda s: 0.8 + 0.01 * s),  # faster
                            ("euclidean", lambda s: 0.1 + 0.01 * s)):  # fmt: skip
        for seed in range(6):
            mid = lo + mid_of(seed) * (hi - lo)
            curve = [[0, 0.0, 0.0, lo], [50, 0.0, 0.0, mid], [100, 0.0, 0.0, final]]
            m = {"success_rate": 0.0, "return": 0.0, "progress": final, "auc": 0.0,
                 "train_steps": 100, "train_episodes": 1, "steps_to_first_success": None,
                 "episodes_to_first_success": None, "cpu_time_s": 1.0, **bounds}  # fmt: skip
            row = _store_row(f"{shaping}{seed}", seed, curve, m)
            rows.append({**row, "shaping": shaping, "mode": "potential"})
    with Store(tmp_path / "s.sqlite") as store:
        store.write_many(rows)
        table, text = report(store, "g", str(tmp_path / "out"), plots=False)
    by = table.set_index("shaping")
    fast = by.loc["pts-lcs [potential]"]
    assert (fast.poi, fast.poi_low, fast.poi_high) == (0.5, 0.5, 0.5)  # same final score
    assert fast.poi_auc == 1.0 and fast.poi_auc_low == 1.0  # every seed faster
    assert fast.p_auc < 0.01
    same = by.loc["euclidean [potential]"]
    assert same.poi_auc == 0.5 and same.poi_auc_low < 0.5 < same.poi_auc_high
    assert np.isnan(by.loc["none"].poi_auc)
    meta = json.loads((tmp_path / "out" / "meta.json").read_text())
    box = meta["discrimination"]["tasks"]["lfd_gym/BoxLift-v0"]
    assert box["shaping_rows"] == 2 and box["degenerate"] == 1  # pts-lcs: 1.0 on every resample
    assert box["degenerate_rows"] == ["ppo pts-lcs [potential] (poi_auc)"]
    assert box["none"] == [{"learner": "ppo", "score": 0.5, "in_band": True}]
    assert "**1 of 2**" in text and "| lfd_gym/BoxLift-v0 | ppo 0.50 ✓ | 1 of 2 |" in text


def test_cells_of_an_earlier_version_of_the_config_are_not_reported(tmp_path):
    """A config changed since some cells ran (a learner's kwargs): the report and the raw cells
    hold the current grid's cells only, and say how many stored cells they left out."""
    import json

    from baselines.bench.config import expand, load_config
    from baselines.bench.report import report
    from baselines.bench.store import Store, read_raw_cells

    config = {"experiment": "g", "tasks": [{"id": "lfd_gym/SitUpJoint-v0"}],
              "shapings": [{"name": "none"}], "seeds": 2,
              "learners": [{"name": "pi2", "steps": 100, "kwargs": {"init": "zero"}}]}  # fmt: skip
    keys = [c.key for c in expand(load_config(config))]
    assert len(keys) == 2
    m = {"success_rate": 0.0, "return": 0.0, "auc": 0.0, "train_steps": 100,
         "train_episodes": 1, "steps_to_first_success": None,
         "episodes_to_first_success": None, "cpu_time_s": 1.0}  # fmt: skip
    rows = [
        {**_store_row(key, seed, [[0, 0.0, 0.0], [100, 0.5, 0.0]], m),
         "task": "lfd_gym/SitUpJoint-v0", "learner": "pi2"}
        for seed, key in enumerate([*keys, "an-init-demo-cell-of-before"])
    ]  # fmt: skip
    with Store(tmp_path / "s.sqlite") as store:
        store.write_many(rows)
        store.set_experiment("g", config)
        table, text = report(store, "g", str(tmp_path / "out"), plots=False)
    assert table.seeds.tolist() == [2]
    assert "1 cells of this experiment in the store are not in its config's grid" in text
    meta = json.loads((tmp_path / "out" / "meta.json").read_text())
    assert meta["cells_not_in_the_grid"] == 1 and meta["cells"] == {"done": 2}
    raw = read_raw_cells(tmp_path / "out" / "cells.jsonl.gz")
    assert sorted(r["key"] for r in raw) == sorted(keys)
