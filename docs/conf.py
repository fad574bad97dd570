"""Sphinx configuration of the lfd-gym docs; ``lfd-bench docs --out DIR`` builds them.

The task pages (``envs/``) and their frames are generated at each build by the extension
``baselines.bench.docs``, and so is the API reference (``api/``, one page per package).
"""

import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)  # document the checkout's packages
os.environ.setdefault("MUJOCO_GL", "egl")  # the task frames render headless

from lfd_gym import __version__  # noqa: E402

project = "lfd-gym"
author = "the lfd-gym authors"
copyright = "the lfd-gym authors, MIT licence"
release = version = __version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
    "myst_parser",
    "baselines.bench.docs",
]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build", "Thumbs.db", ".DS_Store"]

# MyST: GitHub tables and ``code`` as the README and the env docstrings write them
myst_enable_extensions = ["colon_fence"]
myst_heading_anchors = 3

# the API reference (api/, written by baselines.bench.docs): one page per package, members in
# source order, typed signatures; autosummary only for the tables of modules
autosummary_generate = False
autodoc_default_options = {"members": True, "member-order": "bysource", "show-inheritance": True}
autodoc_typehints = "signature"
autodoc_preserve_defaults = True
# a method without a docstring of its own shows none: the docstrings it would inherit are
# Gymnasium's, SB3's or scikit-learn's (another project's reStructuredText dialect)
autodoc_inherit_docstrings = False
napoleon_google_docstring = True
napoleon_numpy_docstring = True

# A numpydoc type such as ``array, shape (n_steps,)`` cross-references each of its words; a word
# that several classes have as an attribute (``n_steps``) is ambiguous and would warn. Missing
# targets are still errors with ``lfd-bench docs --nitpicky``, and every link of the built site
# is checked (baselines.bench.docs.broken_links).
suppress_warnings = ["ref.python"]

html_theme = "furo"
html_title = f"lfd-gym {release}"
html_static_path: list[str] = []
html_show_sourcelink = False
