"""Does the box model see that a palm on the box moves it? Demonstrations that push, or not.

Issue 22, move-left: NPDP's policy never puts a hand on the box before the move-left
primitive, because the STARHMM fitted on the two demonstrations predicts that moving the palms
moves nothing in any phase (``boxlift_sequencing --paper-policy``: +0.00 mm of box motion where
the env moves it 43 mm). In the committed demonstrations the first hand only touches the box
and waits, so no sample shows a palm moving the box; the paper's robot did push it (its REPS
primitives "pushed the box a few centimeters"; its lift policy "tended to push the box towards
the center of the table").

This fits the paper's model (contact kernel, kappa = 5, ``boxlift_fig4``'s fit) on the two
demonstrations (``boxlift_phases.demonstrations``: seeds and hold as Fig. 4's) recorded with
each ``--push`` (``BoxLift-v0(demonstration_push=...)``: the teacher's first hand goes that far
into its face after contact, toward the other hand) and reports, per demonstration: how far the
box slid in its first-contact phase (2 or 5), the model's Viterbi phase accuracy against
``info["phase"]``, and the model's MAP prediction for the move-left task primitive (both palms
10 cm left, ``boxlift_sequencing.task_actions``) from the demonstration's last state of that
phase, in that phase: the box's and the touching palm's left-right travel (mm) and the box's
rise. Only the model is refitted: no library is learned and no result of Fig. 4, Fig. 5 or the
sequencing changes.

Writes ``results/boxlift_push/``: ``summary.csv``, ``summary.md``, ``meta.json``. Usage:
``python -m baselines.experiments.boxlift_push [--push 0 0.03]``.
"""

from __future__ import annotations

import argparse
import os
import time
import warnings
from typing import Any

import numpy as np
import pandas as pd

import lfd_gym  # noqa: F401 - registers the ids
from baselines.box_model import fit_box_model, match_phases
from baselines.experiments.boxlift_fig4 import KINDS, MODEL_KERNEL, geometry
from baselines.experiments.boxlift_phases import DEMO_SEEDS, ENV_ID
from baselines.experiments.boxlift_sequencing import REST_Z, task_actions
from baselines.library import DMPLibrary, rollout_model
from baselines.results import atomic_write_text, write_meta
from lfd_gym.demos import collect
from lfd_gym.envs.box_lift import phases_of

HOLD_TIME = 3.0  # s, as boxlift_fig4's demonstrations
FIRST_PHASE = {"right-first": 2, "left-first": 5}
HAND = {"right-first": 0, "left-first": 1}


def demonstrations(push: float) -> list[Any]:
    """The two demonstrations (right-first, left-first) of Fig. 4's seeds with ``push``."""
    return [collect(ENV_ID, 1, DEMO_SEEDS[kind], supported=True, demonstration=kind,
                    hold_time=HOLD_TIME, demonstration_push=push)[0]
            for kind in KINDS]  # fmt: skip


def rows(push: float) -> list[dict[str, Any]]:
    """One row per demonstration: the box's slide and the refitted model's move-left."""
    demos = demonstrations(push)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # EM convergence notes, as boxlift_fig4's fit
        model, feats = fit_box_model([d.observations for d in demos], [d.actions for d in demos],
                                     n_phases=5, seed=0, kernel=MODEL_KERNEL)  # fmt: skip
    lib = DMPLibrary(model, feats, demos, KINDS, geometry("box"), seed=0)
    states = [feats.state(d.observations) for d in demos]
    pred = np.concatenate(model.predict(states, [d.actions for d in demos]))
    truth = np.concatenate([phases_of(d.observations)[1:] for d in demos])
    accuracy = match_phases(pred, truth)[1]
    out = []
    for d, s, kind in zip(demos, states, KINDS, strict=True):
        first, hand = FIRST_PHASE[kind], HAND[kind]
        idx = np.flatnonzero(phases_of(d.observations) == first)
        s0 = s[idx[-1]]
        end, _ = rollout_model(model, s0[None], task_actions("move-left", np.zeros(2))[None],
                               lib.names[first], stochastic=False, rng=np.random.default_rng(0),
                               derive=lib.derive)  # fmt: skip
        palm_y = 7 + 3 * hand + 1
        out.append({
            "push_m": push, "demonstration": kind, "first_phase": first,
            "box_slide_mm": 1000 * float(s[idx[-1], 1] - s[idx[0], 1]),
            "phase_accuracy": accuracy,
            "model_box_left_mm": 1000 * float(end[0, -1, 1] - s0[1]),
            "model_palm_left_mm": 1000 * float(end[0, -1, palm_y] - s0[palm_y]),
            "model_box_rise_mm": 1000 * float(end[0, -1, 2] - REST_Z),
        })  # fmt: skip
    return out


def summary(df: pd.DataFrame) -> str:
    """Markdown table of :func:`rows`, with the module's question."""
    lines = ["# BoxLift-v0: does the box model see a palm move the box? (issue 22)", "",
             __doc__.split("\n\n")[2].replace("\n", " "), "",
             "| push (m) | demonstration | box slid in its phase 2/5 (mm, + left) | model phase "
             "accuracy | model: move-left from that phase, box (mm left) | palm (mm left) | box "
             "rise (mm) |", "|---|---|---|---|---|---|---|"]  # fmt: skip
    for r in df.itertuples():
        lines.append(f"| {r.push_m:.3f} | {r.demonstration} | {r.box_slide_mm:+.1f} | "
                     f"{r.phase_accuracy:.3f} | {r.model_box_left_mm:+.2f} | "
                     f"{r.model_palm_left_mm:+.1f} | {r.model_box_rise_mm:+.2f} |")  # fmt: skip
    lines += ["", "The env moves the box 10 cm left in 17 of 20 trials of the paper's sequence "
              "(1->2, then move-left; `results/boxlift_sequencing/paper_policy`)."]  # fmt: skip
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="results/boxlift_push")
    parser.add_argument("--push", type=float, nargs="+", default=[0.0, 0.03],
                        help="m the first hand pushes into its face (one fit each)")  # fmt: skip
    args = parser.parse_args()
    if any(not (np.isfinite(p) and 0.0 <= p <= 0.1) for p in args.push):
        parser.error("--push values must be m in [0, 0.1]")
    t0 = time.perf_counter()
    df = pd.DataFrame([r for p in args.push for r in rows(p)])
    os.makedirs(args.out, exist_ok=True)
    df.to_csv(os.path.join(args.out, "summary.csv"), index=False)
    text = summary(df)
    atomic_write_text(os.path.join(args.out, "summary.md"), text)
    write_meta(args.out, seeds=sorted(DEMO_SEEDS.values()), wall_time_s=time.perf_counter() - t0,
               extra=vars(args))  # fmt: skip
    print(text)


if __name__ == "__main__":
    main()
