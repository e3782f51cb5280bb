"""Sphinx configuration of the hoistsim site (MyST Markdown, numpydoc, sphinx-gallery).

    python -m pip install -e ".[docs]" && python -m sphinx -W -b html docs docs/_build/html

The reference pages (CLI, case-file keys, output variables) are generated from the code
at each build by ``docs/_ext/hoistsim_reference.py``; the gallery's figures are made by its
scripts (``docs/gallery_src``).  ``HOISTSIM_DOCS_GALLERY=0`` builds without running them
(the test suite's check of the site: every page, link and reference, in seconds).
"""

import os
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "_ext"))

import hoistsim  # noqa: E402

project = "hoistsim"
author = "the hoistsim developers"
release = version = hoistsim.__version__
copyright = "2026, the hoistsim developers"

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.mathjax",
    "numpydoc",
    "sphinx_gallery.gen_gallery",
    "hoistsim_reference",
]
myst_enable_extensions = ["dollarmath", "amsmath", "deflist", "colon_fence"]
myst_heading_anchors = 3
source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
root_doc = "index"
exclude_patterns = ["_build", "scripts", "gallery_src/README.txt", "**/GALLERY_HEADER.rst"]
suppress_warnings = ["myst.header"]  # the explanation pages number their own sections

numpydoc_show_class_members = False
numpydoc_validation_checks: set = set()
autodoc_typehints = "none"
autodoc_member_order = "bysource"

html_theme = "pydata_sphinx_theme"
html_title = f"hoistsim {release}"
html_theme_options = {"navigation_depth": 2, "show_toc_level": 2}
html_static_path: list = []

sphinx_gallery_conf = {
    "examples_dirs": "gallery_src",
    "gallery_dirs": "gallery",
    "filename_pattern": r"/plot_",
    "plot_gallery": os.environ.get("HOISTSIM_DOCS_GALLERY", "1") != "0",
    "download_all_examples": False,
    "remove_config_comments": True,
    "within_subsection_order": "FileNameSortKey",
}
# nothing is fetched at build time: no intersphinx, no remote images
