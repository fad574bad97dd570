"""``lfd-bench site``: a report folder as a static web site (no server, no CDN).

``build_site("results/quick", "results/site")`` reads what ``lfd-bench report`` wrote
(``leaderboard.csv``, ``curves.csv``, ``skipped.csv``, the PNGs, ``meta.json``) and writes::

    index.html site.css site.js   one page: a sortable table a task, env card, videos, plots
    figures/*.png                 the report's rliable plots and learning curves
    videos/<task>_<kind>.mp4      kind teacher, random, best (H.264, yuv420p)
    data/                         leaderboard.csv, leaderboard.md, curves.csv, skipped.csv
    meta.json                     command, seeds, version, git revision, wall time, sizes

Plain HTML from :class:`string.Template` and a little vanilla JavaScript (``site.js``: click a
column header to sort its table), so the folder opens from ``file://`` and serves from any static
host. Per task:

* the table: learner x shaping, every column of the leaderboard (the Q-learning-only episode
  columns where the task has them), the 95 % CIs beside their point estimates; the best row
  (highest IQM, then success rate, AUC, return; the ``random`` floor excluded) is starred;
* the env card: generated facts (``site_cards.env_facts``: spaces, timing, sensors, reward terms,
  the manual's Rewards and Episode End sections) and the hand-written ones
  (``site_cards.CARDS``: the task in words, the supported condition, the paper and its table),
  with our reproduction of that table embedded (its ``results/`` Markdown, rendered by
  markdown-it-py) and linked;
* three videos from the first evaluation seed: the teacher's demonstration (``supported=True``,
  ``teaching_action()``; none where the task has no teacher), a seeded random policy, and the best
  row's policy. Cells are deterministic from their seed (``baselines.bench.cells``), so the best
  cell is re-run here with ``keep_policy`` (the seed of that row with the best final success,
  then return): no runner change, no policy files in the store, and the page says whether the
  re-run reproduced the stored final success rate and return.
"""

from __future__ import annotations

import dataclasses
import html
import json
import math
import os
import re
import shutil
import string
import time
from collections.abc import Callable
from importlib import resources
from typing import Any

import numpy as np
import pandas as pd

from baselines.bench.report import _condition
from baselines.bench.site_cards import CARDS, PAPERS, env_facts
from baselines.results import atomic_write_text, version_differences, write_meta

__all__ = ["best_row", "best_seed", "build_site", "render_table", "rerun_best"]

_ASSETS = ("site.css", "site.js")
_OWNED_DIRS = ("figures", "videos", "data")
#: (CSV column, header, kind, format) of the table; kinds "text", "number", "ci" (with
#: ``<column>_low`` / ``<column>_high``), "first" (steps to first success with k/n)
_COLUMNS: tuple[tuple[str, str, str, str], ...] = (
    ("learner", "learner", "text", ""),
    ("shaping", "demonstrations used as", "text", ""),
    ("seeds", "seeds", "number", "d"),
    ("success_rate", "success", "number", ".2f"),
    ("iqm", "IQM [95% CI]", "ci", ".2f"),
    ("return", "return", "number", ".2f"),
    ("steps_to_first_success", "steps to first success (k/n)", "first", ".0f"),
    ("auc", "AUC", "number", ".2f"),
    ("train_episodes", "train episodes", "number", ".1f"),
    ("converged", "converged runs", "number", "d"),
    ("wall_time_s", "wall s", "number", ".1f"),
    ("cpu_time_s", "CPU s", "number", ".1f"),
    ("poi", "P(improve) over none [95% CI]", "ci", ".2f"),
    ("p_mwu", "p (MWU)", "number", ".3f"),
    ("poi_episodes", "P(fewer episodes than none) [95% CI]", "ci", ".2f"),
    ("p_episodes", "p episodes (MWU)", "number", ".3f"),
    ("poi_auc", "P(faster: AUC) [95% CI]", "ci", ".2f"),
    ("p_auc", "p AUC (MWU)", "number", ".3f"),
)
#: columns shown only where some row of the task has a value (tabular Q-learning's; the AUC
#: comparison, which tables written before it lack)
_OPTIONAL = ("converged", "poi_episodes", "p_episodes", "poi_auc", "p_auc")
_TITLES = {
    "success_rate": "mean over seeds of the final evaluation's success rate",
    "iqm": "interquartile mean of the final normalised score over seeds (lfd-gym ids: task "
    "progress between a random policy and the demonstrator; older rows: the success rate), "
    "95% stratified bootstrap CI (rliable)",
    "return": "mean final evaluation return (unshaped task)",
    "steps_to_first_success": "median training steps to the first successful episode over "
    "the k of n seeds that had one",
    "auc": "normalised area under the score's learning curve",
    "poi": "rliable's probability of improvement of the shaping over none, same learner "
    "(replay: over sac's none; bc: over sac's none, or ppo's where SAC does not apply)",
    "p_mwu": "two-sided Mann-Whitney U p-value against none",
    "converged": "tabular Q's runs that converged (n_consecutive successes) within the budget",
    "poi_episodes": "P(a run takes fewer training episodes than with none): the paper's "
    "learning speed; a run that did not converge counts as slower than every run that did",
    "poi_auc": "probability of improvement of the AUC over none, same learner and budget: the "
    "learning speed",
}


def _missing(v: Any) -> bool:
    return v is None or (isinstance(v, float) and math.isnan(v))


def _num(v: Any, fmt: str) -> str:
    if _missing(v):
        return "—"
    return format(int(v), "d") if fmt == "d" else format(float(v), fmt)


def _sort_key(v: Any) -> str:
    return "" if _missing(v) else repr(float(v))


def best_row(table: pd.DataFrame, task: str) -> pd.Series | None:
    """The best learned row of ``task``: highest IQM, then success rate, AUC, return.

    The ``random`` learner (the floor) is excluded; ties go to the first (learner, shaping) in
    alphabetical order. None if the task has no such row.
    """
    t = table[(table.task == task) & (table.learner != "random")]
    if t.empty:
        return None
    keys = ["iqm", "success_rate", "auc", "return"]
    ordered = t.assign(**{k: t[k].fillna(-np.inf) for k in keys}).sort_values(
        [*keys, "learner", "shaping"], ascending=[False] * 4 + [True, True], kind="stable"
    )
    return table.loc[ordered.index[0]]


def best_seed(curves: pd.DataFrame, task: str, learner: str, shaping: str) -> int:
    """The seed of a row whose final evaluation is best: success rate, then return, then the
    lowest seed.

    Raises
    ------
    ValueError
        If ``curves`` has no curve of that row.
    """
    c = curves[(curves.task == task) & (curves.learner == learner) & (curves.shaping == shaping)]
    if c.empty:
        raise ValueError(f"curves: no learning curve of {task} / {learner} / {shaping}")
    final = c.sort_values("step").groupby("seed").tail(1)
    final = final.sort_values(["success_rate", "return", "seed"], ascending=[False, False, True])
    return int(final.seed.iloc[0])


def _code(text: str) -> str:
    """Escape ``text`` and turn ````x```` and ```x``` into ``<code>``."""
    out = html.escape(text)
    for tick in ("``", "`"):
        parts = out.split(tick)
        if len(parts) % 2 == 1:
            out = "".join(f"<code>{p}</code>" if i % 2 else p for i, p in enumerate(parts))
    return out


def _prose(text: str) -> str:
    """A docstring section as HTML: paragraphs, ``* `` bullet lists, inline code."""
    blocks = []
    for para in (p for p in text.split("\n\n") if p.strip()):
        lines = para.splitlines()
        if all(ln.startswith(("* ", "  ")) for ln in lines) and lines[0].startswith("* "):
            items, cur = [], []
            for ln in lines:
                if ln.startswith("* ") and cur:
                    items.append(" ".join(cur))
                    cur = []
                cur.append(ln.removeprefix("* ").strip())
            items.append(" ".join(cur))
            blocks.append("<ul>" + "".join(f"<li>{_code(i)}</li>" for i in items) + "</ul>")
        else:
            blocks.append(f"<p>{_code(' '.join(ln.strip() for ln in lines))}</p>")
    return "\n".join(blocks)


def render_table(rows: pd.DataFrame, best_index: Any = None, table_id: str = "") -> str:
    """One task's rows as a sortable HTML table (``site.js`` sorts on ``data-sort``).

    Each cell carries its value in ``data-sort`` (a float's ``repr``, "" when missing); CIs are
    shown as ``point [low, high]`` and sort by the point.
    """
    columns = [
        c for c in _COLUMNS if c[0] in rows and (c[0] not in _OPTIONAL or rows[c[0]].notna().any())
    ]
    head = []
    for col, label, kind, _ in columns:
        typ = "text" if kind == "text" else "number"
        title = f' title="{html.escape(_TITLES[col])}"' if col in _TITLES else ""
        head.append(
            f'<th scope="col" data-type="{typ}" data-column="{col}"{title}>'
            f'<button type="button">{html.escape(label)}</button></th>'
        )
    body = []
    for index, r in rows.iterrows():
        cells = []
        for col, _, kind, fmt in columns:
            v = r[col]
            if kind == "text":
                text = html.escape(str(v))
                if col == "learner" and index == best_index:
                    text += ' <span class="star" title="best row: filmed below">★</span>'
                cells.append(f'<td data-sort="{html.escape(str(v))}">{text}</td>')
                continue
            text = _num(v, fmt)
            if kind == "ci" and not _missing(v):
                text += f" [{_num(r[col + '_low'], fmt)}, {_num(r[col + '_high'], fmt)}]"
            elif kind == "first":
                text += f" ({int(r.first_success)}/{int(r.seeds)})"
            cells.append(f'<td class="num" data-sort="{_sort_key(v)}">{text}</td>')
        cls = ' class="best"' if index == best_index else ""
        body.append(f"<tr{cls}>{''.join(cells)}</tr>")
    ident = f' id="{table_id}"' if table_id else ""
    return (
        f'<table class="sortable"{ident}><thead><tr>{"".join(head)}</tr></thead>'
        f"<tbody>{''.join(body)}</tbody></table>"
    )


def _slug(task: str) -> str:
    return task.split("/")[-1]


def _load(results_dir: str) -> tuple[pd.DataFrame, pd.DataFrame, pd.DataFrame, dict]:
    need = ("leaderboard.csv", "curves.csv", "meta.json")
    missing = [f for f in need if not os.path.isfile(os.path.join(results_dir, f))]
    if missing:
        raise ValueError(
            f"results_dir must be a folder written by `lfd-bench report` (with "
            f"{', '.join(need)}); {results_dir!r} lacks {', '.join(missing)}"
        )
    table = pd.read_csv(os.path.join(results_dir, "leaderboard.csv"))
    curves = pd.read_csv(os.path.join(results_dir, "curves.csv"))
    path = os.path.join(results_dir, "skipped.csv")
    skipped = pd.read_csv(path) if os.path.isfile(path) else pd.DataFrame()
    with open(os.path.join(results_dir, "meta.json")) as f:
        meta = json.load(f)
    return table, curves, skipped, meta


def _tasks(table: pd.DataFrame, skipped: pd.DataFrame) -> list[str]:
    import lfd_gym

    seen = list(dict.fromkeys([*table.get("task", []), *skipped.get("task", [])]))
    order = {t: i for i, t in enumerate(lfd_gym.REGISTERED_IDS)}
    return sorted(seen, key=lambda t: (order.get(t, len(order)), t))


def rerun_best(config: dict, task: str, learner: str, condition: str, seed: int) -> dict:
    """Re-run the cell ``(task, learner, condition, seed)`` of ``config``, keeping its policy;
    ``learner`` is the row's label (``pi2 [init demo]``: the learner and its start)."""
    from baselines.bench.cells import run_cell
    from baselines.bench.config import expand, load_config
    from baselines.bench.report import learner_label
    from baselines.references import build_reference

    cells = [
        c
        for c in expand(load_config(config))
        if c.task == task
        and learner_label(c.learner, {"learner_kwargs": c.learner_kwargs}) == learner
        and c.seed == seed
        and _condition(c.shaping, c.mode, c.learner) == condition
    ]
    if len(cells) != 1:
        raise ValueError(
            f"the report's config has {len(cells)} cells {task} {learner} "
            f"{condition} seed {seed}, expected one"
        )
    cell = cells[0]
    ref = None if cell.shaping == "none" else build_reference(task, cell.n_demos, cell.demo_seed)
    row = run_cell({"cell": cell, "reference": ref, "keep_policy": True})
    if row["status"] != "done":
        raise RuntimeError(f"re-running {cell.label} failed:\n{row['traceback']}")
    row["cell"] = cell
    return row


def _task_kwargs(config: dict, task: str) -> dict:
    for spec in config.get("tasks", []) if isinstance(config.get("tasks"), list) else []:
        if spec.get("id") == task:
            return dict(spec.get("kwargs") or {})
    return {}


def _video_html(entry: dict) -> str:
    cap = html.escape(entry["title"])
    if entry.get("file") is None:
        return (
            f'<figure class="video missing"><div class="novideo">{html.escape(entry["why"])}'
            f"</div><figcaption><b>{cap}</b></figcaption></figure>"
        )
    facts = (
        f"{'success' if entry['success'] else 'no success'}, "
        f"return {entry['episode_return']:.2f}, "
        f"{entry['sim_seconds']:.1f} s simulated, shown at {entry['speed']:.2g}x"
    )
    note = f"<br>{html.escape(entry['note'])}" if entry.get("note") else ""
    return (
        f'<figure class="video"><video src="{entry["file"]}" width="{entry["width"]}" '
        f'height="{entry["height"]}" controls muted loop playsinline preload="metadata">'
        f"</video><figcaption><b>{cap}</b><br>{html.escape(facts)}{note}</figcaption></figure>"
    )


def _film(
    task: str,
    kind: str,
    out: str,
    *,
    seed: int,
    config: dict,
    best: pd.Series | None,
    curves: pd.DataFrame,
    opts: dict,
) -> dict:
    """One video entry of ``task`` (``kind`` teacher, random or best); writes the MP4."""
    from baselines.bench.videos import record_episode

    kwargs = _task_kwargs(config, task)
    name = f"videos/{_slug(task)}_{kind}.mp4"
    entry: dict[str, Any] = {"kind": kind, "file": None, "seed": seed}
    factory: Callable[[Any], Any]
    if kind == "teacher":
        entry["title"] = "teacher's demonstration (supported=True)"
        if not opts["facts"].get("teacher"):
            entry["why"] = "no teacher in the physics for this task"
            return entry
        kwargs = {**kwargs, "supported": True}

        def factory(env: Any) -> Any:
            return lambda obs, info: env.unwrapped.teaching_action()
    elif kind == "random":
        entry["title"] = "random policy (uniform actions)"

        def factory(env: Any) -> Any:
            env.action_space.seed(seed)
            return lambda obs, info: env.action_space.sample()
    else:
        entry["title"] = "best learned policy"
        if best is None:
            entry["why"] = "no learned row for this task"
            return entry
        cell_seed = best_seed(curves, task, best.learner, best.shaping)
        entry["title"] = f"best learned policy: {best.learner} / {best.shaping}, seed {cell_seed}"
        row = rerun_best(config, task, best.learner, best.shaping, cell_seed)
        final = curves[
            (curves.task == task)
            & (curves.learner == best.learner)
            & (curves.shaping == best.shaping)
            & (curves.seed == cell_seed)
        ]
        stored = final.sort_values("step").iloc[-1]
        got = row["metrics"]
        entry["cell"] = row["cell"].label
        entry["stored_final"] = [float(stored.success_rate), float(stored["return"])]
        entry["rerun_final"] = [float(got["success_rate"]), float(got["return"])]
        entry["reproduced"] = bool(
            np.isclose(stored.success_rate, got["success_rate"])
            and np.isclose(stored["return"], got["return"], rtol=1e-6, atol=1e-6)
        )
        rerun = f"final success {got['success_rate']:.2f}, return {got['return']:.2f}"
        as_stored = f"stored: {stored.success_rate:.2f}, {float(stored['return']):.2f}"
        entry["note"] = (
            f"re-run of the cell: {rerun} ({'as stored' if entry['reproduced'] else as_stored})"
        )
        policy = row["policy"]

        def factory(env: Any) -> Any:
            # an open-loop policy (PI², REPS) counts its steps from this episode's reset
            return policy.fresh() if hasattr(policy, "fresh") else policy

    video = record_episode(
        task,
        factory,
        os.path.join(out, name),
        seed=seed,
        env_kwargs=kwargs,
        width=opts["width"],
        height=opts["height"],
        max_seconds=opts["max_seconds"],
        min_seconds=min(4.0, opts["max_seconds"]),
        policy_needs_env=True,
    )
    facts = {k: v for k, v in dataclasses.asdict(video).items() if k != "path"}
    entry.update(facts, file=name, width=opts["width"], height=opts["height"])
    entry["seconds"] = video.seconds
    return entry


_SEPARATOR = re.compile(r"^\s*\|?\s*:?-{3,}:?\s*(\|\s*:?-{3,}:?\s*)*\|?\s*$")


def _escape_cell_pipes(text: str) -> str:
    """Escape the pipes inside table cells (``|p(N)-g|``, a norm) so that they do not split
    the cell: in a table row, a pipe is a delimiter only at either end of the line or with
    white space on both sides."""
    lines = []
    for line in text.splitlines():
        end = line.rstrip()
        if end.startswith("|") and not _SEPARATOR.match(end):
            tail = "|" if len(end) > 1 and end.endswith("|") else ""
            inner = re.sub(r"(?<!\s)\||\|(?!\s)", r"\\|", end[1 : len(end) - len(tail)])
            line = f"|{inner}{tail}"
        lines.append(line)
    return "\n".join(lines)


def _markdown(path: str) -> str:
    try:
        from markdown_it import MarkdownIt
    except ImportError:
        raise ImportError("the site needs markdown-it-py: pip install 'lfd-gym[site]'") from None
    with open(path) as f:
        text = f.read()
    return (
        MarkdownIt("commonmark", {"html": False}).enable("table").render(_escape_cell_pipes(text))
    )


def _card_html(task: str, facts: dict, out: str, repro_root: str) -> str:
    card = CARDS.get(task)
    rows = []

    def row(label: str, value: str) -> None:
        rows.append(f"<tr><th scope='row'>{html.escape(label)}</th><td>{value}</td></tr>")

    if "error" in facts:
        row("env", f"could not be made: {html.escape(facts['error'])}")
    else:
        steps = facts["max_episode_steps"]
        row("id / class", f"<code>{html.escape(task)}</code> (<code>{facts['class']}</code>)")
        row("observation space", f"<code>{html.escape(facts['observation_space'])}</code>")
        row("action space", f"<code>{html.escape(facts['action_space'])}</code>")
        if steps:
            row(
                "episode",
                f"at most {steps} steps of {facts['control_dt']:g} s "
                f"({steps * facts['control_dt']:g} s)",
            )
        if facts["sensor_names"]:
            names = ", ".join(f"<code>{html.escape(n)}</code>" for n in facts["sensor_names"])
            what = f"{len(facts['sensor_names'])} channels every {facts['sensor_dt']:g} s"
            if len(facts["sensor_names"]) > 16:  # the box lift's 86: folded
                row("sensor trace", f"<details><summary>{what}</summary>{names}</details>")
            else:
                row("sensor trace", f"{what}: {names}")
        terms = ", ".join(f"<code>{t}</code>" for t in facts["reward_terms"]) or "—"
        row("reward terms (info)", terms)
        if facts["rewards"]:
            row("rewards", _prose(facts["rewards"]))
        if facts["episode_end"]:
            row("success test and episode end", _prose(facts["episode_end"]))
    if card is not None:
        row("supported condition", _prose(card.supported))
        title, short = PAPERS[card.paper]
        row("paper", f"<i>{html.escape(title)}</i> ({html.escape(short)})")
        row("the paper reports", _prose(card.paper_results))
        repros = []
        for rep in card.reproductions:
            src = os.path.join(repro_root, rep.path)
            link = os.path.relpath(src, out)
            if os.path.isfile(src):
                body = _markdown(src)
                repros.append(
                    f'<details class="repro"><summary>{html.escape(rep.what)}: '
                    f'<a href="{html.escape(link)}">results/{html.escape(rep.path)}</a>'
                    f"</summary><div class='md'>{body}</div></details>"
                )
            else:
                repros.append(
                    f"<p>{html.escape(rep.what)}: results/{html.escape(rep.path)} "
                    "(not found when the site was built)</p>"
                )
        row("our reproduction", "".join(repros) or "—")
    else:
        row("card", "no hand-written card for this id (baselines/bench/site_cards.py)")
    summary = _prose(card.summary) if card else _prose(facts.get("description", ""))
    return (
        f'<div class="card"><h3>Env card</h3>{summary}'
        f'<table class="facts">{"".join(rows)}</table></div>'
    )


def _figure(src: str, alt: str) -> str:
    return (
        f'<figure class="plot"><a href="{src}"><img src="{src}" alt="{html.escape(alt)}">'
        f"</a><figcaption>{html.escape(alt)}</figcaption></figure>"
    )


_FIGURES = (
    ("intervals", "IQM of the final normalised score with 95% CIs (rliable)"),
    ("profiles", "performance profiles with 95% bootstrap bands (rliable)"),
    ("curves", "learning curves: evaluation score, 95% CI of the mean"),
)


def build_site(
    results_dir: str,
    out: str,
    *,
    videos: bool = True,
    max_video_seconds: float = 15.0,
    width: int = 320,
    height: int = 240,
    reproductions: str | None = None,
    quiet: bool = False,
    command: str | None = None,
) -> dict[str, Any]:
    """Write the static site of the report folder ``results_dir`` into ``out``.

    Parameters
    ----------
    results_dir : str
        A folder written by ``lfd-bench report`` (``results/quick``, ``results/leaderboard``).
    out : str
        Where the site goes (made; its ``figures/``, ``videos/`` and ``data/`` are rewritten).
    videos : bool
        Film the teacher, random and best policies of each task (the slow part: the best cell
        is re-trained).
    max_video_seconds : float
        Longest playback of a video (s); the episode is sped up to fit.
    width, height : int
        Video frame size (multiples of 16).
    reproductions : str, optional
        The results root holding the reproductions the env cards embed (default: the folder
        above ``results_dir``, i.e. ``results/``).
    quiet : bool
        No progress bar.
    command : str, optional
        The command line recorded in ``meta.json``.

    Returns
    -------
    dict
        The site's ``meta.json``.

    Raises
    ------
    ValueError
        If ``results_dir`` is not a report folder or ``max_video_seconds`` is not positive.
    """
    t0 = time.perf_counter()
    if not max_video_seconds > 0:
        raise ValueError(f"max_video_seconds must be positive, got {max_video_seconds!r}")
    table, curves, skipped, meta = _load(results_dir)
    config = meta.get("config") or {}
    repro_root = reproductions or os.path.dirname(os.path.abspath(results_dir))
    os.makedirs(out, exist_ok=True)
    for sub in _OWNED_DIRS:
        shutil.rmtree(os.path.join(out, sub), ignore_errors=True)
        if sub != "videos" or videos:
            os.makedirs(os.path.join(out, sub))
    assets = resources.files("baselines.bench") / "site_assets"
    for name in _ASSETS:
        atomic_write_text(os.path.join(out, name), (assets / name).read_text())
    for name in ("leaderboard.csv", "leaderboard.md", "curves.csv", "skipped.csv"):
        if os.path.isfile(os.path.join(results_dir, name)):
            shutil.copyfile(os.path.join(results_dir, name), os.path.join(out, "data", name))
    eval_seed = int((config.get("evaluation") or {}).get("seed", 1_000_000))
    tasks = _tasks(table, skipped)
    from lfd_gym.progress import progress

    sections, nav, films = [], [], {}
    for task in progress(tasks, desc="site", unit="task", quiet=quiet):
        slug = _slug(task)
        try:
            facts = env_facts(task)
        except Exception as err:  # a foreign id whose adapter is not importable here
            facts = {"error": f"{type(err).__name__}: {err}"}
        rows = table[table.task == task] if "task" in table else table
        if len(rows):  # as the Markdown leaderboard: per learner, none first
            base = rows.shaping != "none"
            rows = rows.assign(_base=base).sort_values(["learner", "_base", "shaping"])
            rows = rows.drop(columns="_base")
        best = best_row(table, task) if len(rows) else None
        parts = [f'<section class="task" id="{slug}"><h2>{html.escape(task)}</h2>']
        if len(rows):
            parts.append(render_table(rows, None if best is None else best.name, f"table-{slug}"))
        else:
            parts.append("<p>No finished cells.</p>")
        sk = skipped[skipped.task == task] if len(skipped) else skipped
        if len(sk):
            items = "".join(
                f"<li>{html.escape(str(lr))} / {html.escape(str(cond))} ({len(g)} cells): "
                f"{html.escape(str(reason))}</li>"
                for (lr, cond, reason), g in sk.groupby(["learner", "condition", "reason"])
            )
            parts.append(
                f'<details class="skipped"><summary>skipped cells ({len(sk)})</summary>'
                f"<ul>{items}</ul></details>"
            )
        if videos and "error" not in facts:
            opts = {
                "facts": facts,
                "width": width,
                "height": height,
                "max_seconds": max_video_seconds,
            }
            entries = [
                _film(
                    task,
                    kind,
                    out,
                    seed=eval_seed,
                    config=config,
                    best=best,
                    curves=curves,
                    opts=opts,
                )
                for kind in ("teacher", "random", "best")
            ]
            films[task] = entries
            parts.append(
                f"<h3>Rollouts (reset seed {eval_seed}, the first evaluation seed)</h3>"
                f'<div class="videos">{"".join(_video_html(e) for e in entries)}</div>'
            )
        elif not videos:
            parts.append("<p class='note'>Videos not built (<code>--no-videos</code>).</p>")
        plots = []
        for kind, what in _FIGURES:
            src = os.path.join(results_dir, f"{slug}_{kind}.png")
            if os.path.isfile(src):
                shutil.copyfile(src, os.path.join(out, "figures", f"{slug}_{kind}.png"))
                plots.append(_figure(f"figures/{slug}_{kind}.png", what))
        if plots:
            parts.append(f'<h3>Plots</h3><div class="plots">{"".join(plots)}</div>')
        parts.append(_card_html(task, facts, out, repro_root))
        parts.append("</section>")
        sections.append("".join(parts))
        nav.append(f'<li><a href="#{slug}">{html.escape(task)}</a></li>')

    experiment = meta.get("experiment") or os.path.basename(os.path.normpath(results_dir))
    differ = version_differences(meta)
    versions_note = (
        '<p class="versions-differ"><strong>Versions differ:</strong> the results were made with '
        f"other versions than this site's build ({html.escape('; '.join(differ))}); the re-run "
        "rollouts need not match the stored numbers bit for bit. Install the lock "
        "(<code>pip install -c constraints.txt ...</code>) to reproduce them.</p>"
        if differ
        else ""
    )
    page = string.Template((assets / "index.html").read_text()).substitute(
        title=html.escape(f"lfd-bench leaderboard: {experiment}"),
        description=html.escape(config.get("description", "")),
        source_command=html.escape(str(meta.get("command", ""))),
        source_revision=html.escape(str(meta.get("revision", ""))[:12]),
        created=html.escape(str(meta.get("created", ""))),
        seeds=html.escape(", ".join(str(s) for s in meta.get("seeds") or [])),
        nav="".join(nav),
        sections="\n".join(sections),
        versions_note=versions_note,
    )
    atomic_write_text(os.path.join(out, "index.html"), page)
    size = sum(
        os.path.getsize(os.path.join(d, f))
        for d, _, files in os.walk(out)
        for f in files
        if f != "meta.json"
    )
    return write_meta(
        out,
        command=command,
        seeds=meta.get("seeds"),
        wall_time_s=time.perf_counter() - t0,
        extra={
            "source": os.path.relpath(results_dir),
            "source_meta": {k: meta.get(k) for k in ("command", "revision", "created")},
            "tasks": tasks,
            "videos": films,
            "size_bytes": size,
            "versions_differ": differ,
        },
    )
