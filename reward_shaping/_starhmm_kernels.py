"""Compiled kernels of :mod:`reward_shaping.starhmm` (private).

The definitions (the STARHMM, its messages, its EM) live in :mod:`reward_shaping.starhmm`; this
module holds only the loops that must be fast: the log-space forward and backward recursions, the
Viterbi recursion, and the online filter over a block of new samples. They are plain Python
functions compiled with numba when it is installed (a declared dependency) and run as Python
otherwise (slow but correct).

Notation (one trajectory of ``N`` transitions ``s_t -> s_{t+1}``, ``t = 0..N-1``, ``K`` phases):

* ``log_em[t, j] = log p(s_{t+1} | s_t, a_t, rho_t = j)``;
* ``log_term[t, i] = log p(eps_{t-1} = 1 | s_t, rho_{t-1} = i)`` (logistic termination),
  ``log_stay[t, i] = log(1 - exp(log_term[t, i]))``;
* ``log_init[t, j] = log p(rho_t = j | s_t, eps_{t-1} = 1)`` (softmax initiation);
* the phase transition ``p(rho_t = j | s_t, rho_{t-1} = i) = stay_i delta_ij + term_i init_j``,
  so a forward or backward step costs O(K), not O(K^2).
"""

from __future__ import annotations

import math

import numpy as np

try:  # numba is a declared dependency; the fallback keeps the package usable without it.
    import numba

    HAVE_NUMBA = True
except ImportError:  # pragma: no cover
    numba = None
    HAVE_NUMBA = False

_LOG_2PI = math.log(2.0 * math.pi)


def _lae(a: float, b: float) -> float:
    """log(exp(a) + exp(b)), safe for -inf."""
    if a == -np.inf:
        return b
    if b == -np.inf:
        return a
    if a > b:
        return a + math.log1p(math.exp(b - a))
    return b + math.log1p(math.exp(a - b))


def _lse(x: np.ndarray) -> float:
    m = -np.inf
    for v in x:
        if v > m:
            m = v
    if m == -np.inf:
        return m
    total = 0.0
    for v in x:
        total += math.exp(v - m)
    return m + math.log(total)


def _forward_py(log_em, log_term, log_stay, log_init, log_alpha, log_m):
    """Forward messages ``log_alpha[t, j] = log p(s_{1:t+1}, rho_t = j | s_0, a)``.

    ``log_m[t] = log sum_i alpha_i(t-1) term_i(s_t)`` (for t >= 1) is kept for the E-step's
    initiation statistics. Returns the log-likelihood ``log p(s_{1:N} | s_0, a)``.
    """
    n, k = log_em.shape
    for j in range(k):
        log_alpha[0, j] = log_init[0, j] + log_em[0, j]
    buf = np.empty(k)
    for t in range(1, n):
        for i in range(k):
            buf[i] = log_alpha[t - 1, i] + log_term[t, i]
        m = _lse(buf)
        log_m[t] = m
        for j in range(k):
            log_alpha[t, j] = log_em[t, j] + _lae(
                log_alpha[t - 1, j] + log_stay[t, j], m + log_init[t, j]
            )
    return _lse(log_alpha[n - 1])


def _backward_py(log_em, log_term, log_stay, log_init, log_beta):
    """Backward messages ``log_beta[t, i] = log p(s_{t+2:N} | rho_t = i, s_{t+1}, a)``."""
    n, k = log_em.shape
    for i in range(k):
        log_beta[n - 1, i] = 0.0
    e = np.empty(k)
    buf = np.empty(k)
    for t in range(n - 2, -1, -1):
        for j in range(k):
            e[j] = log_em[t + 1, j] + log_beta[t + 1, j]
            buf[j] = log_init[t + 1, j] + e[j]
        u = _lse(buf)
        for i in range(k):
            log_beta[t, i] = _lae(log_stay[t + 1, i] + e[i], log_term[t + 1, i] + u)


def _viterbi_py(log_em, log_term, log_stay, log_init):
    """Most likely phase path (max-product in log space), O(N K^2)."""
    n, k = log_em.shape
    delta = np.empty((n, k))
    back = np.zeros((n, k), dtype=np.int64)
    for j in range(k):
        delta[0, j] = log_init[0, j] + log_em[0, j]
    for t in range(1, n):
        for j in range(k):
            best = -np.inf
            arg = j
            for i in range(k):
                if i == j:
                    lp = _lae(log_stay[t, i], log_term[t, i] + log_init[t, j])
                else:
                    lp = log_term[t, i] + log_init[t, j]
                v = delta[t - 1, i] + lp
                if v > best:
                    best = v
                    arg = i
            delta[t, j] = best + log_em[t, j]
            back[t, j] = arg
    path = np.empty(n, dtype=np.int64)
    best = -np.inf
    for j in range(k):
        if delta[n - 1, j] > best:
            best = delta[n - 1, j]
            path[n - 1] = j
    for t in range(n - 1, 0, -1):
        path[t - 1] = back[t, path[t]]
    return path


def _phase_logits(phi, w, out):
    """``out[j] = w[j, :-1] . phi + w[j, -1]`` (the last column is the bias)."""
    k, d1 = w.shape
    for j in range(k):
        z = w[j, d1 - 1]
        for c in range(d1 - 1):
            z += w[j, c] * phi[c]
        out[j] = z


def _log_sig_pair(z):
    """(log sigmoid(z), log(1 - sigmoid(z))) without overflow."""
    if z >= 0:
        a = -math.log1p(math.exp(-z))
        return a, -z + a
    b = -math.log1p(math.exp(z))
    return z + b, b


def _filter_block_py(
    log_alpha,
    aux,
    started,
    prev_state,
    prev_action,
    states,
    actions,
    feats,
    W,
    Linv,
    log_norm,
    delta,
    term_w,
    init_w,
    fmean,
    fscale,
    out_pred,
    out_filt,
):
    """Advance the online forward filter over a block of new samples.

    State carried between calls: ``started`` (-1 before the first sample, 0 after one sample,
    1 once a transition has been seen), ``log_alpha`` (shape (K,): ``log p(rho_t | s_{0:t+1})``,
    normalised, or the initiation at ``s_0`` while ``started == 0``), ``aux`` (shape (3, K): log
    termination, log stay and log initiation at the latest state) and the latest state/action.

    For each new state ``s_{t+1}`` (rows of ``states``; ``actions[r]`` is the action taken at it,
    used by the next transition) this writes the filtered ``out_filt[r, j] = p(rho_t = j |
    s_{0:t+1})`` and the predictive ``out_pred[r, j] = p(rho_{t+1} = j | s_{0:t+1})`` (both the
    initiation distribution at the very first sample). Returns the new ``started``.
    """
    k = W.shape[0]
    d = states.shape[1]
    da = actions.shape[1]
    nx = d + da + 1
    x = np.empty(nx)
    res = np.empty(d)
    phi = np.empty(feats.shape[1])
    zt = np.empty(k)
    zi = np.empty(k)
    new = np.empty(k)
    for r in range(states.shape[0]):
        if started >= 0:
            # emission log p(s_{t+1} | s_t, a_t, rho_t = j), s_t = prev_state
            for c in range(d):
                x[c] = prev_state[c]
            for c in range(da):
                x[d + c] = prev_action[c]
            x[nx - 1] = 1.0
            for j in range(k):
                for p in range(d):
                    mu = delta[p] * prev_state[p]
                    for c in range(nx):
                        mu += W[j, p, c] * x[c]
                    res[p] = states[r, p] - mu
                q = 0.0
                for p in range(d):
                    acc = 0.0
                    for c in range(p + 1):
                        acc += Linv[j, p, c] * res[c]
                    q += acc * acc
                new[j] = -0.5 * q + log_norm[j]
            if started == 0:  # rho_0 ~ initiation at s_0, held in log_alpha
                for j in range(k):
                    new[j] += log_alpha[j]
            else:  # phase transition at s_t (aux holds its termination and initiation)
                m = -np.inf
                for i in range(k):
                    m = _lae(m, log_alpha[i] + aux[0, i])
                for j in range(k):
                    new[j] += _lae(log_alpha[j] + aux[1, j], m + aux[2, j])
            z = _lse(new)
            for j in range(k):
                log_alpha[j] = new[j] - z
        # termination and initiation at the new state
        for c in range(feats.shape[1]):
            phi[c] = (feats[r, c] - fmean[c]) / fscale[c]
        _phase_logits(phi, term_w, zt)
        _phase_logits(phi, init_w, zi)
        lz = _lse(zi)
        for j in range(k):
            a, b = _log_sig_pair(zt[j])
            aux[0, j] = a
            aux[1, j] = b
            aux[2, j] = zi[j] - lz
        if started == -1:
            for j in range(k):
                log_alpha[j] = aux[2, j]
                out_filt[r, j] = math.exp(aux[2, j])
                out_pred[r, j] = out_filt[r, j]
            started = 0
        else:
            started = 1
            m = -np.inf
            for i in range(k):
                m = _lae(m, log_alpha[i] + aux[0, i])
            for j in range(k):
                out_filt[r, j] = math.exp(log_alpha[j])
                out_pred[r, j] = math.exp(_lae(log_alpha[j] + aux[1, j], m + aux[2, j]))
        for c in range(d):
            prev_state[c] = states[r, c]
        for c in range(da):
            prev_action[c] = actions[r, c]
    return started


if HAVE_NUMBA:
    _jit = numba.njit(cache=True, nogil=True)
    _lae = _jit(_lae)
    _lse = _jit(_lse)
    _phase_logits = _jit(_phase_logits)
    _log_sig_pair = _jit(_log_sig_pair)
    forward = _jit(_forward_py)
    backward = _jit(_backward_py)
    viterbi = _jit(_viterbi_py)
    filter_block = _jit(_filter_block_py)
else:  # pragma: no cover
    forward = _forward_py
    backward = _backward_py
    viterbi = _viterbi_py
    filter_block = _filter_block_py
