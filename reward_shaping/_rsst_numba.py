"""Compiled numba kernels of the RSST (private; the definition is in :mod:`reward_shaping.rsst`).

Everything here computes Algorithm 1 of the phase transfer sequence paper exactly as
``reward_shaping/rsst.py`` defines it (steps 1-7, Eqs. (8)-(11), with its centring, tangent
rule, cluster and rounding rules); the readable specification is
:func:`reward_shaping.rsst.rsst_scores_reference`, and the tests hold the two together.

What is hand-written here, and why (speed)
------------------------------------------
* The per-window linear algebra (:func:`_decompose_into`): Householder tridiagonalisation +
  implicit QL, the EISPACK ``tred2``/``tql2`` pair, on the ``min(w, n)``-square Gram matrix of
  each Hankel matrix, rather than ``np.linalg.svd``: LAPACK's per-call cost dominates for
  10 x 10 matrices (about 20 us per ``gesdd``, and still about 10 us per matrix for
  ``np.linalg.eigh`` on a stack of Gram matrices, against about 2 us here), and a kernel whose
  result for one window depends only on that window's samples makes the incremental
  :class:`reward_shaping.rsst.RSSTStream` *exactly* equal (bit for bit) to the offline
  :func:`reward_shaping.rsst.rsst_scores`. Every Hankel matrix is decomposed once and used twice
  (as future matrix at ``t`` and past matrix at ``t + n + 1``). The kernel stores the
  eigenvectors as rows (contiguous Givens updates), runs the QL sweeps of two matrices
  interleaved (one sweep is a latency-bound chain of square roots and divisions; each matrix's
  arithmetic is unchanged, so its result does not depend on its partner), and keeps only the
  ``l`` essential singular vectors that steps 4-5 read.
* Steps 4-6 (:func:`_raw_into`) and the incremental driver of all channels
  (:func:`_extend_channels`, one call per step for a whole sensor trace).
* Step 7 and the peak picking (:func:`_normalise_into`, :func:`_find_peaks_into`,
  :func:`_events_channels`): offline, ``rsst.py`` uses ``scipy.ndimage.maximum_filter1d`` and
  ``scipy.signal.find_peaks``; the incremental engine redoes both for all channels in one call
  per step, as a running maximum and a transcription of ``find_peaks``'s ``height``/``distance``
  rules (the Python-level calls cost ~50 us per channel, more than the work): exact, tested
  against scipy, and handing a channel back to scipy itself where two peaks of equal height
  compete for one separation (scipy's pick then depends on the order its unstable sort leaves
  ties in).

Inputs are validated by the callers in ``rsst.py``; nothing here checks its arguments.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

_EPS = float(np.finfo(np.float64).eps)
# Differences at rounding level are taken as exactly 0 (see "Rounding" in reward_shaping.rsst;
# its reference implementation imports these, so the two cannot drift apart):
_CS_TOL = 1e-12  # Eq. (9) change score of a future vector lying in the past subspace
_DEGENERATE_TOL = 1e-9  # singular values closer than this times s_1 are equal (ties, clusters)
_RANK_TOL = 1e-7  # singular values below this times s_1 are 0 (numerical rank; Gram accuracy)
_STAT_TOL = 16.0 * _EPS  # times w * max|x| (means) or w * max|x|^2 (variances), Eq. (11)
_MAX_QL_ITERATIONS = 100  # per eigenvalue; tql2 needs 1-3 on these matrices
_LANES = 2  # Gram matrices diagonalised together (_tql2 interleaves two)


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
