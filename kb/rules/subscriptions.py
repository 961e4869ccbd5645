"""Subscriptions: patterns watched over agents' graphs, fired by what each update changed.

A subscription is a basic graph pattern (triple patterns with ``?variables``, and comparisons)
evaluated against one agent's graph together with the static graph, asserted and derived facts
alike. It is evaluated incrementally, from the update's net change (`kb.rules.engine.Change`):

- the *new* solutions are those that use an added triple: each added triple is bound to each
  pattern atom it can match, and the other atoms are joined against the graph as it is now;
- the *vanished* solutions are those that used a removed triple, joined against the graph as
  it was (the current one without what was added, with what was removed).

A solution binds every variable of the pattern, so it names all its triples: one that uses an
added triple was not there before, one that used a removed triple is not there any more, and
nothing else changed. An update that changes no triple of the pattern's predicates costs one
set intersection per subscription.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from typing import Literal

from rdflib import URIRef
from rdflib.term import Node

from kb.rules.engine import Change
from kb.rules.index import Triple, TripleIndex
from kb.rules.program import Binding, Facts, bind, join, passes
from ontology.rules.model import Atom, Test

On = Literal["added", "removed", "both"]
"""Which solutions a subscription receives: new ones, vanished ones, or both."""

LOG = logging.getLogger("kb.subscriptions")


@dataclass(frozen=True)
class Event:
    """What one update changed for one subscription in one agent's graph.

    Attributes:
        subscription: the id `KnowledgeBase.subscribe` returned.
        agent: whose graph.
        step: the update's step.
        added: the new solutions (variable -> local name, IRI or literal), sorted.
        removed: the solutions that vanished, sorted.
    """

    subscription: int
    agent: str
    step: int
    added: tuple[dict[str, str | None], ...] = ()
    removed: tuple[dict[str, str | None], ...] = ()

    def as_dict(self) -> dict[str, object]:
        """The JSON object ``bahis watch --json`` prints."""
        return {"time": self.step, "agent": self.agent, "added": list(self.added),
                "removed": list(self.removed)}


Callback = Callable[[Event], None]


@dataclass
class Subscription:
    """One subscription: a pattern (or the built-in divergence watch), where, what, to whom."""

    id: int
    atoms: tuple[Atom, ...]
    tests: tuple[Test, ...]
    callback: Callback
    graphs: frozenset[URIRef] | None
    on: On
    text: str
    errors: int = 0
    predicates: frozenset[URIRef] = field(init=False)

    def __post_init__(self) -> None:
        self.predicates = frozenset(a.predicate for a in self.atoms)

    def watches(self, graph: URIRef) -> bool:
        """Whether it is evaluated in this graph."""
        return self.graphs is None or graph in self.graphs


class _Before:
    """The facts of a graph as they were before an update: now, minus added, plus removed."""

    __slots__ = ("now", "added", "removed")

    def __init__(self, now: Facts, added: Iterable[Triple], removed: Iterable[Triple]) -> None:
        self.now = now
        self.added = set(added)
        self.removed = TripleIndex(removed)

    def match(self, s: Node | None, p: Node, o: Node | None) -> Iterator[tuple[Node, Node]]:
        added = self.added
        for found in self.now.match(s, p, o):
            if (found[0], p, found[1]) not in added:
                yield found
        yield from self.removed.match(s, p, o)

    def __contains__(self, triple: Triple) -> bool:
        return (triple in self.now and triple not in self.added) or triple in self.removed


def solutions_using(atoms: tuple[Atom, ...], tests: tuple[Test, ...], triples: Iterable[Triple],
                    facts: Facts) -> list[Binding]:
    """The solutions of a pattern in ``facts`` that use at least one of ``triples``."""
    found: dict[frozenset[tuple[str, Node]], Binding] = {}
    for triple in triples:
        for i, atom in enumerate(atoms):
            start = bind(atom, triple)
            if start is None:
                continue
            rest = atoms[:i] + atoms[i + 1:]
            for binding in join(rest, start, facts):
                if not tests or passes(tests, binding):
                    found.setdefault(frozenset(binding.items()), binding)
    return list(found.values())


def all_solutions(atoms: tuple[Atom, ...], tests: tuple[Test, ...], facts: Facts
                  ) -> list[Binding]:
    """Every solution of a pattern in ``facts``."""
    if not atoms:
        return []
    found: dict[frozenset[tuple[str, Node]], Binding] = {}
    for binding in join(atoms, {}, facts):
        if not tests or passes(tests, binding):
            found.setdefault(frozenset(binding.items()), binding)
    return list(found.values())


def changed_solutions(subscription: Subscription, change: Change, now: Facts
                      ) -> tuple[list[Binding], list[Binding]]:
    """The (new, vanished) solutions of a subscription after one change of one graph."""
    predicates = subscription.predicates
    added = [t for t in change.added if t[1] in predicates]
    removed = [t for t in change.removed if t[1] in predicates]
    new: list[Binding] = []
    gone: list[Binding] = []
    if added and subscription.on != "removed":
        new = solutions_using(subscription.atoms, subscription.tests, added, now)
    if removed and subscription.on != "added":
        before = _Before(now, change.added, change.removed)
        gone = solutions_using(subscription.atoms, subscription.tests, removed, before)
    return new, gone


def deliver(subscription: Subscription, event: Event) -> None:
    """Calls the subscriber; an exception is logged and counted, never raised: one broken
    subscriber neither undoes the update (already committed) nor starves the others."""
    try:
        subscription.callback(event)
    except Exception:  # the boundary: any subscriber error stays with the subscriber
        subscription.errors += 1
        LOG.exception("subscription %d (%s) raised on an event of %s", subscription.id,
                      subscription.text, event.agent)


Render = Callable[[Node], str]


class Hub:
    """Every subscription of a knowledge base, and the events waiting to be delivered.

    Events are collected while the knowledge base writes (under its lock) and delivered
    after the write (`take`, then `deliver` each), outside the lock, in the order they
    happened: a callback may query the knowledge base, or write to it (its own events
    follow).
    """

    def __init__(self) -> None:
        self._subscriptions: dict[int, Subscription] = {}
        self._next = 1
        self._pending: list[tuple[Subscription, Event]] = []
        self.divergence: dict[int, dict[str, set[tuple[str, str, str, str | None, str | None]]]] \
            = {}

    def __bool__(self) -> bool:
        return bool(self._subscriptions)

    def add(self, atoms: tuple[Atom, ...], tests: tuple[Test, ...], callback: Callback,
            graphs: frozenset[URIRef] | None, on: On, text: str) -> Subscription:
        """A new subscription (its id is the next number)."""
        subscription = Subscription(self._next, atoms, tests, callback, graphs, on, text)
        self._subscriptions[subscription.id] = subscription
        self._next += 1
        return subscription

    def remove(self, subscription: int) -> bool:
        """Drops a subscription; False when there is none with that id."""
        self.divergence.pop(subscription, None)
        return self._subscriptions.pop(subscription, None) is not None

    def get(self, subscription: int) -> Subscription | None:
        """The subscription with that id, if any."""
        return self._subscriptions.get(subscription)

    def ids(self) -> list[int]:
        """The ids of the current subscriptions."""
        return sorted(self._subscriptions)

    def patterns(self) -> list[Subscription]:
        """The pattern subscriptions (not the divergence ones)."""
        return [s for s in self._subscriptions.values() if s.id not in self.divergence]

    def queue(self, subscription: Subscription, event: Event) -> None:
        """An event to deliver at the next `flush`."""
        if event.added or event.removed:
            self._pending.append((subscription, event))

    def collect(self, graph: URIRef, agent: str, change: Change, step: int, now: Facts,
                render: Render) -> None:
        """Queues the events of one graph's change for every pattern subscription on it."""
        if not change.added and not change.removed:
            return
        touched = {t[1] for t in change.added} | {t[1] for t in change.removed}
        for subscription in self.patterns():
            if not subscription.watches(graph) or not (subscription.predicates & touched):
                continue
            new, gone = changed_solutions(subscription, change, now)
            self.queue(subscription, Event(subscription.id, agent, step, rendered(new, render),
                                           rendered(gone, render)))

    def take(self) -> list[tuple[Subscription, Event]]:
        """The queued events, oldest first, to deliver (`deliver`) outside the KB's lock."""
        pending, self._pending = self._pending, []
        return pending


def rendered(bindings: list[Binding], render: Render) -> tuple[dict[str, str | None], ...]:
    """Solutions with their terms as names, in a stable order."""
    rows: list[dict[str, str | None]] = [
        {k: render(v) for k, v in sorted(b.items())} for b in bindings
    ]
    return tuple(sorted(rows, key=lambda row: [(k, v or "") for k, v in row.items()]))
