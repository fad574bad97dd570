"""Learning speed of tabular Q-learning with and without sub-goal rewards (any keyframe task).

The shared machinery of the paper's learning experiments (Table IV for the sit-up, the walk
results of Section IV-A2): tabular Q-learning (Eq. (1), alpha 0.25, lambda 0.9, epsilon 0.5;
``baselines.qlearning``), a run ends after ``n_consecutive`` consecutive successful episodes
(converged) or ``max_episodes`` (failed, counted as ``max_episodes``); learning speed = episodes
per run. Sub-goal rewards of Eqs. (2)-(4) in the paper's form (``mode="paper"``) from the medoid
of supported demonstrations, with c^E and c^T set once from them
(``subgoals.reference_and_scales``). Every condition of a task uses the same reference, scales,
environment and learner seeds (run i: ``QLearning(seed=i)``); nothing is tuned per condition.
"""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd
from scipy import stats

from baselines.qlearning import GAMMA, QLearning
from lfd_gym.progress import progress


@dataclass(frozen=True)
class Protocol:
    """One task's learning protocol.

    Attributes
    ----------
    env_id : str
        The task (unsupported condition).
    n_consecutive, max_episodes : int
        When a run has converged, and when it has failed.
    fast : int
        The paper's "runs under N episodes" threshold.
    env_kwargs : dict
        Extra keyword arguments of ``gym.make`` (for example ``timed_state=True``).
    mode : str
        Sub-goal reward form: ``"paper"`` (Eqs. 2-4 as written) or ``"potential"``
        (``reward_shaping``'s potential-based form).
    """

    env_id: str
    n_consecutive: int
    max_episodes: int
    fast: int
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    mode: str = "paper"


def make_env(
    protocol: Protocol, condition: str, reference: np.ndarray, scales: dict[str, float]
) -> Any:
    """The unsupported task wrapped in the sub-goal reward ``condition`` (a ``SHAPINGS`` name).

    The wrapper's discount is the learner's (``baselines.qlearning.GAMMA``): the potential form
    is policy-invariant only then (the paper form does not use it).
    """
    import gymnasium as gym

    import lfd_gym  # noqa: F401
    import reward_shaping

    kwargs: dict[str, Any] = {}
    if condition == "euclidean":
        kwargs["c"] = scales["c_euclidean"]
    elif condition == "time-warping":
        kwargs["c"] = scales["c_time_warping"]
    return reward_shaping.make(
        condition,
        gym.make(protocol.env_id, **protocol.env_kwargs),
        reference=None if condition == "none" else reference,
        mode=protocol.mode,
        gamma=GAMMA,
        **kwargs,
    )


def one_run(args: tuple[Protocol, str, int, np.ndarray, dict[str, float]]) -> dict[str, Any]:
    """One Q-learning run of ``condition`` (a ``reward_shaping.SHAPINGS`` name) with ``seed``."""
    protocol, condition, seed, reference, scales = args
    env = make_env(protocol, condition, reference, scales)
    learner = QLearning(env.unwrapped.n_states, env.action_space.n, seed=seed, gamma=GAMMA)
    result = learner.run(
        env, n_consecutive=protocol.n_consecutive, max_episodes=protocol.max_episodes
    )
    env.close()
    return {
        "condition": condition,
        "seed": seed,
        "episodes": result.episodes,
        "converged": result.converged,
        "successful_episodes": int(result.successes.sum()),
        "returns": " ".join(f"{r:.3f}" for r in result.returns),
    }


def run_all(
    protocol: Protocol,
    conditions: tuple[str, ...],
    n_runs: int,
    reference: np.ndarray,
    scales: dict[str, float],
    workers: int,
    quiet: bool = False,
) -> pd.DataFrame:
    """``n_runs`` runs (seeds 0 .. n_runs - 1) of every condition, in ``workers`` processes.

    A progress bar with ETA counts the runs (``lfd_gym.progress``: none with ``quiet``, in CI or
    without a terminal).
    """
    jobs = [(protocol, c, s, reference, scales) for c in conditions for s in range(n_runs)]
    desc = " ".join([protocol.env_id.split("/")[-1], *map(str, protocol.env_kwargs)])
    with ProcessPoolExecutor(max_workers=workers) as pool:
        results = pool.map(one_run, jobs, chunksize=2)
        rows = progress(results, total=len(jobs), desc=desc, unit="run", quiet=quiet)
        return pd.DataFrame(list(rows))


def bootstrap_ci(x: np.ndarray) -> tuple[float, float]:
    """95 % bootstrap confidence interval of the mean (2000 resamples, fixed seed)."""
    if np.all(x == x[0]):
        return float(x[0]), float(x[0])
    res = stats.bootstrap(
        (x,), np.mean, confidence_level=0.95, n_resamples=2000,
        random_state=np.random.default_rng(0),
    )  # fmt: skip
    return float(res.confidence_interval.low), float(res.confidence_interval.high)


def summarise(
    runs: pd.DataFrame,
    conditions: tuple[str, ...],
    fast: int,
    paper: dict[str, tuple[float, int, int]] | None = None,
) -> pd.DataFrame:
    """Per condition: runs, mean episodes [95 % CI], converged runs, runs under ``fast``.

    ``paper`` maps a condition to the paper's (average episodes, successful runs of 10, runs
    under ``fast`` of 10); conditions the paper did not run get NaN there.
    """
    rows = []
    for condition in conditions:
        sub = runs[runs.condition == condition]
        ep = sub.episodes.to_numpy(dtype=float)
        lo, hi = bootstrap_ci(ep)
        ref = (paper or {}).get(condition, (np.nan, np.nan, np.nan))
        rows.append({
            "reward": condition,
            "runs": len(sub),
            "average_episodes": ep.mean(),
            "ci95_low": lo,
            "ci95_high": hi,
            "successful_runs": int(sub.converged.sum()),
            f"runs_under_{fast}": int((sub.episodes < fast).sum()),
            "paper_average": ref[0],
            "paper_successful_of_10": ref[1],
            f"paper_under_{fast}_of_10": ref[2],
        })  # fmt: skip
    return pd.DataFrame(rows)


def verdict(row: pd.Series, base_mean: float) -> str:
    """Whether a condition learned faster than no shaping: its CI wholly below the no-shaping
    mean ("yes"), wholly above ("no"), or neither ("not significant")."""
    if row.ci95_high < base_mean:
        return "yes"
    return "no" if row.ci95_low > base_mean else "not significant"


def markdown_table(summary: pd.DataFrame, fast: int, paper_none: float | None) -> list[str]:
    """Markdown rows: ours beside the paper's, with the faster-than-none verdicts."""
    base = summary.set_index("reward").loc["none", "average_episodes"]

    def fmt(v: float) -> str:
        return "—" if pd.isna(v) else f"{v:g}"

    lines = [
        f"| reward | average episodes [95% CI] | successful runs | runs under {fast} episodes | "
        f"paper: average | paper: successful / 10 | paper: under {fast} / 10 | "
        "faster than none? ours / paper |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for _, r in summary.iterrows():
        ours = "—" if r.reward == "none" else verdict(r, base)
        if r.reward == "none" or pd.isna(r.paper_average) or paper_none is None:
            theirs = "—"
        else:
            theirs = "yes" if r.paper_average < paper_none else "no"
        lines.append(
            f"| {r.reward} | {r.average_episodes:.1f} [{r.ci95_low:.1f}, {r.ci95_high:.1f}] | "
            f"{r.successful_runs} / {r.runs} | {r[f'runs_under_{fast}']} / {r.runs} | "
            f"{fmt(r.paper_average)} | {fmt(r.paper_successful_of_10)} | "
            f"{fmt(r[f'paper_under_{fast}_of_10'])} | {ours} / {theirs} |"
        )
    return lines


def mean_return_curves(runs: pd.DataFrame, window: int) -> dict[tuple[str, ...], np.ndarray]:
    """Per condition (and state, when ``runs`` has one), the mean return of episode k over runs.

    Returns include the sub-goal rewards, so their scale differs between conditions (as in the
    paper's Figs. 6 and 10); compare the shapes and the convergence, not the levels.

    A converged run keeps its last return for the episodes it did not need (it stopped because
    it had learned, as the paper's average-reward profiles assume). The curve is then smoothed
    with a centred moving average of ``window`` episodes (the paper's low-pass filter).
    """
    keys = ["state", "condition"] if "state" in runs.columns else ["condition"]
    curves = {}
    for key, sub in runs.groupby(keys, sort=False):
        rets = [np.array(r.split(), dtype=float) for r in sub.returns]
        n = max(len(r) for r in rets)
        table = np.array([np.pad(r, (0, n - len(r)), mode="edge") for r in rets])
        mean = table.mean(axis=0)
        if window > 1 and n >= window:
            kernel = np.ones(window) / window
            padded = np.pad(mean, (window // 2, window - 1 - window // 2), mode="edge")
            mean = np.convolve(padded, kernel, mode="valid")
        curves[key if isinstance(key, tuple) else (key,)] = mean
    return curves


def _curves_main(argv: list[str] | None = None) -> None:
    """``curves DIR --window W``: DIR/curves/curves.png from DIR/runs.csv (Figs. 6 and 10)."""
    import argparse
    import os
    import time

    from baselines.results import write_meta

    parser = argparse.ArgumentParser(description="average-reward curves from a runs.csv")
    parser.add_argument("command", choices=("curves",))
    parser.add_argument("directory", help="a results directory with runs.csv")
    parser.add_argument("--window", type=int, default=3, help="moving-average episodes")
    args = parser.parse_args(argv)
    if args.window < 1:
        raise SystemExit(f"--window must be a positive number of episodes, got {args.window}")
    t0 = time.perf_counter()
    runs = pd.read_csv(os.path.join(args.directory, "runs.csv"))
    curves = mean_return_curves(runs, args.window)

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    states = sorted({k[0] for k in curves}) if len(next(iter(curves))) == 2 else [None]
    fig, axes = plt.subplots(1, len(states), figsize=(6 * len(states), 4), squeeze=False)
    for ax, state in zip(axes[0], states, strict=True):
        for key, curve in curves.items():
            if state is None or key[0] == state:
                ax.plot(np.arange(1, len(curve) + 1), curve, label=key[-1], lw=1)
        ax.set_xlabel("episode")
        ax.set_ylabel(f"mean return incl. sub-goal reward ({args.window}-episode average)")
        ax.set_title(f"state: {state}" if state else os.path.basename(args.directory))
        ax.legend(fontsize=8)
    fig.tight_layout()
    out = os.path.join(args.directory, "curves")
    os.makedirs(out, exist_ok=True)
    fig.savefig(os.path.join(out, "curves.png"), dpi=120)
    plt.close(fig)
    write_meta(
        out,
        seeds=sorted(int(s) for s in runs.seed.unique()),
        wall_time_s=time.perf_counter() - t0,
        extra={"source": os.path.join(args.directory, "runs.csv"), "window": args.window},
    )


if __name__ == "__main__":
    _curves_main()
