"""The v1 ids: rewards, success tests and progress whose optimum is the task.

Each exploit that out-scored the task on v0 (``lfd_gym.exploits``, ``results/exploits/``)
scores below the task done on v1, on return and on progress; a fall or a lost fruit ends an
episode with progress 0 and earns nothing; a success pays the rest of the horizon. The oracles
are the manuals' numbers (a 400-step horizon, 0.2 s held, 5 cm), written here, not imported.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import lfd_gym
from lfd_gym.exploits import EXPLOITS, REFERENCES, Episode, evaluate, modes_of


def _policies(*names: str):
    return [p for p in (*REFERENCES, *EXPLOITS) if p.name in names]


def _by_policy(rows):
    out: dict[str, list[dict]] = {}
    for r in rows:
        out.setdefault(r["policy"], []).append(r)
    return out


def _mean(rows, key):
    return float(np.mean([r[key] for r in rows]))


def test_the_v1_ids_are_registered_beside_v0():
    assert lfd_gym.V1_IDS == (
        "lfd_gym/WalkJoint-v1", "lfd_gym/AppleReach-v1", "lfd_gym/BoxLift-v1"
    )  # fmt: skip
    assert gym.spec("lfd_gym/WalkJoint-v1").max_episode_steps == 100  # 2.0 s (v0: 80)
    assert gym.spec("lfd_gym/BoxLift-v1").max_episode_steps == 400
    assert gym.spec("lfd_gym/AppleReach-v1").max_episode_steps == 200
    for v1 in lfd_gym.V1_IDS:
        assert v1.replace("-v1", "-v0") in lfd_gym.ENV_IDS


@pytest.mark.parametrize(
    ("env_id", "mode", "exploits"),
    [
        ("lfd_gym/WalkJoint-v1", 0, ("lean forward", "dive", "stand still")),
        ("lfd_gym/AppleReach-v1", 0, ("lose the fruit", "stop short", "zero")),
        pytest.param(
            "lfd_gym/BoxLift-v1", 0, ("dip before the hold ends",), marks=pytest.mark.slow
        ),
        pytest.param(
            "lfd_gym/BoxLift-v1", 1, ("hover below the lift height",), marks=pytest.mark.slow
        ),
    ],
)
def test_the_v0_exploits_score_below_the_task_on_v1(env_id, mode, exploits):
    """On a few seeds, each exploit's mean return and mean final progress below the teacher's
    (the task done), and every failure it ends in at progress 0."""
    n = 2 if env_id == "lfd_gym/BoxLift-v1" else 3
    rows = _by_policy(
        evaluate(modes_of(env_id)[mode], _policies("teacher (supported)", *exploits), n)
    )
    teacher = rows["teacher (supported)"]
    assert _mean(teacher, "success") > 0.0
    for name in exploits:
        assert _mean(rows[name], "return") < _mean(teacher, "return"), name
        assert _mean(rows[name], "progress") < _mean(teacher, "progress"), name
        for r in rows[name]:
            if r["failure"]:
                assert r["progress"] == 0.0, name


def _episode(env: gym.Env, act, seed: int = 0):
    obs, info = env.reset(seed=seed)
    infos, rewards, t = [info], [], 0
    while True:
        obs, reward, terminated, truncated, info = env.step(act(obs, info, t))
        infos.append(info)
        rewards.append(reward)
        t += 1
        if terminated or truncated:
            return infos, np.array(rewards), terminated, truncated


def test_walkjoint_v1_takes_the_forward_credit_of_a_fall_back():
    """Leaning forward falls: the episode's forward terms sum to 0, its progress ends at 0."""
    env = gym.make("lfd_gym/WalkJoint-v1")
    base = env.unwrapped
    a = base.home_action().copy()
    for j, name in enumerate(base.controlled_joints):
        if name.endswith("ankle_pitch"):
            a[j] = min(a[j] + 0.8, 1.0)
    infos, rewards, terminated, _ = _episode(env, lambda o, i, t: a)
    forward = np.array([i["reward_forward"] for i in infos[1:]])
    assert terminated and not infos[-1]["is_success"] and len(rewards) < 60
    assert forward[:-1].sum() > 1.0  # it did move forward before the fall ...
    assert abs(forward.sum()) < 1e-9  # ... and the fall took it back
    assert infos[-1]["task_progress"] == 0.0 and infos[-2]["task_progress"] > 0.2
    assert all(i["reward_upright"] > 0.0 for i in infos[1:-1]) and infos[-1]["reward_upright"] == 0
    env.close()


def test_walkjoint_v1_success_needs_the_goal_held_and_pays_the_rest_of_the_horizon():
    env = gym.make("lfd_gym/WalkJoint-v1", supported=True)
    base = env.unwrapped
    for seed in range(4):
        infos, rewards, terminated, _ = _episode(env, lambda o, i, t: base.teaching_action(), seed)
        if infos[-1]["is_success"]:
            break
    else:  # pragma: no cover - the teacher succeeds on 6 of 8 seeds
        pytest.fail("the supported teacher did not succeed on seeds 0-3")
    t = len(rewards)
    goal = [i["reward_goal"] for i in infos[1:]]
    assert goal[-10:] == [1.0] * 10  # 0.2 s at 50 Hz in the goal cell, upright
    assert sum(goal[:-10]) < len(goal) - 10 or goal[-11] == 0.0
    assert terminated and infos[-1]["task_progress"] == 1.0
    far = 0.5  # m, the goal cell's far edge (GRID_X 4 cells over -0.1..0.5)
    phi = min(max(base._xpos[base._head_id, 0] - base._head_start, 0.0), far - base._head_start)
    expected = (100 - t) * (0.1 + 1.0) + 1.0 * (far - base._head_start - phi) / 0.02
    assert infos[-1]["reward_success"] == pytest.approx(expected, rel=1e-12)
    env.close()


def test_boxlift_v1_rewards_are_bounded_and_non_negative_and_a_fall_pays_nothing():
    """A palm pushing the box off the table: stage values in [0, 1], then a fall with 0
    reward and progress 0 (reset seed 3: the box goes over the table's near edge after 48
    steps; on most resets the palm reaches its workspace limit with the box still on the table)."""
    (push,) = _policies("push off to the right")
    env = gym.make("lfd_gym/BoxLift-v1")
    mode = modes_of("lfd_gym/BoxLift-v1")[0]
    act = push.make(Episode(env, mode, 3, np.zeros((1, 10)), np.random.default_rng(0)))
    infos, rewards, terminated, _ = _episode(env, act, 3)
    assert terminated and not infos[-1]["is_success"]
    assert ((rewards >= 0.0) & (rewards <= 1.0)).all()
    assert rewards[-1] == 0.0 and infos[-1]["task_progress"] == 0.0
    assert rewards[:-1].min() > 0.0  # every step before the fall paid something
    env.close()


@pytest.mark.slow
def test_boxlift_v1_success_pays_the_rest_of_the_400_step_horizon():
    env = gym.make("lfd_gym/BoxLift-v1", supported=True)
    infos, rewards, terminated, _ = _episode(env, lambda o, i, t: env.unwrapped.teaching_action())
    t = len(rewards)
    assert terminated and infos[-1]["is_success"] and t < 400
    assert infos[-1]["reward_success"] == 400 - t
    assert infos[-1]["lifted_time"] >= 15.0 - 1e-9
    stage = np.array([i["reward_stage"] for i in infos[1:]])
    assert ((stage >= 0.0) & (stage <= 1.0)).all() and stage[-1] > 0.95
    env.close()


def test_applereach_v1_a_lost_fruit_pays_nothing_and_zeroes_the_progress():
    (pull,) = _policies("lose the fruit")
    rows = evaluate(modes_of("lfd_gym/AppleReach-v1")[0], [pull], n_episodes=3)
    lost = [r for r in rows if r["failure"]]
    assert lost, "no episode lost the fruit"
    assert all(r["progress"] == 0.0 for r in lost)
    env = gym.make("lfd_gym/AppleReach-v1")
    obs, info = env.reset(seed=0)
    assert info["task_progress"] < 0.05  # an idle arm at home has made no progress (v0: 1/3)
    env.close()


@pytest.mark.parametrize(
    ("env_id", "kwarg"),
    [
        ("lfd_gym/BoxLift-v1", {"success_bonus": 1.0}),
        ("lfd_gym/AppleReach-v1", {"damage_penalty": 1.0}),
        ("lfd_gym/BoxLift-v1", {"horizon": 0}),
        ("lfd_gym/WalkJoint-v1", {"success_hold": 0.03}),
        ("lfd_gym/WalkJoint-v1", {"horizon": 2.5}),
    ],
)
def test_bad_v1_kwargs_are_refused_naming_them(env_id, kwarg):
    (name,) = kwarg
    with pytest.raises((TypeError, ValueError), match=name):
        gym.make(env_id, **kwarg)
