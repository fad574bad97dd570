"""How often the box model's phase estimate reads the phase an executed primitive ended in.

Issue 22, item 3: the sequencing policy (``boxlift_sequencing``) acts on the model's phase
estimate after each primitive. This measures candidate estimates against the env's own phase
(``info["phase"]``, the paper's five contact phases) on executions of the learned libraries
(``boxlift_fig4``'s REPS runs, ``--variant``): for each run, ``--poses`` box poses (alternately
left and right of centre, as the sequencing trials) and both demonstrated chains (1->2->3->4,
1->5->3->4), a chain stopping where the episode ends.

The paper's estimate (Section IV-C: "computed using the model's phase transition distribution
p(rho_t | s_t, rho_{t-1}) and the trajectory from the previous motor primitive"):
``transitions`` (``STARHMM.track`` over the primitive's trajectory from the estimate before
it; the sequencing's estimate). ``transitions, paper termination``: the same with the model
refitted so that its termination weighs the paper's transition features only (finger PCA and
distances, no contacts; ``fit_box_model(termination="paper")``).

The forward filter (``STARHMM.filter``, which weighs the state-transition densities as well,
what the sequencing used before it took the paper's): ``fitted``, and the same model with a
*sensing floor* added to every phase's Sigma (inference only, the fit is unchanged): the fitted
Sigma is the demonstrations' within-phase spread, about 5 um on the resting box's position and
1-3e-3 on the binary contact flags, so one flag that differs from a phase's demonstrated
pattern costs ~1e5 nats and the estimate goes to whichever phase's dynamics miss least.
Floors (variance added, state units squared): ``positions``: 1e-6 (1 mm) on the box pose, palm
positions and the distance columns; ``flags``: 0.1 on the 13 contact flags (a flip then costs
~5 nats, a sensor wrong one time in a hundred); ``both``.

Writes ``results/boxlift_filter/``: ``estimates.csv`` (one row per executed primitive and
candidate), ``summary.md``, ``meta.json``. Usage: ``python -m
baselines.experiments.boxlift_filter [--quiet]``.
"""

from __future__ import annotations

import argparse
import copy
import functools
import os
import time
import warnings
from typing import Any

import gymnasium as gym
import numpy as np
import pandas as pd

import lfd_gym  # noqa: F401 - registers the ids
from baselines.box_model import CONTACT_COLUMNS, fit_box_model
from baselines.experiments.boxlift_fig4 import (
    KINDS,
    MODEL_KERNEL,
    REPS_RUNS,
    _fit,
    geometry,
    library,
)
from baselines.experiments.boxlift_sequencing import ENV_ID, _start
from baselines.library import VARIANTS, DMPLibrary
from baselines.results import atomic_write_text, write_meta
from lfd_gym.progress import progress

CHAINS = (((1, 2), (2, 3), (3, 4)), ((1, 5), (5, 3), (3, 4)))
SEED = 500
#: State columns in metres (box pose, palms, fingertip and table distances) and their floor.
METRIC_COLUMNS = (*range(0, 13), *range(34, 45))
POSITION_FLOOR = 1e-6
FLAG_FLOOR = 0.1
#: The estimates scored: the filter with each floor, and the paper's estimate (``transitions``).
CANDIDATES = (
    "fitted",
    "positions",
    "flags",
    "both",
    "transitions",
    "transitions, paper termination",
)


def floors(d_s: int = 45) -> dict[str, np.ndarray]:
    """The candidates' variance floors, one ``(d_s,)`` array each (the module docstring)."""
    pos, flags = np.zeros(d_s), np.zeros(d_s)
    pos[list(METRIC_COLUMNS)] = POSITION_FLOOR
    flags[list(CONTACT_COLUMNS)] = FLAG_FLOOR
    return {"fitted": np.zeros(d_s), "positions": pos, "flags": flags, "both": pos + flags}


def with_floor(model: Any, var: np.ndarray) -> Any:
    """A copy of the fitted STARHMM ``model`` whose covariances are ``Sigma + diag(var)``."""
    var = np.asarray(var, dtype=np.float64)
    if var.shape != (model.d_s_,) or (var < 0).any() or not np.isfinite(var).all():
        raise ValueError(f"var must be finite, >= 0, of shape ({model.d_s_},), got {var.shape}")
    out = copy.deepcopy(model)
    out.Sigma_ = out.Sigma_ + np.diag(var)[None]
    out._refresh()
    return out


@functools.lru_cache(maxsize=1)
def paper_termination() -> DMPLibrary:
    """The box model refitted with the termination in the paper's form (``fit_box_model(
    termination="paper")``: no contacts among its features) and its phase names; only its
    estimate is scored (the executions are the committed libraries')."""
    model0, _, demos = _fit(0, MODEL_KERNEL)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # EM convergence notes, as boxlift_fig4's fit
        model, feats = fit_box_model([d.observations for d in demos], [d.actions for d in demos],
                                     n_phases=model0.n_phases_, seed=0, kernel=MODEL_KERNEL,
                                     termination="paper")  # fmt: skip
    return DMPLibrary(model, feats, demos, KINDS, geometry("box"), seed=0)


def estimates(variant: str, runs: int, poses: int, quiet: bool) -> pd.DataFrame:
    """One row per executed primitive and candidate: the env's phase and the estimate's."""
    rows = []
    jobs = [(r, i, c) for r in range(runs) for i in range(poses) for c in range(len(CHAINS))]
    libs: dict[int, Any] = {}
    for run, i, c in progress(jobs, desc="chains", unit="chain", quiet=quiet):
        if run not in libs:
            lib = library(variant, "results/boxlift_fig4", 20, False, True, run=run)
            # candidate -> (model, library naming its phases and mapping observations)
            models = {k: (with_floor(lib.model, v), lib) for k, v in floors().items()}
            models["transitions"] = (lib.model, lib)
            models["transitions, paper termination"] = (paper_termination().model,
                                                        paper_termination())  # fmt: skip
            libs = {run: (lib, models)}
        lib, models = libs[run]
        seed = SEED + 10 * run + i
        env = gym.make(ENV_ID, task="lift")
        obs, info = env.reset(seed=seed, options=_start(i % 2 == 0, np.random.default_rng(seed)))
        prev = {k: np.eye(m.n_phases_)[named.names[1]] for k, (m, named) in models.items()}
        for t in CHAINS[c]:
            acts = lib.plan(t, *lib.state_of(obs))
            traj, done = [obs], False
            for a in acts:
                obs, _, term, trunc, info = env.step(a.astype(np.float32))
                traj.append(obs)
                if term or trunc:
                    done = True
                    break
            for name, (m, named) in models.items():
                states = named.features.state(np.array(traj))
                if name.startswith("transitions"):
                    post = prev[name] = m.track(states[1:], prev[name])[-1]
                else:
                    post = m.filter(states, np.asarray(acts[: len(traj) - 1]))[-1]
                label = {v: k for k, v in named.names.items()}
                rows.append({"variant": variant, "reps_run": run, "seed": seed,
                             "chain": "-".join(str(p) for p in (1, *[s[1] for s in CHAINS[c]])),
                             "primitive": f"{t[0]}->{t[1]}", "candidate": name,
                             "env_phase": int(info["phase"]),
                             "filter_phase": label[int(np.argmax(post))]})  # fmt: skip
            if done:
                break
        env.close()
    return pd.DataFrame(rows)


def summary(df: pd.DataFrame) -> str:
    """Markdown: per candidate the estimates that match the env's phase, and the confusions."""
    lines = ["# BoxLift-v0: the model's phase estimate after each primitive (issue 22)",
             "", *(p.replace("\n", " ") + "\n" for p in __doc__.split("\n\n")[1:4]),
             "| candidate | right | of | (env phase -> read as): count |",
             "|---|---|---|---|"]  # fmt: skip
    for name in CANDIDATES:
        d = df[df.candidate == name]
        wrong = d[d.env_phase != d.filter_phase]
        conf = wrong.groupby(["env_phase", "filter_phase"]).size().sort_values(ascending=False)
        text = ", ".join(f"{a}->{b}: {n}" for (a, b), n in conf.items()) or "none"
        lines.append(f"| {name} | {len(d) - len(wrong)} | {len(d)} | {text} |")
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="results/boxlift_filter")
    parser.add_argument("--variant", default="stochastic", choices=[v for v in VARIANTS])
    parser.add_argument("--reps-runs", type=int, default=REPS_RUNS)
    parser.add_argument("--poses", type=int, default=4)
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    args = parser.parse_args()
    for name in ("reps_runs", "poses"):
        if getattr(args, name) < 1:
            parser.error(f"--{name.replace('_', '-')} must be a positive int")
    t0 = time.perf_counter()
    df = estimates(args.variant, args.reps_runs, args.poses, args.quiet)
    os.makedirs(args.out, exist_ok=True)
    df.to_csv(os.path.join(args.out, "estimates.csv"), index=False)
    text = summary(df)
    atomic_write_text(os.path.join(args.out, "summary.md"), text)
    seeds = sorted({int(s) for s in df.seed})
    write_meta(args.out, seeds=seeds, wall_time_s=time.perf_counter() - t0, extra=vars(args))
    print(text)


if __name__ == "__main__":
    main()
