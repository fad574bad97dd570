"""An SB3 cell evaluates a model unchanged since its last point once (issue 21, item 5): the
curve is the one that evaluating every point gives, with fewer evaluation episodes."""

from __future__ import annotations

import os

import pytest

from baselines.bench import cells
from baselines.bench.config import expand, load_config


def _sac_cell() -> cells.Cell:
    config = load_config(
        {
            "experiment": "eval-cache",
            "tasks": [{"id": "lfd_gym/SitUpJoint-v0"}],
            "shapings": [{"name": "none"}],
            "learners": [{"name": "sac", "steps": 240, "kwargs": {"learning_starts": 120}}],
            "seeds": 1,
            "evaluation": {"episodes": 1, "points": 4},
        }
    )
    (cell,) = expand(config)
    return cell


def _curve(monkeypatch: pytest.MonkeyPatch, cell: cells.Cell) -> tuple[list, int]:
    calls = [0]
    inner = cells.evaluate

    def counting(*args, **kwargs):
        calls[0] += 1
        return inner(*args, **kwargs)

    monkeypatch.setattr(cells, "evaluate", counting)
    row = cells.run_cell({"cell": cell, "reference": None})
    assert row["status"] == "done", row.get("traceback")
    return row["curve"], calls[0]


def test_an_unchanged_model_is_evaluated_once_with_the_same_curve(monkeypatch):
    cell = _sac_cell()  # marks 0, 60, 120 before any gradient step; 180, 240 after
    cached, n_cached = _curve(monkeypatch, cell)
    monkeypatch.setattr(cells, "_fingerprint", lambda model, vecnorm: os.urandom(16))
    every, n_every = _curve(monkeypatch, cell)
    assert cached == every
    assert (n_cached, n_every) == (3, 5)
