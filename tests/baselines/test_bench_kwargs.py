"""Every learner and shaping kwarg is checked by type and range before any work; ``seeds`` takes
ints only; a grid none of whose cells is done ends in a one-line-per-error summary, exit 1."""

from __future__ import annotations

import inspect
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

import baselines.bench.cells
import baselines.bench.runner
import reward_shaping
from baselines.bench.cli import main
from baselines.bench.config import LEARNERS, ConfigError, load_config
from baselines.bench.configs import shipped
from baselines.bench.kwargs import LEARNER_KWARGS, SHAPING_KWARGS, sb3_schema

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TASK = "lfd_gym/SitUpJoint-v0"
BASE = {
    "experiment": "kw",
    "tasks": [{"id": TASK}],
    "shapings": [{"name": "none"}],
    "learners": [{"name": "random", "steps": 20}],
    "seeds": 2,
}
#: The three configs of the report, as the user wrote them, and what the refusal must say.
REPORTED = {
    "ppo n_steps": (
        {"learners": [{"name": "ppo", "steps": 64, "kwargs": {"n_steps": "abc"}}]},
        "  learners.0.kwargs.n_steps: ppo kwarg n_steps must be an int >= 1, got 'abc'",
    ),
    "pts-lcs c": (
        {"shapings": [{"name": "pts-lcs", "kwargs": {"c": "abc"}}]},
        "  shapings.0: pts-lcs takes no kwargs ['c']; allowed: config, scale",
    ),
    "seeds true": (
        {"seeds": True},
        "  seeds: seeds must be a positive count (an int) or a list of distinct ints >= 0, "
        "got True (a bool)",
    ),
}


def _problems(over: dict) -> list[str]:
    """The problem lines of the refusal of ``BASE`` updated by ``over``."""
    with pytest.raises(ConfigError) as info:
        load_config({**BASE, **over})
    lines = str(info.value).splitlines()
    assert lines[0] == "invalid lfd-bench config:", lines
    return lines[1:]


def _line(over: dict, where: str) -> str:
    """The one problem line of the refusal, which must start with ``where:``."""
    lines = _problems(over)
    assert len(lines) == 1 and lines[0].startswith(f"  {where}: "), lines
    return lines[0]


@pytest.fixture
def no_work(monkeypatch):
    """Any cell or grid run fails the test: a refused config must not get that far."""

    def refuse(*args, **kwargs):
        raise AssertionError("work started on a config that should have been refused")

    monkeypatch.setattr(baselines.bench.runner, "run", refuse)
    monkeypatch.setattr(baselines.bench.cells, "run_cell", refuse)


@pytest.mark.parametrize("case", list(REPORTED))
def test_the_reported_configs_exit_2_before_any_store(case, tmp_path, monkeypatch, capsys, no_work):
    over, expected = REPORTED[case]
    monkeypatch.chdir(tmp_path)  # the default store is .lfd-bench/store.sqlite, here
    (tmp_path / "c.yaml").write_text(yaml.safe_dump({**BASE, **over}))
    assert main(["run", "c.yaml", "--quiet"]) == 2
    out = capsys.readouterr()
    assert out.out == "" and "Traceback" not in out.err
    assert out.err.splitlines() == ["lfd-bench: invalid lfd-bench config:", expected]
    assert not (tmp_path / ".lfd-bench").exists()  # not the store, not its folder
    store = tmp_path / "elsewhere" / "s.sqlite"
    assert main(["run", "c.yaml", "--store", str(store), "--quiet"]) == 2
    assert capsys.readouterr().err.splitlines()[1] == expected
    assert not store.parent.exists()


def test_the_console_command_refuses_a_bad_kwarg_as_a_user_runs_it(tmp_path):
    over, expected = REPORTED["ppo n_steps"]
    (tmp_path / "c.yaml").write_text(yaml.safe_dump({**BASE, **over}))
    env = {**os.environ, "PYTHONPATH": REPO}
    cmd = [sys.executable, "-m", "baselines.bench", "run", "c.yaml"]
    out = subprocess.run(cmd, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)
    assert out.returncode == 2, out.stderr
    assert out.stdout == "" and "Traceback" not in out.stderr
    assert out.stderr.splitlines() == ["lfd-bench: invalid lfd-bench config:", expected]
    assert not (tmp_path / ".lfd-bench").exists()


@pytest.mark.parametrize(
    ("learner", "kwargs", "where", "says"),
    [
        ("ppo", {"learning_rate": -1e-3}, "learning_rate", "must be a finite number > 0"),
        ("ppo", {"n_steps": 0}, "n_steps", "must be an int >= 1, got 0"),
        ("ppo", {"batch_size": 1}, "batch_size", "must be an int >= 2"),
        ("ppo", {"clip_range": "lin_-0.2"}, "clip_range", "its start must be a finite number > 0"),
        ("ppo", {"gamma": 1.5}, "gamma", "must be a number in [0, 1]"),
        ("ppo", {"n_epochs": 2.5}, "n_epochs", "must be an int >= 1, got 2.5"),
        ("ppo", {"normalize_advantage": "yes"}, "normalize_advantage", "must be true or false"),
        ("ppo", {"policy": "LstmPolicy"}, "policy", "one of CnnPolicy, MlpPolicy, MultiInput"),
        ("ppo", {"seed": 3}, "seed", "is set by lfd-bench (the cell's seed)"),
        ("a2c", {"gae_lambda": -0.1}, "gae_lambda", "must be a number in [0, 1]"),
        ("a2c", {"vf_coef": float("nan")}, "vf_coef", "must be a finite number >= 0, got nan"),
        ("sac", {"tau": 0}, "tau", "must be a number in (0, 1]"),
        ("sac", {"train_freq": [1, "epoch"]}, "train_freq", "[n, step] or [n, episode]"),
        ("sac", {"ent_coef": "automatic"}, "ent_coef", "auto, or auto_<x>"),
        ("sac", {"learning_starts": -1}, "learning_starts", "must be an int >= 0"),
        ("td3", {"policy_delay": 0}, "policy_delay", "must be an int >= 1"),
        ("td3", {"action_noise": 0.1}, "action_noise", "set noise_type and noise_std"),
        ("dqn", {"exploration_final_eps": 1.5}, "exploration_final_eps", "in [0, 1]"),
        ("dqn", {"buffer_size": "1e6"}, "buffer_size", "must be an int >= 1, got '1e6'"),
        ("sac-demo", {"demo_fraction": 2}, "demo_fraction", "must be a number in [0, 1]"),
        ("sac-demo", {"n_envs": 0}, "n_envs", "must be an int from 1 to 64"),
        ("qlearning", {"alpha": 0}, "alpha", "must be a number in (0, 1]"),
        ("qlearning", {"n_consecutive": True}, "n_consecutive", "must be an int >= 1 (successes"),
        ("pi2", {"n_rollouts": 1}, "n_rollouts", "must be an int >= 2"),
        ("pi2", {"noise_decay": 1.5}, "noise_decay", "must be a number in (0, 1]"),
        ("pi2", {"init": "random"}, "init", "must be one of demo, zero"),
        ("reps", {"early_end": 0}, "early_end", "must be one of worst, absorbing"),
        ("reps", {"epsilon": 0}, "epsilon", "must be a finite number > 0"),
        ("bc", {"hidden": [64, 0]}, "hidden", "must be a non-empty list of ints >= 1"),
        ("bc", {"lr": "fast"}, "lr", "must be a finite number > 0"),
    ],
)
def test_a_learner_kwarg_of_the_wrong_type_or_range_is_refused(learner, kwargs, where, says):
    line = _line({"learners": [{"name": learner, "steps": 64, "kwargs": kwargs}]},
                 f"learners.0.kwargs.{where}")  # fmt: skip
    assert line.startswith(f"  learners.0.kwargs.{where}: {learner} kwarg {where} "), line
    assert says in line, line
    assert f"got {kwargs[where]!r}" in line or "is set by lfd-bench" in line, line


@pytest.mark.parametrize(
    ("shaping", "kwargs", "says"),
    [
        ("euclidean", {"c": -1}, "euclidean kwarg c must be a finite number > 0"),
        ("euclidean", {"c": "abc"}, "euclidean kwarg c must be a finite number > 0"),
        ("time-warping", {"c": 0}, "time-warping kwarg c must be a finite number > 0"),
        ("none", {"scale": float("inf")}, "none kwarg scale must be a finite number"),
        ("pts-lcs", {"config": [[1, 10, "a"]]}, "w must be an integer >= 2"),
        ("phase-likelihood", {"n_phases": 0}, "n_phases must be an int >= 1"),
        ("phase-likelihood", {"stride": 1.5}, "stride must be an int >= 1"),
        ("phase-likelihood", {"phase_range": [5, 2]}, "[lo, hi] with 1 <= lo <= hi"),
        ("phase-likelihood", {"phase_order": [0, 0, 1]}, "the phases must be distinct"),
        ("phase-likelihood", {"goal_phase": -1}, "goal_phase must be an int >= 0"),
        ("euclidean", {"mode": "potential"}, "is set by lfd-bench (the shaping's modes)"),
        ("euclidean", {"gamma": 0.9}, "is set by lfd-bench (the learner's discount)"),
    ],
)
def test_a_shaping_kwarg_of_the_wrong_type_or_range_is_refused(shaping, kwargs, says):
    key = next(iter(kwargs))
    line = _line({"shapings": [{"name": shaping, "kwargs": kwargs}]}, f"shapings.0.kwargs.{key}")
    assert says in line, line


@pytest.mark.parametrize(
    ("kwargs", "says"),
    [
        ({"control_dt": "abc"}, "control_dt must be a finite number, got 'abc'"),
        ({"supported": "maybe"}, "supported must be true or false, got 'maybe'"),
        ({"width": 64.5}, "width must be an int, got 64.5"),
        ({"render_mode": 5}, "render_mode must be a string, or null, got 5"),
    ],
)
def test_a_task_kwarg_of_the_wrong_type_is_named_by_its_key(kwargs, says):
    """The env constructor's annotated type, checked before the env is built (whose own
    checks then judge the ranges: ``tests/baselines/test_bench_inputs.py``)."""
    key = next(iter(kwargs))
    line = _line({"tasks": [{"id": TASK, "kwargs": kwargs}]}, f"tasks.0.kwargs.{key}")
    assert line == f"  tasks.0.kwargs.{key}: {TASK} kwarg {says}", line


@pytest.mark.parametrize(
    ("task", "kwargs", "says"),
    [
        ("lfd_gym/BoxLift-v1", {"hold_time": "x"}, "hold_time must be a finite number, got 'x'"),
        ("lfd_gym/WalkJoint-v1", {"reward_type": 5}, "reward_type must be a string, got 5"),
    ],
)
def test_a_v1_task_kwarg_is_typed_by_the_v0_constructor_it_passes_on_to(task, kwargs, says):
    """A v1 env takes ``**kwargs`` on to its v0 class: the v0 annotations still type them."""
    key = next(iter(kwargs))
    line = _line({"tasks": [{"id": task, "kwargs": kwargs}]}, f"tasks.0.kwargs.{key}")
    assert line == f"  tasks.0.kwargs.{key}: {task} kwarg {says}", line


def test_every_bad_kwarg_is_named_at_once():
    lines = _problems({
        "shapings": [{"name": "none"}, {"name": "euclidean", "kwargs": {"c": 0, "scale": "x"}}],
        "learners": [{"name": "ppo", "steps": 64, "kwargs": {"n_steps": 0, "n_stepz": 1}}],
        "seeds": 1.5,
    })  # fmt: skip
    heads = [ln.split(": ")[0].strip() for ln in lines]
    assert heads == [
        "shapings.1.kwargs.c", "shapings.1.kwargs.scale", "learners.0", "learners.0.kwargs.n_steps",
        "seeds",
    ], lines  # fmt: skip
    assert "ppo takes no kwargs ['n_stepz']; allowed: batch_size" in lines[2]


@pytest.mark.parametrize("seeds", [True, False, [True], [0, True], 1.5, 3.0, [0, 1.5], "3", None])
def test_seeds_take_ints_only(seeds):
    line = _line({"seeds": seeds}, "seeds")
    assert "seeds must be a positive count (an int) or a list of distinct ints >= 0" in line
    assert repr(seeds if not isinstance(seeds, list) else seeds[-1]) in line


def test_valid_kwargs_of_every_learner_and_shaping_still_load():
    learners = {
        "random": {},
        "qlearning": {"n_consecutive": 3, "alpha": 0.5, "epsilon": 0.0, "convergence": "greedy"},
        "ppo": {"n_steps": 32, "batch_size": 32, "learning_rate": "lin_3e-4", "clip_range": 0.2,
                "normalize": False, "target_kl": None, "device": "cpu", "n_envs": 2,
                "policy_kwargs": "dict(net_arch=[64], activation_fn=nn.Tanh)",
                "policy": "MlpPolicy"},
        "a2c": {"n_steps": 5, "gamma": 0.9, "use_rms_prop": False, "ent_coef": 0},
        "sac": {"train_freq": [1, "episode"], "ent_coef": "auto_0.1", "learning_starts": 0,
                "gradient_steps": -1, "normalize": "dict(norm_obs=True, norm_reward=False)"},
        "td3": {"policy_delay": 2, "target_policy_noise": 0.2, "tau": 1},
        "dqn": {"exploration_fraction": 0.5, "target_update_interval": 100},
        "pi2": {"n_rollouts": 4, "noise_std": 0.3, "noise_decay": 1, "h": 0, "init": "zero"},
        "reps": {"n_rollouts": 4, "epsilon": 0.5, "n_basis": 5, "init": "demo"},
        "bc": {"hidden": [32, 32], "lr": 1e-3, "batch_size": 16},
        "sac-demo": {"demo_fraction": 0.25, "batch_size": 64},
    }  # fmt: skip
    assert set(learners) == set(LEARNERS)
    shapings = [
        {"name": "none", "kwargs": {"scale": 2}},
        {"name": "pts-lcs", "kwargs": {"config": [[10, 10, "a"], [8, 4, "b", "knee"]]}},
        {"name": "euclidean", "kwargs": {"c": 0.1, "scale": 1}},
        {"name": "time-warping", "kwargs": {"c": 2}},
        {"name": "phase-likelihood", "kwargs": {
            "n_phases": 3, "goal_phase": None, "phase_order": [2, 0, 1], "stride": 2, "seed": 0,
            "phase_range": [2, 5], "scale": 0.5}},
    ]  # fmt: skip
    assert {s["name"] for s in shapings} == set(reward_shaping.SHAPINGS)
    config = load_config({
        **BASE,
        "learners": [{"name": n, "steps": 64, "kwargs": kw} for n, kw in learners.items()],
        "shapings": shapings,
    })  # fmt: skip
    assert [lrn.kwargs for lrn in config.learners] == list(learners.values())


@pytest.mark.parametrize("name", list(shipped()))
def test_every_shipped_config_still_loads(name):
    config = load_config(shipped()[name])
    assert config.learners and config.seeds


def _yml(tmp_path, monkeypatch, **changes) -> None:
    """``ppo.yml`` with the SitUpJoint entry changed by ``changes``, read in its place."""
    import baselines.sb3

    shipped_yml = os.path.join(REPO, "baselines", "hyperparams", "ppo.yml")
    entry = baselines.sb3.load_hyperparams("ppo", TASK, shipped_yml)
    hyper = tmp_path / "hyperparams"
    hyper.mkdir(parents=True)
    (hyper / "ppo.yml").write_text(yaml.safe_dump({TASK: {**entry, **changes}}))
    monkeypatch.setattr(baselines.sb3, "HYPERPARAMS_DIR", str(hyper))


def test_a_bad_value_in_a_yml_entry_is_refused_unless_the_config_replaces_it(tmp_path, monkeypatch):
    _yml(tmp_path, monkeypatch, n_steps="abc", n_epochz=3)
    lines = _problems({"learners": [{"name": "ppo", "steps": 64}]})
    assert lines == [
        f"  <top>: learners.0: ppo.yml[{TASK}].n_epochz: not a parameter of PPO nor an rl-zoo3 "
        f"key lfd-bench reads; learners.0: ppo.yml[{TASK}].n_steps must be an int >= 1, got 'abc'"
    ], lines
    _yml(tmp_path / "again", monkeypatch, n_steps="abc")
    load_config({**BASE, "learners": [{"name": "ppo", "steps": 64, "kwargs": {"n_steps": 32}}]})


def _params(fn) -> set[str]:
    return {
        p.name
        for p in inspect.signature(fn).parameters.values()
        if p.kind in (p.KEYWORD_ONLY, p.POSITIONAL_OR_KEYWORD) and p.name != "self"
    }


def test_the_schemas_cover_every_parameter_the_constructors_take_from_a_config():
    """A constructor that gains a parameter fails here until its schema names it."""
    from baselines.bc import BehaviourCloning
    from baselines.bench.episodic import DEFAULTS, EARLY_ENDS, INITS
    from baselines.qlearning import CONVERGENCE, QLearning
    from baselines.sb3 import ALGOS

    for algo in ALGOS:
        schema = sb3_schema(algo)
        assert [k for k, v in schema.items() if v is None] == [], algo  # every one is checked
    for name, cls in reward_shaping.SHAPINGS.items():
        assert set(SHAPING_KWARGS[name]) == _params(cls.__init__) - {"env", "reference", "mode",
                                                                     "gamma"}, name  # fmt: skip
    assert set(LEARNER_KWARGS["bc"]) == _params(BehaviourCloning.__init__) - {
        "demos", "observation_space", "action_space", "seed"}  # fmt: skip
    assert set(LEARNER_KWARGS["qlearning"]) == (
        _params(QLearning.__init__) - {"n_states", "n_actions", "seed", "gamma"}
    ) | {"n_consecutive", "convergence"}
    assert LEARNER_KWARGS["qlearning"]["convergence"].check(CONVERGENCE[-1]) is None
    for name in ("pi2", "reps"):
        assert set(LEARNER_KWARGS[name]) == set(DEFAULTS[name]) | {"init", "early_end"}
        assert all(LEARNER_KWARGS[name]["init"].check(i) is None for i in INITS)
        assert all(LEARNER_KWARGS[name]["early_end"].check(e) is None for e in EARLY_ENDS)
        assert LEARNER_KWARGS[name]["early_end"].check("zero") is not None


def test_the_schemas_agree_with_the_episodic_learners_own_checks():
    """PI² and REPS check their kwargs again when a cell starts
    (:func:`baselines.bench.episodic.check_kwargs`): a value one accepts the other accepts."""
    from baselines.bench.episodic import check_kwargs

    values = [-1, 0, 0.5, 1, 1.5, 2, 3, True, "x", float("nan")]
    for name in ("pi2", "reps"):
        for key, spec in LEARNER_KWARGS[name].items():
            if key == "init":
                continue
            for v in values:
                try:
                    check_kwargs(name, {key: v})
                    theirs = True
                except ValueError:
                    theirs = False
                assert (spec.check(v) is None) == theirs, (name, key, v)


ALL_FAIL = {
    **BASE,
    "evaluation": {"episodes": 1, "points": 1},
}


def _break_random(monkeypatch, seeds: tuple[int, ...]) -> None:
    """The random learner raises on the cells of ``seeds`` (in this process: --workers 1)."""
    real = baselines.bench.cells._run_random

    def broken(cell, *args):
        if cell.seed in seeds:
            raise ValueError(f"the learner broke on seed {cell.seed}\nsecond line")
        return real(cell, *args)

    monkeypatch.setattr(baselines.bench.cells, "_run_random", broken)


def _run_cli(tmp_path: Path, capsys) -> tuple[int, str, str]:
    out_dir = tmp_path / "out"
    (tmp_path / "c.yaml").write_text(json.dumps({**ALL_FAIL, "output": str(out_dir)}))
    store = tmp_path / "s.sqlite"
    code = main(["run", str(tmp_path / "c.yaml"), "--store", str(store), "--workers", "1",
                 "--quiet"])  # fmt: skip
    out = capsys.readouterr()
    return code, out.out, out.err


def test_a_grid_whose_cells_all_failed_exits_1_with_the_errors_and_no_traceback(
    tmp_path, monkeypatch, capsys
):
    _break_random(monkeypatch, (0, 1))
    code, out, err = _run_cli(tmp_path, capsys)
    assert code == 1
    assert "Traceback" not in out + err
    assert out.splitlines()[0].startswith("kw: 2 cells, 0 already in the store, 0 done, 2 failed")
    assert err.splitlines() == [
        "lfd-bench: kw: no cell of the grid is done; 2 failed, with 2 distinct errors:",
        "  ValueError: the learner broke on seed 0  [1 cell: SitUpJoint-v0 random none seed=0]",
        "  ValueError: the learner broke on seed 1  [1 cell: SitUpJoint-v0 random none seed=1]",
        "no report written (nothing to rank); the store keeps each failed cell's traceback, and "
        "a rerun retries them",
    ], err
    assert not (tmp_path / "out" / "leaderboard.md").exists()
    # and `lfd-bench report` of that store does not crash: it lists the failures
    from baselines.bench.report import report
    from baselines.bench.store import Store

    with Store(tmp_path / "s.sqlite") as store:
        table, text = report(store, "kw", str(tmp_path / "report"), plots=False, reps=10)
    assert table.empty
    assert "no results: no cell of the grid is done" in text
    assert (
        "| lfd_gym/SitUpJoint-v0 | random | none | 1 | ValueError: the learner broke on seed 1 |"
        in text
    )


def test_one_error_on_every_cell_is_one_line(tmp_path, monkeypatch, capsys):
    def broken(cell, *args):
        raise RuntimeError("no physics today")

    monkeypatch.setattr(baselines.bench.cells, "_run_random", broken)
    code, _, err = _run_cli(tmp_path, capsys)
    assert code == 1 and "Traceback" not in err
    assert err.splitlines()[1:3] == [
        "  RuntimeError: no physics today  [2 cells: SitUpJoint-v0 random none seed=0, "
        "SitUpJoint-v0 random none seed=1]",
        "no report written (nothing to rank); the store keeps each failed cell's traceback, and "
        "a rerun retries them",
    ], err


def test_a_grid_where_some_cells_failed_still_reports_and_exits_1(tmp_path, monkeypatch, capsys):
    _break_random(monkeypatch, (1,))
    code, out, err = _run_cli(tmp_path, capsys)
    assert code == 1 and err == ""
    assert "0 already in the store, 1 done, 1 failed" in out
    assert "## Failed cells" in out and "| ValueError: the learner broke on seed 1 |" in out
    assert (tmp_path / "out" / "leaderboard.md").exists()
