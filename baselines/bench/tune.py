"""Tune an SB3 learner once per task, on the unshaped task only, with Optuna (issue 21, item 1).

A study is Optuna's TPE sampler (seeded) over a small search space per algorithm (a subset of
rl-zoo3's ``sample_ppo_params`` / ``sample_sac_params`` ranges), ``trials`` trials of
``steps`` environment steps each, every trial one cell of the grid run by
:func:`baselines.bench.cells.run_cell` (shaping ``none``, the same evaluation as the leaderboard,
training seeds ``seeds``), so a trial's number is one a leaderboard row would show. The
objective is the mean over the training seeds of the area under the normalised-score curve
(``lfd_gym.scores``: the evaluation episodes' final task progress between a random policy and
the demonstrator) over the budget: it rewards learning early as well as ending high, the
"learns faster" a shaping ablation asks about. Trials that fail score -inf (and say why in the
record).

The record (``<out>/<algo>-<task>.json``): the search space, every trial's parameters, objective,
per-seed final score and AUC and CPU time, the best trial, the budget, the seeds and the
versions; :func:`yml_entry` turns the best parameters into the lines of an rl-zoo3 entry.
The same hyperparameters then serve every shaping and demonstration use of that task.

Hand-written: the study loop is Optuna's; only the search space and the objective (the grid's
own cells) are this project's. rl-zoo3's ``--optimize`` would train with its own evaluation
callback, not the grid's evaluation, and cannot read our tasks' graded score.
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

__all__ = ["SEARCH_SPACES", "objective_of", "tune", "yml_entry"]

#: Per algorithm, the hyperparameters a trial draws: (kind, choices or (low, high)).
SEARCH_SPACES: dict[str, dict[str, tuple[str, Any]]] = {
    "ppo": {
        "learning_rate": ("log", (3e-5, 3e-3)),
        "n_steps": ("choice", (128, 256, 512, 1024)),
        "batch_size": ("choice", (32, 64, 128)),
        "n_epochs": ("choice", (5, 10, 20)),
        "gamma": ("choice", (0.95, 0.98, 0.99)),
        "gae_lambda": ("choice", (0.9, 0.95, 0.98)),
        "ent_coef": ("log", (1e-7, 1e-2)),
        "clip_range": ("choice", (0.1, 0.2, 0.3)),
        "log_std_init": ("choice", (-2.0, -1.0, 0.0)),
    },
    "sac": {
        "learning_rate": ("log", (1e-4, 3e-3)),
        "batch_size": ("choice", (64, 128, 256)),
        "gamma": ("choice", (0.95, 0.98, 0.99)),
        "tau": ("choice", (0.005, 0.01, 0.02)),
        "train_freq": ("choice", (1, 4, 8)),
        "learning_starts": ("choice", (100, 500, 1000)),
        # no log_std_init: SB3's SAC actor reads it only with gSDE (use_sde), which these
        # entries do not use, so a draw of it would change nothing
    },
}


def _suggest(trial: Any, algo: str, discrete: bool) -> dict[str, Any]:
    """The trial's draw from :data:`SEARCH_SPACES` (no ``log_std_init`` for a Discrete action
    space, whose policy has no Gaussian)."""
    params: dict[str, Any] = {}
    for name, (kind, values) in SEARCH_SPACES[algo].items():
        if discrete and name == "log_std_init":
            continue
        if kind == "log":
            params[name] = trial.suggest_float(name, *values, log=True)
        else:
            params[name] = trial.suggest_categorical(name, list(values))
    return params


def overrides(algo: str, params: dict[str, Any]) -> dict[str, Any]:
    """``make_model`` overrides for a trial's ``params`` (``log_std_init`` goes into
    ``policy_kwargs``, with the yml's network; PPO's batch is at most its rollout)."""
    out = dict(params)
    if algo == "ppo":
        out["batch_size"] = min(int(out["batch_size"]), int(out["n_steps"]))
    if "log_std_init" in out:  # PPO on a Box task (a Discrete one, and SAC: the yml's)
        arch = "dict(pi=[256, 256], vf=[256, 256])"
        out["policy_kwargs"] = (
            f"dict(log_std_init={out.pop('log_std_init')}, ortho_init=False, "
            f"activation_fn=nn.ReLU, net_arch={arch})"
        )
    return out


def objective_of(rows: Sequence[dict[str, Any]], task: str) -> dict[str, Any]:
    """The objective of a trial from its cells' store rows: the mean AUC of the normalised
    score (the curve's progress column, ``lfd_gym.scores.normalized_score``) and the per-seed
    final scores and AUCs; -inf if a cell failed."""
    from lfd_gym.scores import normalized_score

    aucs, finals = [], []
    for row in rows:
        if row["status"] != "done":
            last = (row.get("traceback") or "").strip().splitlines()[-1:] or ["failed"]
            return {"value": -np.inf, "error": last[0]}
        curve = np.array([[c[0], c[3]] for c in row["curve"]], dtype=float)
        score = normalized_score(task, curve[:, 1])
        aucs.append(float(np.trapezoid(score, curve[:, 0] / curve[-1, 0])))
        finals.append(float(score[-1]))
    return {"value": float(np.mean(aucs)), "auc": aucs, "final_score": finals}


def tune(
    algo: str,
    task: str,
    *,
    trials: int,
    steps: int,
    seeds: Sequence[int] = (0,),
    sampler_seed: int = 0,
    eval_episodes: int = 5,
    eval_points: int = 5,
    out: str | None = None,
    quiet: bool = False,
) -> dict[str, Any]:
    """Run the study (see the module docstring) and return its record (also written to
    ``out/<algo>-<task>.json`` when ``out`` is given)."""
    try:
        import optuna
    except ImportError:
        raise ImportError("tuning needs Optuna: pip install 'lfd-gym[tune]'") from None

    from baselines.bench.cells import run_cell
    from baselines.bench.config import expand, load_config
    from baselines.results import versions
    from lfd_gym.progress import progress
    from lfd_gym.scores import REF_RANDOM

    if algo not in SEARCH_SPACES:
        raise ValueError(f"algo: expected one of {sorted(SEARCH_SPACES)}, got {algo!r}")
    if task not in REF_RANDOM:
        raise ValueError(f"task: expected an lfd-gym id with a graded score {sorted(REF_RANDOM)}")
    for name, v in (("trials", trials), ("steps", steps), ("eval_episodes", eval_episodes)):
        if not isinstance(v, int) or isinstance(v, bool) or v < 1:
            raise ValueError(f"{name}: expected a positive int, got {v!r}")
    if not seeds:
        raise ValueError("seeds: expected at least one training seed")
    import gymnasium as gym

    import lfd_gym  # noqa: F401

    env = gym.make(task)
    discrete = isinstance(env.action_space, gym.spaces.Discrete)
    env.close()
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    sampler = optuna.samplers.TPESampler(seed=sampler_seed, n_startup_trials=min(4, trials))
    study = optuna.create_study(direction="maximize", sampler=sampler)
    records: list[dict[str, Any]] = []
    t0 = time.perf_counter()
    for _ in progress(range(trials), desc=f"tune {algo} {task}", unit="trial", quiet=quiet):
        trial = study.ask()
        params = _suggest(trial, algo, discrete)
        config = load_config(
            {
                "experiment": f"tune-{algo}",
                "tasks": [{"id": task}],
                "shapings": [{"name": "none"}],
                "learners": [{"name": algo, "steps": steps, "kwargs": overrides(algo, params)}],
                "seeds": list(seeds),
                "evaluation": {"episodes": eval_episodes, "points": eval_points},
            }
        )
        c0 = time.process_time()
        rows = [run_cell({"cell": cell, "reference": None}) for cell in expand(config)]
        result = objective_of(rows, task)
        study.tell(trial, result["value"] if np.isfinite(result["value"]) else float("-inf"))
        records.append(
            {"number": trial.number, "params": params, **result,
             "cpu_time_s": round(time.process_time() - c0, 1)}
        )  # fmt: skip
    finite = [r for r in records if np.isfinite(r["value"])]
    best = max(finite, key=lambda r: r["value"]) if finite else None
    record = {
        "algo": algo,
        "task": task,
        "objective": "mean over training seeds of the area under the normalised-score curve "
        "(lfd_gym.scores; evaluation as lfd-bench's cells), unshaped task",
        "sampler": f"optuna TPESampler(seed={sampler_seed}, n_startup_trials="
        f"{min(4, trials)}), optuna {optuna.__version__}",
        "trials": trials,
        "steps": steps,
        "seeds": list(seeds),
        "evaluation": {"episodes": eval_episodes, "points": eval_points},
        "search_space": {k: [kind, list(v)] for k, (kind, v) in SEARCH_SPACES[algo].items()},
        "records": records,
        "best": best,
        "wall_time_s": round(time.perf_counter() - t0, 1),
        "versions": versions(),
    }
    if out is not None:
        os.makedirs(out, exist_ok=True)
        name = f"{algo}-{task.split('/')[-1]}.json"
        with open(os.path.join(out, name), "w") as f:
            json.dump(record, f, indent=1, default=float)
            f.write("\n")
    return record


def yml_entry(record: dict[str, Any]) -> dict[str, Any]:
    """The best trial's ``make_model`` overrides (for the task's rl-zoo3 yml entry)."""
    if not record.get("best"):
        raise ValueError("record: no trial finished, so there is no best entry")
    return overrides(record["algo"], record["best"]["params"])


def main(argv: Sequence[str] | None = None) -> dict[str, Any]:
    """``python -m baselines.bench.tune ALGO TASK --trials N --steps S [--seeds 0 1]``."""
    import argparse
    import shlex
    import sys

    from baselines.results import portable_command

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("algo", choices=sorted(SEARCH_SPACES))
    parser.add_argument("task")
    parser.add_argument("--trials", type=int, required=True)
    parser.add_argument("--steps", type=int, required=True, help="environment steps a trial")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0], help="training seeds")
    parser.add_argument("--sampler-seed", type=int, default=0)
    parser.add_argument("--out", default="baselines/hyperparams/tuning")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)
    record = tune(
        args.algo, args.task, trials=args.trials, steps=args.steps, seeds=args.seeds,
        sampler_seed=args.sampler_seed, out=None, quiet=args.quiet,
    )  # fmt: skip
    argv_used = sys.argv[1:] if argv is None else list(argv)
    record["command"] = portable_command(
        shlex.join(["python", "-m", "baselines.bench.tune", *argv_used])
    )
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, f"{args.algo}-{args.task.split('/')[-1]}.json")
    with open(path, "w") as f:
        json.dump(record, f, indent=1, default=float)
        f.write("\n")
    best = record["best"]
    print(f"{args.algo} {args.task}: best objective {best['value'] if best else None} -> {path}")
    return record


if __name__ == "__main__":
    main()
