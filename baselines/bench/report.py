"""The report of an experiment: per task, rows learner x shaping, with rliable's statistics.

Read from the store with pandas. Per task and (learner, shaping, mode):

* ``success_rate``: mean over seeds of the final evaluation's success rate;
* ``iqm`` [``iqm_low``, ``iqm_high``]: the interquartile mean of the *normalised score* over
  seeds with its 95 % stratified bootstrap CI (rliable's percentile bootstrap, vectorised here; one
  task per table, so the strata are that task's runs). The normalised score of an lfd-gym id
  (cells since issue 21, ``score_of: "progress"``) is graded: the evaluation episodes' mean
  final ``info["task_progress"]`` normalised between a uniform random policy (0) and the task's
  demonstrator (1) (``lfd_gym.scores``, as D4RL normalises returns), so that a policy that
  almost succeeds scores above one that never moves; its ``auc`` is the area under that score's
  curve and ``success_rate`` stays beside it. Rows stored before (no progress) keep the final
  success rate in [0, 1] as their score; returns are reported but not normalised, since
  shaping and tasks change their scale. A Gymnasium MuJoCo
  task (``Hopper-v5``, no success test) is scored instead by its final evaluation return scaled
  between a uniform random policy (0) and the policy whose demonstrations gave its reference
  (1), both measured on the same evaluation seeds (issue 13: "return scaled between a random
  policy and the teacher's demonstrations"; ``baselines.bench.reference``); it can leave
  [0, 1]. Its ``success_rate`` is "—" and its ``auc`` is the area under that score's curve;
* ``steps_to_first_success``: median over seeds of the training steps to the first successful
  training episode (``first_success`` seeds of ``seeds`` ever succeeded; the median is over
  those);
* ``auc``: mean normalised area under the score's learning curve (success rate: in [0, 1]);
* ``wall_time_s``, ``cpu_time_s``: mean wall and CPU time of a cell;
* ``poi`` [``poi_low``, ``poi_high``]: rliable's probability of improvement of the shaping
  over ``none`` for the same learner (P(score_shaping > score_none) + P(=)/2) with its 95 %
  bootstrap CI, and the two-sided Mann-Whitney U p-value (scipy) of the same comparison; for
  tabular Q-learning, the same two on the paper's learning speed (training episodes of a run,
  fewer is better: ``poi_episodes``, ``p_episodes``); for every other learner compared with its
  own ``none`` (not ``bc``, whose curve is in gradient steps), the same two on the learning
  speed of the Box ids, the AUC (``poi_auc``, ``p_auc``).

Above the tables, "Can the table tell the conditions apart" (:func:`discrimination`, also in
``meta.json``): per task, each learner's ``none`` mean score against the band 0.2-0.8 that
issue 21 asks of a budget on the slope, and how many shaping rows have a degenerate interval
(low = high) on the task's measure of learning speed: ``poi_episodes`` for tabular
Q-learning, ``poi_auc`` for the rest (``poi`` where no AUC comparison exists).

Under each task's table, per learner, the power of the table (:mod:`baselines.bench.power`):
the smallest difference in IQM from ``none`` (and, for tabular Q-learning, in the IQM of
training episodes to convergence) that its seeds detect with 80 % power at two-sided α = 0.05,
at the variance pooled over the task x learner's conditions (a simulation that resamples the
observed scores with a shift), or "no variance observed"; also in ``power.csv``.

Skipped cells are listed with their reason; failed cells with the first line of their error.
Markdown (``leaderboard.md``), CSV (``leaderboard.csv``, ``power.csv``, ``curves.csv``,
``skipped.csv``), PNGs
(interval estimates, performance profiles with bootstrap bands, learning curves with
normal-approximation 95 % CI bands of the mean success rate) and
``meta.json``. The statistics are rliable's and scipy's; only the table layout is ours.
"""

from __future__ import annotations

import json
import os
import time
from typing import Any

import numpy as np
import pandas as pd

from baselines.bench.power import METHOD as POWER_METHOD
from baselines.bench.power import converged, power_sentence, power_table
from baselines.bench.reference import normalised_score
from baselines.bench.store import RAW_CELLS, Store, write_raw_cells
from baselines.results import (
    atomic_write_text,
    portable_path,
    version_differences,
    write_meta,
)

__all__ = ["report", "summarise"]


def _rliable() -> tuple[Any, Any]:
    """rliable's ``library`` and ``metrics``, made to work with arch >= 8.

    rliable 1.2 passes ``random_state=`` to arch's bootstrap classes, which arch 8 removed (it
    takes ``seed=``) and arch 7 does not import under pandas 3. When arch lacks the keyword, the
    two rliable classes get a base class that renames it (rliable's resampling itself draws from
    NumPy's global generator: seed that to reproduce its intervals). The report's own intervals
    (:func:`iqm_ci`, :func:`poi_ci`) use a seeded ``np.random.Generator``.
    """
    try:
        import arch.bootstrap as arch_bs
        from rliable import library, metrics
    except ImportError:
        raise ImportError("the report needs rliable: pip install 'lfd-gym[bench]'") from None
    import inspect

    if "random_state" not in inspect.signature(arch_bs.IIDBootstrap.__init__).parameters:
        for cls, base in (
            (library.StratifiedBootstrap, arch_bs.IIDBootstrap),
            (library.StratifiedIndependentBootstrap, arch_bs.IndependentSamplesBootstrap),
        ):
            if cls.__bases__ == (base,):
                cls.__bases__ = (_renamed(base),)
    return library, metrics


def _renamed(base: type) -> type:
    def __init__(self: Any, *args: Any, random_state: Any = None, **kwargs: Any) -> None:
        base.__init__(self, *args, seed=random_state, **kwargs)

    return type(f"_{base.__name__}Seed", (base,), {"__init__": __init__})


#: How a demonstration learner uses the demonstrations (its rows' label) and the learners whose
#: ``none`` row its probability of improvement is computed over (the first the task has):
#: ``sac-demo`` over SAC without demonstrations (the same yml entry and kwargs); ``bc``, which
#: takes no environment step, over the deep RL learner without demonstrations at its budget (SAC
#: on a Box id, PPO where SAC does not apply).
DEMO_USES: dict[str, tuple[str, tuple[str, ...]]] = {
    "bc": ("bc", ("sac", "ppo")),
    "sac-demo": ("replay", ("sac",)),
}


def _condition(shaping: str, mode: str, learner: str = "") -> str:
    """A row's label: how it used the demonstrations (``none``, a shaping with its mode,
    ``bc``, ``replay`` or ``replay + <shaping> [<mode>]``)."""
    shaped = "none" if shaping == "none" else f"{shaping} [{mode}]"
    if learner not in DEMO_USES:
        return shaped
    use = DEMO_USES[learner][0]
    return use if shaped == "none" else f"{use} + {shaped}"


def _conditions(df: pd.DataFrame) -> list[str]:
    return [
        _condition(s, m, lr) for s, m, lr in zip(df.shaping, df["mode"], df.learner, strict=True)
    ]


def learner_label(learner: str, config: Any) -> str:
    """A row's learner label, saying how the learner itself used the demonstrations: PI² and
    REPS read ``pi2 [init demo]`` (started from the DMP imitated from a demonstration) or
    ``pi2 [init zero]``; a cell stored before ``init`` existed started at zero and reads
    ``pi2``. A PI²/REPS setting that differs from the learner's default
    (``baselines.bench.episodic.DEFAULTS``) follows, ``pi2 [init demo, noise_std=0.1]``, so that
    two entries of one learner that differ in it are two rows, never one (``early_end``'s
    default ``worst`` is left out; a cell stored before ``early_end`` existed used
    ``absorbing`` and reads without it). The shaping column says the rest (``none`` or the
    shaping's name)."""
    kwargs = (config or {}).get("learner_kwargs") or {} if isinstance(config, dict) else {}
    if learner not in ("pi2", "reps"):
        return learner
    from baselines.bench.episodic import DEFAULTS, EARLY_ENDS

    init = kwargs.get("init")
    parts = [f"init {init}"] if init else []
    default = {**DEFAULTS[learner], "early_end": EARLY_ENDS[0]}
    parts += [
        f"{k}={v}" for k, v in sorted(kwargs.items())
        if k != "init" and default.get(k) != v
    ]  # fmt: skip
    return f"{learner} [{', '.join(parts)}]" if parts else learner


#: Columns of :func:`_flatten`'s frame that the report reads even when no cell is done.
_RUN_COLUMNS = (
    "task", "learner", "shaping", "mode", "seed", "wall_time_s", "curve", "condition",
    "success_rate", "auc", "score", "score_curve", "score_random", "score_teacher",
    "score_of", "progress",
)  # fmt: skip


def _flatten(df: pd.DataFrame) -> pd.DataFrame:
    """One row per done cell, its metrics as columns (an empty frame of :data:`_RUN_COLUMNS`
    when no cell is done: a grid whose cells all failed or were skipped)."""
    done = df[df.status == "done"].reset_index(drop=True)
    if done.empty:
        return pd.DataFrame(columns=list(_RUN_COLUMNS))
    metrics = pd.DataFrame(list(done.metrics), index=done.index)
    keep = ["task", "learner", "shaping", "mode", "seed", "wall_time_s", "curve"]
    out = pd.concat([done[keep], metrics], axis=1)
    out["condition"] = _conditions(out)
    for col in ("score_random", "score_teacher", "score_of", "progress"):
        if col not in out:
            out[col] = np.nan
    out["score"] = out.success_rate.astype(float)
    out["score_curve"] = [[[c[0], c[1]] for c in curve] for curve in out.curve]
    for i in np.flatnonzero(out.score_random.notna().to_numpy()):
        bounds = {"score_random": out.score_random[i], "score_teacher": out.score_teacher[i]}
        # a row from before issue 21 holds no score_of: its bounds were of the return
        of_progress = out.score_of[i] == "progress"
        column = 3 if of_progress else 2
        curve = [[c[0], normalised_score(c[column], bounds)] for c in out.curve[i]]
        steps, y = np.array(curve, dtype=float).T
        out.at[i, "score"] = curve[-1][1]
        out.at[i, "score_curve"] = curve
        out.at[i, "auc"] = float(np.trapezoid(y, steps / steps[-1]))
        if not of_progress:
            out.at[i, "success_rate"] = np.nan  # no success test
    return out


def _score_of(df: pd.DataFrame) -> str | None:
    """What the rows' normalised score is of (``"progress"``, ``"return"``), None for the
    success rate."""
    if "score_of" not in df or not df.score_of.notna().any():
        return None
    return str(df.score_of.dropna().iloc[0])


def _point_progress(point: list[Any]) -> float:
    """A curve point's mean final task progress (NaN where the cell recorded none)."""
    return np.nan if len(point) < 4 or point[3] is None else float(point[3])


def _boot_counts(x: np.ndarray, reps: int, rng: np.random.Generator) -> tuple:
    """Bootstrap resamples of ``x`` as counts over its sorted unique values.

    Returns ``(values, counts)``: ``values`` shape (u,), ``counts`` shape (reps, u), each row
    summing to ``len(x)``. Scores have few distinct values (success rates are multiples of
    1 / eval_episodes), so every statistic below costs O(reps x u) instead of O(reps x n log n).
    """
    values, freq = np.unique(x, return_counts=True)
    # n draws with replacement = one multinomial draw of n over the distinct values
    return values, rng.multinomial(len(x), freq / len(x), size=reps)


def _iqm_from_counts(values: np.ndarray, counts: np.ndarray, n: int) -> np.ndarray:
    """``scipy.stats.trim_mean(sample, 0.25)`` of each resample given as counts (rliable's IQM:
    ``int(0.25 n)`` values cut from each end)."""
    lo = int(0.25 * n)
    hi = n - lo
    end = np.cumsum(counts, axis=1)
    start = end - counts
    inside = np.clip(np.minimum(end, hi) - np.maximum(start, lo), 0, None)
    return inside @ values / (hi - lo)


def iqm_ci(
    x: np.ndarray, reps: int, seed: int = 0, boot: tuple | None = None
) -> tuple[float, float, float]:
    """IQM of ``x`` (rliable's ``aggregate_iqm``) and its 95 % percentile bootstrap CI.

    The resampling is vectorised by hand (:func:`_boot_counts`): rliable's
    ``get_interval_estimates`` loops over the resamples in Python (0.5 s for 2000 of them), too
    slow for a leaderboard of hundreds of groups. With one task per table, rliable's stratified
    bootstrap is this plain bootstrap over runs; ``tests/baselines/test_bench_report.py``
    checks that the two agree.
    """
    _, metrics = _rliable()
    x = np.asarray(x, dtype=float)
    point = float(metrics.aggregate_iqm(x[:, None]))
    values, counts = boot or _boot_counts(x, reps, np.random.default_rng(seed))
    lo, hi = np.percentile(_iqm_from_counts(values, counts, len(x)), [2.5, 97.5])
    return point, float(lo), float(hi)


def poi_ci(
    x: np.ndarray,
    y: np.ndarray,
    reps: int,
    seed: int = 0,
    boots: tuple[tuple, tuple] | None = None,
) -> tuple[float, float, float]:
    """rliable's probability of improvement of ``x`` over ``y`` and its 95 % bootstrap CI.

    The point estimate is ``rliable.metrics.probability_of_improvement`` (P(X > Y) + P(X = Y) / 2
    over all pairs); the CI resamples ``x`` and ``y`` independently (rliable's
    ``StratifiedIndependentBootstrap``), vectorised by hand over the distinct values (rliable
    takes 1.8 s for 2000 resamples): with counts ``a``, ``b`` of the resamples over the values,
    PoI = a K b / (n m) with ``K[i, j] = [x_i > y_j] + [x_i = y_j] / 2``.
    """
    _, metrics = _rliable()
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    point = float(metrics.probability_of_improvement(x[:, None], y[:, None]))
    if boots is None:
        rng = np.random.default_rng(seed)
        boots = (_boot_counts(x, reps, rng), _boot_counts(y, reps, rng))
    (vx, a), (vy, b) = boots
    k = (vx[:, None] > vy[None, :]) + 0.5 * (vx[:, None] == vy[None, :])
    boot = ((a @ k) * b).sum(axis=1) / (len(x) * len(y))
    lo, hi = np.percentile(boot, [2.5, 97.5])
    return point, float(lo), float(hi)


def _mwu(x: np.ndarray, y: np.ndarray) -> float:
    from scipy.stats import mannwhitneyu

    if np.all(x == x[0]) and np.all(y == x[0]):
        return 1.0
    return float(mannwhitneyu(x, y, alternative="two-sided").pvalue)


def episodes_to_convergence(*groups: pd.DataFrame) -> list[np.ndarray]:
    """Tabular Q's training episodes to convergence of each of ``groups``, *censored*: a run
    whose budget ran out before it converged has no episodes to convergence, only "more than
    its budget's", so it counts as one more episode than the most of any run of the groups
    (slower than every run that converged, tied with the others; P(improvement) and the
    Mann-Whitney U need only that order). Its raw count, the episodes its step budget held,
    measures episode length, not learning speed."""
    eps = [g.train_episodes.to_numpy(dtype=float) for g in groups]
    censor = max(float(np.nanmax(e)) for e in eps) + 1.0
    return [np.where(converged(g), e, censor) for g, e in zip(groups, eps, strict=True)]


def summarise(runs: pd.DataFrame, reps: int = 2000, seed: int = 0) -> pd.DataFrame:
    """The leaderboard table from the flattened done cells (see the module docstring)."""
    return _summarise(runs, reps, seed)[0]


def _summarise(runs: pd.DataFrame, reps: int, seed: int) -> tuple[pd.DataFrame, dict]:
    """The table, and each group's bootstrap resamples of its scores (one set per group, drawn
    from its own seeded generator and shared by its IQM, PoI and performance-profile CIs)."""
    rows = []
    groups = runs.groupby(["task", "learner", "condition"], sort=True)
    scores = {k: g.sort_values("seed") for k, g in groups}
    boots = {
        k: _boot_counts(g.score.to_numpy(dtype=float), reps, np.random.default_rng([seed, i]))
        for i, (k, g) in enumerate(scores.items())
    }
    for (task, learner, condition), g in scores.items():
        s = g.score.to_numpy(dtype=float)
        iqm, iqm_low, iqm_high = iqm_ci(s, reps, boot=boots[task, learner, condition])
        first = g.steps_to_first_success.dropna().to_numpy(dtype=float)
        row = {
            "task": task,
            "learner": learner,
            "shaping": condition,
            "seeds": len(g),
            "success_rate": g.success_rate.mean(),
            "score": s.mean(),
            "iqm": iqm,
            "iqm_low": iqm_low,
            "iqm_high": iqm_high,
            "return": g["return"].mean(),
            "steps_to_first_success": float(np.median(first)) if first.size else np.nan,
            "first_success": int(first.size),
            "auc": g.auc.mean(),
            "train_episodes": g.train_episodes.mean(),
            "converged": int(converged(g).sum()) if learner == "qlearning" else np.nan,
            "wall_time_s": g.wall_time_s.mean(),
            "cpu_time_s": g.cpu_time_s.mean() if "cpu_time_s" in g else np.nan,
            "score_random": g.score_random.mean(),
            "score_teacher": g.score_teacher.mean(),
            "score_of": _score_of(g),
            "progress": g["progress"].astype(float).mean() if "progress" in g else np.nan,
        }
        candidates = DEMO_USES[learner][1] if learner in DEMO_USES else (learner,)
        base_learner = next((c for c in candidates if (task, c, "none") in scores), learner)
        base = scores.get((task, base_learner, "none"))
        if condition != "none" and base is not None:
            b = base.score.to_numpy(dtype=float)
            row["poi"], row["poi_low"], row["poi_high"] = poi_ci(
                s,
                b,
                reps,
                boots=(boots[task, learner, condition], boots[task, base_learner, "none"]),
            )
            row["p_mwu"] = _mwu(s, b)
            if learner != "qlearning" and base_learner == learner:
                # learning speed, the measure of the Box ids (issue 21): the area under the
                # score's curve, same learner and budget (bc's curve is in gradient steps)
                a, ab = g.auc.to_numpy(dtype=float), base.auc.to_numpy(dtype=float)
                row["poi_auc"], row["poi_auc_low"], row["poi_auc_high"] = poi_ci(a, ab, reps, seed)
                row["p_auc"] = _mwu(a, ab)
            if learner == "qlearning":
                e, eb = (-v for v in episodes_to_convergence(g, base))  # fewer is better
                row["poi_episodes"], row["poi_episodes_low"], row["poi_episodes_high"] = poi_ci(
                    e, eb, reps, seed
                )
                row["p_episodes"] = _mwu(e, eb)
        rows.append(row)
    return pd.DataFrame(rows), boots


def _fmt(v: Any, digits: int = 2) -> str:
    if v is None or (isinstance(v, float) and np.isnan(v)):
        return "—"
    if isinstance(v, float):
        return f"{v:.{digits}f}"
    return str(v)


def _ci(r: Any, col: str) -> str:
    """``col`` of row ``r`` with its interval (``col_low``, ``col_high``), or "—"."""
    if pd.isna(r.get(col, np.nan)):
        return "—"
    return f"{r[col]:.2f} [{r[col + '_low']:.2f}, {r[col + '_high']:.2f}]"


#: Issue 21's band for a budget on the slope: the mean normalised score of ``none``.
SLOPE_BAND = (0.2, 0.8)


def discrimination(table: pd.DataFrame) -> dict[str, Any]:
    """Whether the table can tell its conditions apart (issue 21's checks), per task.

    ``none``: per learner, the ``none`` row's mean normalised score and whether it lies in
    :data:`SLOPE_BAND`. ``shaping_rows`` / ``degenerate``: the rows with a shaping (with or
    without a demonstration learner's own use) and how many of them have a zero-width interval
    on the task's measure of learning speed (``poi_episodes`` for tabular Q-learning, the paper's
    episodes to convergence; ``poi_auc`` for the others; ``poi`` where neither exists), with the
    degenerate rows' labels. A zero-width interval at 0 or 1 (every resampled pair ordered the
    same way) is counted as degenerate too, conservatively: the issue's complaint is the one at
    0.5 (no seed differs), but neither interval says how large the difference is. ``all``: the
    same counts over the tasks.
    """
    tasks: dict[str, Any] = {}
    n_rows = n_degenerate = 0
    for task, t in table.groupby("task", sort=False):
        none = t[t.shaping == "none"]
        entry: dict[str, Any] = {
            "none": [
                {
                    "learner": r.learner,
                    "score": round(float(r.score), 3),
                    "in_band": bool(SLOPE_BAND[0] <= r.score <= SLOPE_BAND[1]),
                }
                for r in none.itertuples()
            ],
            "shaping_rows": 0,
            "degenerate": 0,
            "degenerate_rows": [],
        }
        for _, r in t[t.shaping.str.contains(r"\[", regex=True)].iterrows():
            measure = next(
                (m for m in ("poi_episodes", "poi_auc", "poi") if not pd.isna(r.get(m, np.nan))),
                None,
            )
            if measure is None:
                continue
            entry["shaping_rows"] += 1
            if r[measure + "_low"] == r[measure + "_high"]:
                entry["degenerate"] += 1
                entry["degenerate_rows"].append(f"{r.learner} {r.shaping} ({measure})")
        n_rows += entry["shaping_rows"]
        n_degenerate += entry["degenerate"]
        tasks[str(task)] = entry
    return {"tasks": tasks, "all": {"shaping_rows": n_rows, "degenerate": n_degenerate}}


def discrimination_lines(d: dict[str, Any]) -> list[str]:
    """The Markdown of :func:`discrimination`."""
    lo, hi = SLOPE_BAND
    a = d["all"]
    lines = [
        "## Can the table tell the conditions apart",
        "",
        f"Shaping rows with a degenerate interval (low = high) on the task's measure of "
        f"learning speed (tabular Q: episodes to convergence; the others: AUC): "
        f"**{a['degenerate']} of {a['shaping_rows']}**. `none` in the band: its mean "
        f"normalised score between {lo} and {hi}, a budget on the slope.",
        "",
        "| task | `none` mean score per learner (in the band: ✓) | degenerate shaping rows |",
        "|---|---|---|",
    ]
    for task, e in d["tasks"].items():
        nones = "; ".join(
            f"{n['learner']} {n['score']:.2f}{' ✓' if n['in_band'] else ''}" for n in e["none"]
        )
        lines.append(f"| {task} | {nones} | {e['degenerate']} of {e['shaping_rows']} |")
    return [*lines, ""]


def _policy_words(policy: Any) -> str:
    if not isinstance(policy, dict):
        return "policy unknown"
    return (
        f"{policy.get('learner')} trained without shaping for {policy.get('steps')} steps, "
        f"seed {policy.get('seed')}, deterministic"
    )


def failure_line(traceback: str | None) -> str:
    """A failed cell's error in one line: the exception's type and the first line of its
    message (the first line below the traceback's last frame that is not indented; the
    traceback's last line if there is no frame)."""
    lines = str(traceback or "").strip().splitlines()
    if not lines:
        return "(no traceback stored)"
    frames = [i for i, line in enumerate(lines) if line.startswith("  File ")]
    after = lines[frames[-1] + 1 :] if frames else []
    return next((line for line in after if line and not line[0].isspace()), lines[-1])


def _unfinished_lines(skipped: pd.DataFrame, failed: pd.DataFrame) -> list[str]:
    """The report's "Skipped cells" (with their reasons) and "Failed cells" (with the last
    line of their traceback) sections."""
    lines: list[str] = []
    if len(skipped):
        lines += ["## Skipped cells", "", "| task | learner | shaping | cells | reason |",
                  "|---|---|---|---|---|"]  # fmt: skip
        for (task, learner, shaping, reason), g in skipped.groupby(
            ["task", "learner", "condition", "reason"], sort=True
        ):
            lines.append(f"| {task} | {learner} | {shaping} | {len(g)} | {reason} |")
        lines.append("")
    if len(failed):
        lines += ["## Failed cells", "", "| task | learner | shaping | seed | error |",
                  "|---|---|---|---|---|"]  # fmt: skip
        for _, r in failed.iterrows():
            err = failure_line(r.traceback) if r.traceback else ""
            lines.append(f"| {r.task} | {r.learner} | {r.condition} | {r.seed} | {err} |")
        lines.append("")
    return lines


def markdown(
    table: pd.DataFrame,
    skipped: pd.DataFrame,
    failed: pd.DataFrame,
    title: str,
    policies: dict[str, Any] | None = None,
    power: pd.DataFrame | None = None,
    missing: pd.DataFrame | None = None,
    discriminating: dict[str, Any] | None = None,
) -> str:
    """The Markdown leaderboard (``policies``: task -> its demonstrating policy's spec;
    ``power``: :func:`baselines.bench.power.power_table`, one line per row under its task;
    ``missing``: :func:`not_run`, listed at the end; ``discriminating``:
    :func:`discrimination`, above the tables)."""
    policies = policies or {}
    lines = [f"# {title}", ""]
    lines += [
        "Score = final success rate on the evaluation seeds (deterministic policy, unshaped "
        "task), or the graded score where a task's section says so. IQM with its 95% "
        "stratified bootstrap CI (rliable). P(improve) = rliable's "
        "probability of improvement of the shaping over `none` for the same learner [95% CI] "
        "(`replay`: sac-demo over sac's `none`; `bc`: over sac's `none`, or ppo's where SAC "
        "does not apply), "
        "p = two-sided Mann-Whitney U. Steps to first success: median over the seeds that "
        "succeeded in training (k/n). AUC: normalised area under the score's curve. "
        "P(faster: AUC): the same probability of improvement on the AUC, the learning speed "
        "(same learner and budget).",
        "",
    ]
    if discriminating is not None and len(discriminating["tasks"]):
        lines += discrimination_lines(discriminating)
    for task, t in table.groupby("task", sort=False):
        lines += [f"## {task}", ""]
        of_progress = t.get("score_of", pd.Series(None, index=t.index)) == "progress"
        if of_progress.any():
            r0 = t[of_progress].iloc[0]
            lines += [
                'Score = the evaluation episodes\' final task progress (`info["task_progress"]`,'
                " in [0, 1], 1 on success) normalised between a uniform random policy (0: "
                f"progress {r0.score_random:.2f}) and the task's demonstrator (1: progress "
                f"{r0.score_teacher:.2f}), as D4RL normalises returns (`lfd_gym.scores`); AUC is "
                "the area under that score's curve; success is the success rate beside it.",
                "",
            ]
        elif t.score_random.notna().any():
            r0 = t.iloc[0]
            lines += [
                f"Gymnasium MuJoCo task, no success test: score = final evaluation return scaled "
                f"between a uniform random policy (0: return {r0.score_random:.1f}) and the "
                f"policy whose demonstrations gave the reference (1: return "
                f"{r0.score_teacher:.1f}; {_policy_words(policies.get(task))}), both on the "
                "evaluation seeds; AUC is the area under that score's curve.",
                "",
            ]
        lines.append(
            "| learner | demonstrations used as | seeds | success | IQM [95% CI] | return | "
            "steps to first success | AUC | wall s (CPU s) | P(improve) over none [95% CI] | p "
            "| P(faster: AUC) [95% CI] | p AUC |"
        )
        lines.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
        t = t.assign(_base=t.shaping != "none").sort_values(["learner", "_base", "shaping"])
        for _, r in t.iterrows():
            lines.append(
                f"| {r.learner} | {r.shaping} | {r.seeds} | {_fmt(r.success_rate)} | "
                f"{r.iqm:.2f} [{r.iqm_low:.2f}, {r.iqm_high:.2f}] | {_fmt(r['return'])} | "
                f"{_fmt(r.steps_to_first_success, 0)} ({r.first_success}/{r.seeds}) | "
                f"{r.auc:.2f} | {r.wall_time_s:.1f} ({_fmt(r.cpu_time_s, 1)}) | "
                f"{_ci(r, 'poi')} | {_fmt(r.get('p_mwu'), 3)} | {_ci(r, 'poi_auc')} | "
                f"{_fmt(r.get('p_auc'), 3)} |"
            )
        q = t[t.learner == "qlearning"]
        if "poi_episodes" in t and q.poi_episodes.notna().any():
            lines += ["", "Tabular Q-learning, the paper's learning speed (training episodes "
                      "of a run; the run stops after its n_consecutive successes; a run whose "
                      "budget ran out first counts as slower than every run that converged and "
                      "ties with the others):", "",
                      "| shaping | converged | mean episodes | P(fewer episodes than none) "
                      "[95% CI] | p |",
                      "|---|---|---|---|---|"]  # fmt: skip
            for _, r in q.iterrows():
                poi = "—"
                if not pd.isna(r.get("poi_episodes", np.nan)):
                    poi = (f"{r.poi_episodes:.2f} [{r.poi_episodes_low:.2f}, "
                           f"{r.poi_episodes_high:.2f}]")  # fmt: skip
                done = r.get("converged", np.nan)
                done = "—" if pd.isna(done) else f"{int(done)}/{r.seeds}"
                lines.append(
                    f"| {r.shaping} | {done} | {r.train_episodes:.1f} | {poi} | "
                    f"{_fmt(r.get('p_episodes'), 3)} |"
                )
        if power is not None and len(power):
            pw = power[power.task == task]
            if len(pw):
                lines += ["", "Power (minimal detectable difference from `none`):", ""]
                lines += [f"- {power_sentence(r)}" for _, r in pw.iterrows()]
        lines.append("")
    lines += _unfinished_lines(skipped, failed)
    if missing is not None and len(missing):
        lines += ["## Cells not run yet", "",
                  "Cells of the experiment's config that the store does not hold (the run was "
                  "stopped before them; the same command resumes it).", "",
                  "| task | learner | demonstrations used as | cells |",
                  "|---|---|---|---|"]  # fmt: skip
        for (task, learner, condition), g in missing.groupby(
            ["task", "learner", "condition"], sort=False
        ):
            lines.append(f"| {task} | {learner} | {condition} | {len(g)} |")
        lines.append("")
    return "\n".join(lines)


def _compute(runs: pd.DataFrame, config: dict[str, Any]) -> dict[str, Any]:
    """CPU hours of the cells done, per task and in all, beside the config's stated
    ``cpu_hours`` (the tier's estimate); ``text`` is the report's "Compute" section."""
    cpu = runs.cpu_time_s if "cpu_time_s" in runs else pd.Series(dtype=float)
    per_task = {
        str(t): round(float(v) / 3600, 3)
        for t, v in cpu.groupby(runs.task, sort=False).sum().items()
    } if len(cpu) else {}  # fmt: skip
    measured = round(float(cpu.sum()) / 3600, 3) if len(cpu) else 0.0
    stated = config.get("cpu_hours")
    lines = ["## Compute", "",
             f"CPU hours of the {len(runs)} cells done: {measured:.2f}"
             + (f" (the config states {stated:g} for the whole grid)" if stated else "") + ".",
             ""]  # fmt: skip
    if per_task:
        lines += ["| task | CPU hours |", "|---|---|"]
        lines += [f"| {t} | {h:.2f} |" for t, h in per_task.items()] + [""]
    return {"measured": measured, "stated": stated, "per_task": per_task,
            "text": "\n".join(lines)}  # fmt: skip


def grid_cells(config: dict[str, Any]) -> list | None:
    """The cells of ``config`` (the stored experiment config), expanded once; None if there is
    none or it no longer validates (an env id since renamed): then every stored cell is
    reported and none is listed as not run."""
    from baselines.bench.config import ConfigError, expand, load_config

    if not config:
        return None
    try:
        return list(expand(load_config(config)))
    except ConfigError:
        return None


def not_run(config: dict[str, Any], keys: set[str], cells: list | None = None) -> pd.DataFrame:
    """The cells of ``config`` (or of its already expanded ``cells``) whose key is not in
    ``keys``; none if the config is absent or no longer validates."""
    cells = grid_cells(config) if cells is None else cells
    missing = [c for c in cells or [] if c.key not in keys]
    return pd.DataFrame(
        [(c.task, c.learner, _condition(c.shaping, c.mode, c.learner)) for c in missing],
        columns=["task", "learner", "condition"],
    )


def _profiles(
    scores: dict[str, np.ndarray], taus: np.ndarray, boots: dict[str, tuple]
) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Score-distribution performance profiles (fraction of runs with score > tau) with 95 %
    percentile bootstrap bands: rliable's ``create_performance_profile``, vectorised."""
    profiles, cis = {}, {}
    for name, s in scores.items():
        s = s[:, 0]
        profiles[name] = (s[:, None] > taus[None, :]).mean(axis=0)
        values, counts = boots[name]
        frac = counts @ (values[:, None] > taus[None, :]) / len(s)
        cis[name] = np.percentile(frac, [2.5, 97.5], axis=0)
    return profiles, cis


def _plots(runs: pd.DataFrame, table: pd.DataFrame, out: str, boots: dict) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    _rliable()
    from rliable import plot_utils

    written = []
    for task, t in table.groupby("task", sort=False):
        name = task.split("/")[-1]
        # a normalised score (of the return or of the task progress) may leave [0, 1]
        foreign = bool(t.score_random.notna().any())
        graded = _score_of(t) == "progress"
        metric = (
            "normalised score (task progress)"
            if graded
            else ("normalised return" if foreign else "success rate")
        )
        labels = [f"{r.learner} / {r.shaping}" for _, r in t.iterrows()]
        point = {lab: np.array([v]) for lab, v in zip(labels, t.iqm, strict=True)}
        ci = {
            lab: np.array([[lo], [hi]])
            for lab, lo, hi in zip(labels, t.iqm_low, t.iqm_high, strict=True)
        }
        fig, axes = plot_utils.plot_interval_estimates(
            point, ci, metric_names=["IQM"], algorithms=labels, xlabel=metric,
            xlabel_y_coordinate=-0.5 if len(labels) < 6 else -0.1,
        )  # fmt: skip
        for ax in np.atleast_1d(axes):
            if not foreign:  # success rates
                ax.set_xlim(-0.02, 1.02)
        path = os.path.join(out, f"{name}_intervals.png")
        fig.savefig(path, dpi=100, bbox_inches="tight")
        plt.close(fig)
        written.append(path)

        sub = runs[runs.task == task]
        score_dict = {
            f"{lrn} / {cond}": g.score.to_numpy(dtype=float)[:, None]
            for (lrn, cond), g in sub.groupby(["learner", "condition"], sort=True)
        }
        every = np.concatenate([v[:, 0] for v in score_dict.values()])
        top = max(1.0, float(np.nanmax(every))) if foreign else 1.0
        taus = np.linspace(min(0.0, float(np.nanmin(every))) if foreign else 0.0, top, 21)
        group_boots = {
            f"{lrn} / {cond}": boots[task, lrn, cond]
            for (lrn, cond) in sub.groupby(["learner", "condition"], sort=True).groups
        }
        profiles, profile_cis = _profiles(score_dict, taus, group_boots)
        fig, ax = plt.subplots(figsize=(7, 4))
        plot_utils.plot_performance_profiles(
            profiles, taus, performance_profile_cis=profile_cis, ax=ax,
            xlabel=metric + r" $\tau$", ylabel=r"fraction of seeds with score $> \tau$",
        )  # fmt: skip
        ax.legend(ax.get_lines(), list(score_dict), fontsize=7, loc="lower left")
        ax.set_title(task)
        path = os.path.join(out, f"{name}_profiles.png")
        fig.savefig(path, dpi=100, bbox_inches="tight")
        plt.close(fig)
        written.append(path)

        fig, ax = plt.subplots(figsize=(7, 4))
        for (lrn, cond), g in sub.groupby(["learner", "condition"], sort=True):
            curves = [np.array(c, dtype=float) for c in g.score_curve]
            n = min(len(c) for c in curves)
            steps = curves[0][:n, 0]
            ys = np.stack([c[:n, 1] for c in curves])
            mean = ys.mean(axis=0)
            half = 1.96 * ys.std(axis=0, ddof=1) / np.sqrt(len(ys)) if len(ys) > 1 else 0.0
            # normal-approximation 95 % CI of the mean, within the possible range [0, 1]
            lo, hi = mean - half, mean + half
            if not foreign:
                lo, hi = np.clip(lo, 0, 1), np.clip(hi, 0, 1)
            (line,) = ax.plot(steps, mean, lw=1.2, label=f"{lrn} / {cond}")
            ax.fill_between(steps, lo, hi, color=line.get_color(), alpha=0.15)
        ax.set_xlabel("training environment steps")
        ax.set_ylabel(f"evaluation {metric} (95% CI)")
        ax.set_title(task)
        ax.legend(fontsize=7)
        path = os.path.join(out, f"{name}_curves.png")
        fig.savefig(path, dpi=100, bbox_inches="tight")
        plt.close(fig)
        written.append(path)
    return written


def version_notes(cells: pd.DataFrame, out: str) -> list[str]:
    """Sentences saying where the running versions differ from the results' (empty: nowhere).

    Compared with the running versions (``baselines.results.versions``): each finished cell's
    recorded versions, and the ``meta.json`` already in ``out`` (the folder about to be
    rewritten, e.g. a committed ``results/quick``).
    """
    notes = []
    meta_path = os.path.join(out, "meta.json")
    if os.path.exists(meta_path):
        with open(meta_path) as f:
            try:
                meta = json.load(f)
            except json.JSONDecodeError:
                meta = {}
        diff = version_differences(meta)
        if diff:
            notes.append(
                f"Versions differ: {out} was made with other versions than the running ones "
                f"({'; '.join(diff)}). Rerunning its cells need not reproduce its numbers "
                "bit for bit; install the lock (pip install -c constraints.txt ...) to do so."
            )
    done = cells[(cells.status == "done") & cells.versions.map(lambda v: isinstance(v, dict))]
    counts: dict[str, int] = {}
    for v in done.versions:
        for d in version_differences(v):
            counts[d] = counts.get(d, 0) + 1
    if counts:
        what = "; ".join(f"{d} ({n} cells)" for d, n in sorted(counts.items()))
        notes.append(
            f"Versions differ: of {len(done)} finished cells, some were made with other "
            f"versions than the running ones: {what}."
        )
    return notes


def report(
    store: Store,
    experiment: str,
    out: str | None = None,
    *,
    reps: int = 2000,
    plots: bool = True,
    command: str | None = None,
    run: dict[str, Any] | None = None,
) -> tuple[pd.DataFrame, str]:
    """Write the report of ``experiment`` to ``out``; return (table, Markdown).

    ``out`` defaults to the experiment config's ``output`` (``results/<experiment>``).
    ``run`` is the summary of the ``runner.run`` call that came just before (``lfd-bench
    run``): ``meta.json``'s ``wall_time_s`` is then that run's wall time plus the report's, and
    ``cells_run_now`` says how many cells it ran (a resumed run finds most in the store; the
    cells' own times are ``cell_wall_time_s_total``).
    """
    t0 = time.perf_counter()
    df = store.frame(
        experiment,
        "key, status, task, shaping, mode, learner, seed, metrics, curve, reason, traceback,"
        " git_revision, wall_time_s, versions, config",
    )
    if df.empty:
        raise ValueError(
            f"experiment {experiment!r} has no cells in {store.path}; "
            f"stored experiments: {', '.join(store.experiments().experiment) or 'none'}"
        )
    config = store.experiment_config(experiment) or {}
    out = out or config.get("output") or os.path.join("results", experiment)
    os.makedirs(out, exist_ok=True)
    cells = grid_cells(config)
    grid = None if cells is None else {c.key for c in cells}
    retired = 0
    if grid is not None:  # cells of an earlier version of the config: not this grid's
        inside = df.key.isin(grid)
        retired = int((~inside).sum())
        df = df[inside].reset_index(drop=True)
        if df.empty:
            raise ValueError(
                f"experiment {experiment!r}: none of the {retired} cells in {store.path} is "
                "in its config's grid any more"
            )
    versions_note = version_notes(df, out)
    df["condition"] = _conditions(df)
    if len(df):
        df["learner"] = [
            learner_label(lrn, c) for lrn, c in zip(df.learner, df.config, strict=True)
        ]
    runs = _flatten(df)
    table, boots = _summarise(runs, reps, 0) if len(runs) else (pd.DataFrame(), {})
    power = power_table(runs) if len(runs) else pd.DataFrame()
    skipped = df[df.status == "skipped"]
    failed = df[df.status == "failed"]
    title = f"lfd-bench: {experiment}"
    policies = {
        r.task: r.reference_policy
        for r in runs.itertuples()
        if isinstance(getattr(r, "reference_policy", None), dict)
    }
    discriminating = discrimination(table) if len(table) else None
    text = (
        markdown(
            table,
            skipped,
            failed,
            title,
            policies,
            power,
            not_run(config, set(df.key), cells),
            discriminating,
        )
        if len(table)
        else "\n".join(
            [
                f"# {title}",
                "",
                "no results: no cell of the grid is done",
                "",
                *_unfinished_lines(skipped, failed),
            ]
        )
    )
    compute = _compute(runs, config)
    if len(table):
        text += "\n" + compute["text"]
    if retired:
        text += (
            f"\n{retired} cells of this experiment in the store are not in its config's grid "
            "(an earlier version of the config): they are neither reported nor in the raw "
            "cells.\n"
        )
    if versions_note:
        head, _, rest = text.partition("\n\n")
        text = f"{head}\n\n" + "".join(f"> **{n}**\n>\n" for n in versions_note) + f"\n{rest}"
    atomic_write_text(os.path.join(out, "leaderboard.md"), text)
    atomic_write_text(os.path.join(out, "leaderboard.csv"), table.to_csv(index=False))
    atomic_write_text(os.path.join(out, "power.csv"), power.to_csv(index=False))
    atomic_write_text(
        os.path.join(out, "skipped.csv"),
        skipped[["task", "learner", "condition", "seed", "reason"]].to_csv(index=False),
    )
    curve_rows = [
        (r.task, r.learner, r.condition, r.seed, c[0], c[1], c[2], _point_progress(c), sc)
        for r in runs.itertuples()
        for c, (_, sc) in zip(r.curve, r.score_curve, strict=True)
    ]
    curves = pd.DataFrame(
        curve_rows,
        columns=[
            "task", "learner", "shaping", "seed", "step", "success_rate", "return", "progress",
            "score",
        ],
    )  # fmt: skip
    atomic_write_text(os.path.join(out, "curves.csv"), curves.to_csv(index=False))
    raw = store.raw_rows(experiment)
    if grid is not None:
        raw = [r for r in raw if r["key"] in grid]
    write_raw_cells(os.path.join(out, RAW_CELLS), raw)
    pngs = _plots(runs, table, out, boots) if plots and len(table) else []
    revisions = sorted({str(r) for r in df.git_revision.dropna().unique()})
    report_s = time.perf_counter() - t0
    run_extra: dict[str, Any] = {"report_wall_time_s": round(report_s, 3)}
    if run is not None:
        run_extra["run_wall_time_s"] = round(float(run["wall_time_s"]), 3)
        run_extra["cells_run_now"] = int(run["done"]) + int(run["failed"])
        run_extra["cells_already_in_store"] = int(run["already_done"])
    write_meta(
        out,
        command=command,
        seeds=sorted(int(s) for s in df.seed.unique()),
        wall_time_s=report_s + (0.0 if run is None else float(run["wall_time_s"])),
        extra={
            **run_extra,
            "experiment": experiment,
            "store": portable_path(store.path),
            "cells": {k: int(v) for k, v in df.status.value_counts().items()},
            "cells_not_in_the_grid": retired,
            "cell_wall_time_s_total": round(float(df.wall_time_s.fillna(0).sum()), 1),
            "cell_git_revisions": revisions,
            "cpu_hours": {k: v for k, v in compute.items() if k != "text"},
            "discrimination": discriminating,
            "versions_differ": versions_note,
            "bootstrap_reps": reps,
            "power": POWER_METHOD,
            "normalised_score": "lfd-gym ids: the final evaluation episodes' task progress "
            "normalised between a uniform random policy (0) and the task's demonstrator (1) "
            "(lfd_gym.scores; rows stored without progress: the final success rate); a "
            "Gymnasium MuJoCo task (no success test): the final evaluation return scaled "
            "between a uniform random policy (0) and the demonstrating policy (1) on the "
            "evaluation seeds",
            "score_bounds": {
                task: {
                    "random": float(g.score_random.iloc[0]),
                    "teacher": float(g.score_teacher.iloc[0]),
                    "policy": policies.get(task),
                    "of": _score_of(g) or "return",
                }
                for task, g in runs.groupby("task")
                if g.score_random.notna().any()
            },
            "config": config,
            "figures": [os.path.basename(p) for p in pngs],
        },
    )
    return table, text
