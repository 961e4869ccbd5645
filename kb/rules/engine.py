"""The closure of every agent's graph, maintained incrementally with truth maintenance.

For each agent graph G (the robot's, each human's) the engine keeps the closure of
static ∪ G under the rules (`kb.rules.program`), and the static graph's own closure. A triple
derived in G's context that is not already in the static graph or in G is *derived into G*:
Alice's derivations follow from her own facts and the static ones, never from the robot's or
Bob's (the graphs are never merged: merged, they are inconsistent by design).

Algorithm: semi-naive forward chaining for what is added, DRed (*delete and rederive*, Gupta,
Mumick & Subrahmanian 1993) for what is removed, both limited to what the changed triples
touch:

1. *over-delete*: every derived triple with a derivation that uses a removed triple (or an
   over-deleted one) is removed, joining against the graph as it was;
2. *rederive*: each over-deleted triple still derivable in one step from what is left comes
   back;
3. *insert*: the new asserted triples and the rederived ones are joined with the graph, one at
   a time, against everything present, until nothing new follows (each new combination of
   facts is found when its last fact arrives).

Recursive rules (symmetric, transitive, chains) are why DRed and not support counting: with a
symmetric property, ``A next to B`` and ``B next to A`` support each other, and counting would
keep both after the perceived one goes. Each derived triple keeps one derivation (`Support`:
the rule, the premises, the premises' time), for provenance; when it is re-derived another way,
the new derivation replaces it.

Only triples of *tracked* predicates (those rules read or write, or subscriptions watch) are
held here; an update that changes no tracked triple costs a set lookup per changed triple.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from typing import NamedTuple, TypeGuard

from rdflib import URIRef
from rdflib.term import Node

from kb.rules.index import Triple, TripleIndex
from kb.rules.program import Binding, Program, Source, Step, bind, instantiate, join, passes
from ontology.rules.model import Rule

Pair = tuple[URIRef, URIRef]
"""(predicate, object) of a derived triple: agents' graphs relate individuals, so both IRIs."""
IriTriple = tuple[URIRef, URIRef, URIRef]


def relates_individuals(triple: Triple) -> TypeGuard[IriTriple]:
    """Whether a triple's three terms are IRIs (what a rule may derive: a head whose variable
    is bound to a data value derives nothing)."""
    s, p, o = triple
    return isinstance(s, URIRef) and isinstance(p, URIRef) and isinstance(o, URIRef)


class Support(NamedTuple):
    """One derivation of a triple: by which rule, from which triples, as of when.

    ``step`` is the premises' time: the latest step at which one of them was asserted (0 for
    static facts), i.e. since when the conclusion holds. (A named tuple: one is made per
    derived triple, and a tuple is made several times faster than a frozen dataclass.)
    """

    rule: Rule
    premises: tuple[Triple, ...]
    step: int


class _View:
    """The facts one graph's rules see: the static closure and the graph's own closure."""

    __slots__ = ("static", "graph")

    def __init__(self, static: TripleIndex | None, graph: TripleIndex) -> None:
        self.static = static
        self.graph = graph

    def match(self, s: Node | None, p: Node, o: Node | None) -> Iterator[tuple[Node, Node]]:
        if self.static is not None:
            yield from self.static.match(s, p, o)
        yield from self.graph.match(s, p, o)

    def __contains__(self, triple: Triple) -> bool:
        return triple in self.graph or (self.static is not None and triple in self.static)


@dataclass
class _State:
    """One graph's closure: every tracked triple present, which are asserted, and why the
    others hold."""

    index: TripleIndex = field(default_factory=TripleIndex)
    base: dict[Triple, int] = field(default_factory=dict)  # asserted triple -> step
    derived: dict[Triple, Support] = field(default_factory=dict)  # derived-only triples
    by_subject: dict[URIRef, set[Pair]] = field(default_factory=dict)  # derived-only

    def set_derived(self, triple: IriTriple, support: Support) -> None:
        if triple not in self.derived:
            self.by_subject.setdefault(triple[0], set()).add((triple[1], triple[2]))
        self.derived[triple] = support

    def drop_derived(self, triple: Triple) -> None:
        if self.derived.pop(triple, None) is not None and relates_individuals(triple):
            pairs = self.by_subject[triple[0]]
            pairs.discard((triple[1], triple[2]))
            if not pairs:
                del self.by_subject[triple[0]]


@dataclass(frozen=True)
class Change:
    """What one update changed in one graph's closure.

    Attributes:
        added, removed: the triples that entered or left the graph (asserted or derived),
            net: a triple removed and derived again in the same update is in neither.
        subjects: the subjects whose derived-only triples changed (the knowledge base
            rewrites their stored triples), in a stable order.
    """

    added: tuple[Triple, ...] = ()
    removed: tuple[Triple, ...] = ()
    subjects: tuple[URIRef, ...] = ()


NO_CHANGE = Change()


class RuleEngine:
    """The closures of the static graph and of every agent graph under one `Program`.

    Args:
        program: the compiled rules.
        tracked: the predicates whose triples it holds (at least what the rules read and
            write); `track` adds more (a subscription's).
    """

    def __init__(self, program: Program, tracked: Iterable[URIRef] = ()) -> None:
        self.program = program
        self.tracked: set[URIRef] = set(program.reads | program.writes) | set(tracked)
        self._static = _State()
        self._graphs: dict[URIRef, _State] = {}

    # ------------------------------------------------------------------ state
    def graphs(self) -> list[URIRef]:
        """The agent graphs loaded so far."""
        return list(self._graphs)

    def derived(self, graph: URIRef, subject: URIRef) -> frozenset[Pair]:
        """The (predicate, object) pairs derived about a subject in a graph and not asserted."""
        state = self._graphs.get(graph)
        pairs = state.by_subject.get(subject) if state is not None else None
        return frozenset(pairs) if pairs else frozenset()

    def derived_subjects(self, graph: URIRef) -> list[URIRef]:
        """The subjects with derived-only triples in a graph, sorted."""
        state = self._graphs.get(graph)
        return sorted(state.by_subject) if state is not None else []

    def support(self, graph: URIRef, triple: Triple) -> Support | None:
        """Why a derived-only triple holds in a graph (None: asserted, or absent)."""
        state = self._graphs.get(graph)
        return state.derived.get(triple) if state is not None else None

    def inferences(self, graph: URIRef) -> list[tuple[Triple, Support]]:
        """Every derived-only triple of a graph with its derivation, sorted."""
        state = self._graphs.get(graph)
        if state is None:
            return []
        return sorted(state.derived.items(), key=lambda item: item[0])

    def holds(self, graph: URIRef, triple: Triple) -> bool:
        """Whether a tracked triple is in the graph's closure (asserted, derived or static)."""
        return triple in self._view(graph)

    def view(self, graph: URIRef) -> _View:
        """The facts of one graph together with the static ones (for subscriptions)."""
        return self._view(graph)

    def _view(self, graph: URIRef) -> _View:
        return _View(self._static.index, self._graphs[graph].index)

    # ------------------------------------------------------------------ loading
    def load_static(self, triples: Iterable[Triple]) -> list[Triple]:
        """Starts the static closure from these triples; returns what it derives (to write)."""
        self._static = _State()
        return self._assert(self._static, _View(None, self._static.index), triples, 0)[0]

    def load_graph(self, graph: URIRef, asserted: Iterable[tuple[Triple, int]]) -> list[Triple]:
        """(Re)starts a graph's closure from its asserted triples and their steps; returns
        what it derives."""
        state = self._graphs[graph] = _State()
        view = self._view(graph)
        seeds = []
        for triple, step in asserted:
            if triple[1] in self.tracked and triple not in state.base:
                state.base[triple] = step
                if state.index.add(triple):
                    seeds.append(triple)
        return self._insert(state, view, seeds)

    def track(self, predicates: Iterable[URIRef], static: Iterable[Triple],
              graphs: Iterable[tuple[URIRef, Iterable[tuple[Triple, int]]]]) -> None:
        """Holds the triples of more predicates (a subscription's): their static triples and
        each graph's asserted ones (with their steps). No rule reads or writes a predicate
        that was not held, so nothing follows from them: they are only indexed."""
        new = set(predicates) - self.tracked
        if not new:
            return
        self.tracked |= new
        for triple in static:
            if triple[1] in new and self._static.index.add(triple):
                self._static.base[triple] = 0
        for graph, asserted in graphs:
            state = self._graphs[graph]
            for triple, step in asserted:
                if triple[1] in new and state.index.add(triple):
                    state.base[triple] = step

    # ------------------------------------------------------------------ updates
    def add_static(self, groups: Iterable[Iterable[Triple]]
                   ) -> tuple[list[Triple], dict[URIRef, Change]]:
        """New static triples (declared individuals), in groups (one per declaration): what
        the static closure derives from them (to write into the static graph), and what each
        agent graph derives. Each group is closed, in the static graph and then in every
        agent's graph, before the next one arrives: the same closure, derivations and order
        as adding the groups one call after another."""
        static_state, program = self._static, self.program
        static_view = _View(None, static_state.index)
        derived: list[Triple] = []
        added: dict[URIRef, list[Triple]] = {}
        for triples in groups:
            found, seeds = self._assert(static_state, static_view, triples, 0)
            derived += found
            # a one-atom rule's conclusions from a static triple are static: only the rules
            # that join it with other facts can derive something in an agent's graph
            seeds = [t for t in seeds if any(e.direct is None for e in program.triggers(t))]
            if seeds:
                for graph, state in self._graphs.items():
                    new = self._insert(state, self._view(graph), [], extra=seeds)
                    if new:
                        added.setdefault(graph, []).extend(new)
        changes = {graph: Change(tuple(new), (), _subjects(new)) for graph, new in added.items()}
        return derived, changes

    def update(self, graph: URIRef, added: Iterable[Triple], removed: Iterable[Triple],
               step: int) -> Change:
        """Asserted triples of one graph changed: maintains its closure (DRed) and returns
        the net change."""
        state = self._graphs[graph]
        view = self._view(graph)
        tracked, base = self.tracked, state.base
        gone_base = [t for t in removed if t[1] in tracked and t in base]
        new_base = [t for t in added if t[1] in tracked and t not in base]
        if not gone_base and not new_base:
            return NO_CHANGE
        for triple in gone_base:
            del base[triple]
        gone = self._overdelete(state, view, gone_base) if gone_base else set()
        for triple in gone:
            state.index.remove(triple)
            state.drop_derived(triple)
        back = self._rederive(state, view, gone) if gone else []
        seeds = list(back)
        for triple in new_base:
            base[triple] = step
            if state.index.add(triple):
                seeds.append(triple)
            else:  # it was derived: now it is asserted too
                state.drop_derived(triple)
        new = self._insert(state, view, seeds)
        index = state.index
        removed_net = tuple(_ordered([t for t in gone if t not in index]))
        added_net = tuple(t for t in [*seeds, *new] if t not in gone)
        touched = [*gone, *new, *new_base, *gone_base]
        return Change(added_net, removed_net, _subjects(touched))

    # ------------------------------------------------------------------ the three phases
    def _assert(self, state: _State, view: _View, triples: Iterable[Triple], step: int
                ) -> tuple[list[Triple], list[Triple]]:
        seeds = []
        for triple in triples:
            if triple[1] in self.tracked and triple not in state.base:
                state.base[triple] = step
                if state.index.add(triple):
                    seeds.append(triple)
                else:
                    state.drop_derived(triple)
        derived = self._insert(state, view, seeds)
        return derived, seeds + derived

    def _time(self, state: _State, triple: Triple) -> int:
        step = state.base.get(triple)
        if step is not None:
            return step
        support = state.derived.get(triple)
        return support.step if support is not None else 0

    def _insert(self, state: _State, view: _View, seeds: list[Triple],
                extra: Iterable[Triple] = ()) -> list[Triple]:
        """Semi-naive insertion: joins each new triple (the seeds, then what follows) with
        everything present; ``extra`` are new static triples seen by this graph's rules."""
        program, index = self.program, state.index
        new: list[Triple] = []
        queue = list(seeds)
        static = list(extra)
        while queue or static:
            from_static = not queue
            fact = static.pop() if from_static else queue.pop()
            for entry in program.triggers(fact):
                if entry.direct is not None:  # a one-atom rule: no join
                    if from_static:
                        continue  # what it concludes from a static triple is static
                    step = -1
                    for head in _heads(entry.direct, fact):
                        if head in view or not relates_individuals(head):
                            continue
                        if step < 0:
                            step = self._time(state, fact)
                        index.add(head)
                        state.set_derived(head, Support(entry.rule, (fact,), step))
                        new.append(head)
                        queue.append(head)
                    continue
                rule = entry.rule
                for binding in _firings(entry, fact, view):
                    for atom in rule.head:
                        head = instantiate(atom, binding)
                        if head in view or not relates_individuals(head):
                            continue
                        premises = tuple(instantiate(a, binding) for a in rule.body)
                        step = max(self._time(state, p) for p in premises)
                        index.add(head)
                        state.set_derived(head, Support(rule, premises, step))
                        new.append(head)
                        queue.append(head)
        return new

    def _overdelete(self, state: _State, view: _View, removed: list[Triple]) -> set[Triple]:
        """Every triple with a derivation through a removed one (joined before removal)."""
        program, index, base = self.program, state.index, state.base
        gone = set(removed)
        queue = list(removed)
        while queue:
            fact = queue.pop()
            for entry in program.triggers(fact):
                if entry.direct is not None:  # a one-atom rule: no join
                    for head in _heads(entry.direct, fact):
                        if head in gone or head in base or head not in index:
                            continue
                        gone.add(head)
                        queue.append(head)
                    continue
                for binding in _firings(entry, fact, view):
                    for atom in entry.rule.head:
                        head = instantiate(atom, binding)
                        if head in gone or head in base or head not in index:
                            continue
                        gone.add(head)
                        queue.append(head)
        return gone

    def _rederive(self, state: _State, view: _View, gone: set[Triple]) -> list[Triple]:
        """The over-deleted triples still derivable in one step from what is left."""
        back: list[Triple] = []
        for triple in _ordered(list(gone)):
            support = self._derivation(state, view, triple)
            if support is not None and relates_individuals(triple):
                state.index.add(triple)
                state.set_derived(triple, support)
                back.append(triple)
        return back

    def _derivation(self, state: _State, view: _View, triple: Triple) -> Support | None:
        for entry in self.program.producers(triple):
            rule = entry.rule
            if entry.direct is not None:  # one premise, one membership test (no join)
                for premise in _heads(entry.direct, triple):
                    if premise != triple and premise in view:
                        return Support(rule, (premise,), self._time(state, premise))
                continue
            for binding in _firings(entry, triple, view):
                premises = tuple(instantiate(a, binding) for a in rule.body)
                if triple in premises:
                    continue  # a triple never supports itself
                return Support(rule, premises, max(self._time(state, p) for p in premises))
        return None


def _firings(entry: Step, triple: Triple, view: _View) -> Iterator[Binding]:
    """The bindings under which ``entry``'s rule fires with ``triple`` as its bound atom: the
    rest of its body joined with ``view``, its comparisons passed. Insertion, over-deletion
    and re-derivation all walk these."""
    start = bind(entry.bound, triple)
    if start is None:
        return
    tests = entry.rule.tests
    for binding in join(entry.rest, start, view):
        if not tests or passes(tests, binding):
            yield binding


def _heads(direct: tuple[tuple[Source, URIRef, Source], ...], fact: Triple) -> Iterator[Triple]:
    """The conclusions of a one-atom rule (`Step.direct`) from the triple it matched."""
    for s, p, o in direct:
        yield (fact[s] if isinstance(s, int) else s, p, fact[o] if isinstance(o, int) else o)


def _ordered(triples: list[Triple]) -> list[Triple]:
    """The triples sorted as ``sorted`` sorts them; when every term is an IRI (an agent
    graph's triples), by their text instead, in C: rdflib orders two IRIs by their text, so
    the order is the same, without its Python-level ``__eq__``/``__lt__`` per comparison."""
    if len(triples) > 1:
        if all(type(s) is URIRef and type(p) is URIRef and type(o) is URIRef
               for s, p, o in triples):
            triples.sort(key=_text)
        else:
            triples.sort()
    return triples


def _text(triple: Triple) -> tuple[str, str, str]:
    return str(triple[0]), str(triple[1]), str(triple[2])


def _subjects(triples: Iterable[Triple]) -> tuple[URIRef, ...]:
    # key=str: the order of URIRef's own comparison, without its Python-level __lt__
    return tuple(sorted({t[0] for t in triples if isinstance(t[0], URIRef)}, key=str))
