"""STARHMM: recovery from data of a known model, the Gaussian-HMM special case, EM, bad input."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment
from scipy.special import expit, softmax

import reward_shaping.starhmm
from reward_shaping.starhmm import STARHMM, GroupPCA, contact_affinity, similarity_score

# --- a known 3-phase model: move along x, then along y, then settle towards (2, 2) ------------
# Features are the states themselves (x, y). Initiation logits (rows: phase; columns: x, y, bias)
# favour phase 0 left of x = 1, phase 1 right of it below y = 1, phase 2 above y = 1; phase 0
# terminates past x = 1.05, phase 1 past y = 1.1, phase 2 (nearly) never.
A_TRUE = np.array([np.eye(2), np.eye(2), 0.95 * np.eye(2)])
B_TRUE = np.array([[[0.5], [0.0]], [[0.0], [0.5]], [[0.3], [0.3]]])
C_TRUE = np.array([[0.05, 0.0], [0.0, 0.05], [0.1, 0.1]])
SIGMA_TRUE = np.array([np.diag([0.004, 0.003]) ** 2 * f for f in (1.0, 1.5, 1.0)])
INITIATION = np.array([[-30.0, 0.0, 30.0], [30.0, -50.0, 20.0], [0.0, 50.0, -50.0]])
TERMINATION = np.array([[40.0, 0.0, -42.0], [0.0, 40.0, -44.0], [0.0, 0.0, -12.0]])


def true_model() -> STARHMM:
    return STARHMM.from_params(A_TRUE, B_TRUE, C_TRUE, SIGMA_TRUE, TERMINATION, INITIATION, seed=0)


def sampled(n_traj: int = 4, n_steps: int = 70, seed: int = 1):
    """Trajectories drawn from the known model: (states, actions, phases) lists."""
    model = true_model()
    rng = np.random.default_rng(seed)
    states, actions, phases = [], [], []
    for _ in range(n_traj):
        a = rng.normal(0.0, 0.02, size=(n_steps, 1))
        s0 = np.array([0.0, 0.0]) + rng.normal(0.0, 0.02, 2)
        s, p = model.sample(s0, a, rng=rng)
        states.append(s)
        actions.append(a)
        phases.append(p)
    return states, actions, phases


def matched_accuracy(true: np.ndarray, found: np.ndarray) -> tuple[float, np.ndarray]:
    """Frame accuracy after the best one-to-one matching of labels (Hungarian)."""
    k = max(true.max(), found.max()) + 1
    counts = np.zeros((k, k))
    np.add.at(counts, (true, found), 1)
    rows, cols = linear_sum_assignment(-counts)
    mapping = np.empty(k, dtype=np.int64)
    mapping[cols] = rows
    return counts[rows, cols].sum() / len(true), mapping


@pytest.fixture(scope="module")
def data():
    return sampled()


@pytest.fixture(scope="module")
def fitted(data):
    states, actions, _ = data
    return STARHMM(3, seed=0).fit(states, actions)


def test_the_sampled_data_visit_all_phases_in_order(data):
    _, _, phases = data
    for p in phases:
        assert set(p.tolist()) == {0, 1, 2}
        assert (np.diff(p) >= 0).all()  # 0 -> 1 -> 2, as the initiation/termination dictate


def test_em_recovers_the_phases_and_the_dynamics(data, fitted):
    states, actions, phases = data
    found = np.concatenate(fitted.predict(states, actions))
    true = np.concatenate(phases)
    accuracy, mapping = matched_accuracy(true, found)
    assert accuracy >= 0.95
    order = np.argsort(mapping)  # fitted phase index for each true phase
    np.testing.assert_allclose(fitted.c_[order], C_TRUE, atol=0.012)
    np.testing.assert_allclose(fitted.B_[order], B_TRUE, atol=0.04)
    # A along a direction the data barely span (y in phase 0) is weakly identified: its entries
    # within 0.05, and the one-step means on the data within 0.3 noise sd of the true ones
    np.testing.assert_allclose(fitted.A_[order], A_TRUE, atol=0.05)
    s = np.vstack([x[:-1] for x in states])
    a = np.vstack(actions)
    for i, j in enumerate(order):
        rows = true == i
        mean_fit = s[rows] @ fitted.A_[j].T + a[rows] @ fitted.B_[j].T + fitted.c_[j]
        mean_true = s[rows] @ A_TRUE[i].T + a[rows] @ B_TRUE[i].T + C_TRUE[i]
        z = (mean_fit - mean_true) / np.sqrt(np.diag(SIGMA_TRUE[i]))
        assert np.sqrt((z**2).mean()) < 0.3
    sd_fit = np.sqrt(np.diagonal(fitted.Sigma_[order], axis1=1, axis2=2))
    sd_true = np.sqrt(np.diagonal(SIGMA_TRUE, axis1=1, axis2=2))
    np.testing.assert_allclose(sd_fit, sd_true, rtol=0.25)


def test_posteriors_filter_and_held_out_data(data, fitted):
    states, actions, phases = data
    post = fitted.predict_proba(states[0], actions[0])
    assert post.shape == (len(states[0]) - 1, 3)
    np.testing.assert_allclose(post.sum(axis=1), 1.0)
    filt = fitted.filter(states[0], actions[0])
    # the filter's last row is the smoother's last row; every row uses only the past
    np.testing.assert_allclose(filt[-1], post[-1], atol=1e-9)
    t = 30
    prefix = fitted.predict_proba(states[0][: t + 2], actions[0][: t + 1])
    np.testing.assert_allclose(filt[t], prefix[-1], atol=1e-9)
    # held-out trajectories from the same model: the phases are found there too
    s2, a2, p2 = sampled(n_traj=2, seed=7)
    acc, _ = matched_accuracy(np.concatenate(p2), np.concatenate(fitted.predict(s2, a2)))
    assert acc >= 0.95
    assert fitted.log_likelihood(s2, a2) > true_model().log_likelihood(s2, a2) - 10.0


def test_likelihood_history_never_decreases(fitted):
    h = np.asarray(fitted.history_)
    assert len(h) >= 3
    assert (np.diff(h) >= -1e-9 * np.abs(h[1:])).all()
    assert fitted.converged_


def test_forward_likelihood_equals_hmmlearn_for_a_gaussian_hmm_on_increments():
    from hmmlearn import hmm  # the test extra's reference implementation

    rng = np.random.default_rng(3)
    k, d, T = 3, 2, 120
    c = rng.normal(0.0, 0.5, size=(k, d))
    L = rng.normal(0.0, 0.3, size=(k, d, d))
    Sigma = L @ L.transpose(0, 2, 1) + 0.1 * np.eye(d)
    term_bias = rng.normal(-1.5, 0.5, size=k)
    init_bias = rng.normal(0.0, 1.0, size=k)
    termination = np.column_stack([np.zeros(k), term_bias])  # constant feature: weight unused
    initiation = np.column_stack([np.zeros(k), init_bias])
    model = STARHMM.from_params(
        np.repeat(np.eye(d)[None], k, axis=0), np.zeros((k, d, 0)), c, Sigma,
        termination, initiation, seed=0,
    )  # fmt: skip
    states = np.cumsum(rng.normal(0.0, 1.0, size=(T, d)), axis=0)
    features = np.ones((T, 1))
    ours = model.log_likelihood(states, features=features)

    pi = softmax(init_bias)
    sig = expit(term_bias)
    ref = hmm.GaussianHMM(n_components=k, covariance_type="full", init_params="", params="")
    ref.startprob_ = pi
    ref.transmat_ = (1.0 - sig)[:, None] * np.eye(k) + sig[:, None] * pi[None, :]
    ref.means_ = c
    ref.covars_ = Sigma
    theirs = ref.score(np.diff(states, axis=0))
    assert ours == pytest.approx(theirs, abs=1e-6)
    # and the posteriors agree
    np.testing.assert_allclose(
        model.predict_proba(states, features=features),
        ref.predict_proba(np.diff(states, axis=0)),
        atol=1e-8,
    )


def test_number_of_phases_by_the_similarity_criterion():
    states, actions, _ = sampled(n_traj=3, seed=2)
    model = STARHMM(seed=0, phase_range=(2, 6)).fit(states, actions)
    assert model.n_phases_ == 3
    assert max(model.criterion_scores_, key=model.criterion_scores_.get) == 3


def test_clustering_on_chosen_feature_columns():
    states, actions, phases = sampled(n_traj=3, seed=2)
    rng = np.random.default_rng(0)
    # a third feature of pure noise would blur the clustering; cluster_dims leaves it out
    features = [np.hstack([s, rng.normal(0.0, 1.0, (len(s), 1))]) for s in states]
    model = STARHMM(3, seed=0, cluster_dims=[0, 1]).fit(states, actions, features)
    acc, _ = matched_accuracy(
        np.concatenate(phases), np.concatenate(model.predict(states, actions, features))
    )
    assert acc >= 0.95


def test_contact_affinity_is_the_product_of_per_pair_set_kernels():
    # two groups (hand: 3 parts, table: 1); rows: no contact, one finger, two fingers,
    # one finger + table
    c = np.array([[0, 0, 0, 0], [1, 0, 0, 0], [1, 1, 0, 0], [1, 0, 0, 1]], dtype=float)
    aff = contact_affinity(c, [(0, 1, 2), (3,)])
    np.testing.assert_allclose(np.diag(aff), 1.0)
    np.testing.assert_allclose(aff, aff.T)
    assert aff[0, 1] == 0.0  # only one touches
    assert aff[1, 2] == pytest.approx(1 / np.sqrt(2))  # <c, c'> / (|c| |c'|)
    assert aff[1, 3] == 0.0  # the table differs: the product is 0
    assert aff[2, 3] == 0.0


def test_contact_groups_choose_the_contact_states_as_phases(tmp_path):
    # samples in three contact states (a different finger, then the table as well): the
    # contact kernel gives 0 between states, so the criterion finds exactly three
    states, actions, phases = sampled(n_traj=3, seed=2)
    contact = {0: [1, 0, 0], 1: [0, 1, 0], 2: [0, 1, 1]}
    # one row per state: the state after transition t is in phases[t]; the first as the second
    features = [np.array([contact[int(p)] for p in np.r_[ph[0], ph]], dtype=float) for ph in phases]
    model = STARHMM(seed=0, phase_range=(2, 6), contact_groups=[(0, 1), (2,)])
    model.fit(states, actions, features)
    assert model.n_phases_ == 3
    assert max(model.criterion_scores_, key=model.criterion_scores_.get) == 3
    loaded = STARHMM.load(model.save(tmp_path / "contact"))
    assert loaded.contact_groups == ((0, 1), (2,))
    with pytest.raises(ValueError, match="contact_groups"):
        STARHMM(seed=0, contact_groups=[()])
    with pytest.raises(ValueError, match="contact_groups"):
        STARHMM(2, seed=0, contact_groups=[(0, 7)]).fit(states, actions, features)


def test_similarity_score_prefers_the_true_clusters():
    rng = np.random.default_rng(0)
    x = np.concatenate([rng.normal(m, 0.1, 30) for m in (0.0, 1.0, 2.0)])
    aff = np.exp(-((x[:, None] - x[None, :]) ** 2) / 0.1)
    truth = np.repeat([0, 1, 2], 30)
    merged = np.repeat([0, 0, 1], 30)
    split = np.concatenate([truth[:75], np.full(15, 3)])
    assert similarity_score(aff, truth) > similarity_score(aff, merged)
    assert similarity_score(aff, truth) > similarity_score(aff, split)
    assert similarity_score(aff, np.zeros(90, dtype=int)) == -np.inf


def test_transition_prob_and_sample(fitted):
    p = fitted.transition_prob(np.array([0.2, 0.0]), 0)
    assert p.shape == (3,) and p.sum() == pytest.approx(1.0)
    batch = fitted.transition_prob(np.array([[0.2, 0.0], [1.5, 0.2]]), np.array([0, 0]))
    np.testing.assert_allclose(batch.sum(axis=1), 1.0)
    # leaving phase 0 is likelier past x = 1 than before it
    stay = batch[:, fitted.predict(*[x[:1] for x in sampled(1, seed=0)[:2]])[0][0]]
    assert stay[1] < stay[0]
    actions = np.zeros((60, 1))
    s_map, ph_map = fitted.sample(np.zeros(2), actions, map=True)
    s_map2, _ = fitted.sample(np.zeros(2), actions, map=True)
    np.testing.assert_array_equal(s_map, s_map2)  # deterministic
    assert len(set(ph_map.tolist())) == 1  # the phase is kept fixed
    s1, ph1 = fitted.sample(np.zeros(2), actions, rng=np.random.default_rng(5))
    s2, _ = fitted.sample(np.zeros(2), actions, rng=np.random.default_rng(5))
    np.testing.assert_array_equal(s1, s2)
    assert s1.shape == (61, 2) and ph1.shape == (60,)
    assert len(set(ph1.tolist())) == 3  # the stochastic model goes through the phases


def test_track_follows_the_entry_and_exit_conditions_alone():
    """Section IV-C's estimate: phase 0 until x passes ~1.05, then phase 1 until y passes ~1.1,
    then phase 2, on a path whose motion no phase's dynamics fit (the filter would weigh it)."""
    model = true_model()
    path = np.vstack([np.c_[np.linspace(0, 1.5, 10), np.zeros(10)],
                      np.c_[np.full(10, 1.5), np.linspace(0, 1.5, 10)]])  # fmt: skip
    est = model.track(path, np.array([1.0, 0.0, 0.0]))
    assert est.shape == (20, 3)
    np.testing.assert_allclose(est.sum(axis=1), 1.0)
    assert est[:6].argmax(axis=1).tolist() == [0] * 6  # x <= 1.0
    assert est[9].argmax() == 1 and est[-1].argmax() == 2
    # one step is sum_i p_i p(rho' | s, rho = i), the transition distribution of each phase
    start = np.array([0.2, 0.5, 0.3])
    step = start @ model.transition_prob(np.repeat(path[12:13], 3, axis=0), np.arange(3))
    np.testing.assert_allclose(model.track(path[12:13], start)[0], step)
    # the dynamics do not enter: a model with other dynamics gives the same estimate
    other = STARHMM.from_params(A_TRUE, -B_TRUE, 3 * C_TRUE, 9 * SIGMA_TRUE, TERMINATION,
                                INITIATION, seed=0)  # fmt: skip
    np.testing.assert_allclose(other.track(path, start), model.track(path, start))


@pytest.mark.parametrize("start", [np.ones(3), np.array([1.0, 0.0]), np.array([1.5, -0.5, 0])])
def test_track_refuses_a_start_that_is_not_a_distribution(start):
    with pytest.raises(ValueError, match="start must be a distribution over the 3 phases"):
        true_model().track(np.zeros((4, 2)), start)


def test_termination_features_keep_the_others_out_of_the_termination(tmp_path, data):
    states, actions, phases = data
    model = STARHMM(3, seed=0, termination_features=[0]).fit(states, actions)
    # the termination weighs x only (and its bias); the initiation still weighs both
    assert (model.termination_[:, 1] == 0.0).all() and (model.termination_[:, 0] != 0).any()
    assert (model.initiation_[:, 1] != 0).any()
    accuracy, _ = matched_accuracy(np.concatenate(phases),
                                   np.concatenate(model.predict(states, actions)))  # fmt: skip
    assert accuracy >= 0.9  # phase 1 ends on y: the initiation still carries it
    loaded = STARHMM.load(model.save(tmp_path / "m"))
    assert loaded.termination_features == (0,)
    with pytest.raises(ValueError, match="termination_features must name at least one"):
        STARHMM(3, seed=0, termination_features=[])
    with pytest.raises(ValueError, match="must index the 2 feature columns"):
        STARHMM(3, seed=0, termination_features=[5]).fit(states, actions)


def test_save_and_load_round_trip(tmp_path, data, fitted):
    states, actions, _ = data
    path = fitted.save(tmp_path / "model")
    loaded = STARHMM.load(path)
    assert loaded.log_likelihood(states, actions) == pytest.approx(
        fitted.log_likelihood(states, actions), rel=1e-12
    )
    np.testing.assert_array_equal(
        np.concatenate(loaded.predict(states, actions)),
        np.concatenate(fitted.predict(states, actions)),
    )
    assert loaded.history_ == fitted.history_
    with pytest.raises(ValueError, match="path"):
        STARHMM.load(tmp_path / "missing.npz")


def test_online_filter_in_blocks_equals_one_pass(fitted, data):
    states, actions, _ = data
    s, a = states[1], np.vstack([actions[1], np.zeros((1, 1))])
    whole = fitted.online().update(s, a)[0]
    filt = fitted.online()
    parts = [filt.update(s[i:j], a[i:j])[0] for i, j in ((0, 1), (1, 5), (5, 5), (5, len(s)))]
    np.testing.assert_allclose(np.vstack(parts), whole, atol=1e-12)
    np.testing.assert_allclose(whole.sum(axis=1), 1.0)


def test_em_that_stops_early_warns():
    states, actions, _ = sampled(n_traj=2, seed=4)
    with pytest.warns(Warning, match="did not converge"):
        STARHMM(3, seed=0, max_iter=2).fit(states, actions)


def test_the_pooled_prior_keeps_an_action_effect_a_phase_never_excites():
    """``dynamics_prior="pooled"`` / ``"pooled-actions"``: in one phase the action moves y by
    0.5 a, in the other the action is always 0 (a hand that rests there) and x drifts. The zero
    prior leaves
    that phase's action coefficient at 0; both pooled priors keep the effect the action has where
    it varies, and EM still never decreases the penalised likelihood."""
    rng = np.random.default_rng(0)
    states, actions = [], []
    for _ in range(4):
        for x0, gain in ((-5.0, 0.5), (5.0, 0.0)):
            a = rng.normal(0.0, 1.0, (60, 1)) if gain else np.zeros((60, 1))
            s = np.zeros((61, 2))
            s[0, 0] = x0
            for t in range(60):
                s[t + 1] = s[t] + [0.0 if gain else 0.02, gain * a[t, 0]] + rng.normal(0.0, 0.01, 2)
            states.append(s)
            actions.append(a)
    coef = {}
    for prior in ("zero", "pooled", "pooled-actions"):
        m = STARHMM(2, seed=0, dynamics_prior=prior, reg_dynamics=1.0).fit(states, actions)
        moving, resting = (int(np.bincount(m.predict(states[i], actions[i])).argmax())
                           for i in (0, 1))  # fmt: skip
        assert moving != resting
        coef[prior] = (m.W_[moving, 1, 2], m.W_[resting, 1, 2])  # y' on the action
        h = np.asarray(m.history_)
        assert (np.diff(h) >= -1e-9 * np.abs(h[1:])).all()
    assert coef["zero"][0] == pytest.approx(0.5, abs=0.01)
    assert abs(coef["zero"][1]) < 0.01
    for prior in ("pooled", "pooled-actions"):
        assert coef[prior][0] == pytest.approx(0.5, abs=0.01)
        assert coef[prior][1] == pytest.approx(0.5, abs=0.03)


def test_bad_input_names_the_argument(data):
    states, actions, _ = data
    with pytest.raises(ValueError, match=r"states\[1\] has 3 dims"):
        STARHMM(2, seed=0).fit([states[0], np.zeros((10, 3))])
    with pytest.raises(ValueError, match=r"actions\[0\] has shape"):
        STARHMM(2, seed=0).fit(states[:1], [np.zeros((5, 1))])
    with pytest.raises(ValueError, match="fewer than n_phases=5"):
        STARHMM(5, seed=0).fit(np.zeros((4, 2)))
    bad = states[0].copy()
    bad[3, 1] = np.nan
    with pytest.raises(ValueError, match=r"states\[0\] contains NaN"):
        STARHMM(2, seed=0).fit(bad)
    with pytest.raises(ValueError, match=r"features\[0\] has shape"):
        STARHMM(2, seed=0).fit(states[0], features=np.zeros((3, 1)))
    with pytest.raises(ValueError, match="n_phases"):
        STARHMM(0, seed=0)
    with pytest.raises(ValueError, match="reg_dynamics"):
        STARHMM(2, seed=0, reg_dynamics=0.0)
    with pytest.raises(ValueError, match="dynamics_prior must be 'zero', 'pooled' or"):
        STARHMM(2, seed=0, dynamics_prior="flat")
    with pytest.raises(ValueError, match="cluster_dims"):
        STARHMM(2, seed=0, cluster_dims=[5]).fit(states[0])
    with pytest.raises(RuntimeError, match="not fitted"):
        STARHMM(2, seed=0).predict(states[0])


def test_group_pca_reduces_each_group_separately():
    rng = np.random.default_rng(0)
    latent = rng.normal(size=(200, 2))
    X = np.hstack(
        [latent[:, :1] @ rng.normal(size=(1, 5)), latent[:, 1:] @ rng.normal(size=(1, 4))]
    )
    X += 1e-3 * rng.normal(size=X.shape)
    pca = GroupPCA({"q": (range(5), 1), "tau": (range(5, 9), 1)}).fit([X[:100], X[100:]])
    Z = pca.transform(X)
    assert Z.shape == (200, 2)
    for j in range(2):  # each component recovers its own latent (up to sign and scale)
        assert abs(np.corrcoef(Z[:, j], latent[:, j])[0, 1]) > 0.999
    with pytest.raises(ValueError, match="groups"):
        GroupPCA({"q": ([0, 1], 3)})


@pytest.mark.parametrize("criterion", ["bic"])
def test_bic_option_runs(criterion):
    states, actions, _ = sampled(n_traj=2, seed=6)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model = STARHMM(seed=0, phase_range=(2, 4), criterion=criterion).fit(states, actions)
    assert model.n_phases_ in (3, 4) and set(model.criterion_scores_) == {2, 3, 4}


def test_docstring_examples():
    import doctest

    failures, tried = doctest.testmod(reward_shaping.starhmm, optionflags=doctest.ELLIPSIS)
    assert tried >= 5 and failures == 0
