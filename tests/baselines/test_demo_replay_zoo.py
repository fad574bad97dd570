"""sac-demo through rl-zoo3 (issue 20, item 6): ``baselines/hyperparams/sac_demo.yml`` is
``sac.yml`` plus the demonstration buffer and :class:`AddDemonstrations`, which fills it when
``learn`` starts, and rl-zoo3 trains with it."""

from __future__ import annotations

import importlib
import importlib.util
import os
import subprocess
import sys
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
import yaml
from stable_baselines3 import SAC
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv

import lfd_gym
from baselines.demo_replay import DemoReplayBuffer, demo_transitions
from baselines.sb3 import HYPERPARAMS_DIR, DemoShaping, action_space_reason, read_expressions
from baselines.zoo_callbacks import AddDemonstrations
from lfd_gym.demos import action_demos

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TASK = "lfd_gym/SitUpJoint-v0"
#: The keys sac_demo.yml adds to each sac.yml entry.
DEMO_KEYS = ("replay_buffer_class", "replay_buffer_kwargs", "callback")
CALLBACK = "baselines.zoo_callbacks.AddDemonstrations"


def _table(name: str) -> dict[str, Any]:
    with open(os.path.join(HYPERPARAMS_DIR, name)) as f:
        return yaml.safe_load(f)


def _named(item: str | dict[str, Any]) -> tuple[Any, dict[str, Any]]:
    """A yml ``env_wrapper``/``callback`` item as rl-zoo3 reads it: the class its dotted name
    names (``rl_zoo3.utils.get_class_by_name``) and its kwargs."""
    name, kwargs = next(iter(item.items())) if isinstance(item, dict) else (item, {})
    module, attr = name.rsplit(".", 1)
    return getattr(importlib.import_module(module), attr), dict(kwargs)


def _zoo_model(entry: dict[str, Any], **overrides: Any) -> tuple[Any, list[BaseCallback]]:
    """``entry``'s SAC model and callbacks, made as rl-zoo3 makes them (``ExperimentManager``:
    ``make_vec_env`` wraps ``Monitor(gym.make(id))`` in the ``env_wrapper`` chain; the
    expression strings become objects, here read as data rather than passed to ``eval``).
    rl_zoo3 is not imported: it patches Gymnasium's TimeLimit for the whole process."""
    hp = read_expressions({**entry, **overrides}, "sac_demo.yml")
    wrappers = [_named(item) for item in hp.pop("env_wrapper")]
    callbacks = [cls(**kwargs) for cls, kwargs in map(_named, hp.pop("callback", []))]
    monitor_kwargs = hp.pop("monitor_kwargs")
    for key in ("n_timesteps", "n_envs"):
        hp.pop(key, None)

    def make() -> gym.Env:
        env: gym.Env = Monitor(gym.make(TASK), **monitor_kwargs)
        for cls, kwargs in wrappers:
            env = cls(env, **kwargs)
        return env

    venv = DummyVecEnv([make])
    return SAC(env=venv, seed=0, verbose=0, **hp), callbacks


def test_every_entry_is_its_sac_entry_plus_the_demonstrations() -> None:
    """The two files cannot drift apart: each sac_demo.yml entry is its sac.yml entry plus the
    three demonstration keys, for exactly the sac.yml ids sac-demo applies to (lfd-gym ids,
    which have action-space demonstrations, with a Box action space)."""
    sac, demo = _table("sac.yml"), _table("sac_demo.yml")
    lfd = [i for i in sac if i in lfd_gym.ENV_IDS]
    applies = {i for i in lfd if action_space_reason("sac-demo", gym.make(i).action_space) is None}
    assert applies == {"lfd_gym/SitUpJoint-v0", "lfd_gym/WalkJoint-v0", "lfd_gym/BoxLift-v0",
                       "lfd_gym/AppleReach-v0"}  # fmt: skip
    assert set(demo) == applies | {"continuous"}  # and sac.yml's anchor entry
    for env_id, entry in demo.items():
        assert {k: v for k, v in entry.items() if k not in DEMO_KEYS} == sac[env_id], env_id
        assert not set(DEMO_KEYS) & set(sac[env_id])
        hp = read_expressions(entry, f"sac_demo.yml[{env_id}]")  # lfd-bench's reader too
        assert hp["replay_buffer_class"] is DemoReplayBuffer
        assert hp["replay_buffer_kwargs"] == {"demo_fraction": 0.5}  # RLPD
        ((name, kwargs),) = (next(iter(item.items())) for item in entry["callback"])
        assert name == CALLBACK and _named(entry["callback"][0])[0] is AddDemonstrations
        assert kwargs == {"n_demos": 10, "demo_seed": 0, "shaping": "none", "mode": "potential"}
        shaping = [item for item in entry["env_wrapper"] if "baselines.sb3.DemoShaping" in item]
        ((_, relabel),) = (next(iter(item.items())) for item in shaping)
        assert (kwargs["shaping"], kwargs["mode"]) == (relabel["shaping"], relabel["mode"])


def test_the_callback_fills_the_buffer_when_learn_starts() -> None:
    """Made from the yml entry as rl-zoo3 makes it, the model's DemoReplayBuffer holds exactly
    :func:`demo_transitions` of the callback's demonstrations from the first step on, and half
    of every batch comes from them."""
    entry = _table("sac_demo.yml")[TASK]
    ((name, kwargs),) = (next(iter(item.items())) for item in entry["callback"])
    callback = [{name: {**kwargs, "n_demos": 2}}]  # two of the entry's ten, for time
    model, (add,) = _zoo_model(
        entry, callback=callback, learning_starts=10, batch_size=8, buffer_size=200
    )
    buffer = model.replay_buffer
    assert isinstance(buffer, DemoReplayBuffer) and buffer.demo_fraction == 0.5
    assert isinstance(add, AddDemonstrations) and buffer.demos is None
    seen: dict[str, np.ndarray] = {}
    batches: list[np.ndarray] = []
    original = buffer.sample

    def sample(batch_size: int, env: object = None) -> object:
        out = original(batch_size, env)
        batches.append(out.observations.numpy())
        return out

    buffer.sample = sample

    class Check(BaseCallback):
        def _on_step(self) -> bool:
            if not seen:
                demos = self.model.replay_buffer.demos
                for key in ("observations", "next_observations", "actions", "rewards"):
                    seen[key] = getattr(demos, key)[: demos.size(), 0].copy()
            return True

    model.learn(total_timesteps=50, callback=[add, Check()])
    env = DemoShaping(gym.make(TASK), "none", mode="potential", gamma=0.99)
    expected = demo_transitions(action_demos(TASK, 2, seed=0, condition="learner"), env)
    env.close()
    n = len(expected["rewards"])
    assert n > 0 and add.n_transitions == n == len(seen["observations"])
    np.testing.assert_array_equal(seen["observations"], expected["obs"])
    np.testing.assert_array_equal(seen["next_observations"], expected["next_obs"])
    np.testing.assert_array_equal(seen["rewards"], expected["rewards"])
    scaled = model.policy.scale_action(expected["actions"].reshape(n, -1))
    np.testing.assert_allclose(seen["actions"], scaled, rtol=1e-6)
    assert len(batches) == 50 - 10  # a gradient step per step after learning_starts
    demo_rows = {tuple(o) for o in expected["obs"]}
    for batch in batches:
        assert sum(tuple(o) in demo_rows for o in batch) >= 4  # half of 8
    assert buffer.size() == 50  # the online part, apart from the demonstrations


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"replay_buffer_class": None}, r"^replay_buffer_class: the model's replay buffer is a "
         r"ReplayBuffer, not a DemoReplayBuffer"),
        ({"env_id": "lfd_gym/WalkJoint-v0"}, r"^env_id: 'lfd_gym/WalkJoint-v0', but the model "
         r"trains on 'lfd_gym/SitUpJoint-v0'"),
        ({"shaping": "euclidean"}, r"^shaping: .* shaping='euclidean', but the training env's "
         r"DemoShaping has 'none'"),
    ],
)  # fmt: skip
def test_the_callback_refuses_what_would_not_fill_the_buffer_right(change, message) -> None:
    """A plain ReplayBuffer (no ``replay_buffer_class``), another task or another shaping than
    the training env's: a ValueError naming the argument, before any demonstration is made."""
    entry = _table("sac_demo.yml")[TASK]
    ((name, kwargs),) = (next(iter(item.items())) for item in entry["callback"])
    overrides: dict[str, Any] = {"buffer_size": 100}
    if "replay_buffer_class" in change:
        overrides.update(replay_buffer_class=None, replay_buffer_kwargs=None)
    else:
        overrides["callback"] = [{name: {**kwargs, **change}}]
    model, (add,) = _zoo_model(entry, **overrides)
    assert isinstance(model.replay_buffer, DemoReplayBuffer) != ("replay_buffer_class" in change)
    with pytest.raises(ValueError, match=message):
        model.learn(total_timesteps=10, callback=add)
    assert add.n_transitions is None and model.num_timesteps == 0


@pytest.mark.slow
def test_rl_zoo3_trains_sac_demo_with_our_yml(tmp_path) -> None:
    """``python -m rl_zoo3.train --algo sac ... --conf-file sac_demo.yml`` (in a subprocess, as
    users run it: importing rl_zoo3 patches Gymnasium's TimeLimit for the whole process) trains,
    and the replay buffer it saves holds the entry's ten demonstrations beside its own steps."""
    if importlib.util.find_spec("rl_zoo3") is None:
        pytest.skip("rl-zoo3 is not installed (pip install 'lfd-gym[zoo]')")
    cmd = [sys.executable, "-m", "rl_zoo3.train", "--algo", "sac", "--env", TASK,
           "--gym-packages", "lfd_gym", "--conf-file", "baselines/hyperparams/sac_demo.yml",
           "-n", "200", "--log-folder", str(tmp_path), "--seed", "0", "--eval-freq", "-1",
           "--save-replay-buffer", "-params", "learning_starts:100", "batch_size:16",
           "buffer_size:1000"]  # fmt: skip
    env = {**os.environ, "PYTHONPATH": REPO}
    out = subprocess.run(cmd, cwd=REPO, env=env, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-3000:]
    found = [os.path.join(d, f) for d, _, files in os.walk(tmp_path) for f in files]
    assert any(f.endswith(".zip") for f in found), found
    (path,) = [f for f in found if os.path.basename(f) == "replay_buffer.pkl"]
    from stable_baselines3.common.save_util import load_from_pkl

    buffer = load_from_pkl(path)
    assert isinstance(buffer, DemoReplayBuffer) and buffer.demo_fraction == 0.5
    assert buffer.size() == 200  # rl-zoo3's own steps
    shaped = DemoShaping(gym.make(TASK), "none", mode="potential", gamma=0.99)
    expected = demo_transitions(action_demos(TASK, 10, seed=0, condition="learner"), shaped)
    shaped.close()
    n = len(expected["rewards"])
    assert n == 10 * 60 and buffer.demos is not None and buffer.demos.size() == n
    np.testing.assert_array_equal(buffer.demos.observations[:n, 0], expected["obs"])
    np.testing.assert_array_equal(buffer.demos.rewards[:n, 0], expected["rewards"])
    # SitUpJoint-v0's actions are in [-1, 1]: scale_action leaves them as they are (float32)
    np.testing.assert_allclose(buffer.demos.actions[:n, 0], expected["actions"], atol=1e-6)
