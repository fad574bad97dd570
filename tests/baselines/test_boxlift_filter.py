"""The filter diagnostic of issue 22 (``baselines.experiments.boxlift_filter``): its floors, the
floored model, and the summary's counts."""

import numpy as np
import pandas as pd
import pytest

from baselines.box_model import CONTACT_COLUMNS
from baselines.experiments.boxlift_filter import CANDIDATES, floors, summary, with_floor
from reward_shaping.starhmm import STARHMM

A = np.array([np.eye(2), np.eye(2)])
B = np.zeros((2, 2, 1))
C = np.array([[0.01, 0.0], [0.0, 0.01]])
SIGMA = np.array([np.diag([1e-6, 1e-6])] * 2)
TERM = np.array([[0.0, 0.0, -20.0], [0.0, 0.0, -20.0]])
INIT = np.zeros((2, 3))


def _model() -> STARHMM:
    return STARHMM.from_params(A, B, C, SIGMA, TERM, INIT, seed=0)


def test_floors_touch_their_columns_only():
    f = floors()
    assert list(f) == ["fitted", "positions", "flags", "both"]
    # and the paper's estimate beside them, with the model's termination in either form
    assert CANDIDATES == (*f, "transitions", "transitions, paper termination")
    assert not f["fitted"].any()
    assert set(np.flatnonzero(f["flags"])) == set(CONTACT_COLUMNS)
    assert not set(np.flatnonzero(f["positions"])) & set(CONTACT_COLUMNS)
    np.testing.assert_array_equal(f["both"], f["positions"] + f["flags"])


def test_a_floor_widens_the_emissions_and_leaves_the_model_alone():
    model = _model()
    s = np.cumsum(np.full((12, 2), [0.01, 0.0]), axis=0)  # phase 0's drift exactly
    s[6:, 1] += 0.03  # one step 30 fitted sigmas off both phases' dynamics (3 floored ones)
    a = np.zeros((11, 1))
    floored = with_floor(model, np.full(2, 1e-4))
    np.testing.assert_allclose(floored.Sigma_, SIGMA + np.diag([1e-4, 1e-4]))
    np.testing.assert_array_equal(model.Sigma_, SIGMA)  # a copy, the fitted one unchanged
    assert floored.log_likelihood(s, a) > model.log_likelihood(s, a)
    # phase 0's drift is +x: both read it as phase 0
    assert model.filter(s, a)[-1].argmax() == floored.filter(s, a)[-1].argmax() == 0


@pytest.mark.parametrize("var", [np.full(3, 1e-4), np.array([1e-4, -1.0]), np.array([np.nan, 0])])
def test_a_bad_floor_is_refused(var):
    with pytest.raises(ValueError, match="var must be finite"):
        with_floor(_model(), var)


def test_the_summary_counts_the_right_estimates_and_the_confusions():
    rows = [("fitted", 5, 5), ("fitted", 5, 2), ("fitted", 3, 2), ("fitted", 3, 2),
            ("both", 4, 4)]  # fmt: skip
    df = pd.DataFrame(rows, columns=["candidate", "env_phase", "filter_phase"])
    text = summary(df)
    assert "| fitted | 1 | 4 | 3->2: 2, 5->2: 1 |" in text
    assert "| both | 1 | 1 | none |" in text


def test_the_papers_estimate_sees_a_first_contact_once_the_retry_has_run():
    """A 1->2 cut short (40 % of its steps: the hand stops before the box) leaves the env and
    the paper's estimate (Section IV-C, ``STARHMM.track``) in phase 1; the retry from where it
    stopped (boxlift_sequencing's ``attempts`` = 2) makes contact and the estimate, carried on
    from the first run's, reads 2 with the env. The imitation library (REPS runs change with
    every relearning; the committed sequencing trials retry where a learned 1->2 ends with the
    fingers but not the palm on the box)."""
    import gymnasium as gym

    from baselines.experiments.boxlift_fig4 import base_library
    from baselines.experiments.boxlift_sequencing import ENV_ID, _start

    lib = base_library()
    label = {m: k for k, m in lib.names.items()}
    for seed in (401, 402):
        env = gym.make(ENV_ID, task="lift")
        obs, _ = env.reset(seed=seed, options=_start(seed % 2 == 0, np.random.default_rng(seed)))
        belief, read, env_phase = np.eye(lib.model.n_phases_)[lib.names[1]], [], []
        for frac in (0.4, 1.0):
            acts = lib.plan((1, 2), *lib.state_of(obs))
            traj = [obs]
            for a in acts[: int(len(acts) * frac)]:
                obs, _, term, trunc, info = env.step(a.astype(np.float32))
                traj.append(obs)
                assert not (term or trunc)
            belief = lib.model.track(lib.features.state(np.array(traj[1:])), belief)[-1]
            read.append(label[int(belief.argmax())])
            env_phase.append(int(info["phase"]))
        env.close()
        assert env_phase == [1, 2] and read == [1, 2], seed


@pytest.mark.slow
def test_the_box_model_predicts_that_a_single_palm_pushes_the_box_and_cannot_pull_it():
    """``boxlift_push`` on the committed demonstrations (the first hand only touches the box and
    waits): move-left (both palms 10 cm left) from the first state of phase 2 (the right palm
    on the box's -y face) and of phase 5 (the left palm on its +y face). With the zero prior the
    waiting palm barely moves (its actions never vary there), so the box does not move; with
    the action effects pooled over the phases (the box model's prior) the palm moves most of
    the 100 mm, and only with the contact constraints
    does it push the box from phase 2 while the box stays from phase 5 (no pulling)."""
    from baselines.box_model import MODEL_DYNAMICS_PRIOR
    from baselines.experiments.boxlift_push import rows

    assert MODEL_DYNAMICS_PRIOR == "pooled-actions"
    got = {(r["prior"], r["constraints"], r["demonstration"]): r
           for prior in ("zero", "pooled-actions") for r in rows(0.0, prior)}  # fmt: skip
    for r in got.values():
        assert abs(r["box_slide_mm"]) < 1.0 and r["phase_accuracy"] > 0.95
    for c in (False, True):
        assert abs(got[("zero", c, "right-first")]["model_palm_left_mm"]) < 20.0
        assert abs(got[("zero", c, "right-first")]["model_box_left_mm"]) < 1.0
    for kind in ("right-first", "left-first"):
        assert got[("pooled-actions", False, kind)]["model_palm_left_mm"] > 80.0
        assert abs(got[("pooled-actions", False, kind)]["model_box_left_mm"]) < 1.0
    pushed = got[("pooled-actions", True, "right-first")]
    assert pushed["model_box_left_mm"] > 0.8 * pushed["model_palm_left_mm"]
    assert abs(got[("pooled-actions", True, "left-first")]["model_box_left_mm"]) < 1.0
