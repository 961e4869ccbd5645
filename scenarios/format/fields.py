"""Typed reading of YAML nodes, collecting one located `Problem` per mistake.

Each reader returns the value, or None after reporting what was expected and what was found,
so one pass over a file reports every problem at once instead of stopping at the first.
Field paths are written like ``objects[3].position`` (list indices from 0).
"""

from __future__ import annotations

import math
from collections.abc import Iterable

from ontology.errors import did_you_mean
from scenarios.errors import Problem
from scenarios.format.yaml_lines import YList, YMap, YNode, YScalar


def child(path: str, key: str | int) -> str:
    """The path of a key or an index below ``path``."""
    if isinstance(key, int):
        return f"{path}[{key}]"
    return f"{path}.{key}" if path else key


def describe(node: YNode) -> str:
    """What a node is, for "expected X, got Y" messages."""
    if isinstance(node, YMap):
        return "a mapping"
    if isinstance(node, YList):
        return f"a list of {len(node.items)}"
    if node.value is None:
        return "nothing (null)"
    if isinstance(node.value, bool):
        return f"{node.text!r} (a boolean)"
    if isinstance(node.value, int | float):
        return f"{_clip(node.text)} (a number)"
    return repr(_clip(node.text))


def _clip(text: str, limit: int = 60) -> str:
    """A value as written, cut when it is long (a 310-digit number stays one short line)."""
    return text if len(text) <= limit else f"{text[:limit - 3]}... ({len(text)} characters)"


class Checker:
    """Reads values of one file and collects the problems found in it."""

    def __init__(self, file: str) -> None:
        self.file = file
        self.problems: list[Problem] = []

    def report(self, line: int | None, field: str, message: str) -> None:
        """Record one problem."""
        self.problems.append(Problem(self.file, line, field, message))

    def expected(self, node: YNode, path: str, what: str) -> None:
        """Record "expected WHAT, got ..." at a node."""
        self.report(node.line, path, f"expected {what}, got {describe(node)}")

    # ------------------------------------------------------------ structure

    def mapping(self, node: YNode | None, path: str, what: str = "a mapping") -> YMap | None:
        """A mapping, or None (reported when the node is something else)."""
        if isinstance(node, YMap):
            return node
        if node is not None:
            self.expected(node, path, what)
        return None

    def items(self, node: YNode | None, path: str, what: str = "a list") -> tuple[YNode, ...]:
        """The items of a list; an absent or null section is an empty list."""
        if node is None or (isinstance(node, YScalar) and node.value is None):
            return ()
        if isinstance(node, YList):
            return node.items
        self.expected(node, path, what)
        return ()

    def keys(
        self,
        node: YMap,
        path: str,
        allowed: Iterable[str],
        required: Iterable[str] = (),
    ) -> None:
        """Report the unknown and the missing keys of a mapping.

        A required key that a misspelt key already suggests (``furnitur:`` for ``furniture``)
        is not reported a second time as missing.
        """
        allowed = list(allowed)
        bad = self.unknown_keys(node, path, allowed)
        suggested = {did_you_mean(key, allowed) for key in bad}
        self.missing_keys(node, path, [key for key in required if key not in suggested])

    def unknown_keys(
        self,
        node: YMap,
        path: str,
        allowed: Iterable[str],
        *,
        suggest: Iterable[str] = (),
        what: str = "key",
    ) -> list[str]:
        """Report the keys not in ``allowed``, with the closest allowed (or ``suggest``) name.

        Returns:
            The unknown keys, in file order.
        """
        allowed = list(allowed)
        bad = []
        for entry in node.entries:
            if entry.key in allowed:
                continue
            bad.append(entry.key)
            hint = did_you_mean(entry.key, [*allowed, *suggest])
            expected = f"expected one of {', '.join(allowed)}"
            more = f" (did you mean {hint}?)" if hint else f" ({expected})"
            message = f"unknown {what} {entry.key!r}{more}"
            self.report(entry.key_line, child(path, entry.key), message)
        return bad

    def missing_keys(self, node: YMap, path: str, required: Iterable[str]) -> None:
        """Report the required keys a mapping lacks (at the mapping's line)."""
        for key in required:
            if key not in node:
                self.report(node.line, path, f"missing required key {key!r}")

    # ------------------------------------------------------------ scalars

    def string(self, node: YNode | None, path: str, what: str = "a name") -> str | None:
        """A non-empty string; a plain scalar is taken as written (``NO`` stays ``NO``)."""
        if node is None:
            return None
        if isinstance(node, YScalar) and node.value is not None:
            text = node.value if isinstance(node.value, str) else node.text
            if text.strip():
                return text.strip()
        self.expected(node, path, what)
        return None

    def number(
        self,
        node: YNode | None,
        path: str,
        *,
        positive: bool = False,
        non_negative: bool = False,
        what: str = "a number",
        limit: float | None = None,
    ) -> float | None:
        """A finite number (``positive``: > 0; ``non_negative``: >= 0; at most ``limit`` metres
        in absolute value)."""
        if node is None:
            return None
        value = _as_number(node)
        if value is None:
            self.expected(node, path, what)
            return None
        if limit is not None and abs(value) > limit:
            self.report(node.line, path, _beyond(limit, node.text))
            return None
        if positive and value <= 0:
            self.report(node.line, path, f"expected a positive number, got {node.text}")
            return None
        if non_negative and value < 0:
            self.report(node.line, path, f"expected a number >= 0, got {node.text}")
            return None
        return value

    def vector(
        self, node: YNode | None, path: str, n: int, *, positive: bool = False,
        limit: float | None = None,
    ) -> tuple[float, ...] | None:
        """A list of exactly ``n`` finite numbers (all > 0 when ``positive``, all at most
        ``limit`` metres in absolute value)."""
        if node is None:
            return None
        what = f"a list of {n} {'positive ' if positive else ''}numbers"
        if not isinstance(node, YList) or len(node.items) != n:
            self.expected(node, path, what)
            return None
        values = []
        for item in node.items:
            value = _as_number(item)
            if value is None:
                self.report(node.line, path, f"expected {what}, got {describe(item)} in the list")
                return None
            values.append(value)
        if positive and any(v <= 0 for v in values):
            texts = ", ".join(f"{v:g}" for v in values)
            self.report(node.line, path, f"expected {what}, got [{texts}]")
            return None
        if limit is not None and any(abs(v) > limit for v in values):
            self.report(node.line, path, _beyond(limit, "[" + ", ".join(f"{v:g}" for v in values)
                                                 + "]"))
            return None
        return tuple(values)

    def boolean(self, node: YNode | None, path: str) -> bool | None:
        """``true`` or ``false``."""
        if node is None:
            return None
        if isinstance(node, YScalar) and isinstance(node.value, bool):
            return node.value
        self.expected(node, path, "true or false")
        return None

    def words(self, node: YNode | None, path: str) -> tuple[str, ...]:
        """A word or a list of words (``label: [bedside table, night stand]``)."""
        if node is None:
            return ()
        items = node.items if isinstance(node, YList) else (node,)
        words = []
        for i, item in enumerate(items):
            where = child(path, i) if isinstance(node, YList) else path
            word = self.string(item, where, "a word or a list of words")
            if word is not None:
                words.append(word)
        return tuple(words)


def _beyond(limit: float, text: str) -> str:
    return (f"expected sizes and coordinates of at most {limit:g} m, got {text} (a bound of "
            "bahis: LoaderConfig.max_length_m)")


def _as_number(node: YNode) -> float | None:
    if not isinstance(node, YScalar) or isinstance(node.value, bool):
        return None
    value: object = node.value
    if isinstance(value, str) and node.plain:  # YAML 1.1 reads 1e3 as a string
        try:
            value = float(value)
        except ValueError:
            return None
    if not isinstance(value, int | float):
        return None
    try:
        number = float(value)  # an integer beyond 1.8e308 overflows
    except OverflowError:
        return None
    return number if math.isfinite(number) else None


__all__ = ["Checker", "child", "describe"]
