"""What the knowledge base's writes need from the rule engine: asserted vs derived per subject.

The store holds, per graph and subject, what was asserted (perceived, told, injected, the
robot's facts, withdrawal markers) together with what the rules derive from it; the KB's
`kb.updates.GraphMirror` mirrors that union. `Derivations` keeps the asserted part apart and
the engine (`kb.rules.engine`) the derived part, so an update of a subject's asserted facts
becomes: the asserted triples that changed go to the engine, which returns what else changed
(in that subject and in others, e.g. the table an inverse rule makes "support" the book), and
the stored pairs of every changed subject are asserted ∪ derived.

A derived triple whose predicate could also be asserted (a domain relation, e.g. the reverse of
a symmetric ``isNextTo``) is marked in the provenance graph by a reified statement
(``rdf:subject``/``rdf:predicate``/``rdf:object``), so that reopening the store tells it from
an asserted one; derived triples of other predicates need no mark (nothing asserts them).
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable, Mapping
from dataclasses import dataclass

from rdflib import RDF, URIRef

from kb.graphs import GRAPH_PROVENANCE
from kb.rules.engine import NO_CHANGE, Change, RuleEngine, Support
from kb.rules.index import Triple
from kb.stores import Quad
from ontology.vocabulary import BAHIS, GRAPH_STATIC

Pair = tuple[URIRef, URIRef]
MARK_PREFIX = "urn:bahis:inference:"


@dataclass(frozen=True)
class Plan:
    """The stored pairs of every subject one write changes (no digest yet), and the marks."""

    graph: URIRef
    stored: dict[URIRef, frozenset[Pair]]
    asserted: dict[URIRef, frozenset[Pair]]
    change: Change
    marks_removed: list[Quad]
    marks_added: list[Quad]


class Derivations:
    """The asserted facts of every graph, and the engine that derives the rest.

    Args:
        engine: the rule engine (its program and tracked predicates).
        assertable: predicates an update may assert (the domain's relations, withdrawal
            markers): derived triples of these are marked.
    """

    def __init__(self, engine: RuleEngine, assertable: frozenset[URIRef]) -> None:
        self.engine = engine
        self.assertable = assertable
        self._asserted: dict[URIRef, dict[URIRef, frozenset[Pair]]] = {}
        self._marked: dict[URIRef, dict[URIRef, frozenset[Pair]]] = {}

    def asserted(self, graph: URIRef, subject: URIRef) -> frozenset[Pair]:
        """What was asserted about a subject in a graph (no derived pairs, no digest)."""
        return self._asserted.get(graph, {}).get(subject, frozenset())

    def asserted_subjects(self, graph: URIRef) -> dict[URIRef, frozenset[Pair]]:
        """Every subject of a graph with its asserted pairs (a copy)."""
        return dict(self._asserted.get(graph, {}))

    def stored(self, graph: URIRef, subject: URIRef) -> frozenset[Pair]:
        """Asserted ∪ derived pairs of a subject: what the store should hold (no digest)."""
        derived = self.engine.derived(graph, subject)
        asserted = self.asserted(graph, subject)
        return asserted | derived if derived else asserted

    def load(self, graph: URIRef, asserted: Mapping[URIRef, frozenset[Pair]],
             steps: Mapping[URIRef, int]) -> None:
        """(Re)starts a graph from its asserted pairs (read back from the store), each subject's
        pairs asserted at ``steps[subject]`` (0 when absent)."""
        self._asserted[graph] = {s: p for s, p in asserted.items() if p}
        self.engine.load_graph(graph, ((
            (s, p, o), steps.get(s, 0)) for s, pairs in asserted.items() for p, o in pairs))
        marks = self._marked[graph] = {}
        for subject in self.engine.derived_subjects(graph):
            found = self._marks_of(graph, subject)
            if found:
                marks[subject] = found

    def plan(self, graph: URIRef, agent: URIRef, desired: Mapping[URIRef, frozenset[Pair]],
             step: int) -> Plan:
        """Replaces the asserted pairs of the listed subjects; maintains the closure.

        The engine is updated at once (the caller writes the plan in one transaction and then
        `commit`s it); subjects whose asserted pairs do not change cost one comparison.
        """
        asserted = self._asserted.setdefault(graph, {})
        tracked = self.engine.tracked
        added: list[Triple] = []
        removed: list[Triple] = []
        changed: dict[URIRef, frozenset[Pair]] = {}
        for subject, pairs in desired.items():
            old = asserted.get(subject, frozenset())
            if old == pairs:
                continue
            changed[subject] = pairs
            added += [(subject, p, o) for p, o in pairs - old if p in tracked]
            removed += [(subject, p, o) for p, o in old - pairs if p in tracked]
        change = self.engine.update(graph, added, removed, step) if added or removed \
            else NO_CHANGE
        stored: dict[URIRef, frozenset[Pair]] = {}
        for subject, pairs in changed.items():
            derived = self.engine.derived(graph, subject)
            stored[subject] = pairs | derived if derived else pairs
        marks_removed: list[Quad] = []
        marks_added: list[Quad] = []
        for subject in change.subjects:
            if subject not in stored:
                stored[subject] = asserted.get(subject, frozenset()) | \
                    self.engine.derived(graph, subject)
            self._remark(graph, agent, subject, marks_removed, marks_added)
        return Plan(graph, stored, changed, change, marks_removed, marks_added)

    def add_static(self, groups: Iterable[Iterable[Triple]], agents: Mapping[URIRef, URIRef]
                   ) -> tuple[list[Quad], list[Plan]]:
        """New static triples, in groups (one per declaration, `RuleEngine.add_static`): the
        static triples they derive (as quads to write) and, per agent graph (``agents``:
        graph -> agent IRI) whose closure grows, its plan."""
        derived, changes = self.engine.add_static(groups)
        quads: list[Quad] = [(s, p, o, GRAPH_STATIC) for s, p, o in derived
                             if isinstance(s, URIRef) and isinstance(p, URIRef)]
        plans = []
        for graph, change in changes.items():
            if not isinstance(graph, URIRef):
                continue
            asserted = self._asserted.get(graph, {})
            stored: dict[URIRef, frozenset[Pair]] = {}
            removed: list[Quad] = []
            added: list[Quad] = []
            for subject in change.subjects:
                stored[subject] = asserted.get(subject, frozenset()) | \
                    self.engine.derived(graph, subject)
                self._remark(graph, agents.get(graph, graph), subject, removed, added)
            plans.append(Plan(graph, stored, {}, change, removed, added))
        return quads, plans

    def commit(self, plan: Plan) -> None:
        """Records the asserted pairs of a plan once the store has applied it."""
        asserted = self._asserted.setdefault(plan.graph, {})
        for subject, pairs in plan.asserted.items():
            if pairs:
                asserted[subject] = pairs
            else:
                asserted.pop(subject, None)

    def support(self, graph: URIRef, triple: Triple) -> Support | None:
        """Why a derived triple holds (None: asserted or absent)."""
        return self.engine.support(graph, triple)

    def _marks_of(self, graph: URIRef, subject: URIRef) -> frozenset[Pair]:
        return frozenset(pair for pair in self.engine.derived(graph, subject)
                         if pair[0] in self.assertable)

    def _remark(self, graph: URIRef, agent: URIRef, subject: URIRef,
                removed: list[Quad], added: list[Quad]) -> None:
        marks = self._marked.setdefault(graph, {})
        old = marks.get(subject, frozenset())
        new = self._marks_of(graph, subject)
        if old == new:
            return
        for p, o in old - new:
            removed += mark_quads(graph, agent, (subject, p, o))
        for p, o in new - old:
            added += mark_quads(graph, agent, (subject, p, o))
        if new:
            marks[subject] = new
        else:
            marks.pop(subject, None)


def mark_quads(graph: URIRef, agent: URIRef, triple: Triple) -> list[Quad]:
    """The reified statement that ``triple`` is derived (not asserted) in ``graph``."""
    s, p, o = triple
    key = f"{graph} {s} {p} {o}".encode()
    node = URIRef(MARK_PREFIX + hashlib.blake2b(key, digest_size=16).hexdigest())
    g = GRAPH_PROVENANCE
    return [
        (node, RDF.type, BAHIS.Inference, g),
        (node, BAHIS.agent, agent, g),
        (node, RDF.subject, s, g),
        (node, RDF.predicate, p, g),
        (node, RDF.object, o, g),
    ]
