"""Sphinx configuration: MyST Markdown pages (every docs/*.md) and the API from docstrings."""

from __future__ import annotations

project = "cdrr-pin"
author = "the cdrr-pin developers"
copyright = "2026, the cdrr-pin developers"

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
]
source_suffix = {".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "figures/**"]
myst_enable_extensions = ["dollarmath", "amsmath"]
myst_heading_anchors = 3

autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_default_options = {"members": True, "show-inheritance": True}
napoleon_google_docstring = True
napoleon_numpy_docstring = False
# "Attributes:" sections as :ivar: fields, so a documented property is not described twice
napoleon_use_ivar = True
# a field name shared by two classes (Allocation.iterations, AllocationRecord.iterations) is an
# ambiguous target for the ivar fields; either is a correct link
suppress_warnings = ["ref.python"]

html_theme = "alabaster"
html_title = "cdrr-pin"


# --- docstrings written for readers of the code, made valid reStructuredText -----------------
import re  # noqa: E402

_SECTION = re.compile(r"^(\s*)(Args|Arguments|Raises|Attributes|Keyword Args):\s*$")
_ENTRY = re.compile(r"^[\w.*\\]+(\s*\([^)]*\))?\s*:")


def _escape_bars(text: str) -> str:
    """|x| in prose is an absolute value or a norm, not an RST substitution reference."""
    parts = text.split("``")
    for i in range(0, len(parts), 2):  # outside ``literals``
        if ":math:`" not in parts[i]:
            parts[i] = re.sub(r"(?<!\\)\|", r"\\|", parts[i])
    return "``".join(parts)


def _preprocess(app, what, name, obj, options, lines):  # type: ignore[no-untyped-def]
    math_indent = None
    section_indent = None
    for i, line in enumerate(lines):
        stripped = line.strip()
        indent = len(line) - len(line.lstrip())
        if math_indent is not None:
            if stripped and indent <= math_indent:
                math_indent = None
            else:
                continue
        if stripped.startswith(".. math::"):
            math_indent = indent
            continue
        match = _SECTION.match(line)
        if match:
            section_indent = len(match.group(1))
            continue
        if section_indent is not None and stripped:
            if indent <= section_indent:
                section_indent = None
            elif indent == section_indent + 4 and not _ENTRY.match(stripped):
                line = " " * 4 + line  # a continuation line of the entry above
        if stripped.startswith(("+-", "+=")) or (
            stripped.startswith("|") and stripped.endswith("|") and stripped.count("|") > 2
        ):  # a grid table
            lines[i] = line
            continue
        lines[i] = _escape_bars(line)


def setup(app):  # type: ignore[no-untyped-def]
    app.connect("autodoc-process-docstring", _preprocess, priority=100)  # before napoleon
