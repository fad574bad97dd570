"""Shaping wrappers on a scripted stub env (closes mutation-testing survivors).

The stub env and the expected values are written here: the base wrapper's reset, [0, 1] check
and failure rule, and the phase-likelihood sub-goal's stride bookkeeping and clamp against a
probability-space forward filter of a ``STARHMM.from_params`` model with literal parameters.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from scipy.special import expit, softmax

from reward_shaping import PhaseLikelihoodShaping
from reward_shaping.starhmm import STARHMM
from reward_shaping.wrappers import SubgoalShaping


class ScriptEnv(gym.Env):
    """One sensor channel; ``reset`` returns ``script[0]``, step ``n`` returns ``script[n]``
    (reward 0.5), terminated at the last block, with ``info`` extras from ``extras``."""

    metadata: dict[str, Any] = {"render_modes": []}  # noqa: RUF012

    def __init__(self, script: list[np.ndarray], extras: dict[str, Any] | None = None) -> None:
        self.script = [np.asarray(b, np.float64).reshape(-1, 1) for b in script]
        self.extras = extras or {}
        self.sensor_names = ("x",)
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (1,), np.float64)
        self.action_space = gym.spaces.Discrete(2)
        self.options: Any = "not reset"
        self._n = 0

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        self.options = options
        self._n = 0
        return self.script[0][-1], {"sensor_trace": self.script[0].copy()}

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        self._n += 1
        block = self.script[self._n]
        done = self._n == len(self.script) - 1
        return block[-1], 0.5, done, False, {"sensor_trace": block.copy(), **self.extras}


class TraceLength(SubgoalShaping):
    """``g = min(1, len(trace) / 10) * factor`` (``factor > 1`` breaks the [0, 1] contract)."""

    def __init__(self, env: gym.Env, factor: float = 1.0) -> None:
        super().__init__(env, np.zeros((1, 1)))
        self.factor = factor

    def _subgoal(self, trace: np.ndarray) -> float:
        return min(1.0, len(trace) / 10.0) * self.factor


# --- SubgoalShaping ----------------------------------------------------------------------------
def test_reset_passes_options_and_sets_subgoal() -> None:
    """``reset(options=...)`` reaches the wrapped env; ``subgoal`` is the reset's g (2 samples
    -> 0.2), as in ``info``."""
    env = TraceLength(ScriptEnv([np.zeros(2), np.zeros(3)]))
    _, info = env.reset(seed=0, options={"start": 1})
    assert env.env.options == {"start": 1}
    assert info["subgoal"] == pytest.approx(0.2)
    assert env.subgoal == pytest.approx(0.2)


def test_a_subgoal_above_one_is_rejected() -> None:
    """g = 1.5 (above the [0, 1] range) raises ValueError naming the wrapper that produced it;
    g = 0.9 is accepted."""
    with pytest.raises(
        ValueError, match=r"^TraceLength produced sub-goal value 1.5, not in \[0, 1\]"
    ):
        TraceLength(ScriptEnv([np.zeros(10), np.zeros(1)]), factor=1.5).reset(seed=0)
    _, info = TraceLength(ScriptEnv([np.zeros(10), np.zeros(1)]), factor=0.9).reset(seed=0)
    assert info["subgoal"] == pytest.approx(0.9)


def test_paper_mode_gives_no_shaping_on_a_termination_without_is_success() -> None:
    """Paper mode (Eq. (2)): a terminated step whose info lacks ``is_success`` is a failure: no
    sub-goal reward (0.5 base reward alone) although g = 0.4; with ``is_success=True`` the term
    ``f_1 = g_1 - f(s_s) = 0.4 - 0`` is paid (Eq. (3)'s base case)."""
    env = TraceLength(ScriptEnv([np.zeros(1), np.zeros(3)]))
    env.reset(seed=0)
    _, reward, terminated, _, info = env.step(0)
    assert terminated and info["subgoal"] == pytest.approx(0.4)
    assert info["shaping"] == 0.0 and reward == 0.5
    env = TraceLength(ScriptEnv([np.zeros(1), np.zeros(3)], {"is_success": True}))
    env.reset(seed=0)
    _, reward, _, _, info = env.step(0)
    assert info["shaping"] == pytest.approx(0.4) and reward == pytest.approx(0.9)


# --- PhaseLikelihoodShaping --------------------------------------------------------------------
A = np.array([[[1.0]], [[0.9]]])
C = np.array([[0.1], [-0.05]])
SIGMA = np.array([[[0.04]], [[0.09]]])
TERM = np.array([[1.2, -0.3], [-0.8, 0.4]])  # columns: state, bias
INIT = np.array([[2.5, 0.2], [-1.5, -0.1]])


def two_phase_model() -> STARHMM:
    return STARHMM.from_params(A, np.zeros((2, 1, 0)), C, SIGMA, TERM, INIT)


def filtered_phase_1(x: np.ndarray) -> np.ndarray:
    """``p(rho_t = 1 | x_0..x_{t+1})`` after each sample of ``x`` (the progress value with
    phase order (0, 1)), by a probability-space forward filter of ``two_phase_model``."""
    pred = filt = softmax(INIT @ [x[0], 1.0])
    out = [filt[1]]
    for r in range(1, len(x)):
        mu = A[:, 0, 0] * x[r - 1] + C[:, 0]
        var = SIGMA[:, 0, 0]
        em = np.exp(-0.5 * (x[r] - mu) ** 2 / var) / np.sqrt(2 * np.pi * var)
        alpha = em * pred
        filt = alpha / alpha.sum()
        sig = expit(TERM @ [x[r], 1.0])
        pred = filt @ (np.diag(1.0 - sig) + sig[:, None] * softmax(INIT @ [x[r], 1.0])[None])
        out.append(filt[1])
    return np.array(out)


def test_phase_progress_follows_every_third_sample_across_steps() -> None:
    """``stride=3`` filters samples 0, 3, 6, 9 of the episode (counted from the reset sample)
    across steps of 4, 4, 2 and 1 samples; g after each decision is the filter's p(phase 1) at
    the latest of them (a step without one keeps g); the reset's g is the initiation's."""
    x = np.array([0.0, 0.3, -0.2, 0.15, 0.4, 0.1, 0.35, -0.1, 0.2, 0.05, 0.5, 0.3])
    script = [x[:1], x[1:5], x[5:9], x[9:11], x[11:12]]
    env = PhaseLikelihoodShaping(ScriptEnv(script), two_phase_model(), phase_order=(0, 1), stride=3)
    expected = filtered_phase_1(x[::3])  # samples 0, 3, 6, 9
    _, info = env.reset(seed=0)
    g = [info["subgoal"]]
    for _ in range(4):
        g.append(env.step(0)[4]["subgoal"])
    np.testing.assert_allclose(g, [*expected, expected[-1]], rtol=1e-12)
    assert 0.0 < min(g) and max(g) < 1.0
    assert len({round(v, 9) for v in g[:4]}) == 4  # each decision's sample moves g


def test_phase_progress_is_clamped_to_one_after_rounding() -> None:
    """Three phases (values 0, 0.5, 1) with initiation biases 64 - 100, 64 + log(1e-15) and 64:
    the reset's filtered distribution is (~0, 1e-15, 1.0) in floating point, so the convex
    combination rounds to 1 + 4e-16; g is clamped to exactly 1.0, which the [0, 1] check
    accepts."""
    k = 3
    init = np.array([[0.0, 64.0 - 100.0], [0.0, 64.0 + np.log(1e-15)], [0.0, 64.0]])
    model = STARHMM.from_params(
        np.ones((k, 1, 1)),
        np.zeros((k, 1, 0)),
        np.zeros((k, 1)),
        np.full((k, 1, 1), 0.01),
        np.zeros((k, 2)),
        init,
    )
    env = PhaseLikelihoodShaping(
        ScriptEnv([np.zeros(1), np.zeros(1)]), model, phase_order=(0, 1, 2)
    )
    _, info = env.reset(seed=0)
    assert info["subgoal"] == 1.0
    assert env.subgoal == 1.0
