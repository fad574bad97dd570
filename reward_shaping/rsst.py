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
  (about 23 us per ``gesdd`` against about 5 us here), and a kernel whose result for one window
  depends only on that window's samples makes the incremental :class:`RSSTStream` *exactly* equal
  (bit for bit) to the offline :func:`rsst_scores`. Every Hankel matrix is decomposed once and
  used twice (as future matrix at ``t`` and past matrix at ``t + n + 1``).
* :func:`rsst_scores_reference` is the plain per-window ``np.linalg.svd`` loop of the same
  definition, kept as the readable specification, the test oracle and the benchmark baseline.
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

import math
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
_INITIAL_CAPACITY = 256  # samples, RSSTStream buffers (doubled when full)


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
        d[j] = V[n - 1, j]
    for i in range(n - 1, 0, -1):
        scale = 0.0
        h = 0.0
        for k in range(i):
            scale += abs(d[k])
        if scale == 0.0:
            e[i] = d[i - 1]
            for j in range(i):
                d[j] = V[i - 1, j]
                V[i, j] = 0.0
                V[j, i] = 0.0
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
                V[j, i] = f
                g = e[j] + V[j, j] * f
                for k in range(j + 1, i):
                    g += V[k, j] * d[k]
                    e[k] += V[k, j] * f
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
                    V[k, j] -= f * e[k] + g * d[k]
                d[j] = V[i - 1, j]
                V[i, j] = 0.0
        d[i] = h
    for i in range(n - 1):
        V[n - 1, i] = V[i, i]
        V[i, i] = 1.0
        h = d[i + 1]
        if h != 0.0:
            for k in range(i + 1):
                d[k] = V[k, i + 1] / h
            for j in range(i + 1):
                g = 0.0
                for k in range(i + 1):
                    g += V[k, i + 1] * V[k, j]
                for k in range(i + 1):
                    V[k, j] -= g * d[k]
        for k in range(i + 1):
            V[k, i + 1] = 0.0
    for j in range(n):
        d[j] = V[n - 1, j]
        V[n - 1, j] = 0.0
    V[n - 1, n - 1] = 1.0
    e[0] = 0.0


@njit(cache=True)
def _tql2(V, d, e, n):  # pragma: no cover - compiled
    """Eigenvalues ``d`` and eigenvectors (columns of ``V``) of the tridiagonal from _tred2.

    Implicit QL with shifts (EISPACK tql2). The entries are O(1) after the power-of-two
    scaling in _hankel_decompositions, so ``sqrt(p*p + q*q)`` cannot overflow (and is much
    cheaper than ``hypot``).
    """
    for i in range(1, n):
        e[i - 1] = e[i]
    e[n - 1] = 0.0
    f = 0.0
    tst1 = 0.0
    for el in range(n):
        tst1 = max(tst1, abs(d[el]) + abs(e[el]))
        m = el
        while m < n - 1:
            if abs(e[m]) <= _EPS * tst1:
                break
            m += 1
        if m > el:
            for _ in range(_MAX_QL_ITERATIONS):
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
                f += h
                p = d[m]
                c = 1.0
                c2 = c
                c3 = c
                el1 = e[el + 1]
                s = 0.0
                s2 = 0.0
                for i in range(m - 1, el - 1, -1):
                    c3 = c2
                    c2 = c
                    s2 = s
                    g = c * e[i]
                    h = c * p
                    r = math.sqrt(p * p + e[i] * e[i])
                    e[i + 1] = s * r
                    s = e[i] / r
                    c = p / r
                    p = c * d[i] - s * g
                    d[i + 1] = h + s * (c * g + s * d[i])
                    for k in range(n):
                        h = V[k, i + 1]
                        V[k, i + 1] = s * V[k, i] + c * h
                        V[k, i] = c * V[k, i] - s * h
                p = -s * s2 * c3 * el1 * e[el] / dl1
                e[el] = s * p
                d[el] = c * p
                if not (abs(e[el]) > _EPS * tst1):
                    break
        d[el] = d[el] + f
        e[el] = 0.0


@njit(cache=True)
def _hankel_decompositions(x, k0, k1, n_r, n_c, centre):  # pragma: no cover - compiled
    """Left singular vectors, singular values and ``l`` of the Hankel matrices ``k0 <= k < k1``.

    Hankel matrix ``k`` is ``M_k[i, j] = x[k + i + j]`` (``n_r x n_c``), i.e. the columns
    ``seq(k + n_r - 1), ..., seq(k + n_r + n_c - 2)``; ``H_p(t) = M_{t-n_c-n_r+1}`` and
    ``H_f(t) = M_{t-n_r+2}``. Returns ``U`` (K, m, n_r) with the singular vectors as rows, sorted
    by singular value; ``S`` (K, m) descending; ``L`` (K,) the step-3 count. The result for one
    ``k`` depends only on ``x[k : k + n_r + n_c - 1]`` (no state carried between matrices).
    """
    m = min(n_r, n_c)
    n_k = k1 - k0
    U = np.zeros((n_k, m, n_r))
    S = np.zeros((n_k, m))
    L = np.zeros(n_k, np.int64)
    H = np.empty((n_r, n_c))
    V = np.empty((m, m))
    d = np.empty(m)
    e = np.empty(m)
    order = np.empty(m, np.int64)
    span = n_r + n_c - 1
    gram_rows = n_r <= n_c  # eigenvectors of H H^T are U directly
    for kk in range(n_k):
        k = k0 + kk
        x0 = x[k]
        flat = True
        for i in range(1, span):
            if x[k + i] != x0:
                flat = False
                break
        if flat and (centre or x0 == 0.0):
            continue  # the zero matrix: s = 0, l = 0
        amax = 0.0
        for j in range(n_c):
            mu = 0.0
            if centre:
                total = 0.0
                for i in range(n_r):
                    total += x[k + i + j]
                mu = total / n_r
            for i in range(n_r):
                v = x[k + i + j] - mu
                H[i, j] = v
                if abs(v) > amax:
                    amax = abs(v)
        if amax == 0.0:
            continue
        expo = math.frexp(amax)[1]
        scale = math.ldexp(1.0, -expo)  # exact: a power of two
        for i in range(n_r):
            for j in range(n_c):
                H[i, j] *= scale
        if gram_rows:
            for a in range(m):
                for b in range(a + 1):
                    acc = 0.0
                    for j in range(n_c):
                        acc += H[a, j] * H[b, j]
                    V[a, b] = acc
                    V[b, a] = acc
        else:
            for a in range(m):
                for b in range(a + 1):
                    acc = 0.0
                    for i in range(n_r):
                        acc += H[i, a] * H[i, b]
                    V[a, b] = acc
                    V[b, a] = acc
        _tred2(V, d, e, m)
        _tql2(V, d, e, m)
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
            o = order[j]
            lam = d[o]
            sig = math.sqrt(lam) if lam > 0.0 else 0.0  # scaled singular value
            S[kk, j] = math.ldexp(sig, expo)
            if gram_rows:
                for i in range(n_r):
                    U[kk, j, i] = V[i, o]
            elif sig > 0.0:
                for i in range(n_r):
                    acc = 0.0
                    for b in range(n_c):
                        acc += H[i, b] * V[b, o]
                    U[kk, j, i] = acc / sig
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
    return U, S, L


@njit(cache=True)
def _raw_kernel(x, t0, t1, n_r, n_c, U, S, L, kbase):  # pragma: no cover - compiled
    """``x_tilde(t)`` (step 6) for ``t0 <= t < t1``; Hankel data indexed from ``kbase``."""
    out = np.zeros(t1 - t0)
    for t in range(t0, t1):
        kp = t - n_c - n_r + 1 - kbase
        kf = t - n_r + 2 - kbase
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
        out[t - t0] = xhat * dmean * dvar  # Eq. (11)
    return out


def _raw_range(x: np.ndarray, t0: int, t1: int, w: int, n: int, centre: bool) -> np.ndarray:
    """``x_tilde`` for ``t0 <= t < t1`` of a validated signal (all windows inside ``x``)."""
    k0 = t0 - n - w + 1
    k1 = t1 - w + 2
    U, S, L = _hankel_decompositions(x, k0, k1, w, n, centre)
    return _raw_kernel(x, t0, t1, w, n, U, S, L, k0)


def _check_overflow(raw: np.ndarray, name: str = "x") -> None:
    if not np.all(np.isfinite(raw)):
        raise ValueError(
            f"{name} too large: the Eq. (11) filter |mu_f - mu_p| * |var_f - var_p| "
            "overflowed; rescale the signal (the scores do not depend on its scale)"
        )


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
    raw = np.zeros(arr.size)
    raw[start:stop] = _raw_range(arr, start, stop, w, n, bool(centre))
    _check_overflow(raw)
    return raw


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


class RSSTStream:
    """RSST of a signal fed chunk by chunk; ``scores()`` equals :func:`rsst_scores` exactly.

    Each :meth:`extend` decomposes only the Hankel matrices completed by the new samples and
    computes ``x_tilde(t)`` (steps 1-6) only for the samples whose future windows they complete:
    ``x_tilde(t)`` is final as soon as sample ``t + max(n, w - 1)`` has arrived. Step 7 needs the
    neighbours within ``+-(w + n)`` and the largest ``x_tilde`` so far, so :meth:`scores`
    re-normalises the stored raw scores (O(n_samples), no linear algebra). After any chunking,
    ``scores()`` is bit-for-bit ``rsst_scores(samples_so_far, w, n, ...)``; before
    ``min_length(w, n)`` samples have arrived it is all zeros (``rsst_scores`` would raise).

    Memory: the samples and raw scores of the current episode (two float arrays, doubled when
    full) plus the ``n + 1`` most recent Hankel decompositions; :meth:`reset` empties them and
    keeps the allocated capacity, so memory is bounded by the longest episode.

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
        self._x = np.empty(_INITIAL_CAPACITY)
        self._raw = np.zeros(_INITIAL_CAPACITY)
        self.reset()

    def reset(self) -> None:
        """Forget all samples (start a new episode); the buffers keep their capacity."""
        self._n = 0
        self._t_next = self.w + self.n - 1  # first sample whose x_tilde is not computed yet
        self._raw[:] = 0.0
        m = min(self.w, self.n)
        self._kbase = 0
        self._U = np.zeros((0, m, self.w))
        self._S = np.zeros((0, m))
        self._L = np.zeros(0, np.int64)
        self._scores: np.ndarray | None = None

    @property
    def n_samples(self) -> int:
        """Number of samples received since the last :meth:`reset`."""
        return self._n

    @property
    def n_final(self) -> int:
        """Samples ``[0, n_final)`` have their final ``x_tilde`` (later ones are still 0)."""
        return max(self._t_next, 0) if self._n >= self.min_length else 0

    def _reserve(self, size: int) -> None:
        if size <= self._x.size:
            return
        capacity = max(size, 2 * self._x.size)
        x = np.empty(capacity)
        x[: self._n] = self._x[: self._n]
        raw = np.zeros(capacity)
        raw[: self._n] = self._raw[: self._n]
        self._x, self._raw = x, raw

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
        w, n = self.w, self.n
        self._reserve(self._n + new.size)
        self._x[self._n : self._n + new.size] = new
        self._n += new.size
        self._scores = None
        t0, t1 = self._t_next, self._n - max(n, w - 1)
        if t1 <= t0:
            return 0
        k_lo, k_hi = t0 - n - w + 1, t1 - w + 2  # Hankel matrices needed by t0 <= t < t1
        cached_hi = self._kbase + self._L.size
        start = max(k_lo, cached_hi)
        U, S, L = _hankel_decompositions(self._x, start, k_hi, w, n, self.centre)
        keep = slice(max(k_lo - self._kbase, 0), None)
        if start > k_lo:  # reuse the decompositions of H_f(t) computed earlier as H_p now
            U = np.concatenate((self._U[keep], U))
            S = np.concatenate((self._S[keep], S))
            L = np.concatenate((self._L[keep], L))
        raw = _raw_kernel(self._x, t0, t1, w, n, U, S, L, k_lo)
        if not np.all(np.isfinite(raw)):
            self._n -= new.size  # leave the stream as it was
            _check_overflow(raw, "samples")
        self._raw[t0:t1] = raw
        self._t_next = t1
        self._U, self._S, self._L, self._kbase = U, S, L, k_lo
        return t1 - t0

    def samples(self) -> np.ndarray:
        """Copy of the samples so far, shape (n_samples,)."""
        return self._x[: self._n].copy()

    def raw_scores(self) -> np.ndarray:
        """``x_tilde`` so far, shape (n_samples,) (0 where not final yet, as at the edges)."""
        return self._raw[: self._n].copy()

    def scores(self) -> np.ndarray:
        """Normalised scores of the samples so far, shape (n_samples,).

        Equal (``np.array_equal``) to ``rsst_scores(self.samples(), w, n, ...)`` whenever at
        least ``min_length(w, n)`` samples have arrived; zeros before.
        """
        if self._scores is None:
            if self._n < self.min_length:
                self._scores = np.zeros(self._n)
            else:
                self._scores = normalise_scores(
                    self._raw[: self._n], self.w, self.n, noise_floor=self.noise_floor
                )
        return self._scores.copy()
