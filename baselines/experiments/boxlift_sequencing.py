"""Sequencing the library on the box lift: NPDP high-level policies for "lift" and "move-left".

Paper: *Towards Learning Hierarchical Skills for Multi-Phase Manipulation Tasks*, Sections
III-C and IV-C: two task motor primitives join the library ("moving both hands to the left
10 cm and raising both hands by 10 cm"; executable from any phase, they end the trial, an
absorbing state); the high-level policy comes from NPDP policy iteration
(``baselines.sequencing.NPDP``) with the kernel on "the 3D position of the box and the positions
of the hands relative to the box" times a delta on the phase estimate; prototypes from 20 start
states, "every sequence of motor primitives using the maximum-likelihood state transitions"
(137 in the paper); the next-state distributions psi_i from samples of the (stochastic)
multi-phase model, so the DMPs' failure rates enter. Tasks: "lift", "a reward for the final
height of the box and a penalty for the left-right deviation of the box from the center",
gamma = 0.99; "move-left", "a reward for quickly moving the box to the left, and a penalty for
the height of the box", gamma = 0.95. Paper (20 trials each, box left or right of centre): lift
succeeds 20/20, left hand first when the box is left (10/10), right hand first in 9 of 10 when
it is right; move-left: "in all of the trials, the robot placed its right hand on the box and
then moved both hands to the left".

Here: the libraries are ``boxlift_fig4``'s (``--variant``, default REPS on the stochastic model;
its ``--reps-runs`` learning runs): each run's library gets its own prototypes and policies,
and trial i runs REPS run i mod N, so the rates are over learning runs as well as box poses.
Prototypes: for each start state (reset states, half with the box left of centre), the phase-1
state and the MAP end state of every chain of transition DMPs (1->2->3->4 and 1->5->3->4):
7 per start. For each prototype and each primitive applicable in its phase (the DMPs leaving
it, and both task primitives) ``--samples`` stochastic model rollouts give the next kernel state
and phase (the last sampled phase); a task primitive's reward is that of the env's task terms
(``BoxLiftEnv``: lift ``10 h - |y|``; move-left ``10 (y' - y) - 10 max(h, 0)``, h the box's rise,
y its left-right position, m) at its MAP end state in the prototype's phase. A transition DMP
earns 0 in lift (its reward is the final state's) and in move-left the box's leftward travel it
makes, ``10 (y' - y)`` over its samples (:func:`transition_reward`): "a reward for quickly moving
the box to the left", so over a trial the rewards sum to the box's whole travel, as the env's
success counts it (from the trial's start). Before (issue 22) the DMPs earned 0 in both tasks,
and NPDP ran 1->5, 5->3, move-left in 12 of 20 trials although those approaches push the box
about 5 cm right in the env (measured on one trial); 8 of them ended short of the 10 cm.
In ``BoxLift-v0`` (``task=`` the task), each trial starts in phase 1, runs the policy's most
likely primitive among those applicable to the phase estimate (IV-C: "computed using the
model's phase transition distribution p(rho_t | s_t, rho_{t-1}) and the trajectory from the
previous motor primitive", ``STARHMM.track`` from the estimate before it;
``baselines.sequencing.run_sequence``): a transition primitive whose transition the estimate
does not show runs at most ``--attempts`` (2) times from that phase (the retry starts where the
first run stopped), a task primitive ends the trial (absorbing), and no trial runs more than 6
primitives. (Before issue 22's fix the estimate was the forward filter ``STARHMM.filter``,
which also weighs the state-transition densities and read 70 of 120 phases right against the
paper's estimate's 86, ``boxlift_filter``; and a transition was not retried.)

The task primitives' effect in each phase is the forward model's (``rollout_model`` with
``DMPLibrary.derive``): the box model with the action effects pooled over its phases
(``baselines.box_model.MODEL_DYNAMICS_PRIOR``) and the phases' contact constraints
(``baselines.library.enforce_contacts``). Before them (issue 22) the model predicted that
move-left moves the box 0.00 mm from every phase (the waiting hand's actions had no effect, and
nothing made a palm push), so NPDP ran move-left before any hand was on the box in 20 of 20
trials; ``results/boxlift_push`` measures both.

Writes ``results/boxlift_sequencing/``: ``trials.csv`` (extended by a later run, which resumes
a run cut short), ``summary.md`` (beside the paper's),
``sequencing.png``, ``meta.json``. Usage: ``python -m baselines.experiments.boxlift_sequencing
[--quiet]``. ``--paper-policy`` runs only the move-left trials under the sequence the paper's
policy chose (``paper_move_left``: 1->2, then move-left), to ``paper_policy/``: whether the env
affords the paper's outcome where NPDP's policy does not find it.
"""

from __future__ import annotations

import argparse
import hashlib
import inspect
import os
import time
from typing import Any

import gymnasium as gym
import numpy as np
import pandas as pd

import baselines.sequencing
import lfd_gym  # noqa: F401 - registers the ids
from baselines.experiments.boxlift_fig4 import (
    KERNEL_LABELS,
    LABELS,
    MODEL_KERNEL,
    REPS_RUNS,
    execution_plan,
    library,
    library_digest,
    planned,
    read_executions,
)
from baselines.library import POSITION_STEP, TRANSITIONS, VARIANTS, DMPLibrary, rollout_model
from baselines.results import atomic_write_text, write_meta
from baselines.sequencing import NPDP, Outcome, run_sequence
from lfd_gym.box_teacher import min_jerk
from lfd_gym.envs.box_lift import OBJECT_MAX_YAW, OBJECTS, TABLE_HEIGHT, TASK_GAMMA, TASK_PRIMITIVES
from lfd_gym.progress import progress

ENV_ID = "lfd_gym/BoxLift-v0"
TASKS = ("lift", "move-left")
PRIMITIVE_STEPS = 10  # a task primitive: 1 s (the env's default)
MAX_PRIMITIVES = 6
#: Runs of a transition primitive from one phase estimate before it is not offered again
#: (``run_sequence(attempts=...)``).
ATTEMPTS = 2
BANDWIDTH = 0.05  # m, squared-exponential length scale on the kernel's positions
PROTOTYPE_SEED, TRIAL_SEED = 300, 400
REST_Z = TABLE_HEIGHT + OBJECTS["box"].half_height


def kernel_coords(states: np.ndarray) -> np.ndarray:
    """Box position and the palms relative to it (IV-C): model states (..., 45) -> (..., 9)."""
    s = np.asarray(states)
    box = s[..., 0:3]
    return np.concatenate([box, s[..., 7:10] - box, s[..., 10:13] - box], axis=-1)


def task_actions(name: str, closure: np.ndarray) -> np.ndarray:
    """The task primitive's env actions, as ``BoxLiftEnv.task_primitive`` (1 s, min-jerk)."""
    s = np.array([min_jerk(k / PRIMITIVE_STEPS) for k in range(PRIMITIVE_STEPS + 1)])
    steps = np.diff(s)[:, None] * TASK_PRIMITIVES[name][None] / POSITION_STEP
    a = np.zeros((PRIMITIVE_STEPS, 10))
    for h in (0, 1):
        a[:, 5 * h : 5 * h + 3] = steps
        a[:, 5 * h + 4] = 2.0 * closure[h] - 1.0
    return a


def transition_reward(task: str, s0: np.ndarray, ends: np.ndarray) -> float:
    """A transition DMP's expected reward from model state ``s0`` to its sampled end states
    ``ends`` ``(n, 45)``: lift 0 (rewarded at the end), move-left the box's mean leftward
    travel, ``10 (y' - y)`` (the module doc)."""
    if task == "lift":
        return 0.0
    return float(10.0 * np.mean(np.asarray(ends)[:, 1] - s0[1]))


def task_reward(task: str, s0: np.ndarray, s1: np.ndarray) -> float:
    """The env's task terms between model states (see the module doc)."""
    h = float(s1[2] - REST_Z)
    if task == "lift":
        return 10.0 * h - abs(float(s1[1]))
    return 10.0 * float(s1[1] - s0[1]) - 10.0 * max(h, 0.0)


def _start(box_left: bool, rng: np.random.Generator) -> dict[str, Any]:
    y = rng.uniform(0.08, 0.25) * (1 if box_left else -1)
    pose = (float(rng.uniform(0.35, 0.75)), float(y), float(rng.uniform(-1, 1) * OBJECT_MAX_YAW))
    return {"object_pose": pose}


def prototypes(lib: DMPLibrary, n_starts: int, seed: int) -> list[dict[str, Any]]:
    """Prototype states: every chain of transition DMPs from each start (MAP model)."""
    env = gym.make(ENV_ID)
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n_starts):
        obs, _ = env.reset(seed=seed + i, options=_start(i % 2 == 0, rng))
        first = (*lib.state_of(obs), 1)
        out.append(first)
        for chain in (((1, 2), (2, 3), (3, 4)), ((1, 5), (5, 3), (3, 4))):
            cur = first
            for t in chain:
                s, tg, cl = lib._end_state(t, *cur[:3])
                cur = (s, tg, cl, t[1])
                out.append(cur)
    env.close()
    return [{"state": s, "targets": tg, "closure": cl, "phase": ph} for s, tg, cl, ph in out]


def outcomes(lib: DMPLibrary, protos: list[dict], task: str, n_samples: int) -> list[dict]:
    """Next-state samples and rewards of every applicable primitive of every prototype."""
    label = {m: k for k, m in lib.names.items()}
    rng = np.random.default_rng(0)
    out = []
    for p in protos:
        s0, tg, cl, ph = p["state"], p["targets"], p["closure"], p["phase"]
        here: dict[str, Outcome] = {}
        for t in TRANSITIONS:
            if t[0] != ph:
                continue
            acts = lib.plan(t, s0, tg, cl)
            states, phases = rollout_model(lib.model, np.repeat(s0[None], n_samples, 0),
                                           np.repeat(acts[None], n_samples, 0),
                                           lib.names[ph], stochastic=True, rng=rng,
                                           derive=lib.derive)  # fmt: skip
            nxt = np.array([label[int(k)] for k in phases[:, -1]])
            here[f"{t[0]}->{t[1]}"] = Outcome(transition_reward(task, s0, states[:, -1]),
                                              kernel_coords(states[:, -1]), nxt,
                                              np.zeros(n_samples, dtype=bool))  # fmt: skip
        for name in TASK_PRIMITIVES:
            acts = task_actions(name, cl)
            states, _ = rollout_model(lib.model, s0[None], acts[None], lib.names[ph],
                                      stochastic=False, rng=rng, derive=lib.derive)  # fmt: skip
            here[name] = Outcome(task_reward(task, s0, states[0, -1]),
                                 kernel_coords(states[:, -1]), np.array([ph]),
                                 np.ones(1, dtype=bool))  # fmt: skip
        out.append(here)
    return out


def paper_move_left(phase: int, allowed: list[str]) -> str:
    """The move-left sequence the paper's policy ran in all 20 trials (IV-C: "the robot placed
    its right hand on the box and then moved both hands to the left"), as a policy on the
    phase estimate: ``1->2`` from phase 1 while it is allowed, then ``move-left``."""
    return "1->2" if phase == 1 and "1->2" in allowed else "move-left"


def trial(
    lib: DMPLibrary,
    npdp: NPDP | None,
    task: str,
    seed: int,
    box_left: bool,
    attempts: int = ATTEMPTS,
    policy: Any = None,
    with_prediction: bool = False,
) -> dict[str, Any]:
    """One trial in ``BoxLift-v0`` under the high-level policy (``run_sequence``: the policy
    acts on the phase estimate through the phase-transition distribution, IV-C; a transition
    that did not happen runs at most ``attempts`` times from that phase; a task primitive ends
    the trial). ``policy(phase, allowed) -> primitive`` in place of the NPDP policy (``npdp``
    None), e.g. :func:`paper_move_left`. ``with_prediction``: the row also holds the box's y
    where the task primitive started (``task_start_y``) and the model's MAP prediction of its
    end (``model_final_y``, ``model_final_rise_m``), from that state in the estimated phase."""
    if npdp is None and policy is None:
        raise ValueError("trial needs an npdp policy or a policy callable, got neither")
    env = gym.make(ENV_ID, task=task)
    rng = np.random.default_rng(seed)
    obs, info = env.reset(seed=seed, options=_start(box_left, rng))
    y0 = float(obs[1])
    label = {m: k for k, m in lib.names.items()}
    cur = {"obs": obs, "info": info, "success": False,
           "belief": np.eye(lib.model.n_phases_)[lib.names[1]]}  # fmt: skip

    def choose(phase: int, allowed: list[str]) -> str:
        if policy is not None:
            return policy(phase, allowed)
        return npdp.act(kernel_coords(lib.state_of(cur["obs"])[0]), phase, allowed)

    def execute(prim: str) -> tuple[int, bool]:
        s, tg, cl = lib.state_of(cur["obs"])
        if prim in TASK_PRIMITIVES:
            acts = env.unwrapped.task_primitive(prim)
            if with_prediction:
                # what the model (MAP, in the estimated phase) predicts the primitive does to
                # the box, from the state the policy is in (outcomes' prediction for a prototype)
                pred, _ = rollout_model(lib.model, s[None], task_actions(prim, cl)[None],
                                        lib.names[label_of(cur["belief"])], stochastic=False,
                                        rng=rng, derive=lib.derive)  # fmt: skip
                cur["task_start"] = (s, pred[0, -1])
        else:
            a, b = (int(v) for v in prim.split("->"))
            acts = lib.plan((a, b), s, tg, cl)
        traj, done = [cur["obs"]], False
        for act in acts:
            cur["obs"], _, term, trunc, cur["info"] = env.step(act.astype(np.float32))
            traj.append(cur["obs"])
            cur["success"] = cur["success"] or bool(cur["info"].get("is_success"))
            done = term or trunc
            if done:
                break
        # IV-C: the estimate through the phase-transition distribution over the primitive's
        # trajectory, from the estimate before it (STARHMM.track)
        cur["belief"] = lib.model.track(lib.features.state(np.array(traj[1:])), cur["belief"])[-1]
        return label_of(cur["belief"]), done

    def label_of(belief: np.ndarray) -> int:
        return label[int(np.argmax(belief))]

    run = run_sequence(choose, execute, start_phase=1, transitions=list(TRANSITIONS),
                       task_primitives=list(TASK_PRIMITIVES),
                       max_primitives=MAX_PRIMITIVES, attempts=attempts)  # fmt: skip
    obs, info = cur["obs"], cur["info"]
    first = next((p for p in run.primitives if p in ("1->2", "1->5")), None)
    env.close()
    return {
        "task": task, "seed": seed, "box_side": "left" if box_left else "right",
        "start_y": y0, "primitives": " ".join(run.primitives) or "none", "end": run.end,
        "phase_estimates": " ".join(str(p) for p in run.phases), "success": cur["success"],
        "first_hand": {"1->2": "right", "1->5": "left", None: "none"}[first],
        "final_x": float(obs[0]), "final_y": float(obs[1]),
        "final_rise_m": float(obs[2] - REST_Z), "final_phase": int(info.get("phase", 1)),
        **({"task_start_y": float(cur["task_start"][0][1]),
            "model_final_y": float(cur["task_start"][1][1]),
            "model_final_rise_m": float(cur["task_start"][1][2] - REST_Z)}
           if "task_start" in cur else {}),
    }  # fmt: skip


def _move_left_failures(g: pd.DataFrame) -> str:
    """How the failed move-left trials of ``g`` went: task primitive before any hand is on the
    box, and the failures per sequence with the box's mean leftward travel (10 cm needed)."""
    bad = g[~g.success.astype(bool)]
    travel = 100 * (bad.final_y - bad.start_y)
    seqs = ", ".join(f"{seq} {len(t)} (box {t.mean():+.1f} cm)"
                     for seq, t in travel.groupby(bad.primitives))  # fmt: skip
    return (f"fail: in {int((g.first_hand == 'none').sum())} of {len(g)} the policy runs a "
            "task primitive before any hand is on the box (first hand: none), which moves "
            f"nothing; the {len(bad)} failures by sequence, with the box's mean leftward "
            f"travel (10 cm needed): {seqs}")  # fmt: skip


def policy_digest(args: argparse.Namespace) -> str:
    """What names the high-level policy that made a trial row: ``sha256:`` and 16 hex digits of
    the code that defines it (the kernel coordinates, the task primitives, the rewards, the
    prototypes and their outcomes, the trial's execution, ``baselines.sequencing``) and of the
    settings that shape it (``--starts``, ``--samples``, ``--attempts`` and the module's
    constants). A resume keeps only the rows of the policy there now: a change of the reward
    (issue 22's move-left) reruns the trials instead of keeping the old ones."""
    h = hashlib.sha256()
    for f in (kernel_coords, task_actions, transition_reward, task_reward, prototypes, outcomes,
              trial):  # fmt: skip
        h.update(inspect.getsource(f).encode())
    h.update(inspect.getsource(baselines.sequencing).encode())
    settings = (args.starts, args.samples, args.attempts, BANDWIDTH, MAX_PRIMITIVES,
                PRIMITIVE_STEPS, PROTOTYPE_SEED, sorted(TASK_GAMMA.items()))  # fmt: skip
    h.update(repr(settings).encode())
    return "sha256:" + h.hexdigest()[:16]


PAPER = {
    ("lift", "left"): "10/10 lift; left hand first 10/10",
    ("lift", "right"): "10/10 lift; right hand first 9/10",
    ("move-left", "left"): "right hand, then both hands left (20/20 over both sides)",
    ("move-left", "right"): "right hand, then both hands left (20/20 over both sides)",
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="results/boxlift_sequencing")
    parser.add_argument("--library-dir", default="results/boxlift_fig4")
    parser.add_argument("--variant", default="stochastic", choices=VARIANTS)
    parser.add_argument("--kernel", choices=("contact", "rbf"), default=MODEL_KERNEL,
                        help="the model's initial clustering (boxlift_fig4.base_library); "
                        "--library-dir must hold a library of that model")  # fmt: skip
    parser.add_argument("--starts", type=int, default=20, help="prototype start states")
    parser.add_argument("--samples", type=int, default=10, help="model samples per outcome")
    parser.add_argument("--trials", type=int, default=20, help="per task (half left)")
    parser.add_argument("--attempts", type=int, default=ATTEMPTS,
                        help="runs of a transition primitive from one phase estimate while "
                        "its transition does not show")  # fmt: skip
    parser.add_argument("--reps-runs", type=int, default=REPS_RUNS,
                        help="REPS runs of the library (boxlift_fig4 --reps-runs)")  # fmt: skip
    parser.add_argument("--paper-policy", action="store_true",
                        help="only the move-left trials under the sequence the paper's policy "
                        "ran (1->2, then move-left: paper_move_left) in place of NPDP's, to "
                        "paper_policy/: does the env afford the paper's outcome")  # fmt: skip
    parser.add_argument("--summary-only", action="store_true",
                        help="only the summary and plot of the trials in trials.csv (the "
                        "prototype policies are not recomputed)")  # fmt: skip
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    args = parser.parse_args()
    for name in ("starts", "samples", "trials", "reps_runs", "attempts"):
        if getattr(args, name) < 1:
            parser.error(f"--{name.replace('_', '-')} must be an int >= 1")
    t0 = time.perf_counter()
    os.makedirs(args.out, exist_ok=True)
    seeds = [TRIAL_SEED + i for i in range(args.trials)]
    plan = execution_plan(args.variant, seeds, args.reps_runs)
    if args.paper_policy:
        rows = []
        for i in progress(range(args.trials), desc="trials", unit="trial", quiet=args.quiet):
            run = plan[TRIAL_SEED + i]
            lib = library(args.variant, args.library_dir, 5, False, args.quiet, args.kernel,
                          max(run, 0))  # fmt: skip
            rows.append({"reps_run": run, **trial(lib, None, "move-left", TRIAL_SEED + i,
                                                  box_left=i % 2 == 0, attempts=args.attempts,
                                                  policy=paper_move_left,
                                                  with_prediction=True)})  # fmt: skip
        df, sub = pd.DataFrame(rows), os.path.join(args.out, "paper_policy")
        os.makedirs(sub, exist_ok=True)
        df.to_csv(os.path.join(sub, "trials.csv"), index=False)
        k = int(df.success.sum())
        sides = ", ".join(f"{side} {int(g.success.sum())}/{len(g)}"
                          for side, g in df.groupby("box_side", sort=False))  # fmt: skip
        text = (
            "# BoxLift-v0 move-left under the paper's sequence (issue 22)\n\n"
            f"The {len(df)} move-left trials of summary.md (same seeds, box poses and REPS runs), "
            "each running the sequence the paper's policy chose in all of its trials (1->2, "
            f"retried up to {args.attempts} times while the estimate does not show phase 2, "
            "then move-left; `paper_move_left`) in place of NPDP's policy: "
            f"**{k}/{len(df)} succeed** (box {sides}; mean leftward "
            f"move {100 * (df.final_y - df.start_y).mean():.1f} cm). "
            + ("The env affords the paper's outcome. " if 2 * k >= len(df) else "")
            + "What the model (MAP, in the estimated phase, from the state "
            "where move-left started) predicts for the same primitive: the box moves "
            f"{1000 * (df.model_final_y - df.task_start_y).mean():+.2f} mm left on average "
            f"(range {1000 * (df.model_final_y - df.task_start_y).min():+.2f} … "
            f"{1000 * (df.model_final_y - df.task_start_y).max():+.2f} mm; the env: "
            f"{1000 * (df.final_y - df.task_start_y).mean():+.0f} mm, the rest of the "
            "10 cm came from the 1->2 approach pushing the box) and rises "
            f"{1000 * df.model_final_rise_m.mean():.2f} mm"
            + (
                ", so the model's move-left reward from phase 2 is no better than from phase 1 "
                "and NPDP's policy runs move-left before any hand is on the box: the model "
                "fitted on the two demonstrations, in which the box never moves sideways, "
                "cannot predict that a palm on the box pushes it (`boxlift_push`).\n"
                if (df.model_final_y - df.task_start_y).abs().mean() < 0.005
                else ": the model predicts that a palm on the box pushes it (`boxlift_push`).\n"
            )
        )
        atomic_write_text(os.path.join(sub, "summary.md"), text)
        write_meta(sub, seeds=seeds,
                   wall_time_s=time.perf_counter() - t0, extra=vars(args))  # fmt: skip
        print(text)
        return
    if args.summary_only:
        df = pd.DataFrame(planned(read_executions(os.path.join(args.out, "trials.csv"),
                                                  args.variant), plan, only=True))  # fmt: skip
        n_protos = 7 * args.starts
        text = _summary(df, args, n_protos, {"(not recomputed)": "see the code"})
        atomic_write_text(os.path.join(args.out, "summary.md"), text)
        _plot(os.path.join(args.out, "sequencing.png"), df)
        write_meta(args.out, seeds=[*range(PROTOTYPE_SEED, PROTOTYPE_SEED + args.starts),
                                    *range(TRIAL_SEED, TRIAL_SEED + args.trials)],
                   wall_time_s=time.perf_counter() - t0,
                   extra={"n_prototypes": n_protos, "trials_in_summary": len(df),
                          **vars(args)})  # fmt: skip
        print(text)
        return
    path = os.path.join(args.out, "trials.csv")
    # resume: trials already in the file (same task, seed and REPS run, made by the library and
    # the policy there now: library_digest, policy_digest) are kept, not rerun
    digests = {r: library_digest(args.library_dir, args.variant, max(r, 0), args.kernel)
               for r in set(plan.values())}  # fmt: skip
    policy = policy_digest(args)
    rows = [r for r in planned(read_executions(path, args.variant), plan, digests=digests)
            if r.get("policy") == policy]  # fmt: skip
    have = {(r["task"], r["seed"]) for r in rows}
    jobs = [(t, i) for t in TASKS for i in range(args.trials) if (t, TRIAL_SEED + i) not in have]
    libs: dict[int, DMPLibrary] = {}
    npdps: dict[tuple[int, str], NPDP] = {}
    policies: dict[str, dict] = {}
    n_protos = 0
    for run in sorted(set(plan.values())):
        lib = libs[run] = library(args.variant, args.library_dir, 5, False, args.quiet,
                                  args.kernel, max(run, 0))  # fmt: skip
        protos = prototypes(lib, args.starts, PROTOTYPE_SEED)
        n_protos = len(protos)
        X = np.array([kernel_coords(p["state"]) for p in protos])
        for task in TASKS:
            outs = outcomes(lib, protos, task, args.samples)
            npdp = NPDP(X, np.array([p["phase"] for p in protos]), outs,
                        gamma=TASK_GAMMA[task], bandwidth=BANDWIDTH).solve()  # fmt: skip
            npdps[run, task] = npdp
            counts = pd.Series(npdp.policy_).value_counts().to_dict()
            policies[task if run <= 0 else f"{task} (run {run})"] = counts

    def report(plot: bool) -> str:
        df = pd.DataFrame(planned(rows, plan, only=True))
        text = _summary(df, args, n_protos, policies)
        atomic_write_text(os.path.join(args.out, "summary.md"), text)
        if plot:
            _plot(os.path.join(args.out, "sequencing.png"), df)
        write_meta(args.out, seeds=[*range(PROTOTYPE_SEED, PROTOTYPE_SEED + args.starts),
                                    *range(TRIAL_SEED, TRIAL_SEED + args.trials)],
                   wall_time_s=time.perf_counter() - t0,
                   extra={"n_prototypes": n_protos, "policies": policies,
                          "trials_in_summary": len(df), **vars(args)})  # fmt: skip
        return text

    for task, i in progress(jobs, desc="trials", unit="trial", quiet=args.quiet):
        run = plan[TRIAL_SEED + i]
        rows.append({"reps_run": run, "library": digests[run], "policy": policy,
                     **trial(libs[run], npdps[run, task], task,
                                              TRIAL_SEED + i, box_left=i % 2 == 0,
                                              attempts=args.attempts)})  # fmt: skip
        atomic_write_text(path, pd.DataFrame(rows).to_csv(index=False))
        report(plot=False)  # the table so far
    print(report(plot=True))


def _summary(df: pd.DataFrame, args: argparse.Namespace, n_protos: int, policies: dict) -> str:
    lines = [
        "# BoxLift-v0: sequencing by NPDP (issues 11, 22; the paper's Section IV-C)",
        "",
        f"Library: {LABELS[args.variant]}, {args.reps_runs} REPS runs (trial i: run i mod "
        f"{args.reps_runs}, each with its own prototypes and policy); {n_protos} prototypes "
        f"a run from {args.starts} start "
        f"states (paper: 137 from 20); {args.samples} model samples per outcome; model: "
        f"{KERNEL_LABELS[args.kernel]}. The policy acts on the paper's phase estimate (IV-C: "
        "the model's phase-transition distribution over the last primitive's trajectory); a "
        f"transition the estimate does not show runs at most {args.attempts} times from that "
        "phase; a task primitive ends the trial (absorbing); at most "
        f"{MAX_PRIMITIVES} primitives.",
        "",
        "| task | box | trials | success | first hand (right/left/none) | primitives (most "
        "common) | primitives per trial (max) | trial ended by | final box y (m, mean) | "
        "final rise (cm, mean) | paper |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for (task, side), g in df.groupby(["task", "box_side"], sort=False):
        hands = g.first_hand.value_counts()
        n_prims = g.primitives.str.split().str.len()
        ends = g["end"].value_counts() if "end" in g else pd.Series(dtype=int)
        ended = ", ".join(f"{k} {v}" for k, v in ends.items())
        lines.append(
            f"| {task} | {side} | {len(g)} | {int(g.success.sum())}/{len(g)} | "
            f"{hands.get('right', 0)}/{hands.get('left', 0)}/{hands.get('none', 0)} | "
            f"{g.primitives.value_counts().index[0]} | {n_prims.max()} | {ended} | "
            f"{g.final_y.mean():+.3f} | {100 * g.final_rise_m.mean():.1f} | "
            f"{PAPER[(task, side)]} |"
        )
    for task, g in df.groupby("task", sort=False):
        k, n = int(g.success.sum()), len(g)
        if k < 18:  # the aim, the paper 20/20
            lines.append(
                f"\n{task}: {k}/{n}, below the paper's 20/20. Trials "
                + (
                    "stop where the table's most common primitives show; a lift needs "
                    "the library's 3->4 primitive, whose lifts vary from one REPS run to "
                    "the next while the model's return of it does not (boxlift_fig4's "
                    "summary and note)"
                    if task == "lift"
                    else _move_left_failures(g)
                )
                + "; every trial ends within "
                f"{int(g.primitives.str.split().str.len().max())} primitives."
            )
    if "reps_run" in df and (df.reps_run >= 0).any():
        per = df.groupby(["task", "reps_run"]).success.agg(["sum", "size"])
        lines += ["", "Successes per REPS run: " + "; ".join(
            f"{t} run {r}: {int(k)}/{n}" for (t, r), (k, n) in per.iterrows())]  # fmt: skip
    lines += ["", "Prototype policies (primitive: prototypes): "
              + "; ".join(f"{t}: {p}" for t, p in policies.items())]  # fmt: skip
    return "\n".join(lines) + "\n"


def _plot(path: str, df: pd.DataFrame) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6))
    for ax, task in zip(axes, TASKS, strict=True):
        g = df[df.task == task]
        colours = {"right": "tab:red", "left": "tab:blue", "none": "grey"}
        for hand, gg in g.groupby("first_hand"):
            ax.scatter(gg.start_y, gg.final_y, c=colours[hand], label=f"first hand: {hand}",
                       marker="o" if task == "lift" else "s")  # fmt: skip
        ax.axline((0, 0), slope=1, color="k", lw=0.5)
        ax.set_xlabel("box y at the start (m, + left)")
        ax.set_ylabel("box y at the end (m)")
        ax.set_title(f"{task}: {int(g.success.sum())}/{len(g)} succeed")
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    main()
