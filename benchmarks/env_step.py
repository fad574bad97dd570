"""Environment throughput against raw MuJoCo physics on the same model, measured side by side.

For every id in ``lfd_gym.ENV_IDS`` (or those given on the command line) this runs whole episodes
through ``env.step`` (keyframe or random actions, sensor recording included, resets included) and
the same episodes again through a bare ``mujoco.mj_step(model, data, frame_skip)`` loop on the
env's model (same reset states, the joint targets the env held at the end of each step, the
same number of physics steps), alternating the two in rounds, and prints:

* env steps/s and simulated physics steps/s through the env,
* raw ``mj_step`` steps/s,
* their ratio (target: >= 0.90; Gymnasium's HumanoidStandup-v5 reaches about 0.95),
* wall time of 1000 episodes through the env (the walk issue's budget: <= 60 s on one core).

Usage: ``python benchmarks/env_step.py [ENV_ID ...] [--episodes N] [--rounds R]``
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym
import mujoco

import lfd_gym


def _env_round(env: gym.Env, n_episodes: int, seed: int, record: bool = False):
    """Run ``n_episodes`` through the env; return (seconds, env steps, physics steps, episodes).

    With ``record``, also return per episode the reset state and the joint targets after each
    step, so that the raw loop can replay the same motion.
    """
    env.action_space.seed(seed)
    actions = [env.action_space.sample() for _ in range(4096)]
    u = env.unwrapped
    steps = 0
    episodes = []
    t0 = time.perf_counter()
    for ep in range(n_episodes):
        env.reset(seed=seed + ep)
        if record:
            episodes.append((u.data.qpos.copy(), u.data.qvel.copy(), []))
        done = False
        while not done:
            _, _, terminated, truncated, _ = env.step(actions[steps % len(actions)])
            steps += 1
            done = terminated or truncated
            if record:
                episodes[-1][2].append(u.data.ctrl.copy())
    seconds = time.perf_counter() - t0
    return seconds, steps, steps * u.frame_skip, episodes


def _raw_round(model: mujoco.MjModel, episodes: list, frame_skip: int) -> tuple[float, int]:
    """Replay the recorded episodes with bare ``mj_step(model, data, frame_skip)`` calls."""
    data = mujoco.MjData(model)
    n = 0
    t0 = time.perf_counter()
    for qpos, qvel, ctrls in episodes:
        mujoco.mj_resetData(model, data)
        data.qpos[:] = qpos
        data.qvel[:] = qvel
        for ctrl in ctrls:
            data.ctrl[:] = ctrl
            mujoco.mj_step(model, data, frame_skip)
            n += frame_skip
    return time.perf_counter() - t0, n


def bench(env_id: str, n_episodes: int, rounds: int) -> dict[str, float]:
    env = gym.make(env_id)
    u = env.unwrapped
    model = u.model
    env_rates, raw_rates, step_rates, per_episode = [], [], [], []
    for r in range(rounds):
        seed = 1000 * r
        *_, episodes = _env_round(env, n_episodes, seed, record=True)
        seconds, steps, physics, _ = _env_round(env, n_episodes, seed)
        raw_seconds, raw_physics = _raw_round(model, episodes, u.frame_skip)
        assert raw_physics == physics
        env_rates.append(physics / seconds)
        raw_rates.append(raw_physics / raw_seconds)
        step_rates.append(steps / seconds)
        per_episode.append(seconds / n_episodes)
    env.close()
    env_rate = statistics.median(env_rates)
    raw_rate = statistics.median(raw_rates)
    return {
        "env_steps_per_s": statistics.median(step_rates),
        "env_physics_steps_per_s": env_rate,
        "raw_physics_steps_per_s": raw_rate,
        "ratio": statistics.median(e / w for e, w in zip(env_rates, raw_rates, strict=True)),
        "seconds_per_1000_episodes": 1000 * statistics.median(per_episode),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("env_ids", nargs="*", default=list(lfd_gym.ENV_IDS))
    parser.add_argument("--episodes", type=int, default=40, help="episodes per round")
    parser.add_argument("--rounds", type=int, default=5, help="alternating env/raw rounds")
    args = parser.parse_args()
    print(
        f"lfd-gym {lfd_gym.__version__}, mujoco {mujoco.__version__}; median of {args.rounds} "
        f"rounds of {args.episodes} episodes, random actions"
    )
    header = (
        f"{'env id':28s} {'env steps/s':>12s} {'env phys/s':>12s} {'raw phys/s':>12s} "
        f"{'ratio':>6s} {'s/1000 ep':>10s}"
    )
    print(header)
    for env_id in args.env_ids:
        r = bench(env_id, args.episodes, args.rounds)
        print(
            f"{env_id:28s} {r['env_steps_per_s']:12.1f} {r['env_physics_steps_per_s']:12.0f} "
            f"{r['raw_physics_steps_per_s']:12.0f} {r['ratio']:6.3f} "
            f"{r['seconds_per_1000_episodes']:10.1f}"
        )


if __name__ == "__main__":
    main()
