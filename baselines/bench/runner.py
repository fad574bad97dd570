"""Run a grid: skip finished cells, build references once per task, run the rest, store each.

Backends: ``local`` (a ``concurrent.futures.ProcessPoolExecutor`` with the ``spawn`` start
method, one worker per core by default) and ``ray`` (the same cell function as a Ray task on a
cluster, ``ray.init(address=...)``). Either way workers only compute and return rows; the
driver alone writes the store, one transaction per finished cell, so a killed run loses only
the cells in flight. A pool worker exits on its own when its driver dies, even by SIGKILL
(:mod:`baselines.bench.watch`), so a killed run leaves no process behind. A tqdm bar shows
cells done / failed / skipped and the ETA (quiet when stderr is not a TTY or with
``quiet=True``).

Drivers sharing a store split the grid: a driver claims each cell (and each reference it
builds) in the store just before it hands it to a worker, keeping at most one cell per worker
claimed, and heartbeats its claims from a background thread (:mod:`baselines.bench.store`).
A cell claimed by a live other driver is left to it; when nothing else is left, the driver
polls the store until those cells are written, taking a claim over when its owner has not
beaten for ``stale_after`` seconds (or is a process of this host that is gone), so every driver
returns with the whole grid in the store and every cell runs once.
"""

from __future__ import annotations

import os
import sys
import time
from collections import deque
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from typing import Any

from baselines.bench.cells import applicability, run_cell, versions
from baselines.bench.config import BenchConfig, Cell, expand
from baselines.bench.store import HEARTBEAT_S, REFS, STALE_AFTER_S, Store, stale
from baselines.bench.watch import watch_driver

__all__ = ["RunSummary", "run", "task_facts"]

#: Seconds between a driver's looks at cells (or references) that other drivers hold (at most).
POLL_S = 1.0


class RunSummary(dict):
    """Counts of a run: ``total``, ``already_done`` (finished before it started), ``done``,
    ``failed``, ``skipped`` (by this driver), ``others`` (finished meanwhile by other drivers
    sharing the store), ``taken_over`` (claims of dead drivers this one took over) and
    ``imported`` (of ``already_done``, the rows taken from the results folder's committed raw
    cells, :data:`baselines.bench.store.RAW_CELLS`); then
    ``total == already_done + done + failed + skipped + others`` unless ``max_cells`` stopped
    it."""


def _skip_row(cell: Cell, reason: str) -> dict[str, Any]:
    return {
        "experiment": cell.experiment, "key": cell.key, "status": "skipped", "task": cell.task,
        "shaping": cell.shaping, "mode": cell.mode, "learner": cell.learner, "seed": cell.seed,
        "config": cell.resolved(), "reason": reason, "versions": versions(),
        "wall_time_s": 0.0,
    }  # fmt: skip


def task_facts(cells: list[Cell]) -> dict[str, tuple[Any, bool]]:
    """Per task of ``cells`` (by :attr:`Cell.task_key`): its action space and whether it has a
    tabular state index (``env.unwrapped.n_states``), what :func:`baselines.bench.cells.
    applicability` needs to say whether a learner applies, found by making each task's env once
    (no step)."""
    import lfd_gym  # noqa: F401
    from lfd_gym.wrappers import make_traced

    facts = {}
    for cell in cells:
        if cell.task_key not in facts:
            env = make_traced(cell.task, cell.sensors, **cell.task_kwargs)
            facts[cell.task_key] = (env.action_space, hasattr(env.unwrapped, "n_states"))
            env.close()
    return facts


def _build_reference(store: Store, cell: Cell) -> dict[str, Any]:
    """Build ``cell``'s reference and cache it in ``store`` (the caller holds its claim)."""
    from baselines.bench.reference import build_foreign_reference
    from baselines.references import build_reference

    if cell.foreign:
        ref = build_foreign_reference(
            cell.task,
            dict(cell.reference_policy or {}),
            cell.n_demos,
            cell.demo_seed,
            [cell.eval_seed + i for i in range(cell.eval_episodes)],
            sensors=cell.sensors,
            task_kwargs=cell.task_kwargs,
            cache_dir=os.path.join(os.path.dirname(os.path.abspath(store.path)), "policies"),
        )
    else:
        ref = build_reference(cell.task, cell.n_demos, cell.demo_seed)
    store.put_reference(
        cell.reference_key, ref["reference"], ref["scales"], ref["reason"], ref["info"]
    )
    return ref


class _Grid:
    """The cells a driver has not yet seen finished: those it may claim next (``pending``),
    those a live other driver holds (``busy``) and those waiting for a reference that another
    driver builds (``for_ref``).

    :meth:`next_payload` claims pending cells in order, writes the skipped ones and returns the
    first runnable one; :meth:`recheck` moves the waiting cells whose claims are gone or stale
    back to ``pending``.
    """

    def __init__(
        self,
        store: Store,
        experiment: str,
        cells: list[Cell],
        attempts: dict[str, int],
        facts: dict[str, tuple[Any, bool]],
        stale_after: float,
        summary: RunSummary,
        tick: Callable[[], Any],
        payload: Callable[[Cell, dict[str, Any] | None], dict[str, Any]],
    ) -> None:
        self.store, self.experiment, self.attempts, self.facts = store, experiment, attempts, facts
        self.stale_after, self.summary, self.tick, self.payload = (
            stale_after,
            summary,
            tick,
            payload,
        )
        self.pending: deque[Cell] = deque(cells)
        self.busy: dict[str, Cell] = {}
        self.for_ref: dict[str, list[Cell]] = {}
        self.refs: dict[str, dict[str, Any]] = {}

    @property
    def waiting(self) -> bool:
        """Whether some cells wait for other drivers."""
        return bool(self.busy or self.for_ref)

    def next_payload(self) -> dict[str, Any] | None:
        """The payload of the next cell this driver claimed and may run; None if none now."""
        while self.pending:
            cell = self.pending.popleft()
            got = self.store.claim_cell(
                self.experiment, cell.key, self.attempts.get(cell.key, 0), self.stale_after
            )
            if got == "finished":
                self.summary["others"] += 1
                self.tick()
                continue
            if got == "busy":
                self.busy[cell.key] = cell
                continue
            self.summary["taken_over"] += got == "taken"
            reason = applicability(cell, *self.facts[cell.task_key])
            ref = None
            # a Gymnasium MuJoCo task's unshaped cells need it too: it holds their score's bounds
            if reason is None and (cell.shaping != "none" or cell.foreign):
                ref = self._reference(cell)
                if ref is None:  # another driver builds it: come back when it is there
                    self.store.release(self.experiment, cell.key)
                    self.for_ref.setdefault(cell.reference_key, []).append(cell)
                    continue
                reason = ref["reason"]
            if reason is not None:
                self.store.write(_skip_row(cell, reason))
                self.summary["skipped"] += 1
                self.tick()
                continue
            return self.payload(cell, ref)
        return None

    def _reference(self, cell: Cell) -> dict[str, Any] | None:
        key = cell.reference_key
        if key not in self.refs:
            ref = self.store.get_reference(key)
            if ref is None:
                got = self.store.claim_reference(key, self.stale_after)
                if got == "busy":
                    return None
                if got == "finished":
                    ref = self.store.get_reference(key)
                else:
                    self.summary["taken_over"] += got == "taken"
                    ref = _build_reference(self.store, cell)
            self.refs[key] = ref
        return self.refs[key]

    def recheck(self) -> None:
        """Move the waiting cells whose claim (or reference's claim) is gone or stale (its
        driver died) back to ``pending``."""
        now = time.time()
        claims = self.store.claims(self.experiment)
        for key in list(self.busy):
            claim = claims.get(key)
            if claim is None or stale(*claim, self.stale_after, now):
                self.pending.append(self.busy.pop(key))
        if self.for_ref:
            claims = self.store.claims(REFS)
            for key in list(self.for_ref):
                claim = claims.get(key)
                if claim is None or stale(*claim, self.stale_after, now):
                    self.pending.extend(self.for_ref.pop(key))


class _Inline:
    """Run each cell in the driver process, at submission."""

    capacity = 1

    def submit(self, payload: dict[str, Any]) -> Future:
        fut: Future = Future()
        fut.set_result(run_cell(payload))
        return fut

    def close(self) -> None:
        pass


class _Pool:
    """A ``spawn`` process pool whose workers exit when the driver dies."""

    def __init__(self, workers: int) -> None:
        import multiprocessing as mp

        self.capacity = workers
        self._pool = ProcessPoolExecutor(
            max_workers=workers,
            mp_context=mp.get_context("spawn"),
            initializer=watch_driver,
            initargs=(os.getpid(),),
        )

    def submit(self, payload: dict[str, Any]) -> Future:
        return self._pool.submit(run_cell, payload)

    def close(self) -> None:  # on Ctrl-C, do not wait for cells whose results nobody stores
        self._pool.shutdown(wait=False, cancel_futures=True)


class _Ray:
    """Ray tasks on a cluster (``address``) or a fresh local instance of ``workers`` CPUs."""

    def __init__(self, address: str | None, workers: int) -> None:
        try:
            import ray
        except ImportError:
            raise ImportError("--backend ray needs Ray: pip install 'lfd-gym[ray]'") from None
        self._ray = ray
        self._started = not ray.is_initialized()
        if self._started:
            kwargs: dict[str, Any] = {"address": address} if address else {"num_cpus": workers}
            ray.init(include_dashboard=False, log_to_driver=False, **kwargs)
        self.capacity = max(1, int(ray.cluster_resources().get("CPU", workers)))
        self._remote = ray.remote(num_cpus=1, max_retries=0)(run_cell)

    def submit(self, payload: dict[str, Any]) -> Future:
        return self._remote.remote(payload).future()

    def close(self) -> None:
        if self._started:
            self._ray.shutdown()


def _git_revision() -> str | None:
    from baselines.results import git_revision

    rev = git_revision()
    if rev["revision"] is None:
        return None
    return rev["revision"] + ("+dirty" if rev["dirty"] else "")


def _import_raw_cells(store: Store, config: BenchConfig, cells: list[Cell]) -> int:
    """Import the committed raw cells of ``config``'s results folder (``cells.jsonl.gz``) that
    belong to its grid and are not finished in ``store``; return how many."""
    from baselines.bench.store import RAW_CELLS, read_raw_cells

    path = os.path.join(config.output_dir, RAW_CELLS)
    if not os.path.isfile(path):
        return 0
    rows = [r for r in read_raw_cells(path) if r["experiment"] == config.experiment]
    return store.import_rows(rows, keys={c.key for c in cells})


def run(
    config: BenchConfig,
    store: Store,
    *,
    workers: int | None = None,
    backend: str = "local",
    address: str | None = None,
    tensorboard: str | None = None,
    quiet: bool = False,
    max_cells: int | None = None,
    stale_after: float = STALE_AFTER_S,
    resume_committed: bool = False,
) -> RunSummary:
    """Run every cell of ``config`` that is not finished in ``store``, sharing the grid with
    other drivers on the same store; return when every cell is finished (by any driver).

    Parameters
    ----------
    config : BenchConfig
        A validated config.
    store : Store
        Where finished cells are and go.
    workers : int, optional
        Processes (local) or CPUs (a fresh local Ray instance); default ``os.cpu_count()``.
    backend : {"local", "ray"}
    address : str, optional
        Ray cluster address (``ray`` backend); default: start a local instance.
    tensorboard : str, optional
        Directory for SB3's TensorBoard logs.
    quiet : bool
        No progress bar.
    max_cells : int, optional
        Run at most this many pending cells (the rest stay pending).
    stale_after : float
        Seconds without a heartbeat after which another driver's claim on a cell is taken over
        (that driver is taken for dead); this driver heartbeats every ``min(2, stale_after /
        5)`` s.
    resume_committed : bool
        First import the committed raw cells of the config's results folder
        (``<output>/cells.jsonl.gz``) that ``store`` lacks, so that only the rest runs (a new
        machine resuming a committed grid, or recomputing its statistics).

    Returns
    -------
    RunSummary
    """
    if backend not in ("local", "ray"):
        raise ValueError(f"backend must be 'local' or 'ray', got {backend!r}")
    if tensorboard is not None:
        try:
            import tensorboard as _tb  # noqa: F401
        except ImportError:
            raise ImportError(
                "--tensorboard needs TensorBoard: pip install 'lfd-gym[tensorboard]'"
            ) from None
    workers = workers or os.cpu_count() or 1
    if workers < 1:
        raise ValueError(f"workers must be a positive int, got {workers}")
    if not stale_after > 0:
        raise ValueError(f"stale_after must be positive seconds, got {stale_after}")
    t0 = time.perf_counter()
    cells = expand(config)
    store.set_experiment(config.experiment, config.model_dump())
    imported = _import_raw_cells(store, config, cells) if resume_committed else 0
    seen = store.attempts(config.experiment)
    todo = [c for c in cells if seen.get(c.key, ("", 0))[0] not in ("done", "skipped")]
    summary = RunSummary(
        total=len(cells), already_done=len(cells) - len(todo), done=0, failed=0, skipped=0,
        others=0, taken_over=0, imported=imported,
    )  # fmt: skip
    facts = task_facts(todo)
    revision = _git_revision()
    from tqdm.auto import tqdm

    bar = tqdm(
        total=len(todo),
        desc=config.experiment,
        unit="cell",
        disable=quiet or not sys.stderr.isatty(),
        dynamic_ncols=True,
    )

    def payload(cell: Cell, ref: dict[str, Any] | None) -> dict[str, Any]:
        return {
            "cell": cell,
            "reference": ref,
            "tensorboard": tensorboard,
            "git_revision": revision,
        }

    def executor() -> _Inline | _Pool | _Ray:
        if backend == "ray":
            return _Ray(address, workers)
        return _Inline() if workers == 1 else _Pool(workers)

    grid = _Grid(
        store, config.experiment, todo, {k: n for k, (_, n) in seen.items()}, facts,
        stale_after, summary, bar.update, payload,
    )  # fmt: skip
    try:
        with store.heartbeat(min(HEARTBEAT_S, stale_after / 5)):
            try:
                _drive(grid, executor, max_cells, min(POLL_S, stale_after / 5), bar)
            finally:  # a killed driver's claims go stale instead
                store.release()
    finally:
        bar.close()
    summary["wall_time_s"] = time.perf_counter() - t0
    return summary


def _drive(
    grid: _Grid,
    make_executor: Callable[[], _Inline | _Pool | _Ray],
    max_cells: int | None,
    poll: float,
    bar: Any,
) -> None:
    """Claim and submit cells while the executor has room, store each result, and poll for
    the cells other drivers hold until none is left (or ``max_cells`` were submitted)."""
    summary, store = grid.summary, grid.store
    executor = None
    in_flight: set[Future] = set()
    submitted, checked = 0, time.monotonic()
    try:
        while True:
            stopped = max_cells is not None and submitted >= max_cells
            while not stopped and (executor is None or len(in_flight) < executor.capacity):
                p = grid.next_payload()
                if p is None:
                    break
                executor = executor or make_executor()  # no pool when nothing is left to run
                in_flight.add(executor.submit(p))
                submitted += 1
                stopped = max_cells is not None and submitted >= max_cells
            if not in_flight and (stopped or not grid.waiting):
                return
            if grid.waiting and not grid.pending and time.monotonic() - checked >= poll:
                grid.recheck()
                checked = time.monotonic()
                if grid.pending and not stopped:
                    continue
            if not in_flight:
                time.sleep(poll)
                continue
            finished, in_flight = wait(
                in_flight, timeout=poll if grid.waiting else None, return_when=FIRST_COMPLETED
            )
            for fut in finished:
                row = fut.result()
                store.write(row)
                summary[row["status"]] += 1
                bar.set_postfix(done=summary["done"], failed=summary["failed"], refresh=False)
                bar.update(1)
    finally:
        if executor is not None:
            executor.close()
