"""Tabular Q-learning with the phase transfer sequence paper's run protocol.

Eq. (1) of the paper, with its constants (alpha = 0.25, lambda = 0.9, epsilon = 0.5, all fixed in
every experiment):

    Q(s, a) <- (1 - alpha) Q(s, a) + alpha (r(s, a, s^) + lambda max_a^ Q(s^, a^))

with epsilon-greedy action selection over the discrete state ``info["state_index"]`` (``n_states``
on the unwrapped env). At a terminal transition the bootstrap term is 0. A *run* is a sequence of
*episodes* that ends when ``n_consecutive`` episodes in a row succeed (the run converged; the
sit-up protocol uses 3, the real-robot sit-up 2) or when ``max_episodes`` is reached (the run
failed: 40 for the simulated sit-up, 1000 for the walk). The paper's learning speed is the number
of episodes a run took.

The paper does not say whether exploration stayed on while the successes were counted. The
default (``convergence="exploring"``) counts the learning episodes themselves, exploration on;
``convergence="greedy"`` follows each learning episode with one greedy evaluation episode
(epsilon 0, no update, its own reset seeds) and counts those: the run converges once
``n_consecutive`` evaluation episodes in a row succeed, and its length is still the number of
learning episodes. The learning episodes are the same in both (the evaluation draws from its own
generator), only the stopping rule differs.

Ties between equal Q-values are broken uniformly at random (a fresh Q-table is all zeros, so a
fixed tie-break would make the first greedy choice always action 0). Written by hand: a table
and three lines of update, which no RL library provides with this protocol.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np

ALPHA = 0.25  # learning rate of Eq. (1)
GAMMA = 0.9  # discount lambda of Eq. (1)
EPSILON = 0.5  # exploration rate of the epsilon-greedy policy
#: When a run has converged: successes of the learning episodes, or of greedy evaluations.
CONVERGENCE = ("exploring", "greedy")


@dataclass
class RunResult:
    """One run of the protocol.

    Attributes
    ----------
    episodes : int
        Episodes the run took (the paper's "episodes of each run").
    converged : bool
        Whether ``n_consecutive`` successive episodes succeeded before ``max_episodes``.
    returns : array, shape (episodes,)
        Undiscounted return of each episode (environment reward plus any shaping).
    successes : array of bool, shape (episodes,)
        ``info["is_success"]`` at the end of each episode.
    q : array, shape (n_states, n_actions)
        The learned table.
    eval_successes : array of bool, shape (episodes,) or (0,)
        Success of the greedy evaluation episode after each learning episode
        (``convergence="greedy"``; empty otherwise).
    """

    episodes: int
    converged: bool
    returns: np.ndarray
    successes: np.ndarray
    q: np.ndarray = field(repr=False)
    eval_successes: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))


def q_update(
    q: np.ndarray, s: int, a: int, r: float, s_next: int, terminal: bool, alpha: float, gamma: float
) -> None:
    """Eq. (1) in place on ``q`` (shape (n_states, n_actions)); no bootstrap at terminal states."""
    target = r if terminal else r + gamma * float(q[s_next].max())
    q[s, a] = (1.0 - alpha) * q[s, a] + alpha * target


def epsilon_greedy(q_row: np.ndarray, epsilon: float, rng: np.random.Generator) -> int:
    """A random action with probability ``epsilon``, else a greedy one (random among ties)."""
    if rng.random() < epsilon:
        return int(rng.integers(q_row.shape[0]))
    best = np.flatnonzero(q_row == q_row.max())
    return int(best[0] if best.size == 1 else rng.choice(best))


class QLearning:
    """Tabular Q-learner over ``info["state_index"]`` with the paper's run protocol.

    Parameters
    ----------
    n_states, n_actions : int
        Size of the table.
    seed : int
        Seeds the exploration (``np.random.default_rng(seed)``) and the episode resets.
    alpha, gamma, epsilon : float
        Eq. (1)'s learning rate and discount, and the exploration rate (the paper's values by
        default).

    Example:
        >>> import gymnasium as gym, lfd_gym
        >>> env = gym.make("lfd_gym/SitUp-v0")
        >>> learner = QLearning(env.unwrapped.n_states, 3, seed=0)
        >>> result = learner.run(env, n_consecutive=3, max_episodes=40)
        >>> result.episodes <= 40
        True
    """

    def __init__(
        self,
        n_states: int,
        n_actions: int,
        *,
        seed: int,
        alpha: float = ALPHA,
        gamma: float = GAMMA,
        epsilon: float = EPSILON,
    ) -> None:
        for name, value in (("n_states", n_states), ("n_actions", n_actions)):
            if not isinstance(value, int | np.integer) or value < 1:
                raise ValueError(f"{name} must be a positive integer, got {value!r}")
        for name, value, lo, hi in (
            ("alpha", alpha, 0.0, 1.0),
            ("gamma", gamma, 0.0, 1.0),
            ("epsilon", epsilon, 0.0, 1.0),
        ):
            if not (np.isfinite(value) and lo <= value <= hi) or (name == "alpha" and value == 0):
                raise ValueError(f"{name} must be a number in ({lo}, {hi}], got {value!r}")
        if not isinstance(seed, int | np.integer):
            raise ValueError(f"seed must be an integer, got {seed!r}")
        self.n_states, self.n_actions = int(n_states), int(n_actions)
        self.alpha, self.gamma, self.epsilon = float(alpha), float(gamma), float(epsilon)
        self.seed = int(seed)
        self.rng = np.random.default_rng(self.seed)
        self._eval_rng = np.random.default_rng([self.seed, 1])
        self.q = np.zeros((self.n_states, self.n_actions))

    def _state(self, info: dict[str, Any]) -> int:
        s = info.get("state_index")
        if s is None or not 0 <= int(s) < self.n_states:
            raise ValueError(
                f"info['state_index'] must be an int in [0, {self.n_states}), got {s!r}"
            )
        return int(s)

    def episode(
        self, env: gym.Env, seed: int | None = None, *, learn: bool = True
    ) -> tuple[float, bool]:
        """Run one episode; return (return, success).

        ``learn=True``: epsilon-greedy with Eq. (1) updates. ``learn=False``: a greedy
        evaluation episode (epsilon 0, ties broken by the evaluation generator, no update).
        """
        _, info = env.reset(seed=seed)
        s = self._state(info)
        total, done = 0.0, False
        while not done:
            if learn:
                a = epsilon_greedy(self.q[s], self.epsilon, self.rng)
            else:
                a = epsilon_greedy(self.q[s], 0.0, self._eval_rng)
            _, r, terminated, truncated, info = env.step(a)
            done = terminated or truncated
            s_next = s if truncated and "state_index" not in info else self._state(info)
            if learn:
                q_update(self.q, s, a, float(r), s_next, terminated, self.alpha, self.gamma)
            total += float(r)
            s = s_next
        return total, bool(info.get("is_success", False))

    def run(
        self,
        env: gym.Env,
        *,
        n_consecutive: int,
        max_episodes: int,
        convergence: str = "exploring",
    ) -> RunResult:
        """Episodes until ``n_consecutive`` successes in a row, or ``max_episodes``.

        ``convergence``: ``"exploring"`` (the learning episodes' successes count) or
        ``"greedy"`` (one greedy evaluation episode after each learning episode; those count).
        """
        if n_consecutive < 1 or max_episodes < 1:
            raise ValueError(
                f"n_consecutive and max_episodes must be >= 1, got {n_consecutive}, {max_episodes}"
            )
        if convergence not in CONVERGENCE:
            raise ValueError(f"convergence must be one of {CONVERGENCE}, got {convergence!r}")
        seeds = np.random.SeedSequence(self.seed).generate_state(max_episodes)
        eval_seeds = np.random.SeedSequence([self.seed, 1]).generate_state(max_episodes)
        returns, successes, evals, streak = [], [], [], 0
        for k in range(max_episodes):
            ret, ok = self.episode(env, seed=int(seeds[k]))
            returns.append(ret)
            successes.append(ok)
            if convergence == "greedy":
                ok = self.episode(env, seed=int(eval_seeds[k]), learn=False)[1]
                evals.append(ok)
            streak = streak + 1 if ok else 0
            if streak >= n_consecutive:
                break
        return RunResult(
            episodes=len(returns),
            converged=streak >= n_consecutive,
            returns=np.asarray(returns),
            successes=np.asarray(successes, dtype=bool),
            q=self.q.copy(),
            eval_successes=np.asarray(evals, dtype=bool),
        )
