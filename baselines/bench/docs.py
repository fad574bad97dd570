"""``lfd-bench docs``: the documentation site (Sphinx), with one page per task made from the code.

The site's sources are the checkout's ``docs/`` folder (``conf.py``, a few hand-written pages that
include the README's sections, the API reference through autodoc/autosummary). This module is
also the Sphinx extension that ``docs/conf.py`` loads; it adds what is generated:

* at ``builder-inited``, the task pages ``docs/envs/`` (generated, git-ignored): one Markdown page
  per ``lfd_gym/`` id of the Gymnasium registry, written from the env class's docstring (its
  ``## `` sections are the task's manual, as Gymnasium's env docstrings are),
  :func:`~baselines.bench.site_cards.env_facts` (spaces, timing, sensors, the reward terms of a
  real step), :data:`~baselines.bench.site_cards.CARDS` (the supported condition, the paper)
  and the registry entry (entry point, time limit, registered versions), so nothing on them is
  typed twice; and one frame of each task after ``reset(seed=0)``, rendered headless
  (``MUJOCO_GL=egl``) to PNG inside the build folder (``<doctrees>/lfd_frames/``), from where
  Sphinx copies it into the site;
* at ``builder-inited`` too, the API reference ``docs/api/`` (generated, git-ignored): one page
  per package of :data:`API_PACKAGES` and of their subpackages, each module's docstring and
  members through autodoc (napoleon reads the NumPy-style sections);
* at ``autodoc-process-docstring``, an env class's docstring (Markdown) becomes its first line
  and a link to its task page, so that the API reference neither prints the manual twice nor
  reads Markdown as reStructuredText.

:func:`build_docs` runs the HTML build with warnings as errors (``sphinx-build -W``; ``-n``
with ``nitpicky=True``).
"""

from __future__ import annotations

import functools
import io
import os
import re
import sys
import time
from collections.abc import Iterable
from html.parser import HTMLParser
from pathlib import Path
from typing import Any, TextIO
from urllib.parse import unquote

__all__ = [
    "API_DIR",
    "API_PACKAGES",
    "ENVS_DIR",
    "SOURCE",
    "DocsError",
    "api_page",
    "broken_links",
    "build_docs",
    "env_ids",
    "env_index",
    "env_page",
    "render_frame",
    "setup",
    "slug",
]

#: The docs' sources in a checkout (``docs/`` beside the packages).
SOURCE = Path(__file__).resolve().parents[2] / "docs"
#: The generated task pages, relative to the source folder.
ENVS_DIR = "envs"
#: The generated API reference pages, relative to the source folder.
API_DIR = "api"
#: The packages of the API reference.
API_PACKAGES = ("lfd_gym", "reward_shaping", "baselines")
#: Frame size of the task pictures (pixels).
FRAME_SIZE = (480, 360)
_NAMESPACE = "lfd_gym"
#: The order of a task page's docstring sections (others follow in their docstring order).
_SECTION_ORDER = (
    "Description",
    "Action Space",
    "Observation Space",
    "Sensor trace",
    "Phases",
    "Rewards",
    "Starting State",
    "Episode End",
    "Progress",
    "Demonstrations",
    "Objects",
    "Arguments",
    "Version History",
)

#: Page titles of docstring sections whose heading says less than they hold.
_HEADINGS = {"Episode End": "Episode End and success test"}


class DocsError(RuntimeError):
    """The docs could not be built: no sources, or Sphinx reported warnings or errors."""


def slug(env_id: str) -> str:
    """The page name of ``env_id``: ``"lfd_gym/SitUp-v0"`` -> ``"SitUp-v0"``."""
    return env_id.split("/")[-1]


def env_ids() -> list[str]:
    """Every ``lfd_gym/`` id of the Gymnasium registry, in registration order."""
    import gymnasium as gym

    import lfd_gym  # noqa: F401  (registers the ids)

    return [i for i, spec in gym.registry.items() if spec.namespace == _NAMESPACE]


def _md_inline(text: str) -> str:
    """Prose for one table cell: on one line, its pipes escaped."""
    return " ".join(text.split()).replace("|", "\\|")


def _join_wrapped_rows(text: str) -> str:
    """Join a table row wrapped onto the next line (a line after an unfinished ``| ...`` row)."""
    out: list[str] = []
    for line in text.splitlines():
        prev = out[-1] if out else ""
        if (
            line.strip()
            and not line.lstrip().startswith("|")
            and prev.lstrip().startswith("|")
            and not prev.rstrip().endswith("|")
        ):
            out[-1] = f"{prev.rstrip()} {line.strip()}"
        else:
            out.append(line)
    return "\n".join(out)


def _section_markdown(text: str) -> str:
    """A docstring section as page Markdown: wrapped rows joined, pipes inside cells escaped."""
    from baselines.bench.site import _escape_cell_pipes

    return _escape_cell_pipes(_join_wrapped_rows(text))


def _versions(env_id: str) -> list[str]:
    import gymnasium as gym

    spec = gym.spec(env_id)
    same = [
        s for s in gym.registry.values() if (s.namespace, s.name) == (spec.namespace, spec.name)
    ]
    return [s.id for s in sorted(same, key=lambda s: -1 if s.version is None else s.version)]


def env_page(env_id: str, facts: dict[str, Any], frame: str | None) -> str:
    """The Markdown (MyST) task page of ``env_id``.

    Parameters
    ----------
    env_id : str
        A registered ``lfd_gym/`` id.
    facts : dict
        :func:`~baselines.bench.site_cards.env_facts` of it.
    frame : str or None
        The frame's path relative to the page, or None for no picture.
    """
    import gymnasium as gym

    from baselines.bench.site_cards import CARDS, PAPERS, docstring_sections

    spec = gym.spec(env_id)
    module, _, name = facts["class"].partition(":")
    cls = getattr(sys.modules[module], name)
    sections = docstring_sections(cls)
    card = CARDS.get(env_id)
    lines = [f"# {slug(env_id)}", ""]
    first_line = (cls.__doc__ or "").strip().splitlines()[0] if cls.__doc__ else ""
    lines += [f"**{first_line}**", ""] if first_line else []
    if frame is not None:
        lines += [f"![{env_id} after reset(seed=0)]({frame})", ""]
    if card is not None:
        lines += [" ".join(card.summary.split()), ""]

    rows: list[tuple[str, str]] = [
        ("id", f'`{env_id}`: `gym.make("{env_id}")` after `import lfd_gym`'),
        ("class", f"{{py:class}}`{module}.{name}`"),
        ("observation space", f"`{facts['observation_space']}`"),
        ("action space", f"`{facts['action_space']}`"),
    ]
    steps, dt = facts["max_episode_steps"], facts["control_dt"]
    if steps:
        rows.append(("episode", f"at most {steps} steps of {dt:g} s ({steps * dt:g} s)"))
    if facts["sensor_names"]:
        rows.append(
            (
                "sensor trace",
                f"{len(facts['sensor_names'])} channels every {facts['sensor_dt']:g} s "
                "(`info['sensor_trace']`; [the channels](#sensor-channels))",
            )
        )
    rows.append(("reward terms (info)", ", ".join(f"`{t}`" for t in facts["reward_terms"]) or "—"))
    rows.append(("teacher", "yes: `supported=True`" if facts["teacher"] else "no"))
    if card is not None:
        title, short = PAPERS[card.paper]
        rows += [
            ("supported condition", _md_inline(card.supported)),
            ("paper", f"*{title}* ({short})"),
            ("the paper reports", _md_inline(card.paper_results)),
            (
                "our reproductions",
                "; ".join(f"{r.what}: `results/{r.path}`" for r in card.reproductions) or "—",
            ),
        ]
    rows += [
        ("entry point", f"`{spec.entry_point}`"),
        ("vector entry point", f"`{spec.vector_entry_point}`"),
        ("registered versions", ", ".join(f"`{v}`" for v in _versions(env_id))),
    ]
    lines += ["| | |", "|---|---|"]
    lines += [f"| {k} | {v} |" for k, v in rows]
    lines.append("")

    order = [s for s in _SECTION_ORDER if s in sections]
    order += [s for s in sections if s not in order]
    for heading in order:
        title = _HEADINGS.get(heading, heading)
        lines += [f"## {title}", "", _section_markdown(sections[heading]), ""]
    if facts["sensor_names"]:
        lines += ["## Sensor channels", ""]
        lines += [", ".join(f"`{n}`" for n in facts["sensor_names"]), ""]
    return "\n".join(lines)


def env_index(pages: Iterable[tuple[str, dict[str, Any]]]) -> str:
    """The Markdown page listing the tasks: id, class summary, action space, paper."""
    from baselines.bench.site_cards import CARDS, PAPERS

    pages = list(pages)
    lines = [
        "# Tasks",
        "",
        "One page per `lfd_gym/` id of the Gymnasium registry, generated from the env class's "
        "docstring, the registry entry and one step of the env (`baselines.bench.docs`).",
        "",
        "| task | action space | observation space | paper |",
        "|---|---|---|---|",
    ]
    for env_id, facts in pages:
        card = CARDS.get(env_id)
        paper = PAPERS[card.paper][1] if card else "—"
        lines.append(
            f"| [{env_id}]({slug(env_id)}.md) | `{facts['action_space']}` | "
            f"`{facts['observation_space']}` | {paper} |"
        )
    lines += ["", "```{toctree}", ":hidden:", ""]
    lines += [slug(env_id) for env_id, _ in pages]
    lines += ["```", ""]
    return "\n".join(lines)


def render_frame(env_id: str, path: str | os.PathLike[str], *, seed: int = 0) -> Path:
    """Render ``env_id`` after ``reset(seed=seed)`` to the PNG ``path`` (its folder is made).

    Headless rendering needs ``MUJOCO_GL=egl`` (or ``osmesa``) set before mujoco is imported.
    """
    import gymnasium as gym
    import matplotlib.image

    import lfd_gym  # noqa: F401

    width, height = FRAME_SIZE
    env = gym.make(env_id, render_mode="rgb_array", width=width, height=height)
    try:
        env.unwrapped.model.vis.quality.shadowsize = 1024  # as the site's videos (videos.py)
        env.reset(seed=seed)
        image = env.render()
    finally:
        env.close()
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    matplotlib.image.imsave(out, image)
    return out


def _submodules(package: str) -> tuple[list[str], list[str]]:
    """The public submodules of ``package``: (modules, subpackages with submodules of their own).

    A subpackage without submodules (``baselines.bench.configs``) counts as a module; private
    names (``_rsst_numba``) and ``__main__`` are left out.
    """
    import importlib
    import pkgutil

    modules, packages = [], []
    for info in pkgutil.iter_modules(importlib.import_module(package).__path__):
        if info.name.startswith("_"):
            continue
        name = f"{package}.{info.name}"
        if info.ispkg and any(
            not m.name.startswith("_")
            for m in pkgutil.iter_modules(importlib.import_module(name).__path__)
        ):
            packages.append(name)
        else:
            modules.append(name)
    return modules, packages


def api_page(package: str) -> str:
    """The reStructuredText API page of ``package``: its docstring and members, a table of its
    modules, then each module's docstring and members (autodoc); its subpackages get pages of
    their own (``toctree``)."""
    modules, packages = _submodules(package)
    title = f"``{package}``"
    lines = [title, "=" * len(title), "", f".. automodule:: {package}", ""]
    if modules or packages:
        lines += [".. rubric:: Modules", "", ".. autosummary::", ""]
        lines += [f"   {m.rpartition('.')[2]}" for m in (*modules, *packages)]
        lines.append("")
    if packages:
        lines += [".. toctree::", "   :hidden:", ""]
        lines += [f"   {p}" for p in packages]
        lines.append("")
    for module in modules:
        heading = f"``{module}``"
        lines += [heading, "-" * len(heading), "", f".. automodule:: {module}", ""]
    return "\n".join(lines)


def _api_packages() -> list[str]:
    """Every package with an API page: :data:`API_PACKAGES` and their subpackages, in order."""
    found, todo = [], list(API_PACKAGES)
    while todo:
        package = todo.pop(0)
        found.append(package)
        todo[:0] = _submodules(package)[1]
    return found


def _write_if_changed(path: Path, text: str) -> None:
    """Write ``text`` unless ``path`` holds it (Sphinx re-reads only the pages that changed)."""
    if not path.is_file() or path.read_text() != text:
        path.write_text(text)


def _generate_api(app: Any) -> None:
    """``builder-inited``: one API page per package (:func:`api_page`) into the sources."""
    api = Path(app.srcdir) / API_DIR
    api.mkdir(exist_ok=True)
    packages = _api_packages()
    for package in packages:
        _write_if_changed(api / f"{package}.rst", api_page(package))
    for stale in api.glob("*.rst"):
        if stale.stem not in packages:
            stale.unlink()


def _generate(app: Any) -> None:
    """``builder-inited``: the task pages into the sources, their frames into the build folder."""
    from sphinx.util import logging

    from baselines.bench.site_cards import env_facts

    log = logging.getLogger(__name__)
    envs = Path(app.srcdir) / ENVS_DIR
    envs.mkdir(exist_ok=True)
    frames = Path(app.doctreedir) / "lfd_frames"
    ids = env_ids()
    pages = []
    for env_id in ids:
        log.info(f"[lfd-docs] {env_id}: facts and a frame")
        facts = env_facts(env_id)
        frame = render_frame(env_id, frames / f"{slug(env_id)}.png")
        _write_if_changed(
            envs / f"{slug(env_id)}.md",
            env_page(env_id, facts, os.path.relpath(frame, envs)),
        )
        pages.append((env_id, facts))
    _write_if_changed(envs / "index.md", env_index(pages))
    keep = {f"{slug(i)}.md" for i in ids} | {"index.md"}
    for stale in envs.glob("*.md"):
        if stale.name not in keep:  # a page of an id that is no longer registered
            stale.unlink()


@functools.cache
def _env_classes() -> dict[type, str]:
    """Env class -> its registered id (the registry is fixed once ``lfd_gym`` is imported)."""
    import gymnasium as gym
    from gymnasium.envs.registration import load_env_creator

    return {load_env_creator(gym.spec(i).entry_point): i for i in env_ids()}


def _env_docstring(app: Any, what: str, name: str, obj: Any, options: Any, lines: list) -> None:
    """``autodoc-process-docstring``: an env class links to its task page instead."""
    if what != "class" or not isinstance(obj, type):
        return
    env_id = _env_classes().get(obj)
    if env_id is None or not lines:
        return
    summary = lines[0]
    lines[:] = [
        summary,
        "",
        f"Registered as ``{env_id}``; the task page, :doc:`/{ENVS_DIR}/{slug(env_id)}`, has its "
        "spaces, rewards, episode end and success test, supported condition, paper and version "
        "history (from this class's docstring).",
        "",
    ]


def setup(app: Any) -> dict[str, Any]:
    """The Sphinx extension (``extensions = [..., "baselines.bench.docs"]`` in ``conf.py``)."""
    app.connect("builder-inited", _generate)
    app.connect("builder-inited", _generate_api)
    app.connect("autodoc-process-docstring", _env_docstring)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}


class _Tee(io.StringIO):
    """Keeps what Sphinx writes and passes it on to ``stream`` (None: keep only)."""

    def __init__(self, stream: TextIO | None) -> None:
        super().__init__()
        self._stream = stream

    def write(self, s: str) -> int:
        if self._stream is not None:
            self._stream.write(s)
        return super().write(s)


def build_docs(
    out: str | os.PathLike[str],
    *,
    source: str | os.PathLike[str] | None = None,
    nitpicky: bool = False,
    quiet: bool = False,
) -> dict[str, Any]:
    """Build the HTML site into ``out`` with warnings as errors (``sphinx-build -W``).

    Parameters
    ----------
    out : path
        The site folder (``index.html``; the doctrees and the rendered frames in ``.doctrees``).
    source : path, optional
        The docs' sources (default :data:`SOURCE`, the checkout's ``docs/``).
    nitpicky : bool
        Also warn on every reference whose target is missing (``-n``), third-party types
        included.
    quiet : bool
        No progress on stdout (warnings still go to stderr).

    Returns
    -------
    dict
        ``out``, ``index`` (the index page), ``pages`` (HTML files written), ``wall_time_s``,
        ``warnings`` ("" on success).

    Raises
    ------
    ImportError
        Without Sphinx (the ``[docs]`` extra).
    DocsError
        If there are no sources (an installed wheel has none: build from a checkout), the
        build gave a warning or an error (the message carries Sphinx's warnings), or a page
        links to a file of the site that does not exist (:func:`broken_links`).
    """
    src = Path(source) if source is not None else SOURCE
    if not (src / "conf.py").is_file():
        raise DocsError(
            f"no docs sources at {src} (no conf.py): the docs build from a checkout of lfd-gym "
            "(its docs/ folder; --source DIR names another)"
        )
    try:
        from sphinx.application import Sphinx
        from sphinx.errors import SphinxError
    except ImportError:
        raise ImportError("the docs need Sphinx: pip install 'lfd-gym[docs]'") from None
    out = Path(out)
    t0 = time.perf_counter()
    warnings = _Tee(sys.stderr)
    try:
        app = Sphinx(
            srcdir=src,
            confdir=src,
            outdir=out,
            doctreedir=out / ".doctrees",
            buildername="html",
            confoverrides={"nitpicky": nitpicky},
            status=None if quiet else sys.stdout,
            warning=warnings,
            warningiserror=True,
            keep_going=True,
        )
        app.build()
        status = app.statuscode
    except SphinxError as err:
        raise DocsError(f"the docs build failed: {err}\n{warnings.getvalue()}") from err
    text = warnings.getvalue()
    if status or text.strip():
        raise DocsError(f"the docs build gave warnings (treated as errors):\n{text}")
    missing = broken_links(out)
    if missing:
        lines = "\n".join(f"  {page}: {href}" for page, href in missing)
        raise DocsError(f"internal links to files that do not exist:\n{lines}")
    return {
        "out": str(out),
        "index": str(out / "index.html"),
        "pages": sum(1 for _ in out.rglob("*.html")),
        "wall_time_s": time.perf_counter() - t0,
        "warnings": text,
    }


class _Links(HTMLParser):
    """The ``href`` and ``src`` values of a page."""

    def __init__(self) -> None:
        super().__init__()
        self.targets: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        for key, value in attrs:
            if key in ("href", "src") and value:
                self.targets.append(value)


def broken_links(site: str | os.PathLike[str]) -> list[tuple[str, str]]:
    """Every internal link of the HTML pages under ``site`` whose file does not exist.

    Internal: no scheme (``https:``, ``mailto:``, ``data:``) and not only an anchor; the query
    and anchor are dropped and the path is taken relative to the page.

    Returns
    -------
    list of (page, href)
        The page relative to ``site``, and the link as written.
    """
    root = Path(site)
    missing = []
    for page in sorted(root.rglob("*.html")):
        parser = _Links()
        parser.feed(page.read_text(encoding="utf-8"))
        for href in parser.targets:
            if re.match(r"^[a-zA-Z][a-zA-Z0-9+.-]*:", href) or href.startswith(("#", "//")):
                continue
            path = unquote(re.split(r"[#?]", href, maxsplit=1)[0])
            target = page.parent / path
            if not (target.is_file() or (target.is_dir() and (target / "index.html").is_file())):
                missing.append((str(page.relative_to(root)), href))
    return missing
