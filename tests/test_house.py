"""The house rules, checked by maintained tools: declared dependencies (deptry) and lint (ruff)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys

import pytest

_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _tool(name: str) -> str:
    path = shutil.which(name, path=os.path.dirname(sys.executable)) or shutil.which(name)
    if path is None:
        pytest.fail(f"{name} is not installed: it is in the [test] extra (pip install -e .[test])")
    return path


def test_every_third_party_import_is_a_declared_dependency():
    # deptry reads pyproject.toml ([tool.deptry]): DEP001 undeclared import, DEP002 unused
    # dependency, DEP003 transitive import
    run = subprocess.run([_tool("deptry"), "."], cwd=_ROOT, capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr


def test_ruff_lint_and_format_are_clean():
    for args in (["check", "."], ["format", "--check", "."]):
        run = subprocess.run([_tool("ruff"), *args], cwd=_ROOT, capture_output=True, text=True)
        assert run.returncode == 0, run.stdout + run.stderr
