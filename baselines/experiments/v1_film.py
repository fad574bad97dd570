"""A v1 slice's best learned policy, filmed: does it do the task (a walk) or a trick (a dive)?

Reads a report folder of ``lfd-bench report`` (default ``results/v1_slice``), takes the task's
best learned row (``baselines.bench.site.best_row``: highest IQM, then success, AUC, return) and
that row's seed with the best final evaluation (``best_seed``), re-runs the cell (cells are
deterministic from their seed) keeping its policy, and plays that policy on the cell's
evaluation resets. It writes, under ``<results>/film_<task>/``:

* ``episodes.csv``: per evaluation episode the steps taken, how it ended (success, a fall:
  terminated without success, or the horizon), the return, the final ``task_progress``, the
  torso's forward travel (m) and its lowest height (m), and the head's lowest height (m);
* ``strip.png``: a frame strip, one row per episode, frames at equal steps of the episode;
* ``best.mp4``: the first evaluation episode as a video (``baselines.bench.videos``);
* ``meta.json``.

The note printed says whether every episode ended upright (no fall) and whether the stored
final success and return were reproduced by the re-run::

    python -m baselines.experiments.v1_film --task lfd_gym/WalkJoint-v1 --quiet
"""

from __future__ import annotations

import argparse
import json
import os
import time
from collections.abc import Sequence

import numpy as np
import pandas as pd

from baselines.results import atomic_write_text, write_meta
from lfd_gym.progress import progress

#: Frames per episode in the strip.
N_FRAMES = 8


def _fresh(policy):
    """``policy`` for one new episode: an open-loop policy (PI², REPS) counts its steps from
    this episode's reset (``OpenLoopPolicy.fresh``)."""
    return policy.fresh() if hasattr(policy, "fresh") else policy


def _episode(env, policy, seed: int, frames_at: set[int]) -> tuple[dict, list[np.ndarray]]:
    """One evaluation episode of ``policy`` from ``seed``: its facts and the strip's frames."""
    base = env.unwrapped
    obs, info = env.reset(seed=seed)
    x0 = float(base.data.body("head").xpos[0])
    frames = [env.render()] if 0 in frames_at else []
    lowest, head_lowest = float(base.data.qpos[2]), np.inf
    total, t, terminated, truncated = 0.0, 0, False, False
    while not (terminated or truncated):
        obs, reward, terminated, truncated, info = env.step(policy(obs, info))
        total += float(reward)
        t += 1
        lowest = min(lowest, float(base.data.qpos[2]))
        head_lowest = min(head_lowest, float(base.data.body("head").xpos[2]))
        if t in frames_at:
            frames.append(env.render())
    success = bool(info.get("is_success", False))
    end = "success" if success else ("fall" if terminated and not truncated else "horizon")
    facts = {
        "reset_seed": seed,
        "steps": t,
        "end": end,
        "return": total,
        "progress": float(info["task_progress"]),
        "forward_m": float(base.data.body("head").xpos[0]) - x0,
        "torso_lowest_m": lowest,
        "head_lowest_m": head_lowest,
    }
    while len(frames) < len(frames_at):  # an early end: its last frame stands for the rest
        frames.append(frames[-1])
    return facts, frames


def main(argv: Sequence[str] | None = None) -> pd.DataFrame:
    """Film the best row of ``--task`` (see the module docstring); returns the episodes."""
    import gymnasium as gym
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    import lfd_gym  # noqa: F401
    from baselines.bench.site import best_row, best_seed, rerun_best
    from baselines.bench.videos import record_episode

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--results", default="results/v1_slice", help="a report folder")
    parser.add_argument("--task", default="lfd_gym/WalkJoint-v1")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    table = pd.read_csv(os.path.join(args.results, "leaderboard.csv"))
    curves = pd.read_csv(os.path.join(args.results, "curves.csv"))
    with open(os.path.join(args.results, "meta.json")) as f:
        config = json.load(f)["config"]
    best = best_row(table, args.task)
    if best is None:
        parser.error(f"--task: {args.results} has no learned row of {args.task!r}")
    seed = best_seed(curves, args.task, best.learner, best.shaping)
    row = rerun_best(config, args.task, best.learner, best.shaping, seed)
    cell, policy = row["cell"], row["policy"]
    stored = curves[
        (curves.task == args.task)
        & (curves.learner == best.learner)
        & (curves.shaping == best.shaping)
        & (curves.seed == seed)
    ].sort_values("step")
    final = stored.iloc[-1]
    reproduced = bool(
        np.isclose(final.success_rate, row["metrics"]["success_rate"])
        and np.isclose(final["return"], row["metrics"]["return"])
    )
    env = gym.make(args.task, render_mode="rgb_array", width=240, height=240, **cell.task_kwargs)
    horizon = env.spec.max_episode_steps
    frames_at = {round(i * horizon / (N_FRAMES - 1)) for i in range(N_FRAMES)}
    seeds = [cell.eval_seed + i for i in range(cell.eval_episodes)]
    episodes, strip = [], []
    for s in progress(seeds, desc=f"filming {args.task}", quiet=args.quiet):
        facts, frames = _episode(env, _fresh(policy), s, frames_at)
        episodes.append(facts)
        strip.append(frames)
    env.close()
    out = os.path.join(args.results, f"film_{args.task.split('/')[-1]}")
    os.makedirs(out, exist_ok=True)
    frame = pd.DataFrame(episodes)
    atomic_write_text(os.path.join(out, "episodes.csv"), frame.to_csv(index=False))
    fig, axes = plt.subplots(
        len(strip), N_FRAMES, figsize=(1.6 * N_FRAMES, 1.7 * len(strip)), squeeze=False
    )
    steps = sorted(frames_at)
    for i, frames in enumerate(strip):
        for j, img in enumerate(frames):
            ax = axes[i, j]
            ax.imshow(img)
            ax.set_xticks([])
            ax.set_yticks([])
            if i == 0:
                ax.set_title(f"step {steps[j]}", fontsize=8)
        e = episodes[i]
        axes[i, 0].set_ylabel(f"seed {e['reset_seed']}\n{e['end']}", fontsize=8)
    fig.suptitle(
        f"{args.task}: {best.learner} / {best.shaping}, cell seed {seed} "
        f"(the slice's best row), its evaluation episodes",
        fontsize=9,
    )
    fig.tight_layout()
    fig.savefig(os.path.join(out, "strip.png"), dpi=80)
    plt.close(fig)
    video = record_episode(
        args.task, _fresh(policy), os.path.join(out, "best.mp4"), seed=seeds[0],
        env_kwargs=cell.task_kwargs,
    )  # fmt: skip
    falls = int((frame.end == "fall").sum())
    note = (
        f"{args.task}, best row {best.learner} / {best.shaping} (IQM {best.iqm:.3f}), cell seed "
        f"{seed} re-run ({'reproduced' if reproduced else 'NOT reproduced'} its stored final "
        f"success {final.success_rate:.2f} and return {final['return']:.3f}): "
        f"{len(frame)} evaluation episodes, {falls} fall(s), "
        f"{int((frame.end == 'success').sum())} success(es), forward travel "
        f"{frame.forward_m.min():.3f}-{frame.forward_m.max():.3f} m, lowest head height "
        f"{frame.head_lowest_m.min():.3f} m."
    )
    text = f"# {args.task}: the best row filmed\n\n{note}\n\n![frame strip](strip.png)\n"
    atomic_write_text(os.path.join(out, "README.md"), text)
    write_meta(
        out,
        seeds=seeds,
        wall_time_s=time.perf_counter() - t0,
        extra={
            "task": args.task,
            "row": {"learner": best.learner, "shaping": best.shaping, "cell_seed": int(seed)},
            "cell": cell.label,
            "reproduced": reproduced,
            "video_seconds": round(video.seconds, 2),
        },
    )
    print(note)
    return frame


if __name__ == "__main__":
    main()
