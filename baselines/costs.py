"""The MSA and MCA trajectory costs of the apple paper, Eqs. (5) and (6).

For DMP axis j, a trajectory p_j(i), i = 1..N (N = 24 via points), its accelerations a_j(i),
the demonstration d_j(i), the goal g_j and the movement duration T:

.. code-block:: text

    MSA_j = Σ_{i=1}^{N} a_j(i)² / (N a_max²)
          + (p_j(N) − g_j)² / Δpg_max²
          + Σ_{i=1}^{N} (p_j(i) − d_j(i))² / (N Δpd_max²)                                  (5)

    MCA_j = Σ_{i=2}^{N} ((a_j(i) − a_j(i−1)) / (T / (N − 1)))² / (N Δa_max²)
          + (p_j(N) − g_j)² / Δpg_max²
          + Σ_{i=1}^{N} (p_j(i) − d_j(i))² / (N Δpd_max²)                                  (6)

"a_max, Δpg_max and Δpd_max are the overall maxima of acceleration, difference between final
position and goal over all the roll outs, and difference between position and demonstrated
position respectively"; Δa_max "the overall maxima of the change in accelerations". The terms are
"normalized and equally weighted". How this module reads that:

* **Per axis.** Each maximum is taken separately for each axis j (the costs are indexed by j),
  over all roll-outs of the batch and, for the summed terms, over all samples i.
* **Same quantity in numerator and maximum.** a_max = ``max |a|``, Δpd_max = ``max |p − d|``,
  Δpg_max = ``max |p(N) − g|`` and Δa_max = ``max |(a(i) − a(i−1)) / (T / (N − 1))|`` (the rate
  of change exactly as it appears in Eq. (6)). So every normalised per-sample quantity — a²/a_max²,
  (p − d)²/Δpd_max², (p(N) − g)²/Δpg_max² — lies in [0, 1] and reaches 1 in the batch, and each
  summed term of Eq. (5)/(6) lies in [0, 1]. (The MCA sum has N − 1 terms over N, as printed.)
* **Which roll-outs.** By default the batch passed in: during learning, the ten roll-outs of the
  current PI² iteration. Pass ``scales`` (a :class:`CostScales`, e.g. the maxima over a whole run,
  combined with :meth:`CostScales.maximum`) to compare trajectories from different batches on one
  scale, as Table 1's before/after percentages need. A maximum of zero (all roll-outs exact)
  makes its term zero.
* **Per step.** PI² needs a cost per time step, so the functions return the per-sample
  contributions q_j(i): the smoothness and demonstration terms at every sample, the goal term
  added at the last sample. ``costs.sum(axis=1)`` gives MSA_j / MCA_j.
* **Accelerations.** Passed in when known (the DMP's p̈ from Eq. (1)); otherwise second-order
  finite differences of the positions with spacing ``dt`` = T / (N − 1).

The normalised costs do not depend on the time unit (every term is divided by its own maximum).
Written by hand: the paper's own cost functions.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "COST_KINDS",
    "CostScales",
    "CostTerms",
    "cost_scales",
    "cost_terms",
    "mca_cost",
    "msa_cost",
]

COST_KINDS = ("msa", "mca")


@dataclass(frozen=True)
class CostScales:
    """The normalising maxima of Eqs. (5)-(6), one value per axis.

    Attributes
    ----------
    acceleration : array, shape (n_dims,)
        a_max (MSA) or Δa_max (MCA): ``max |a|`` or ``max |Δa / Δt|``.
    goal : array, shape (n_dims,)
        Δpg_max = ``max |p(N) − g|``.
    demo : array, shape (n_dims,)
        Δpd_max = ``max |p(i) − d(i)|``.
    """

    acceleration: np.ndarray
    goal: np.ndarray
    demo: np.ndarray

    def maximum(self, other: CostScales) -> CostScales:
        """Element-wise maximum of two scale sets (maxima over the union of their batches)."""
        return CostScales(
            np.maximum(self.acceleration, other.acceleration),
            np.maximum(self.goal, other.goal),
            np.maximum(self.demo, other.demo),
        )


@dataclass(frozen=True)
class CostTerms:
    """Per-sample contributions of the three normalised terms of Eq. (5) or (6).

    Attributes
    ----------
    acceleration : array, shape (n_rollouts, n_steps, n_dims)
        a(i)² / (N a_max²) (MSA) or (Δa(i)/Δt)² / (N Δa_max²) (MCA, zero at i = 1).
    goal : array, shape (n_rollouts, n_steps, n_dims)
        (p(N) − g)² / Δpg_max² at the last sample, zero elsewhere.
    demo : array, shape (n_rollouts, n_steps, n_dims)
        (p(i) − d(i))² / (N Δpd_max²).
    scales : CostScales
        The maxima used.
    """

    acceleration: np.ndarray
    goal: np.ndarray
    demo: np.ndarray
    scales: CostScales

    @property
    def total(self) -> np.ndarray:
        """Per-sample cost q(i), ``array, shape (n_rollouts, n_steps, n_dims)``."""
        return self.acceleration + self.goal + self.demo

    def sums(self) -> dict[str, np.ndarray]:
        """Each term summed over samples, ``array, shape (n_rollouts, n_dims)``, and the total."""
        out = {
            "distance_to_goal": self.goal.sum(axis=1),
            "distance_to_demo": self.demo.sum(axis=1),
            "acceleration": self.acceleration.sum(axis=1),
        }
        out["total"] = out["distance_to_goal"] + out["distance_to_demo"] + out["acceleration"]
        return out


# --------------------------------------------------------------------------- kernels (time-last)
# The kernels use a time-last layout, arrays of shape (..., n_dims, n_steps), and no input checks:
# the PI² loop calls them thousands of times a second. Squared quantities throughout.


def _raw_terms(
    P: np.ndarray, A: np.ndarray, demo_t: np.ndarray, goal: np.ndarray, dt: float, kind: str
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Unnormalised squares: smoothness (..., D, N), demo distance (..., D, N), goal (..., D)."""
    if kind == "msa":
        smooth = A * A
    else:
        smooth = np.zeros_like(A)
        jerk = (A[..., 1:] - A[..., :-1]) / dt
        smooth[..., 1:] = jerk * jerk
    r = P - demo_t
    e = P[..., -1] - goal
    return smooth, r * r, e * e


def _safe_inverse(x: np.ndarray) -> np.ndarray:
    out = np.zeros_like(x)
    np.divide(1.0, x, out=out, where=x > 0)
    return out


# --------------------------------------------------------------------------- public functions


def _check_inputs(
    trajs: np.ndarray,
    demo: np.ndarray,
    goal: np.ndarray,
    accelerations: np.ndarray | None,
    dt: float,
    kind: str,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float]:
    if kind not in COST_KINDS:
        raise ValueError(f"kind must be one of {COST_KINDS}, got {kind!r}")
    P = np.asarray(trajs, dtype=float)
    if P.ndim == 2:
        P = P[None]
    if P.ndim != 3:
        raise ValueError(
            f"trajs must have shape (n_rollouts, n_steps, n_dims), got shape {np.shape(trajs)}"
        )
    n_rollouts, n_steps, n_dims = P.shape
    if n_rollouts < 1 or n_steps < 2 or n_dims < 1:
        raise ValueError(
            "trajs must have shape (n_rollouts >= 1, n_steps >= 2, n_dims >= 1), "
            f"got shape {P.shape}"
        )
    d = np.asarray(demo, dtype=float)
    if d.ndim == 1 and n_dims == 1:
        d = d[:, None]
    if d.shape != (n_steps, n_dims):
        raise ValueError(
            f"demo must have shape (n_steps, n_dims) = ({n_steps}, {n_dims}) like trajs, "
            f"got shape {d.shape}"
        )
    g = np.atleast_1d(np.asarray(goal, dtype=float))
    if g.shape != (n_dims,):
        raise ValueError(f"goal must have shape (n_dims,) = ({n_dims},), got shape {g.shape}")
    if accelerations is None:
        edge = 2 if n_steps >= 3 else 1
        A = np.gradient(np.gradient(P, dt, axis=1, edge_order=edge), dt, axis=1, edge_order=edge)
    else:
        A = np.asarray(accelerations, dtype=float)
        if A.ndim == 2:
            A = A[None]
        if A.shape != P.shape:
            raise ValueError(
                f"accelerations must have the shape of trajs {P.shape}, got shape {A.shape}"
            )
    for name, x in (("trajs", P), ("demo", d), ("goal", g), ("accelerations", A)):
        if not np.all(np.isfinite(x)):
            raise ValueError(f"{name} must be finite (no NaN or inf)")
    dt = float(dt)
    if not np.isfinite(dt) or dt <= 0:
        raise ValueError(f"dt must be a positive finite number (T / (N - 1)), got {dt!r}")
    return P, A, d, g, dt


def cost_scales(
    trajs: np.ndarray,
    demo: np.ndarray,
    goal: np.ndarray,
    *,
    kind: str = "msa",
    accelerations: np.ndarray | None = None,
    dt: float = 1.0,
) -> CostScales:
    """The normalising maxima of Eq. (5) (``kind="msa"``) or Eq. (6) (``kind="mca"``).

    Parameters
    ----------
    trajs : array, shape (n_rollouts, n_steps, n_dims)
        Positions p(i) of each roll-out.
    demo : array, shape (n_steps, n_dims)
        Demonstrated positions d(i).
    goal : array, shape (n_dims,)
        Goal g.
    kind : {"msa", "mca"}
    accelerations : array, shape (n_rollouts, n_steps, n_dims), optional
        a(i); default finite differences of ``trajs``.
    dt : float
        Sample interval T / (N − 1).

    Returns
    -------
    CostScales
        Maxima over the roll-outs (and samples), per axis.
    """
    P, A, d, g, dt = _check_inputs(trajs, demo, goal, accelerations, dt, kind)
    smooth, dem, gl = _raw_terms(P.swapaxes(1, 2), A.swapaxes(1, 2), d.T, g, dt, kind)
    return CostScales(
        np.sqrt(smooth.max(axis=(0, 2))), np.sqrt(gl.max(axis=0)), np.sqrt(dem.max(axis=(0, 2)))
    )


def cost_terms(
    trajs: np.ndarray,
    demo: np.ndarray,
    goal: np.ndarray,
    *,
    kind: str = "msa",
    accelerations: np.ndarray | None = None,
    dt: float = 1.0,
    scales: CostScales | None = None,
) -> CostTerms:
    """The three normalised per-sample terms of Eq. (5) or (6).

    Parameters
    ----------
    trajs, demo, goal, kind, accelerations, dt
        As in :func:`cost_scales`.
    scales : CostScales, optional
        Normalising maxima; default those of this batch (:func:`cost_scales`).

    Returns
    -------
    CostTerms
        Each term ``array, shape (n_rollouts, n_steps, n_dims)``.
    """
    P, A, d, g, dt = _check_inputs(trajs, demo, goal, accelerations, dt, kind)
    n_steps, n_dims = d.shape
    smooth, dem, gl = _raw_terms(P.swapaxes(1, 2), A.swapaxes(1, 2), d.T, g, dt, kind)
    if scales is None:
        scales = CostScales(
            np.sqrt(smooth.max(axis=(0, 2))), np.sqrt(gl.max(axis=0)),
            np.sqrt(dem.max(axis=(0, 2))),
        )  # fmt: skip
    else:
        for name in ("acceleration", "goal", "demo"):
            v = np.asarray(getattr(scales, name), dtype=float)
            if v.shape != (n_dims,) or np.any(~np.isfinite(v)) or np.any(v < 0):
                raise ValueError(
                    f"scales.{name} must be finite, >= 0, shape (n_dims,) = ({n_dims},)"
                )
    goal_term = np.zeros_like(dem)
    goal_term[:, :, -1] = gl * _safe_inverse(np.asarray(scales.goal) ** 2)
    return CostTerms(
        acceleration=(
            smooth * _safe_inverse(n_steps * np.asarray(scales.acceleration) ** 2)[:, None]
        ).swapaxes(1, 2),
        goal=goal_term.swapaxes(1, 2),
        demo=(dem * _safe_inverse(n_steps * np.asarray(scales.demo) ** 2)[:, None]).swapaxes(1, 2),
        scales=scales,
    )


def msa_cost(
    trajs: np.ndarray,
    demo: np.ndarray,
    goal: np.ndarray,
    *,
    accelerations: np.ndarray | None = None,
    dt: float = 1.0,
    scales: CostScales | None = None,
) -> np.ndarray:
    """Minimum squared acceleration cost, Eq. (5), per roll-out, sample and axis.

    Parameters
    ----------
    trajs : array, shape (n_rollouts, n_steps, n_dims)
    demo : array, shape (n_steps, n_dims)
    goal : array, shape (n_dims,)
    accelerations : array, shape (n_rollouts, n_steps, n_dims), optional
    dt : float
        Sample interval T / (N − 1); only used for finite-difference accelerations.
    scales : CostScales, optional
        Default: maxima over this batch.

    Returns
    -------
    costs : array, shape (n_rollouts, n_steps, n_dims)
        q_j(i); ``costs.sum(axis=1)`` is MSA_j of Eq. (5) for each roll-out.

    Examples
    --------
    >>> t = np.linspace(0.0, 1.0, 24)[:, None]
    >>> demo = np.hstack([t, t**2])
    >>> trajs = demo + np.random.default_rng(0).normal(0.0, 0.01, (10, 24, 2))
    >>> q = msa_cost(trajs, demo, goal=demo[-1], dt=1 / 23)
    >>> q.shape, bool(q.sum(axis=1).max() <= 3.0)
    ((10, 24, 2), True)
    """
    return cost_terms(
        trajs, demo, goal, kind="msa", accelerations=accelerations, dt=dt, scales=scales
    ).total


def mca_cost(
    trajs: np.ndarray,
    demo: np.ndarray,
    goal: np.ndarray,
    *,
    accelerations: np.ndarray | None = None,
    dt: float = 1.0,
    scales: CostScales | None = None,
) -> np.ndarray:
    """Minimum acceleration change cost, Eq. (6), per roll-out, sample and axis.

    Same arguments as :func:`msa_cost`; ``dt`` = T / (N − 1) is the divisor of Eq. (6) (the
    normalised cost does not depend on it).

    Returns
    -------
    costs : array, shape (n_rollouts, n_steps, n_dims)
        q_j(i); ``costs.sum(axis=1)`` is MCA_j of Eq. (6) for each roll-out.
    """
    return cost_terms(
        trajs, demo, goal, kind="mca", accelerations=accelerations, dt=dt, scales=scales
    ).total
