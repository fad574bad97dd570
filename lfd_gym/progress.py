"""Progress bars for long commands: tqdm with ETA on a terminal, silent in CI and logs.

Every experiment and benchmark command that runs for more than a few seconds wraps its main loop
in :func:`progress`. The bar is shown only where a person watches it: it is off with
``quiet=True`` (the commands' ``--quiet``), when the environment variable ``CI`` is set to a
non-empty value other than ``0``/``false``, and when standard error is not a terminal (tqdm's
own rule), so CI logs and redirected output stay clean. tqdm does the work; this module only
decides when.
"""

from __future__ import annotations

import os
import shutil
import sys
from collections.abc import Iterable, Iterator
from typing import Any, TypeVar

from tqdm.auto import tqdm

__all__ = ["progress", "progress_bar", "progress_enabled"]

T = TypeVar("T")


def progress_enabled(quiet: bool = False) -> bool:
    """Whether a progress bar would be drawn (not quiet, not in CI, stderr is a terminal)."""
    if quiet:
        return False
    if os.environ.get("CI", "").strip().lower() not in ("", "0", "false"):
        return False
    return sys.stderr.isatty()


def _width() -> dict[str, Any]:
    """tqdm's width arguments: follow the terminal, or 80 columns where it reports none (a
    pseudo-terminal without a size, as ``script`` or ``docker exec`` make, would hide the bar)."""
    try:
        size = os.get_terminal_size(sys.stderr.fileno())
    except (OSError, ValueError):
        size = os.terminal_size((0, 0))
    if size.columns > 0 and size.lines > 0:
        return {"dynamic_ncols": True}
    fallback = shutil.get_terminal_size((80, 24))
    return {"ncols": fallback.columns or 80, "nrows": fallback.lines or 24}


def progress(
    iterable: Iterable[T],
    *,
    total: int | None = None,
    desc: str | None = None,
    unit: str = "it",
    quiet: bool = False,
    leave: bool = True,
) -> Iterator[T]:
    """Iterate over ``iterable`` behind a tqdm bar with ETA, when :func:`progress_enabled`.

    Parameters
    ----------
    iterable : iterable
        What the loop runs over (for example ``pool.map(...)``).
    total : int, optional
        Number of items, for the ETA (default ``len(iterable)`` where it has one).
    desc, unit : str
        Label and unit of the bar.
    quiet : bool
        No bar at all (the commands' ``--quiet``).
    leave : bool
        Keep the finished bar on screen (False: erase it, for a bar per table row).

    Examples
    --------
    >>> list(progress(range(3), desc="demo", quiet=True))
    [0, 1, 2]
    """
    return iter(
        tqdm(
            iterable,
            total=total,
            desc=desc,
            unit=unit,
            disable=not progress_enabled(quiet),
            leave=leave,
            **_width(),
        )
    )


def progress_bar(
    *, total: int, desc: str | None = None, unit: str = "it", quiet: bool = False
) -> tqdm:
    """A tqdm bar to ``update()`` by hand (nested loops), drawn only when :func:`progress_enabled`.

    Use it as a context manager: ``with progress_bar(total=n, desc="apples") as bar: ...``.
    """
    return tqdm(total=total, desc=desc, unit=unit, disable=not progress_enabled(quiet), **_width())
