"""Shaping wrappers on a stub env with a scripted sensor trace (no physics)."""

from __future__ import annotations

import doctest
import importlib.util
import sys
import types
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

import reward_shaping
from reward_shaping import (
    SHAPINGS,
    EuclideanShaping,
    NoShaping,
    PTSLCSShaping,
    TimeWarpingShaping,
    euclidean_index,
    time_warping_index,
)


class StubSensorEnv(gym.Env):
    """Tiny env following the sensor-trace contract.

    ``script`` is the trace: ``script[0]`` (shape (1, C)) is returned by ``reset``, ``script[t]``
    (shape (k_t, C)) by step ``t``; without a script, a deterministic trace depending on the action
    is generated. The episode terminates after ``len(script) - 1`` steps (or ``n_steps``), with
    ``info["is_success"] = success``; ``truncate=True`` truncates there instead.
    """

    metadata = {"render_modes": []}  # noqa: RUF012

    def __init__(
        self,
        script: list[np.ndarray] | None = None,
        n_channels: int = 2,
        n_steps: int = 3,
        samples_per_step: int = 4,
        success: bool = True,
        truncate: bool = False,
        box_action: bool = False,
        pts_config: object = None,
    ) -> None:
        self.script = None if script is None else [np.asarray(s, dtype=np.float64) for s in script]
        self.n_channels = self.script[0].shape[1] if script is not None else n_channels
        self.n_steps = len(self.script) - 1 if script is not None else n_steps
        self.samples_per_step = samples_per_step
        self.success = success
        self.truncate = truncate
        self.sensor_names = tuple(f"s{i}" for i in range(self.n_channels))
        self.sensor_dt = 0.005
        if pts_config is not None:
            self.pts_config = pts_config
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (self.n_channels,), np.float64)
        if box_action:
            self.action_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
        else:
            self.action_space = gym.spaces.Discrete(3)
        self._t = 0
        self._last = np.zeros(self.n_channels)

    def _generated(self, action) -> np.ndarray:
        level = float(np.asarray(action, dtype=np.float64).sum())
        k = np.arange(self.samples_per_step)[:, None]
        ch = np.arange(self.n_channels)[None, :]
        return self._last + 0.1 * (k + 1) * (level - 1.0 + 0.5 * ch)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self._t = 0
        first = self.script[0] if self.script is not None else np.zeros((1, self.n_channels))
        self._last = first[-1].copy()
        return self._last.copy(), {"sensor_trace": first.copy(), "is_success": False}

    def step(self, action):
        self._t += 1
        samples = self.script[self._t] if self.script is not None else self._generated(action)
        if len(samples):
            self._last = samples[-1].copy()
        end = self._t >= self.n_steps
        info = {"sensor_trace": samples.copy(), "is_success": end and self.success}
        reward = 1.0 if end and self.success else 0.0
        return self._last.copy(), reward, end and not self.truncate, end and self.truncate, info


def run_episode(env: gym.Env, actions=None, seed: int = 0):
    """Reset and step to the end; return the reset g and per-step (reward, shaping, g)."""
    _, info = env.reset(seed=seed)
    g0 = info["subgoal"]
    steps = []
    t = 0
    while True:
        action = 1 if actions is None else actions[t]
        _, reward, terminated, truncated, info = env.step(action)
        steps.append((reward, info["shaping"], info["subgoal"]))
        t += 1
        if terminated or truncated:
            return g0, steps


# --- fake PTS: label str(i) each time channel i rises through 0.5, sorted by time -----------
def _crossings(trace: np.ndarray, previous: np.ndarray | None) -> list[tuple[int, int]]:
    above = trace > 0.5
    before = np.vstack(
        [np.zeros((1, trace.shape[1]), bool) if previous is None else previous, above[:-1]]
    )
    rows, cols = np.nonzero(above & ~before)
    return list(zip(rows.tolist(), cols.tolist(), strict=True))


class FakeIncrementalPTS:
    instances: list[FakeIncrementalPTS] = []  # noqa: RUF012

    def __init__(self, config, n_channels: int) -> None:
        self.config = config
        self.n_channels = n_channels
        FakeIncrementalPTS.instances.append(self)
        self.reset()

    def reset(self) -> None:
        self._events: list[tuple[int, int]] = []
        self._n = 0
        self._above: np.ndarray | None = None

    def extend(self, samples: np.ndarray) -> None:
        if len(samples) == 0:
            return
        self._events += [(self._n + t, i) for t, i in _crossings(samples, self._above)]
        self._above = samples[-1:] > 0.5
        self._n += len(samples)

    def sequence(self) -> list[str]:
        return [str(i) for _, i in sorted(self._events)]


class FakePTSConfig:
    def __init__(self, rows):
        self.rows = tuple(tuple(row) for row in rows)

    @classmethod
    def from_rows(cls, rows):
        return cls(rows)


def fake_phase_transfer_sequence(trace, config=None):
    return [str(i) for _, i in sorted((t, i) for t, i in _crossings(np.asarray(trace), None))]


@pytest.fixture
def fake_pts(monkeypatch):
    module = types.ModuleType("reward_shaping.pts")
    module.IncrementalPTS = FakeIncrementalPTS
    module.phase_transfer_sequence = fake_phase_transfer_sequence
    module.PTSConfig = FakePTSConfig
    monkeypatch.setitem(sys.modules, "reward_shaping.pts", module)
    FakeIncrementalPTS.instances.clear()
    return module


# Reference: channel 0 rises at t=1, channel 1 at t=2, channel 0 again at t=4 -> PTS [0, 1, 0].
PTS_REFERENCE = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [1, 1]], dtype=np.float64)
PTS_SCRIPT = [
    [[0.0, 0.0]],  # reset: no phase transition yet          -> O_c = []          g = 0
    [[1.0, 0.0]],  # channel 0 rises                         -> O_c = [0]         g = 1/3
    [[1.0, 1.0], [0.0, 1.0]],  # channel 1 rises             -> O_c = [0, 1]      g = 2/3
    [[1.0, 1.0]],  # channel 0 rises again                   -> O_c = [0, 1, 0]   g = 1
]

# Euclidean reference and script (c = 1): g0 = 1, g1 = 1/2, g2 = g3 = 1 / (1 + sqrt(5)).
EUC_REFERENCE = np.array([[0, 0], [1, 1], [2, 2], [3, 3]], dtype=np.float64)
EUC_SCRIPT = [
    [[0.0, 0.0]],  # identical                                  squares (0, 0)
    [[1.0, 0.0]],  # channel 1 off by 1                         squares (0, 1)
    [[2.0, 2.0], [3.0, 1.0]],  # channel 1 off by 2 more        squares (0, 5)
    [[3.0, 3.0]],  # past the reference's end: compared with its last sample [3, 3]
]
G_EUC = [1.0, 0.5, 1 / (1 + 5**0.5), 1 / (1 + 5**0.5)]


# --- hand-computed values --------------------------------------------------------------------
def test_paper_mode_subtracts_the_previous_f_not_the_previous_g():
    env = EuclideanShaping(StubSensorEnv(EUC_SCRIPT), EUC_REFERENCE, c=1.0, mode="paper")
    g0, steps = run_episode(env)
    g1, g2, g3 = G_EUC[1:]
    f1 = g1 - 0.0  # f(s_s) = 0
    f2 = g2 - f1
    f3 = g3 - f2  # = g3 - g2 + g1 = 1/2 although g3 == g2
    assert g0 == 1.0
    assert [s[2] for s in steps] == pytest.approx([g1, g2, g3])
    assert [s[1] for s in steps] == pytest.approx([f1, f2, f3])
    assert f3 == pytest.approx(0.5)
    # The last step is the successful goal: Eq. (2) gives 1 + f.
    assert [s[0] for s in steps] == pytest.approx([f1, f2, 1.0 + f3])


def test_paper_mode_withholds_the_subgoal_reward_on_failure():
    env = EuclideanShaping(StubSensorEnv(EUC_SCRIPT, success=False), EUC_REFERENCE, mode="paper")
    _, steps = run_episode(env)
    assert [s[1] for s in steps] == pytest.approx([0.5, G_EUC[2] - 0.5, 0.0])
    assert steps[-1][0] == 0.0  # the env's own reward only
    assert steps[-1][2] == pytest.approx(G_EUC[3])  # g is still reported


def test_paper_mode_truncation_is_not_failure():
    env = EuclideanShaping(
        StubSensorEnv(EUC_SCRIPT, success=False, truncate=True), EUC_REFERENCE, mode="paper"
    )
    _, steps = run_episode(env)
    assert steps[-1][1] == pytest.approx(0.5)


def test_potential_mode_hand_values_and_terminal_potential_zero():
    gamma = 0.9
    env = EuclideanShaping(StubSensorEnv(EUC_SCRIPT), EUC_REFERENCE, mode="potential", gamma=gamma)
    g0, steps = run_episode(env)
    g1, g2, _ = G_EUC[1:]
    expected = [gamma * g1 - g0, gamma * g2 - g1, 0.0 - g2]
    assert [s[1] for s in steps] == pytest.approx(expected)


def test_potential_mode_truncated_keeps_the_last_potential():
    gamma = 0.9
    env = EuclideanShaping(
        StubSensorEnv(EUC_SCRIPT, truncate=True), EUC_REFERENCE, mode="potential", gamma=gamma
    )
    _, steps = run_episode(env)
    assert steps[-1][1] == pytest.approx(gamma * G_EUC[3] - G_EUC[2])


@pytest.mark.parametrize("truncate", [False, True])
@pytest.mark.parametrize("seed", range(5))
def test_potential_mode_telescopes(seed, truncate):
    rng = np.random.default_rng(seed)
    n_steps = int(rng.integers(1, 9))
    script = [rng.normal(size=(1, 3))] + [
        rng.normal(size=(int(rng.integers(0, 6)), 3)) for _ in range(n_steps)
    ]
    reference = rng.normal(size=(int(rng.integers(1, 20)), 3))
    gamma = 0.95
    env = TimeWarpingShaping(
        StubSensorEnv(script, truncate=truncate), reference, c=0.3, mode="potential", gamma=gamma
    )
    g0, steps = run_episode(env)
    discounted = sum(gamma**t * shaping for t, (_, shaping, _) in enumerate(steps))
    end = gamma ** len(steps) * steps[-1][2] if truncate else 0.0
    assert discounted == pytest.approx(end - g0, abs=1e-12)


def test_scale_multiplies_the_term():
    plain = EuclideanShaping(StubSensorEnv(EUC_SCRIPT), EUC_REFERENCE, mode="potential")
    scaled = EuclideanShaping(StubSensorEnv(EUC_SCRIPT), EUC_REFERENCE, mode="potential", scale=-3)
    _, a = run_episode(plain)
    _, b = run_episode(scaled)
    assert [s[1] for s in b] == pytest.approx([-3 * s[1] for s in a])
    assert [s[2] for s in b] == pytest.approx([s[2] for s in a])  # g itself is not scaled


def test_time_warping_hand_values():
    reference = np.array([[0.0], [1.0], [2.0]])
    script = [[[0.0]], [[1.0], [2.0]], [[2.0], [2.0]]]
    env = TimeWarpingShaping(StubSensorEnv(script), reference, c=1.0, mode="paper")
    g0, steps = run_episode(env)
    assert g0 == pytest.approx(1 / (1 + 5**0.5))  # [0] against [0, 1, 2]: 0 + 1 + 4
    assert [s[2] for s in steps] == [1.0, 1.0]  # [0, 1, 2(, 2, 2)] warps onto [0, 1, 2]


def test_pts_lcs_hand_values(fake_pts):
    env = PTSLCSShaping(StubSensorEnv(PTS_SCRIPT), PTS_REFERENCE, mode="paper")
    assert env.reference_pts == ["0", "1", "0"]
    g0, steps = run_episode(env)
    assert g0 == 0.0
    assert [s[2] for s in steps] == pytest.approx([1 / 3, 2 / 3, 1.0])
    assert [s[1] for s in steps] == pytest.approx([1 / 3, 1 / 3, 2 / 3])


def test_pts_config_defaults_to_the_envs(fake_pts):
    env_config = FakePTSConfig([(8, 8, "0"), (6, 6, "1")])
    PTSLCSShaping(StubSensorEnv(PTS_SCRIPT, pts_config=env_config), PTS_REFERENCE)
    assert FakeIncrementalPTS.instances[-1].config is env_config
    assert FakeIncrementalPTS.instances[-1].n_channels == 2
    mine = FakePTSConfig([(4, 4, "0"), (4, 4, "1")])
    env = StubSensorEnv(PTS_SCRIPT, pts_config=env_config)
    assert PTSLCSShaping(env, PTS_REFERENCE, config=mine).config is mine
    assert FakeIncrementalPTS.instances[-1].config is mine
    PTSLCSShaping(StubSensorEnv(PTS_SCRIPT), PTS_REFERENCE)
    assert FakeIncrementalPTS.instances[-1].config is None
    # An env may keep Table I's rows (w, n, label) instead of a PTSConfig.
    env = StubSensorEnv(PTS_SCRIPT, pts_config=((8, 8, "0"), (6, 6, "1")))
    assert PTSLCSShaping(env, PTS_REFERENCE).config.rows == env_config.rows


def test_pts_lcs_rejects_an_empty_reference_sequence(fake_pts):
    with pytest.raises(ValueError, match="empty phase transfer sequence"):
        PTSLCSShaping(StubSensorEnv(PTS_SCRIPT), np.zeros((5, 2)))


def test_no_shaping_is_zero_in_both_modes():
    for mode in ("paper", "potential"):
        env = NoShaping(StubSensorEnv(), mode=mode)
        g0, steps = run_episode(env)
        assert g0 == 0.0
        assert all(s[1] == 0.0 and s[2] == 0.0 for s in steps)
        assert steps[-1][0] == 1.0


# --- consistency with the pure functions, state, buffer -------------------------------------
@pytest.mark.parametrize(
    "cls,index", [(EuclideanShaping, euclidean_index), (TimeWarpingShaping, time_warping_index)]
)
def test_incremental_g_equals_the_pure_function(cls, index):
    rng = np.random.default_rng(1)
    script = [rng.normal(size=(1, 3))] + [rng.normal(size=(k, 3)) for k in (3, 0, 7, 2, 30)]
    reference = rng.normal(size=(9, 3))
    env = cls(StubSensorEnv(script), reference, c=0.7)
    _, info = env.reset(seed=0)
    assert info["subgoal"] == pytest.approx(index(env.trace, reference, 0.7), rel=1e-12)
    for _ in range(len(script) - 1):
        _, _, _, _, info = env.step(0)
        assert info["subgoal"] == pytest.approx(index(env.trace, reference, 0.7), rel=1e-12)
    np.testing.assert_array_equal(env.trace, np.vstack(script))


def test_reset_clears_state(fake_pts):
    for env in (
        EuclideanShaping(StubSensorEnv(EUC_SCRIPT), EUC_REFERENCE, mode="paper"),
        TimeWarpingShaping(StubSensorEnv(EUC_SCRIPT), EUC_REFERENCE, mode="potential"),
        PTSLCSShaping(StubSensorEnv(PTS_SCRIPT), PTS_REFERENCE, mode="paper"),
    ):
        first = run_episode(env)
        env.reset()
        env.step(0)  # an unfinished episode must not leak into the next one either
        second = run_episode(env)
        assert second == first
        _, info = env.reset()
        assert env.trace.shape == (1, env.n_channels)
        assert info["subgoal"] == first[0]


def test_buffer_grows_and_keeps_its_storage():
    env = NoShaping(StubSensorEnv(n_steps=300, samples_per_step=3))
    run_episode(env)
    assert env.trace.shape == (1 + 900, 2)
    capacity = env._buffer.capacity
    assert 901 <= capacity <= 2 * 901
    run_episode(env)
    assert env._buffer.capacity == capacity
    with pytest.raises(ValueError):
        env.trace[0, 0] = 1.0  # read-only view


def test_info_passes_through_and_box_actions_work():
    env = EuclideanShaping(StubSensorEnv(box_action=True), np.zeros((4, 2)), c=0.5)
    _, info = env.reset(seed=0)
    assert info["sensor_trace"].shape == (1, 2) and "shaping" not in info
    _, _, _, _, info = env.step(np.array([0.3], dtype=np.float32))
    assert info["sensor_trace"].shape == (4, 2)
    assert {"shaping", "subgoal", "is_success"} <= info.keys()


# --- Gymnasium / SB3 compatibility ---------------------------------------------------------
def every_shaping(env_kwargs=None):
    env_kwargs = env_kwargs or {}
    reference = np.linspace(0, 1, 10)[:, None] * np.ones((1, 2))
    return [
        reward_shaping.make(name, StubSensorEnv(**env_kwargs), reference=reference)
        for name in SHAPINGS
    ]


@pytest.mark.parametrize("box_action", [False, True])
def test_check_env_passes(fake_pts, box_action):
    for env in every_shaping({"box_action": box_action, "n_steps": 50}):
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message=".*different from the unwrapped.*")
            gym_check_env(env)
        sb3_check_env(env, warn=False)


def test_dummy_vec_env(fake_pts):
    reference = np.linspace(0, 1, 10)[:, None] * np.ones((1, 2))
    fns = [
        lambda name=name: reward_shaping.make(name, StubSensorEnv(), reference=reference)
        for name in SHAPINGS
    ]
    venv = DummyVecEnv(fns)
    venv.reset()
    for t in range(1, 5):  # 3 steps per episode: crosses an automatic reset
        _, rewards, dones, infos = venv.step(np.ones(len(fns), dtype=np.int64))
        assert all("shaping" in info and 0.0 <= info["subgoal"] <= 1.0 for info in infos)
        assert list(dones) == [t == 3] * len(fns)
        assert rewards[0] == (1.0 if t == 3 else 0.0)  # "none" adds nothing to the env's reward
    assert "terminal_observation" not in infos[0]
    venv.close()


def _subproc_env():
    return reward_shaping.make(
        "time-warping", StubSensorEnv(), reference=np.ones((5, 2)), mode="potential"
    )


def test_subproc_vec_env():
    venv = SubprocVecEnv([_subproc_env, _subproc_env], start_method="fork")
    venv.reset()
    got = [venv.step(np.array([0, 2]))[3] for _ in range(3)]
    venv.close()
    local = _subproc_env()
    local.reset()
    _, _, _, _, info = local.step(0)
    assert got[0][0]["shaping"] == pytest.approx(info["shaping"])
    assert all("subgoal" in info for infos in got for info in infos)


class _Padded(gym.Wrapper):
    """Reports the stub's traces padded to ``rows`` rows, their length in
    ``info["sensor_trace_len"]``, as the lfd-gym envs do, but with NaN (the envs pad with 0.0):
    a wrapper that read a padding row would raise on it (sensor traces must be finite)."""

    def __init__(self, env: gym.Env, rows: int = 8) -> None:
        super().__init__(env)
        self.rows = rows

    def _pad(self, info):
        trace = info["sensor_trace"]
        padded = np.full((self.rows, trace.shape[1]), np.nan)
        padded[: len(trace)] = trace
        return {**info, "sensor_trace": padded, "sensor_trace_len": len(trace)}

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        return obs, self._pad(info)

    def step(self, action):
        *out, info = self.env.step(action)
        return (*out, self._pad(info))


@pytest.mark.parametrize("name", sorted(SHAPINGS))
def test_padded_traces_give_the_subgoals_of_the_valid_rows(fake_pts, name):
    reference = np.linspace(0, 1, 10)[:, None] * np.ones((1, 2))
    plain = reward_shaping.make(name, StubSensorEnv(n_steps=4), reference=reference)
    padded = reward_shaping.make(name, _Padded(StubSensorEnv(n_steps=4)), reference=reference)
    assert run_episode(padded, [0, 1, 2, 1]) == run_episode(plain, [0, 1, 2, 1])
    assert np.array_equal(padded.trace, plain.trace)  # the NaN rows were never appended
    _, info = padded.reset(seed=0)
    assert info["sensor_trace"].shape == (8, 2) and info["sensor_trace_len"] == 1  # passed on


def test_a_bad_sensor_trace_len_is_named():
    env = NoShaping(StubSensorEnv())
    env.env.reset = lambda **kw: (
        np.zeros(2),
        {"sensor_trace": np.zeros((3, 2)), "sensor_trace_len": 4},
    )
    with pytest.raises(
        ValueError, match=r"sensor_trace_len'\] from reset must be an int in \[0, 3\]"
    ):
        env.reset(seed=0)


# --- errors -------------------------------------------------------------------------------
def test_channel_mismatch_names_both():
    with pytest.raises(ValueError, match=r"reference has 3 channels.*sensor_names has 2"):
        EuclideanShaping(StubSensorEnv(), np.zeros((4, 3)))


def test_nan_reference_rejected():
    reference = np.zeros((4, 2))
    reference[2, 1] = np.nan
    with pytest.raises(ValueError, match="reference contains NaN"):
        reward_shaping.make("time-warping", StubSensorEnv(), reference=reference)


def test_nan_in_a_step_trace_rejected():
    script = [[[0.0, 0.0]], [[1.0, 0.0]], [[np.nan, 0.0]]]
    env = EuclideanShaping(StubSensorEnv(script), np.zeros((3, 2)))
    env.reset(seed=0)
    env.step(0)
    with pytest.raises(ValueError, match=r"from step \(episode samples 2 on\) contains NaN"):
        env.step(0)


@pytest.mark.parametrize("cls", [EuclideanShaping, TimeWarpingShaping])
@pytest.mark.parametrize("c", [0.0, -1.0, float("nan")])
def test_non_positive_c_rejected(cls, c):
    with pytest.raises(ValueError, match="c must be"):
        cls(StubSensorEnv(), np.zeros((3, 2)), c=c)


def test_unknown_kwargs_and_names():
    with pytest.raises(TypeError):
        reward_shaping.make("euclidean", StubSensorEnv(), reference=np.zeros((3, 2)), cc=1.0)
    with pytest.raises(TypeError):
        reward_shaping.make("none", StubSensorEnv(), c=1.0)
    names = "euclidean, none, phase-likelihood, pts-lcs, time-warping"
    with pytest.raises(ValueError, match=names):
        reward_shaping.make("lcs", StubSensorEnv())


def test_other_argument_errors():
    ref = np.zeros((3, 2))
    with pytest.raises(ValueError, match="mode must be one of"):
        EuclideanShaping(StubSensorEnv(), ref, mode="ng")
    with pytest.raises(ValueError, match="gamma must be"):
        EuclideanShaping(StubSensorEnv(), ref, gamma=1.5)
    with pytest.raises(ValueError, match="scale must be"):
        EuclideanShaping(StubSensorEnv(), ref, scale=float("inf"))
    with pytest.raises(ValueError, match="needs reference="):
        reward_shaping.make("euclidean", StubSensorEnv())
    with pytest.raises(TypeError, match="sensor_names"):
        NoShaping(gym.make("CartPole-v1"))


def test_wrong_trace_shape_rejected():
    env = NoShaping(StubSensorEnv([[[0.0, 0.0]], [[0.0, 0.0, 0.0]]]))
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"shape \(k, 2\)"):
        env.step(0)


# --- the real PTS and env, once they exist --------------------------------------------------
def test_pts_lcs_with_the_real_pts():
    pts = pytest.importorskip("reward_shaping.pts")
    rng = np.random.default_rng(0)
    t = np.linspace(0.0, 1.0, 241)[:, None]
    reference = np.hstack([np.sin(6 * t), np.tanh(8 * (t - 0.5))])
    script = [reference[:1]] + [
        reference[1 + 60 * i : 61 + 60 * i] + 0.01 * rng.normal(size=(60, 2)) for i in range(4)
    ]
    env = PTSLCSShaping(StubSensorEnv(script), reference)
    run_episode(env)
    offline = pts.phase_transfer_sequence(env.trace, env.config)
    assert env.subgoal == pytest.approx(reward_shaping.g_pts(env.reference_pts, offline))


def _docstring_examples():
    import reward_shaping.wrappers

    tests = doctest.DocTestFinder().find(reward_shaping.wrappers)
    return {t.name.rsplit(".", 1)[-1]: t for t in tests if t.examples}


@pytest.mark.skipif(importlib.util.find_spec("lfd_gym") is None, reason="lfd_gym not available")
@pytest.mark.parametrize("name", sorted(_docstring_examples()))
def test_wrapper_docstring_examples(name):
    test = _docstring_examples()[name]
    if "select_reference" in test.docstring or "PTSLCS" in name:
        pytest.importorskip("reward_shaping.pts")
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    runner.run(test)
    assert runner.summarize(verbose=False).failed == 0


@pytest.mark.slow
@pytest.mark.skipif(importlib.util.find_spec("lfd_gym") is None, reason="lfd_gym not available")
def test_check_env_on_sit_up():
    import lfd_gym  # noqa: F401
    from lfd_gym.demos import collect

    demos = list(collect("lfd_gym/SitUp-v0", 2, 0, supported=True))
    reference = demos[reward_shaping.select_reference(demos)]
    for name in SHAPINGS:
        env = reward_shaping.make(name, gym.make("lfd_gym/SitUp-v0"), reference=reference)
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message=".*different from the unwrapped.*")
            gym_check_env(env, skip_render_check=True)  # rendering needs a display
        sb3_check_env(env, warn=False)
        _, info = env.reset(seed=0)
        _, _, terminated, _, info = env.step(1)
        assert 0.0 <= info["subgoal"] <= 1.0 and not terminated
