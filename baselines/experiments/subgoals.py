"""Sub-goal indices of supported and unsupported motions against a medoid reference (any task).

The analysis of Figs. 8 (sit-up) and 12 (walk) of the phase transfer sequence paper: supported
demonstrations (the teacher helps), the reference among them chosen automatically
(``select_reference``, the medoid of the phase transfer sequences, where the paper needed a
person), and groups of unsupported motions of the robot alone. For each motion segment it
reports the PTS, g_pts (Eq. 7), g_E (Eq. 5) and g_T (Eq. 6), and, where the task asks for it,
g_phase: the phase-likelihood shaping's value at the end of the episode (the expected progress
along the demonstrated phases of a STARHMM fitted to the supported demonstrations, see
``reward_shaping.PhaseLikelihoodShaping`` and :func:`phase_subgoals`).

The paper gives no value for the scales c^E and c^T. They are set once from the supported
demonstrations, as 1 / median distance of the non-reference demonstrations to the reference, so
that the median supported demonstration scores 0.5; the same c is then used for every motion.

The task entry points (``situp_subgoals``, ``walk_subgoals``) say which motions form the groups.
"""

from __future__ import annotations

import argparse
import os
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import pandas as pd

from baselines.references import (  # the reference's home; these names stay importable here
    euclidean_distance,
    medoid_and_scales,  # noqa: F401
    phase_demos,
    phase_traces,  # noqa: F401
    reference_and_scales,  # noqa: F401
)
from baselines.results import atomic_write_text, write_meta
from lfd_gym.demos import DemoSet
from reward_shaping import dtw_channel_sum, g_pts
from reward_shaping.pts import PTSConfig, phase_transfer_sequence

#: The sub-goal indices a table may hold, in display order, with their column titles.
INDICES = {"g_pts": "g_pts", "g_euclidean": "g_E", "g_time_warping": "g_T", "g_phase": "g_phase"}

#: Marker per group in the scatter plots (Figs. 8 and 12).
_MARKERS = {"supported": "o", "unsupported": "s", "unsupported-fail": "x"}


def phase_subgoals(
    groups: Sequence[tuple[str, DemoSet]],
    supported: DemoSet,
    seed: int,
    n_phases: int | None = None,
) -> dict[tuple[str, int], float]:
    """g_phase of every motion: the phase-likelihood shaping's sub-goal value after the episode.

    A STARHMM is fitted to the supported demonstrations' whole episodes (``full_trace``, what the
    wrapper's filter sees), its phases ordered by the demonstrations' Viterbi paths, and each
    motion's episode is run through the online filter: ``g = sum_j p(rho | s_{0:T}) v_j``, the
    value ``reward_shaping.PhaseLikelihoodShaping`` reports at the last step (stride 1, no goal
    phase). A supported demonstration is scored by a model fitted without it (leave one out), so
    that it is not scored in-sample; every other motion by the model of all supported ones.

    Returns
    -------
    dict
        ``(group, index) -> g_phase``.
    """
    from reward_shaping.starhmm import STARHMM
    from reward_shaping.wrappers import demonstrated_phase_order

    def fit(demos: list[Any]) -> tuple[Any, np.ndarray]:
        traces = [d.full_trace for d in demos]
        model = STARHMM(n_phases, seed=seed).fit(traces)
        order = demonstrated_phase_order(model, traces)
        values = np.empty(model.n_phases_)
        values[list(order)] = np.arange(model.n_phases_) / max(model.n_phases_ - 1, 1)
        return model, values

    def score(model: Any, values: np.ndarray, demo: Any) -> float:
        filtered = model.online().update(demo.full_trace)[1][-1]
        return float(np.clip(filtered @ values, 0.0, 1.0))

    chosen = phase_demos(supported)
    everyone = fit(chosen)
    out = {}
    for group, ds in groups:
        for i, demo in enumerate(ds):
            held_out = ds is supported and any(d is demo for d in chosen) and len(chosen) > 1
            if held_out:
                out[(group, i)] = score(*fit([d for d in chosen if d is not demo]), demo)
            else:
                out[(group, i)] = score(*everyone, demo)
    return out


def score_motions(
    groups: Sequence[tuple[str, DemoSet]],
    reference: np.ndarray,
    config: PTSConfig,
    scales: dict[str, float],
    skip: tuple[str, int] | None = None,
    g_phase: dict[tuple[str, int], float] | None = None,
) -> pd.DataFrame:
    """One row per motion segment: group, actions, seed, success, PTS and the indices.

    ``skip`` = (group, index) leaves out one motion (the reference itself); ``g_phase`` (from
    :func:`phase_subgoals`) adds that column.
    """
    o_r = phase_transfer_sequence(reference, config)
    rows = []
    for group, ds in groups:
        for i, demo in enumerate(ds):
            if skip == (group, i):
                continue
            trace = demo.sensor_trace
            pts = phase_transfer_sequence(trace, config)
            rows.append({
                "group": group,
                "actions": " ".join(map(str, np.ravel(demo.actions).tolist())),
                "seed": demo.seed,
                "success": demo.success,
                "n_samples": len(trace),
                "pts": "".join(pts),
                "g_pts": g_pts(o_r, pts),
                "d_euclidean": euclidean_distance(trace, reference),
                "d_time_warping": dtw_channel_sum(trace, reference),
                **({} if g_phase is None else {"g_phase": g_phase[(group, i)]}),
            })  # fmt: skip
    table = pd.DataFrame(rows)
    table["g_euclidean"] = 1.0 / (1.0 + scales["c_euclidean"] * table.d_euclidean)
    table["g_time_warping"] = 1.0 / (1.0 + scales["c_time_warping"] * table.d_time_warping)
    return table


def summarise(table: pd.DataFrame) -> pd.DataFrame:
    """Mean, std and count of g_pts, g_E and g_T (and g_phase, if scored) per group."""
    cols = [c for c in INDICES if c in table]
    agg = table.groupby("group")[cols].agg(["mean", "std", "count"])
    agg.columns = [f"{a}_{b}" for a, b in agg.columns]
    return agg.reset_index()


def separation(table: pd.DataFrame, a: str, b: str) -> dict[str, float]:
    """Per index, the fraction of (a, b) motion pairs that the index orders a above b.

    0.5: the index does not tell the groups apart; 1.0 (or 0.0): it separates them completely
    (the area under the ROC curve, the Mann-Whitney U statistic over the pairs).
    """
    out = {}
    for col in [c for c in INDICES if c in table]:
        x = table.loc[table.group == a, col].to_numpy()
        y = table.loc[table.group == b, col].to_numpy()
        if not (x.size and y.size):
            out[col] = float("nan")
            continue
        diff = x[:, None] - y[None, :]
        out[col] = float(((diff > 0) + 0.5 * (diff == 0)).mean())
    return out


def markdown(
    title: str, table: pd.DataFrame, summary: pd.DataFrame, calib: dict[str, Any], notes: str
) -> str:
    """The result page: calibration, per-group statistics, separations and every motion."""
    cols = [c for c in INDICES if c in table]
    heads = " | ".join(INDICES[c] for c in cols)
    rule = "|---" * (len(cols) + 1) + "|"
    lines = [
        f"# {title}",
        "",
        f"Reference: supported demonstration {calib['reference_index']}, "
        f"PTS `{calib['reference_pts']}` ({len(calib['reference_pts'])} labels). "
        f"c^E = {calib['c_euclidean']:.4g}, c^T = {calib['c_time_warping']:.4g} "
        "(1 / median supported distance). " + notes,
        "",
        "## Per group (mean ± std, n)",
        "",
        f"| group | {heads} | n |",
        rule + "---|",
    ]
    for _, r in summary.iterrows():
        stats = " | ".join(f"{r[c + '_mean']:.3f} ± {r[c + '_std']:.3f}" for c in cols)
        lines.append(f"| {r.group} | {stats} | {int(r.g_pts_count)} |")
    lines += [
        "",
        "## Separation (fraction of motion pairs ordered first group above second; 0.5 = none)",
        "",
        f"| groups | {heads} |",
        rule,
    ]
    for a, b in (("supported", "unsupported"), ("unsupported", "unsupported-fail")):
        sep = separation(table, a, b)
        lines.append(f"| {a} vs {b} | " + " | ".join(f"{sep[c]:.2f}" for c in cols) + " |")
    lines += [
        "",
        "## Every motion",
        "",
        f"| group | actions | seed | success | samples | PTS | {heads} |",
        "|---" * (6 + len(cols)) + "|",
    ]
    for _, r in table.iterrows():
        actions = r.actions if len(r.actions) <= 12 else r.actions[:10] + " …"
        lines.append(
            f"| {r.group} | {actions} | {r.seed} | {r.success} | {r.n_samples} | `{r.pts}` | "
            + " | ".join(f"{r[c]:.3f}" for c in cols)
            + " |"
        )
    return "\n".join(lines) + "\n"


def plot(table: pd.DataFrame, path: str, title: str) -> None:
    """g_E, g_T (and g_phase, if scored) against g_pts per motion (the layout of Figs. 8 and 12)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = [
        ("g_euclidean", "Euclidean index (Eq. 5)"),
        ("g_time_warping", "time warping index (Eq. 6)"),
    ]
    if "g_phase" in table:
        panels.append(("g_phase", "phase progress g_phase (STARHMM)"))
    fig, axes = plt.subplots(1, len(panels), figsize=(4.5 * len(panels), 4), sharex=True)
    for ax, (col, name) in zip(axes, panels, strict=True):
        for group, marker in _MARKERS.items():
            sub = table[table.group == group]
            ax.scatter(sub.g_pts, sub[col], marker=marker, label=group)
        ax.set_xlabel("phase transfer sequence g_pts (Eq. 7)")
        ax.set_ylabel(name)
        ax.set_xlim(-0.05, 1.05)
        ax.set_ylim(-0.05, 1.05)
    axes[0].legend(loc="lower left", fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(
    *,
    doc: str,
    default_out: str,
    env_id: str,
    title: str,
    analyse: Callable[[argparse.Namespace], tuple[pd.DataFrame, dict[str, Any], str]],
    add_arguments: Callable[[argparse.ArgumentParser], None] | None = None,
) -> None:
    """Command line of a task's analysis: run ``analyse`` and write the tables, plot and meta."""
    parser = argparse.ArgumentParser(description=doc.splitlines()[0])
    parser.add_argument("--out", default=default_out)
    parser.add_argument("--supported", type=int, default=10)
    parser.add_argument("--unsupported", type=int, default=10)
    parser.add_argument("--seed", type=int, default=0)
    if add_arguments is not None:
        add_arguments(parser)
    args = parser.parse_args()
    t0 = time.perf_counter()
    table, calib, notes = analyse(args)
    summary = summarise(table)
    text = markdown(title, table, summary, calib, notes)
    os.makedirs(args.out, exist_ok=True)
    atomic_write_text(os.path.join(args.out, "motions.csv"), table.to_csv(index=False))
    atomic_write_text(os.path.join(args.out, "summary.csv"), summary.to_csv(index=False))
    atomic_write_text(os.path.join(args.out, "subgoals.md"), text)
    plot(table, os.path.join(args.out, "subgoals.png"), title)
    write_meta(
        args.out,
        seeds=[args.seed, args.seed + 1, args.seed + 2],
        wall_time_s=time.perf_counter() - t0,
        extra={"env_id": env_id, **calib},
    )
    print(text)
