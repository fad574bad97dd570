"""Sharing a store: drivers claim cells, heartbeat, take over a dead driver's claims and split
a grid so that every cell runs once; a killed driver leaves no process behind; a file that is
not a store is refused in one line and left as it is."""

from __future__ import annotations

import contextlib
import os
import re
import signal
import socket
import sqlite3
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from baselines.bench import runner as runner_module
from baselines.bench.cli import main
from baselines.bench.config import expand, load_config
from baselines.bench.runner import run
from baselines.bench.store import REFS, Store, StoreError, stale

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _config(n_seeds: int, steps: int = 20, shapings: list | None = None) -> dict:
    return {
        "experiment": "share",
        "tasks": [{"id": "lfd_gym/SitUpJoint-v0"}],
        "shapings": shapings or [{"name": "none"}],
        "learners": [{"name": "random", "steps": steps}],
        "seeds": n_seeds,
        "evaluation": {"episodes": 1, "points": 1},
    }


def _row(key: str, status: str = "done", experiment: str = "e") -> dict:
    return {"experiment": experiment, "key": key, "status": status, "task": "t",
            "shaping": "none", "mode": "paper", "learner": "random", "seed": 0,
            "config": {"k": key}, "metrics": {"success_rate": 1.0}}  # fmt: skip


def _age(path: Path, owner: str, seconds: float) -> None:
    """Backdate ``owner``'s heartbeats by ``seconds`` (as if it had died that long ago)."""
    con = sqlite3.connect(path)
    with con:
        con.execute("UPDATE claims SET heartbeat=heartbeat-? WHERE owner=?", (seconds, owner))
    con.close()


# ---- claims -----------------------------------------------------------------------------------
def test_a_claim_excludes_others_until_it_goes_stale(tmp_path):
    path = tmp_path / "s.sqlite"
    with Store(path, owner="a") as a, Store(path, owner="b") as b:
        assert a.claim_cell("e", "k") == "claimed"
        assert a.claim_cell("e", "k") == "claimed"  # its own claim: claimed again
        assert b.claim_cell("e", "k") == "busy"
        assert set(b.claims("e")) == {"k"} and b.claims("e")["k"][0] == "a"
        assert b.claims("other") == {}
        _age(path, "a", 10.0)
        assert b.claim_cell("e", "k", stale_after=20.0) == "busy"  # 10 s old, not yet stale
        assert b.claim_cell("e", "k", stale_after=5.0) == "taken"
        assert b.claims("e")["k"][0] == "b"
        assert a.claim_cell("e", "k", stale_after=5.0) == "busy"  # b's claim is fresh
        # writing the cell releases the writer's claim; the cell is then finished for everyone
        b.write(_row("k"))
        assert b.claims("e") == {}
        assert a.claim_cell("e", "k") == "finished"
        assert a.frame("e").owner.tolist() == ["b"]


def test_heartbeats_keep_claims_alive(tmp_path):
    path = tmp_path / "s.sqlite"
    with Store(path, owner="a") as a, Store(path, owner="b") as b:
        assert a.claim_cell("e", "k1") == "claimed"
        assert a.claim_reference("task") == "claimed"
        with a.heartbeat(0.05):
            time.sleep(0.6)
            # without the heartbeat both claims would be 0.6 s old
            assert b.claim_cell("e", "k1", stale_after=0.3) == "busy"
            assert b.claim_reference("task", stale_after=0.3) == "busy"
        time.sleep(0.4)  # the thread stopped with the block
        assert b.claim_cell("e", "k1", stale_after=0.3) == "taken"
        assert b.claim_reference("task", stale_after=0.3) == "taken"
        assert b.beat() == 2
        assert a.beat() == 0


def test_a_claim_of_a_gone_process_of_this_host_is_stale(tmp_path):
    gone = subprocess.Popen([sys.executable, "-c", "pass"])
    gone.wait()  # reaped: its pid is free (reused only after the kernel's pids wrap around)
    host, now = socket.gethostname(), time.time()
    assert stale(f"{host}:{gone.pid}:t", now, 30.0, now)
    assert not stale(f"{host}:{os.getpid()}:t", now, 30.0, now)
    assert not stale(f"elsewhere:{gone.pid}:t", now, 30.0, now)  # another host: heartbeats only
    assert not stale("a", now, 30.0, now)
    assert stale(f"{host}:{os.getpid()}:t", now - 30.0, 30.0, now)
    path = tmp_path / "s.sqlite"
    with Store(path, owner=f"{host}:{gone.pid}:t") as dead, Store(path) as live:
        assert dead.claim_cell("e", "k") == "claimed"
        assert live.claim_cell("e", "k") == "taken"  # at once, not after 30 s


def test_a_cell_written_since_the_snapshot_is_finished(tmp_path):
    # a failed cell is retried by a run that saw it failed (attempts 1), but not by one that
    # saw it missing or failed once when another driver has written it again since
    path = tmp_path / "s.sqlite"
    with Store(path, owner="a") as a, Store(path, owner="b") as b:
        b.write(_row("f", "failed"))
        assert a.claim_cell("e", "f", attempts=0) == "finished"
        assert a.claim_cell("e", "f", attempts=1) == "claimed"
        b.write(_row("s", "skipped"))
        assert a.claim_cell("e", "s", attempts=1) == "finished"
        assert a.attempts("e") == {"f": ("failed", 1), "s": ("skipped", 1)}


def test_release_drops_only_its_own_claims(tmp_path):
    path = tmp_path / "s.sqlite"
    with Store(path, owner="a") as a, Store(path, owner="b") as b:
        for key in ("k1", "k2"):
            assert a.claim_cell("e", key) == "claimed"
        assert a.claim_cell("x", "k1") == "claimed"
        assert b.claim_cell("e", "k3") == "claimed"
        assert a.release("e", "k1") == 1
        assert set(a.claims("e")) == {"k2", "k3"}
        assert a.release("e") == 1
        assert a.release() == 1  # the claim in "x"
        assert a.claims("e") == {"k3": b.claims("e")["k3"]} and a.claims("x") == {}


def test_putting_a_reference_releases_its_claim(tmp_path):
    path = tmp_path / "s.sqlite"
    with Store(path, owner="a") as a, Store(path, owner="b") as b:
        assert a.claim_reference("task") == "claimed"
        assert b.claim_reference("task") == "busy"
        a.put_reference("task", np.zeros(3), {"x": 1.0}, None, {})
        assert a.claims(REFS) == {}
        assert b.claim_reference("task") == "finished"


def test_an_older_store_gets_the_claims_table_and_owner_column(tmp_path):
    path = tmp_path / "s.sqlite"
    with Store(path) as store:
        store.write(_row("k"))
    con = sqlite3.connect(path)
    with con:
        con.execute("DROP TABLE claims")
        con.execute("ALTER TABLE cells DROP COLUMN owner")
    con.close()
    with Store(path, owner="new") as store:
        assert store.claim_cell("e", "k2") == "claimed"
        store.write(_row("k2"))
        assert store.frame("e").set_index("key").owner.to_dict() == {"k": None, "k2": "new"}


# ---- the runner against other drivers -----------------------------------------------------------
@pytest.mark.slow
def test_run_takes_over_dead_claims_and_waits_for_live_ones(tmp_path, monkeypatch):
    """Another driver ("other", heartbeating) holds a cell and the reference two cells need; a
    dead one holds a cell. The run takes the dead one's cell over, leaves the rest to "other",
    returns only once "other" wrote them, and runs each cell once."""
    path = tmp_path / "s.sqlite"
    config = load_config(
        _config(2, shapings=[{"name": "none"}, {"name": "euclidean", "modes": ["potential"]}])
    )
    cells = {(c.shaping, c.seed): c for c in expand(config)}
    dead_cell, live_cell = cells[("none", 0)], cells[("none", 1)]
    ref_key = cells[("euclidean", 0)].reference_key
    with Store(path, owner="dead") as dead:
        assert dead.claim_cell("share", dead_cell.key) == "claimed"
    _age(path, "dead", 100.0)

    def built(*args):
        raise AssertionError("the run built a reference that another driver holds")

    monkeypatch.setattr(runner_module, "_build_reference", built)
    claimed, wrote = threading.Event(), []

    def other_driver() -> None:
        with Store(path, owner="other") as other, other.heartbeat(0.05):
            assert other.claim_cell("share", live_cell.key) == "claimed"
            assert other.claim_reference(ref_key) == "claimed"
            claimed.set()
            deadline = time.monotonic() + 60
            while time.monotonic() < deadline and "done" not in other.statuses("share").values():
                time.sleep(0.05)  # until the run has run the dead driver's cell
            time.sleep(0.5)
            other.put_reference(ref_key, None, None, "no reference in this test", {})
            time.sleep(0.5)
            row = runner_module._skip_row(live_cell, "written by the other driver")
            other.write({**row, "status": "done", "reason": None, "metrics": {"auc": 0.5}})
            wrote.append(time.monotonic())

    thread = threading.Thread(target=other_driver)
    thread.start()
    try:
        assert claimed.wait(30)
        with Store(path, owner="me") as store:
            summary = run(config, store, workers=1, quiet=True, stale_after=1.0)
            returned = time.monotonic()
            df = store.frame("share").set_index(["shaping", "seed"])
            assert store.claims("share") == {} and store.claims(REFS) == {}
    finally:
        thread.join()
    assert wrote and returned > wrote[0]
    assert (summary["total"], summary["done"], summary["skipped"]) == (4, 1, 2)
    assert (summary["others"], summary["taken_over"], summary["failed"]) == (1, 1, 0)
    assert (df.attempts == 1).all()
    assert df.owner.to_dict() == {
        ("none", 0): "me",
        ("none", 1): "other",
        ("euclidean", 0): "me",
        ("euclidean", 1): "me",
    }
    assert df.loc[("euclidean", 0), "reason"] == "no reference in this test"
    assert df.loc[("none", 1), "metrics"] == {"auc": 0.5}


def test_run_validates_stale_after(tmp_path, capsys):
    with Store(tmp_path / "s.sqlite") as store, pytest.raises(ValueError, match="stale_after"):
        run(load_config(_config(1)), store, workers=1, quiet=True, stale_after=0)
    config = tmp_path / "c.yaml"
    config.write_text(yaml.safe_dump(_config(1)))
    store = tmp_path / "t.sqlite"
    for value in ("0", "nan"):
        assert main(["run", str(config), "--store", str(store), "--stale-after", value]) == 2
        assert "--stale-after must be positive" in capsys.readouterr().err
    assert not store.exists()  # nothing ran


# ---- files that are not stores ------------------------------------------------------------------
def _not_stores(tmp_path: Path) -> dict[str, tuple[Path, str]]:
    rng = np.random.default_rng(0)
    out = {}
    out["random"] = (tmp_path / "random.sqlite", "not an SQLite database")
    out["random"][0].write_bytes(rng.bytes(5000))
    out["garbled"] = (tmp_path / "garbled.sqlite", "unreadable SQLite database")
    out["garbled"][0].write_bytes(b"SQLite format 3\x00" + rng.bytes(5000))
    out["foreign"] = (tmp_path / "foreign.sqlite", "without the table(s) cells, experiments, refs")
    con = sqlite3.connect(out["foreign"][0])
    with con:
        con.execute("CREATE TABLE songs (title TEXT)")
        con.execute("INSERT INTO songs VALUES ('a')")
    con.close()
    out["columns"] = (tmp_path / "columns.sqlite", "table cells lacks config, curve")
    con = sqlite3.connect(out["columns"][0])
    with con:
        for table in ("experiments", "refs"):
            con.execute(f"CREATE TABLE {table} (x)")
        con.execute(
            "CREATE TABLE cells (experiment, key, status, task, shaping, mode, learner, seed,"
            " metrics, reason, traceback, versions, git_revision, wall_time_s, finished,"
            " attempts)"
        )
    con.close()
    return out


@pytest.mark.parametrize("kind", ["random", "garbled", "foreign", "columns"])
def test_a_file_that_is_not_a_store_is_refused_and_kept(tmp_path, kind):
    path, why = _not_stores(tmp_path)[kind]
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    with pytest.raises(StoreError, match=re.escape(why)) as err:
        Store(path)
    assert err.value.path == str(path) and str(path) in str(err.value)
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before  # nothing written


def test_an_empty_file_becomes_a_store(tmp_path):
    path = tmp_path / "s.sqlite"
    path.touch()
    with Store(path) as store:
        store.write(_row("k"))
        assert store.statuses("e") == {"k": "done"}


@pytest.mark.parametrize("command", ["run", "report", "list"])
def test_the_cli_reports_a_file_that_is_not_a_store_in_one_line(tmp_path, capsys, command):
    config = tmp_path / "c.yaml"
    config.write_text(yaml.safe_dump(_config(1)))
    for path, _ in _not_stores(tmp_path).values():
        before = path.read_bytes()
        args = {"run": ["run", str(config)], "report": ["report", "share"], "list": ["list"]}
        assert main([*args[command], "--store", str(path)]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and err.startswith(f"lfd-bench: {path} is not an lfd-bench")
        assert "Move it aside, or pass --store elsewhere." in err
        assert path.read_bytes() == before


@pytest.mark.slow
def test_lfd_bench_run_on_a_corrupt_store_exits_2_without_a_traceback(tmp_path):
    path, _ = _not_stores(tmp_path)["random"]
    before = path.read_bytes()
    config = tmp_path / "c.yaml"
    config.write_text(yaml.safe_dump(_config(1)))
    cmd = [sys.executable, "-m", "baselines.bench", "run", str(config), "--store", str(path)]
    out = subprocess.run(cmd, cwd=REPO, env={**os.environ, "PYTHONPATH": REPO},
                         capture_output=True, text=True, timeout=120)  # fmt: skip
    assert out.returncode == 2
    assert "Traceback" not in out.stderr
    assert out.stderr.strip().splitlines() == [
        f"lfd-bench: {path} is not an lfd-bench results store: not an SQLite database. "
        "Move it aside, or pass --store elsewhere."
    ]
    assert path.read_bytes() == before


# ---- drivers as processes -----------------------------------------------------------------------
def _proc_table() -> dict[int, tuple[int, int, str]]:
    """``{pid: (ppid, start time, state)}`` of every process (Linux ``/proc``)."""
    table = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                stat = Path(f"/proc/{entry}/stat").read_text()
            except OSError:
                continue  # gone meanwhile
            fields = stat[stat.rindex(")") + 2 :].split()
            table[int(entry)] = (int(fields[1]), int(fields[19]), fields[0])
    return table


def _descendants(pid: int) -> dict[int, int]:
    """``{pid: start time}`` of the living descendants of ``pid``."""
    table = _proc_table()
    out, todo = {}, [pid]
    while todo:
        parent = todo.pop()
        for child, (ppid, start, _) in table.items():
            if ppid == parent and child not in out:
                out[child] = start
                todo.append(child)
    return out


def _alive(procs: dict[int, int]) -> list[int]:
    """Which of ``{pid: start time}`` still run (not reused, not a zombie)."""
    table = _proc_table()
    return [p for p, start in procs.items()
            if p in table and table[p][1] == start and table[p][2] != "Z"]  # fmt: skip


def _cmd(config: Path, store: Path, *extra: str) -> list[str]:
    return [sys.executable, "-m", "baselines.bench", "run", str(config), "--store", str(store),
            "--quiet", "--no-report", *extra]  # fmt: skip


def _popen(cmd: list[str]) -> subprocess.Popen:
    return subprocess.Popen(cmd, cwd=REPO, env={**os.environ, "PYTHONPATH": REPO},
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)  # fmt: skip


def _store_rows(path: Path, where: str = "1") -> int:
    if not path.exists():
        return 0
    con = sqlite3.connect(path, timeout=30)
    try:
        return con.execute(f"SELECT COUNT(*) FROM cells WHERE {where}").fetchone()[0]
    except sqlite3.OperationalError:  # the tables are not there yet
        return 0
    finally:
        con.close()


def _claims(path: Path, where: str) -> int:
    if not path.exists():
        return 0
    con = sqlite3.connect(path, timeout=30)
    try:
        return con.execute(f"SELECT COUNT(*) FROM claims WHERE {where}").fetchone()[0]
    except sqlite3.OperationalError:  # the tables are not there yet
        return 0
    finally:
        con.close()


def _wait_for(condition, procs: list[subprocess.Popen], timeout: float = 120.0) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, "timed out"
        assert all(p.poll() is None for p in procs), "a driver ended before it could be killed"
        time.sleep(0.2)


def _end(procs: list[subprocess.Popen], children: dict[int, int]) -> None:
    """Kill what a test started and is still running; close the pipes."""
    for pid in _alive(children):
        os.kill(pid, signal.SIGKILL)
    for p in procs:
        if p.poll() is None:
            p.kill()
            p.wait()
        for pipe in (p.stdout, p.stderr):
            if pipe is not None:
                pipe.close()


_ORPHAN = """
import os, subprocess, sys, time
child = subprocess.Popen([sys.executable, "-c", (
    "import os, time\\n"
    "from baselines.bench.watch import watch_driver\\n"
    f"watch_driver({os.getpid()}, 0.1, pdeathsig={sys.argv[1]})\\n"
    "print('watching', flush=True)\\n"
    "time.sleep(60)\\n"
)])
print(child.pid, flush=True)
time.sleep(60)
"""


@pytest.mark.parametrize("pdeathsig", [True, False])
def test_a_watched_process_ends_with_its_parent(pdeathsig):
    """Both watches (the kernel's parent-death signal, the polling thread) end an orphan."""
    parent = subprocess.Popen([sys.executable, "-c", _ORPHAN, str(pdeathsig)], cwd=REPO,
                              env={**os.environ, "PYTHONPATH": REPO}, stdout=subprocess.PIPE,
                              text=True)  # fmt: skip
    child: dict[int, int] = {}
    try:
        pid = int(parent.stdout.readline())
        child = {pid: _proc_table()[pid][1]}
        assert parent.stdout.readline() == "watching\n"  # the child inherited the pipe
        time.sleep(0.3)
        assert _alive(child) == [pid]
        os.kill(parent.pid, signal.SIGKILL)
        parent.wait()
        deadline = time.monotonic() + 5
        while _alive(child) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert _alive(child) == []
    finally:
        _end([parent], child)


@pytest.mark.slow
def test_a_sigkilled_drivers_workers_and_resource_tracker_exit(tmp_path):
    config = tmp_path / "c.yaml"
    # cells far longer than the 10 s: a worker must not just end with its cell
    config.write_text(yaml.safe_dump(_config(4, steps=30_000)))
    store = tmp_path / "s.sqlite"
    driver = _popen(_cmd(config, store, "--workers", "2"))
    children: dict[int, int] = {}

    def kinds() -> list[str]:
        names = []
        for pid in _descendants(driver.pid):
            with contextlib.suppress(OSError):
                cmdline = Path(f"/proc/{pid}/cmdline").read_bytes()
                names.append("worker" if b"spawn_main" in cmdline else "tracker"
                             if b"resource_tracker" in cmdline else "other")  # fmt: skip
        return sorted(names)

    try:
        # both workers have a cell (the driver claims each just before it submits it)
        _wait_for(lambda: _claims(store, "1") == 2 and kinds() == ["tracker", "worker", "worker"],
                  [driver])  # fmt: skip
        time.sleep(2.0)  # the workers are into their cells
        children = _descendants(driver.pid)
        assert len(children) == 3
        os.kill(driver.pid, signal.SIGKILL)
        driver.wait()
        deadline = time.monotonic() + 10
        while _alive(children) and time.monotonic() < deadline:
            time.sleep(0.2)
        assert _alive(children) == []
    finally:
        _end([driver], children)


def _summary(stdout: str) -> dict[str, int]:
    pattern = (
        r"(\d+) cells, (\d+) already in the store, (\d+) done, (\d+) failed, (\d+) skipped"
        r"(?:, (\d+) by other drivers)?(?:, (\d+) taken over)?"
    )
    m = re.search(pattern, stdout)
    assert m, stdout
    keys = ("total", "already_done", "done", "failed", "skipped", "others", "taken_over")
    return {k: int(v or 0) for k, v in zip(keys, m.groups(), strict=True)}


@pytest.mark.slow
def test_two_drivers_split_a_grid_and_run_each_cell_once(tmp_path):
    raw = _config(4, steps=100)
    config = tmp_path / "c.yaml"
    config.write_text(yaml.safe_dump(raw))
    store = tmp_path / "s.sqlite"
    # heartbeats every 2 s keep the claims of cells that take longer than 10 s (the first
    # imports torch) from going stale
    drivers = [_popen(_cmd(config, store, "--workers", "1", "--stale-after", "10"))
               for _ in range(2)]  # fmt: skip
    try:
        outs = [d.communicate(timeout=180) for d in drivers]
    finally:
        _end(drivers, {})
    assert [d.returncode for d in drivers] == [0, 0], outs
    with Store(store) as s:
        df = s.frame("share").set_index("key")
    assert sorted(df.index) == sorted(c.key for c in expand(load_config(raw)))
    assert set(df.status) == {"done"} and (df.attempts == 1).all()  # each cell ran once
    ran = [sum(f":{d.pid}:" in o for o in df.owner) for d in drivers]
    assert sum(ran) == 4 and min(ran) >= 1  # split between the two
    for (out, _), mine, theirs in zip(outs, ran, ran[::-1], strict=True):
        # each driver returned with the whole grid: its own cells and the other's
        counts = _summary(out)
        assert (counts["total"], counts["done"], counts["others"]) == (4, mine, theirs)


@pytest.mark.slow
def test_a_sigkilled_drivers_cells_are_taken_over_once(tmp_path):
    raw = _config(6, steps=100)
    config = tmp_path / "c.yaml"
    config.write_text(yaml.safe_dump(raw))
    store = tmp_path / "s.sqlite"
    # the second takes the cell the first was running over at once: the first's process is gone
    first, second = (_popen(_cmd(config, store, "--workers", "1")) for _ in range(2))
    try:
        mine = f"owner LIKE '%:{first.pid}:%'"

        def running() -> bool:  # the first finished a cell and holds the claim on the next
            return _store_rows(store, mine) >= 1 and _claims(store, mine) == 1

        _wait_for(running, [first, second])
        os.kill(first.pid, signal.SIGKILL)
        first.wait()
        with Store(store) as s:
            before = s.frame("share").set_index("key")
        out, err = second.communicate(timeout=180)
    finally:
        _end([first, second], {})
    assert second.returncode == 0, err
    by_first = before[before.owner.str.contains(f":{first.pid}:")]
    assert 1 <= len(by_first) and len(before) < 6
    with Store(store) as s:
        after = s.frame("share").set_index("key")
        assert s.claims("share") == {}
    assert sorted(after.index) == sorted(c.key for c in expand(load_config(raw)))
    assert set(after.status) == {"done"} and (after.attempts == 1).all()  # none lost or doubled
    kept = after.loc[by_first.index]
    assert list(kept.owner) == list(by_first.owner)  # cells the first finished were not rerun
    assert list(kept.finished) == list(by_first.finished)
    counts = _summary(out)
    assert counts["taken_over"] == 1  # the cell the first was running when it died
    assert counts["done"] == 6 - len(by_first)
    assert counts["already_done"] + counts["others"] == len(by_first)
    assert (after.owner.str.contains(f":{second.pid}:")).sum() == counts["done"]
