"""Graded task progress (info["task_progress"]) and the normalised score of lfd_gym.scores."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import lfd_gym
from lfd_gym.envs.task_progress import fraction_toward
from lfd_gym.scores import (
    REF_DEMONSTRATOR,
    REF_EPISODES,
    REF_RANDOM,
    measure_reference,
    normalized_score,
)


def test_fraction_toward():
    assert fraction_toward(0.0, 0.0, low=1.0) == 0.0
    assert fraction_toward(0.25, 0.0, low=1.0) == pytest.approx(0.25)
    assert fraction_toward(2.0, 0.0, low=1.0) == 1.0
    assert fraction_toward(-1.0, 0.0, low=1.0) == 0.0  # beyond the start: clipped at 0
    assert fraction_toward(0.5, 1.0, high=0.0) == pytest.approx(0.5)
    assert fraction_toward(0.0, -2.0, -1.0, 1.0) == 1.0  # inside the interval
    assert fraction_toward(-1.5, -2.0, -1.0, 1.0) == pytest.approx(0.5)
    assert fraction_toward(0.0, 0.5, -1.0, 1.0) == 1.0  # start inside: 1 inside, 0 outside
    assert fraction_toward(3.0, 0.5, -1.0, 1.0) == 0.0


def _episode(env: gym.Env, act, seed: int) -> list[dict]:
    _, info = env.reset(seed=seed)
    infos, done = [info], False
    while not done:
        _, _, terminated, truncated, info = env.step(act())
        infos.append(info)
        done = terminated or truncated
    return infos


@pytest.mark.parametrize("env_id", lfd_gym.ENV_IDS)
def test_progress_is_graded_and_one_on_success(env_id):
    """Every step's progress is in [0, 1]; a random episode stays below 1 without success, the
    demonstrator's successful steps are at 1."""
    env = gym.make(env_id)
    env.action_space.seed(3)
    infos = _episode(env, env.action_space.sample, seed=3)
    p = np.array([i["task_progress"] for i in infos])
    assert np.all((p >= 0.0) & (p <= 1.0)), p
    for i in infos:
        if i.get("is_success"):
            assert i["task_progress"] == 1.0
    env.close()
    if not hasattr(gym.make(env_id).unwrapped, "teaching_action"):
        return
    env = gym.make(env_id, supported=True)
    infos = _episode(env, env.unwrapped.teaching_action, seed=3)
    succ = [i["task_progress"] for i in infos if i.get("is_success")]
    assert succ and all(v == 1.0 for v in succ)
    assert infos[-1]["task_progress"] > p[-1]
    env.close()


def test_sit_up_progress_counts_each_condition_of_the_sitting_test():
    env = gym.make("lfd_gym/SitUpJoint-v0")
    _, info = env.reset(seed=0)
    assert info["task_progress"] == 0.0  # lying: no condition has moved
    u = env.unwrapped
    target = np.radians([8.0, -88.0, -88.0, 45.0, 45.0, 88.0, 88.0, 0.0, 0.0])
    action = ((target - u._act_mid) / u._act_half).astype(np.float32)
    values = [env.step(action)[4]["task_progress"] for _ in range(60)]
    assert values[-1] == 1.0 and u.is_sitting()
    assert 0.0 < values[5] < 1.0  # on the way up


def test_box_progress_rewards_reaching_before_any_contact():
    """A hand moved towards the box raises the progress before it touches it (a binary score
    would stay 0): the right hand's palm moved 10 cm towards the object."""
    env = gym.make("lfd_gym/BoxLift-v0")
    _, info = env.reset(seed=0, options={"object_pose": (0.55, 0.0, 0.0)})
    assert info["task_progress"] == 0.0
    u = env.unwrapped
    reach0 = u.palm_reach()
    a = np.zeros(10, dtype=np.float32)
    a[1] = 1.0  # right hand: +y, towards the object in the middle
    for _ in range(4):
        _, _, _, _, info = env.step(a)
    reach = u.palm_reach()
    assert reach[0] < reach0[0] - 0.05
    assert info["phase"] == 1
    expected = (
        0.5 * (1.0 - reach[0] / reach0[0]) / 3.0 + 0.5 * max(0.0, 1.0 - reach[1] / reach0[1]) / 3.0
    )
    assert info["task_progress"] == pytest.approx(expected, abs=1e-12)
    assert info["task_progress"] > 0.01


def test_normalized_score():
    assert set(REF_RANDOM) == set(REF_DEMONSTRATOR) == set(lfd_gym.REGISTERED_IDS)
    for env_id in lfd_gym.REGISTERED_IDS:
        assert normalized_score(env_id, REF_RANDOM[env_id]) == pytest.approx(0.0)
        assert normalized_score(env_id, REF_DEMONSTRATOR[env_id]) == pytest.approx(1.0)
        assert REF_DEMONSTRATOR[env_id] > REF_RANDOM[env_id]
    arr = normalized_score("lfd_gym/SitUp-v0", np.array([REF_RANDOM["lfd_gym/SitUp-v0"], 1.0]))
    assert arr.shape == (2,)
    with pytest.raises(ValueError, match="env_id"):
        normalized_score("Hopper-v5", 0.5)
    with pytest.raises(ValueError, match="progress"):
        normalized_score("lfd_gym/SitUp-v0", math.nan)
    with pytest.raises(ValueError, match="episodes"):
        measure_reference("lfd_gym/SitUp-v0", 0)


@pytest.mark.parametrize(
    "env_id", ["lfd_gym/SitUp-v0", "lfd_gym/SitUpJoint-v0", "lfd_gym/WalkJoint-v1"]
)
def test_reference_constants_are_measured(env_id):
    """The shipped constants are what ``measure_reference`` measures (the cheap ids here; the
    command ``python -m baselines.experiments.score_reference`` measures all)."""
    r = measure_reference(env_id, REF_EPISODES)
    assert r["random"] == pytest.approx(REF_RANDOM[env_id], rel=1e-6, abs=1e-9)
    assert r["demonstrator"] == pytest.approx(REF_DEMONSTRATOR[env_id], rel=1e-6, abs=1e-9)
