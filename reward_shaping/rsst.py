"""Robust Singular Spectrum Transformation (RSST): change scores and change points.

Implements Algorithm 1 of the phase transfer sequence paper (Robust Singular Spectrum
Transformation, steps 1-7, Eqs. (8)-(11)); the peaks of the change score of each sensor are the
"changing times" from which :mod:`reward_shaping.pts` builds the phase transfer sequence.

What is hand-written here, and why
----------------------------------
* The RSST itself is the project's own contribution: no maintained library implements it (SST
  libraries such as ``fastsst`` or ``changepoynt`` implement Ide's SST, with a fixed rank and no
  Eq. (11) filter or step-7 normalisation).
* This module is the definition (below), the public functions and the readable reference
  :func:`rsst_scores_reference`: the plain per-window ``np.linalg.svd`` loop of the same
  definition, kept as the specification, the test oracle and the benchmark baseline.
* The fast path is a set of compiled numba kernels in the private module
  :mod:`reward_shaping._rsst_numba` (per-window Gram eigen-decomposition instead of LAPACK,
  steps 4-7 and the peak picking of all channels in one call per step), hand-written for speed
  only; its docstring says what each does and why. They compute the definition below: the
  offline functions, :class:`RSSTStream` and :class:`reward_shaping.pts.IncrementalPTS` (through
  :class:`_RSSTBank`) are one computation, equal bit for bit after any chunking, and tested
  against the reference.
* Peak picking is ``scipy.signal.find_peaks``; the local maximum of step 7 is
  ``scipy.ndimage.maximum_filter1d``.

The definition, with every interpretation made explicit
-------------------------------------------------------
Notation: ``x`` has samples ``x[0..N-1]``; ``n_r = w`` (window length, Hankel rows) and
``n_c = n`` (number of windows, Hankel columns); ``seq(t) = (x[t-w+1], ..., x[t])`` is the window
*ending* at ``t``, as in the paper's ``Require`` line.

1. Past matrix ``H_p(t) = [seq(t-n), ..., seq(t-1)]`` and future matrix
   ``H_f(t) = [seq(t+1), ..., seq(t+n)]`` (both ``w x n``), exactly as written in step 1.
   **Centring (our addition, default on):** each column (window) of both Hankel matrices has
   its own mean subtracted before step 2, so the subspaces compare the *shapes* of the windows.
   The paper claims the phase transfer sequence absorbs amplitude shifts (its Fig. 2), but the
   singular vectors of raw windows do not: for a signal far from 0 the leading singular vector
   of both matrices is the constant direction and ``x_hat(t)`` of a step shrinks with the offset.
   With centring, Eqs. (8)-(10) are invariant under ``x -> a x + b`` (``a != 0``), and a signal
   obeying a fixed linear recurrence (a sinusoid, a damped oscillation, a ramp) keeps one
   subspace, so it scores 0 as it should. (Subtracting one mean per *matrix* instead was
   tried: it keeps trends as a strong direction and suppresses some noise peaks inside noisy
   ramps, but scores stationary oscillations as changes, because the step-3 truncation then cuts
   through a phase-dependent 3-D subspace.) ``centre=False`` gives the literal algorithm. A
   matrix whose samples are all equal is the zero matrix (exactly, not up to rounding), as is an
   all-zero matrix uncentred. With ``w = 2`` every centred window is a multiple of ``(1, -1)``,
   so all scores are 0: use ``w >= 3``.
2. Eq. (8): ``H = U S V^T``; only the left singular vectors ``U`` and singular values ``s``
   (sorted descending) are used. They are computed from the eigen-decomposition of the Gram matrix
   ``H H^T`` (``w <= n``) or ``H^T H`` (``U = H V / s``), after scaling ``H`` by a power of two
   (exact) so that no intermediate overflows. Singular values well above ``sqrt(eps) s_1`` come
   out to ~1e-12 relative accuracy, smaller ones only to ~``1e-8 s_1`` (square roots of
   rounding-level eigenvalues); step 3 therefore takes values below ``1e-7 s_1`` as 0, and the
   vectors it keeps (``s_i >= mean(s) >= s_1 / m``) are accurate.
3. Number of essential vectors ``l``: plot the accumulated sum of the sorted singular values,
   normalised on both axes -- ``(i / m, (s_1 + ... + s_i) / (s_1 + ... + s_m))`` with
   ``m = min(w, n)``. Segment ``i`` has slope ``s_i / mean(s)``, so its tangent is at least as
   steep as 45 degrees exactly when ``s_i >= mean(s)``; drawn as the remaining fraction
   ``1 - C_i / C_m`` (which falls from 1 to 0) the same segments have angle ``<= -pi/4``, the
   paper's wording. ``l`` is the number of these leading steep segments:
   ``l = #{i : s_i >= mean(s) and s_i > 0}`` (plus the rest of a cluster of equal singular
   values that the cut would split, see step 4; values within ``1e-9 s_1`` count as equal and
   values below ``1e-7 s_1`` as 0, see :func:`n_essential`). It is at least 1 for a non-zero
   matrix (the largest singular value is never below the mean) and 0 for the zero matrix.
4. Eq. (9): the paper normalises the projection to unit length, which would make
   ``||zeta_i|| = 1`` always; we read it as the norm of the projection itself:
   ``cs_i = 1 - ||U_lp^T chi_i||`` for the future left singular vectors ``chi_i`` (``i <= l_f``),
   i.e. one minus the cosine of the angle between ``chi_i`` and the past subspace, in ``[0, 1]``
   (rounding-level values count as 0, see "Rounding"). With ``l_p = 0`` (flat past) every
   ``cs_i`` is 1. **Degenerate singular values:** when several singular values are equal
   (within ``1e-9 s_1``; it happens with quantised or repetitive signals) their singular vectors
   are any orthonormal basis of one subspace, and ``sum_i ||U^T chi_i||`` depends on that
   arbitrary basis. To keep the score well defined, such a cluster is treated as a whole: step 3
   keeps or drops all of it, and in Eqs. (9)-(10) the cluster's members share one
   ``cs = 1 - sqrt(mean_i ||U_lp^T chi_i||^2)`` (basis-independent; the paper's formula when the
   singular values are distinct).
5. Eq. (10): ``x_hat(t) = sum_k lambda_k cs_k / sum_k lambda_k`` over ``k <= l_f``, with
   ``lambda_k = s_k^2`` of ``H_f`` (the eigenvalues of ``H_f H_f^T``; ``H_f`` itself is not
   square). With ``l_f = 0`` (flat future) ``x_hat(t) = 0``.
6. Eq. (11): ``x_tilde(t) = x_hat(t) * |mu_f - mu_p| * |sigma_f - sigma_p|`` where the past and
   future sequences of length ``n_r`` are the samples just before and from ``t`` on:
   ``x[t-w : t]`` and ``x[t : t+w]`` (Python slices), so that a step whose first new sample is
   ``t`` gives the largest mean difference at ``t``. ``sigma`` is the (population) *variance*, as
   the text says ("the mean and variance"); with a standard deviation the filter would scale as
   ``a^2`` instead of ``a^3`` under ``x -> a x``, which step 7 removes either way.
7. ``x_s(t) = x_tilde(t) / max(M(t), noise_floor * max_tau x_tilde(tau))`` where
   ``M(t) = max{x_tilde(tau) : t - (w+n) < tau < t + (w+n)}`` is the paper's local maximum.
   **The noise floor is our addition** (default 0.05; ``noise_floor=0`` is the literal step 7):
   the literal step divides every local maximum by itself, so in a quiet, noisy stretch every
   ``w + n`` samples a noise wiggle becomes a full-height peak of 1. With the floor, a local
   maximum reaches ``x_s = 1`` only if it is at least ``noise_floor`` of the trace's largest
   ``x_tilde``, and a peak passes the default threshold 0.5 of :func:`change_points` only if it
   is at least half its local maximum and ``0.5 * noise_floor`` (2.5%) of the largest change.
   The floor trades noise peaks against weak changes next to strong ones (``x_tilde`` grows as
   the cube of a change's size): on the synthetic study of ``benchmarks/shaping_rsst.py``, 0.05
   loses no step or frequency change and few ramp kinks on noise-free signals, which is what
   the simulator's sensors give; 0.1 trades a little recall for precision under heavy noise.
   If the denominator is 0 the score is 0.

Rounding: quantities that are 0 in exact arithmetic come out of floating point as noise of
order ``1e-16``, and step 7 would blow that noise up to full-height peaks on a signal with no
genuine change (a pure sinusoid, a pure ramp). So ``cs_i <= 1e-12`` counts as 0, and in Eq. (11)
``|mu_f - mu_p| <= 16 eps w A`` and ``|sigma_f - sigma_p| <= 16 eps w A^2`` count as 0, where
``A`` is the largest ``|x|`` of the two sequences and ``16 eps w`` bounds the rounding error of
their sums. Genuine differences are many orders of magnitude larger.

Edges: a sample ``t`` has a score only when both Hankel matrices and both Eq. (11) sequences fit
inside the signal, i.e. ``w + n - 1 <= t <= N - 1 - max(n, w - 1)``; all other samples score 0
(they are neither change points nor do they raise the local maxima). A signal needs at least
``min_length(w, n) = w + n + max(n, w - 1)`` samples for one score.

Invariances (tested): with centring, the scores are unchanged by ``x -> a x + b`` for any
``a != 0`` up to rounding, and exactly (bit for bit) for ``a = +-2^k`` and ``b = 0``.
"""

from __future__ import annotations

from collections.abc import Sequence
from numbers import Integral, Real

import numpy as np
from numpy.typing import ArrayLike
from scipy.ndimage import maximum_filter1d
from scipy.signal import find_peaks

# The rounding tolerances of the definition ("Rounding" above) are defined beside the kernels,
# which freeze them at compile time; the reference below reads the same constants.
from reward_shaping._rsst_numba import (
    _CS_TOL,
    _DEGENERATE_TOL,
    _RANK_TOL,
    _STAT_TOL,
    _events_channels,
    _extend_channels,
    _normalise_into,
)

__all__ = [
    "DEFAULT_NOISE_FLOOR",
    "DEFAULT_THRESHOLD",
    "RSSTStream",
    "change_points",
    "min_length",
    "n_essential",
    "normalise_scores",
    "rsst_raw_scores",
    "rsst_scores",
    "rsst_scores_reference",
    "scored_range",
]

#: Default fraction of the trace's largest ``x_tilde`` below which step 7 does not blow a local
#: maximum up to 1 (see the module docstring, step 7). 0 gives the paper's literal step 7.
DEFAULT_NOISE_FLOOR = 0.05
#: Default height threshold of :func:`change_points` on the normalised score ``x_s`` in [0, 1].
DEFAULT_THRESHOLD = 0.5

_INITIAL_CAPACITY = 256  # samples, _RSSTBank buffers (doubled when full)


# --------------------------------------------------------------------------------------------
# Validation
# --------------------------------------------------------------------------------------------


def _check_int(name: str, value: object, minimum: int, meaning: str) -> int:
    if isinstance(value, bool) or not isinstance(value, Integral):
        raise ValueError(
            f"{name} must be an integer >= {minimum} ({meaning}), got {value!r} "
            f"of type {type(value).__name__}"
        )
    if value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum} ({meaning}), got {value}")
    return int(value)


def _check_windows(w: object, n: object) -> tuple[int, int]:
    # w >= 2: a one-sample window has no variance, so Eq. (11) would be 0 everywhere.
    w = _check_int("w", w, 2, "RSST window length n_r, the Hankel rows")
    n = _check_int("n", n, 1, "RSST number of windows n_c, the Hankel columns")
    return w, n


def _check_fraction(name: str, value: object, *, allow_zero: bool) -> float:
    interval = "[0, 1]" if allow_zero else "(0, 1]"
    if isinstance(value, bool) or not isinstance(value, Real):
        raise ValueError(f"{name} must be a real number in {interval}, got {value!r}")
    value = float(value)
    low_ok = value >= 0.0 if allow_zero else value > 0.0
    if not (low_ok and value <= 1.0):
        raise ValueError(f"{name} must be in {interval}, got {value}")
    return value


def _as_signal(x: ArrayLike, name: str = "x", *, allow_scalar: bool = False) -> np.ndarray:
    arr = np.asarray(x)
    if arr.dtype.kind == "c":
        raise ValueError(f"{name} must be real-valued, got dtype {arr.dtype}")
    try:
        arr = np.asarray(arr, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(
            f"{name} must be a 1-D array of floats, shape (n_samples,); got dtype {arr.dtype}"
        ) from None
    if allow_scalar and arr.ndim == 0:
        arr = arr.reshape(1)
    if arr.ndim != 1:
        raise ValueError(
            f"{name} must be a 1-D array of floats, shape (n_samples,); got shape {arr.shape}"
        )
    bad = ~np.isfinite(arr)
    if bad.any():
        raise ValueError(
            f"{name} must be finite; found NaN or inf at sample {int(np.flatnonzero(bad)[0])}"
        )
    return arr


def min_length(w: int, n: int) -> int:
    """Fewest samples a signal needs for one RSST score: ``w + n + max(n, w - 1)``.

    Parameters
    ----------
    w, n : int
        Window length ``n_r`` (>= 2) and number of windows ``n_c`` (>= 1).

    Returns
    -------
    int
    """
    w, n = _check_windows(w, n)
    return w + n + max(n, w - 1)


def scored_range(n_samples: int, w: int, n: int) -> tuple[int, int]:
    """Samples ``[start, stop)`` of an ``n_samples`` signal that get an RSST score.

    ``start = w + n - 1`` (the first column of ``H_p`` starts at sample 0) and
    ``stop = n_samples - max(n, w - 1)`` (the last column of ``H_f`` and the Eq. (11) future
    sequence end at the last sample). ``stop <= start`` when the signal is too short.

    Parameters
    ----------
    n_samples : int
    w, n : int
        Window length ``n_r`` (>= 2) and number of windows ``n_c`` (>= 1).

    Returns
    -------
    tuple of int
    """
    w, n = _check_windows(w, n)
    return w + n - 1, int(n_samples) - max(n, w - 1)


def _check_long_enough(n_samples: int, w: int, n: int, name: str = "x") -> None:
    need = w + n + max(n, w - 1)
    if n_samples < need:
        raise ValueError(
            f"{name} has {n_samples} samples but windows w={w}, n={n} need at least {need} "
            "(w + n + max(n, w - 1)): the past and future Hankel matrices do not fit; "
            "use a longer signal or smaller w, n"
        )


def _raw_range(x: np.ndarray, t0: int, t1: int, w: int, n: int, centre: bool) -> np.ndarray:
    """``x_tilde`` of a validated signal, 0 outside ``t0 <= t < t1`` (all windows inside ``x``).

    One call of the incremental engine with all samples at once (so the offline and the
    incremental scores are one computation); raises if an Eq. (11) filter overflowed.
    """
    m = min(w, n)
    ring = t1 - t0 + n + 1  # Hankel matrices t0 - n - w + 1 .. t1 - w + 1
    raw = np.zeros((1, x.size))
    code = _extend_channels(
        np.ascontiguousarray(x)[None, :], x.size, raw, np.array([w]), np.array([n]), centre,
        np.zeros(ring * m * w), np.zeros((1, ring, m)), np.zeros((1, ring), np.int64),
        np.array([t0]), np.zeros(1, np.int64), np.zeros(1, np.int64),
    )  # fmt: skip
    if code < 0:
        raise _overflow_error("x")
    return raw[0]


def _overflow_error(name: str) -> ValueError:
    return ValueError(
        f"{name} too large: the Eq. (11) filter |mu_f - mu_p| * |var_f - var_p| "
        "overflowed; rescale the signal (the scores do not depend on its scale)"
    )


def _check_overflow(raw: np.ndarray, name: str = "x") -> None:
    if not np.all(np.isfinite(raw)):
        raise _overflow_error(name)


# --------------------------------------------------------------------------------------------
# Public functions
# --------------------------------------------------------------------------------------------


def rsst_raw_scores(x: ArrayLike, w: int, n: int, *, centre: bool = True) -> np.ndarray:
    """Un-normalised RSST change score ``x_tilde(t)`` (Algorithm 1, steps 1-6, Eqs. (8)-(11)).

    Parameters
    ----------
    x : array, shape (n_samples,)
        Finite real signal with at least ``min_length(w, n) = w + n + max(n, w - 1)`` samples.
    w : int
        Window length ``n_r`` (Hankel rows), >= 2.
    n : int
        Number of windows ``n_c`` (Hankel columns), >= 1.
    centre : bool, default True
        Subtract each window's mean from the Hankel columns before the SVD (offset invariance;
        see the module docstring, step 1). ``False`` is the literal Algorithm 1.

    Returns
    -------
    raw : array, shape (n_samples,)
        ``x_tilde(t) >= 0``; 0 outside :func:`scored_range`.

    Raises
    ------
    ValueError
        For a bad ``w`` or ``n``, a signal that is not 1-D, not finite, or too short.
    """
    w, n = _check_windows(w, n)
    arr = _as_signal(x)
    _check_long_enough(arr.size, w, n)
    start, stop = w + n - 1, arr.size - max(n, w - 1)
    return _raw_range(arr, start, stop, w, n, bool(centre))


def normalise_scores(
    raw: ArrayLike, w: int, n: int, *, noise_floor: float = DEFAULT_NOISE_FLOOR
) -> np.ndarray:
    """Step 7: ``x_s(t) = x_tilde(t) / max(M(t), noise_floor * max(x_tilde))``.

    ``M(t)`` is the local maximum of ``x_tilde`` over ``t - (w+n) < tau < t + (w+n)`` (samples
    outside the signal count as 0); where the denominator is 0 the score is 0.

    Parameters
    ----------
    raw : array, shape (n_samples,)
        Non-negative ``x_tilde`` from :func:`rsst_raw_scores`.
    w, n : int
        The windows the raw scores were computed with.
    noise_floor : float in [0, 1], default 0.05
        See the module docstring, step 7; 0 gives the paper's literal normalisation.

    Returns
    -------
    scores : array, shape (n_samples,)
        In [0, 1].
    """
    w, n = _check_windows(w, n)
    noise_floor = _check_fraction("noise_floor", noise_floor, allow_zero=True)
    raw = _as_signal(raw, "raw")
    if raw.size and raw.min() < 0.0:
        raise ValueError("raw must be non-negative (x_tilde of rsst_raw_scores)")
    out = np.zeros(raw.size)
    if raw.size == 0:
        return out
    local = maximum_filter1d(raw, size=2 * (w + n) - 1, mode="constant", cval=0.0)
    den = np.maximum(local, noise_floor * raw.max())
    pos = den > 0.0
    out[pos] = raw[pos] / den[pos]
    return out


def rsst_scores(
    x: ArrayLike,
    w: int,
    n: int,
    *,
    noise_floor: float = DEFAULT_NOISE_FLOOR,
    centre: bool = True,
) -> np.ndarray:
    """RSST change score ``x_s(t)`` of a 1-D signal (Algorithm 1, steps 1-7).

    See the module docstring for the definition and every choice made where the paper is
    ambiguous (centring, step-3 tangent rule, Eq. (9) norm, Eq. (11) windows, noise floor).

    Parameters
    ----------
    x : array, shape (n_samples,)
        Finite real signal with at least ``min_length(w, n) = w + n + max(n, w - 1)`` samples.
    w : int
        Window length ``n_r`` (Hankel rows), >= 2. Table I of the paper uses 6-20.
    n : int
        Number of windows ``n_c`` (Hankel columns), >= 1. Table I uses 4-16.
    noise_floor : float in [0, 1], default 0.05
        Step-7 floor, as a fraction of the largest ``x_tilde`` (0: the literal step 7).
    centre : bool, default True
        Centre each Hankel column (offset invariance); ``False``: the literal Algorithm 1.

    Returns
    -------
    scores : array, shape (n_samples,)
        In [0, 1]; 0 outside :func:`scored_range`.

    Raises
    ------
    ValueError
        If ``w`` or ``n`` is not a positive integer (``w >= 2``), ``x`` is not a finite 1-D
        real array, or ``x`` is shorter than ``min_length(w, n)``.

    Examples
    --------
    >>> import numpy as np
    >>> x = np.r_[np.zeros(50), np.ones(50)]
    >>> s = rsst_scores(x, 8, 8)
    >>> int(np.argmax(s)) in range(42, 58)
    True
    """
    raw = rsst_raw_scores(x, w, n, centre=centre)
    return normalise_scores(raw, w, n, noise_floor=noise_floor)


def change_points(
    scores: ArrayLike,
    *,
    threshold: float = DEFAULT_THRESHOLD,
    min_separation: int | None = None,
) -> np.ndarray:
    """Changing times: local maxima of a change score (``scipy.signal.find_peaks``).

    Parameters
    ----------
    scores : array, shape (n_samples,)
        Normalised change score, e.g. from :func:`rsst_scores` (in [0, 1]).
    threshold : float in (0, 1], default 0.5
        Minimum height of a peak. On ``rsst_scores`` it means: at least half the local maximum
        within ``+-(w + n)`` and (with the default noise floor 0.05) at least 2.5% of the
        largest ``x_tilde`` of the trace.
    min_separation : int >= 1 or None, default None
        Minimum distance in samples between two peaks (``find_peaks``'s ``distance``: of two
        closer peaks the lower one is dropped). ``None`` imposes none; the phase transfer
        sequence uses ``w + n``, the width of the step-7 neighbourhood.

    Returns
    -------
    peaks : array of int, shape (n_peaks,)
        Sample indices, increasing. A plateau counts once, at its middle (``find_peaks``).
    """
    threshold = _check_fraction("threshold", threshold, allow_zero=False)
    if min_separation is not None:
        min_separation = _check_int(
            "min_separation", min_separation, 1, "minimum distance between peaks, in samples"
        )
    arr = _as_signal(scores, "scores")
    peaks, _ = find_peaks(arr, height=threshold, distance=min_separation)
    return peaks.astype(np.intp)


# --------------------------------------------------------------------------------------------
# Reference implementation
# --------------------------------------------------------------------------------------------


def n_essential(singular_values: ArrayLike) -> int:
    """Step 3: the number ``l`` of essential singular vectors (the tangent rule).

    On the accumulated sum of the sorted singular values, normalised on both axes, segment
    ``i`` has slope ``s_i / mean(s)``; ``l`` counts the segments at least as steep as 45
    degrees (``-pi/4`` on the falling remaining-fraction curve the paper describes), i.e.
    ``#{i : s_i >= mean(s) and s_i > 0}``, extended to the end of a cluster of equal singular
    values that the cut would split. Values within ``1e-9 s_1`` count as equal (so an exact tie
    with the mean, common in quantised signals, does not depend on rounding), and values below
    ``1e-7 s_1`` as 0 (numerical rank: the fast kernel, which works on Gram matrices, resolves
    singular values only down to ~``1e-8 s_1``). The fast kernel applies the same rule.

    Parameters
    ----------
    singular_values : array, shape (m,)
        Non-negative singular values sorted in descending order.

    Returns
    -------
    int
        ``l`` in ``[1, m]`` for a non-zero matrix, 0 when all singular values are 0.
    """
    s = np.asarray(singular_values, dtype=np.float64)
    if s.size == 0 or s[0] <= 0.0:
        return 0
    s = np.where(s < _RANK_TOL * s[0], 0.0, s)  # numerical rank
    tie = _DEGENERATE_TOL * s[0]
    count = int(np.count_nonzero((s >= s.mean() - tie) & (s > 0.0)))
    while 0 < count < s.size and s[count] > 0.0 and s[count - 1] - s[count] <= tie:
        count += 1  # a cluster of equal singular values is kept whole
    return count


def rsst_scores_reference(
    x: ArrayLike,
    w: int,
    n: int,
    *,
    noise_floor: float = DEFAULT_NOISE_FLOOR,
    centre: bool = True,
) -> np.ndarray:
    """The same scores as :func:`rsst_scores`, by a plain per-window ``np.linalg.svd`` loop.

    Readable specification of the definition in the module docstring; slow (two LAPACK SVDs
    and a dozen small numpy calls per sample). Used as the test oracle and the benchmark
    baseline; agrees with :func:`rsst_scores` to ~1e-12 (the fast kernel gets the singular
    vectors from a Gram eigen-decomposition instead of an SVD).

    Parameters
    ----------
    x, w, n, noise_floor, centre
        As in :func:`rsst_scores`.

    Returns
    -------
    scores : array, shape (n_samples,)
    """
    w, n = _check_windows(w, n)
    noise_floor = _check_fraction("noise_floor", noise_floor, allow_zero=True)
    x = _as_signal(x)
    _check_long_enough(x.size, w, n)
    windows = np.lib.stride_tricks.sliding_window_view(x, w)  # windows[k] = x[k : k + w]

    def decompose(k: int) -> tuple[np.ndarray, np.ndarray, int]:
        """Step 2-3 for Hankel matrix [seq(k + w - 1), ..., seq(k + w + n - 2)]."""
        span = x[k : k + w + n - 1]
        if np.all(span == span[0]) and (centre or span[0] == 0.0):
            return np.zeros((w, 0)), np.zeros(0), 0  # the zero matrix
        hankel = windows[k : k + n].T  # (w, n), column j = x[k + j : k + j + w]
        if centre:
            hankel = hankel - hankel.mean(axis=0)
        u, s, _ = np.linalg.svd(hankel, full_matrices=False)  # Eq. (8)
        return u, s, n_essential(s)

    raw = np.zeros(x.size)
    start, stop = w + n - 1, x.size - max(n, w - 1)
    for t in range(start, stop):
        u_p, _, l_p = decompose(t - n - w + 1)  # H_p(t) = [seq(t - n), ..., seq(t - 1)]
        u_f, s_f, l_f = decompose(t - w + 2)  # H_f(t) = [seq(t + 1), ..., seq(t + n)]
        x_hat = 0.0
        if l_f > 0:
            proj2 = np.sum((u_p[:, :l_p].T @ u_f[:, :l_f]) ** 2, axis=0)  # ||U_lp^T chi_i||^2
            lam = s_f[:l_f] ** 2
            # clusters of equal singular values: split where consecutive values differ
            cuts = np.flatnonzero(-np.diff(s_f[:l_f]) > _DEGENERATE_TOL * s_f[0]) + 1
            num = den = 0.0
            for idx in np.split(np.arange(l_f), cuts):
                cs = 1.0 - np.sqrt(proj2[idx].mean())  # Eq. (9), RMS over the cluster
                cs = 0.0 if cs <= _CS_TOL else cs
                num += lam[idx].sum() * cs
                den += lam[idx].sum()
            x_hat = num / den  # Eq. (10)
        past, future = x[t - w : t], x[t : t + w]
        amax = np.abs(x[t - w : t + w]).max()
        d_mean = abs(future.mean() - past.mean())  # Eq. (11)
        d_var = abs(future.var() - past.var())
        d_mean = 0.0 if d_mean <= _STAT_TOL * w * amax else d_mean
        d_var = 0.0 if d_var <= _STAT_TOL * w * amax**2 else d_var
        raw[t] = x_hat * d_mean * d_var
    _check_overflow(raw)
    scores = np.zeros(x.size)  # step 7
    floor = noise_floor * raw.max()
    half = w + n - 1
    for t in range(x.size):
        den = max(raw[max(0, t - half) : t + half + 1].max(), floor)
        scores[t] = raw[t] / den if den > 0.0 else 0.0
    return scores


# --------------------------------------------------------------------------------------------
# Incremental computation
# --------------------------------------------------------------------------------------------


class _RSSTBank:
    """Incremental RSST of several channels that arrive together (one trace, one column each).

    The engine of :class:`RSSTStream` (one channel) and :class:`reward_shaping.pts.IncrementalPTS`
    (a sensor trace): each :meth:`extend` is one numba call for all channels, which decomposes
    only the Hankel matrices the new samples complete (into a ring that keeps the ``n + 1`` a
    later chunk needs again) and computes the ``x_tilde(t)`` that became final; :meth:`events`
    runs step 7 and the peak picking of all channels in one more call (:meth:`scores`: step 7).

    The results are those of the offline functions, bit for bit, after any chunking: row ``c``
    of :meth:`raw_scores` and :meth:`scores` equals ``rsst_raw_scores`` / ``rsst_scores`` of
    channel ``c`` of the samples so far (once it has ``min_length`` samples; zeros before), and
    :meth:`events` equals ``change_points(scores[c], threshold=..., min_separation=...)`` of every
    channel. Step 7 here is a running maximum plus the same IEEE division as
    :func:`normalise_scores` (exact); the peaks are ``scipy.signal.find_peaks``'s, re-implemented
    for the batch, with scipy itself asked for a channel where two equal-height peaks compete
    for one separation (scipy's pick then depends on the order its unstable sort leaves ties in).

    Memory: the samples and raw scores of the current episode (``(n_channels, capacity)``,
    doubled when full) and the ring of decompositions (``n + 1`` plus the largest chunk of
    matrices per channel); :meth:`reset` keeps the capacity.

    Parameters
    ----------
    windows : sequence of (int, int)
        ``(w, n)`` of each channel: window length ``n_r`` (>= 2) and number of windows ``n_c``.
    noise_floor : float in [0, 1], default 0.05
        As in :func:`rsst_scores`.
    centre : bool, default True
        As in :func:`rsst_scores`.
    """

    def __init__(
        self,
        windows: Sequence[tuple[int, int]],
        *,
        noise_floor: float = DEFAULT_NOISE_FLOOR,
        centre: bool = True,
    ) -> None:
        pairs = [_check_windows(w, n) for w, n in windows]
        if not pairs:
            raise ValueError("windows must hold at least one (w, n) pair, got none")
        self.noise_floor = _check_fraction("noise_floor", noise_floor, allow_zero=True)
        self.centre = bool(centre)
        self.n_channels = len(pairs)
        self.ws = np.array([w for w, _ in pairs], np.int64)
        self.ns = np.array([n for _, n in pairs], np.int64)
        self._m_max = max(min(w, n) for w, n in pairs)
        self._block = [min(w, n) * w for w, n in pairs]  # U values per slot, per channel
        self._x = np.empty((self.n_channels, _INITIAL_CAPACITY))
        self._raw = np.zeros((self.n_channels, _INITIAL_CAPACITY))
        self._U = np.zeros(0)
        self._S = np.zeros((self.n_channels, 0, self._m_max))
        self._L = np.zeros((self.n_channels, 0), np.int64)
        self._t_next = np.zeros(self.n_channels, np.int64)
        self._k_next = np.zeros(self.n_channels, np.int64)
        self._n_new = np.zeros(self.n_channels, np.int64)
        self._n = 0
        self.reset()

    def reset(self) -> None:
        """Forget all samples (start a new episode); the buffers keep their capacity."""
        self._raw[:, : self._n] = 0.0
        self._n = 0
        self._t_next[:] = self.ws + self.ns - 1  # first sample whose x_tilde is not final yet
        self._k_next[:] = 0  # first Hankel matrix not decomposed yet
        self._n_new[:] = 0
        self._scores: np.ndarray | None = None

    @property
    def n_samples(self) -> int:
        """Number of samples (rows) received since the last :meth:`reset`."""
        return self._n

    def _reserve(self, size: int) -> None:
        if size <= self._x.shape[1]:
            return
        capacity = max(size, 2 * self._x.shape[1])
        x = np.empty((self.n_channels, capacity))
        x[:, : self._n] = self._x[:, : self._n]
        raw = np.zeros((self.n_channels, capacity))
        raw[:, : self._n] = self._raw[:, : self._n]
        self._x, self._raw = x, raw

    def _grow_ring(self, size: int) -> None:
        """Ring of ``size`` decompositions per channel, keeping those a later score needs."""
        old = self._L.shape[1]
        U = np.zeros(size * sum(self._block))
        S = np.zeros((self.n_channels, size, self._m_max))
        L = np.zeros((self.n_channels, size), np.int64)
        at = 0
        for c, block in enumerate(self._block):
            k_lo = max(int(self._t_next[c] - self.ns[c] - self.ws[c] + 1), 0)
            live = np.arange(k_lo, int(self._k_next[c]))
            if live.size:
                new_u = U[size * at : size * (at + block)].reshape(size, block)
                old_u = self._U[old * at : old * (at + block)].reshape(old, block)
                new_u[live % size] = old_u[live % old]
                S[c, live % size] = self._S[c, live % old]
                L[c, live % size] = self._L[c, live % old]
            at += block
        self._U, self._S, self._L = U, S, L

    def extend(self, block: np.ndarray, name: str = "samples") -> np.ndarray:
        """Append samples and compute the change scores they complete.

        Parameters
        ----------
        block : array, shape (k, n_channels)
            Finite float64 samples in time order (validated by the caller); ``k = 0`` is allowed.
        name : str
            The argument's name, for the overflow error message.

        Returns
        -------
        array of int, shape (n_channels,)
            Per channel, the number of samples whose ``x_tilde`` became final with this block
            (a view, overwritten by the next call).

        Raises
        ------
        ValueError
            If an Eq. (11) filter overflowed; the bank is then left as it was.
        """
        k = block.shape[0]
        if k == 0:
            self._n_new[:] = 0
            return self._n_new
        self._reserve(self._n + k)
        self._x[:, self._n : self._n + k] = block.T
        while True:
            code = _extend_channels(
                self._x, self._n + k, self._raw, self.ws, self.ns, self.centre,
                self._U, self._S, self._L, self._t_next, self._k_next, self._n_new,
            )  # fmt: skip
            if code <= 0:
                break
            self._grow_ring(code)
        if code < 0:
            raise _overflow_error(name)
        self._n += k
        self._scores = None
        return self._n_new

    def raw_scores(self) -> np.ndarray:
        """``x_tilde`` so far, shape (n_channels, n_samples) (0 where not final yet); a copy."""
        return self._raw[:, : self._n].copy()

    def scores(self) -> np.ndarray:
        """Normalised scores so far, shape (n_channels, n_samples); a copy.

        Row ``c`` equals ``rsst_scores`` of channel ``c`` of the samples so far once it has
        ``min_length`` samples, and is all zeros before.
        """
        if self._scores is None:
            self._scores = np.zeros((self.n_channels, self._n))
            queue = np.empty(max(self._n, 1), np.int64)
            for c in range(self.n_channels):
                _normalise_into(
                    self._raw[c], self._n, int(self.ws[c] + self.ns[c] - 1), self.noise_floor,
                    self._scores[c], queue,
                )  # fmt: skip
        return self._scores.copy()

    def events(self, threshold: float, separations: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Changing times of every channel so far, sorted by time, then channel.

        Parameters
        ----------
        threshold : float in (0, 1]
            As in :func:`change_points`.
        separations : array of int, shape (n_channels,)
            ``min_separation`` of each channel (>= 1).

        Returns
        -------
        times, channels : arrays of int, shape (n_events,)
            Channel ``c``'s times are ``change_points(scores()[c], threshold=threshold,
            min_separation=separations[c])``.
        """
        scores = np.zeros((self.n_channels, self._n))
        times, channels, inexact = _events_channels(
            self._raw, self._n, self.ws, self.ns, self.noise_floor, float(threshold),
            separations, scores,
        )  # fmt: skip
        self._scores = scores
        if inexact.any():  # equal-height peaks compete for one separation: scipy decides
            extra = [
                (change_points(scores[c], threshold=threshold, min_separation=int(sep)), c)
                for c, sep in enumerate(separations)
                if inexact[c]
            ]
            times = np.concatenate([times, *(p for p, _ in extra)])
            channels = np.concatenate([channels, *(np.full(p.size, c) for p, c in extra)])
            order = np.lexsort((channels, times))
            times, channels = times[order], channels[order]
        return times, channels


class RSSTStream:
    """RSST of a signal fed chunk by chunk; ``scores()`` equals :func:`rsst_scores` exactly.

    Each :meth:`extend` decomposes only the Hankel matrices completed by the new samples and
    computes ``x_tilde(t)`` (steps 1-6) only for the samples whose future windows they complete:
    ``x_tilde(t)`` is final as soon as sample ``t + max(n, w - 1)`` has arrived. Step 7 needs the
    neighbours within ``+-(w + n)`` and the largest ``x_tilde`` so far, so :meth:`scores`
    re-normalises the stored raw scores (O(n_samples), no linear algebra). After any chunking,
    ``scores()`` is bit-for-bit ``rsst_scores(samples_so_far, w, n, ...)``; before
    ``min_length(w, n)`` samples have arrived it is all zeros (``rsst_scores`` would raise).
    A one-channel :class:`_RSSTBank`.

    Memory: the samples and raw scores of the current episode (two float arrays, doubled when
    full) plus a ring of Hankel decompositions (the ``n + 1`` a later chunk needs again plus the
    largest chunk); :meth:`reset` empties them and keeps the allocated capacity, so memory is
    bounded by the longest episode (and the largest chunk).

    Parameters
    ----------
    w, n : int
        Window length ``n_r`` (>= 2) and number of windows ``n_c`` (>= 1).
    noise_floor : float in [0, 1], default 0.05
        As in :func:`rsst_scores`.
    centre : bool, default True
        As in :func:`rsst_scores`.

    Examples
    --------
    >>> import numpy as np
    >>> x = np.r_[np.zeros(60), np.ones(60)] + 0.01 * np.random.default_rng(0).normal(size=120)
    >>> stream = RSSTStream(8, 8)
    >>> for chunk in np.array_split(x, 7):
    ...     _ = stream.extend(chunk)
    >>> bool(np.array_equal(stream.scores(), rsst_scores(x, 8, 8)))
    True
    """

    def __init__(
        self,
        w: int,
        n: int,
        *,
        noise_floor: float = DEFAULT_NOISE_FLOOR,
        centre: bool = True,
    ) -> None:
        self.w, self.n = _check_windows(w, n)
        self.noise_floor = _check_fraction("noise_floor", noise_floor, allow_zero=True)
        self.centre = bool(centre)
        self.min_length = self.w + self.n + max(self.n, self.w - 1)
        self._bank = _RSSTBank([(self.w, self.n)], noise_floor=self.noise_floor, centre=centre)

    def reset(self) -> None:
        """Forget all samples (start a new episode); the buffers keep their capacity."""
        self._bank.reset()

    @property
    def n_samples(self) -> int:
        """Number of samples received since the last :meth:`reset`."""
        return self._bank.n_samples

    @property
    def n_final(self) -> int:
        """Samples ``[0, n_final)`` have their final ``x_tilde`` (later ones are still 0)."""
        return int(self._bank._t_next[0]) if self.n_samples >= self.min_length else 0

    @property
    def _x(self) -> np.ndarray:
        """The sample buffer (its size is the capacity)."""
        return self._bank._x[0]

    @property
    def _L(self) -> np.ndarray:
        """The step-3 counts of the ring of Hankel decompositions (its size is the ring's)."""
        return self._bank._L[0]

    def extend(self, samples: ArrayLike) -> int:
        """Append samples and compute the change scores they complete.

        Parameters
        ----------
        samples : array, shape (k,) (or a scalar)
            Finite real samples, in time order; ``k = 0`` is allowed.

        Returns
        -------
        int
            The number of samples whose ``x_tilde`` became final with this chunk.
        """
        new = _as_signal(samples, "samples", allow_scalar=True)
        if new.size == 0:
            return 0
        return int(self._bank.extend(new[:, None])[0])

    def samples(self) -> np.ndarray:
        """Copy of the samples so far, shape (n_samples,)."""
        return self._bank._x[0, : self.n_samples].copy()

    def raw_scores(self) -> np.ndarray:
        """``x_tilde`` so far, shape (n_samples,) (0 where not final yet, as at the edges)."""
        return self._bank._raw[0, : self.n_samples].copy()

    def scores(self) -> np.ndarray:
        """Normalised scores of the samples so far, shape (n_samples,).

        Equal (``np.array_equal``) to ``rsst_scores(self.samples(), w, n, ...)`` whenever at
        least ``min_length(w, n)`` samples have arrived; zeros before.
        """
        return self._bank.scores()[0]
