"""Sphinx configuration of antroute's documentation site (``make docs``).

Sphinx with the scientific Python stack: MyST for the Markdown pages (the design notes and the
guide are Markdown), numpydoc for the API reference's docstrings, sphinx-argparse for the CLI
reference made from the parser itself, sphinx-gallery for the examples (run at every build) and
the PyData theme. The build runs with warnings as errors (``-W``).
"""

from __future__ import annotations

import os

import antroute

project = "antroute"
author = "the antroute developers"
copyright = "2026, the antroute developers"
version = release = antroute.__version__

extensions = [
    "myst_parser",
    "numpydoc",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.intersphinx",
    "sphinx.ext.mathjax",
    "sphinxarg.ext",
    "sphinx_gallery.gen_gallery",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "examples/README.txt", "auto_examples/*.ipynb", "**.py.md5"]

myst_enable_extensions = ["colon_fence", "deflist"]
myst_heading_anchors = 3
suppress_warnings = ["myst.header"]  # the guide's pages keep the README's heading levels

autosummary_generate = True
templates_path = ["_templates"]
autodoc_default_options = {"members": True, "undoc-members": False}
autodoc_typehints = "none"
numpydoc_show_class_members = False
numpydoc_validation_checks: set[str] = set()

intersphinx_mapping = {
    "python": ("https://docs.python.org/3", None),
}
# no network here or in CI: intersphinx resolves nothing and must not warn about it
intersphinx_disabled_reftypes = ["*"]
intersphinx_mapping = {}

sphinx_gallery_conf = {
    "examples_dirs": "examples",
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"/plot_",
    "download_all_examples": False,
    "remove_config_comments": True,
    "abort_on_example_error": True,
    "only_warn_on_example_error": False,
    "matplotlib_animations": False,
    "within_subsection_order": "FileNameSortKey",
}
os.environ.setdefault("MPLBACKEND", "Agg")

html_theme = "pydata_sphinx_theme"
html_title = "antroute"
html_static_path: list[str] = []
html_theme_options = {
    "navigation_depth": 2,
    "show_toc_level": 2,
    "navbar_align": "left",
    "footer_start": ["copyright"],
}
html_sidebars = {"index": []}
