"""YAML documents as small trees that remember the line of every key and value.

``yaml.safe_load`` returns plain dicts and forgets where things were, and silently keeps the
last of two equal keys; a person editing a scenario needs ``flat.yaml:42: objects[3].on: ...``.
So the document is composed to PyYAML nodes and converted here: mappings (`YMap`), sequences
(`YList`) and scalars (`YScalar`), each with its 1-based ``line``. Duplicate keys, recursive
aliases and non-name keys are reported as problems; ``<<`` merge keys work as in YAML 1.1 (the
mapping's own keys override merged ones).

The nodes come from libyaml's composer (``yaml.CSafeLoader``) when PyYAML was built with it:
its nodes carry the same start marks, tags and styles as the pure-Python composer's, several
times faster on large scenarios; without libyaml, or with
``parser="python"``, the pure-Python composer does it. The trees are the same; a syntax error
is located at the same line, in libyaml's words.

Scalars keep both the YAML 1.1 value (``on`` and ``no`` are booleans there) and the text as
written, so a field that expects a name can take ``NO`` or ``ON`` literally.

`YamlLimits` bound what a document may hold: its size, how deep collections nest (checked
during the conversion, which recurses), how many aliases it uses and how many nodes it holds
once every alias is expanded. When the text may hold an alias, one pass over the parser's
events (flat, no recursion, nothing composed) counts these first: a "billion laughs" file of
600 bytes, an alias bomb or a chain of ``<<`` merges that doubles at each level is refused
there, in microseconds, with the line where the limit was crossed, instead of growing to
gigabytes in the conversion.

>>> root, problems = parse_yaml("a: 1\\nb: [x, 2.5]\\n", "f.yaml")
>>> root.get("b").items[1].value, root.get("b").line, problems
(2.5, 2, [])
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field, replace
from typing import Literal

import yaml
from yaml.constructor import SafeConstructor
from yaml.events import (
    AliasEvent,
    CollectionEndEvent,
    CollectionStartEvent,
    Event,
    ScalarEvent,
)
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
class YamlLimits:
    """What one YAML document may hold: beyond any of these it is refused, located, before it
    is composed (a malicious or runaway file must not cost gigabytes or a stack overflow).

    Attributes:
        max_bytes: the size of the file (a 10,000-object scenario is about 1 MB).
        max_depth: how deep mappings and lists may nest (a scenario needs 5 or 6 levels;
            the composers recurse and overflow the stack near 1,000).
        max_aliases: how many ``*alias`` uses the document may contain.
        max_nodes: how many nodes (scalars, lists, mappings) the document may hold once every
            alias and ``<<`` merge is expanded, as the loader sees it.
    """

    max_bytes: int = 16 * 1024 * 1024
    max_depth: int = 100
    max_aliases: int = 1_000
    max_nodes: int = 1_000_000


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


def parse_yaml(text: str, file: str, parser: YamlParser = "auto",
               limits: YamlLimits | None = None) -> tuple[YNode | None, list[Problem]]:
    """Parse one YAML document, keeping lines.

    Args:
        text: the document.
        file: the file name used in problems.
        parser: the composer (`YamlParser`).
        limits: what the document may hold (`YamlLimits`; the defaults when None).

    Returns:
        The root node (None for an empty document, a syntax error or a document beyond the
        limits) and the problems found: a syntax error or a crossed limit (then the root is
        None), duplicate keys, keys that are not names, recursive aliases, unknown tags.

    Raises:
        ScenarioError: ``parser="libyaml"`` and PyYAML was built without libyaml, or an unknown
            parser.
    """
    limits = limits or YamlLimits()
    if len(text) > limits.max_bytes:
        return None, [Problem(file, None, "", f"too large: {len(text):,} characters, more than "
                              f"the {limits.max_bytes:,} allowed (max_bytes)")]
    composers = [yaml_loader(parser)]
    if composers[0] is not yaml.SafeLoader:  # on an error, libyaml stops at the same line, but
        composers.append(yaml.SafeLoader)  # PyYAML's words also say what it found there
    for composer in composers:
        loader = None
        try:
            if "*" in text:  # an alias may expand: count what the document would hold first
                beyond = _beyond_limits(yaml.parse(text, Loader=composer), file, limits)
                if beyond is not None:
                    return None, [beyond]
            loader = composer(text)  # the pure-Python reader refuses a NUL byte right here
            root = loader.get_single_node()
            break
        except yaml.YAMLError as error:
            failure = error
        except RecursionError:  # the pure-Python composer, nested deeper than ~490 levels:
            located = _beyond_limits(yaml.parse(text, Loader=yaml.SafeLoader), file, limits)
            return None, [located or Problem(file, None, "", _beyond(_too_deep(limits)))]
        finally:
            if loader is not None:
                loader.dispose()
    else:
        return None, [_syntax_error(failure, file, text)]
    if root is None:
        return None, []
    converter = _Converter(file, limits.max_depth)
    try:
        return converter.convert(root, ""), converter.problems
    except _TooDeep as deep:
        return None, [Problem(file, deep.line, "", _beyond(_too_deep(limits)))]


class _TooDeep(Exception):
    """The conversion went deeper than ``max_depth`` (at ``line``): stop it, report once."""

    def __init__(self, line: int) -> None:
        super().__init__(line)
        self.line = line


def _too_deep(limits: YamlLimits) -> str:
    return f"nested deeper than {limits.max_depth} levels (max_depth)"


def _beyond(reason: str) -> str:
    return f"YAML document beyond the loader's limits: {reason}"


def _beyond_limits(events: Iterable[Event], file: str, limits: YamlLimits) -> Problem | None:
    """The first limit the document crosses, found from its parser events (iteratively: no
    recursion, nothing composed), or None. Only run when the text may hold an alias (a ``*``):
    without one, the composed document is as large as the file, and the conversion checks
    the depth itself (the pass costs a third of composing a 10,000-object scenario).

    The expanded size of an anchored node is known when its last event has passed, which is
    before any alias can refer to it (YAML has no forward references; an alias to a node still
    open is recursive, counted as one node here and reported by the conversion).
    """
    depth = aliases = nodes = 0
    expanded: dict[str, int] = {}
    open_anchors: list[tuple[str | None, int]] = []
    for event in events:
        if isinstance(event, CollectionStartEvent):
            depth += 1
            if depth > limits.max_depth:
                return _limit(file, event, _too_deep(limits))
            open_anchors.append((event.anchor, nodes))
            nodes += 1
        elif isinstance(event, CollectionEndEvent):
            depth -= 1
            anchor, start = open_anchors.pop()
            if anchor is not None:
                expanded[anchor] = nodes - start
        elif isinstance(event, AliasEvent):
            aliases += 1
            if aliases > limits.max_aliases:
                return _limit(file, event, f"more than {limits.max_aliases:,} aliases "
                              "(max_aliases)")
            nodes += expanded.get(event.anchor or "", 1)
        elif isinstance(event, ScalarEvent):
            nodes += 1
            if event.anchor is not None:
                expanded[event.anchor] = 1
        if nodes > limits.max_nodes:
            return _limit(file, event, f"more than {limits.max_nodes:,} values once its "
                          "aliases and merges are expanded (max_nodes; an alias bomb?)")
    return None


def _limit(file: str, event: Event, reason: str) -> Problem:
    line = event.start_mark.line + 1 if event.start_mark is not None else None
    return Problem(file, line, "", _beyond(reason))


def _syntax_error(error: yaml.YAMLError, file: str, text: str) -> Problem:
    if isinstance(error, yaml.reader.ReaderError):  # a character YAML does not allow (NUL...)
        line = text.count("\n", 0, error.position) + 1
        code = error.character if isinstance(error.character, int) else ord(error.character)
        return Problem(file, line, "", f"invalid YAML: the character {code:#06x} is not allowed "
                       "in a YAML file (a NUL byte or another control character)")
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

    def __init__(self, file: str, max_depth: int = YamlLimits.max_depth) -> None:
        self.file = file
        self.max_depth = max_depth
        self._depth = 0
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
        if self._depth >= self.max_depth:
            raise _TooDeep(line)
        self._active.add(id(node))
        self._depth += 1
        try:
            if isinstance(node, MappingNode):
                return self._mapping(node, path, line)
            return YList(
                tuple(self.convert(item, f"{path}[{i}]") for i, item in enumerate(node.value)),
                line,
            )
        finally:
            self._depth -= 1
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
        except ValueError as error:  # e.g. an integer of more than 4,300 digits
            reason = " ".join(str(error).split(";")[0].split())[:120]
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


__all__ = ["YAML_PARSERS", "YEntry", "YList", "YMap", "YNode", "YScalar", "YamlLimits",
           "YamlParser",
           "parse_yaml", "yaml_loader"]
