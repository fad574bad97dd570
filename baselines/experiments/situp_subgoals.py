"""Sit-up: sub-goal indices of supported and unsupported motions against the medoid reference.

The analysis of Fig. 8 of the phase transfer sequence paper (Section IV-A1), with the shared
machinery of ``baselines.experiments.subgoals``: 10 supported demonstrations (the teacher lifts
the robot), the medoid reference among them, and unsupported motions of the robot alone on
``SitUp-v0``: the successful open-loop keyframe sequence on ``--unsupported`` seeds and every
failing keyframe sequence once. c^E and c^T: 1 / median supported distance (the paper gives none).
A fifth index, g_phase (the phase-likelihood shaping's value: expected progress along the phases
of a STARHMM fitted to the supported demonstrations, ``subgoals.phase_subgoals``), is scored too.

Usage: ``python -m baselines.experiments.situp_subgoals [--out results/situp_subgoals]``
"""

from __future__ import annotations

import argparse
import itertools
from typing import Any

import pandas as pd

from baselines import references
from baselines.experiments import subgoals
from lfd_gym.demos import DemoSet, collect
from lfd_gym.envs.sit_up import SITUP_PTS_CONFIG
from reward_shaping.pts import PTSConfig, phase_transfer_sequence

ENV_ID = "lfd_gym/SitUp-v0"


def reference_and_scales(n_supported: int, seed: int) -> tuple[DemoSet, int, dict[str, float]]:
    """Supported sit-ups, the medoid reference's index and c^E, c^T (``references``)."""
    return references.reference_and_scales(ENV_ID, SITUP_PTS_CONFIG, n_supported, seed)


def analyse(n_supported: int, n_unsupported: int, seed: int) -> tuple[pd.DataFrame, dict[str, Any]]:
    """Collect the motions and score them; return the table and the calibration."""
    config = PTSConfig.from_rows(SITUP_PTS_CONFIG)
    supported, ref_index, scales = reference_and_scales(n_supported, seed)
    reference = supported[ref_index].sensor_trace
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
    g_phase = subgoals.phase_subgoals(groups, supported, seed)
    table = subgoals.score_motions(
        groups, reference, config, scales, skip=("supported", ref_index), g_phase=g_phase
    )
    calib = {
        "reference_index": ref_index,
        "reference_pts": "".join(phase_transfer_sequence(reference, config)),
        **scales,
        "successful_open_loop_sequences": " ".join("".join(map(str, s)) for s in winners),
    }
    return table, calib


def _analyse_cli(args: argparse.Namespace) -> tuple[pd.DataFrame, dict[str, Any], str]:
    table, calib = analyse(args.supported, args.unsupported, args.seed)
    notes = f"Successful open-loop keyframe sequences: {calib['successful_open_loop_sequences']}."
    return table, calib, notes


def main() -> None:
    subgoals.main(
        doc=__doc__,
        default_out="results/situp_subgoals",
        env_id=ENV_ID,
        title="Sit-up: sub-goal indices against the medoid reference (Fig. 8 analysis)",
        analyse=_analyse_cli,
    )


if __name__ == "__main__":
    main()
