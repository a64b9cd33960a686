"""Sphinx configuration: the API reference from the numpydoc docstrings, the guides in Markdown.

``make docs`` builds it into ``docs/_build/html`` with ``-W``: every warning is an error.  The API
pages document what each public module lists in ``__all__`` (autodoc's ``:members:`` follows
``__all__``, re-exported names included), so moving code between private modules leaves them
unchanged.
"""

from __future__ import annotations

import importlib
import re
from typing import Any

from docutils import nodes
from docutils.statemachine import StringList
from sphinx.application import Sphinx
from sphinx.util.docutils import SphinxDirective

import fairspline

project = "fairspline"
author = "the fairspline developers"
copyright = "2026, the fairspline developers"
release = fairspline.__version__
version = ".".join(release.split(".")[:2])

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "numpydoc",
    "myst_parser",
]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build"]
root_doc = "index"

# Docstrings give types in their Parameters / Returns sections; the annotations (numpy's ArrayLike
# unions) would only repeat them at great length in every signature.
autodoc_typehints = "none"
autodoc_member_order = "bysource"
autodoc_default_options = {"show-inheritance": True}
autosummary_generate = False

numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

# Markdown: headings get anchors so the guides can link to sections of design.md.
myst_heading_anchors = 3
myst_enable_extensions = ["dollarmath"]

html_theme = "alabaster"
html_title = f"fairspline {release}"
html_static_path: list[str] = []

#: The public modules with an API page, in the order the top-level table looks names up.
API_MODULES = (
    "fairspline.bspline",
    "fairspline.geometry",
    "fairspline.generation",
    "fairspline.targets",
    "fairspline.fairing",
    "fairspline.analysis",
    "fairspline.plot",
    "fairspline.io",
    "fairspline.runs",
    "fairspline.beziers",
    "fairspline.approximation",
    "fairspline.space",
    "fairspline.errors",
)


# Roles and interpreted text (single backticks): left as they are by escape_bars.
_INTERPRETED = re.compile(r"(:[\w:.+-]+:`[^`]*`|`[^`]*`_{0,2})")


def _escape_line(line: str, in_literal: bool) -> tuple[str, bool]:
    # Split at the ``...`` delimiters; an inline literal may run on from the previous line.
    pieces = line.split("``")
    for k, piece in enumerate(pieces):
        if in_literal == (k % 2 == 0):
            continue
        parts = _INTERPRETED.split(piece)
        parts[::2] = [part.replace("|", "\\|") for part in parts[::2]]
        pieces[k] = "".join(parts)
    return "``".join(pieces), in_literal != (len(pieces) % 2 == 0)


def escape_bars(lines: list[str]) -> list[str]:
    """The docstrings write absolute values and norms as ``|x|``; reST would read substitutions.

    Escapes every ``|`` in running text, and leaves inline literals, roles, literal blocks
    (after ``::``) and doctest blocks as they are.
    """
    out: list[str] = []
    block_indent: int | None = None  # indent of the paragraph that opened a literal block
    in_doctest = False
    in_literal = False  # inside an inline literal that started on an earlier line
    for line in lines:
        stripped = line.lstrip()
        indent = len(line) - len(stripped)
        if not stripped:
            in_literal = False  # inline markup ends with its paragraph
        if block_indent is not None:
            if not stripped or indent > block_indent:
                out.append(line)
                continue
            block_indent = None
        if in_doctest or stripped.startswith(">>>"):
            in_doctest = bool(stripped)
            out.append(line)
            continue
        line, in_literal = _escape_line(line, in_literal)
        out.append(line)
        if stripped.endswith("::"):
            block_indent = indent
    return out


def _escape_docstring(app: Sphinx, what: str, name: str, obj: Any, options: Any, lines: list[str]) -> None:
    lines[:] = escape_bars(lines)


def _summary(obj: Any) -> str:
    doc = getattr(obj, "__doc__", None) or ""
    return escape_bars([doc.strip().split("\n\n")[0].replace("\n", " ").strip()])[0]


class PackageNames(SphinxDirective):
    """``.. fairspline-names::`` — a table of ``fairspline.__all__``, each name linked to its page.

    A name links to the first public module in :data:`API_MODULES` whose ``__all__`` lists it,
    so the table follows the package however its private modules are arranged.
    """

    def run(self) -> list[nodes.Node]:
        modules = [importlib.import_module(name) for name in API_MODULES]
        rows = [".. list-table::", "   :header-rows: 1", "   :widths: 30 70", "", "   * - name", "     - summary"]
        for name in fairspline.__all__:
            if name == "__version__":
                continue
            home = next((m for m in modules if name in getattr(m, "__all__", ())), None)
            if home is None:
                raise self.error(f"fairspline.{name} must be listed in the __all__ of one of {API_MODULES}")
            obj = getattr(fairspline, name)
            role = "class" if isinstance(obj, type) else "func" if callable(obj) else "data"
            rows += [f"   * - :py:{role}:`~{home.__name__}.{name}`", f"     - {_summary(obj) or ' '}"]
        container = nodes.container()
        self.state.nested_parse(StringList(rows, source="fairspline.__all__"), self.content_offset, container)
        return container.children


def setup(app: Sphinx) -> dict[str, Any]:
    app.add_directive("fairspline-names", PackageNames)
    # Before numpydoc (priority 500) turns the sections into reST.
    app.connect("autodoc-process-docstring", _escape_docstring, priority=400)
    return {"parallel_read_safe": True}
