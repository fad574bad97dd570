"""What every task's physics loop shares: instability warnings, the action check, exact copies.

A physics blow-up must end an episode cleanly (truncation with ``info["physics_error"]``), never
crash a sweep: MuJoCo counts its instability warnings in ``data.warning.number`` (and resets the
state itself on a bad ``qpos``/``qvel``/``qacc``), so each env keeps a view of those counters and
asks :func:`instability_error` after a step. Both run on every ``env.step``, so they avoid numpy
calls on tiny arrays (hand-written for speed: ``benchmarks/env_step.py``).

For the same speed every env keeps views of the ``MjData`` arrays its step reads and writes;
:class:`ExactCopy` rebuilds them on a pickled or deep-copied env, so that the copy continues
exactly as the original would.
"""

from __future__ import annotations

import copy
from typing import Any

import mujoco
import numpy as np
from gymnasium import spaces

__all__ = [
    "INSTABILITY_WARNINGS",
    "WARNING_SLICE",
    "ExactCopy",
    "check_box_action",
    "check_horizon",
    "instability_error",
    "refuse_kwargs",
]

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


def check_horizon(horizon: object) -> int:
    """A v1 env's ``horizon`` (steps to which a success is paid) as an int, else ``ValueError``.

    >>> check_horizon(400)
    400
    """
    if isinstance(horizon, bool) or not isinstance(horizon, int | np.integer) or horizon < 1:
        raise ValueError(f"horizon must be a positive int (steps), got {horizon!r}")
    return int(horizon)


def refuse_kwargs(kwargs: dict, names: set[str], owner: str) -> None:
    """``TypeError`` naming the ``kwargs`` among ``names`` that ``owner`` no longer takes."""
    retired = sorted(names & set(kwargs))
    if retired:
        raise TypeError(f"{owner} has no {retired}")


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


class ExactCopy:
    """Mixin of the lfd-gym ``MujocoEnv`` classes: ``pickle`` and ``copy.deepcopy`` are exact.

    A copy, of a fresh env or in the middle of an episode, continues exactly as the original
    would: the same observations, rewards, flags and infos (``sensor_trace`` included), bit for
    bit, for the same actions (``tests/envs/test_copy.py``). Three things make that so:

    * **Views of MjData.** For step speed an env keeps numpy views of the ``MjData`` (and
      ``MjModel``) arrays its step reads and writes (``data.qpos``, ``data.sensordata``, a body's
      row of ``data.xpos``, the warning counters, ...). MuJoCo copies ``MjData`` whole (state,
      warm start, contacts, constraint forces, warning counters; ``mj_copyData``), but numpy
      copies a view into a detached array: a copy would write its controls into, and read its
      sensors from, arrays that no ``mj_step`` of its own ``MjData`` touches. So the views are
      made by one hook, :meth:`_mj_views` (``{attribute name: view}``), set by
      :meth:`_bind_views` (in the constructor), left out of the pickled state and rebuilt on the
      copy's ``MjData`` in ``__setstate__``.
    * **The generator.** ``np_random`` is created (unseeded, as Gymnasium would on first use)
      before the state is taken, so that the copy of a fresh env draws exactly what the
      original will, also on an unseeded ``reset()`` (Gymnasium's own pickle test).
    * **The renderer.** Open viewers hold OpenGL contexts, which cannot be copied: the copy
      gets the renderer (camera and options, on its own model and data) without them and opens
      its own at its first ``render()``.

    ``copy.deepcopy`` goes through the same ``__getstate__``/``__setstate__``.
    """

    _view_names: tuple[str, ...] = ()

    def _mj_views(self) -> dict[str, Any]:
        """The cached views of ``self.data`` / ``self.model`` arrays, by attribute name."""
        return {}

    def _bind_views(self) -> None:
        """Set the attributes of :meth:`_mj_views` (in the constructor and after a copy)."""
        views = self._mj_views()
        self.__dict__.update(views)
        self._view_names = tuple(views)

    def __getstate__(self) -> dict[str, Any]:
        self.np_random  # noqa: B018 (creates the generator if there is none yet)
        state = self.__dict__.copy()
        for name in self._view_names:
            state.pop(name, None)
        renderer = state.get("mujoco_renderer")
        if renderer is not None and (
            getattr(renderer, "_viewers", None) or getattr(renderer, "viewer", None) is not None
        ):
            renderer = copy.copy(renderer)  # shares model and data: the copy's after unpickling
            renderer._viewers = {}
            renderer.viewer = None
            state["mujoco_renderer"] = renderer
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._bind_views()
