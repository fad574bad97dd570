"""Why whole REPS runs dropped the box: REPS's goal in a dimension the model cannot show.

Issue 22: the learned 3->4 (squeeze and lift) primitives of some REPS runs dropped the box in
every execution (Fig. 4: stochastic run 2 lifted 0 of 10, MAP run 4 4 of 10) while the model's
return of them was no lower than the others'. The paper (III-B): "A squared cost term was also
applied to penalize [...] large deviations of the goal state from the task frame's origin to
keep the goal grounded". Where the model cannot tell what a dimension does, that cost is all that
holds it, and ours (``GOAL_COST``) is about 1 % of the return.

Measured here:

1. Per transition and DMP dimension, the demonstrations' actions (standard deviation over the
   transition's demonstrated segments) and, for a yaw, how much of it the same hand's position
   steps explain (R^2 of a linear fit): the demonstrations never turn a hand in the lift, and
   turn it on an approach only in lockstep with the position steps, so the fitted dynamics
   cannot tell a yaw's effect from theirs.
2. In the env, how far a yaw turn of 0.4 rad moves the palm centres (the model's hand
   positions; the state holds no orientation): the model has nothing a yaw changes.
3. On the libraries learned with every dimension explored (``--libraries``, default
   ``results/boxlift_explore/all``, made by ``python -m baselines.experiments.boxlift_fig4
   --variants stochastic map --learn-only --explore all --out results/boxlift_explore/all``:
   the libraries of Fig. 4 before this change), per library: the learned yaw goals, the model's
   3->4 return (MAP and stochastic, the same draws, from the library's own chained start
   states) as learned and with the 3->4 yaws set back to the imitation's, and the lifts of its
   Fig. 4 executions (both sequences, the Fig. 4 seeds of that REPS run) as learned, with the
   3->4 yaws set back, and with every DMP's yaw set back (goal and weights).

The committed results (``results/boxlift_explore``) were measured on the box model as it was
then: the zero dynamics prior (``baselines.box_model.MODEL_DYNAMICS_PRIOR`` before issue 22's
seventh defect) and no contact constraints; they are not rerun on today's model (items 1 and 2
do not depend on it; item 3's libraries were learned on the old one).

Writes ``--out`` (default ``results/boxlift_explore/``): ``actions.csv``, ``yaw_palm.csv``,
``libraries.csv``, ``summary.md``, ``meta.json``. Usage: ``python -m
baselines.experiments.boxlift_explore [--libraries DIR] [--quiet]``.
"""

from __future__ import annotations

import argparse
import os
import time
import warnings
from typing import Any

import gymnasium as gym
import numpy as np
import pandas as pd

from baselines.experiments.boxlift_fig4 import (
    ENV_ID,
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
from baselines.library import (
    GOAL_COST,
    GOAL_SIGMA,
    TRANSITIONS,
    YAW_STEP,
    DMPLibrary,
    _dim_kinds,
)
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
            r2 = float("nan")
            if name.endswith("yaw") and sd[c[0]] > 0:
                h = c[0] // 5
                x = np.c_[acts[:, 5 * h : 5 * h + 3], np.ones(len(acts))]
                coef = np.linalg.lstsq(x, acts[:, c[0]], rcond=None)[0]
                res = acts[:, c[0]] - x @ coef
                r2 = 1.0 - float(res @ res) / float(len(acts) * sd[c[0]] ** 2)
            rows.append({"transition": f"{t[0]}->{t[1]}", "dimension": name,
                         "action_std": round(float(sd[c].max()), 4),
                         "yaw_r2_on_positions": round(r2, 4),
                         "explored": bool(free[k])})  # fmt: skip
    return pd.DataFrame(rows)


def yaw_palm_table(seeds: tuple[int, ...] = (0, 1, 2), turn: float = 0.4) -> pd.DataFrame:
    """Per reset seed: how far both palm centres move (mm) while both hands turn by ``turn``
    rad (yaw steps only, fingers open)."""
    rows = []
    steps = round(turn / YAW_STEP)
    for seed in seeds:
        env = gym.make(ENV_ID)
        obs, _ = env.reset(seed=seed)
        palms = obs[13:19].copy()
        a = np.zeros(10, dtype=np.float32)
        a[[3, 8]] = [1.0, -1.0]
        a[[4, 9]] = -1.0
        for _ in range(steps):
            obs, *_ = env.step(a)
        env.close()
        d = 1000.0 * np.linalg.norm((obs[13:19] - palms).reshape(2, 3), axis=1)
        rows.append({"seed": seed, "turn_rad": steps * YAW_STEP,
                     "right_palm_mm": round(float(d[0]), 2),
                     "left_palm_mm": round(float(d[1]), 2)})  # fmt: skip
    return pd.DataFrame(rows)


def _chained_starts(lib: DMPLibrary, starts: list) -> list:
    """The 3->4 start states of ``lib`` (its DMPs' MAP end states, as ``model_score``)."""
    chain = {(1, 2): list(starts), (1, 5): list(starts)}
    for t in ((1, 2), (1, 5), (2, 3), (5, 3)):
        lib._chain(t, chain)
    return chain[LIFT]


def _yaws(t: tuple[int, int]) -> list[int]:
    return [k for k, kind in enumerate(_dim_kinds(t)) if kind == "yaw"]


def library_rows(folder: str, quiet: bool) -> list[dict[str, Any]]:
    """One row per library in ``folder``: learned 3->4 yaws, model returns and env lifts as
    learned and with the 3->4 yaws at the imitation's."""
    imit = base_library().imitate()
    yaw = _yaws(LIFT)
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
        row["largest_approach_yaw_goal"] = round(max(
            float(np.abs(lib.primitives[t].goal[_yaws(t)]
                         - imit.primitives[t].goal[_yaws(t)]).max())
            for t in TRANSITIONS if t != LIFT), 3)  # fmt: skip
        mine = [s for i, s in enumerate(seeds) if run_of(variant, i, REPS_RUNS) == run]
        saved = {t: (p.goal.copy(), p.weights.copy()) for t, p in lib.primitives.items()}
        for label in ("", "_yaw_reset", "_all_yaws_reset"):
            for t, p in lib.primitives.items():
                p.goal, p.weights = saved[t][0].copy(), saved[t][1].copy()
                if label == "_all_yaws_reset" or (label == "_yaw_reset" and t == LIFT):
                    p.goal[_yaws(t)] = imit.primitives[t].goal[_yaws(t)]
                    p.weights[_yaws(t)] = imit.primitives[t].weights[_yaws(t)]
            lifts = [execute(lib, SEQUENCES[seq], s)["lifted"] for seq in SEQUENCES for s in mine]
            row[f"lifts{label}"] = int(sum(lifts))
            row["executions"] = len(lifts)
        out.append(row)
    return out


def _markdown(actions: pd.DataFrame, palms: pd.DataFrame, libs: pd.DataFrame, folder: str) -> str:
    n = int(libs.executions.sum())
    approach_yaw = actions[actions.dimension.str.endswith("yaw") & (actions.transition != "3->4")]
    lines = [
        "# BoxLift-v0: REPS's goal in a dimension the model cannot show (issue 22)",
        "",
        "## 1. What the demonstrations move",
        "",
        "Standard deviation of the demonstrations' actions (env units; 1 = a 2.5 cm or 0.05 rad "
        "step) over each transition's segments; for a yaw, R^2 of its steps on the same hand's "
        "position steps (1: the yaw moves in lockstep with the position, its effect cannot be "
        "told from theirs). Explored: what REPS explores now (`DMPLibrary.explored`).",
        "",
        "| transition | dimension | action std | yaw R^2 on the positions | explored |",
        "|---|---|---|---|---|",
    ]
    for r in actions.itertuples():
        r2 = "" if np.isnan(r.yaw_r2_on_positions) else f"{r.yaw_r2_on_positions:.4f}"
        lines.append(f"| {r.transition} | {r.dimension} | {r.action_std:g} | {r2} | "
                     f"{'yes' if r.explored else 'no'} |")  # fmt: skip
    lift_yaw = actions[(actions.transition == "3->4") & actions.dimension.str.endswith("yaw")]
    r2 = approach_yaw.yaw_r2_on_positions
    lines += [
        "",
        f"The lift's yaw steps: standard deviation {lift_yaw.action_std.max():g}; the "
        f"approaches' yaw on their positions: R^2 {r2.min():.4f}-{r2.max():.4f}.",
        "",
        "## 2. What a yaw turn moves in the env",
        "",
        f"Both hands turned by {palms.turn_rad.iloc[0]:.2f} rad from reset (seeds "
        f"{', '.join(str(x) for x in palms.seed)}): the palm centres (the model's hand "
        f"positions) move at most {palms[['right_palm_mm', 'left_palm_mm']].to_numpy().max():.1f}"
        " mm (one position step moves a target 25 mm). No column of the model's state shows a "
        "yaw.",
        "",
        "## 3. The libraries learned with every dimension explored",
        "",
        f"`{folder}`. Model return of the 3->4 DMP (100 draws, seed {MODEL_RETURN_SEED}, from "
        "the library's own chained start states) as learned and with both 3->4 yaws at the "
        "imitation's (0), beside the goal cost of the learned 3->4 yaws; the largest learned "
        "approach yaw goal (rad from the imitation's); the lifts of the library's Fig. 4 "
        "executions (both sequences) in the env: as learned, with the 3->4 yaws set back, and "
        "with every DMP's yaw set back (goal and weights).",
        "",
        "| library | run | 3->4 yaw goals (right, left) | their goal cost | model return MAP "
        "(3->4 yaws reset) | stochastic (reset) | largest approach yaw goal | lifts | 3->4 "
        "yaws reset | all yaws reset |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in libs.itertuples():
        lines.append(
            f"| {r.variant} | {r.reps_run} | {r.yaw_goal_right:+.3f}, {r.yaw_goal_left:+.3f} | "
            f"{r.goal_cost_of_yaws:.3f} | {r.model_return_map:.2f} "
            f"({r.model_return_map_yaw_reset:.2f}) | {r.model_return_stochastic:.2f} "
            f"({r.model_return_stochastic_yaw_reset:.2f}) | {r.largest_approach_yaw_goal:.2f} | "
            f"{r.lifts}/{r.executions} | {r.lifts_yaw_reset}/{r.executions} | "
            f"{r.lifts_all_yaws_reset}/{r.executions} |"
        )
    d_map = libs.model_return_map_yaw_reset - libs.model_return_map
    d_sto = libs.model_return_stochastic_yaw_reset - libs.model_return_stochastic
    gap_map = float((d_map - libs.goal_cost_of_yaws).abs().max())
    gap_sto = float((d_sto - libs.goal_cost_of_yaws).abs().max())
    per = libs.groupby("variant")[["lifts", "lifts_yaw_reset", "lifts_all_yaws_reset",
                                   "executions"]].sum()  # fmt: skip
    lines += [
        "",
        "Setting the 3->4 yaws back changes the model's return by their goal cost to within "
        f"{gap_map:.3f} (MAP) and {gap_sto:.3f} (stochastic; the returns are about "
        f"{libs.model_return_stochastic.mean():.0f}): the model does not score the lift's yaw. "
        f"Lifts of all {n} executions: {int(libs.lifts.sum())} as learned, "
        f"{int(libs.lifts_yaw_reset.sum())} with the 3->4 yaws set back, "
        f"{int(libs.lifts_all_yaws_reset.sum())} with every yaw set back ("
        + "; ".join(
            f"{v}: {int(g.lifts)}, {int(g.lifts_yaw_reset)}, "
            f"{int(g.lifts_all_yaws_reset)} of {int(g.executions)}"
            for v, g in per.iterrows()
        )
        + ").",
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
        palms = yaw_palm_table()
        libs = pd.DataFrame(library_rows(args.libraries, args.quiet))
    os.makedirs(args.out, exist_ok=True)
    atomic_write_text(os.path.join(args.out, "actions.csv"), actions.to_csv(index=False))
    atomic_write_text(os.path.join(args.out, "yaw_palm.csv"), palms.to_csv(index=False))
    atomic_write_text(os.path.join(args.out, "libraries.csv"), libs.to_csv(index=False))
    text = _markdown(actions, palms, libs, args.libraries)
    atomic_write_text(os.path.join(args.out, "summary.md"), text)
    seeds = [EXECUTION_SEED + i for i in range(EXECUTIONS)]
    write_meta(args.out, seeds=seeds, wall_time_s=time.perf_counter() - t0,
               extra={"libraries": args.libraries})  # fmt: skip
    print(text)


if __name__ == "__main__":
    main()
