"""YAML documents as small trees that remember the line of every key and value.

``yaml.safe_load`` returns plain dicts and forgets where things were, and silently keeps the
last of two equal keys; a person editing a scenario needs ``flat.yaml:42: objects[3].on: ...``.
So the document is composed to PyYAML nodes and converted here: mappings (`YMap`), sequences
(`YList`) and scalars (`YScalar`), each with its 1-based ``line``. Duplicate keys, recursive
aliases and non-name keys are reported as problems; ``<<`` merge keys work as in YAML 1.1 (the
mapping's own keys override merged ones).

The nodes come from libyaml's composer (``yaml.CSafeLoader``) when PyYAML was built with it:
its nodes carry the same start marks, tags and styles as the pure-Python composer's, 6 times
faster (a 10,000-object scenario: 9 s in pure Python); without libyaml, or with
``parser="python"``, the pure-Python composer does it. The trees are the same; a syntax error
is located at the same line, in libyaml's words.

Scalars keep both the YAML 1.1 value (``on`` and ``no`` are booleans there) and the text as
written, so a field that expects a name can take ``NO`` or ``ON`` literally.

>>> root, problems = parse_yaml("a: 1\\nb: [x, 2.5]\\n", "f.yaml")
>>> root.get("b").items[1].value, root.get("b").line, problems
(2.5, 2, [])
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Literal

import yaml
from yaml.constructor import SafeConstructor
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from scenarios.errors import Problem, ScenarioError

_MERGE_TAG = "tag:yaml.org,2002:merge"
_STR_TAG = "tag:yaml.org,2002:str"
_PLAIN_VALUE_TAGS = frozenset(f"tag:yaml.org,2002:{name}"
                              for name in ("bool", "int", "float", "null", "timestamp"))
"""The tags YAML 1.1 gives plain scalars besides str: SafeConstructor makes a value of each
directly."""

YamlParser = Literal["auto", "libyaml", "python"]
"""Which composer reads a file: libyaml's when PyYAML has it ("auto"), or the one named."""
YAML_PARSERS = ("auto", "libyaml", "python")


@dataclass(frozen=True)
class YScalar:
    """A scalar: its YAML 1.1 value (int, float, bool, None, str, date...) and its source text.

    ``plain`` is False for quoted scalars (``"on"`` is then the string, never a boolean).
    """

    value: object
    text: str
    line: int
    plain: bool = True


@dataclass(frozen=True)
class YList:
    """A sequence of nodes."""

    items: tuple[YNode, ...]
    line: int


@dataclass(frozen=True)
class YEntry:
    """One ``key: value`` pair of a mapping; ``key_line`` is where the key is written."""

    key: str
    key_line: int
    value: YNode


@dataclass(frozen=True)
class YMap:
    """A mapping with string keys, in file order, without duplicates."""

    entries: tuple[YEntry, ...]
    line: int
    _by_key: dict[str, YEntry] = field(init=False, repr=False, compare=False)
    """The entries by key (the validators look keys up a hundred thousand times a file)."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "_by_key", {entry.key: entry for entry in self.entries})

    def get(self, key: str) -> YNode | None:
        """The value of a key, or None when it is absent."""
        entry = self.entry(key)
        return entry.value if entry is not None else None

    def entry(self, key: str) -> YEntry | None:
        """The entry of a key (with the key's line), or None when it is absent."""
        return self._by_key.get(key)

    def value_line(self, key: str) -> int:
        """The line of a key's value (the mapping's line when the key is absent)."""
        entry = self.entry(key)
        return entry.value.line if entry is not None else self.line

    def key_line(self, key: str) -> int:
        """The line of a key (the mapping's line when the key is absent)."""
        entry = self.entry(key)
        return entry.key_line if entry is not None else self.line

    def keys(self) -> list[str]:
        """The keys in file order."""
        return [entry.key for entry in self.entries]

    def __contains__(self, key: object) -> bool:
        return key in self._by_key


YNode = YScalar | YList | YMap


def parse_yaml(text: str, file: str, parser: YamlParser = "auto"
               ) -> tuple[YNode | None, list[Problem]]:
    """Parse one YAML document, keeping lines.

    Args:
        text: the document.
        file: the file name used in problems.
        parser: the composer (`YamlParser`).

    Returns:
        The root node (None for an empty document or a syntax error) and the problems found:
        a syntax error (then the root is None), duplicate keys, keys that are not names,
        recursive aliases, unknown tags.

    Raises:
        ScenarioError: ``parser="libyaml"`` and PyYAML was built without libyaml, or an unknown
            parser.
    """
    composers = [yaml_loader(parser)]
    if composers[0] is not yaml.SafeLoader:  # on an error, libyaml stops at the same line, but
        composers.append(yaml.SafeLoader)  # PyYAML's words also say what it found there
    for composer in composers:
        loader = composer(text)
        try:
            root = loader.get_single_node()
            break
        except yaml.YAMLError as error:
            failure = error
        finally:
            loader.dispose()
    else:
        return None, [_syntax_error(failure, file)]
    if root is None:
        return None, []
    converter = _Converter(file)
    return converter.convert(root, ""), converter.problems


def _syntax_error(error: yaml.YAMLError, file: str) -> Problem:
    if not isinstance(error, yaml.MarkedYAMLError):
        return Problem(file, None, "", f"invalid YAML: {error}")
    mark = error.problem_mark or error.context_mark
    line = mark.line + 1 if mark is not None else None
    reason = error.problem or error.context or "syntax error"
    return Problem(file, line, "", f"invalid YAML: {reason}")


def yaml_loader(parser: YamlParser = "auto") -> type[yaml.SafeLoader] | type[yaml.CSafeLoader]:
    """The PyYAML loader class that composes for ``parser``.

    Raises:
        ScenarioError: libyaml was asked for and PyYAML has none, or an unknown parser.
    """
    if parser not in YAML_PARSERS:
        raise ScenarioError(f"yaml parser: expected one of {', '.join(YAML_PARSERS)}, got "
                            f"{parser!r}")
    if parser == "python":
        return yaml.SafeLoader
    if yaml.__with_libyaml__:
        return yaml.CSafeLoader
    if parser == "libyaml":
        raise ScenarioError("yaml parser 'libyaml': this PyYAML was built without libyaml "
                            "(reinstall pyyaml with libyaml), or use 'python'")
    return yaml.SafeLoader


class _Converter:
    """PyYAML nodes to `YNode` trees, collecting the problems PyYAML's loader would ignore."""

    def __init__(self, file: str) -> None:
        self.file = file
        self.problems: list[Problem] = []
        self._constructor = SafeConstructor()
        self._active: set[int] = set()

    def report(self, line: int, field: str, message: str) -> None:
        self.problems.append(Problem(self.file, line, field, message))

    def convert(self, node: Node, path: str) -> YNode:
        line = node.start_mark.line + 1
        if isinstance(node, ScalarNode):  # contains nothing, so cannot contain itself
            return self._scalar(node, path, line)
        if id(node) in self._active:
            self.report(line, path, "recursive alias: a node cannot contain itself")
            return YScalar(None, "", line)
        self._active.add(id(node))
        try:
            if isinstance(node, MappingNode):
                return self._mapping(node, path, line)
            return YList(
                tuple(self.convert(item, f"{path}[{i}]") for i, item in enumerate(node.value)),
                line,
            )
        finally:
            self._active.discard(id(node))

    def _scalar(self, node: ScalarNode, path: str, line: int) -> YScalar:
        plain = not node.style  # the pure-Python composer says None, libyaml ""
        if node.tag == _STR_TAG:  # what SafeConstructor makes of it, without its bookkeeping
            return YScalar(node.value, node.value, line, plain)
        try:
            if node.tag in _PLAIN_VALUE_TAGS:  # construct_object's cache and recursion guard
                value = self._constructor.yaml_constructors[node.tag](self._constructor, node)
            else:  # are for collections; any other tag still goes through it
                value = self._constructor.construct_object(node, deep=True)
        except yaml.YAMLError as error:
            reason = getattr(error, "problem", None) or str(error)
            self.report(line, path, f"invalid value: {reason}")
            value = None
        return YScalar(value, str(node.value), line, plain)

    def _mapping(self, node: MappingNode, path: str, line: int) -> YMap:
        own: dict[str, YEntry] = {}
        merged: dict[str, YEntry] = {}
        for key_node, value_node in node.value:
            key_line = key_node.start_mark.line + 1
            if key_node.tag == _MERGE_TAG:
                for entry in self._merge(value_node, path):
                    merged.setdefault(entry.key, entry)
                continue
            if not isinstance(key_node, ScalarNode):
                self.report(key_line, path, "keys must be names, not lists or mappings")
                continue
            key = str(key_node.value)
            child = f"{path}.{key}" if path else key
            if key in own:
                first = own[key].key_line
                self.report(key_line, child, f"duplicate key {key!r} (first given at line {first})")
                continue
            value = self.convert(value_node, child)
            if isinstance(value, YMap | YList) and not value_node.flow_style:
                # a block collection starts on the line after its key: point at the key
                value = replace(value, line=key_line)
            own[key] = YEntry(key, key_line, value)
        entries = list(own.values()) + [e for k, e in merged.items() if k not in own]
        return YMap(tuple(entries), line)

    def _merge(self, node: Node, path: str) -> list[YEntry]:
        sources = node.value if isinstance(node, SequenceNode) else [node]
        entries: list[YEntry] = []
        for source in sources:
            converted = self.convert(source, path)
            if isinstance(converted, YMap):
                entries.extend(converted.entries)
            else:
                self.report(converted.line, path, "'<<' merges mappings only")
        return entries


__all__ = ["YAML_PARSERS", "YEntry", "YList", "YMap", "YNode", "YScalar", "YamlParser",
           "parse_yaml", "yaml_loader"]
