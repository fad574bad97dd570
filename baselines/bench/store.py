"""The results store: one SQLite file (standard library ``sqlite3``, WAL mode), no server.

One row per cell in ``cells``, keyed by (experiment, cell hash), written in its own transaction
by the driver alone (workers return results; no shared file system is needed). A process killed
mid-grid therefore loses only the cells in flight: every committed row survives (WAL with
``synchronous=NORMAL`` is durable against a crash of the process), and the primary key makes a
duplicate impossible. Rows have ``status`` ``done``, ``failed`` (with the traceback; retried on
the next run) or ``skipped`` (with the reason the learner does not apply). References built from
demonstrations are cached per task in ``refs``. The report reads the store with pandas
(:func:`Store.frame`).
"""

from __future__ import annotations

import io
import json
import os
import sqlite3
import time
from collections.abc import Iterable
from typing import Any

import numpy as np
import pandas as pd

__all__ = ["Store"]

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
"""


class Store:
    """A results store at ``path`` (created with its directory if missing).

    Parameters
    ----------
    path : str or path
        The SQLite file. A directory created for it gets a ``.gitignore`` of ``*`` so that the
        store is never committed.
    """

    def __init__(self, path: str | os.PathLike) -> None:
        self.path = os.fspath(path)
        directory = os.path.dirname(os.path.abspath(self.path))
        if not os.path.isdir(directory):
            os.makedirs(directory)
            with open(os.path.join(directory, ".gitignore"), "w") as f:
                f.write("*\n")
        self._con = sqlite3.connect(self.path, timeout=60.0, isolation_level=None)
        self._con.execute("PRAGMA journal_mode=WAL")
        self._con.execute("PRAGMA synchronous=NORMAL")
        self._con.executescript(_SCHEMA)

    def close(self) -> None:
        self._con.close()

    def __enter__(self) -> Store:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ---- cells ---------------------------------------------------------------------------
    def write(self, row: dict[str, Any]) -> None:
        """Insert or replace one cell in its own transaction.

        ``row`` has the columns of ``cells`` (``metrics``, ``curve``, ``config``, ``versions``
        as JSON-serialisable objects); ``attempts`` counts the writes of the same cell.
        """
        self.write_many([row])

    def write_many(self, rows: Iterable[dict[str, Any]]) -> None:
        """Write several cells in one transaction (the synthetic benchmark; the runner writes
        one at a time)."""
        enc = [self._encode(r) for r in rows]
        with self._transaction():
            self._con.executemany(
                "INSERT INTO cells (experiment, key, status, task, shaping, mode, learner, seed,"
                " config, metrics, curve, reason, traceback, versions, git_revision,"
                " wall_time_s, finished) VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)"
                " ON CONFLICT (experiment, key) DO UPDATE SET status=excluded.status,"
                " config=excluded.config, metrics=excluded.metrics, curve=excluded.curve,"
                " reason=excluded.reason, traceback=excluded.traceback,"
                " versions=excluded.versions, git_revision=excluded.git_revision,"
                " wall_time_s=excluded.wall_time_s, finished=excluded.finished,"
                " attempts=attempts+1",
                enc,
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
