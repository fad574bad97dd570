"""What a grid costs: CPU hours of a config estimated from measured cells (issue 21, item 7).

A cell's CPU time is its training plus its evaluation. From each measured cell (a store row or a
committed raw cell, ``cells.jsonl.gz``, with ``metrics.eval_cpu_time_s``) this module takes the
training CPU seconds per training step of its task x learner and the evaluation CPU seconds per
evaluation episode of its task, the medians over the cells, and prices every cell of a config as

    cpu = train_per_step(task, learner) x steps + eval_per_episode(task) x episodes x (points + 1)

(``points + 1``: the evaluation at step 0 and at each point; the evaluation cache of SAC, TD3 and
DQN before ``learning_starts`` makes this an upper bound). Cells stored before the evaluation was
timed (no ``eval_cpu_time_s``) are not used. A task x learner with no measured cell is priced at a
stated rate (``rates``: environment steps a CPU second, e.g. SB3's SAC at 50 on one core, the
issue's measurement) or listed as unpriced; a skipped cell (a learner that does not apply) costs
nothing. bc's budget is gradient steps, priced as its measured cells' are.

Hand-written: the arithmetic is this project's (no library prices an RL grid).

``python -m baselines.bench.cost CONFIG --from results/leaderboard [--rate sac=50 ...]`` prints
the table per task x learner and the total.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

__all__ = ["estimate", "measured_rates"]


def measured_rates(rows: Iterable[dict[str, Any]]) -> tuple[dict, dict]:
    """``(train, evaluation)``: median training CPU s per step per (task, learner), and median
    evaluation CPU s per episode per task, over the done rows that timed their evaluation."""
    train: dict[tuple[str, str], list[float]] = defaultdict(list)
    evals: dict[str, list[float]] = defaultdict(list)
    for r in rows:
        m, c = r.get("metrics") or {}, r.get("config") or {}
        if r.get("status") != "done" or m.get("eval_cpu_time_s") is None:
            continue
        n_evals = c["eval_episodes"] * (c["eval_points"] + 1)
        train[r["task"], r["learner"]].append(
            (m["cpu_time_s"] - m["eval_cpu_time_s"]) / max(int(c["steps"]), 1)
        )
        evals[r["task"]].append(m["eval_cpu_time_s"] / n_evals)
    return (
        {k: float(np.median(v)) for k, v in train.items()},
        {k: float(np.median(v)) for k, v in evals.items()},
    )


def estimate(
    config: Any, rows: Iterable[dict[str, Any]], rates: dict[str, float] | None = None
) -> dict[str, Any]:
    """CPU seconds of every cell of ``config`` (a :class:`~baselines.bench.config.BenchConfig`)
    priced from ``rows``; ``rates``: steps a CPU second for learners without measured cells.

    Returns ``{"cells": {(task, learner): [n, cpu_s]}, "unpriced": {(task, learner): n},
    "skipped": n, "total_s": float}``.
    """
    from baselines.bench.cells import applicability
    from baselines.bench.config import expand
    from baselines.bench.runner import task_facts

    train, evals = measured_rates(rows)
    rates = rates or {}
    cells = expand(config)
    facts = task_facts(cells)
    priced: dict[tuple[str, str], list[float]] = {}
    unpriced: dict[tuple[str, str], int] = defaultdict(int)
    skipped = 0
    for cell in cells:
        space, has_index = facts[cell.task_key]
        if applicability(cell, space, has_index) is not None:
            skipped += 1
            continue
        k = (cell.task, cell.learner)
        per_step = train.get(k)
        if per_step is None and cell.learner in rates:
            per_step = 1.0 / rates[cell.learner]
        if per_step is None or cell.task not in evals:
            unpriced[k] += 1
            continue
        cpu = per_step * cell.steps + evals[cell.task] * cell.eval_episodes * (cell.eval_points + 1)
        n, s = priced.get(k, [0, 0.0])
        priced[k] = [n + 1, s + cpu]
    return {
        "cells": priced,
        "unpriced": dict(unpriced),
        "skipped": skipped,
        "total_s": float(sum(s for _, s in priced.values())),
    }


def main(argv: Sequence[str] | None = None) -> dict[str, Any]:
    """``python -m baselines.bench.cost CONFIG --from DIR [...] [--rate LEARNER=STEPS_S]``."""
    import argparse
    import os

    from baselines.bench.config import load_config
    from baselines.bench.configs import resolve
    from baselines.bench.store import RAW_CELLS, read_raw_cells

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("config", help="a shipped config's name or a YAML file")
    p.add_argument(
        "--from", dest="sources", nargs="+", required=True, metavar="RESULTS_DIR",
        help="results folders whose raw cells (cells.jsonl.gz) give the rates",
    )  # fmt: skip
    p.add_argument(
        "--rate", action="append", default=[], metavar="LEARNER=STEPS_PER_S",
        help="training steps a CPU second for a learner without measured cells",
    )  # fmt: skip
    args = p.parse_args(argv)
    rates = {}
    for item in args.rate:
        name, sep, value = item.partition("=")
        try:
            rates[name] = float(value) if sep else float("nan")
        except ValueError:
            rates[name] = float("nan")
        if not rates[name] > 0:
            p.error(f"--rate must be LEARNER=STEPS_PER_S with a positive number, got {item!r}")
    rows: list[dict[str, Any]] = []
    for d in args.sources:
        if not os.path.isfile(os.path.join(d, RAW_CELLS)):
            p.error(f"--from: {d!r} has no {RAW_CELLS} (a results folder with committed raw cells)")
        rows += read_raw_cells(os.path.join(d, RAW_CELLS))
    config = load_config(resolve(args.config))
    est = estimate(config, rows, rates)
    print(f"{config.experiment}: estimated CPU hours per task x learner (cells)")
    print("| task | learner | cells | CPU h |\n|---|---|---:|---:|")
    for (task, learner), (n, s) in est["cells"].items():
        print(f"| {task} | {learner} | {n} | {s / 3600:.2f} |")
    for (task, learner), n in est["unpriced"].items():
        print(f"| {task} | {learner} | {n} | no measured cell, no --rate |")
    print(f"\ntotal {est['total_s'] / 3600:.2f} CPU h ({est['skipped']} cells skipped, free)")
    return est


if __name__ == "__main__":
    main()
