"""The floor under a learning-speed table: how fast a learner that already knows the answer is.

Under the paper's protocol (Section IV-A: epsilon-greedy Q-learning, epsilon = 0.5, a run
converges after ``n`` consecutive successful episodes, fails at ``M`` episodes and then counts
``M``) exploration stays on while the successes are counted. A learner whose greedy policy is
right from its first episode still needs many episodes: each succeeds only with the probability
``p`` that exploration leaves the winning keyframes alone (or replaces them by others that also
win). No sub-goal reward can make a learner faster than this oracle, so the floor belongs in
every learning-speed table.

*The oracle.* Its greedy policy plays one fixed keyframe sequence ``a*`` (the best of all
``3^K`` sequences, ``K`` decisions), and at each decision explores as the learner does: the
greedy keyframe with probability ``1 - epsilon + epsilon / 3``, each other one with
``epsilon / 3``. It does not learn, so its episodes are independent with success probability

    p = E_seed [ sum_a  prod_t w(a_t, a*_t)  success(a, seed) ],

``w`` the exploration weights above and ``success(a, seed)`` whether the open-loop keyframe
sequence ``a`` succeeds from the reset drawn by ``seed`` (the tasks are deterministic given the
reset; a sequence that ends early shares its outcome with its siblings, whose weights add up to
one). ``p`` is computed exactly over the ``3^K`` sequences for a sample of reset seeds.

*The formula.* With independent episodes of success probability ``p``, the episodes ``T`` until
``n`` successes in a row have ``E[T] = (1 - p^n) / ((1 - p) p^n)``; the protocol reports
``min(T, M)``, whose mean :func:`streak_episodes` computes exactly by dynamic programming over
the current streak. Under the greedy-evaluation protocol (``QLearning.run(...,
convergence="greedy")``) the streak counts greedy evaluation episodes instead, so ``p`` is the
success rate of ``a*`` itself and the floor drops towards ``n``.

*The simulation.* :func:`simulate_oracle` runs the oracle through the real environment with the
protocol's episode seeds and counts, as a check on the formula.

A floor over open-loop oracles: a learner with a closed-loop state could in principle recover
after an exploratory keyframe where no open-loop policy does, so the floor is the best a
sequence-playing learner can do (the keyframe tasks' learners are, in effect: their states are
reached deterministically by the keyframes taken).

Hand-written: the protocol and its oracle are this project's; numpy does the arithmetic.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np
from scipy import stats

from baselines.qlearning import EPSILON


def streak_episodes(p: float, n_consecutive: int, max_episodes: int | None = None) -> float:
    """Mean of ``min(T, max_episodes)``, ``T`` = episodes to ``n_consecutive`` successes in a row.

    Parameters
    ----------
    p : float
        Success probability of each (independent) episode, in [0, 1].
    n_consecutive : int
        Successes in a row that end a run.
    max_episodes : int, optional
        The cap (a failed run counts ``max_episodes``); None for the uncapped
        ``(1 - p^n) / ((1 - p) p^n)``.

    Examples
    --------
    >>> round(streak_episodes(4 / 9, 3), 2)
    18.7
    >>> streak_episodes(1.0, 3, 40)
    3.0
    """
    if not 0.0 <= p <= 1.0:
        raise ValueError(f"p must be a probability in [0, 1], got {p!r}")
    if n_consecutive < 1:
        raise ValueError(f"n_consecutive must be >= 1, got {n_consecutive!r}")
    if max_episodes is None:
        if p == 0.0:
            return float("inf")
        if p == 1.0:
            return float(n_consecutive)
        return (1.0 - p**n_consecutive) / ((1.0 - p) * p**n_consecutive)
    if max_episodes < 1:
        raise ValueError(f"max_episodes must be >= 1, got {max_episodes!r}")
    alive = np.zeros(n_consecutive)  # probability of running with streak k (0 .. n - 1)
    alive[0] = 1.0
    mean = 0.0
    for _ in range(max_episodes):
        mean += alive.sum()  # P(T > t): the run plays episode t + 1
        nxt = np.empty_like(alive)
        nxt[0] = (1.0 - p) * alive.sum()
        nxt[1:] = p * alive[:-1]
        alive = nxt  # p * alive[-1] reached the streak and is absorbed
    return float(mean)


@dataclass(frozen=True)
class Oracle:
    """The best open-loop oracle of a keyframe task and its floor.

    Attributes
    ----------
    sequence : tuple of int
        The greedy keyframe sequence ``a*``.
    p_exploring : float
        Success probability of an episode with epsilon-greedy exploration around ``a*``.
    p_greedy : float
        Success rate of ``a*`` itself (no exploration).
    n_seeds : int
        Reset seeds the probabilities average over.
    winners : tuple of tuple of int
        Sequences that succeed from at least one of those resets.
    per_seed : array, shape (2, n_seeds)
        The exploring and the greedy success probability from each reset seed (the sample the
        intervals resample).
    """

    sequence: tuple[int, ...]
    p_exploring: float
    p_greedy: float
    n_seeds: int
    winners: tuple[tuple[int, ...], ...]
    per_seed: np.ndarray = field(default_factory=lambda: np.zeros((2, 0)), repr=False)

    def floor(self, n_consecutive: int, max_episodes: int, convergence: str) -> float:
        """The expected episodes of a run of this oracle under the protocol."""
        p = {"exploring": self.p_exploring, "greedy": self.p_greedy}[convergence]
        return streak_episodes(p, n_consecutive, max_episodes)

    def p_interval(self, convergence: str) -> tuple[float, float]:
        """95% bootstrap interval of the success probability over the reset seeds.

        Exploration is accounted for exactly; what is uncertain is how often each sequence
        wins over resets, so the seeds are resampled (2000 resamples, fixed generator).
        """
        x = self.per_seed[0 if convergence == "exploring" else 1]
        if x.size == 0 or np.all(x == x[0]):
            p = float(x[0]) if x.size else float("nan")
            return p, p
        res = stats.bootstrap((x,), np.mean, n_resamples=2000, method="percentile",
                              random_state=np.random.default_rng(0))  # fmt: skip
        return float(res.confidence_interval.low), float(res.confidence_interval.high)


def exploration_weights(n_actions: int, n_decisions: int, epsilon: float) -> np.ndarray:
    """``W[g, a]`` = probability of playing sequence ``a`` when the greedy sequence is ``g``.

    Rows and columns index the ``n_actions ** n_decisions`` sequences in
    ``itertools.product`` order; each row sums to 1.
    """
    per = np.full((n_actions, n_actions), epsilon / n_actions)
    per[np.diag_indices(n_actions)] += 1.0 - epsilon
    w = np.ones((1, 1))
    for _ in range(n_decisions):
        w = np.kron(w, per)
    return w


def success_table(
    env_id: str, seeds: np.ndarray, env_kwargs: dict[str, Any] | None = None
) -> tuple[list[tuple[int, ...]], np.ndarray]:
    """``success[i, j]``: whether open-loop sequence ``i`` succeeds from reset seed ``j``."""
    env = gym.make(env_id, **(env_kwargs or {}))
    n_actions = int(env.action_space.n)
    n_decisions = len(env.unwrapped.decision_times)
    sequences = list(itertools.product(range(n_actions), repeat=n_decisions))
    table = np.zeros((len(sequences), len(seeds)), dtype=bool)
    for j, seed in enumerate(seeds):
        for i, seq in enumerate(sequences):
            env.reset(seed=int(seed))
            for a in seq:
                _, _, terminated, truncated, info = env.step(a)
                if terminated or truncated:
                    break
            table[i, j] = bool(info["is_success"])
    env.close()
    return sequences, table


def best_oracle(
    env_id: str,
    n_seeds: int = 20,
    *,
    epsilon: float = EPSILON,
    env_kwargs: dict[str, Any] | None = None,
    seed: int = 12345,
) -> Oracle:
    """The open-loop oracle with the highest exploring success probability (see module doc).

    Reset seeds: ``np.random.SeedSequence(seed).generate_state(n_seeds)``, disjoint in practice
    from the learners' episode seeds.
    """
    seeds = np.random.SeedSequence(seed).generate_state(n_seeds)
    sequences, table = success_table(env_id, seeds, env_kwargs)
    n_actions = max(s[0] for s in sequences) + 1
    w = exploration_weights(n_actions, len(sequences[0]), epsilon)
    rate = table.mean(axis=1)  # success rate of each sequence over the resets
    p_exploring = w @ rate
    best = int(np.argmax(p_exploring))
    return Oracle(
        sequence=sequences[best],
        p_exploring=float(p_exploring[best]),
        p_greedy=float(rate[best]),
        n_seeds=n_seeds,
        winners=tuple(s for s, r in zip(sequences, rate, strict=True) if r > 0),
        per_seed=np.stack([w[best] @ table, table[best].astype(float)]),
    )


def simulate_oracle(
    env: gym.Env,
    oracle: Oracle,
    *,
    seed: int,
    n_consecutive: int,
    max_episodes: int,
    convergence: str = "exploring",
    epsilon: float = EPSILON,
) -> int:
    """Episodes one run of the oracle takes under the protocol (seeded as ``QLearning.run``)."""
    rng = np.random.default_rng(seed)
    episode_seeds = np.random.SeedSequence(seed).generate_state(max_episodes)
    eval_seeds = np.random.SeedSequence([seed, 1]).generate_state(max_episodes)
    n_actions = int(env.action_space.n)

    def play(reset_seed: int, explore: bool) -> bool:
        env.reset(seed=int(reset_seed))
        for greedy in oracle.sequence:
            a = greedy
            if explore and rng.random() < epsilon:
                a = int(rng.integers(n_actions))
            _, _, terminated, truncated, info = env.step(a)
            if terminated or truncated:
                break
        return bool(info["is_success"])

    streak = 0
    for k in range(max_episodes):
        ok = play(episode_seeds[k], explore=True)
        if convergence == "greedy":
            ok = play(eval_seeds[k], explore=False)
        streak = streak + 1 if ok else 0
        if streak >= n_consecutive:
            return k + 1
    return max_episodes
