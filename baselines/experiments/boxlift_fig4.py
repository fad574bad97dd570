"""Fig. 4 of the bimanual paper: the three DMP libraries executed in ``BoxLift-v0``.

Paper: *Towards Learning Hierarchical Skills for Multi-Phase Manipulation Tasks*, Section IV-B:
"The robot executed the motor primitives according to the phase transition sequences observed
in the demonstrations, i.e. 1->2->3->4 and 1->5->3->4. Each sequence of motor primitives was
executed 25 times using each of the three approaches [imitation only, REPS on the model, REPS
on the MAP model] [...] the box was placed at a random position and orientation on the table in
a 50 cm x 50 cm region [...] A transition to phases 2 or 5 was considered successful if the
robot's right or left hand made contact with the object. A transition to phase 3 [...] if the
hands were touching opposite sides of the box, and the box was in contact with the table. A
transition to phase 4 [...] if the robot succeeded in lifting the box from the table with both
hands for more than 15 seconds." Result: "Both reinforcement learning approaches succeeded in
lifting the box in more than 90% of the trials. Using imitation learning [...] only 38%."

Here: the STARHMM (kappa = 5, ``baselines.box_model``) and the libraries
(``baselines.library.DMPLibrary``) come from the paper's two demonstrations (one right-first,
one left-first, ``boxlift_phases.demonstrations``); REPS learns on the model from
``--starts`` reset states (box poses drawn by the env). Each execution resets ``BoxLift-v0``
(``hold_time`` 15 s) with a random box pose (the env's 50 x 50 cm region, yaw +-20 deg), runs
the sequence's DMPs (each from the state the previous one left), and after the 3->4 DMP holds
the targets until the env reports success (phase 4 for 15 s) or the time limit. A transition
succeeds if the env's phase at the DMP's end is its goal phase (3->4: the 15-s lift); a
sequence stops at its first failed transition. Rates per transition are of the attempts, with
95 % Wilson intervals. The same protocol, constants and seeds serve every variant. Where the
paper learns each library once, a learned variant here is learned ``--reps-runs`` times (REPS
seeds 0..N-1, the same settings; ``REPS_RUNS``) and its executions cycle through the runs
(execution i runs library i mod N), so a rate is over learning runs as well as box poses.

Writes into ``--out`` (default ``results/boxlift_fig4/``): ``library_<variant>_reps<k>.npz``
(learned once, reused unless ``--relearn``; ``boxlift_fig5`` and ``boxlift_sequencing`` read
them),
``executions_<variant>_<sequence>.csv``, ``summary.md`` (the table beside the paper's, from
every ``executions_*.csv`` there; a file is extended, not rewritten, by a later run with the same
seeds, so a run cut short resumes), ``fig4.png`` and ``meta.json``.

Usage: ``python -m baselines.experiments.boxlift_fig4 [--variants imitation map stochastic]
[--executions 25] [--kernel contact] [--quiet]``; ``--frames stochastic 1-5-3-4`` renders one
execution (``MUJOCO_GL=egl``) into ``frames_stochastic_1-5-3-4/`` (a frame at the start and at
the end of each primitive, ``meta.json`` with the execution's row).
"""

from __future__ import annotations

import argparse
import functools
import hashlib
import itertools
import math
import os
import time
import warnings
from typing import Any

import gymnasium as gym
import numpy as np
import pandas as pd

import lfd_gym  # noqa: F401 - registers the ids
from baselines.box_model import MODEL_REG_DYNAMICS, fit_box_model
from baselines.dmp import dmp_imitate, dmp_rollout
from baselines.experiments.boxlift_phases import demonstrations
from baselines.library import (
    CONTROL_DT,
    GOAL_EPISODES,
    GOAL_UPDATES,
    N_BASIS,
    TIP_COLUMNS,
    TRANSITIONS,
    VARIANTS,
    WEIGHT_EPISODES,
    WEIGHT_UPDATES,
    DMPLibrary,
    palm_gap,
    rollout_model,
)
from baselines.results import atomic_write_text, write_meta
from lfd_gym.envs.box_lift import OBJECTS, TABLE_HEIGHT
from lfd_gym.progress import progress, progress_bar

ENV_ID = "lfd_gym/BoxLift-v0"
SEQUENCES: dict[str, tuple[int, ...]] = {"1-2-3-4": (1, 2, 3, 4), "1-5-3-4": (1, 5, 3, 4)}
KINDS = ["right-first", "left-first"]
#: The paper's Fig. 4 (Section IV-B text): share of executions that lifted the box.
PAPER_LIFTS = {"imitation": "38 %", "stochastic": "> 90 %", "map": "> 90 %"}
LABELS = {"imitation": "imitation only", "stochastic": "REPS, stochastic model",
          "map": "REPS, MAP model"}  # fmt: skip
#: Learning runs (REPS seeds 0..REPS_RUNS-1) of each learned library: one run is a sample of
#: one (issue 22: the stochastic library's 3->4, relearned with two other seeds and the same
#: settings, lifted 10/10 and 10/10 on 1-2-3-4 where seed 0's lifted 4/10), so Fig. 4's 25
#: executions of a learned variant are 5 of each of 5 runs.
REPS_RUNS = 5
START_SEED = 100  # reset seeds of the learning start states: START_SEED + i
EXECUTION_SEED = 10_000  # reset seeds of the executions: EXECUTION_SEED + i


#: The run that learns the libraries and makes (or resumes) every execution in ``--out``.
EXECUTIONS_COMMAND = "python -m baselines.experiments.boxlift_fig4 --quiet"
#: The run that writes ``model_returns.csv`` (:func:`model_returns`).
MODEL_RETURNS_COMMAND = "python -m baselines.experiments.boxlift_fig4 --model-returns --quiet"
MODEL_RETURN_SEED = 7  # the model's draws in model_returns, the same for every library


def read_executions(path: str, variant: str | None = None) -> list[dict[str, Any]]:
    """The rows of a trials CSV (``executions_*.csv``, Fig. 5's or the sequencing's
    ``trials.csv``; none if it is not there). A file from before several REPS runs were learned
    holds run 0's rows (the one library there was), or imitation's (-1); ``variant`` names the
    file's library where its rows do not (no ``variant`` column)."""
    if not os.path.exists(path):
        return []
    df = pd.read_csv(path)
    if "reps_run" not in df:
        imitation = df.variant == "imitation" if variant is None else variant == "imitation"
        df.insert(min(2, df.shape[1]), "reps_run", np.where(imitation, -1, 0))
    return df.to_dict("records")


def execution_plan(variant: str, seeds: list[int], runs: int) -> dict[int, int]:
    """Seed -> the REPS run whose library makes that trial (:func:`run_of` of its index)."""
    return {s: run_of(variant, i, runs) for i, s in enumerate(seeds)}


def planned(rows: list[dict[str, Any]], plan: dict[int, int], only: bool = False,
            digests: dict[int, str] | None = None) -> list[dict[str, Any]]:  # fmt: skip
    """The ``rows`` whose REPS run is the one ``plan`` gives their seed: a resumed run keeps
    them and reruns the rest. Rows of seeds the plan lacks (a longer run's) are kept, so
    nothing is lost, unless ``only`` (a summary of the plan's trials). ``digests`` (REPS run ->
    :func:`library_digest`): a resume keeps only the rows made by the library that is there now
    (a row of another library, or of a file from before the rows named theirs, is rerun)."""
    return [r for r in rows
            if plan.get(r["seed"], -2 if only else r["reps_run"]) == r["reps_run"]
            and (digests is None or r["reps_run"] not in digests
                 or r.get("library") == digests[r["reps_run"]])]  # fmt: skip


def library_digest(out: str, variant: str, run: int, kernel: str | None = None) -> str:
    """What names the library that made a row: ``sha256:`` and the first 16 hex digits of the
    REPS run's library file in ``out`` (:func:`library_path`), or for imitation
    ``imitation:sha256:...`` of its primitives (goals, weights, lengths; the imitation library
    is rebuilt from the demonstrations, so a change of them changes it: issue 22)."""
    if variant == "imitation":
        h = hashlib.sha256()
        prims = base_library(kernel=kernel or MODEL_KERNEL).primitives
        for t in sorted(prims):
            h.update(np.ascontiguousarray(prims[t].goal, dtype=np.float64).tobytes())
            h.update(np.ascontiguousarray(prims[t].weights, dtype=np.float64).tobytes())
            h.update(str(prims[t].n_steps).encode())
        return "imitation:sha256:" + h.hexdigest()[:16]
    with open(library_path(out, variant, run), "rb") as f:
        return "sha256:" + hashlib.sha256(f.read()).hexdigest()[:16]


def wilson(k: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """95 % Wilson score interval of ``k`` successes in ``n`` trials (``(nan, nan)`` if n = 0)."""
    if n == 0:
        return math.nan, math.nan
    p = k / n
    den = 1 + z * z / n
    mid = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return max(0.0, mid - half), min(1.0, mid + half)


def geometry(name: str = "box") -> dict[str, float]:
    """The object's half width, world grasp height (what the task frames need) and the half
    extents of its sides (what ``library.palm_gap`` bounds the faces by)."""
    o = OBJECTS[name]
    out = {"half_width": o.half_width, "grasp_z": TABLE_HEIGHT + o.grasp_height,
           "round": o.shape != "box", "half_height": o.half_height}  # fmt: skip
    if o.shape == "box":
        out["half_length"] = o.size[0]
    return out


#: Similarity of the model's initial clustering by default (see :func:`base_library`): the
#: paper's contact distribution kernel; ``"rbf"`` is the named variant this package used first.
MODEL_KERNEL = "contact"
KERNEL_LABELS = {
    "contact": "contact distribution kernel (the paper's; its criterion picks kappa = 5)",
    "rbf": "RBF kernel on the contact features (this package's first reading)",
}


def base_library(seed: int = 0, object_name: str = "box", kernel: str = MODEL_KERNEL) -> DMPLibrary:
    """Model and imitation library from the paper's two demonstrations (kappa = 5).

    ``kernel`` is the similarity of the model's initial clustering (``fit_box_model``):
    ``MODEL_KERNEL`` = ``"contact"``, the paper's contact distribution kernel (its criterion
    picks kappa = 5; ``results/boxlift_phases``), makes Fig. 4, Fig. 5 and the sequencing
    results; ``"rbf"`` (this package's first reading) is the named variant ``--kernel rbf``
    (its results are not rerun since issue 22).
    """
    model, feats, demos = _fit(seed, kernel)
    return DMPLibrary(model, feats, demos, KINDS, geometry(object_name), seed=seed).imitate()


@functools.lru_cache(maxsize=4)
def _fit(seed: int, kernel: str) -> tuple[Any, Any, list]:
    """The model fitted on the two demonstrations (fitted once a process: the libraries of
    every REPS run share it and only read it)."""
    d = demonstrations(1, hold_time=3.0)
    demos = d["right-first"] + d["left-first"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # EM convergence notes; recorded by boxlift_phases
        model, feats = fit_box_model([x.observations for x in demos],
                                     [x.actions for x in demos], n_phases=5, seed=seed,
                                     kernel=kernel)  # fmt: skip
    return model, feats, demos


def start_states(lib: DMPLibrary, n: int) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """``n`` reset states of ``BoxLift-v0`` (random box poses), the REPS start states."""
    env = gym.make(ENV_ID)
    out = [lib.state_of(env.reset(seed=START_SEED + i)[0]) for i in range(n)]
    env.close()
    return out


def library_path(out: str, variant: str, run: int) -> str:
    """Where REPS run ``run`` of ``variant``'s library is kept."""
    return os.path.join(out, f"library_{variant}_reps{run}.npz")


def library(
    variant: str,
    out: str,
    n_starts: int,
    relearn: bool,
    quiet: bool,
    kernel: str = MODEL_KERNEL,
    run: int = 0,
    explore: str = "state",
) -> DMPLibrary:
    """The ``variant``'s library: imitation, or REPS run ``run`` (REPS's seed) on the model
    (cached in ``out``, :func:`library_path`; ``explore``: ``DMPLibrary.learn``'s)."""
    lib = base_library(kernel=kernel)
    if variant == "imitation":
        return lib
    path = library_path(out, variant, run)
    if os.path.exists(path) and not relearn:
        return lib.load_primitives(path)
    total = 5 * (GOAL_UPDATES + WEIGHT_UPDATES)
    bar = progress_bar(total=total, desc=f"REPS ({variant}, run {run})", unit="update",
                       quiet=quiet)  # fmt: skip
    partial = path.replace(".npz", ".partial.npz")
    lib.learn(variant, start_states(lib, n_starts), on_update=lambda: bar.update(),
              checkpoint=partial, seed=run, explore=explore)  # fmt: skip
    bar.close()
    lib.save(path)
    os.unlink(partial)
    return lib


def run_of(variant: str, execution: int, runs: int) -> int:
    """The REPS run whose library makes execution ``execution`` (0-based) of ``variant``:
    the executions cycle through the ``runs`` runs (-1 for imitation, which has no REPS)."""
    return -1 if variant == "imitation" else execution % runs


def model_returns(out: str, runs: int, n_starts: int, kernel: str = MODEL_KERNEL) -> pd.DataFrame:
    """The model's return of every library's DMPs (``DMPLibrary.model_score`` on the stochastic
    model, 100 episodes from the ``n_starts`` learning start states, each DMP from where the
    library's previous ones end; the same draws for every library), one row per library and
    REPS run, written to ``out/model_returns.csv``: what REPS maximised, beside what the
    executions measured."""
    rows = []
    starts = start_states(base_library(kernel=kernel), n_starts)
    for variant in VARIANTS:
        for run in [-1] if variant == "imitation" else range(runs):
            lib = library(variant, out, n_starts, False, True, kernel, max(run, 0))
            lib.rng = np.random.default_rng(MODEL_RETURN_SEED)
            score = lib.model_score("stochastic", starts, n_episodes=100)
            closure = lib.primitives[(3, 4)].goal[8:10]  # the closures' goals (right, left)
            rows.append({"variant": variant, "reps_run": run,
                         **{f"{a}->{b}": round(v, 3) for (a, b), v in score.items()},
                         "3->4 closure goal right": round(float(closure[0]), 3),
                         "3->4 closure goal left": round(float(closure[1]), 3)})  # fmt: skip
    df = pd.DataFrame(rows)
    atomic_write_text(os.path.join(out, "model_returns.csv"), df.to_csv(index=False))
    return df


def _model_return_lines(out: str, df: pd.DataFrame) -> list[str]:
    """The table of ``model_returns.csv`` (if there) with each library's lifts."""
    path = os.path.join(out, "model_returns.csv")
    if not os.path.exists(path):
        return []
    mr = pd.read_csv(path)
    cols = [c for c in mr.columns if "->" in c]
    lines = ["", "Model return per DMP (stochastic model, the learning start states, each DMP "
             "from where the library's previous ones end; what REPS maximises), the 3->4 "
             "DMP's finger-closure goals (the demonstrations close to 0.18; the command is "
             "clipped to [0, 1]) and the library's lifts in the env "
             f"({MODEL_RETURNS_COMMAND}):", "",
             "| library | REPS run | " + " | ".join(cols) + " | lifts |",
             "|---|---|" + "---|" * len(cols) + "---|"]  # fmt: skip
    for _, r in mr.iterrows():
        g = df[(df.variant == r.variant) & (df.reps_run == r.reps_run)]
        lifts = f"{int(g.lifted.sum())}/{len(g)}" if len(g) else "-"
        run = "-" if r.reps_run < 0 else str(r.reps_run)
        vals = " | ".join(f"{r[c]:.2f}" for c in cols)
        lines.append(f"| {LABELS[r.variant]} | {run} | {vals} | {lifts} |")
    return lines


def execute(lib: DMPLibrary, sequence: tuple[int, ...], seed: int, object_name: str = "box",
            hold_time: float = 15.0, frames: str | None = None) -> dict[str, Any]:  # fmt: skip
    """One execution of ``sequence`` from a random box pose (reset ``seed``).

    ``frames``: a folder; the env is rendered at the start and at the end of every primitive
    (3->4: 2 s into the hold) into ``<k>_phase<p>.png`` (cameras "front" and "top" side by side;
    the robot's right hand on the left), ``p`` the env's phase there."""
    env = gym.make(ENV_ID, object=object_name, hold_time=hold_time,
                   **({"render_mode": "rgb_array", "width": 640, "height": 480}
                      if frames else {}))  # fmt: skip
    obs, info = env.reset(seed=seed)
    snap = _snapshots(env, frames)
    snap(info)
    row: dict[str, Any] = {"seed": seed, "box_x": info["object_pose"][0],
                           "box_y": info["object_pose"][1],
                           "box_yaw_deg": math.degrees(info["object_pose"][2])}  # fmt: skip
    done, ok = False, True
    for a, b in itertools.pairwise(sequence):
        key = f"{a}->{b}"
        if not ok or done:
            row[key] = None  # not attempted
            continue
        obs, info, done = lib.execute(env, obs, (a, b))
        if b != 4:  # how far the moving hands end from the object (the 1 cm test's margin)
            row[f"{key} gap_mm"] = end_gap_mm(env, TRANSITIONS[(a, b)])
        if b != 4:
            snap(info)
        if b == 4 and info.get("phase") == 4 and not done:
            hold = np.zeros(10, dtype=np.float32)
            hold[[4, 9]] = 2.0 * obs[35:37] - 1.0
            for k in itertools.count():
                if done:
                    break
                obs, _, term, trunc, info = env.step(hold)
                done = term or trunc
                if k == 20:  # 2 s into the hold
                    snap(info)
        ok = bool(info.get("is_success")) if b == 4 else info.get("phase") == b
        row[key] = ok
    row["lifted"] = bool(info.get("is_success", False))
    row["box_rise_m"] = float(info.get("box_height", 0.0))
    row["physics_error"] = info.get("physics_error", "")
    env.close()
    return row


def _snapshots(env: gym.Env, folder: str | None):
    """A function saving the env's frame (front and top cameras) into ``folder`` (or nothing)."""
    if folder is None:
        return lambda info: None
    import matplotlib.pyplot as plt
    import mujoco

    os.makedirs(folder, exist_ok=True)
    u = env.unwrapped
    top = mujoco.Renderer(u.model, 480, 640)
    count = itertools.count()

    def snap(info: dict) -> None:
        top.update_scene(u.data, camera="top")
        frame = np.concatenate([env.render(), top.render()], axis=1)
        plt.imsave(os.path.join(folder, f"{next(count)}_phase{info.get('phase')}.png"), frame)

    return snap


def end_gap_mm(env: gym.Env, hands: tuple[int, ...]) -> float:
    """The largest, over ``hands`` (0 right, 1 left), of the nearest distance (mm) from any of
    the hand's geoms to the object: <= 0 is touching; the env's contact test is < 10 mm."""
    d, _ = env.unwrapped.object_distances()
    return float(1000.0 * max(d[h].min() for h in hands))


def _rate(col: pd.Series) -> tuple[int, int]:
    tried = col.dropna()
    return int(tried.astype(bool).sum()), len(tried)


def _summary(df: pd.DataFrame, kernel: str = MODEL_KERNEL) -> tuple[str, pd.DataFrame]:
    rows = []
    for (variant, seq), g in df.groupby(["variant", "sequence"], sort=False):
        steps = SEQUENCES[seq]
        for a, b in itertools.pairwise(steps):
            k, n = _rate(g[f"{a}->{b}"])
            rows.append({"variant": variant, "sequence": seq, "transition": f"{a}->{b}",
                         "successes": k, "attempts": n, "rate": k / n if n else math.nan,
                         "ci": wilson(k, n)})  # fmt: skip
        k, n = int(g.lifted.sum()), len(g)
        rows.append({"variant": variant, "sequence": seq, "transition": "overall (lift 15 s)",
                     "successes": k, "attempts": n, "rate": k / n, "ci": wilson(k, n)})  # fmt: skip
    table = pd.DataFrame(rows)
    lines = [
        "# BoxLift-v0: Fig. 4 (issues 11, 22; the paper's Section IV-B)",
        "",
        "Success per transition (of the attempts: a sequence stops at its first failure) and "
        "overall (the box held lifted 15 s), 95 % Wilson intervals; random box poses. "
        f"Model: STARHMM, kappa = 5, initial clustering with the {KERNEL_LABELS[kernel]}.",
        "",
        "| library | sequence | transition | ours | 95 % CI | paper |",
        "|---|---|---|---|---|---|",
    ]
    for _, r in table.iterrows():
        paper = PAPER_LIFTS[r.variant] if r.transition.startswith("overall") else ""
        lo, hi = r.ci
        rate, ci = (
            (f" ({100 * r.rate:.0f} %)", f"{100 * lo:.0f}-{100 * hi:.0f} %")
            if r.attempts
            else (" (not attempted)", "")
        )
        lines.append(
            f"| {LABELS[r.variant]} | {r.sequence} | {r.transition} | {r.successes}/{r.attempts}"
            f"{rate} | {ci} | {paper} |"
        )
    lines += ["", "Where the approach primitives end (nearest geom of the moving hand to the box, "
              "mm, median [max] over the executions; <= 0 touching, the contact test is < 10):",
              ""]  # fmt: skip
    for (variant, seq), g in df.groupby(["variant", "sequence"], sort=False):
        parts = []
        for a, b in itertools.pairwise(SEQUENCES[seq]):
            col = f"{a}->{b} gap_mm"
            if b != 4 and col in g and g[col].notna().any():
                v = g[col].dropna()
                parts.append(f"{a}->{b} {v.median():.1f} [{v.max():.1f}]")
        lines.append(f"- {LABELS[variant]}, {seq}: " + ", ".join(parts))
    lines += ["", "Lifts per REPS run (seed: lifts/executions, both sequences; a run is one "
              "learning of the whole library):", ""]  # fmt: skip
    for variant, g in df[df.reps_run >= 0].groupby("variant", sort=False):
        per = g.groupby("reps_run").lifted.agg(["sum", "size"])
        lines.append(f"- {LABELS[variant]}: " + ", ".join(
            f"{r}: {int(k)}/{n}" for r, (k, n) in per.iterrows()))  # fmt: skip
    lines += ["", "Both sequences together:", ""]
    for variant, g in df.groupby("variant", sort=False):
        k, n = int(g.lifted.sum()), len(g)
        lo, hi = wilson(k, n)
        paper = PAPER_LIFTS[variant]
        agree = _agrees(variant, lo, hi)
        lines.append(f"- {LABELS[variant]}: {k}/{n} lifts ({100 * k / n:.0f} %, CI "
                     f"{100 * lo:.0f}-{100 * hi:.0f} %); paper {paper}: {agree}")  # fmt: skip
    return "\n".join(lines) + "\n", table


def _agrees(variant: str, lo: float, hi: float) -> str:
    if variant == "imitation":
        return "agrees (38 % inside our CI)" if lo <= 0.38 <= hi else "DISAGREES (38 % outside)"
    return "agrees (CI reaches above 90 %)" if hi > 0.90 else "DISAGREES (CI below 90 %)"


def _plot(path: str, table: pd.DataFrame) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8), sharey=True)
    variants = list(dict.fromkeys(table.variant))
    for ax, seq in zip(axes, SEQUENCES, strict=True):
        sub = table[table.sequence == seq]
        labels = list(dict.fromkeys(sub.transition))
        x = np.arange(len(labels))
        for i, v in enumerate(variants):
            # a variant without this sequence yet (a partial report) has no bars there
            r = sub[sub.variant == v].set_index("transition").reindex(labels)
            lo = np.array([c[0] if isinstance(c, tuple) else np.nan for c in r.ci])
            hi = np.array([c[1] if isinstance(c, tuple) else np.nan for c in r.ci])
            ax.bar(x + (i - 1) * 0.27, r.rate, 0.27, label=LABELS[v],
                   yerr=[np.maximum(r.rate - lo, 0), np.maximum(hi - r.rate, 0)],
                   capsize=3)  # fmt: skip
        ax.set_xticks(x, [t.replace(" (lift 15 s)", "") for t in labels])
        ax.set_title(f"sequence {seq}")
        ax.set_ylim(0, 1.05)
    axes[0].set_ylabel("success rate (95 % Wilson CI)")
    axes[0].legend(fontsize=8, loc="lower left")
    fig.suptitle("BoxLift-v0, Fig. 4: DMP libraries (paper: imitation 38 % lifts, REPS > 90 %)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def approach_end_error_mm(lib: DMPLibrary, n_basis: int) -> dict[str, float]:
    """How far short of its demonstration's end (mm, along the approach: the frame's y axis,
    + into the box) the DMP imitated with ``n_basis`` basis functions per dimension ends,
    ``DMPLibrary.segments`` of 1->2 and 1->5 (the defect of issue 22: 10 basis functions)."""
    out = {}
    for t in ((1, 2), (1, 5)):
        into = 1.0 if t == (1, 2) else -1.0  # the right hand approaches along +y of its frame
        worst = 0.0
        for obs, states in lib.segments(t):
            frames = lib.frames_for(t, states[0], lib._targets_of(obs[0]))
            Y = lib._coords(t, lib._targets_of(obs), obs[:, 35:37], frames)
            dur = (len(Y) - 1) * CONTROL_DT
            w = dmp_imitate(Y, duration=dur, n_basis=n_basis)[0]
            end = dmp_rollout(w, Y[0], Y[-1], duration=dur, n_steps=len(Y))[0][-1]
            worst = max(worst, float(1000.0 * into * (Y[-1, 1] - end[1])), key=abs)
        out[f"{t[0]}->{t[1]}"] = worst
    return out


def fingertip_model_check(lib: DMPLibrary, n_starts: int = 5, deeper_mm: float = 20.0) -> dict:
    """What deriving the fingertip distances changes in the model (issue 22), on the imitated
    2->3 and 5->3 from ``n_starts`` learning start states (chained through 1->2 / 1->5 as REPS
    chains them), with ``derive_tips`` off (the linear dynamics) and on:

    - ``palm_gap_mm_at_touch``: the model palm's gap to its face (median, mm) at the first step
      its nearest fingertip distance reaches 0 (None: never);
    - ``tip_end_mm``: the nearest fingertip distance at the roll-out's end (median, mm);
    - ``map_return`` / ``map_return_deeper``: the MAP model's return (REPS's objective, without
      the goal cost) with the goal on the face and ``deeper_mm`` into the box.
    """
    starts0 = start_states(lib, n_starts)
    g0 = {t: p.goal.copy() for t, p in lib.primitives.items()}
    lib._g0 = g0
    out: dict[str, dict] = {}
    saved = lib.derive_tips
    try:
        for derived in (False, True):
            lib.derive_tips = derived
            for first, t in (((1, 2), (2, 3)), ((1, 5), (5, 3))):
                hand = TRANSITIONS[t][0]
                cols = list(TIP_COLUMNS[hand])
                starts = [lib._end_state(first, *s) for s in starts0]
                gaps, ends = [], []
                for s0, targets, closure in starts:
                    acts = lib.plan(t, s0, targets, closure)
                    s, _ = rollout_model(lib.model, s0[None], acts[None], lib.names[t[0]],
                                         stochastic=False, rng=np.random.default_rng(0),
                                         derive=lib.derive)  # fmt: skip
                    tip = s[0, 1:][:, cols].min(axis=1)
                    hit = np.flatnonzero(tip <= 0.0)
                    if hit.size:
                        gaps.append(1000.0 * float(palm_gap(s[0, 1 + hit[0]], hand, lib.geometry)))
                    ends.append(1000.0 * float(tip[-1]))
                into = 1.0 if hand == 0 else -1.0  # the right hand approaches along +y
                deeper = g0[t].copy()
                deeper[1] += into * deeper_mm / 1000.0
                w = lib.primitives[t].weights[None]
                ret = [float(lib._returns(t, starts, g[None], w, "map")[0])
                       for g in (g0[t], deeper)]  # fmt: skip
                out[f"{'derived' if derived else 'linear'} {t[0]}->{t[1]}"] = {
                    "palm_gap_mm_at_touch": float(np.median(gaps)) if gaps else None,
                    "tip_end_mm": float(np.median(ends)),
                    "map_return": ret[0],
                    "map_return_deeper": ret[1],
                }
    finally:
        lib.derive_tips = saved
    return out


def _runs_note(out: str, df: pd.DataFrame) -> str:
    """What the REPS runs show (issue 22): the stochastic runs' lifts against the model's
    return of their 3->4 DMP (``model_returns.csv``), when both are there."""
    path = os.path.join(out, "model_returns.csv")
    runs = df[(df.variant == "stochastic") & (df.reps_run >= 0)]
    if not os.path.exists(path) or runs.reps_run.nunique() < 2:
        return ""
    mr = pd.read_csv(path)
    per = runs.groupby("reps_run").lifted.agg(["sum", "size"])
    learned = mr[mr.variant == "stochastic"]["3->4"]
    imitated = float(mr[mr.variant == "imitation"]["3->4"].iloc[0])
    closures = mr[mr.variant == "stochastic"][["3->4 closure goal right",
                                               "3->4 closure goal left"]].to_numpy()  # fmt: skip
    return (
        f"Learned {len(per)} times (REPS seeds; the same settings), the stochastic library "
        f"lifts {', '.join(f'{int(k)}/{n}' for k, n in per.to_numpy())} by run: one run is a "
        "sample of one. Every run's 3->4 DMP about doubles the model's return of imitation's "
        f"({learned.min():.1f}-{learned.max():.1f} against {imitated:.1f}, the table above): "
        "the model's return does not tell a 3->4 that holds the box from one that drops it, "
        "and what REPS makes of what the two demonstrations do not vary on its own, as the "
        f"finger closures (goals {closures.min():.2f} to {closures.max():.2f} over the runs, "
        "the demonstrations' 0.18, in no order with the lifts), is its sampling noise. "
    )


def _explore_note(out: str) -> str:
    """The lift's yaw (issue 22), from ``boxlift_explore``'s ``libraries.csv`` beside ``out``
    (if there)."""
    path = os.path.join(os.path.dirname(os.path.abspath(out)), "boxlift_explore", "libraries.csv")
    if not os.path.exists(path):
        return ""
    t = pd.read_csv(path)
    n = int(t.executions.sum())
    return (
        "A fifth defect dropped the box in whole REPS runs: REPS explored the hands' yaw, which "
        "no column of the model's state shows (a 0.4 rad turn moves a palm centre about 1 mm; "
        "the demonstrations turn a hand only in lockstep with its position steps, and never in "
        "the lift, where setting a library's learned yaws back changes its model return by "
        "their goal cost alone), so its yaw goals walked with its sampling noise (the lift's up "
        f"to {t[['yaw_goal_right', 'yaw_goal_left']].abs().to_numpy().max():.2f} rad, the "
        f"approaches' up to {t.largest_approach_yaw_goal.max():.2f}) and twisted the box out "
        f"of the palms: the libraries learned with every dimension explored lift "
        f"{int(t.lifts.sum())}/{n}, {int(t.lifts_yaw_reset.sum())}/{n} with their 3->4 yaws "
        f"set back, {int(t.lifts_all_yaws_reset.sum())}/{n} with every yaw set back "
        "(results/boxlift_explore). REPS now leaves the yaw at the imitation "
        "(DMPLibrary.explored). "
    )


def _diagnosis(kernel: str, out: str, df: pd.DataFrame) -> str:
    """The note of issue 22 with its measurement (imitated approach DMPs' end error)."""
    lib = base_library(kernel=kernel)
    before, now = approach_end_error_mm(lib, 10), approach_end_error_mm(lib, N_BASIS)
    fmt = ", ".join
    return (
        "Diagnosis (issue 22). The approach primitives stopped at the 1 cm contact test because "
        "the imitated DMP did not reach the end of its demonstration: with 10 Gaussian basis "
        "functions per dimension (the apple paper's, for a 24-sample reach) the fit of the "
        "~85-sample approaches (stand-off, then the slow contact stage) ends short along the "
        f"approach axis by {fmt(f'{k} {v:.1f} mm' for k, v in before.items())}, and the "
        "demonstrated segment was cut at the first frame of the goal phase, still moving. So "
        "with the goal on the face the hand stopped 1-2 cm outside; REPS on the model had to "
        "move the goal into the box to reach the threshold, and the model's reward, flat in the "
        "approach depth (its rollouts of palm and fingertip distances drift by decimetres over "
        "a primitive), gave it no reason to go further. Now: segments end where the hands come "
        f"to rest and N_BASIS = {N_BASIS} ({fmt(f'{k} {v:.1f} mm' for k, v in now.items())}). "
        "A second defect failed every 1-5-3-4 lift: the task frame's candidates along the face "
        "tie (the features hold no positions), but for 5->3 they differed by 1e-16 and argmax "
        "took one 4 cm off the demonstrations' offset, so the hands gripped 4 cm apart and the "
        "lift twisted the box; ties now go to the demonstrations' offset. The same learner "
        "settings for every sequence and object. A third defect made REPS's reward for 3->4 "
        "noise: with the STARHMM's generic ridge on the state transitions (1e-3) the phase "
        "'both hands on the box' diverged (spectral radius 1.62), and the demonstrated 3->4's "
        "own actions rolled out in the model ended 160-480 spreads from the demonstration (box "
        "kilometres up); the model return fell with the closure (more closure drives the "
        "diverging finger state faster), so REPS opened the fingers (the stochastic library's "
        "3->4 closure goal went from the demonstrations' 0.18 to 0.04 on the left hand and "
        "-0.15 on the right) and every Fig. 5 trial failed at 3->4. The ridge is now chosen "
        "by the model's open-loop error on the demonstrated "
        f"primitives (results/boxlift_model: {MODEL_REG_DYNAMICS:g}; now 3->4 "
        f"{fmt(f'{e:.2f}' for e in lib.rollout_error()[(3, 4)])} spreads, the approaches "
        "under 0.1), and the stochastic library lifts. "
        + _explore_note(out)
        + _runs_note(out, df)
        + _tips_note(lib, df)
        + "Imitation alone "
        "lifts far more often than the paper's 38 %: the paper's imitated primitives made light "
        "single-fingertip contact, ours (from the simulated teacher's consistent "
        "demonstrations) end touching.\n"
    )


def _first_failures(df: pd.DataFrame) -> dict[str, int]:
    """Failed executions of the learned libraries by their first failed transition."""

    def ok(v: Any) -> bool:
        return v is not None and not (isinstance(v, float) and math.isnan(v)) and bool(v)

    out: dict[str, int] = {}
    for _, r in df[(df.variant != "imitation") & ~df.lifted.astype(bool)].iterrows():
        phases = SEQUENCES[r["sequence"]]
        names = [f"{a}->{b}" for a, b in itertools.pairwise(phases)]
        bad = next((n for n in names if not ok(r.get(n))), "the hold")
        out[bad] = out.get(bad, 0) + 1
    return dict(sorted(out.items()))


def _tips_note(lib: DMPLibrary, df: pd.DataFrame) -> str:
    """The fourth defect of issue 22 (the model's fingertip distances), measured."""
    m = fingertip_model_check(lib)
    lin = [m[f"linear {t}"] for t in ("2->3", "5->3")]
    der = [m[f"derived {t}"] for t in ("2->3", "5->3")]
    touch = [x["palm_gap_mm_at_touch"] for x in lin]
    fails = _first_failures(df)

    def _mm(v: float | None, none: str) -> str:
        return none if v is None else f"{v:.0f} mm"

    def depth(ms: list[dict]) -> str:
        return ", ".join(f"{t} {x['map_return']:.2f} -> {x['map_return_deeper']:.2f}"
                         for t, x in zip(("2->3", "5->3"), ms, strict=True))  # fmt: skip

    n_fail = sum(fails.values())
    return (
        "A fourth defect failed every MAP lift and moved the approach goals of both learned "
        "libraries by centimetres: the forward model rolled the fingertip distances forward by "
        "their linear per-phase dynamics, fitted on distances the env caps at 0.1 m, so on the "
        "imitated 2->3 and 5->3 (MAP, from REPS's start states) the model's nearest fingertip "
        "reached 0 while its palm was still "
        + " and ".join(f"{g:.0f} mm" for g in touch if g is not None)
        + " from the face and ended at "
        + " and ".join(f"{x['tip_end_mm']:.0f} mm" for x in lin)
        + ". Its MAP return with the goal 20 mm deeper: "
        + depth(lin)
        + " (no reason to go in; REPS moved the MAP goals 4-10 cm outside the face, 0/50 lifts "
        "before this change). In the paper the distances are features of the state (box pose, "
        "hand positions, contacts), and the roll-out now computes them from the rolled-forward "
        "palm and box (baselines.library.TipDistances: the palm's gap to its face minus a "
        "fingertip offset fitted on the demonstrations, 3.4 mm RMS on them): the model's "
        "fingertip reaches 0 at "
        + " and ".join(
            _mm(x["palm_gap_mm_at_touch"], "never (no fingertip reaches 0)") for x in der
        )
        + " and the MAP return rises with depth ("
        + depth(der)
        + "). Bounding the columns to their range instead (contacts [0, 1], distances "
        "[0, 0.1] m; a probe of two REPS runs a variant) fixed MAP's 2->3 but not its 5->3 and "
        "moved the stochastic variant's goals outside the face. A sixth: that gap was to the "
        "face's plane, so a palm 20 cm above the box or beside its end read as touching it "
        "and the model's features did not change with an approach's height (a learned 1->5 "
        "went 20 cm high and ended 40 mm off the box in 4 of its run's 5 executions); the gap "
        "is now "
        "bounded by the face's extent (baselines.library.palm_gap). A seventh and an eighth "
        "(found on move-left, results/boxlift_push): a hand that waits on the box in the "
        "demonstrations (the first hand in phase 2 or 5) never acts there, so the per-phase "
        "ridge shrank its actions' effect to 0 (move-left moved the palm 5 of the commanded "
        "100 mm); the ridge now shrinks each phase's action effects toward the regression of "
        "all samples (STARHMM dynamics_prior='pooled-actions'; pooling the state coefficients "
        "too made REPS's approaches stop short of the face). And a linear model holds no "
        "one-sided contact (its box follows a palm both ways; a palm passes into the box): the "
        "roll-out enforces the phase's contacts (baselines.library.enforce_contacts: a single "
        "palm pushes the object but cannot pull it, no palm passes into its side). "
        "What still fails: of the "
        f"learned libraries' {n_fail} failed executions, "
        + ", ".join(f"{k} {v}" for k, v in fails.items())
        + " (first failed transition). The 3->4 failures come in whole REPS runs and sequences "
        "(the lifts per run above), and the model's return of 3->4 is alike for the runs that "
        "hold the box and those that drop it (the table above), so the goal dimensions the "
        "two demonstrations do not vary (the finger closures; the yaw is no longer explored) "
        "end where REPS's sampling noise leaves them. Not changed: a 3->4 reward that sees "
        "whether the grasp holds (the model's phase 4 is 'both hands on the box, the box off "
        "the table', which the dropped and the held box share for a while). "
    )


def run_command(args: argparse.Namespace, *extra: str) -> str:
    """The command that makes this folder's executions (``extra``: e.g. ``--model-returns``):
    ``EXECUTIONS_COMMAND`` with the options where ``args`` differ from the defaults."""
    parts = ["python -m baselines.experiments.boxlift_fig4"]
    if list(args.variants) != list(VARIANTS):
        parts += ["--variants", *args.variants]
    if args.reps_runs != REPS_RUNS:
        parts += ["--reps-runs", str(args.reps_runs)]
    if args.executions != 25:
        parts += ["--executions", str(args.executions)]
    if os.path.normpath(args.out) != os.path.normpath("results/boxlift_fig4"):
        parts += ["--out", args.out]
    return " ".join([*parts, *extra, "--quiet"])


def report(out: str, seeds: list[int], args: argparse.Namespace, t0: float,
           plot: bool = True) -> str:  # fmt: skip
    """Summary (and plot) of every ``executions_*.csv`` in ``out``, and ``meta.json``; the
    final one (``plot``) with the diagnosis of issue 22."""
    parts = [(v, os.path.join(out, f"executions_{v}_{q}.csv")) for v in VARIANTS for q in SEQUENCES]
    done = [
        pd.DataFrame(rows)
        for v, p in parts
        if (
            rows := planned(read_executions(p), execution_plan(v, seeds, args.reps_runs), only=True)
        )
    ]
    if not done:
        return ""
    df = pd.concat(done, ignore_index=True)
    text, table = _summary(df, args.kernel)
    text += "\n".join(_model_return_lines(out, df)) + "\n"
    if plot:
        text += "\n" + _diagnosis(args.kernel, out, df) + "\n"
    atomic_write_text(os.path.join(out, "summary.md"), text)
    if plot:
        _plot(os.path.join(out, "fig4.png"), table)
    counts = {f"{v} {q}": len(g) for (v, q), g in df.groupby(["variant", "sequence"])}
    write_meta(out, seeds=[*range(START_SEED, START_SEED + args.starts), *seeds,
                           *range(args.reps_runs)],
               wall_time_s=time.perf_counter() - t0,
               extra={"env_id": ENV_ID, "executions_in_summary": counts,
                      "reps": {"epsilon": 0.5, "goal": [GOAL_UPDATES, GOAL_EPISODES],
                               "weights": [WEIGHT_UPDATES, WEIGHT_EPISODES]},
                      "wall_time_note": "this run's; the executions may come from several "
                      "resumed runs",
                      # what makes (or resumes) the executions a --summary-only run reads
                      "executions_command": run_command(args),
                      "model_returns_command": run_command(args, "--model-returns"),
                      **vars(args)})  # fmt: skip
    return text


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="results/boxlift_fig4")
    parser.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=VARIANTS)
    parser.add_argument("--executions", type=int, default=25, help="per sequence and variant")
    parser.add_argument("--sequences", nargs="+", default=list(SEQUENCES), choices=SEQUENCES)
    parser.add_argument("--starts", type=int, default=5, help="REPS start states")
    parser.add_argument("--reps-runs", type=int, default=REPS_RUNS,
                        help="REPS runs (seeds 0..N-1) per learned variant; the executions "
                        "cycle through their libraries")  # fmt: skip
    parser.add_argument("--relearn", action="store_true", help="ignore cached libraries")
    parser.add_argument(
        "--kernel",
        choices=("contact", "rbf"),
        default=MODEL_KERNEL,
        help="similarity of the model's initial clustering (fit_box_model)",
    )
    parser.add_argument("--learn-only", action="store_true", help="learn, do not execute")
    parser.add_argument("--explore", choices=("state", "all"), default="state",
                        help="the DMP dimensions REPS explores (DMPLibrary.learn): those the "
                        "model's state shows (not the yaw), or all (before issue 22's yaw "
                        "finding)")  # fmt: skip
    parser.add_argument("--model-returns", action="store_true",
                        help="only write model_returns.csv (every library's model return) "
                        "and the summary")  # fmt: skip
    parser.add_argument("--summary-only", action="store_true",
                        help="only the summary, plot and meta of the executions there")  # fmt: skip
    parser.add_argument("--frames", nargs=2, metavar=("VARIANT", "SEQUENCE"),
                        help="only render one execution (seed EXECUTION_SEED) of the variant's "
                        "library on the sequence into OUT/frames_VARIANT_SEQUENCE/")  # fmt: skip
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    args = parser.parse_args()
    t0 = time.perf_counter()
    os.makedirs(args.out, exist_ok=True)
    seeds = [EXECUTION_SEED + i for i in range(args.executions)]
    if args.frames:
        variant, seq = args.frames
        if variant not in VARIANTS or seq not in SEQUENCES:
            raise ValueError(f"--frames takes a variant of {VARIANTS} and a sequence of "
                             f"{tuple(SEQUENCES)}, got {args.frames}")  # fmt: skip
        lib = library(variant, args.out, args.starts, False, args.quiet, args.kernel)
        folder = os.path.join(args.out, f"frames_{variant}_{seq}")
        row = execute(lib, SEQUENCES[seq], EXECUTION_SEED, frames=folder)
        write_meta(folder, seeds=[EXECUTION_SEED], wall_time_s=time.perf_counter() - t0,
                   extra={"env_id": ENV_ID, "execution": row, **vars(args)})  # fmt: skip
        print(row)
        return
    if args.model_returns:
        model_returns(args.out, args.reps_runs, args.starts, args.kernel)
        args.summary_only = True
    for variant in [] if args.summary_only else args.variants:
        runs = sorted({run_of(variant, i, args.reps_runs) for i in range(len(seeds))})
        libs = {r: library(variant, args.out, args.starts, args.relearn, args.quiet,
                           args.kernel, max(r, 0), args.explore) for r in runs}  # fmt: skip
        if args.learn_only:
            continue
        for seq in args.sequences:
            path = os.path.join(args.out, f"executions_{variant}_{seq}.csv")
            # resume: executions already in the file (same seed, same REPS run) are kept
            plan = execution_plan(variant, seeds, args.reps_runs)
            digests = {r: library_digest(args.out, variant, max(r, 0), args.kernel) for r in runs}
            rows = planned(read_executions(path), plan, digests=digests)
            have = {(r["seed"], r["reps_run"]) for r in rows}
            todo = [s for s in seeds if (s, plan[s]) not in have]
            for s in progress(todo, desc=f"{variant} {seq}", unit="run", quiet=args.quiet):
                rows.append({"variant": variant, "sequence": seq, "reps_run": plan[s],
                             "library": digests[plan[s]],
                             **execute(libs[plan[s]], SEQUENCES[seq], s)})  # fmt: skip
                atomic_write_text(path, pd.DataFrame(rows).to_csv(index=False))
                report(args.out, seeds, args, t0, plot=False)  # the table so far
    text = report(args.out, seeds, args, t0)
    if args.learn_only and not text:
        # a folder of libraries only (no executions, so no report and its meta): its own meta
        write_meta(args.out, seeds=[*range(START_SEED, START_SEED + args.starts),
                                    *range(args.reps_runs)],
                   wall_time_s=time.perf_counter() - t0,
                   extra={"libraries": sorted(f for f in os.listdir(args.out)
                                              if f.startswith("library_")),
                          **vars(args)})  # fmt: skip
    print(text)


if __name__ == "__main__":
    main()
