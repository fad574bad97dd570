"""Sit-up: sub-goal indices of supported and unsupported motions against the medoid reference.

The analysis of Fig. 8 of the phase transfer sequence paper (Section IV-A1): 10 supported
demonstrations (the teacher lifts the robot), the reference among them chosen automatically
(``select_reference``, the medoid of the phase transfer sequences, where the paper needed a
person), and unsupported motions of the robot alone on ``SitUp-v0``: the successful open-loop
keyframe sequence on ``n_unsupported`` seeds and every failing keyframe sequence once. For each
motion segment it reports the PTS, g_pts (Eq. 7), g_E (Eq. 5) and g_T (Eq. 6).

The paper gives no value for the scales c^E and c^T. They are set once from the supported
demonstrations, as 1 / median distance of the non-reference demonstrations to the reference, so
that the median supported demonstration scores 0.5; the same c is then used for every motion.

Usage: ``python -m baselines.experiments.situp_subgoals [--out results/situp_subgoals]``
"""

from __future__ import annotations

import argparse
import itertools
import os
import time

import numpy as np
import pandas as pd

from baselines.results import atomic_write_text, write_meta
from lfd_gym.demos import DemoSet, collect
from lfd_gym.envs.sit_up import SITUP_PTS_CONFIG
from reward_shaping import dtw_channel_sum, euclidean_index, g_pts, select_reference
from reward_shaping.pts import PTSConfig, phase_transfer_sequence

ENV_ID = "lfd_gym/SitUp-v0"


def _euclidean_distance(current: np.ndarray, reference: np.ndarray) -> float:
    """The sum of Eq. (5): g^E = 1 / (1 + c d)  =>  d = (1 / g - 1) / c with c = 1."""
    return 1.0 / euclidean_index(current, reference, 1.0) - 1.0


def reference_and_scales(
    n_supported: int, seed: int
) -> tuple[DemoSet, int, dict[str, float]]:
    """Supported demonstrations, the medoid reference's index, and the scales c^E and c^T.

    c = 1 / median distance of the non-reference supported demonstrations to the reference, so
    the median supported demonstration scores g = 0.5 (the paper gives no value).
    """
    config = PTSConfig.from_rows(SITUP_PTS_CONFIG)
    supported = collect(ENV_ID, n_supported, seed, supported=True)
    ref_index = select_reference(supported, config=config)
    reference = supported[ref_index].sensor_trace
    others = [d.sensor_trace for i, d in enumerate(supported) if i != ref_index]
    scales = {
        "c_euclidean": 1.0 / float(np.median([_euclidean_distance(t, reference) for t in others])),
        "c_time_warping": 1.0 / float(np.median([dtw_channel_sum(t, reference) for t in others])),
    }
    return supported, ref_index, scales


def analyse(
    n_supported: int, n_unsupported: int, seed: int
) -> tuple[pd.DataFrame, dict[str, float | int | str]]:
    """Collect the motions and score them; return the table and the calibration."""
    config = PTSConfig.from_rows(SITUP_PTS_CONFIG)
    supported, ref_index, scales = reference_and_scales(n_supported, seed)
    reference = supported[ref_index].sensor_trace
    o_r = phase_transfer_sequence(reference, config)

    groups: list[tuple[str, DemoSet]] = [("supported", supported)]
    winners = []
    for seq in itertools.product(range(3), repeat=2):
        ds = collect(ENV_ID, 1, seed + 1, policy=list(seq))
        if ds[0].success:
            winners.append(seq)
        else:
            groups.append(("unsupported-fail", ds))
    for seq in winners:
        groups.append(("unsupported", collect(ENV_ID, n_unsupported, seed + 2, policy=list(seq))))

    rows = []
    for group, ds in groups:
        for i, demo in enumerate(ds):
            if group == "supported" and i == ref_index:
                continue
            trace = demo.sensor_trace
            pts = phase_transfer_sequence(trace, config)
            rows.append(
                {
                    "group": group,
                    "actions": " ".join(map(str, np.ravel(demo.actions).tolist())),
                    "seed": demo.seed,
                    "success": demo.success,
                    "n_samples": len(trace),
                    "pts": "".join(pts),
                    "g_pts": g_pts(o_r, pts),
                    "d_euclidean": _euclidean_distance(trace, reference),
                    "d_time_warping": dtw_channel_sum(trace, reference),
                }
            )
    table = pd.DataFrame(rows)
    c_e, c_t = scales["c_euclidean"], scales["c_time_warping"]
    table["g_euclidean"] = 1.0 / (1.0 + c_e * table.d_euclidean)
    table["g_time_warping"] = 1.0 / (1.0 + c_t * table.d_time_warping)
    calib = {
        "reference_index": ref_index,
        "reference_pts": "".join(o_r),
        "c_euclidean": c_e,
        "c_time_warping": c_t,
        "successful_open_loop_sequences": " ".join("".join(map(str, s)) for s in winners),
    }
    return table, calib


def _summary(table: pd.DataFrame) -> pd.DataFrame:
    cols = ["g_pts", "g_euclidean", "g_time_warping"]
    agg = table.groupby("group")[cols].agg(["mean", "std", "count"])
    agg.columns = [f"{a}_{b}" for a, b in agg.columns]
    return agg.reset_index()


def _markdown(table: pd.DataFrame, summary: pd.DataFrame, calib: dict) -> str:
    lines = [
        "# Sit-up: sub-goal indices against the medoid reference (Fig. 8 analysis)",
        "",
        f"Reference: supported demonstration {calib['reference_index']}, "
        f"PTS `{calib['reference_pts']}` ({len(calib['reference_pts'])} labels). "
        f"c^E = {calib['c_euclidean']:.4g}, c^T = {calib['c_time_warping']:.4g} "
        "(1 / median supported distance). Successful open-loop keyframe sequences: "
        f"{calib['successful_open_loop_sequences']}.",
        "",
        "## Per group (mean, std, n)",
        "",
        "| group | g_pts | g_E | g_T | n |",
        "|---|---|---|---|---|",
    ]
    for _, r in summary.iterrows():
        lines.append(
            f"| {r.group} | {r.g_pts_mean:.3f} ± {r.g_pts_std:.3f} | "
            f"{r.g_euclidean_mean:.3f} ± {r.g_euclidean_std:.3f} | "
            f"{r.g_time_warping_mean:.3f} ± {r.g_time_warping_std:.3f} | {int(r.g_pts_count)} |"
        )
    lines += [
        "",
        "## Every motion",
        "",
        "| group | actions | seed | success | samples | PTS | g_pts | g_E | g_T |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for _, r in table.iterrows():
        lines.append(
            f"| {r.group} | {r.actions} | {r.seed} | {r.success} | {r.n_samples} | `{r.pts}` | "
            f"{r.g_pts:.3f} | {r.g_euclidean:.3f} | {r.g_time_warping:.3f} |"
        )
    return "\n".join(lines) + "\n"


def _plot(table: pd.DataFrame, path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(9, 4), sharex=True)
    style = {"supported": "o", "unsupported": "s", "unsupported-fail": "x"}
    for ax, col, name in zip(
        axes, ["g_euclidean", "g_time_warping"], ["Euclidean", "time warping"], strict=True
    ):
        for group, marker in style.items():
            sub = table[table.group == group]
            ax.scatter(sub.g_pts, sub[col], marker=marker, label=group)
        ax.set_xlabel("phase transfer sequence g_pts (Eq. 7)")
        ax.set_ylabel(f"{name} index (Eq. {5 if col == 'g_euclidean' else 6})")
        ax.set_xlim(-0.05, 1.05)
        ax.set_ylim(-0.05, 1.05)
    axes[0].legend(loc="lower left", fontsize=8)
    fig.suptitle("Sit-up: supported vs unsupported motions against the reference")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="results/situp_subgoals")
    parser.add_argument("--supported", type=int, default=10)
    parser.add_argument("--unsupported", type=int, default=10)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    t0 = time.perf_counter()
    table, calib = analyse(args.supported, args.unsupported, args.seed)
    summary = _summary(table)
    os.makedirs(args.out, exist_ok=True)
    atomic_write_text(os.path.join(args.out, "motions.csv"), table.to_csv(index=False))
    atomic_write_text(os.path.join(args.out, "summary.csv"), summary.to_csv(index=False))
    atomic_write_text(os.path.join(args.out, "subgoals.md"), _markdown(table, summary, calib))
    _plot(table, os.path.join(args.out, "subgoals.png"))
    write_meta(
        args.out,
        seeds=[args.seed, args.seed + 1, args.seed + 2],
        wall_time_s=time.perf_counter() - t0,
        extra={"env_id": ENV_ID, **calib},
    )
    print(_markdown(table, summary, calib))


if __name__ == "__main__":
    main()
