"""PI² (Policy Improvement with Path Integrals) for DMP weights; the apple paper's simulation stage.

PI² follows Theodorou, Buchli & Schaal, *A generalized path integral control approach to
reinforcement learning*, JMLR 11 (2010), Table 2, with parameter-space exploration as the apple
paper uses it ("for each roll-out a vector of random numbers was sampled from the standard normal
distribution ... multiplied by a predefined constant ... set by trial and error to be 20"; ten
roll-outs per iteration). One iteration, for each parameter row d (one DMP axis):

.. code-block:: text

    θ_k = θ + ε_k,  ε_k ~ N(0, σ² I),  k = 1..K                     (K = 10, σ = 20)
    S_k(i) = Σ_{j=i}^{N} q_k(j)                                     cost-to-go of roll-out k
    P_k(i) = e_k(i) / Σ_l e_l(i),
    e_k(i) = exp(−h (S_k(i) − min_l S_l(i)) / (max_l S_l(i) − min_l S_l(i)))      (h = 10)
    δθ(i)  = Σ_k P_k(i) M(i) ε_k,   M(i) = g_i g_iᵀ / (g_iᵀ g_i)     noise projected on g_i
    [δθ]_b = Σ_i (N − i) ψ_b(i) [δθ(i)]_b / Σ_i (N − i) ψ_b(i)      time average, i = 0..N−1
    θ ← θ + δθ

g_i = φ(s_i) is the vector with f(s_i) = g_iᵀ θ (``baselines.dmp.forcing_features``) and ψ_b the
Gaussian activations. With R ∝ I the control-cost matrix cancels from M, so M is the orthogonal
projection on g_i; the control-cost term ½ θᵀRθ of the cost-to-go is left out (the apple paper's
costs have none). When all S_k(i) are equal the weights are uniform.

**Units of the noise** (``noise_units``, :func:`noise_scale`). ``"weight"`` (the default): σ is
on the weights themselves, f = φ·w in the acceleration units of Eq. (1), so σ = 20 moves the
path by at most 20 / (α_v β_v) ≈ 0.13 mm per weight. ``"displacement"``: σ in mm of the peak
path change a single weight change produces (weight b explored with σ / c_b, c_b its peak
position response); the noise covariance is then Σ = σ² diag(1 / c_b²) and the projection
M(i) = Σ g_i g_iᵀ / (g_iᵀ Σ g_i) (R⁻¹ ∝ Σ in Theodorou et al. 2010), the isotropic formula
above when all c_b are equal.

``variant="pibb"`` is PI^BB (Stulp & Sigaud 2012): the same exponential weighting of the whole
episode's cost S_k = Σ_i q_k(i), and one update of the whole parameter vector, δθ = Σ_k P_k ε_k.

Costs may be shared by all rows, shape (K, N), or given per row, shape (K, N, n_dims): then each
row (axis) is weighted by its own cost, as the apple paper's per-axis MSA_j / MCA_j require.

:func:`optimise_kinematic` is the paper's simulation stage: DMPs learned from a demonstration,
executed exactly by a kinematic model (the DMP's own motion equations, ``baselines.dmp``), and
5000 PI² iterations under the MSA or MCA cost (Eqs. (5)-(6), ``baselines.costs``). It reports the
Table 1 figures. The paper: 17 min for 5000 iterations in MATLAB; here the batch of roll-outs is
one matrix product through the DMP's exact affine weights → trajectory map and the whole iteration
is vectorised over roll-outs and axes (no numba needed: ``python benchmarks/pi2.py``).

Written by hand because PI² is the paper's learner and must run 5000 iterations in under a second.
``pi2_update_loop`` and ``optimise_kinematic(..., backend="loop")`` are plain-loop reference
implementations of the same algorithm, kept for tests and the benchmark.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from baselines.costs import COST_KINDS, CostScales, _raw_terms, _safe_inverse
from baselines.dmp import (
    ALPHA_S,
    ALPHA_V,
    BETA_V,
    DMP,
    N_BASIS,
    N_SUBSTEPS,
    _positive,
    _positive_int,
    _trajectory,
    _vector,
    dmp_rollout,
)

__all__ = [
    "NOISE_UNITS",
    "PI2",
    "VARIANTS",
    "KinematicResult",
    "noise_scale",
    "optimise_kinematic",
    "pi2_sample",
    "pi2_update",
    "pi2_update_loop",
    "probability_weights",
]

VARIANTS = ("pi2", "pibb")
N_ROLLOUTS = 10  # roll-outs per iteration (the paper)
NOISE_STD = 20.0  # exploration noise σ (the paper's constant), in the units of NOISE_UNITS
#: Units of σ: "weight" (σ on the forcing-term weights w of Eq. (3), f = φ·w in the acceleration
#: units of Eq. (1)) or "displacement" (σ in mm of the peak path change a weight change produces).
NOISE_UNITS = ("weight", "displacement")
DEFAULT_NOISE_UNITS = "weight"
H = 10.0  # eliteness h of the exponential weighting (Theodorou et al. 2010)
N_ITERATIONS = 5000  # PI² iterations of the simulation stage (the paper)
DURATION = 46.0  # s, duration of the robot's 24-via-point trajectory (the paper)


# --------------------------------------------------------------------------- checks


def _nonnegative(name: str, value: float) -> float:
    value = float(value)
    if not np.isfinite(value) or value < 0.0:
        raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
    return value


def _variant(variant: str) -> str:
    if variant not in VARIANTS:
        raise ValueError(f"variant must be one of {VARIANTS}, got {variant!r}")
    return variant


def _basis_pair(phi: np.ndarray | None, psi: np.ndarray | None, n_params: int) -> tuple:
    if phi is None or psi is None:
        raise ValueError(
            'variant="pi2" needs phi and psi, each an array of shape (n_steps, n_params); '
            'use variant="pibb" for a cost without a time structure'
        )
    phi = np.asarray(phi, dtype=float)
    psi = np.asarray(psi, dtype=float)
    if phi.ndim != 2 or phi.shape[1] != n_params or psi.shape != phi.shape:
        raise ValueError(
            f"phi and psi must both have shape (n_steps, n_params={n_params}), "
            f"got {phi.shape} and {psi.shape}"
        )
    if not (np.all(np.isfinite(phi)) and np.all(np.isfinite(psi)) and np.all(psi >= 0)):
        raise ValueError("phi must be finite and psi finite and >= 0")
    return phi, psi


def _noise_scale_vector(scale: np.ndarray | None, n_params: int) -> np.ndarray | None:
    if scale is None:
        return None
    scale = np.asarray(scale, dtype=float)
    if scale.shape != (n_params,) or not np.all(np.isfinite(scale)) or np.any(scale <= 0):
        raise ValueError(
            f"noise_scale must be None or positive finite numbers of shape (n_params,) = "
            f"({n_params},), got {scale!r}"
        )
    return scale


def noise_scale(dmp: DMP, units: str) -> np.ndarray | None:
    """Per-weight multiplier of σ that gives the exploration noise the ``units`` asked for.

    Parameters
    ----------
    dmp : baselines.dmp.DMP
        The DMP whose weights are explored (its basis, duration and samples; start and goal do
        not matter, Eqs. (1)-(4) being linear in the weights).
    units : {"weight", "displacement"}
        ``"weight"``: σ is on the weights w of Eq. (3) themselves (returns None, scale 1).
        ``"displacement"``: σ is in position units (mm) of path change: a change of 1 in
        weight b moves the sampled path by at most ``c_b = max_i |∂p(t_i)/∂w_b|`` (one column of
        ``DMP.linear_map().position``), so weight b is explored with σ / c_b and a one-σ change
        of any single weight moves the path by exactly σ at its peak.

    Returns
    -------
    scale : array, shape (n_basis,), or None
        1 / c_b for ``"displacement"``; None (unit scale) for ``"weight"``.

    Notes
    -----
    Why two readings, and why ``"weight"`` is the default. Eq. (1) puts f(s) beside the spring
    α_v β_v (g − p): a weight change Δw shifts the position by about Δw / (α_v β_v) = Δw / 156
    times the basis's share of the movement, so σ = 20 on the weights moves the path by a
    fraction of a millimetre, while the paper's paths moved far from the demonstrations
    (+47.9 % MSA, +166.6 % MCA distance to the demonstration, Table 1). The displacement
    reading makes σ = 20 mean 20 mm. Measured (``python -m baselines.experiments.apple
    noise_units``, results/apple/noise_units: 6 demonstrations x 5 seeds, 5000 iterations):
    at the paper's σ = 20 the weight reading has the paper's sign in all 4 terms of both costs
    (goal −100 %, demonstration +3.9 % / +5.8 %, acceleration −5.9 % / −22.6 %, total −69 % /
    −72 %); the displacement reading has it in 1 of 4 (the goal error grows from 4.7 mm to
    7.9 mm, the acceleration by +598 % / +514 %, and the path moves *towards* the
    demonstration, −56 %). No σ in either reading gives the paper's distance to the
    demonstration with the goal and acceleration improving: the only positive demonstration
    changes of that size (+198 % / +210 %, σ = 200 mm) come with the goal error 84 mm and the
    total cost +370 %. So the evidence supports the weight reading for Table 1; the
    displacement reading is the one under which PI² can reshape a path by centimetres (the
    B-side clearance fix of results/apple/success_strict_clearance).
    """
    if units not in NOISE_UNITS:
        raise ValueError(f"noise_units must be one of {NOISE_UNITS}, got {units!r}")
    if units == "weight":
        return None
    peak = np.abs(dmp.linear_map().position).max(axis=0)
    if not np.all(peak > 0):
        raise ValueError("a basis function has no effect on the sampled path; cannot scale it")
    return 1.0 / peak


def _costs_time_last(costs: np.ndarray, n_rollouts: int, n_dims: int, variant: str) -> np.ndarray:
    """Check costs and return them as shape (n_rollouts, n_dims or 1, n_steps)."""
    c = np.asarray(costs, dtype=float)
    if variant == "pibb" and c.ndim == 1:
        c = c[:, None]
    if c.ndim == 2:
        c = c[:, None, :]
    elif c.ndim == 3:
        if c.shape[2] != n_dims:
            raise ValueError(
                f"costs of shape (n_rollouts, n_steps, n_dims) need n_dims = {n_dims}, "
                f"got shape {c.shape}"
            )
        c = c.swapaxes(1, 2)
    else:
        raise ValueError(
            "costs must have shape (n_rollouts, n_steps) or (n_rollouts, n_steps, n_dims)"
            + (" or (n_rollouts,)" if variant == "pibb" else "")
            + f", got shape {np.shape(costs)}"
        )
    if c.shape[0] != n_rollouts:
        raise ValueError(f"costs must have n_rollouts = {n_rollouts} rows, got shape {c.shape}")
    if not np.all(np.isfinite(c)):
        raise ValueError("costs must be finite (no NaN or inf)")
    return c


# --------------------------------------------------------------------------- kernels


def _probabilities(S: np.ndarray, h: float) -> np.ndarray:
    """exp(−h (S − min S)/(max S − min S)) over axis 0, normalised to sum 1 along axis 0."""
    s_min = S.min(axis=0)
    span = S.max(axis=0) - s_min
    span = np.where(span > 0, span, 1.0)
    e = np.exp((-h) * (S - s_min) / span)
    return e / e.sum(axis=0)


def _time_average_matrix(
    phi: np.ndarray, psi: np.ndarray, scale: np.ndarray | None = None
) -> np.ndarray:
    """A[i, b] = (N − i) ψ_b(i) g_ib / (g_iᵀ g_i Σ_i' (N − i') ψ_b(i')), shape (N, n_params).

    Then [δθ]_b = Σ_i c(i) A[i, b] with c(i) = Σ_k P_k(i) g_iᵀ ε_k: the projection M(i) ε_k and
    the time average of Theodorou et al. (2010) in one matrix. With a per-parameter noise scale
    (noise covariance Σ = σ² diag(scale²) = λ R⁻¹) the projection is M(i) = Σ g_i g_iᵀ /
    (g_iᵀ Σ g_i) (Theodorou et al. 2010, Eq. (18) with R⁻¹ ∝ Σ), i.e. g_ib is replaced by
    scale_b² g_ib and g_iᵀ g_i by g_iᵀ Σ g_i / σ².
    """
    n_steps = phi.shape[0]
    w = (n_steps - np.arange(n_steps))[:, None] * psi
    if scale is None:
        return w * phi * _safe_inverse((phi * phi).sum(axis=1))[:, None] * _safe_inverse(w.sum(0))
    sphi = phi * scale * scale
    return w * sphi * _safe_inverse((phi * sphi).sum(axis=1))[:, None] * _safe_inverse(w.sum(0))


def _delta_pi2(eps: np.ndarray, q: np.ndarray, phi_t: np.ndarray, A: np.ndarray, h: float):
    """eps (K, D, B), q (K, D|1, N) time-last, phi_t (B, N), A (N, B) → δθ (D, B)."""
    S = np.cumsum(q[..., ::-1], axis=-1)[..., ::-1]
    P = _probabilities(S, h)
    return (P * (eps @ phi_t)).sum(axis=0) @ A


def _delta_pibb(eps: np.ndarray, q: np.ndarray, h: float) -> np.ndarray:
    """eps (K, D, B), q (K, D|1, N) → δθ (D, B)."""
    P = _probabilities(q.sum(axis=-1), h)
    return (P[..., None] * eps).sum(axis=0)


# --------------------------------------------------------------------------- pure functions


def probability_weights(S: np.ndarray, h: float = H) -> np.ndarray:
    """PI²'s exponential weighting of roll-outs, along axis 0.

    Parameters
    ----------
    S : array, shape (n_rollouts, ...)
        Costs (or costs-to-go) of the roll-outs.
    h : float
        Eliteness, ≥ 0 (10 in Theodorou et al. 2010; 0 gives the plain mean).

    Returns
    -------
    P : array, shape (n_rollouts, ...)
        exp(−h (S − min S)/(max S − min S)), normalised to sum 1 over the roll-outs; uniform where
        all roll-outs cost the same.
    """
    S = np.asarray(S, dtype=float)
    if S.ndim < 1 or S.shape[0] < 1 or not np.all(np.isfinite(S)):
        raise ValueError("S must be finite with shape (n_rollouts >= 1, ...)")
    return _probabilities(S.copy(), _nonnegative("h", h))


def pi2_sample(
    theta: np.ndarray,
    n_rollouts: int,
    noise_std: float,
    rng: np.random.Generator,
    noise_scale: np.ndarray | None = None,
) -> np.ndarray:
    """Exploration noise ε_k = σ N(0, I) for each roll-out (the paper: σ = 20).

    Parameters
    ----------
    theta : array, shape (n_dims, n_params)
    n_rollouts : int
    noise_std : float
        σ > 0.
    rng : numpy.random.Generator
    noise_scale : array, shape (n_params,), optional
        Per-parameter multiplier of σ (:func:`noise_scale`); default 1.

    Returns
    -------
    eps : array, shape (n_rollouts, n_dims, n_params)
        One ``rng.standard_normal`` draw of that shape, times σ (times ``noise_scale``).
        Roll-out k uses θ + eps[k].
    """
    n_rollouts = _positive_int("n_rollouts", n_rollouts)
    noise_std = _positive("noise_std", noise_std)
    scale = _noise_scale_vector(noise_scale, np.shape(theta)[-1])
    eps = noise_std * rng.standard_normal((n_rollouts, *np.shape(theta)))
    return eps if scale is None else eps * scale


def pi2_update(
    eps: np.ndarray,
    costs: np.ndarray,
    phi: np.ndarray | None = None,
    psi: np.ndarray | None = None,
    *,
    h: float = H,
    variant: str = "pi2",
    noise_scale: np.ndarray | None = None,
) -> np.ndarray:
    """The PI² (or PI^BB) parameter update δθ from one iteration's noise and costs.

    Parameters
    ----------
    eps : array, shape (n_rollouts, n_dims, n_params)
        Exploration noise of each roll-out (roll-out k ran θ + eps[k]).
    costs : array, shape (n_rollouts, n_steps) or (n_rollouts, n_steps, n_dims)
        Per-step costs q_k(i), shared by all rows or one column per row. PI^BB also accepts
        episode costs of shape (n_rollouts,).
    phi : array, shape (n_steps, n_params)
        g_i, the vector with f(s_i) = g_iᵀ θ (``DMP.features()[1]``); ``variant="pi2"`` only.
    psi : array, shape (n_steps, n_params)
        Basis activations ψ_b(s_i) weighting the time average (``DMP.features()[0]``).
    h : float
        Eliteness of the exponential weighting.
    variant : {"pi2", "pibb"}
        Per-time-step PI² (Theodorou et al. 2010) or episode-level PI^BB.
    noise_scale : array, shape (n_params,), optional
        The per-parameter scale the noise was drawn with (:func:`pi2_sample`): the projection
        becomes M(i) = Σ g gᵀ / (gᵀ Σ g) with Σ ∝ diag(noise_scale²). Default isotropic.

    Returns
    -------
    delta : array, shape (n_dims, n_params)
        Add to θ.
    """
    variant = _variant(variant)
    h = _nonnegative("h", h)
    eps = np.asarray(eps, dtype=float)
    if eps.ndim != 3 or not np.all(np.isfinite(eps)):
        raise ValueError(
            f"eps must be finite with shape (n_rollouts, n_dims, n_params), got {eps.shape}"
        )
    q = _costs_time_last(costs, eps.shape[0], eps.shape[1], variant)
    if variant == "pibb":
        return _delta_pibb(eps, q, h)
    phi, psi = _basis_pair(phi, psi, eps.shape[2])
    if q.shape[2] != phi.shape[0]:
        raise ValueError(f"costs must have n_steps = {phi.shape[0]} (as phi), got {q.shape[2]}")
    scale = _noise_scale_vector(noise_scale, eps.shape[2])
    return _delta_pi2(eps, q, phi.T, _time_average_matrix(phi, psi, scale), h)


def pi2_update_loop(
    eps: np.ndarray,
    costs: np.ndarray,
    phi: np.ndarray | None = None,
    psi: np.ndarray | None = None,
    *,
    h: float = H,
    variant: str = "pi2",
    noise_scale: np.ndarray | None = None,
) -> np.ndarray:
    """Plain-loop reference of :func:`pi2_update` (same arguments and result), written straight
    from Theodorou et al. (2010), Table 2, one roll-out, row and time step at a time: explicit
    projection matrices M(i) = Σ g gᵀ / (gᵀ Σ g) (Σ = I unless ``noise_scale``) and explicit
    sums. For tests and benchmarks.
    """
    variant = _variant(variant)
    eps = np.asarray(eps, dtype=float)
    n_rollouts, n_dims, n_params = eps.shape
    q = _costs_time_last(costs, n_rollouts, n_dims, variant)

    def weights(values: list[float]) -> list[float]:
        lo, hi = min(values), max(values)
        span = hi - lo if hi > lo else 1.0
        e = [np.exp(-h * (v - lo) / span) for v in values]
        total = sum(e)
        return [x / total for x in e]

    delta = np.zeros((n_dims, n_params))
    for d in range(n_dims):
        qd = q[:, d if q.shape[1] > 1 else 0, :]
        n_steps = qd.shape[1]
        if variant == "pibb":
            P = weights([sum(qd[k]) for k in range(n_rollouts)])
            for k in range(n_rollouts):
                delta[d] += P[k] * eps[k, d]
            continue
        num = np.zeros(n_params)
        den = np.zeros(n_params)
        for i in range(n_steps):
            S = [sum(qd[k, i:]) for k in range(n_rollouts)]
            P = weights(S)
            g = phi[i]
            Sigma = np.eye(n_params) if noise_scale is None else np.diag(noise_scale**2)
            gg = float(g @ Sigma @ g)
            M = Sigma @ np.outer(g, g) / gg if gg > 0 else np.zeros((n_params, n_params))
            step = np.zeros(n_params)
            for k in range(n_rollouts):
                step += P[k] * (M @ eps[k, d])
            for b in range(n_params):
                w = (n_steps - i) * psi[i, b]
                num[b] += w * step[b]
                den[b] += w
        for b in range(n_params):
            delta[d, b] = num[b] / den[b] if den[b] > 0 else 0.0
    return delta


# --------------------------------------------------------------------------- learner


CostFn = Callable[[np.ndarray], np.ndarray]


class PI2:
    """PI² / PI^BB learner with an ask/tell interface (thin class around :func:`pi2_update`).

    Parameters
    ----------
    theta : array, shape (n_dims, n_params)
        Initial parameters (DMP weights, one row per axis). A 1-D array is one row.
    seed : int or numpy.random.Generator
        Seed of the exploration noise (required: every run is reproducible).
    phi, psi : array, shape (n_steps, n_params), optional
        ``DMP.features()`` (φ, ψ) at the cost's time steps; needed for ``variant="pi2"``.
    n_rollouts : int
        Roll-outs per iteration (10 in the paper).
    noise_std : float
        σ of the exploration noise, in the units of θ (20 in the paper).
    h : float
        Eliteness of the exponential weighting (10).
    variant : {"pi2", "pibb"}
    noise_scale : array, shape (n_params,), optional
        Per-parameter multiplier of σ (:func:`noise_scale`, e.g. σ in mm of path change);
        the PI² projection uses the matching covariance (:func:`pi2_update`). Default 1.

    Examples
    --------
    >>> target = np.arange(4.0)[None]
    >>> pi2 = PI2(np.zeros((1, 4)), seed=0, n_rollouts=10, noise_std=0.2, variant="pibb")
    >>> def cost_fn(thetas):  # (n_rollouts, 1, 4) -> one cost per roll-out
    ...     return ((thetas - target) ** 2).sum(axis=(1, 2))
    >>> for _ in range(200):
    ...     _ = pi2.step(cost_fn)
    >>> bool(cost_fn(pi2.theta[None])[0] < 0.01 * cost_fn(np.zeros((1, 1, 4)))[0])
    True

    Ask/tell, e.g. with a simulator in the loop::

        thetas = pi2.ask()             # (n_rollouts, n_dims, n_params)
        costs = run_on_robot(thetas)   # (n_rollouts, n_steps[, n_dims])
        pi2.tell(costs)
    """

    def __init__(
        self,
        theta: np.ndarray,
        *,
        seed: int | np.random.Generator,
        phi: np.ndarray | None = None,
        psi: np.ndarray | None = None,
        n_rollouts: int = N_ROLLOUTS,
        noise_std: float = NOISE_STD,
        h: float = H,
        variant: str = "pi2",
        noise_scale: np.ndarray | None = None,
    ) -> None:
        theta = np.array(theta, dtype=float)
        if theta.ndim == 1:
            theta = theta[None]
        if theta.ndim != 2 or theta.size == 0 or not np.all(np.isfinite(theta)):
            raise ValueError(
                f"theta must be finite with shape (n_dims, n_params), got {theta.shape}"
            )
        self._theta = theta
        self.n_rollouts = _positive_int("n_rollouts", n_rollouts)
        self.noise_std = _positive("noise_std", noise_std)
        self.h = _nonnegative("h", h)
        self.variant = _variant(variant)
        self.noise_scale = _noise_scale_vector(noise_scale, theta.shape[1])
        self.rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
        self.iteration = 0
        self._eps: np.ndarray | None = None
        if self.variant == "pi2":
            phi, psi = _basis_pair(phi, psi, theta.shape[1])
            self.n_steps: int | None = phi.shape[0]
            self._phi_t = np.ascontiguousarray(phi.T)
            self._A = _time_average_matrix(phi, psi, self.noise_scale)
        else:
            self.n_steps = None

    @property
    def theta(self) -> np.ndarray:
        """Current mean parameters, ``array, shape (n_dims, n_params)`` (a copy)."""
        return self._theta.copy()

    def ask(self) -> np.ndarray:
        """Draw this iteration's noise; return the roll-outs' parameters θ + ε_k.

        Returns
        -------
        thetas : array, shape (n_rollouts, n_dims, n_params)
        """
        # The draw of pi2_sample (arguments checked once, in __init__).
        self._eps = self.noise_std * self.rng.standard_normal((self.n_rollouts, *self._theta.shape))
        if self.noise_scale is not None:
            self._eps *= self.noise_scale
        return self._theta + self._eps

    def tell(self, costs: np.ndarray) -> np.ndarray:
        """Update θ from the costs of the roll-outs returned by the last :meth:`ask`.

        Parameters
        ----------
        costs : array, shape (n_rollouts, n_steps) or (n_rollouts, n_steps, n_dims)
            Per-step costs (PI^BB: also (n_rollouts,)).

        Returns
        -------
        delta : array, shape (n_dims, n_params)
            The update applied.
        """
        if self._eps is None:
            raise RuntimeError("tell() needs a preceding ask()")
        q = _costs_time_last(costs, self.n_rollouts, self._theta.shape[0], self.variant)
        if self.variant == "pibb":
            delta = _delta_pibb(self._eps, q, self.h)
        else:
            if q.shape[2] != self.n_steps:
                raise ValueError(f"costs must have n_steps = {self.n_steps}, got {q.shape[2]}")
            delta = _delta_pi2(self._eps, q, self._phi_t, self._A, self.h)
        self._theta += delta
        self._eps = None
        self.iteration += 1
        return delta

    def step(self, cost_fn: CostFn) -> np.ndarray:
        """One iteration: ``tell(cost_fn(ask()))``; returns the roll-outs' costs."""
        costs = cost_fn(self.ask())
        self.tell(costs)
        return costs

    def run(self, cost_fn: CostFn, n_iterations: int) -> np.ndarray:
        """Run iterations; return each iteration's mean roll-out cost, shape (n_iterations,).

        ``cost_fn(thetas : array, shape (n_rollouts, n_dims, n_params)) -> costs`` of a shape
        :meth:`tell` accepts.
        """
        n_iterations = _positive_int("n_iterations", n_iterations)
        curve = np.empty(n_iterations)
        for i in range(n_iterations):
            costs = np.asarray(self.step(cost_fn))
            curve[i] = costs.sum() / self.n_rollouts
        return curve


# --------------------------------------------------------------------------- simulation stage


_TERMS = ("distance_to_goal", "distance_to_demo", "acceleration")


@dataclass(frozen=True)
class KinematicResult:
    """Outcome of :func:`optimise_kinematic` (the apple paper's simulation stage).

    All "terms" are the normalised terms of Eq. (5)/(6) for the noise-free DMP (mean weights),
    normalised by ``scales``, the per-axis maxima over *all* exploration roll-outs of the run.

    Attributes
    ----------
    cost : {"msa", "mca"}
    variant : {"pi2", "pibb"}
    seed : int
    demo : array, shape (n_steps, n_dims)
        The demonstration d(i).
    y0, goal : array, shape (n_dims,)
        The robot's start and goal.
    duration : float
        Movement duration T (s).
    weights_initial, weights_learned : array, shape (n_dims, n_basis)
        DMP weights after LfD and after PI².
    trajectory_initial, trajectory_learned : array, shape (n_steps, n_dims)
    cost_curve : array, shape (n_iterations + 1,)
        Cost (Eq. (5)/(6), summed over axes) of the noise-free DMP before each iteration and
        after the last (entry 0: the LfD DMP).
    scales : CostScales
    terms_initial, terms_learned : dict of str to array, shape (n_dims,)
        ``distance_to_goal``, ``distance_to_demo``, ``acceleration`` (squared acceleration for
        MSA, squared acceleration change for MCA) and ``total``, per axis.
    wall_time_s : float
        Time of the learning loop.
    noise_std : float
        σ of the exploration noise.
    noise_units : {"weight", "displacement"}
        Its units (:func:`noise_scale`).
    """

    cost: str
    variant: str
    seed: int
    demo: np.ndarray = field(repr=False)
    y0: np.ndarray = field(repr=False)
    goal: np.ndarray = field(repr=False)
    duration: float
    weights_initial: np.ndarray = field(repr=False)
    weights_learned: np.ndarray = field(repr=False)
    trajectory_initial: np.ndarray = field(repr=False)
    trajectory_learned: np.ndarray = field(repr=False)
    cost_curve: np.ndarray = field(repr=False)
    scales: CostScales = field(repr=False)
    terms_initial: dict[str, np.ndarray] = field(repr=False)
    terms_learned: dict[str, np.ndarray] = field(repr=False)
    wall_time_s: float = 0.0
    noise_std: float = NOISE_STD
    noise_units: str = DEFAULT_NOISE_UNITS

    @property
    def n_iterations(self) -> int:
        return self.cost_curve.shape[0] - 1

    @property
    def percent_change(self) -> dict[str, float]:
        """Table 1: % change, learned vs. initial, of each term summed over the axes.

        Keys ``distance_to_goal``, ``distance_to_demo``, ``acceleration`` (value for MSA, change
        for MCA) and ``total``; negative is an improvement (a decrease).
        """
        out = {}
        for key in (*_TERMS, "total"):
            before = float(self.terms_initial[key].sum())
            after = float(self.terms_learned[key].sum())
            out[key] = 100.0 * (after - before) / before if before > 0 else float("nan")
        return out

    @property
    def goal_distance(self) -> tuple[float, float]:
        """Euclidean ``|p(N) − g|`` (position units), initial and learned."""
        return (
            float(np.linalg.norm(self.trajectory_initial[-1] - self.goal)),
            float(np.linalg.norm(self.trajectory_learned[-1] - self.goal)),
        )

    @property
    def demo_distance(self) -> tuple[float, float]:
        """RMS Euclidean distance to the demonstration (position units), initial and learned."""

        def rms(Y: np.ndarray) -> float:
            return float(np.sqrt(((Y - self.demo) ** 2).sum(axis=1).mean()))

        return rms(self.trajectory_initial), rms(self.trajectory_learned)


def _normalised_costs(smooth, dem, gl, norm, out_max):
    """Per-step costs (K, D, N) from raw squares, normalised by this batch's maxima.

    ``norm`` is [[N], [1], [N]]; the squared maxima (smoothness, goal, demo), shape (3, D), are
    written to ``out_max``.
    """
    out_max[0] = smooth.max(axis=(0, 2))
    out_max[1] = gl.max(axis=0)
    out_max[2] = dem.max(axis=(0, 2))
    inv = _safe_inverse(norm * out_max)
    q = smooth * inv[0, :, None] + dem * inv[2, :, None]
    q[..., -1] += gl * inv[1]
    return q


def _loop_costs(Ys, Ydds, demo, goal, dt, kind):
    """Plain-loop per-step costs (K, N, D) and squared maxima (3, D) of the batch of roll-outs."""
    n_rollouts, n_steps, n_dims = len(Ys), demo.shape[0], demo.shape[1]
    smooth = [[[0.0] * n_steps for _ in range(n_dims)] for _ in range(n_rollouts)]
    dem = [[[0.0] * n_steps for _ in range(n_dims)] for _ in range(n_rollouts)]
    gl = [[0.0] * n_dims for _ in range(n_rollouts)]
    m = np.zeros((3, n_dims))
    for k in range(n_rollouts):
        for d in range(n_dims):
            for i in range(n_steps):
                a = Ydds[k][i, d]
                if kind == "msa":
                    smooth[k][d][i] = a * a
                elif i > 0:
                    j = (a - Ydds[k][i - 1, d]) / dt
                    smooth[k][d][i] = j * j
                r = Ys[k][i, d] - demo[i, d]
                dem[k][d][i] = r * r
                m[0, d] = max(m[0, d], smooth[k][d][i])
                m[2, d] = max(m[2, d], dem[k][d][i])
            e = Ys[k][-1, d] - goal[d]
            gl[k][d] = e * e
            m[1, d] = max(m[1, d], gl[k][d])
    costs = np.zeros((n_rollouts, n_steps, n_dims))
    for k in range(n_rollouts):
        for d in range(n_dims):
            for i in range(n_steps):
                c = 0.0
                if m[0, d] > 0:
                    c += smooth[k][d][i] / (n_steps * m[0, d])
                if m[2, d] > 0:
                    c += dem[k][d][i] / (n_steps * m[2, d])
                if i == n_steps - 1 and m[1, d] > 0:
                    c += gl[k][d] / m[1, d]
                costs[k, i, d] = c
    return costs, m


def optimise_kinematic(
    demo: np.ndarray,
    goal: np.ndarray,
    cost: str = "msa",
    n_iterations: int = N_ITERATIONS,
    *,
    seed: int,
    y0: np.ndarray | None = None,
    duration: float = DURATION,
    n_basis: int = N_BASIS,
    n_rollouts: int = N_ROLLOUTS,
    noise_std: float = NOISE_STD,
    h: float = H,
    variant: str = "pi2",
    regression: str = "least_squares",
    alpha_v: float = ALPHA_V,
    beta_v: float = BETA_V,
    alpha_s: float = ALPHA_S,
    n_substeps: int = N_SUBSTEPS,
    backend: str = "vectorised",
    noise_units: str = DEFAULT_NOISE_UNITS,
    extra_cost: Callable[[np.ndarray], np.ndarray] | None = None,
) -> KinematicResult:
    """The apple paper's simulation stage: LfD DMPs, then PI² on the kinematic model.

    1. Fit one DMP per axis to ``demo`` (:func:`baselines.dmp.dmp_imitate`), then set its start
       and goal to the robot's (``y0``, ``goal``).
    2. Run ``n_iterations`` PI² iterations of ``n_rollouts`` roll-outs; each roll-out's
       trajectory is the DMP integrated exactly (the robot follows it perfectly), its cost per
       axis, step and roll-out is MSA (Eq. (5)) or MCA (Eq. (6)) normalised by the maxima over
       that iteration's roll-outs, and each axis is updated with its own cost.
    3. Report the noise-free DMP's cost per iteration and the Table 1 terms, on the scale of the
       maxima over all roll-outs of the run.

    Parameters
    ----------
    demo : array, shape (n_steps, n_dims)
        Demonstration d(i), equally spaced over ``duration`` (the paper: 24 points, 3 axes;
        see :func:`lfd_gym.smoothing.resample_demo`). At least 2 samples, finite.
    goal : array, shape (n_dims,)
        The robot's goal g.
    cost : {"msa", "mca"}
    n_iterations : int
        PI² iterations (5000 in the paper).
    seed : int
        Seed of the exploration noise.
    y0 : array, shape (n_dims,), optional
        The robot's start; default ``demo[0]``.
    duration : float
        Movement duration T (s), 46 s in the paper (the costs do not depend on it).
    n_basis, alpha_v, beta_v, alpha_s, n_substeps, regression
        DMP settings (:class:`baselines.dmp.DMP`).
    n_rollouts, noise_std, h, variant
        PI² settings (:class:`PI2`).
    backend : {"vectorised", "loop"}
        ``"loop"`` is a plain per-roll-out Python reference of the same algorithm (each roll-out
        integrated step by step, costs and update in loops): same random draws, same result to
        rounding, a few hundred times slower.
    noise_units : {"weight", "displacement"}
        Units of ``noise_std`` (:func:`noise_scale`): on the weights (bit-for-bit the runs
        before the option existed) or in mm of path change.
    extra_cost : callable, optional
        A further cost term of the positions, ``extra_cost(Y : array, shape (n_rollouts,
        n_steps, n_dims)) -> array, shape (n_rollouts, n_steps)``, >= 0 (e.g. the grasp
        planner's clearance, ``baselines.apple_stages.finger_clearance``). Like the paper's
        terms it is normalised by its maximum over the iteration's roll-outs and N, and it is
        added to every axis's per-step cost ("normalized and equally weighted"). It is not
        part of the reported Table 1 terms. Vectorised backend only.

    Returns
    -------
    KinematicResult
    """
    demo = _trajectory("demo", demo)
    n_steps, n_dims = demo.shape
    goal = _vector("goal", goal, n_dims)
    y0 = demo[0].copy() if y0 is None else _vector("y0", y0, n_dims)
    if cost not in COST_KINDS:
        raise ValueError(f"cost must be one of {COST_KINDS}, got {cost!r}")
    if backend not in ("vectorised", "loop"):
        raise ValueError(f'backend must be "vectorised" or "loop", got {backend!r}')
    if extra_cost is not None and (backend != "vectorised" or not callable(extra_cost)):
        raise ValueError('extra_cost must be a callable, with backend="vectorised"')
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer):
        raise ValueError(f"seed must be an int, got {seed!r}")
    n_iterations = _positive_int("n_iterations", n_iterations)
    n_rollouts = _positive_int("n_rollouts", n_rollouts)
    noise_std = _positive("noise_std", noise_std)
    variant = _variant(variant)

    dmp = DMP(
        n_dims, n_basis, duration=duration, n_steps=n_steps, alpha_v=alpha_v, beta_v=beta_v,
        alpha_s=alpha_s, n_substeps=n_substeps,
    ).imitate(demo, regression=regression).configure(y0=y0, goal=goal)  # fmt: skip
    psi, phi = dmp.features()
    lmap = dmp.linear_map()
    scale = noise_scale(dmp, noise_units)
    dt = duration / (n_steps - 1)
    demo_t = np.ascontiguousarray(demo.T)
    theta0 = dmp.weights.copy()
    thetas = np.empty((n_iterations + 1, n_dims, n_basis))
    thetas[0] = theta0
    maxima = np.empty((n_iterations, 3, n_dims))  # squared maxima of each iteration's roll-outs
    rng = np.random.default_rng(seed)

    start = time.perf_counter()
    if backend == "vectorised":
        # One product gives positions and accelerations: [P | A] = W @ [pos | acc] + offsets.
        maps_t = np.hstack([lmap.position.T, lmap.acceleration.T])  # (B, 2N)
        offsets = np.hstack([lmap.position_offset.T, lmap.acceleration_offset.T])  # (D, 2N)
        learner = PI2(
            theta0, seed=rng, phi=phi, psi=psi, n_rollouts=n_rollouts, noise_std=noise_std,
            h=h, variant=variant, noise_scale=scale,
        )  # fmt: skip
        norm = np.array([[n_steps], [1.0], [n_steps]])
        it = 0

        def cost_fn(W: np.ndarray) -> np.ndarray:
            PA = W @ maps_t + offsets  # (K, D, 2N)
            raw = _raw_terms(PA[..., :n_steps], PA[..., n_steps:], demo_t, goal, dt, cost)
            q = _normalised_costs(*raw, norm, maxima[it])
            if extra_cost is not None:
                c = np.asarray(extra_cost(PA[..., :n_steps].swapaxes(1, 2)), dtype=float)
                if c.shape != (W.shape[0], n_steps) or not np.all(np.isfinite(c) & (c >= 0)):
                    raise ValueError(
                        f"extra_cost must return finite values >= 0 of shape "
                        f"({W.shape[0]}, {n_steps}), got shape {c.shape}"
                    )
                q = q + (c * _safe_inverse(np.asarray(n_steps * c.max())))[:, None, :]
            return q.swapaxes(1, 2)

        for it in range(n_iterations):
            learner.step(cost_fn)
            thetas[it + 1] = learner._theta
    else:
        theta = theta0.copy()
        kw = dict(
            duration=duration, n_steps=n_steps, tau=1.0 / duration, alpha_v=alpha_v,
            beta_v=beta_v, alpha_s=alpha_s, n_substeps=n_substeps,
        )  # fmt: skip
        for it in range(n_iterations):
            eps = pi2_sample(theta, n_rollouts, noise_std, rng, scale)
            Ys, Ydds = [], []
            for k in range(n_rollouts):
                Y, _, Ydd = dmp_rollout(theta + eps[k], y0, goal, **kw)
                Ys.append(Y)
                Ydds.append(Ydd)
            costs, maxima[it] = _loop_costs(Ys, Ydds, demo, goal, dt, cost)
            theta = theta + pi2_update_loop(
                eps, costs, phi, psi, h=h, variant=variant, noise_scale=scale
            )
            thetas[it + 1] = theta
    wall = time.perf_counter() - start

    # Noise-free DMP at every iteration, on the scale of the maxima over all roll-outs of the run.
    overall = maxima.max(axis=0)
    P, A = lmap(thetas)  # (n_iterations + 1, n_steps, n_dims)
    smooth, dem, gl = _raw_terms(P.swapaxes(1, 2), A.swapaxes(1, 2), demo_t, goal, dt, cost)
    terms = {
        "distance_to_goal": gl * _safe_inverse(overall[1]),
        "distance_to_demo": dem.sum(axis=2) * _safe_inverse(n_steps * overall[2]),
        "acceleration": smooth.sum(axis=2) * _safe_inverse(n_steps * overall[0]),
    }
    terms["total"] = terms["distance_to_goal"] + terms["distance_to_demo"] + terms["acceleration"]
    return KinematicResult(
        cost=cost,
        variant=variant,
        seed=int(seed),
        demo=demo,
        y0=y0,
        goal=goal,
        duration=float(duration),
        weights_initial=theta0,
        weights_learned=thetas[-1].copy(),
        trajectory_initial=P[0],
        trajectory_learned=P[-1],
        cost_curve=terms["total"].sum(axis=1),
        scales=CostScales(*np.sqrt(overall)),
        terms_initial={k: v[0] for k, v in terms.items()},
        terms_learned={k: v[-1] for k, v in terms.items()},
        wall_time_s=wall,
        noise_std=noise_std,
        noise_units=noise_units,
    )
