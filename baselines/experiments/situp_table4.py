"""Sit-up learning speed with and without sub-goal rewards: Table IV of the paper, with more runs.

Protocol (Section IV-A1): tabular Q-learning (Eq. (1), alpha 0.25, lambda 0.9, epsilon 0.5) on
``SitUp-v0`` (unsupported); a run ends after 3 consecutive successful episodes (converged) or 40
episodes (failed); learning speed = episodes per run. Sub-goal rewards of Eqs. (2)-(4) in the
paper's form (``mode="paper"``) from the medoid of 10 supported demonstrations, with c^E and c^T
set once from those demonstrations (``situp_subgoals.reference_and_scales``). Every condition uses
the same reference, scales, environment and learner seeds (run i: ``QLearning(seed=i)``); nothing
is tuned per condition. The paper's Table IV (10 runs each) is printed beside ours.

Usage: ``python -m baselines.experiments.situp_table4 [--runs 50] [--workers 2]``
"""

from __future__ import annotations

import argparse
import os
import time
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np
import pandas as pd
from scipy import stats

from baselines.experiments.situp_subgoals import ENV_ID, reference_and_scales
from baselines.qlearning import QLearning
from baselines.results import atomic_write_text, write_meta

#: Table IV of the paper: average episodes, successful runs (of 10), runs under 14 episodes.
PAPER_TABLE4 = {
    "none": (18.0, 10, 2),
    "pts-lcs": (14.3, 9, 8),
    "euclidean": (19.9, 8, 4),
    "time-warping": (16.9, 10, 4),
}
CONDITIONS = tuple(PAPER_TABLE4)
N_CONSECUTIVE = 3
MAX_EPISODES = 40
FAST = 14  # episodes: the paper's "under 14 episodes" column


def _one_run(args: tuple[str, int, np.ndarray, dict[str, float]]) -> dict[str, Any]:
    import gymnasium as gym

    import lfd_gym  # noqa: F401
    import reward_shaping

    condition, seed, reference, scales = args
    kwargs: dict[str, Any] = {}
    if condition == "euclidean":
        kwargs["c"] = scales["c_euclidean"]
    elif condition == "time-warping":
        kwargs["c"] = scales["c_time_warping"]
    env = reward_shaping.make(
        condition,
        gym.make(ENV_ID),
        reference=None if condition == "none" else reference,
        mode="paper",
        **kwargs,
    )
    learner = QLearning(env.unwrapped.n_states, env.action_space.n, seed=seed)
    result = learner.run(env, n_consecutive=N_CONSECUTIVE, max_episodes=MAX_EPISODES)
    env.close()
    return {
        "condition": condition,
        "seed": seed,
        "episodes": result.episodes,
        "converged": result.converged,
        "returns": " ".join(f"{r:.3f}" for r in result.returns),
    }


def _ci(x: np.ndarray) -> tuple[float, float]:
    if np.all(x == x[0]):
        return float(x[0]), float(x[0])
    res = stats.bootstrap(
        (x,),
        np.mean,
        confidence_level=0.95,
        n_resamples=2000,
        random_state=np.random.default_rng(0),
    )
    return float(res.confidence_interval.low), float(res.confidence_interval.high)


def summarise(runs: pd.DataFrame) -> pd.DataFrame:
    rows = []
    for condition in CONDITIONS:
        sub = runs[runs.condition == condition]
        ep = sub.episodes.to_numpy(dtype=float)
        lo, hi = _ci(ep)
        paper = PAPER_TABLE4[condition]
        rows.append({
            "reward": condition,
            "runs": len(sub),
            "average_episodes": ep.mean(),
            "ci95_low": lo,
            "ci95_high": hi,
            "successful_runs": int(sub.converged.sum()),
            "runs_under_14": int((sub.episodes < FAST).sum()),
            "paper_average": paper[0],
            "paper_successful_of_10": paper[1],
            "paper_under_14_of_10": paper[2],
        })  # fmt: skip
    return pd.DataFrame(rows)


def _markdown(summary: pd.DataFrame, n_runs: int) -> str:
    base = summary.set_index("reward").loc["none", "average_episodes"]
    lines = [
        "# Sit-up learning speed (Table IV of the phase transfer sequence paper)",
        "",
        f"Q-learning on `{ENV_ID}`, {n_runs} runs per reward (seeds 0..{n_runs - 1}), a run "
        f"converges after {N_CONSECUTIVE} consecutive successes and fails at {MAX_EPISODES} "
        "episodes (failed runs count 40). 95% bootstrap CI of the mean. Paper: 10 runs each.",
        "",
        "| reward | average episodes [95% CI] | successful runs | runs under 14 episodes | "
        "paper: average | paper: successful / 10 | paper: under 14 / 10 | faster than none? "
        "ours / paper |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for _, r in summary.iterrows():
        ours = (
            "—"
            if r.reward == "none"
            else (
                "yes" if r.ci95_high < base else ("no" if r.ci95_low > base else "not significant")
            )
        )
        paper = (
            "—"
            if r.reward == "none"
            else ("yes" if r.paper_average < PAPER_TABLE4["none"][0] else "no")
        )
        lines.append(
            f"| {r.reward} | {r.average_episodes:.1f} [{r.ci95_low:.1f}, {r.ci95_high:.1f}] | "
            f"{r.successful_runs} / {r.runs} | {r.runs_under_14} / {r.runs} | "
            f"{r.paper_average} | {r.paper_successful_of_10} | {r.paper_under_14_of_10} | "
            f"{ours} / {paper} |"
        )
    lines += [
        "",
        '"faster than none?" (ours): yes if the condition\'s CI lies wholly below the no-shaping '
        "mean, no if wholly above, else not significant.",
    ]
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="results/situp_table4")
    parser.add_argument("--runs", type=int, default=50)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--demo-seed", type=int, default=0)
    args = parser.parse_args()
    t0 = time.perf_counter()
    supported, ref_index, scales = reference_and_scales(10, args.demo_seed)
    reference = supported[ref_index].sensor_trace
    jobs = [(c, s, reference, scales) for c in CONDITIONS for s in range(args.runs)]
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        runs = pd.DataFrame(list(pool.map(_one_run, jobs, chunksize=4)))
    summary = summarise(runs)
    os.makedirs(args.out, exist_ok=True)
    atomic_write_text(os.path.join(args.out, "runs.csv"), runs.to_csv(index=False))
    atomic_write_text(os.path.join(args.out, "table4.csv"), summary.to_csv(index=False))
    text = _markdown(summary, args.runs)
    atomic_write_text(os.path.join(args.out, "table4.md"), text)
    write_meta(
        args.out,
        seeds=list(range(args.runs)),
        wall_time_s=time.perf_counter() - t0,
        extra={
            "env_id": ENV_ID,
            "demo_seed": args.demo_seed,
            "reference_index": ref_index,
            **scales,
            "mode": "paper",
        },
    )
    print(text)


if __name__ == "__main__":
    main()
