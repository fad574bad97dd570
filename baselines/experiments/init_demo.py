"""``init: demo`` against ``init: zero`` for PI² and REPS (issue 20, item 2): ``init.md``.

Reads the cells of the ``init_demo`` and ``init_demo_boxlift`` grids (``lfd-bench run
init_demo``, ``lfd-bench run init_demo_boxlift``; configs in ``baselines/bench/configs/``) from
the store and writes, in ``init/`` beside that
grid's report (``results/init_demo/``), per task and learner: the success rate of the start
(the evaluation at step 0: the imitated DMP, or θ = 0) and at the end of the budget, the final
return, and rliable's
probability of improvement of ``demo`` over ``zero`` on the final success rate (P(X > Y) +
P(X = Y) / 2 over seed pairs, 95 % bootstrap CI, ``baselines.bench.report.poi_ci``) with the
two-sided Mann-Whitney U p-value. For ``AppleReach-v0`` it quotes the success of
``baselines.apple_stages``' simulation stage from ``results/apple/success/success.md``.
With ``--start-end`` it writes ``start_end.md`` instead: what each learner did to its start
(success, return and task progress at step 0 and at the end, :func:`start_end_table`)::

    python -m baselines.experiments.init_demo        # after lfd-bench run init_demo
    python -m baselines.experiments.init_demo --start-end --experiments init_demo_apple \\
        --out results/init_demo_apple/start_end

Written by hand: a table over the store (pandas, rliable through the report's helpers).
"""

from __future__ import annotations

import os
import re

import numpy as np
import pandas as pd

__all__ = ["init_table", "start_end_table"]


def init_table(df: pd.DataFrame, reps: int = 2000) -> pd.DataFrame:
    """One row per (task, learner): demo and zero at the start and the end, PoI demo > zero.

    Parameters
    ----------
    df : DataFrame
        ``Store.frame(experiment)`` rows (``status``, ``task``, ``learner``, ``config``,
        ``curve``, ``metrics``).
    """
    from baselines.bench.report import _mwu, poi_ci

    done = df[df.status == "done"]
    rows = []
    for (task, learner), g in done.groupby(["task", "learner"], sort=True):
        by = {}
        for init in ("demo", "zero"):
            cells = [r for r in g.itertuples() if r.config["learner_kwargs"].get("init") == init]
            by[init] = {
                "start": np.array([r.curve[0][1] for r in cells], dtype=float),
                "final": np.array([r.curve[-1][1] for r in cells], dtype=float),
                "return": np.array([r.curve[-1][2] for r in cells], dtype=float),
                "score start": _scores(task, [r.curve[0] for r in cells]),
                "score final": _scores(task, [r.curve[-1] for r in cells]),
                "steps": sorted({r.curve[-1][0] for r in cells}),
            }
        d, z = by["demo"], by["zero"]
        row = {"task": task, "learner": learner, "seeds": f"{len(d['final'])}/{len(z['final'])}"}
        for init, v in by.items():
            for k in ("start", "final", "return", "score start", "score final"):
                row[f"{init} {k}"] = float(np.mean(v[k])) if len(v[k]) else np.nan
        row["budget"] = ", ".join(map(str, sorted(set(d["steps"]) | set(z["steps"]))))
        if len(d["final"]) and len(z["final"]):
            row["poi"], row["poi_low"], row["poi_high"] = poi_ci(d["final"], z["final"], reps)
            row["p"] = _mwu(d["final"], z["final"])
            ds, zs = d["score final"], z["score final"]
            if np.isfinite(ds).all() and np.isfinite(zs).all():
                row["poi_score"], row["poi_score_low"], row["poi_score_high"] = poi_ci(ds, zs, reps)
                row["p_score"] = _mwu(ds, zs)
        rows.append(row)
    return pd.DataFrame(rows)


def _p(r: dict, key: str) -> str:
    return "—" if np.isnan(r.get(key, np.nan)) else f"{r[key]:.3g}"


def _scores(task: str, points: list) -> np.ndarray:
    """The normalised score (``lfd_gym.scores``: the task progress between a random policy, 0,
    and the demonstrator, 1) of curve points ``[step, success, return, progress]``; NaN where a
    cell recorded no progress."""
    from baselines.bench.report import _point_progress
    from lfd_gym.scores import normalized_score

    progress = np.array([_point_progress(p) for p in points], dtype=float)
    return np.asarray(normalized_score(task, progress), dtype=float)


def start_end_table(df: pd.DataFrame) -> pd.DataFrame:
    """What a learner did to its start, one row per (task, learner) of the done cells: the
    mean success, return and final task progress (``info["task_progress"]``, curve points
    ``[step, success, return, progress]``) at step 0 and at the end of the budget, and in how
    many seeds the return rose while the progress fell (the learner's objective and the task
    pulling apart)."""
    from baselines.bench.report import _point_progress

    done = df[df.status == "done"]
    rows = []
    for (task, learner), g in done.groupby(["task", "learner"], sort=True):
        first = [r.curve[0] for r in g.itertuples()]
        last = [r.curve[-1] for r in g.itertuples()]
        ret0, ret1 = (np.array([c[2] for c in x], dtype=float) for x in (first, last))
        pro0, pro1 = (np.array([_point_progress(c) for c in x]) for x in (first, last))
        rows.append({
            "task": task, "learner": learner, "seeds": len(g),
            "budget": ", ".join(map(str, sorted({c[0] for c in last}))),
            "start success": float(np.mean([c[1] for c in first])),
            "end success": float(np.mean([c[1] for c in last])),
            "start return": float(ret0.mean()), "end return": float(ret1.mean()),
            "start progress": float(np.mean(pro0)), "end progress": float(np.mean(pro1)),
            "return up": int((ret1 > ret0).sum()),
            "return up, progress down": int(((ret1 > ret0) & (pro1 < pro0)).sum()),
        })  # fmt: skip
    return pd.DataFrame(rows)


def _start_end_lines(table: pd.DataFrame, experiments: list[str]) -> list[str]:
    lines = [
        "# What the learner did to its start: success, return and task progress",
        "",
        "Mean over the seeds of the evaluation at step 0 (the start) and at the end of the "
        "budget (deterministic mean policy, unshaped task): success rate, return (what PI² and "
        'REPS maximise) and final task progress (`info["task_progress"]`, 1 on success); '
        "the seeds whose return rose, and those whose return rose while the progress fell. "
        f"Grids: {', '.join(experiments)} (`baselines/bench/configs/`).",
        "",
        "| task | learner | seeds | budget (steps) | success start → end | return start → end "
        "| progress start → end | return up | return up, progress down |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in table.to_dict("records"):
        lines.append(
            f"| {r['task'].removeprefix('lfd_gym/')} | {r['learner']} | {r['seeds']} | "
            f"{r['budget']} | {r['start success']:.2f} → {r['end success']:.2f} | "
            f"{r['start return']:.1f} → {r['end return']:.1f} | "
            f"{r['start progress']:.2f} → {r['end progress']:.2f} | "
            f"{r['return up']}/{r['seeds']} | {r['return up, progress down']}/{r['seeds']} |"
        )
    return lines


def _apple_stage_line(
    paths: tuple[str, ...] = (
        "results/apple/success/success.md",
        "results/apple/success_other_demos/success.md",
    ),
) -> str:
    """The simulation stage's successes per demonstration, from the committed apple results."""
    hits = []
    for path in paths:
        if os.path.exists(path):
            with open(path) as f:
                text = f.read()
            hits += re.findall(r"^\| (\S+) \| after simulation \| (\d+/\d+) \|", text, re.M)
    return ", ".join(f"{demo} {s}" for demo, s in hits) or "(no simulation rows found)"


def main(argv: list[str] | None = None) -> None:
    """``python -m baselines.experiments.init_demo``: ``init.md`` and ``init.csv``."""
    import argparse
    import time

    from baselines.bench.report import _ci
    from baselines.bench.store import Store
    from baselines.results import atomic_write_text, write_meta

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--store", default=".lfd-bench/store.sqlite")
    parser.add_argument(
        "--experiments", nargs="+", default=["init_demo", "init_demo_boxlift"],
        help="grids whose cells the table reads",
    )  # fmt: skip
    parser.add_argument("--out", default="results/init_demo/init")
    parser.add_argument("--start-end", action="store_true",
                        help="only start_end.md: what each learner did to its start (success, "
                        "return, task progress), e.g. --experiments init_demo_apple")  # fmt: skip
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    with Store(args.store) as store:
        frames = [
            store.frame(e, "key, status, task, learner, seed, config, curve")
            for e in args.experiments
        ]
    df = pd.concat([f for f in frames if len(f)], ignore_index=True)
    if args.start_end:
        os.makedirs(args.out, exist_ok=True)
        table = start_end_table(df)
        table.to_csv(os.path.join(args.out, "start_end.csv"), index=False)
        text = "\n".join(_start_end_lines(table, args.experiments)) + "\n"
        atomic_write_text(os.path.join(args.out, "start_end.md"), text)
        grids = "; ".join(f"lfd-bench run {e}" for e in args.experiments)
        write_meta(args.out, seeds=sorted({int(s) for s in df.seed}),
                   wall_time_s=time.perf_counter() - t0,
                   extra={"experiments": args.experiments, "grids": grids})  # fmt: skip
        print(text)
        return
    table = init_table(df)
    os.makedirs(args.out, exist_ok=True)
    table.to_csv(os.path.join(args.out, "init.csv"), index=False)
    lines = [
        "# PI² and REPS: started from the demonstration (init demo) or from zero",
        "",
        "Success rate on the evaluation seeds (deterministic mean policy, unshaped task), mean "
        "over the seeds: at the start (step 0) and at the end of the budget; final return; "
        "P(demo > zero) = rliable's probability of improvement on the final success rate "
        "[95% bootstrap CI], p = two-sided Mann-Whitney U. Seed s starts from demonstration "
        "s of `lfd_gym.demos.action_demos(id, 10, 0)` (the learner's condition). Configs: "
        f"{', '.join(f'`baselines/bench/configs/{e}.yaml`' for e in args.experiments)}. "
        "The second table is the same on the graded score (the leaderboard's measure: the "
        "final task progress normalised between a random policy, 0, and the demonstrator, 1, "
        "`lfd_gym.scores`), which tells apart starts and ends that the success rate scores "
        "alike.",
        "",
        "| task | learner | seeds demo/zero | budget (steps) | start demo | start zero | "
        "final demo | final zero | return demo | return zero | P(demo > zero) [95% CI] | p |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in table.to_dict("records"):
        lines.append(
            f"| {r['task'].removeprefix('lfd_gym/')} | {r['learner']} | {r['seeds']} | "
            f"{r['budget']} | {r['demo start']:.2f} | {r['zero start']:.2f} | "
            f"{r['demo final']:.2f} | {r['zero final']:.2f} | {r['demo return']:.1f} | "
            f"{r['zero return']:.1f} | {_ci(r, 'poi')} | {_p(r, 'p')} |"
        )
    lines += [
        "",
        "| task | learner | score start demo | score start zero | score final demo | "
        "score final zero | P(demo > zero) on the score [95% CI] | p |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in table.to_dict("records"):
        lines.append(
            f"| {r['task'].removeprefix('lfd_gym/')} | {r['learner']} | "
            f"{r['demo score start']:.2f} | {r['zero score start']:.2f} | "
            f"{r['demo score final']:.2f} | {r['zero score final']:.2f} | "
            f"{_ci(r, 'poi_score')} | {_p(r, 'p_score')} |"
        )
    lines += [
        "",
        "`baselines.apple_stages`' simulation stage (results/apple/success, the env's success "
        f"test on 50 apples): {_apple_stage_line()}.",
        "",
    ]
    atomic_write_text(os.path.join(args.out, "init.md"), "\n".join(lines))
    write_meta(
        args.out,
        seeds=sorted({int(s) for s in df.seed}),
        wall_time_s=time.perf_counter() - t0,
        extra={
            "experiments": args.experiments,
            "grids": "; ".join(f"lfd-bench run {e}" for e in args.experiments),
        },
    )
    print("\n".join(lines))


if __name__ == "__main__":
    main()
