"""Pickle and deepcopy are exact: a copy continues bit for bit as the original would (issue 19).

For every registered id, the supported condition of the humanoid ids (teacher and reactive
controller state), every shaping of ``reward_shaping`` (their reference, PTS / DTW / phase filter
state) and the wrappers of ``lfd_gym.wrappers`` (``SensorTrace`` over Gymnasium's Hopper-v5,
``PadSensorTrace``): an env is copied fresh (before any reset; then the original and the copies
are reset with the same seed) or in the middle of an episode (after a few steps), by
``pickle.loads(pickle.dumps(env))`` and by ``copy.deepcopy(env)``, and the original and both
copies then take the same 30 steps (resetting with the same seeds where an episode ends):
observations, rewards, flags and infos (``sensor_trace`` and every array) must be equal, bit for
bit. Gymnasium's own pickle test (an unseeded ``reset`` of a fresh copy) is run as well, and the
copies' cached views of ``MjData`` are checked to alias the copy's own ``MjData``.
"""

from __future__ import annotations

import copy
import pickle
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import data_equivalence

import lfd_gym
import reward_shaping
from lfd_gym.wrappers import PadSensorTrace, SensorTrace

SEED = 5
N_STEPS = 30  # compared after the copy
N_BEFORE = 5  # steps before a mid-episode copy

COPIES: dict[str, Callable[[gym.Env], gym.Env]] = {
    "pickle": lambda env: pickle.loads(pickle.dumps(env)),
    "deepcopy": copy.deepcopy,
}

#: (case id, make): every id, and the supported condition of the humanoid ids. The keyframe ids
#: SitUp-v0 and Walk-v0 take 0.6 and 0.4 s of physics a step: slow.
ENV_CASES = [
    pytest.param(
        env_id,
        {},
        id=env_id.split("/")[1],
        marks=[pytest.mark.slow] if env_id in ("lfd_gym/SitUp-v0", "lfd_gym/Walk-v0") else [],
    )
    for env_id in lfd_gym.ENV_IDS
] + [
    pytest.param("lfd_gym/SitUpJoint-v0", {"supported": True}, id="SitUpJoint-v0-supported"),
    pytest.param("lfd_gym/WalkJoint-v0", {"supported": True}, id="WalkJoint-v0-supported"),
]


def assert_same(a: Any, b: Any, where: str = "") -> None:
    """``a == b`` exactly: arrays by ``np.array_equal`` (NaN equal), dicts key by key."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and a.keys() == b.keys(), where
        for k in a:
            assert_same(a[k], b[k], f"{where}[{k!r}]")
    elif isinstance(a, tuple | list):
        assert type(a) is type(b) and len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            assert_same(x, y, f"{where}[{i}]")
    elif isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        assert a.shape == b.shape and a.dtype == b.dtype, where
        assert np.array_equal(a, b, equal_nan=a.dtype.kind in "fc"), f"{where} differs"
    else:
        assert type(a) is type(b) and a == b, f"{where}: {a!r} != {b!r}"


def _mujoco_views(obj: Any, depth: int = 0) -> list[np.ndarray]:
    """Arrays in ``obj``'s attributes (and their tuples, lists, dicts) backed by MuJoCo memory."""
    found: list[np.ndarray] = []
    if isinstance(obj, np.ndarray):
        root = obj
        while isinstance(root, np.ndarray) and root.base is not None:
            root = root.base
        if type(root).__name__ == "PyCapsule":  # the mujoco bindings' buffers
            found.append(obj)
    elif depth < 3 and isinstance(obj, dict | tuple | list):
        for v in obj.values() if isinstance(obj, dict) else obj:
            found += _mujoco_views(v, depth + 1)
    return found


def _arrays_of(struct: Any) -> list[np.ndarray]:
    out = []
    for name in dir(struct):
        if not name.startswith("_"):
            value = getattr(struct, name, None)
            if isinstance(value, np.ndarray):
                out.append(value)
    return out


def assert_views_are_the_copys(original: gym.Env, twin: gym.Env) -> None:
    """Every cached view of MjData / MjModel memory in the copy aliases the copy's own."""
    u, v = original.unwrapped, twin.unwrapped
    assert v.data is not u.data and v.model is not u.model
    theirs = _arrays_of(u.data) + _arrays_of(u.model) + [u.data.warning.number]
    mine = _arrays_of(v.data) + _arrays_of(v.model) + [v.data.warning.number]
    skip = {"data", "model", "mujoco_renderer"}
    for name in vars(u):
        if name in skip:
            continue
        views = _mujoco_views(vars(u)[name])
        copies = _mujoco_views(vars(v).get(name))
        assert len(copies) == len(views), f"{name}: the copy's view is not MuJoCo memory"
        for view in copies:
            assert any(np.shares_memory(view, a) for a in mine), f"{name}: not the copy's MjData"
            assert not any(np.shares_memory(view, a) for a in theirs), f"{name}: the original's"
    renderer = getattr(v, "mujoco_renderer", None)
    if renderer is not None:
        assert renderer.model is v.model and renderer.data is v.data


def run_together(
    envs: list[gym.Env],
    actions: list[Any],
    seed: int,
    same: Callable[[Any, Any, str], None] | None = None,
) -> int:
    """Step every env with the same actions, comparing each step with the first env's
    (``same(first, other, where)``, default :func:`assert_same`); reset all with the same seed
    where an episode ends. Returns the number of episode ends."""
    same = assert_same if same is None else same
    ends = 0
    for t, action in enumerate(actions):
        first, *rest = [env.step(action) for env in envs]
        for out in rest:
            same(first, out, f"step {t}")
        if first[2] or first[3]:
            ends += 1
            first, *rest = [env.reset(seed=seed + 1 + t) for env in envs]
            for out in rest:
                same(first, out, f"reset after step {t}")
    return ends


def check_copies(make: Callable[[], gym.Env], when: str) -> int:
    """The original and its pickled and deep-copied twins, copied ``when`` ("fresh" or "mid"),
    take the same ``N_STEPS`` steps; returns the episode ends met."""
    env = make()
    env.action_space.seed(0)
    actions = [env.action_space.sample() for _ in range(N_BEFORE + N_STEPS)]
    if when == "mid":
        env.reset(seed=SEED)
        for a in actions[:N_BEFORE]:
            if any(env.step(a)[2:4]):
                env.reset(seed=SEED)
    twins = [how(env) for how in COPIES.values()]
    envs = [env, *twins]
    if when == "fresh":
        first, *rest = [e.reset(seed=SEED) for e in envs]
        for out in rest:
            assert_same(first, out, "reset")
    if hasattr(env.unwrapped, "model"):
        for twin in twins:
            assert_views_are_the_copys(env, twin)
    ends = run_together(envs, actions[N_BEFORE:], SEED)
    for e in envs:
        e.close()
    return ends


@pytest.mark.parametrize("when", ["fresh", "mid"])
@pytest.mark.parametrize(("env_id", "kwargs"), ENV_CASES)
def test_copies_of_every_id_continue_exactly(env_id, kwargs, when):
    check_copies(lambda: gym.make(env_id, **kwargs), when)


@pytest.mark.parametrize("env_id", lfd_gym.ENV_IDS)
def test_gymnasiums_pickle_test_passes(env_id):
    """Gymnasium's ``test_pickle_env``: a fresh env's copy, reset without a seed, then a step."""
    env = gym.make(env_id)
    pickled = pickle.loads(pickle.dumps(env))
    assert data_equivalence(env.reset(), pickled.reset(), exact=True)
    action = env.action_space.sample()
    assert data_equivalence(env.step(action), pickled.step(action), exact=True)
    env.close()
    pickled.close()


def test_a_copy_after_rendering_renders_its_own_state():
    env = gym.make("lfd_gym/WalkJoint-v0", render_mode="rgb_array", width=64, height=48)
    env.reset(seed=0)
    env.render()  # opens the renderer's OpenGL context, which cannot be copied
    twin = copy.deepcopy(env)
    assert_views_are_the_copys(env, twin)
    env.action_space.seed(0)
    for _ in range(3):
        a = env.action_space.sample()
        assert_same(env.step(a), twin.step(a))
    assert np.array_equal(env.render(), twin.render())
    env.close()
    twin.close()


# ------------------------------------------------------------------------------ wrappers
@pytest.fixture(scope="module")
def demos():
    """Supported SitUpJoint-v0 demonstrations: the shapings' references (cheap steps)."""
    from lfd_gym.demos import collect

    return collect("lfd_gym/SitUpJoint-v0", 2, seed=0, supported=True)


#: Every shaping of ``reward_shaping.SHAPINGS`` (both values of the phase likelihood, both modes).
SHAPING_CASES = [
    ("none", {}),
    ("pts-lcs", {}),
    ("euclidean", {"c": 0.1, "mode": "potential"}),
    ("time-warping", {"c": 0.1}),
    ("phase-likelihood", {"n_phases": 3}),
    ("phase-likelihood", {"n_phases": 3, "goal_phase": 2, "mode": "potential"}),
]


def test_every_shaping_is_covered():
    assert {name for name, _ in SHAPING_CASES} == set(reward_shaping.SHAPINGS)


@pytest.mark.parametrize("when", ["fresh", "mid"])
@pytest.mark.parametrize(("name", "kwargs"), SHAPING_CASES, ids=lambda v: str(v))
def test_copies_of_every_shaping_continue_exactly(demos, name, kwargs, when):
    reference = demos if name == "phase-likelihood" else demos[0]

    def make() -> gym.Env:
        env = gym.make("lfd_gym/SitUpJoint-v0", max_episode_steps=12)
        return reward_shaping.make(name, env, reference=reference, **kwargs)

    assert check_copies(make, when) >= 2  # resets after the copy are covered


@pytest.mark.parametrize("when", ["fresh", "mid"])
@pytest.mark.parametrize(
    "sensors",
    [None, ["qpos:thigh_joint", "xpos:torso:z", "xquat:foot"]],
    ids=["encoders", "body-readouts"],
)
def test_copies_of_sensor_trace_over_gymnasiums_hopper_continue_exactly(sensors, when):
    """Hopper-v5 pickles by its constructor arguments (EzPickle): a copy of it alone is a fresh
    env; SensorTrace carries its simulation state, generator and the contract over."""
    check_copies(lambda: SensorTrace(gym.make("Hopper-v5"), sensors), when)
    twin = copy.deepcopy(SensorTrace(gym.make("Hopper-v5"), sensors))
    assert twin.unwrapped.sensor_names and twin.unwrapped.max_trace_samples == 4


@pytest.mark.parametrize("when", ["fresh", "mid"])
@pytest.mark.parametrize("max_samples", [None, 10], ids=["no-op", "re-padded"])
def test_copies_of_pad_sensor_trace_and_stacked_wrappers_continue_exactly(max_samples, when):
    def make() -> gym.Env:
        env = reward_shaping.make(
            "time-warping",
            SensorTrace(gym.make("Hopper-v5")),
            reference=np.linspace(-1.0, 1.0, 60)[:, None] * np.ones((1, 6)),
        )
        return PadSensorTrace(env, max_samples)

    check_copies(make, when)
