"""CPU cost of rerunning a sit-up or walk learning-speed results folder (all its rewards).

Times ``--runs`` runs (seeds 0, 1, ...) of every condition of the experiment, each capped at
``--max-episodes`` episodes, in this process (``time.process_time``; the STARHMM fit of the
phase-likelihood condition is timed apart, and one untimed episode per condition first compiles
what numba compiles), giving the CPU seconds per learning episode of each
(state, condition); then estimates the CPU time of the folder's command from its ``runs.csv``
(episodes per run of each row) and ``meta.json`` (the oracle floor's episodes):

    sum over rows of episodes x cost per episode            (the rows the folder holds)
    + runs x E x cost per episode of phase-likelihood       (the fifth row, not yet run)
    + (81 or 9) x floor seeds + oracle runs x floor          (the floor, at the cost of ``none``)
    + one STARHMM fit per worker

with ``E`` the fifth row's episodes per run, unknown before it runs: given as a range from the
folder's own rows (their smallest and largest mean) and the cap ``max_episodes``.

Usage: ``python benchmarks/learning_cost.py results/walk_learning [--runs 2] [--max-episodes 40]
[--floor 20 100 58.2]``
"""

from __future__ import annotations

import argparse
import json
import os
import time
from dataclasses import replace
from typing import Any

import pandas as pd

from baselines import references
from baselines.experiments import learning_speed

PHASE = "phase-likelihood"


def _setup(meta: dict[str, Any]) -> tuple[list[tuple[str, learning_speed.Protocol]], Any, int]:
    """The folder's protocols per state, its supported demonstrations and the decisions per
    episode (for the floor's sequence count)."""
    from baselines.experiments import situp_table4, walk_learning

    mode, convergence = meta.get("mode", "paper"), meta.get("convergence", "exploring")
    if meta["env_id"] == situp_table4.ENV_ID:
        protocol = learning_speed.Protocol(
            situp_table4.ENV_ID, situp_table4.N_CONSECUTIVE, situp_table4.MAX_EPISODES,
            situp_table4.FAST, mode=mode, convergence=convergence,
        )  # fmt: skip
        ref = situp_table4.reference_and_scales(10, meta.get("demo_seed", 0))
        return [("", protocol)], ref, 2
    from lfd_gym.envs.walk import WALK_PTS_CONFIG

    protocols = [
        (state, learning_speed.Protocol(
            walk_learning.ENV_ID, walk_learning.N_CONSECUTIVE, walk_learning.MAX_EPISODES,
            walk_learning.FAST, env_kwargs=walk_learning.STATES[state], mode=mode,
            convergence=convergence,
        ))
        for state in meta.get("states", list(walk_learning.STATES))
    ]  # fmt: skip
    ref = references.reference_and_scales(
        walk_learning.ENV_ID, WALK_PTS_CONFIG, 10, meta.get("demo_seed", 0)
    )
    return protocols, ref, 4


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", help="a results folder of situp_table4 or walk_learning")
    parser.add_argument("--runs", type=int, default=2)
    parser.add_argument("--max-episodes", type=int, default=40)
    parser.add_argument("--workers", type=int, default=2, help="of the rerun: fits per rerun")
    parser.add_argument(
        "--floor",
        type=float,
        nargs=3,
        metavar=("SEEDS", "RUNS", "EPISODES"),
        help="the floor's reset seeds, simulated runs and episodes, if meta.json has none",
    )
    args = parser.parse_args()
    if args.runs < 1 or args.max_episodes < 1:
        raise SystemExit("--runs and --max-episodes must be positive")
    with open(os.path.join(args.folder, "meta.json")) as f:
        meta = json.load(f)
    runs = pd.read_csv(os.path.join(args.folder, "runs.csv"))
    if "state" not in runs:
        runs.insert(0, "state", "")
    protocols, (supported, index, scales), decisions = _setup(meta)
    reference, demos = supported[index].sensor_trace, references.phase_traces(supported)
    c0 = time.process_time()
    learning_speed.make_env(protocols[0][1], PHASE, reference, scales, demos).close()
    fit_s = time.process_time() - c0
    cost: dict[tuple[str, str], float] = {}
    print(f"{args.folder}: STARHMM fit {fit_s:.1f} CPU s")
    print("| state | condition | capped runs: episodes | CPU s | CPU s / episode |")
    print("|---|---|---|---|---|")
    for state, protocol in protocols:
        capped = replace(protocol, max_episodes=min(args.max_episodes, protocol.max_episodes))
        for condition in (*dict.fromkeys(runs.condition), PHASE):
            warm = replace(capped, max_episodes=1)  # JIT compilation (DTW, LCS) not timed
            learning_speed.one_run((warm, condition, 0, reference, scales, demos))
            c0, episodes = time.process_time(), 0
            for seed in range(args.runs):
                row = learning_speed.one_run((capped, condition, seed, reference, scales, demos))
                episodes += row["episodes"]
            spent = time.process_time() - c0
            cost[(state, condition)] = spent / episodes
            print(f"| {state} | {condition} | {episodes} | {spent:.1f} | {spent / episodes:.4f} |")
    held = runs.groupby(["state", "condition"]).episodes.agg(["sum", "mean", "count"])
    rows_s = sum(cost[k] * held.loc[k, "sum"] for k in held.index)
    n_runs = int(held["count"].max())
    means = held["mean"]
    floor = meta.get("floor")
    if floor is None:  # a folder from before the floor row: the rerun adds it
        if args.floor is None:
            raise SystemExit(
                f"{args.folder}/meta.json has no floor: pass --floor SEEDS RUNS EPISODES (the "
                "rerun's --floor-seeds, --oracle-runs and the floor, results/learning_floor)"
            )
        n_seeds, oracle_runs, episodes = args.floor
        floor = {"n_seeds": n_seeds, "floor": episodes, "simulated": {"runs": oracle_runs}}
    floor_episodes = (
        3**decisions * floor["n_seeds"] + floor.get("simulated", {}).get("runs", 0) * floor["floor"]
    )
    floor_s = floor_episodes * min(cost[(s, "none")] for s, _ in protocols)
    fits_s = fit_s * args.workers
    lo = sum(n_runs * cost[(s, PHASE)] * means.loc[s].min() for s, _ in protocols)
    hi = sum(n_runs * cost[(s, PHASE)] * means.loc[s].max() for s, _ in protocols)
    cap = sum(n_runs * cost[(s, PHASE)] * p.max_episodes for s, p in protocols)
    print(
        f"\nestimate for `{meta['command']}` with the fifth row: rows held {rows_s / 60:.1f} + "
        f"floor {floor_s / 60:.1f} + fits {fits_s / 60:.1f} + phase-likelihood row "
        f"{lo / 60:.1f}-{hi / 60:.1f} (at most {cap / 60:.1f}) CPU min = "
        f"{(rows_s + floor_s + fits_s + lo) / 60:.0f}-{(rows_s + floor_s + fits_s + hi) / 60:.0f} "
        f"CPU min (at most {(rows_s + floor_s + fits_s + cap) / 60:.0f})"
    )


if __name__ == "__main__":
    main()
