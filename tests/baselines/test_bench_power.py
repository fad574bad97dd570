"""The report's minimal detectable difference (baselines.bench.power) and its leaderboard line."""

from __future__ import annotations

import itertools

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from baselines.bench.power import mde, mde_normal, pooled_residuals, power_sentence, power_table
from baselines.bench.report import _summarise, markdown

_NORMAL = np.random.default_rng(0).normal(0.0, 0.3, size=4000)


@pytest.mark.parametrize("n", [5, 10, 20])
def test_mde_of_a_mean_is_the_normal_approximation(n):
    ours = mde(_NORMAL, n, statistic="mean", reps=6000)
    assert ours == pytest.approx(mde_normal(_NORMAL.std(), n), rel=0.06)
    # (1.96 + 0.84) * 0.3 * sqrt(2 / n), by hand
    assert mde_normal(0.3, n) == pytest.approx(2.8016 * 0.3 * np.sqrt(2 / n), rel=1e-3)


def test_mde_of_an_iqm_matches_the_trimmed_means_asymptotic_variance():
    # var(25 % trimmed mean of N(0, s²)) ~ s² / n * [(2Φ(ξ) - 1) - 2ξφ(ξ) + 2 a ξ²] / (1 - 2a)²
    a, xi = 0.25, stats.norm.ppf(0.75)
    inner = (2 * stats.norm.cdf(xi) - 1) - 2 * xi * stats.norm.pdf(xi) + 2 * a * xi**2
    v = inner / (1 - 2 * a) ** 2
    n = 40
    expected = mde_normal(_NORMAL.std() * np.sqrt(v), n)
    assert mde(_NORMAL, n, reps=6000) == pytest.approx(expected, rel=0.08)
    assert mde(_NORMAL, n) > mde(_NORMAL, n, statistic="mean")  # the IQM pays for its robustness


def test_more_seeds_detect_smaller_differences():
    scores = np.random.default_rng(3).integers(0, 11, size=40) / 10.0  # success rates
    res = pooled_residuals([scores[:20], scores[20:]])
    mdes = [mde(res, n) for n in (3, 5, 10, 20, 50)]
    assert all(b < a for a, b in itertools.pairwise(mdes)), mdes
    assert mde(res, 10, seed=1) == mde(res, 10, seed=1)  # deterministic


def test_pooled_residuals_have_the_unbiased_pooled_variance():
    g = [np.array([0.0, 1.0, 2.0]), np.array([5.0, 7.0])]
    r = pooled_residuals(g)
    pooled = (np.var(g[0], ddof=1) * 2 + np.var(g[1], ddof=1) * 1) / 3
    assert np.mean(r**2) == pytest.approx(pooled)


def _runs(scores: dict[tuple[str, str, str], list[float]], episodes=None) -> pd.DataFrame:
    rows = []
    for (task, learner, cond), s in scores.items():
        for seed, v in enumerate(s):
            ep = np.nan if episodes is None else episodes[task, learner, cond][seed]
            row = {"task": task, "learner": learner, "condition": cond, "seed": seed}
            row |= {"score": v, "success_rate": v, "return": v, "auc": v, "train_episodes": ep}
            row |= {"steps_to_first_success": np.nan, "wall_time_s": 1.0, "cpu_time_s": 1.0}
            rows.append(row | {"score_random": np.nan, "score_teacher": np.nan})
    return pd.DataFrame(rows)


def test_no_variance_is_said_not_printed_as_zero():
    runs = _runs({("T", "ppo", c): [0.0] * 10 for c in ("none", "pts-lcs [paper]")})
    pw = power_table(runs)
    (r,) = pw.itertuples()
    assert r.no_variance and np.isnan(r.mde) and r.seeds == 10
    line = power_sentence(pw.iloc[0])
    assert "no variance observed" in line and "score 0" in line and "up to 2 of them" in line
    # seeds that agree within each condition but not across: still no variance within
    runs = _runs({("T", "ppo", "none"): [0.0] * 4, ("T", "ppo", "x [paper]"): [1.0] * 4})
    line = power_sentence(power_table(runs).iloc[0])
    assert "no variance observed" in line and "each condition all agree" in line


def test_the_report_prints_the_mde_under_each_task():
    rng = np.random.default_rng(5)
    scores = {
        ("lfd_gym/SitUp-v0", "qlearning", c): list(rng.integers(0, 11, 10) / 10)
        for c in ("none", "pts-lcs [paper]")
    }
    episodes = {k: list(rng.integers(5, 40, 10).astype(float)) for k in scores}
    scores[("lfd_gym/Other-v0", "ppo", "none")] = [1.0] * 10
    scores[("lfd_gym/Other-v0", "ppo", "euclidean [paper]")] = [1.0] * 10
    episodes[("lfd_gym/Other-v0", "ppo", "none")] = [np.nan] * 10
    episodes[("lfd_gym/Other-v0", "ppo", "euclidean [paper]")] = [np.nan] * 10
    runs = _runs(scores, episodes)
    table, _ = _summarise(runs, reps=200, seed=0)
    pw = power_table(runs)
    assert set(pw.measure) == {"score", "train_episodes"}
    assert (pw[pw.measure == "score"].mde.dropna() > 0).all()
    text = markdown(table, pd.DataFrame(), pd.DataFrame(), "t", power=pw)
    sections = {s.split("\n", 1)[0]: s for s in text.split("## ")[1:]}
    situp, other = sections["lfd_gym/SitUp-v0"], sections["lfd_gym/Other-v0"]
    assert "qlearning: with 10 seeds per condition, this table detects a difference in IQM of " \
        "at least" in situp  # fmt: skip
    assert "(80% power, α = 0.05, at the observed variance" in situp
    assert "difference in IQM of training episodes to convergence of at least" in situp
    assert "ppo: with 10 seeds per condition, no variance observed" in other
    assert "score 1" in other


def test_a_run_that_did_not_converge_is_slower_not_faster():
    """Tabular Q's episodes to convergence are censored at the budget: a run whose budget ran
    out before convergence counts as slower than every run that converged (its raw episode
    count, the episodes its step budget held, would read as "fast" when its episodes are long),
    and the MDE in episodes is not printed for a learner with such runs."""
    key = ("lfd_gym/Walk-v0", "qlearning")
    scores = {(*key, c): [0.5] * 6 for c in ("none", "pts-lcs [paper]")}
    # none converges in 300-400 episodes; the shaping's runs all stop at the budget, in
    # fewer (longer) episodes
    episodes = {(*key, "none"): [300.0, 320, 340, 360, 380, 400],
                (*key, "pts-lcs [paper]"): [250.0, 250, 260, 260, 270, 270]}  # fmt: skip
    runs = _runs(scores, episodes)
    runs["converged"] = runs.condition == "none"
    table, _ = _summarise(runs, reps=200, seed=0)
    row = table[table.shaping == "pts-lcs [paper]"].iloc[0]
    assert row.poi_episodes == 0.0 and row.poi_episodes_high == 0.0  # slower than every run
    assert row.converged == 0 and table[table.shaping == "none"].iloc[0].converged == 6
    runs["converged"] = False  # nobody converged: all tied, nothing to tell
    table, _ = _summarise(runs, reps=200, seed=0)
    row = table[table.shaping == "pts-lcs [paper]"].iloc[0]
    assert (row.poi_episodes, row.poi_episodes_low, row.poi_episodes_high) == (0.5, 0.5, 0.5)
    assert set(power_table(runs).measure) == {"score"}  # no converged run to measure
    text = markdown(table, pd.DataFrame(), pd.DataFrame(), "t", power=power_table(runs))
    assert "| pts-lcs [paper] | 0/6 | 260.0 | 0.50 [0.50, 0.50] |" in text
    runs["converged"] = runs.seed != 0  # the MDE in episodes over the converged runs
    pw = power_table(runs)
    (ep,) = pw[pw.measure == "train_episodes"].itertuples()
    assert ep.seeds == 5 and ep.not_converged == 2
    assert "; 2 runs that did not converge left out)." in power_sentence(ep._asdict())
    runs["converged"] = True  # without censoring the raw counts would say the shaping is faster
    table, _ = _summarise(runs, reps=200, seed=0)
    assert table[table.shaping == "pts-lcs [paper]"].iloc[0].poi_episodes == 1.0
