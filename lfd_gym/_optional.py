"""Optional dependencies: import them on first use, or say which extra installs them.

The core install (``pip install lfd-gym``) carries what every task, shaping and learner needs;
a few features need more (Minari datasets, the speed comparison with dtaidistance, Ray clusters).
Their modules are imported through :func:`optional_import`, so a missing one raises an
``ImportError`` that names the extra to install instead of a bare ``ModuleNotFoundError``.
"""

from __future__ import annotations

import importlib
from types import ModuleType

__all__ = ["optional_import"]


def optional_import(module: str, extra: str, feature: str | None = None) -> ModuleType:
    """Import ``module``, or raise ``ImportError`` naming ``pip install 'lfd-gym[extra]'``.

    Parameters
    ----------
    module : str
        Dotted module name, e.g. ``"minari"``.
    extra : str
        The extra of ``pyproject.toml`` that declares it, e.g. ``"minari"``.
    feature : str, optional
        What needs it, for the message (default: the module name).

    Examples
    --------
    >>> optional_import("json", extra="none").__name__
    'json'
    """
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        what = feature or module
        raise ImportError(
            f"{what} needs the optional dependency {module!r}: pip install 'lfd-gym[{extra}]'"
        ) from exc
