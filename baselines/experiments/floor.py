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


def streak_pmf(p: float, n_consecutive: int, max_episodes: int) -> np.ndarray:
    """Distribution of ``min(T, max_episodes)``: ``pmf[k]`` = P(a run takes ``k`` episodes).

    Same dynamic programme as :func:`streak_episodes`; ``pmf[0] == 0`` and the mass of the
    failed runs sits at ``max_episodes``.
    """
    streak_episodes(p, n_consecutive, max_episodes)  # validates the arguments
    pmf = np.zeros(max_episodes + 1)
    alive = np.zeros(n_consecutive)
    alive[0] = 1.0
    for k in range(1, max_episodes + 1):
        pmf[k] = p * alive[-1]  # the streak completes at episode k
        nxt = np.empty_like(alive)
        nxt[0] = (1.0 - p) * alive.sum()
        nxt[1:] = p * alive[:-1]
        alive = nxt
    pmf[max_episodes] += alive.sum()
    return pmf


def prob_mean_at_most(pmf: np.ndarray, n_runs: int, value: float) -> float:
    """P(the average of ``n_runs`` independent runs with episode distribution ``pmf`` <= value).

    Exact: the ``n_runs``-fold convolution of ``pmf``.

    >>> prob_mean_at_most(np.array([0.0, 0.5, 0.5]), 2, 1.0)
    0.25
    """
    total = np.array([1.0])
    for _ in range(n_runs):
        total = np.convolve(total, pmf)
    return float(total[: int(np.floor(value * n_runs + 1e-9)) + 1].sum())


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


# --------------------------------------------------------------------------- command line

#: The paper's averages over 10 runs (Table IV; Section IV-A2 for the walk), to set beside the
#: oracle: how likely 10 oracle runs average no more than each.
PAPER_AVERAGES = {
    "lfd_gym/SitUp-v0": {"none": 18.0, "pts-lcs": 14.3, "euclidean": 19.9, "time-warping": 16.9},
    "lfd_gym/Walk-v0": {"none": 477.0, "pts-lcs": 390.0},
}
#: (env id, n_consecutive, max_episodes) of the paper's learning protocols.
PROTOCOLS = (("lfd_gym/SitUp-v0", 3, 40), ("lfd_gym/Walk-v0", 3, 1000))


def floor_table(n_seeds: dict[str, int], quiet: bool = False) -> list[dict[str, Any]]:
    """One row per task and convergence reading: oracle, p, floor, and the paper's averages'
    probability under the oracle (10 runs)."""
    from lfd_gym.progress import progress

    rows = []
    for env_id, n, m in progress(PROTOCOLS, desc="oracles", unit="task", quiet=quiet):
        oracle = best_oracle(env_id, n_seeds[env_id])
        for convergence in ("exploring", "greedy"):
            p = oracle.p_exploring if convergence == "exploring" else oracle.p_greedy
            lo, hi = oracle.p_interval(convergence)
            pmf = streak_pmf(p, n, m)
            row = {
                "env_id": env_id,
                "convergence": convergence,
                "n_consecutive": n,
                "max_episodes": m,
                "sequence": "".join(map(str, oracle.sequence)),
                "p": p,
                "p_low": lo,
                "p_high": hi,
                "n_seeds": oracle.n_seeds,
                "floor": streak_episodes(p, n, m),
                "floor_low": streak_episodes(hi, n, m),
                "floor_high": streak_episodes(lo, n, m),
                "floor_sd": float(
                    np.sqrt((pmf * (np.arange(m + 1) - streak_episodes(p, n, m)) ** 2).sum())
                ),
                "winning_sequences": " ".join("".join(map(str, w)) for w in oracle.winners),
            }
            for reward, value in PAPER_AVERAGES[env_id].items():
                row[f"P(10 oracle runs average <= paper {reward} {value:g})"] = prob_mean_at_most(
                    pmf, 10, value
                )
            rows.append(row)
    return rows


def main(argv: list[str] | None = None) -> None:
    """``python -m baselines.experiments.floor``: the floors of the sit-up and walk protocols."""
    import argparse
    import os
    import time

    import pandas as pd

    import lfd_gym  # noqa: F401
    from baselines.results import atomic_write_text, write_meta

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="results/learning_floor")
    parser.add_argument("--situp-seeds", type=int, default=50)
    parser.add_argument("--walk-seeds", type=int, default=20)
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    seeds = {"lfd_gym/SitUp-v0": args.situp_seeds, "lfd_gym/Walk-v0": args.walk_seeds}
    rows = floor_table(seeds, args.quiet)
    table = pd.DataFrame(rows)
    lines = [
        "# The oracle floor under the learning-speed tables",
        "",
        "An oracle knows the answer from its first episode: its greedy policy plays the best "
        "open-loop keyframe sequence, and it explores as the paper's Q-learner does (epsilon "
        "0.5). `exploring`: the paper's reading, the successes of the exploring episodes "
        "count; `greedy`: a greedy evaluation episode after each learning episode counts. p is "
        "exact over all keyframe sequences for the reset seeds shown (95% bootstrap interval "
        "over the seeds); floor = E[min(T, M)], T = episodes to n successes in a row; sd = its "
        "run-to-run standard deviation. The last columns: the probability that 10 runs of the "
        "oracle average no more than each of the paper's 10-run averages (exact convolution).",
        "",
    ]
    paper_cols = [c for c in table.columns if c.startswith("P(10")]
    head = ["task", "counted", "oracle keyframes", "p [95%]", "floor [at p's bounds]", "sd"]
    lines += ["| " + " | ".join(head) + " | paper averages: P(10 oracle runs <= it) |",
              "|" + "---|" * (len(head) + 1)]  # fmt: skip
    for r in rows:
        probs = "; ".join(
            f"{c.split('paper ')[1].rstrip(')')}: {r[c]:.3f}" for c in paper_cols if c in r
            and not pd.isna(r[c])
        )  # fmt: skip
        lines.append(
            f"| {r['env_id']} | {r['convergence']} | {r['sequence']} | {r['p']:.3f} "
            f"[{r['p_low']:.3f}, {r['p_high']:.3f}] ({r['n_seeds']} seeds) | {r['floor']:.1f} "
            f"[{r['floor_low']:.1f}, {r['floor_high']:.1f}] | {r['floor_sd']:.1f} | {probs} |"
        )
    lines += ["", "Winning sequences (from at least one reset): " + "; ".join(
        f"{r['env_id']}: {r['winning_sequences']}" for r in rows[::2]) + "."]  # fmt: skip
    text = "\n".join(lines) + "\n"
    os.makedirs(args.out, exist_ok=True)
    atomic_write_text(os.path.join(args.out, "floor.csv"), table.to_csv(index=False))
    atomic_write_text(os.path.join(args.out, "floor.md"), text)
    write_meta(args.out, seeds=sorted(seeds.values()), wall_time_s=time.perf_counter() - t0,
               extra={"reset_seeds": "np.random.SeedSequence(12345).generate_state(n)",
                      "n_seeds": seeds})  # fmt: skip
    print(text)


if __name__ == "__main__":
    main()
