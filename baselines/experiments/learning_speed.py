"""Learning speed of tabular Q-learning with and without sub-goal rewards (any keyframe task).

The shared machinery of the paper's learning experiments (Table IV for the sit-up, the walk
results of Section IV-A2): tabular Q-learning (Eq. (1), alpha 0.25, lambda 0.9, epsilon 0.5;
``baselines.qlearning``), a run ends after ``n_consecutive`` consecutive successful episodes
(converged) or ``max_episodes`` (failed, counted as ``max_episodes``); learning speed = episodes
per run. Sub-goal rewards of Eqs. (2)-(4) in the paper's form (``mode="paper"``) from the medoid
of supported demonstrations, with c^E and c^T set once from them
(``references.reference_and_scales``); the phase-likelihood reward (the multi-phase paper's
STARHMM, Section III-B, as a progress value: ``reward_shaping.PhaseLikelihoodShaping``) from a
phase model fitted on the same supported demonstrations (``references.phase_traces``). Every
condition of a task uses the same demonstrations, reference, scales, environment and learner
seeds (run i: ``QLearning(seed=i)``); nothing is tuned per condition.
"""

from __future__ import annotations

from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd
from scipy import stats

from baselines.experiments.floor import streak_episodes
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
    convergence : str
        ``"exploring"`` (the paper's reading: successes of the epsilon-greedy learning episodes
        count) or ``"greedy"`` (greedy evaluation episodes count; ``QLearning.run``).
    """

    env_id: str
    n_consecutive: int
    max_episodes: int
    fast: int
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    mode: str = "paper"
    convergence: str = "exploring"


def make_env(
    protocol: Protocol,
    condition: str,
    reference: np.ndarray,
    scales: dict[str, float],
    demos: list[np.ndarray] | None = None,
) -> Any:
    """The unsupported task wrapped in the sub-goal reward ``condition`` (a ``SHAPINGS`` name).

    ``reference`` (the medoid's sensor trace) is the reference of the PTS, Euclidean and
    time-warping rewards; ``demos`` (the supported demonstrations' whole-episode traces,
    ``references.phase_traces``) is what the ``"phase-likelihood"`` condition fits its STARHMM on,
    required for it. The wrapper's discount is the learner's (``baselines.qlearning.GAMMA``):
    the potential form is policy-invariant only then (the paper form does not use it).
    """
    import gymnasium as gym

    import lfd_gym  # noqa: F401
    import reward_shaping

    kwargs: dict[str, Any] = {}
    if condition == "euclidean":
        kwargs["c"] = scales["c_euclidean"]
    elif condition == "time-warping":
        kwargs["c"] = scales["c_time_warping"]
    elif condition == "phase-likelihood":
        if not demos:
            raise ValueError(
                "demos must be the supported demonstrations' traces (a non-empty list of "
                f"(T, C) arrays, subgoals.phase_traces) for 'phase-likelihood', got {demos!r}"
            )
        reference = demos
    return reward_shaping.make(
        condition,
        gym.make(protocol.env_id, **protocol.env_kwargs),
        reference=None if condition == "none" else reference,
        mode=protocol.mode,
        gamma=GAMMA,
        **kwargs,
    )


def one_run(args: tuple[Protocol, str, int, np.ndarray, dict[str, float], Any]) -> dict[str, Any]:
    """One Q-learning run of ``condition`` (a ``reward_shaping.SHAPINGS`` name) with ``seed``.

    ``args``: protocol, condition, seed, reference, scales, demos (see :func:`make_env`).
    """
    protocol, condition, seed, reference, scales, demos = args
    env = make_env(protocol, condition, reference, scales, demos)
    learner = QLearning(env.unwrapped.n_states, env.action_space.n, seed=seed, gamma=GAMMA)
    result = learner.run(
        env,
        n_consecutive=protocol.n_consecutive,
        max_episodes=protocol.max_episodes,
        convergence=protocol.convergence,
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
    demos: list[np.ndarray] | None = None,
) -> pd.DataFrame:
    """``n_runs`` runs (seeds 0 .. n_runs - 1) of every condition, in ``workers`` processes.

    ``demos``: the phase-likelihood condition's fitting traces (:func:`make_env`); each worker
    fits the STARHMM once (the wrapper caches fits per process). A progress bar with ETA counts
    the runs (``lfd_gym.progress``: none with ``quiet``, in CI or without a terminal).
    """
    jobs = [(protocol, c, s, reference, scales, demos) for c in conditions for s in range(n_runs)]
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


def improvement_over(base: np.ndarray, x: np.ndarray) -> tuple[float, float]:
    """(P(X < X_none), two-sided Mann-Whitney U p-value): is ``x`` faster than ``base``?

    The probability of improvement counts ties as one half (the U statistic over
    ``len(x) * len(base)``); fewer episodes is better.
    """
    if len(x) == 0 or len(base) == 0:
        return float("nan"), float("nan")
    less = (x[:, None] < base[None, :]).mean()
    ties = (x[:, None] == base[None, :]).mean()
    if np.all(x == x[0]) and np.all(base == x[0]):
        return 0.5, 1.0
    p_value = stats.mannwhitneyu(x, base, alternative="two-sided").pvalue
    return float(less + 0.5 * ties), float(p_value)


def summarise(
    runs: pd.DataFrame,
    conditions: tuple[str, ...],
    fast: int,
    paper: dict[str, tuple[float, int, int]] | None = None,
) -> pd.DataFrame:
    """Per condition: runs, mean episodes [95 % CI], converged runs, runs under ``fast``, and
    against ``none``: the probability of improvement and the Mann-Whitney U p-value.

    ``paper`` maps a condition to the paper's (average episodes, successful runs of 10, runs
    under ``fast`` of 10); conditions the paper did not run get NaN there.
    """
    rows = []
    base = runs[runs.condition == "none"].episodes.to_numpy(dtype=float)
    for condition in conditions:
        sub = runs[runs.condition == condition]
        ep = sub.episodes.to_numpy(dtype=float)
        lo, hi = bootstrap_ci(ep)
        ref = (paper or {}).get(condition, (np.nan, np.nan, np.nan))
        p_improve, p_value = improvement_over(base, ep)
        rows.append({
            "reward": condition,
            "runs": len(sub),
            "average_episodes": ep.mean(),
            "ci95_low": lo,
            "ci95_high": hi,
            "successful_runs": int(sub.converged.sum()),
            f"runs_under_{fast}": int((sub.episodes < fast).sum()),
            "p_improvement_over_none": p_improve,
            "mannwhitney_p": p_value,
            "paper_average": ref[0],
            "paper_successful_of_10": ref[1],
            f"paper_under_{fast}_of_10": ref[2],
        })  # fmt: skip
    return pd.DataFrame(rows)


def floor_row(protocol: Protocol, n_seeds: int = 20) -> dict[str, Any]:
    """The oracle floor of ``protocol`` (``baselines.experiments.floor``), by formula.

    Returns the oracle's keyframe sequence, its success probability with a 95% interval, and
    the expected episodes of a run (with the interval from the probability's bounds).
    """
    from baselines.experiments.floor import best_oracle

    oracle = best_oracle(protocol.env_id, n_seeds, env_kwargs=protocol.env_kwargs)
    p_lo, p_hi = oracle.p_interval(protocol.convergence)
    n, m = protocol.n_consecutive, protocol.max_episodes
    return {
        "sequence": "".join(map(str, oracle.sequence)),
        "p": oracle.p_exploring if protocol.convergence == "exploring" else oracle.p_greedy,
        "p_low": p_lo,
        "p_high": p_hi,
        "n_seeds": n_seeds,
        "floor": oracle.floor(n, m, protocol.convergence),
        "floor_low": streak_episodes(p_hi, n, m),
        "floor_high": streak_episodes(p_lo, n, m),
        "uncapped": streak_episodes(
            oracle.p_exploring if protocol.convergence == "exploring" else oracle.p_greedy, n
        ),
        "winning_sequences": " ".join("".join(map(str, s)) for s in oracle.winners),
    }


def simulate_floor(protocol: Protocol, sequence: str, p: float, n_runs: int, workers: int,
                   quiet: bool = False) -> np.ndarray:  # fmt: skip
    """Episodes of ``n_runs`` runs of the oracle playing ``sequence`` (seeds 0 .. n_runs - 1)."""
    jobs = [(protocol, sequence, p, s) for s in range(n_runs)]
    with ProcessPoolExecutor(max_workers=workers) as pool:
        results = pool.map(_oracle_run, jobs, chunksize=4)
        return np.array(list(progress(results, total=n_runs, desc="oracle", quiet=quiet)))


def add_protocol_arguments(
    parser: Any, *, oracle_runs: int, floor_seeds: int, conditions: tuple[str, ...]
) -> None:
    """The command-line arguments every learning-speed experiment shares: the sub-goal reward
    form, the convergence reading, the rewards run (``conditions``, all by default), the
    supported demonstrations, the oracle floor's simulated runs and reset seeds, ``--quiet``."""
    from baselines.qlearning import CONVERGENCE

    parser.add_argument(
        "--mode",
        choices=("paper", "potential"),
        default="paper",
        help="sub-goal reward form (reward_shaping mode)",
    )
    parser.add_argument(
        "--convergence",
        choices=CONVERGENCE,
        default="exploring",
        help="what the successes in a row are: learning or greedy episodes",
    )
    parser.add_argument(
        "--conditions",
        nargs="+",
        choices=conditions,
        default=list(conditions),
        help="the rewards to run (none, the baseline of every comparison, always runs)",
    )
    parser.add_argument(
        "--supported",
        type=int,
        default=10,
        help="supported demonstrations (the medoid reference, c^E, c^T, the phase model)",
    )
    parser.add_argument(
        "--oracle-runs",
        type=int,
        default=oracle_runs,
        help="runs of the oracle floor simulated through the env (0: formula)",
    )
    parser.add_argument(
        "--floor-seeds",
        type=int,
        default=floor_seeds,
        help="reset seeds of the floor's exact success probability",
    )
    parser.add_argument("--quiet", action="store_true", help="no progress bar")  # fmt: skip


def chosen_conditions(requested: Sequence[str], conditions: tuple[str, ...]) -> tuple[str, ...]:
    """``requested`` in the order of ``conditions``, with ``"none"`` (the baseline) always in.

    Raises
    ------
    ValueError
        If a requested name is not one of ``conditions``.
    """
    bad = [c for c in requested if c not in conditions]
    if bad:
        raise ValueError(f"conditions must be names of {conditions}, got {bad}")
    wanted = {"none", *requested}
    return tuple(c for c in conditions if c in wanted)


def floor_with_simulation(
    protocol: Protocol, n_seeds: int, oracle_runs: int, workers: int, quiet: bool = False
) -> dict[str, Any]:
    """``floor_row`` plus, if ``oracle_runs`` > 0, the floor simulated through the env."""
    floor = floor_row(protocol, n_seeds)
    if oracle_runs > 0:
        ep = simulate_floor(protocol, floor["sequence"], floor["p"], oracle_runs, workers, quiet)
        lo, hi = bootstrap_ci(ep.astype(float))
        floor["simulated"] = {"mean": float(ep.mean()), "ci95_low": lo, "ci95_high": hi,
                              "runs": int(oracle_runs)}  # fmt: skip
    return floor


def _oracle_run(args: tuple[Protocol, str, float, int]) -> int:
    import gymnasium as gym

    import lfd_gym  # noqa: F401
    from baselines.experiments.floor import Oracle, simulate_oracle

    protocol, sequence, p, seed = args
    oracle = Oracle(tuple(int(c) for c in sequence), p, p, 0, ())
    env = gym.make(protocol.env_id, **protocol.env_kwargs)
    try:
        return simulate_oracle(
            env, oracle, seed=seed, n_consecutive=protocol.n_consecutive,
            max_episodes=protocol.max_episodes, convergence=protocol.convergence,
        )  # fmt: skip
    finally:
        env.close()


def verdict(row: pd.Series, base_mean: float) -> str:
    """Whether a condition learned faster than no shaping: its CI wholly below the no-shaping
    mean ("yes"), wholly above ("no"), or neither ("not significant")."""
    if row.ci95_high < base_mean:
        return "yes"
    return "no" if row.ci95_low > base_mean else "not significant"


def markdown_table(
    summary: pd.DataFrame,
    fast: int,
    paper_none: float | None,
    floor: dict[str, Any] | None = None,
) -> list[str]:
    """Markdown rows: ours beside the paper's, with the faster-than-none verdicts, the
    probability of improvement over none and the Mann-Whitney U p-value; last, the oracle floor
    (``floor_row``: no learner can be faster) where given."""
    base = summary.set_index("reward").loc["none", "average_episodes"]

    def fmt(v: float) -> str:
        return "—" if pd.isna(v) else f"{v:g}"

    lines = [
        f"| reward | average episodes [95% CI] | successful runs | runs under {fast} episodes | "
        "P(faster than none) | Mann-Whitney p | "
        f"paper: average | paper: successful / 10 | paper: under {fast} / 10 | "
        "faster than none? ours / paper |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for _, r in summary.iterrows():
        ours = "—" if r.reward == "none" else verdict(r, base)
        if r.reward == "none" or pd.isna(r.paper_average) or paper_none is None:
            theirs = "—"
        else:
            theirs = "yes" if r.paper_average < paper_none else "no"
        vs_none = "—" if r.reward == "none" else f"{r.p_improvement_over_none:.2f}"
        p_value = "—" if r.reward == "none" else f"{r.mannwhitney_p:.3g}"
        lines.append(
            f"| {r.reward} | {r.average_episodes:.1f} [{r.ci95_low:.1f}, {r.ci95_high:.1f}] | "
            f"{r.successful_runs} / {r.runs} | {r[f'runs_under_{fast}']} / {r.runs} | "
            f"{vs_none} | {p_value} | "
            f"{fmt(r.paper_average)} | {fmt(r.paper_successful_of_10)} | "
            f"{fmt(r[f'paper_under_{fast}_of_10'])} | {ours} / {theirs} |"
        )
    if floor is not None:
        sim = floor.get("simulated")
        sim_text = (
            f"; oracle simulated: {sim['mean']:.1f} [{sim['ci95_low']:.1f}, "
            f"{sim['ci95_high']:.1f}] over {sim['runs']} runs"
            if sim
            else ""
        )
        lines.append(
            f"| **oracle floor** (keyframes {floor['sequence']}, p = {floor['p']:.3f}) | "
            f"{floor['floor']:.1f} [{floor['floor_low']:.1f}, {floor['floor_high']:.1f}]"
            f"{sim_text} | — | — | — | — | — | — | — | — |"
        )
    return lines


def floor_note(floor: dict[str, Any], protocol: Protocol) -> str:
    """One paragraph explaining the floor row."""
    counted = (
        "the epsilon-greedy learning episodes (exploration on while counting, the paper's reading)"
        if protocol.convergence == "exploring"
        else "greedy evaluation episodes after each learning episode"
    )
    return (
        f"Oracle floor: a learner whose greedy policy plays the best keyframe sequence "
        f"({floor['sequence']}) from its first episode, with the same exploration "
        f"(epsilon 0.5); the successes counted are {counted}. p = {floor['p']:.3f} "
        f"[{floor['p_low']:.3f}, {floor['p_high']:.3f}] is its per-episode success probability, "
        f"exact over all keyframe sequences for {floor['n_seeds']} reset seeds (95% bootstrap "
        f"interval over the seeds); the floor is E[min(T, {protocol.max_episodes})] for T = "
        f"episodes to {protocol.n_consecutive} successes in a row (uncapped: "
        f"(1 - p^n) / ((1 - p) p^n) = {floor['uncapped']:.1f}), and the bracket is its value at "
        "the bounds of p. Sequences that win from at least one of those resets: "
        f"{floor['winning_sequences'] or 'none'}. No sub-goal reward can make a run faster than "
        "this on average (`baselines.experiments.floor`)."
    )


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
