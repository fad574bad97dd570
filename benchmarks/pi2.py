"""Speed of the apple paper's simulation stage, and its Table 1 figures on a synthetic reach.

The stage: 5000 PI² iterations of 10 roll-outs on 3 DMP axes x 24 via points (the paper: 17 min
in MATLAB on an i7-2600). Timed here on one core (BLAS threads 1, process pinned to one CPU where
the OS allows) against a plain per-roll-out Python loop of the same algorithm
(``optimise_kinematic(..., backend="loop")``: each roll-out integrated step by step, costs and
the PI² update in loops, same random draws), run for fewer iterations and scaled linearly.

Then the Table 1 percentages (mean and standard error over seeds) for MSA and MCA.

Run from the repository root::

    python benchmarks/pi2.py [--iterations 5000] [--loop-iterations 20] [--seeds 0 1 2 3 4]
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import platform  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

from baselines.dmp import minimum_jerk_reach  # noqa: E402
from baselines.pi2 import optimise_kinematic  # noqa: E402
from lfd_gym.progress import progress  # noqa: E402

# Synthetic reach-to-grasp demonstration in robot-base coordinates (mm), a stand-in for the
# paper's FASTRAK wrist recordings: a minimum-jerk line plus a lateral/upward arc.
_DEMO_START = (600.0, -300.0, 400.0)  # mm
_DEMO_END = (1000.0, 100.0, 900.0)  # mm, the apple
_DEMO_ARC = (0.0, 80.0, 120.0)  # mm, mid-movement offset of the arc
_GOAL_OFFSET = (6.0, -6.0, 6.0)  # mm, robot goal minus demonstrated end (|offset| ≈ 10 mm)
_N_POINTS = 24  # via points (the paper)
_DURATION = 46.0  # s (the paper)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--iterations", type=int, default=5000, help="PI² iterations")
    parser.add_argument(
        "--loop-iterations", type=int, default=20, help="iterations of the plain loop (scaled)"
    )
    parser.add_argument("--repeats", type=int, default=3, help="timed repeats (best is kept)")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    args = parser.parse_args()

    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
        cores = f"pinned to CPU {min(os.sched_getaffinity(0))}"
    else:
        cores = "not pinned"
    demo = minimum_jerk_reach(_DEMO_START, _DEMO_END, _N_POINTS, arc=_DEMO_ARC)
    goal = demo[-1] + np.array(_GOAL_OFFSET)
    common = dict(goal=goal, duration=_DURATION, seed=0)

    print(f"PI² simulation stage: {args.iterations} iterations x 10 roll-outs x 3 axes x 24 points")
    print(f"python {platform.python_version()}, numpy {np.__version__}, {platform.processor()}")
    print(f"one core: BLAS threads 1, {cores}\n")

    for cost in ("msa", "mca"):
        optimise_kinematic(demo, cost=cost, n_iterations=10, **common)  # warm-up
        walls, totals = [], []
        for _ in progress(
            range(args.repeats), desc=f"{cost} timing", unit="run", quiet=args.quiet, leave=False
        ):
            t0 = time.perf_counter()
            res = optimise_kinematic(demo, cost=cost, n_iterations=args.iterations, **common)
            totals.append(time.perf_counter() - t0)
            walls.append(res.wall_time_s)
        loop = optimise_kinematic(
            demo, cost=cost, n_iterations=args.loop_iterations, backend="loop", **common
        )
        scale = args.iterations / args.loop_iterations
        check = optimise_kinematic(demo, cost=cost, n_iterations=args.loop_iterations, **common)
        w = check.weights_learned
        agree = np.abs(w - loop.weights_learned).max() / np.abs(w).max()
        print(
            f"[{cost.upper()}] vectorised: {min(walls):.3f} s learning loop "
            f"({min(totals):.3f} s with set-up and evaluation; best of {args.repeats})"
        )
        print(
            f"[{cost.upper()}] plain loop: {loop.wall_time_s:.3f} s for "
            f"{args.loop_iterations} iterations, scaled x{scale:g} to "
            f"{loop.wall_time_s * scale:.1f} s for {args.iterations}"
        )
        print(
            f"[{cost.upper()}] speed-up: x{loop.wall_time_s * scale / min(walls):.0f} "
            f"(paper, MATLAB: 17 min = 1020 s); loop and vectorised weights after "
            f"{args.loop_iterations} iterations agree to {agree:.1e} (relative)\n"
        )

    print(
        f"Table 1 analogue: % change after {args.iterations} iterations, mean (S.E.) over "
        f"seeds {args.seeds}; synthetic reach, goal offset {_GOAL_OFFSET} mm"
    )
    keys = ("distance_to_goal", "distance_to_demo", "acceleration", "total")
    print(f"{'':4} " + " ".join(f"{k:>22}" for k in keys) + f" {'|p(N)-g| mm':>18}")
    for cost in ("msa", "mca"):
        seeds = progress(
            args.seeds, desc=f"Table 1 {cost}", unit="seed", quiet=args.quiet, leave=False
        )
        runs = [
            optimise_kinematic(demo, goal, cost, args.iterations, seed=s, duration=_DURATION)
            for s in seeds
        ]
        cells = []
        for key in keys:
            x = np.array([r.percent_change[key] for r in runs])
            se = x.std(ddof=1) / np.sqrt(len(x)) if len(x) > 1 else float("nan")
            cells.append(f"{x.mean():>14.1f} ({se:5.2f})")
        gd = np.array([r.goal_distance for r in runs])
        print(
            f"{cost.upper():4} " + " ".join(cells) + f" {gd[0, 0]:>8.3f} -> {gd[:, 1].mean():.4f}"
        )


if __name__ == "__main__":
    main()
