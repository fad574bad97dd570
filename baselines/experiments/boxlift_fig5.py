"""Fig. 5 of the bimanual paper: the learned 1->2->3->4 library on the other objects.

Paper: *Towards Learning Hierarchical Skills for Multi-Phase Manipulation Tasks*, Section IV-B:
"The robot's ability to generalize the motor primitive between different objects was evaluated
by attempting to grasp six novel objects (shown in Fig. 5) using the 1->2->3->4 phase sequence.
Two out of three grasps failed for the bottle, as it tended to topple rather than slide across
the table. Two of the grasps of the green box also failed as a result of low-friction contacts
between metal and metal. The grasps of the other objects all succeeded."

Here: the libraries learned by ``boxlift_fig4`` (``--variant``, default REPS on the stochastic
model; read from ``results/boxlift_fig4/library_<variant>_reps<k>.npz``, learned there first if
missing; trial j of every object runs REPS run j mod ``--reps-runs``, so the objects are
compared on the same learning runs) run the sequence 1->2->3->4 on every object of
``BoxLift-v0`` but the box
(``lfd_gym.envs.box_lift.OBJECTS``: our stand-ins for the paper's six, plus a heavy box),
``--trials`` random poses each, under the protocol of ``boxlift_fig4.execute`` (the task frames
take the object's width and grasp height; a round object is approached along world y). The
model is the box's: nothing is relearned per object.

Writes ``results/boxlift_fig5/``: ``trials.csv`` (extended by a later run, which resumes a run
cut short), ``summary.md`` (beside the paper's),
``fig5.png``, ``meta.json``.

Usage: ``python -m baselines.experiments.boxlift_fig5 [--variant stochastic] [--quiet]``.
"""

from __future__ import annotations

import argparse
import os
import time

import matplotlib
import numpy as np
import pandas as pd

from baselines.experiments.boxlift_fig4 import (
    EXECUTION_SEED,
    KERNEL_LABELS,
    LABELS,
    MODEL_KERNEL,
    REPS_RUNS,
    SEQUENCES,
    execute,
    execution_plan,
    geometry,
    library,
    library_digest,
    planned,
    read_executions,
    wilson,
)
from baselines.library import VARIANTS
from baselines.results import atomic_write_text, write_meta
from lfd_gym.envs.box_lift import OBJECTS
from lfd_gym.progress import progress

#: The paper's outcome per object kind (Section IV-B; our objects stand in for its six).
PAPER = {"metal_box": "fails 2 of 3 (the green metal box)", "bottle": "fails 2 of 3"}
OTHER = "succeeds 3 of 3"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="results/boxlift_fig5")
    parser.add_argument("--library-dir", default="results/boxlift_fig4")
    parser.add_argument("--variant", default="stochastic", choices=VARIANTS)
    parser.add_argument("--kernel", choices=("contact", "rbf"), default=MODEL_KERNEL,
                        help="the model's initial clustering (boxlift_fig4.base_library); "
                        "--library-dir must hold a library of that model")  # fmt: skip
    parser.add_argument("--trials", type=int, default=3)
    parser.add_argument("--reps-runs", type=int, default=REPS_RUNS,
                        help="REPS runs of the library (boxlift_fig4 --reps-runs)")  # fmt: skip
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    args = parser.parse_args()
    t0 = time.perf_counter()
    os.makedirs(args.out, exist_ok=True)
    objects = [o for o in OBJECTS if o != "box"]
    seeds = [EXECUTION_SEED + 500 + i for i in range(args.trials)]
    plan = execution_plan(args.variant, seeds, args.reps_runs)
    libs = {r: library(args.variant, args.library_dir, 5, False, args.quiet, args.kernel,
                       max(r, 0)) for r in sorted(set(plan.values()))}  # fmt: skip
    along = libs[plan[seeds[0]]].geometry["along"]
    path = os.path.join(args.out, "trials.csv")
    # resume: trials already in the file (same object, seed and REPS run) are kept, not rerun;
    # a file from before several REPS runs holds run 0's trials
    digests = {
        r: library_digest(args.library_dir, args.variant, max(r, 0), args.kernel) for r in libs
    }
    rows = planned(read_executions(path, args.variant), plan, digests=digests)
    have = {(r["object"], r["seed"]) for r in rows}
    jobs = [(o, s) for o in objects for s in seeds if (o, s) not in have]
    for name, s in progress(jobs, desc="objects", unit="trial", quiet=args.quiet):
        lib = libs[plan[s]]
        lib.geometry = {**geometry(name), "along": along}
        rows.append({"object": name, "reps_run": plan[s], "library": digests[plan[s]],
                     **execute(lib, SEQUENCES["1-2-3-4"], s, object_name=name)})  # fmt: skip
        atomic_write_text(path, pd.DataFrame(rows).to_csv(index=False))
    df = pd.DataFrame(rows)
    df = df[df.seed.isin(seeds) & df.object.isin(objects)]
    lines = [
        "# BoxLift-v0: Fig. 5 (issues 11, 22; the paper's Section IV-B)",
        "",
        f"The {LABELS[args.variant]} library (learned on the box), sequence 1->2->3->4, "
        f"{args.trials} random poses per object (trial j: REPS run j mod {args.reps_runs}); a "
        f"lift = held 15 s; model: {KERNEL_LABELS[args.kernel]}.",
        "",
        "| object | lifts | first failed transition | paper |",
        "|---|---|---|---|",
    ]
    for name, g in df.groupby("object", sort=False):
        fails = []
        for _, r in g.iterrows():
            bad = [t for t in ("1->2", "2->3", "3->4") if r[t] in (False, "False")]
            fails.append(bad[0] if bad else "-")
        lines.append(
            f"| {name} ({OBJECTS[name].description}) | {int(g.lifted.sum())}/{len(g)} | "
            f"{', '.join(fails)} | {PAPER.get(name, OTHER)} |"
        )
    k, n = int(df.lifted.sum()), len(df)
    lo, hi = wilson(k, n)
    lines += ["", f"All objects: {k}/{n} lifts (95 % CI {100 * lo:.0f}-{100 * hi:.0f} %); the "
              "paper: 14 of 18 (the bottle and the metal box 1 of 3 each)."]  # fmt: skip
    if (df.reps_run >= 0).any():
        per = df.groupby("reps_run").lifted.agg(["sum", "size"])
        lines += [
            "",
            "Lifts per REPS run (all objects): "
            + ", ".join(f"run {r}: {int(k)}/{n}" for r, (k, n) in per.iterrows())
            + ".",
        ]
    reached = {t: int(df[t].isin([True, "True"]).sum()) for t in ("1->2", "2->3", "3->4")}
    lines += [
        "",
        "Per transition over all objects: "
        + ", ".join(f"{t} {v}/{n}" for t, v in reached.items())
        + (
            ". Below the paper's 14 of 18: where a transition fails, see boxlift_fig4's note "
            "(the learned 3->4 primitives' lifts vary from one REPS run to the next while the "
            "model's return of them does not)."
            if k / n < 14 / 18
            else "."
        ),
    ]
    text = "\n".join(lines) + "\n"
    atomic_write_text(os.path.join(args.out, "summary.md"), text)
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 3.5))
    lifts = df.groupby("object", sort=False).lifted.sum()
    x = np.arange(len(lifts))
    ax.bar(x, lifts.values, label="ours")
    paper = [1 if o in PAPER else 3 for o in lifts.index]
    ax.scatter(x, paper, color="k", marker="_", s=400, label="paper (stand-in objects)", zorder=3)
    ax.set_xticks(x, lifts.index, rotation=20)
    ax.set_ylabel(f"lifts of {args.trials}")
    ax.set_ylim(0, args.trials + 0.3)
    ax.legend(fontsize=8)
    ax.set_title(f"BoxLift-v0, Fig. 5: the box's {LABELS[args.variant]} library on other objects")
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "fig5.png"), dpi=120)
    plt.close(fig)
    write_meta(args.out, seeds=seeds, wall_time_s=time.perf_counter() - t0,
               extra={"objects": objects, **vars(args)})  # fmt: skip
    print(text)


if __name__ == "__main__":
    main()
