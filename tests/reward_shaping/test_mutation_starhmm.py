"""STARHMM numerics against independent oracles (closes mutation-testing survivors).

The oracles are written here, not taken from :mod:`reward_shaping.starhmm`: scipy's
``logsumexp``, a brute-force sum over every phase path and termination sequence of a tiny
model (the E-step's posteriors and likelihood), and a probability-space forward filter (the
online filter). The models are built by ``STARHMM.from_params`` with literal parameters.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from scipy.special import expit, softmax
from scipy.special import logsumexp as scipy_logsumexp

from reward_shaping.starhmm import STARHMM, logsumexp

# --- a 2-phase model on a 1-d state with one action and 2 features -----------------------------
A2 = np.array([[[1.0]], [[0.9]]])
B2 = np.array([[[0.5]], [[-0.3]]])
C2 = np.array([[0.1], [-0.05]])
SIGMA2 = np.array([[[0.04]], [[0.09]]])
TERM2 = np.array([[1.5, -0.4, -0.5], [-2.0, 0.7, 0.2]])  # columns: phi_0, phi_1, bias
INIT2 = np.array([[2.0, -0.5, 0.1], [-1.0, 0.8, -0.3]])
FMEAN2 = np.array([0.1, -0.2])
FSCALE2 = np.array([2.0, 0.5])

STATES = np.array([[0.0], [0.12], [0.31], [0.18], [0.05]])
ACTIONS = np.array([[0.2], [0.4], [-0.3], [-0.2]])
FEATURES = np.array([[0.3, -0.1], [0.9, 0.4], [-0.5, 0.2], [0.1, -0.6], [0.7, 0.0]])


def model_with_features() -> STARHMM:
    return STARHMM.from_params(
        A2, B2, C2, SIGMA2, TERM2, INIT2, feature_mean=FMEAN2, feature_scale=FSCALE2
    )


def model_on_states() -> STARHMM:
    """No actions, the state is its own feature; the drifts ``c`` differ by phase."""
    term = np.array([[1.2, -0.3], [-0.8, 0.4]])
    init = np.array([[2.5, 0.2], [-1.5, -0.1]])
    return STARHMM.from_params(A2, np.zeros((2, 1, 0)), C2, SIGMA2, term, init)


def phi_row(f: np.ndarray, mean: np.ndarray, scale: np.ndarray) -> np.ndarray:
    return np.append((np.asarray(f, np.float64) - mean) / scale, 1.0)


def transition_matrix(term: np.ndarray, init: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """``T[i, j] = (1 - sigma_i) delta_ij + sigma_i pi_j`` at the features ``phi`` (with bias)."""
    sig = expit(term @ phi)
    return np.diag(1.0 - sig) + sig[:, None] * softmax(init @ phi)[None, :]


def emissions(
    A: np.ndarray, B: np.ndarray, c: np.ndarray, sigma: np.ndarray, s: np.ndarray, a: np.ndarray
) -> np.ndarray:
    """``em[t, j] = N(s_{t+1}; A_j s_t + B_j a_t + c_j, Sigma_j)`` (1-d states)."""
    out = np.empty((len(s) - 1, len(A)))
    for t in range(len(s) - 1):
        for j in range(len(A)):
            mu = A[j, 0, 0] * s[t, 0] + (B[j, 0] @ a[t] if B.shape[2] else 0.0) + c[j, 0]
            var = sigma[j, 0, 0]
            out[t, j] = np.exp(-0.5 * (s[t + 1, 0] - mu) ** 2 / var) / np.sqrt(2 * np.pi * var)
    return out


def brute_force(
    s: np.ndarray, a: np.ndarray, f: np.ndarray
) -> tuple[float, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Log-likelihood and posteriors of ``model_with_features`` by summing every phase path and
    termination sequence: ``gamma[t, i] = p(rho_t = i)``, ``pos[t, i] / neg[t, i] =
    p(rho_{t-1} = i, eps_{t-1} = 1 / 0)``, ``init_r[t, j] = p(rho_t = j, eps_{t-1} = 1)``
    (``init_r[0] = gamma[0]``), all given the trajectory."""
    em = emissions(A2, B2, C2, SIGMA2, s, a)
    phis = [phi_row(row, FMEAN2, FSCALE2) for row in f]
    n, k = em.shape
    sig = [expit(TERM2 @ p) for p in phis]
    pi = [softmax(INIT2 @ p) for p in phis]
    total = 0.0
    gamma, pos, neg, init_r = (np.zeros((n, k)) for _ in range(4))
    for path in itertools.product(range(k), repeat=n):
        for eps in itertools.product((0, 1), repeat=n - 1):
            w = pi[0][path[0]] * np.prod([em[t, path[t]] for t in range(n)])
            for t in range(1, n):
                i, j = path[t - 1], path[t]
                if eps[t - 1]:
                    w *= sig[t][i] * pi[t][j]
                else:
                    w *= (1.0 - sig[t][i]) * (i == j)
            total += w
            for t in range(n):
                gamma[t, path[t]] += w
            init_r[0, path[0]] += w
            for t in range(1, n):
                (pos if eps[t - 1] else neg)[t, path[t - 1]] += w
                if eps[t - 1]:
                    init_r[t, path[t]] += w
    return float(np.log(total)), gamma / total, pos / total, neg / total, init_r / total


def naive_filter(
    model: str, s: np.ndarray, a: np.ndarray, f: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Predictive and filtered phase distributions after each sample, in probability space:
    ``filt_0 = pred_0 = pi(s_0)``, ``filt_r ~ em_{r-1} * pred_{r-1}``, ``pred_r = filt_r
    T(s_r)``."""
    if model == "features":
        A, B, c, sig, term, init, mean, scale = A2, B2, C2, SIGMA2, TERM2, INIT2, FMEAN2, FSCALE2
    else:
        A, B, c, sig = A2, np.zeros((2, 1, 0)), C2, SIGMA2
        term = np.array([[1.2, -0.3], [-0.8, 0.4]])
        init = np.array([[2.5, 0.2], [-1.5, -0.1]])
        mean, scale = np.zeros(1), np.ones(1)
    em = emissions(A, B, c, sig, s, a)
    pred, filt = np.empty((len(s), 2)), np.empty((len(s), 2))
    pred[0] = filt[0] = softmax(init @ phi_row(f[0], mean, scale))
    for r in range(1, len(s)):
        alpha = em[r - 1] * pred[r - 1]
        filt[r] = alpha / alpha.sum()
        pred[r] = filt[r] @ transition_matrix(term, init, phi_row(f[r], mean, scale))
    return pred, filt


# --- logsumexp ---------------------------------------------------------------------------------
def test_logsumexp_shifts_each_row_by_its_own_maximum() -> None:
    """Rows of very different scale (1000, 0, -1000) are each exact: no overflow to inf for the
    large row, no underflow to -inf for the small one (the shift is per row, not global)."""
    z = np.array([[1000.0, 1000.0, 999.0], [0.0, 0.0, -1.0], [-1000.0, -1000.0, -1001.0]])
    expected = scipy_logsumexp(z, axis=1)
    np.testing.assert_allclose(logsumexp(z, axis=1), expected, rtol=1e-14)
    np.testing.assert_allclose(expected[0], 1000.0 + np.log(2.0 + np.exp(-1.0)), rtol=1e-15)
    np.testing.assert_allclose(logsumexp(z.T, axis=0), expected, rtol=1e-14)
    assert logsumexp(np.array([1000.0, 1000.0])) == pytest.approx(1000.0 + np.log(2.0))


def test_logsumexp_removes_only_the_reduced_axis() -> None:
    """Shape (1, 3) over axis 1 gives shape (1,), shape (3, 1) over axis 0 gives (1,) too (a
    unit axis that is not reduced stays), ``keepdims`` keeps the reduced one."""
    z = np.array([[0.5, -1.0, 2.0]])
    out = logsumexp(z, axis=1)
    assert out.shape == (1,)
    np.testing.assert_allclose(out, scipy_logsumexp(z, axis=1), rtol=1e-15)
    assert logsumexp(z.T, axis=0).shape == (1,)
    assert logsumexp(z, axis=1, keepdims=True).shape == (1, 1)


# --- E-step, log-likelihood, posteriors ---------------------------------------------------------
def test_estep_statistics_equal_the_brute_force_sum_over_paths() -> None:
    """The E-step's likelihood, ``gamma``, termination statistics ``pos``/``neg`` and initiation
    statistics ``init_r`` equal the brute-force sums over all 2^4 paths x 2^3 terminations."""
    model = model_with_features()
    data, _ = model._data_for(STATES, ACTIONS, FEATURES)
    ll, gamma, pos, neg, init_r = model._estep(data)
    e_ll, e_gamma, e_pos, e_neg, e_init = brute_force(STATES, ACTIONS, FEATURES)
    assert ll == pytest.approx(e_ll, rel=1e-12)
    np.testing.assert_allclose(gamma, e_gamma, atol=1e-12)
    np.testing.assert_allclose(pos, e_pos, atol=1e-12)
    np.testing.assert_allclose(neg, e_neg, atol=1e-12)
    np.testing.assert_allclose(init_r, e_init, atol=1e-12)
    np.testing.assert_allclose(pos[1:].sum(1) + neg[1:].sum(1), 1.0, atol=1e-12)


def test_log_likelihood_and_posteriors_of_two_trajectories() -> None:
    """``log_likelihood`` of a list sums both trajectories (not the first alone);
    ``predict_proba`` of a list returns a list with each trajectory's posteriors."""
    model = model_with_features()
    s2, a2, f2 = STATES[::-1].copy(), ACTIONS[::-1].copy(), FEATURES[::-1].copy()
    ll1, g1, *_ = brute_force(STATES, ACTIONS, FEATURES)
    ll2, g2, *_ = brute_force(s2, a2, f2)
    ll = model.log_likelihood([STATES, s2], [ACTIONS, a2], [FEATURES, f2])
    assert ll == pytest.approx(ll1 + ll2, rel=1e-12)
    post = model.predict_proba([STATES, s2], [ACTIONS, a2], [FEATURES, f2])
    assert isinstance(post, list) and len(post) == 2
    np.testing.assert_allclose(post[0], g1, atol=1e-12)
    np.testing.assert_allclose(post[1], g2, atol=1e-12)
    single = model.predict_proba(STATES, ACTIONS, FEATURES)
    assert single.shape == (4, 2)
    np.testing.assert_allclose(single, g1, atol=1e-12)


# --- transition_prob ---------------------------------------------------------------------------
def test_transition_prob_uses_the_given_features() -> None:
    """``transition_prob(s, i, features)`` is row ``i`` of ``T`` at the given features (which
    differ from the state), for one state and for a batch with per-row phases."""
    model = model_with_features()
    for n, phase in ((1, 0), (2, 1), (3, 0)):
        expected = transition_matrix(TERM2, INIT2, phi_row(FEATURES[n], FMEAN2, FSCALE2))[phase]
        out = model.transition_prob(STATES[n], phase, FEATURES[n])
        assert out.shape == (2,)
        np.testing.assert_allclose(out, expected, rtol=1e-13)
    phases = np.array([1, 0, 1])
    batch = model.transition_prob(STATES[1:4], phases, FEATURES[1:4])
    for r, (n, i) in enumerate(zip((1, 2, 3), phases, strict=True)):
        expected = transition_matrix(TERM2, INIT2, phi_row(FEATURES[n], FMEAN2, FSCALE2))[i]
        np.testing.assert_allclose(batch[r], expected, rtol=1e-13)


def test_transition_prob_computes_in_float64_whatever_the_input_type() -> None:
    """Long-double states and features are read as float64: float64 out, the same numbers."""
    model = model_on_states()
    term = np.array([[1.2, -0.3], [-0.8, 0.4]])
    init = np.array([[2.5, 0.2], [-1.5, -0.1]])
    s = np.array([[0.3], [-0.7]])
    out = model.transition_prob(s.astype(np.longdouble), 1)
    assert out.dtype == np.float64
    for r in range(2):
        expected = transition_matrix(term, init, np.array([s[r, 0], 1.0]))[1]
        np.testing.assert_allclose(out[r], expected, rtol=1e-13)
    m2 = model_with_features()
    out2 = m2.transition_prob(STATES[1], 0, FEATURES[1].astype(np.longdouble))
    assert out2.dtype == np.float64


@pytest.mark.parametrize("phase", [-1, 2, [0, 2], [-1, 0]])
def test_transition_prob_rejects_a_phase_out_of_range(phase: object) -> None:
    """Phases below 0 or at/above ``n_phases`` raise ValueError (not an IndexError, nor a
    silent negative index)."""
    model = model_on_states()
    s = np.array([[0.3], [0.1]]) if isinstance(phase, list) else np.array([0.3])
    with pytest.raises(ValueError, match="phase must be in"):
        model.transition_prob(s, np.array(phase))


# --- OnlineFilter ------------------------------------------------------------------------------
def test_online_filter_with_actions_and_features_equals_the_naive_filter() -> None:
    """Predictive and filtered distributions of a model with actions, fed features that differ
    from the states, in two blocks; ``predictive``/``filtered`` hold the latest rows."""
    model = model_with_features()
    acts = np.vstack([ACTIONS, [[0.0]]])
    e_pred, e_filt = naive_filter("features", STATES, acts, FEATURES)
    filt = model.online()
    p1, f1 = filt.update(STATES[:2], acts[:2], FEATURES[:2])
    p2, f2 = filt.update(STATES[2:], acts[2:], FEATURES[2:])
    np.testing.assert_allclose(np.vstack([p1, p2]), e_pred, atol=1e-12)
    np.testing.assert_allclose(np.vstack([f1, f2]), e_filt, atol=1e-12)
    np.testing.assert_allclose(filt.predictive, e_pred[-1], atol=1e-12)
    np.testing.assert_allclose(filt.filtered, e_filt[-1], atol=1e-12)


def test_online_filter_without_actions_equals_the_naive_filter() -> None:
    """A model without actions, ``actions=None``: the drifts ``c`` (the regressors' intercept)
    enter the emissions as they should."""
    model = model_on_states()
    no_a = np.zeros((len(STATES), 0))
    e_pred, e_filt = naive_filter("states", STATES, no_a, STATES)
    pred, filt = model.online().update(STATES)
    np.testing.assert_allclose(pred, e_pred, atol=1e-12)
    np.testing.assert_allclose(filt, e_filt, atol=1e-12)


@pytest.mark.parametrize("which", ["states", "actions", "features"])
@pytest.mark.parametrize("dtype", [np.float16, np.longdouble])
def test_online_filter_reads_other_float_types_as_float64(which: str, dtype: type) -> None:
    """States, actions or features given as float16 or long double are converted to float64
    (the compiled kernel supports neither): the result is the naive filter's on those values."""
    model = model_with_features()
    arrays = {"states": STATES, "actions": np.vstack([ACTIONS, [[0.0]]]), "features": FEATURES}
    arrays = {k: (v.astype(dtype) if k == which else v) for k, v in arrays.items()}
    exact = {k: np.asarray(v, np.float64) for k, v in arrays.items()}
    e_pred, e_filt = naive_filter("features", exact["states"], exact["actions"], exact["features"])
    pred, filt = model.online().update(arrays["states"], arrays["actions"], arrays["features"])
    np.testing.assert_allclose(pred, e_pred, atol=1e-12)
    np.testing.assert_allclose(filt, e_filt, atol=1e-12)


@pytest.mark.parametrize("shape", [(3, 2), (3,)])
def test_online_filter_rejects_states_of_the_wrong_shape(shape: tuple[int, ...]) -> None:
    """States with the wrong number of columns, or 1-d, raise a ValueError naming the shape."""
    with pytest.raises(ValueError, match=r"states must have shape \(k, 1\)"):
        model_on_states().online().update(np.zeros(shape))
