"""The results store and resumption: finished cells are kept, failed ones retried, a SIGKILL
mid-grid loses and duplicates nothing."""

from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import time

import pytest
import yaml

from baselines.bench import cells as cells_module
from baselines.bench.config import expand, load_config
from baselines.bench.runner import run
from baselines.bench.store import Store

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _config(n_seeds: int, steps: int = 20) -> dict:
    return {
        "experiment": "tiny",
        "tasks": [{"id": "lfd_gym/SitUpJoint-v0"}],
        "shapings": [{"name": "none"}],
        "learners": [{"name": "random", "steps": steps}],
        "seeds": n_seeds,
        "evaluation": {"episodes": 1, "points": 1},
    }


def _row(key: str, status: str = "done", **kw) -> dict:
    return {"experiment": "e", "key": key, "status": status, "task": "t", "shaping": "none",
            "mode": "paper", "learner": "random", "seed": 0, "config": {"k": key},
            "metrics": {"success_rate": 1.0}, "curve": [[0, 1.0, 2.0]], **kw}  # fmt: skip


def test_store_is_wal_and_upserts(tmp_path):
    path = tmp_path / "d" / "s.sqlite"
    with Store(path) as store:
        store.write(_row("a", "failed", traceback="boom"))
        store.write(_row("a"))
        store.write(_row("b"))
        assert store.statuses("e") == {"a": "done", "b": "done"}
        df = store.frame("e")
    assert list(df.key) == ["a", "b"]
    assert df.set_index("key").attempts.to_dict() == {"a": 2, "b": 1}
    assert df.metrics[0] == {"success_rate": 1.0} and df.curve[0] == [[0, 1.0, 2.0]]
    con = sqlite3.connect(path)
    assert con.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
    # the store's new directory keeps itself out of git
    assert (tmp_path / "d" / ".gitignore").read_text() == "*\n"


def test_rerun_skips_done_and_retries_failed(tmp_path, monkeypatch):
    config = load_config(_config(3))
    real = cells_module._run_random
    calls = []

    def flaky(cell, *args):
        calls.append(cell.seed)
        if cell.seed == 1 and calls.count(1) == 1:
            raise RuntimeError("injected failure for seed 1")
        return real(cell, *args)

    monkeypatch.setattr(cells_module, "_run_random", flaky)
    with Store(tmp_path / "s.sqlite") as store:
        first = run(config, store, workers=1, quiet=True)
        assert (first["done"], first["failed"]) == (2, 1)
        df = store.frame("tiny").set_index("seed")
        assert df.loc[1, "status"] == "failed"
        assert "injected failure for seed 1" in df.loc[1, "traceback"]
        second = run(config, store, workers=1, quiet=True)
        assert (second["already_done"], second["done"], second["failed"]) == (2, 1, 0)
        third = run(config, store, workers=1, quiet=True)
        assert (third["already_done"], third["done"]) == (3, 0)
        df = store.frame("tiny").set_index("seed")
    assert calls == [0, 1, 2, 1]
    assert df.attempts.to_dict() == {0: 1, 1: 2, 2: 1}


@pytest.mark.slow
def test_sigkill_mid_grid_loses_and_duplicates_nothing(tmp_path):
    raw = _config(12, steps=600)
    cfg_path = tmp_path / "c.yaml"
    cfg_path.write_text(yaml.safe_dump(raw))
    store_path = tmp_path / "s.sqlite"
    cmd = [sys.executable, "-m", "baselines.bench", "run", str(cfg_path), "--workers", "1",
           "--store", str(store_path), "--quiet", "--no-report"]  # fmt: skip
    env = {**os.environ, "PYTHONPATH": REPO}
    proc = subprocess.Popen(cmd, cwd=REPO, env=env, stdout=subprocess.DEVNULL)
    done = 0
    deadline = time.monotonic() + 120
    while done < 2 and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.2)
        if store_path.exists():
            con = sqlite3.connect(store_path, timeout=30)
            try:
                done = con.execute("SELECT COUNT(*) FROM cells WHERE status='done'").fetchone()[0]
            except sqlite3.OperationalError:  # the file exists, its table not yet (a race)
                done = 0
            finally:
                con.close()
    assert proc.poll() is None, "the grid finished before it could be killed; make it longer"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    with Store(store_path) as store:
        before = store.frame("tiny").set_index("key")
    assert 2 <= len(before) < 12
    assert set(before.status) == {"done"}
    subprocess.run(cmd, cwd=REPO, env=env, check=True, stdout=subprocess.DEVNULL)
    with Store(store_path) as store:
        after = store.frame("tiny").set_index("key")
    keys = [c.key for c in expand(load_config(raw))]
    assert sorted(after.index) == sorted(keys)  # every cell once: none lost, none duplicated
    assert set(after.status) == {"done"}
    kept = after.loc[before.index]
    assert (kept.attempts == 1).all()  # finished cells were not rerun
    assert list(kept.finished) == list(before.finished)
    assert list(kept.metrics) == list(before.metrics)
