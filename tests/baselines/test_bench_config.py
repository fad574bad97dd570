"""lfd-bench config schema: the whole config is checked first, errors name the key."""

from __future__ import annotations

import pytest

import lfd_gym
import reward_shaping
from baselines.bench import configs
from baselines.bench.config import ConfigError, cell_hash, expand, load_config


def _base(**over):
    cfg = {
        "experiment": "t",
        "tasks": [{"id": "lfd_gym/SitUpJoint-v0"}],
        "shapings": [{"name": "none"}, {"name": "euclidean", "modes": ["paper", "potential"]}],
        "learners": [{"name": "random", "steps": 20}],
        "seeds": 2,
    }
    cfg.update(over)
    return cfg


def test_expand_counts_and_hashes():
    cells = expand(load_config(_base()))
    # none has one mode; euclidean two -> 3 conditions x 1 learner x 2 seeds
    assert len(cells) == 6
    assert len({c.key for c in cells}) == 6
    assert {(c.shaping, c.mode) for c in cells} == {
        ("none", "paper"),
        ("euclidean", "paper"),
        ("euclidean", "potential"),
    }
    # the hash is of the resolved cell, not of the experiment name
    other = expand(load_config(_base(experiment="u")))
    assert [c.key for c in cells] == [c.key for c in other]
    assert cell_hash({"a": 1, "b": 2}) == cell_hash({"b": 2, "a": 1})


def test_an_sb3_cells_key_holds_its_yml_entry(monkeypatch):
    """A cell stored before its yml entry was tuned is another cell (not reused or imported);
    a PI² cell reads no yml, so its key does not move."""
    import baselines.sb3 as sb3

    learners = [{"name": "ppo", "steps": 64}, {"name": "pi2", "steps": 40}]
    before = {c.learner: c for c in expand(load_config(_base(learners=learners, seeds=1)))}
    assert (
        before["ppo"].hyperparams["learning_rate"]
        == sb3.load_hyperparams("ppo", "lfd_gym/SitUpJoint-v0")["learning_rate"]
    )
    assert "n_timesteps" not in before["ppo"].hyperparams  # lfd-bench does not read it
    assert before["pi2"].hyperparams is None and "hyperparams" not in before["pi2"].resolved()
    real = sb3.load_hyperparams

    def retuned(algo, env_id, path=None):
        return {**real(algo, env_id, path), "learning_rate": 0.123}

    monkeypatch.setattr(sb3, "load_hyperparams", retuned)
    after = {c.learner: c for c in expand(load_config(_base(learners=learners, seeds=1)))}
    assert after["ppo"].key != before["ppo"].key
    assert after["pi2"].key == before["pi2"].key


def test_all_expands_to_every_registered_id_and_shaping():
    cfg = load_config(_base(tasks="all", shapings="all"))
    assert [t.id for t in cfg.tasks] == list(lfd_gym.ENV_IDS)
    assert [s.name for s in cfg.shapings] == list(reward_shaping.SHAPINGS)


@pytest.mark.parametrize(
    ("over", "where", "allowed"),
    [
        ({"tasks": [{"id": "lfd_gym/Nope-v0"}]}, "tasks.0.id", "lfd_gym/SitUp-v0"),
        ({"shapings": [{"name": "magic"}]}, "shapings.0.name", "pts-lcs"),
        ({"shapings": [{"name": "pts-lcs", "modes": ["exact"]}]}, "shapings.0.modes.0", "paper"),
        ({"learners": [{"name": "ddpg", "steps": 10}]}, "learners.0.name", "qlearning"),
        ({"learners": [{"name": "ppo", "steps": 0}]}, "learners.0.steps", "positive ints"),
        (
            {"learners": [{"name": "ppo", "steps": {"lfd_gym/X-v0": 5}}]},
            "learners.0.steps",
            "unknown env id",
        ),
        (
            {"learners": [{"name": "ppo", "steps": 10, "kwargs": {"n_stepz": 4}}]},
            "learners.0",
            "n_steps",
        ),
        (
            {"learners": [{"name": "qlearning", "steps": 10, "kwargs": {"gama": 1}}]},
            "learners.0",
            "n_consecutive",
        ),
        (
            {"learners": [{"name": "qlearning", "steps": 10, "kwargs": {"convergence": "eval"}}]},
            "learners.0.kwargs.convergence",
            "exploring, greedy",
        ),
        ({"seeds": [0, 0]}, "seeds", "distinct"),
        ({"seeds": 0}, "seeds", "positive"),
        ({"seeds": [5, 1_000_001]}, "<top>", "below evaluation.seed"),
        ({"budget": 3}, "budget", "unknown key"),
        ({"experiment": "a b"}, "experiment", "pattern"),
    ],
)
def test_errors_name_the_key_and_allowed_values(over, where, allowed):
    with pytest.raises(ConfigError) as info:
        load_config(_base(**over))
    msg = str(info.value)
    line = next((ln for ln in msg.splitlines() if ln.strip().startswith(f"{where}:")), None)
    assert line is not None, msg
    assert allowed in line, msg


def test_every_problem_is_reported_at_once():
    with pytest.raises(ConfigError) as info:
        load_config(_base(tasks=[{"id": "x"}], learners=[{"name": "y", "steps": 1}]))
    assert "tasks.0.id" in str(info.value) and "learners.0.name" in str(info.value)


def test_shipped_configs_validate():
    quick = expand(load_config(configs.path("quick")))
    board = load_config(configs.path("leaderboard"))
    assert len(quick) > 0
    assert sorted(t.id for t in board.tasks) == sorted(lfd_gym.ENV_IDS)
    assert {s.name for s in board.shapings} == set(reward_shaping.SHAPINGS)
    assert len(board.seeds) == 10  # issue 21: the power its report states is for 10 seeds
    # the issue asked ~2.5 h on 2 cores (5 CPU h); the tier states 7.7 (its header: PI²/REPS from
    # θ = 0 with every shaping and from the demonstration), and must stay within two 2-core
    # sessions' worth, resumable from its committed raw cells
    assert board.cpu_hours is not None and board.cpu_hours <= 8.0
    cluster = load_config(configs.path("leaderboard_cluster"))
    assert len(cluster.seeds) == 20 and cluster.cpu_hours > 10 * board.cpu_hours
    cluster_learners = {lrn.name for lrn in cluster.learners}
    assert {"ppo", "a2c", "sac", "td3", "dqn", "sac-demo", "bc", "pi2", "reps"} <= cluster_learners


def test_table4_configs_hold_the_fifth_row_and_the_greedy_reading():
    for name, n in (("10", 10), ("100", 100), ("greedy_100", 100)):
        config = load_config(configs.path(f"situp_table4_{name}"))
        cells = expand(config)
        assert [s.name for s in config.shapings][-1] == "phase-likelihood"
        assert len(cells) == 5 * n and {c.mode for c in cells} == {"paper"}
        greedy = {c.learner_kwargs.get("convergence", "exploring") for c in cells}
        assert greedy == {"greedy" if name.startswith("greedy") else "exploring"}


def test_seeds_default_to_ten_when_omitted():
    from baselines.bench.config import DEFAULT_SEEDS

    cfg = _base()
    del cfg["seeds"]
    assert DEFAULT_SEEDS == 10
    assert load_config(cfg).seeds == list(range(10))
    assert load_config(_base(seeds=[3, 4])).seeds == [3, 4]  # an explicit list stays


def test_a_learners_shapings_restrict_its_cells_and_are_checked():
    learners = [{"name": "random", "steps": 20},
                {"name": "ppo", "steps": 64, "shapings": ["none"]}]  # fmt: skip
    config = load_config(_base(learners=learners))
    cells = expand(config)
    assert {c.shaping for c in cells if c.learner == "ppo"} == {"none"}
    assert {c.shaping for c in cells if c.learner == "random"} == {"none", "euclidean"}
    from baselines.bench.config import count_cells

    assert count_cells(config) == len(cells) == 3 * 2 + 1 * 2
    bad = [{"name": "ppo", "steps": 64, "shapings": ["pts-lcs"]}]
    with pytest.raises(ConfigError, match=r"learners.0.shapings: \['pts-lcs'\] are not shapings"):
        load_config(_base(learners=bad))
