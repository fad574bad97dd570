"""Every bad input to ``lfd-bench run`` is refused before any work: one clear line naming the key
(or the file, line and column), exit status 2, no traceback, no store written."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest
import yaml

from baselines.bench.cli import main

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BASE = {
    "experiment": "bad",
    "tasks": [{"id": "lfd_gym/SitUpJoint-v0"}],
    "shapings": [{"name": "none"}],
    "learners": [{"name": "random", "steps": 20}],
    "seeds": 2,
}


@pytest.fixture(autouse=True)
def _no_grid_runs(monkeypatch):
    """A config that is not refused must not start its grid here."""
    import baselines.bench.runner

    def refuse(*args, **kwargs):
        raise AssertionError("the config was accepted: the grid would have run")

    monkeypatch.setattr(baselines.bench.runner, "run", refuse)


def _refused(tmp_path, capsys, text: str) -> list[str]:
    """Run ``lfd-bench run`` on ``text``; the lines of its message (it must refuse)."""
    config = tmp_path / "c.yaml"
    config.write_text(text)
    store = tmp_path / "store" / "s.sqlite"
    assert main(["run", str(config), "--store", str(store), "--quiet"]) == 2
    out = capsys.readouterr()
    assert "Traceback" not in out.err + out.out and out.out == ""
    assert not store.parent.exists()  # nothing written, not even the store's directory
    assert not (tmp_path / "PWNED").exists()
    assert out.err.startswith("lfd-bench: ")
    return out.err.splitlines()


def _config(**over) -> str:
    return json.dumps({**BASE, **over})


def _one_problem(lines: list[str], where: str) -> str:
    """The message is the header and exactly one problem line, which starts with ``where:``."""
    assert lines[0] == "lfd-bench: invalid lfd-bench config:", lines
    assert len(lines) == 2 and lines[1].strip().startswith(f"{where}:"), lines
    return lines[1]


@pytest.mark.parametrize(
    ("text", "where"),
    [
        ("experiment: x\ntasks: [{id: lfd_gym/SitUp-v0}\nshapings: all\n", "c.yaml:3:1"),
        ("experiment: x\nseeds: 5\nseeds: 6\n", "c.yaml:3:1"),
        ("experiment: x\n  tasks: all\n", "c.yaml:2:8"),
        ("experiment: x\ntasks: all\n\tseeds: 1\n", "c.yaml:3:1"),
        ("experiment: [x\n", "c.yaml:2:1"),
        ("a: !!python/object/apply:os.system ['touch PWNED']\n", "c.yaml:1:4"),
    ],
)
def test_a_yaml_syntax_error_names_file_line_and_column(text, where, tmp_path, capsys):
    lines = _refused(tmp_path, capsys, text)
    assert len(lines) == 1, lines
    assert lines[0].startswith(f"lfd-bench: {tmp_path / where}: invalid YAML: "), lines


def test_an_unreadable_config_is_one_line(tmp_path, capsys):
    (tmp_path / "c.yaml").mkdir()
    assert main(["run", str(tmp_path / "c.yaml"), "--store", str(tmp_path / "s" / "s.sqlite")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Is a directory" in err and not (tmp_path / "s").exists()


@pytest.mark.parametrize(
    ("kwargs", "where", "says"),
    [
        (
            {"reset_noise_scale": -1.0},
            "kwargs.reset_noise_scale",
            "reset_noise_scale must be a finite number >= 0, got -1.0",
        ),
        ({"supportd": True}, "kwargs.supportd", "unexpected keyword argument 'supportd'"),
    ],
)
def test_env_kwargs_the_env_refuses_name_task_and_key(kwargs, where, says, tmp_path, capsys):
    tasks = [{"id": "lfd_gym/SitUpJoint-v0"}, {"id": "lfd_gym/SitUpJoint-v0", "kwargs": kwargs}]
    line = _one_problem(_refused(tmp_path, capsys, _config(tasks=tasks)), "tasks.1")
    assert f"tasks.1: {where}: lfd_gym/SitUpJoint-v0 does not build with kwargs" in line
    assert says in line


@pytest.mark.parametrize(
    ("over", "where", "says"),
    [
        ({"seeds": 100_000_000_000}, "seeds", "at most 1000"),
        ({"seeds": list(range(1001))}, "seeds", "at most 1000"),
        ({"seeds": [1, 2**32]}, "seeds", "below 2**32 = 4294967296"),
        ({"learners": [{"name": "random", "steps": 10**10}]}, "learners.0.steps", "1000000000"),
        (
            {"learners": [{"name": "ppo", "steps": {"lfd_gym/SitUpJoint-v0": 10**12}}]},
            "learners.0.steps",
            "at most 1000000000",
        ),
        (
            {"learners": [{"name": "ppo", "steps": 64, "kwargs": {"n_envs": 10**8}}]},
            "learners.0.kwargs.n_envs",
            "n_envs must be an int from 1 to 64",
        ),
        ({"evaluation": {"episodes": 10**8}}, "evaluation.episodes", "10000"),
        ({"evaluation": {"points": 10**6}}, "evaluation.points", "1000"),
        ({"evaluation": {"seed": 2**32 - 5}}, "evaluation", "at most 2**32"),
        ({"reference": {"n_demos": 10**7}}, "reference.n_demos", "1000"),
        ({"reference": {"demo_seed": 2**40}}, "reference", "at most 2**32"),
        (
            {"tasks": [{"id": "Hopper-v5", "reference": {
                "policy": {"learner": "ppo", "steps": 10**10}}}]},
            "tasks.0.reference.policy.steps",
            "1000000000",
        ),
        (
            {"tasks": "all", "shapings": "all", "seeds": 1000,
             "learners": [{"name": n, "steps": 20} for n in ("random", "ppo", "a2c", "sac")]},
            "<top>",
            "at most 100000",
        ),
    ],
)  # fmt: skip
def test_counts_beyond_their_limit_are_refused_with_the_limit(over, where, says, tmp_path, capsys):
    line = _one_problem(_refused(tmp_path, capsys, _config(**over)), where)
    assert says in line, line


def test_a_cell_listed_twice_is_refused_before_the_store(tmp_path, capsys):
    tasks = [{"id": "lfd_gym/SitUpJoint-v0"}, {"id": "lfd_gym/SitUpJoint-v0"}]
    lines = _refused(tmp_path, capsys, _config(tasks=tasks))
    assert lines[1].strip() == "the grid lists the same cell twice"


def _pwn(tmp_path) -> str:
    return f"__import__('os').system('touch {tmp_path / 'PWNED'}') or dict()"


@pytest.mark.parametrize(
    ("learner", "key"),
    [
        ("ppo", "policy_kwargs"),
        ("ppo", "normalize"),
        ("a2c", "policy_kwargs"),
        ("sac", "replay_buffer_kwargs"),
        ("sac", "replay_buffer_class"),
    ],
)
def test_code_in_a_config_string_is_refused(learner, key, tmp_path, capsys):
    kwargs = {key: _pwn(tmp_path)}
    learners = [{"name": learner, "steps": 64, "kwargs": kwargs}]
    line = _one_problem(_refused(tmp_path, capsys, _config(learners=learners)), "learners.0")
    assert f"learners.0: kwargs.{key}: the BoolOp expression \"__import__('os')" in line
    assert "is not allowed; allowed: numbers, strings" in line


@pytest.mark.parametrize(
    "payload",
    [
        "().__class__.__bases__[0].__subclasses__()",
        "(lambda: __import__('os'))()",
        "[c for c in ().__class__.__bases__[0].__subclasses__()]",
    ],
)
def test_attribute_tricks_lambdas_and_comprehensions_are_refused(payload, tmp_path, capsys):
    learners = [{"name": "ppo", "steps": 64, "kwargs": {"policy_kwargs": payload}}]
    line = _one_problem(_refused(tmp_path, capsys, _config(learners=learners)), "learners.0")
    assert "learners.0: kwargs.policy_kwargs: the " in line and "is not allowed" in line


def test_monitor_kwargs_is_not_a_config_key(tmp_path, capsys):
    learners = [{"name": "ppo", "steps": 64, "kwargs": {"monitor_kwargs": _pwn(tmp_path)}}]
    line = _one_problem(_refused(tmp_path, capsys, _config(learners=learners)), "learners.0")
    assert "ppo takes no kwargs ['monitor_kwargs']" in line


def test_code_in_a_yml_entry_is_refused_when_the_config_is_read(tmp_path, capsys, monkeypatch):
    import baselines.sb3

    entry = baselines.sb3.load_hyperparams("ppo", "lfd_gym/SitUpJoint-v0")
    hyper = tmp_path / "hyperparams"
    hyper.mkdir()
    (hyper / "ppo.yml").write_text(
        yaml.safe_dump({"lfd_gym/SitUpJoint-v0": {**entry, "monitor_kwargs": _pwn(tmp_path)}})
    )
    monkeypatch.setattr(baselines.sb3, "HYPERPARAMS_DIR", str(hyper))
    learners = [{"name": "ppo", "steps": 64}]
    line = _one_problem(_refused(tmp_path, capsys, _config(learners=learners)), "<top>")
    assert "learners.0: ppo.yml[lfd_gym/SitUpJoint-v0].monitor_kwargs: the BoolOp" in line


def test_the_cli_refuses_a_huge_seed_count_in_one_line(tmp_path):
    # the case that ended in MemoryError, as a user runs it
    config = tmp_path / "c.yaml"
    config.write_text(_config(seeds=100_000_000_000))
    store = tmp_path / "s.sqlite"
    env = {**os.environ, "PYTHONPATH": REPO}
    cmd = [sys.executable, "-m", "baselines.bench", "run", str(config), "--store", str(store)]
    out = subprocess.run(cmd, cwd=REPO, env=env, capture_output=True, text=True, timeout=300)
    assert out.returncode == 2, out.stderr
    assert "Traceback" not in out.stderr and out.stdout == ""
    assert out.stderr.splitlines() == [
        "lfd-bench: invalid lfd-bench config:",
        "  seeds: seeds must be a count of at most 1000, got 100000000000",
    ]
    assert not store.exists()
