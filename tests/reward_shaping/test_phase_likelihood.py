"""PhaseLikelihoodShaping: progress and goal-phase values on scripted traces, modes, errors."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from stable_baselines3.common.vec_env import SubprocVecEnv

import reward_shaping
from reward_shaping import PhaseLikelihoodShaping
from reward_shaping.starhmm import STARHMM
from reward_shaping.wrappers import demonstrated_phase_order
from tests.reward_shaping.test_wrappers import StubSensorEnv, run_episode

_PER_STEP = 20  # samples per step
_SLOPES = {"a": (0.05, 0.0), "b": (0.0, 0.05), "c": (-0.03, -0.03)}  # per sample


def scripted(phases: str, seed: int) -> list[np.ndarray]:
    """Reset sample, then one step of 20 samples per letter: a raises channel 0, b channel 1,
    c lowers both (three regimes of a 2-channel trace)."""
    rng = np.random.default_rng(seed)
    last = np.zeros(2)
    script = [last[None].copy()]
    for p in phases:
        steps = np.tile(_SLOPES[p], (_PER_STEP, 1)) + rng.normal(0.0, 0.003, (_PER_STEP, 2))
        block = last + np.cumsum(steps, axis=0)
        last = block[-1]
        script.append(block)
    return script


DEMO = "aaabbbccc"


@pytest.fixture(scope="module")
def reference():
    return [np.vstack(scripted(DEMO, seed)) for seed in (0, 1)]


def test_progress_rises_along_the_demonstrated_phases(reference):
    env = PhaseLikelihoodShaping(StubSensorEnv(scripted(DEMO, 5)), reference, n_phases=3)
    g0, steps = run_episode(env)
    g = [g0] + [s[2] for s in steps]
    assert g0 < 0.05
    assert 0.35 < g[5] < 0.65  # in the middle phase
    assert g[-1] > 0.95
    assert all(b >= a - 0.02 for a, b in itertools.pairwise(g))
    # the demonstrated order is a, b, c whatever the model's phase indices are
    model = env.model
    firsts = [int(model.predict(reference[0])[i]) for i in (10, 90, 160)]
    assert env.phase_order == tuple(firsts)


def test_progress_separates_a_stalled_trial(reference):
    env = PhaseLikelihoodShaping(StubSensorEnv(scripted("aaaaaaaaa", 6)), reference, n_phases=3)
    _, steps = run_episode(env)
    assert max(s[2] for s in steps) < 0.2


def test_goal_phase_value_is_the_discounted_transition_likelihood(reference):
    model = STARHMM(3, seed=0).fit(reference)
    start, goal, other = demonstrated_phase_order(model, reference)  # a -> b, c is "other"
    script = scripted("aaabbb", 7)
    env = PhaseLikelihoodShaping(
        StubSensorEnv(script), model, goal_phase=goal, start_phase=start, mode="potential"
    )
    _, steps = run_episode(env)
    # by hand: the filter's next-phase distribution after every sample
    pred = model.online().update(np.vstack(script))[0]
    ends = np.cumsum([len(s) for s in script]) - 1
    survival = np.cumprod(1.0 - pred[:, other])
    want = pred[ends, goal] * survival[ends]
    assert [s[2] for s in steps] == pytest.approx(want[1:].tolist(), abs=1e-12)
    assert want[1] < 0.05  # early in a
    assert want[3] > 0.2 and want[4] > 0.9  # at the exit conditions of a, then in b
    # a detour through the other phase is penalised for the rest of the episode
    detour = PhaseLikelihoodShaping(
        StubSensorEnv(scripted("aaacccbbb", 7)), model, goal_phase=goal, start_phase=start
    )
    _, steps_detour = run_episode(detour)
    assert steps_detour[-1][2] < 0.5 * steps[-1][2]


@pytest.mark.parametrize("mode", ["paper", "potential"])
def test_modes_and_stride(reference, mode):
    gamma = 0.9
    env = PhaseLikelihoodShaping(
        StubSensorEnv(scripted(DEMO, 8)), reference, n_phases=3, mode=mode, gamma=gamma, stride=4
    )
    g0, steps = run_episode(env)
    g = [g0] + [s[2] for s in steps]
    if mode == "potential":  # gamma g' - g, 0 at the terminal step
        want = [gamma * b - a for a, b in itertools.pairwise(g)]
        want[-1] = -g[-2]
    else:  # f = g - f_prev
        want, f = [], 0.0
        for b in g[1:]:
            f = b - f
            want.append(f)
    assert [s[1] for s in steps] == pytest.approx(want)
    # stride 4: the model follows samples 0, 4, 8, ... of the episode
    script = scripted(DEMO, 8)
    filt = env.model.online().update(np.vstack(script)[::4])[1]
    assert g[-1] == pytest.approx(float(filt[-1] @ env.progress_values), abs=1e-12)


def test_fits_are_cached_and_reset_clears_the_filter(reference):
    a = PhaseLikelihoodShaping(StubSensorEnv(scripted(DEMO, 9)), reference, n_phases=3)
    b = PhaseLikelihoodShaping(StubSensorEnv(scripted(DEMO, 9)), reference, n_phases=3)
    assert a.model is b.model
    first = run_episode(a)
    a.reset()
    a.step(0)
    assert run_episode(a) == first == run_episode(b)


def _subproc_env():
    return reward_shaping.make(
        "phase-likelihood",
        StubSensorEnv(scripted(DEMO, 3)),
        reference=[np.vstack(scripted(DEMO, s)) for s in (0, 1)],
        n_phases=3,
        mode="potential",
    )


def test_subproc_vec_env():
    venv = SubprocVecEnv([_subproc_env, _subproc_env], start_method="fork")
    venv.reset()
    got = [venv.step(np.array([0, 2]))[3] for _ in range(4)]
    venv.close()
    local = _subproc_env()
    local.reset()
    want = [local.step(0)[4] for _ in range(4)]
    for g, w in zip(got, want, strict=True):
        assert g[0]["shaping"] == pytest.approx(w["shaping"])
        assert g[1]["subgoal"] == pytest.approx(w["subgoal"])


def test_errors_name_the_argument(reference):
    env = StubSensorEnv(scripted(DEMO, 0))
    with pytest.raises(ValueError, match="needs reference="):
        PhaseLikelihoodShaping(env, None)
    with pytest.raises(ValueError, match="reference has 3 channels"):
        PhaseLikelihoodShaping(env, np.zeros((20, 3)))
    with pytest.raises(ValueError, match="stride"):
        PhaseLikelihoodShaping(env, reference, stride=0)
    model = STARHMM(3, seed=0).fit(reference)
    with pytest.raises(ValueError, match="phase_order="):
        PhaseLikelihoodShaping(env, model)
    with pytest.raises(ValueError, match="goal_phase"):
        PhaseLikelihoodShaping(env, model, goal_phase=3)
    with pytest.raises(ValueError, match="phase_order must be a permutation"):
        PhaseLikelihoodShaping(env, model, phase_order=(0, 0, 1))
    wrong = STARHMM(2, seed=0).fit(np.cumsum(np.random.default_rng(0).normal(size=(40, 3)), 0))
    with pytest.raises(ValueError, match="states of 3 dims"):
        PhaseLikelihoodShaping(env, wrong, goal_phase=1)
    with pytest.raises(ValueError, match="not fitted"):
        PhaseLikelihoodShaping(env, STARHMM(2, seed=0), goal_phase=1)
