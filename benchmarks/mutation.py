"""Mutation testing of the core modules with mutmut 3: how many one-line bugs the tests catch.

``[tool.mutmut]`` in ``pyproject.toml`` names the files mutmut rewrites and the test files it
runs; this script runs the mutants of the functions in ``SCOPE`` (the shaping wrappers, LCS,
RSST, PTS, STARHMM, Q-learning, PI², REPS, the report's statistics, the store, the envs'
success, contact and fall tests, the scores), each against the tests of that selection that call
the mutated function, then writes ``results/mutation/``:

* ``summary.md``: mutants total, killed, survived, timeout, the score (killed / non-equivalent
  mutants) and every survivor with its diff and verdict;
* ``mutants.csv``: every mutant of the scope with its status (and verdict, where one is given);
* ``meta.json``: command, versions, git revision and wall time (``baselines.results``).

A verdict (``benchmarks/mutation_verdicts.py``: a reason and the mutants it covers) is the
written argument that a survivor is *equivalent* (it cannot change behaviour) or, for one that
is not, *open* (what test would kill it). A survivor killed by a test added since is run
again (``mutmut run`` re-tests what the changed test file covers) and reported as it now is.
Timeouts count as killed (the tests stopped the mutant); "no tests" mutants count as survivors.

Usage::

    python benchmarks/mutation.py               # run the scope, write results/mutation/
    python benchmarks/mutation.py --report-only # write the files from mutants/ as it stands
    python benchmarks/mutation.py --rescore     # rescore.md: its mutants.csv, today's verdicts

``--rescore`` counts the survivors of the committed run (``results/mutation/mutants.csv``) that a
verdict file marks *killed since* (a test written after the run, verified against that run's
``mutants/`` with ``MUTANT_UNDER_TEST=<name> pytest <the test>``: fails, and passes without the
mutant) as killed, and those marked *equivalent* as left out, beside mutmut's own score.

Mutant numbers are mutmut's, per function, over the lines the tests cover
(``mutate_only_covered_lines``): a new test that covers more of a function renumbers its mutants,
so a verdict names a mutant of one run. ``--resume`` is valid only while the covered lines stay
the same; after tests are added, run from scratch and check the verdicts against the new diffs.

mutmut keeps its results in ``mutants/`` (git-ignored); a second run re-runs only the mutants
whose function, or whose tests, changed. Runs on one core (``--max-children 1``): about 40 min
on the 2-core development machine.
"""

from __future__ import annotations

import argparse
import csv
import fnmatch
import json
import os
import re
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))  # baselines.results, when run as ``python benchmarks/...``

#: mutmut's names of the functions in scope: ``module.x_function`` for a module function,
#: ``module.xǁClassǁmethod`` for a method (mutmut's own naming).
SCOPE: dict[str, tuple[str, ...]] = {
    "shaping wrappers": (
        "reward_shaping.wrappers.xǁSubgoalShapingǁstep",
        "reward_shaping.wrappers.xǁSubgoalShapingǁreset",
        "reward_shaping.wrappers.xǁSubgoalShapingǁ_checked",
        "reward_shaping.wrappers.xǁPTSLCSShapingǁ_update",
        "reward_shaping.wrappers.xǁEuclideanShapingǁ_update",
        "reward_shaping.wrappers.xǁTimeWarpingShapingǁ_update",
        "reward_shaping.wrappers.xǁPhaseLikelihoodShapingǁ_update",
        "reward_shaping.wrappers.x_demonstrated_phase_order",
    ),
    "LCS": (
        "reward_shaping.lcs.x_lcs_length",
        "reward_shaping.lcs.x_g_pts",
        "reward_shaping.lcs.xǁLabelCoderǁ*",
    ),
    "RSST": (
        "reward_shaping.rsst.x_normalise_scores",
        "reward_shaping.rsst.x_rsst_scores",
        "reward_shaping.rsst.x_change_points",
        "reward_shaping.rsst.x_n_essential",
        "reward_shaping.rsst.x_min_length",
        "reward_shaping.rsst.x_scored_range",
        "reward_shaping.rsst.x_rsst_raw_scores",
    ),
    "PTS": (
        "reward_shaping.pts.x__merge",
        "reward_shaping.pts.x_phase_transfer_events",
        "reward_shaping.pts.x_phase_transfer_sequence",
        "reward_shaping.pts.xǁIncrementalPTSǁextend",
        "reward_shaping.pts.xǁIncrementalPTSǁevents",
    ),
    "STARHMM": (
        "reward_shaping.starhmm.x_logsumexp",
        "reward_shaping.starhmm.xǁSTARHMMǁ_estep",
        "reward_shaping.starhmm.xǁSTARHMMǁ_phase_terms",
        "reward_shaping.starhmm.xǁSTARHMMǁlog_likelihood",
        "reward_shaping.starhmm.xǁSTARHMMǁpredict_proba",
        "reward_shaping.starhmm.xǁSTARHMMǁtransition_prob",
        "reward_shaping.starhmm.xǁOnlineFilterǁupdate",
    ),
    "Q-learning": (
        "baselines.qlearning.x_q_update",
        "baselines.qlearning.x_epsilon_greedy",
        "baselines.qlearning.xǁQLearningǁepisode",
        "baselines.qlearning.xǁQLearningǁrun",
    ),
    "PI²": (
        "baselines.pi2.x__probabilities",
        "baselines.pi2.x_probability_weights",
        "baselines.pi2.x__delta_pi2",
        "baselines.pi2.x__delta_pibb",
        "baselines.pi2.x__time_average_matrix",
        "baselines.pi2.x_pi2_update",
    ),
    "REPS": (
        "baselines.reps.x_reps_dual",
        "baselines.reps.x_reps_weights",
        "baselines.reps.x__scaled",
        "baselines.reps.xǁREPSǁupdate",
    ),
    "report statistics": (
        "baselines.bench.report.x__boot_counts",
        "baselines.bench.report.x__iqm_from_counts",
        "baselines.bench.report.x_iqm_ci",
        "baselines.bench.report.x_poi_ci",
        "baselines.bench.report.x__mwu",
        "baselines.bench.report.x_episodes_to_convergence",
        "baselines.bench.power.x__iqm",
        "baselines.bench.power.x_pooled_residuals",
        "baselines.bench.power.x_mde",
        "baselines.bench.power.x_mde_normal",
        "baselines.bench.power.x_converged",
    ),
    "store": (
        "baselines.bench.store.x_stale",
        "baselines.bench.store.xǁStoreǁimport_rows",
        "baselines.bench.store.xǁStoreǁ_claim",
        "baselines.bench.store.xǁStoreǁclaim_cell",
        "baselines.bench.store.xǁStoreǁstatuses",
        "baselines.bench.store.xǁStoreǁattempts",
    ),
    "env success, contact and fall tests": (
        "lfd_gym.envs.box_lift.x_phase_of_contacts",
        "lfd_gym.envs.box_lift.xǁBoxLiftEnvǁ_reward",
        "lfd_gym.envs.box_lift.xǁBoxLiftEnvǁfinger_contacts",
        "lfd_gym.envs.box_lift.xǁBoxLiftEnvǁphase",
        "lfd_gym.envs.walk.x__clip_cell",
        "lfd_gym.envs.walk.x_cell_index",
        "lfd_gym.envs.walk.x__tilted",
        "lfd_gym.envs.walk.x__first_failure_numpy",
        "lfd_gym.envs.walk.xǁWalkBaseǁ_step_outcome",
        "lfd_gym.envs.walk.xǁWalkBaseǁis_upright",
        "lfd_gym.envs.walk.xǁWalkEnvǁstep",
        "lfd_gym.envs.walk_joint.xǁWalkJointEnvǁstep",
        "lfd_gym.envs.sit_up.xǁSitUpBaseǁis_sitting",
        "lfd_gym.envs.sit_up.xǁSitUpEnvǁstep",
        "lfd_gym.envs.apple_reach.xǁAppleReachEnvǁcontact_flags",
    ),
    "scores": (
        "lfd_gym.scores.x_normalized_score",
        "lfd_gym.scores.x__check_id",
    ),
}

#: Left out of ``SCOPE`` on purpose, with the reason (printed in the summary).
LEFT_OUT = (
    "`BoxLiftEnv.object_distances`: its bounding-sphere pre-test only decides which geoms get "
    "the exact `mj_geomDistance` (a speed-up; most of its mutants measure more geoms, the same "
    "contacts), and its results are tested through `finger_contacts` and `phase`, which are in "
    "scope; its 68 mutants would cost 15 s of box-lift tests each.",
    "`WalkBase.in_grid`, `WalkBase.at_goal`, `AppleReachEnv.is_grasped`: no line of them runs "
    "in the selected tests (the steps use the per-sample monitor and the contact flags), so "
    "mutmut makes no mutant of them.",
    "numba kernels (`walk._first_failure_kernel`, `reward_shaping/_rsst_numba.py`, "
    "`_starhmm_kernels.py`): compiled code cannot be traced or trampolined; the numpy "
    "references beside them (`_first_failure_numpy`, `rsst_scores_reference`) are tested "
    "equal to them, and `_first_failure_numpy` is in scope.",
)

#: mutmut's exit-code meanings (``mutmut.stats.status_by_exit_code``), as this report counts them:
#: a mutant whose tests failed, timed out or crashed the test process was caught.
KILLED = ("killed", "timeout", "segfault")


def patterns() -> list[str]:
    """The ``mutmut run`` name patterns of the scope."""
    return [f"{name}__mutmut_*" for names in SCOPE.values() for name in names]


def _statuses() -> dict[str, tuple[str, str]]:
    """``{mutant name: (status, source path)}`` of every mutant in ``mutants/`` (mutmut's
    ``.meta`` files)."""
    from mutmut.stats import status_by_exit_code

    out: dict[str, tuple[str, str]] = {}
    mutants = ROOT / "mutants"
    for meta in sorted(mutants.rglob("*.py.meta")):
        data = json.loads(meta.read_text())
        source = str(meta.relative_to(mutants)).removesuffix(".meta")
        for name, code in data.get("exit_code_by_key", {}).items():
            out[name] = (status_by_exit_code[code], source)
    return out


def _area(name: str) -> str | None:
    for area, names in SCOPE.items():
        if any(fnmatch.fnmatchcase(name, f"{n}__mutmut_*") for n in names):
            return area
    return None


def _diff(name: str, source: str) -> str:
    """The mutant's change as a unified diff (mutmut's ``show``, in process)."""
    from mutmut.mutation.diff_apply import get_diff_for_mutant

    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        text = get_diff_for_mutant(name, path=Path(source))
    finally:
        os.chdir(cwd)
    lines = [ln for ln in text.splitlines() if ln.startswith(("-", "+"))]
    return "\n".join(ln for ln in lines if not ln.startswith(("---", "+++")))


def _mutmut() -> str:
    here = Path(sys.executable).parent / "mutmut"
    return str(here) if here.exists() else "mutmut"


def _env() -> dict[str, str]:
    env = dict(os.environ, MUJOCO_GL="egl", OMP_NUM_THREADS="1")
    env.pop("PYTHONPATH", None)  # mutmut puts mutants/ first; the checkout must not shadow it
    return env


def unfinished() -> list[str]:
    """The scope's mutants that a resumed run must (re)test: every one not yet killed, and every
    one of a function whose covering tests live in a test file changed since mutmut's last test
    statistics (mutmut resets those verdicts; named explicitly, only these run again)."""
    import hashlib

    stats = json.loads((ROOT / "mutants/mutmut-stats.json").read_text())
    changed = {
        path
        for path, digest in stats["test_file_hashes"].items()
        if not (ROOT / path).is_file()
        or hashlib.sha256((ROOT / path).read_bytes()).hexdigest()[:12] != digest
    }
    touched = {
        function
        for function, tests in stats["tests_by_mangled_function_name"].items()
        if any(t.split("::")[0] in changed for t in tests)
    }
    return sorted(
        name
        for name, (status, _) in _statuses().items()
        if _area(name) is not None
        and (status not in KILLED or name.rpartition("__mutmut_")[0] in touched)
    )


def run(max_children: int, names: list[str] | None = None) -> float:
    """``mutmut run`` over the scope (or ``names``); returns its wall time (s)."""
    t0 = time.time()
    cmd = [_mutmut(), "run", "--max-children", str(max_children), *(names or patterns())]
    subprocess.run(cmd, cwd=ROOT, env=_env(), check=True)
    return time.time() - t0


def load_verdicts() -> dict[str, dict[str, str]]:
    """``{mutant name: {"verdict", "why"}}`` from ``benchmarks/mutation_verdicts*.py`` (one
    file per area may add its own): each entry of a file's ``VERDICTS`` gives one reason for
    the mutants it lists. A mutant may have one verdict besides "open" (an "equivalent" or
    "killed since" written later replaces an "open" one); two such verdicts are an error."""
    import importlib.util

    entries: list[dict[str, object]] = []
    for path in sorted(ROOT.glob("benchmarks/mutation_verdicts*.py")):
        spec = importlib.util.spec_from_file_location(f"verdicts_{path.stem}", path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        entries += module.VERDICTS
    out: dict[str, dict[str, str]] = {}
    for entry in entries:
        if entry["verdict"] not in ("equivalent", "open", "killed since"):
            raise ValueError(f"unknown verdict {entry['verdict']!r}")
        for name in entry["mutants"]:
            if name in out and "open" not in (out[name]["verdict"], entry["verdict"]):
                raise ValueError(f"{name}: two verdicts")
            if name not in out or out[name]["verdict"] == "open":
                out[name] = {"verdict": entry["verdict"], "why": entry["why"]}
    return out


def summary_diffs(path: Path) -> dict[str, str]:
    """``{mutant name: its diff}`` of every survivor a ``summary.md`` of :func:`report` lists."""
    pattern = r"### `([^`]+)` \([^)]*\): [^\n]*\n\n.*?\n\n```diff\n(.*?)```"
    return {n: d.strip() for n, d in re.findall(pattern, path.read_text(), re.S)}


def carried_verdicts(
    verdicts: dict[str, dict[str, str]], written_for: Path, diffs: dict[str, str]
) -> dict[str, dict[str, str]]:
    """The verdicts written for the mutants of another run (its ``summary.md``,
    ``written_for``) given to this run's survivors (``diffs``: name -> diff) whose function and
    diff are those of a judged mutant there: mutmut numbers the mutants of a function over its
    covered lines, so a test that covers more of it renumbers them (module docstring). A
    verdict naming a mutant that run did not list is read as one of this run's."""
    old = summary_diffs(written_for)
    by_diff = {
        (name.rpartition("__mutmut_")[0], old[name]): v
        for name, v in verdicts.items()
        if name in old
    }
    out = {}
    for name, diff in diffs.items():
        v = by_diff.get((name.rpartition("__mutmut_")[0], diff.strip()))
        if v is None and name in verdicts and name not in old:
            v = verdicts[name]  # written for this run: a mutant the other run did not list
        if v is not None:
            out[name] = v
    return out


def report(
    out: Path, wall_time_s: float, command: str, verdicts_for: Path | None = None
) -> dict[str, object]:
    """Write ``summary.md``, ``mutants.csv`` and ``meta.json`` to ``out``; return the counts.

    ``verdicts_for``: the ``summary.md`` of the run whose mutant names the verdict files use;
    each survivor of this run then takes the verdict of the mutant with its function and diff
    there (:func:`carried_verdicts`), none where no such mutant was judged.
    """
    from importlib.metadata import version

    from baselines.results import atomic_write_text, write_meta

    verdicts = load_verdicts()
    statuses = _statuses()
    rows = [
        (name, area, status)
        for name, (status, _) in statuses.items()
        if (area := _area(name)) is not None
    ]
    counts = Counter(status for _, _, status in rows)
    survivors = [(n, a) for n, a, s in rows if s not in (*KILLED, "not checked")]
    if verdicts_for is not None:
        diffs = {n: _diff(n, statuses[n][1]) for n, _ in survivors}
        verdicts = carried_verdicts(verdicts, verdicts_for, diffs)
    verdict_counts = Counter(verdicts.get(n, {}).get("verdict", "open") for n, _ in survivors)
    equivalent = [n for n, _ in survivors if verdicts.get(n, {}).get("verdict") == "equivalent"]
    killed = sum(counts[s] for s in KILLED)
    checked = len(rows) - counts["not checked"]
    score = killed / max(checked - len(equivalent), 1)
    by_area = {area: Counter(s for _, a, s in rows if a == area) for area in SCOPE}
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "mutants.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["mutant", "area", "status", "verdict"])
        for name, area, status in sorted(rows):
            w.writerow([name, area, status, verdicts.get(name, {}).get("verdict", "")])
    lines = [
        "# Mutation testing of the core modules",
        "",
        f"`{command}` (mutmut {version('mutmut')}, `[tool.mutmut]` in `pyproject.toml`): "
        f"every mutant of the {sum(len(v) for v in SCOPE.values())} functions of "
        "`benchmarks/mutation.py`'s `SCOPE`, each run against the tests of the selection that "
        "call its function; only lines those tests execute are mutated. "
        f"Wall time {wall_time_s / 60:.0f} min on one core.",
        "",
        "| mutants | killed | survived | timeout | no tests | not checked | equivalent | score |",
        "|---|---|---|---|---|---|---|---|",
        f"| {len(rows)} | {counts['killed']} | {counts['survived']} | {counts['timeout']} | "
        f"{counts['no tests']} | {counts['not checked']} | {len(equivalent)} | "
        f"**{100 * score:.2f} %** |",
        "",
        "Score = (killed + timeout + segfault) / (checked mutants - equivalent survivors); "
        "mutants not "
        "checked (the run stopped before them) are left out of it. Per area:",
        "",
        "| area | killed | checked | not checked |",
        "|---|---|---|---|",
        *(
            f"| {area} | {c['killed'] + c['timeout']} | {sum(c.values()) - c['not checked']} | "
            f"{c['not checked']} |"
            for area, c in by_area.items()
        ),
        "",
        "Left out of the scope:",
        "",
        *(f"* {reason}" for reason in LEFT_OUT),
        "",
        f"## Survivors ({len(survivors)})",
        "",
        "Each with its verdict (`benchmarks/mutation_verdicts.py`): *equivalent* (cannot change "
        "behaviour, the reason given), *open* (a real gap, not yet closed by a test) or *killed "
        "since* (a test added after the run kills it, checked by hand; counted as a survivor "
        f"here). Counts: {dict(verdict_counts)}.",
        "",
    ]
    for name, area in sorted(survivors):
        v = verdicts.get(name, {"verdict": "open", "why": "no verdict yet"})
        lines += [f"### `{name}` ({area}): {v['verdict']}", "", v["why"], "", "```diff"]
        lines += [_diff(name, statuses[name][1]), "```", ""]
    stale = sorted(
        n for n in verdicts if n not in statuses or statuses[n][0] in (*KILLED, "not checked")
    )
    if stale:
        lines += [
            f"## Verdicts without a surviving mutant ({len(stale)})",
            "",
            "Killed, not checked or gone since the verdict was written (not counted):",
            "",
            *(f"* `{n}`: {statuses[n][0] if n in statuses else 'no such mutant'}" for n in stale),
            "",
        ]
    atomic_write_text(out / "summary.md", "\n".join(lines))
    result = {
        "mutants": len(rows),
        **{k: counts[k] for k in ("killed", "survived", "timeout", "no tests", "not checked")},
        "equivalent": len(equivalent),
        "score": round(score, 4),
    }
    write_meta(
        out,
        command=command,
        seeds=None,
        wall_time_s=wall_time_s,
        extra={"mutmut": version("mutmut"), "counts": result, "scope": SCOPE},
    )
    return result


def rescore(out: Path) -> dict[str, object]:
    """Write ``out/rescore.md`` from ``out/mutants.csv`` (the committed run) and the verdict
    files as they are now (module docstring); return the counts."""
    from baselines.results import atomic_write_text

    verdicts = load_verdicts()
    with open(out / "mutants.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    status = Counter(r["status"] for r in rows)
    caught = sum(status[s] for s in KILLED)
    survivors = [r["mutant"] for r in rows if r["status"] not in (*KILLED, "not checked")]
    kinds = Counter(verdicts.get(n, {}).get("verdict", "open") for n in survivors)
    checked = len(rows) - status["not checked"]
    mutmut_score = caught / max(checked - kinds["equivalent"], 1)
    score = (caught + kinds["killed since"]) / max(checked - kinds["equivalent"], 1)
    opened = sorted(n for n in survivors if verdicts.get(n, {}).get("verdict", "open") == "open")
    lines = [
        "# Mutation score with the verdicts of today",
        "",
        "`python benchmarks/mutation.py --rescore`: the run of `summary.md` (`mutants.csv`) "
        "with the verdict files `benchmarks/mutation_verdicts*.py` as they are now. A survivor "
        "*killed since* was caught by a test written after the run, verified against that "
        "run's mutants (`MUTANT_UNDER_TEST=<name> pytest <test>` fails; without the mutant it "
        "passes); an *equivalent* one cannot change behaviour (the reason is in its verdict).",
        "",
        "| mutants | caught by the run | survivors | killed since | equivalent | open | "
        "score of the run | score with the tests since |",
        "|---|---|---|---|---|---|---|---|",
        f"| {checked} | {caught} | {len(survivors)} | {kinds['killed since']} | "
        f"{kinds['equivalent']} | {kinds['open']} | {100 * mutmut_score:.1f} % | "
        f"**{100 * score:.2f} %** |",
        "",
        "Score = caught / (mutants - equivalent survivors).",
        "",
        f"Open survivors ({len(opened)}): " + (", ".join(f"`{n}`" for n in opened) or "none."),
        "",
    ]
    atomic_write_text(out / "rescore.md", "\n".join(lines))
    return {
        "mutants": checked,
        "caught": caught,
        "killed_since": kinds["killed since"],
        "equivalent": kinds["equivalent"],
        "open": kinds["open"],
        "score_of_the_run": round(mutmut_score, 4),
        "score": round(score, 4),
    }


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--max-children", type=int, default=1, help="parallel mutants (default 1)")
    p.add_argument("--out", default="results/mutation", help="results folder")
    p.add_argument("--report-only", action="store_true", help="write the report, run nothing")
    p.add_argument("--resume", action="store_true",
                   help="run only the mutants not yet killed, and those of functions whose tests "
                   "changed since the last run (mutants/ kept)")  # fmt: skip
    p.add_argument(
        "--command",
        default=None,
        help="with --report-only: the command line(s) of the runs it reports",
    )
    p.add_argument("--wall-time", type=float, default=None,
                   help="with --report-only: the wall time (s) of the run it reports")  # fmt: skip
    p.add_argument("--verdicts-for", default=None, metavar="SUMMARY",
                   help="the summary.md of the run whose mutant names the verdict files use: "
                   "verdicts are carried to this run's survivors by function and diff")  # fmt: skip
    p.add_argument("--rescore", action="store_true",
                   help="write rescore.md from the results folder's mutants.csv and today's "
                   "verdicts, run nothing")  # fmt: skip
    args = p.parse_args()
    if args.rescore:
        print(json.dumps(rescore(ROOT / args.out), indent=2))
        return
    names = unfinished() if args.resume else None
    wall = 0.0 if args.report_only else run(args.max_children, names)
    if args.report_only and args.wall_time is not None:
        wall = args.wall_time
    command = "python benchmarks/mutation.py" + (" --resume" if args.resume else "")
    if args.report_only and args.command:
        command = args.command
    carried = None if args.verdicts_for is None else ROOT / args.verdicts_for
    print(json.dumps(report(ROOT / args.out, wall, command, carried), indent=2))


if __name__ == "__main__":
    main()
