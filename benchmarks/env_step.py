"""Environment throughput against raw MuJoCo physics on the same model, measured side by side.

For every id in ``lfd_gym.ENV_IDS`` (or those given on the command line) this runs whole episodes
through ``env.step`` (keyframe or random actions, sensor recording included, resets included) and
each episode again through bare ``mujoco.mj_step`` calls on the env's
model (the full integration state at reset via ``mj_getState``/``mj_setState``, and the controls
and applied forces of every ``mj_step`` call the env made, recorded in an untimed pass), alternating
env episode
and raw replay so that load changes on a shared machine hit both alike, and prints:

* env steps/s and simulated physics steps/s through the env,
* raw ``mj_step`` steps/s,
* the Python time per env step, (env time - raw time) / env steps in microseconds (resets
  included, as they are in the ratio),
* their ratio (target: >= 0.90; Gymnasium's HumanoidStandup-v5, measured the same way in the
  same run as the last row, reaches about 0.95 on a quiet machine),
* wall time of 1000 episodes through the env (the walk issue's budget: <= 60 s on one core).

Usage: ``python benchmarks/env_step.py [ENV_ID ...] [--episodes N] [--rounds R]``
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time

import gymnasium as gym
import mujoco
import numpy as np

import lfd_gym
from lfd_gym.progress import progress

_STATE = mujoco.mjtState.mjSTATE_INTEGRATION  # the full state the physics integrates
_REFERENCE = "HumanoidStandup-v5"  # Gymnasium's own humanoid, the same measurement as a yardstick


class _RecordingMujoco:
    """Stands in for the ``mujoco`` module inside lfd_gym's env modules while recording: logs
    the controls and step count of every ``mj_step`` call, so the raw loop replays exactly."""

    def __init__(self, log: list) -> None:
        self._log = log

    def __getattr__(self, name: str):
        return getattr(mujoco, name)

    def mj_step(self, model, data, nstep: int = 1) -> None:
        self._log.append((data.ctrl.copy(), data.qfrc_applied.copy(), nstep))
        mujoco.mj_step(model, data, nstep)


def _record(env: gym.Env, actions: list, seeds: list[int]) -> list:
    """Full state at reset and every (ctrl, applied force, nstep) the env stepped (untimed)."""
    u = env.unwrapped
    modules = [
        m
        for name, m in sys.modules.items()
        if name.startswith("lfd_gym.envs.") and getattr(m, "mujoco", None) is mujoco
    ]
    episodes = []
    for seed in seeds:
        env.reset(seed=seed)
        state = np.empty(mujoco.mj_stateSize(u.model, _STATE))
        mujoco.mj_getState(u.model, u.data, state, _STATE)
        calls: list = []
        for m in modules:
            m.mujoco = _RecordingMujoco(calls)
        try:
            done, steps = False, 0
            while not done:
                _, _, terminated, truncated, _ = env.step(actions[steps % len(actions)])
                steps += 1
                done = terminated or truncated
        finally:
            for m in modules:
                m.mujoco = mujoco
        if not calls:  # an env that steps MuJoCo elsewhere (e.g. Gymnasium's): per-step ctrl
            raise RuntimeError("no mj_step calls were recorded")
        episodes.append((state, calls, steps))
    return episodes


def _record_gymnasium(env: gym.Env, actions: list, seeds: list[int]) -> list:
    """For Gymnasium's own envs: full reset state and the ctrl held during each step."""
    u = env.unwrapped
    episodes = []
    for seed in seeds:
        env.reset(seed=seed)
        state = np.empty(mujoco.mj_stateSize(u.model, _STATE))
        mujoco.mj_getState(u.model, u.data, state, _STATE)
        calls, done = [], False
        while not done:
            _, _, terminated, truncated, _ = env.step(actions[len(calls) % len(actions)])
            calls.append((u.data.ctrl.copy(), u.data.qfrc_applied.copy(), u.frame_skip))
            done = terminated or truncated
        episodes.append((state, calls, len(calls)))
    return episodes


def _env_episode(env: gym.Env, actions: list, seed: int) -> tuple[float, int]:
    """One episode through the env; return (seconds, env steps)."""
    steps = 0
    t0 = time.perf_counter()
    env.reset(seed=seed)
    done = False
    while not done:
        _, _, terminated, truncated, _ = env.step(actions[steps % len(actions)])
        steps += 1
        done = terminated or truncated
    return time.perf_counter() - t0, steps


def _raw_episode(model: mujoco.MjModel, data: mujoco.MjData, episode: tuple) -> float:
    """Replay one recorded episode with bare ``mj_step`` calls (same controls and forces)."""
    state, calls, _ = episode
    t0 = time.perf_counter()
    mujoco.mj_resetData(model, data)
    mujoco.mj_setState(model, data, state, _STATE)
    for ctrl, applied, nstep in calls:
        data.ctrl[:] = ctrl
        data.qfrc_applied[:] = applied
        mujoco.mj_step(model, data, nstep)
    return time.perf_counter() - t0


def bench(env_id: str, n_episodes: int, rounds: int, quiet: bool = False) -> dict[str, float]:
    """Alternate env episodes with raw replays of the same episodes; medians over rounds."""
    env = gym.make(env_id)
    u = env.unwrapped
    model = u.model
    data = mujoco.MjData(model)
    env.action_space.seed(0)
    actions = [env.action_space.sample() for _ in range(4096)]
    ratios, env_rates, raw_rates, step_rates, per_episode, python_us = [], [], [], [], [], []
    for r in progress(range(rounds), desc=env_id, unit="round", quiet=quiet, leave=False):
        seeds = [1000 * r + ep for ep in range(n_episodes)]
        record = _record if env_id.startswith("lfd_gym/") else _record_gymnasium
        episodes = record(env, actions, seeds)
        env_s = raw_s = 0.0
        steps = 0
        for seed, episode in zip(seeds, episodes, strict=True):
            seconds, n = _env_episode(env, actions, seed)
            env_s += seconds
            steps += n
            raw_s += _raw_episode(model, data, episode)
        assert steps == sum(e[2] for e in episodes)
        physics = sum(n for e in episodes for *_, n in e[1])  # lead-ins included
        env_rates.append(physics / env_s)
        raw_rates.append(physics / raw_s)
        ratios.append(raw_s / env_s)
        step_rates.append(steps / env_s)
        per_episode.append(env_s / n_episodes)
        python_us.append(1e6 * (env_s - raw_s) / steps)
    env.close()
    return {
        "env_steps_per_s": statistics.median(step_rates),
        "env_physics_steps_per_s": statistics.median(env_rates),
        "raw_physics_steps_per_s": statistics.median(raw_rates),
        "ratio": statistics.median(ratios),
        "python_us_per_step": statistics.median(python_us),
        "seconds_per_1000_episodes": 1000 * statistics.median(per_episode),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("env_ids", nargs="*", default=list(lfd_gym.ENV_IDS))
    parser.add_argument("--episodes", type=int, default=40, help="episodes per round")
    parser.add_argument("--rounds", type=int, default=5, help="alternating env/raw rounds")
    parser.add_argument(
        "--no-reference",
        action="store_true",
        help=f"skip Gymnasium's {_REFERENCE}, measured the same way for comparison",
    )
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    args = parser.parse_args()
    print(
        f"lfd-gym {lfd_gym.__version__}, mujoco {mujoco.__version__}; median of {args.rounds} "
        f"rounds of {args.episodes} episodes, random actions"
    )
    header = (
        f"{'env id':28s} {'env steps/s':>12s} {'env phys/s':>12s} {'raw phys/s':>12s} "
        f"{'py us/step':>10s} {'ratio':>6s} {'s/1000 ep':>10s}"
    )
    print(header)
    rows = [(env_id, args.episodes) for env_id in args.env_ids]
    if not args.no_reference:
        rows.append((_REFERENCE, 1))  # 1000-step episodes
    for env_id, n_episodes in rows:
        r = bench(env_id, n_episodes, args.rounds, args.quiet)
        print(
            f"{env_id:28s} {r['env_steps_per_s']:12.1f} {r['env_physics_steps_per_s']:12.0f} "
            f"{r['raw_physics_steps_per_s']:12.0f} {r['python_us_per_step']:10.1f} "
            f"{r['ratio']:6.3f} "
            f"{r['seconds_per_1000_episodes']:10.1f}"
        )


if __name__ == "__main__":
    main()
