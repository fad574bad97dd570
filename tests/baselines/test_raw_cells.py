"""Raw cells that travel with a results folder: written by the report, imported by the next run."""

from __future__ import annotations

import gzip
import json

import pytest

from baselines.bench import cells as cells_module
from baselines.bench.config import load_config
from baselines.bench.report import report
from baselines.bench.runner import run
from baselines.bench.store import RAW_CELLS, Store, StoreError, read_raw_cells


def _config(out, n_seeds: int = 3) -> dict:
    return {
        "experiment": "raw",
        "output": str(out),
        "tasks": [{"id": "lfd_gym/SitUpJoint-v0"}],
        "shapings": [{"name": "none"}],
        "learners": [{"name": "random", "steps": 20}],
        "seeds": n_seeds,
        "evaluation": {"episodes": 1, "points": 1},
    }


def test_a_fresh_store_resumes_from_the_committed_raw_cells(tmp_path, monkeypatch):
    out = tmp_path / "results"
    config = load_config(_config(out))
    real = cells_module._run_random

    def flaky(cell, *args):
        if cell.seed == 2:
            raise RuntimeError("injected failure for seed 2")
        return real(cell, *args)

    monkeypatch.setattr(cells_module, "_run_random", flaky)
    with Store(tmp_path / "a.sqlite") as store:
        first = run(config, store, workers=1, quiet=True)
        assert (first["done"], first["failed"], first["imported"]) == (2, 1, 0)
        table, _ = report(store, "raw", str(out), plots=False)
        rows = read_raw_cells(out / RAW_CELLS)
        original = store.frame("raw").set_index("key")
    assert len(rows) == 3 and all("traceback" not in r for r in rows)
    failed = [r for r in rows if r["status"] == "failed"]
    assert len(failed) == 1 and failed[0]["reason"] == "RuntimeError: injected failure for seed 2"
    done = {r["key"]: r for r in rows if r["status"] == "done"}
    for key, r in done.items():
        assert r["metrics"] == original.loc[key, "metrics"]
        assert r["curve"] == original.loc[key, "curve"]
    # a new machine: an empty store; the two done cells come from the file, the failed one runs
    monkeypatch.setattr(cells_module, "_run_random", real)
    with Store(tmp_path / "b.sqlite") as store:
        second = run(config, store, workers=1, quiet=True, resume_committed=True)
        assert (second["imported"], second["already_done"], second["done"]) == (2, 2, 1)
        again, _ = report(store, "raw", str(tmp_path / "again"), plots=False)
        fresh = store.frame("raw").set_index("key")
    for key, r in done.items():
        assert fresh.loc[key, "metrics"] == r["metrics"]
    assert again.seeds.iloc[0] == 3 and table.seeds.iloc[0] == 2
    with Store(tmp_path / "c.sqlite") as store:  # without the flag, the file is not read
        third = run(config, store, workers=1, quiet=True)
        assert (third["imported"], third["done"]) == (0, 3)


def test_raw_cells_are_byte_stable_and_bad_files_are_named(tmp_path):
    out = tmp_path / "results"
    config = load_config(_config(out, n_seeds=1))
    with Store(tmp_path / "s.sqlite") as store:
        run(config, store, workers=1, quiet=True)
        report(store, "raw", str(out), plots=False)
        first = (out / RAW_CELLS).read_bytes()
        report(store, "raw", str(out), plots=False)
        assert (out / RAW_CELLS).read_bytes() == first  # no time stamp: git sees no change
    with gzip.open(out / RAW_CELLS, "rt") as f:
        assert json.loads(f.readline())["experiment"] == "raw"
    bad = tmp_path / "bad.jsonl.gz"
    bad.write_bytes(b"not gzip")
    with pytest.raises(StoreError, match=r"bad\.jsonl\.gz.*not a raw cells file"):
        read_raw_cells(bad)
    with gzip.open(bad, "wt") as f:
        f.write(json.dumps({"experiment": "raw"}) + "\n")
    with pytest.raises(StoreError, match="line 1: expected a cell row"):
        read_raw_cells(bad)
