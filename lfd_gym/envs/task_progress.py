"""Graded task progress: how far an episode got towards the success test, in [0, 1].

Every lfd-gym id puts ``info["task_progress"]`` in its reset and step infos: a number in [0, 1]
that is 1 when the state meets the id's success test (for most ids exactly then) and falls
towards 0 as the state is as far from it as at the reset (each id's manual, "## Progress",
says which quantities it averages). A binary success rate scores a policy that almost lifts the
box as 0, like one that never moves; the progress of an episode's last step tells them apart.
``lfd_gym.scores`` normalises it between a random policy (0) and the task's demonstrator (1),
as D4RL normalises returns (Fu et al. 2020, "D4RL: Datasets for Deep Data-Driven Reinforcement
Learning", Section 5: ``100 * (score - random) / (expert - random)``, here without the 100).

Written here because it is each task's own definition; no library defines it.
"""

from __future__ import annotations

import math

__all__ = ["fraction_toward"]


def _outside(value: float, low: float, high: float) -> float:
    """Distance of ``value`` from the interval [low, high] (0 inside)."""
    return max(low - value, 0.0, value - high)


def fraction_toward(
    value: float, start: float, low: float = -math.inf, high: float = math.inf
) -> float:
    """How far ``value`` has come from ``start`` towards the interval [low, high], in [0, 1].

    ``1 - d(value) / d(start)``, with d the distance from the interval, clipped to [0, 1]: 1 inside
    the interval, 0 at (or beyond) the start's distance. A start already inside the interval
    gives 1 inside and 0 outside.
    """
    d = _outside(value, low, high)
    d0 = _outside(start, low, high)
    if d0 <= 0.0:
        return 1.0 if d <= 0.0 else 0.0
    return min(max(1.0 - d / d0, 0.0), 1.0)
