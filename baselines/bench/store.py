"""The results store: one SQLite file (standard library ``sqlite3``, WAL mode), no server.

One row per cell in ``cells``, keyed by (experiment, cell hash), written in its own transaction
by a driver (workers return results; no shared file system is needed). A process killed
mid-grid therefore loses only the cells in flight: every committed row survives (WAL with
``synchronous=NORMAL`` is durable against a crash of the process), and the primary key makes a
duplicate impossible. Rows have ``status`` ``done``, ``failed`` (with the traceback; retried on
the next run) or ``skipped`` (with the reason the learner does not apply), ``attempts`` (how
many times the cell was written) and ``owner`` (the driver that wrote it). References built from
demonstrations are cached per task in ``refs``. The report reads the store with pandas
(:func:`Store.frame`).

Several drivers (``lfd-bench run`` processes on one machine) can share a store and split a
grid: a driver *claims* a cell (a row of ``claims``: cell, owner, heartbeat) in one transaction
before it runs it, and only if the cell is unclaimed, claimed by itself, or claimed by an owner
whose heartbeat is older than ``stale_after`` seconds or whose process on this host is gone (a
dead driver: its claim is taken over, see :func:`stale`).
A driver refreshes the heartbeats of all its claims from a background thread
(:meth:`Store.heartbeat`); writing a cell releases its claim in the same transaction. References
are claimed the same way (scope :data:`REFS`), so one driver builds each.

Opening a file that is not a store (not SQLite, or SQLite without the store's tables) raises
:class:`StoreError` and leaves the file as it is.

Raw cells travel with a results folder (issue 21, as Open RL Benchmark publishes raw runs): the
report writes the experiment's rows, tracebacks left out, to ``<results>/cells.jsonl.gz``
(:data:`RAW_CELLS`, :func:`write_raw_cells`), and ``lfd-bench run <config> --resume-committed``
first imports the done and skipped rows of that file whose cells its grid has and its store
lacks (:meth:`Store.import_rows`), so a run on a new machine resumes from the committed cells
and anyone can recompute the statistics without running what the file holds. Without the flag
a run ignores the file (the README's main job runs its cells for real).
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import secrets
import socket
import sqlite3
import threading
import time
from collections.abc import Iterable, Iterator
from typing import Any, Literal

import numpy as np
import pandas as pd

from baselines.bench import STALE_AFTER_S  # seconds without a heartbeat: a claim is taken over

__all__ = ["HEARTBEAT_S", "REFS", "STALE_AFTER_S", "Claim", "Store", "StoreError", "stale"]

#: Seconds between a driver's heartbeats (at most; a fifth of ``stale_after`` when that is less).
HEARTBEAT_S = 2.0
#: The claim scope of references (not an experiment name: those match ``[A-Za-z0-9_.-]+``).
REFS = "#refs"

#: What :meth:`Store.claim_cell` and :meth:`Store.claim_reference` found: ``claimed`` (free, or
#: already ours), ``taken`` (taken over from an owner without a heartbeat for ``stale_after``),
#: ``busy`` (a live other owner holds it) or ``finished`` (written by someone else meanwhile).
Claim = Literal["claimed", "taken", "busy", "finished"]

_SCHEMA = """
CREATE TABLE IF NOT EXISTS cells (
    experiment TEXT NOT NULL,
    key TEXT NOT NULL,
    status TEXT NOT NULL CHECK (status IN ('done', 'failed', 'skipped')),
    task TEXT NOT NULL,
    shaping TEXT NOT NULL,
    mode TEXT NOT NULL,
    learner TEXT NOT NULL,
    seed INTEGER NOT NULL,
    config TEXT NOT NULL,
    metrics TEXT,
    curve TEXT,
    reason TEXT,
    traceback TEXT,
    versions TEXT,
    git_revision TEXT,
    wall_time_s REAL,
    finished REAL NOT NULL,
    attempts INTEGER NOT NULL DEFAULT 1,
    owner TEXT,
    PRIMARY KEY (experiment, key)
);
CREATE TABLE IF NOT EXISTS refs (
    task_key TEXT PRIMARY KEY,
    reference BLOB,
    scales TEXT,
    reason TEXT,
    info TEXT
);
CREATE TABLE IF NOT EXISTS experiments (
    experiment TEXT PRIMARY KEY,
    config TEXT NOT NULL,
    updated REAL NOT NULL
);
CREATE TABLE IF NOT EXISTS claims (
    scope TEXT NOT NULL,
    key TEXT NOT NULL,
    owner TEXT NOT NULL,
    heartbeat REAL NOT NULL,
    PRIMARY KEY (scope, key)
);
"""
#: Columns added after the first stores were written: added to an older store when it is opened.
_ADDED = {"cells": {"owner": "TEXT"}}
#: Tables added after the first stores were written: created in an older store.
_ADDED_TABLES = {"claims"}


def _schema_columns() -> dict[str, set[str]]:
    con = sqlite3.connect(":memory:")
    try:
        con.executescript(_SCHEMA)
        return {
            t: {r[1] for r in con.execute(f"PRAGMA table_info({t})")}
            for (t,) in con.execute("SELECT name FROM sqlite_master WHERE type='table'")
        }
    finally:
        con.close()


#: The columns a store's tables must have (its tables may have more).
_REQUIRED = {
    t: cols - set(_ADDED.get(t, {})) for t, cols in _schema_columns().items()
    if t not in _ADDED_TABLES
}  # fmt: skip
_SQLITE_HEADER = b"SQLite format 3\x00"


class StoreError(ValueError):
    """``path`` is not a results store (``reason`` says why); the file was left as it is."""

    def __init__(self, path: str, reason: str) -> None:
        self.path, self.reason = path, reason
        super().__init__(
            f"{path} is not an lfd-bench store: {reason}; move it aside or use another path"
        )


def _new_owner() -> str:
    return f"{socket.gethostname()}:{os.getpid()}:{secrets.token_hex(4)}"


def stale(owner: str, heartbeat: float, stale_after: float, now: float | None = None) -> bool:
    """Whether a claim of ``owner`` last refreshed at ``heartbeat`` may be taken over: its
    heartbeat is ``stale_after`` seconds old, or ``owner`` (host:pid:token) is a process of this
    host that no longer exists (a driver killed a moment ago need not be waited for)."""
    if (time.time() if now is None else now) - heartbeat >= stale_after:
        return True
    host_pid, _, _token = owner.rpartition(":")
    host, _, pid = host_pid.rpartition(":")
    if host != socket.gethostname() or not pid.isdigit():
        return False
    try:
        os.kill(int(pid), 0)
    except ProcessLookupError:
        return True
    except OSError:  # someone else's process: alive
        return False
    return False


def _check(con: sqlite3.Connection, path: str) -> None:
    """Raise :class:`StoreError` unless ``con`` is an empty database or a store (reads only)."""
    try:
        names = [r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type='table'")]
        tables = {t: {r[1] for r in con.execute(f"PRAGMA table_info('{t}')")} for t in names}
    except sqlite3.OperationalError:
        raise  # locked or unreadable: about access, not the file's content
    except sqlite3.DatabaseError as err:
        raise StoreError(path, f"an unreadable SQLite database ({err})") from None
    if not tables:
        return  # a new store (or one whose creation was interrupted)
    missing = sorted(set(_REQUIRED) - set(tables))
    if missing:
        raise StoreError(
            path,
            f"an SQLite database without the table(s) {', '.join(missing)} "
            f"(it has: {', '.join(sorted(tables))})",
        )
    for table, required in _REQUIRED.items():
        lacking = sorted(required - tables[table])
        if lacking:
            raise StoreError(
                path, f"an SQLite database whose table {table} lacks {', '.join(lacking)}"
            )


def _is_nan(v: Any) -> bool:
    return isinstance(v, float) and v != v


#: Name of the raw cells file in a results folder (:func:`write_raw_cells`).
RAW_CELLS = "cells.jsonl.gz"


def write_raw_cells(path: str | os.PathLike, rows: list[dict[str, Any]]) -> None:
    """Write ``rows`` (:meth:`Store.raw_rows`) to ``path`` as gzip-compressed JSON lines,
    byte-for-byte the same for the same rows (no time stamp in the gzip header), atomically."""
    import gzip

    text = "".join(json.dumps(r, sort_keys=True, default=_json_default) + "\n" for r in rows)
    tmp = f"{os.fspath(path)}.tmp{os.getpid()}"
    with open(tmp, "wb") as f, gzip.GzipFile(fileobj=f, mode="wb", mtime=0, filename="") as z:
        z.write(text.encode())
    os.replace(tmp, path)


def read_raw_cells(path: str | os.PathLike) -> list[dict[str, Any]]:
    """The rows of a raw cells file (:func:`write_raw_cells`).

    Raises
    ------
    StoreError
        The file is not gzip-compressed JSON lines of cell rows.
    """
    import gzip

    try:
        with gzip.open(path, "rt") as f:
            rows = [json.loads(line) for line in f if line.strip()]
    except (OSError, EOFError, json.JSONDecodeError, UnicodeDecodeError) as err:
        raise StoreError(os.fspath(path), f"not a raw cells file ({err})") from None
    need = {"experiment", "key", "status", "task", "shaping", "mode", "learner", "seed", "config"}
    for i, r in enumerate(rows):
        if not isinstance(r, dict) or not need <= set(r):
            missing = sorted(need - set(r)) if isinstance(r, dict) else "a JSON object"
            raise StoreError(
                os.fspath(path), f"line {i + 1}: expected a cell row, missing {missing}"
            )
    return rows


def _json_default(v: Any) -> Any:
    if isinstance(v, np.generic):
        return v.item()
    raise TypeError(f"{type(v).__name__} is not JSON serialisable")


class Store:
    """A results store at ``path`` (created with its directory if missing).

    Parameters
    ----------
    path : str or path
        The SQLite file. A directory created for it gets a ``.gitignore`` of ``*`` so that the
        store is never committed.
    owner : str, optional
        Who claims and writes cells through this object; default host:pid:random token.

    Raises
    ------
    StoreError
        ``path`` exists and is not a store: not an SQLite database, or one without the store's
        tables and columns. The file is not modified.
    """

    def __init__(self, path: str | os.PathLike, *, owner: str | None = None) -> None:
        self.path = os.fspath(path)
        self.owner = owner or _new_owner()
        if os.path.exists(self.path):
            if not os.path.isfile(self.path):
                raise StoreError(self.path, "not a file")
            with open(self.path, "rb") as f:
                head = f.read(len(_SQLITE_HEADER))
            if head and head != _SQLITE_HEADER:
                raise StoreError(self.path, "not an SQLite database")
        directory = os.path.dirname(os.path.abspath(self.path))
        if not os.path.isdir(directory):
            os.makedirs(directory)
            with open(os.path.join(directory, ".gitignore"), "w") as f:
                f.write("*\n")
        self._con = sqlite3.connect(self.path, timeout=60.0, isolation_level=None)
        try:
            _check(self._con, self.path)
            self._con.execute("PRAGMA journal_mode=WAL")
            self._con.execute("PRAGMA synchronous=NORMAL")
            with self._transaction():  # all tables at once: a concurrent opener sees all or none
                for statement in _SCHEMA.split(";"):
                    if statement.strip():
                        self._con.execute(statement)
                for table, added in _ADDED.items():
                    have = {r[1] for r in self._con.execute(f"PRAGMA table_info({table})")}
                    for column, decl in added.items():
                        if column not in have:
                            self._con.execute(f"ALTER TABLE {table} ADD COLUMN {column} {decl}")
        except BaseException:
            self._con.close()
            raise

    def close(self) -> None:
        self._con.close()

    def __enter__(self) -> Store:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ---- cells ---------------------------------------------------------------------------
    def write(self, row: dict[str, Any]) -> None:
        """Insert or replace one cell in its own transaction, releasing this owner's claim on it.

        ``row`` has the columns of ``cells`` (``metrics``, ``curve``, ``config``, ``versions``
        as JSON-serialisable objects); ``attempts`` counts the writes of the same cell and
        ``owner`` defaults to this store's :attr:`owner`.
        """
        self.write_many([row])

    def write_many(self, rows: Iterable[dict[str, Any]]) -> None:
        """Write several cells in one transaction (the synthetic benchmark; the runner writes
        one at a time), releasing this owner's claims on them."""
        enc = [self._encode({"owner": self.owner, **r}) for r in rows]
        with self._transaction():
            self._con.executemany(
                "INSERT INTO cells (experiment, key, status, task, shaping, mode, learner, seed,"
                " config, metrics, curve, reason, traceback, versions, git_revision,"
                " wall_time_s, finished, owner) VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)"
                " ON CONFLICT (experiment, key) DO UPDATE SET status=excluded.status,"
                " config=excluded.config, metrics=excluded.metrics, curve=excluded.curve,"
                " reason=excluded.reason, traceback=excluded.traceback,"
                " versions=excluded.versions, git_revision=excluded.git_revision,"
                " wall_time_s=excluded.wall_time_s, finished=excluded.finished,"
                " owner=excluded.owner, attempts=attempts+1",
                enc,
            )
            self._con.executemany(
                "DELETE FROM claims WHERE scope=? AND key=? AND owner=?",
                [(e[0], e[1], self.owner) for e in enc],
            )

    @staticmethod
    def _encode(r: dict[str, Any]) -> tuple:
        def js(v: Any) -> str | None:
            return None if v is None else json.dumps(v, sort_keys=True)

        return (
            r["experiment"], r["key"], r["status"], r["task"], r["shaping"], r["mode"],
            r["learner"], int(r["seed"]), js(r["config"]), js(r.get("metrics")),
            js(r.get("curve")), r.get("reason"), r.get("traceback"), js(r.get("versions")),
            r.get("git_revision"), r.get("wall_time_s"), r.get("finished", time.time()),
            r.get("owner"),
        )  # fmt: skip

    def _transaction(self) -> Any:
        con = self._con

        class _Tx:
            def __enter__(self) -> None:
                con.execute("BEGIN IMMEDIATE")

            def __exit__(self, exc_type: Any, *rest: Any) -> None:
                con.execute("COMMIT" if exc_type is None else "ROLLBACK")

        return _Tx()

    def statuses(self, experiment: str) -> dict[str, str]:
        """``{cell hash: status}`` of every stored cell of ``experiment``."""
        cur = self._con.execute("SELECT key, status FROM cells WHERE experiment=?", (experiment,))
        return dict(cur.fetchall())

    def attempts(self, experiment: str) -> dict[str, tuple[str, int]]:
        """``{cell hash: (status, attempts)}`` of every stored cell of ``experiment``."""
        cur = self._con.execute(
            "SELECT key, status, attempts FROM cells WHERE experiment=?", (experiment,)
        )
        return {k: (status, n) for k, status, n in cur.fetchall()}

    # ---- claims --------------------------------------------------------------------------
    def claim_cell(
        self, experiment: str, key: str, attempts: int = 0, stale_after: float = STALE_AFTER_S
    ) -> Claim:
        """Claim a cell before running it, in one transaction.

        ``attempts`` is the cell's ``attempts`` when the caller decided to run it (0: not in the
        store): a cell written since (or done or skipped) is ``finished``, not claimed.
        """

        def finished() -> bool:
            row = self._con.execute(
                "SELECT status, attempts FROM cells WHERE experiment=? AND key=?",
                (experiment, key),
            ).fetchone()
            return row is not None and (row[0] in ("done", "skipped") or row[1] != attempts)

        return self._claim(experiment, key, finished, stale_after)

    def claim_reference(self, task_key: str, stale_after: float = STALE_AFTER_S) -> Claim:
        """Claim a reference before building it (``finished``: it is in ``refs`` now)."""

        def finished() -> bool:
            sql = "SELECT 1 FROM refs WHERE task_key=?"
            return self._con.execute(sql, (task_key,)).fetchone() is not None

        return self._claim(REFS, task_key, finished, stale_after)

    def _claim(self, scope: str, key: str, finished: Any, stale_after: float) -> Claim:
        now = time.time()
        with self._transaction():
            if finished():
                return "finished"
            row = self._con.execute(
                "SELECT owner, heartbeat FROM claims WHERE scope=? AND key=?", (scope, key)
            ).fetchone()
            if row is None:
                self._con.execute(
                    "INSERT INTO claims VALUES (?,?,?,?)", (scope, key, self.owner, now)
                )
                return "claimed"
            if row[0] != self.owner and not stale(row[0], row[1], stale_after, now):
                return "busy"
            self._con.execute(
                "UPDATE claims SET owner=?, heartbeat=? WHERE scope=? AND key=?",
                (self.owner, now, scope, key),
            )
            return "claimed" if row[0] == self.owner else "taken"

    def release(self, scope: str | None = None, key: str | None = None) -> int:
        """Drop this owner's claim on ``key`` of ``scope`` (an experiment or :data:`REFS`), or
        all its claims of ``scope``, or all its claims; return how many were dropped."""
        sql, args = "DELETE FROM claims WHERE owner=?", [self.owner]
        if scope is not None:
            sql, args = sql + " AND scope=?", [*args, scope]
        if key is not None:
            sql, args = sql + " AND key=?", [*args, key]
        with self._transaction():
            return self._con.execute(sql, args).rowcount

    def claims(self, scope: str) -> dict[str, tuple[str, float]]:
        """``{key: (owner, heartbeat)}`` of the claims of ``scope`` (an experiment or
        :data:`REFS`); ``heartbeat`` is a ``time.time()``."""
        cur = self._con.execute("SELECT key, owner, heartbeat FROM claims WHERE scope=?", (scope,))
        return {k: (owner, beat) for k, owner, beat in cur.fetchall()}

    def beat(self) -> int:
        """Refresh the heartbeat of all of this owner's claims; return how many there are."""
        with self._transaction():
            return self._con.execute(
                "UPDATE claims SET heartbeat=? WHERE owner=?", (time.time(), self.owner)
            ).rowcount

    @contextlib.contextmanager
    def heartbeat(self, interval: float = HEARTBEAT_S) -> Iterator[None]:
        """While in the block, a daemon thread (with its own connection) refreshes this
        owner's claims every ``interval`` seconds."""
        stop = threading.Event()

        def beat() -> None:
            con = sqlite3.connect(self.path, timeout=60.0, isolation_level=None)
            try:
                while not stop.wait(interval):
                    with contextlib.suppress(sqlite3.OperationalError):  # locked: next beat
                        con.execute(
                            "UPDATE claims SET heartbeat=? WHERE owner=?",
                            (time.time(), self.owner),
                        )
            finally:
                con.close()

        thread = threading.Thread(target=beat, name="lfd-bench-heartbeat", daemon=True)
        thread.start()
        try:
            yield
        finally:
            stop.set()
            thread.join()

    def experiments(self) -> pd.DataFrame:
        """Experiments with their cell counts per status."""
        return pd.read_sql_query(
            "SELECT experiment, SUM(status='done') AS done, SUM(status='failed') AS failed,"
            " SUM(status='skipped') AS skipped FROM cells GROUP BY experiment ORDER BY experiment",
            self._con,
        )

    def frame(self, experiment: str, columns: str = "*") -> pd.DataFrame:
        """The cells of ``experiment`` as a DataFrame, JSON columns decoded."""
        df = pd.read_sql_query(
            f"SELECT {columns} FROM cells WHERE experiment=? ORDER BY task, learner, shaping,"
            " mode, seed",
            self._con,
            params=(experiment,),
        )
        for col in ("config", "metrics", "curve", "versions"):
            if col in df:
                df[col] = [json.loads(v) if isinstance(v, str) else None for v in df[col]]
        return df

    def raw_rows(self, experiment: str) -> list[dict[str, Any]]:
        """The cells of ``experiment`` as they travel (:func:`write_raw_cells`): every column but
        ``traceback``, ``owner`` and ``attempts``; a failed cell keeps its error's last line in
        ``reason``. Sorted by key."""
        df = self.frame(experiment)
        rows = []
        for r in df.sort_values("key").to_dict("records"):
            tb = r.pop("traceback", None)
            for col in ("owner", "attempts"):
                r.pop(col, None)
            if r["status"] == "failed" and tb:
                r["reason"] = tb.strip().splitlines()[-1]
            rows.append({k: (None if _is_nan(v) else v) for k, v in r.items()})
        return rows

    def import_rows(self, rows: Iterable[dict[str, Any]], keys: set[str] | None = None) -> int:
        """Write the done and skipped ``rows`` (:meth:`raw_rows`) whose cell this store does not
        hold finished (and whose key is in ``keys``, if given); return how many were written.
        A failed row is not imported: its cell runs again."""
        have: dict[str, set[str]] = {}
        new = []
        for r in rows:
            if r.get("status") not in ("done", "skipped") or (
                keys is not None and r["key"] not in keys
            ):
                continue
            exp = r["experiment"]
            if exp not in have:
                have[exp] = {k for k, st in self.statuses(exp).items() if st in ("done", "skipped")}
            if r["key"] not in have[exp]:
                new.append(r)
        if new:
            self.write_many(new)
        return len(new)

    def set_experiment(self, experiment: str, config: dict[str, Any]) -> None:
        with self._transaction():
            self._con.execute(
                "INSERT OR REPLACE INTO experiments VALUES (?,?,?)",
                (experiment, json.dumps(config, sort_keys=True), time.time()),
            )

    def experiment_config(self, experiment: str) -> dict[str, Any] | None:
        row = self._con.execute(
            "SELECT config FROM experiments WHERE experiment=?", (experiment,)
        ).fetchone()
        return None if row is None else json.loads(row[0])

    # ---- references ----------------------------------------------------------------------
    def get_reference(self, task_key: str) -> dict[str, Any] | None:
        """The cached reference of a task: ``{"reference", "scales", "reason", "info"}``."""
        row = self._con.execute(
            "SELECT reference, scales, reason, info FROM refs WHERE task_key=?", (task_key,)
        ).fetchone()
        if row is None:
            return None
        ref = None if row[0] is None else np.load(io.BytesIO(row[0]), allow_pickle=False)
        return {
            "reference": ref,
            "scales": json.loads(row[1]) if row[1] else None,
            "reason": row[2],
            "info": json.loads(row[3]) if row[3] else {},
        }

    def put_reference(
        self,
        task_key: str,
        reference: np.ndarray | None,
        scales: dict[str, float] | None,
        reason: str | None,
        info: dict[str, Any],
    ) -> None:
        """Cache a task's reference, releasing this owner's claim on it."""
        blob = None
        if reference is not None:
            buf = io.BytesIO()
            np.save(buf, np.asarray(reference, dtype=np.float64), allow_pickle=False)
            blob = buf.getvalue()
        with self._transaction():
            self._con.execute(
                "INSERT OR REPLACE INTO refs VALUES (?,?,?,?,?)",
                (task_key, blob, json.dumps(scales) if scales else None, reason, json.dumps(info)),
            )
            self._con.execute(
                "DELETE FROM claims WHERE scope=? AND key=? AND owner=?",
                (REFS, task_key, self.owner),
            )
