"""Scale of the results store: write N synthetic cells, one transaction each, then report them.

The issue's target: 100,000 cells written to the store and reported in under 60 s and 2 GiB.
The cells look like real ones (a metrics record, a 6-point learning curve, config, versions) and
are spread over 5 tasks x 7 conditions x 5 learners x N / 175 seeds. Writes go through
``Store.write`` (one transaction per cell, as the runner does); the report is
``baselines.bench.report.report`` with its default 2000 bootstrap resamples, PNGs included.

Usage: ``python benchmarks/store.py [--cells 100000] [--out /tmp/lfd-bench-store]``
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import time

import numpy as np

from baselines.bench.report import report
from baselines.bench.store import Store

TASKS = [f"lfd_gym/Task{i}-v0" for i in range(5)]
CONDITIONS = [("none", "paper")] + [
    (s, m) for s in ("pts-lcs", "euclidean", "time-warping") for m in ("paper", "potential")
]
LEARNERS = ["qlearning", "ppo", "sac", "td3", "a2c"]


def synthetic_rows(n: int, rng: np.random.Generator):
    """``n`` cell rows; success rates drawn per (task, condition, learner) group."""
    groups = [(t, c, lrn) for t in TASKS for c in CONDITIONS for lrn in LEARNERS]
    per = int(np.ceil(n / len(groups)))
    k = 0
    for gi, (task, (shaping, mode), learner) in enumerate(groups):
        p = rng.uniform(0.1, 0.9)
        for seed in range(per):
            if k == n:
                return
            curve = np.clip(np.linspace(0, p, 6) + rng.normal(0, 0.05, 6), 0, 1).round(2)
            first = int(rng.integers(1, 5000)) if rng.random() < p else None
            yield {
                "experiment": "synthetic", "key": f"{gi:04d}-{seed:06d}", "status": "done",
                "task": task, "shaping": shaping, "mode": mode, "learner": learner, "seed": seed,
                "config": {"task": task, "shaping": shaping, "mode": mode, "learner": learner,
                           "seed": seed, "steps": 5000},
                "metrics": {"success_rate": float(curve[-1]), "return": float(rng.normal()),
                            "auc": float(np.trapezoid(curve, np.linspace(0, 1, 6))),
                            "train_steps": 5000, "train_episodes": int(rng.integers(10, 500)),
                            "episodes_to_first_success": None if first is None else first // 10,
                            "steps_to_first_success": first},
                "curve": [[i * 1000, float(c), 0.0] for i, c in enumerate(curve)],
                "versions": {"lfd_gym": "0.1.0"}, "git_revision": "synthetic",
                "wall_time_s": float(rng.uniform(1, 100)),
            }  # fmt: skip
            k += 1


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cells", type=int, default=100_000)
    parser.add_argument("--out", default="/tmp/lfd-bench-store")
    args = parser.parse_args()
    shutil.rmtree(args.out, ignore_errors=True)
    os.makedirs(args.out)
    rng = np.random.default_rng(0)
    t0, c0 = time.perf_counter(), time.process_time()
    with Store(os.path.join(args.out, "store.sqlite")) as store:
        for row in synthetic_rows(args.cells, rng):
            store.write(row)
        t_write, c_write = time.perf_counter() - t0, time.process_time() - c0
        t1, c1 = time.perf_counter(), time.process_time()
        table, _ = report(store, "synthetic", os.path.join(args.out, "report"),
                          command="python benchmarks/store.py")  # fmt: skip
        t_report, c_report = time.perf_counter() - t1, time.process_time() - c1
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20  # KiB -> GiB
    size = os.path.getsize(os.path.join(args.out, "store.sqlite")) / 2**20
    print(f"cells: {args.cells}  groups in the table: {len(table)}")
    print(f"write (one transaction per cell): {t_write:.1f} s wall, {c_write:.1f} s CPU")
    print(f"report (tables, CIs, PNGs): {t_report:.1f} s wall, {c_report:.1f} s CPU")
    print(f"total: {t_write + t_report:.1f} s wall, {c_write + c_report:.1f} s CPU (target < 60 s)")
    print(f"load average at the end: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cpus")
    print(f"peak RSS: {peak:.2f} GiB (target < 2 GiB); store file {size:.0f} MiB")


if __name__ == "__main__":
    main()
