"""Sphinx configuration of the stringnet docs: Markdown pages (MyST), the Python API from
the docstrings (autodoc), and the scenario and command-line references generated from the
code before every build (docs/pages.py). Build with

    python -m sphinx -W -b html docs docs/_build/html

(`-W`: a warning fails the build, as tests/test_docs.py asks)."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

from stringnet import __version__  # noqa: E402

import figures  # noqa: E402
import pages  # noqa: E402

pages.write_generated()
figures.draw()  # the guide's figures, into _generated/images

project = "stringnet"
author = "the stringnet authors"
copyright = "2026, the stringnet authors"
version = release = __version__

extensions = ["myst_parser", "sphinx.ext.autodoc", "sphinx.ext.mathjax"]
source_suffix = {".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "_generated", "results", "Thumbs.db", ".DS_Store"]
myst_enable_extensions = ["dollarmath", "deflist"]
myst_heading_anchors = 3

autodoc_default_options = {"members": True, "undoc-members": False, "show-inheritance": False}
autodoc_member_order = "bysource"
autodoc_typehints = "description"

html_theme = "alabaster"
html_title = f"stringnet {__version__}"
html_theme_options = {"description": "StringNet herding of adversarial swarms", "fixed_sidebar": True}


def _plain_bars(app, what, name, obj, options, lines):
    """The docstrings are plain text that quotes norms and abs as |x - x_o|; reStructuredText
    would read a substitution there. Escape each bar outside ``literal`` text."""
    for k, line in enumerate(lines):
        parts = line.split("``")
        lines[k] = "``".join(part.replace("|", "\\|") if n % 2 == 0 else part for n, part in enumerate(parts))


def setup(app):
    app.connect("autodoc-process-docstring", _plain_bars)
