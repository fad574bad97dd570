"""Provenance of committed results: every directory under ``results/`` has a ``meta.json``.

``write_meta(directory, command=..., seeds=..., wall_time_s=...)`` records the command line that
produced the files, the seeds, the package version, the git revision (and whether the tree was
dirty), the Python/MuJoCo/numpy versions and the wall time. ``atomic_write_text`` writes a file
through a temporary file and a rename, so an interrupted run never leaves half a table.
"""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
import tempfile
from collections.abc import Sequence
from datetime import datetime, timezone
from typing import Any


def git_revision(cwd: str | None = None) -> dict[str, Any]:
    """``{"revision": sha or None, "dirty": bool or None}`` of the repository at ``cwd``."""
    cwd = cwd or os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    try:
        sha = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=cwd, capture_output=True, text=True, check=True
        ).stdout.strip()
        status = subprocess.run(
            # results/ itself is excluded: the command writing them makes it "dirty"
            ["git", "status", "--porcelain", "--untracked-files=no", "--", ".", ":!results"],
            cwd=cwd,
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return {"revision": None, "dirty": None}
    return {"revision": sha, "dirty": bool(status)}


def atomic_write_text(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` to ``path`` via a temporary file in the same directory and a rename."""
    path = os.fspath(path)
    directory = os.path.dirname(os.path.abspath(path))
    os.makedirs(directory, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=directory, prefix=".tmp-")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; results are for everyone to read
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_meta(
    directory: str | os.PathLike,
    *,
    command: str | Sequence[str] | None = None,
    seeds: Sequence[int] | None,
    wall_time_s: float,
    extra: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """Write ``directory/meta.json`` and return its content.

    Parameters
    ----------
    directory : path
        The results directory.
    command : str or sequence of str, optional
        The command that produced the results; defaults to this process's command line.
    seeds : sequence of int or None
        Every seed the results used.
    wall_time_s : float
        Wall time of the command in seconds.
    extra : dict, optional
        Further JSON-serialisable facts (configuration, figures' sources).
    """
    import mujoco
    import numpy as np

    from lfd_gym import __version__

    if command is None:
        main = sys.modules.get("__main__")
        spec = getattr(main, "__spec__", None)
        if spec is not None and spec.name:  # run as ``python -m package.module``
            command = ["python", "-m", spec.name.removesuffix(".__main__"), *sys.argv[1:]]
        else:
            command = ["python", os.path.relpath(sys.argv[0]), *sys.argv[1:]]
    if not isinstance(command, str):
        command = " ".join(command)
    meta = {
        "command": command,
        "seeds": None if seeds is None else [int(s) for s in seeds],
        "version": __version__,
        **git_revision(),
        "wall_time_s": round(float(wall_time_s), 3),
        "created": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "python": platform.python_version(),
        "mujoco": mujoco.__version__,
        "numpy": np.__version__,
        "machine": f"{platform.machine()} {os.cpu_count()} cpu",
    }
    if extra:
        meta.update(extra)
    atomic_write_text(os.path.join(os.fspath(directory), "meta.json"), json.dumps(meta, indent=2))
    return meta
