"""Walk learning speed with and without sub-goal rewards (Section IV-A2 of the paper), more runs.

Protocol (Section IV-A2): tabular Q-learning (Eq. (1), alpha 0.25, lambda 0.9, epsilon 0.5) on
``Walk-v0`` (unsupported); a run ends after 3 consecutive successful episodes (converged) or 1000
episodes (failed, counted as 1000); learning speed = episodes per run. The paper compares the
phase-transfer-sequence sub-goal reward with no sub-goal reward (10 runs each: average 390 and
477 episodes, 9 and 10 successful runs, 4 and 1 runs under 200 episodes); we add the Euclidean
and time-warping rewards, and the phase-likelihood reward (the multi-phase paper's STARHMM,
Section III-B, fitted on the same supported walks: expected progress along their phases,
``reward_shaping.PhaseLikelihoodShaping``). Sub-goal rewards in the paper's form
(``mode="paper"``) from the medoid of 10 supported walks, c^E and c^T from them
(``references.reference_and_scales``). Every condition uses the same demonstrations, reference,
scales, environment and learner seeds.

Two state definitions, each with every reward: the paper's (the head's grid cell, 24 states),
and ``timed_state=True`` (decision index x cell, 120 states), our addition: with the paper's
state every walk of our robot that reaches the goal visits s_7 at two decisions that need
different keyframes (``WalkEnv``), so only exploration can complete it.

``--mode potential`` runs the same with the potential-based form of the sub-goal rewards;
``--convergence greedy`` counts greedy evaluation episodes instead of the exploring ones. Each
table ends with the oracle floor (``baselines.experiments.floor``).

Usage: ``python -m baselines.experiments.walk_learning [--runs 20] [--workers 2] [--mode M]
[--convergence exploring|greedy] [--conditions ...]``
"""

from __future__ import annotations

import argparse
import os
import time
from collections.abc import Sequence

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
from baselines.results import atomic_write_text, write_meta
from lfd_gym.envs.walk import WALK_PTS_CONFIG

ENV_ID = "lfd_gym/Walk-v0"
#: The paper's walk results: average episodes, successful runs (of 10), runs under 200 episodes.
PAPER_WALK = {"none": (477.0, 10, 1), "pts-lcs": (390.0, 9, 4)}
CONDITIONS = ("none", "pts-lcs", "euclidean", "time-warping", "phase-likelihood")
N_CONSECUTIVE = 3
MAX_EPISODES = 1000
FAST = 200  # episodes: the paper's "converged within 200 episodes"
STATES = {"paper": {}, "timed": {"timed_state": True}}


def _markdown(
    tables: dict[str, pd.DataFrame], n_runs: int, calib: dict, mode: str, floors: dict,
    protocols: dict[str, Protocol],
) -> str:  # fmt: skip
    lines = [
        "# Walk learning speed (Section IV-A2 of the phase transfer sequence paper)",
        "",
        f"Q-learning on `{ENV_ID}`, {n_runs} runs per reward and state (seeds 0..{n_runs - 1}); "
        f"a run converges after {N_CONSECUTIVE} consecutive successful "
        + (
            "(epsilon-greedy) episodes"
            if next(iter(protocols.values())).convergence == "exploring"
            else "greedy evaluation episodes (one after each learning episode, not counted)"
        )
        + f" and fails at "
        f"{MAX_EPISODES} episodes (failed runs count {MAX_EPISODES}). 95% bootstrap CI of the "
        "mean. Paper: 10 runs each, phase transfer sequence and no sub-goal reward only, its "
        f"state. Reference: supported walk {calib['reference_index']} of {calib['n_supported']} "
        "(medoid); "
        f"c^E = {calib['c_euclidean']:.4g}, c^T = {calib['c_time_warping']:.4g}. Sub-goal "
        f'rewards in `mode="{mode}"`'
        + (
            " (Eqs. 2-4 as written)."
            if mode == "paper"
            else " (potential-based: gamma g(s') - g(s), ours; the paper's numbers are for Eq. 3)."
        )
        + " phase-likelihood (ours, not in the paper): a STARHMM fitted on the supported walks "
        "that reached the goal, g = expected progress along their phases.",
    ]
    for state, summary in tables.items():
        title = {
            "paper": "The paper's state: head grid cell (24 states)",
            "timed": "Timed state (ours): decision index x head grid cell (120 states)",
        }[state]
        lines += [
            "",
            f"## {title}",
            "",
            *markdown_table(
                summary, FAST, PAPER_WALK["none"][0] if state == "paper" else None, floors[state]
            ),
            "",
            floor_note(floors[state], protocols[state]),
        ]
    lines += [
        "",
        '"faster than none?" (ours): yes if the condition\'s CI lies wholly below the no-shaping '
        "mean, no if wholly above, else not significant. The paper's numbers are shown with its "
        "own state only. The floor is that of an open-loop oracle and the same for both states; "
        "with the paper's state no stationary policy can play the winning keyframes (s_7 is "
        "visited twice and needs two different keyframes), so its learners sit above it by more "
        "than the learning itself.",
    ]
    return "\n".join(lines) + "\n"


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="results/walk_learning")
    parser.add_argument("--runs", type=int, default=20)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--demo-seed", type=int, default=0)
    parser.add_argument("--states", nargs="+", choices=tuple(STATES), default=list(STATES))
    add_protocol_arguments(parser, oracle_runs=100, floor_seeds=20, conditions=CONDITIONS)
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    conditions = chosen_conditions(args.conditions, CONDITIONS)
    supported, ref_index, scales = references.reference_and_scales(
        ENV_ID, WALK_PTS_CONFIG, args.supported, args.demo_seed
    )
    reference = supported[ref_index].sensor_trace
    demos = references.phase_traces(supported)
    all_runs, tables, floors, protocols = [], {}, {}, {}
    for state in args.states:
        protocol = Protocol(
            ENV_ID, N_CONSECUTIVE, MAX_EPISODES, FAST, env_kwargs=STATES[state], mode=args.mode,
            convergence=args.convergence,
        )  # fmt: skip
        protocols[state] = protocol
        runs = run_all(
            protocol, conditions, args.runs, reference, scales, args.workers, args.quiet, demos
        )
        if not floors:  # open-loop oracle: the same for both states
            floor = floor_with_simulation(
                protocol, args.floor_seeds, args.oracle_runs, args.workers, args.quiet
            )
        floors[state] = floor
        runs.insert(0, "state", state)
        all_runs.append(runs)
        paper = PAPER_WALK if state == "paper" else None
        tables[state] = summarise(runs, conditions, FAST, paper)
        tables[state].insert(0, "state", state)
    os.makedirs(args.out, exist_ok=True)
    atomic_write_text(os.path.join(args.out, "runs.csv"), pd.concat(all_runs).to_csv(index=False))
    atomic_write_text(
        os.path.join(args.out, "table.csv"),
        pd.concat(tables.values()).to_csv(index=False),
    )
    calib = {"reference_index": ref_index, "n_supported": args.supported, **scales}
    text = _markdown(tables, args.runs, calib, args.mode, floors, protocols)
    atomic_write_text(os.path.join(args.out, "table.md"), text)
    write_meta(
        args.out,
        seeds=list(range(args.runs)),
        wall_time_s=time.perf_counter() - t0,
        extra={"env_id": ENV_ID, "demo_seed": args.demo_seed, **calib, "mode": args.mode,
               "states": args.states, "convergence": args.convergence,
               "conditions": list(conditions), "phase_model_demos": len(demos),
               "floor": next(iter(floors.values()))},
    )  # fmt: skip
    print(text)


if __name__ == "__main__":
    main()
