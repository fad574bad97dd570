"""Why the learned lifts dropped the box: REPS's goal in a dimension the model cannot score.

Issue 22: the learned 3->4 (squeeze and lift) primitives of some REPS runs dropped the box in
every execution (Fig. 4: stochastic run 2 lifted 0 of 10, MAP run 4 4 of 10) while the model's
return of them was no lower than the others'. The paper (III-B): "A squared cost term was also
applied to penalize [...] large deviations of the goal state from the task frame's origin to
keep the goal grounded". Where the model's return is flat in a dimension, that cost is all that
holds it, and ours (``GOAL_COST``) is about 1 % of the return, so there REPS's goal walks with
its sampling noise.

Measured here, on the libraries learned with every DMP dimension explored (``--libraries``,
default ``results/boxlift_explore/all``: ``python -m baselines.experiments.boxlift_fig4
--variants stochastic map --learn-only --explore all --out results/boxlift_explore/all``, the
libraries Fig. 4 used before this change):

1. The demonstrations' actions per transition and DMP dimension (standard deviation over the
   transition's demonstrated segments): which dimensions the demonstrations move
   (``DMPLibrary.explored``). They never turn a hand during the lift (3->4 yaw: 0).
2. Per library, its learned 3->4 yaw goals and the model's 3->4 return (MAP and stochastic, the
   same draws, ``model_score``'s start states) as learned and with both yaws set back to the
   imitation's; the change against the goal cost of the learned yaws (if the model cannot
   score the yaw, the change is that cost).
3. Per library, its Fig. 4 executions (both sequences, the Fig. 4 seeds of that REPS run) in the
   env, as learned and with the 3->4 yaws set back: the lifts.

Writes ``--out`` (default ``results/boxlift_explore/``): ``actions.csv``, ``libraries.csv``,
``summary.md``, ``meta.json``. Usage: ``python -m baselines.experiments.boxlift_explore
[--libraries DIR] [--quiet]``.
"""

from __future__ import annotations

import argparse
import os
import time
import warnings
from typing import Any

import numpy as np
import pandas as pd

from baselines.experiments.boxlift_fig4 import (
    EXECUTION_SEED,
    MODEL_RETURN_SEED,
    REPS_RUNS,
    SEQUENCES,
    base_library,
    execute,
    library,
    run_of,
    start_states,
)
from baselines.library import GOAL_COST, GOAL_SIGMA, TRANSITIONS, DMPLibrary, _dim_kinds
from baselines.results import atomic_write_text, write_meta
from lfd_gym.progress import progress

LIFT = (3, 4)
N_STARTS = 5  # as boxlift_fig4's default --starts
EXECUTIONS = 25  # per sequence, as Fig. 4


def action_table(lib: DMPLibrary) -> pd.DataFrame:
    """Per transition and DMP dimension: the demonstrations' action standard deviation over
    the transition's segments and whether REPS explores it."""
    rows = []
    for t in TRANSITIONS:
        acts = np.concatenate([np.asarray(lib.demos[i].actions, dtype=np.float64)[a:b]
                               for i, a, b in lib.segment_bounds(t)])  # fmt: skip
        sd = acts.std(axis=0)
        free = lib.explored(t)
        names = [f"{'right' if h == 0 else 'left'} {c}" for h in TRANSITIONS[t]
                 for c in ("x", "y", "z", "yaw")]  # fmt: skip
        cols = [c for h in TRANSITIONS[t] for c in ([5 * h, 5 * h + 1],) * 2
                + ([5 * h + 2], [5 * h + 3])]  # fmt: skip
        if t == LIFT:
            names += ["right closure", "left closure"]
            cols += [[4], [9]]
        for k, (name, c) in enumerate(zip(names, cols, strict=True)):
            rows.append({"transition": f"{t[0]}->{t[1]}", "dimension": name,
                         "action_std": round(float(sd[c].max()), 4),
                         "explored": bool(free[k])})  # fmt: skip
    return pd.DataFrame(rows)


def _chained_starts(lib: DMPLibrary, starts: list) -> list:
    """The 3->4 start states of ``lib`` (its DMPs' MAP end states, as ``model_score``)."""
    chain = {(1, 2): list(starts), (1, 5): list(starts)}
    for t in ((1, 2), (1, 5), (2, 3), (5, 3)):
        ends = [lib._end_state(t, *s) for s in chain[t]]
        for nxt in TRANSITIONS:
            if nxt[0] == t[1]:
                chain.setdefault(nxt, []).extend(ends)
    return chain[LIFT]


def library_rows(folder: str, quiet: bool) -> list[dict[str, Any]]:
    """One row per library in ``folder``: learned 3->4 yaws, model returns and env lifts as
    learned and with the 3->4 yaws at the imitation's."""
    imit = base_library().imitate()
    yaw = [k for k, kind in enumerate(_dim_kinds(LIFT)) if kind == "yaw"]
    starts = start_states(base_library(), N_STARTS)
    seeds = [EXECUTION_SEED + i for i in range(EXECUTIONS)]
    out = []
    jobs = [(v, r) for v in ("stochastic", "map") for r in range(REPS_RUNS)]
    for variant, run in progress(jobs, desc="libraries", unit="library", quiet=quiet):
        if not os.path.exists(os.path.join(folder, f"library_{variant}_reps{run}.npz")):
            raise FileNotFoundError(
                f"--libraries {folder!r} lacks library_{variant}_reps{run}"
                ".npz (see the module docstring for the command)"
            )
        lib = library(variant, folder, N_STARTS, False, True, run=run)
        lib._g0 = lib._imitated_goals()
        prim = lib.primitives[LIFT]
        learned = prim.goal.copy()
        reset = learned.copy()
        reset[yaw] = imit.primitives[LIFT].goal[yaw]
        w_learned, w_reset = prim.weights.copy(), prim.weights.copy()
        w_reset[yaw] = imit.primitives[LIFT].weights[yaw]
        chain = _chained_starts(lib, starts)
        row: dict[str, Any] = {"variant": variant, "reps_run": run,
                               "yaw_goal_right": round(float(learned[yaw[0]]), 3),
                               "yaw_goal_left": round(float(learned[yaw[1]]), 3)}  # fmt: skip
        row["goal_cost_of_yaws"] = round(
            float(
                GOAL_COST
                * np.square(
                    (learned[yaw] - imit.primitives[LIFT].goal[yaw]) / GOAL_SIGMA["yaw"]
                ).sum()
            ),
            3,
        )
        for model_variant in ("map", "stochastic"):
            r = []
            for g, w in ((learned, w_learned), (reset, w_reset)):
                lib.rng = np.random.default_rng(MODEL_RETURN_SEED)
                r.append(float(lib._returns(LIFT, chain, np.repeat(g[None], 100, 0), w[None],
                                            model_variant).mean()))  # fmt: skip
            row[f"model_return_{model_variant}"] = round(r[0], 3)
            row[f"model_return_{model_variant}_yaw_reset"] = round(r[1], 3)
        mine = [s for i, s in enumerate(seeds) if run_of(variant, i, REPS_RUNS) == run]
        for label, g, w in (("", learned, w_learned), ("_yaw_reset", reset, w_reset)):
            prim.goal, prim.weights = g, w
            lifts = [execute(lib, SEQUENCES[seq], s)["lifted"] for seq in SEQUENCES for s in mine]
            row[f"lifts{label}"] = int(sum(lifts))
            row["executions"] = len(lifts)
        out.append(row)
    return out


def _markdown(actions: pd.DataFrame, libs: pd.DataFrame, folder: str) -> str:
    unexplored = actions[~actions.explored]
    lines = [
        "# BoxLift-v0: REPS's goal in a dimension the model cannot score (issue 22)",
        "",
        f"Libraries: `{folder}` (every DMP dimension explored, the libraries Fig. 4 used "
        "before `DMPLibrary.explored`).",
        "",
        "## 1. What the demonstrations move",
        "",
        "Standard deviation of the demonstrations' actions (env units; 1 = a 2.5 cm or 0.05 rad "
        "step) over each transition's segments; REPS explores a dimension above "
        "`DEMONSTRATED_ACTION_STD`.",
        "",
        "| transition | dimension | action std | explored |",
        "|---|---|---|---|",
        *(
            f"| {r.transition} | {r.dimension} | {r.action_std:g} | "
            f"{'yes' if r.explored else 'no'} |"
            for r in actions.itertuples()
        ),
        "",
        "Not explored: "
        + (", ".join(f"{r.transition} {r.dimension}" for r in unexplored.itertuples()) or "none")
        + ".",
        "",
        "## 2-3. The learned 3->4 yaws, the model's return and the lifts",
        "",
        "Model return of the 3->4 DMP (100 draws, seed "
        f"{MODEL_RETURN_SEED}, from the library's own chained start states) as learned and "
        "with both yaws at the imitation's (0), beside the goal cost of the learned yaws; lifts "
        "of the library's Fig. 4 executions (both sequences) in the env, as learned and with "
        "the yaws set back.",
        "",
        "| library | run | yaw goal right | yaw goal left | goal cost of the yaws | model "
        "return MAP (yaws reset) | stochastic (yaws reset) | lifts | lifts, yaws reset |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in libs.itertuples():
        lines.append(
            f"| {r.variant} | {r.reps_run} | {r.yaw_goal_right:+.3f} | {r.yaw_goal_left:+.3f} | "
            f"{r.goal_cost_of_yaws:.3f} | {r.model_return_map:.2f} "
            f"({r.model_return_map_yaw_reset:.2f}) | {r.model_return_stochastic:.2f} "
            f"({r.model_return_stochastic_yaw_reset:.2f}) | {r.lifts}/{r.executions} | "
            f"{r.lifts_yaw_reset}/{r.executions} |"
        )
    d_map = libs.model_return_map_yaw_reset - libs.model_return_map
    d_sto = libs.model_return_stochastic_yaw_reset - libs.model_return_stochastic
    gap_map = float((d_map - libs.goal_cost_of_yaws).abs().max())
    gap_sto = float((d_sto - libs.goal_cost_of_yaws).abs().max())
    lines += [
        "",
        "Setting the yaws back changes the model's return by their goal cost to within "
        f"{gap_map:.3f} (MAP) and {gap_sto:.3f} (stochastic; the returns are about "
        f"{libs.model_return_stochastic.mean():.0f}): the model does not score the lift's yaw. "
        f"Lifts, all libraries: {int(libs.lifts.sum())}/{int(libs.executions.sum())} as "
        f"learned, {int(libs.lifts_yaw_reset.sum())}/{int(libs.executions.sum())} with the "
        "yaws set back.",
        "",
    ]
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--libraries", default="results/boxlift_explore/all")
    parser.add_argument("--out", default="results/boxlift_explore")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    args = parser.parse_args()
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # EM convergence notes (boxlift_phases records them)
        actions = action_table(base_library())
        libs = pd.DataFrame(library_rows(args.libraries, args.quiet))
    os.makedirs(args.out, exist_ok=True)
    atomic_write_text(os.path.join(args.out, "actions.csv"), actions.to_csv(index=False))
    atomic_write_text(os.path.join(args.out, "libraries.csv"), libs.to_csv(index=False))
    text = _markdown(actions, libs, args.libraries)
    atomic_write_text(os.path.join(args.out, "summary.md"), text)
    seeds = [EXECUTION_SEED + i for i in range(EXECUTIONS)]
    write_meta(args.out, seeds=seeds, wall_time_s=time.perf_counter() - t0,
               extra={"libraries": args.libraries})  # fmt: skip
    print(text)


if __name__ == "__main__":
    main()
