"""Equal infos compare equal under Gymnasium's own helper, ``data_equivalence``.

Gymnasium's environment tests (``tests/envs/test_envs.py`` of Gymnasium: ``test_pickle_env`` and
``test_env_determinism_rollout``) compare what two envs return with
``gymnasium.utils.env_checker.data_equivalence``, which compares arrays with ``==``. A sensor trace
padded with NaN made two identical infos compare unequal (``NaN != NaN``); the envs now pad with
``TRACE_PAD`` (0.0). Checked here with ``data_equivalence`` itself (``exact=True``) for every
registered id, the supported condition of the humanoid ids, every shaping wrapper of
``reward_shaping`` and the wrappers of ``lfd_gym.wrappers``:

* a pickled and a deep-copied twin, copied fresh (before any reset) or mid-episode, return what
  the original returns on ``reset`` and ``step`` (observation, reward, flags, info), also across an
  episode end; and Gymnasium's own pickle test (an unseeded reset of a fresh copy, one step);
* two envs made alike, reset with one seed and driven by action spaces seeded alike, return equal
  results step by step (Gymnasium's determinism roll-out, written for these envs);
* an info padded with NaN is not equal to its exact copy, one padded with zeros is (the reason).

Episodes are cut to a few steps (``max_episode_steps``) so that every roll-out crosses a reset.
"""

from __future__ import annotations

import copy
import pickle
import warnings
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env, data_equivalence

import lfd_gym
import reward_shaping
from lfd_gym.envs.sampling import pad_trace
from lfd_gym.wrappers import TRACE_PAD, PadSensorTrace, SensorTrace, valid_trace
from tests.envs.test_copy import run_together

SEED = 3
EPISODE_STEPS = 3  # max_episode_steps of every env here: each roll-out crosses a reset
N_STEPS = 7  # steps compared
N_BEFORE = 1  # steps before a mid-episode copy

COPIES: dict[str, Callable[[gym.Env], gym.Env]] = {
    "pickle": lambda env: pickle.loads(pickle.dumps(env)),
    "deepcopy": copy.deepcopy,
}

#: The humanoid ids, whose ``supported=True`` puts a teacher (and its state) into the physics.
HUMANOID_IDS = tuple(i for i in lfd_gym.ENV_IDS if i.split("/")[1].startswith(("SitUp", "Walk")))


def _make(env_id: str, **kwargs: Any) -> gym.Env:
    limit = min(EPISODE_STEPS, gym.spec(env_id).max_episode_steps)
    return gym.make(env_id, max_episode_steps=limit, **kwargs)


#: (id, make): every registered id, then the supported condition of the humanoid ids.
ENV_CASES = [
    pytest.param(lambda env_id=env_id: _make(env_id), id=env_id.split("/")[1])
    for env_id in lfd_gym.REGISTERED_IDS
] + [
    pytest.param(
        lambda env_id=env_id: _make(env_id, supported=True),
        id=env_id.split("/")[1] + "-supported",
    )
    for env_id in HUMANOID_IDS
]

#: Every shaping of ``reward_shaping.SHAPINGS`` (both modes of the phase likelihood).
SHAPING_CASES = [
    ("none", {}),
    ("pts-lcs", {}),
    ("euclidean", {"c": 0.1, "mode": "potential"}),
    ("time-warping", {"c": 0.1}),
    ("phase-likelihood", {"n_phases": 3}),
    ("phase-likelihood", {"n_phases": 3, "goal_phase": 2, "mode": "potential"}),
]

#: The wrappers of ``lfd_gym.wrappers`` that pad traces themselves.
WRAPPER_CASES = [
    pytest.param(lambda: SensorTrace(gym.make("Hopper-v5", max_episode_steps=4)), id="SensorTrace"),
    pytest.param(
        lambda: PadSensorTrace(_make("lfd_gym/WalkJoint-v0"), max_samples=10),
        id="PadSensorTrace-repadded",
    ),
]


@pytest.fixture(scope="module")
def demos() -> Any:
    """Supported SitUpJoint-v0 demonstrations: the shapings' references (cheap steps)."""
    from lfd_gym.demos import collect

    return collect("lfd_gym/SitUpJoint-v0", 2, seed=0, supported=True)


def _shaped(demos: Any, name: str, kwargs: dict[str, Any]) -> Callable[[], gym.Env]:
    reference = demos if name == "phase-likelihood" else demos[0]

    def make() -> gym.Env:
        return reward_shaping.make(
            name, _make("lfd_gym/SitUpJoint-v0"), reference=reference, **kwargs
        )

    return make


def _difference(a: Any, b: Any, where: str = "") -> str:
    """Where ``a`` and ``b`` first differ under ``data_equivalence`` (for assertion messages)."""
    if isinstance(a, dict) and isinstance(b, dict) and a.keys() == b.keys():
        for k in a:
            if not data_equivalence(a[k], b[k], exact=True):
                return _difference(a[k], b[k], f"{where}[{k!r}]")
    if isinstance(a, tuple | list) and isinstance(b, tuple | list) and len(a) == len(b):
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            if not data_equivalence(x, y, exact=True):
                return _difference(x, y, f"{where}[{i}]")
    return f"{where or 'value'}: {a!r} vs {b!r}"


def assert_equivalent(a: Any, b: Any, when: str) -> None:
    """``data_equivalence(a, b, exact=True)``, the message naming the first difference."""
    assert data_equivalence(a, b, exact=True), f"{when}: {_difference(a, b)}"


def check_copies(make: Callable[[], gym.Env], when: str) -> None:
    """The original and its pickled and deep-copied twins, copied ``when`` ("fresh" or "mid"),
    return data_equivalence-equal results for the same actions, across an episode end."""
    env = make()
    env.action_space.seed(SEED)
    actions = [env.action_space.sample() for _ in range(N_BEFORE + N_STEPS)]
    if when == "mid":
        env.reset(seed=SEED)
        for a in actions[:N_BEFORE]:
            assert not any(env.step(a)[2:4]), "the copy must be taken mid-episode"
    envs = [env, *(how(env) for how in COPIES.values())]
    if when == "fresh":
        first, *rest = [e.reset(seed=SEED) for e in envs]
        for out in rest:
            assert_equivalent(first, out, "reset")
    assert (
        run_together(envs, actions[N_BEFORE:], SEED, assert_equivalent) >= 1
    )  # a reset after the copy is compared
    for e in envs:
        e.close()


def check_gymnasiums_pickle_test(make: Callable[[], gym.Env]) -> None:
    """Gymnasium's ``test_pickle_env``, asserted: a fresh env's pickled copy, reset unseeded,
    then one step."""
    env = make()
    twin = pickle.loads(pickle.dumps(env))
    assert_equivalent(env.reset(), twin.reset(), "unseeded reset")
    action = env.action_space.sample()
    assert_equivalent(env.step(action), twin.step(action), "step")
    env.close()
    twin.close()


def check_determinism(make: Callable[[], gym.Env]) -> None:
    """Gymnasium's ``test_env_determinism_rollout`` for one make: two envs made alike, reset
    with one seed, their action spaces seeded alike, return equal results step by step (and
    equal resets where an episode ends)."""
    env_1, env_2 = make(), make()
    assert_equivalent(env_1.reset(seed=SEED), env_2.reset(seed=SEED), "reset")
    env_1.action_space.seed(SEED)
    env_2.action_space.seed(SEED)
    ends = 0
    for t in range(N_STEPS):
        action_1, action_2 = env_1.action_space.sample(), env_2.action_space.sample()
        assert_equivalent(action_1, action_2, f"action {t}")
        out_1, out_2 = env_1.step(action_1), env_2.step(action_2)
        assert env_1.observation_space.contains(out_1[0]), f"step {t}: obs outside the space"
        assert out_1[1] == out_2[1], f"step {t}: reward {out_1[1]} vs {out_2[1]}"
        assert_equivalent(out_1, out_2, f"step {t}")
        if out_1[2] or out_1[3]:
            ends += 1
            assert_equivalent(env_1.reset(seed=SEED), env_2.reset(seed=SEED), f"reset {t}")
    assert ends >= 1  # the roll-out crossed a reset
    env_1.close()
    env_2.close()


# ------------------------------------------------------------------------------ every id
@pytest.mark.parametrize("when", ["fresh", "mid"])
@pytest.mark.parametrize("make", ENV_CASES)
def test_copies_of_every_id_return_equivalent_results(make, when):
    check_copies(make, when)


@pytest.mark.parametrize("make", ENV_CASES)
def test_gymnasiums_pickle_test_of_every_id(make):
    check_gymnasiums_pickle_test(make)


@pytest.mark.parametrize("make", ENV_CASES)
def test_two_rollouts_of_every_id_seeded_alike_are_equivalent(make):
    check_determinism(make)


def test_the_supported_cases_are_the_humanoid_ids():
    assert len(HUMANOID_IDS) == 4 and set(HUMANOID_IDS) < set(lfd_gym.ENV_IDS)


# ------------------------------------------------------------------------------ shapings
def test_every_shaping_is_covered():
    assert {name for name, _ in SHAPING_CASES} == set(reward_shaping.SHAPINGS)


@pytest.mark.parametrize("when", ["fresh", "mid"])
@pytest.mark.parametrize(("name", "kwargs"), SHAPING_CASES, ids=str)
def test_copies_of_every_shaping_return_equivalent_results(demos, name, kwargs, when):
    check_copies(_shaped(demos, name, kwargs), when)


@pytest.mark.parametrize(("name", "kwargs"), SHAPING_CASES, ids=str)
def test_two_rollouts_of_every_shaping_seeded_alike_are_equivalent(demos, name, kwargs):
    check_determinism(_shaped(demos, name, kwargs))


@pytest.mark.parametrize(("name", "kwargs"), SHAPING_CASES, ids=str)
def test_gymnasiums_check_env_passes_on_every_shaping(demos, name, kwargs):
    """``check_env`` (reset and step determinism by ``data_equivalence`` among its checks) on
    a shaped SitUpJoint-v0; the slow test of ``tests/reward_shaping`` covers SitUp-v0."""
    env = _shaped(demos, name, kwargs)()
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*different from the unwrapped.*")
        check_env(env, skip_render_check=True)
    env.close()


# ------------------------------------------------------------------------------ wrappers
@pytest.mark.parametrize("when", ["fresh", "mid"])
@pytest.mark.parametrize("make", WRAPPER_CASES)
def test_copies_of_the_trace_wrappers_return_equivalent_results(make, when):
    check_copies(make, when)


@pytest.mark.parametrize("make", WRAPPER_CASES)
def test_two_rollouts_of_the_trace_wrappers_seeded_alike_are_equivalent(make):
    check_determinism(make)


@pytest.mark.parametrize("make", WRAPPER_CASES)
def test_gymnasiums_check_env_passes_on_the_trace_wrappers(make):
    env = make()
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*different from the unwrapped.*")
        check_env(env, skip_render_check=True)
    _, info = env.reset(seed=SEED)
    assert info["sensor_trace_len"] == 1 and (info["sensor_trace"][1:] == 0.0).all()
    env.close()


# ------------------------------------------------------------------------------ the reason
def test_nan_padding_is_why_equal_infos_compared_unequal():
    sample = np.array([[0.25, -1.5]])
    nan_padded = {"sensor_trace": np.vstack([sample, np.full((2, 2), np.nan)])}
    nan_padded["sensor_trace_len"] = 1
    zero_padded = {"sensor_trace": pad_trace(sample, 3), "sensor_trace_len": 1}
    for exact in (True, False):  # np.all(==) and np.allclose alike
        assert not data_equivalence(nan_padded, copy.deepcopy(nan_padded), exact=exact)
        assert data_equivalence(zero_padded, copy.deepcopy(zero_padded), exact=exact)
    assert TRACE_PAD == 0.0
    np.testing.assert_array_equal(zero_padded["sensor_trace"], [[0.25, -1.5], [0, 0], [0, 0]])
    np.testing.assert_array_equal(valid_trace(zero_padded), sample)  # the length says the rows


@pytest.mark.parametrize("env_id", lfd_gym.ENV_IDS)
def test_every_reset_info_is_zero_padded_and_nan_padding_would_break_it(env_id):
    env = gym.make(env_id)
    _, info = env.reset(seed=SEED)
    trace, n = info["sensor_trace"], info["sensor_trace_len"]
    assert n == 1 < len(trace) and np.isfinite(trace[:n]).all() and (trace[n:] == 0.0).all()
    assert data_equivalence(info, copy.deepcopy(info), exact=True)
    nan_padded = {**info, "sensor_trace": trace.copy()}
    nan_padded["sensor_trace"][n:] = np.nan
    assert not data_equivalence(nan_padded, copy.deepcopy(nan_padded), exact=True)
    env.close()
