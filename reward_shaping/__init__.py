"""Reward shaping from demonstrations: change scores, phase transfer sequences, distances, wrappers.

Implements Section III of the phase transfer sequence paper: the sub-goal rewards of Eqs. (2)-(4)
with the Euclidean (Eq. (5)), time-warping (Eq. (6)) and phase-transfer-sequence LCS (Eq. (7))
sub-goal values, and the multi-phase paper's STARHMM phase-likelihood value
(:mod:`reward_shaping.starhmm`), as Gymnasium wrappers over the sensor-trace contract
(``env.unwrapped.sensor_names``, ``info["sensor_trace"]``).

Use :func:`make` to wrap an env by name::

    env = reward_shaping.make("pts-lcs", gym.make("lfd_gym/SitUp-v0"), reference=demo)

The phase transfer sequence itself (``phase_transfer_sequence``, ``IncrementalPTS``,
``PTSConfig``, ``SITUP_PTS_CONFIG``, ``WALK_PTS_CONFIG``) lives in :mod:`reward_shaping.pts` and
is re-exported here on first access.
"""

from __future__ import annotations

import importlib
from typing import Any

import gymnasium as gym

from reward_shaping.distances import (
    DTWRows,
    dtw_channel_sum,
    dtw_distance,
    euclidean_index,
    time_warping_index,
)
from reward_shaping.lcs import LabelCoder, g_pts, lcs_length
from reward_shaping.reference import as_trace, select_reference
from reward_shaping.wrappers import (
    MODES,
    EuclideanShaping,
    NoShaping,
    PhaseLikelihoodShaping,
    PTSLCSShaping,
    SubgoalShaping,
    TimeWarpingShaping,
)

#: Shaping names accepted by :func:`make`, mapped to their wrapper classes. A new shaping is one
#: line here (and a :class:`SubgoalShaping` subclass).
SHAPINGS: dict[str, type[SubgoalShaping]] = {
    "none": NoShaping,
    "pts-lcs": PTSLCSShaping,
    "euclidean": EuclideanShaping,
    "time-warping": TimeWarpingShaping,
    "phase-likelihood": PhaseLikelihoodShaping,
}

_PTS_NAMES = (
    "IncrementalPTS",
    "PTSConfig",
    "SITUP_PTS_CONFIG",
    "WALK_PTS_CONFIG",
    "phase_transfer_sequence",
)

__all__ = [
    "MODES",
    "SHAPINGS",
    "DTWRows",
    "EuclideanShaping",
    "LabelCoder",
    "NoShaping",
    "PTSLCSShaping",
    "PhaseLikelihoodShaping",
    "SubgoalShaping",
    "TimeWarpingShaping",
    "as_trace",
    "dtw_channel_sum",
    "dtw_distance",
    "euclidean_index",
    "g_pts",
    "lcs_length",
    "make",
    "select_reference",
    "time_warping_index",
    *_PTS_NAMES,
]


def make(name: str, env: gym.Env, reference: Any = None, **kwargs: Any) -> SubgoalShaping:
    """Wrap ``env`` with the shaping called ``name``.

    Parameters
    ----------
    name : str
        One of :data:`SHAPINGS`: ``"none"``, ``"pts-lcs"``, ``"euclidean"``, ``"time-warping"``,
        ``"phase-likelihood"``.
    env : gymnasium.Env
        Env following the sensor-trace contract.
    reference : demonstration or array, shape (K, C), or None
        The reference trial (an object with ``.sensor_trace``, e.g. ``lfd_gym.demos.Demo``, or a
        trace array); required by every shaping but ``"none"``. ``"phase-likelihood"`` also
        takes a ``DemoSet`` (or list of demonstrations) or a fitted ``STARHMM``.
    **kwargs
        The wrapper's keyword arguments (``mode``, ``gamma``, ``scale``, and ``c`` or ``config``);
        an argument the wrapper does not take raises ``TypeError``.

    Returns
    -------
    SubgoalShaping
        The wrapped env.

    Raises
    ------
    ValueError
        If ``name`` is unknown (the message lists the valid names).
    """
    try:
        cls = SHAPINGS[name]
    except (KeyError, TypeError):
        raise ValueError(
            f"unknown shaping name {name!r}; valid names: {', '.join(sorted(SHAPINGS))}"
        ) from None
    return cls(env, reference, **kwargs)


def __getattr__(name: str) -> Any:
    if name in _PTS_NAMES:
        return getattr(importlib.import_module("reward_shaping.pts"), name)
    raise AttributeError(f"module 'reward_shaping' has no attribute {name!r}")
