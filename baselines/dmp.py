"""Dynamic movement primitives in the form of the apple reach-to-grasp paper.

Implements Eqs. (1)-(4) of *Integrating simulation with robotic learning from demonstration*
(the "apple paper", reach-to-grasp of an artificial apple with a Motoman UP6):

.. code-block:: text

    (1/τ) v̇ = α_v (β_v (g − p) − v) + f(s)        (1)  controller (transformation) equation
    (1/τ) ṗ = v                                    (2)
    f(s) = Σ_i ψ_i(s) w_i / Σ_i ψ_i(s) · s         (3)  forcing term, a weighted sum of Gaussians
    (1/τ) ṡ = −α s                                 (4)  canonical system (the phase s: 1 → 0)

with one DMP per Cartesian axis (robot-base x, y, z) and 10 Gaussian basis functions per DMP.
The paper smooths each demonstration with a 7th-degree polynomial and resamples it at N = 24
equally spaced points (:func:`resample_demo`, which lives beside the demonstrations in
``lfd_gym.smoothing`` and is re-exported here), then extracts the forcing term and fits the
weights "by non-linear regression" (:func:`dmp_imitate`).

Choices the paper leaves open (documented here so code and results can be checked):

* **τ is a rate.** The paper writes 1/τ on the left-hand side, so τ multiplies time. The default
  is τ = 1/T for a movement of duration T: the phase then runs from s(0) = 1 to
  s(T) = exp(−α) whatever T is, and f and the weights w are in *position units* (per normalised
  time squared): a weight change Δw moves the path by about Δw / (α_v β_v) times the basis's
  share of the movement, so the paper's exploration noise, N(0, 1) × 20 on the weights, moves
  the path by a fraction of a millimetre (``baselines.pi2.noise_scale`` offers σ in mm of path
  change instead, and says which reading the evidence supports).
* **Constants** (the paper gives none): the customary α_v = 25, β_v = α_v / 4 = 6.25 (critical
  damping) and α = 4.6, so that s(T) = exp(−4.6) ≈ 0.01 and f has vanished at the end.
* **No (g − y0) factor in f**, exactly as Eq. (3) is printed: a moved goal shifts the movement
  towards the new goal instead of rescaling it, and the weights are in absolute position units.
* **Basis**: centres equally spaced in time, c_i = exp(−α i / (n_basis − 1)), widths
  h_i = 1 / (c_{i+1} − c_i)² (the last one repeats), ψ_i(s) = exp(−h_i (s − c_i)²).
* **Integration** ("classical motion equations", as the paper simulates the robot): the
  canonical system is solved in closed form, s(t) = exp(−α τ t); Eqs. (1)-(2) give the
  acceleration p̈ = τ² (α_v (β_v (g − p) − ṗ / τ) + f(s)), held constant over each sub-step of
  length h: p ← p + ṗ h + ½ p̈ h², ṗ ← ṗ + p̈ h, with ``n_substeps`` sub-steps per sample
  interval (default 10; one sub-step per interval is too coarse for the stiff spring at N = 24).
* **Regression**: ridge-regularised linear least squares of the sampled forcing term onto the
  features φ_i(s) = ψ_i(s) s / Σ_j ψ_j(s) (default, ``regression="least_squares"``), or
  Schaal's locally weighted regression, w_i = Σ_t ψ_i s f / Σ_t ψ_i s²
  (``regression="lwr"``). The target forcing term is
  f_target = ÿ / τ² − α_v (β_v (g − y) − ẏ / τ) with ẏ, ÿ from second-order finite differences
  (``numpy.gradient``) of the demonstration and g its last sample.

Because Eqs. (1)-(4) are linear in (w, y0, g), a rollout is an affine function of the weights:
:func:`dmp_linear_map` computes that map once (by integrating the unit weight vectors), so a
batch of rollouts is one matrix product. PI² uses this (``baselines.pi2``).

Written by hand because it is the paper's contribution and must run thousands of times a second;
the API follows movement_primitives (DFKI): pure functions with a thin class around them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lfd_gym.smoothing import resample_demo

__all__ = [
    "DMP",
    "DMPLinearMap",
    "dmp_imitate",
    "dmp_linear_map",
    "dmp_rollout",
    "forcing_features",
    "gaussian_basis",
    "minimum_jerk_reach",
    "phase",
    "resample_demo",
]

ALPHA_V = 25.0  # spring gain α_v of Eq. (1), dimensionless
BETA_V = ALPHA_V / 4.0  # damping ratio 1 (critically damped), dimensionless
ALPHA_S = 4.6  # canonical decay α of Eq. (4): s(T) = exp(-4.6) ≈ 0.01 at τ = 1/T
N_BASIS = 10  # Gaussian basis functions per axis (the paper)
N_SUBSTEPS = 10  # integration sub-steps per sample interval
_REGRESSIONS = ("least_squares", "lwr")


# --------------------------------------------------------------------------- validation helpers


def _positive(name: str, value: float) -> float:
    value = float(value)
    if not np.isfinite(value) or value <= 0.0:
        raise ValueError(f"{name} must be a positive finite number, got {value!r}")
    return value


def _positive_int(name: str, value: int) -> int:
    if isinstance(value, bool) or int(value) != value or value < 1:
        raise ValueError(f"{name} must be a positive integer, got {value!r}")
    return int(value)


def _trajectory(name: str, Y: np.ndarray, min_steps: int = 2) -> np.ndarray:
    """Check ``Y : array, shape (n_steps, n_dims)``: finite, ``n_steps >= min_steps``."""
    Y = np.asarray(Y, dtype=float)
    if Y.ndim == 1:
        Y = Y[:, None]
    if Y.ndim != 2:
        raise ValueError(f"{name} must have shape (n_steps, n_dims), got shape {Y.shape}")
    if Y.shape[0] < min_steps:
        raise ValueError(
            f"{name} must have at least {min_steps} samples, shape (n_steps >= {min_steps}, "
            f"n_dims), got shape {Y.shape}"
        )
    if Y.shape[1] < 1:
        raise ValueError(f"{name} must have at least one dimension, got shape {Y.shape}")
    if not np.all(np.isfinite(Y)):
        raise ValueError(f"{name} must be finite (no NaN or inf), shape (n_steps, n_dims)")
    return Y


def _vector(name: str, x: np.ndarray, n_dims: int) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    if x.ndim == 0:
        x = np.full(n_dims, float(x))
    if x.shape != (n_dims,):
        raise ValueError(f"{name} must have shape (n_dims,) = ({n_dims},), got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        raise ValueError(f"{name} must be finite (no NaN or inf), got {x}")
    return x


# --------------------------------------------------------------------------- basis and phase


def gaussian_basis(
    n_basis: int = N_BASIS, alpha_s: float = ALPHA_S
) -> tuple[np.ndarray, np.ndarray]:
    """Centres and widths of the Gaussians ψ_i of Eq. (3).

    Parameters
    ----------
    n_basis : int
        Number of Gaussians (10 in the paper).
    alpha_s : float
        Canonical decay α of Eq. (4).

    Returns
    -------
    centers : array, shape (n_basis,)
        c_i = exp(−α i / (n_basis − 1)): equally spaced in time over the movement.
    widths : array, shape (n_basis,)
        h_i = 1 / (c_{i+1} − c_i)², the last repeating the one before.
    """
    n_basis = _positive_int("n_basis", n_basis)
    alpha_s = _positive("alpha_s", alpha_s)
    centers = np.exp(-alpha_s * np.linspace(0.0, 1.0, n_basis))
    if n_basis == 1:
        return centers, np.ones(1)
    widths = np.empty(n_basis)
    widths[:-1] = 1.0 / np.diff(centers) ** 2
    widths[-1] = widths[-2]
    return centers, widths


def phase(t: np.ndarray, tau: float, alpha_s: float = ALPHA_S) -> np.ndarray:
    """Phase s(t) = exp(−α τ t), the closed-form solution of Eq. (4) with s(0) = 1.

    Parameters
    ----------
    t : array, shape (n,)
        Times (s).
    tau : float
        Time-scaling rate τ (1/s).
    alpha_s : float
        Canonical decay α.

    Returns
    -------
    s : array, shape (n,)
    """
    return np.exp(-alpha_s * tau * np.asarray(t, dtype=float))


def forcing_features(
    s: np.ndarray, centers: np.ndarray, widths: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Gaussian activations and the forcing-term features of Eq. (3).

    Parameters
    ----------
    s : array, shape (n,)
        Phase values.
    centers, widths : array, shape (n_basis,)
        From :func:`gaussian_basis`.

    Returns
    -------
    psi : array, shape (n, n_basis)
        ψ_i(s) = exp(−h_i (s − c_i)²).
    phi : array, shape (n, n_basis)
        φ_i(s) = ψ_i(s) s / Σ_j ψ_j(s), so that f(s) = φ(s) · w (the vector g_t of PI²).
    """
    s = np.asarray(s, dtype=float)
    psi = np.exp(-widths * (s[:, None] - centers) ** 2)
    phi = psi * (s / psi.sum(axis=1))[:, None]
    return psi, phi


# --------------------------------------------------------------------------- rollout


def dmp_rollout(
    weights: np.ndarray,
    y0: np.ndarray,
    goal: np.ndarray,
    *,
    duration: float,
    n_steps: int,
    tau: float | None = None,
    yd0: np.ndarray | None = None,
    alpha_v: float = ALPHA_V,
    beta_v: float = BETA_V,
    alpha_s: float = ALPHA_S,
    n_substeps: int = N_SUBSTEPS,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Integrate Eqs. (1)-(4) for one weight matrix or a batch of them.

    The integrator is vectorised over the batch and the axes; it loops over the
    ``(n_steps - 1) * n_substeps`` sub-steps (see the module docstring for the scheme).

    Parameters
    ----------
    weights : array, shape (n_dims, n_basis) or (n_batch, n_dims, n_basis)
        Forcing-term weights w of Eq. (3), one row per axis.
    y0 : array, shape (n_dims,)
        Start position.
    goal : array, shape (n_dims,)
        Goal g of Eq. (1).
    duration : float
        Time covered by the samples (s); sample i is at t_i = i duration / (n_steps − 1).
    n_steps : int
        Number of samples (24 in the paper), at least 2.
    tau : float, optional
        Time-scaling rate τ (1/s); default 1 / duration. Pass the movement's own τ and a longer
        ``duration`` to integrate past the end of the movement.
    yd0 : array, shape (n_dims,), optional
        Start velocity; default zero.
    alpha_v, beta_v, alpha_s : float
        Constants of Eqs. (1) and (4).
    n_substeps : int
        Integration sub-steps per sample interval.

    Returns
    -------
    Y : array, shape (n_steps, n_dims) or (n_batch, n_steps, n_dims)
        Positions p(t_i).
    Yd : array, same shape
        Velocities ṗ(t_i).
    Ydd : array, same shape
        Accelerations p̈(t_i) from Eq. (1).
    """
    W = np.asarray(weights, dtype=float)
    single = W.ndim == 2
    if single:
        W = W[None]
    if W.ndim != 3:
        raise ValueError(
            "weights must have shape (n_dims, n_basis) or (n_batch, n_dims, n_basis), "
            f"got shape {np.shape(weights)}"
        )
    n_dims, n_basis = W.shape[1:]
    y0 = _vector("y0", y0, n_dims)
    goal = _vector("goal", goal, n_dims)
    yd0 = np.zeros(n_dims) if yd0 is None else _vector("yd0", yd0, n_dims)
    duration = _positive("duration", duration)
    n_steps = _positive_int("n_steps", n_steps)
    if n_steps < 2:
        raise ValueError(f"n_steps must be at least 2, got {n_steps}")
    tau = 1.0 / duration if tau is None else _positive("tau", tau)
    n_substeps = _positive_int("n_substeps", n_substeps)

    centers, widths = gaussian_basis(n_basis, alpha_s)
    h = duration / ((n_steps - 1) * n_substeps)
    n_sub = (n_steps - 1) * n_substeps
    _, phi = forcing_features(phase(np.arange(n_sub + 1) * h, tau, alpha_s), centers, widths)
    # Forcing term at every sub-step for every batch member and axis: (n_sub + 1, n_batch, n_dims).
    f = np.einsum("tb,kdb->tkd", phi, W)
    k_spring = tau * tau * alpha_v * beta_v
    k_damp = tau * alpha_v
    tau2 = tau * tau

    n_batch = W.shape[0]
    Y = np.empty((n_batch, n_steps, n_dims))
    Yd = np.empty_like(Y)
    Ydd = np.empty_like(Y)
    p = np.broadcast_to(y0, (n_batch, n_dims)).copy()
    pd = np.broadcast_to(yd0, (n_batch, n_dims)).copy()
    for j in range(n_sub + 1):
        a = k_spring * (goal - p) - k_damp * pd + tau2 * f[j]
        if j % n_substeps == 0:
            i = j // n_substeps
            Y[:, i], Yd[:, i], Ydd[:, i] = p, pd, a
        p = p + pd * h + 0.5 * h * h * a
        pd = pd + a * h
    if single:
        return Y[0], Yd[0], Ydd[0]
    return Y, Yd, Ydd


@dataclass(frozen=True)
class DMPLinearMap:
    """The exact affine map from weights to sampled positions and accelerations.

    For weights ``W : array, shape (..., n_dims, n_basis)``::

        Y[..., i, d]   = W[..., d, :] @ position[i]     + position_offset[i, d]
        Ydd[..., i, d] = W[..., d, :] @ acceleration[i] + acceleration_offset[i, d]

    equal (to rounding) to :func:`dmp_rollout` with the same settings, because Eqs. (1)-(4) are
    linear in the weights.

    Attributes
    ----------
    position, acceleration : array, shape (n_steps, n_basis)
        Response of one axis to a unit weight vector (zero start and goal).
    position_offset, acceleration_offset : array, shape (n_steps, n_dims)
        Response to the start and goal with zero weights.
    """

    position: np.ndarray
    acceleration: np.ndarray
    position_offset: np.ndarray
    acceleration_offset: np.ndarray

    def __call__(self, weights: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Positions and accelerations, each ``array, shape (..., n_steps, n_dims)``."""
        W = np.asarray(weights, dtype=float)
        Y = np.swapaxes(W @ self.position.T, -1, -2) + self.position_offset
        Ydd = np.swapaxes(W @ self.acceleration.T, -1, -2) + self.acceleration_offset
        return Y, Ydd


def dmp_linear_map(
    y0: np.ndarray,
    goal: np.ndarray,
    *,
    duration: float,
    n_steps: int,
    n_basis: int = N_BASIS,
    tau: float | None = None,
    alpha_v: float = ALPHA_V,
    beta_v: float = BETA_V,
    alpha_s: float = ALPHA_S,
    n_substeps: int = N_SUBSTEPS,
) -> DMPLinearMap:
    """Compute the affine weights → trajectory map of :func:`dmp_rollout` (zero start velocity).

    Parameters
    ----------
    y0, goal : array, shape (n_dims,)
        Start and goal.
    duration, n_steps, n_basis, tau, alpha_v, beta_v, alpha_s, n_substeps
        As in :func:`dmp_rollout`.

    Returns
    -------
    DMPLinearMap
    """
    y0 = np.atleast_1d(np.asarray(y0, dtype=float))
    n_basis = _positive_int("n_basis", n_basis)
    kw = dict(
        duration=duration, n_steps=n_steps, tau=tau, alpha_v=alpha_v, beta_v=beta_v,
        alpha_s=alpha_s, n_substeps=n_substeps,
    )  # fmt: skip
    unit = np.eye(n_basis)[:, None, :]  # (n_basis, 1 axis, n_basis)
    Yu, _, Yddu = dmp_rollout(unit, np.zeros(1), np.zeros(1), **kw)
    Y0, _, Ydd0 = dmp_rollout(np.zeros((y0.shape[0], n_basis)), y0, goal, **kw)
    return DMPLinearMap(
        position=Yu[:, :, 0].T.copy(),
        acceleration=Yddu[:, :, 0].T.copy(),
        position_offset=Y0,
        acceleration_offset=Ydd0,
    )


# --------------------------------------------------------------------------- imitation


def dmp_imitate(
    Y: np.ndarray,
    *,
    duration: float,
    n_basis: int = N_BASIS,
    tau: float | None = None,
    alpha_v: float = ALPHA_V,
    beta_v: float = BETA_V,
    alpha_s: float = ALPHA_S,
    regression: str = "least_squares",
    regularization: float = 1e-10,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Learn the forcing-term weights of Eq. (3) from one demonstration.

    Parameters
    ----------
    Y : array, shape (n_steps, n_dims)
        Demonstrated positions sampled at equal intervals over ``duration`` (n_steps >= 2).
    duration : float
        Duration T of the demonstration (s).
    n_basis : int
        Gaussians per axis (10 in the paper).
    tau : float, optional
        Time-scaling rate; default 1 / duration.
    alpha_v, beta_v, alpha_s : float
        Constants of Eqs. (1) and (4).
    regression : {"least_squares", "lwr"}
        Ridge least squares over all samples (default) or locally weighted regression.
    regularization : float
        Ridge coefficient λ ≥ 0 added to the diagonal of Φᵀ Φ (least squares only).

    Returns
    -------
    weights : array, shape (n_dims, n_basis)
    y0 : array, shape (n_dims,)
        The first sample (the demonstration's start).
    goal : array, shape (n_dims,)
        The last sample (the demonstration's goal).
    """
    Y = _trajectory("Y", Y)
    duration = _positive("duration", duration)
    n_basis = _positive_int("n_basis", n_basis)
    tau = 1.0 / duration if tau is None else _positive("tau", tau)
    if regression not in _REGRESSIONS:
        raise ValueError(f"regression must be one of {_REGRESSIONS}, got {regression!r}")
    if not np.isfinite(regularization) or regularization < 0:
        raise ValueError(f"regularization must be a finite number >= 0, got {regularization!r}")

    n_steps = Y.shape[0]
    dt = duration / (n_steps - 1)
    edge = 2 if n_steps >= 3 else 1
    Yd = np.gradient(Y, dt, axis=0, edge_order=edge)
    Ydd = np.gradient(Yd, dt, axis=0, edge_order=edge)
    goal = Y[-1].copy()
    f_target = Ydd / tau**2 - alpha_v * (beta_v * (goal - Y) - Yd / tau)  # (n_steps, n_dims)

    centers, widths = gaussian_basis(n_basis, alpha_s)
    s = phase(np.arange(n_steps) * dt, tau, alpha_s)
    psi, phi = forcing_features(s, centers, widths)
    if regression == "least_squares":
        gram = phi.T @ phi + regularization * np.eye(n_basis)
        weights = np.linalg.lstsq(gram, phi.T @ f_target, rcond=None)[0].T
    else:
        num = (psi * s[:, None]).T @ f_target  # (n_basis, n_dims)
        den = (psi * (s * s)[:, None]).sum(axis=0)
        weights = (num / np.maximum(den, np.finfo(float).tiny)[:, None]).T
    return weights, Y[0].copy(), goal


def minimum_jerk_reach(
    start: np.ndarray, end: np.ndarray, n_steps: int = 24, arc: np.ndarray | None = None
) -> np.ndarray:
    """A synthetic rest-to-rest reach: a minimum-jerk line plus a smooth arc.

    y(u) = start + (end − start)(10u³ − 15u⁴ + 6u⁵) + arc · 64u³(1 − u)³, u = t / T ∈ [0, 1].
    The arc term (peak ``arc`` at mid-movement; zero value, velocity and acceleration at both
    ends, like the minimum-jerk line) stands in for the curvature of a human wrist path. This is
    a stand-in for the paper's FASTRAK recordings, not data from it.

    Parameters
    ----------
    start, end : array, shape (n_dims,)
    n_steps : int
        Number of equally spaced samples (N = 24 in the paper), at least 2.
    arc : array, shape (n_dims,), optional
        Mid-movement offset of the arc; default none.

    Returns
    -------
    Y : array, shape (n_steps, n_dims)
    """
    start = np.atleast_1d(np.asarray(start, dtype=float))
    end = _vector("end", end, start.shape[0])
    arc = np.zeros_like(start) if arc is None else _vector("arc", arc, start.shape[0])
    n_steps = _positive_int("n_steps", n_steps)
    if n_steps < 2:
        raise ValueError(f"n_steps must be at least 2, got {n_steps}")
    u = np.linspace(0.0, 1.0, n_steps)[:, None]
    return (
        start + (end - start) * (10 * u**3 - 15 * u**4 + 6 * u**5) + arc * 64 * (u * (1 - u)) ** 3
    )


# --------------------------------------------------------------------------- thin class


class DMP:
    """One DMP per axis (Eqs. (1)-(4) of the apple paper), a thin stateful wrapper.

    Parameters
    ----------
    n_dims : int
        Number of axes (3 for a Cartesian wrist path).
    n_basis : int
        Gaussians per axis (10 in the paper).
    duration : float
        Movement duration T (s); τ = 1 / T.
    n_steps : int
        Samples per rollout (24 via points in the paper).
    alpha_v, beta_v, alpha_s : float
        Constants of Eqs. (1) and (4).
    n_substeps : int
        Integration sub-steps per sample interval.

    Examples
    --------
    >>> demo = minimum_jerk_reach([0.0, 0.0], [100.0, 50.0], n_steps=24, arc=[0.0, 20.0])
    >>> dmp = DMP(n_dims=2, duration=46.0, n_steps=24).imitate(demo)
    >>> Y, Yd, Ydd = dmp.rollout()
    >>> bool(np.abs(Y - demo).max() < 1.0)
    True
    """

    def __init__(
        self,
        n_dims: int,
        n_basis: int = N_BASIS,
        *,
        duration: float = 1.0,
        n_steps: int = 24,
        alpha_v: float = ALPHA_V,
        beta_v: float = BETA_V,
        alpha_s: float = ALPHA_S,
        n_substeps: int = N_SUBSTEPS,
    ) -> None:
        self.n_dims = _positive_int("n_dims", n_dims)
        self.n_basis = _positive_int("n_basis", n_basis)
        self.duration = _positive("duration", duration)
        self.n_steps = _positive_int("n_steps", n_steps)
        if self.n_steps < 2:
            raise ValueError(f"n_steps must be at least 2, got {n_steps}")
        self.alpha_v = _positive("alpha_v", alpha_v)
        self.beta_v = _positive("beta_v", beta_v)
        self.alpha_s = _positive("alpha_s", alpha_s)
        self.n_substeps = _positive_int("n_substeps", n_substeps)
        self.weights = np.zeros((self.n_dims, self.n_basis))
        self.y0 = np.zeros(self.n_dims)
        self.goal = np.zeros(self.n_dims)

    @property
    def tau(self) -> float:
        """Time-scaling rate τ = 1 / duration (1/s)."""
        return 1.0 / self.duration

    def _dynamics(self) -> dict:
        return dict(alpha_v=self.alpha_v, beta_v=self.beta_v, alpha_s=self.alpha_s)

    def imitate(
        self, Y: np.ndarray, regression: str = "least_squares", regularization: float = 1e-10
    ) -> DMP:
        """Fit the weights to ``Y : array, shape (n_steps, n_dims)``; set start and goal from it."""
        Y = _trajectory("Y", Y)
        if Y.shape[1] != self.n_dims:
            raise ValueError(f"Y must have shape (n_steps, {self.n_dims}), got shape {Y.shape}")
        self.weights, self.y0, self.goal = dmp_imitate(
            Y, duration=self.duration, n_basis=self.n_basis, regression=regression,
            regularization=regularization, **self._dynamics(),
        )  # fmt: skip
        return self

    def configure(self, y0: np.ndarray | None = None, goal: np.ndarray | None = None) -> DMP:
        """Set a new start and/or goal, shape (n_dims,), keeping the weights."""
        if y0 is not None:
            self.y0 = _vector("y0", y0, self.n_dims)
        if goal is not None:
            self.goal = _vector("goal", goal, self.n_dims)
        return self

    def rollout(
        self, weights: np.ndarray | None = None, *, n_steps: int | None = None,
        duration: float | None = None,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
        """Integrate with the stored (or given, possibly batched) weights; see :func:`dmp_rollout`.

        ``duration`` and ``n_steps`` may extend the integration past the movement (τ stays 1/T).
        """
        return dmp_rollout(
            self.weights if weights is None else weights, self.y0, self.goal,
            duration=self.duration if duration is None else duration,
            n_steps=self.n_steps if n_steps is None else n_steps, tau=self.tau,
            n_substeps=self.n_substeps, **self._dynamics(),
        )  # fmt: skip

    def linear_map(self) -> DMPLinearMap:
        """The exact affine weights → (positions, accelerations) map at the current start/goal."""
        return dmp_linear_map(
            self.y0, self.goal, duration=self.duration, n_steps=self.n_steps,
            n_basis=self.n_basis, n_substeps=self.n_substeps, **self._dynamics(),
        )  # fmt: skip

    def features(self) -> tuple[np.ndarray, np.ndarray]:
        """``(psi, phi)``, each ``array, shape (n_steps, n_basis)``, at the sample times.

        ``phi`` is the PI² vector g_t (f = φ · w); ``psi`` the activations that weight PI²'s
        time average.
        """
        centers, widths = gaussian_basis(self.n_basis, self.alpha_s)
        t = np.linspace(0.0, self.duration, self.n_steps)
        return forcing_features(phase(t, self.tau, self.alpha_s), centers, widths)
