"""The grid's price: training and evaluation rates from measured cells, priced per cell."""

from __future__ import annotations

import pytest

from baselines.bench.config import expand, load_config
from baselines.bench.cost import estimate, main, measured_rates


def _config(**over):
    cfg = {
        "experiment": "c",
        "tasks": [{"id": "lfd_gym/SitUpJoint-v0"}, {"id": "lfd_gym/SitUp-v0"}],
        "shapings": [{"name": "none"}],
        "learners": [
            {"name": "ppo", "steps": {"lfd_gym/SitUpJoint-v0": 1000}},
            {"name": "sac", "steps": 400},
        ],
        "seeds": 2,
        "evaluation": {"episodes": 4, "points": 2},
    }
    cfg.update(over)
    return load_config(cfg)


def _row(cell, cpu, eval_cpu):
    return {"status": "done", "task": cell.task, "learner": cell.learner,
            "config": cell.resolved(),
            "metrics": {"cpu_time_s": cpu, "eval_cpu_time_s": eval_cpu}}  # fmt: skip


def test_rates_are_medians_of_the_cells_training_and_evaluation():
    cells = [c for c in expand(_config()) if c.learner == "ppo"]  # 1000 steps, 4 x 3 episodes
    rows = [_row(cells[0], 22.0, 12.0), _row(cells[1], 32.0, 12.0)]
    rows.append({**rows[0], "metrics": {"cpu_time_s": 99.0}})  # no evaluation timing: unused
    rows.append({**rows[0], "status": "failed"})
    train, evals = measured_rates(rows)
    assert train == {("lfd_gym/SitUpJoint-v0", "ppo"): pytest.approx(0.015)}  # (10, 20) / 1000
    assert evals == {"lfd_gym/SitUpJoint-v0": pytest.approx(1.0)}  # 12 s / (4 x 3)


def test_a_config_is_priced_per_cell_and_says_what_it_cannot_price():
    measured = [c for c in expand(_config()) if c.learner == "ppo"]
    rows = [_row(c, 22.0, 12.0) for c in measured]  # 0.01 s a step, 1 s an episode
    bigger = _config(seeds=3, evaluation={"episodes": 2, "points": 4})
    est = estimate(bigger, rows)
    # ppo: 3 seeds x (0.01 x 1000 + 1 x 2 x 5); sac has no measured cell and no rate
    assert est["cells"] == {("lfd_gym/SitUpJoint-v0", "ppo"): [3, pytest.approx(60.0)]}
    assert est["unpriced"] == {("lfd_gym/SitUpJoint-v0", "sac"): 3}
    assert est["skipped"] == 3  # sac on the keyframe sit-up (Discrete): free
    with_rate = estimate(bigger, rows, rates={"sac": 50.0})  # 400 / 50 + 10 s evaluation
    assert with_rate["cells"][("lfd_gym/SitUpJoint-v0", "sac")] == [3, pytest.approx(54.0)]
    assert with_rate["total_s"] == pytest.approx(114.0)


def test_the_command_refuses_a_bad_rate(capsys):
    with pytest.raises(SystemExit):
        main(["quick", "--from", "results/quick", "--rate", "sac=fast"])
    assert "--rate must be LEARNER=STEPS_PER_S" in capsys.readouterr().err


def test_the_command_names_a_results_folder_without_raw_cells(tmp_path, capsys):
    with pytest.raises(SystemExit):
        main(["quick", "--from", str(tmp_path)])
    err = capsys.readouterr().err
    assert "--from" in err and str(tmp_path) in err and "cells.jsonl.gz" in err
