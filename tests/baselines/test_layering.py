"""The house of the runner (issue 21, item 6): learners, runner and experiments in layers.

From the bottom: :mod:`baselines.references` (a task's shaping reference, built from its
demonstrations), the learners (:mod:`baselines.sb3`, ...), the runner (:mod:`baselines.bench`),
the paper experiments (:mod:`baselines.experiments`). Every import counts, those inside
functions too (they run as soon as the function does): the graph is read from the sources with
:mod:`ast`, and :mod:`importlib` calls whose module name is written in the source count as well.
"""

from __future__ import annotations

import ast
import json
import os
import subprocess
import sys
from functools import cache

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PACKAGE = os.path.join(ROOT, "baselines")

#: The modules that imported each other in a circle before (sb3 -> bench.reference -> sb3, and
#: sb3 -> bench.reference -> bench.cells -> bench.config -> sb3).
FOUR = (
    "baselines.sb3",
    "baselines.bench.cells",
    "baselines.bench.config",
    "baselines.bench.reference",
)

#: The one import of an experiment under ``baselines/bench``: ``lfd-bench reproduce NAME`` runs
#: a paper experiment's ``main`` by name (the command line's front door to them); nothing of
#: the runner builds on it.
REPRODUCE = ("baselines.bench.cli", "baselines.experiments")


def _module_name(path: str) -> str:
    rel = os.path.relpath(path, ROOT)[: -len(".py")].split(os.sep)
    return ".".join(rel[:-1] if rel[-1] == "__init__" else rel)


@cache
def _sources() -> dict[str, str]:
    """``module name -> path`` of every module of ``baselines``."""
    out = {}
    for folder, _, files in os.walk(PACKAGE):
        for name in files:
            if name.endswith(".py"):
                path = os.path.join(folder, name)
                out[_module_name(path)] = path
    return out


def _known(name: str) -> str | None:
    """The longest prefix of the dotted ``name`` that is a module of ``baselines``."""
    parts = name.split(".")
    for n in range(len(parts), 0, -1):
        if ".".join(parts[:n]) in _sources():
            return ".".join(parts[:n])
    return None


def _dynamic_name(call: ast.Call) -> str | None:
    """The module name (or its written prefix) of ``importlib.import_module(...)``."""
    func = call.func
    named = isinstance(func, ast.Attribute) and func.attr == "import_module"
    named = named or (isinstance(func, ast.Name) and func.id == "import_module")
    if not (named and call.args):
        return None
    arg = call.args[0]
    if isinstance(arg, ast.Constant) and isinstance(arg.value, str):
        return arg.value
    if isinstance(arg, ast.JoinedStr) and arg.values and isinstance(arg.values[0], ast.Constant):
        return str(arg.values[0].value).rstrip(".")
    return None


@cache
def _imports() -> dict[str, dict[str, bool]]:
    """``module -> {imported baselines module: dynamic}``, every import of the module's source
    (module level, inside functions, under ``if``) with relative imports resolved."""
    graph: dict[str, dict[str, bool]] = {}
    for module, path in _sources().items():
        is_package = path.endswith("__init__.py")
        package = module if is_package else module.rpartition(".")[0]
        with open(path) as f:
            tree = ast.parse(f.read(), path)
        edges: dict[str, bool] = {}
        for node in ast.walk(tree):
            names: list[str] = []
            dynamic = False
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                    base = ".".join([*anchor, *([base] if base else [])])
                names = [f"{base}.{alias.name}" for alias in node.names]
                names = [n if n in _sources() else base for n in names]
            elif isinstance(node, ast.Call) and (name := _dynamic_name(node)):
                names, dynamic = [name], True
            for name in names:
                target = _known(name)
                if target is not None and target != module:
                    edges[target] = edges.get(target, True) and dynamic
        graph[module] = edges
    return graph


def _reach(start: str, *, dynamic: bool = False) -> set[str]:
    """Every module ``start`` imports, directly or through others (with or without the dynamic
    imports)."""
    seen, todo = set(), [start]
    while todo:
        for target, is_dynamic in _imports()[todo.pop()].items():
            if target not in seen and (dynamic or not is_dynamic):
                seen.add(target)
                todo.append(target)
    return seen


def _cycle(modules: set[str]) -> list[str] | None:
    """An import cycle among ``modules`` (every import counts), or None."""
    state: dict[str, int] = {}  # 1: on the path, 2: done

    def visit(m: str, path: list[str]) -> list[str] | None:
        state[m] = 1
        for target in _imports()[m]:
            if target not in modules:
                continue
            if state.get(target) == 1:
                return [*path[path.index(target) :], target]
            if target not in state and (found := visit(target, [*path, target])):
                return found
        state[m] = 2
        return None

    for m in sorted(modules):
        if m not in state and (found := visit(m, [m])):
            return found
    return None


def test_the_graph_is_read():
    graph = _imports()
    assert set(FOUR) <= set(graph)
    assert "baselines.references" in graph["baselines.sb3"]  # an import inside a method
    assert graph["baselines.bench.cells"]["baselines.bench.config"] is False
    assert graph[REPRODUCE[0]][REPRODUCE[1]] is True  # importlib.import_module(f"...{name}")


def test_importing_sb3_loads_no_bench_module():
    code = (
        "import json, sys; import baselines.sb3; "
        "print(json.dumps(sorted(m for m in sys.modules if m.startswith('baselines'))))"
    )
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([ROOT, os.environ.get("PYTHONPATH", "")])}
    run = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True, text=True
    )
    assert run.returncode == 0, run.stderr
    loaded = json.loads(run.stdout.splitlines()[-1])
    assert "baselines.sb3" in loaded
    assert not [m for m in loaded if m.startswith(("baselines.bench", "baselines.experiments"))]


def test_sb3_reaches_no_bench_or_experiment_module_through_any_import():
    reached = _reach("baselines.sb3", dynamic=True)
    assert "baselines.references" in reached
    bad = sorted(m for m in reached if m.startswith(("baselines.bench", "baselines.experiments")))
    assert not bad, f"baselines.sb3 imports {bad} (directly or through other modules)"


def test_no_bench_module_imports_an_experiment():
    bench = [m for m in _sources() if m.startswith("baselines.bench")]
    for module in bench:
        for target, dynamic in _imports()[module].items():
            if target.startswith("baselines.experiments"):
                assert dynamic and (module, target) == REPRODUCE, f"{module} imports {target}"
        reached = sorted(m for m in _reach(module) if m.startswith("baselines.experiments"))
        assert not reached, f"{module} reaches {reached}"


def test_references_sit_below_learners_runner_and_experiments():
    assert not _reach("baselines.references", dynamic=True)  # no baselines module at all
    for user in ("baselines.sb3", "baselines.bench.runner", "baselines.experiments.subgoals"):
        assert "baselines.references" in _reach(user), user
    runner = _reach("baselines.bench.runner")
    assert "baselines.references" in _imports()["baselines.bench.runner"]
    assert not [m for m in runner if m.startswith("baselines.experiments")]


def test_the_four_form_no_cycle():
    assert _cycle(set(FOUR)) is None
    assert _cycle(set(_sources())) is None, "an import cycle among the baselines modules"


@pytest.mark.slow
def test_a_learner_builds_its_reference_without_the_runner():
    """:class:`baselines.sb3.DemoShaping` builds the task's reference from its demonstrations
    (``baselines.references``) and still loads no runner or experiment module."""
    code = (
        "import json, sys; import gymnasium as gym; import lfd_gym; "
        "from baselines.sb3 import DemoShaping; "
        "env = DemoShaping(gym.make('lfd_gym/SitUpJoint-v0'), 'euclidean', n_demos=2); "
        "env.reset(seed=0); env.step(env.action_space.sample()); "
        "print(json.dumps(sorted(m for m in sys.modules if m.startswith('baselines'))))"
    )
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([ROOT, os.environ.get("PYTHONPATH", "")])}
    run = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True, text=True
    )
    assert run.returncode == 0, run.stderr
    loaded = json.loads(run.stdout.splitlines()[-1])
    assert "baselines.references" in loaded
    assert not [m for m in loaded if m.startswith(("baselines.bench", "baselines.experiments"))]


def test_the_old_names_are_the_references_own():
    """What moved stays importable where it was, as the same objects (one ``lru_cache`` each)."""
    from baselines import references
    from baselines.bench import reference
    from baselines.experiments import subgoals

    for name in ("build_reference", "cached_reference", "cached_phase_traces"):
        assert getattr(reference, name) is getattr(references, name)
    for name in ("reference_and_scales", "medoid_and_scales", "phase_traces", "phase_demos"):
        assert getattr(subgoals, name) is getattr(references, name)
    assert not hasattr(reference, "no_such_name")
