"""``lfd-bench``: run a benchmark grid, report it, list what exists, reproduce a paper experiment.

Usage::

    lfd-bench run NAME|CONFIG.yaml [--workers N] [--backend local|ray] [--address ADDR]
                  [--store PATH] [--tensorboard DIR] [--quiet] [--no-report]
                  [--stale-after SECONDS]
    lfd-bench report EXPERIMENT [--store PATH] [--out DIR] [--reps 2000] [--no-plots]
    lfd-bench site RESULTS_DIR --out DIR [--no-videos] [--video-seconds 15]
                   [--reproductions DIR] [--quiet]
    lfd-bench list
    lfd-bench docs --out DIR [--source DIR] [--nitpicky] [--quiet]
    lfd-bench reproduce NAME [ARGS ...]     # e.g. lfd-bench reproduce situp-table4 --runs 10

``run`` takes a shipped config's name (``lfd-bench list`` shows them; they are package data,
``baselines.bench.configs``) or the path of a YAML file, validates the whole config first (one
message naming each bad key and the allowed values), skips the cells already finished in the
store, retries failed ones, and then writes and prints the report (exit status 1 if a cell
failed). A grid none of whose cells is done after the run (all failed, or failed and skipped)
has nothing to rank: ``run`` prints each distinct error (its traceback's last line) with the
cells it failed, writes no report, and exits 1. Several ``run``
processes on one store split the grid between them and each reports the whole grid
(``baselines.bench.runner``); a ``--store`` file that is not a results store is reported in one
line (exit status 2) and left as it is. ``site`` turns a report
folder into a static web site (sortable tables, env cards, plots, rollout videos;
``baselines.bench.site``). ``reproduce`` calls a paper
experiment's own ``main`` with ``ARGS``, which writes its ``results/`` folder as
``python -m baselines.experiments.<module>`` does. ``docs`` builds the documentation site
(Sphinx, warnings as errors; one page per task generated from the env classes and the registry,
``baselines.bench.docs``) from a checkout's ``docs/``.
"""

from __future__ import annotations

import argparse
import importlib
import inspect
import os
import sys
import textwrap
from collections.abc import Sequence
from typing import TYPE_CHECKING

from baselines.bench import DEFAULT_STORE, STALE_AFTER_S

if TYPE_CHECKING:
    from baselines.bench.config import BenchConfig
    from baselines.bench.store import Store

__all__ = ["EXPERIMENTS", "main"]

#: ``lfd-bench reproduce`` names: module of ``baselines.experiments``, leading arguments, what.
EXPERIMENTS: dict[str, tuple[str, tuple[str, ...], str]] = {
    "situp-table4": ("situp_table4", (), "sit-up learning speed, Table IV (results/situp_table4)"),
    "walk-learning": ("walk_learning", (), "walk learning speed, Sec. IV-A2"),
    "situp-subgoals": ("situp_subgoals", (), "sit-up sub-goal separation, Fig. 8"),
    "walk-subgoals": ("walk_subgoals", (), "walk sub-goal separation, Fig. 12"),
    "apple-table1": ("apple", ("table1",), "apple reach, Table 1 (PI² costs)"),
    "apple-table2": ("apple", ("table2",), "apple reach, Table 2 (stages)"),
    "apple-figures": ("apple", ("figures",), "apple reach, Figs. 3-4"),
    "apple-success": ("apple", ("success",), "apple reach, grasp success"),
    "apple": ("apple", ("all",), "every apple experiment"),
}


def _store(path: str):
    from baselines.bench.store import Store

    return Store(path)


def _cmd_run(args: argparse.Namespace) -> int:
    from baselines.bench.config import ConfigError, load_config
    from baselines.bench.configs import resolve
    from baselines.bench.runner import run

    try:
        config = load_config(resolve(args.config))  # every bad input is refused here
    except (ConfigError, FileNotFoundError) as err:
        print(f"lfd-bench: {err}", file=sys.stderr)
        return 2
    except OSError as err:  # missing, a directory, unreadable
        print(f"lfd-bench: {args.config}: {err.strerror or err}", file=sys.stderr)
        return 2
    with _store(args.store) as store:
        summary = run(
            config,
            store,
            workers=args.workers,
            backend=args.backend,
            address=args.address,
            tensorboard=args.tensorboard,
            quiet=args.quiet,
            stale_after=args.stale_after,
            resume_committed=args.resume_committed,
        )
        shared = "".join(
            f", {summary[k]} {what}"
            for k, what in (
                ("others", "by other drivers"),
                ("taken_over", "taken over"),
                ("imported", "of those in the store imported from the committed raw cells"),
            )
            if summary[k]
        )
        print(
            f"{config.experiment}: {summary['total']} cells, {summary['already_done']} already "
            f"in the store, {summary['done']} done, {summary['failed']} failed, "
            f"{summary['skipped']} skipped{shared} ({summary['wall_time_s']:.1f} s)"
        )
        if summary["failed"] and not _any_done(store, config):
            print(_failures(store, config), file=sys.stderr)
            return 1
        if not args.no_report:
            from baselines.bench.report import report

            _, text = report(
                store, config.experiment, config.output_dir, command=_command(), run=summary
            )
            print(text)
            print(f"written to {config.output_dir}/")
    return 1 if summary["failed"] else 0


def _any_done(store: Store, config: BenchConfig) -> bool:
    """Whether some cell of ``config``'s grid is done in ``store``."""
    from baselines.bench.config import expand

    statuses = store.attempts(config.experiment)
    return any(statuses.get(c.key, ("", 0))[0] == "done" for c in expand(config))


#: Cells named per distinct error in the failure summary.
_NAMED_CELLS = 3


def _failures(store: Store, config: BenchConfig) -> str:
    """The summary of a grid none of whose cells is done: each distinct error (its
    traceback's last line) once, with how many cells failed with it and which."""
    from baselines.bench.config import expand
    from baselines.bench.report import failure_line

    labels = {c.key: c.label for c in expand(config)}
    rows = store.frame(config.experiment, "key, status, traceback")
    rows = rows[(rows.status == "failed") & rows.key.isin(labels)]
    by_error: dict[str, list[str]] = {}
    for r in rows.itertuples():
        by_error.setdefault(failure_line(r.traceback), []).append(labels[r.key])
    lines = [
        f"lfd-bench: {config.experiment}: no cell of the grid is done; {len(rows)} failed, "
        f"with {len(by_error)} distinct error{'s' if len(by_error) != 1 else ''}:"
    ]
    for error, cells in by_error.items():
        named = ", ".join(cells[:_NAMED_CELLS]) + (", ..." if len(cells) > _NAMED_CELLS else "")
        lines.append(f"  {error}  [{len(cells)} cell{'s' if len(cells) != 1 else ''}: {named}]")
    lines.append(
        "no report written (nothing to rank); the store keeps each failed cell's traceback, "
        "and a rerun retries them"
    )
    return "\n".join(lines)


def _command() -> str:
    return " ".join(["lfd-bench", *sys.argv[1:]])


def _cmd_report(args: argparse.Namespace) -> int:
    from baselines.bench.report import report

    with _store(args.store) as store:
        try:
            _, text = report(
                store, args.experiment, args.out, reps=args.reps, plots=not args.no_plots,
                command=_command(),
            )  # fmt: skip
        except ValueError as err:
            print(f"lfd-bench: {err}", file=sys.stderr)
            return 2
    print(text)
    return 0


def _cmd_site(args: argparse.Namespace) -> int:
    os.environ.setdefault("MUJOCO_GL", "egl")  # headless videos; read when mujoco is imported
    from baselines.bench.site import build_site

    try:
        meta = build_site(
            args.results_dir, args.out, videos=not args.no_videos,
            max_video_seconds=args.video_seconds, reproductions=args.reproductions,
            quiet=args.quiet, command=_command(),
        )  # fmt: skip
    except ValueError as err:
        print(f"lfd-bench: {err}", file=sys.stderr)
        return 2
    n_videos = sum(1 for v in meta["videos"].values() for e in v if e.get("file"))
    print(
        f"site of {args.results_dir}: {len(meta['tasks'])} tasks, {n_videos} videos, "
        f"{meta['size_bytes'] / 1e6:.2f} MB in {args.out}/ ({meta['wall_time_s']:.0f} s); "
        f"open {os.path.join(args.out, 'index.html')}"
    )
    return 0


def _description(path: os.PathLike[str]) -> str:
    """A config file's ``description`` (read, not validated: listing stays cheap)."""
    import yaml

    with open(path) as f:
        raw = yaml.safe_load(f)
    return str(raw.get("description", "")) if isinstance(raw, dict) else ""


def _cmd_list(args: argparse.Namespace) -> int:
    import lfd_gym
    import reward_shaping
    from baselines.bench.config import LEARNERS, MODES
    from baselines.bench.configs import shipped

    print("env ids (lfd_gym.ENV_IDS; v1: lfd_gym.V1_IDS):")
    for i in lfd_gym.REGISTERED_IDS:
        print(f"  {i}")
    print(f"shapings (reward_shaping.SHAPINGS), modes {', '.join(MODES)}:")
    for name in reward_shaping.SHAPINGS:
        print(f"  {name}")
    print("learners:")
    for name, what in LEARNERS.items():
        print(f"  {name:10s} {what}")
    print("paper experiments (lfd-bench reproduce NAME):")
    for name, (_, _, what) in EXPERIMENTS.items():
        print(f"  {name:15s} {what}")
    print("configs (lfd-bench run NAME):")
    for name, path in shipped().items():
        print(f"  {name:24s} {textwrap.shorten(_description(path), 72)}")
    if os.path.exists(args.store):
        print(f"experiments in {args.store}:")
        with _store(args.store) as store:
            for _, r in store.experiments().iterrows():
                print(f"  {r.experiment}: {r.done} done, {r.failed} failed, {r.skipped} skipped")
    return 0


def _cmd_docs(args: argparse.Namespace) -> int:
    os.environ.setdefault("MUJOCO_GL", "egl")  # the task frames render headless
    from baselines.bench.docs import DocsError, build_docs

    try:
        meta = build_docs(args.out, source=args.source, nitpicky=args.nitpicky, quiet=args.quiet)
    except (DocsError, ImportError) as err:  # ImportError: no Sphinx, it names the extra
        print(f"lfd-bench: {err}", file=sys.stderr)
        return 1
    print(
        f"docs: {meta['pages']} pages in {args.out}/ ({meta['wall_time_s']:.0f} s), no warnings; "
        f"open {meta['index']}"
    )
    return 0


def _cmd_reproduce(args: argparse.Namespace) -> int:
    module_name, lead, _ = EXPERIMENTS[args.name]
    module = importlib.import_module(f"baselines.experiments.{module_name}")
    argv = [*lead, *args.args]
    if "argv" in inspect.signature(module.main).parameters:
        module.main(argv)
    else:  # these mains read sys.argv themselves
        saved = sys.argv
        sys.argv = [f"baselines.experiments.{module_name}", *argv]
        try:
            module.main()
        finally:
            sys.argv = saved
    return 0


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="lfd-bench", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("run", help="run a config's grid (resumable)")
    p.add_argument("config", help="a shipped config's name (lfd-bench list), or a YAML file")
    p.add_argument("--workers", type=int, default=None, help="processes (default: one a core)")
    p.add_argument("--backend", choices=("local", "ray"), default="local")
    p.add_argument("--address", default=None, help="Ray cluster address (--backend ray)")
    p.add_argument("--store", default=DEFAULT_STORE, help=f"results store ({DEFAULT_STORE})")
    p.add_argument("--tensorboard", default=None, metavar="DIR", help="SB3 TensorBoard logs")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--no-report", action="store_true", help="do not write/print the report")
    p.add_argument(
        "--resume-committed",
        action="store_true",
        help="first import the committed raw cells of the config's results folder "
        "(cells.jsonl.gz) that the store lacks, and run only the rest",
    )
    p.add_argument(
        "--stale-after",
        type=float,
        default=STALE_AFTER_S,
        metavar="SECONDS",
        help="take over another driver's cells when it has not beaten for this long "
        f"(default {STALE_AFTER_S:g})",
    )
    p.set_defaults(func=_cmd_run)
    p = sub.add_parser("report", help="write and print an experiment's report")
    p.add_argument("experiment")
    p.add_argument("--store", default=DEFAULT_STORE)
    p.add_argument("--out", default=None, help="default: the config's output")
    p.add_argument("--reps", type=int, default=2000, help="bootstrap resamples")
    p.add_argument("--no-plots", action="store_true")
    p.set_defaults(func=_cmd_report)
    p = sub.add_parser("site", help="a report folder as a static web site")
    p.add_argument("results_dir", help="a report folder, e.g. results/quick")
    p.add_argument("--out", required=True, help="where the site goes, e.g. results/site")
    p.add_argument("--no-videos", action="store_true", help="no rollout videos (fast)")
    p.add_argument("--video-seconds", type=float, default=15.0, help="longest video playback (s)")
    p.add_argument(
        "--reproductions",
        default=None,
        metavar="DIR",
        help="results root of the reproductions the env cards embed (default: RESULTS_DIR/..)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_site)
    p = sub.add_parser("list", help="ids, shapings, learners, experiments, configs")
    p.add_argument("--store", default=DEFAULT_STORE)
    p.set_defaults(func=_cmd_list)
    p = sub.add_parser("docs", help="build the documentation site (Sphinx) into a folder")
    p.add_argument("--out", required=True, help="where the site goes, e.g. build/docs")
    p.add_argument(
        "--source", default=None, help="the docs' sources (default: the checkout's docs/)"
    )
    p.add_argument("--nitpicky", action="store_true", help="warn on every missing reference (-n)")
    p.add_argument("--quiet", action="store_true", help="no progress, only warnings")
    p.set_defaults(func=_cmd_docs)
    p = sub.add_parser("reproduce", help="run a paper experiment of baselines.experiments")
    p.add_argument("name", choices=tuple(EXPERIMENTS))
    p.add_argument("args", nargs=argparse.REMAINDER, help="passed to the experiment")
    p.set_defaults(func=_cmd_reproduce)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``lfd-bench`` console script; returns the exit status."""
    args = _parser().parse_args(argv)
    if getattr(args, "workers", None) is not None and args.workers < 1:
        print(f"lfd-bench: --workers must be a positive int, got {args.workers}", file=sys.stderr)
        return 2
    if not getattr(args, "stale_after", 1.0) > 0:
        print(f"lfd-bench: --stale-after must be positive, got {args.stale_after}", file=sys.stderr)
        return 2
    try:
        return int(args.func(args) or 0)
    except ValueError as err:
        from baselines.bench.store import StoreError

        if not isinstance(err, StoreError):
            raise
        print(
            f"lfd-bench: {err.path} is not an lfd-bench results store: {err.reason}. "
            "Move it aside, or pass --store elsewhere.",
            file=sys.stderr,
        )
        return 2


if __name__ == "__main__":
    sys.exit(main())
