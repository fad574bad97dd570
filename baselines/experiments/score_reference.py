"""The reference values of the normalised score: a random policy's and the demonstrator's progress.

Measures :func:`lfd_gym.scores.measure_reference` for every lfd-gym id (``REF_EPISODES``
episodes each) and writes ``results/score_reference/``: ``reference.csv`` (per id the mean final
task progress and success count of a uniform random policy and of the demonstrator),
``reference.md`` and ``meta.json``. The constants ``lfd_gym.scores.REF_RANDOM`` /
``REF_DEMONSTRATOR`` are these numbers (``tests/test_scores.py`` checks them against a fresh
measurement)::

    python -m baselines.experiments.score_reference --quiet
    python -m baselines.experiments.score_reference --quiet --out results/score_reference_v1 \
        --ids lfd_gym/WalkJoint-v1 lfd_gym/AppleReach-v1 lfd_gym/BoxLift-v1
"""

from __future__ import annotations

import argparse
import os
import time
from collections.abc import Sequence

import pandas as pd

from baselines.results import atomic_write_text, write_meta
from lfd_gym.progress import progress


def main(argv: Sequence[str] | None = None) -> pd.DataFrame:
    """Measure every id's references and write them (see the module docstring)."""
    import lfd_gym
    from lfd_gym.scores import REF_EPISODES, measure_reference

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=REF_EPISODES)
    parser.add_argument(
        "--ids", nargs="*", default=None, help="only these ids (default: lfd_gym.ENV_IDS)"
    )
    parser.add_argument("--out", default="results/score_reference")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    rows = []
    ids = lfd_gym.ENV_IDS if args.ids is None else tuple(args.ids)
    unknown = sorted(set(ids) - set(lfd_gym.REGISTERED_IDS))
    if unknown or not ids:
        parser.error(f"--ids: expected ids of {list(lfd_gym.REGISTERED_IDS)}, got {unknown}")
    for env_id in progress(ids, desc="score references", quiet=args.quiet):
        c0, w0 = time.process_time(), time.perf_counter()
        r = measure_reference(env_id, args.episodes)
        rows.append(
            {
                "task": env_id,
                "random_progress": r["random"],
                "random_success": f"{r['random_success']}/{r['episodes']}",
                "demonstrator_progress": r["demonstrator"],
                "demonstrator_success": f"{r['demonstrator_success']}/{r['episodes']}",
                "demonstrator": r["demonstrator_kind"],
                "cpu_s": round(time.process_time() - c0, 1),
                "wall_s": round(time.perf_counter() - w0, 1),
            }
        )
    table = pd.DataFrame(rows)
    os.makedirs(args.out, exist_ok=True)
    atomic_write_text(os.path.join(args.out, "reference.csv"), table.to_csv(index=False))
    lines = [
        "# Reference progress of the normalised score",
        "",
        f'Mean final `info["task_progress"]` over {args.episodes} episodes (reset seeds 0..'
        f"{args.episodes - 1}): a uniform random policy in the learner's condition (score 0) "
        "and the task's demonstrator (score 1). `lfd_gym.scores` holds these numbers.",
        "",
        "| task | random progress | random success | demonstrator progress | demonstrator "
        "success | demonstrator |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['task']} | {r['random_progress']:.4f} | {r['random_success']} | "
            f"{r['demonstrator_progress']:.4f} | {r['demonstrator_success']} | "
            f"{r['demonstrator']} |"
        )
    atomic_write_text(os.path.join(args.out, "reference.md"), "\n".join(lines) + "\n")
    write_meta(
        args.out,
        seeds=list(range(args.episodes)),
        wall_time_s=time.perf_counter() - t0,
        extra={"episodes": args.episodes, "ids": list(ids)},
    )
    print("\n".join(lines))
    return table


if __name__ == "__main__":
    main()
