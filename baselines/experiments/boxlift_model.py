"""The box model as a forward model: its open-loop error on the demonstrated primitives, per ridge.

Paper: *Towards Learning Hierarchical Skills for Multi-Phase Manipulation Tasks*, Section II-C:
"For the state transition distribution, the matrices A and B are computed using weighted linear
regression [...] Regularization can be added to both linear regression and logistic regression
to incorporate prior knowledge and avoid overfitting"; Section III-B uses the learned model as
the forward model in which REPS scores every DMP ("Parameters are sampled from the distribution
and evaluated for each starting state using the learned multi-phase model").

Issue 22's cause, measured here: with the ridge the STARHMM's generic default gives
(``reg_dynamics = 1e-3``), the box model's state transitions in the phase "both hands on the box"
(the paper's 3) have a spectral radius of 1.62, and the demonstrated 3->4 primitive's own
actions, rolled out open-loop in the model from its own first state, end hundreds of standard
deviations away from the demonstration (the box kilometres up, the finger PCA at 10^4) within
its 23 steps. REPS scored every 3->4 candidate on such rollouts: the return fell with the
closure because more closure drives the diverging finger state faster, so REPS opened the
fingers (the stochastic library's 3->4 closure goal went from 0.18 to 0 and -0.15), and every
Fig. 5 trial failed at 3->4. The four approach primitives are reproduced well at every ridge.

The ridge is chosen by how the model is used: for each value of a grid, fit the model (kappa =
5, contact kernel, the paper's two demonstrations) and measure
:meth:`baselines.library.DMPLibrary.rollout_error` (per demonstrated segment, the RMS over its
steps and the non-contact state columns of the open-loop error, in units of each column's
spread); the value with the smallest RMS over the segments is
``baselines.box_model.MODEL_REG_DYNAMICS``. The same value serves every primitive, variant,
sequence and object. The phases the model finds do not change with it (frame accuracy in the
table). The model is fitted as the box experiments fit it, with the action effects pooled over
the phases (``baselines.box_model.MODEL_DYNAMICS_PRIOR``, issue 22's seventh defect); under the
zero prior (before it) the choice was 3 as well, at an RMS of 0.846 over the segments (3->4
1.46).

Writes ``--out`` (default ``results/boxlift_model/``): ``ridge.csv`` (per ridge and segment),
``ridge.md`` (the table and the choice) and ``meta.json``.

Usage: ``python -m baselines.experiments.boxlift_model [--grid 0.001 0.01 ...]``.
"""

from __future__ import annotations

import argparse
import os
import time
import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd

from baselines.box_model import MODEL_REG_DYNAMICS, fit_box_model, match_phases
from baselines.experiments.boxlift_fig4 import KINDS, geometry
from baselines.experiments.boxlift_phases import demonstrations, phases_of
from baselines.library import DMPLibrary
from baselines.results import atomic_write_text, write_meta

__all__ = ["GRID", "ridge_table", "select_ridge"]

#: Ridges tried (``STARHMM(reg_dynamics=...)``: on standardised regressors).
GRID: tuple[float, ...] = (1e-3, 1e-2, 0.1, 0.3, 1.0, 3.0, 10.0)


def ridge_table(grid: Sequence[float] = GRID, seed: int = 0) -> pd.DataFrame:
    """Per ridge and demonstrated segment: the open-loop error (see the module docstring), the
    largest spectral radius of a phase's state-transition matrix, and the frame accuracy of the
    model's phases against the env's."""
    d = demonstrations(1, hold_time=3.0)
    demos = d["right-first"] + d["left-first"]
    obs = [x.observations for x in demos]
    acts = [x.actions for x in demos]
    truth = np.concatenate([phases_of(o)[1:] for o in obs])
    rows: list[dict[str, Any]] = []
    for reg in grid:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # EM convergence notes (boxlift_phases records them)
            model, feats = fit_box_model(obs, acts, n_phases=5, seed=seed, reg_dynamics=reg)
        n = model.delta_.shape[0]
        radius = max(
            float(np.abs(np.linalg.eigvals(np.diag(model.delta_) + model.W_[k][:, :n])).max())
            for k in range(model.n_phases_)
        )
        pred = np.concatenate(model.predict([feats.state(o) for o in obs], acts))
        accuracy = match_phases(pred, truth)[1]
        lib = DMPLibrary(model, feats, demos, KINDS, geometry("box"), seed=seed)
        for t, errors in lib.rollout_error().items():
            for k, err in enumerate(errors):
                rows.append({"reg_dynamics": reg, "transition": f"{t[0]}->{t[1]}", "segment": k,
                             "rmse_sd": err, "spectral_radius": radius,
                             "frame_accuracy": accuracy})  # fmt: skip
    return pd.DataFrame(rows)


def select_ridge(table: pd.DataFrame) -> float:
    """The ridge whose RMS of the segments' errors is smallest."""
    rms = table.groupby("reg_dynamics").rmse_sd.apply(lambda e: float(np.sqrt(np.mean(e**2))))
    return float(rms.idxmin())


def _markdown(table: pd.DataFrame, chosen: float) -> str:
    wide = table.pivot_table(index="reg_dynamics", columns="transition", values="rmse_sd",
                             aggfunc=lambda e: float(np.sqrt(np.mean(np.square(e)))))  # fmt: skip
    per = table.groupby("reg_dynamics")
    lines = [
        "# BoxLift-v0: the box model as a forward model, per ridge (issue 22)",
        "",
        "Open-loop error of the model on the demonstrated primitives (each segment's own actions "
        "rolled out from its first state, MAP states, the phase held: how REPS's `map` variant "
        "uses the model): RMS over the segment's steps and the non-contact state columns, in "
        "units of each column's spread over the demonstrations (1 = the whole spread). kappa = "
        "5, contact kernel, the paper's two demonstrations.",
        "",
        "| reg_dynamics | " + " | ".join(wide.columns) + " | all segments (RMS) | largest "
        "spectral radius | frame accuracy |",
        "|---" * (len(wide.columns) + 4) + "|",
    ]
    for reg, r in wide.iterrows():
        g = per.get_group(reg)
        rms = float(np.sqrt(np.mean(g.rmse_sd**2)))
        mark = " **(chosen)**" if reg == chosen else ""
        lines.append(
            f"| {reg:g}{mark} | " + " | ".join(f"{v:.3g}" for v in r) + f" | {rms:.3g} | "
            f"{g.spectral_radius.iloc[0]:.3f} | {100 * g.frame_accuracy.iloc[0]:.1f} % |"
        )
    lines += ["", f"Chosen: reg_dynamics = {chosen:g} (the smallest RMS over the segments); "
              f"baselines.box_model.MODEL_REG_DYNAMICS = {MODEL_REG_DYNAMICS:g}.", ""]  # fmt: skip
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="results/boxlift_model")
    parser.add_argument("--grid", type=float, nargs="+", default=list(GRID))
    args = parser.parse_args()
    t0 = time.perf_counter()
    table = ridge_table(args.grid)
    chosen = select_ridge(table)
    os.makedirs(args.out, exist_ok=True)
    atomic_write_text(os.path.join(args.out, "ridge.csv"), table.to_csv(index=False))
    text = _markdown(table, chosen)
    atomic_write_text(os.path.join(args.out, "ridge.md"), text)
    write_meta(args.out, seeds=[0], wall_time_s=time.perf_counter() - t0,
               extra={"grid": list(args.grid), "chosen": chosen,
                      "model_reg_dynamics": MODEL_REG_DYNAMICS})  # fmt: skip
    print(text)


if __name__ == "__main__":
    main()
