"""Power of a leaderboard table: the minimal detectable difference (MDE) of its seeds.

Per task and learner, :func:`power_table` gives the smallest difference in IQM between a
condition and ``none`` that a test on ``n`` seeds per condition detects with 80 % power at
two-sided α = 0.05, *at the observed variance*: that of the seeds of all the task x learner's
conditions, pooled (each condition centred on its own mean, as a pooled two-sample t-test pools
its variances; one condition's seeds alone, ``none``'s, are too few to estimate a spread from).
For tabular Q-learning it gives the same for the paper's learning speed, the IQM of the
training episodes to convergence.

Method (:func:`mde`): a simulation that resamples the observed scores with a shift. rliable has
no power tool, and the normal-approximation formula MDE = (z_{1-α/2} + z_{1-β}) sqrt(σ1²/n1 +
σ2²/n2) is for the mean of a continuous score, while the IQM of a handful of seeds drawn from a
success rate with few distinct values is neither normal nor the mean. So: draw ``reps`` pairs
of samples of ``n1`` and ``n2`` seeds, with replacement, from the pooled residuals (scaled by
sqrt(N / (N - k)) so that their variance is the unbiased pooled variance of N seeds in k
conditions), and take D0 = IQM(X) - IQM(Y), the null distribution of the IQM difference. The
test rejects when ``|D|`` exceeds c, the 1 - α quantile of ``|D0|``. Shifting one condition's
scores by δ shifts its IQM by exactly δ (the trimmed mean is shift-equivariant), so D = D0 + δ
and the power at δ is ``P(|D0 + δ| > c)``; the MDE is the smallest δ >= 0 where it reaches
1 - β, found by bisection. With a mean and normal residuals this is the formula above (the
tests check it), and with the IQM of normal scores it matches the trimmed mean's asymptotic
variance.

Where every seed of every condition gave the same value, the observed variance is zero and a
simulation would claim that any difference is detected; the row says so instead of giving 0.
The IQM is scipy's ``trim_mean(x, 0.25)``, rliable's ``aggregate_iqm`` (``int(0.25 n)`` values
cut from each end).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy import stats

__all__ = [
    "ALPHA",
    "METHOD",
    "POWER",
    "converged",
    "mde",
    "mde_normal",
    "power_sentence",
    "power_table",
]

#: Two-sided significance level and power of the stated MDE.
ALPHA = 0.05
POWER = 0.8
#: What ``meta.json`` records about the MDE.
METHOD = (
    "minimal detectable difference in IQM vs none, per task x learner, at two-sided alpha = "
    f"{ALPHA} and {POWER:.0%} power, with the report's seeds per condition: simulation that "
    "resamples the task x learner's pooled residuals (each condition centred on its mean, scaled "
    "to the unbiased pooled variance) into pairs of n-seed samples, takes the null distribution "
    "D0 of the IQM difference, rejects when |D| > its 95% quantile c, and finds by bisection the "
    "smallest shift d with P(|D0 + d| > c) >= 0.8 (baselines.bench.power); for tabular "
    "Q-learning also for the IQM of training episodes to convergence; 'no variance observed' "
    "where every seed of every condition gave the same value"
)


def _iqm(samples: np.ndarray) -> np.ndarray:
    """rliable's IQM (``scipy.stats.trim_mean(., 0.25)``) along the last axis."""
    return stats.trim_mean(samples, 0.25, axis=-1)


def pooled_residuals(groups: list[np.ndarray]) -> np.ndarray:
    """Each group centred on its mean, pooled, scaled by sqrt(N / (N - k)) (the unbiased pooled
    variance of N values in k groups; unscaled when N == k)."""
    groups = [np.asarray(g, dtype=float) for g in groups if len(g)]
    res = np.concatenate([g - g.mean() for g in groups])
    n, k = len(res), len(groups)
    return res * np.sqrt(n / (n - k)) if n > k else res


def mde(
    residuals: np.ndarray,
    n1: int,
    n2: int | None = None,
    *,
    alpha: float = ALPHA,
    power: float = POWER,
    reps: int = 4000,
    seed: int = 0,
    statistic: str = "iqm",
) -> float:
    """Minimal detectable difference of ``statistic`` between samples of ``n1`` and ``n2`` seeds.

    By simulation (see the module docstring): ``reps`` pairs of samples drawn with replacement
    from ``residuals``, D0 = stat(X) - stat(Y), critical value c = the 1 - ``alpha`` quantile of
    ``|D0|`` (two-sided), MDE = the smallest δ >= 0 with ``P(|D0 + δ| > c)`` >= ``power``.
    ``statistic``: ``"iqm"`` (rliable's) or ``"mean"`` (for which this is the normal
    approximation's (z_{1-α/2} + z_{1-β}) σ sqrt(1/n1 + 1/n2) when the residuals are normal).
    Returns ``nan`` when the residuals have no variance (every value the same).
    """
    r = np.asarray(residuals, dtype=float)
    n2 = n1 if n2 is None else n2
    if r.size == 0 or np.ptp(r) == 0.0:
        return float("nan")
    f = {"iqm": _iqm, "mean": lambda s: s.mean(axis=-1)}[statistic]
    rng = np.random.default_rng(seed)
    d0 = np.sort(f(rng.choice(r, size=(reps, n1))) - f(rng.choice(r, size=(reps, n2))))
    c = float(np.quantile(np.abs(d0), 1 - alpha, method="higher"))

    def pw(d: float) -> float:  # P(D0 + d > c) + P(D0 + d < -c)
        above = reps - np.searchsorted(d0, c - d, side="right")
        below = np.searchsorted(d0, -c - d, side="left")
        return (above + below) / reps

    lo, hi = 0.0, c + float(np.abs(d0).max()) + 1e-12  # pw(hi) == 1
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if pw(mid) >= power else (mid, hi)
    return hi


def mde_normal(sigma: float, n1: int, n2: int | None = None, *, alpha: float = ALPHA,
               power: float = POWER) -> float:  # fmt: skip
    """The normal-approximation two-sample MDE of a mean: (z_{1-α/2} + z_{1-β}) sigma
    sqrt(1/n1 + 1/n2) (scipy's normal quantiles)."""
    n2 = n1 if n2 is None else n2
    z = stats.norm.ppf(1 - alpha / 2) + stats.norm.ppf(power)
    return float(z * sigma * np.sqrt(1 / n1 + 1 / n2))


def _row(task: str, learner: str, measure: str, groups: dict[str, np.ndarray], seed: int) -> dict:
    n = min(len(g) for g in groups.values())
    values = np.concatenate(list(groups.values()))
    res = pooled_residuals(list(groups.values()))
    d = mde(res, n, seed=seed)
    constant = bool(np.ptp(values) == 0.0)
    return {
        "task": task,
        "learner": learner,
        "measure": measure,
        "seeds": n,
        "conditions": len(groups),
        "pooled_sd": float(np.sqrt(np.mean(res**2))) if res.size else np.nan,
        "mde": d,
        "no_variance": bool(np.isnan(d)),
        "constant_value": float(values[0]) if constant else np.nan,
        "alpha": ALPHA,
        "power": POWER,
    }


def converged(g: pd.DataFrame) -> np.ndarray:
    """Which tabular-Q runs of ``g`` converged (their ``n_consecutive`` successes came within
    the budget); a cell stored without the flag counts as converged (the rule before it)."""
    if "converged" not in g:
        return np.ones(len(g), dtype=bool)
    return g.converged.map(lambda v: True if pd.isna(v) else bool(v)).to_numpy(dtype=bool)


def power_table(runs: pd.DataFrame, seed: int = 0) -> pd.DataFrame:
    """Per task x learner, the MDE in IQM of the score vs ``none`` (``measure="score"``), and for
    tabular Q-learning of the training episodes to convergence (``measure="train_episodes"``).

    ``runs``: the report's flattened done cells (columns ``task``, ``learner``, ``condition``,
    ``seed``, ``score``, ``train_episodes``). ``seeds`` is the fewest seeds of a condition.
    """
    rows = []
    for i, ((task, learner), g) in enumerate(runs.groupby(["task", "learner"], sort=True)):
        by = {c: h.score.to_numpy(dtype=float) for c, h in g.groupby("condition", sort=True)}
        rows.append(_row(task, learner, "score", by, seed + 2 * i))
        # episodes to convergence, over the runs that converged (a run whose budget ran out
        # has no such count; the row says how many are left out), if each condition has two
        if learner == "qlearning" and g.train_episodes.notna().all():
            ok = converged(g)
            ep = {
                c: h.train_episodes.to_numpy(dtype=float)[ok[(g.condition == c).to_numpy()]]
                for c, h in g.groupby("condition", sort=True)
            }
            if min(len(v) for v in ep.values()) >= 2:
                row = _row(task, learner, "train_episodes", ep, seed + 2 * i + 1)
                rows.append(row | {"not_converged": int((~ok).sum())})
    return pd.DataFrame(rows)


def power_sentence(r: pd.Series | dict) -> str:
    """The leaderboard's line for one row of :func:`power_table`."""
    r = dict(r)
    n = int(r["seeds"])
    what = "IQM" if r["measure"] == "score" else "IQM of training episodes to convergence"
    head = f"{r['learner']}: with {n} seeds per condition"
    if r["no_variance"]:
        v = r["constant_value"]
        unit = "score" if r["measure"] == "score" else "training episodes"
        seen = (
            f"every seed of every condition: {unit} {v:g}"
            if not np.isnan(v)
            else "the seeds of each condition all agree"
        )
        return (
            f"{head}, no variance observed in the {what} ({seen}): the observed variance gives "
            f"no minimal detectable difference, and the IQM of {n} seeds ignores a change on up "
            f"to {int(0.25 * n)} of them."
        )
    digits = 2 if r["measure"] == "score" else 1
    left = r.get("not_converged", 0)
    left = 0 if left is None or (isinstance(left, float) and np.isnan(left)) else int(left)
    out = (f"; {left} run{'s' if left > 1 else ''} that did not converge left out"
           if left else "")  # fmt: skip
    return (
        f"{head}, this table detects a difference in {what} of at least "
        f"{r['mde']:.{digits}f} ({POWER:.0%} power, α = {ALPHA}, at the observed variance: "
        f"pooled SD {r['pooled_sd']:.{digits}f} over {r['conditions']} conditions{out})."
    )
