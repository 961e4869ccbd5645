"""The triples a rule engine joins over, indexed three ways.

A rule's patterns have an IRI predicate and a subject and object that are bound or not, so
three hash indexes answer every lookup in one step: (subject, predicate) -> objects,
(predicate, object) -> subjects, predicate -> (subject, object) pairs.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from typing import TypeVar

from rdflib.term import Node

Triple = tuple[Node, Node, Node]
K = TypeVar("K")
V = TypeVar("V")
_EMPTY: frozenset[Node] = frozenset()
_NO_PAIRS: frozenset[tuple[Node, Node]] = frozenset()


class TripleIndex:
    """A set of triples with lookups by any bound positions."""

    __slots__ = ("_sp", "_po", "_p")

    def __init__(self, triples: Iterable[Triple] = ()) -> None:
        self._sp: dict[tuple[Node, Node], set[Node]] = {}
        self._po: dict[tuple[Node, Node], set[Node]] = {}
        self._p: dict[Node, set[tuple[Node, Node]]] = {}
        for triple in triples:
            self.add(triple)

    def __contains__(self, triple: Triple) -> bool:
        s, p, o = triple
        objects = self._sp.get((s, p))
        return objects is not None and o in objects

    def __len__(self) -> int:
        return sum(len(pairs) for pairs in self._p.values())

    def __iter__(self) -> Iterator[Triple]:
        for p, pairs in self._p.items():
            for s, o in pairs:
                yield s, p, o

    def add(self, triple: Triple) -> bool:
        """Adds a triple; False when it was there already."""
        s, p, o = triple
        objects = self._sp.get((s, p))
        if objects is None:
            objects = self._sp[(s, p)] = set()
        elif o in objects:
            return False
        objects.add(o)
        self._po.setdefault((p, o), set()).add(s)
        self._p.setdefault(p, set()).add((s, o))
        return True

    def remove(self, triple: Triple) -> bool:
        """Removes a triple; False when it was not there."""
        s, p, o = triple
        objects = self._sp.get((s, p))
        if objects is None or o not in objects:
            return False
        _discard(self._sp, (s, p), o)
        _discard(self._po, (p, o), s)
        _discard(self._p, p, (s, o))
        return True

    def objects(self, s: Node, p: Node) -> Iterable[Node]:
        """Objects of (s, p, ?)."""
        return self._sp.get((s, p), _EMPTY)

    def subjects(self, p: Node, o: Node) -> Iterable[Node]:
        """Subjects of (?, p, o)."""
        return self._po.get((p, o), _EMPTY)

    def pairs(self, p: Node) -> Iterable[tuple[Node, Node]]:
        """(subject, object) of every triple with predicate p."""
        return self._p.get(p, _NO_PAIRS)

    def match(self, s: Node | None, p: Node, o: Node | None) -> Iterator[tuple[Node, Node]]:
        """(subject, object) of the triples matching the pattern (None: unbound)."""
        if s is not None:
            if o is not None:
                if (s, p, o) in self:
                    yield s, o
                return
            for found in list(self.objects(s, p)):
                yield s, found
        elif o is not None:
            for found in list(self.subjects(p, o)):
                yield found, o
        else:
            yield from list(self.pairs(p))


def _discard(index: dict[K, set[V]], key: K, value: V) -> None:
    values = index[key]
    values.discard(value)
    if not values:
        del index[key]
