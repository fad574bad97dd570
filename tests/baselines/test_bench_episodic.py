"""PI² and REPS as learners of the ``lfd-bench`` grid: the open-loop DMP policy, the search loop
on a toy env with a known optimum, tiny cells end to end, seeding, config errors."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from baselines.bench import configs
from baselines.bench.cells import run_cell
from baselines.bench.cli import main
from baselines.bench.config import ConfigError, expand, load_config
from baselines.bench.episodic import EpisodicSearch, OpenLoopDMP, check_kwargs, run_episode
from baselines.bench.runner import run
from baselines.bench.store import Store

HORIZON = 30


class _Tracking(gym.Env):
    """Reward −‖a_t − target_t‖², target_t = (0.5 sin(2π t / H), −0.3): optimum return 0."""

    observation_space = gym.spaces.Box(-1.0, 1.0, (1,), dtype=np.float32)
    action_space = gym.spaces.Box(-1.0, 1.0, (2,), dtype=np.float32)

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple:
        super().reset(seed=seed)
        self.t = 0
        return np.zeros(1, np.float32), {}

    def step(self, action: np.ndarray) -> tuple:
        assert self.action_space.contains(action)
        self.t += 1
        target = np.array([0.5 * np.sin(2 * np.pi * self.t / HORIZON), -0.3])
        reward = -float(((action - target) ** 2).sum())
        return np.zeros(1, np.float32), reward, False, self.t >= HORIZON, {"is_success": False}


def _mean_return(search: EpisodicSearch, env: gym.Env) -> float:
    return float(run_episode(env, search.mean_actions(), seed=0)[0].sum())


@pytest.mark.parametrize("name", ["pi2", "reps"])
def test_policy_search_approaches_a_known_optimum(name):
    env = _Tracking()
    search = EpisodicSearch(name, env.action_space, HORIZON, {}, seed=0)
    start = _mean_return(search, env)
    assert start < -3.0  # the neutral action is far from the target
    for it in range(20):
        batch = search.ask()
        assert batch.shape == (search.n_rollouts, HORIZON, 2)
        search.tell([run_episode(env, a, seed=it)[0] for a in batch])
    end = _mean_return(search, env)
    assert end > 0.2 * start  # at least 80 % of the gap to the optimum closed


def test_pi2_noise_anneals_and_an_early_end_costs_nothing_after_it():
    env = _Tracking()
    search = EpisodicSearch("pi2", env.action_space, HORIZON, {"noise_decay": 0.5}, seed=1)
    batch = search.ask()
    search.tell([np.full(5 + k, -1.0) for k in range(len(batch))])  # roll-outs of 5..14 steps
    assert search._pi2.noise_std == pytest.approx(0.25)
    with pytest.raises(ValueError, match="n_rollouts = 10"):
        search.ask()
        search.tell([np.zeros(HORIZON)])


def test_open_loop_policy_squashes_instead_of_clipping():
    space = gym.spaces.Box(np.float32([-1.0, 0.0]), np.float32([1.0, 4.0]), dtype=np.float32)
    policy = OpenLoopDMP(space, horizon=40, n_basis=6)
    assert policy.shape == (2, 7) and policy.X.shape == (40, 7)
    assert np.allclose(np.abs(policy.X).max(axis=0), 1.0)  # parameters in path units
    neutral = policy.actions(np.zeros(policy.shape))
    assert np.allclose(neutral, [0.0, 2.0])  # tanh(0): the centre of the box
    rng = np.random.default_rng(0)
    big = policy.actions(50.0 * rng.standard_normal((3, *policy.shape)))
    assert big.shape == (3, 40, 2) and big.dtype == np.float32
    assert all(space.contains(a) for a in big.reshape(-1, 2))
    # the goal parameter moves the end of the path; the forcing weights mostly the middle
    goal = np.zeros(policy.shape)
    goal[:, -1] = 1.0
    assert np.allclose(
        policy.actions(goal)[-1], [np.tanh(1.0), 2.0 + 2.0 * np.tanh(1.0)], atol=0.02
    )
    with pytest.raises(ValueError, match="Box action space, not Discrete"):
        OpenLoopDMP(gym.spaces.Discrete(3), horizon=10)
    with pytest.raises(ValueError, match="horizon"):
        OpenLoopDMP(space, horizon=1)


TINY = {
    "experiment": "episodic",
    "tasks": [{"id": "lfd_gym/SitUpJoint-v0"}, {"id": "lfd_gym/SitUp-v0"}],
    "shapings": [{"name": "none"}],
    # one iteration each (10 roll-outs x 60 steps) and the start of a second, from θ = 0 (the
    # search's mechanics; the demo start is tested in test_bench_init_demo.py)
    "learners": [{"name": "pi2", "steps": 700, "kwargs": {"init": "zero"}},
                 {"name": "reps", "steps": 700, "kwargs": {"n_rollouts": 10, "init": "zero"}}],
    "seeds": 1,
    "evaluation": {"episodes": 1, "points": 1},
}  # fmt: skip


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    path = tmp_path_factory.mktemp("episodic") / "s.sqlite"
    with Store(path) as store:
        summary = run(load_config(TINY), store, workers=1, quiet=True)
        return summary, store.frame("episodic")


def test_tiny_cells_run_improve_and_skip_discrete_ids(tiny):
    summary, df = tiny
    assert (summary["done"], summary["skipped"], summary["failed"]) == (2, 2, 0)
    skipped = df[df.status == "skipped"]
    assert set(skipped.task) == {"lfd_gym/SitUp-v0"}
    assert set(skipped.reason) == {
        "PI2 (open-loop DMP policy) needs a Box action space, not Discrete",
        "REPS (open-loop DMP policy) needs a Box action space, not Discrete",
    }
    for r in df[df.status == "done"].itertuples():
        assert [p[0] for p in r.curve] == [0, 700]
        assert r.metrics["iterations"] == 1
        assert 700 <= r.metrics["train_steps"] < 700 + 60  # the running episode finishes
        assert r.metrics["train_episodes"] == r.metrics["train_steps"] // 60
        # one update of the mean already raises the unshaped evaluation return
        assert r.curve[1][2] > r.curve[0][2] + 5.0, r.learner


def test_same_seed_gives_the_same_curve_and_seeds_differ(tiny):
    _, df = tiny
    cell = next(c for c in expand(load_config(TINY)) if c.learner == "reps" and "Joint" in c.task)
    again = run_cell({"cell": cell, "reference": None})
    stored = df[df.key == cell.key].iloc[0]
    assert again["status"] == "done"
    assert again["curve"] == stored.curve
    from baselines.bench.cells import TIMING_METRICS as drop  # the machine, not the learning

    assert {k: v for k, v in again["metrics"].items() if k not in drop} == {
        k: v for k, v in stored.metrics.items() if k not in drop
    }
    other = run_cell({"cell": type(cell)(**{**cell.__dict__, "seed": 1}), "reference": None})
    assert other["curve"][0] == again["curve"][0]  # same start, same evaluation seeds
    assert other["curve"][1] != again["curve"][1]  # different exploration


@pytest.mark.parametrize(
    ("learner", "kwargs", "message"),
    [
        ("pi2", {"sigma": 1.0}, "pi2 takes no kwargs ['sigma']"),
        ("reps", {"h": 10.0}, "reps takes no kwargs ['h']"),
        ("pi2", {"noise_std": -1.0}, "pi2 kwarg noise_std must be a finite number > 0"),
        ("pi2", {"noise_decay": 1.5}, "pi2 kwarg noise_decay must be a number in (0, 1]"),
        ("reps", {"n_rollouts": 1}, "reps kwarg n_rollouts must be an int >= 2"),
        ("reps", {"epsilon": "big"}, "reps kwarg epsilon must be a finite number"),
    ],
)
def test_bad_kwargs_name_the_key(learner, kwargs, message):
    config = {**TINY, "learners": [{"name": learner, "steps": 100, "kwargs": kwargs}]}
    with pytest.raises(ConfigError) as err:
        load_config(config)
    assert "learners.0" in str(err.value) and message in str(err.value)
    assert check_kwargs(learner, {})["n_basis"] == 10


def test_list_shows_the_episodic_learners(tmp_path, capsys):
    assert main(["list", "--store", str(tmp_path / "s.sqlite")]) == 0
    out = capsys.readouterr().out
    lines = {line.split()[0] for line in out.splitlines() if line.startswith("  ")}
    assert {"pi2", "reps"} <= lines


def test_the_leaderboard_runs_both_starts_on_the_box_ids():
    """The headline tier (leaderboard.yaml): PI² and REPS on the joint humanoid ids started from
    θ = 0 with every shaping in both modes (started from the demonstration the sit-up is at the
    ceiling, and a shaping cannot show), and started from the demonstration unshaped; on the
    apple both starts unshaped; PI² on the box lift, from the demonstrations, with PTS-LCS and
    the phase likelihood in the paper's form (its cost); the Discrete ids are listed (unshaped)
    so that the report gives the reason."""
    import lfd_gym

    config = load_config(configs.path("leaderboard"))
    cells = expand(config)
    shapings = {s.name for s in config.shapings}
    joint = ("lfd_gym/SitUpJoint-v0", "lfd_gym/WalkJoint-v0")
    for learner in ("pi2", "reps"):
        mine = [c for c in cells if c.learner == learner]
        for task in joint:
            zero = [c for c in mine if c.task == task and c.learner_kwargs["init"] == "zero"]
            assert {c.shaping for c in zero} == shapings
            assert {c.mode for c in zero if c.shaping != "none"} == {"paper", "potential"}
            demo = [c for c in mine if c.task == task and c.learner_kwargs["init"] == "demo"]
            assert {c.shaping for c in demo} == {"none"} and len(demo) == 10
        apple = [c for c in mine if c.task == "lfd_gym/AppleReach-v0"]
        assert {(c.shaping, c.learner_kwargs["init"]) for c in apple} == {
            ("none", "demo"),
            ("none", "zero"),
        }
        assert len({c.seed for c in mine}) == 10
    box = [c for c in cells if c.task == "lfd_gym/BoxLift-v0" and c.learner == "pi2"]
    assert {c.shaping for c in box} == {"none", "pts-lcs", "phase-likelihood"} and len(box) == 30
    assert {c.learner_kwargs["init"] for c in box} == {"demo"}
    assert {c.mode for c in box if c.shaping != "none"} == {"paper"}
    keyframe = [
        c for c in cells if c.learner == "pi2" and c.task in ("lfd_gym/SitUp-v0", "lfd_gym/Walk-v0")
    ]
    assert {c.shaping for c in keyframe} == {"none"}
    assert set(lfd_gym.ENV_IDS) == {c.task for c in cells if c.learner == "pi2"}


def test_open_loop_policy_counts_its_own_steps_without_step_index():
    """The kept PI²/REPS policy (what the site films): action t at the t-th call of a fresh copy,
    ``info["step_index"]`` when the env gives it, the last action past the horizon."""
    from baselines.bench.cells import OpenLoopPolicy

    actions = np.arange(6, dtype=float).reshape(3, 2)
    policy = OpenLoopPolicy(actions)
    got = [policy(None, {}) for _ in range(4)]
    np.testing.assert_array_equal(np.array(got), actions[[0, 1, 2, 2]])
    fresh = policy.fresh()
    np.testing.assert_array_equal(fresh(None, {}), actions[0])
    np.testing.assert_array_equal(fresh(None, {"step_index": 2}), actions[2])
