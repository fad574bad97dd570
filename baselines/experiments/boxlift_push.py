"""Does the box model see that a palm on the box moves it, and only by pushing? (issue 22)

Move-left: the paper's policy "placed its right hand on the box and then moved both hands to
the left"; NPDP can only find that sequence if the model predicts that moving both hands left
moves the box from phase 2 (the right hand on its -y face: the palm pushes) and not from phase 5
(the left hand on the +y face: the palm would have to pull). ``BoxLift-v0`` affords it: the
paper's sequence moves the box 10 cm in 20 of 20 trials (``boxlift_sequencing --paper-policy``).

Two defects of the model stood in the way, measured here:

- *The hand that waits has no action effect.* In the demonstrations the first hand touches the
  box and waits while the other approaches, so in phase 2 (5) the right (left) hand's actions
  are 0 throughout; the per-phase ridge regression (``STARHMM(dynamics_prior="zero")``)
  shrinks their unidentified effect to 0 and the model predicts that move-left moves the
  waiting palm a few mm of the commanded 100. ``dynamics_prior="pooled-actions"`` (the box
  model's, ``baselines.box_model.MODEL_DYNAMICS_PRIOR``) shrinks each phase's action effects
  toward the regression of all samples, which knows what a hand's action does (``"pooled"``
  pools the state coefficients as well; not used, see ``MODEL_DYNAMICS_PRIOR``).
- *A linear model has no one-sided contact.* Fitted on demonstrations in which a palm moves the
  box, its box follows the palm both ways (pulled as well as pushed), and nothing stops a palm
  from passing into the box. ``baselines.library.enforce_contacts`` (on by default in the
  forward model, ``DMPLibrary.constrain_contacts``) holds the phase's contacts: a single palm
  pushes the box but cannot pull it; no palm passes into its side.

For each ``--push`` (``BoxLift-v0(demonstration_push=...)``: the teacher's first hand goes that
far into its face after contact; 0, the committed demonstrations), each prior and the
constraints off and on, this fits the paper's model (contact kernel, kappa = 5, ``boxlift_fig4``'s
fit) on the two demonstrations (seeds and hold as Fig. 4's) and reports, per demonstration: how
far the box slid in its first-contact phase (2 or 5), the model's Viterbi phase accuracy against
``info["phase"]``, and the model's MAP prediction for the move-left task primitive (both palms
10 cm left, ``boxlift_sequencing.task_actions``) from the demonstration's first state of that
phase (the other hand not yet moving), in that phase: the box's and the touching palm's
left-right travel (mm) and the box's rise. No library is learned.

Writes ``results/boxlift_push/``: ``summary.csv``, ``summary.md``, ``meta.json``. Usage:
``python -m baselines.experiments.boxlift_push [--push 0 0.03] [--priors zero pooled
pooled-actions]``.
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
from baselines.box_model import MODEL_DYNAMICS_PRIOR, fit_box_model, match_phases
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


def rows(push: float, prior: str = MODEL_DYNAMICS_PRIOR) -> list[dict[str, Any]]:
    """Per demonstration and constraint setting: the box's slide and the model's move-left."""
    demos = demonstrations(push)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # EM convergence notes, as boxlift_fig4's fit
        model, feats = fit_box_model([d.observations for d in demos], [d.actions for d in demos],
                                     n_phases=5, seed=0, kernel=MODEL_KERNEL,
                                     dynamics_prior=prior)  # fmt: skip
    lib = DMPLibrary(model, feats, demos, KINDS, geometry("box"), seed=0)
    states = [feats.state(d.observations) for d in demos]
    pred = np.concatenate(model.predict(states, [d.actions for d in demos]))
    truth = np.concatenate([phases_of(d.observations)[1:] for d in demos])
    accuracy = match_phases(pred, truth)[1]
    out = []
    for constrained in (False, True):
        lib.constrain_contacts = constrained
        for d, s, kind in zip(demos, states, KINDS, strict=True):
            first, hand = FIRST_PHASE[kind], HAND[kind]
            idx = np.flatnonzero(phases_of(d.observations) == first)
            s0 = s[idx[0]]
            end, _ = rollout_model(model, s0[None], task_actions("move-left", np.zeros(2))[None],
                                   lib.names[first], stochastic=False,
                                   rng=np.random.default_rng(0), derive=lib.derive)  # fmt: skip
            palm_y = 7 + 3 * hand + 1
            out.append({
                "push_m": push, "prior": prior, "constraints": constrained,
                "demonstration": kind, "first_phase": first,
                "box_slide_mm": 1000 * float(s[idx[-1], 1] - s[idx[0], 1]),
                "phase_accuracy": accuracy,
                "model_box_left_mm": 1000 * float(end[0, -1, 1] - s0[1]),
                "model_palm_left_mm": 1000 * float(end[0, -1, palm_y] - s0[palm_y]),
                "model_box_rise_mm": 1000 * float(end[0, -1, 2] - REST_Z),
            })  # fmt: skip
    return out


def summary(df: pd.DataFrame) -> str:
    """Markdown table of :func:`rows`, with the module's question."""
    lines = ["# BoxLift-v0: does the box model see a palm move the box, and only by pushing? "
             "(issue 22)", "", __doc__.split("\n\n")[1].replace("\n", " "), "",
             "| push (m) | dynamics prior | contact constraints | demonstration | box slid in "
             "its phase 2/5 (mm, + left) | model phase accuracy | model: move-left from that "
             "phase, box (mm left) | its palm (mm left) | box rise (mm) |",
             "|---|---|---|---|---|---|---|---|---|"]  # fmt: skip
    for r in df.itertuples():
        lines.append(f"| {r.push_m:.3f} | {r.prior} | {'on' if r.constraints else 'off'} | "
                     f"{r.demonstration} | {r.box_slide_mm:+.1f} | {r.phase_accuracy:.3f} | "
                     f"{r.model_box_left_mm:+.2f} | {r.model_palm_left_mm:+.1f} | "
                     f"{r.model_box_rise_mm:+.2f} |")  # fmt: skip
    lines += ["", "Wanted: from phase 2 (right-first) the box moves most of the palm's 100 mm; "
              "from phase 5 (left-first: the left palm on the +y face) it stays. The box "
              f"experiments use the prior `{MODEL_DYNAMICS_PRIOR}` with the constraints on "
              "and the committed demonstrations (push 0)."]  # fmt: skip
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="results/boxlift_push")
    parser.add_argument("--push", type=float, nargs="+", default=[0.0, 0.03],
                        help="m the first hand pushes into its face (one fit each)")  # fmt: skip
    parser.add_argument("--priors", nargs="+", default=["zero", "pooled", "pooled-actions"],
                        choices=("zero", "pooled", "pooled-actions"),
                        help="STARHMM dynamics priors (one fit each)")  # fmt: skip
    args = parser.parse_args()
    if any(not (np.isfinite(p) and 0.0 <= p <= 0.1) for p in args.push):
        parser.error("--push values must be m in [0, 0.1]")
    t0 = time.perf_counter()
    df = pd.DataFrame([r for p in args.push for q in args.priors for r in rows(p, q)])
    os.makedirs(args.out, exist_ok=True)
    df.to_csv(os.path.join(args.out, "summary.csv"), index=False)
    text = summary(df)
    atomic_write_text(os.path.join(args.out, "summary.md"), text)
    write_meta(args.out, seeds=sorted(DEMO_SEEDS.values()), wall_time_s=time.perf_counter() - t0,
               extra=vars(args))  # fmt: skip
    print(text)


if __name__ == "__main__":
    main()
