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

Executing the policy (:func:`run_sequence`, IV-C): the robot runs the most likely primitive for
its phase estimate ``rho~`` (the model's phase-transition distribution over the last
primitive's trajectory, ``STARHMM.track``); a task
primitive ends the trial (the absorbing state). A transition primitive whose transition did not
happen (the estimate is not its goal phase) is offered again from that phase at most
``attempts - 1`` times in that trial, so a transition that keeps failing cannot hold the policy
in a loop: the policy moves on to another primitive (a task primitive, which absorbs), and a
trial ends after at most ``max_primitives``.

Hand-written: the paper's algorithm (a few matrix lines; no library implements NPDP).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

__all__ = ["NPDP", "Outcome", "SequenceRun", "run_sequence"]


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


@dataclass
class SequenceRun:
    """What :func:`run_sequence` ran.

    Attributes
    ----------
    primitives : list of str
        The primitives in the order run.
    phases : list of int
        The phase estimate after each of them.
    end : str
        Why the trial ended: ``"absorbing"`` (a task primitive ran), ``"done"`` (the episode
        ended), ``"no primitive"`` (no primitive left to the policy in this phase), or
        ``"max primitives"``.
    """

    primitives: list[str] = field(default_factory=list)
    phases: list[int] = field(default_factory=list)
    end: str = ""


def run_sequence(
    choose: Callable[[int, list[str]], str],
    execute: Callable[[str], tuple[int, bool]],
    *,
    start_phase: int,
    transitions: Sequence[tuple[int, int]],
    task_primitives: Sequence[str],
    max_primitives: int,
    attempts: int = 1,
) -> SequenceRun:
    """Run a high-level policy on the phase estimate until an absorbing state (III-C, IV-C).

    Parameters
    ----------
    choose : callable
        ``choose(phase, allowed) -> primitive``: the policy's most likely primitive among
        ``allowed`` (e.g. :meth:`NPDP.act`); may raise ``ValueError`` when no prototype votes
        for any of them (the trial then ends, ``"no primitive"``).
    execute : callable
        ``execute(primitive) -> (phase estimate after it, episode ended)``.
    start_phase : int
        The phase estimate at the start.
    transitions : list of (int, int)
        The library's transition primitives, named ``"a->b"``.
    task_primitives : list of str
        Primitives executable from any phase; running one ends the trial (absorbing).
    max_primitives : int
        Most primitives per trial, >= 1.
    attempts : int, default 1
        Times a transition primitive may run from one phase estimate in a trial without its
        transition showing, >= 1; after that it is not offered from that phase again. A
        retry runs from the state the failed attempt reached (a hand already at the box) and
        gives the estimate the rest of that trajectory.

    Returns
    -------
    SequenceRun
    """
    if int(max_primitives) != max_primitives or max_primitives < 1:
        raise ValueError(f"max_primitives must be an int >= 1, got {max_primitives!r}")
    if not task_primitives:
        raise ValueError("task_primitives must name at least one (absorbing) primitive")
    if isinstance(attempts, bool) or int(attempts) != attempts or attempts < 1:
        raise ValueError(f"attempts must be an int >= 1, got {attempts!r}")
    goal = {f"{a}->{b}": int(b) for a, b in transitions}
    misses: dict[tuple[int, str], int] = {}  # (phase, transition primitive) -> failed runs
    run = SequenceRun()
    phase = int(start_phase)
    for _ in range(int(max_primitives)):
        allowed = [f"{a}->{b}" for a, b in transitions
                   if a == phase and misses.get((phase, f"{a}->{b}"), 0) < attempts]  # fmt: skip
        allowed += list(task_primitives)
        try:
            prim = choose(phase, allowed)
        except ValueError:
            run.end = "no primitive"
            return run
        if prim not in allowed:
            raise ValueError(f"choose returned {prim!r}, not one of {allowed}")
        new, done = execute(prim)
        run.primitives.append(prim)
        run.phases.append(int(new))
        if prim in task_primitives:
            run.end = "absorbing"
            return run
        if done:
            run.end = "done"
            return run
        if int(new) != goal[prim]:
            misses[(phase, prim)] = misses.get((phase, prim), 0) + 1
        phase = int(new)
    run.end = "max primitives"
    return run
