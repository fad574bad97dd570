"""The bimanual box-lift world (``lfd_gym/BoxLift-v0``) measured: the checks of issue 10.

Paper: *Towards Learning Hierarchical Skills for Multi-Phase Manipulation Tasks*, Section IV.
Writes into ``--out`` (default ``results/boxlift/``):

``demonstrations.csv``  The kinesthetic teacher's two demonstrations (right hand first, left
                        hand first) for ``--demo-seeds`` seeds each, default hold 15 s: success,
                        phase sequence, duration, MuJoCo warnings, the mean upward force of the
                        hands (palms, fingers) and of the table on the held box over its
                        last second (N).
``replay.csv``          One demonstrated action sequence replayed open loop with the box where
                        it was demonstrated and at ``--placements`` random placements.
``random.csv``          ``--random-episodes`` ten-second episodes of a uniformly random policy:
                        MuJoCo warnings, physics errors, steps in phase 4, highest box rise.
``objects.csv``         Per object: the right-first demonstration on ``--object-seeds`` seeds
                        (successes) and a one-hand push at the grasp height (tilt, slide).
``phase_<k>.png``       A rendered frame of each phase k = 1..5 (cameras "front" and "top"
                        side by side; the robot's right hand is on the left of both).

``demonstrations.png``  Phase label and box height against time for both demonstrations.
``summary.md``          The figures in one table; ``meta.json`` (command, seeds, revision).

Usage: ``MUJOCO_GL=egl python -m baselines.experiments.boxlift_world [--quiet]``
(about 6 min on one loaded core).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from itertools import groupby
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np
import pandas as pd
from tqdm import tqdm

import lfd_gym  # noqa: F401 - registers the ids
from baselines.results import atomic_write_text, write_meta
from lfd_gym.demos import collect
from lfd_gym.envs.box_lift import OBJECTS, TABLE_HEIGHT, phases_of

ENV_ID = "lfd_gym/BoxLift-v0"
SEQUENCES = {"right-first": "1234", "left-first": "1534"}


def _runs(labels: np.ndarray) -> str:
    return "".join(str(int(k)) for k, _ in groupby(labels))


def _warnings(env: gym.Env) -> int:
    """Total count of every MuJoCo warning type since the last reset."""
    return int(env.unwrapped.data.warning.number.sum())


def _episode(env: gym.Env, policy, **reset_kwargs) -> dict[str, Any]:
    """Run one episode; return its labels, support forces while lifted, warnings, info."""
    u = env.unwrapped
    obs, info = env.reset(**reset_kwargs)
    pose = info["object_pose"]
    labels, heights, support, done = [info["phase"]], [0.0], [], False
    step = 0
    while not done:
        obs, _, term, trunc, info = env.step(policy(step))
        step += 1
        done = term or trunc
        labels.append(info["phase"])
        heights.append(info["box_height"])
        if info["phase"] == 4:
            support.append(u.object_support_forces(by_part=True))
    return {
        "labels": np.array(labels),
        "heights": np.array(heights),
        "support": np.array(support).reshape(-1, 3),  # palms, fingers, table
        "warnings": _warnings(env),  # counts since the reset
        "info": info,
        "steps": step,
        "pose": pose,
    }


def demonstrations(n_seeds: int, progress: bool) -> pd.DataFrame:
    rows = []
    for demo in tqdm(SEQUENCES, desc="demonstrations", disable=not progress):
        env = gym.make(ENV_ID, supported=True, demonstration=demo)
        u = env.unwrapped
        for seed in range(n_seeds):
            r = _episode(env, lambda _s, u=u: u.teaching_action(), seed=seed)
            last = r["support"][-10:] if len(r["support"]) else np.full((1, 3), np.nan)
            rows.append({
                "demonstration": demo, "seed": seed, "success": bool(r["info"]["is_success"]),
                "phases": _runs(r["labels"]), "expected": SEQUENCES[demo],
                "steps": r["steps"], "duration_s": r["steps"] * u.dt,
                "mujoco_warnings": r["warnings"],
                "hands_support_N": float(last[:, :2].sum(axis=1).mean()),
                "palms_support_N": float(last[:, 0].mean()),
                "fingers_support_N": float(last[:, 1].mean()),
                "table_support_N": float(last[:, 2].mean()),
                "box_weight_N": OBJECTS["box"].mass * 9.81,
            })  # fmt: skip
    return pd.DataFrame(rows)


def replay(n_placements: int, seed: int, progress: bool) -> pd.DataFrame:
    """Replay the right-first demonstration of ``seed`` open loop (the paper, Section IV-A)."""
    demo = collect(ENV_ID, 1, seed, supported=True)[0]
    env = gym.make(ENV_ID, max_episode_steps=demo.n_steps)
    actions = demo.actions
    rows = []
    rng = np.random.default_rng(seed)
    seeds = [demo.seed] + [int(s) for s in rng.integers(1 << 30, size=n_placements)]
    for i, s in enumerate(tqdm(seeds, desc="open-loop replay", disable=not progress)):
        r = _episode(env, lambda k: actions[k], seed=s)
        x, y, yaw = r["pose"]
        rows.append({
            "placement": "demonstrated" if i == 0 else "random", "reset_seed": s,
            "x": x, "y": y, "yaw_deg": np.degrees(yaw),
            "success": bool(r["info"]["is_success"]), "phases": _runs(r["labels"]),
        })  # fmt: skip
    return pd.DataFrame(rows)


def random_policy(n_episodes: int, progress: bool) -> pd.DataFrame:
    env = gym.make(ENV_ID, max_episode_steps=100)  # ten-second episodes
    rows = []
    for ep in tqdm(range(n_episodes), desc="random policy", disable=not progress):
        env.action_space.seed(ep)
        r = _episode(env, lambda _s: env.action_space.sample(), seed=ep)
        rows.append({
            "episode": ep, "mujoco_warnings": r["warnings"],
            "physics_error": r["info"].get("physics_error", ""),
            "phase4_steps": int((r["labels"] == 4).sum()),
            "max_box_rise_m": float(r["heights"].max()),
            "phases_visited": "".join(sorted({str(int(p)) for p in r["labels"]})),
        })  # fmt: skip
    return pd.DataFrame(rows)


def _push(name: str) -> tuple[float, float]:
    """Push the object with the right hand at its grasp height; (tilt deg, slide m)."""
    o = OBJECTS[name]
    env = gym.make(ENV_ID, object=name)
    u = env.unwrapped
    env.reset(seed=0, options={"object_pose": (0.55, 0.0, 0.0)})
    z = TABLE_HEIGHT + o.grasp_height
    p0 = u.object_position()
    for target_y, n in ((-o.half_width - 0.08, 40), (-o.half_width + 0.10, 40)):
        target = np.array([0.50, target_y, z])
        for _ in range(n):
            a = np.array([0.0, 0.0, 0.0, 0.0, -1.0] * 2)
            a[:3] = np.clip((target - u.desired_poses()[0, :3]) / u.position_step, -0.5, 0.5)
            env.step(a)
    return float(np.degrees(u.object_tilt())), float(u.object_position()[1] - p0[1])


def objects(n_seeds: int, progress: bool) -> pd.DataFrame:
    rows = []
    for name in tqdm(OBJECTS, desc="objects", disable=not progress):
        demos = collect(ENV_ID, n_seeds, 0, supported=True, object=name)
        tilt, slide = _push(name)
        rows.append({
            "object": name, "description": OBJECTS[name].description,
            "lifts": int(sum(d.success for d in demos)), "of": n_seeds,
            "phases": " ".join(_runs(phases_of(d.observations)) for d in demos),
            "push_tilt_deg": tilt, "push_slide_m": slide,
        })  # fmt: skip
    return pd.DataFrame(rows)


def frames(out: str) -> dict[str, Any]:
    """A frame per phase (PNG) and the phase/height plot of both demonstrations."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    shown: dict[str, Any] = {}
    fig, axes = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    wanted = {"right-first": (1, 2, 3, 4), "left-first": (5,)}
    for demo in SEQUENCES:
        env = gym.make(ENV_ID, supported=True, demonstration=demo, hold_time=3.0,
                       render_mode="rgb_array", width=640, height=480)  # fmt: skip
        u = env.unwrapped
        top = mujoco.Renderer(u.model, 480, 640)
        r = _episode(env, lambda _s, u=u: u.teaching_action(), seed=0)
        labels = r["labels"]
        # the frame 0.5 s into each phase (2 s into the lift), or its last step if shorter
        chosen = {}
        for p in wanted[demo]:
            start = int(np.flatnonzero(labels == p)[0])
            end = start
            while end + 1 < len(labels) and labels[end + 1] == p:
                end += 1
            chosen[min(start + (20 if p == 4 else 5), end)] = p
        _, info = env.reset(seed=0)  # the same episode again (deterministic), rendered
        for step in range(1, len(labels)):
            _, _, _, _, info = env.step(u.teaching_action())
            if step in chosen:
                p = chosen[step]
                assert info["phase"] == p
                top.update_scene(u.data, camera="top")
                frame = np.concatenate([env.render(), top.render()], axis=1)
                plt.imsave(os.path.join(out, f"phase_{p}.png"), frame)
                shown[f"phase_{p}"] = {"demonstration": demo, "seed": 0, "step": step,
                                       "time_s": round(step * u.dt, 2)}  # fmt: skip
        t = np.arange(len(labels)) * u.dt
        axes[0].step(t, labels, where="post", label=demo)
        axes[1].plot(t, r["heights"] * 100, label=demo)
        top.close()
        env.close()
    axes[0].set_ylabel("phase (info)")
    axes[0].set_yticks([1, 2, 3, 4, 5])
    axes[1].set_ylabel("box rise (cm)")
    axes[1].set_xlabel("time (s)")
    axes[0].legend()
    axes[0].set_title("BoxLift-v0: the two kinesthetic demonstrations (seed 0, hold 3 s)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "demonstrations.png"), dpi=120)
    return shown


def _summary(dem: pd.DataFrame, rep: pd.DataFrame, rnd: pd.DataFrame, obj: pd.DataFrame) -> str:
    lines = ["# BoxLift-v0: the world's checks (issue 10)", ""]
    for demo, g in dem.groupby("demonstration", sort=False):
        ok = int((g.success & (g.phases == g.expected)).sum())
        lines.append(
            f"- {demo}: {ok}/{len(g)} seeds succeed through exactly {g.expected.iloc[0]}; "
            f"duration {g.duration_s.min():.1f}-{g.duration_s.max():.1f} s (hold 15 s); "
            f"MuJoCo warnings {int(g.mujoco_warnings.sum())}; held box: hands carry "
            f"{g.hands_support_N.mean():.2f} N (palms {g.palms_support_N.mean():.2f}, fingers "
            f"{g.fingers_support_N.mean():.2f}; weight {g.box_weight_N.iloc[0]:.2f} N), "
            f"table {g.table_support_N.mean():.2f} N"
        )
    same = rep[rep.placement == "demonstrated"].success.iloc[0]
    moved = rep[rep.placement == "random"]
    lines += [
        f"- open-loop replay: demonstrated placement {'succeeds' if same else 'fails'}; "
        f"{int(moved.success.sum())}/{len(moved)} random placements succeed",
        f"- random policy, {len(rnd)} ten-second episodes: MuJoCo warnings "
        f"{int(rnd.mujoco_warnings.sum())}, physics errors {int((rnd.physics_error != '').sum())}, "
        f"steps in phase 4: {int(rnd.phase4_steps.sum())}, highest box rise "
        f"{100 * rnd.max_box_rise_m.max():.2f} cm",
        "",
        "| object | lifts (right-first teacher) | push at grasp height: tilt (deg), slide (cm) |",
        "|---|---|---|",
    ]
    for _, r in obj.iterrows():
        lines.append(
            f"| {r.object} | {r.lifts}/{r.of} | {r.push_tilt_deg:.0f}, {100 * r.push_slide_m:.1f} |"
        )
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="results/boxlift")
    parser.add_argument("--demo-seeds", type=int, default=10)
    parser.add_argument("--placements", type=int, default=20)
    parser.add_argument("--random-episodes", type=int, default=200)
    parser.add_argument("--object-seeds", type=int, default=3)
    parser.add_argument("--replay-seed", type=int, default=0)
    parser.add_argument("--quiet", action="store_true")
    args = parser.parse_args()
    progress = not args.quiet and sys.stderr.isatty() and not os.environ.get("CI")
    t0 = time.perf_counter()
    os.makedirs(args.out, exist_ok=True)
    shown = frames(args.out)
    dem = demonstrations(args.demo_seeds, progress)
    rep = replay(args.placements, args.replay_seed, progress)
    rnd = random_policy(args.random_episodes, progress)
    obj = objects(args.object_seeds, progress)
    for name, df in (("demonstrations", dem), ("replay", rep), ("random", rnd), ("objects", obj)):
        atomic_write_text(os.path.join(args.out, f"{name}.csv"), df.to_csv(index=False))
    text = _summary(dem, rep, rnd, obj)
    atomic_write_text(os.path.join(args.out, "summary.md"), text)
    write_meta(
        args.out,
        seeds=sorted({*range(args.demo_seeds), *range(args.random_episodes), args.replay_seed}),
        wall_time_s=time.perf_counter() - t0,
        extra={"env_id": ENV_ID, "frames": shown, "mujoco": mujoco.__version__, **vars(args)},
    )
    print(text)


if __name__ == "__main__":
    main()
