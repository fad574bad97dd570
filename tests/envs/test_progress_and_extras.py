"""Progress bars (shown on a terminal only) and optional dependencies that name their extra."""

from __future__ import annotations

import os
import pty
import subprocess
import sys

import pytest

from lfd_gym._optional import optional_import
from lfd_gym.progress import progress, progress_enabled

_ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def test_progress_is_off_when_quiet_in_ci_or_without_a_terminal(monkeypatch):
    monkeypatch.delenv("CI", raising=False)
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    assert progress_enabled()
    assert not progress_enabled(quiet=True)
    for value in ("1", "true", "yes"):
        monkeypatch.setenv("CI", value)
        assert not progress_enabled()
    monkeypatch.setenv("CI", "false")
    assert progress_enabled()
    monkeypatch.setattr(sys.stderr, "isatty", lambda: False)
    assert not progress_enabled()
    assert list(progress(range(4), desc="x")) == [0, 1, 2, 3]


def _on_a_terminal(*args: str) -> str:
    """Run ``python args`` with stderr on a pseudo-terminal; return what it wrote there."""
    leader, follower = pty.openpty()
    env = {k: v for k, v in os.environ.items() if k != "CI"}
    env["PYTHONPATH"] = _ROOT
    proc = subprocess.Popen(
        [sys.executable, *args], cwd=_ROOT, stdout=subprocess.DEVNULL, stderr=follower, env=env
    )
    os.close(follower)
    chunks = []
    while True:
        try:
            data = os.read(leader, 4096)
        except OSError:  # the child closed the terminal
            break
        if not data:
            break
        chunks.append(data)
    assert proc.wait(timeout=120) == 0
    os.close(leader)
    return b"".join(chunks).decode(errors="replace")


@pytest.mark.slow
def test_benchmark_shows_a_bar_with_eta_on_a_terminal_and_none_with_quiet():
    args = ["benchmarks/env_step.py", "lfd_gym/SitUp-v0", "--episodes", "1", "--rounds", "3"]
    shown = _on_a_terminal(*args, "--no-reference")
    assert "lfd_gym/SitUp-v0" in shown and "round" in shown and "<" in shown  # tqdm: [elapsed<eta]
    quiet = _on_a_terminal(*args, "--no-reference", "--quiet")
    assert "round" not in quiet


def test_missing_optional_dependency_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "minari", None)  # import minari now raises ImportError
    with pytest.raises(ImportError, match=r"pip install 'lfd-gym\[minari\]'"):
        optional_import("minari", extra="minari", feature="Minari support")
    from lfd_gym.demos import _import_minari

    with pytest.raises(ImportError, match=r"lfd-gym\[minari\]"):
        _import_minari()


def test_module_doctests():
    import doctest

    import lfd_gym._optional
    import lfd_gym.progress

    for module in (lfd_gym._optional, lfd_gym.progress):
        assert doctest.testmod(module).failed == 0
