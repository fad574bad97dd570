"""Run a grid: skip finished cells, build references once per task, run the rest, store each.

Backends: ``local`` (a ``concurrent.futures.ProcessPoolExecutor`` with the ``spawn`` start
method, one worker per core by default) and ``ray`` (the same cell function as a Ray task on a
cluster, ``ray.init(address=...)``). Either way workers only compute and return rows; the
driver alone writes the store, one transaction per finished cell, so a killed run loses only
the cells in flight. A tqdm bar shows cells done / failed / skipped and the ETA (quiet when
stderr is not a TTY or with ``quiet=True``).
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from typing import Any

from baselines.bench.cells import applicability, run_cell, versions
from baselines.bench.config import BenchConfig, Cell, expand
from baselines.bench.store import Store

__all__ = ["RunSummary", "run"]


class RunSummary(dict):
    """Counts of a run: ``total``, ``already_done``, ``done``, ``failed``, ``skipped``."""


def _skip_row(cell: Cell, reason: str) -> dict[str, Any]:
    return {
        "experiment": cell.experiment, "key": cell.key, "status": "skipped", "task": cell.task,
        "shaping": cell.shaping, "mode": cell.mode, "learner": cell.learner, "seed": cell.seed,
        "config": cell.resolved(), "reason": reason, "versions": versions(),
        "wall_time_s": 0.0,
    }  # fmt: skip


def _task_facts(cells: list[Cell]) -> dict[str, tuple[Any, bool]]:
    import lfd_gym  # noqa: F401
    from lfd_gym.wrappers import make_traced

    facts = {}
    for cell in cells:
        if cell.task_key not in facts:
            env = make_traced(cell.task, cell.sensors, **cell.task_kwargs)
            facts[cell.task_key] = (env.action_space, hasattr(env.unwrapped, "n_states"))
            env.close()
    return facts


def _reference(store: Store, cell: Cell) -> dict[str, Any]:
    from baselines.bench.reference import build_foreign_reference
    from baselines.references import build_reference

    key = cell.reference_key
    ref = store.get_reference(key)
    if ref is None:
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
        store.put_reference(key, ref["reference"], ref["scales"], ref["reason"], ref["info"])
    return ref


def _local(payloads: list[dict[str, Any]], workers: int) -> Iterator[dict[str, Any]]:
    if workers == 1:
        for p in payloads:
            yield run_cell(p)
        return
    import multiprocessing as mp

    pool = ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("spawn"))
    try:
        pending = {pool.submit(run_cell, p) for p in payloads}
        while pending:
            finished, pending = wait(pending, return_when=FIRST_COMPLETED)
            for fut in finished:
                yield fut.result()
    finally:  # on Ctrl-C, do not run the queued cells whose results nobody would store
        pool.shutdown(wait=False, cancel_futures=True)


def _ray(payloads: list[dict[str, Any]], address: str | None, workers: int) -> Iterator[dict]:
    try:
        import ray
    except ImportError:
        raise ImportError("--backend ray needs Ray: pip install 'lfd-gym[ray]'") from None
    started = not ray.is_initialized()
    if started:
        kwargs: dict[str, Any] = {"address": address} if address else {"num_cpus": workers}
        ray.init(include_dashboard=False, log_to_driver=False, **kwargs)
    try:
        remote = ray.remote(num_cpus=1, max_retries=0)(run_cell)
        pending = [remote.remote(p) for p in payloads]
        while pending:
            finished, pending = ray.wait(pending, num_returns=1)
            for ref in finished:
                yield ray.get(ref)
    finally:
        if started:
            ray.shutdown()


def _git_revision() -> str | None:
    from baselines.results import git_revision

    rev = git_revision()
    if rev["revision"] is None:
        return None
    return rev["revision"] + ("+dirty" if rev["dirty"] else "")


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
) -> RunSummary:
    """Run every cell of ``config`` that is not finished in ``store``.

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
    cells = expand(config)
    store.set_experiment(config.experiment, config.model_dump())
    status = store.statuses(config.experiment)
    todo = [c for c in cells if status.get(c.key) not in ("done", "skipped")]
    summary = RunSummary(
        total=len(cells), already_done=len(cells) - len(todo), done=0, failed=0, skipped=0
    )
    facts = _task_facts(todo)
    revision = _git_revision()
    payloads, refs = [], {}
    for cell in todo:
        reason = applicability(cell, *facts[cell.task_key])
        ref = None
        # a Gymnasium MuJoCo task's unshaped cells need it too: it holds their score's bounds
        if reason is None and (cell.shaping != "none" or cell.foreign):
            if cell.reference_key not in refs:
                refs[cell.reference_key] = _reference(store, cell)
            ref = refs[cell.reference_key]
            reason = ref["reason"]
        if reason is not None:
            store.write(_skip_row(cell, reason))
            summary["skipped"] += 1
            continue
        payloads.append(
            {"cell": cell, "reference": ref, "tensorboard": tensorboard, "git_revision": revision}
        )
    if max_cells is not None:
        payloads = payloads[:max_cells]
    from tqdm.auto import tqdm

    bar = tqdm(
        total=len(payloads),
        desc=config.experiment,
        unit="cell",
        disable=quiet or not sys.stderr.isatty(),
        dynamic_ncols=True,
    )
    rows = _ray(payloads, address, workers) if backend == "ray" else _local(payloads, workers)
    t0 = time.perf_counter()
    try:
        for row in rows:
            store.write(row)
            summary[row["status"]] += 1
            bar.set_postfix(done=summary["done"], failed=summary["failed"], refresh=False)
            bar.update(1)
    finally:
        bar.close()
    summary["wall_time_s"] = time.perf_counter() - t0
    return summary
