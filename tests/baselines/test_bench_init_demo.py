"""Demo-started PI²/REPS (``init: demo``) and the apple task's shaping references (issue 20)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import lfd_gym  # noqa: F401
from baselines.bench.config import ConfigError, expand, load_config
from baselines.bench.episodic import EpisodicSearch, OpenLoopDMP
from baselines.bench.report import learner_label
from baselines.references import build_reference, supported_demonstrations
from lfd_gym.demos import action_demos

CONFIG = {
    "experiment": "init",
    "tasks": [{"id": "lfd_gym/SitUpJoint-v0"},
              {"id": "Hopper-v5", "reference": {"policy": {"learner": "ppo", "steps": 1000,
                                                           "seed": 0}, "n_demos": 3}}],
    "shapings": [{"name": "none"}],
    "learners": [{"name": "pi2", "steps": 600}, {"name": "reps", "steps": 600,
                                                  "kwargs": {"init": "zero"}}],
    "seeds": 2,
    "evaluation": {"episodes": 1, "points": 1},
    "reference": {"n_demos": 3},
}  # fmt: skip


def test_imitated_dmp_reproduces_a_smooth_action_path():
    """The apple paper's LfD phase in action space: a smooth demonstration within the box that
    starts at rest (a DMP starts with zero velocity) comes back from the imitated DMP (start
    fixed at the demonstration's, goal and forcing weights fitted) to a small fraction of its
    range."""
    space = gym.spaces.Box(-1.0, 1.0, (2,), np.float32)
    t = np.linspace(0.0, 1.0, 60)[:, None]
    reach = t**3 * (10.0 + t * (-15.0 + 6.0 * t))  # minimum jerk from rest to rest
    demo = np.array([0.1, -0.2]) + reach * np.array([0.5, -0.4]) + 0.3 * np.sin(np.pi * t) ** 4
    policy = OpenLoopDMP(space, horizon=60)
    theta = policy.imitate(demo)
    got = policy.actions(theta)
    assert np.abs(got - demo).max() < 0.05
    np.testing.assert_allclose(got[0], demo[0], atol=1e-6)  # the start is the demonstration's


@pytest.mark.parametrize("learner", ["pi2", "reps"])
def test_demo_start_is_the_imitated_dmp_and_nearer_the_demo_than_zero(learner):
    demo = np.asarray(action_demos("SitUpJoint-v0", 1, seed=0)[0].actions)
    space = gym.make("lfd_gym/SitUpJoint-v0").action_space
    search = EpisodicSearch(learner, space, 60, {"init": "demo"}, seed=0, demo_actions=demo)
    reference = OpenLoopDMP(space, 60)
    np.testing.assert_array_equal(search.theta, reference.imitate(demo))
    start = search.mean_actions()
    zero = EpisodicSearch(learner, space, 60, {"init": "zero"}, seed=0).mean_actions()
    err_demo = np.abs(start - demo).mean()
    assert err_demo < 0.25 * np.abs(zero - demo).mean()
    # every first roll-out explores around the imitated DMP, not around 0
    batch = search.ask()
    assert np.abs(batch.mean(axis=0) - start).mean() < np.abs(batch.mean(axis=0) - zero).mean()


def test_demo_start_needs_a_demonstration_and_a_known_init():
    space = gym.spaces.Box(-1.0, 1.0, (1,))
    with pytest.raises(ValueError, match="needs demo_actions"):
        EpisodicSearch("pi2", space, 10, {"init": "demo"}, seed=0)
    with pytest.raises(ValueError, match="init must be one of"):
        EpisodicSearch("pi2", space, 10, {"init": "bc"}, seed=0)
    with pytest.raises(ValueError, match=r"actions must have shape \(n_steps >= 1, 1\)"):
        OpenLoopDMP(space, 10).imitate(np.zeros((5, 3)))


def test_cells_name_their_start_and_rows_say_it():
    cells = expand(load_config(CONFIG))
    inits = {(c.task, c.learner): c.learner_kwargs["init"] for c in cells}
    assert inits[("lfd_gym/SitUpJoint-v0", "pi2")] == "demo"  # the default on an lfd-gym id
    assert inits[("Hopper-v5", "pi2")] == "zero"  # no action-space demonstrations there
    assert inits[("lfd_gym/SitUpJoint-v0", "reps")] == "zero"
    bad = {**CONFIG, "learners": [{"name": "pi2", "steps": 60, "kwargs": {"init": "bc"}}]}
    with pytest.raises(ConfigError, match="pi2 kwarg init must be one of"):
        load_config(bad)
    assert learner_label("pi2", {"learner_kwargs": {"init": "demo"}}) == "pi2 [init demo]"
    assert learner_label("pi2", {"learner_kwargs": {}}) == "pi2"  # a cell from before init
    assert learner_label("ppo", {"learner_kwargs": {"init": "demo"}}) == "ppo"
    # a setting other than the default is part of the row (two sigmas are two rows)
    small = {"learner_kwargs": {"init": "demo", "noise_std": 0.1}}
    assert learner_label("pi2", small) == "pi2 [init demo, noise_std=0.1]"
    default = {"learner_kwargs": {"init": "demo", "noise_std": 0.5, "h": 10.0}}
    assert learner_label("pi2", default) == "pi2 [init demo]"
    assert learner_label("reps", {"learner_kwargs": {"epsilon": 1.0}}) == "reps [epsilon=1.0]"
    worst = {"learner_kwargs": {"init": "demo", "early_end": "worst"}}  # the default rule
    assert learner_label("pi2", worst) == "pi2 [init demo]"
    old = {"learner_kwargs": {"init": "demo", "early_end": "absorbing"}}
    assert learner_label("pi2", old) == "pi2 [init demo, early_end=absorbing]"


@pytest.mark.slow
def test_apple_shaping_references_come_from_the_human_demonstrations():
    """AppleReach-v0 has no teacher in its physics; its references are the sensor traces of
    the human wrist paths replayed in the supported condition, so its shaping cells build."""
    ref = build_reference("lfd_gym/AppleReach-v0", 3, 0)
    assert ref["reason"] is None
    assert ref["reference"].shape[1] == 14  # the apple task's sensor channels
    assert all(np.isfinite(v) and v > 0 for v in ref["scales"].values())
    assert "human wrist path" in ref["info"]["demonstrations"]
    demos = supported_demonstrations("lfd_gym/AppleReach-v0", 3, 0)
    assert demos.env_kwargs == {"supported": True}
    assert supported_demonstrations("Hopper-v5", 3, 0) is None
    from baselines.sb3 import DemoShaping

    env = DemoShaping(
        gym.make("lfd_gym/AppleReach-v0"), "euclidean", mode="potential", gamma=0.99,
        n_demos=3, demo_seed=0, reference=ref["reference"], scales=ref["scales"],
    )  # fmt: skip
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.zeros(7, np.float32))
    assert np.isfinite(info["shaping"])


def test_start_end_table_counts_the_seeds_whose_return_rose_as_the_progress_fell():
    """The table of what a learner did to its start reads the curves' first and last points
    ([step, success, return, progress]) and counts the seeds where the objective and the task
    part."""
    import pandas as pd

    from baselines.experiments.init_demo import start_end_table

    curves = [
        [[0, 1.0, -30.0, 1.0], [400, 0.0, -20.0, 0.3]],  # return up, progress down
        [[0, 0.0, -40.0, 0.5], [400, 0.0, -25.0, 0.6]],  # both up
        [[0, 0.0, -40.0, 0.5], [400, 0.0, -45.0, 0.2]],  # both down
    ]
    df = pd.DataFrame({"status": ["done"] * 3 + ["failed"], "task": ["lfd_gym/T-v0"] * 4,
                       "learner": ["pi2"] * 4, "curve": [*curves, None]})  # fmt: skip
    row = start_end_table(df).iloc[0]
    assert row["seeds"] == 3 and row["budget"] == "400"
    assert row["start success"] == pytest.approx(1 / 3) and row["end success"] == 0.0
    assert row["start return"] == pytest.approx(-110 / 3)
    assert row["end return"] == pytest.approx(-30.0)
    assert row["start progress"] == pytest.approx(2 / 3)
    assert row["end progress"] == pytest.approx(1.1 / 3)
    assert row["return up"] == 2 and row["return up, progress down"] == 1


def test_init_table_compares_the_starts_on_the_graded_score_too():
    """demo against zero: on the success rate both end at 0 (a tie), on the graded score the
    demonstration's end is higher on every seed (lfd_gym.scores: random policy 0,
    demonstrator 1)."""
    import pandas as pd

    from baselines.experiments.init_demo import init_table
    from lfd_gym.scores import REF_DEMONSTRATOR, REF_RANDOM

    task = "lfd_gym/BoxLift-v0"
    lo, hi = REF_RANDOM[task], REF_DEMONSTRATOR[task]
    rows = []
    for seed in range(4):
        for init, end in (("demo", 0.6), ("zero", 0.1)):
            p0, p1 = lo + 0.9 * (hi - lo), lo + (end + 0.01 * seed) * (hi - lo)
            rows.append({"status": "done", "task": task, "learner": "pi2", "seed": seed,
                         "config": {"learner_kwargs": {"init": init}},
                         "curve": [[0, 1.0, -10.0, p0], [8000, 0.0, -50.0, p1]]})  # fmt: skip
    (r,) = init_table(pd.DataFrame(rows), reps=200).to_dict("records")
    assert r["seeds"] == "4/4" and r["budget"] == "8000"
    assert (r["poi"], r["poi_low"], r["poi_high"]) == (0.5, 0.5, 0.5)  # success: all 0
    assert r["demo score start"] == pytest.approx(0.9)
    assert r["demo score final"] == pytest.approx(0.615)
    assert r["zero score final"] == pytest.approx(0.115)
    assert r["poi_score"] == 1.0 and r["p_score"] < 0.05
