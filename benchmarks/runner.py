"""The runner's overhead and its parallel efficiency, measured side by side in one run.

Two measurements (issue 12's "Speed"):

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

Usage: ``python benchmarks/runner.py [--steps 3072] [--cells 8] [--rounds 3] [--skip-fps]
[--skip-grid]``. Needs 2 free cores for a meaningful efficiency.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time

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


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--steps", type=int, default=3072, help="steps per PPO run / grid cell")
    p.add_argument("--cells", type=int, default=8, help="cells of the throughput grid")
    p.add_argument("--rounds", type=int, default=3, help="alternating bare/PPO rounds")
    p.add_argument("--skip-fps", action="store_true")
    p.add_argument("--skip-grid", action="store_true")
    args = p.parse_args(argv)
    for name in ("steps", "cells", "rounds"):
        if getattr(args, name) < 1:
            p.error(f"--{name} must be a positive int, got {getattr(args, name)}")
    print(f"load average before: {os.getloadavg()[0]:.2f}; cpus: {os.cpu_count()}")
    if not args.skip_fps:
        measure_fps(args.steps, args.rounds)
    if not args.skip_grid:
        measure_grid(args.cells, args.steps)
    print(f"load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
