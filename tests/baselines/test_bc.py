"""Behaviour cloning (baselines.bc) and SAC with demonstrations (baselines.demo_replay), and both
through the runner (issue 20, items 3, 4 and 6)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import lfd_gym  # noqa: F401
from baselines.bc import BehaviourCloning, demo_pairs
from lfd_gym.demos import Demo, DemoSet, collect

BOX = "lfd_gym/BoxLift-v0"
SITUP_JOINT = "lfd_gym/SitUpJoint-v0"
#: BC's training error bound on the demonstrated pairs: MSE below 1 % of the actions' variance.
MSE_FRACTION = 0.01


def _demo(obs: np.ndarray, actions: np.ndarray, seed: int = 0) -> Demo:
    n = len(actions)
    return Demo(
        full_trace=np.zeros((n + 1, 1)),
        step_lengths=np.ones(n + 1, dtype=np.int64),
        segment=(0, n + 1),
        actions=actions,
        observations=obs,
        rewards=np.zeros(n),
        terminated=False,
        truncated=True,
        success=False,
        seed=seed,
    )


def _synthetic(n_episodes: int = 3, n_steps: int = 40, seed: int = 0) -> DemoSet:
    """Discrete demonstrations whose action is the argmax of the first 3 observation entries."""
    rng = np.random.default_rng(seed)
    demos = []
    for i in range(n_episodes):
        obs = rng.normal(size=(n_steps + 1, 5))
        demos.append(_demo(obs, np.argmax(obs[:-1, :3], axis=1), seed=i))
    return DemoSet("synthetic", {}, ("s",), 0.01, demos)


@pytest.fixture(scope="module")
def box_demos() -> DemoSet:
    """Two demonstrations of the box teacher, which acts in the action space (impedance
    targets); its physics is the learner's (``supported`` only adds the teacher)."""
    return collect(BOX, 2, 0, supported=True)


@pytest.mark.slow
def test_bc_reproduces_box_teacher_actions(box_demos: DemoSet) -> None:
    env = gym.make(BOX)
    obs, actions = demo_pairs(box_demos, env.observation_space, env.action_space)
    bc = BehaviourCloning(
        box_demos, env.observation_space, env.action_space, seed=0, hidden=(64, 64)
    )
    untrained = np.mean([(bc.predict(o) - a) ** 2 for o, a in zip(obs, actions, strict=True)])
    bc.train(400)
    predicted = np.array([bc.predict(o) for o in obs])
    mse = float(np.mean((predicted - actions) ** 2))
    assert mse < MSE_FRACTION * float(actions.var()), (mse, actions.var())
    assert mse < 0.1 * untrained
    assert bc.training_loss() == pytest.approx(mse, rel=0.05, abs=1e-6)  # nothing clipped here
    env.close()


def test_bc_classifies_discrete_actions() -> None:
    demos = _synthetic()
    space = gym.spaces.Box(-np.inf, np.inf, (5,))
    bc = BehaviourCloning(demos, space, gym.spaces.Discrete(3), seed=0, hidden=(32,), batch_size=64)
    bc.train(300)
    obs, actions = demo_pairs(demos, space, gym.spaces.Discrete(3))
    accuracy = np.mean([bc(o, {}) == a for o, a in zip(obs, actions, strict=True)])
    assert accuracy >= 0.95
    assert isinstance(bc.predict(obs[0]), int)


def test_bc_is_seeded() -> None:
    space, actions = gym.spaces.Box(-np.inf, np.inf, (5,)), gym.spaces.Discrete(3)
    losses = []
    for _ in range(2):
        bc = BehaviourCloning(_synthetic(), space, actions, seed=3, hidden=(8,))
        losses.append(bc.train(20))
    assert losses[0] == losses[1]


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ("empty", "demos is empty"),
        ("shape", r"demos\[1\].actions has shape \(40, 2\)"),
        ("nan_action", r"demos\[0\].actions holds NaN"),
        ("nan_obs", r"demos\[2\].observations holds NaN"),
        ("obs_shape", r"demos\[0\].observations has shape \(40, 5\)"),
        ("out_of_range", r"demos\[0\].actions\[0\] = .*3.* is not in the action space"),
    ],
)
def test_bad_demonstrations_are_named(change: str, message: str) -> None:
    demos = _synthetic()
    space, discrete = gym.spaces.Box(-np.inf, np.inf, (5,)), gym.spaces.Discrete(3)
    box = gym.spaces.Box(-1.0, 1.0, (2,))
    action_space = discrete
    if change == "empty":
        demos.demos = []
    elif change == "shape":  # Box demonstrations of another width
        action_space = gym.spaces.Box(-1.0, 1.0, (3,))
        for d in demos:
            d.actions = np.zeros((40, 3))
        demos[1].actions = np.zeros((40, 2))
    elif change == "nan_action":
        action_space = box
        for d in demos:
            d.actions = np.zeros((40, 2))
        demos[0].actions[7, 1] = np.nan
    elif change == "nan_obs":
        demos[2].observations[3, 0] = np.nan
    elif change == "obs_shape":
        demos[0].observations = demos[0].observations[:-1]
    elif change == "out_of_range":
        demos[0].actions[0] = 3
    with pytest.raises(ValueError, match=message):
        demo_pairs(demos, space, action_space)
    with pytest.raises(ValueError, match=message):
        BehaviourCloning(demos, space, action_space, seed=0)


def test_sac_demo_keeps_relabelled_demonstrations_in_its_buffer() -> None:
    """The demonstration transitions are in SAC's replay buffer once ``learn`` has started and
    make up half of every training batch (RLPD's symmetric sampling), with the env's rewards."""
    from stable_baselines3.common.callbacks import BaseCallback

    from baselines.demo_replay import DemoReplayBuffer, add_demonstrations, demo_transitions
    from baselines.sb3 import make_model

    demos = collect(SITUP_JOINT, 2, 0, supported=True)
    model = make_model(
        "sac-demo", SITUP_JOINT, seed=0,
        overrides={"learning_starts": 10, "batch_size": 8, "demo_fraction": 0.5},
    )  # fmt: skip
    assert isinstance(model.replay_buffer, DemoReplayBuffer)
    env = gym.make(SITUP_JOINT)
    n = add_demonstrations(model, demos, env)
    expected = demo_transitions(demos, env)
    assert n == sum(d.n_steps for d in demos) == len(expected["rewards"])
    env.reset(seed=demos[0].seed)  # the rewards are the learner's env's, not the recorded ones
    rewards = [env.step(a)[1] for a in demos[0].actions]
    np.testing.assert_allclose(expected["rewards"][: demos[0].n_steps], rewards, rtol=1e-6)
    batches = []
    original = model.replay_buffer.sample

    def sample(batch_size: int, env: object = None) -> object:
        out = original(batch_size, env)
        batches.append(out.observations.numpy())
        return out

    model.replay_buffer.sample = sample
    seen = {}

    class Check(BaseCallback):
        def _on_step(self) -> bool:
            if "first" not in seen:
                buf = self.model.replay_buffer.demos
                seen["first"] = buf.observations[: buf.size(), 0].copy()
            return True

    model.learn(total_timesteps=20, callback=Check())
    np.testing.assert_allclose(seen["first"], expected["obs"])  # in the buffer from the start
    demo_rows = {tuple(o) for o in expected["obs"]}
    assert batches, "SAC took no gradient step"
    for batch in batches:
        assert sum(tuple(o) in demo_rows for o in batch) >= 4  # half of 8
    env.close()


def test_sac_demo_needs_its_buffer() -> None:
    from baselines.demo_replay import add_demonstrations
    from baselines.sb3 import make_model

    model = make_model("sac", SITUP_JOINT, seed=0)
    with pytest.raises(ValueError, match="not a DemoReplayBuffer"):
        add_demonstrations(model, collect(SITUP_JOINT, 1, 0), gym.make(SITUP_JOINT))


def test_bench_config_validates_demo_learners() -> None:
    from baselines.bench.config import ConfigError, load_config

    base = {"experiment": "t", "tasks": [{"id": SITUP_JOINT}], "shapings": [{"name": "none"}]}
    load_config({**base, "learners": [{"name": "bc", "steps": 10, "kwargs": {"lr": 1e-3}}]})
    load_config({**base, "learners": [{"name": "sac-demo", "steps": 10}]})
    with pytest.raises(ConfigError, match="bc takes no kwargs"):
        load_config({**base, "learners": [{"name": "bc", "steps": 10, "kwargs": {"x": 1}}]})
    with pytest.raises(ConfigError, match=r"demo_fraction must be a number in \[0, 1\]"):
        bad = {"name": "sac-demo", "steps": 10, "kwargs": {"demo_fraction": 2}}
        load_config({**base, "learners": [bad]})


@pytest.mark.parametrize("learner", ["bc", "sac-demo"])
def test_demo_learners_run_through_run_cell(learner: str, monkeypatch: pytest.MonkeyPatch) -> None:
    from baselines.bench import cells
    from baselines.bench.config import expand, load_config

    demos = collect(SITUP_JOINT, 2, 0, supported=True)
    monkeypatch.setattr(cells, "action_demos", lambda task, n, seed: demos)
    config = load_config(
        {
            "experiment": "t",
            "tasks": [{"id": SITUP_JOINT}],
            "shapings": [{"name": "none"}, {"name": "euclidean", "modes": ["potential"]}],
            "learners": [{"name": learner, "steps": 20, "kwargs": {"learning_starts": 5,
                          "batch_size": 8} if learner == "sac-demo" else {"hidden": [16]}}],
            "seeds": [0],
            "evaluation": {"episodes": 1, "points": 2},
        }
    )  # fmt: skip
    cell, shaped = expand(config)
    space = gym.make(SITUP_JOINT).action_space
    assert cells.applicability(cell, space, False) is None
    row = cells.run_cell({"cell": cell, "reference": None})
    assert row["status"] == "done", row.get("traceback")
    assert [c[0] for c in row["curve"]] == [0, 10, 20]
    if learner == "bc":
        assert row["metrics"]["train_steps"] == 0  # no environment step
        assert row["metrics"]["gradient_steps"] == 20
        assert "shaping none only" in cells.applicability(shaped, space, False)
    else:
        assert row["metrics"]["demo_transitions"] == sum(d.n_steps for d in demos)
        assert row["metrics"]["train_steps"] == 20
        assert cells.applicability(shaped, space, False) is None


def test_report_labels_rows_by_demonstration_use() -> None:
    import pandas as pd

    from baselines.bench.report import _condition, summarise

    assert _condition("none", "paper", "sac-demo") == "replay"
    assert _condition("euclidean", "potential", "sac-demo") == "replay + euclidean [potential]"
    assert _condition("none", "paper", "bc") == "bc"
    assert _condition("euclidean", "potential", "sac") == "euclidean [potential]"
    rows = []
    for learner, condition, scores in [
        ("sac", "none", [0.0] * 4),
        ("sac-demo", "replay", [1.0] * 4),
        ("ppo", "none", [1.0] * 4),
        ("bc", "bc", [0.0] * 4),
    ]:
        for seed, s in enumerate(scores):
            rows.append(
                {"task": "t", "learner": learner, "condition": condition, "seed": seed,
                 "score": s, "success_rate": s, "return": s, "auc": s, "train_episodes": 0,
                 "steps_to_first_success": np.nan, "wall_time_s": 1.0, "cpu_time_s": 1.0,
                 "score_random": np.nan, "score_teacher": np.nan}
            )  # fmt: skip
    table = summarise(pd.DataFrame(rows), reps=50).set_index("learner")
    assert table.loc["sac-demo", "poi"] == 1.0  # over sac's none
    assert table.loc["bc", "poi"] == 0.5  # over sac's none, the first of (sac, ppo) present
    table = summarise(pd.DataFrame([r for r in rows if r["learner"] != "sac"]), reps=50)
    assert table.set_index("learner").loc["bc", "poi"] == 0.0  # over ppo's none


def test_report_lists_the_cells_not_run_yet() -> None:
    from baselines.bench.config import expand, load_config
    from baselines.bench.report import not_run

    raw = {
        "experiment": "t", "tasks": [{"id": SITUP_JOINT}], "shapings": [{"name": "none"}],
        "learners": [{"name": "sac-demo", "steps": 10}, {"name": "bc", "steps": 10}],
        "seeds": [0, 1],
    }  # fmt: skip
    config = load_config(raw)
    keys = {c.key for c in expand(config)}
    assert not_run(config.model_dump(), keys).empty
    missing = not_run(config.model_dump(), set(list(keys)[:1]))
    assert len(missing) == 3
    assert set(missing.condition) <= {"replay", "bc"}
    assert not_run({}, set()).empty
