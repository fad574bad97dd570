"""The shipped configs by name: ``lfd-bench run quick`` from any folder, paths still work."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from baselines.bench import configs
from baselines.bench.cli import main

SHIPPED = (
    "calibration",
    "demo_learners",
    "foreign",
    "init_demo",
    "init_demo_apple",
    "init_demo_boxlift",
    "leaderboard",
    "leaderboard_cluster",
    "pi2_sigma_boxlift",
    "quick",
    "situp_table4_10",
    "situp_table4_100",
    "situp_table4_greedy_100",
    "v1_slice",
)


@pytest.fixture
def elsewhere(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A working folder outside the checkout, as an installed wheel's user has."""
    monkeypatch.chdir(tmp_path)
    return tmp_path


def test_the_configs_ship_inside_the_package() -> None:
    assert tuple(configs.shipped()) == SHIPPED
    assert all(p.parent == configs.DIR and p.is_file() for p in configs.shipped().values())
    assert Path(configs.__file__).parent == configs.DIR  # package data, beside the module


@pytest.mark.parametrize("name", SHIPPED)
def test_a_bare_name_resolves_to_the_shipped_config(elsewhere: Path, name: str) -> None:
    path = configs.resolve(name)
    assert path == configs.DIR / f"{name}.yaml"
    assert configs.resolve(f"{name}.yaml") == path
    # its experiment is its name (validated in test_bench_config and test_bench_foreign)
    assert yaml.safe_load(path.read_text())["experiment"] == name


def test_the_recorded_configs_paths_still_resolve(elsewhere: Path) -> None:
    # results/*/meta.json record `lfd-bench run configs/quick.yaml` (before the move)
    assert configs.resolve("configs/quick.yaml") == configs.DIR / "quick.yaml"
    assert configs.resolve(Path("configs") / "leaderboard.yaml") == configs.DIR / "leaderboard.yaml"


def test_an_existing_file_wins_over_a_shipped_name(elsewhere: Path) -> None:
    mine = elsewhere / "quick.yaml"
    mine.write_text("experiment: mine\n")
    assert configs.resolve("quick.yaml") == Path("quick.yaml")
    (elsewhere / "configs").mkdir()
    (elsewhere / "configs" / "quick.yaml").write_text("experiment: mine\n")
    assert configs.resolve("configs/quick.yaml") == Path("configs/quick.yaml")
    assert configs.resolve(mine) == mine


@pytest.mark.parametrize("arg", ["quik", "nope.yaml", "configs/nope.yaml", "/no/such/quick.yaml"])
def test_an_unknown_name_lists_the_shipped_ones(elsewhere: Path, arg: str) -> None:
    with pytest.raises(FileNotFoundError) as info:
        configs.resolve(arg)
    message = str(info.value)
    assert repr(arg) in message
    assert f"the shipped configs are: {', '.join(SHIPPED)}" in message


def test_a_near_miss_is_named() -> None:
    with pytest.raises(FileNotFoundError, match="did you mean 'quick'"):
        configs.resolve("quik")


def test_cli_run_of_an_unknown_name_fails_with_the_list(
    elsewhere: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["run", "quik", "--store", str(elsewhere / "s.sqlite")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("lfd-bench: no shipped config named 'quik'")
    assert all(name in err for name in SHIPPED)
    assert not (elsewhere / "s.sqlite").exists()  # nothing ran


def test_cli_run_reads_a_shipped_config_by_name(
    elsewhere: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    # a tiny grid shipped under the name "tiny" (the real ones take minutes)
    shipped = elsewhere / "package"
    shipped.mkdir()
    tiny = {
        "experiment": "tiny",
        "tasks": [{"id": "lfd_gym/SitUp-v0"}],
        "shapings": [{"name": "none"}],
        "learners": [{"name": "random", "steps": 2}],
        "seeds": 1,
        "evaluation": {"episodes": 1, "points": 1},
    }
    (shipped / "tiny.yaml").write_text(json.dumps(tiny))  # JSON is YAML
    monkeypatch.setattr(configs, "DIR", shipped)
    store = elsewhere / "s.sqlite"
    assert main(["run", "tiny", "--store", str(store), "--quiet", "--workers", "1"]) == 0
    out = capsys.readouterr().out
    assert "tiny: 1 cells, 0 already in the store, 1 done, 0 failed" in out
    assert (elsewhere / "results" / "tiny" / "leaderboard.md").is_file()


def test_cli_list_shows_the_shipped_configs(
    elsewhere: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["list", "--store", str(elsewhere / "none.sqlite")]) == 0
    out = capsys.readouterr().out
    listed = out.split("configs (lfd-bench run NAME):\n", 1)[1].splitlines()
    assert [line.split()[0] for line in listed[: len(SHIPPED)]] == list(SHIPPED)
    assert "Table IV of the PTS paper, 10 runs per reward" in out
