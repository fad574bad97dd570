"""STARHMM: the multi-phase model of Section II of the multi-phase (bimanual box lift) paper.

"Towards Learning Hierarchical Skills for Multi-Phase Manipulation Tasks" (Kroemer, Daniel,
Neumann, van Hoof, Peters), Section II-B (model) and II-C (EM). The paper numbers no equations;
they are cited here by section and by what they say:

* **state transition** (II-B): ``s_{t+1} ~ N(A_i s_t + B_i a_t + c_i, Sigma_i)`` in phase
  ``rho_t = i``. The paper has no intercept ``c_i``; it is added (a phase with a constant drift).
  "The state transition distributions learned the change in state rather than the absolute
  state, except for the contact features" (IV-A): the regression is on ``s_{t+1} - D s_t`` with
  ``D = diag(1 for changed dims, 0 for the ``absolute`` dims)``, so ``A_i = D + A'_i``; the ridge
  penalty shrinks ``A'_i``, i.e. shrinks ``A_i`` to the identity for changed dims and to 0 for
  absolute ones (the two forms are the same model; they differ only in the prior).
* **termination** (II-B): ``p(eps_{t-1} = 1 | s_t, rho_{t-1} = i) = sigma(w^_i . phi(s_t))``
  (logistic), **initiation**: ``p(rho_t = j | s_t, eps_{t-1} = 1) = softmax_j(w~ . phi(s_t))``;
  ``eps_{t-1} = 0`` keeps the phase, ``eps_{t-1} = 1`` draws it from the initiation (possibly the
  same phase), and ``rho_0`` is drawn from the initiation at ``s_0`` ("the previous phase
  terminated at the start of the trajectory"). Marginalising ``eps``::

      p(rho_t = j | s_t, rho_{t-1} = i) = (1 - sigma_i(s_t)) delta_ij + sigma_i(s_t) pi_j(s_t)

  (the paper's phase-transition distribution). Features are standardised internally and get a
  bias term; the weights act on the standardised features.
* **E-step** (II-C): forward messages ``alpha_j(t) = p(z_{1:t+1}, rho_t = j)``, backward messages
  ``beta_j(t) = p(z_{t+2:N} | rho_t = j, z_{t+1})`` and the joint
  ``p(rho_t = i, eps_t = e, rho_{t+1} = k | z)``, here in log space; because of the
  termination/initiation structure one message step costs O(kappa), not O(kappa^2).
* **M-step** (II-C): weighted (ridge) linear regression for ``A, B, c`` with weights
  ``p(rho_t = i | z)``; weighted logistic regression for the termination of phase ``i`` (samples
  ``eps_t`` weighted by ``p(rho_t = i, eps_t | z)``) and the initiation (samples ``rho_{t+1}``
  weighted by ``p(rho_{t+1}, eps_t = 1 | z)``, plus ``rho_0`` weighted by ``p(rho_0 | z)``). The
  paper names IRLS; scipy's L-BFGS with analytic gradients is used, warm-started from the current
  weights so that no M-step can lower the objective, and capped at 40 iterations per M-step (a
  generalised M-step: EM still never decreases the objective, and later M-steps start near
  their optimum).
* **initialisation** (II-C): spectral clustering of the samples' (contact) features; the number of
  phases is "the clustering with the highest intra-cluster and lowest inter-cluster
  similarities" (read here as the mean over clusters of "mean similarity within the cluster minus
  the largest mean similarity to another cluster", see :func:`similarity_score`); the clusters
  give the initial dynamics, termination (label changes) and initiation (labels). The
  similarity is either the paper's "contact distribution kernels" in the form the features
  allow (``contact_groups``, :func:`contact_affinity`: one kernel per pair of objects in
  contact, e.g. right hand-object, left hand-object, object-table, on the set of parts in
  contact, multiplied), or, without groups, an RBF kernel on the standardised features (median
  heuristic bandwidth). BIC over fitted models is an option.

What is hand-written here and why: the model and its EM (no public STARHMM exists), and the
message recursions (numba, :mod:`reward_shaping._starhmm_kernels`), since an HMM library cannot
express state-dependent transitions. Spectral clustering, k-means and PCA come from scikit-learn,
the logistic fits from scipy.

Regularisation is a fixed prior, so EM increases the *penalised* log-likelihood
``J = log p(s_{1:N} | s_0, a; theta) + log prior(theta)`` monotonically; ``history_`` holds ``J``
per iteration (equal to the log-likelihood when every penalty is 0), ``log_likelihood`` the plain
conditional log-likelihood. The priors: ``W' ~ MN(W_0, Sigma, Lambda^-1)`` with ``Lambda =
reg_dynamics * diag(var(x))`` (ridge on standardised regressors, intercept nearly free) and
``W_0 = 0`` (``dynamics_prior="zero"``), the ridge regression of every sample regardless of
phase (``"pooled"``: a phase's transitions shrink toward the dynamics the phases share, so a
regressor that never varies within a phase, say a hand that rests there, keeps the effect it
has elsewhere instead of none), or that regression's action columns only, the state and
intercept columns toward 0 (``"pooled-actions"``); Section II-C: "Regularization can be added
[...] to incorporate prior knowledge"; an empirical prior fixed before EM, so EM stays monotone,
``Sigma``: ``-(nu / 2) log|Sigma| - tr(Psi Sigma^-1) / 2`` with ``Psi = reg_covar * diag(var of
the targets) + min_covar`` and ``nu = 1``; logistic weights ``N(0, 1 / reg_logistic)``
(biases free).
"""

from __future__ import annotations

import importlib
import json
import math
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import minimize
from scipy.special import expit, log_expit
from threadpoolctl import threadpool_limits

from reward_shaping import _starhmm_kernels as _k

__all__ = [
    "STARHMM",
    "GroupPCA",
    "OnlineFilter",
    "contact_affinity",
    "similarity_score",
]

_LOG_2PI = math.log(2.0 * math.pi)
_NU = 1.0  # pseudo-count of the covariance prior
_INTERCEPT_RIDGE = 1e-6  # pseudo-observations on the dynamics intercept (keeps it solvable)
_FORMAT = "lfd_gym.STARHMM/1"
_LBFGS_ITER = 40  # L-BFGS iterations per M-step at most (a generalised M-step: EM stays monotone)


def logsumexp(z: np.ndarray, axis: int = -1, keepdims: bool = False) -> np.ndarray:
    """log(sum(exp(z))) along ``axis`` (scipy's has a large per-call overhead at these sizes)."""
    m = np.max(z, axis=axis, keepdims=True)
    m = np.where(np.isfinite(m), m, 0.0)
    out = np.log(np.sum(np.exp(z - m), axis=axis, keepdims=True)) + m
    return out if keepdims else np.squeeze(out, axis=axis)


# ---- input checking ---------------------------------------------------------------------------
def _as_list(x: Any, name: str) -> list[np.ndarray]:
    if isinstance(x, np.ndarray):
        x = [x] if x.ndim == 2 else list(x)
    try:
        items = list(x)
    except TypeError:
        raise ValueError(
            f"{name} must be an array of shape (T, d) or a list of them, got {type(x).__name__}"
        ) from None
    out = []
    for n, item in enumerate(items):
        arr = np.asarray(item, dtype=np.float64)
        if arr.ndim == 1:
            arr = arr[:, None]
        if arr.ndim != 2:
            raise ValueError(f"{name}[{n}] must have shape (T, d), got {arr.shape}")
        if not np.isfinite(arr).all():
            bad = "NaN" if np.isnan(arr).any() else "inf"
            raise ValueError(f"{name}[{n}] contains {bad}; trajectories must be finite")
        out.append(np.ascontiguousarray(arr))
    if not out:
        raise ValueError(f"{name} is empty; pass at least one trajectory")
    return out


def _check_trajectories(
    states: Any, actions: Any, features: Any, d_s: int | None, d_a: int | None, d_phi: int | None
) -> tuple[list[np.ndarray], list[np.ndarray], list[np.ndarray] | None]:
    """Lists of (T, d_s) states, (T - 1, d_a) actions and (T, d_phi) features, checked."""
    s_list = _as_list(states, "states")
    if actions is None:
        a_list = [np.zeros((len(s) - 1, 0)) for s in s_list]
    else:
        a_list = _as_list(actions, "actions")
        if len(a_list) != len(s_list):
            raise ValueError(f"actions has {len(a_list)} trajectories but states has {len(s_list)}")
    f_list = None if features is None else _as_list(features, "features")
    if f_list is not None and len(f_list) != len(s_list):
        raise ValueError(f"features has {len(f_list)} trajectories but states has {len(s_list)}")
    ds = s_list[0].shape[1] if d_s is None else d_s
    for n, s in enumerate(s_list):
        if s.shape[1] != ds:
            raise ValueError(f"states[{n}] has {s.shape[1]} dims, expected {ds} (shape (T, {ds}))")
        if s.shape[0] < 2:
            raise ValueError(f"states[{n}] has {s.shape[0]} samples; a trajectory needs >= 2")
    da = a_list[0].shape[1] if d_a is None else d_a
    for n, (s, a) in enumerate(zip(s_list, a_list, strict=True)):
        if a.shape[0] == s.shape[0]:
            a_list[n] = a = a[:-1]  # the action at the last state has no observed effect
        if a.shape[0] != s.shape[0] - 1 or a.shape[1] != da:
            raise ValueError(
                f"actions[{n}] has shape {a.shape}; expected ({s.shape[0]}, {da}) or "
                f"({s.shape[0] - 1}, {da}) for states[{n}] of shape {s.shape}"
            )
    if f_list is not None:
        dp = f_list[0].shape[1] if d_phi is None else d_phi
        for n, (s, f) in enumerate(zip(s_list, f_list, strict=True)):
            if f.shape != (s.shape[0], dp):
                raise ValueError(
                    f"features[{n}] has shape {f.shape}; expected ({s.shape[0]}, {dp}) for "
                    f"states[{n}] of shape {s.shape}"
                )
    return s_list, a_list, f_list


def _check_positive(value: float, name: str, allow_zero: bool = False) -> float:
    v = float(value)
    if not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        form = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"{name} must be a finite float {form}, got {value!r}")
    return v


# ---- clustering criterion ---------------------------------------------------------------------
def similarity_score(affinity: np.ndarray, labels: np.ndarray) -> float:
    """Intra- against inter-cluster similarity of a clustering (Section II-C, initialisation).

    ``score = mean_k (S_kk - max_{l != k} S_kl)``, where ``S_kl`` is the mean affinity between the
    members of clusters ``k`` and ``l`` (``S_kk`` over distinct pairs; 0 for a singleton). High
    when each cluster is tight *and* far from its nearest cluster: splitting a true cluster makes
    two clusters whose mutual similarity is high, merging two lowers the intra-cluster term.

    Parameters
    ----------
    affinity : array, shape (n, n)
        Symmetric similarities in [0, 1] (1 on the diagonal).
    labels : array of int, shape (n,)
        Cluster per sample.

    Returns
    -------
    float
        The score (higher is better); ``-inf`` for fewer than two clusters.
    """
    ids = np.unique(labels)
    if len(ids) < 2:
        return -np.inf
    onehot = (labels[:, None] == ids[None, :]).astype(np.float64)
    sums = onehot.T @ affinity @ onehot
    sizes = onehot.sum(axis=0)
    pairs = np.outer(sizes, sizes)
    diag = np.diag(affinity) @ onehot  # self-similarities per cluster
    intra_pairs = sizes * (sizes - 1)
    intra = np.divide(
        np.diag(sums) - diag, intra_pairs, out=np.zeros(len(ids)), where=intra_pairs > 0
    )
    inter = sums / pairs
    np.fill_diagonal(inter, -np.inf)
    return float(np.mean(intra - inter.max(axis=1)))


def contact_affinity(contacts: np.ndarray, groups: Sequence[Sequence[int]]) -> np.ndarray:
    """Contact distribution kernel between samples (Section II-C, initialisation).

    The paper compares the distributions of contact points between each pair of objects (hands
    and object, object and table; its ref. [24]) on point-cloud models. The features here say
    which parts touch (a finger, a palm, the table within 1 cm), so each part stands for the
    contact points on it, and parts are far apart against the kernel's bandwidth (orthogonal).
    Per group ``g`` (one pair of objects) with parts in contact ``c`` and ``c'``::

        k_g = <c, c'> / (|c| |c'|)   both in contact (the normalised set kernel)
              1                     neither in contact
              0                     only one in contact

    and the affinity is the product over the groups: samples are similar when every pair of
    objects touches (or not) alike, and samples of different contact states have affinity 0.

    Parameters
    ----------
    contacts : array, shape (n, d)
        Contact features; a value > 0.5 is "in contact".
    groups : sequence of sequences of int
        Columns of ``contacts`` per pair of objects.

    Returns
    -------
    array, shape (n, n)
        Symmetric, in [0, 1], 1 on the diagonal.
    """
    c = np.asarray(contacts, dtype=np.float64) > 0.5
    affinity = np.ones((len(c), len(c)))
    for g in groups:
        x = c[:, list(g)].astype(np.float64)
        norm = np.sqrt(x.sum(axis=1))
        denom = np.outer(norm, norm)
        k = np.divide(x @ x.T, denom, out=np.zeros_like(denom), where=denom > 0)
        k[(norm[:, None] == 0) & (norm[None, :] == 0)] = 1.0
        affinity *= k
    return affinity


# ---- the model --------------------------------------------------------------------------------
@dataclass
class _Data:
    """Stacked design of all trajectories (transition t of trajectory n at rows off[n] + t)."""

    x: np.ndarray  # (N, d_s + d_a + 1) regressors [s_t, a_t, 1]
    y: np.ndarray  # (N, d_s) targets s_{t+1} - D s_t
    phi: np.ndarray  # (N + n_traj, d_phi + 1) standardised features of every state, with bias
    starts: np.ndarray  # (n_traj + 1,) transition offsets
    fstarts: np.ndarray  # (n_traj + 1,) state offsets into phi


class STARHMM:
    """State-based transitions autoregressive HMM with entry/exit conditions (Section II).

    See the module docstring for the model, its EM and the priors.

    Parameters
    ----------
    n_phases : int or None, default None
        Number of phases ``kappa``; ``None`` chooses it from ``phase_range`` by ``criterion``.
    seed : int
        Seeds the spectral clustering, k-means and :meth:`sample` (keyword, required).
    phase_range : (int, int), default (2, 8)
        Smallest and largest ``kappa`` tried when ``n_phases is None`` (capped at a third of the
        transitions).
    criterion : {"similarity", "bic"}, default "similarity"
        ``"similarity"``: the paper's intra/inter-cluster criterion on the spectral clusterings
        (:func:`similarity_score`), then one EM run; ``"bic"``: EM for every candidate, the
        lowest ``-2 log L + n_params log N`` wins (slower).
    absolute : sequence of int, default ()
        State dims modelled absolutely (the contact features); the others through their change.
    feature_fn : callable or None, default None
        ``phi(states) -> features``, (T, d_s) -> (T, d_phi), used where features are not passed
        (always by :meth:`sample`, :meth:`transition_prob` and :class:`OnlineFilter`); ``None``:
        the states themselves. Not saved by :meth:`save`.
    reg_dynamics : float, default 1e-3
        Ridge strength on ``A', B`` (relative to the regressors' variances), > 0.
    dynamics_prior : {"zero", "pooled", "pooled-actions"}, default "zero"
        What the ridge shrinks each phase's ``A', B`` toward (module docstring): 0, the one
        regression of all samples (every phase alike), or that regression's ``B`` with ``A'``
        toward 0.
    reg_covar : float, default 1e-3
        Covariance prior strength (relative to the targets' variances), >= 0.
    min_covar : float, default 1e-9
        Absolute floor added to the covariance prior (units of the state squared), > 0.
    reg_logistic : float, default 1e-2
        L2 penalty on the termination and initiation weights, > 0.
    max_iter : int, default 100
        EM iterations at most.
    tol : float, default 1e-5
        EM stops when ``J`` rises by less than ``tol`` per transition.
    init_samples : int, default 1000
        Spectral clustering runs on at most this many samples (an even stride through the data;
        the others take the label of the sample before them).
    cluster_dims : sequence of int or None, default None
        Feature columns the spectral clustering uses (the paper: the contact features); ``None``
        uses every feature.
    contact_groups : sequence of sequences of int, or None, default None
        The clustering columns (indices into ``cluster_dims``' selection) of each pair of
        objects in contact: the similarity is then :func:`contact_affinity`, the paper's
        contact distribution kernel; ``None``: an RBF kernel on the standardised features.
    termination_features : sequence of int, or None, default None
        Feature columns the termination weighs (the others keep weight 0; the initiation
        weighs every feature). The paper's box model (IV-A): the transition features are the
        distances, the joint angles and torques, and "the contact features were also used for
        computing the phase initiation distribution", i.e. the termination does not see the
        contacts. ``None``: every feature.

    Attributes
    ----------
    n_phases_ : int
    A_, B_, c_, Sigma_ : arrays, shapes (kappa, d_s, d_s), (kappa, d_s, d_a), (kappa, d_s),
        (kappa, d_s, d_s)
        Dynamics ``s' ~ N(A s + B a + c, Sigma)`` per phase.
    termination_, initiation_ : arrays, shape (kappa, d_phi + 1)
        Logistic and softmax weights on the standardised features (last column: bias).
    feature_mean_, feature_scale_ : arrays, shape (d_phi,)
        Standardisation of the features.
    history_ : list of float
        ``J`` (penalised log-likelihood) after initialisation and after every EM iteration.
    converged_ : bool
    n_iter_ : int
    init_labels_ : list of arrays
        The spectral clustering's phase per transition, one array per trajectory.
    criterion_scores_ : dict
        ``kappa -> score`` of each phase count tried (similarity score, or ``-BIC``).

    Example:
        >>> import numpy as np
        >>> from reward_shaping.starhmm import STARHMM
        >>> rng = np.random.default_rng(0)
        >>> s = np.concatenate([np.cumsum(rng.normal(0.1, 0.01, 60)),
        ...                     6 + np.cumsum(rng.normal(-0.1, 0.01, 60))])[:, None]
        >>> model = STARHMM(2, seed=0).fit(s)
        >>> labels = model.predict(s)
        >>> int((labels[:59] == labels[0]).sum()), int((labels[60:] != labels[0]).sum())
        (59, 59)
    """

    def __init__(
        self,
        n_phases: int | None = None,
        *,
        seed: int,
        phase_range: tuple[int, int] = (2, 8),
        criterion: str = "similarity",
        absolute: Sequence[int] = (),
        feature_fn: Callable[[np.ndarray], np.ndarray] | None = None,
        reg_dynamics: float = 1e-3,
        dynamics_prior: str = "zero",
        reg_covar: float = 1e-3,
        min_covar: float = 1e-9,
        reg_logistic: float = 1e-2,
        max_iter: int = 100,
        tol: float = 1e-5,
        init_samples: int = 1000,
        cluster_dims: Sequence[int] | None = None,
        contact_groups: Sequence[Sequence[int]] | None = None,
        termination_features: Sequence[int] | None = None,
    ) -> None:
        if n_phases is not None and (
            isinstance(n_phases, bool) or int(n_phases) != n_phases or n_phases < 1
        ):
            raise ValueError(f"n_phases must be a positive int or None, got {n_phases!r}")
        self.n_phases = None if n_phases is None else int(n_phases)
        if isinstance(seed, bool) or not isinstance(seed, int | np.integer):
            raise ValueError(f"seed must be an int, got {seed!r}")
        self.seed = int(seed)
        lo, hi = (int(v) for v in phase_range)
        if not 1 <= lo <= hi:
            raise ValueError(f"phase_range must be (lo, hi) with 1 <= lo <= hi, got {phase_range}")
        self.phase_range = (lo, hi)
        if criterion not in ("similarity", "bic"):
            raise ValueError(f"criterion must be 'similarity' or 'bic', got {criterion!r}")
        self.criterion = criterion
        self.absolute = tuple(int(i) for i in absolute)
        if feature_fn is not None and not callable(feature_fn):
            raise ValueError(f"feature_fn must be callable or None, got {feature_fn!r}")
        self.feature_fn = feature_fn
        self.reg_dynamics = _check_positive(reg_dynamics, "reg_dynamics")
        if dynamics_prior not in ("zero", "pooled", "pooled-actions"):
            raise ValueError("dynamics_prior must be 'zero', 'pooled' or 'pooled-actions', "
                             f"got {dynamics_prior!r}")  # fmt: skip
        self.dynamics_prior = dynamics_prior
        self.reg_covar = _check_positive(reg_covar, "reg_covar", allow_zero=True)
        self.min_covar = _check_positive(min_covar, "min_covar")
        self.reg_logistic = _check_positive(reg_logistic, "reg_logistic")
        if int(max_iter) != max_iter or max_iter < 0:
            raise ValueError(f"max_iter must be an int >= 0, got {max_iter!r}")
        self.max_iter = int(max_iter)
        self.tol = _check_positive(tol, "tol", allow_zero=True)
        if int(init_samples) != init_samples or init_samples < 2:
            raise ValueError(f"init_samples must be an int >= 2, got {init_samples!r}")
        self.init_samples = int(init_samples)
        self.cluster_dims = None if cluster_dims is None else tuple(int(i) for i in cluster_dims)
        if self.cluster_dims is not None and not self.cluster_dims:
            raise ValueError("cluster_dims must name at least one feature column, or be None")
        self.contact_groups = None
        if contact_groups is not None:
            groups = [tuple(int(i) for i in g) for g in contact_groups]
            if not groups or not all(groups):
                raise ValueError(
                    "contact_groups must be non-empty sequences of clustering columns, or None, "
                    f"got {contact_groups!r}"
                )
            self.contact_groups = tuple(groups)
        self.termination_features = (
            None if termination_features is None else tuple(int(i) for i in termination_features)
        )
        if self.termination_features is not None and not self.termination_features:
            raise ValueError(
                "termination_features must name at least one feature column, or be None"
            )
        self.rng = np.random.default_rng(self.seed)
        self.history_: list[float] = []
        self.criterion_scores_: dict[int, float] = {}

    # ---- construction from parameters -----------------------------------------------------
    @classmethod
    def from_params(
        cls,
        A: np.ndarray,
        B: np.ndarray,
        c: np.ndarray,
        Sigma: np.ndarray,
        termination: np.ndarray,
        initiation: np.ndarray,
        *,
        feature_mean: np.ndarray | None = None,
        feature_scale: np.ndarray | None = None,
        seed: int = 0,
        **kwargs: Any,
    ) -> STARHMM:
        """A model with the given parameters (e.g. to sample data from a known STARHMM).

        Parameters
        ----------
        A, B, c, Sigma : arrays, shapes (kappa, d_s, d_s), (kappa, d_s, d_a), (kappa, d_s),
            (kappa, d_s, d_s)
            ``s' ~ N(A s + B a + c, Sigma)`` per phase (``d_a`` may be 0).
        termination, initiation : arrays, shape (kappa, d_phi + 1)
            Weights on the standardised features, last column the bias.
        feature_mean, feature_scale : arrays, shape (d_phi,), optional
            Standardisation ``(phi - mean) / scale``; default 0 and 1 (raw features).
        seed : int, default 0
        **kwargs
            Other constructor arguments (``absolute``, ``feature_fn``, ...).
        """
        A = np.asarray(A, dtype=np.float64)
        k, d = A.shape[0], A.shape[1]
        model = cls(k, seed=seed, **kwargs)
        B = np.asarray(B, dtype=np.float64).reshape(k, d, -1)
        c = np.asarray(c, dtype=np.float64).reshape(k, d)
        delta = model._delta(d)
        model.W_ = np.concatenate([A - np.diag(delta)[None], B, c[:, :, None]], axis=2)
        model.Sigma_ = np.asarray(Sigma, dtype=np.float64).reshape(k, d, d).copy()
        model.termination_ = np.asarray(termination, dtype=np.float64).copy()
        model.initiation_ = np.asarray(initiation, dtype=np.float64).copy()
        dp = model.termination_.shape[1] - 1
        if model.termination_.shape != (k, dp + 1) or model.initiation_.shape != (k, dp + 1):
            raise ValueError(
                f"termination and initiation must both have shape ({k}, d_phi + 1), got "
                f"{model.termination_.shape} and {model.initiation_.shape}"
            )
        model.feature_mean_ = np.zeros(dp) if feature_mean is None else np.asarray(feature_mean)
        model.feature_scale_ = (
            np.ones(dp) if feature_scale is None else np.asarray(feature_scale, dtype=np.float64)
        )
        model.n_phases_ = k
        model._set_dims(d, B.shape[2], dp)
        model._refresh()
        return model

    # ---- small helpers --------------------------------------------------------------------
    def _delta(self, d: int) -> np.ndarray:
        delta = np.ones(d)
        for i in self.absolute:
            if not -d <= i < d:
                raise ValueError(f"absolute holds dim {i}, but states have {d} dims")
            delta[i] = 0.0
        return delta

    def _set_dims(self, d_s: int, d_a: int, d_phi: int) -> None:
        self.d_s_, self.d_a_, self.d_phi_ = d_s, d_a, d_phi
        self.delta_ = self._delta(d_s)

    def _check_fitted(self) -> None:
        if not hasattr(self, "W_"):
            raise RuntimeError("this STARHMM is not fitted yet; call fit() or load() first")

    @property
    def A_(self) -> np.ndarray:
        self._check_fitted()
        return self.W_[:, :, : self.d_s_] + np.diag(self.delta_)[None]

    @property
    def B_(self) -> np.ndarray:
        self._check_fitted()
        return self.W_[:, :, self.d_s_ : self.d_s_ + self.d_a_]

    @property
    def c_(self) -> np.ndarray:
        self._check_fitted()
        return self.W_[:, :, -1]

    def _refresh(self) -> None:
        """Cholesky factors of the covariances (for the emissions)."""
        L = np.linalg.cholesky(self.Sigma_)
        eye = np.eye(self.d_s_)
        self._Linv = np.ascontiguousarray(
            np.stack([np.linalg.solve(Li, eye) for Li in L])  # lower triangular
        )
        self._log_norm = -np.log(np.diagonal(L, axis1=1, axis2=2)).sum(axis=1) - 0.5 * (
            self.d_s_ * _LOG_2PI
        )

    def _features(self, s: np.ndarray, f: np.ndarray | None) -> np.ndarray:
        if f is not None:
            return f
        if self.feature_fn is None:
            return s
        out = np.asarray(self.feature_fn(s), dtype=np.float64)
        if out.ndim != 2 or out.shape[0] != s.shape[0]:
            raise ValueError(
                f"feature_fn must map states of shape {s.shape} to (T, d_phi), got {out.shape}"
            )
        return out

    def _std_features(self, f: np.ndarray) -> np.ndarray:
        z = (f - self.feature_mean_) / self.feature_scale_
        return np.hstack([z, np.ones((z.shape[0], 1))])

    def _design(self, s_list, a_list, f_list) -> _Data:
        xs, ys, phis = [], [], []
        starts, fstarts = [0], [0]
        for n, (s, a) in enumerate(zip(s_list, a_list, strict=True)):
            f = self._features(s, None if f_list is None else f_list[n])
            if f.shape[1] != self.d_phi_:
                raise ValueError(
                    f"features[{n}] have {f.shape[1]} dims, the model was fitted on {self.d_phi_}"
                )
            xs.append(np.hstack([s[:-1], a, np.ones((len(a), 1))]))
            ys.append(s[1:] - self.delta_ * s[:-1])
            phis.append(self._std_features(f))
            starts.append(starts[-1] + len(a))
            fstarts.append(fstarts[-1] + len(s))
        return _Data(
            np.vstack(xs), np.vstack(ys), np.vstack(phis), np.array(starts), np.array(fstarts)
        )

    def _log_emissions(self, data: _Data) -> np.ndarray:
        res = data.y[:, None, :] - np.einsum("kdc,nc->nkd", self.W_, data.x)
        z = np.einsum("kpd,nkd->nkp", self._Linv, res)
        return -0.5 * np.einsum("nkp,nkp->nk", z, z) + self._log_norm

    def _phase_terms(self, phi: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        zt = phi @ self.termination_.T
        zi = phi @ self.initiation_.T
        return log_expit(zt), log_expit(-zt), zi - logsumexp(zi, axis=1, keepdims=True)

    # ---- E-step ---------------------------------------------------------------------------
    def _estep(self, data: _Data, want_stats: bool = True):
        log_em = self._log_emissions(data)
        lt, ls, li = self._phase_terms(data.phi)
        total = 0.0
        gamma = np.empty_like(log_em)
        pos = np.zeros_like(log_em)  # p(rho_{t-1} = i, eps_{t-1} = 1), at the row of s_t
        neg = np.zeros_like(log_em)
        init_r = np.empty_like(log_em)  # p(rho_t = j, eps_{t-1} = 1), at the row of s_t
        per_traj = []
        for n in range(len(data.starts) - 1):
            a, b = data.starts[n], data.starts[n + 1]
            f0 = data.fstarts[n]
            le = np.ascontiguousarray(log_em[a:b])
            # rows t of the phase terms belong to state s_t (t = 0..T-2), i.e. f0 + t
            lt_n = np.ascontiguousarray(lt[f0 : f0 + b - a])
            ls_n = np.ascontiguousarray(ls[f0 : f0 + b - a])
            li_n = np.ascontiguousarray(li[f0 : f0 + b - a])
            la = np.empty_like(le)
            lm = np.full(b - a, -np.inf)
            ll = _k.forward(le, lt_n, ls_n, li_n, la, lm)
            per_traj.append(ll)
            total += ll
            if not want_stats:
                continue
            lb = np.empty_like(le)
            _k.backward(le, lt_n, ls_n, li_n, lb)
            gamma[a:b] = np.exp(la + lb - ll)
            e = le[1:] + lb[1:]  # (N-1, k): emission + backward at t+1
            u = logsumexp(li_n[1:] + e, axis=1)
            pos[a + 1 : b] = np.exp(la[:-1] + lt_n[1:] + u[:, None] - ll)
            neg[a + 1 : b] = np.exp(la[:-1] + ls_n[1:] + e - ll)
            init_r[a] = gamma[a]
            init_r[a + 1 : b] = np.exp(lm[1:, None] + li_n[1:] + e - ll)
        if not want_stats:
            return total, per_traj
        return total, gamma, pos, neg, init_r

    # ---- M-step ---------------------------------------------------------------------------
    def _prepare_priors(self, data: _Data) -> None:
        var_x = data.x[:, :-1].var(axis=0)
        scale = max(float(var_x.max(initial=0.0)), 1e-12)
        lam = self.reg_dynamics * np.maximum(var_x, 1e-12 * scale)
        self._Lambda = np.diag(np.append(lam, _INTERCEPT_RIDGE))
        self._W0 = np.zeros((data.y.shape[1], data.x.shape[1]))
        if self.dynamics_prior != "zero":
            pooled = np.linalg.solve(data.x.T @ data.x + self._Lambda, data.x.T @ data.y).T
            cols = (slice(None) if self.dynamics_prior == "pooled"
                    else slice(self.d_s_, self.d_s_ + self.d_a_))  # fmt: skip
            self._W0[:, cols] = pooled[:, cols]
        self._Psi = np.diag(self.reg_covar * data.y.var(axis=0) + self.min_covar)

    def _mstep_dynamics(self, data: _Data, gamma: np.ndarray) -> None:
        k = gamma.shape[1]
        d = data.y.shape[1]
        W = np.empty((k, d, data.x.shape[1]))
        S = np.empty((k, d, d))
        prior = self._Lambda @ self._W0.T
        for i in range(k):
            g = gamma[:, i]
            xg = data.x * g[:, None]
            W[i] = np.linalg.solve(xg.T @ data.x + self._Lambda, xg.T @ data.y + prior).T
            r = data.y - data.x @ W[i].T
            dev = W[i] - self._W0
            scatter = (r * g[:, None]).T @ r + dev @ self._Lambda @ dev.T + self._Psi
            S[i] = 0.5 * (scatter + scatter.T) / (g.sum() + _NU)
        self.W_, self.Sigma_ = W, S
        self._refresh()

    def _phase_objective(self, phi, pos, neg, resp):
        """Negative penalised expected log-likelihood of the termination and initiation parts of
        the M-step objective (Section II-C), and its analytic gradient, on packed weights.

        Termination of phase ``i``: samples ``eps`` at the features of ``s_t`` weighted by
        ``pos[:, i] = p(rho_{t-1} = i, eps_{t-1} = 1 | z)`` and ``neg[:, i] = p(rho_{t-1} = i,
        eps_{t-1} = 0 | z)``; initiation: soft targets ``resp[t, j] = p(rho_t = j, eps_{t-1} = 1
        | z)``. Both with an L2 penalty ``reg_logistic / 2 ||w||^2`` on all but the biases.
        """
        lam = self.reg_logistic
        k, d1 = self.n_phases_, phi.shape[1]
        mask = np.ones((k, d1))
        mask[:, -1] = 0.0
        mass = resp.sum(axis=1)
        both = pos + neg
        # the termination's features: the others are 0, so their weights get no gradient and
        # stay at their initial 0 (every other code path then ignores them as well)
        phi_t = phi * self._termination_mask(d1)

        def f(w):
            T = w[: k * d1].reshape(k, d1)
            W = w[k * d1 :].reshape(k, d1)
            zt = phi_t @ T.T
            val = -((pos * log_expit(zt)).sum() + (neg * log_expit(-zt)).sum())
            g_t = (both * expit(zt) - pos).T @ phi_t
            zi = phi @ W.T
            lz = logsumexp(zi, axis=1)
            val += mass @ lz - (resp * zi).sum()
            g_i = (np.exp(zi - lz[:, None]) * mass[:, None] - resp).T @ phi
            val += 0.5 * lam * (((T * mask) ** 2).sum() + ((W * mask) ** 2).sum())
            grad = np.concatenate([(g_t + lam * mask * T).ravel(), (g_i + lam * mask * W).ravel()])
            return val, grad

        return f

    def _termination_mask(self, d1: int) -> np.ndarray:
        """``(d_phi + 1,)``: 1 on the termination's feature columns and the bias, else 0."""
        if self.termination_features is None:
            return np.ones(d1)
        if not all(-(d1 - 1) <= i < d1 - 1 for i in self.termination_features):
            raise ValueError(
                f"termination_features {self.termination_features} must index the {d1 - 1} "
                "feature columns"
            )
        out = np.zeros(d1)
        out[list(self.termination_features)] = 1.0
        out[-1] = 1.0
        return out

    def _mstep_phases(self, data: _Data, pos, neg, init_r) -> None:
        """Maximise the termination and initiation terms jointly (they share no parameters, so
        one L-BFGS run over all weights is the same as one per regression), warm-started at the
        current weights and never accepting a worse point."""
        phi = data.phi[self._transition_rows(data)]
        k, d1 = self.n_phases_, phi.shape[1]
        f = self._phase_objective(phi, pos, neg, init_r)
        w0 = np.concatenate([self.termination_.ravel(), self.initiation_.ravel()])
        res = minimize(f, w0, jac=True, method="L-BFGS-B", options={"maxiter": _LBFGS_ITER})
        if res.fun <= f(w0)[0]:
            self.termination_ = res.x[: k * d1].reshape(k, d1)
            self.initiation_ = res.x[k * d1 :].reshape(k, d1)

    @staticmethod
    def _transition_rows(data: _Data) -> np.ndarray:
        """Rows of ``data.phi`` of the states s_t, t = 0..T-2, in transition order."""
        return np.concatenate(
            [
                np.arange(data.fstarts[n], data.fstarts[n] + data.starts[n + 1] - data.starts[n])
                for n in range(len(data.starts) - 1)
            ]
        )

    def _log_prior(self) -> float:
        total = 0.0
        for i in range(self.n_phases_):
            Sinv = np.linalg.inv(self.Sigma_[i])
            dev = self.W_[i] - self._W0
            total -= 0.5 * np.trace((dev @ self._Lambda @ dev.T + self._Psi) @ Sinv)
            total -= 0.5 * _NU * np.linalg.slogdet(self.Sigma_[i])[1]
        lam = self.reg_logistic
        total -= 0.5 * lam * ((self.termination_[:, :-1] ** 2).sum())
        total -= 0.5 * lam * ((self.initiation_[:, :-1] ** 2).sum())
        return float(total)

    # ---- initialisation -------------------------------------------------------------------
    def _cluster(self, data: _Data, candidates: list[int]) -> dict[int, np.ndarray]:
        from sklearn.cluster import KMeans
        from sklearn.manifold import spectral_embedding
        from sklearn.metrics.pairwise import euclidean_distances

        rows = self._transition_rows(data)
        X = data.phi[rows, :-1]
        if self.cluster_dims is not None:
            d_phi = X.shape[1]
            if not all(-d_phi <= i < d_phi for i in self.cluster_dims):
                raise ValueError(
                    f"cluster_dims {self.cluster_dims} must index the {d_phi} feature columns"
                )
            X = X[:, list(self.cluster_dims)]
        n = len(X)
        stride = max(1, math.ceil(n / self.init_samples))
        sub = np.arange(0, n, stride)
        Xs = X[sub]
        if self.contact_groups is not None:
            d = Xs.shape[1]
            if not all(-d <= i < d for g in self.contact_groups for i in g):
                raise ValueError(
                    f"contact_groups {self.contact_groups} must index the {d} clustering columns"
                )
            cols = list(range(data.phi.shape[1] - 1))
            if self.cluster_dims is not None:
                cols = [cols[i] for i in self.cluster_dims]
            raw = Xs * self.feature_scale_[cols] + self.feature_mean_[cols]
            affinity = contact_affinity(raw, self.contact_groups)
        else:
            d2 = euclidean_distances(Xs, squared=True)
            positive = d2[d2 > 0]
            if positive.size == 0:  # all samples identical: every clustering is as good
                affinity = np.ones_like(d2)
            else:
                affinity = np.exp(-d2 / np.median(positive))
        n_comp = min(max(candidates), len(sub) - 1)
        with warnings.catch_warnings():
            # The contact kernel gives 0 between different contact states: a graph of several
            # components, which is what the clustering should find (sklearn warns about it).
            warnings.filterwarnings("ignore", "Graph is not fully connected", UserWarning)
            emb = spectral_embedding(
                affinity, n_components=max(n_comp, 1), drop_first=False, random_state=self.seed
            )
        out = {}
        for k in candidates:
            if k == 1:
                labels = np.zeros(len(sub), dtype=np.int64)
            else:
                km = KMeans(k, n_init=10, random_state=self.seed).fit(emb[:, : min(k, n_comp)])
                labels = km.labels_.astype(np.int64)
            self.criterion_scores_[k] = similarity_score(affinity, labels)
            full = np.repeat(labels, stride)[:n]
            out[k] = full
        return out

    def _init_from_labels(self, data: _Data, labels: np.ndarray, k: int) -> None:
        self.n_phases_ = k
        gamma = np.eye(k)[labels]
        self._mstep_dynamics(data, gamma)
        dp1 = data.phi.shape[1]
        self.termination_ = np.zeros((k, dp1))
        self.initiation_ = np.zeros((k, dp1))
        change = np.zeros(len(labels), dtype=bool)  # change[t]: label differs from t-1's
        for n in range(len(data.starts) - 1):
            a, b = data.starts[n], data.starts[n + 1]
            change[a + 1 : b] = labels[a + 1 : b] != labels[a : b - 1]
            change[a] = False
        pos = np.zeros((len(labels), k))
        neg = np.zeros((len(labels), k))
        for n in range(len(data.starts) - 1):
            a, b = data.starts[n], data.starts[n + 1]
            prev = labels[a : b - 1]
            pos[a + 1 + np.arange(b - a - 1), prev] = change[a + 1 : b]
            neg[a + 1 + np.arange(b - a - 1), prev] = ~change[a + 1 : b]
        self.termination_[:, -1] = -3.0  # start from rare terminations
        # the initiation from the cluster labels of all samples, the termination from the
        # label changes (hard responsibilities)
        self._mstep_phases(data, pos, neg, gamma)

    # ---- fit ------------------------------------------------------------------------------
    def fit(self, states: Any, actions: Any = None, features: Any = None) -> STARHMM:
        """Fit by EM from spectral-clustering initialisation (Section II-C).

        Parameters
        ----------
        states : array, shape (T, d_s), or list of them (one per trajectory)
        actions : array, shape (T, d_a) or (T - 1, d_a), list of them, or None
            ``None``: no actions (``d_a = 0``). The action at the last state is ignored.
        features : array, shape (T, d_phi), list of them, or None
            ``phi(s_t)`` per state; ``None``: ``feature_fn(states)`` (default the states).

        Returns
        -------
        STARHMM
            ``self``.

        Raises
        ------
        ValueError
            Mismatched dims or lengths, NaN or inf, a trajectory under 2 samples, or fewer
            transitions than phases (the message names the argument).

        Warns
        -----
        sklearn.exceptions.ConvergenceWarning
            If EM reaches ``max_iter`` before converging, or stops because ``J`` decreased
            beyond rounding (the last good parameters are kept).
        """
        # load sklearn's OpenMP runtime before the limit below, so that the limit covers it
        importlib.import_module("sklearn.cluster")

        with threadpool_limits(1):  # BLAS and OpenMP threads only contend at these sizes
            return self._fit(states, actions, features)

    def _fit(self, states: Any, actions: Any, features: Any) -> STARHMM:
        s_list, a_list, f_list = _check_trajectories(states, actions, features, None, None, None)
        d_phi = self._features(s_list[0][:2], None if f_list is None else f_list[0][:2]).shape[1]
        self._set_dims(s_list[0].shape[1], a_list[0].shape[1], d_phi)
        n_trans = sum(len(a) for a in a_list)
        if self.n_phases is not None and n_trans < self.n_phases:
            raise ValueError(
                f"states hold {n_trans} transitions, fewer than n_phases={self.n_phases}"
            )
        f_all = np.vstack(
            [self._features(s, None if f_list is None else f_list[n]) for n, s in enumerate(s_list)]
        )
        self.feature_mean_ = f_all.mean(axis=0)
        sd = f_all.std(axis=0)
        self.feature_scale_ = np.where(sd > 1e-12 * (np.abs(self.feature_mean_) + 1), sd, 1.0)
        data = self._design(s_list, a_list, f_list)
        self._prepare_priors(data)
        if self.n_phases is not None:
            candidates = [self.n_phases]
        else:
            lo, hi = self.phase_range
            hi = min(hi, max(lo, n_trans // 3))
            if n_trans < lo:
                raise ValueError(
                    f"states hold {n_trans} transitions, fewer than the smallest phase count "
                    f"{lo} of phase_range"
                )
            candidates = list(range(lo, hi + 1))
        self.criterion_scores_ = {}
        labels = self._cluster(data, candidates)
        if len(candidates) == 1 or self.criterion == "similarity":
            k = (
                candidates[0]
                if len(candidates) == 1
                else max(candidates, key=lambda c: self.criterion_scores_[c])
            )
            self._init_from_labels(data, labels[k], k)
            self._em(data)
        else:  # BIC over fitted models
            best = None
            for k in candidates:
                self._init_from_labels(data, labels[k], k)
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    self._em(data)
                bic = -2.0 * self._estep(data, want_stats=False)[0] + self._n_params() * math.log(
                    n_trans
                )
                self.criterion_scores_[k] = -bic
                if best is None or bic < best[0]:
                    best = (bic, self._state())
            self._restore(best[1])
        self.init_labels_ = [labels[self.n_phases_][a:b] for a, b in self._spans(data)]
        return self

    @staticmethod
    def _spans(data: _Data) -> list[tuple[int, int]]:
        return [(data.starts[n], data.starts[n + 1]) for n in range(len(data.starts) - 1)]

    def _n_params(self) -> int:
        k, d, da, dp = self.n_phases_, self.d_s_, self.d_a_, self.d_phi_
        return k * (d * (d + da + 1) + d * (d + 1) // 2 + 2 * (dp + 1)) - (dp + 1)

    def _state(self) -> dict[str, Any]:
        return {
            "n_phases_": self.n_phases_,
            "W_": self.W_.copy(),
            "Sigma_": self.Sigma_.copy(),
            "termination_": self.termination_.copy(),
            "initiation_": self.initiation_.copy(),
            "history_": list(self.history_),
            "converged_": getattr(self, "converged_", False),
            "n_iter_": getattr(self, "n_iter_", 0),
        }

    def _restore(self, state: dict[str, Any]) -> None:
        for key, value in state.items():
            setattr(self, key, value)
        self._refresh()

    def _em(self, data: _Data) -> None:
        from sklearn.exceptions import ConvergenceWarning

        n = len(data.y)
        ll, gamma, pos, neg, init_r = self._estep(data)
        self.history_ = [ll + self._log_prior()]
        self.converged_ = False
        self.n_iter_ = 0
        for it in range(1, self.max_iter + 1):
            saved = self._state()
            self._mstep_dynamics(data, gamma)
            self._mstep_phases(data, pos, neg, init_r)
            ll, gamma, pos, neg, init_r = self._estep(data)
            j = ll + self._log_prior()
            gain = j - self.history_[-1]
            if gain < -1e-8 * max(1.0, abs(j)):
                self._restore(saved)
                warnings.warn(
                    f"STARHMM EM stopped at iteration {it}: the penalised log-likelihood "
                    f"decreased by {-gain:.3g} (numerical trouble); the parameters of "
                    f"iteration {it - 1} are kept",
                    ConvergenceWarning,
                    stacklevel=4,
                )
                return
            self.history_.append(j)
            self.n_iter_ = it
            if gain < self.tol * n:
                self.converged_ = True
                return
        if self.max_iter > 0:
            warnings.warn(
                f"STARHMM EM did not converge in max_iter={self.max_iter} iterations (last gain "
                f"{gain:.3g}, tol * n_transitions = {self.tol * n:.3g}); raise max_iter",
                ConvergenceWarning,
                stacklevel=4,
            )

    # ---- inference ------------------------------------------------------------------------
    def _data_for(self, states, actions, features) -> tuple[_Data, list[np.ndarray]]:
        self._check_fitted()
        s_list, a_list, f_list = _check_trajectories(
            states, actions, features, self.d_s_, self.d_a_, None
        )
        return self._design(s_list, a_list, f_list), s_list

    @staticmethod
    def _single(states: Any) -> bool:
        return isinstance(states, np.ndarray) and states.ndim == 2

    def log_likelihood(self, states: Any, actions: Any = None, features: Any = None) -> float:
        """``sum_n log p(s_{1:T-1} | s_0, a; theta)`` over the trajectories (Section II-B's joint,
        with the phases and terminations summed out, given the first state and the actions)."""
        data, _ = self._data_for(states, actions, features)
        return float(self._estep(data, want_stats=False)[0])

    def predict_proba(self, states: Any, actions: Any = None, features: Any = None):
        """Posterior ``p(rho_t | s_{0:T-1}, a)`` per transition ``s_t -> s_{t+1}``.

        Returns
        -------
        array, shape (T - 1, kappa), or a list of them when ``states`` is a list
        """
        data, _ = self._data_for(states, actions, features)
        gamma = self._estep(data)[1]
        out = [gamma[a:b] for a, b in self._spans(data)]
        return out[0] if self._single(states) else out

    def predict(self, states: Any, actions: Any = None, features: Any = None):
        """Most likely phase sequence (Viterbi), one phase per transition ``s_t -> s_{t+1}``.

        Returns
        -------
        array of int, shape (T - 1,), or a list of them when ``states`` is a list
        """
        data, _ = self._data_for(states, actions, features)
        log_em = self._log_emissions(data)
        lt, ls, li = self._phase_terms(data.phi)
        out = []
        for n, (a, b) in enumerate(self._spans(data)):
            f0 = data.fstarts[n]
            rows = slice(f0, f0 + b - a)
            out.append(
                _k.viterbi(
                    np.ascontiguousarray(log_em[a:b]),
                    np.ascontiguousarray(lt[rows]),
                    np.ascontiguousarray(ls[rows]),
                    np.ascontiguousarray(li[rows]),
                )
            )
        return out[0] if self._single(states) else out

    def filter(self, states: Any, actions: Any = None, features: Any = None):
        """Online (forward-only) posteriors ``p(rho_t | s_{0:t+1}, a)`` per transition.

        Row ``t`` uses only the samples up to ``s_{t+1}``: it is what :class:`OnlineFilter`
        reports after that sample arrives.

        Returns
        -------
        array, shape (T - 1, kappa), or a list of them when ``states`` is a list
        """
        self._check_fitted()
        s_list, a_list, f_list = _check_trajectories(
            states, actions, features, self.d_s_, self.d_a_, None
        )
        out = []
        for n, (s, a) in enumerate(zip(s_list, a_list, strict=True)):
            filt = self.online()
            f = None if f_list is None else f_list[n]
            a_full = np.vstack([a, np.zeros((1, self.d_a_))])
            out.append(filt.update(s, a_full, features=f)[1][1:])
        return out[0] if self._single(states) else out

    def online(self) -> OnlineFilter:
        """A fresh :class:`OnlineFilter` on this model."""
        self._check_fitted()
        return OnlineFilter(self)

    def transition_prob(
        self, s: np.ndarray, phase: int | np.ndarray, features: np.ndarray | None = None
    ) -> np.ndarray:
        """Next-phase distribution ``p(rho_{t+1} | s_{t+1}, rho_t)`` (Section II-B).

        ``(1 - sigma_i(s)) delta_ij + sigma_i(s) pi_j(s)`` with ``i = phase`` and ``s = s_{t+1}``,
        the state just reached; the reward of Section III-B is its entry ``j = rho_g``.

        Parameters
        ----------
        s : array, shape (d_s,) or (n, d_s)
        phase : int or array of int, shape (n,)
            The current phase ``rho_t`` (0-based).
        features : array, shape (d_phi,) or (n, d_phi), optional
            ``phi(s)``; default ``feature_fn(s)`` (the state itself without one).

        Returns
        -------
        array, shape (kappa,) or (n, kappa)
        """
        self._check_fitted()
        s = np.asarray(s, dtype=np.float64)
        single = s.ndim == 1
        s2 = np.atleast_2d(s)
        if s2.shape[1] != self.d_s_:
            raise ValueError(
                f"s must have {self.d_s_} dims (shape (n, {self.d_s_})), got {s.shape}"
            )
        f = None if features is None else np.atleast_2d(np.asarray(features, dtype=np.float64))
        f = self._features(s2, f)
        if f.shape != (len(s2), self.d_phi_):
            raise ValueError(f"features must have shape (n, {self.d_phi_}), got {f.shape}")
        ph = np.broadcast_to(np.asarray(phase), (len(s2),)).astype(np.int64)
        if (ph < 0).any() or (ph >= self.n_phases_).any():
            raise ValueError(f"phase must be in [0, {self.n_phases_}), got {phase!r}")
        lt, ls, li = self._phase_terms(self._std_features(f))
        rows = np.arange(len(s2))
        out = np.exp(lt[rows, ph])[:, None] * np.exp(li)
        out[rows, ph] += np.exp(ls[rows, ph])
        return out[0] if single else out

    def track(
        self, states: np.ndarray, start: np.ndarray, features: np.ndarray | None = None
    ) -> np.ndarray:
        """Phase estimate through the phase-transition distribution alone (Section IV-C).

        The paper's sequencing experiment: "the phase estimates were computed using the
        model's phase transition distribution ``p(rho_t | s_t, rho_{t-1})`` and the trajectory
        from the previous motor primitive". From ``start = p(rho_0)`` (the estimate before the
        primitive) each new state updates ``p(rho_t) = sum_i p(rho_{t-1} = i) p(rho_t | s_t,
        rho_{t-1} = i)`` (:meth:`transition_prob`). Unlike :meth:`filter`, the state-transition
        densities do not enter: the estimate follows the phases' entry and exit conditions on
        the features (contacts, distances), not which phase's linear dynamics fit the motion
        best.

        Parameters
        ----------
        states : array, shape (T, d_s)
            The states ``s_1 .. s_T`` reached after the estimate ``start``.
        start : array, shape (kappa,)
            ``p(rho_0)``, a distribution over the phases (0-based), e.g. one-hot.
        features : array, shape (T, d_phi), optional
            ``phi(states)``; default ``feature_fn(states)``.

        Returns
        -------
        array, shape (T, kappa)
            ``p(rho_t | s_{1:t}, rho_0)`` after each state.
        """
        self._check_fitted()
        s = np.asarray(states, dtype=np.float64)
        if s.ndim != 2 or s.shape[1] != self.d_s_:
            raise ValueError(f"states must have shape (T, {self.d_s_}), got {s.shape}")
        p = np.asarray(start, dtype=np.float64)
        if p.shape != (self.n_phases_,) or (p < 0).any() or not np.isclose(p.sum(), 1.0):
            raise ValueError(
                f"start must be a distribution over the {self.n_phases_} phases (shape "
                f"({self.n_phases_},), >= 0, summing to 1), got {start!r}"
            )
        f = self._features(s, None if features is None else np.asarray(features, np.float64))
        if f.shape != (len(s), self.d_phi_):
            raise ValueError(f"features must have shape ({len(s)}, {self.d_phi_}), got {f.shape}")
        lt, ls, li = self._phase_terms(self._std_features(f))
        stay, leave, enter = np.exp(ls), np.exp(lt), np.exp(li)
        out = np.empty((len(s), self.n_phases_))
        for t in range(len(s)):
            p = p * stay[t] + (p @ leave[t]) * enter[t]
            out[t] = p
        return out

    def sample(
        self,
        s0: np.ndarray,
        actions: np.ndarray,
        *,
        phase: int | None = None,
        map: bool = False,
        rng: np.random.Generator | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Roll the model forward from ``s0`` under ``actions`` (a forward model, Section III).

        Stochastic (default): ``rho_0 ~ pi(s_0)`` (or ``phase``), ``s_{t+1} ~ N(A s_t + B a_t + c,
        Sigma)``, ``eps_t ~ Bernoulli(sigma_rho(s_{t+1}))`` and, if ``eps_t = 1``,
        ``rho_{t+1} ~ pi(s_{t+1})``. ``map=True`` is the paper's deterministic variant (IV-B):
        "MAP state transitions and keeping the phase fixed": ``s_{t+1}`` is the mean and the phase
        stays at ``rho_0`` (``phase``, or the most likely initiation at ``s_0``).

        Parameters
        ----------
        s0 : array, shape (d_s,)
        actions : array, shape (n, d_a)
            (``d_a = 0`` allowed: pass ``np.zeros((n, 0))``.)
        phase : int, optional
            ``rho_0``.
        map : bool, default False
        rng : numpy.random.Generator, optional
            Default: the model's own generator (seeded by ``seed``).

        Returns
        -------
        states : array, shape (n + 1, d_s)
        phases : array of int, shape (n,)
            ``phases[t]`` governs ``states[t] -> states[t + 1]``.
        """
        self._check_fitted()
        s0 = np.asarray(s0, dtype=np.float64).reshape(-1)
        if s0.shape != (self.d_s_,) or not np.isfinite(s0).all():
            raise ValueError(f"s0 must be a finite array of shape ({self.d_s_},), got {s0.shape}")
        acts = np.asarray(actions, dtype=np.float64)
        if acts.ndim != 2 or acts.shape[1] != self.d_a_ or not np.isfinite(acts).all():
            raise ValueError(
                f"actions must be a finite array of shape (n, {self.d_a_}), got {acts.shape}"
            )
        if phase is not None and not 0 <= int(phase) < self.n_phases_:
            raise ValueError(f"phase must be in [0, {self.n_phases_}), got {phase!r}")
        rng = self.rng if rng is None else rng
        n = len(acts)
        states = np.empty((n + 1, self.d_s_))
        phases = np.empty(n, dtype=np.int64)
        states[0] = s0
        L = np.linalg.cholesky(self.Sigma_)

        def init_dist(s):
            _, _, li = self._phase_terms(self._std_features(self._features(s[None], None)))
            return np.exp(li[0])

        if phase is None:
            p0 = init_dist(s0)
            rho = int(np.argmax(p0)) if map else int(rng.choice(self.n_phases_, p=p0 / p0.sum()))
        else:
            rho = int(phase)
        for t in range(n):
            phases[t] = rho
            x = np.concatenate([states[t], acts[t], [1.0]])
            mean = self.delta_ * states[t] + self.W_[rho] @ x
            states[t + 1] = mean if map else mean + L[rho] @ rng.standard_normal(self.d_s_)
            if not map and t + 1 < n:
                p = self.transition_prob(states[t + 1], rho)
                rho = int(rng.choice(self.n_phases_, p=p / p.sum()))
        return states, phases

    # ---- persistence ----------------------------------------------------------------------
    def save(self, path: str | Path) -> Path:
        """Write the fitted parameters to an ``.npz`` (no pickle; ``feature_fn`` not saved).

        Returns the path written (numpy appends ``.npz`` when ``path`` lacks it).
        """
        self._check_fitted()
        hyper = {
            "format": _FORMAT,
            "n_phases": self.n_phases,
            "seed": self.seed,
            "phase_range": list(self.phase_range),
            "criterion": self.criterion,
            "absolute": list(self.absolute),
            "reg_dynamics": self.reg_dynamics,
            "dynamics_prior": self.dynamics_prior,
            "reg_covar": self.reg_covar,
            "min_covar": self.min_covar,
            "reg_logistic": self.reg_logistic,
            "max_iter": self.max_iter,
            "tol": self.tol,
            "init_samples": self.init_samples,
            "cluster_dims": None if self.cluster_dims is None else list(self.cluster_dims),
            "contact_groups": None
            if self.contact_groups is None
            else [list(g) for g in self.contact_groups],
            "termination_features": None
            if self.termination_features is None
            else list(self.termination_features),
            "dims": [self.d_s_, self.d_a_, self.d_phi_],
            "converged_": bool(getattr(self, "converged_", False)),
            "n_iter_": int(getattr(self, "n_iter_", 0)),
            "history_": [float(v) for v in self.history_],
        }
        path = Path(path)
        if path.suffix != ".npz":
            path = path.with_name(path.name + ".npz")
        np.savez(
            path,
            hyper=np.array(json.dumps(hyper)),
            W=self.W_,
            Sigma=self.Sigma_,
            termination=self.termination_,
            initiation=self.initiation_,
            feature_mean=self.feature_mean_,
            feature_scale=self.feature_scale_,
        )
        return path

    @classmethod
    def load(
        cls, path: str | Path, feature_fn: Callable[[np.ndarray], np.ndarray] | None = None
    ) -> STARHMM:
        """Read a model written by :meth:`save` (pass the same ``feature_fn`` if it had one)."""
        try:
            with np.load(Path(path), allow_pickle=False) as f:
                arrays = {key: f[key] for key in f.files}
            hyper = json.loads(str(arrays["hyper"]))
        except (OSError, KeyError, ValueError) as err:
            raise ValueError(f"path {path!s} is not a saved STARHMM: {err}") from None
        if hyper.get("format") != _FORMAT:
            raise ValueError(f"path {path!s} has format {hyper.get('format')!r}, not {_FORMAT!r}")
        d_s, d_a, d_phi = hyper.pop("dims")
        fitted = {k: hyper.pop(k) for k in ("converged_", "n_iter_", "history_")}
        hyper.pop("format")
        model = cls(
            hyper.pop("n_phases"),
            feature_fn=feature_fn,
            phase_range=tuple(hyper.pop("phase_range")),
            **hyper,
        )
        model.W_ = arrays["W"]
        model.Sigma_ = arrays["Sigma"]
        model.termination_ = arrays["termination"]
        model.initiation_ = arrays["initiation"]
        model.feature_mean_ = arrays["feature_mean"]
        model.feature_scale_ = arrays["feature_scale"]
        model.n_phases_ = model.W_.shape[0]
        model._set_dims(d_s, d_a, d_phi)
        for key, value in fitted.items():
            setattr(model, key, value)
        model._refresh()
        return model


class OnlineFilter:
    """Forward filter of a fitted :class:`STARHMM`, one block of new samples at a time.

    After each new state ``s_{t+1}`` it knows the filtered ``p(rho_t | s_{0:t+1})`` and the
    predictive ``p(rho_{t+1} | s_{0:t+1}) = sum_i p(rho_t = i | s_{0:t+1}) p(rho_{t+1} |
    s_{t+1}, rho_t = i)``, the quantity the phase-likelihood reward of Section III-B is built
    from. Its cost is O(kappa d_s^2) per sample (numba kernel), independent of the history.

    Parameters
    ----------
    model : STARHMM
        A fitted model.
    """

    def __init__(self, model: STARHMM) -> None:
        model._check_fitted()
        self.model = model
        k = model.n_phases_
        self._W = np.ascontiguousarray(model.W_)
        self._Linv = model._Linv
        self._log_norm = np.ascontiguousarray(model._log_norm)
        self._delta = np.ascontiguousarray(model.delta_)
        self._term = np.ascontiguousarray(model.termination_)
        self._init = np.ascontiguousarray(model.initiation_)
        self._fmean = np.ascontiguousarray(model.feature_mean_, dtype=np.float64)
        self._fscale = np.ascontiguousarray(model.feature_scale_, dtype=np.float64)
        self._log_alpha = np.zeros(k)
        self._aux = np.zeros((3, k))
        self._prev_s = np.zeros(model.d_s_)
        self._prev_a = np.zeros(model.d_a_)
        self._no_action = np.zeros((0, model.d_a_))
        self.reset()

    def reset(self) -> None:
        """Forget the trajectory (before its first sample)."""
        self._started = -1
        k = self.model.n_phases_
        self.predictive = np.full(k, 1.0 / k)
        self.filtered = self.predictive.copy()

    def update(
        self,
        states: np.ndarray,
        actions: np.ndarray | None = None,
        features: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Take new samples; return the predictive and filtered distributions after each one.

        Parameters
        ----------
        states : array, shape (k, d_s)
            The new states, in order.
        actions : array, shape (k, d_a), optional
            The action taken at each new state (affects the next transition); ``None`` only
            when ``d_a == 0``.
        features : array, shape (k, d_phi), optional
            ``phi`` of the new states; default ``feature_fn(states)`` (the states without one).

        Returns
        -------
        predictive, filtered : arrays, shape (k, kappa)
            ``p(rho_{t+1} | s_{0:t+1})`` and ``p(rho_t | s_{0:t+1})`` after each new sample.
        """
        m = self.model
        s = np.ascontiguousarray(states, dtype=np.float64)
        if s.ndim != 2 or s.shape[1] != m.d_s_:
            raise ValueError(f"states must have shape (k, {m.d_s_}), got {s.shape}")
        if actions is None:
            if m.d_a_:
                raise ValueError(f"actions of shape (k, {m.d_a_}) are required by this model")
            a = np.zeros((len(s), 0))
        else:
            a = np.ascontiguousarray(actions, dtype=np.float64)
            if a.shape != (len(s), m.d_a_):
                raise ValueError(f"actions must have shape ({len(s)}, {m.d_a_}), got {a.shape}")
        f = np.ascontiguousarray(m._features(s, features), dtype=np.float64)
        if f.shape != (len(s), m.d_phi_):
            raise ValueError(f"features must have shape ({len(s)}, {m.d_phi_}), got {f.shape}")
        pred = np.empty((len(s), m.n_phases_))
        filt = np.empty((len(s), m.n_phases_))
        if len(s) == 0:
            return pred, filt
        self._started = _k.filter_block(
            self._log_alpha,
            self._aux,
            self._started,
            self._prev_s,
            self._prev_a,
            s,
            a,
            f,
            self._W,
            self._Linv,
            self._log_norm,
            self._delta,
            self._term,
            self._init,
            self._fmean,
            self._fscale,
            pred,
            filt,
        )
        self.predictive = pred[-1]
        self.filtered = filt[-1]
        return pred, filt


class GroupPCA:
    """Per-group PCA of sensor channels, the contact-feature pipeline of Section IV-A.

    The paper reduces the 60 finger joint angles and torques to eight dimensions: two principal
    components of the joint positions and two of the torques, per hand. Each group here is a set
    of columns with its own ``sklearn.decomposition.PCA``; the outputs are concatenated in group
    order. For the box lift: ``{"left_q": (cols, 2), "left_tau": (cols, 2), "right_q": ...,
    "right_tau": ...}``.

    Parameters
    ----------
    groups : dict of str to (sequence of int, int)
        ``name -> (columns, n_components)``.
    whiten : bool, default False
        Passed to each PCA.

    Attributes
    ----------
    pcas_ : dict of str to sklearn.decomposition.PCA
    n_features_out_ : int

    Example:
        >>> import numpy as np
        >>> from reward_shaping.starhmm import GroupPCA
        >>> X = np.random.default_rng(0).normal(size=(50, 6))
        >>> pca = GroupPCA({"q": ([0, 1, 2], 2), "tau": ([3, 4, 5], 1)}).fit([X])
        >>> pca.transform(X).shape
        (50, 3)
    """

    def __init__(self, groups: dict[str, tuple[Sequence[int], int]], whiten: bool = False) -> None:
        if not groups:
            raise ValueError("groups must name at least one (columns, n_components) group")
        self.groups = {}
        for name, (cols, n) in groups.items():
            cols = tuple(int(c) for c in cols)
            if not cols or int(n) != n or not 1 <= n <= len(cols):
                raise ValueError(
                    f"groups[{name!r}] must be (non-empty columns, 1 <= n_components <= "
                    f"len(columns)), got ({cols}, {n!r})"
                )
            self.groups[name] = (cols, int(n))
        self.whiten = bool(whiten)

    def fit(self, X: Any) -> GroupPCA:
        """Fit each group's PCA on the stacked samples of ``X`` (array (T, C) or list of them)."""
        from sklearn.decomposition import PCA

        data = np.vstack(_as_list(X, "X"))
        width = max(max(cols) for cols, _ in self.groups.values()) + 1
        if data.shape[1] < width:
            raise ValueError(f"X has {data.shape[1]} columns; the groups use up to column {width}")
        self.pcas_ = {
            name: PCA(n, whiten=self.whiten).fit(data[:, list(cols)])
            for name, (cols, n) in self.groups.items()
        }
        self.n_features_out_ = sum(n for _, n in self.groups.values())
        return self

    def transform(self, X: np.ndarray) -> np.ndarray:
        """Project ``X`` (shape (T, C)) to shape (T, ``n_features_out_``)."""
        if not hasattr(self, "pcas_"):
            raise RuntimeError("GroupPCA is not fitted; call fit() first")
        X = _as_list(X, "X")[0]
        return np.hstack(
            [
                self.pcas_[name].transform(X[:, list(cols)])
                for name, (cols, _) in self.groups.items()
            ]
        )

    def fit_transform(self, X: Any) -> np.ndarray | list[np.ndarray]:
        """Fit on ``X`` and transform it (a list in, a list out)."""
        self.fit(X)
        if isinstance(X, np.ndarray) and X.ndim == 2:
            return self.transform(X)
        return [self.transform(x) for x in _as_list(X, "X")]
