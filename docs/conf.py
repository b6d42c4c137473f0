"""Sphinx configuration of mmdyn's documentation site (MyST pages, furo, sphinx-gallery).

Build: ``python -m sphinx -W -b html docs build/docs`` (offline: no intersphinx, no CDN).
The gallery (``examples/``) is executed at every build; ``tests/test_docs.py`` builds the
site into a temporary folder and checks it, also in a real browser.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
# the sources of this checkout first, so that the docs describe the code beside them
sys.path.insert(0, str(ROOT / "src"))
os.environ.setdefault("MPLBACKEND", "agg")

import mmdyn  # noqa: E402
from mmdyn.papers import CITATIONS  # noqa: E402

project = "mmdyn"
author = "mmdyn developers"
copyright = "mmdyn developers, BSD-3-Clause"
release = version = mmdyn.__version__

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
    "sphinx_gallery.gen_gallery",
]

source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
root_doc = "index"
# sphinx-gallery's execution-time tables load DataTables from a CDN: kept as sources (the
# docs test reads them), not built into the offline site
exclude_patterns = [
    "_build",
    "auto_examples/*.ipynb",
    "auto_examples/*.py",
    "sg_execution_times.rst",
    "auto_examples/sg_execution_times.rst",
]
templates_path: list[str] = []

# MyST: `#anchor` links to headings (the README's and the pages' links use them), {{ }}
# substitutions (the papers' references come from mmdyn.papers.CITATIONS, one source).
myst_enable_extensions = ["colon_fence", "deflist", "substitution"]
myst_heading_anchors = 3
myst_substitutions = {"cite_omni": CITATIONS["omni"], "cite_diff": CITATIONS["diff"]}

# The API reference: the public packages' __all__, from the docstrings.
autodoc_default_options = {"members": True, "show-inheritance": True}
autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_preserve_defaults = True
autosummary_generate = False

# Offline: no intersphinx, no external fonts or scripts (furo ships its own assets).
html_theme = "furo"
html_title = f"mmdyn {release}"
html_static_path: list[str] = []
html_show_sourcelink = False

sphinx_gallery_conf = {
    "examples_dirs": str(ROOT / "examples"),
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"/plot_",  # every plot_*.py is executed at each build
    "abort_on_example_error": True,
    "only_warn_on_example_error": False,
    "download_all_examples": False,
    "remove_config_comments": True,
    "within_subsection_order": "FileNameSortKey",
    "matplotlib_animations": False,
    "image_scrapers": ("matplotlib",),
    "reset_modules": ("matplotlib",),
    "show_memory": False,
    "min_reported_time": 0,
    "plot_gallery": "True",
    "backreferences_dir": None,
    "doc_module": (),
}

# Math without MathJax (a CDN script): the docstrings' :math: and the pages' math are shown
# as their source text, so the site stays offline.
math_renderer = "plain"


def _visit_math(self, node):  # inline math: its TeX source, monospaced
    from docutils import nodes

    self.body.append(self.starttag(node, "code", "", CLASS="math notranslate"))
    self.body.append(self.encode(node.astext()))
    self.body.append("</code>")
    raise nodes.SkipNode


def _visit_displaymath(self, node):  # display math: its TeX source as a block
    from docutils import nodes

    self.body.append(self.starttag(node, "div", CLASS="math notranslate"))
    self.body.append("<pre>" + self.encode(node.astext()) + "</pre></div>\n")
    raise nodes.SkipNode


def setup(app):
    """Register the offline math renderer."""
    app.add_html_math_renderer("plain", (_visit_math, None), (_visit_displaymath, None))
