"""SB3 agents: every shaping inside an SB3 VecEnv keeps per-env state; the rl-zoo3 ymls load
and rl-zoo3 trains with them."""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.vec_env import DummyVecEnv

import lfd_gym
import reward_shaping
from baselines.bench.reference import build_reference
from baselines.sb3 import (
    ALGOS,
    DemoShaping,
    DeterministicPolicy,
    check_kwargs,
    load_hyperparams,
    make_model,
)

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TASK = "lfd_gym/SitUpJoint-v0"


@pytest.fixture(scope="module")
def ref():
    built = build_reference(TASK, 3, 0)
    assert built["reason"] is None
    assert built["reference"].shape[1] == len(gym.make(TASK).unwrapped.sensor_names)
    assert built["scales"]["c_euclidean"] > 0 and built["scales"]["c_time_warping"] > 0
    return built


def _make(shaping, mode, ref):
    return lambda: DemoShaping(
        gym.make(TASK), shaping, mode=mode, gamma=0.9,
        reference=ref["reference"], scales=ref["scales"],
    )  # fmt: skip


@pytest.mark.parametrize("mode", ["paper", "potential"])
@pytest.mark.parametrize("shaping", list(reward_shaping.SHAPINGS))
def test_every_shaping_keeps_per_env_state_in_a_vecenv(shaping, mode, ref):
    """Two sub-envs driven by different actions get exactly the shaping each would get alone."""
    venv = DummyVecEnv([_make(shaping, mode, ref)] * 2)
    venv.seed(3)
    venv.reset()
    singles = [_make(shaping, mode, ref)() for _ in range(2)]
    for i, env in enumerate(singles):
        env.reset(seed=3 + i)
    rng = np.random.default_rng(0)
    n = venv.action_space.shape[0]
    seen = np.zeros(2)
    for _ in range(30):
        actions = rng.uniform(-1, 1, size=(2, n)).astype(np.float32)
        _, rewards, dones, infos = venv.step(actions)
        for i, env in enumerate(singles):
            _, r, term, trunc, info = env.step(actions[i])
            assert rewards[i] == pytest.approx(r, abs=1e-5)
            assert infos[i]["subgoal"] == pytest.approx(info["subgoal"])
            assert infos[i]["shaping"] == pytest.approx(info["shaping"])
            seen[i] += abs(info["shaping"])
            if term or trunc:
                assert dones[i]
                env.reset()
    if shaping != "none":
        # the shaping did something (phase-likelihood in the paper's form can stay at g = 0 in a
        # random episode), and not the same thing in both: no state shared between them; a leak
        # into a sub-env whose own shaping is 0 would fail the equalities above
        assert (seen > 0).any()
        assert seen[0] != seen[1]


def test_every_registered_task_has_hyperparameters():
    for task in lfd_gym.ENV_IDS:
        kind = type(gym.make(task).action_space).__name__
        for algo, (_, spaces) in ALGOS.items():
            if kind in spaces:
                hp = load_hyperparams(algo, task)
                assert hp["policy"] == "MlpPolicy"
                assert "is_success" in hp["monitor_kwargs"]
    with pytest.raises(KeyError, match="has no entry for 'lfd_gym/Nope-v0'"):
        load_hyperparams("ppo", "lfd_gym/Nope-v0")
    with pytest.raises(ValueError, match="takes no kwargs \\['n_stepz'\\]"):
        check_kwargs("ppo", {"n_stepz": 3})


def test_model_reads_the_zoo_entries(ref):
    model = make_model("td3", TASK, seed=0, overrides={"learning_starts": 10})
    assert model.learning_starts == 10
    assert model.action_noise is not None  # noise_type: normal
    assert model.policy.net_arch == [400, 300]  # policy_kwargs string
    ppo = make_model("ppo", TASK, seed=0)
    assert ppo.get_vec_normalize_env() is not None  # normalize: true
    assert ppo.n_steps == 256 and ppo.gamma == 0.95  # the tuned entry (issue 21)
    assert ppo.learning_rate == pytest.approx(7.531814311851962e-4)
    untuned = make_model("ppo", "lfd_gym/Walk-v0", seed=0)
    assert untuned.n_steps == 64 and untuned.gamma == 0.98  # rl-zoo3's CartPole entry


@pytest.mark.slow
def test_rl_zoo3_trains_with_our_yml(tmp_path):
    # Not imported here: importing rl_zoo3 replaces Gymnasium's TimeLimit for the whole process
    # (its PatchedTimeLimit never sets truncated on a terminal step), which changed other tests'
    # episodes. It runs in a subprocess, as users run it.
    if importlib.util.find_spec("rl_zoo3") is None:
        pytest.skip("rl-zoo3 is not installed (pip install 'lfd-gym[zoo]')")
    cmd = [sys.executable, "-m", "rl_zoo3.train", "--algo", "ppo", "--env", TASK,
           "--gym-packages", "lfd_gym", "--conf-file", "baselines/hyperparams/ppo.yml",
           "-n", "64", "--log-folder", str(tmp_path), "--seed", "0",
           "--eval-freq", "-1", "-params", "n_steps:64", "batch_size:32", "n_epochs:1"]  # fmt: skip
    env = {**os.environ, "PYTHONPATH": REPO}
    out = subprocess.run(cmd, cwd=REPO, env=env, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-3000:]
    saved = [f for _, _, files in os.walk(tmp_path) for f in files if f.endswith(".zip")]
    assert saved, os.listdir(tmp_path)


@pytest.mark.parametrize(
    ("algo", "task"),
    [("ppo", TASK), ("sac", TASK), ("ppo", "lfd_gym/SitUp-v0")],
)
def test_the_lean_deterministic_policy_is_predict_bit_for_bit(algo, task):
    """Issue 21, item 5: the evaluation's DeterministicPolicy returns exactly what
    model.predict(obs, deterministic=True) does (Gaussian, squashed, Discrete), also after
    learn() put the network back in training mode."""
    model = make_model(algo, task, seed=3, overrides={"learning_starts": 0} if algo == "sac"
                       else None)  # fmt: skip
    lean = DeterministicPolicy(model)
    env = gym.make(task)
    obs, _ = env.reset(seed=0)
    rng = np.random.default_rng(0)
    n_compared = 0
    for round_ in range(2):
        for _ in range(40):
            want = model.predict(obs, deterministic=True)[0]
            model.policy.set_training_mode(True)  # what learn() leaves behind
            got = lean(obs)
            assert not model.policy.training
            assert got.dtype == want.dtype and got.shape == want.shape
            np.testing.assert_array_equal(got, want)
            n_compared += 1
            obs, _, term, trunc, _ = env.step(env.action_space.sample())
            if term or trunc:
                obs, _ = env.reset(seed=int(rng.integers(1000)))
        if round_ == 0:  # change the weights: the lean policy reads the live network
            model.learn(300 if algo != "sac" else 50)
    env.close()
    assert n_compared == 80


@pytest.mark.slow
@pytest.mark.parametrize("task", lfd_gym.ENV_IDS)
def test_every_ids_yml_entries_load_and_train_a_few_hundred_steps(task):
    """Issue 21: each id's PPO entry (the tuned one where it is tuned) and, on the continuous
    ids, its SAC entry build a model that takes its gradient steps on a few hundred env steps
    (the rollout and warm-up shortened so that updates happen within them; every other value
    the yml's)."""
    kind = type(gym.make(task).action_space).__name__
    # a keyframe id's step is a decision over 0.4-0.6 s of physics: fewer of them
    runs = [("ppo", {"n_steps": 64, "batch_size": 32}, 128 if kind == "Discrete" else 256)]
    if kind == "Box":
        runs.append(("sac", {"learning_starts": 100}, 200))
    for algo, shorter, steps in runs:
        entry = load_hyperparams(algo, task)
        model = make_model(algo, task, seed=0, overrides=shorter)
        assert model.gamma == pytest.approx(float(entry.get("gamma", 0.99)))  # the entry's
        before = [p.detach().clone() for p in model.policy.parameters()]
        model.learn(steps)
        assert model.num_timesteps >= steps
        assert model._n_updates > 0, (algo, task)
        after = list(model.policy.parameters())
        pairs = zip(after, before, strict=True)
        assert any(not np.allclose(a.detach().numpy(), b.numpy()) for a, b in pairs)
        model.get_env().close()
