"""A pool worker's watch on its driver, so that a killed driver leaves no process behind.

Kept free of heavy imports: a ``spawn`` worker imports this module to run
:func:`watch_driver` as its initializer before anything else, so a worker whose driver dies
during its start-up (or while it runs a cell) exits at once instead of running on as an orphan
that holds the cores and keeps multiprocessing's resource tracker alive (the tracker exits when
the last process holding its pipe does).
"""

from __future__ import annotations

import ctypes
import os
import signal
import sys
import threading
import time

__all__ = ["WATCH_S", "watch_driver"]

#: Seconds between a worker's checks that its driver is alive.
WATCH_S = 0.5
#: The exit status of a worker whose driver died (``EX_SOFTWARE``).
_ORPHANED = 70
_PR_SET_PDEATHSIG = 1


def watch_driver(driver_pid: int, interval: float = WATCH_S, pdeathsig: bool = True) -> None:
    """End this process when its parent, ``driver_pid``, dies (even by SIGKILL).

    On Linux (and with ``pdeathsig``) the kernel sends this process SIGKILL when the thread that
    started it exits (``prctl(PR_SET_PDEATHSIG)``; the pool starts its workers from the thread
    that runs the grid, which lives as long as the pool), which works even while a cell holds
    the GIL. Everywhere, a daemon thread also checks every ``interval`` seconds that the parent
    is still ``driver_pid`` (an orphan is re-parented) and calls ``os._exit`` otherwise.
    """
    if pdeathsig and sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):  # no prctl (an unusual libc): the thread still watches
            pass
    if os.getppid() != driver_pid:  # the driver died before the line above
        os._exit(_ORPHANED)

    def watch() -> None:
        while True:
            time.sleep(interval)
            if os.getppid() != driver_pid:
                os._exit(_ORPHANED)

    threading.Thread(target=watch, name="lfd-bench-watch-driver", daemon=True).start()
