"""A Griffe extension for the API pages: doctests outside an ``Examples:`` section become code.

The project's docstrings are Google style, and some open with a doctest in their summary text
(``>>> load_domain("flat")``) rather than under ``Examples:``. Griffe renders such lines as
Markdown, where ``>>>`` is a block quote and ``[...]`` output looks like a link. This extension
wraps every run of lines that starts with ``>>>`` at the docstring's left margin, outside an
``Examples:`` section and outside a fenced block, in a ``pycon`` fence, up to the next blank line.
The docstrings themselves (and so the doctests pytest runs) are unchanged.

Loaded by ``mkdocs.yml`` (``plugins: mkdocstrings: handlers: python: options: extensions``).
"""

from __future__ import annotations

import re
from typing import Any

import griffe

_SECTION = re.compile(r"^Examples?\s*:\s*$")
_FENCE = re.compile(r"^\s*(```|~~~)")


def fence_doctests(text: str) -> str:
    """The docstring with its bare doctest runs fenced (see the module docstring)."""
    out: list[str] = []
    in_examples = in_fence = in_doctest = False
    for line in text.splitlines():
        at_margin = bool(line) and not line[0].isspace()
        if in_doctest and not line.strip():
            out.append("```")
            in_doctest = False
        if _FENCE.match(line) and not in_doctest:
            in_fence = not in_fence
        elif not in_fence and not in_doctest and at_margin:
            in_examples = bool(_SECTION.match(line))
            if line.startswith(">>>") and not in_examples:
                out.append("```pycon")
                in_doctest = True
        out.append(line)
    if in_doctest:
        out.append("```")
    return "\n".join(out)


class DoctestBlocks(griffe.Extension):
    """Fences the bare doctests of every docstring Griffe loads."""

    def on_object(self, *, obj: griffe.Object, **kwargs: Any) -> None:  # noqa: ARG002
        """Every object below a package."""
        if obj.docstring is not None:
            obj.docstring.value = fence_doctests(obj.docstring.value)

    def on_package(self, *, pkg: griffe.Module, **kwargs: Any) -> None:  # noqa: ARG002
        """The package itself (Griffe fires no ``on_object`` for it)."""
        self.on_object(obj=pkg)
