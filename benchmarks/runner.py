"""The runner's overhead and its parallel efficiency, measured side by side in one run.

Three measurements (issue 12's "Speed", issue 21's "Throughput of a cell"):

1. **SB3 PPO frames per second next to the bare env step rate**, on ``lfd_gym/SitUpJoint-v0``,
   ``lfd_gym/WalkJoint-v0`` and Gymnasium's ``HumanoidStandup-v5``: the bare rate is
   ``env.step`` with uniform random actions (resets included), the PPO rate is
   ``model.learn(total_timesteps=N)`` / wall time with the same continuous hyperparameters
   for all three (``baselines/hyperparams/ppo.yml``'s ``continuous`` entry: rl-zoo3's
   HalfCheetah PPO, ``VecNormalize``, one env, no shaping) and one torch thread, as
   ``lfd-bench`` runs a cell. Bare and PPO rounds alternate (``--rounds``) so that load changes
   on a shared machine hit both alike; the medians are printed, and PPO / bare is the share of
   time the env itself takes inside training.
2. **Grid throughput with 1 and 2 workers**: the same grid of PPO cells (``lfd_gym/SitUpJoint-v0``,
   no shaping, ``--cells`` seeds of ``--steps`` steps, evaluation 2 episodes at 1 point) run by
   ``baselines.bench.runner.run`` into fresh stores with ``workers=1`` and ``workers=2``;
   parallel efficiency = T1 / (2 T2) (the issue's target: >= 0.85). Both runs give the same
   rows (the cells are deterministic), which the script checks.
3. **A cell's overhead**: a PPO cell (``--ppo-steps``) and a SAC cell (``--sac-steps``) of
   ``lfd_gym/SitUpJoint-v0``, shaping ``none``, seed 0, built as ``lfd-bench run`` builds them
   (``load_config`` -> ``expand`` -> the runner's payload) and run by
   ``baselines.bench.cells.run_cell``, against the bare learner: ``baselines.sb3.make_model``
   with the cell's hyperparameters and seed, then ``model.learn(total_timesteps=steps)``
   (model construction included on both sides), both with one torch thread, in this process.
   Cell and bare runs alternate (ABAB, BABA, ...) for ``--rounds`` rounds; the table gives
   the medians, runner / bare (the issue's target: < 1.2) and the runner's time split into
   evaluation (every call of ``cells.evaluate``: ``--eval-episodes`` episodes at step 0 and
   at ``--eval-points`` budgets, the leaderboard's 10 and 4 by default) and the rest
   (training, shaping wrapper, bookkeeping). Runner without evaluation / bare is the cost of
   the runner's training loop alone. A third side, "uncached", runs the cell with
   ``cells``' evaluation cache off (every point evaluated, as before issue 21: a model
   unchanged since the last point, SAC before ``learning_starts``, is otherwise not evaluated
   again). One untimed warm-up pair of 64-step cells comes first.

Usage: ``python benchmarks/runner.py [--steps 3072] [--cells 8] [--rounds 3] [--skip-fps]
[--skip-grid] [--skip-cell] [--ppo-steps 4096] [--sac-steps 2000] [--eval-episodes 10]
[--eval-points 4]``. Needs 2 free cores for a meaningful efficiency; the cell measurement alone
(``--skip-fps --skip-grid``) needs one.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import statistics
import tempfile
import time
from collections.abc import Iterator
from typing import Any

import gymnasium as gym
import yaml

import lfd_gym  # noqa: F401  (registers the ids)
from baselines.sb3 import HYPERPARAMS_DIR, make_model

FPS_IDS = ("lfd_gym/SitUpJoint-v0", "lfd_gym/WalkJoint-v0", "HumanoidStandup-v5")


def bare_rate(env_id: str, steps: int, seed: int = 0) -> float:
    """``env.step`` calls per second with random actions, resets included."""
    env = gym.make(env_id)
    env.action_space.seed(seed)
    env.reset(seed=seed)
    t0 = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            env.reset()
    rate = steps / (time.perf_counter() - t0)
    env.close()
    return rate


def _continuous_yml(path: str) -> None:
    """A yml whose entries give every FPS id the same ``continuous`` PPO hyperparameters."""
    with open(os.path.join(HYPERPARAMS_DIR, "ppo.yml")) as f:
        entry = dict(yaml.safe_load(f)["continuous"])
    entry.pop("env_wrapper", None)
    entry["monitor_kwargs"] = "dict(info_keywords=())"  # HumanoidStandup has no is_success
    with open(path, "w") as f:
        yaml.safe_dump({env_id: entry for env_id in FPS_IDS}, f)


def ppo_rate(env_id: str, steps: int, yml: str, seed: int = 0) -> float:
    """PPO training frames per second (``learn`` only, model construction excluded)."""
    model = make_model("ppo", env_id, seed=seed, hyperparams_path=yml)
    t0 = time.perf_counter()
    model.learn(total_timesteps=steps)
    rate = steps / (time.perf_counter() - t0)
    model.get_env().close()
    return rate


def measure_fps(steps: int, rounds: int) -> None:
    """Print the median bare and PPO rates per id, alternating the two ``rounds`` times."""
    import torch

    torch.set_num_threads(1)
    with tempfile.TemporaryDirectory() as tmp:
        yml = os.path.join(tmp, "ppo.yml")
        _continuous_yml(yml)
        print(f"PPO frames/s vs bare env steps/s ({steps} steps, median of {rounds} rounds)")
        print(f"{'env':28s} {'bare steps/s':>13s} {'PPO frames/s':>13s} {'PPO/bare':>9s}")
        for env_id in FPS_IDS:
            bare, ppo = [], []
            for r in range(rounds):
                bare.append(bare_rate(env_id, steps, seed=r))
                ppo.append(ppo_rate(env_id, steps, yml, seed=r))
            b, p = statistics.median(bare), statistics.median(ppo)
            print(f"{env_id:28s} {b:13.0f} {p:13.0f} {p / b:9.3f}", flush=True)


def _grid(cells: int, steps: int) -> dict:
    return {
        "experiment": "throughput",
        "tasks": [{"id": "lfd_gym/SitUpJoint-v0"}],
        "shapings": [{"name": "none"}],
        "learners": [{"name": "ppo", "steps": steps}],
        "seeds": cells,
        "evaluation": {"episodes": 2, "points": 1},
    }


def measure_grid(cells: int, steps: int) -> None:
    """Print the grid's wall time with 1 and 2 workers and the parallel efficiency."""
    from baselines.bench.config import load_config
    from baselines.bench.runner import run
    from baselines.bench.store import Store

    config = load_config(_grid(cells, steps))
    walls, curves = {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        for workers in (1, 2):
            store = Store(os.path.join(tmp, f"w{workers}.sqlite"))
            t0 = time.perf_counter()
            summary = run(config, store, workers=workers, quiet=True)
            walls[workers] = time.perf_counter() - t0
            if summary["done"] != cells:
                raise RuntimeError(f"{workers} worker(s): {summary}")
            frame = store.frame(config.experiment, "seed, curve")
            curves[workers] = dict(zip(frame["seed"], frame["curve"], strict=True))
            store.close()
    same = curves[1] == curves[2]
    eff = walls[1] / (2 * walls[2])
    print(f"grid: {cells} PPO cells x {steps} steps on lfd_gym/SitUpJoint-v0")
    print(f"  1 worker  {walls[1]:7.1f} s  ({cells / walls[1]:.3f} cells/s)")
    print(f"  2 workers {walls[2]:7.1f} s  ({cells / walls[2]:.3f} cells/s)")
    print(f"  parallel efficiency T1 / (2 T2) = {eff:.3f}  (target >= 0.85)")
    print(f"  same curves with 1 and 2 workers: {same}")


CELL_TASK = "lfd_gym/SitUpJoint-v0"


def _cells(ppo_steps: int, sac_steps: int, episodes: int, points: int) -> list[Any]:
    """The PPO and SAC cells of a one-seed ``none`` grid, resolved as ``lfd-bench run`` does."""
    from baselines.bench.config import expand, load_config

    config = load_config(
        {
            "experiment": "cell-throughput",
            "tasks": [{"id": CELL_TASK}],
            "shapings": [{"name": "none"}],
            "learners": [{"name": "ppo", "steps": ppo_steps}, {"name": "sac", "steps": sac_steps}],
            "seeds": 1,
            "evaluation": {"episodes": episodes, "points": points},
        }
    )
    return expand(config)


@contextlib.contextmanager
def _timed_evaluation(spent: list[float]) -> Iterator[None]:
    """Within the block, every ``cells.evaluate`` call adds its wall time to ``spent[0]``."""
    from baselines.bench import cells

    inner = cells.evaluate

    def evaluate(*args: Any, **kwargs: Any) -> tuple[float, float, float]:
        t0 = time.perf_counter()
        try:
            return inner(*args, **kwargs)
        finally:
            spent[0] += time.perf_counter() - t0

    cells.evaluate = evaluate
    try:
        yield
    finally:
        cells.evaluate = inner


def runner_cell(cell: Any, cache: bool = True) -> tuple[float, float]:
    """Wall time of ``run_cell`` on the runner's payload for ``cell``, and its evaluation part;
    ``cache=False`` evaluates every point, also those of a model unchanged since the last."""
    from baselines.bench import cells

    payload = {"cell": cell, "reference": None, "tensorboard": None, "git_revision": None}
    spent = [0.0]
    fingerprint = cells._fingerprint
    if not cache:
        cells._fingerprint = lambda model, vecnorm: os.urandom(16)
    try:
        with _timed_evaluation(spent):
            t0 = time.perf_counter()
            row = cells.run_cell(payload)
            wall = time.perf_counter() - t0
    finally:
        cells._fingerprint = fingerprint
    if row["status"] != "done":
        raise RuntimeError(f"{cell.label}: {row.get('traceback')}")
    return wall, spent[0]


def bare_cell(cell: Any) -> float:
    """Wall time of ``make_model`` + ``model.learn`` with the cell's learner, steps and seed."""
    import torch

    torch.set_num_threads(1)  # as run_cell
    t0 = time.perf_counter()
    model = make_model(
        cell.learner,
        cell.task,
        seed=cell.seed,
        env_kwargs=cell.task_kwargs,
        sensors=cell.sensors,
        overrides=cell.learner_kwargs,
    )
    model.learn(total_timesteps=cell.steps)
    wall = time.perf_counter() - t0
    model.get_env().close()
    return wall


def measure_cell(ppo_steps: int, sac_steps: int, rounds: int, episodes: int, points: int) -> None:
    """Print a markdown table: bare vs runner wall time per cell, and the runner's split."""
    import torch

    torch.set_num_threads(1)
    for cell in _cells(64, 64, 1, 1):  # warm-up (imports, first torch calls): not timed
        bare_cell(cell)
        runner_cell(cell)
    grid = _cells(ppo_steps, sac_steps, episodes, points)
    times: dict[str, dict[str, list[float]]] = {
        c.learner: {"bare": [], "runner": [], "eval": [], "uncached": [], "uncached eval": []}
        for c in grid
    }
    for r in range(rounds):
        for cell in grid:
            t = times[cell.learner]
            sides = ("bare", "runner", "uncached")
            for side in sides if r % 2 == 0 else sides[::-1]:
                if side == "bare":
                    t["bare"].append(bare_cell(cell))
                else:
                    wall, ev = runner_cell(cell, cache=side == "runner")
                    t[side].append(wall)
                    t["eval" if side == "runner" else "uncached eval"].append(ev)
            print(
                f"  round {r + 1} {cell.learner}: bare {t['bare'][-1]:.2f} s, runner "
                f"{t['runner'][-1]:.2f} s (evaluation {t['eval'][-1]:.2f} s), runner without "
                f"the evaluation cache {t['uncached'][-1]:.2f} s "
                f"(evaluation {t['uncached eval'][-1]:.2f} s)",
                flush=True,
            )
    med = statistics.median
    print(
        f"\ncell overhead on {CELL_TASK} (shaping none, seed 0, one thread; evaluation "
        f"{episodes} episodes x {points + 1} points; median of {rounds} interleaved rounds)\n"
    )
    print(
        "| learner | steps | bare s | runner s | runner / bare | evaluation s | "
        "evaluation share | runner w/o evaluation / bare | uncached / bare | uncached "
        "evaluation s |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for cell in grid:
        t = times[cell.learner]
        ratios = [w / b for w, b in zip(t["runner"], t["bare"], strict=True)]
        shares = [e / w for e, w in zip(t["eval"], t["runner"], strict=True)]
        rest = [(w - e) / b for w, e, b in zip(t["runner"], t["eval"], t["bare"], strict=True)]
        unc = [w / b for w, b in zip(t["uncached"], t["bare"], strict=True)]
        print(
            f"| {cell.learner} | {cell.steps} | {med(t['bare']):.2f} | {med(t['runner']):.2f} | "
            f"{med(ratios):.3f} | {med(t['eval']):.2f} | {med(shares):.1%} | {med(rest):.3f} | "
            f"{med(unc):.3f} | {med(t['uncached eval']):.2f} |"
        )


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--steps", type=int, default=3072, help="steps per PPO run / grid cell")
    p.add_argument("--cells", type=int, default=8, help="cells of the throughput grid")
    p.add_argument("--rounds", type=int, default=3, help="alternating bare/PPO rounds")
    p.add_argument("--skip-fps", action="store_true")
    p.add_argument("--skip-grid", action="store_true")
    p.add_argument("--skip-cell", action="store_true")
    p.add_argument("--ppo-steps", type=int, default=4096, help="steps of the PPO cell")
    p.add_argument("--sac-steps", type=int, default=2000, help="steps of the SAC cell")
    p.add_argument("--eval-episodes", type=int, default=10, help="evaluation episodes a point")
    p.add_argument("--eval-points", type=int, default=4, help="evaluation points after step 0")
    args = p.parse_args(argv)
    names = ("steps", "cells", "rounds", "ppo_steps", "sac_steps", "eval_episodes", "eval_points")
    for name in names:
        if getattr(args, name) < 1:
            flag = name.replace("_", "-")
            p.error(f"--{flag} must be a positive int, got {getattr(args, name)}")
    print(f"load average before: {os.getloadavg()[0]:.2f}; cpus: {os.cpu_count()}")
    if not args.skip_fps:
        measure_fps(args.steps, args.rounds)
    if not args.skip_grid:
        measure_grid(args.cells, args.steps)
    if not args.skip_cell:
        measure_cell(
            args.ppo_steps, args.sac_steps, args.rounds, args.eval_episodes, args.eval_points
        )
    print(f"load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
