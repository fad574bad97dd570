"""Provenance: the lock the results were made with, version checks, no machine paths committed."""

from __future__ import annotations

import json
import os
import re
import subprocess

import numpy as np
import pandas as pd

from baselines.bench.report import version_notes
from baselines.results import (
    MACHINE_PATH,
    OUTSIDE,
    numpy_simd_level,
    portable_command,
    portable_path,
    version_differences,
    versions,
    write_meta,
)

_ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _lock() -> dict[str, str]:
    with open(os.path.join(_ROOT, "constraints.txt")) as f:
        pins = [ln.split("#")[0].strip() for ln in f]
    return {p.split("==")[0].lower().replace("_", "-"): p.split("==")[1] for p in pins if p}


def _quick_start() -> list[str]:
    with open(os.path.join(_ROOT, "README.md")) as f:
        text = f.read()
    section = text.split("## Quick start", 1)[1].split("\n## ", 1)[0]
    lines = section.splitlines()
    return [lines[i + 1] for i, ln in enumerate(lines) if ln.startswith(("# main job", "# tests"))]


def test_the_lock_pins_every_package_exactly_and_the_committed_results_versions():
    lock = _lock()
    assert len(lock) > 50  # the whole environment, not a few top-level names
    with open(os.path.join(_ROOT, "constraints.txt")) as f:
        body = [ln for ln in f if ln.strip() and not ln.startswith("#")]
    assert all(re.fullmatch(r"[A-Za-z0-9_.\-]+==[A-Za-z0-9_.+\-]+\n?", ln) for ln in body), body
    for path in ("results/quick/meta.json", "results/leaderboard/meta.json"):
        with open(os.path.join(_ROOT, path)) as f:
            meta = json.load(f)
        assert lock["mujoco"] == meta["mujoco"], path
        assert lock["numpy"] == meta["numpy"], path
    assert lock["torch"] == "2.13.0"  # the CPU wheel on disk (no +cpu: PyPI's build matches too)
    assert "lfd-gym" not in lock  # the package itself is installed from the checkout


def test_both_quick_start_lines_install_with_the_lock_and_pyproject_keeps_ranges():
    lines = _quick_start()
    assert len(lines) == 2, lines
    for line in lines:
        assert line.startswith("pip install torch==2.13.0 && "), line
        assert "pip install -c constraints.txt " in line, line
    with open(os.path.join(_ROOT, "pyproject.toml")) as f:
        deps = f.read().split("dependencies = [", 1)[1].split("]", 1)[0]
    assert "==" not in deps  # users who install lfd-gym into their own projects get ranges


def test_installed_versions_are_the_locked_ones_where_the_lock_was_used():
    """Under the lock (CI), the running tracked versions are exactly the locked ones."""
    lock = _lock()
    running = versions()
    if running["mujoco"] != lock["mujoco"]:  # not installed with the lock: nothing to compare
        return
    for name, version in running.items():
        dist = name.replace("_", "-")
        if dist in lock:
            assert version == lock[dist], (name, version, lock[dist])


def test_version_differences_name_what_changed():
    running = {**versions(), "mujoco": "4.1.0"}
    old_style = {"python": running["python"], "mujoco": "4.0.1", "numpy": running["numpy"]}
    assert version_differences(old_style, running) == ["mujoco 4.0.1 -> 4.1.0"]
    assert version_differences({"versions": running}, running) == []
    recorded = {"versions": {**running, "numpy_simd": "X86_V4", "torch": "2.13.0+cpu"}}
    assert version_differences(
        recorded, {**running, "torch": "2.13.0", "numpy_simd": "X86_V3"}
    ) == ["numpy_simd X86_V4 -> X86_V3"]
    assert numpy_simd_level() in {"X86_V2", "X86_V3", "X86_V4"} | {os.uname().machine}


def test_the_report_says_when_the_results_were_made_with_other_versions(tmp_path):
    out = tmp_path / "quick"
    out.mkdir()
    (out / "meta.json").write_text(json.dumps({"python": "3.11.7", "mujoco": "3.1.0"}))
    cells = pd.DataFrame(
        {
            "status": ["done", "done", "failed"],
            "versions": [{**versions(), "numpy": "1.26.0"}, versions(), None],
        }
    )
    notes = version_notes(cells, str(out))
    assert len(notes) == 2
    assert f"mujoco 3.1.0 -> {versions()['mujoco']}" in notes[0]
    assert "constraints.txt" in notes[0]
    assert f"numpy 1.26.0 -> {np.__version__} (1 cells)" in notes[1]
    same = pd.DataFrame({"status": ["done"], "versions": [versions()]})
    (out / "meta.json").write_text(json.dumps({"versions": versions()}))
    assert version_notes(same, str(out)) == []


def test_paths_are_written_relative_to_the_repository(tmp_path):
    root = str(tmp_path / "repo")
    assert (
        portable_path(os.path.join(root, ".lfd-bench", "s.sqlite"), root) == ".lfd-bench/s.sqlite"
    )
    assert portable_path("/elsewhere/x/store.sqlite", root) == f"{OUTSIDE}/store.sqlite"
    cmd = f"lfd-bench run configs/q.yaml --store /tmp/a/store.sqlite --out={root}/results/q 'x y'"
    got = portable_command(cmd, root)
    assert (
        got == f"lfd-bench run configs/q.yaml --store {OUTSIDE}/store.sqlite --out=results/q 'x y'"
    )
    assert not MACHINE_PATH.search(got)
    meta = write_meta(
        tmp_path,
        command=["lfd-bench", "run", "--store", "/work/x/store.sqlite"],
        seeds=[0],
        wall_time_s=1.0,
        extra={"store": "/work/x/store.sqlite", "nested": {"dir": "/home/me/out"}},
    )
    text = (tmp_path / "meta.json").read_text()
    assert not MACHINE_PATH.search(text), text
    assert meta["store"] == f"{OUTSIDE}/store.sqlite"
    assert meta["versions"]["mujoco"] == versions()["mujoco"]


def test_no_committed_file_under_results_names_a_machine_path():
    files = subprocess.run(
        ["git", "ls-files", "results"], cwd=_ROOT, capture_output=True, text=True, check=True
    ).stdout.split()
    assert len(files) > 50
    cwd_like = {_ROOT, os.path.expanduser("~")} - {"/", ""}
    found = []
    for path in files:
        try:
            with open(os.path.join(_ROOT, path), encoding="utf-8") as f:
                text = f.read()
        except UnicodeDecodeError:  # PNG, MP4
            continue
        hits = [m.group(0) for m in MACHINE_PATH.finditer(text)]
        hits += [p for p in cwd_like if p in text]
        if hits:
            found.append((path, hits[:3]))
    assert not found, found


def test_the_machine_path_pattern_finds_paths_and_spares_urls_and_relatives():
    for text in (
        '"store": "/work/lbstore/s.sqlite"',
        "--out /tmp/x",
        "C:\\Users\\me",
        "(/home/a/b)",
    ):
        assert MACHINE_PATH.search(text), text
    for text in ("https://example.org/home/x", "results/tmp/x", "lfd_gym/SitUp-v0", "a/work/b"):
        assert not MACHINE_PATH.search(text), text


def _committed(path: str) -> str | None:
    run = subprocess.run(
        ["git", "show", f"HEAD:{path}"], cwd=_ROOT, capture_output=True, text=True, check=False
    )
    return run.stdout if run.returncode == 0 else None


#: Columns of leaderboard.csv that measure the machine, not the learning.
_TIMING = ("wall_time_s", "cpu_time_s")


def test_the_main_job_reproduces_the_committed_quick_slice_bit_for_bit():
    """CI runs the README's main job (the quick slice) before the suite: under the lock and at the
    committed results' NumPy SIMD level, every number but the timings equals the committed one.
    """
    import io

    import pytest

    committed_meta = _committed("results/quick/meta.json")
    with open(os.path.join(_ROOT, "results", "quick", "meta.json")) as f:
        here_meta = f.read()
    if committed_meta is None or committed_meta == here_meta:
        pytest.skip("the main job (lfd-bench run ... quick) has not run in this checkout")
    differ = version_differences(json.loads(committed_meta))
    if differ:
        pytest.skip(f"not the committed results' versions: {'; '.join(differ)}")
    ours = pd.read_csv(os.path.join(_ROOT, "results", "quick", "leaderboard.csv"))
    theirs = pd.read_csv(io.StringIO(_committed("results/quick/leaderboard.csv")))
    assert list(ours.columns) == list(theirs.columns)
    keep = [c for c in ours.columns if c not in _TIMING]
    key = ["task", "learner", "shaping"]
    ours, theirs = (t.sort_values(key).reset_index(drop=True)[keep] for t in (ours, theirs))
    pd.testing.assert_frame_equal(ours, theirs, check_exact=True)
