"""Apple reach-to-grasp: the paper's Tables 1-2, Figs. 3-4, and grasp success on AppleReach-v0.

*Integrating simulation with robotic learning from demonstration*. Each sub-command writes
Markdown + CSV (or PNG) and ``meta.json`` into its own directory under ``results/apple/``:

``table1``  For all six human demonstrations (``lfd_gym.human_demos``, seed ``--demo-seed``)
            and both costs, the % change after 5000 simulated PI² iterations in distance to goal,
            distance to the demonstration, acceleration (MSA) or acceleration change (MCA) and
            total (``baselines.pi2.KinematicResult.percent_change``), ``--seeds`` PI² seeds per
            demonstration; mean, S.E. and 95 % CI (Student t) over the demonstrations (each the
            mean over its seeds), the seed-level S.E., and the paper's figures beside ours.
``table2``  For one demonstration (``--demo``, default A-front), the same terms measured on the
            MuJoCo arm (grasp site at the 24 via-point times) for the DMPs after each stage:
            LfD only, after simulation, after simulation + 2 PI² iterations on the arm; % change
            against LfD only (the paper's Table 2 is "after simulation" against LfD).
``figures`` Fig. 3 (cost against iterations, MSA and MCA, all demonstrations) and Fig. 4
            (demonstrated, initial-DMP and learned trajectories per axis and in 3-D, kinematic
            and executed on the arm).
``success`` Reach-to-grasp success on ``AppleReach-v0`` over ``--apples`` randomised apples for
            the DMPs after each stage, learned for the default apple and retargeted to each new
            apple by moving the DMP goal to the new apple's grasp position. ``--strict`` adds
            the strict grasp test (``baselines.apple_stages.StrictGraspTest``: pose error at
            the moment the fingers close, no contact before, apple still hanging) beside the
            env's; ``--clearance MM`` adds simulation stages with the grasp planner's clearance
            term and/or σ in mm of path change (``CLEARANCE_STAGES``) and a gap figure.
``noise_units`` Table 1 for σ in ``NOISE_SWEEP`` in each unit of the exploration noise
            (``baselines.pi2.noise_scale``: on the weights, or in mm of path change), with a
            PNG of the four terms against σ and the paper's values marked.

``all``     table1, table2, figures and success with their defaults.

Robot start y0: the grasp site at the arm's home posture; goal g: the apple's centre (where the
grasp site must be); T = 46 s, N = 24 (the paper). Costs and PI² settings as the paper
(10 roll-outs, σ = 20, 5000 simulated and 2 hardware iterations).

Usage: ``python -m baselines.experiments.apple {table1,table2,figures,success,noise_units,all}
[options]``

The committed results (one core; wall times in each meta.json)::

    python -m baselines.experiments.apple table1      # results/apple/table1, ~0.5 min
    python -m baselines.experiments.apple table2      # results/apple/table2, ~3 min
    python -m baselines.experiments.apple figures     # results/apple/figures, ~0.2 min
    python -m baselines.experiments.apple success     # results/apple/success, ~4.5 min
    python -m baselines.experiments.apple success --demos B-front B-side C-front C-side \
        --out results/apple/success_other_demos       # ~9 min
    python -m baselines.experiments.apple noise_units # results/apple/noise_units, ~4.5 min CPU
    python -m baselines.experiments.apple success --strict --demos A-front C-front \
        --out results/apple/success_strict            # ~5 min CPU
    python -m baselines.experiments.apple success --strict --demos A-side B-front C-side \
        --out results/apple/success_strict_other_demos  # ~6.5 min CPU
    python -m baselines.experiments.apple success --strict --clearance 10 --demos B-side \
        --out results/apple/success_strict_clearance  # ~5 min CPU
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import os
import sys
import time
from collections.abc import Sequence

import numpy as np
import pandas as pd
from scipy import stats

from baselines.apple_stages import (
    DURATION,
    N_POINTS,
    STRICT_ORIENTATION_TOLERANCE_DEG,
    STRICT_POSITION_TOLERANCE,
    ArmExecutor,
    GraspTarget,
    dmp_via_points,
    gripper_gap,
    hardware_stage,
    measured_terms,
    percent_change,
    retarget,
    simulation_stage,
)
from baselines.costs import cost_scales
from baselines.pi2 import DEFAULT_NOISE_UNITS, NOISE_STD, NOISE_UNITS
from baselines.results import atomic_write_text, write_meta
from lfd_gym.envs.apple_reach import DEFAULT_APPLE_POSITION, DEFAULT_STEM_DIRECTION
from lfd_gym.human_demos import HumanDemo, human_demonstrations
from lfd_gym.progress import progress, progress_bar

RESULTS = os.path.join("results", "apple")
TERMS = ("distance_to_goal", "distance_to_demo", "acceleration", "total")
TERM_TITLES = {
    "distance_to_goal": "Distance to goal %",
    "distance_to_demo": "Distance to demo %",
    "acceleration": "Acceleration (value/change) %",
    "total": "Total %",
}
#: The paper's Table 1 (% change, S.E.) and Table 2 (% change), keyed by cost and term.
PAPER_TABLE1 = {
    "msa": {"distance_to_goal": (-98.0, 0.05), "distance_to_demo": (47.9, 0.6),
            "acceleration": (-21.9, 0.1), "total": (-52.3, 0.2)},
    "mca": {"distance_to_goal": (-85.5, 0.2), "distance_to_demo": (166.6, 2.1),
            "acceleration": (-51.9, 0.3), "total": (-53.1, 0.3)},
}  # fmt: skip
PAPER_TABLE2 = {
    "msa": {"distance_to_goal": -73.0, "distance_to_demo": -14.2, "acceleration": -4.0,
            "total": -69.5},
    "mca": {"distance_to_goal": -61.4, "distance_to_demo": 3.4, "acceleration": -20.6,
            "total": -27.4},
}  # fmt: skip
COSTS = ("msa", "mca")
DEFAULT_SEEDS = (0, 1, 2, 3, 4)
DEFAULT_DEMO = "A-front"
SUCCESS_DEMOS = ("A-front", "A-side")
APPLE_SEED = 10_000  # reset seeds of the randomised apples: 10000, 10001, ...


# --------------------------------------------------------------------------- helpers


def _default_target(demo: HumanDemo) -> GraspTarget:
    return GraspTarget(DEFAULT_APPLE_POSITION, DEFAULT_STEM_DIRECTION, demo.approach)


def _pick(demos: Sequence[HumanDemo], name: str) -> HumanDemo:
    for d in demos:
        if d.name == name:
            return d
    raise ValueError(f"--demo must be one of {[d.name for d in demos]}, got {name!r}")


def _mean_se_ci(x: np.ndarray) -> tuple[float, float, float, float]:
    """Mean, standard error, and the 95 % Student-t interval of the mean."""
    x = np.asarray(x, dtype=float)
    mean = float(x.mean())
    if len(x) < 2:
        return mean, math.nan, math.nan, math.nan
    se = float(x.std(ddof=1) / math.sqrt(len(x)))
    half = float(stats.t.ppf(0.975, len(x) - 1)) * se
    return mean, se, mean - half, mean + half


def _wilson(k: int, n: int) -> tuple[float, float]:
    """95 % Wilson score interval of a success rate k / n."""
    if n == 0:
        return math.nan, math.nan
    z = 1.959963984540054
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return centre - half, centre + half


def _write(out: str, name: str, text: str) -> None:
    atomic_write_text(os.path.join(out, name), text)


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


# --------------------------------------------------------------------------- Table 1


#: The command line recorded in meta.json (set by :func:`main`).
_COMMAND = {"line": "python -m baselines.experiments.apple"}


def _command() -> str:
    return _COMMAND["line"]


def table1(
    seeds: Sequence[int], demo_seed: int, n_iterations: int, out: str, quiet: bool = False
) -> pd.DataFrame:
    """Run Table 1 and write ``table1.md``, ``table1.csv``, ``runs.csv`` to ``out``."""
    t0 = time.perf_counter()
    demos = human_demonstrations(demo_seed)
    y0 = ArmExecutor().home_mm()
    jobs = list(itertools.product(demos, COSTS, seeds))
    bar = progress(jobs, desc="Table 1", unit="run", quiet=quiet)
    runs = pd.DataFrame(_kinematic_rows(bar, y0, n_iterations))
    table = _table1_summary(runs)
    os.makedirs(out, exist_ok=True)
    _write(out, "runs.csv", runs.to_csv(index=False))
    _write(out, "table1.csv", table.to_csv(index=False))
    _write(out, "table1.md", _table1_markdown(table, runs, seeds, demo_seed, n_iterations))
    write_meta(
        out, command=_command(), seeds=list(seeds), wall_time_s=time.perf_counter() - t0,
        extra={"demo_seed": demo_seed, "n_iterations": n_iterations, "y0_mm": y0.tolist(),
               "goal_mm": (1000 * DEFAULT_APPLE_POSITION).tolist(), "duration_s": DURATION},
    )  # fmt: skip
    return table


def _kinematic_rows(
    jobs, y0: np.ndarray, n_iterations: int, noise_std: float = NOISE_STD,
    noise_units: str = DEFAULT_NOISE_UNITS,
) -> list[dict]:  # fmt: skip
    """One Table 1 row per (demonstration, cost, seed) job: % changes and mm figures."""
    rows = []
    for demo, cost, seed in jobs:
        goal = _default_target(demo).goal_mm
        res = simulation_stage(
            demo.trajectory, y0, goal, cost=cost, n_iterations=n_iterations, seed=seed,
            noise_std=noise_std, noise_units=noise_units,
        )  # fmt: skip
        pc = res.percent_change
        gd0, gd1 = res.goal_distance
        dd0, dd1 = res.demo_distance
        rows.append({
            "demo": demo.name, "cost": cost, "seed": seed, **pc,
            "goal_distance_mm_initial": gd0, "goal_distance_mm_learned": gd1,
            "demo_rms_mm_initial": dd0, "demo_rms_mm_learned": dd1,
            "wall_time_s": res.wall_time_s,
        })  # fmt: skip
    return rows


def _table1_summary(runs: pd.DataFrame) -> pd.DataFrame:
    """Mean, S.E. and 95 % CI over the demonstrations (each the mean over its seeds)."""
    summary = []
    for cost in COSTS:
        sub = runs[runs.cost == cost]
        per_demo = sub.groupby("demo", sort=False)[list(TERMS)].mean()
        for term in TERMS:
            mean, se, lo, hi = _mean_se_ci(per_demo[term].to_numpy())
            seed_se = float(sub[term].std(ddof=1) / math.sqrt(len(sub)))
            paper, paper_se = PAPER_TABLE1[cost][term]
            summary.append({
                "cost": cost, "term": term, "mean": mean, "se_demos": se, "ci95_low": lo,
                "ci95_high": hi, "se_runs": seed_se, "n_demos": len(per_demo),
                "n_runs": len(sub), "paper": paper, "paper_se": paper_se,
                "agrees_with_paper_sign": bool(np.sign(mean) == np.sign(paper)),
                "ci_excludes_zero": bool(lo > 0 or hi < 0),
            })  # fmt: skip
    return pd.DataFrame(summary)


def _table1_markdown(
    table: pd.DataFrame, runs: pd.DataFrame, seeds: Sequence[int], demo_seed: int, n_it: int
) -> str:
    lines = [
        "# Table 1: improvement of simulated trajectories after training in simulation",
        "",
        f"% change after {n_it} PI² iterations (kinematic model), learned vs LfD DMP; negative "
        "is an improvement. Ours: mean over the 6 human demonstrations (lfd_gym.human_demos, "
        f"seed {demo_seed}), each the mean over PI² seeds {list(seeds)}; S.E. and 95 % CI "
        "(Student t, 5 d.f.) over the demonstrations, S.E. over all runs in brackets. The "
        "paper: mean (S.E.) over its 6 demonstrations.",
        "",
        "| cost | term | ours: mean (S.E. demos; S.E. runs) | 95 % CI | paper: mean (S.E.) | "
        "agrees with paper's sign | CI excludes 0 |",
        "|---|---|---|---|---|---|---|",
    ]
    for _, r in table.iterrows():
        lines.append(
            f"| {r.cost.upper()} | {TERM_TITLES[r.term]} | {r['mean']:.1f} ({r.se_demos:.2f}; "
            f"{r.se_runs:.2f}) | [{r.ci95_low:.1f}, {r.ci95_high:.1f}] | {r.paper:.1f} "
            f"({r.paper_se:g}) | {'yes' if r.agrees_with_paper_sign else '**no**'} | "
            f"{'yes' if r.ci_excludes_zero else 'no'} |"
        )
    lines += [
        "",
        "## Per demonstration (mean over seeds)",
        "",
        "| demo | cost | goal % | demo % | accel. % | total % | |p(N)-g| mm LfD -> learned | "
        "RMS to demo mm LfD -> learned |",
        "|---|---|---|---|---|---|---|---|",
    ]
    agg = runs.groupby(["demo", "cost"], sort=False).mean(numeric_only=True).reset_index()
    for _, r in agg.iterrows():
        lines.append(
            f"| {r.demo} | {r.cost.upper()} | {r.distance_to_goal:.1f} | "
            f"{r.distance_to_demo:.1f} | {r.acceleration:.1f} | {r.total:.1f} | "
            f"{r.goal_distance_mm_initial:.2f} -> {r.goal_distance_mm_learned:.3f} | "
            f"{r.demo_rms_mm_initial:.1f} -> {r.demo_rms_mm_learned:.1f} |"
        )
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------- noise units

#: σ of the sensitivity sweep, per unit (the issue's {2, 20, 200} in each, and a few more).
NOISE_SWEEP = {"weight": (2.0, 20.0, 200.0, 2000.0), "displacement": (0.5, 2.0, 5.0, 20.0, 200.0)}
_UNIT_TITLES = {
    "weight": "σ on the weights w (acceleration units of Eq. (1))",
    "displacement": "σ in mm of peak path change",
}


def noise_units(
    sweep: dict[str, Sequence[float]], seeds: Sequence[int], demo_seed: int, n_iterations: int,
    out: str, quiet: bool = False,
) -> pd.DataFrame:  # fmt: skip
    """Table 1 for every (noise units, σ) of ``sweep``; ``noise_units.md/.csv/.png``, runs.csv."""
    t0 = time.perf_counter()
    demos = human_demonstrations(demo_seed)
    y0 = ArmExecutor().home_mm()
    configs = [(u, float(sig)) for u in NOISE_UNITS for sig in sweep.get(u, ())]
    if not configs:
        raise ValueError(f"sweep must give sigmas for at least one of {NOISE_UNITS}")
    jobs = list(itertools.product(configs, demos, COSTS, seeds))
    bar = progress_bar(total=len(jobs), desc="noise units", unit="run", quiet=quiet)
    all_runs, tables = [], []
    for units, sigma in configs:
        sub_jobs = [(d, c, s) for (cfg, d, c, s) in jobs if cfg == (units, sigma)]
        rows = []
        for job in sub_jobs:
            rows += _kinematic_rows([job], y0, n_iterations, noise_std=sigma, noise_units=units)
            bar.update()
        runs = pd.DataFrame(rows).assign(noise_units=units, noise_std=sigma)
        table = _table1_summary(runs).assign(noise_units=units, noise_std=sigma)
        mm = runs.groupby("cost")[
            [
                "demo_rms_mm_initial",
                "demo_rms_mm_learned",
                "goal_distance_mm_initial",
                "goal_distance_mm_learned",
            ]
        ].mean()
        table = table.join(mm, on="cost")
        table["paper_within_ci"] = (table.paper >= table.ci95_low) & (
            table.paper <= table.ci95_high
        )
        all_runs.append(runs)
        tables.append(table)
    bar.close()
    runs = pd.concat(all_runs, ignore_index=True)
    table = pd.concat(tables, ignore_index=True)
    os.makedirs(out, exist_ok=True)
    _write(out, "runs.csv", runs.to_csv(index=False))
    _write(out, "noise_units.csv", table.to_csv(index=False))
    _write(out, "noise_units.md", _noise_units_markdown(table, seeds, demo_seed, n_iterations))
    _noise_units_figure(table, os.path.join(out, "noise_units.png"))
    write_meta(
        out, command=_command(), seeds=list(seeds), wall_time_s=time.perf_counter() - t0,
        extra={"demo_seed": demo_seed, "n_iterations": n_iterations,
               "sweep": {u: [float(x) for x in v] for u, v in sweep.items()},
               "default_noise_units": DEFAULT_NOISE_UNITS, "default_noise_std": NOISE_STD,
               "files": ["noise_units.md", "noise_units.csv", "noise_units.png", "runs.csv"]},
    )  # fmt: skip
    return table


def _noise_units_markdown(table: pd.DataFrame, seeds: Sequence[int], ds: int, n_it: int) -> str:
    lines = [
        "# Table 1 against the exploration noise: units and size of σ",
        "",
        f"% change after {n_it} PI² iterations (kinematic model), learned vs LfD DMP, as in "
        f"``results/apple/table1`` (6 human demonstrations of lfd_gym.human_demos seed {ds}, "
        f"PI² seeds {list(seeds)}; mean over the demonstrations with its 95 % Student-t CI). "
        "Units (``baselines.pi2.noise_scale``): **weight** = σ on the forcing-term weights of "
        "Eq. (3) (the default, and the committed Table 1 at σ = 20); **displacement** = σ in mm "
        "of the peak path change a single weight change produces (weight b explored with "
        "σ / c_b, c_b its peak position response). Signs = how many of the 4 terms have the "
        "paper's sign; in CI = how many of the paper's 4 values lie in our 95 % CI.",
        "",
        "| units | σ | cost | goal % | demo % | accel. % | total % | signs | in CI | "
        "RMS to demo mm LfD -> learned | |p(N)-g| mm learned |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for (units, sigma, cost), sub in table.groupby(["noise_units", "noise_std", "cost"],
                                                   sort=False):  # fmt: skip
        sub = sub.set_index("term")
        cells = [
            f"{m:.1f} [{lo:.1f}, {hi:.1f}]"
            for m, lo, hi in sub.loc[list(TERMS), ["mean", "ci95_low", "ci95_high"]].to_numpy()
        ]
        r = sub.iloc[0]
        lines.append(
            f"| {units} | {sigma:g} | {cost.upper()} | "
            + " | ".join(cells)
            + f" | {int(sub.agrees_with_paper_sign.sum())}/4 | {int(sub.paper_within_ci.sum())}/4"
            f" | {r.demo_rms_mm_initial:.1f} -> {r.demo_rms_mm_learned:.1f} | "
            f"{r.goal_distance_mm_learned:.3f} |"
        )
    for cost in COSTS:
        paper = PAPER_TABLE1[cost]
        lines.append(
            f"| paper | 20 | {cost.upper()} | "
            + " | ".join(f"{paper[t][0]:.1f} ({paper[t][1]:g})" for t in TERMS)
            + " | 4/4 | | | |"
        )
    return "\n".join(lines) + "\n"


def _noise_units_figure(table: pd.DataFrame, path: str) -> None:
    plt = _plt()
    fig, axes = plt.subplots(2, 4, figsize=(15, 6.5))
    order = ("distance_to_demo", "total", "distance_to_goal", "acceleration")
    colors = {"weight": "tab:blue", "displacement": "tab:red"}
    for row, cost in enumerate(COSTS):
        for col, term in enumerate(order):
            ax = axes[row, col]
            for units in NOISE_UNITS:
                sub = table[(table.cost == cost) & (table.term == term)
                            & (table.noise_units == units)].sort_values("noise_std")  # fmt: skip
                if sub.empty:
                    continue
                err = np.vstack([sub["mean"] - sub.ci95_low, sub.ci95_high - sub["mean"]])
                ax.errorbar(sub.noise_std, sub["mean"], yerr=err, marker="o", ms=4, capsize=3,
                            color=colors[units], label=_UNIT_TITLES[units])  # fmt: skip
            paper = PAPER_TABLE1[cost][term][0]
            ax.axhline(paper, color="k", ls="--", lw=1, label=f"paper ({paper:g} %)")
            ax.axhline(0.0, color="gray", lw=0.5)
            ax.axvline(20.0, color="gray", ls=":", lw=1)
            ax.plot([20.0], [paper], marker="*", ms=12, color="k", ls="none")
            ax.set_xscale("log")
            if term in ("distance_to_goal", "acceleration"):
                ax.set_yscale("symlog", linthresh=100.0)
            ax.set_title(f"{cost.upper()}: {TERM_TITLES[term]}", fontsize=9)
            ax.set_xlabel("σ (paper: 20)")
            if col == 0:
                ax.set_ylabel("% change, learned vs LfD")
    axes[0, 0].legend(fontsize=7)
    fig.suptitle("Table 1 against exploration noise σ, two readings of its units "
                 "(mean over 6 demonstrations, 95 % CI; star: the paper)")  # fmt: skip
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


# --------------------------------------------------------------------------- Table 2


def _stage_runs(
    executor: ArmExecutor, demo: HumanDemo, y0: np.ndarray, cost: str, seed: int, n_it: int
) -> dict:
    """LfD, simulation and hardware stages for one demonstration, cost and seed."""
    target = _default_target(demo)
    goal = target.goal_mm
    kin = simulation_stage(demo.trajectory, y0, goal, cost=cost, n_iterations=n_it, seed=seed)
    hw = hardware_stage(executor, kin.weights_learned, demo.trajectory, y0, target, cost=cost,
                        seed=seed)  # fmt: skip
    weights = {"lfd": kin.weights_initial, "sim": kin.weights_learned, "hw": hw.weights_learned}
    runs = {k: executor.execute(dmp_via_points(w, y0, goal), target) for k, w in weights.items()}
    return {"kinematic": kin, "hardware": hw, "weights": weights, "executions": runs}


def table2(
    demo_name: str, seeds: Sequence[int], demo_seed: int, n_iterations: int, out: str,
    quiet: bool = False,
) -> pd.DataFrame:  # fmt: skip
    """Run Table 2 and write ``table2.md``, ``table2.csv``, ``runs.csv`` to ``out``."""
    t0 = time.perf_counter()
    demo = _pick(human_demonstrations(demo_seed), demo_name)
    executor = ArmExecutor()
    y0 = executor.home_mm()
    goal = _default_target(demo).goal_mm
    dt = DURATION / (N_POINTS - 1)
    rows = []
    jobs = list(itertools.product(COSTS, seeds))
    for cost, seed in progress(jobs, desc="Table 2", unit="run", quiet=quiet):
        r = _stage_runs(executor, demo, y0, cost, seed, n_iterations)
        ex = r["executions"]
        measured = np.stack([ex[k].measured for k in ("lfd", "sim", "hw")])
        pool = np.concatenate([measured, r["hardware"].rollouts.reshape(-1, N_POINTS, 3)])
        scales = cost_scales(pool, demo.trajectory, goal, kind=cost, dt=dt)
        terms = measured_terms(measured, demo.trajectory, goal, cost=cost, dt=dt,
                               scales=scales)  # fmt: skip
        row = {"cost": cost, "seed": seed}
        for stage_i, stage in enumerate(("lfd", "sim", "hw")):
            for term in TERMS:
                row[f"{stage}_{term}"] = float(terms[term][stage_i])
            row[f"{stage}_goal_mm"] = float(np.linalg.norm(measured[stage_i, -1] - goal))
            row[f"{stage}_success"] = ex[stage].success
            row[f"{stage}_tracking_mm"] = ex[stage].tracking_error
        for term in TERMS:
            row[f"sim_vs_lfd_{term}"] = percent_change(row[f"lfd_{term}"], row[f"sim_{term}"])
            row[f"hw_vs_lfd_{term}"] = percent_change(row[f"lfd_{term}"], row[f"hw_{term}"])
            row[f"hw_vs_sim_{term}"] = percent_change(row[f"sim_{term}"], row[f"hw_{term}"])
            row[f"kinematic_{term}"] = r["kinematic"].percent_change[term]
        row["hw_rollout_cost_it1"] = float(r["hardware"].rollout_costs[0].mean())
        row["hw_rollout_cost_it2"] = float(r["hardware"].rollout_costs[-1].mean())
        rows.append(row)
    runs = pd.DataFrame(rows)
    summary = []
    for cost in COSTS:
        sub = runs[runs.cost == cost]
        for comparison in ("sim_vs_lfd", "hw_vs_lfd", "hw_vs_sim", "kinematic"):
            for term in TERMS:
                mean, se, lo, hi = _mean_se_ci(sub[f"{comparison}_{term}"].to_numpy())
                paper = PAPER_TABLE2[cost][term] if comparison == "sim_vs_lfd" else math.nan
                summary.append({
                    "cost": cost, "comparison": comparison, "term": term, "mean": mean,
                    "se": se, "ci95_low": lo, "ci95_high": hi, "n_seeds": len(sub),
                    "paper": paper,
                    "agrees_with_paper_sign": (
                        bool(np.sign(mean) == np.sign(paper)) if np.isfinite(paper) else None
                    ),
                })  # fmt: skip
    table = pd.DataFrame(summary)
    os.makedirs(out, exist_ok=True)
    _write(out, "runs.csv", runs.to_csv(index=False))
    _write(out, "table2.csv", table.to_csv(index=False))
    _write(out, "table2.md", _table2_markdown(table, runs, demo, seeds, demo_seed))
    write_meta(
        out, command=_command(), seeds=list(seeds), wall_time_s=time.perf_counter() - t0,
        extra={"demo": demo.name, "demo_seed": demo_seed, "n_iterations_sim": n_iterations,
               "n_iterations_hw": 2, "duration_s": DURATION, "y0_mm": y0.tolist(),
               "goal_mm": goal.tolist(), "env_id": "lfd_gym/AppleReach-v0"},
    )  # fmt: skip
    return table


def _table2_markdown(
    table: pd.DataFrame, runs: pd.DataFrame, demo: HumanDemo, seeds: Sequence[int], ds: int
) -> str:
    lines = [
        "# Table 2: improvement measured on the (MuJoCo) robot",
        "",
        f"Demonstration {demo.name} (lfd_gym.human_demos, seed {ds}); each stage's DMP "
        "executed on lfd_gym/AppleReach-v0 through its via-point controller (24 via points, "
        "46 s), the grasp site measured at the via-point times; terms of Eq. (5)/(6) normalised "
        "by the maxima over all trajectories measured on the arm in that run (the three "
        "evaluations and the 20 hardware roll-outs). % change, mean (S.E.) and 95 % CI over PI² "
        f'seeds {list(seeds)}. The paper reports one trajectory per cost, "after simulation" '
        'against LfD; its hardware iterations "did not change the values".',
        "",
        "| cost | comparison | Distance to goal % | Distance to demo % | Acceleration % | "
        "Total % |",
        "|---|---|---|---|---|---|",
    ]
    names = {
        "sim_vs_lfd": "after simulation vs LfD (ours)",
        "hw_vs_lfd": "after simulation + 2 MuJoCo iterations vs LfD",
        "hw_vs_sim": "2 MuJoCo iterations: after vs before",
        "kinematic": "kinematic model (Table 1 measure), after simulation vs LfD",
    }
    for cost in COSTS:
        for comp, title in names.items():
            sub = table[(table.cost == cost) & (table.comparison == comp)].set_index("term")
            cells = [
                f"{sub.loc[t, 'mean']:.1f} ({sub.loc[t, 'se']:.2f}) "
                f"[{sub.loc[t, 'ci95_low']:.1f}, {sub.loc[t, 'ci95_high']:.1f}]"
                for t in TERMS
            ]
            lines.append(f"| {cost.upper()} | {title} | " + " | ".join(cells) + " |")
        paper = PAPER_TABLE2[cost]
        sub = table[(table.cost == cost) & (table.comparison == "sim_vs_lfd")].set_index("term")
        agree = ["yes" if sub.loc[t, "agrees_with_paper_sign"] else "**no**" for t in TERMS]
        lines.append(
            f"| {cost.upper()} | paper, after simulation vs LfD (sign agrees?) | "
            + " | ".join(f"{paper[t]:.1f} ({a})" for t, a in zip(TERMS, agree, strict=True))
            + " |"
        )
    lines += [
        "",
        "## Absolute terms on the arm (mean over seeds) and grasp outcome",
        "",
        "| cost | stage | goal term | demo term | accel. term | total | |p(N)-g| mm | "
        "tracking error mm | grasp success |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    agg = runs.groupby("cost", sort=False).mean(numeric_only=True)
    for cost in COSTS:
        for stage, title in (("lfd", "LfD only"), ("sim", "after simulation"),
                             ("hw", "after sim. + 2 MuJoCo it.")):  # fmt: skip
            r = agg.loc[cost]
            succ = runs[runs.cost == cost][f"{stage}_success"]
            lines.append(
                f"| {cost.upper()} | {title} | {r[f'{stage}_distance_to_goal']:.4f} | "
                f"{r[f'{stage}_distance_to_demo']:.4f} | {r[f'{stage}_acceleration']:.4f} | "
                f"{r[f'{stage}_total']:.4f} | {r[f'{stage}_goal_mm']:.2f} | "
                f"{r[f'{stage}_tracking_mm']:.2f} | {int(succ.sum())}/{len(succ)} |"
            )
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------- figures


def figures(demo_name: str, seed: int, demo_seed: int, n_iterations: int, out: str) -> None:
    """Fig. 3 (cost curves) and Fig. 4 (trajectories) as PNG in ``out``."""
    t0 = time.perf_counter()
    plt = _plt()
    demos = human_demonstrations(demo_seed)
    executor = ArmExecutor()
    y0 = executor.home_mm()
    os.makedirs(out, exist_ok=True)

    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    chosen = {}
    for ax, cost in zip(axes, COSTS, strict=True):
        for demo in demos:
            goal = _default_target(demo).goal_mm
            res = simulation_stage(demo.trajectory, y0, goal, cost=cost,
                                   n_iterations=n_iterations, seed=seed)  # fmt: skip
            highlight = demo.name == demo_name
            ax.plot(res.cost_curve, lw=1.8 if highlight else 0.8, alpha=1 if highlight else 0.6,
                    label=demo.name)  # fmt: skip
            if highlight:
                chosen[cost] = (demo, res)
        ax.set_xlabel("PI² iteration")
        ax.set_ylabel(f"{cost.upper()} cost (Eq. {5 if cost == 'msa' else 6}), sum over axes")
        ax.set_title(f"{cost.upper()}: noise-free DMP cost, seed {seed}")
        ax.set_yscale("log")
    axes[0].legend(fontsize=7, ncol=2)
    fig.suptitle("Fig. 3: cost against iterations (simulation stage)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig3_cost_curve.png"), dpi=120)
    plt.close(fig)

    demo, res = chosen["msa"]
    target = _default_target(demo)
    lfd_run = executor.execute(res.trajectory_initial, target)
    sim_run = executor.execute(res.trajectory_learned, target)
    t = np.linspace(0.0, DURATION, N_POINTS)
    curves = [
        ("demonstrated (human wrist)", demo.trajectory, "k", "-"),
        ("initial DMP (LfD)", res.trajectory_initial, "tab:blue", "-"),
        ("after simulation (5000 it.)", res.trajectory_learned, "tab:red", "-"),
        ("LfD DMP executed on the arm", lfd_run.measured, "tab:blue", ":"),
        ("after simulation, executed on the arm", sim_run.measured, "tab:red", ":"),
    ]
    fig = plt.figure(figsize=(13, 3.8))
    for j, axis in enumerate("xyz"):
        ax = fig.add_subplot(1, 4, j + 1)
        for label, Y, color, ls in curves:
            ax.plot(t, Y[:, j], color=color, ls=ls, marker="." if ls == "-" else None, ms=3,
                    label=label)  # fmt: skip
        ax.axhline(target.goal_mm[j], color="gray", lw=0.6, ls="--")
        ax.set_xlabel("t (s)")
        ax.set_ylabel(f"{axis} (mm, robot base)")
    fig.axes[0].legend(fontsize=6)
    ax = fig.add_subplot(1, 4, 4, projection="3d")
    for label, Y, color, ls in curves:
        ax.plot(Y[:, 0], Y[:, 1], Y[:, 2], color=color, ls=ls, label=label)
    ax.scatter(*target.goal_mm, color="darkred", s=30)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z")
    fig.suptitle(f"Fig. 4: reach-to-grasp trajectories, demonstration {demo.name}, MSA")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig4_trajectories.png"), dpi=120)
    plt.close(fig)
    write_meta(
        out, command=_command(), seeds=[seed], wall_time_s=time.perf_counter() - t0,
        extra={"demo": demo_name, "demo_seed": demo_seed, "n_iterations": n_iterations,
               "files": ["fig3_cost_curve.png", "fig4_trajectories.png"]},
    )  # fmt: skip


# --------------------------------------------------------------------------- success


STRICT_TOLERANCES_MM = (2.0, 5.0, 10.0, 20.0)  # the strict test's curve over its tolerance
#: Stages added by ``--clearance``: (name, noise units, σ, with the clearance term).
CLEARANCE_STAGES = (
    ("sim_clear", "weight", NOISE_STD, True),
    ("sim_mm", "displacement", 2.0, False),
    ("sim_clear_mm", "displacement", 2.0, True),
)


def success(
    demo_names: Sequence[str], n_apples: int, cost: str, seed: int, demo_seed: int,
    n_iterations: int, out: str, quiet: bool = False, strict: bool = False,
    clearance_margin: float | None = None,
) -> pd.DataFrame:  # fmt: skip
    """Grasp success over ``n_apples`` randomised apples for each stage's DMP.

    ``strict`` adds the strict test (``baselines.apple_stages.StrictGraspTest``) beside the
    env's, and its curve over the position tolerance; ``clearance_margin`` (mm) adds the
    simulation stages of ``CLEARANCE_STAGES`` (with the clearance cost term, and/or the noise
    in mm of path change) and a figure of the gripper-apple gap per demonstration
    (``clearance_<demo>.png``). Either writes the strict tables.
    """
    strict = strict or clearance_margin is not None
    os.makedirs(out, exist_ok=True)
    t0 = time.perf_counter()
    demos = human_demonstrations(demo_seed)
    executor = ArmExecutor()
    y0 = executor.home_mm()
    rows = []
    bar = progress_bar(total=len(demo_names) * (1 + n_apples), desc="success", unit="step",
                       quiet=quiet)  # fmt: skip
    for name in demo_names:
        demo = _pick(demos, name)
        stages = _stage_runs(executor, demo, y0, cost, seed, n_iterations)
        if clearance_margin is not None:
            for stage, units, sigma, with_clearance in CLEARANCE_STAGES:
                stages["weights"][stage] = simulation_stage(
                    demo.trajectory, y0, _default_target(demo).goal_mm, cost=cost,
                    n_iterations=n_iterations, seed=seed, noise_std=sigma, noise_units=units,
                    clearance=_default_target(demo) if with_clearance else None,
                    clearance_margin=clearance_margin,
                ).weights_learned  # fmt: skip
            _clearance_figure(executor, demo, y0, stages["weights"], clearance_margin,
                              os.path.join(out, f"clearance_{name}.png"))  # fmt: skip
        bar.update()
        targets = executor.sample_targets(n_apples, APPLE_SEED, demo.approach)
        for i, target in enumerate(targets):
            for stage, w in stages["weights"].items():
                run = executor.execute(retarget(w, y0, target), target)
                dist_goal = float(np.linalg.norm(run.measured[-1] - target.goal_mm))
                rows.append({
                    "demo": name, "stage": stage, "apple": i, "reset_seed": APPLE_SEED + i,
                    "apple_x": target.apple_position[0], "apple_y": target.apple_position[1],
                    "apple_z": target.apple_position[2],
                    "stem_tilt_deg": math.degrees(math.acos(target.stem_direction[2])),
                    "success": run.success, "grasped": run.grasped,
                    "stem_attached": run.stem_attached, "stem_intact": run.stem_intact,
                    "touched_early": run.touched_early, "grasp_distance_m": run.grasp_distance,
                    "grasp_angle_deg": math.degrees(run.grasp_angle),
                    "end_to_goal_mm": dist_goal, "tracking_mm": run.tracking_error,
                    **({"strict_success": run.strict_success,
                        "close_distance_mm": 1000 * run.close_distance,
                        "close_angle_deg": math.degrees(run.close_angle),
                        "min_gap_mm": float(gripper_gap(run.path, target).min())}
                       if strict else {}),
                })  # fmt: skip
            bar.update()
    bar.close()
    runs = pd.DataFrame(rows)
    summary = []
    for (name, stage), sub in runs.groupby(["demo", "stage"], sort=False):
        k, n = int(sub.success.sum()), len(sub)
        lo, hi = _wilson(k, n)
        summary.append({
            "demo": name, "stage": stage, "successes": k, "apples": n, "rate": k / n,
            "wilson95_low": lo, "wilson95_high": hi,
            "touched_early": int(sub.touched_early.sum()),
            "knocked_off": int((~sub.stem_attached & ~sub.grasped).sum()),
            "stem_torn": int((~sub.stem_intact).sum()),
            "median_end_to_goal_mm": float(sub.end_to_goal_mm.median()),
        })  # fmt: skip
        if strict:
            ks = int(sub.strict_success.sum())
            slo, shi = _wilson(ks, n)
            base = (sub.success & ~sub.touched_early & sub.stem_attached
                    & (sub.close_angle_deg <= STRICT_ORIENTATION_TOLERANCE_DEG))  # fmt: skip
            summary[-1].update({
                "strict_successes": ks, "strict_rate": ks / n, "strict_wilson95_low": slo,
                "strict_wilson95_high": shi,
                **{f"strict_at_{tol:g}mm": int((base & (sub.close_distance_mm <= tol)).sum())
                   for tol in STRICT_TOLERANCES_MM},
                "median_close_distance_mm": float(sub.close_distance_mm.median()),
                "max_close_angle_deg": float(sub.close_angle_deg.max()),
                "median_min_gap_mm": float(sub.min_gap_mm.median()),
            })  # fmt: skip
    table = pd.DataFrame(summary)
    os.makedirs(out, exist_ok=True)
    _write(out, "runs.csv", runs.to_csv(index=False))
    _write(out, "success.csv", table.to_csv(index=False))
    if strict:
        _write(out, "success.md", _success_strict_markdown(table, cost, seed, demo_seed, n_apples,
                                                           clearance_margin))  # fmt: skip
    else:
        _write(out, "success.md", _success_markdown(table, cost, seed, demo_seed, n_apples))
    write_meta(
        out, command=_command(), seeds=[seed, *range(APPLE_SEED, APPLE_SEED + n_apples)],
        wall_time_s=time.perf_counter() - t0,
        extra={"demos": list(demo_names), "cost": cost, "demo_seed": demo_seed,
               "pi2_seed": seed, "apple_reset_seeds": [APPLE_SEED, APPLE_SEED + n_apples - 1],
               "n_iterations_sim": n_iterations, "n_iterations_hw": 2,
               "env_id": "lfd_gym/AppleReach-v0", "strict": strict,
               "strict_position_tolerance_m": STRICT_POSITION_TOLERANCE,
               "strict_orientation_tolerance_deg": STRICT_ORIENTATION_TOLERANCE_DEG,
               "clearance_margin_mm": clearance_margin},
    )  # fmt: skip
    return table


def _success_markdown(table: pd.DataFrame, cost: str, seed: int, ds: int, n: int) -> str:
    titles = {"lfd": "LfD only", "sim": "after simulation",
              "hw": "after simulation + 2 MuJoCo iterations"}  # fmt: skip
    lines = [
        "# Reach-to-grasp success on lfd_gym/AppleReach-v0",
        "",
        f"{n} apples drawn from the env's randomisation region (reset seeds {APPLE_SEED}.."
        f"{APPLE_SEED + n - 1}: centre in x [0.80, 1.00], y [-0.20, 0.20], z [0.70, 1.00] m, "
        "stem within 20 deg of vertical). The DMPs of each stage were learned for the default "
        f"apple ({cost.upper()} cost, PI² seed {seed}, demonstrations of lfd_gym.human_demos "
        f"seed {ds}) and retargeted to each apple by moving the DMP goal to its grasp position "
        "(the apple centre; weights and start unchanged); the gripper turns to the grasp "
        "orientation (up axis along the stem, approach = the demonstration's approach made "
        'perpendicular to the stem). Success: ``info["is_success"]`` after the gripper '
        "closed (grasp site within 2 cm of the apple centre, up axis within 25 deg of the stem, "
        "both fingers on the apple, stem intact). 95 % Wilson intervals.",
        "",
        "| demo | stage | success | rate [95 % CI] | touched apple before closing | "
        "knocked off | stem torn | median end-to-goal mm |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for _, r in table.iterrows():
        lines.append(
            f"| {r.demo} | {titles[r.stage]} | {r.successes}/{r.apples} | {r.rate:.2f} "
            f"[{r.wilson95_low:.2f}, {r.wilson95_high:.2f}] | {r.touched_early} | "
            f"{r.knocked_off} | {r.stem_torn} | {r.median_end_to_goal_mm:.2f} |"
        )
    return "\n".join(lines) + "\n"


_STAGE_TITLES = {
    "lfd": "LfD only", "sim": "after simulation", "hw": "after simulation + 2 MuJoCo iterations",
    "sim_clear": "after simulation with the clearance term",
    "sim_mm": "after simulation, σ = 2 mm of path change",
    "sim_clear_mm": "after simulation with the clearance term, σ = 2 mm of path change",
}  # fmt: skip


def _success_strict_markdown(
    table: pd.DataFrame, cost: str, seed: int, ds: int, n: int, margin: float | None
) -> str:
    tols = " / ".join(f"{t:g}" for t in STRICT_TOLERANCES_MM)
    lines = [
        "# Reach-to-grasp success on lfd_gym/AppleReach-v0: the env's test and a strict one",
        "",
        f"{n} apples drawn from the env's randomisation region (reset seeds {APPLE_SEED}.."
        f"{APPLE_SEED + n - 1}), DMPs learned for the default apple ({cost.upper()} cost, PI² "
        f"seed {seed}, demonstrations of lfd_gym.human_demos seed {ds}) and retargeted by "
        "moving the goal, as in ``results/apple/success``. **env test**: "
        '``info["is_success"]`` after the closing (grasp site within 2 cm of the apple centre, '
        "up axis within 25 deg of the stem, both fingers on the apple, stem intact). **strict "
        "test** (``baselines.apple_stages.StrictGraspTest``), judged at the moment the fingers "
        f"start to close: grasp site within {1000 * STRICT_POSITION_TOLERANCE:g} mm of the "
        f"apple centre and up axis within {STRICT_ORIENTATION_TOLERANCE_DEG:g} deg of the stem; "
        "nothing touched the apple before the closing; after it the env test holds and the "
        "apple still hangs from the tree. The strict test's curve over its position tolerance "
        f"({tols} mm, the other conditions unchanged) shows how much the verdict rests on the "
        f"{1000 * STRICT_POSITION_TOLERANCE:g} mm. Gap = free space between the open gripper "
        "(fingers, palm) and the apple along the executed path "
        "(``baselines.apple_stages.gripper_gap``; negative = inside the apple)."
        + (f" Clearance term: margin {margin:g} mm (``finger_clearance``)." if margin else ""),
        "",
        "| demo | stage | env test | strict test [95 % CI] | strict at " + tols + " mm | "
        "touched before closing | knocked off | median error at closing mm | "
        "max angle at closing deg | median min gap mm |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for _, r in table.iterrows():
        curve = " / ".join(str(int(r[f"strict_at_{t:g}mm"])) for t in STRICT_TOLERANCES_MM)
        lines.append(
            f"| {r.demo} | {_STAGE_TITLES[r.stage]} | {r.successes}/{r.apples} | "
            f"{r.strict_successes}/{r.apples} [{r.strict_wilson95_low:.2f}, "
            f"{r.strict_wilson95_high:.2f}] | {curve} | {r.touched_early} | {r.knocked_off} | "
            f"{r.median_close_distance_mm:.2f} | {r.max_close_angle_deg:.1f} | "
            f"{r.median_min_gap_mm:.1f} |"
        )
    return "\n".join(lines) + "\n"


def _clearance_figure(
    executor: ArmExecutor, demo: HumanDemo, y0: np.ndarray, weights: dict, margin: float,
    path: str,
) -> None:  # fmt: skip
    """The gripper-apple gap along each stage's executed path, and the path near the apple."""
    plt = _plt()
    target = _default_target(demo)
    goal = target.goal_mm
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    colors = {"lfd": "tab:blue", "sim": "tab:red", "hw": "tab:orange", "sim_clear": "tab:green",
              "sim_mm": "tab:purple", "sim_clear_mm": "tab:olive"}  # fmt: skip
    R = target.rotation()
    for stage, w in weights.items():
        run = executor.execute(dmp_via_points(w, y0, goal), target)
        t = np.arange(run.path.shape[0]) * executor.env.dt
        gap = gripper_gap(run.path, target)
        label = (f"{_STAGE_TITLES[stage]}: env {'ok' if run.success else 'fail'}, strict "
                 f"{'ok' if run.strict_success else 'fail'}")  # fmt: skip
        axes[0].plot(t, gap, color=colors[stage], label=label)
        rel = (run.path - goal) @ R  # grasp site relative to the apple: up, closing, approach
        axes[1].plot(rel[:, 2], rel[:, 1], color=colors[stage])
        axes[2].plot(rel[:, 2], rel[:, 0], color=colors[stage])
    axes[0].axhline(0.0, color="k", lw=0.8)
    axes[0].axhline(margin, color="gray", ls="--", lw=0.8, label=f"clearance margin {margin:g} mm")
    axes[0].set_ylim(-45, 120)
    axes[0].set_xlabel("t (s)")
    axes[0].set_ylabel("gap open gripper - apple (mm)")
    axes[0].legend(fontsize=7)
    for ax, (j, name) in zip(axes[1:], ((1, "closing"), (0, "up")), strict=True):
        ax.add_patch(plt.Circle((0, 0), 40.0, color="darkred", alpha=0.3))
        for c, h in (((68.0, -5.0), (6.0, 50.0)), ((-68.0, -5.0), (6.0, 50.0))):
            if j == 1:  # finger outlines at the grasp pose, relative to the apple
                ax.add_patch(plt.Rectangle((c[1] - h[1], c[0] - h[0]), 2 * h[1], 2 * h[0],
                                           fill=False, ls=":", color="k"))  # fmt: skip
        ax.set_xlim(-250, 60)
        ax.set_ylim(-150, 150)
        ax.set_aspect("equal")
        ax.set_xlabel("grasp site - apple along the approach axis (mm)")
        ax.set_ylabel(f"... along the {name} axis (mm)")
    axes[1].set_title("path near the apple (fingers dotted at the grasp)", fontsize=9)
    fig.suptitle(f"Demonstration {demo.name}, default apple: does the open gripper clear it?")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


# --------------------------------------------------------------------------- CLI


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(
        prog="python -m baselines.experiments.apple", description=__doc__.splitlines()[0]
    )
    parser.add_argument(
        "experiment",
        choices=["table1", "table2", "figures", "success", "noise_units", "all", "index"],
    )
    parser.add_argument("--seeds", type=int, nargs="+", default=list(DEFAULT_SEEDS),
                        help="PI² seeds (table1, table2)")  # fmt: skip
    parser.add_argument("--seed", type=int, default=0, help="PI² seed (figures, success)")
    parser.add_argument("--demo-seed", type=int, default=0, help="seed of the demonstrations")
    parser.add_argument("--demo", default=DEFAULT_DEMO, help="demonstration (table2, figures)")
    parser.add_argument("--demos", nargs="+", default=list(SUCCESS_DEMOS),
                        help="demonstrations (success)")  # fmt: skip
    parser.add_argument("--apples", type=int, default=50, help="randomised apples (success)")
    parser.add_argument("--cost", choices=COSTS, default="msa", help="cost (success)")
    parser.add_argument("--iterations", type=int, default=5000, help="simulated PI² iterations")
    parser.add_argument("--out", default=None, help="output directory (one experiment)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.add_argument("--strict", action="store_true",
                        help="success: add the strict grasp test (StrictGraspTest)")  # fmt: skip
    parser.add_argument(
        "--clearance",
        type=float,
        default=None,
        metavar="MM",
        help="success: add a stage with the clearance cost term (margin, mm)",
    )
    args = parser.parse_args(argv)
    words = list(sys.argv[1:] if argv is None else argv)
    _COMMAND["line"] = " ".join(["python -m baselines.experiments.apple", *words])
    todo = (
        ["table1", "table2", "figures", "success"]
        if args.experiment == "all"
        else []
        if args.experiment == "index"
        else [args.experiment]
    )
    for name in todo:
        out = args.out if (args.out and len(todo) == 1) else os.path.join(RESULTS, name)
        if name == "table1":
            print(table1(args.seeds, args.demo_seed, args.iterations, out, args.quiet).to_string())
        elif name == "noise_units":
            table = noise_units(NOISE_SWEEP, args.seeds, args.demo_seed, args.iterations, out,
                                args.quiet)  # fmt: skip
            print(table[["noise_units", "noise_std", "cost", "term", "mean"]].to_string())
        elif name == "table2":
            table = table2(args.demo, args.seeds, args.demo_seed, args.iterations, out, args.quiet)
            print(table.to_string())
        elif name == "figures":
            figures(args.demo, args.seed, args.demo_seed, args.iterations, out)
        else:
            print(success(args.demos, args.apples, args.cost, args.seed, args.demo_seed,
                          args.iterations, out, args.quiet, args.strict,
                          args.clearance).to_string())  # fmt: skip
    if not (args.out and len(todo) == 1):  # a run into --out leaves results/apple alone
        write_index(RESULTS)


def write_index(directory: str) -> None:
    """``directory/meta.json`` for the group: each sub-experiment's command, seeds and revision.

    Rebuilt from the sub-directories' own meta.json after every run (or with ``index``).
    """
    t0 = time.perf_counter()
    experiments, seeds, wall = {}, set(), 0.0
    for name in sorted(os.listdir(directory)):
        path = os.path.join(directory, name, "meta.json")
        if not os.path.isfile(path):
            continue
        with open(path) as f:
            sub = json.load(f)
        experiments[name] = {k: sub.get(k) for k in ("command", "revision", "dirty", "wall_time_s")}
        seeds.update(sub.get("seeds") or [])
        wall += float(sub.get("wall_time_s") or 0.0)
    write_meta(
        directory,
        command="python -m baselines.experiments.apple index",
        seeds=sorted(seeds),
        wall_time_s=wall + time.perf_counter() - t0,
        extra={"experiments": experiments, "note": "index of the sub-directories' meta.json"},
    )


if __name__ == "__main__":
    main()
