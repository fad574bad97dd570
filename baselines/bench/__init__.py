"""The benchmark runner ``lfd-bench``: config schema, results store, runner, report, CLI.

A *cell* is (task id + kwargs, shaping + mode + kwargs, learner + budget + kwargs, seed), keyed by
a hash of its resolved config (:func:`baselines.bench.config.cell_hash`). ``lfd-bench run
CONFIG.yaml`` expands a config into cells, skips the finished ones found in the store
(:mod:`baselines.bench.store`, SQLite in WAL mode, one transaction per cell), runs the rest on a
local process pool or a Ray cluster (:mod:`baselines.bench.runner`) and ``lfd-bench report``
summarises the store with rliable (:mod:`baselines.bench.report`).
"""

from __future__ import annotations

__all__ = ["DEFAULT_STORE", "STALE_AFTER_S"]

#: Default store file (relative to the working directory); never committed.
DEFAULT_STORE = ".lfd-bench/store.sqlite"
#: Seconds without a heartbeat after which a driver's claims on cells are taken over by another
#: driver sharing the store (``lfd-bench run --stale-after``; ``baselines.bench.store``).
STALE_AFTER_S = 30.0
