"""A tiny grid end to end: the same results with 1 and 2 workers and on a local Ray instance,
skipped cells with reasons, the report and the CLI."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

from baselines.bench.cells import TIMING_METRICS as TIMING
from baselines.bench.cli import main
from baselines.bench.config import load_config
from baselines.bench.report import report
from baselines.bench.runner import run
from baselines.bench.store import Store

TINY = {
    "experiment": "tiny",
    "tasks": [{"id": "lfd_gym/SitUpJoint-v0"}, {"id": "lfd_gym/AppleReach-v0"}],
    "shapings": [{"name": "none"}, {"name": "euclidean", "modes": ["potential"]}],
    "learners": [
        {"name": "random", "steps": 30},
        {"name": "ppo", "steps": 64,
         "kwargs": {"n_steps": 32, "batch_size": 32, "n_epochs": 1, "normalize": False}},
        {"name": "dqn", "steps": 10},
    ],
    "seeds": 2,
    "evaluation": {"episodes": 1, "points": 2},
    "reference": {"n_demos": 3},
}  # fmt: skip


def _results(store: Store) -> dict:
    """Everything a cell computed, except its timings."""
    df = store.frame("tiny")
    out = {}
    for r in df.itertuples():
        metrics = {k: v for k, v in (r.metrics or {}).items() if k not in TIMING}
        out[r.key] = (r.status, r.reason, json.dumps(metrics, sort_keys=True), json.dumps(r.curve))
    return out


@pytest.fixture(scope="module")
def one_worker(tmp_path_factory):
    path = tmp_path_factory.mktemp("one") / "s.sqlite"
    with Store(path) as store:
        summary = run(load_config(TINY), store, workers=1, quiet=True)
        return summary, _results(store), path


def test_grid_runs_and_skips_with_reasons(one_worker):
    summary, results, _ = one_worker
    # 2 tasks x 2 conditions x 3 learners x 2 seeds
    assert summary["total"] == 24
    assert summary["failed"] == 0
    reasons = {r[1] for r in results.values() if r[0] == "skipped"}
    assert "DQN needs a Discrete action space, not Box" in reasons
    # AppleReach-v0 has shaping cells too: its references come from the human demonstrations
    # replayed through the env (issue 20, item 5)
    assert not any("AppleReach-v0" in r for r in reasons)
    # SitUpJoint and AppleReach: random and ppo, both conditions
    assert summary["done"] == 2 * 2 * 2 + 2 * 2 * 2
    for status, _, metrics, curve in results.values():
        if status == "done":
            m, c = json.loads(metrics), json.loads(curve)
            assert [p[0] for p in c] == [0, 32, 64] or [p[0] for p in c] == [0, 15, 30]
            assert 0.0 <= m["success_rate"] <= 1.0 and 0.0 <= m["auc"] <= 1.0


@pytest.mark.slow
def test_two_workers_give_the_same_results(one_worker, tmp_path):
    _, results, _ = one_worker
    with Store(tmp_path / "s.sqlite") as store:
        run(load_config(TINY), store, workers=2, quiet=True)
        assert _results(store) == results


@pytest.mark.slow
def test_ray_backend_gives_the_same_results(one_worker, tmp_path):
    ray = pytest.importorskip("ray")
    _, results, _ = one_worker
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        with Store(tmp_path / "s.sqlite") as store:
            run(load_config(TINY), store, backend="ray", quiet=True)
            assert _results(store) == results
    finally:
        ray.shutdown()


def test_shaping_changes_training_not_evaluation_seeds(one_worker):
    _, results, path = one_worker
    with Store(path) as store:
        df = store.frame("tiny")
    ppo = df[(df.learner == "ppo") & (df.task == "lfd_gym/SitUpJoint-v0") & (df.seed == 0)]
    by = {r.shaping: r for r in ppo.itertuples()}
    # evaluation at step 0 (untrained policy, same seed, same eval seeds) is identical ...
    assert by["none"].curve[0] == by["euclidean"].curve[0]
    # ... and the shaped reward changes what PPO learns
    assert by["none"].curve[-1] != by["euclidean"].curve[-1]


def test_report_and_cli(one_worker, tmp_path, capsys):
    _, _, path = one_worker
    with Store(path) as store:
        table, text = report(store, "tiny", str(tmp_path / "out"), reps=200)
    assert set(table.task) == {"lfd_gym/SitUpJoint-v0", "lfd_gym/AppleReach-v0"}
    row = table[(table.learner == "ppo") & (table.shaping == "euclidean [potential]")].iloc[0]
    assert 0.0 <= row.poi_low <= row.poi <= row.poi_high <= 1.0
    assert "## Skipped cells" in text and "DQN needs a Discrete" in text
    for name in ("leaderboard.md", "leaderboard.csv", "power.csv", "curves.csv", "skipped.csv",
                 "meta.json",
                 "SitUpJoint-v0_intervals.png", "SitUpJoint-v0_profiles.png",
                 "SitUpJoint-v0_curves.png"):  # fmt: skip
        assert os.path.getsize(tmp_path / "out" / name) > 0, name
    meta = json.loads((tmp_path / "out" / "meta.json").read_text())
    assert meta["cells"] == {"done": 16, "skipped": 8}  # the AppleReach shaping cells run
    assert "minimal detectable difference" in meta["power"]
    power = (tmp_path / "out" / "power.csv").read_text()
    assert power.startswith("task,learner,measure,seeds,")
    assert "Power (minimal detectable difference from `none`):" in text
    assert "ppo: with 2 seeds per condition" in text
    assert main(["report", "tiny", "--store", str(path), "--out", str(tmp_path / "o2"),
                 "--reps", "100", "--no-plots"]) == 0  # fmt: skip
    assert "lfd_gym/SitUpJoint-v0" in capsys.readouterr().out
    assert main(["report", "nope", "--store", str(path)]) == 2
    assert "stored experiments: tiny" in capsys.readouterr().err
    assert main(["list", "--store", str(path)]) == 0
    out = capsys.readouterr().out
    assert "lfd_gym/WalkJoint-v0" in out and "situp-table4" in out and "tiny: 16 done" in out


def test_cli_run_meta_counts_the_cells_it_ran(one_worker, tmp_path, capsys):
    # a second `lfd-bench run` of a finished grid runs nothing: its meta says so
    _, _, path = one_worker
    config = tmp_path / "tiny.yaml"
    config.write_text(json.dumps({**TINY, "output": str(tmp_path / "rerun")}))
    assert main(["run", str(config), "--store", str(path), "--workers", "1", "--quiet"]) == 0
    assert "0 done" in capsys.readouterr().out
    meta = json.loads((tmp_path / "rerun" / "meta.json").read_text())
    assert meta["cells_run_now"] == 0 and meta["cells_already_in_store"] == 24  # 12 + 12 skipped
    assert meta["wall_time_s"] == pytest.approx(
        meta["run_wall_time_s"] + meta["report_wall_time_s"], abs=2e-3
    )
    assert meta["cell_wall_time_s_total"] > meta["run_wall_time_s"]


def test_cli_rejects_a_bad_config(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("experiment: x\ntasks: all\nshapings: all\nlearners: [{name: ppo}]\nseeds: 1\n")
    assert main(["run", str(bad), "--store", str(tmp_path / "s.sqlite")]) == 2
    err = capsys.readouterr().err
    assert "learners.0.steps: Field required" in err
    assert not (tmp_path / "s.sqlite").exists()  # nothing ran


def test_auc_and_first_success_are_consistent(one_worker):
    _, results, _ = one_worker
    for status, _, metrics, curve in results.values():
        if status != "done":
            continue
        m, c = json.loads(metrics), np.array(json.loads(curve))
        expected = np.trapezoid(c[:, 1], c[:, 0] / c[-1, 0])
        assert m["auc"] == pytest.approx(expected)
        if m["steps_to_first_success"] is not None:
            assert 0 < m["steps_to_first_success"] <= m["train_steps"]


@pytest.mark.slow
def test_qlearning_cells_reproduce_the_table4_runs(tmp_path):
    """A tabular-Q cell is the paper experiment's run: same reference, scales and seeds give the
    episodes of ``results/situp_table4/runs.csv`` (written by ``baselines.experiments``)."""
    import pandas as pd

    runs = pd.read_csv(
        os.path.join(os.path.dirname(__file__), "../../results/situp_table4/runs.csv")
    )
    config = {
        "experiment": "t4",
        "tasks": [{"id": "lfd_gym/SitUp-v0"}],
        "shapings": [{"name": "none"}, {"name": "pts-lcs"}, {"name": "euclidean"}],
        "learners": [{"name": "qlearning", "steps": 80, "kwargs": {"n_consecutive": 3}}],
        "seeds": [0, 3],
        "evaluation": {"episodes": 1, "points": 1},
    }
    with Store(tmp_path / "s.sqlite") as store:
        run(load_config(config), store, workers=1, quiet=True)
        df = store.frame("t4")
    ours = {(r.shaping, r.seed): r.metrics["train_episodes"] for r in df.itertuples()}
    theirs = runs.set_index(["condition", "seed"]).episodes
    assert ours == {k: int(theirs[k]) for k in ours}


def test_reproduce_calls_the_experiments_main(monkeypatch):
    import sys

    from baselines.experiments import apple, situp_table4

    seen = {}
    monkeypatch.setattr(situp_table4, "main", lambda: seen.update(t4=list(sys.argv[1:])))
    monkeypatch.setattr(apple, "main", lambda argv=None: seen.update(apple=list(argv)))
    assert main(["reproduce", "situp-table4", "--runs", "10"]) == 0
    assert main(["reproduce", "apple-table1", "--seeds", "0", "1"]) == 0
    assert seen == {"t4": ["--runs", "10"], "apple": ["table1", "--seeds", "0", "1"]}


def test_tensorboard_directory_gets_sb3_logs(tmp_path):
    pytest.importorskip("tensorboard")
    config = {
        **TINY,
        "experiment": "tb",
        "tasks": [{"id": "lfd_gym/SitUpJoint-v0"}],
        "shapings": [{"name": "none"}],
        "learners": [TINY["learners"][1]],
        "seeds": 1,
    }
    with Store(tmp_path / "s.sqlite") as store:
        summary = run(load_config(config), store, workers=1, quiet=True, tensorboard=str(tmp_path))
    assert summary["done"] == 1
    events = [f for _, _, files in os.walk(tmp_path) for f in files if "tfevents" in f]
    assert events


@pytest.mark.slow
def test_greedy_cells_reproduce_qlearning_run_greedy(tmp_path):
    """``kwargs: {convergence: greedy}``: a tabular-Q cell is ``QLearning.run(convergence=
    "greedy")`` on the experiments' shaped env (same reference, scales, phase model, seeds)."""
    from baselines.bench.reference import build_reference, cached_phase_traces
    from baselines.experiments.learning_speed import Protocol, make_env
    from baselines.qlearning import GAMMA, QLearning

    task, seeds = "lfd_gym/SitUp-v0", [0, 3]
    shapings = ["none", "pts-lcs", "phase-likelihood"]
    config = {
        "experiment": "greedy",
        "tasks": [{"id": task}],
        "shapings": [{"name": s} for s in shapings],
        "learners": [{"name": "qlearning", "steps": 80,
                      "kwargs": {"n_consecutive": 3, "convergence": "greedy"}}],
        "seeds": seeds,
        "evaluation": {"episodes": 1, "points": 1},
    }  # fmt: skip
    with Store(tmp_path / "s.sqlite") as store:
        summary = run(load_config(config), store, workers=1, quiet=True)
        df = store.frame("greedy")
    assert summary["done"] == len(shapings) * len(seeds)
    ours = {(r.shaping, r.seed): (r.metrics["train_episodes"], r.metrics["converged"])
            for r in df.itertuples()}  # fmt: skip
    ref = build_reference(task, 10, 0)
    protocol = Protocol(task, 3, 40, 14, convergence="greedy")
    demos = cached_phase_traces(task, 10, 0)
    theirs, exploring = {}, {}
    for shaping in shapings:
        for seed in seeds:
            for reading, out in (("greedy", theirs), ("exploring", exploring)):
                if reading == "exploring" and shaping != "none":
                    continue
                env = make_env(protocol, shaping, ref["reference"], ref["scales"], demos)
                learner = QLearning(env.unwrapped.n_states, 3, seed=seed, gamma=GAMMA)
                result = learner.run(env, n_consecutive=3, max_episodes=40, convergence=reading)
                out[(shaping, seed)] = (result.episodes, result.converged)
                env.close()
    assert ours == theirs
    # the stopping rule is the greedy one, not the exploring one
    assert {k: v for k, v in ours.items() if k in exploring} != exploring
