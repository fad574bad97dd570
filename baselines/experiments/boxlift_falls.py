"""Why PI² on ``BoxLift-v0`` falls from its demonstrated start: the roll-outs that drop the box.

Issue 21 (no BoxLift-v0 learner on the slope): the headline leaderboard's PI² cell (shaping
``none``, started as the config starts it, 2 iterations of K = 10 roll-outs of 400 steps)
scores 0.59 at its start and 0.04 at its end. The grasp reward is ``-(d_r + d_l)`` (the palms'
distance to the box) every step, ``+1`` a step in phase 4 and ``+10`` on success, and an
episode ends when the box falls off the table (``info`` has no penalty for it): a roll-out that
knocks the box off stops paying the distance term, so its return can beat one that keeps
reaching. PI² weights its roll-outs by their cost-to-go (Theodorou et al. 2010, Table 2), so
such roll-outs pull the update.

This replays the cell's training exactly (the config's cell, its episode seeds
``SeedSequence(seed)``, :class:`baselines.bench.episodic.EpisodicSearch` ask/tell as
``baselines.bench.cells`` runs it) for ``--seeds`` and records every roll-out: steps, return, how
it ended (``fall``: terminated without success; ``success``; ``time limit``), its final phase
and task progress, and its return's rank in its iteration.

Writes ``results/boxlift_falls/``: ``rollouts.csv``, ``summary.md``, ``meta.json``. Usage:
``python -m baselines.experiments.boxlift_falls [--seeds 0 1 2] [--quiet]``.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import time
from typing import Any

import gymnasium as gym
import numpy as np
import pandas as pd

import lfd_gym  # noqa: F401 - registers the ids
from baselines.bench.cells import _init_demo, _shaped
from baselines.bench.config import cell_hash, expand, load_config
from baselines.bench.configs import shipped
from baselines.bench.episodic import EpisodicSearch
from baselines.bench.store import read_raw_cells
from baselines.results import atomic_write_text, write_meta
from lfd_gym.progress import progress

TASK = "lfd_gym/BoxLift-v0"
COMMITTED = "results/leaderboard/cells.jsonl.gz"


def cell_of(seed: int) -> Any:
    """The headline leaderboard's PI² cell of ``BoxLift-v0``, shaping ``none``, ``seed``, as it
    was run: before ``early_end`` existed (``baselines.bench.episodic``: the absorbing rule,
    0 after a roll-out's end, which :func:`rollouts` keeps by telling PI² of no failure), so
    without that kwarg and with the key of the committed raw cell."""
    cells = [c for c in expand(load_config(shipped()["leaderboard"])) if c.task == TASK
             and c.learner == "pi2" and c.shaping == "none" and c.seed == seed]  # fmt: skip
    if len(cells) != 1:
        raise ValueError(f"seed must be one of the leaderboard's BoxLift-v0 PI² seeds, got {seed}")
    kwargs = {k: v for k, v in cells[0].learner_kwargs.items() if k != "early_end"}
    cell = dataclasses.replace(cells[0], learner_kwargs=kwargs)
    return dataclasses.replace(cell, key=cell_hash(cell.resolved()))


def rollouts(seed: int) -> list[dict[str, Any]]:
    """Every training roll-out of the cell of ``seed`` (as ``cells._run_episodic`` plays it)."""
    cell = cell_of(seed)
    env = _shaped(cell, gym.make(cell.task, **cell.task_kwargs), None, 0.99)
    horizon = env.spec.max_episode_steps
    init = cell.learner_kwargs.get("init")
    demo = _init_demo(cell) if init == "demo" else None
    search = EpisodicSearch(cell.learner, env.action_space, horizon, cell.learner_kwargs,
                            cell.seed, demo_actions=demo)  # fmt: skip
    ep_seeds = np.random.SeedSequence(cell.seed).generate_state(cell.steps)
    rows, steps, episode, iteration = [], 0, 0, 0
    while steps < cell.steps:
        batch, rewards = search.ask(), []
        for actions in batch:
            if steps >= cell.steps:
                break
            env.reset(seed=int(ep_seeds[episode]))
            rs, info, term = [], {}, False
            for a in actions:
                _, r, term, trunc, info = env.step(a.reshape(env.action_space.shape))
                rs.append(float(r))
                if term or trunc:
                    break
            success = bool(info.get("is_success", False))
            ended = "success" if success else ("fall" if term else "time limit")
            rows.append({"seed": seed, "init": init or "zero", "iteration": iteration,
                         "rollout": len(rewards), "steps": len(rs), "return": sum(rs),
                         "ended": ended, "final_phase": int(info.get("phase", 1)),
                         "task_progress": float(info.get("task_progress", np.nan))})  # fmt: skip
            rewards.append(np.asarray(rs))
            steps += len(rs)
            episode += 1
        if len(rewards) == len(batch):
            search.tell(rewards)
            iteration += 1
    env.close()
    df = pd.DataFrame(rows)
    df["rank"] = df.groupby(["seed", "iteration"])["return"].rank(ascending=False).astype(int)
    return df.to_dict("records")


def committed(seed: int, path: str = COMMITTED) -> dict[str, int] | None:
    """The committed raw cell's training episodes and steps (``results/leaderboard``), to check
    that the replay is the cell's training; None where the file or the cell is missing."""
    if not os.path.exists(path):
        return None
    key = cell_of(seed).key
    for row in read_raw_cells(path):
        if row["key"] == key and row["status"] == "done":
            m = row["metrics"] if isinstance(row["metrics"], dict) else json.loads(row["metrics"])
            return {"episodes": int(m["train_episodes"]), "steps": int(m["train_steps"])}
    return None


def summary(df: pd.DataFrame, check: dict[int, dict[str, int] | None] | None = None) -> str:
    """Markdown: per seed and iteration, the falls, their returns and ranks; ``check``: per
    seed the committed cell's training episodes and steps (:func:`committed`)."""
    lines = ["# BoxLift-v0: PI²'s roll-outs that drop the box (issue 21)", "",
             __doc__.split("\n\n")[1].replace("\n", " "), "",
             "| seed | iteration | roll-outs | falls | falls' return (mean) | others' return "
             "(mean) | falls among the 3 best returns | falls' ranks |",
             "|---|---|---|---|---|---|---|---|"]  # fmt: skip
    k = int(df.groupby(["seed", "iteration"]).size().max())  # K, a full iteration's roll-outs
    for (seed, it), g in df.groupby(["seed", "iteration"]):
        falls, rest = g[g.ended == "fall"], g[g.ended != "fall"]
        lines.append(
            f"| {seed} | {it}{'' if len(g) == k else ' (cut by the budget: no update)'} | "
            f"{len(g)} | {len(falls)} | "
            + (f"{falls['return'].mean():.1f}" if len(falls) else "—")
            + " | "
            + (f"{rest['return'].mean():.1f}" if len(rest) else "—")
            + " | "
            + f"{int((falls['rank'] <= 3).sum())} | "
            + (", ".join(str(r) for r in sorted(falls["rank"])) or "—")
            + " |"
        )
    full = df.groupby(["seed", "iteration"])["rank"].transform("size") == k
    d = df[full]
    n_falls = int((d.ended == "fall").sum())
    top = int(((d.ended == "fall") & (d["rank"] <= 3)).sum())
    lines += ["", f"In the iterations that updated PI² (K = {k}): {n_falls} of {len(d)} "
              "roll-outs ended with the box off the table; "
              f"{top} of them were among the 3 best returns of their iteration (by chance: "
              f"{3 / k * n_falls:.1f})."]  # fmt: skip
    for seed, c in (check or {}).items():
        g = df[df.seed == seed]
        mine = {"episodes": len(g), "steps": int(g.steps.sum())}
        lines.append(f"\nSeed {seed}: the replay's {mine['episodes']} episodes and "
                     f"{mine['steps']} steps; the committed cell's: "
                     + (f"{c['episodes']} and {c['steps']}" if c else "not found")
                     + (" (the same)" if c == mine else ""))  # fmt: skip
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="results/boxlift_falls")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    args = parser.parse_args()
    t0 = time.perf_counter()
    rows = []
    for seed in progress(args.seeds, desc="cells", unit="cell", quiet=args.quiet):
        rows += rollouts(seed)
    df = pd.DataFrame(rows)
    os.makedirs(args.out, exist_ok=True)
    df.to_csv(os.path.join(args.out, "rollouts.csv"), index=False)
    text = summary(df, {s: committed(s) for s in args.seeds})
    atomic_write_text(os.path.join(args.out, "summary.md"), text)
    write_meta(args.out, seeds=args.seeds, wall_time_s=time.perf_counter() - t0,
               extra=vars(args))  # fmt: skip
    print(text)


if __name__ == "__main__":
    main()
