"""Robust Singular Spectrum Transformation (RSST): change scores and change points.

Implements Algorithm 1 of the phase transfer sequence paper (Robust Singular Spectrum
Transformation, steps 1-7, Eqs. (8)-(11)); the peaks of the change score of each sensor are the
"changing times" from which :mod:`reward_shaping.pts` builds the phase transfer sequence.

What is hand-written here, and why
----------------------------------
* The RSST itself is the project's own contribution: no maintained library implements it (SST
  libraries such as ``fastsst`` or ``changepoynt`` implement Ide's SST, with a fixed rank and no
  Eq. (11) filter or step-7 normalisation).
* The per-window linear algebra is a small numba kernel (Householder tridiagonalisation + implicit
  QL, the EISPACK ``tred2``/``tql2`` pair, on the ``min(w, n)``-square Gram matrix of each Hankel
  matrix) rather than ``np.linalg.svd``: LAPACK's per-call cost dominates for 10 x 10 matrices
  (about 20 us per ``gesdd``, and still about 10 us per matrix for ``np.linalg.eigh`` on a stack
  of Gram matrices, against about 2 us here), and a kernel whose result for one window depends
  only on that window's samples makes the incremental :class:`RSSTStream` *exactly* equal (bit
  for bit) to the offline :func:`rsst_scores`. Every Hankel matrix is decomposed once and used
  twice (as future matrix at ``t`` and past matrix at ``t + n + 1``). The kernel stores the
  eigenvectors as rows (contiguous Givens updates), runs the QL sweeps of two matrices
  interleaved (one sweep is a latency-bound chain of square roots and divisions; each matrix's
  arithmetic is unchanged, so its result does not depend on its partner), and keeps only the
  ``l`` essential singular vectors that steps 4-5 read.
* :func:`rsst_scores_reference` is the plain per-window ``np.linalg.svd`` loop of the same
  definition, kept as the readable specification, the test oracle and the benchmark baseline.
* Peak picking is ``scipy.signal.find_peaks``; the local maximum of step 7 is
  ``scipy.ndimage.maximum_filter1d``. The incremental engine behind :class:`RSSTStream` and
  :class:`reward_shaping.pts.IncrementalPTS` (:class:`_RSSTBank`) redoes both for all channels in
  one numba call per step, as a running maximum and a transcription of ``find_peaks``'s
  ``height``/``distance`` rules (the Python-level calls cost ~50 us per channel, more than the
  work): exact, tested against scipy, and handing a channel to scipy itself where two peaks of
  equal height compete for one separation (scipy's pick then depends on the order its unstable
  sort leaves ties in).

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

import math
from collections.abc import Sequence
from numbers import Integral, Real

import numpy as np
from numba import njit
from numpy.typing import ArrayLike
from scipy.ndimage import maximum_filter1d
from scipy.signal import find_peaks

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

_EPS = float(np.finfo(np.float64).eps)
# Differences at rounding level are taken as exactly 0 (see "Rounding" in the module docstring):
_CS_TOL = 1e-12  # Eq. (9) change score of a future vector lying in the past subspace
_DEGENERATE_TOL = 1e-9  # singular values closer than this times s_1 are equal (ties, clusters)
_RANK_TOL = 1e-7  # singular values below this times s_1 are 0 (numerical rank; Gram accuracy)
_STAT_TOL = 16.0 * _EPS  # times w * max|x| (means) or w * max|x|^2 (variances), Eq. (11)
_MAX_QL_ITERATIONS = 100  # per eigenvalue; tql2 needs 1-3 on these matrices
_INITIAL_CAPACITY = 256  # samples, _RSSTBank buffers (doubled when full)
_LANES = 2  # Gram matrices diagonalised together (_tql2 interleaves two)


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


# --------------------------------------------------------------------------------------------
# numba kernels
# --------------------------------------------------------------------------------------------


@njit(cache=True)
def _tred2(V, d, e, n):  # pragma: no cover - compiled
    """Householder reduction of the symmetric ``V`` (n x n) to tridiagonal form (EISPACK tred2).

    On return ``d`` is the diagonal, ``e[1:]`` the sub-diagonal and ``V`` the orthogonal
    transformation.
    """
    for j in range(n):
        d[j] = V[j, n - 1]
    for i in range(n - 1, 0, -1):
        scale = 0.0
        h = 0.0
        for k in range(i):
            scale += abs(d[k])
        if scale == 0.0:
            e[i] = d[i - 1]
            for j in range(i):
                d[j] = V[j, i - 1]
                V[j, i] = 0.0
                V[i, j] = 0.0
        else:
            for k in range(i):
                d[k] /= scale
                h += d[k] * d[k]
            f = d[i - 1]
            g = math.sqrt(h)
            if f > 0.0:
                g = -g
            e[i] = scale * g
            h = h - f * g
            d[i - 1] = f - g
            for j in range(i):
                e[j] = 0.0
            for j in range(i):
                f = d[j]
                V[i, j] = f
                g = e[j] + V[j, j] * f
                for k in range(j + 1, i):
                    g += V[j, k] * d[k]
                    e[k] += V[j, k] * f
                e[j] = g
            f = 0.0
            for j in range(i):
                e[j] /= h
                f += e[j] * d[j]
            hh = f / (h + h)
            for j in range(i):
                e[j] -= hh * d[j]
            for j in range(i):
                f = d[j]
                g = e[j]
                for k in range(j, i):
                    V[j, k] -= f * e[k] + g * d[k]
                d[j] = V[j, i - 1]
                V[j, i] = 0.0
        d[i] = h
    for i in range(n - 1):
        V[i, n - 1] = V[i, i]
        V[i, i] = 1.0
        h = d[i + 1]
        if h != 0.0:
            for k in range(i + 1):
                d[k] = V[i + 1, k] / h
            for j in range(i + 1):
                g = 0.0
                for k in range(i + 1):
                    g += V[i + 1, k] * V[j, k]
                for k in range(i + 1):
                    V[j, k] -= g * d[k]
        for k in range(i + 1):
            V[i + 1, k] = 0.0
    for j in range(n):
        d[j] = V[j, n - 1]
        V[j, n - 1] = 0.0
    V[n - 1, n - 1] = 1.0
    e[0] = 0.0


@njit(cache=True)
def _ql_start(d, e, el, m, n, f):  # pragma: no cover - compiled
    """Start of one tql2 iteration on eigenvalue ``el`` (shift, deflation bound ``m``).

    Returns ``(p, dl1, el1, f)``: the sweep's first ``p``, ``d[el + 1]`` and ``e[el + 1]`` as
    the iteration's end needs them, and the accumulated shift.
    """
    g = d[el]
    p = (d[el + 1] - g) / (2.0 * e[el])
    r = math.sqrt(p * p + 1.0)
    if p < 0.0:
        r = -r
    d[el] = e[el] / (p + r)
    d[el + 1] = e[el] * (p + r)
    dl1 = d[el + 1]
    h = g - d[el]
    for i in range(el + 2, n):
        d[i] -= h
    return d[m], dl1, e[el + 1], f + h


@njit(cache=True)
def _tql2(V0, d0, e0, V1, d1, e1, n):  # pragma: no cover - compiled
    """Eigenvalues ``d`` and eigenvectors (rows of ``V``) of two tridiagonals from _tred2.

    Implicit QL with shifts (EISPACK tql2), on two independent matrices at once: lane 0
    ``(V0, d0, e0)`` and lane 1 ``(V1, d1, e1)``, all ``n x n`` / ``n``. One QL sweep is a chain of
    dependent square roots and divisions, so a lone matrix leaves the CPU waiting on their
    latency; here the two lanes' sweeps are interleaved, rotation by rotation, in one loop with
    each lane's state in registers. Each lane's arithmetic is exactly the one-matrix algorithm's,
    in the same order, so a matrix's result does not depend on its partner (for a lone matrix,
    pass a zero tridiagonal as lane 1: it converges at once). The entries are O(1) after the
    power-of-two scaling in _decompose_into, so ``sqrt(p*p + q*q)`` cannot overflow (and is much
    cheaper than ``hypot``).
    """
    for i in range(1, n):
        e0[i - 1] = e0[i]
        e1[i - 1] = e1[i]
    e0[n - 1] = 0.0
    e1[n - 1] = 0.0
    f0 = 0.0
    f1 = 0.0
    tst0 = 0.0
    tst1 = 0.0
    for el in range(n):
        tst0 = max(tst0, abs(d0[el]) + abs(e0[el]))
        tst1 = max(tst1, abs(d1[el]) + abs(e1[el]))
        m0 = el
        while m0 < n - 1:
            if abs(e0[m0]) <= _EPS * tst0:
                break
            m0 += 1
        m1 = el
        while m1 < n - 1:
            if abs(e1[m1]) <= _EPS * tst1:
                break
            m1 += 1
        on0 = m0 > el  # lane still iterating on eigenvalue el
        on1 = m1 > el
        it0 = 0
        it1 = 0
        while on0 or on1:
            p0 = p1 = 0.0
            dl0 = dl1 = 1.0
            el0 = el1 = 0.0
            if on0:
                p0, dl0, el0, f0 = _ql_start(d0, e0, el, m0, n, f0)
            if on1:
                p1, dl1, el1, f1 = _ql_start(d1, e1, el, m1, n, f1)
            c0 = c20 = c30 = 1.0
            c1 = c21 = c31 = 1.0
            s0 = s20 = 0.0
            s1 = s21 = 0.0
            top0 = m0 - 1 if on0 else el - 1  # a lane's sweep runs i = m - 1, ..., el
            top1 = m1 - 1 if on1 else el - 1
            for i in range(max(top0, top1), el - 1, -1):
                if i <= top0:
                    c30 = c20
                    c20 = c0
                    s20 = s0
                    ei = e0[i]
                    g = c0 * ei
                    h = c0 * p0
                    r = math.sqrt(p0 * p0 + ei * ei)
                    e0[i + 1] = s0 * r
                    s0 = ei / r
                    c0 = p0 / r
                    di = d0[i]
                    p0 = c0 * di - s0 * g
                    d0[i + 1] = h + s0 * (c0 * g + s0 * di)
                    for k in range(n):
                        h = V0[i + 1, k]
                        V0[i + 1, k] = s0 * V0[i, k] + c0 * h
                        V0[i, k] = c0 * V0[i, k] - s0 * h
                if i <= top1:
                    c31 = c21
                    c21 = c1
                    s21 = s1
                    ei = e1[i]
                    g = c1 * ei
                    h = c1 * p1
                    r = math.sqrt(p1 * p1 + ei * ei)
                    e1[i + 1] = s1 * r
                    s1 = ei / r
                    c1 = p1 / r
                    di = d1[i]
                    p1 = c1 * di - s1 * g
                    d1[i + 1] = h + s1 * (c1 * g + s1 * di)
                    for k in range(n):
                        h = V1[i + 1, k]
                        V1[i + 1, k] = s1 * V1[i, k] + c1 * h
                        V1[i, k] = c1 * V1[i, k] - s1 * h
            if on0:
                p = -s0 * s20 * c30 * el0 * e0[el] / dl0
                e0[el] = s0 * p
                d0[el] = c0 * p
                it0 += 1
                on0 = abs(e0[el]) > _EPS * tst0 and it0 < _MAX_QL_ITERATIONS
            if on1:
                p = -s1 * s21 * c31 * el1 * e1[el] / dl1
                e1[el] = s1 * p
                d1[el] = c1 * p
                it1 += 1
                on1 = abs(e1[el]) > _EPS * tst1 and it1 < _MAX_QL_ITERATIONS
        d0[el] = d0[el] + f0
        e0[el] = 0.0
        d1[el] = d1[el] + f1
        e1[el] = 0.0


@njit(cache=True)
def _finish_decomposition(V, d, H, n_r, n_c, expo, U, S, L, kk, order):  # pragma: no cover
    """Sort the eigenpairs of one Gram matrix into ``S[kk]``, step 3 into ``L[kk]``, and the
    ``L[kk]`` essential left singular vectors into ``U[kk, :L[kk]]`` (the only ones read)."""
    m = min(n_r, n_c)
    for j in range(m):  # stable insertion sort, descending eigenvalue
        order[j] = j
    for j in range(1, m):
        o = order[j]
        v = d[o]
        i = j - 1
        while i >= 0 and d[order[i]] < v:
            order[i + 1] = order[i]
            i -= 1
        order[i + 1] = o
    for j in range(m):
        lam = d[order[j]]
        S[kk, j] = math.ldexp(math.sqrt(lam), expo) if lam > 0.0 else 0.0
    # Step 3 (see n_essential): numerical rank, then l = #{i : s_i >= mean(s)} up to ties,
    # a leading run as s is sorted; a cluster of equal values is kept or dropped whole.
    tie = _DEGENERATE_TOL * S[kk, 0]
    total = 0.0
    for j in range(m):
        if S[kk, j] < _RANK_TOL * S[kk, 0]:
            S[kk, j] = 0.0
        total += S[kk, j]
    mean = total / m
    count = 0
    if total > 0.0:
        while count < m and S[kk, count] >= mean - tie and S[kk, count] > 0.0:
            count += 1
        while 0 < count < m and S[kk, count] > 0.0 and S[kk, count - 1] - S[kk, count] <= tie:
            count += 1
    L[kk] = count
    for j in range(count):  # s_j > 0 for j < count
        o = order[j]
        if n_r <= n_c:  # eigenvectors of H H^T are U directly
            for i in range(n_r):
                U[kk, j, i] = V[o, i]
        else:  # U = H V / s, from the eigenvectors V of H^T H
            sig = math.sqrt(d[o])  # scaled singular value
            for i in range(n_r):
                acc = 0.0
                for b in range(n_c):
                    acc += H[i, b] * V[o, b]
                U[kk, j, i] = acc / sig


@njit(cache=True)
def _decompose_into(x, k0, k1, n_r, n_c, centre, U, S, L, base, R):  # pragma: no cover - compiled
    """Left singular vectors, singular values and ``l`` of the Hankel matrices ``k0 <= k < k1``.

    Hankel matrix ``k`` is ``M_k[i, j] = x[k + i + j]`` (``n_r x n_c``), i.e. the columns
    ``seq(k + n_r - 1), ..., seq(k + n_r + n_c - 2)``; ``H_p(t) = M_{t-n_c-n_r+1}`` and
    ``H_f(t) = M_{t-n_r+2}``. Matrix ``k`` goes to slot ``(k - base) % R`` of ``S`` (its
    ``m = min(n_r, n_c)`` singular values ``S[slot, :m]``, descending), ``L`` (the step-3 count
    ``l``) and ``U`` (its ``l`` essential left singular vectors as rows ``U[slot, :l, :n_r]``, in
    the order of ``S``; the other rows are not written); the arrays may be larger than that (a
    ring of decompositions shared by channels of different windows). The result for one ``k``
    depends only on ``x[k : k + n_r + n_c - 1]``: no state is carried between matrices, and the
    Gram matrices diagonalised together (_LANES at a time, see _tql2) are each treated exactly as
    alone.
    """
    m = min(n_r, n_c)
    H = np.empty((_LANES, n_r, n_c))
    V = np.empty((_LANES, m, m))
    d = np.empty((_LANES, m))
    e = np.empty((_LANES, m))
    expo = np.empty(_LANES, np.int64)
    slot = np.empty(_LANES, np.int64)
    order = np.empty(m, np.int64)
    span = n_r + n_c - 1
    gram_rows = n_r <= n_c
    lanes = 0
    for k in range(k0, k1):
        kk = (k - base) % R
        x0 = x[k]
        flat = True
        for i in range(1, span):
            if x[k + i] != x0:
                flat = False
                break
        Hb = H[lanes]
        amax = 0.0
        if not (flat and (centre or x0 == 0.0)):
            for j in range(n_c):
                mu = 0.0
                if centre:
                    total = 0.0
                    for i in range(n_r):
                        total += x[k + i + j]
                    mu = total / n_r
                for i in range(n_r):
                    v = x[k + i + j] - mu
                    Hb[i, j] = v
                    if abs(v) > amax:
                        amax = abs(v)
        if amax == 0.0:  # the zero matrix: s = 0, l = 0
            for j in range(m):
                S[kk, j] = 0.0
            L[kk] = 0
        else:
            ex = math.frexp(amax)[1]
            scale = math.ldexp(1.0, -ex)  # exact: a power of two
            for i in range(n_r):
                for j in range(n_c):
                    Hb[i, j] *= scale
            Vb = V[lanes]
            if gram_rows:
                for a in range(m):
                    for b in range(a + 1):
                        acc = 0.0
                        for j in range(n_c):
                            acc += Hb[a, j] * Hb[b, j]
                        Vb[a, b] = acc
                        Vb[b, a] = acc
            else:
                for a in range(m):
                    for b in range(a + 1):
                        acc = 0.0
                        for i in range(n_r):
                            acc += Hb[i, a] * Hb[i, b]
                        Vb[a, b] = acc
                        Vb[b, a] = acc
            _tred2(Vb, d[lanes], e[lanes], m)
            expo[lanes] = ex
            slot[lanes] = kk
            lanes += 1
        if lanes == _LANES or (k == k1 - 1 and lanes > 0):
            if lanes == 1:  # a lone matrix: a zero tridiagonal as partner
                for j in range(m):
                    d[1, j] = 0.0
                    e[1, j] = 0.0
            _tql2(V[0], d[0], e[0], V[1], d[1], e[1], m)
            for b in range(lanes):
                _finish_decomposition(V[b], d[b], H[b], n_r, n_c, expo[b], U, S, L, slot[b], order)
            lanes = 0


def _hankel_decompositions(
    x: np.ndarray, k0: int, k1: int, n_r: int, n_c: int, centre: bool
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The decompositions of Hankel matrices ``k0 <= k < k1`` (see _decompose_into), as arrays.

    Returns ``U`` (K, m, n_r), ``S`` (K, m) and ``L`` (K,) for ``K = k1 - k0``, ``m = min(n_r,
    n_c)``; entry ``k - k0`` holds matrix ``k``, with rows ``U[k - k0, L[k - k0]:]`` left 0.
    """
    m = min(n_r, n_c)
    n_k = max(k1 - k0, 0)
    U = np.zeros((n_k, m, n_r))
    S = np.zeros((n_k, m))
    L = np.zeros(n_k, np.int64)
    _decompose_into(x, k0, k1, n_r, n_c, bool(centre), U, S, L, k0, max(n_k, 1))
    return U, S, L


@njit(cache=True)
def _raw_into(x, t0, t1, n_r, n_c, U, S, L, base, R, out):  # pragma: no cover - compiled
    """``out[t] = x_tilde(t)`` (steps 4-6) for ``t0 <= t < t1``; returns whether all are finite.

    The Hankel decompositions are read from slots ``(k - base) % R`` (see _decompose_into).
    """
    finite = True
    for t in range(t0, t1):
        kp = (t - n_c - n_r + 1 - base) % R
        kf = (t - n_r + 2 - base) % R
        lp = L[kp]
        lf = L[kf]
        xhat = 0.0
        if lf > 0:
            num = 0.0
            den = 0.0
            tie = _DEGENERATE_TOL * S[kf, 0]
            i = 0
            while i < lf:  # one cluster of equal singular values [i, stop) at a time
                stop = i + 1
                while stop < lf and S[kf, stop - 1] - S[kf, stop] <= tie:
                    stop += 1
                proj = 0.0  # sum over the cluster of ||U_lp^T chi_q||^2
                lam = 0.0
                for q in range(i, stop):
                    lam += S[kf, q] * S[kf, q]  # Eq. (10) weights
                    for j in range(lp):
                        dot = 0.0
                        for r in range(n_r):
                            dot += U[kp, j, r] * U[kf, q, r]
                        proj += dot * dot
                cs = 1.0 - math.sqrt(proj / (stop - i))  # Eq. (9): 1 - ||U_lp^T chi_i||
                if cs <= _CS_TOL:
                    cs = 0.0
                num += lam * cs
                den += lam
                i = stop
            if den > 0.0:
                xhat = num / den
        mp = 0.0
        mf = 0.0
        amax = 0.0
        for r in range(n_r):
            mp += x[t - n_r + r]
            mf += x[t + r]
            amax = max(amax, abs(x[t - n_r + r]), abs(x[t + r]))
        mp /= n_r
        mf /= n_r
        vp = 0.0
        vf = 0.0
        for r in range(n_r):
            dp = x[t - n_r + r] - mp
            df = x[t + r] - mf
            vp += dp * dp
            vf += df * df
        vp /= n_r
        vf /= n_r
        dmean = abs(mf - mp)
        dvar = abs(vf - vp)
        if dmean <= _STAT_TOL * n_r * amax:
            dmean = 0.0
        if dvar <= _STAT_TOL * n_r * amax * amax:
            dvar = 0.0
        value = xhat * dmean * dvar  # Eq. (11)
        out[t] = value
        if not math.isfinite(value):
            finite = False
    return finite


@njit(cache=True)
def _extend_channels(
    x, n_x, raw, ws, ns, centre, U, S, L, t_next, k_next, n_new
):  # pragma: no cover
    """Steps 1-6 of every channel for the samples ``x[:, :n_x]`` (the engine of _RSSTBank).

    Channel ``c`` has windows ``(ws[c], ns[c])``, samples ``x[c]``, raw scores ``raw[c]`` (final
    below ``t_next[c]``) and a ring of Hankel decompositions (slot ``k % R``) that holds matrices
    up to ``k_next[c]``: ``S[c]``, ``L[c]`` and block ``c`` of the flat ``U``, where the channels'
    blocks of ``R m w`` values (``m = min(w, n)``) follow one another. Computes the scores
    ``t_next[c] <= t < n_x - max(n, w - 1)`` that the samples now complete, decomposing only the
    matrices not in the ring, and sets ``n_new[c]`` to their number. Returns 0; or, changing
    nothing, the ring size ``R`` the new scores need if the ring is smaller; or -1 if a score
    overflowed (then ``raw``, ``t_next`` and ``k_next`` are left as they were).
    """
    n_ch = x.shape[0]
    ring = L.shape[1]
    need = 0
    for c in range(n_ch):
        t1 = n_x - max(ns[c], ws[c] - 1)
        if t1 > t_next[c]:
            need = max(need, t1 - t_next[c] + ns[c] + 1)  # matrices t0 - n - w + 1 .. t1 - w + 1
    if need > ring:
        return need
    finite = True
    block = 0  # where channel c's block of U starts
    for c in range(n_ch):
        w = ws[c]
        n = ns[c]
        m = min(w, n)
        Uc = U[block : block + ring * m * w].reshape((ring, m, w))
        block += ring * m * w
        t0 = t_next[c]
        t1 = n_x - max(n, w - 1)
        n_new[c] = 0
        if t1 <= t0:
            continue
        k_lo, k_hi = t0 - n - w + 1, t1 - w + 2  # Hankel matrices needed by t0 <= t < t1
        start = max(k_lo, k_next[c])  # earlier ones are in the ring (H_f then, H_p now)
        _decompose_into(x[c], start, k_hi, w, n, centre, Uc, S[c], L[c], 0, ring)
        if not _raw_into(x[c], t0, t1, w, n, Uc, S[c], L[c], 0, ring, raw[c]):
            finite = False
        n_new[c] = t1 - t0
    if not finite:
        for c in range(n_ch):
            for t in range(t_next[c], t_next[c] + n_new[c]):
                raw[c, t] = 0.0
            n_new[c] = 0
        return -1
    for c in range(n_ch):
        if n_new[c] > 0:
            t_next[c] += n_new[c]
            k_next[c] = t_next[c] - ws[c] + 2  # k_hi
    return 0


@njit(cache=True)
def _normalise_into(raw, n_x, half, noise_floor, out, queue):  # pragma: no cover - compiled
    """Step 7 of ``raw[:n_x]`` into ``out[:n_x]``, bit for bit as :func:`normalise_scores`.

    ``M(t)`` is the running maximum over ``|tau - t| <= half`` (a monotone queue of indices in
    ``queue``, O(n_x)); maxima and the IEEE division are exact, so the result is the same as
    ``scipy.ndimage.maximum_filter1d`` followed by the same division.
    """
    top = 0.0
    for t in range(n_x):
        if raw[t] > top:
            top = raw[t]
    floor = noise_floor * top
    head = 0
    tail = 0
    nxt = 0  # next index to enter the window
    for t in range(n_x):
        hi = min(t + half, n_x - 1)
        while nxt <= hi:
            v = raw[nxt]
            while tail > head and raw[queue[tail - 1]] <= v:
                tail -= 1
            queue[tail] = nxt
            tail += 1
            nxt += 1
        while queue[head] < t - half:
            head += 1
        den = max(raw[queue[head]], floor)
        out[t] = raw[t] / den if den > 0.0 else 0.0


@njit(cache=True)
def _sort_by_height(heights, count, order):  # pragma: no cover - compiled
    """``order[:count]``: indices of ``heights[:count]`` in increasing height (heap sort)."""
    for a in range(count):
        order[a] = a
    for end in range(count, 1, -1):
        if end == count:  # build the max-heap
            first = count // 2 - 1
        else:
            first = 0
        for top in range(first, -1, -1):  # sift order[top] down in order[:end]
            root = top
            while True:
                child = 2 * root + 1
                if child >= end:
                    break
                if child + 1 < end and heights[order[child + 1]] > heights[order[child]]:
                    child += 1
                if heights[order[child]] <= heights[order[root]]:
                    break
                order[root], order[child] = order[child], order[root]
                root = child
        order[0], order[end - 1] = order[end - 1], order[0]  # the largest to the end


@njit(cache=True)
def _find_peaks_into(x, n_x, threshold, distance, peaks, heights, scratch):  # pragma: no cover
    """``scipy.signal.find_peaks(x[:n_x], height=threshold, distance=distance)`` into ``peaks``.

    Returns the number of peaks (``peaks[:count]``, increasing), or -1 when two peaks of equal
    height are closer than ``distance``: scipy then keeps the one its (unstable) sort of the
    heights puts last, which this function does not reproduce, so the caller asks scipy.
    ``peaks``, ``heights`` (``>= n_x // 2 + 1``) and ``scratch`` (int, ``(2, >= n_x // 2 + 1)``)
    are work space.
    """
    # local maxima, plateaus at their middle (rounded down), as scipy's _local_maxima_1d
    count = 0
    i = 1
    i_max = n_x - 1
    while i < i_max:
        if x[i - 1] < x[i]:
            i_ahead = i + 1
            while i_ahead < i_max and x[i_ahead] == x[i]:
                i_ahead += 1
            if x[i_ahead] < x[i]:
                if threshold <= x[i]:  # the height condition
                    peaks[count] = (i + i_ahead - 1) // 2
                    heights[count] = x[i]
                    count += 1
                i = i_ahead
        i += 1
    if distance <= 1 or count < 2:
        return count
    # the distance condition: highest first, a kept peak removes the others within distance
    for a in range(count):
        b = a + 1
        while b < count and peaks[b] - peaks[a] < distance:
            if heights[b] == heights[a]:
                return -1
            b += 1
    keep = scratch[0]  # 1 keep, 0 removed
    order = scratch[1]
    _sort_by_height(heights, count, order)  # order[count - 1] is the highest peak
    for a in range(count):
        keep[a] = 1
    for r in range(count - 1, -1, -1):
        j = order[r]
        if keep[j] == 0:
            continue
        k = j - 1
        while k >= 0 and peaks[j] - peaks[k] < distance:
            keep[k] = 0
            k -= 1
        k = j + 1
        while k < count and peaks[k] - peaks[j] < distance:
            keep[k] = 0
            k += 1
    kept = 0
    for a in range(count):
        if keep[a]:
            peaks[kept] = peaks[a]
            kept += 1
    return kept


@njit(cache=True)
def _events_channels(raw, n_x, ws, ns, noise_floor, threshold, seps, scores):  # pragma: no cover
    """Step 7 and the changing times of every channel, merged in time order (then channel).

    Returns ``(times, channels, inexact)``: the events of the channels whose peaks
    _find_peaks_into could pick, and a flag per channel where it could not (equal-height peaks
    within the separation; the caller then asks scipy). ``scores[c, :n_x]`` gets channel ``c``'s
    normalised score.
    """
    n_ch = raw.shape[0]
    size = n_x // 2 + 1  # more than the local maxima of n_x samples
    queue = np.empty(max(n_x, 1), np.int64)
    heights = np.empty(size)
    scratch = np.empty((2, size), np.int64)
    ev_t = np.empty(n_ch * size, np.int64)  # channel c's peaks at ev_t[start[c] : start[c + 1]]
    start = np.zeros(n_ch + 1, np.int64)
    inexact = np.zeros(n_ch, np.bool_)
    for c in range(n_ch):
        _normalise_into(raw[c], n_x, ws[c] + ns[c] - 1, noise_floor, scores[c], queue)
        count = _find_peaks_into(
            scores[c], n_x, threshold, seps[c], ev_t[start[c] :], heights, scratch
        )
        if count < 0:
            inexact[c] = True
            count = 0
        start[c + 1] = start[c] + count
    n_ev = start[n_ch]
    times = np.empty(n_ev, np.int64)
    channels = np.empty(n_ev, np.int64)
    pos = start[:n_ch].copy()
    for out in range(n_ev):  # merge the channels' sorted lists; ties: lower channel first
        best = -1
        for c in range(n_ch):
            if pos[c] < start[c + 1] and (best < 0 or ev_t[pos[c]] < ev_t[pos[best]]):
                best = c
        times[out] = ev_t[pos[best]]
        channels[out] = best
        pos[best] += 1
    return times, channels, inexact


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
