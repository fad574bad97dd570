"""The shipped ``lfd-bench`` configs, and how a ``lfd-bench run`` argument names one.

The YAML files beside this module are package data, so they are in the wheel:
``lfd-bench run quick`` works from any folder of any install. :func:`resolve` turns the argument
of ``lfd-bench run`` into a file:

1. an existing file is that file (a config of your own, or a shipped one by its path);
2. a bare name (``quick``, or ``quick.yaml``) is the shipped config of that name;
3. ``configs/NAME.yaml``, the form of the commands recorded in ``results/*/meta.json`` from
   before the configs moved here, is the shipped ``NAME`` when no such file exists;
4. anything else raises ``FileNotFoundError`` naming the shipped configs.

The notes on what each config has run (wall times, the leaderboard's cells) are in the
checkout's ``configs/README.md``.
"""

from __future__ import annotations

import difflib
import os
from pathlib import Path

__all__ = ["DIR", "path", "resolve", "shipped"]

#: The folder of the shipped configs (inside the installed package).
DIR = Path(__file__).resolve().parent
_SUFFIXES = (".yaml", ".yml")


def shipped() -> dict[str, Path]:
    """The shipped configs: name (the file's stem) -> file, sorted by name."""
    files = [p for p in DIR.iterdir() if p.suffix in _SUFFIXES and p.is_file()]
    return {p.stem: p for p in sorted(files, key=lambda p: p.stem)}


def _unknown(what: str, name: str) -> FileNotFoundError:
    names = list(shipped())
    close = difflib.get_close_matches(name, names, n=1)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    return FileNotFoundError(
        f"{what}{hint}; the shipped configs are: {', '.join(names)} "
        "(lfd-bench run NAME, or the path of a YAML file)"
    )


def path(name: str) -> Path:
    """The file of the shipped config ``name`` (``"quick"``; a ``.yaml`` suffix is allowed).

    Raises
    ------
    FileNotFoundError
        If no shipped config has that name; the message lists the shipped names.
    """
    stem = next((name[: -len(s)] for s in _SUFFIXES if name.endswith(s)), name)
    found = shipped().get(stem)
    if found is None:
        raise _unknown(f"no shipped config named {name!r}", stem)
    return found


def resolve(arg: str | os.PathLike[str]) -> Path:
    """The config file that ``lfd-bench run ARG`` reads (see the module docstring).

    Raises
    ------
    FileNotFoundError
        If ``arg`` is neither a file nor a shipped config's name; the message lists the
        shipped names.
    """
    given = Path(arg)
    if given.exists():  # a file, or something that is not one: reading it names what is wrong
        return given
    text = os.fspath(arg)
    if given.parent == Path(".") and os.sep not in text and "/" not in text:
        return path(text)  # a bare name
    if given.parent == Path("configs") and given.suffix in _SUFFIXES and given.stem in shipped():
        return shipped()[given.stem]  # a command recorded before the configs moved here
    raise _unknown(f"no such config file: {text!r}, nor a shipped config name", given.stem)
