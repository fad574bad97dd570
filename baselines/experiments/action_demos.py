"""Replay table of the action-space demonstrations (issue 20, item 1): ``results/demos/``.

For every id, ``lfd_gym.demos.action_demos`` turns the task's own demonstrator into actions of
the id's action space (``lfd_gym.action_space_demos``). This command replays them in both
conditions and says how much of the demonstration they carry:

* **teacher**: success of the demonstration itself (``collect(..., supported=True)``, the
  teacher doing the work; for ``AppleReach-v0``, which has no teacher in the physics, the
  follower in the supported condition, which only steadies the apple);
* **replay, demonstrated**: success of the actions replayed with the teacher present;
* **replay, learner**: success of the actions replayed in the learner's (unsupported)
  condition, the start a demo-started learner gets;
* **fidelity**: RMS, over the steps both have, of the distance between the replay's tracked
  quantity and the recorded trajectory (``lfd_gym.action_space_demos.tracked``): joint angles
  (deg) for the humanoid ids, the grasp site against the retargeted wrist path (mm) for the
  apple, the whole observation for the box (its units, mostly m), per condition.

    python -m baselines.experiments.action_demos            # writes results/demos/

Written by hand: a loop and a table (pandas writes the CSV).
"""

from __future__ import annotations

import numpy as np

import lfd_gym
from lfd_gym.action_space_demos import SOURCES, action_demos_with_references, tracked
from lfd_gym.progress import progress

__all__ = ["fidelity", "replay_table"]

#: Unit of each id's fidelity and the factor from the tracked quantity's SI unit.
_UNITS: dict[str, tuple[str, float]] = {
    "lfd_gym/SitUp-v0": ("deg", float(np.degrees(1.0))),
    "lfd_gym/Walk-v0": ("deg", float(np.degrees(1.0))),
    "lfd_gym/SitUpJoint-v0": ("deg", float(np.degrees(1.0))),
    "lfd_gym/WalkJoint-v0": ("deg", float(np.degrees(1.0))),
    "lfd_gym/AppleReach-v0": ("mm", 1000.0),
    "lfd_gym/BoxLift-v0": ("obs", 1.0),
}


def fidelity(env_id: str, observations: np.ndarray, reference: np.ndarray) -> float:
    """RMS over common steps of ``|tracked(observations) - reference|`` (in the id's unit).

    Parameters
    ----------
    env_id : str
    observations : array, shape (n_steps + 1, obs_dim)
        A replay's observations.
    reference : array, shape (m + 1, k)
        The recorded trajectory (``action_demos_with_references``).
    """
    got = tracked(env_id, observations)
    n = min(len(got), len(reference))
    dist = np.linalg.norm(got[:n] - reference[:n], axis=1)
    return float(np.sqrt(np.mean(dist**2)) * _UNITS[env_id][1])


def replay_table(n_episodes: int, seed: int, quiet: bool = False) -> list[dict]:
    """One row per id: teacher and replay successes, fidelity per condition (module docstring)."""
    rows = []
    for env_id in progress(lfd_gym.ENV_IDS, desc="ids", unit="id", quiet=quiet):
        row: dict = {"id": env_id.removeprefix("lfd_gym/"), "actions": SOURCES[env_id]}
        for condition in ("demonstrated", "learner"):
            demos, refs = action_demos_with_references(env_id, n_episodes, seed, condition)
            errs = [fidelity(env_id, d.observations, r) for d, r in zip(demos, refs, strict=True)]
            row[f"replay {condition}"] = int(demos.successes.sum())
            row[f"fidelity {condition}"] = float(np.mean(errs))
            row[f"fidelity {condition} max"] = float(np.max(errs))
            row["steps " + condition] = float(np.mean([d.n_steps for d in demos]))
        if env_id == "lfd_gym/AppleReach-v0":
            row["teacher"] = row["replay demonstrated"]
        else:
            from lfd_gym.demos import collect

            row["teacher"] = int(collect(env_id, n_episodes, seed, supported=True).successes.sum())
        row["unit"] = _UNITS[env_id][0]
        row["episodes"] = n_episodes
        rows.append(row)
    return rows


def main(argv: list[str] | None = None) -> None:
    """``python -m baselines.experiments.action_demos``: the replay table in ``results/demos``."""
    import argparse
    import os
    import time

    import pandas as pd

    from baselines.results import atomic_write_text, write_meta

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="results/demos")
    parser.add_argument("--episodes", type=int, default=10)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    rows = replay_table(args.episodes, args.seed, args.quiet)
    os.makedirs(args.out, exist_ok=True)
    table = pd.DataFrame(rows)
    table.to_csv(os.path.join(args.out, "replay.csv"), index=False)
    n = args.episodes
    lines = [
        "# Demonstrations in action space: how faithful a replay is",
        "",
        f"`lfd_gym.demos.action_demos(id, {n}, seed={args.seed}, condition)` per id: successes "
        f"of {n} episodes (teacher: the demonstration itself; replay: the action-space "
        "demonstration played in the demonstrated (supported) and the learner's (unsupported) "
        "condition); fidelity: RMS distance between the replay and the recorded trajectory "
        "(joint angles for the humanoid ids, grasp site to the retargeted wrist path for the "
        "apple, the observation for the box), mean [max] over the episodes. "
        "`lfd_gym/action_space_demos.py` says what the actions are.",
        "",
        "| id | actions | teacher | replay, demonstrated | replay, learner | "
        "fidelity, demonstrated | fidelity, learner |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        u = r["unit"]
        lines.append(
            f"| {r['id']} | {r['actions']} | {r['teacher']}/{n} | {r['replay demonstrated']}/{n} "
            f"| {r['replay learner']}/{n} | {r['fidelity demonstrated']:.2f} "
            f"[{r['fidelity demonstrated max']:.2f}] {u} | {r['fidelity learner']:.2f} "
            f"[{r['fidelity learner max']:.2f}] {u} |"
        )
    lines += [
        "",
        "Notes. WalkJoint-v0 and Walk-v0 in the demonstrated condition: the reactive leg "
        "controller drives the joints while supported and the action has no effect, so the "
        "replay is the demonstration (fidelity 0). BoxLift-v0: the teacher only computes the "
        "impedance-target changes (the physics has no teacher), so its actions replay the "
        "demonstration exactly in both conditions.",
        "",
    ]
    atomic_write_text(os.path.join(args.out, "replay.md"), "\n".join(lines))
    write_meta(
        args.out,
        seeds=[args.seed],
        wall_time_s=time.perf_counter() - t0,
        extra={"episodes": n, "ids": list(lfd_gym.ENV_IDS)},
    )
    print("\n".join(lines))


if __name__ == "__main__":
    main()
