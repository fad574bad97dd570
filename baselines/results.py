"""Provenance of committed results: every directory under ``results/`` has a ``meta.json``.

``write_meta(directory, command=..., seeds=..., wall_time_s=...)`` records the command line that
produced the files, the seeds, the package version, the git revision (and whether the tree was
dirty), the versions of everything the numbers depend on (``versions()``: Python, MuJoCo, NumPy,
SciPy, Gymnasium, SB3, torch, ..., and NumPy's SIMD level, which decides the last bits of its
transcendental functions) and the wall time. ``version_differences`` compares a recorded set
with the running one (``lfd-bench report`` and the site say when they differ). Paths are written
relative to the repository (``portable_path``, ``portable_command``): no committed file names a
directory of the machine that built it. ``atomic_write_text`` writes a file through a temporary
file and a rename, so an interrupted run never leaves half a table.
"""

from __future__ import annotations

import hashlib
import importlib.metadata
import json
import os
import platform
import re
import shlex
import subprocess
import sys
import tempfile
from collections.abc import Sequence
from datetime import datetime, timezone
from typing import Any


def _git(*args: str, cwd: str) -> str:
    """The stripped output of ``git ARGS`` in ``cwd``; raises if git fails or is missing."""
    run = subprocess.run(["git", *args], cwd=cwd, capture_output=True, text=True, check=True)
    return run.stdout.strip()


def git_revision(cwd: str | None = None) -> dict[str, Any]:
    """``{"revision": sha or None, "dirty": bool or None}`` of the repository at ``cwd``."""
    cwd = cwd or os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    try:
        sha = _git("rev-parse", "HEAD", cwd=cwd)
        # results/ itself is excluded: the command writing them makes it "dirty"
        status = _git(
            "status", "--porcelain", "--untracked-files=no", "--", ".", ":!results", cwd=cwd
        )
    except (OSError, subprocess.CalledProcessError):
        return {"revision": None, "dirty": None}
    return {"revision": sha, "dirty": bool(status)}


#: Distributions whose versions decide the published numbers (the rest of the lock's are tools).
TRACKED_DISTRIBUTIONS = (
    "mujoco",
    "numpy",
    "scipy",
    "gymnasium",
    "stable_baselines3",
    "torch",
    "pandas",
    "numba",
    "scikit-learn",
    "rliable",
)


def numpy_simd_level() -> str:
    """The highest x86-64 microarchitecture level NumPy dispatches to (``"X86_V4"``: AVX-512).

    NumPy picks its float64 ``exp``/``log``/``sin``/``cos`` kernels at run time: with AVX-512 it
    uses its own SIMD code, otherwise the C library's, and the two differ in the last bit. So two
    machines with the same locked versions agree bit for bit only at the same level. Other
    architectures return ``platform.machine()``.
    """
    try:
        from numpy._core._multiarray_umath import __cpu_features__ as found
    except ImportError:  # pragma: no cover - NumPy < 2
        from numpy.core._multiarray_umath import __cpu_features__ as found
    if "AVX2" not in found:
        return platform.machine()
    if found.get("AVX512F") and found.get("AVX512_SKX"):
        return "X86_V4"
    if found.get("AVX2") and found.get("FMA3"):
        return "X86_V3"
    return "X86_V2"


#: Distributions whose code computes the reference rollouts' bits (:func:`numerics_fingerprint`).
NUMERIC_DISTRIBUTIONS = ("mujoco", "numpy", "scipy", "gymnasium")


def numerics_fingerprint() -> dict[str, Any]:
    """Everything known to decide the last bits of this process's float64 arithmetic.

    Two processes with equal fingerprints compute the same bits from the same inputs (as far as
    is known: the things below are the ones that were seen to move them); two with different
    fingerprints may not, and must be compared within a rounding tolerance instead.

    - ``versions``: MuJoCo, NumPy, SciPy, Gymnasium (:data:`NUMERIC_DISTRIBUTIONS`) and Python;
    - ``machine`` and ``libc`` (``platform.libc_ver``): the C library's ``exp``/``sin``/... are
      what MuJoCo and Python's ``math`` call, and glibc picks their FMA variants at run time;
    - ``numpy_dispatch``: the targets of NumPy's run-time dispatch this process enabled (on
      x86-64 ``X86_V3``, ``X86_V4``, ``AVX512_ICL``, ``AVX512_SPR``): not only the SIMD level
      (:func:`numpy_simd_level`), since two ``X86_V4`` machines that differ in ``AVX512_ICL``
      run other kernels; ``NPY_DISABLE_CPU_FEATURES`` removes targets from it;
    - ``cpu_features``: every CPU feature NumPy found enabled (the C library's and OpenBLAS's
      own dispatch read the same CPUID bits);
    - ``blas``: NumPy's and SciPy's BLAS libraries (``threadpoolctl``): implementation, version
      and the kernel architecture each chose (``OPENBLAS_CORETYPE`` changes it).

    Stricter than needed is safe (a process then compares within the tolerance); missing a
    factor is not (an exact comparison then fails on rounding), so anything unknown is recorded
    as ``"unknown"`` and never matches a recorded fingerprint by accident.
    """
    try:
        from numpy._core import _multiarray_umath as umath
    except ImportError:  # pragma: no cover - NumPy < 2
        from numpy.core import _multiarray_umath as umath
    found = umath.__cpu_features__
    out: dict[str, Any] = {
        "versions": {"python": platform.python_version()},
        "machine": platform.machine(),
        "libc": " ".join(platform.libc_ver()) or "unknown",
        "numpy_baseline": sorted(umath.__cpu_baseline__),
        "numpy_dispatch": sorted(f for f in umath.__cpu_dispatch__ if found.get(f)),
        "cpu_features": sorted(f for f, on in found.items() if on),
    }
    for dist in NUMERIC_DISTRIBUTIONS:
        try:
            out["versions"][dist] = importlib.metadata.version(dist)
        except importlib.metadata.PackageNotFoundError:
            out["versions"][dist] = "unknown"
    try:
        import scipy.linalg  # noqa: F401  (loads SciPy's BLAS, so that it is listed below)
        from threadpoolctl import threadpool_info

        blas = [i for i in threadpool_info() if i.get("user_api") == "blas"]
    except ImportError:  # pragma: no cover - both are dependencies
        blas = []
    # NumPy's and SciPy's own (wheels bundle them in numpy.libs/, scipy.libs/); all of them
    # where neither is recognised. A BLAS another package loads (torch's) computes no env step,
    # and listing it would make the fingerprint depend on what the process imported.
    ours = [i for i in blas if re.search(r"(numpy|scipy)", str(i.get("filepath")))]
    out["blas"] = sorted(
        f"{i.get('internal_api')} {i.get('version')} {i.get('architecture')}"
        for i in (ours or blas)
    ) or ["unknown"]
    return out


def fingerprint_digest(fingerprint: dict[str, Any]) -> str:
    """A short stable digest of a :func:`numerics_fingerprint` (its canonical JSON's SHA-256)."""
    text = json.dumps(fingerprint, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def versions() -> dict[str, str]:
    """The running versions of what a result depends on, and NumPy's SIMD level."""
    from lfd_gym import __version__

    out = {"python": platform.python_version(), "lfd_gym": __version__}
    for dist in TRACKED_DISTRIBUTIONS:
        try:
            out[dist] = importlib.metadata.version(dist).removesuffix("+cpu")
        except importlib.metadata.PackageNotFoundError:
            pass
    out["numpy_simd"] = numpy_simd_level()
    return out


def version_differences(
    recorded: dict[str, Any], running: dict[str, str] | None = None
) -> list[str]:
    """``"mujoco 4.0.1 -> 4.1.0"`` for every tracked entry of ``recorded`` the running one changes.

    ``recorded`` is a ``meta.json`` (its ``versions``, or the top-level ``python``/``mujoco``/
    ``numpy`` of folders written before ``versions`` existed) or a cell's ``versions``.
    """
    running = versions() if running is None else running
    rec = dict(recorded.get("versions") or {})
    for key in ("python", "mujoco", "numpy"):
        if key in recorded and isinstance(recorded[key], str):
            rec.setdefault(key, recorded[key])
    for old, new in (("stable-baselines3", "stable_baselines3"), ("sklearn", "scikit-learn")):
        if old in rec:
            rec.setdefault(new, rec.pop(old))
    return [
        f"{k} {rec[k]} -> {running[k]}"
        for k in ("python", *TRACKED_DISTRIBUTIONS, "numpy_simd")
        if k in rec and k in running and str(rec[k]).removesuffix("+cpu") != running[k]
    ]


def repository_root(start: str | os.PathLike | None = None) -> str:
    """The git work tree holding ``start`` (default: the working directory), else ``start``."""
    start = os.path.abspath(os.fspath(start) if start is not None else os.getcwd())
    probe = start if os.path.isdir(start) else os.path.dirname(start)
    while not os.path.isdir(probe):
        probe = os.path.dirname(probe)
    try:
        return _git("rev-parse", "--show-toplevel", cwd=probe)
    except (OSError, subprocess.CalledProcessError):
        return os.getcwd()


#: What a committed file says instead of a directory outside the repository.
OUTSIDE = "<outside the repository>"


def portable_path(path: str | os.PathLike, root: str | None = None) -> str:
    """``path`` relative to the repository ``root``, else ``<outside the repository>/NAME``."""
    root = os.path.abspath(root or repository_root())
    full = os.path.abspath(os.fspath(path))
    if full == root or full.startswith(root + os.sep):
        return os.path.relpath(full, root)
    return f"{OUTSIDE}/{os.path.basename(full)}"


def portable_command(command: str, root: str | None = None) -> str:
    """``command`` with every absolute path made relative (``portable_path``)."""
    root = root or repository_root()
    try:
        tokens = shlex.split(command)
    except ValueError:
        return command
    out = []
    for tok in tokens:
        key, eq, value = (
            tok.partition("=") if tok.startswith("--") and "=" in tok else ("", "", tok)
        )
        if os.path.isabs(value):
            value = portable_path(value, root)
        out.append(f"{key}{eq}{value}" if eq else value)
    return " ".join(shlex.quote(t) if not t.startswith(OUTSIDE) else t for t in out)


#: An absolute path of a machine in text: ``/work/...``, ``/home/...``, ``/tmp/...``, ``C:\...``.
MACHINE_PATH = re.compile(
    r"(?<![\w.:/~-])/(?:work|home|root|tmp|Users|mnt|opt|var|srv|private|scratch|data)/"
    r"|\b[A-Za-z]:\\(?:Users|Documents)"
)


def _portable_values(obj: Any, root: str) -> Any:
    """``obj`` with every string that is an absolute path made portable (``portable_path``)."""
    if isinstance(obj, dict):
        return {k: _portable_values(v, root) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_portable_values(v, root) for v in obj]
    if isinstance(obj, str) and os.path.isabs(obj) and "\n" not in obj:
        return portable_path(obj, root)
    return obj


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
    root = repository_root(directory)
    command = portable_command(command, root)
    running = versions()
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
        "versions": running,
        "machine": f"{platform.machine()} {os.cpu_count()} cpu",
        # what decides the last bits (numerics_fingerprint): equal digests, equal bits
        "numerics_fingerprint": fingerprint_digest(numerics_fingerprint()),
    }
    if extra:
        meta.update(_portable_values(extra, root))
    atomic_write_text(os.path.join(os.fspath(directory), "meta.json"), json.dumps(meta, indent=2))
    return meta
