"""Sphinx configuration of eostool's site (``make docs``; pages in MyST Markdown, in this folder)."""

from __future__ import annotations

import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
sys.path[:0] = [str(DOCS.parent), str(DOCS / "_ext")]  # this checkout's eostool; the local extension

from eostool._version import __version__  # noqa: E402  (after the path above)

project = "eostool"
author = "The eostool developers"
copyright = "the eostool developers, LGPL-3.0-or-later"
version = release = __version__

extensions = [
    "myst_parser",  # the Markdown pages of docs/ as they are on GitHub
    "sphinx.ext.autodoc",  # the API reference from the docstrings
    "sphinx.ext.napoleon",
    "sphinx_click",  # the command reference from the Click commands
    "eostool_docs",  # docs/_ext: the validation checks from their registry
]
source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
root_doc = "index"
exclude_patterns = ["_build", "gallery/*.md", "Thumbs.db", ".DS_Store"]

myst_heading_anchors = 4  # GitHub's anchors (#the-two-commands) resolve between pages
myst_enable_extensions = ["colon_fence"]
suppress_warnings = ["myst.header"]  # pages included from the top level start below their first heading

autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_default_options = {"members": True, "show-inheritance": False}
napoleon_google_docstring = True
napoleon_numpy_docstring = True

# Nitpicky mode checks every reference to eostool's own objects. The site is built offline (no
# intersphinx), so references to numpy, matplotlib, click, pandas and the standard library, and to
# type aliases written as strings, cannot resolve and are not checked.
nitpicky = True
nitpick_ignore_regex = [
    (r"py:.*", r"(?!eostool\.).*"),  # anything outside eostool
    (r"py:.*", r"eostool\..*\.(FloatArray|ArrayLike|Range|Window|PathLike|_\w+)"),  # aliases, private names
    # internal modules the reference does not document (their docstrings name them for the next engineer)
    (r"py:.*", r"eostool\.(files|resolve|bulk|formats\.registry|plot\.(data|regions|sources))(\..*)?"),
    (r"py:.*", r"eostool\.validate\.(baseline|releases|findings|core)(\..*)?"),
    (r"py:.*", r"eostool\.snapshot\.(reader|run)\.(SnapshotFile|SnapshotSummary)"),
    (r"py:.*", r"eostool\.(eos\.derivatives|plot\.(raster|draw|panels)|snapshot\.profiles)(\..*)?"),
    (r"py:.*", r"eostool\.eos\.kernels(\..*)?"),  # the compiled kernels: eostool.eos.compiled documents them
]

# furo: a maintained light theme (dark mode too) with a readable sidebar, search and code blocks that
# wrap well on small screens; the standard choice of scientific-Python projects built with Sphinx
html_theme = "furo"
html_title = f"eostool {__version__}"
html_static_path: list[str] = []
html_show_sourcelink = False
html_copy_source = False
smartquotes = False  # options stay `--var`, not an en dash
