"""``python benchmarks/mutation.py --rescore``: a survivor without a verdict stays open and keeps
the score below 1; killed-since ones count as caught, equivalent ones leave the denominator."""

from __future__ import annotations

import csv
from pathlib import Path

from benchmarks import mutation


def _write(out: Path, rows: list[tuple[str, str]]) -> None:
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "mutants.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["mutant", "area", "status", "verdict"])
        for name, status in rows:
            w.writerow([name, "x", status, ""])


def test_rescore_counts_verdicts_and_leaves_an_unjudged_survivor_open(tmp_path, monkeypatch):
    verdicts = {
        "m.x_f__mutmut_2": {"verdict": "killed since", "why": "t"},
        "m.x_f__mutmut_3": {"verdict": "equivalent", "why": "e"},
    }
    monkeypatch.setattr(mutation, "load_verdicts", lambda: verdicts)
    rows = [
        ("m.x_f__mutmut_1", "killed"),
        ("m.x_f__mutmut_2", "survived"),
        ("m.x_f__mutmut_3", "survived"),
        ("m.x_f__mutmut_4", "segfault"),
        ("m.x_f__mutmut_5", "survived"),  # no verdict: open
    ]
    _write(tmp_path, rows)
    got = mutation.rescore(tmp_path)
    assert got["caught"] == 2 and got["killed_since"] == 1 and got["equivalent"] == 1
    assert got["open"] == 1
    assert got["score_of_the_run"] == 0.5  # 2 caught of 5 - 1 equivalent
    assert got["score"] == 0.75  # 3 of 4: the open survivor keeps it below 1
    text = (tmp_path / "rescore.md").read_text()
    assert "Open survivors (1): `m.x_f__mutmut_5`" in text and "**75.00 %**" in text
    verdicts["m.x_f__mutmut_5"] = {"verdict": "killed since", "why": "t2"}
    assert mutation.rescore(tmp_path)["score"] == 1.0


def test_the_committed_rescore_reproduces_from_the_committed_run(tmp_path):
    """results/mutation/rescore.md is what --rescore writes from the committed mutants.csv and
    the verdict files as committed (a verdict changed without a rescore fails here)."""
    root = Path(__file__).resolve().parent.parent / "results" / "mutation"
    (tmp_path / "mutants.csv").write_bytes((root / "mutants.csv").read_bytes())
    mutation.rescore(tmp_path)
    assert (tmp_path / "rescore.md").read_text() == (root / "rescore.md").read_text()


def test_verdicts_are_carried_by_function_and_diff_not_by_number(tmp_path):
    """A new test that covers more of a function renumbers its mutants: the verdict follows
    the diff (mutant 3 of the old run is mutant 5 of the new one), never the number."""
    old = tmp_path / "summary.md"
    old.write_text(
        "### `m.x_f__mutmut_3` (a): equivalent\n\nwhy\n\n```diff\n-a = 1\n+a = 2\n```\n\n"
        "### `m.x_g__mutmut_1` (a): open\n\nno verdict yet\n\n```diff\n-b\n+c\n```\n"
    )
    verdicts = {"m.x_f__mutmut_3": {"verdict": "equivalent", "why": "e"}}
    new = {"m.x_f__mutmut_5": "-a = 1\n+a = 2", "m.x_f__mutmut_3": "-a = 1\n+a = 3"}
    assert mutation.carried_verdicts(verdicts, old, new) == {
        "m.x_f__mutmut_5": verdicts["m.x_f__mutmut_3"]
    }
    # the same diff in another function is another mutant
    assert mutation.carried_verdicts(verdicts, old, {"m.x_h__mutmut_3": "-a = 1\n+a = 2"}) == {}


def test_a_verdict_for_a_mutant_the_other_run_did_not_list_is_this_runs(tmp_path):
    old = tmp_path / "summary.md"
    old.write_text("### `m.x_f__mutmut_3` (a): open\n\nno verdict yet\n\n```diff\n-a\n+b\n```\n")
    mine = {"verdict": "killed since", "why": "t"}
    # m.x_f__mutmut_9 is not in the other run's summary: its verdict is this run's
    assert (
        mutation.carried_verdicts({"m.x_f__mutmut_9": mine}, old, {"m.x_f__mutmut_9": "-c\n+d"})[
            "m.x_f__mutmut_9"
        ]
        == mine
    )
    # m.x_f__mutmut_3 is: its verdict belongs to that run's mutant 3, not to this run's
    assert (
        mutation.carried_verdicts({"m.x_f__mutmut_3": mine}, old, {"m.x_f__mutmut_3": "-c\n+d"})
        == {}
    )
