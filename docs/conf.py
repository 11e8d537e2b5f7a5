"""Sphinx configuration of taskqp's site: the Markdown pages (MyST) and the API from docstrings.

Built by ``make docs`` into ``docs/_build/html`` with ``-W --keep-going``: a warning fails it.
"""

from importlib import metadata

project = "taskqp"
author = "the taskqp authors"
copyright = "the taskqp authors, Apache-2.0"
release = metadata.version("taskqp")
version = release

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
]
source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
exclude_patterns = ["_build"]

# GitHub's heading anchors, so that the pages' links such as [Seed 1](#seed-1) or
# [schemes.md](schemes.md#hqp-hierarchical-qp) resolve as they do on GitHub; the pages write
# their math in Unicode in code spans, the docstrings in :math: and .. math:: (MathJax)
myst_heading_anchors = 4

# the docstrings are Google style; ``Attributes:`` become fields of their class, not a second
# description of the dataclass fields that autodoc documents already
napoleon_google_docstring = True
napoleon_numpy_docstring = False
napoleon_use_ivar = True
autodoc_default_options = {"members": True, "show-inheritance": True}
autodoc_member_order = "bysource"
autodoc_typehints = "signature"
# numpy's ArrayLike as written, not the union it stands for
autodoc_type_aliases = {"ArrayLike": "numpy.typing.ArrayLike"}
autoclass_content = "class"

html_theme = "furo"
html_title = f"taskqp {release}"
