"""Choosing and reading the reference trial that the sub-goal rewards compare against.

The phase transfer sequence paper (Section IV-A) had a person pick the reference: out of 10
supported trials, "the best and smoothest trial". :func:`select_reference` replaces that choice by a
rule that needs no person: the medoid of the successful demonstrations under the LCS ratio of
Eq. (7), ``g^P = |LCS(O_r, O_c)| / |O_r|``, i.e. the demonstration whose phase transfer sequence
(PTS) the other successful demonstrations agree with most.

Everything here is the project's own (small) logic; the PTS comes from :mod:`reward_shaping.pts`
and the LCS from :mod:`reward_shaping.lcs` (rapidfuzz).
"""

from __future__ import annotations

import importlib
from collections.abc import Iterable
from typing import Any

import numpy as np

from reward_shaping.lcs import LabelCoder

__all__ = ["as_pts_config", "as_trace", "select_reference"]


def as_trace(reference: Any, name: str = "reference") -> np.ndarray:
    """Return a demonstration's sensor trace as a checked float64 array.

    Parameters
    ----------
    reference : object with ``.sensor_trace``, or array_like, shape (K, C)
        A demonstration (e.g. ``lfd_gym.demos.Demo``) or its trace.
    name : str
        The argument's name, for error messages.

    Returns
    -------
    array, shape (K, C)
        C-contiguous float64 (not copied if it already was); K >= 1, C >= 1, all finite.

    Raises
    ------
    ValueError
        If the trace is not 2-D with at least one sample and one channel, or holds NaN or inf.
    """
    trace = getattr(reference, "sensor_trace", reference)
    try:
        arr = np.ascontiguousarray(trace, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(
            f"{name} must be a demonstration with a .sensor_trace or an array of shape "
            f"(n_samples, n_channels), got {type(reference).__name__}"
        ) from None
    if arr.ndim != 2 or arr.shape[0] == 0 or arr.shape[1] == 0:
        raise ValueError(
            f"{name} must be a sensor trace of shape (n_samples >= 1, n_channels >= 1), "
            f"got shape {arr.shape}"
        )
    if np.isnan(arr).any():
        raise ValueError(f"{name} contains NaN; a sensor trace must be finite")
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} contains inf; a sensor trace must be finite")
    return arr


def as_pts_config(config: Any) -> Any:
    """Return ``config`` as a ``reward_shaping.pts.PTSConfig`` (or ``None``).

    Parameters
    ----------
    config : PTSConfig, iterable of rows, or None
        A ``PTSConfig`` or ``None`` (the PTS default) is returned as is; rows ``(w, n, label)`` or
        ``(w, n, label, name)``, one per channel as in Table I of the phase transfer sequence paper
        (the form an env may keep in its ``pts_config`` attribute), go through
        ``PTSConfig.from_rows``.

    Returns
    -------
    PTSConfig or None
    """
    if config is None:
        return None
    pts = importlib.import_module("reward_shaping.pts")
    if isinstance(config, pts.PTSConfig):
        return config
    try:
        rows = [tuple(row) for row in config]
    except TypeError:
        raise ValueError(
            "config must be a PTSConfig, rows (w, n, label) per channel, or None; "
            f"got {type(config).__name__}"
        ) from None
    return pts.PTSConfig.from_rows(rows)


def _trace_and_success(item: Any, position: int) -> tuple[np.ndarray, bool]:
    if hasattr(item, "sensor_trace"):
        if not hasattr(item, "success"):
            raise TypeError(f"demos[{position}] has .sensor_trace but no .success attribute")
        return as_trace(item, f"demos[{position}]"), bool(item.success)
    if isinstance(item, tuple) and len(item) == 2:
        return as_trace(item[0], f"demos[{position}][0]"), bool(item[1])
    raise TypeError(
        f"demos[{position}] must be an object with .sensor_trace and .success "
        f"(e.g. lfd_gym.demos.Demo) or a (trace, success) tuple, got {type(item).__name__}"
    )


def select_reference(
    demos: Iterable[Any],
    method: str = "medoid",
    index: int | None = None,
    config: Any = None,
) -> int:
    """Pick the reference demonstration; return its position in ``demos``.

    Parameters
    ----------
    demos : iterable
        Demonstrations, each either an object with ``.sensor_trace`` (array, shape (k, C)) and
        ``.success`` (bool) attributes, such as ``lfd_gym.demos.Demo`` (so a ``DemoSet`` can be
        passed directly), or a ``(trace, success)`` tuple. Positions count from 0 in iteration
        order.
    method : {"medoid"}, default "medoid"
        ``"medoid"``: the successful demonstration whose PTS agrees most with the other
        successful ones. Its score is the mean, over the other successful demonstrations ``o``, of
        the Eq. (7) ratio taken both ways, ``(g_pts(O_d, O_o) + g_pts(O_o, O_d)) / 2``. Both
        directions are averaged because one direction alone is biased by length:
        ``g_pts(O_d, O_o) = |LCS| / |O_d|`` alone would favour a demonstration whose PTS is short
        (a one-label PTS contained in every other one scores 1), ``|LCS| / |O_o|`` alone a long,
        noisy one. Ties go to the earliest demonstration; a single successful demonstration is
        its own medoid; empty PTSs score 0.
    index : int or None, default None
        Pick ``demos[index]`` explicitly (negative indices count from the end), overriding
        ``method``; the demonstration need not be successful.
    config : PTSConfig, rows (w, n, label) per channel, or None, default None
        Configuration of the phase transfer sequence (``reward_shaping.pts.PTSConfig``, e.g.
        ``SITUP_PTS_CONFIG``, or rows, see :func:`as_pts_config`); ``None`` uses the PTS module's
        default. Use the same config as the PTS-LCS shaping wrapper (which defaults to
        ``env.unwrapped.pts_config``).

    Returns
    -------
    int
        Position of the chosen demonstration in ``demos``.

    Raises
    ------
    ValueError
        If ``demos`` is empty, ``index`` is out of range, ``method`` is unknown, or no
        demonstration is successful (for ``"medoid"``).
    """
    items = list(demos)
    if not items:
        raise ValueError("demos is empty; select_reference needs at least one demonstration")
    if index is not None:
        if int(index) != index or not -len(items) <= index < len(items):
            raise ValueError(
                f"index must be an int in [-{len(items)}, {len(items)}), got {index!r}"
            )
        return int(index) % len(items)
    if method != "medoid":
        raise ValueError(f"method must be 'medoid' (or pass index=), got {method!r}")
    parsed = [_trace_and_success(item, pos) for pos, item in enumerate(items)]
    successful = [pos for pos, (_, ok) in enumerate(parsed) if ok]
    if not successful:
        raise ValueError(
            f"none of the {len(items)} demonstrations is successful; pass index= to pick one"
        )
    if len(successful) == 1:
        return successful[0]

    pts = importlib.import_module("reward_shaping.pts")
    config = as_pts_config(config)
    sequences = [pts.phase_transfer_sequence(parsed[pos][0], config) for pos in successful]
    n = len(sequences)
    lcs = np.zeros((n, n))
    for i in range(n):
        coder = LabelCoder(sequences[i])
        for j in range(i + 1, n):
            lcs[i, j] = lcs[j, i] = coder.lcs(sequences[j])
    lengths = np.array([len(seq) for seq in sequences], dtype=np.float64)
    inverse = np.divide(1.0, lengths, out=np.zeros(n), where=lengths > 0)
    ratio = 0.5 * lcs * (inverse[:, None] + inverse[None, :])  # (g_pts(i, j) + g_pts(j, i)) / 2
    score = ratio.sum(axis=1) / (n - 1)
    return successful[int(np.argmax(score))]
