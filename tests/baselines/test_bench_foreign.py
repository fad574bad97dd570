"""Gymnasium MuJoCo ids in lfd-bench: validation, a tiny foreign grid end to end, its score."""

from __future__ import annotations

import os

import numpy as np
import pytest

from baselines.bench import configs
from baselines.bench.config import ConfigError, expand, load_config
from baselines.bench.report import report
from baselines.bench.runner import run
from baselines.bench.store import Store

_POLICY = {"learner": "ppo", "steps": 64, "seed": 0}
_SENSORS = ["qpos:thigh_joint", "qvel:thigh_joint", "xpos:torso:z"]
TINY = {
    "experiment": "foreign-tiny",
    "tasks": [{"id": "Hopper-v5", "sensors": _SENSORS,
               "reference": {"policy": _POLICY, "n_demos": 2, "demo_seed": 0}}],
    "shapings": [{"name": "none"}, {"name": "pts-lcs"}],
    "learners": [{"name": "ppo", "steps": 64,
                  "kwargs": {"n_steps": 32, "batch_size": 32, "n_epochs": 1, "normalize": False}}],
    "seeds": 1,
    "evaluation": {"episodes": 2, "points": 1},
}  # fmt: skip


def _with(**task):
    return {**TINY, "tasks": [{**TINY["tasks"][0], **task}]}


@pytest.mark.parametrize(
    ("config", "message"),
    [
        (_with(id="CartPole-v1"), "tasks.0.id: env id 'CartPole-v1' is registered but not a Mujo"),
        (_with(id="Hoppr-v5"), "unknown env id 'Hoppr-v5'; allowed: lfd_gym/SitUp-v0"),
        (_with(sensors=["qpos:nope"]), "bad entry 'qpos:nope'"),
        (_with(reference={"n_demos": 2}), "tasks.0.reference.policy: Hopper-v5 has no teacher"),
        ({**TINY, "tasks": [{"id": "lfd_gym/SitUp-v0", "sensors": ["qpos:x"]}]},
         "records its own sensors"),
        ({**TINY, "tasks": [{"id": "lfd_gym/SitUp-v0", "reference": {"policy": _POLICY}}]},
         "has a teacher"),
    ],
)  # fmt: skip
def test_foreign_tasks_are_validated(config, message):
    with pytest.raises(ConfigError, match="invalid lfd-bench config") as err:
        load_config(config)
    assert message in str(err.value)


def test_lfd_gym_cells_keep_their_keys():
    """The Gymnasium-task fields are left out of an lfd-gym cell's hash (stores stay valid)."""
    config = load_config({**TINY, "tasks": [{"id": "lfd_gym/SitUpJoint-v0"}]})
    for cell in expand(config):
        assert "sensors" not in cell.resolved() and "reference_policy" not in cell.resolved()
        assert not cell.foreign
    foreign = expand(load_config(TINY))
    assert all(c.foreign and c.sensors == tuple(TINY["tasks"][0]["sensors"]) for c in foreign)
    assert foreign[0].resolved()["reference_policy"] == _POLICY


@pytest.mark.slow
def test_tiny_foreign_grid_end_to_end(tmp_path):
    store = Store(tmp_path / "store.sqlite")
    config = load_config({**TINY, "output": str(tmp_path / "out")})
    summary = run(config, store, workers=1, quiet=True)
    assert (summary["done"], summary["failed"], summary["skipped"]) == (2, 0, 0)
    policies = os.listdir(tmp_path / "policies")
    assert any(p.endswith(".zip") for p in policies)  # trained once, cached beside the store
    df = store.frame("foreign-tiny")
    metrics = list(df.metrics)
    low, high = metrics[0]["score_random"], metrics[0]["score_teacher"]
    assert all((m["score_random"], m["score_teacher"]) == (low, high) for m in metrics)
    assert high != low and all(m["reference_policy"] == _POLICY for m in metrics)
    table, text = report(store, "foreign-tiny", reps=200, plots=False)
    for _, row in table.iterrows():
        sub = [m for m, s in zip(metrics, df.shaping, strict=True) if row.shaping.startswith(s)]
        assert row.score == pytest.approx((sub[0]["return"] - low) / (high - low))
        assert row.iqm == pytest.approx(row.score)  # one seed: the IQM is that seed's score
        assert np.isnan(row.success_rate)  # no success test: shown as "—"
    assert "uniform random policy (0: return" in text and "ppo trained without shaping" in text
    # the reference is cached in the store: a second run trains and collects nothing
    again = run(config, store, workers=1, quiet=True)
    assert again["already_done"] == 2 and again["done"] == 0


def test_committed_foreign_config_is_the_issues_grid():
    cells = expand(load_config(configs.path("foreign")))
    assert {c.task for c in cells} == {"Hopper-v5", "Walker2d-v5"}
    assert {c.learner for c in cells} == {"ppo", "sac"}
    import reward_shaping

    assert {c.shaping for c in cells} == set(reward_shaping.SHAPINGS)
    assert len(cells) == 2 * 2 * len(reward_shaping.SHAPINGS) * 5 and all(c.foreign for c in cells)
