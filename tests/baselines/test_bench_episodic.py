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
from baselines.bench.episodic import (
    EpisodicSearch,
    OpenLoopDMP,
    check_kwargs,
    pad_rollouts,
    run_episode,
)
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


class _Cliff(_Tracking):
    """``_Tracking`` with a cliff: an action with a_0 > 0.4 terminates the episode (a fall,
    no success); every step costs at least a little, so under the absorbing rule a fall that
    stops the costs early would be the best thing a roll-out can do."""

    def step(self, action: np.ndarray) -> tuple:
        obs, reward, _, truncated, info = super().step(action)
        fell = bool(action[0] > 0.4)
        return obs, reward - 1.0, fell, truncated and not fell, info


def test_pad_rollouts_scores_a_failed_rollouts_missing_steps_at_the_batchs_worst():
    rewards = [np.full(3, -1.0), np.array([-1.0, -2.0, -0.5, -1.0, -1.0]), np.full(2, -0.1)]
    padded = pad_rollouts(rewards, [True, False, False], horizon=5)
    assert padded.shape == (3, 5)
    assert padded[0].tolist() == [-1.0, -1.0, -1.0, -2.0, -2.0]  # min over the whole batch
    assert padded[2].tolist() == [-0.1, -0.1, 0.0, 0.0, 0.0]  # truncated or succeeded: 0
    assert pad_rollouts(rewards, [True, False, False], 5, "absorbing")[0, 3:].tolist() == [0, 0]
    # rewards that are all positive: a failure's missing steps score 0, never a positive reward
    assert pad_rollouts([np.ones(2), np.ones(4)], [True, False], 4)[0].tolist() == [1, 1, 0, 0]
    with pytest.raises(ValueError, match="early_end must be one of"):
        pad_rollouts(rewards, None, 5, "zero")
    with pytest.raises(ValueError, match="one flag per roll-out"):
        pad_rollouts(rewards, [True], 5)
    with pytest.raises(ValueError, match=r"rewards\[1\] has 5 steps, more than the horizon 4"):
        pad_rollouts(rewards, None, 4)


def test_a_fall_does_not_outscore_continuing_in_the_update():
    """Two roll-outs, the same costs per step until one falls off the cliff at step 3: under
    ``early_end="worst"`` PI² and REPS weight the one that went on more; under the old absorbing
    rule (0 after the end) the fall wins (the bug the rule fixes)."""
    env = _Cliff()
    fall = np.zeros((HORIZON, 2), np.float32)
    fall[3:, 0] = 1.0
    stay = np.zeros((HORIZON, 2), np.float32)
    a, b = run_episode(env, fall, seed=0), run_episode(env, stay, seed=0)
    assert a.failed and len(a.rewards) == 4 and not b.failed and len(b.rewards) == HORIZON
    for rule, fall_wins in (("worst", False), ("absorbing", True)):
        padded = pad_rollouts([a.rewards, b.rewards], [a.failed, b.failed], HORIZON, rule)
        assert bool(padded[0].sum() > padded[1].sum()) is fall_wins, rule
    demo = np.zeros((HORIZON, 2), np.float32)  # the noise takes some roll-outs off the cliff
    for name in ("pi2", "reps"):
        for rule in ("worst", "absorbing"):
            kw = {"n_rollouts": 6, "early_end": rule, "noise_std": 0.3, "init": "demo"}
            search = EpisodicSearch(name, env.action_space, HORIZON, kw, seed=0, demo_actions=demo)
            batch = search.ask()
            outs = [run_episode(env, x, seed=0) for x in batch]
            fell = np.array([o.failed for o in outs])
            assert 0 < fell.sum() < len(fell), (name, fell)  # some of each at this seed
            before = search.mean_actions()
            search.tell([o.rewards for o in outs], fell.tolist())
            step = search.mean_actions() - before
            towards = batch[fell].mean(axis=0) - batch[~fell].mean(axis=0)
            # the mean moves towards the falling roll-outs' actions only under "absorbing"
            assert bool((step * towards).sum() > 0) is (rule == "absorbing"), (name, rule)


def test_early_end_is_a_checked_kwarg_and_part_of_every_episodic_cells_key():
    assert check_kwargs("pi2", {})["early_end"] == "worst"
    with pytest.raises(ValueError, match="early_end must be one of"):
        check_kwargs("reps", {"early_end": "zero"})
    cells = expand(load_config(TINY))
    assert {c.learner_kwargs["early_end"] for c in cells} == {"worst"}


def _recorded(mode, name: str, episode: int = 0) -> np.ndarray:
    """The actions the exploit suite's scripted policy ``name`` takes on ``mode``'s first reset."""
    import zlib

    from lfd_gym import exploits

    policy = next(p for p in (*exploits.REFERENCES, *exploits.EXPLOITS) if p.name == name)
    reset_seed, demo = exploits._demonstrations(mode, episode + 1, 0, "learner")[episode]
    env = gym.make(mode.env_id, **dict(mode.kwargs))
    rng = np.random.default_rng([0, episode, zlib.crc32(name.encode())])
    act = policy.make(exploits.Episode(env, mode, reset_seed, demo.astype(np.float32), rng))
    obs, info = env.reset(seed=reset_seed)
    actions, done, t = [], False, 0
    while not done:
        a = act(obs, info, t)
        obs, _, terminated, truncated, info = env.step(a)
        actions.append(a)
        done, t = terminated or truncated, t + 1
    env.close()
    out = np.zeros((env.spec.max_episode_steps, *env.action_space.shape), np.float32)
    out[: len(actions)] = actions
    return out, reset_seed


@pytest.mark.slow
def test_knocking_the_box_off_does_not_outscore_reaching_for_the_episodic_learners():
    """BoxLift-v0 grasp (a negative reach term per step): the exploit suite's "push off to the
    left" knocks the box off the table after ~50 steps on this reset (return about -20), a
    reach that then stops costs about -84 over the 400 steps. Under the absorbing rule the fall
    is the better roll-out (the issue's finding); under ``"worst"`` it is below continuing."""
    from lfd_gym.exploits import modes_of

    mode = next(m for m in modes_of("lfd_gym/BoxLift-v0") if m.name == "grasp")
    env = gym.make(mode.env_id, **dict(mode.kwargs))
    horizon = env.spec.max_episode_steps
    outs = {}
    for name in ("push off to the left", "reach and stop"):
        actions, reset_seed = _recorded(mode, name, episode=2)
        outs[name] = run_episode(env, actions, seed=reset_seed)
    env.close()
    fell, reach = outs["push off to the left"], outs["reach and stop"]
    assert fell.failed and len(fell.rewards) < horizon // 4
    assert not reach.failed and len(reach.rewards) == horizon
    rewards, failed = [fell.rewards, reach.rewards], [fell.failed, reach.failed]
    worst = pad_rollouts(rewards, failed, horizon, "worst").sum(axis=1)
    absorbing = pad_rollouts(rewards, failed, horizon, "absorbing").sum(axis=1)
    assert absorbing[0] > absorbing[1]  # the old rule: knocking the box off wins
    assert worst[0] < worst[1]
