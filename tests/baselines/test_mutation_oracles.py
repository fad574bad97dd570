"""Oracles that mutation testing showed missing (issue 34; results/mutation/summary.md).

First the survivors of the hand-made round: an IQM and its bootstrap on a four-value sample, the
store's import of skipped rows, one Q-learning update of Eq. (1) of the phase transfer sequence
paper with its constants written out. Then tests for the survivors of the measured run
(``python benchmarks/mutation.py``): each states what a surviving mutant changed and checks the
behaviour it broke against a value computed by hand or by an independent implementation in
the test, never by the constant or helper it checks. (One file, in ``[tool.mutmut]``'s test
selection, so that a rerun tests the survivors against them.)
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pandas as pd
import pytest

from baselines.bench.report import _iqm_from_counts, iqm_ci, summarise
from baselines.bench.store import Store
from baselines.pi2 import pi2_update, probability_weights
from baselines.qlearning import QLearning, epsilon_greedy, q_update
from baselines.reps import reps_dual, reps_weights
from lfd_gym.scores import normalized_score


# ---- the report's IQM and its bootstrap (baselines/bench/report.py) ---------------------------
@pytest.mark.parametrize(
    ("sample", "expected"),
    [
        # n = 8: int(0.25 * 8) = 2 cut from each end; sorted 0 1 2 3 5 7 10 100 -> (2+3+5+7)/4
        ([10.0, 0.0, 7.0, 1.0, 3.0, 100.0, 2.0, 5.0], 4.25),
        # n = 5: one cut from each end; sorted 1 2 4 8 16 -> (2+4+8)/3
        ([16.0, 1.0, 8.0, 2.0, 4.0], 14.0 / 3.0),
        # n = 4: one cut from each end -> (2+3)/2
        ([3.0, 9.0, 2.0, -1.0], 2.5),
        # n = 3 and 2: int(0.75) = int(0.5) = 0 cut, the plain mean
        ([1.0, 2.0, 6.0], 3.0),
        ([0.2, 0.6], 0.4),
        ([0.7], 0.7),
    ],
)
def test_iqm_point_estimate_by_hand(sample, expected):
    point, lo, hi = iqm_ci(np.array(sample), reps=200, seed=0)
    assert point == pytest.approx(expected, abs=1e-12)
    assert np.isfinite(lo) and np.isfinite(hi)
    assert min(sample) <= lo <= hi <= max(sample)


def test_iqm_of_each_bootstrap_resample_by_hand():
    # four resamples of a sample of four over the values 0, 1, 2, 3 (counts per value):
    values = np.array([0.0, 1.0, 2.0, 3.0])
    counts = np.array(
        [
            [4, 0, 0, 0],  # 0 0 0 0 -> middle two 0 0 -> 0
            [1, 1, 1, 1],  # 0 1 2 3 -> 1 2 -> 1.5
            [0, 2, 2, 0],  # 1 1 2 2 -> 1 2 -> 1.5
            [1, 0, 0, 3],  # 0 3 3 3 -> 3 3 -> 3
            [0, 0, 1, 3],  # 2 3 3 3 -> 3 3 -> 3
        ]
    )
    np.testing.assert_allclose(_iqm_from_counts(values, counts, 4), [0.0, 1.5, 1.5, 3.0, 3.0])
    # n = 5 (one cut from each end, three kept): 0 0 1 2 3 -> 0 1 2 -> 1; 1 1 1 3 3 -> 1 1 3
    counts5 = np.array([[2, 1, 1, 1], [0, 3, 0, 2]])
    np.testing.assert_allclose(_iqm_from_counts(values, counts5, 5), [1.0, 5.0 / 3.0])
    # one value: nothing cut, the value itself
    np.testing.assert_allclose(_iqm_from_counts(np.array([0.4]), np.array([[1], [1]]), 1), 0.4)


def test_iqm_ci_is_the_percentiles_of_the_hand_computed_resamples():
    values = np.array([0.0, 1.0, 2.0, 3.0])
    # 40 resamples: 10 each of IQM 0, 1.5, 1.5 (another draw), 3
    counts = np.array([[4, 0, 0, 0]] * 10 + [[1, 1, 1, 1]] * 10 + [[0, 2, 2, 0]] * 10
                      + [[1, 0, 0, 3]] * 10)  # fmt: skip
    iqms = np.repeat([0.0, 1.5, 1.5, 3.0], 10)
    x = np.array([0.0, 1.0, 2.0, 3.0])
    point, lo, hi = iqm_ci(x, reps=40, boot=(values, counts))
    assert point == 1.5
    assert (lo, hi) == (np.percentile(iqms, 2.5), np.percentile(iqms, 97.5))
    assert lo == 0.0 and hi == 3.0


def test_a_one_seed_group_has_the_degenerate_interval_of_its_score():
    """Decided: a group of one seed reports its score as the IQM and as both ends of the CI
    (every bootstrap resample of one value is that value), never NaN; the table's ``seeds``
    column says that the interval is no interval."""
    assert iqm_ci(np.array([0.35]), reps=500, seed=3) == (0.35, 0.35, 0.35)
    runs = pd.DataFrame(
        {
            "task": "t",
            "learner": "random",
            "condition": ["none"] * 4 + ["pts-lcs/paper"],
            "seed": [0, 1, 2, 3, 0],
            "success_rate": [0.0, 0.5, 1.0, 0.5, 0.25],
            "score": [0.0, 0.5, 1.0, 0.5, 0.25],
            "return": [0.0, 1.0, 2.0, 1.0, 0.5],
            "auc": [0.0, 0.5, 1.0, 0.5, 0.25],
            "steps_to_first_success": np.nan,
            "train_episodes": np.nan,
            "wall_time_s": 1.0,
            "score_random": np.nan,
            "score_teacher": np.nan,
        }
    )
    table = summarise(runs, reps=300).set_index("shaping")
    one = table.loc["pts-lcs/paper"]
    assert one.seeds == 1
    assert (one.iqm, one.iqm_low, one.iqm_high) == (0.25, 0.25, 0.25)
    four = table.loc["none"]
    assert four.seeds == 4 and four.iqm == pytest.approx(0.5)  # 0 .5 .5 1 -> .5 .5
    cols = ["iqm", "iqm_low", "iqm_high"]
    assert np.isfinite(table[cols].to_numpy(dtype=float)).all()
    assert (table.iqm_low <= table.iqm).all() and (table.iqm <= table.iqm_high).all()


# ---- the store's import (baselines/bench/store.py) --------------------------------------------
def _row(key: str, status: str) -> dict:
    return {"experiment": "e", "key": key, "status": status, "task": "t", "shaping": "none",
            "mode": "paper", "learner": "random", "seed": 0, "config": {"k": key},
            "metrics": {"success_rate": 1.0},
            "reason": "n/a" if status == "skipped" else None}  # fmt: skip


def test_import_rows_writes_done_and_skipped_once_and_never_failed(tmp_path):
    rows = [_row("d", "done"), _row("s", "skipped"), _row("f", "failed")]
    with Store(tmp_path / "a.sqlite") as store:
        assert store.import_rows(rows) == 2  # done and skipped; the failed cell runs again
        assert store.attempts("e") == {"d": ("done", 1), "s": ("skipped", 1)}
        assert store.import_rows(rows) == 0  # both held finished: nothing re-imported
        assert store.attempts("e") == {"d": ("done", 1), "s": ("skipped", 1)}
        assert store.import_rows([_row("s", "skipped")]) == 0
        assert store.import_rows(rows, keys={"f"}) == 0
        assert store.attempts("e")["s"] == ("skipped", 1)


# ---- Q-learning, Eq. (1) of the phase transfer sequence paper (baselines/qlearning.py) --------
def test_q_update_by_hand():
    # Q(s,a) <- (1 - alpha) Q(s,a) + alpha (r + lambda max Q(s^, .)), alpha 0.25, lambda 0.9
    q = np.array([[2.0, 0.0], [4.0, -1.0]])
    q_update(q, 0, 0, 1.0, 1, False, 0.25, 0.9)
    assert q[0, 0] == pytest.approx(0.75 * 2.0 + 0.25 * (1.0 + 0.9 * 4.0))  # 2.65
    q_update(q, 1, 1, 2.0, 0, True, 0.25, 0.9)  # terminal: no bootstrap
    assert q[1, 1] == pytest.approx(0.75 * -1.0 + 0.25 * 2.0)  # -0.25
    assert (q[0, 1], q[1, 0]) == (0.0, 4.0)  # the other entries untouched


class _Chain(gym.Env):
    """Two states: from 0, every action goes to 1 with reward 1; from 1, to the end with 2."""

    observation_space = gym.spaces.Discrete(2)
    action_space = gym.spaces.Discrete(2)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.s = 0
        return 0, {"state_index": 0}

    def step(self, action):
        if self.s == 0:
            self.s = 1
            return 1, 1.0, False, False, {"state_index": 1}
        return 1, 2.0, True, False, {"state_index": 1, "is_success": True}


def test_the_learner_applies_eq1_with_the_papers_constants():
    """The default learner is the paper's alpha = 0.25, lambda = 0.9 (Section III-A), written
    out here: two episodes of a two-state chain, whatever actions exploration picks."""
    learner = QLearning(2, 2, seed=0)
    env = _Chain()
    q = np.zeros((2, 2))
    for _ in range(2):
        before = learner.q.copy()
        learner.episode(env, seed=0)
        (a0,) = np.flatnonzero(learner.q[0] != before[0])  # the action exploration took
        (a1,) = np.flatnonzero(learner.q[1] != before[1])
        q[0, a0] = 0.75 * q[0, a0] + 0.25 * (1.0 + 0.9 * q[1].max())
        q[1, a1] = 0.75 * q[1, a1] + 0.25 * 2.0
        np.testing.assert_allclose(learner.q, q, rtol=0, atol=1e-12)


# ---- Q-learning: the run protocol and one episode ---------------------------------------------
class _Scripted(gym.Env):
    """Episodes of ``length`` steps; records every reset seed. ``success`` decides each
    episode's ``is_success`` (None: the key is absent); ``truncate_with_state`` ends the last step
    by truncation, with or without ``state_index``."""

    observation_space = gym.spaces.Discrete(3)
    action_space = gym.spaces.Discrete(2)

    def __init__(self, length=2, success=True, truncate=False, truncate_with_state=True):
        self.length, self.success = length, success
        self.truncate, self.truncate_with_state = truncate, truncate_with_state
        self.seeds: list = []

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.seeds.append(seed)
        self.t = 0
        return 0, {"state_index": 0}

    def step(self, action):
        self.t += 1
        last = self.t == self.length
        info = {"state_index": min(self.t, 2)}
        if last and self.success is not None:
            info["is_success"] = bool(self.success)
        if last and self.truncate and not self.truncate_with_state:
            del info["state_index"]
        end = last and not self.truncate
        return min(self.t, 2), float(self.t), end, last and self.truncate, info


def test_run_stops_after_exactly_n_consecutive_successes_and_reports_them():
    env = _Scripted(success=True)
    result = QLearning(3, 2, seed=4).run(env, n_consecutive=3, max_episodes=10)
    assert result.episodes == 3 and result.converged
    np.testing.assert_array_equal(result.returns, [3.0, 3.0, 3.0])  # rewards 1 + 2 per episode
    assert result.successes.dtype == bool and result.successes.tolist() == [True] * 3
    assert result.eval_successes.dtype == bool and result.eval_successes.shape == (0,)
    # the episodes' reset seeds: SeedSequence(seed), one per possible episode
    assert env.seeds == np.random.SeedSequence(4).generate_state(10)[:3].tolist()


def test_run_without_success_uses_its_whole_budget_and_returns_its_table():
    env = _Scripted(success=False)
    learner = QLearning(3, 2, seed=0)
    result = learner.run(env, n_consecutive=1, max_episodes=1)  # a budget of one episode
    assert result.episodes == 1 and not result.converged
    np.testing.assert_array_equal(result.q, learner.q)
    assert result.q is not learner.q
    with pytest.raises(ValueError, match="n_consecutive and max_episodes"):
        learner.run(env, n_consecutive=0, max_episodes=5)
    with pytest.raises(ValueError, match="n_consecutive and max_episodes"):
        learner.run(env, n_consecutive=2, max_episodes=0)


def test_greedy_convergence_counts_evaluation_episodes_with_their_own_seeds():
    env = _Scripted(success=True)
    result = QLearning(3, 2, seed=7).run(env, n_consecutive=2, max_episodes=6, convergence="greedy")
    assert result.episodes == 2
    assert result.eval_successes.dtype == bool and result.eval_successes.tolist() == [True] * 2
    learn = np.random.SeedSequence(7).generate_state(6)
    evaluate = np.random.SeedSequence([7, 1]).generate_state(6)
    assert env.seeds == [int(learn[0]), int(evaluate[0]), int(learn[1]), int(evaluate[1])]


def test_an_episode_resets_with_its_seed_and_sums_its_rewards():
    env = _Scripted(length=3, success=None)  # no is_success key: not a success
    total, ok = QLearning(3, 2, seed=0).episode(env, seed=11)
    assert env.seeds == [11]
    assert total == 1.0 + 2.0 + 3.0 and ok is False


def test_a_truncated_step_bootstraps_from_the_state_it_reports():
    """A truncation is no terminal: Eq. (1) bootstraps from max Q(s^) of the reported state;
    without ``state_index`` (truncated by a wrapper) s^ is the current state."""
    for with_state in (True, False):
        env = _Scripted(length=2, success=False, truncate=True, truncate_with_state=with_state)
        learner = QLearning(3, 2, seed=0, epsilon=0.0)
        learner.q[:] = [[0.0, 0.0], [0.0, 0.0], [8.0, 4.0]]
        learner.q[1] = [6.0, 6.0]
        learner.episode(env, seed=0)
        a0 = int(np.flatnonzero(learner.q[0])[0])
        # step 1: 0 -> 1, r 1: 0.25 * (1 + 0.9 * 6)
        assert learner.q[0, a0] == pytest.approx(0.25 * (1.0 + 0.9 * 6.0))
        # step 2 (truncated): 1 -> 2 (reported) or stays 1 (not reported), r 2
        boot = 8.0 if with_state else 6.0
        changed = np.flatnonzero(learner.q[1] != 6.0)
        assert learner.q[1, changed[0]] == pytest.approx(0.75 * 6.0 + 0.25 * (2.0 + 0.9 * boot))


def test_epsilon_greedy_draws_once_for_a_unique_best_and_breaks_ties_at_random():
    rng, twin = np.random.default_rng(3), np.random.default_rng(3)
    assert epsilon_greedy(np.array([0.0, 5.0, 1.0]), 0.0, rng) == 1
    twin.random()  # the exploration draw only: a unique best needs no tie-break draw
    assert rng.random() == twin.random()
    picks = {epsilon_greedy(np.array([2.0, 2.0, 1.0]), 0.0, rng) for _ in range(64)}
    assert picks == {0, 1}


# ---- PI² ---------------------------------------------------------------------------------------
def _pi2_by_hand(eps, costs, phi, psi, h, scale):
    """Theodorou et al. (2010), Table 1, written out with loops: S_k(i) the cost-to-go,
    P_k(i) = exp(-h (S - min)/(max - min)) normalised, M(i) = Σ g gᵀ / (gᵀ Σ g) with
    Σ = diag(scale²), δθ(i) = Σ_k P_k(i) M(i) ε_k, [δθ]_b = Σ_i (N - i) ψ_b(i) [δθ(i)]_b /
    Σ_i (N - i) ψ_b(i)."""
    k_n, d_n, b_n = eps.shape
    n = phi.shape[0]
    sigma = np.diag(scale**2)
    out = np.zeros((d_n, b_n))
    for d in range(d_n):
        step = np.zeros((n, b_n))
        for i in range(n):
            s = [sum(costs[k, i:]) for k in range(k_n)]
            lo, hi = min(s), max(s)
            p = np.array([math.exp(-h * (v - lo) / (hi - lo)) for v in s])
            p /= p.sum()
            g = phi[i]
            m = np.outer(sigma @ g, g) / (g @ sigma @ g)
            step[i] = sum(p[k] * (m @ eps[k, d]) for k in range(k_n))
        for b in range(b_n):
            w = [(n - i) * psi[i, b] for i in range(n)]
            out[d, b] = sum(w[i] * step[i, b] for i in range(n)) / sum(w)
    return out


def test_pi2_update_with_an_anisotropic_noise_scale_matches_the_paper_by_hand():
    rng = np.random.default_rng(0)
    eps = rng.normal(size=(4, 2, 3))
    costs = rng.uniform(0.0, 1.0, size=(4, 5))
    phi = rng.uniform(0.1, 1.0, size=(5, 3))
    psi = rng.uniform(0.1, 1.0, size=(5, 3))
    scale = np.array([1.0, 3.0, 0.5])
    got = pi2_update(eps, costs, phi, psi, h=10.0, noise_scale=scale)
    np.testing.assert_allclose(got, _pi2_by_hand(eps, costs, phi, psi, 10.0, scale), rtol=1e-10)
    iso = pi2_update(eps, costs, phi, psi, h=10.0)
    np.testing.assert_allclose(iso, _pi2_by_hand(eps, costs, phi, psi, 10.0, np.ones(3)))
    assert not np.allclose(got, iso)


def test_pibb_takes_episode_costs_of_shape_n_rollouts():
    eps = np.array([[[1.0, 0.0]], [[0.0, 2.0]]])  # two roll-outs, one dim, two params
    got = pi2_update(eps, np.array([0.0, 1.0]), variant="pibb", h=math.log(3.0))
    # P = exp(-h (S - 0) / 1) normalised: (1, 1/3) / (4/3) = (3/4, 1/4)
    np.testing.assert_allclose(got, [[0.75, 0.5]])


def test_pi2_arguments_are_checked_and_named():
    eps = np.zeros((2, 1, 3))
    with pytest.raises(ValueError, match=r"^h must be a finite number >= 0"):
        pi2_update(eps, np.zeros((2, 4)), np.ones((4, 3)), np.ones((4, 3)), h=-1.0)
    with pytest.raises(ValueError, match=r"^eps must be finite with shape"):
        pi2_update(np.zeros((2, 3)), np.zeros((2, 4)), np.ones((4, 3)), np.ones((4, 3)))
    with pytest.raises(ValueError, match=r"^h must be a finite number >= 0"):
        probability_weights(np.zeros(3), h=-2.0)
    for bad in (3.0, [1.0, math.nan]):
        with pytest.raises(ValueError, match=r"^S must be finite"):
            probability_weights(bad)
    np.testing.assert_array_equal(probability_weights([4.0]), [1.0])  # one roll-out


# ---- REPS --------------------------------------------------------------------------------------
def test_reps_dual_by_hand_on_unshifted_returns():
    r, eta, eps = np.array([1.0, 3.0]), 2.0, 0.5
    g, dg = reps_dual(eta, r, eps)
    # g = eta eps + eta log mean exp(r / eta)
    mean = (math.exp(0.5) + math.exp(1.5)) / 2
    assert g == pytest.approx(eta * eps + eta * math.log(mean), rel=1e-12)
    # dg/deta = eps + log mean exp(r/eta) - sum r exp(r/eta) / (eta sum exp(r/eta))
    num = 1.0 * math.exp(0.5) + 3.0 * math.exp(1.5)
    den = eta * (math.exp(0.5) + math.exp(1.5))
    assert dg == pytest.approx(eps + math.log(mean) - num / den, rel=1e-12)


def test_reps_weights_default_kl_bound_is_the_papers_half():
    r = np.array([0.0, 1.0, 2.0, 5.0])
    p, _ = reps_weights(r)
    kl = float(np.sum(p * np.log(len(p) * p)))  # KL(p || uniform)
    assert kl == pytest.approx(0.5, abs=1e-6)


# ---- store -------------------------------------------------------------------------------------
def test_import_rows_takes_only_the_keys_asked_and_reads_past_a_failed_row(tmp_path):
    rows = [_row("f", "failed"), _row("a", "done"), _row("b", "done")]
    with Store(tmp_path / "s.sqlite") as store:
        assert store.import_rows(rows, keys={"b"}) == 1
        assert store.statuses("e") == {"b": "done"}
        assert store.import_rows(rows) == 1  # "a"; the failed row first does not stop it
        assert store.statuses("e") == {"a": "done", "b": "done"}


# ---- scores ------------------------------------------------------------------------------------
def test_normalized_score_of_a_number_is_a_python_float_and_rejects_text():
    lo = normalized_score("lfd_gym/BoxLift-v0", 0.0)
    hi = normalized_score("lfd_gym/BoxLift-v0", 1.0)  # the demonstrator's progress, 1
    assert type(lo) is float and type(hi) is float and hi == 1.0
    # an affine map of the progress: the midpoint goes to the midpoint
    assert normalized_score("lfd_gym/BoxLift-v0", 0.5) == pytest.approx((lo + hi) / 2)
    with pytest.raises(ValueError):
        normalized_score("lfd_gym/BoxLift-v0", "half")


# ---- the report's power analysis (baselines/bench/power.py) -----------------------------------
def _mde_exact(r, n1, n2, reps=4000, seed=0, alpha=0.05, power=0.8):
    """The MDE of the docstring from the same draws, without bisection: D0 sorted, c the
    ``higher`` 1 - alpha quantile of |D0| (an order statistic), and the power as a function of
    delta is a step function whose steps sit at c - D0_j and -c - D0_j: the MDE is the first step
    at which the power (just right of it) reaches ``power``."""
    from scipy.stats import trim_mean

    rng = np.random.default_rng(seed)
    x = trim_mean(rng.choice(r, size=(reps, n1)), 0.25, axis=1)
    y = trim_mean(rng.choice(r, size=(reps, n2)), 0.25, axis=1)
    d0 = np.sort(x - y)
    a = np.sort(np.abs(d0))
    c = a[math.ceil((reps - 1) * (1 - alpha))]
    steps = np.unique(np.concatenate([c - d0, -c - d0]))
    for t in np.concatenate([[0.0], steps[steps >= 0]]):
        eta = 1e-9 * max(1.0, c)
        p = (np.sum(d0 + t + eta > c) + np.sum(d0 + t + eta < -c)) / reps
        if p >= power:
            return float(t)
    raise AssertionError("power never reached")


def test_mde_is_the_first_delta_with_the_stated_power():
    from baselines.bench.power import mde

    # continuous residuals: the MDE then moves with every draw, the quantile rule and the
    # power's inequality (a few discrete values would pin it to the same step)
    r = np.random.default_rng(1).normal(0.0, 1.0, 40)
    assert mde(r, 5) == pytest.approx(_mde_exact(r, 5, 5), abs=1e-9)
    assert mde(r, 5, 10) == pytest.approx(_mde_exact(r, 5, 10), abs=1e-9)
    assert mde(r, 5, 10) < mde(r, 5)  # more seeds on one side: a smaller detectable gap
    assert math.isnan(mde(np.array([]), 5)) and math.isnan(mde(np.ones(4), 5))


def test_mde_normal_by_hand():
    from baselines.bench.power import mde_normal

    z = 1.959963984540054 + 0.8416212335729143  # z_0.975 + z_0.8
    assert mde_normal(2.0, 4, 16) == pytest.approx(z * 2.0 * math.sqrt(1 / 4 + 1 / 16))
    assert mde_normal(2.0, 4) == pytest.approx(z * 2.0 * math.sqrt(2 / 4))


def test_a_run_stored_without_its_converged_flag_counts_as_converged():
    import pandas as pd

    from baselines.bench.power import converged

    g = pd.DataFrame({"converged": [True, False, None, np.nan]})
    got = converged(g)
    assert got.dtype == bool and got.tolist() == [True, False, True, True]


def test_episodes_to_convergence_censors_one_past_the_most_episodes():
    import pandas as pd

    from baselines.bench.report import episodes_to_convergence

    a = pd.DataFrame({"train_episodes": [3, 5], "converged": [True, False]})
    b = pd.DataFrame({"train_episodes": [4, 2], "converged": [True, True]})
    ea, eb = episodes_to_convergence(a, b)
    assert ea.tolist() == [3.0, 6.0] and eb.tolist() == [4.0, 2.0]  # 5 + 1 for the censored run


def test_mwu_of_a_constant_sample_against_another_is_no_tie():
    from baselines.bench.report import _mwu

    assert _mwu(np.zeros(5), np.ones(5)) < 0.01  # two constants, apart: clearly different
    assert _mwu(np.array([0.0, 1.0, 2.0, 3.0, 4.0]), np.zeros(5)) < 0.05
    assert _mwu(np.full(4, 0.5), np.full(3, 0.5)) == 1.0


# ---- the phase order of the phase-likelihood shaping (reward_shaping/wrappers.py) --------------
class _Paths:
    """A fitted model's stand-in: ``predict`` returns the path stored for each trace."""

    n_phases_ = 4

    def predict(self, trace):
        return np.asarray(trace)


def test_demonstrated_phase_order_by_hand():
    from reward_shaping.wrappers import demonstrated_phase_order

    # path 2 2 0 0 1 at t = 0, .25, .5, .75, 1 and path 2 0 1 at t = 0, .5, 1:
    # phase 2 at (0 + .25 + 0) / 3, phase 0 at (.5 + .75 + .5) / 3, phase 1 at 1; 3 never
    paths = [np.array([2, 2, 0, 0, 1]), np.array([2, 0, 1])]
    assert demonstrated_phase_order(_Paths(), paths) == (2, 0, 1, 3)
    # unvisited phases go last by index, after any visited one (a visited phase at t = 1)
    assert demonstrated_phase_order(_Paths(), [np.array([3, 1])]) == (3, 1, 0, 2)


# ---- LCS argument names (reward_shaping/lcs.py) ------------------------------------------------
def test_lcs_errors_name_the_argument():
    from reward_shaping.lcs import g_pts, lcs_length

    with pytest.raises(TypeError, match=r"^a must be a sequence"):
        lcs_length("ab", ["a"])
    with pytest.raises(TypeError, match=r"^b must be a sequence"):
        lcs_length(["a"], "ab")
    with pytest.raises(TypeError, match=r"^reference must be a sequence"):
        g_pts("ab", ["a"])


# ---- the store's stale-claim test (baselines/bench/store.py) ----------------------------------
def test_stale_uses_the_given_clock_and_only_probes_a_live_process():
    import signal
    import socket
    import subprocess
    import sys
    import time

    from baselines.bench.store import stale

    elsewhere = "another-host:1:t"
    assert not stale(elsewhere, heartbeat=100.0, stale_after=30.0, now=110.0)  # 10 s old
    assert stale(elsewhere, heartbeat=100.0, stale_after=30.0, now=130.0)  # 30 s old
    assert not stale(elsewhere, heartbeat=time.time(), stale_after=30.0)  # the wall clock
    # a live process of this host: probed with signal 0, which must not disturb it
    child = subprocess.Popen(
        [sys.executable, "-c", "import signal, time; signal.signal(signal.SIGHUP, "
         "signal.SIG_DFL); signal.signal(signal.SIGINT, signal.SIG_DFL); time.sleep(30)"]
    )  # fmt: skip
    try:
        time.sleep(0.3)
        owner = f"{socket.gethostname()}:{child.pid}:t"
        assert not stale(owner, heartbeat=100.0, stale_after=30.0, now=110.0)
        time.sleep(0.2)
        assert child.poll() is None  # still running
    finally:
        child.send_signal(signal.SIGTERM)
        child.wait()


# ---- WalkJoint's reward terms (lfd_gym/envs/walk_joint.py) -------------------------------------
def test_walk_joint_reward_terms_by_hand_from_mujoco_data():
    """The manual's terms with its default weights (forward 1.0, upright 0.1, ctrl 0.01),
    from the head body's position and quaternion in MuJoCo's data and the actions."""
    import lfd_gym  # noqa: F401 - registers the ids

    env = gym.make("lfd_gym/WalkJoint-v0")
    u = env.unwrapped
    head = u.model.body("head").id
    env.reset(seed=2)
    rng = np.random.default_rng(0)
    prev_a = u.home_action().astype(np.float64)
    for _ in range(3):
        x0 = float(u.data.xpos[head, 0])
        a = np.clip(prev_a + rng.uniform(-0.2, 0.2, prev_a.shape), -1, 1).astype(np.float32)
        _, reward, _, _, info = env.step(a)
        x1 = float(u.data.xpos[head, 0])
        w, qx, qy, qz = u.data.xquat[head]
        roll = math.atan2(2 * (w * qx + qy * qz), 1 - 2 * (qx * qx + qy * qy))
        pitch = math.asin(max(-1.0, min(1.0, 2 * (w * qy - qx * qz))))
        assert info["reward_forward"] == pytest.approx(1.0 * (x1 - x0) / 0.02, rel=1e-9)
        tilt = max(abs(roll), abs(pitch))
        assert info["reward_upright"] == pytest.approx(0.1 * (1 - tilt / math.radians(20.0)))
        change = float(np.sum((a.astype(np.float64) - prev_a) ** 2))
        assert info["reward_ctrl"] == pytest.approx(-0.01 * change, rel=1e-6)
        assert reward == pytest.approx(sum(v for k, v in info.items() if k.startswith("reward_")))
        # the state: the head's cell of the 4 x 3 x 2 grid over x [-0.1, 0.5], y [-0.25, 0.25],
        # z [0.5, 1.0] (Walk-v0's manual), as (ix * 3 + iy) * 2 + iz
        hx, hy, hz = u.data.xpos[head]
        raw = (((hx + 0.1) / 0.15, 4), ((hy + 0.25) / (0.5 / 3), 3), ((hz - 0.5) / 0.25, 2))
        cell = [min(max(math.floor(v), 0), n - 1) for v, n in raw]
        assert info["state_index"] == (cell[0] * 3 + cell[1]) * 2 + cell[2]
        prev_a = a.astype(np.float64)


def test_walk_joint_supported_ignores_the_action():
    import lfd_gym  # noqa: F401 - registers the ids

    obs = []
    for scale in (-1.0, 1.0):
        env = gym.make("lfd_gym/WalkJoint-v0", supported=True)
        env.reset(seed=3)
        a = np.full(env.action_space.shape, scale, dtype=np.float32)
        for _ in range(3):
            o, *_ = env.step(a)
        obs.append(o)
    np.testing.assert_array_equal(obs[0], obs[1])


def test_demonstrated_phase_order_divides_by_the_visit_count():
    from reward_shaping.wrappers import demonstrated_phase_order

    # t = 0, .25, .5, .75, 1: phase 1 at (0 + .25 + .5 + 1) / 4 = .4375, phase 0 at .75
    assert demonstrated_phase_order(_Paths(), [np.array([1, 1, 1, 0, 1])]) == (1, 0, 2, 3)


def test_label_coder_checks_its_reference_and_the_label_limit():
    from reward_shaping.lcs import LabelCoder

    with pytest.raises(TypeError, match=r"^reference must be a sequence"):
        LabelCoder("ab")
    # 0xF8FF - 0xE000 = 6399 private-use codes, one of them kept for unknown labels
    assert LabelCoder([str(i) for i in range(6399)]).lcs(["0", "6398"]) == 2
    with pytest.raises(ValueError, match="6399 distinct labels"):
        LabelCoder([str(i) for i in range(6400)])


def test_reps_weights_solve_the_dual_without_warnings():
    import warnings

    r = np.array([0.0, 1.0, 2.0, 5.0, 5.5])
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # e.g. scipy's OptimizeWarning on an unknown option
        p, eta = reps_weights(r, 0.3)
    assert float(np.sum(p * np.log(len(p) * p))) == pytest.approx(0.3, abs=2e-8)
    assert np.isfinite(eta) and eta > 0


def test_pts_events_follow_a_non_default_config():
    """phase_transfer_events is rsst_scores then change_points per channel, merged by time,
    with the config's noise floor, centring, threshold and separation (none of them default)."""
    from reward_shaping.pts import ChannelConfig, PTSConfig, phase_transfer_events
    from reward_shaping.rsst import change_points, rsst_scores

    rng = np.random.default_rng(5)
    t = np.arange(200)
    x = np.stack([np.where(t < 70, 0.0, 2.0) + np.where(t < 140, 0.0, -1.5),
                  np.where(t < 100, 1.0, 3.0) + 0.3 * np.sin(t / 3.0)], axis=1)  # fmt: skip
    x = x + rng.normal(0.0, 0.02, x.shape)
    config = PTSConfig(
        (ChannelConfig(8, 6, "a"), ChannelConfig(10, 4, "b")),
        threshold=0.3,
        min_separation=5,
        noise_floor=0.0,
        centre=False,
    )
    expected = []
    for c, (w, n, label) in enumerate(((8, 6, "a"), (10, 4, "b"))):
        s = rsst_scores(x[:, c], w, n, noise_floor=0.0, centre=False)
        expected += [(int(i), c, label) for i in change_points(s, threshold=0.3, min_separation=5)]
    want = [(i, label) for i, _, label in sorted(expected)]
    assert want and phase_transfer_events(x, config) == want
    default = phase_transfer_events(
        x, PTSConfig((ChannelConfig(8, 6, "a"), ChannelConfig(10, 4, "b")))
    )
    assert default != want  # the non-default settings matter here


def _trim_mean_25(sample: np.ndarray) -> float:
    """rliable's IQM by hand: sort, cut int(n / 4) values from each end, average the rest."""
    s = np.sort(sample)
    cut = len(s) // 4
    return float(s[cut : len(s) - cut].mean())


def test_iqm_and_poi_intervals_are_the_seeded_percentiles_of_the_resamples():
    from baselines.bench.report import _boot_counts, poi_ci

    rng = np.random.default_rng(2)  # many distinct values: every percentile its own value
    x, y = rng.uniform(0.0, 1.0, 40), rng.uniform(0.0, 1.0, 30)
    values, counts = _boot_counts(x, 300, np.random.default_rng(0))
    iqms = [_trim_mean_25(np.repeat(values, c)) for c in counts]
    point, lo, hi = iqm_ci(x, 300)  # the default seed is 0
    np.testing.assert_allclose((lo, hi), np.percentile(iqms, [2.5, 97.5]), rtol=1e-12)
    assert iqm_ci(x, 300) == iqm_ci(x, 300, seed=0)
    rng = np.random.default_rng(0)  # x's resamples first, then y's, from one generator
    (vx, a), (vy, b) = _boot_counts(x, 300, rng), _boot_counts(y, 300, rng)
    pois = []
    for ca, cb in zip(a, b, strict=True):
        xs, ys = np.repeat(vx, ca), np.repeat(vy, cb)
        pois.append(np.mean([(u > v) + 0.5 * (u == v) for u in xs for v in ys]))
    _, plo, phi = poi_ci(x, y, 300)
    np.testing.assert_allclose((plo, phi), np.percentile(pois, [2.5, 97.5]), rtol=1e-12)
    assert poi_ci(x, y, 300) == poi_ci(x, y, 300, seed=0)


def test_walk_reports_a_fall_inside_the_grid_as_fell():
    """Walk-v0 with the head spun about the vertical at 30 rad/s (MuJoCo state), well inside
    the grid: the step fails with ``"fell"`` (a yaw beyond 20 degrees) and reward -1."""
    import mujoco

    import lfd_gym  # noqa: F401 - registers the ids

    env = gym.make("lfd_gym/Walk-v0")
    u = env.unwrapped
    m, d = u.model, u.data
    env.reset(seed=0)
    d.qvel[m.jnt_dofadr[m.joint("root").id] + 5] = 30.0
    mujoco.mj_forward(m, d)
    _, reward, terminated, _, info = env.step(0)
    assert info["failure"] == "fell" and reward == -1.0 and terminated
