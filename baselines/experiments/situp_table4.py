"""Sit-up learning speed with and without sub-goal rewards: Table IV of the paper, with more runs.

Protocol (Section IV-A1): tabular Q-learning (Eq. (1), alpha 0.25, lambda 0.9, epsilon 0.5) on
``SitUp-v0`` (unsupported); a run ends after 3 consecutive successful episodes (converged) or 40
episodes (failed); learning speed = episodes per run. Sub-goal rewards of Eqs. (2)-(4) in the
paper's form (``mode="paper"``) from the medoid of 10 supported demonstrations, with c^E and c^T
set once from those demonstrations (``situp_subgoals.reference_and_scales``). Every condition uses
the same reference, scales, environment and learner seeds (run i: ``QLearning(seed=i)``); nothing
is tuned per condition. The paper's Table IV (10 runs each) is printed beside ours. The machinery
is shared with the walk (``baselines.experiments.learning_speed``).

Usage: ``python -m baselines.experiments.situp_table4 [--runs 50] [--workers 2]``
"""

from __future__ import annotations

import argparse
import os
import time
from collections.abc import Sequence

import pandas as pd

from baselines.experiments.learning_speed import Protocol, markdown_table, run_all, summarise
from baselines.experiments.situp_subgoals import ENV_ID, reference_and_scales
from baselines.results import atomic_write_text, write_meta

#: Table IV of the paper: average episodes, successful runs (of 10), runs under 14 episodes.
PAPER_TABLE4 = {
    "none": (18.0, 10, 2),
    "pts-lcs": (14.3, 9, 8),
    "euclidean": (19.9, 8, 4),
    "time-warping": (16.9, 10, 4),
}
CONDITIONS = tuple(PAPER_TABLE4)
N_CONSECUTIVE = 3
MAX_EPISODES = 40
FAST = 14  # episodes: the paper's "under 14 episodes" column
PROTOCOL = Protocol(ENV_ID, n_consecutive=N_CONSECUTIVE, max_episodes=MAX_EPISODES, fast=FAST)


def _markdown(summary: pd.DataFrame, n_runs: int) -> str:
    lines = [
        "# Sit-up learning speed (Table IV of the phase transfer sequence paper)",
        "",
        f"Q-learning on `{ENV_ID}`, {n_runs} runs per reward (seeds 0..{n_runs - 1}), a run "
        f"converges after {N_CONSECUTIVE} consecutive successes and fails at {MAX_EPISODES} "
        "episodes (failed runs count 40). 95% bootstrap CI of the mean. Paper: 10 runs each.",
        "",
        *markdown_table(summary, FAST, PAPER_TABLE4["none"][0]),
        "",
        '"faster than none?" (ours): yes if the condition\'s CI lies wholly below the no-shaping '
        "mean, no if wholly above, else not significant.",
    ]
    return "\n".join(lines) + "\n"


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="results/situp_table4")
    parser.add_argument("--runs", type=int, default=50)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--demo-seed", type=int, default=0)
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    supported, ref_index, scales = reference_and_scales(10, args.demo_seed)
    reference = supported[ref_index].sensor_trace
    runs = run_all(PROTOCOL, CONDITIONS, args.runs, reference, scales, args.workers, args.quiet)
    summary = summarise(runs, CONDITIONS, FAST, PAPER_TABLE4)
    os.makedirs(args.out, exist_ok=True)
    atomic_write_text(os.path.join(args.out, "runs.csv"), runs.to_csv(index=False))
    atomic_write_text(os.path.join(args.out, "table4.csv"), summary.to_csv(index=False))
    text = _markdown(summary, args.runs)
    atomic_write_text(os.path.join(args.out, "table4.md"), text)
    write_meta(
        args.out,
        seeds=list(range(args.runs)),
        wall_time_s=time.perf_counter() - t0,
        extra={
            "env_id": ENV_ID,
            "demo_seed": args.demo_seed,
            "reference_index": ref_index,
            **scales,
            "mode": "paper",
        },
    )
    print(text)


if __name__ == "__main__":
    main()
