"""A task's shaping reference, built from its demonstrations: the one home of that machinery.

Every user of a demonstration-based shaping, the learners (:class:`baselines.sb3.DemoShaping`),
the runner (``lfd-bench``, :mod:`baselines.bench`) and the paper experiments
(:mod:`baselines.experiments`) alike, imports it from here: ``n_demos`` supported demonstrations
from ``demo_seed`` (``lfd_gym.demos.collect(..., supported=True)``), the medoid of their phase
transfer sequences (``reward_shaping.select_reference``, with the env's ``pts_config``) as the
reference, and c^E, c^T = 1 / median distance of the other demonstrations to it
(:func:`reference_and_scales`, :func:`medoid_and_scales`, :func:`build_reference`). The
phase-likelihood shaping fits its STARHMM on the same supported demonstrations, not on the medoid
alone (:func:`phase_traces`, :func:`cached_phase_traces`). ``AppleReach-v0`` has no teacher in
its physics (no ``teaching_action``); its demonstrations are the human wrist paths of
``lfd_gym.human_demos``, replayed through the env as its Cartesian commands in the supported
condition (``lfd_gym.demos.action_demos(task, n, seed, condition="demonstrated")``, the apple
steadied), whose sensor traces serve as the supported demonstrations'
(:func:`supported_demonstrations`). A task with neither (a Gymnasium MuJoCo id) has no
supported demonstrations: :func:`build_reference` says so instead.

Why here, in ``baselines`` and not in ``reward_shaping`` or ``lfd_gym``: building a reference
joins the demonstrations (``lfd_gym.demos``) to the shaping's reference selection and distances
(``reward_shaping``), and neither of those packages imports the other; putting it in either would
make one depend on the other. This module sits at the bottom of ``baselines``: it imports only
``lfd_gym``, ``reward_shaping``, NumPy and Gymnasium, never a learner, the runner or an
experiment, so that all three can import it without a circle (``tests/baselines/test_layering.py``).
What needs a learner, the reference of a Gymnasium MuJoCo task demonstrated by a policy trained
for it, stays with the runner (``baselines.bench.reference.build_foreign_reference``).
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from typing import Any

import numpy as np

from lfd_gym.demos import DemoSet, action_demos, collect
from reward_shaping import dtw_channel_sum, euclidean_index, select_reference
from reward_shaping.reference import as_pts_config

__all__ = [
    "NO_DEMONSTRATIONS",
    "build_reference",
    "cached_phase_traces",
    "cached_reference",
    "euclidean_distance",
    "medoid_and_scales",
    "medoid_record",
    "phase_demos",
    "phase_traces",
    "reference_and_scales",
    "supported_demonstrations",
]

#: Why a task without a teacher and without human demonstrations gets no reference.
NO_DEMONSTRATIONS = (
    "{task} has no teacher (no teaching_action) and no human demonstrations, so no supported "
    "demonstrations to build a reference from"
)


def _has_teacher(task: str) -> bool:
    import gymnasium as gym

    import lfd_gym  # noqa: F401

    env = gym.make(task)
    has = hasattr(env.unwrapped, "teaching_action")
    env.close()
    return has


def supported_demonstrations(task: str, n_demos: int, demo_seed: int) -> DemoSet | None:
    """The demonstrations a task's shaping references come from, or None if it has none.

    The teacher's supported demonstrations (``collect(task, n, seed, supported=True)``) where
    the task has a teacher; for an lfd-gym id without one (``AppleReach-v0``) the human
    demonstrations replayed through the env in the supported condition
    (``action_demos(task, n, seed, condition="demonstrated")``); None otherwise.
    """
    import lfd_gym

    if _has_teacher(task):
        return collect(task, n_demos, demo_seed, supported=True)
    if task in lfd_gym.REGISTERED_IDS:
        return action_demos(task, n_demos, demo_seed, condition="demonstrated")
    return None


def euclidean_distance(current: np.ndarray, reference: np.ndarray) -> float:
    """The sum of Eq. (5): g^E = 1 / (1 + c d)  =>  d = (1 / g - 1) / c with c = 1."""
    return 1.0 / euclidean_index(current, reference, 1.0) - 1.0


def reference_and_scales(
    env_id: str, pts_rows: Sequence[tuple[int, int, str]] | None, n_supported: int, seed: int
) -> tuple[DemoSet, int, dict[str, float]]:
    """Supported demonstrations, the medoid reference's index, and the scales c^E and c^T.

    c = 1 / median distance of the non-reference supported demonstrations to the reference, so
    the median supported demonstration scores g = 0.5 (the paper gives no value). ``pts_rows``
    None (a task without Table I rows, such as the box lift) uses the PTS module's default
    windows, as the shaping wrappers do.
    """
    supported = supported_demonstrations(env_id, n_supported, seed)
    if supported is None:
        raise ValueError(NO_DEMONSTRATIONS.format(task=env_id))
    ref_index, scales = medoid_and_scales(supported, pts_rows)
    return supported, ref_index, scales


def medoid_and_scales(
    demos: DemoSet,
    pts_rows: Sequence[tuple[int, int, str]] | None = None,
    *,
    all_count: bool = False,
) -> tuple[int, dict[str, float]]:
    """The medoid reference's index among ``demos`` and the scales c^E and c^T.

    The reference is ``select_reference``'s medoid of the phase transfer sequences of the
    successful demonstrations (of all of them with ``all_count``: the demonstrations of a
    policy on a task without a success test); c = 1 / median distance (Eq. (5)'s sum, Eq. (6)'s
    DTW) of the other demonstrations to it.
    """
    config = as_pts_config(pts_rows)
    candidates = [(d.sensor_trace, True) for d in demos] if all_count else demos
    ref_index = select_reference(candidates, config=config)
    reference = demos[ref_index].sensor_trace
    others = [d.sensor_trace for i, d in enumerate(demos) if i != ref_index]
    scales = {
        "c_euclidean": 1.0 / float(np.median([euclidean_distance(t, reference) for t in others])),
        "c_time_warping": 1.0 / float(np.median([dtw_channel_sum(t, reference) for t in others])),
    }
    return ref_index, scales


def phase_demos(supported: DemoSet) -> list[Any]:
    """The demonstrations a phase model is fitted on: the successful supported ones (all of
    them if none succeeded), as ``reward_shaping.PhaseLikelihoodShaping`` chooses them."""
    return [d for d in supported if d.success] or list(supported)


def phase_traces(supported: DemoSet) -> list[np.ndarray]:
    """Whole-episode sensor traces (``full_trace``: from ``reset``, as the wrapper's filter sees
    them) of :func:`phase_demos`: the ``reference`` of the phase-likelihood reward in the
    learning experiments and in ``lfd-bench``, so that both fit the same STARHMM."""
    return [np.asarray(d.full_trace, dtype=np.float64) for d in phase_demos(supported)]


def build_reference(task: str, n_demos: int, demo_seed: int) -> dict[str, Any]:
    """``{"reference": (K, C) array or None, "scales": {...} or None, "reason": str or None,
    "info": {...}}`` for ``task``."""
    import gymnasium as gym

    import lfd_gym  # noqa: F401

    env = gym.make(task)
    unwrapped = env.unwrapped
    env.close()
    supported = supported_demonstrations(task, n_demos, demo_seed)
    if supported is None:
        return {
            "reference": None,
            "scales": None,
            "reason": NO_DEMONSTRATIONS.format(task=task),
            "info": {},
        }
    index, scales = medoid_and_scales(supported, getattr(unwrapped, "pts_config", None))
    extra = {} if supported.source is None else {"demonstrations": supported.source}
    return medoid_record(
        supported, index, scales, successful_demos=int(sum(d.success for d in supported)),
        **extra,
    )  # fmt: skip


def medoid_record(demos: Any, index: int, scales: dict[str, float], **info: Any) -> dict:
    """The reference dict of ``demos``' medoid ``index`` with c^E, c^T and extra ``info``."""
    return {
        "reference": np.asarray(demos[index].sensor_trace, dtype=np.float64),
        "scales": {k: float(v) for k, v in scales.items()},
        "reason": None,
        "info": {
            "reference_index": int(index),
            "n_demos": len(demos),
            "demo_seed": demos.seed,
            **info,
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
    (:func:`phase_traces`), memoised per process.

    Raises
    ------
    ValueError
        If ``task`` has no supported demonstrations (:func:`supported_demonstrations`).
    """
    supported = supported_demonstrations(task, n_demos, demo_seed)
    if supported is None:
        raise ValueError(
            f"task {task!r} has no teacher (no teaching_action) and no human demonstrations, so "
            "no supported demonstrations to fit a phase model on"
        )
    return phase_traces(supported)
