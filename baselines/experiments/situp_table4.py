"""Sit-up learning speed with and without sub-goal rewards: Table IV of the paper, with more runs.

Protocol (Section IV-A1): tabular Q-learning (Eq. (1), alpha 0.25, lambda 0.9, epsilon 0.5) on
``SitUp-v0`` (unsupported); a run ends after 3 consecutive successful episodes (converged) or 40
episodes (failed); learning speed = episodes per run. Sub-goal rewards of Eqs. (2)-(4) in the
paper's form (``mode="paper"``) from the medoid of 10 supported demonstrations, with c^E and c^T
set once from those demonstrations (``situp_subgoals.reference_and_scales``). Every condition uses
the same reference, scales, environment and learner seeds (run i: ``QLearning(seed=i)``); nothing
is tuned per condition. The paper's Table IV (10 runs each) is printed beside ours. A fifth row,
``phase-likelihood``, is ours: the multi-phase paper's STARHMM phase model (Section III-B) fitted
on the same supported demonstrations, its sub-goal value the expected progress along the
demonstrated phases (``reward_shaping.PhaseLikelihoodShaping``). The machinery is shared with the
walk (``baselines.experiments.learning_speed``).

The table also gives, against no sub-goal reward, the probability of improvement and the
Mann-Whitney U p-value per reward (at the paper's 10 runs and at all runs), and the oracle floor
(``baselines.experiments.floor``): the episodes a learner that knows the answer from its first
episode takes under the same protocol. ``--convergence greedy`` counts greedy evaluation
episodes instead of the exploring ones (the paper does not say which it did); ``--mode
potential`` runs the potential-based form of every sub-goal reward instead of Eqs. (2)-(4).

Usage: ``python -m baselines.experiments.situp_table4 [--runs 100] [--workers 2]
[--convergence exploring|greedy] [--mode paper|potential] [--conditions ...] [--out DIR]``
"""

from __future__ import annotations

import argparse
import os
import time
from collections.abc import Sequence
from dataclasses import replace

import pandas as pd

from baselines import references
from baselines.experiments.learning_speed import (
    Protocol,
    add_protocol_arguments,
    chosen_conditions,
    floor_note,
    floor_with_simulation,
    markdown_table,
    run_all,
    summarise,
)
from baselines.experiments.situp_subgoals import ENV_ID, reference_and_scales
from baselines.results import atomic_write_text, write_meta

#: Table IV of the paper: average episodes, successful runs (of 10), runs under 14 episodes.
PAPER_TABLE4 = {
    "none": (18.0, 10, 2),
    "pts-lcs": (14.3, 9, 8),
    "euclidean": (19.9, 8, 4),
    "time-warping": (16.9, 10, 4),
}
#: The rewards of the table: the paper's four, and the phase-likelihood reward (ours).
CONDITIONS = (*PAPER_TABLE4, "phase-likelihood")
N_CONSECUTIVE = 3
MAX_EPISODES = 40
FAST = 14  # episodes: the paper's "under 14 episodes" column
PROTOCOL = Protocol(ENV_ID, n_consecutive=N_CONSECUTIVE, max_episodes=MAX_EPISODES, fast=FAST)


def _markdown(summaries: dict[int, pd.DataFrame], floor: dict, protocol: Protocol) -> str:
    reading = {
        "exploring": "a run converges after 3 consecutive successful (epsilon-greedy) episodes",
        "greedy": "a run converges once 3 consecutive greedy evaluation episodes (one after each "
        "learning episode, not counted) succeed",
    }[protocol.convergence]
    lines = [
        "# Sit-up learning speed (Table IV of the phase transfer sequence paper)",
        "",
        f"Q-learning on `{ENV_ID}`; {reading} and fails at {MAX_EPISODES} episodes (failed "
        "runs count 40). 95% bootstrap CI of the mean; P(faster than none) = probability that a "
        "run of the reward takes fewer episodes than a run of none (ties half), Mann-Whitney U "
        "two-sided p against none. Paper: 10 runs each. Sub-goal rewards in "
        + (
            '`mode="paper"` (Eqs. 2-4 as written).'
            if protocol.mode == "paper"
            else "`mode=\"potential\"` (gamma g(s') - g(s), ours; the paper's numbers are for "
            "Eq. 3)."
        )
        + " phase-likelihood (ours, not in the paper): a STARHMM fitted on the supported "
        "demonstrations, g = expected progress along their phases.",
    ]
    for n_runs, summary in summaries.items():
        lines += [
            "",
            f"## {n_runs} runs per reward (seeds 0..{n_runs - 1})",
            "",
            *markdown_table(summary, FAST, PAPER_TABLE4["none"][0], floor),
        ]
    lines += [
        "",
        '"faster than none?" (ours): yes if the condition\'s CI lies wholly below the no-shaping '
        "mean, no if wholly above, else not significant.",
        "",
        floor_note(floor, protocol),
    ]
    return "\n".join(lines) + "\n"


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="results/situp_table4")
    parser.add_argument("--runs", type=int, default=50)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--demo-seed", type=int, default=0)
    add_protocol_arguments(parser, oracle_runs=500, floor_seeds=50, conditions=CONDITIONS)
    args = parser.parse_args(argv)  # fmt: skip
    t0 = time.perf_counter()
    protocol = replace(PROTOCOL, convergence=args.convergence, mode=args.mode)
    conditions = chosen_conditions(args.conditions, CONDITIONS)
    supported, ref_index, scales = reference_and_scales(args.supported, args.demo_seed)
    reference = supported[ref_index].sensor_trace
    demos = references.phase_traces(supported)
    runs = run_all(
        protocol, conditions, args.runs, reference, scales, args.workers, args.quiet, demos
    )
    floor = floor_with_simulation(
        protocol, args.floor_seeds, args.oracle_runs, args.workers, args.quiet
    )
    sizes = sorted({min(10, args.runs), args.runs})
    summaries = {n: summarise(runs[runs.seed < n], conditions, FAST, PAPER_TABLE4) for n in sizes}
    summary = summaries[args.runs]
    os.makedirs(args.out, exist_ok=True)
    atomic_write_text(os.path.join(args.out, "runs.csv"), runs.to_csv(index=False))
    atomic_write_text(os.path.join(args.out, "table4.csv"), summary.to_csv(index=False))
    text = _markdown(summaries, floor, protocol)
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
            "mode": args.mode,
            "convergence": args.convergence,
            "conditions": list(conditions),
            "n_supported": args.supported,
            "phase_model_demos": len(demos),
            "floor": floor,
        },
    )
    print(text)


if __name__ == "__main__":
    main()
