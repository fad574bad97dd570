"""A task's shaping reference, built once from its supported demonstrations.

As the paper experiments build it (``baselines.experiments.subgoals.reference_and_scales``,
reused, not copied): ``n_demos`` supported demonstrations from ``demo_seed``
(``lfd_gym.demos.collect(..., supported=True)``), the medoid of their phase transfer sequences
(``reward_shaping.select_reference``, with the env's ``pts_config``) as the reference, and c^E,
c^T = 1 / median distance of the other demonstrations to it. The phase-likelihood shaping
fits its STARHMM on the same supported demonstrations, not on the medoid alone
(:func:`cached_phase_traces`, what the learning experiments pass it too). A task without a
teacher (no ``teaching_action``) has no supported demonstrations: its shaping cells are skipped
with that reason.
"""

from __future__ import annotations

import functools
from typing import Any

import numpy as np

__all__ = ["build_reference", "cached_phase_traces", "cached_reference"]


def build_reference(task: str, n_demos: int, demo_seed: int) -> dict[str, Any]:
    """``{"reference": (K, C) array or None, "scales": {...} or None, "reason": str or None,
    "info": {...}}`` for ``task``."""
    import gymnasium as gym

    import lfd_gym  # noqa: F401
    from baselines.experiments.subgoals import reference_and_scales

    env = gym.make(task)
    unwrapped = env.unwrapped
    env.close()
    if not hasattr(unwrapped, "teaching_action"):
        return {
            "reference": None,
            "scales": None,
            "reason": f"{task} has no teacher (no teaching_action), so no supported "
            "demonstrations to build a reference from",
            "info": {},
        }
    rows = getattr(unwrapped, "pts_config", None)
    supported, index, scales = reference_and_scales(task, rows, n_demos, demo_seed)
    return {
        "reference": np.asarray(supported[index].sensor_trace, dtype=np.float64),
        "scales": {k: float(v) for k, v in scales.items()},
        "reason": None,
        "info": {
            "reference_index": int(index),
            "n_demos": n_demos,
            "demo_seed": demo_seed,
            "successful_demos": int(sum(d.success for d in supported)),
        },
    }


@functools.lru_cache(maxsize=16)
def cached_reference(task: str, n_demos: int = 10, demo_seed: int = 0) -> dict[str, Any]:
    """:func:`build_reference`, memoised per process (for rl-zoo3's ``env_wrapper``)."""
    return build_reference(task, n_demos, demo_seed)


@functools.lru_cache(maxsize=16)
def cached_phase_traces(task: str, n_demos: int = 10, demo_seed: int = 0) -> list[np.ndarray]:
    """What the phase-likelihood shaping fits its STARHMM on: the whole-episode traces of the
    successful ones of ``n_demos`` supported demonstrations from ``demo_seed``
    (``baselines.experiments.subgoals.phase_traces``), memoised per process.

    Raises
    ------
    ValueError
        If ``task`` has no teacher (no supported demonstrations).
    """
    import gymnasium as gym

    import lfd_gym  # noqa: F401
    from baselines.experiments.subgoals import phase_traces
    from lfd_gym.demos import collect

    env = gym.make(task)
    has_teacher = hasattr(env.unwrapped, "teaching_action")
    env.close()
    if not has_teacher:
        raise ValueError(
            f"task {task!r} has no teacher (no teaching_action), so no supported demonstrations "
            "to fit a phase model on"
        )
    return phase_traces(collect(task, n_demos, demo_seed, supported=True))
