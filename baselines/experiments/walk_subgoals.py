"""Walk: sub-goal indices of supported and unsupported walks against the medoid reference.

The analysis of Fig. 12 of the phase transfer sequence paper (Section IV-A2), with the shared
machinery of ``baselines.experiments.subgoals``: 10 supported walks (the teacher holds both arms,
the reactive leg controller steps), the medoid reference among them, and unsupported walks of the
robot alone on ``Walk-v0``, the paper's "learned motions": the keyframe sequences that reach the
goal open loop (found by trying all 81 on ``--seed + 1``), ``--unsupported`` walks spread over
them and over seeds, and ``--noisy`` walks of the same sequences with N(0, 10 deg) noise on every
joint command (the paper's failure generator). Each motion is grouped by its outcome
("unsupported" when it reached the goal, "unsupported-fail" when not). Segments run from 0.1 s
before the motion to 0.1 s after the third step, as in the paper. A fifth index, g_phase (the
phase-likelihood shaping's value: expected progress along the phases of a STARHMM fitted to the
supported walks that reached the goal, scored on whole episodes, leave one out for the supported
ones; ``subgoals.phase_subgoals``), is scored too.

Usage: ``python -m baselines.experiments.walk_subgoals [--out results/walk_subgoals]``
"""

from __future__ import annotations

import argparse
import itertools
from typing import Any

import pandas as pd

from baselines import references
from baselines.experiments import subgoals
from lfd_gym.demos import DemoSet, collect
from lfd_gym.envs.walk import WALK_PTS_CONFIG
from reward_shaping.pts import PTSConfig, phase_transfer_sequence

ENV_ID = "lfd_gym/Walk-v0"
NOISE_DEG = 10.0  # the paper's N(0.0, 10.0) on the motor commands


def open_loop_winners(seed: int) -> list[tuple[int, ...]]:
    """The keyframe sequences (of all 81) that reach the goal unsupported from ``seed``."""
    return [
        seq
        for seq in itertools.product(range(3), repeat=4)
        if collect(ENV_ID, 1, seed, policy=list(seq))[0].success
    ]


def analyse(
    n_supported: int, n_unsupported: int, n_noisy: int, seed: int
) -> tuple[pd.DataFrame, dict[str, Any]]:
    """Collect the walks and score them; return the table and the calibration."""
    config = PTSConfig.from_rows(WALK_PTS_CONFIG)
    supported, ref_index, scales = references.reference_and_scales(
        ENV_ID, WALK_PTS_CONFIG, n_supported, seed
    )
    reference = supported[ref_index].sensor_trace
    winners = open_loop_winners(seed + 1)
    if not winners:
        raise RuntimeError("no keyframe sequence reaches the goal: nothing to compare")
    groups: list[tuple[str, DemoSet]] = [("supported", supported)]
    for i in range(n_unsupported + n_noisy):
        noisy = i >= n_unsupported
        seq = winners[i % len(winners)]
        kwargs = {"command_noise_deg": NOISE_DEG} if noisy else {}
        ds = collect(ENV_ID, 1, seed + 2 + i, policy=list(seq), **kwargs)
        groups.append(("unsupported" if ds[0].success else "unsupported-fail", ds))
    g_phase = subgoals.phase_subgoals(groups, supported, seed)
    table = subgoals.score_motions(
        groups, reference, config, scales, skip=("supported", ref_index), g_phase=g_phase
    )
    table["noisy"] = [False] * (len(supported) - 1) + [
        i >= n_unsupported for i in range(n_unsupported + n_noisy)
    ]
    calib = {
        "reference_index": ref_index,
        "reference_pts": "".join(phase_transfer_sequence(reference, config)),
        **scales,
        "successful_open_loop_sequences": " ".join("".join(map(str, s)) for s in winners),
        "noise_deg": NOISE_DEG,
    }
    return table, calib


def _analyse_cli(args: argparse.Namespace) -> tuple[pd.DataFrame, dict[str, Any], str]:
    table, calib = analyse(args.supported, args.unsupported, args.noisy, args.seed)
    sup = table[table.group == "supported"]
    clean = table[(table.group != "supported") & ~table.noisy]
    noisy = table[table.noisy]
    notes = (
        f"Successful open-loop keyframe sequences: {calib['successful_open_loop_sequences']}. "
        f"Supported walks that reached the goal: {int(sup.success.sum())} of {len(sup)} "
        f"(reference excluded). Unsupported walks without noise: {int(clean.success.sum())} of "
        f"{len(clean)} reached the goal; with N(0, {NOISE_DEG:g} deg) command noise: "
        f"{int(noisy.success.sum())} of {len(noisy)}."
    )
    return table, calib, notes


def _add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--noisy", type=int, default=20)


def main() -> None:
    subgoals.main(
        doc=__doc__,
        default_out="results/walk_subgoals",
        env_id=ENV_ID,
        title="Walk: sub-goal indices against the medoid reference (Fig. 12 analysis)",
        analyse=_analyse_cli,
        add_arguments=_add_arguments,
    )


if __name__ == "__main__":
    main()
