"""Provenance helpers: atomic writes readable by everyone, meta.json with the git revision."""

from __future__ import annotations

import json
import os
import stat

from baselines.results import atomic_write_text, write_meta


def test_atomic_write_replaces_the_file_and_follows_the_umask(tmp_path):
    path = tmp_path / "table.md"
    atomic_write_text(path, "old")
    atomic_write_text(path, "new")
    assert path.read_text() == "new"
    assert [p.name for p in tmp_path.iterdir()] == ["table.md"]  # no temporary file left
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(path.stat().st_mode) == 0o666 & ~umask  # not mkstemp's 0600


def test_write_meta_records_command_seeds_and_revision(tmp_path):
    meta = write_meta(tmp_path, command="python -m x --runs 3", seeds=[0, 1, 2], wall_time_s=1.5)
    on_disk = json.loads((tmp_path / "meta.json").read_text())
    assert on_disk == meta
    assert meta["command"] == "python -m x --runs 3" and meta["seeds"] == [0, 1, 2]
    assert meta["wall_time_s"] == 1.5 and "revision" in meta and "dirty" in meta


def test_write_meta_records_the_numerics_fingerprint_that_decides_the_bits(tmp_path, monkeypatch):
    import hashlib

    from baselines import results

    meta = write_meta(tmp_path, command="x", seeds=None, wall_time_s=0.0)
    fp = results.numerics_fingerprint()
    canonical = json.dumps(fp, sort_keys=True, separators=(",", ":")).encode()
    assert meta["numerics_fingerprint"] == hashlib.sha256(canonical).hexdigest()[:16]
    # another dispatch path is another digest (one target more than this process's)
    other_path = {**fp, "numpy_dispatch": [*fp["numpy_dispatch"], "ANOTHER_TARGET"]}
    monkeypatch.setattr(results, "numerics_fingerprint", lambda: other_path)
    other = write_meta(tmp_path, command="x", seeds=None, wall_time_s=0.0)
    assert other["numerics_fingerprint"] != meta["numerics_fingerprint"]
