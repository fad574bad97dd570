"""High-level sequencing of motor primitives by non-parametric dynamic programming (NPDP).

Paper: *Towards Learning Hierarchical Skills for Multi-Phase Manipulation Tasks*, Section III-C
(after Kroemer and Peters' NPDP): the value function over the extended state
``s~ = (s, rho~)`` is a kernel regression on ``m`` prototype states,

    V(s~) = sum_i theta_i phi(s~, s~_i) / sum_j phi(s~, s~_j),

``phi`` a squared-exponential kernel on the state times a Kronecker delta on the phase, and
``theta = (I - gamma Lambda)^{-1} r_bar`` with ``[r_bar]_i = r(s~_i, M_i)`` and
``[Lambda]_ij = E_{s~' ~ psi_i}[phi(s~', s~_j) / sum_k phi(s~', s~_k)]``, ``psi_i`` the
distribution of the next extended state after running the prototype's primitive ``M_i`` from
``s~_i`` (approximated by samples). Policy iteration: each prototype takes
``M_i <- argmax_M E[r(s~_i, M) + gamma V(s~'_i)]`` until the policy stops changing; the
policy is ``pi(M | s~) = sum_i delta(M, M_i) phi(s~, s~_i) / sum_k phi(s~, s~_k)`` and the robot
runs its most likely primitive (IV-C). Absorbing next states (a task primitive ends the trial)
contribute no value.

Hand-written: the paper's algorithm (a few matrix lines; no library implements NPDP).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

__all__ = ["NPDP", "Outcome"]


@dataclass
class Outcome:
    """Samples of running one primitive from one prototype.

    Attributes
    ----------
    reward : float
        Expected immediate reward ``r(s~_i, M)``.
    states : array, shape (n_samples, d)
        Next states (kernel coordinates); ignored where ``absorbing``.
    phases : array of int, shape (n_samples,)
        Next phase estimates.
    absorbing : array of bool, shape (n_samples,)
        The trial ended (no further value).
    """

    reward: float
    states: np.ndarray
    phases: np.ndarray
    absorbing: np.ndarray


class NPDP:
    """Policy iteration with a kernel-regression value function on prototypes (Section III-C).

    Parameters
    ----------
    prototypes : array, shape (m, d)
        Prototype states (kernel coordinates).
    phases : array of int, shape (m,)
        Their phase estimates.
    outcomes : list of dict
        ``outcomes[i][M]`` = :class:`Outcome` of primitive ``M`` from prototype ``i`` (only the
        primitives applicable there).
    gamma : float
        Discount factor in [0, 1).
    bandwidth : float or array, shape (d,)
        Length scales of the squared-exponential kernel.
    """

    def __init__(
        self,
        prototypes: np.ndarray,
        phases: np.ndarray,
        outcomes: Sequence[dict[str, Outcome]],
        *,
        gamma: float,
        bandwidth: float | np.ndarray,
    ) -> None:
        X = np.asarray(prototypes, dtype=np.float64)
        if X.ndim != 2 or not len(X) or not np.isfinite(X).all():
            raise ValueError(f"prototypes must be a finite array of shape (m, d), got {X.shape}")
        ph = np.asarray(phases).astype(np.int64)
        if ph.shape != (len(X),):
            raise ValueError(f"phases must have shape ({len(X)},), got {ph.shape}")
        if len(outcomes) != len(X) or any(not o for o in outcomes):
            raise ValueError("outcomes must hold one non-empty dict of primitives per prototype")
        if not 0.0 <= float(gamma) < 1.0:
            raise ValueError(f"gamma must be in [0, 1), got {gamma!r}")
        bw = np.broadcast_to(np.asarray(bandwidth, dtype=np.float64), (X.shape[1],))
        if not (bw > 0).all():
            raise ValueError(f"bandwidth must be positive, got {bandwidth!r}")
        self.X, self.phases, self.outcomes = X, ph, list(outcomes)
        self.gamma, self.bandwidth = float(gamma), bw.copy()

    def kernel(self, states: np.ndarray, phases: np.ndarray) -> np.ndarray:
        """Normalised kernel weights ``phi(s, s_j) / sum_k phi(s, s_k)``, shape (n, m).

        A state whose phase no prototype has gets all-zero weights (no value)."""
        s = np.atleast_2d(np.asarray(states, dtype=np.float64))
        d2 = np.square((s[:, None, :] - self.X[None]) / self.bandwidth).sum(axis=2)
        same = np.asarray(phases).reshape(-1)[:, None] == self.phases[None]
        logk = np.where(same, -0.5 * d2, -np.inf)
        top = logk.max(axis=1, keepdims=True)
        k = np.where(np.isfinite(top), np.exp(logk - np.where(np.isfinite(top), top, 0.0)), 0.0)
        total = k.sum(axis=1, keepdims=True)
        return np.divide(k, total, out=np.zeros_like(k), where=total > 0)

    def _row(self, o: Outcome) -> np.ndarray:
        live = ~np.asarray(o.absorbing, dtype=bool)
        row = np.zeros(len(self.X))
        if live.any():
            row = self.kernel(o.states[live], o.phases[live]).sum(axis=0) / len(live)
        return row

    def solve(self, max_iter: int = 50) -> NPDP:
        """Policy iteration from the first applicable primitive of each prototype.

        Attributes set: ``policy_`` (primitive per prototype), ``theta_``, ``n_iter_``.
        """
        rows = [{M: self._row(o) for M, o in out.items()} for out in self.outcomes]
        policy = [next(iter(out)) for out in self.outcomes]
        m = len(self.X)
        self.n_iter_ = 0
        for _ in range(max_iter):
            self.n_iter_ += 1
            lam = np.array([rows[i][policy[i]] for i in range(m)])
            r = np.array([self.outcomes[i][policy[i]].reward for i in range(m)])
            theta = np.linalg.solve(np.eye(m) - self.gamma * lam, r)
            new = []
            for i, out in enumerate(self.outcomes):
                q = {M: o.reward + self.gamma * rows[i][M] @ theta for M, o in out.items()}
                best = max(q, key=lambda M, q=q: q[M])
                # keep the current choice on ties (policy iteration terminates)
                new.append(policy[i] if q[policy[i]] >= q[best] - 1e-12 else best)
            if new == policy:
                break
            policy = new
        self.policy_, self.theta_ = policy, theta
        return self

    def value(self, states: np.ndarray, phases: np.ndarray) -> np.ndarray:
        """``V(s~)`` of states ``(n, d)`` with phases ``(n,)``."""
        return self.kernel(states, phases) @ self.theta_

    def act(self, state: np.ndarray, phase: int, allowed: Sequence[str] | None = None) -> str:
        """The most likely primitive ``argmax_M pi(M | s~)`` (restricted to ``allowed``)."""
        w = self.kernel(state[None], np.array([phase]))[0]
        votes: dict[str, float] = {}
        for wi, M in zip(w, self.policy_, strict=True):
            if allowed is None or M in allowed:
                votes[M] = votes.get(M, 0.0) + wi
        if not votes or max(votes.values()) <= 0:
            raise ValueError(f"no prototype in phase {phase} votes for {allowed}")
        return max(votes, key=lambda M: votes[M])
