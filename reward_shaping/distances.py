"""Distances between sensor traces: DTW and the Euclidean and time-warping sub-goal indices.

The phase transfer sequence paper (Section III) compares its LCS sub-goal reward, Eq. (7), with
two distance-based sub-goal rewards on the raw sensor traces. With
``X(t) = {x_1(t), ..., x_Np(t)}`` the sensor sequences from the start to time ``t`` (one sequence
per channel ``i``), ``c`` the current trial and ``r`` the reference trial:

* Eq. (5), Euclidean index::

      g^E = 1 / (1 + c^E * sum_i |x_i^c(t_s) - x_i^r(t_s)|)

  where ``|.|`` is the Euclidean norm of the difference of the two sequences from the start to the
  current time ``t_s`` (so both sequences have the same length);
* Eq. (6), time-warping index::

      g^T = 1 / (1 + c^T * sum_i TW(x_i^c(t_s), x_i^r(t_e^r)))

  where ``TW`` is the dynamic-time-warping distance between the current sequence up to ``t_s`` and
  the *whole* reference sequence (up to its end time ``t_e^r``).

Both indices lie in ``(0, 1]`` and equal 1 only for a zero distance.

``TW`` is defined as :func:`dtaidistance.dtw.distance` defines it (dtaidistance is a test
dependency only; this module never imports it): the square root of the minimal sum of squared
differences along a warping path, with no window by default and an optional Sakoe-Chiba band.

What is hand-written and why
----------------------------
The DTW recursion is hand-written because the time-warping shaping wrapper must extend the DTW of a
growing trace against a fixed reference at every agent decision, i.e. keep the last row of the
cumulative cost matrix and add rows for the new samples (exact, O(k_new * K) per step instead of
O(k * K)). No library exposes that row state. The kernels are compiled with numba for speed
(``cache=True``, so the compilation is paid once per machine); a numpy fallback that evaluates the
same recursion by anti-diagonals gives bit-for-bit the same numbers (the same additions and exact
``min``) and is used when numba is unavailable.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

try:  # numba is a declared dependency; the fallback keeps the package usable without it.
    import numba

    HAVE_NUMBA = True
except ImportError:  # pragma: no cover - exercised only where numba is missing
    numba = None
    HAVE_NUMBA = False

__all__ = [
    "HAVE_NUMBA",
    "DTWRows",
    "dtw_channel_sum",
    "dtw_distance",
    "euclidean_index",
    "time_warping_index",
]

Backend = Literal["auto", "numba", "numpy"]

_NO_BAND = np.iinfo(np.int64).max // 4  # a band offset wider than any sequence


# --------------------------------------------------------------------------------------------
# Input checking
# --------------------------------------------------------------------------------------------
def _as_series(x: object, name: str) -> np.ndarray:
    arr = np.ascontiguousarray(x, dtype=np.float64)
    if arr.ndim != 1 or arr.shape[0] == 0:
        raise ValueError(
            f"{name} must be a non-empty 1-D sequence of floats, got shape {arr.shape}"
        )
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} contains NaN or inf; a DTW distance needs finite values")
    return arr


def _as_trace(x: object, name: str) -> np.ndarray:
    arr = np.ascontiguousarray(x, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[0] == 0 or arr.shape[1] == 0:
        raise ValueError(
            f"{name} must be a sensor trace of shape (n_samples >= 1, n_channels >= 1), "
            f"got shape {arr.shape}"
        )
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} contains NaN or inf; sensor traces must be finite")
    return arr


def _check_c(c: float) -> float:
    c = float(c)
    if not np.isfinite(c) or c <= 0.0:
        raise ValueError(f"c must be a finite positive float (the scale of Eq. (5)/(6)), got {c}")
    return c


def _band(n_x: int, n_y: int, window: int | None) -> tuple[int, int]:
    """Offsets ``(lo, hi)``: row ``i`` may use columns ``j`` with ``lo <= j - i <= hi``.

    dtaidistance's band: ``window`` None or 0 means no band; otherwise row ``i`` of ``x`` (length
    ``r``) may use columns ``max(0, i - max(0, r - c) - window + 1)`` up to
    ``min(c, i + max(0, c - r) + window) - 1`` of ``y`` (length ``c``): a Sakoe-Chiba band of
    half-width ``window - 1`` widened by the length difference so the end cell stays reachable.
    """
    if window is None or window == 0:
        return -_NO_BAND, _NO_BAND
    if int(window) != window or window < 0:
        raise ValueError(f"window must be None or an int >= 0 (0 = no band), got {window!r}")
    window = int(window)
    return -max(0, n_x - n_y) - window + 1, max(0, n_y - n_x) + window - 1


def _pick(backend: Backend) -> bool:
    """True to use the numba kernels."""
    if backend == "auto":
        return HAVE_NUMBA
    if backend == "numba":
        if not HAVE_NUMBA:
            raise ValueError("backend='numba' requested but numba is not importable")
        return True
    if backend == "numpy":
        return False
    raise ValueError(f"backend must be 'auto', 'numba' or 'numpy', got {backend!r}")


# --------------------------------------------------------------------------------------------
# Kernels. Cumulative cost D[i, j] = (x_i - y_j)^2 + min(D[i-1, j-1], D[i-1, j], D[i, j-1]),
# kept as rows of length K + 1 where entry 0 is the boundary column j = -1. The row "before" the
# first sample is [0, inf, ..., inf]. DTW = sqrt(D[n-1, K-1]).
# --------------------------------------------------------------------------------------------
def _initial_row(n_cols: int) -> np.ndarray:
    row = np.full(n_cols + 1, np.inf)
    row[0] = 0.0
    return row


def _extend_rows_py(row: np.ndarray, x: np.ndarray, y: np.ndarray, i0: int, lo: int, hi: int):
    """Numba body: advance ``row`` (last cost row, length K + 1) by the samples ``x``.

    ``i0`` is the absolute index of ``x[0]`` (for the band). Returns the new last row (a new array
    or ``row`` itself when ``x`` is empty); ``row`` is not modified.
    """
    n_cols = y.shape[0]
    prev = row.copy()
    cur = np.empty(n_cols + 1)
    # Every row spans all columns unless the band cuts one: then stale cells must read inf.
    banded = i0 + x.shape[0] - 1 + lo > 0 or i0 + hi + 1 < n_cols
    for ii in range(x.shape[0]):
        i = i0 + ii
        j_start = max(0, i + lo)
        j_end = min(n_cols, i + hi + 1)
        if banded:
            cur[:] = np.inf
        cur[0] = np.inf
        xi = x[ii]
        left = np.inf
        for j in range(j_start, j_end):
            diff = xi - y[j]
            m = prev[j]
            up = prev[j + 1]
            if up < m:
                m = up
            if left < m:
                m = left
            left = diff * diff + m
            cur[j + 1] = left
        prev, cur = cur, prev
    return prev


def _dtw_sq_py(x: np.ndarray, y: np.ndarray, lo: int, hi: int) -> float:
    """Numba body: squared DTW of two 1-D series."""
    n_cols = y.shape[0]
    row = np.full(n_cols + 1, np.inf)
    row[0] = 0.0
    return _extend_rows(row, x, y, 0, lo, hi)[n_cols]


def _dtw_sum_py(x: np.ndarray, y: np.ndarray, window: int) -> float:
    """Numba body: sum over channels of DTW(x[:, i], y[:, i]); ``window`` < 0 means no band."""
    n_x = x.shape[0]
    n_y = y.shape[0]
    if window <= 0:
        lo = -n_x - n_y - 1
        hi = n_x + n_y + 1
    else:
        lo = -max(0, n_x - n_y) - window + 1
        hi = max(0, n_y - n_x) + window - 1
    total = 0.0
    for ch in range(x.shape[1]):
        xc = np.ascontiguousarray(x[:, ch])
        yc = np.ascontiguousarray(y[:, ch])
        total += np.sqrt(_dtw_sq(xc, yc, lo, hi))
    return total


def _extend_channels_py(rows: np.ndarray, x: np.ndarray, yt: np.ndarray) -> float:
    """Numba body: advance per-channel rows (C, K + 1) in place by samples x (k, C); no band.

    ``yt`` is the reference transposed to (C, K), contiguous. Returns sum_i sqrt(rows[i, K]).
    """
    n_cols = yt.shape[1]
    lo = -x.shape[0] - rows.shape[1] - 1
    hi = -lo
    total = 0.0
    for ch in range(rows.shape[0]):
        if x.shape[0] > 0:
            xc = np.ascontiguousarray(x[:, ch])
            rows[ch, :] = _extend_rows(rows[ch], xc, yt[ch], 0, lo, hi)
        total += np.sqrt(rows[ch, n_cols])
    return total


if HAVE_NUMBA:
    _jit = numba.njit(cache=True, nogil=True)
    _extend_rows = _jit(_extend_rows_py)
    _dtw_sq = _jit(_dtw_sq_py)
    _dtw_sum = _jit(_dtw_sum_py)
    _extend_channels = _jit(_extend_channels_py)
else:  # pragma: no cover
    _extend_rows = _extend_rows_py
    _dtw_sq = _dtw_sq_py
    _dtw_sum = _dtw_sum_py
    _extend_channels = _extend_channels_py


def _extend_rows_numpy(
    row: np.ndarray,
    x: np.ndarray,
    y: np.ndarray,
    i0: int = 0,
    lo: int = -_NO_BAND,
    hi: int = _NO_BAND,
) -> np.ndarray:
    """Numpy fallback of :func:`_extend_rows`: the same recursion evaluated by anti-diagonals.

    Every cell is computed as ``d + min(three neighbours)`` exactly as in the loop version, so the
    results are identical, not just close. Memory O(len(x) * len(y)).
    """
    n_rows, n_cols = x.shape[0], y.shape[0]
    if n_rows == 0:
        return row.copy()
    cost = (x[:, None] - y[None, :]) ** 2
    if i0 + n_rows - 1 + lo > 0 or i0 + hi + 1 < n_cols:
        offset = np.arange(n_cols)[None, :] - (i0 + np.arange(n_rows))[:, None]
        cost[(offset < lo) | (offset > hi)] = np.inf
    acc = np.empty((n_rows + 1, n_cols + 1))
    acc[0] = row
    acc[1:, 0] = np.inf
    flat = acc.reshape(-1)
    width = n_cols + 1
    for s in range(n_rows + n_cols - 1):
        i = np.arange(max(0, s - n_cols + 1), min(n_rows - 1, s) + 1)
        j = s - i
        here = (i + 1) * width + (j + 1)
        best = np.minimum(np.minimum(flat[here - width - 1], flat[here - width]), flat[here - 1])
        flat[here] = cost[i, j] + best
    return acc[n_rows].copy()


# --------------------------------------------------------------------------------------------
# Public functions
# --------------------------------------------------------------------------------------------
def dtw_distance(
    x: np.ndarray, y: np.ndarray, window: int | None = None, backend: Backend = "auto"
) -> float:
    """Dynamic-time-warping distance between two 1-D series, as ``dtaidistance.dtw.distance``.

    ``sqrt(min over warping paths of sum (x_i - y_j)^2)``, the ``TW`` of Eq. (6) of the phase
    transfer sequence paper.

    Parameters
    ----------
    x : array, shape (n,)
        First series (finite, n >= 1).
    y : array, shape (m,)
        Second series (finite, m >= 1).
    window : int or None, default None
        Sakoe-Chiba band as dtaidistance defines it: ``None`` or ``0`` means no band; ``w >= 1``
        lets row ``i`` of ``x`` use columns ``j`` of ``y`` with
        ``i - max(0, n - m) - w + 1 <= j <= i + max(0, m - n) + w - 1`` (``|i - j| < w`` for
        equal lengths, ``w = 1`` is the diagonal only).
    backend : {"auto", "numba", "numpy"}, default "auto"
        ``"auto"`` uses the numba kernel when numba imports, else the numpy fallback; both give
        identical numbers.

    Returns
    -------
    float
        The DTW distance (>= 0; 0 when ``x`` equals ``y``).
    """
    xa = _as_series(x, "x")
    ya = _as_series(y, "y")
    lo, hi = _band(xa.shape[0], ya.shape[0], window)
    if _pick(backend):
        return float(np.sqrt(_dtw_sq(xa, ya, lo, hi)))
    last = _extend_rows_numpy(_initial_row(ya.shape[0]), xa, ya, 0, lo, hi)
    return float(np.sqrt(last[ya.shape[0]]))


def dtw_channel_sum(
    x: np.ndarray, y: np.ndarray, window: int | None = None, backend: Backend = "auto"
) -> float:
    """Sum over channels of the DTW distance between two multi-channel traces.

    ``sum_i dtw_distance(x[:, i], y[:, i], window)``, the sum in Eq. (6) of the phase transfer
    sequence paper, computed in one compiled call.

    Parameters
    ----------
    x : array, shape (n, C)
        First trace (finite, n >= 1).
    y : array, shape (m, C)
        Second trace with the same channels (finite, m >= 1).
    window : int or None, default None
        Band, as in :func:`dtw_distance`.
    backend : {"auto", "numba", "numpy"}, default "auto"
        As in :func:`dtw_distance`.

    Returns
    -------
    float
        The summed DTW distance (>= 0).
    """
    xa = _as_trace(x, "x")
    ya = _as_trace(y, "y")
    if xa.shape[1] != ya.shape[1]:
        raise ValueError(
            f"x and y must have the same number of channels, got x {xa.shape} and y {ya.shape}"
        )
    lo, hi = _band(xa.shape[0], ya.shape[0], window)
    if _pick(backend):
        return float(_dtw_sum(xa, ya, 0 if window is None else int(window)))
    total = 0.0
    for ch in range(xa.shape[1]):
        yc = np.ascontiguousarray(ya[:, ch])
        last = _extend_rows_numpy(_initial_row(ya.shape[0]), xa[:, ch], yc, 0, lo, hi)
        total += float(np.sqrt(last[ya.shape[0]]))
    return total


class DTWRows:
    """Incremental per-channel DTW of a growing trace against a fixed reference (no band).

    Keeps the last row of each channel's cumulative cost matrix, so adding ``k`` samples costs
    O(k * K * C) and :attr:`total` always equals ``dtw_channel_sum(trace_so_far, reference)``
    exactly (the same operations in the same order).

    Parameters
    ----------
    reference : array, shape (K, C)
        The reference trace (finite, K >= 1).
    backend : {"auto", "numba", "numpy"}, default "auto"
        As in :func:`dtw_distance`.

    Example
    -------
    >>> import numpy as np
    >>> rows = DTWRows(np.array([[0.0], [1.0], [2.0]]))
    >>> rows.extend(np.array([[0.0], [2.0]]))
    1.0
    """

    def __init__(self, reference: np.ndarray, backend: Backend = "auto") -> None:
        ref = _as_trace(reference, "reference")
        self._ref_t = np.ascontiguousarray(ref.T)
        self._numba = _pick(backend)
        self._rows = np.empty((ref.shape[1], ref.shape[0] + 1))
        self.reset()

    def reset(self) -> None:
        """Forget the trace: back to the empty prefix."""
        self._rows[:] = np.inf
        self._rows[:, 0] = 0.0
        self.total = np.inf

    def extend(self, samples: np.ndarray) -> float:
        """Append samples (shape (k, C), finite) and return the summed DTW of the trace so far."""
        x = np.ascontiguousarray(samples, dtype=np.float64)
        if x.ndim != 2 or x.shape[1] != self._rows.shape[0]:
            raise ValueError(f"samples must have shape (k, {self._rows.shape[0]}), got {x.shape}")
        if self._numba:
            self.total = float(_extend_channels(self._rows, x, self._ref_t))
        else:
            if x.shape[0]:
                for ch in range(self._rows.shape[0]):
                    self._rows[ch] = _extend_rows_numpy(self._rows[ch], x[:, ch], self._ref_t[ch])
            self.total = float(np.sqrt(self._rows[:, -1]).sum())
        return self.total


def _reference_aligned(reference: np.ndarray, start: int, stop: int) -> np.ndarray:
    """Reference samples ``start..stop-1``, padded past its end with its last sample."""
    idx = np.minimum(np.arange(start, stop), reference.shape[0] - 1)
    return reference[idx]


def euclidean_index(current: np.ndarray, reference: np.ndarray, c: float) -> float:
    """Euclidean sub-goal index ``g^E`` of Eq. (5) of the phase transfer sequence paper.

    ``g^E = 1 / (1 + c * sum_i ||x_i^c(0..t_s) - x_i^r(0..t_s)||_2)``: for each channel ``i`` the
    Euclidean norm of the difference between the current sequence and the reference sequence over
    the first ``t_s = len(current)`` samples, summed over channels.

    A reference shorter than the current trace is padded with its last sample (the reference robot
    is taken to hold its final posture), so every current sample is compared with something and a
    trial that overruns the reference keeps being scored against the reference's end state.

    Parameters
    ----------
    current : array, shape (k, C)
        The current trial's sensor trace from the start to now (finite, k >= 1).
    reference : array, shape (K, C)
        The reference trial's trace (finite, K >= 1), same channels.
    c : float
        The scale ``c^E`` (> 0).

    Returns
    -------
    float
        ``g^E`` in ``(0, 1]``.
    """
    cur = _as_trace(current, "current")
    ref = _as_trace(reference, "reference")
    c = _check_c(c)
    if cur.shape[1] != ref.shape[1]:
        raise ValueError(
            f"current and reference must have the same channels, got {cur.shape} and {ref.shape}"
        )
    diff = cur - _reference_aligned(ref, 0, cur.shape[0])
    distance = float(np.sqrt(np.einsum("kc,kc->c", diff, diff)).sum())
    return 1.0 / (1.0 + c * distance)


def time_warping_index(
    current: np.ndarray, reference: np.ndarray, c: float, backend: Backend = "auto"
) -> float:
    """Time-warping sub-goal index ``g^T`` of Eq. (6) of the phase transfer sequence paper.

    ``g^T = 1 / (1 + c * sum_i DTW(x_i^c(0..t_s), x_i^r(0..t_e^r)))``: the current sequence up to
    now against the whole reference sequence, per channel, with :func:`dtw_distance` (no band).

    Parameters
    ----------
    current : array, shape (k, C)
        The current trial's sensor trace from the start to now (finite, k >= 1).
    reference : array, shape (K, C)
        The whole reference trace (finite, K >= 1), same channels.
    c : float
        The scale ``c^T`` (> 0).
    backend : {"auto", "numba", "numpy"}, default "auto"
        As in :func:`dtw_distance`.

    Returns
    -------
    float
        ``g^T`` in ``(0, 1]``.
    """
    c = _check_c(c)
    return 1.0 / (1.0 + c * dtw_channel_sum(current, reference, backend=backend))
