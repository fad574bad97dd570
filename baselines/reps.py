"""Episodic relative entropy policy search (REPS), as the multi-phase paper uses it (Section III-B).

"Towards Learning Hierarchical Skills for Multi-Phase Manipulation Tasks", Section III-B: the
goal ``g`` and the shape weights ``w`` of each DMP are drawn from a Gaussian search distribution
``N(mu, Sigma)``; after evaluating samples, REPS "computes a new policy that maximizes the
expected reward, while limiting the Kullback Leibler divergence between the old and new policies
``epsilon >= D_KL(N(mu', Sigma') || N(mu, Sigma))``" with ``epsilon = 0.5`` (Section IV-B); the
paper defers the details to Deisenroth, Neumann and Peters' survey (2013, Section 2.4.2.4), whose
episodic form is implemented here (the paper numbers no equations):

* sample weights ``d_i = exp(R_i / eta)`` of the ``N`` evaluated parameter vectors;
* the temperature ``eta > 0`` minimises the dual
  ``g(eta) = eta * epsilon + eta * log((1 / N) sum_i exp(R_i / eta))``, whose gradient is
  ``g'(eta) = epsilon + log((1 / N) sum_i exp(R_i / eta)) - sum_i d_i R_i / (eta sum_i d_i)``;
  at the optimum the normalised weights ``p_i = d_i / sum_j d_j`` satisfy
  ``KL(p || uniform) = sum_i p_i log(N p_i) = epsilon`` (the sample version of the bound);
* the new search distribution is the weighted maximum-likelihood Gaussian
  ``mu' = sum_i p_i theta_i``, ``Sigma' = sum_i p_i (theta_i - mu')(theta_i - mu')^T``.

What is hand-written here: the dual and its gradient (a few lines; no maintained library has
episodic REPS); the optimisation is scipy's L-BFGS-B. Returns are shifted by their maximum before
exponentiating, which changes neither the weights nor the optimal ``eta``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from scipy.optimize import minimize

__all__ = ["REPS", "reps_dual", "reps_weights"]

_ETA_MIN = 1e-12  # lower bound on eta, relative to the spread of the returns


def _check_epsilon(epsilon: Any) -> float:
    try:
        eps = float(epsilon)
    except (TypeError, ValueError):
        raise ValueError(f"epsilon must be a positive finite float, got {epsilon!r}") from None
    if not math.isfinite(eps) or eps <= 0:
        raise ValueError(f"epsilon must be a positive finite float (the KL bound), got {epsilon!r}")
    return eps


def _check_returns(returns: Any) -> np.ndarray:
    r = np.asarray(returns, dtype=np.float64)
    if r.ndim != 1 or r.size < 2:
        raise ValueError(f"returns must have shape (n_samples >= 2,), got {r.shape}")
    if not np.isfinite(r).all():
        raise ValueError("returns contains NaN or inf; every sample needs a finite return")
    return r


def reps_dual(eta: float, returns: np.ndarray, epsilon: float) -> tuple[float, float]:
    """The episodic REPS dual ``g(eta)`` and its derivative (module docstring).

    Parameters
    ----------
    eta : float
        Temperature, > 0.
    returns : array, shape (n,)
        Returns (shifting them by a constant ``b`` adds ``b * eta`` to ``g`` and leaves the
        minimiser unchanged; :func:`reps_weights` shifts them so that their maximum is 0).
    epsilon : float
        KL bound.

    Returns
    -------
    g, dg : float
    """
    z = returns / eta
    m = z.max()
    w = np.exp(z - m)
    s = w.sum()
    log_mean = m + math.log(s / len(returns))
    g = eta * epsilon + eta * log_mean
    dg = epsilon + log_mean - float(w @ returns) / (eta * s)
    return g, dg


def reps_weights(returns: Any, epsilon: float = 0.5) -> tuple[np.ndarray, float]:
    """Normalised REPS sample weights and the temperature ``eta`` (Section III-B).

    Parameters
    ----------
    returns : array_like, shape (n,)
        Return of each sampled parameter vector (higher is better).
    epsilon : float, default 0.5
        KL bound between the weighted and the sample distribution (the paper: 0.5).

    Returns
    -------
    weights : array, shape (n,)
        ``p_i``, summing to 1, with ``KL(p || uniform) = epsilon`` whenever that is reachable,
        i.e. ``epsilon < log(n / n_max)`` with ``n_max`` the number of samples sharing the best
        return; beyond that the weights approach uniform weights on the best samples, and equal
        returns give uniform weights.
    eta : float
        The dual's minimiser (``inf`` for equal returns).

    Raises
    ------
    ValueError
        If ``epsilon`` is not positive and finite, or ``returns`` is not a finite 1-D array of at
        least two samples.
    """
    eps = _check_epsilon(epsilon)
    r = _check_returns(returns)
    r = r - r.max()
    spread = float(-r.min())
    n = len(r)
    if spread == 0.0:
        return np.full(n, 1.0 / n), math.inf
    # eta from the dual by L-BFGS-B with the analytic gradient, on eta / spread (scale-free)
    res = minimize(
        lambda x: _scaled(x[0], r / spread, eps),
        x0=np.array([1.0]),
        jac=True,
        method="L-BFGS-B",
        bounds=[(_ETA_MIN, None)],
        options={"ftol": 1e-15, "gtol": 1e-12, "maxiter": 1000},
    )
    eta = float(res.x[0]) * spread
    w = np.exp((r - r.max()) / eta)
    return w / w.sum(), eta


def _scaled(x: float, r: np.ndarray, eps: float) -> tuple[float, np.ndarray]:
    g, dg = reps_dual(x, r, eps)
    return g, np.array([dg])


class REPS:
    """Episodic REPS with a Gaussian search distribution (Section III-B, ``epsilon = 0.5``).

    Parameters
    ----------
    epsilon : float, default 0.5
        KL bound per update, > 0.

    Attributes
    ----------
    eta_ : float
        Temperature of the latest :meth:`weights` call.
    kl_ : float
        ``KL(p || uniform)`` of the latest weights.

    Example:
        >>> import numpy as np
        >>> from baselines.reps import REPS
        >>> rng = np.random.default_rng(0)
        >>> mean, cov = np.zeros(2), np.eye(2)
        >>> reps = REPS(epsilon=0.5)
        >>> for _ in range(20):
        ...     params = rng.multivariate_normal(mean, cov, size=50)
        ...     returns = -((params - [1.0, -2.0]) ** 2).sum(axis=1)
        ...     mean, cov = reps.update(params, returns)
        >>> bool(np.allclose(mean, [1.0, -2.0], atol=0.1))
        True
    """

    def __init__(self, epsilon: float = 0.5) -> None:
        self.epsilon = _check_epsilon(epsilon)
        self.eta_ = math.nan
        self.kl_ = math.nan

    def weights(self, returns: Any) -> np.ndarray:
        """Sample weights ``p_i`` from the dual (see :func:`reps_weights`); shape (n,)."""
        p, self.eta_ = reps_weights(returns, self.epsilon)
        nz = p > 0
        self.kl_ = float(p[nz] @ np.log(len(p) * p[nz]))
        return p

    def update(self, params: Any, returns: Any) -> tuple[np.ndarray, np.ndarray]:
        """The weighted maximum-likelihood Gaussian of the sampled parameters.

        Parameters
        ----------
        params : array_like, shape (n, d)
            Sampled parameter vectors ``theta_i``.
        returns : array_like, shape (n,)

        Returns
        -------
        mean : array, shape (d,)
        cov : array, shape (d, d)
            ``sum_i p_i (theta_i - mean)(theta_i - mean)^T`` (not inflated: add exploration noise
            outside if the search distribution collapses too early).
        """
        theta = np.asarray(params, dtype=np.float64)
        if theta.ndim == 1:
            theta = theta[:, None]
        r = _check_returns(returns)
        if theta.ndim != 2 or theta.shape[0] != r.shape[0]:
            raise ValueError(
                f"params must have shape (n_samples, d) with n_samples = len(returns) = "
                f"{r.shape[0]}, got {theta.shape}"
            )
        if not np.isfinite(theta).all():
            raise ValueError("params contains NaN or inf")
        p = self.weights(r)
        mean = p @ theta
        diff = theta - mean
        cov = (diff * p[:, None]).T @ diff
        return mean, 0.5 * (cov + cov.T)
