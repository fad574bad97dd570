"""What every task's physics loop shares: MuJoCo's instability warnings and the action check.

A physics blow-up must end an episode cleanly (truncation with ``info["physics_error"]``), never
crash a sweep: MuJoCo counts its instability warnings in ``data.warning.number`` (and resets the
state itself on a bad ``qpos``/``qvel``/``qacc``), so each env keeps a view of those counters and
asks :func:`instability_error` after a step. Both run on every ``env.step``, so they avoid numpy
calls on tiny arrays (hand-written for speed: ``benchmarks/env_step.py``).
"""

from __future__ import annotations

import mujoco
import numpy as np
from gymnasium import spaces

__all__ = ["INSTABILITY_WARNINGS", "WARNING_SLICE", "check_box_action", "instability_error"]

#: The warnings that mean the simulation is no longer physical.
INSTABILITY_WARNINGS = (
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADQVEL,
    mujoco.mjtWarning.mjWARN_BADQACC,
    mujoco.mjtWarning.mjWARN_BADCTRL,
)
#: They are contiguous in mjtWarning, so one slice of ``data.warning.number`` holds them all.
WARNING_SLICE = slice(int(INSTABILITY_WARNINGS[0]), int(INSTABILITY_WARNINGS[-1]) + 1)


def instability_error(counts: np.ndarray, time: float) -> str | None:
    """Name the first instability warning counted in ``counts`` (a view of
    ``data.warning.number[WARNING_SLICE]``), or None when there is none.

    >>> instability_error(np.array([0, 0, 0, 0]), 0.1) is None
    True
    >>> instability_error(np.array([0, 2, 0, 0]), 0.1)
    'MuJoCo mjWARN_BADQVEL (t=0.1000 s after the reset)'
    """
    values = counts.tolist()
    if not any(values):
        return None
    w = INSTABILITY_WARNINGS[next(i for i, c in enumerate(values) if c)]
    return f"MuJoCo {mujoco.mjtWarning(w).name} (t={time:.4f} s after the reset)"


def check_box_action(action: object, space: spaces.Box) -> np.ndarray:
    """``action`` as float64 if it lies in ``space`` (a ``Box(-1, 1)``), else ``ValueError``.

    Finite numbers of the space's shape within [-1, 1] (NaN fails the bound test); nothing is
    clipped. The error names the action and the space.
    """
    arr = np.asarray(action)
    if arr.shape == space.shape and arr.dtype.kind in "iuf":
        # Python numbers: cheaper than two numpy reductions on a few entries; NaN fails.
        if all(-1.0 <= v <= 1.0 for v in arr.ravel().tolist()):
            return arr.astype(np.float64)
    if arr.shape != space.shape:
        raise ValueError(f"action of shape {arr.shape} does not match the action space {space}")
    raise ValueError(f"action {action!r} is not an element of the action space {space}")
