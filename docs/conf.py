"""Sphinx configuration of the hoomd_confsusp documentation.

Build (from the repository root, after ``pip install ".[docs]"``)::

    sphinx-build -W -b html docs docs/_build/html
"""

import importlib.metadata
import pathlib
import re
import shutil

project = "hoomd_confsusp"
author = "hoomd_confsusp developers"
copyright = "hoomd_confsusp developers"  # noqa: A001 (the name Sphinx reads)
try:
    release = importlib.metadata.version("hoomd-confsusp")
except importlib.metadata.PackageNotFoundError:  # building from a checkout without install
    release = "unknown"
version = release

extensions = [
    "myst_nb",  # Markdown pages (physics.md, ...) and the notebooks (myst-parser inside)
    "sphinx.ext.autodoc",  # the API reference from the docstrings
    "sphinx.ext.napoleon",  # Google-style docstrings (Args:, Returns:, Attributes:)
    "sphinx.ext.mathjax",  # equations in docstrings and pages
    "sphinx.ext.viewcode",  # links to the highlighted source
    "sphinxarg.ext",  # the command-line reference from the argparse parser
]

exclude_patterns = ["_build"]

# The notebooks live in examples/; the build copies them into docs/notebooks/ (ignored by
# git) and shows them as stored, without running them (tests/examples executes them).
HERE = pathlib.Path(__file__).resolve().parent
(HERE / "notebooks").mkdir(exist_ok=True)
for _nb in sorted((HERE.parent / "examples").glob("*.ipynb")):
    shutil.copy2(_nb, HERE / "notebooks" / _nb.name)
nb_execution_mode = "off"
myst_enable_extensions = ["dollarmath", "amsmath"]
myst_heading_anchors = 3

html_theme = "furo"
html_title = f"hoomd_confsusp {release}"

# autodoc: members in source order, the signature's types in the description
autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_default_options = {"members": True, "show-inheritance": False}
napoleon_google_docstring = True
napoleon_numpy_docstring = False
napoleon_use_ivar = True  # "Attributes:" of dataclasses as :ivar:, no duplicate entries
# "Modules:" sections (package docstrings) list "name: description" pairs
napoleon_custom_sections = [("Modules", "params_style")]

# HOOMD-blue is optional and not installed where the docs are usually built;
# hoomd_confsusp.hoomd_engine imports it only inside its functions.
nitpicky = False

# Several type hints name classes that exist under two names (hoomd_confsusp.box.Box and
# hoomd_confsusp.stokesian.rpy.Box, re-exported as hoomd_confsusp.stokesian.Box); the
# ambiguous cross-reference then resolves to the first and is not an error.
suppress_warnings = ["ref.python"]


# The docstrings are written as plain text with reStructuredText where it helps
# (:class:, ``code``, .. math::). One plain-text habit clashes with reStructuredText:
# |eta*| and |r_ij| (absolute values) read as substitution references. Escape the bars
# outside literals, roles, math blocks and tables.
_LITERAL = re.compile(r"(``.*?``|:[a-z:]+:`[^`]*`|`[^`]*`)")


def _escape_bars(line: str) -> str:
    parts = _LITERAL.split(line)
    return "".join(p if i % 2 else p.replace("|", r"\|") for i, p in enumerate(parts))


def _escape_absolute_values(app, what, name, obj, options, lines):
    in_block = None  # indentation of a directive or literal block being skipped
    for k, line in enumerate(lines):
        stripped = line.lstrip()
        indent = len(line) - len(stripped)
        if in_block is not None:
            if not stripped or indent > in_block:
                continue
            in_block = None
        if stripped.startswith(".. ") or stripped.endswith("::"):
            in_block = indent
            continue
        if stripped.startswith(("+-", "+=")) or (
            stripped.startswith("|") and stripped.endswith("|") and stripped.count("|") > 2
        ):  # a row of a grid table
            continue
        if "|" in line:
            lines[k] = _escape_bars(line)


def setup(app):
    """Register the docstring hook."""
    app.connect("autodoc-process-docstring", _escape_absolute_values)
