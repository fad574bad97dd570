"""The tuning study (baselines.bench.tune): its objective, its record, its inputs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from baselines.bench.tune import SEARCH_SPACES, objective_of, overrides, tune, yml_entry
from baselines.sb3 import check_kwargs, read_expressions
from lfd_gym.scores import REF_DEMONSTRATOR, REF_RANDOM

TASK = "lfd_gym/SitUpJoint-v0"


def _row(progress: list[float], steps: list[int]) -> dict:
    return {
        "status": "done",
        "curve": [[s, 0.0, 0.0, p] for s, p in zip(steps, progress, strict=True)],
    }


def test_the_objective_is_the_area_under_the_normalised_score():
    lo, hi = REF_RANDOM[TASK], REF_DEMONSTRATOR[TASK]
    fast = _row([lo, hi, hi], [0, 50, 100])  # at the demonstrator's progress from half-way
    slow = _row([lo, lo, hi], [0, 50, 100])  # only at the end
    got = objective_of([fast, slow], TASK)
    assert got["auc"] == pytest.approx([0.75, 0.25])
    assert got["final_score"] == pytest.approx([1.0, 1.0])
    assert got["value"] == pytest.approx(0.5)
    failed = {"status": "failed", "traceback": "Traceback ...\nValueError: boom\n"}
    assert objective_of([fast, failed], TASK) == {"value": -math.inf, "error": "ValueError: boom"}


def test_overrides_are_model_kwargs_the_grid_accepts():
    for algo in SEARCH_SPACES:
        params = {k: v[0] for k, (_, v) in SEARCH_SPACES[algo].items()}
        if algo == "ppo":
            params["n_steps"], params["batch_size"] = 128, 256
        kw = overrides(algo, params)
        check_kwargs(algo, kw)  # every name is one the learner takes
        resolved = read_expressions(kw, "kwargs")
        if algo == "ppo":
            assert resolved["policy_kwargs"]["log_std_init"] == params["log_std_init"]
            assert kw["batch_size"] == 128  # at most the rollout
        else:  # SAC's actor reads log_std_init only with gSDE: the space has no such draw
            assert "log_std_init" not in params and "policy_kwargs" not in kw


def test_every_sac_draw_reaches_the_model():
    """Each hyperparameter a SAC trial draws changes the model it builds (a draw the learner
    ignores, as log_std_init without gSDE, would only dilute the study)."""
    from baselines.sb3 import make_model

    low = {k: v[0] for k, (_, v) in SEARCH_SPACES["sac"].items()}
    high = {k: v[-1] for k, (_, v) in SEARCH_SPACES["sac"].items()}
    a = make_model("sac", "lfd_gym/SitUpJoint-v0", seed=0, overrides=overrides("sac", low))
    b = make_model("sac", "lfd_gym/SitUpJoint-v0", seed=0, overrides=overrides("sac", high))
    for name in SEARCH_SPACES["sac"]:
        got = [getattr(m, name) for m in (a, b)]
        if name == "train_freq":
            got = [f.frequency for f in got]
        if name == "learning_rate":
            got = [m.lr_schedule(1.0) for m in (a, b)]
        assert got == [low[name], high[name]], name
    with pytest.raises(ValueError, match="no trial finished"):
        yml_entry({"algo": "ppo", "best": None})


def test_bad_input_is_named():
    with pytest.raises(ValueError, match="algo"):
        tune("dqn", TASK, trials=1, steps=10)
    with pytest.raises(ValueError, match="task"):
        tune("ppo", "Hopper-v5", trials=1, steps=10)
    with pytest.raises(ValueError, match="trials"):
        tune("ppo", TASK, trials=0, steps=10)
    with pytest.raises(ValueError, match="seeds"):
        tune("ppo", TASK, trials=1, steps=10, seeds=[])


@pytest.mark.slow
def test_a_study_runs_grid_cells_and_keeps_the_best(tmp_path):
    """Two trials of PPO on the keyframe sit-up: each trial is a grid cell, the record holds
    both, the best is the one with the higher objective, and the same sampler seed draws the
    same parameters again."""
    kw = dict(trials=2, steps=64, eval_episodes=2, eval_points=1, quiet=True)
    record = tune("ppo", "lfd_gym/SitUp-v0", out=str(tmp_path), **kw)
    assert len(record["records"]) == 2 and (tmp_path / "ppo-SitUp-v0.json").exists()
    values = [r["value"] for r in record["records"]]
    assert all(np.isfinite(values))
    assert record["best"]["value"] == max(values)
    assert "log_std_init" not in record["records"][0]["params"]  # Discrete: no Gaussian
    again = tune("ppo", "lfd_gym/SitUp-v0", trials=1, steps=64, eval_episodes=2,
                 eval_points=1, quiet=True)  # fmt: skip
    assert again["records"][0]["params"] == record["records"][0]["params"]
    assert again["records"][0]["value"] == record["records"][0]["value"]


def test_headline_budgets_sit_on_the_slope():
    import pandas as pd

    from baselines.bench.calibrate import headline_budgets

    rows = []
    for seed in range(3):
        for step, score in ((0, 0.0), (100, 0.1), (200, 0.45 + 0.05 * seed), (300, 0.9)):
            rows.append(("A-v0", "ppo", "none", seed, step, score))
            rows.append(("B-v0", "ppo", "none", seed, step, score / 10))  # never reaches 0.2
            # rises to a plateau at 0.25 from step 200: the budget is where it still rises
            plateau = {0: 0.0, 100: 0.21, 200: 0.25, 300: 0.25}[step]
            rows.append(("C-v0", "ppo", "none", seed, step, plateau))
            rising = {0: 0.0, 100: 0.3, 200: 0.5, 300: 0.9}[step]  # two points on the slope
            rows.append(("D-v0", "ppo", "none", seed, step, rising))
            rows.append(("A-v0", "ppo", "pts-lcs [paper]", seed, step, 1.0))  # not the baseline
    curves = pd.DataFrame(rows, columns=["task", "learner", "shaping", "seed", "step", "score"])
    got = headline_budgets(curves).set_index("task")
    assert got.loc["A-v0", "budget"] == 200
    assert got.loc["A-v0", "mean_score"] == pytest.approx(0.5)
    assert np.isnan(got.loc["B-v0", "budget"]) and "longer budget" in got.loc["B-v0", "note"]
    assert got.loc["C-v0", "budget"] == 100
    assert got.loc["D-v0", "budget"] == 200 and got.loc["D-v0", "cheapest"] == 100
    assert got.loc["D-v0", "cheapest_mean_score"] == pytest.approx(0.3)
    assert np.isnan(got.loc["B-v0", "cheapest"])
    with pytest.raises(ValueError, match="curves"):
        headline_budgets(curves.drop(columns="score"))


def test_tuned_yml_entries_are_their_records_best_trials():
    """Every study record in baselines/hyperparams/tuning/ whose entry the yml says is tuned
    holds the yml's values (the entry cannot drift from the study that chose it)."""
    import glob
    import json
    import os

    from baselines.sb3 import HYPERPARAMS_DIR, load_hyperparams

    records = sorted(glob.glob(os.path.join(HYPERPARAMS_DIR, "tuning", "*.json")))
    assert records, "no tuning record committed"
    checked = 0
    for path in records:
        with open(path) as f:
            record = json.load(f)
        with open(os.path.join(HYPERPARAMS_DIR, f"{record['algo']}.yml")) as f:
            if f"tuning/{os.path.basename(path)}" not in f.read():
                continue  # a study whose result the yml does not (yet) use
        entry = read_expressions(load_hyperparams(record["algo"], record["task"]), "yml")
        want = read_expressions(yml_entry(record), "record")
        for key, value in want.items():
            assert entry[key] == value, (record["task"], key)
        assert entry["gamma"] == record["best"]["params"]["gamma"]
        checked += 1
    assert checked >= 1
