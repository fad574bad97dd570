"""Env cards of the leaderboard site: what the code cannot say about a task, written once as data.

:func:`env_facts` reads what the code does say (the spaces, the time limit and control period, the
sensor channels, the ``reward_<term>`` keys of a step, and the ``## Rewards``, ``## Episode End``
and ``## Description`` sections of the env class's docstring, which is the task's manual); the
:data:`CARDS` below add the rest: the task in a sentence, the teacher's support, the paper, its
table or figure, and which of our ``results/`` folders reproduces it. A foreign id (any
Gymnasium env the runner accepts) gets the generated facts and no card.
"""

from __future__ import annotations

import inspect
import re
from dataclasses import dataclass, field, replace
from typing import Any

__all__ = ["CARDS", "PAPERS", "EnvCard", "Reproduction", "docstring_sections", "env_facts"]

#: The papers (``../shared/papers/<file>`` in the project's workspace): key -> (title, short name).
PAPERS: dict[str, tuple[str, str]] = {
    "pts": (
        "Phase Transfer Sequence Learning for Humanoids' Whole Body Motor Control in "
        "Nonstationary Environments",
        "phase transfer sequence (humanoid)",
    ),
    "starhmm": (
        "Towards Learning Hierarchical Skills for Multi-Phase Manipulation Tasks",
        "multi-phase STARHMM + REPS (bimanual)",
    ),
    "apple": (
        "Integrating Simulation with Robotic Learning from Demonstration",
        "simulation-then-hardware LfD (apple)",
    ),
}


@dataclass(frozen=True)
class Reproduction:
    """One of our reproductions: a Markdown table under ``results/`` and what it reproduces.

    Attributes
    ----------
    path : str
        Relative to the results root (the folder holding the leaderboard's folder), e.g.
        ``"situp_table4/table4.md"``.
    what : str
        The paper's table or figure it sets beside ours, e.g. ``"Table IV"``.
    """

    path: str
    what: str


@dataclass(frozen=True)
class EnvCard:
    """The hand-written part of a task's card.

    Attributes
    ----------
    summary : str
        The task in one or two sentences.
    supported : str
        The teacher's support (``supported=True``), or why there is none.
    paper : str
        A :data:`PAPERS` key.
    paper_results : str
        What the paper reports for the task (its table or figure and protocol).
    reproductions : tuple of Reproduction
        Our committed reproductions of it.
    """

    summary: str
    supported: str
    paper: str
    paper_results: str
    reproductions: tuple[Reproduction, ...] = field(default_factory=tuple)


_SITUP_SUPPORT = (
    "A teacher lifts the robot by both lower arms while the shoulder and hip pitch joints "
    "are freed and the torso pitch is compliant (Section IV of the paper); the robot's "
    "``teaching_action()`` is what it does meanwhile. The leaderboard's shapings take their "
    "reference from 10 such demonstrations."
)
_WALK_SUPPORT = (
    "A teacher holds both lower arms, carries part of the weight, leads the robot forward "
    "and pulls one arm up at a time; a reactive leg controller feels each pull in the "
    "shoulder force-torque sensors and steps with the opposite leg (the action has no effect)."
)

CARDS: dict[str, EnvCard] = {
    "lfd_gym/SitUp-v0": EnvCard(
        summary="A child-sized humanoid lying on a bed, ankles strapped, must sit up by "
        "t = 1.2 s by choosing one of three keyframes at t = 0.0 and 0.6 s: the paper's "
        "tabular-Q protocol.",
        supported=_SITUP_SUPPORT,
        paper="pts",
        paper_results="Table IV: episodes of Q-learning to 3 consecutive successes (40 at "
        "most), 10 runs per reward (none, phase transfer sequence, Euclidean, time warping); "
        "Table I: the RSST windows; Fig. 8: sub-goal separation.",
        reproductions=(
            Reproduction("situp_table4/table4.md", "Table IV (learning speed)"),
            Reproduction("situp_subgoals/subgoals.md", "Fig. 8 (sub-goal rewards)"),
        ),
    ),
    "lfd_gym/SitUpJoint-v0": EnvCard(
        summary="The sit-up scene with continuous joint-position targets for the nine "
        "sagittal joints at 50 Hz (deep RL): sit up within 1.2 s, dense or sparse reward.",
        supported=_SITUP_SUPPORT,
        paper="pts",
        paper_results="None for this id: the paper learns the sit-up with keyframes "
        "(SitUp-v0); this is our continuous-action variant of the same scene and success test.",
        reproductions=(Reproduction("situp_subgoals/subgoals.md", "Fig. 8 (sub-goal rewards)"),),
    ),
    "lfd_gym/Walk-v0": EnvCard(
        summary="The child humanoid stands and must walk its head into a goal cell "
        "0.3-0.45 m ahead within 1.6 s by choosing one of three keyframes at t = 0.0, 0.4, "
        "0.8 and 1.2 s (24-cell head-position state): the paper's walk protocol.",
        supported=_WALK_SUPPORT,
        paper="pts",
        paper_results="Section IV-A2: episodes of Q-learning to 3 consecutive successes "
        "(1000 at most), 10 runs, phase transfer sequence vs. no sub-goal reward; Fig. 12: "
        "sub-goal separation.",
        reproductions=(
            Reproduction("walk_learning/table.md", "Section IV-A2 (learning speed)"),
            Reproduction("walk_subgoals/subgoals.md", "Fig. 12 (sub-goal rewards)"),
        ),
    ),
    "lfd_gym/WalkJoint-v0": EnvCard(
        summary="The walk scene with continuous joint-position targets for the eleven leg "
        "and torso-roll joints at 50 Hz (deep RL): reach the goal cell upright within 1.6 s.",
        supported=_WALK_SUPPORT,
        paper="pts",
        paper_results="None for this id: the paper learns the walk with keyframes (Walk-v0); "
        "this is our continuous-action variant of the same scene, goal and fall test.",
        reproductions=(Reproduction("walk_subgoals/subgoals.md", "Fig. 12 (sub-goal rewards)"),),
    ),
    "lfd_gym/AppleReach-v0": EnvCard(
        summary="A six-axis industrial arm (Motoman UP6 size) with a two-finger gripper "
        "reaches to grasp an apple hanging from a tree by a breakable stem, with Cartesian "
        "velocity commands at 20 Hz; the apple's position is randomised.",
        supported="No teacher in the physics (``supported=True`` only steadies the apple): the "
        "paper's demonstrations are a person's wrist trajectories (``lfd_gym.human_demos``); "
        "moved to the robot and the apple and followed as Cartesian commands "
        "(``lfd_gym.demos.action_demos``) in the supported condition, their sensor traces give "
        "the shaping references.",
        paper="apple",
        paper_results="Table 1: % change of the costs (distance to goal and to the "
        "demonstration, acceleration) after 5000 PI² iterations in simulation, MSA and MCA; "
        "Table 2: the same on the 'hardware'.",
        reproductions=(
            Reproduction("apple/table1/table1.md", "Table 1 (simulation)"),
            Reproduction("apple/table2/table2.md", "Table 2 (hardware stage)"),
        ),
    ),
    "lfd_gym/BoxLift-v0": EnvCard(
        summary="Two 7-axis arms with five-fingered hands grasp a box too wide for one hand "
        "and lift it off a table (box at a random position and yaw); Cartesian impedance "
        "targets and finger closure at 10 Hz; the five contact phases are in info['phase'].",
        supported="Kinesthetic teaching: the teacher's scripted hands approach, grasp with "
        "one hand then the other (right-first 1→2→3→4 or left-first 1→5→3→4) and lift; "
        "``teaching_action()`` returns the demonstrated change of the targets.",
        paper="starhmm",
        paper_results="Section IV, Figs. 3-4: two kinesthetic demonstrations segmented into "
        "five phases by the STARHMM; REPS-learned primitives sequenced to lift the box.",
        reproductions=(Reproduction("boxlift/summary.md", "Section IV (the world's checks)"),),
    ),
}


_V1 = {
    "lfd_gym/WalkJoint-v1": "no forward credit kept through a fall, success upright and held "
    "for 0.2 s, progress zeroed by a fall, 2.0 s episodes",
    "lfd_gym/AppleReach-v1": "a staged non-negative reward (reach, orient, grasp), success worth "
    "the rest of the horizon, a lost fruit worth nothing and its progress 0",
    "lfd_gym/BoxLift-v1": "a staged non-negative reward following the contact phases (height "
    "counts only when grasped), success worth the rest of the horizon, a fall worth nothing",
}
for _id, _what in _V1.items():
    _v0 = CARDS[_id.replace("-v1", "-v0")]
    CARDS[_id] = replace(
        _v0,
        summary=f"{_v0.summary} v1 of the id: {_what} (the manual's Rewards and Episode End "
        "below; lfd_gym.exploits: no scripted trick beats the demonstrator on it).",
    )


def docstring_sections(obj: Any) -> dict[str, str]:
    """The ``## Heading`` sections of ``obj``'s docstring: heading -> text (stripped)."""
    doc = inspect.getdoc(obj) or ""
    parts = re.split(r"^## +(.+?)\s*$", doc, flags=re.M)
    return {parts[i]: parts[i + 1].strip() for i in range(1, len(parts) - 1, 2)}


def env_facts(env_id: str) -> dict[str, Any]:
    """What the code says about ``env_id``: spaces, timing, sensors, reward terms, manual sections.

    One ``gym.make(env_id)``, one reset and one step of a seeded random action (for the
    ``reward_<term>`` keys of ``info``).

    Returns
    -------
    dict
        ``class`` (module:name), ``observation_space``, ``action_space`` (their ``str``),
        ``max_episode_steps``, ``control_dt`` (s), ``sensor_dt`` (s or None),
        ``sensor_names``, ``reward_terms``, ``teacher`` (has ``teaching_action``), and
        ``description``, ``rewards``, ``episode_end`` (the docstring sections, "" if absent).
    """
    import gymnasium as gym

    import lfd_gym  # noqa: F401

    env = gym.make(env_id)
    try:
        u = env.unwrapped
        env.action_space.seed(0)
        env.reset(seed=0)
        _, _, _, _, info = env.step(env.action_space.sample())
        sections = docstring_sections(type(u))
        description = sections.get("Description", "").split("\n\n")[0]
        return {
            "class": f"{type(u).__module__}:{type(u).__name__}",
            "observation_space": str(env.observation_space),
            "action_space": str(env.action_space),
            "max_episode_steps": env.spec.max_episode_steps if env.spec else None,
            "control_dt": float(getattr(u, "dt", float("nan"))),
            "sensor_dt": getattr(u, "sensor_dt", None),
            "sensor_names": list(getattr(u, "sensor_names", ())),
            "reward_terms": sorted(k for k in info if k.startswith("reward_")),
            "teacher": hasattr(u, "teaching_action"),
            "description": description,
            "rewards": sections.get("Rewards", ""),
            "episode_end": sections.get("Episode End", ""),
        }
    finally:
        env.close()
