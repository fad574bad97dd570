"""Budgets on the slope (issue 21, item 2): where the unshaped baseline is neither at 0 nor at 1.

A calibration run is an ordinary grid (shaping ``none``, the tuned learner, a long budget, many
evaluation points); its report's ``curves.csv`` holds the normalised score of every seed at every
point. :func:`headline_budgets` reads it and, per task x learner, takes the mean over seeds at
each point and chooses the budget whose mean score is nearest :data:`TARGET` among the points
within :data:`BAND` that are still on the slope, below :data:`RISING` of the curve's best mean
(a table whose baseline starts at 0 and ends at its ceiling, or on a plateau, can tell a faster
learner only where the baseline is still rising); where no point qualifies it says why and which
way the budget must move. Beside it, ``cheapest``: the smallest budget of those qualifying points,
for a grid whose compute cannot pay for the one nearest the target (the config says which it
took). ``python -m baselines.bench.calibrate results/<run>``
prints and writes ``budgets.csv`` and ``budgets.md`` beside the curves.

Hand-written: a few lines of pandas over the report's own output.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Sequence

import numpy as np
import pandas as pd

__all__ = ["BAND", "RISING", "TARGET", "headline_budgets"]

#: The mean normalised score a headline budget aims at, and the band it must be in.
TARGET = 0.5
BAND = (0.2, 0.8)
#: A point is on the slope while its mean score is below this fraction of the curve's best.
RISING = 0.9


def headline_budgets(curves: pd.DataFrame) -> pd.DataFrame:
    """Per task x learner of ``curves`` (a report's ``curves.csv``, shaping ``none``): the
    chosen ``budget`` (steps) with its ``mean_score`` and ``seeds``, or NaN and a ``note``."""
    need = {"task", "learner", "shaping", "seed", "step", "score"}
    if not need <= set(curves.columns):
        raise ValueError(f"curves: expected a report's curves.csv with columns {sorted(need)}")
    rows = []
    base = curves[curves.shaping == "none"]
    for (task, learner), g in base.groupby(["task", "learner"], sort=True):
        mean = g.groupby("step").score.mean()
        within = mean[(mean >= BAND[0]) & (mean <= BAND[1])]
        rising = within[within < RISING * mean.max()]
        row = {
            "task": task,
            "learner": learner,
            "seeds": int(g.seed.nunique()),
            "max_step": int(mean.index.max()),
            "final_mean_score": float(mean.iloc[-1]),
        }
        if len(rising):
            step = int((rising - TARGET).abs().idxmin())
            first = int(rising.index.min())
            row.update(budget=step, mean_score=float(mean[step]), cheapest=first,
                       cheapest_mean_score=float(mean[first]), note="on the slope")  # fmt: skip
        elif len(within):
            row.update(
                budget=np.nan,
                mean_score=np.nan,
                cheapest=np.nan,
                cheapest_mean_score=np.nan,
                note=f"within {BAND} only on its plateau (best mean {mean.max():.2f}): "
                "more evaluation points on the rise",
            )
        else:
            low = bool((mean < BAND[0]).all())
            row.update(
                budget=np.nan,
                mean_score=np.nan,
                cheapest=np.nan,
                cheapest_mean_score=np.nan,
                note=(
                    f"below {BAND[0]} at every point: a longer budget (or a better learner)"
                    if low
                    else f"no point within {BAND}: the baseline jumps past it; more points"
                ),
            )
        rows.append(row)
    return pd.DataFrame(rows)


def main(argv: Sequence[str] | None = None) -> pd.DataFrame:
    """``python -m baselines.bench.calibrate RESULTS_DIR``: write and print the budgets."""
    args = list(sys.argv[1:] if argv is None else argv)
    if len(args) != 1:
        raise SystemExit("usage: python -m baselines.bench.calibrate RESULTS_DIR")
    path = os.path.join(args[0], "curves.csv")
    if not os.path.isfile(path):
        raise SystemExit(f"{path}: no curves.csv (run the calibration config first)")
    table = headline_budgets(pd.read_csv(path))
    table.to_csv(os.path.join(args[0], "budgets.csv"), index=False)
    lines = [
        "# Headline budgets from the unshaped baseline's learning curves",
        "",
        f"Per task x learner, the evaluation point whose mean normalised score over seeds is "
        f"nearest {TARGET} within {list(BAND)} while still below {RISING} of the curve's best "
        "(on the slope, not on a plateau); cheapest: the smallest budget among those points.",
        "",
        "| task | learner | seeds | budget | mean score there | cheapest (mean score) | "
        "final mean score (step) | note |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in table.itertuples():
        budget = "—" if np.isnan(r.budget) else f"{int(r.budget)}"
        score = "—" if np.isnan(r.mean_score) else f"{r.mean_score:.2f}"
        cheap = "—" if np.isnan(r.cheapest) else f"{int(r.cheapest)} ({r.cheapest_mean_score:.2f})"
        lines.append(
            f"| {r.task} | {r.learner} | {r.seeds} | {budget} | {score} | {cheap} | "
            f"{r.final_mean_score:.2f} ({r.max_step}) | {r.note} |"
        )
    curves = pd.read_csv(path)
    lines += ["", "Mean normalised score of the unshaped baseline over the seeds, per point:", ""]
    for (task, learner), g in curves[curves.shaping == "none"].groupby(["task", "learner"]):
        mean = g.groupby("step").score.mean()
        lines.append(f"- {task} {learner}: " + ", ".join(
            f"{int(k)}: {v:.2f}" for k, v in mean.items()))  # fmt: skip
    text = "\n".join(lines) + "\n"
    with open(os.path.join(args[0], "budgets.md"), "w") as f:
        f.write(text)
    print(text)
    return table


if __name__ == "__main__":
    main()
