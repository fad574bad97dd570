"""The box-lift multi-phase model: the paper's state and features for ``reward_shaping.STARHMM``.

Paper: *Towards Learning Hierarchical Skills for Multi-Phase Manipulation Tasks*, Section IV-A:
"the state s includes the position and orientation of the box, the positions of the robot's
hands, and the contact features. [...] principal component analysis was used to reduce the
dimensionality of the [finger joint angle and torque] data from 60 to eight dimensions, i.e. two
dimensions for positions and two dimensions for torques for each hand. The state transition
distributions learned the change in state rather than the absolute state, except for the contact
features. [...] The features for the phase transition distributions include the distances
between the box and the finger tips, the distance between the box and the table, and the joint
angle and torque data. The contact features were also used for computing the phase initiation
distribution." Section II-C: the spectral clustering that initialises EM uses the contacts.

The state here (``BoxFeatures.state``, 45 dims, ``STATE_COLUMNS`` names them):

=======  ===================================================================================
columns  content (``BoxLift-v0`` observation indices)
=======  ===================================================================================
0-6      box centre (m) and quaternion (obs 0-6)
7-12     right and left palm positions (m, obs 13-18)
13-25    contact features (0/1, obs 97-109): modelled absolutely
26-33    finger PCA: right angles (2), right torques (2), left angles (2), left torques (2)
34-44    fingertip-to-box distances (10) and box-to-table distance (obs 110-120)
=======  ===================================================================================

Choice where the paper is silent: the distances are part of the state (the paper lists them as
features only) so that a state sampled from the model carries its own features: the forward
model of the DMP library (Section III-B) rolls states forward and scores them with
``p(rho_{t+1} | s_{t+1}, rho_t)``, which needs ``phi(s)``. The fitted dynamics of the fingertip
columns are not used for that: the roll-out recomputes them from the rolled-forward box pose and
palms (``baselines.library.TipDistances``; the linear dynamics of a distance the env caps at
0.1 m announced contact 20-30 cm early, issue 22). ``phi(s)`` is the columns 13-44
(contacts, finger PCA, distances) and the clustering uses the contacts (columns 13-25 of the
state = feature columns 0-12). The action is the env's 10-dim action (the change of the
impedance targets and the finger closure), as the paper's "change in the desired trajectory".
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from scipy.optimize import linear_sum_assignment

from reward_shaping.starhmm import STARHMM, GroupPCA

__all__ = [
    "CONTACT_COLUMNS",
    "CONTACT_GROUPS",
    "FEATURE_COLUMNS",
    "STATE_COLUMNS",
    "BoxFeatures",
    "fit_box_model",
    "match_phases",
]

_OBS_DIM = 121
#: Ridge of the state-transition regressions (``STARHMM(reg_dynamics=...)``) for the box model;
#: see :func:`fit_box_model`.
MODEL_REG_DYNAMICS = 3.0
#: What that ridge shrinks each phase's transitions toward (``STARHMM(dynamics_prior=...)``):
#: the action coefficients toward the regression of all samples, the state coefficients toward
#: 0 (issue 22). In the demonstrations a hand that waits on the box (the first hand in phase 2
#: or 5) never moves, so with the zero prior the model learned that its actions move nothing
#: there (move-left from phase 2: the palm 5 mm of the commanded 100 mm); pooling the action
#: effects keeps the effect they have where the hand moves (93 mm, ``results/boxlift_push``).
#: Pooling the state coefficients as well ("pooled") made the stochastic model's return of an
#: approach peak 3 cm short of the face, and REPS learned approaches that stop 1-3 cm short
#: (Fig. 4 stochastic 63 of 100 lifts over 10 REPS runs, against 97 under the zero prior).
MODEL_DYNAMICS_PRIOR = "pooled-actions"
_FINGER_GROUPS = {
    "right_q": (range(37, 52), 2),
    "right_tau": (range(67, 82), 2),
    "left_q": (range(52, 67), 2),
    "left_tau": (range(82, 97), 2),
}
#: Names of the state's columns (see the module table).
STATE_COLUMNS: tuple[str, ...] = (
    *(f"box_{a}" for a in ("x", "y", "z", "qw", "qx", "qy", "qz")),
    *(f"{s}_palm_{a}" for s in ("right", "left") for a in "xyz"),
    *(f"{s}_contact_{p}" for s in ("right", "left")
      for p in ("thumb", "index", "middle", "ring", "little", "palm")),
    "box_table_contact",
    *(f"pca_{g}_{i}" for g in _FINGER_GROUPS for i in range(2)),
    *(f"{s}_tip_dist_{f}" for s in ("right", "left")
      for f in ("thumb", "index", "middle", "ring", "little")),
    "box_table_dist",
)  # fmt: skip
#: State columns of the contact features (modelled absolutely, Section IV-A).
CONTACT_COLUMNS: tuple[int, ...] = tuple(range(13, 26))
#: The contact columns (0-12 of ``CONTACT_COLUMNS``) of each pair of objects in contact: right
#: hand-object (thumb..little, palm), left hand-object, object-table (the paper's contact
#: distribution kernels compare the contacts of each pair; Section II-C).
CONTACT_GROUPS: tuple[tuple[int, ...], ...] = (tuple(range(0, 6)), tuple(range(6, 12)), (12,))
#: State columns that form the features phi(s) of termination and initiation.
FEATURE_COLUMNS: tuple[int, ...] = tuple(range(13, 45))
#: Feature columns (indices into ``FEATURE_COLUMNS``) of the termination in the paper's form:
#: the finger PCA and the distances, not the contacts (Section IV-A).
TERMINATION_COLUMNS: tuple[int, ...] = tuple(range(len(CONTACT_COLUMNS), len(FEATURE_COLUMNS)))
#: Palm position columns of the state (right x, y, z, left x, y, z).
PALM_COLUMNS: tuple[int, ...] = tuple(range(7, 13))


def _check_observations(observations: Any, name: str = "observations") -> list[np.ndarray]:
    obs = [observations] if isinstance(observations, np.ndarray) else list(observations)
    out = []
    for o in obs:
        o = np.asarray(o, dtype=np.float64)
        if o.ndim != 2 or o.shape[1] != _OBS_DIM:
            raise ValueError(f"{name} must be arrays of shape (T, {_OBS_DIM}), got {o.shape}")
        if not np.isfinite(o).all():
            raise ValueError(f"{name} contains NaN or inf")
        out.append(o)
    if not out:
        raise ValueError(f"{name} must hold at least one trajectory")
    return out


class BoxFeatures:
    """``BoxLift-v0`` observations -> the model's state (module table) and features.

    The finger PCA (``reward_shaping.starhmm.GroupPCA``: two components of the joint angles and
    two of the torques per hand, Section IV-A) is fitted on the demonstrations by :meth:`fit`.

    Attributes
    ----------
    pca_ : GroupPCA
    """

    def fit(self, observations: Any) -> BoxFeatures:
        """Fit the finger PCA on observations ``(T, 121)`` (an array or a list of them)."""
        self.pca_ = GroupPCA(_FINGER_GROUPS).fit(_check_observations(observations))
        return self

    def state(self, observations: np.ndarray) -> np.ndarray:
        """The state ``array, shape (T, 45)`` of observations ``array, shape (T, 121)``."""
        if not hasattr(self, "pca_"):
            raise RuntimeError("BoxFeatures is not fitted; call fit() first")
        o = _check_observations(observations)[0]
        return np.hstack([o[:, 0:7], o[:, 13:19], o[:, 97:110], self.pca_.transform(o),
                          o[:, 110:121]])  # fmt: skip

    @staticmethod
    def features(states: np.ndarray) -> np.ndarray:
        """``phi(s)``: the feature columns of states ``(T, 45)`` -> ``(T, 32)``."""
        s = np.asarray(states, dtype=np.float64)
        return s[..., list(FEATURE_COLUMNS)]


def fit_box_model(
    observations: Sequence[np.ndarray],
    actions: Sequence[np.ndarray],
    *,
    n_phases: int | None = None,
    seed: int = 0,
    criterion: str = "similarity",
    phase_range: tuple[int, int] = (2, 8),
    max_iter: int = 100,
    kernel: str = "contact",
    reg_dynamics: float | None = None,
    termination: str = "all",
    dynamics_prior: str = MODEL_DYNAMICS_PRIOR,
) -> tuple[STARHMM, BoxFeatures]:
    """Fit the paper's STARHMM on box-lift demonstrations (Sections II-C, IV-A).

    Parameters
    ----------
    observations : list of arrays, shape (T_n + 1, 121)
        Each demonstration's observations (``Demo.observations``).
    actions : list of arrays, shape (T_n, 10)
    n_phases : int or None
        ``kappa``; ``None``: chosen by ``criterion`` over ``phase_range``.
    seed, criterion, phase_range, max_iter
        Passed to ``STARHMM``.
    kernel : {"contact", "rbf"}, default "contact"
        Similarity of the initial spectral clustering: ``"contact"``, the paper's contact
        distribution kernel (``reward_shaping.starhmm.contact_affinity``) on the three pairs of
        objects in contact (right hand-object, left hand-object, object-table,
        ``CONTACT_GROUPS``); ``"rbf"``, an RBF kernel on the standardised contact features
        (what this package used before: on the two demonstrations its criterion picks 2
        phases, the contact kernel's picks the paper's 5; ``results/boxlift_phases``).

    dynamics_prior : {"zero", "pooled", "pooled-actions"}, default ``MODEL_DYNAMICS_PRIOR``
        What the ridge shrinks each phase's state transitions toward (``STARHMM``'s).
    termination : {"all", "paper"}, default "all"
        The features the phases' termination weighs: ``"all"``, every feature (contacts,
        finger PCA, distances); ``"paper"``, Section IV-A's transition features without the
        contacts (finger PCA and distances, ``TERMINATION_COLUMNS``: "the contact features were
        also used for computing the phase initiation distribution").

    Returns
    -------
    (STARHMM, BoxFeatures)
        The fitted model (its ``feature_fn`` is :meth:`BoxFeatures.features`) and the feature
        pipeline that maps observations to its states.
    """
    if kernel not in ("contact", "rbf"):
        raise ValueError(f"kernel must be 'contact' or 'rbf', got {kernel!r}")
    if termination not in ("all", "paper"):
        raise ValueError(f"termination must be 'all' or 'paper', got {termination!r}")
    obs = _check_observations(observations)
    acts = [np.asarray(a, dtype=np.float64) for a in actions]
    if len(acts) != len(obs) or any(
        a.ndim != 2 or a.shape != (len(o) - 1, 10) for a, o in zip(acts, obs, strict=True)
    ):
        raise ValueError("actions must be one array of shape (T_n, 10) per observations (T_n + 1)")
    feats = BoxFeatures().fit(obs)
    states = [feats.state(o) for o in obs]
    model = STARHMM(
        n_phases,
        seed=seed,
        criterion=criterion,
        phase_range=phase_range,
        absolute=CONTACT_COLUMNS,
        feature_fn=BoxFeatures.features,
        cluster_dims=range(len(CONTACT_COLUMNS)),
        contact_groups=CONTACT_GROUPS if kernel == "contact" else None,
        max_iter=max_iter,
        reg_dynamics=MODEL_REG_DYNAMICS if reg_dynamics is None else reg_dynamics,
        dynamics_prior=dynamics_prior,
        termination_features=TERMINATION_COLUMNS if termination == "paper" else None,
    ).fit(states, acts)
    return model, feats


def match_phases(predicted: np.ndarray, truth: np.ndarray) -> tuple[dict[int, int], float]:
    """Best one-to-one matching of model phases to true phases (Hungarian) and its accuracy.

    Parameters
    ----------
    predicted : array of int, shape (n,)
        Model phases (0-based).
    truth : array of int, shape (n,)
        True labels (the env's ``info["phase"]``, 1-5).

    Returns
    -------
    mapping : dict
        model phase -> true phase (only matched phases appear).
    accuracy : float
        Fraction of samples whose matched label equals the truth (unmatched phases count as
        wrong), in [0, 1].
    """
    p = np.asarray(predicted).ravel()
    y = np.asarray(truth).ravel()
    if p.shape != y.shape or p.size == 0:
        raise ValueError(
            f"predicted and truth must be non-empty and of the same shape, got {p.shape}, {y.shape}"
        )
    kp, ky = np.unique(p), np.unique(y)
    counts = np.array([[np.sum((p == a) & (y == b)) for b in ky] for a in kp])
    rows, cols = linear_sum_assignment(-counts)
    mapping = {int(kp[r]): int(ky[c]) for r, c in zip(rows, cols, strict=True)}
    return mapping, float(counts[rows, cols].sum() / p.size)
