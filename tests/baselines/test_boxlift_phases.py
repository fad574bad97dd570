"""Phase recovery on the box lift (issue 11): STARHMM on the paper's two demonstrations."""

from __future__ import annotations

import numpy as np
import pytest

from baselines.box_model import STATE_COLUMNS, BoxFeatures, fit_box_model, match_phases
from baselines.experiments.boxlift_phases import demonstrations, recover


@pytest.fixture(scope="module")
def two_demos():
    demos = demonstrations(1, hold_time=3.0)
    return demos["right-first"] + demos["left-first"]


def test_five_phases_recovered_from_two_demonstrations(two_demos):
    r = recover(two_demos, 5, "similarity")
    assert r["n_phases"] == 5
    # every true phase 1-5 gets its own model phase, and >= 90 % of the frames match
    assert sorted(r["mapping"].values()) == [1, 2, 3, 4, 5]
    assert r["accuracy"] >= 0.90
    # both start in phase 1 and end lifted (4); the single-hand phase is the demonstrated one
    for pred, hand, other in zip(r["predicted"], (2, 5), (5, 2), strict=True):
        assert pred[0] == 1 and pred[-1] == 4
        assert (pred == hand).sum() > 5 * (pred == other).sum()


def test_the_contact_kernel_criterion_chooses_the_papers_five_phases(two_demos):
    # issue 11: kappa chosen by the paper's intra/inter-cluster criterion on its contact
    # distribution kernel, from the two demonstrations alone
    r = recover(two_demos, None, "similarity", kernel="contact")
    assert r["n_phases"] == 5
    assert max(r["criterion_scores"], key=r["criterion_scores"].get) == 5
    assert sorted(r["mapping"].values()) == [1, 2, 3, 4, 5]
    assert r["accuracy"] >= 0.90
    # the RBF reading of the same criterion merges phases (the committed table says so)
    rbf = recover(two_demos, None, "similarity", kernel="rbf")
    assert rbf["n_phases"] < 5 and rbf["accuracy"] < r["accuracy"]


def test_state_layout(two_demos):
    obs = two_demos[0].observations
    feats = BoxFeatures().fit([d.observations for d in two_demos])
    s = feats.state(obs)
    assert s.shape == (len(obs), len(STATE_COLUMNS)) == (len(obs), 45)
    np.testing.assert_array_equal(s[:, 13:26], obs[:, 97:110])  # contacts
    np.testing.assert_array_equal(s[:, 7:13], obs[:, 13:19])  # palms
    assert BoxFeatures.features(s).shape == (len(obs), 32)


def test_match_phases_and_bad_input():
    mapping, acc = match_phases(np.array([0, 0, 1, 1, 2]), np.array([3, 3, 1, 1, 1]))
    assert mapping == {0: 3, 1: 1} and acc == pytest.approx(0.8)
    with pytest.raises(ValueError, match="predicted and truth"):
        match_phases(np.zeros(3), np.zeros(4))
    with pytest.raises(ValueError, match="observations"):
        fit_box_model([np.zeros((5, 120))], [np.zeros((4, 10))])
    with pytest.raises(ValueError, match="actions"):
        fit_box_model([np.zeros((5, 121))], [np.zeros((5, 10))])
    with pytest.raises(ValueError, match="kernel"):
        fit_box_model([np.zeros((5, 121))], [np.zeros((4, 10))], kernel="cosine")
    with pytest.raises(ValueError, match="termination must be 'all' or 'paper'"):
        fit_box_model([np.zeros((5, 121))], [np.zeros((4, 10))], termination="contacts")
    with pytest.raises(RuntimeError, match="not fitted"):
        BoxFeatures().state(np.zeros((3, 121)))
