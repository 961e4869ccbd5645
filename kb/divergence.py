"""Where a human's beliefs differ from the robot's: one SPARQL query across the graphs.

Semantics (spec/interfaces.md): only subjects the human *holds a belief about* count (she has
a spatial fact or a withdrawal marker about it); an object she never perceived is not a
divergence. For a functional relation (``isOn``) the values differ: one row with both values,
None on the side that has none (a withdrawn belief has none). For a non-functional relation
(``isIn``: container and room) the sets differ: one row per value the other side lacks, the
other side None.

The query is a UNION of four branches (functional / non-functional relations x value on the
human's / on the robot's side) over all humans at once, each opened by a VALUES block (the
scope) that drives the evaluation. `DivergenceView` keeps the answers per (human, subject)
and re-asks only about what changed since (benchmarks/bench_kb.py measures both: the full
query, and the refresh after a change).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass

from rdflib import URIRef

from kb.queries import ROBOT, iri, values


@dataclass(frozen=True)
class Divergence:
    """One fact on which a human's belief differs from the robot's, in local names."""

    agent: str
    subject: str
    property: str
    robot_value: str | None
    agent_value: str | None

    def as_dict(self) -> dict[str, str | None]:
        """The JSON object of ``bahis divergence --json`` (spec/interfaces.md)."""
        return {
            "agent": self.agent,
            "subject": self.subject,
            "property": self.property,
            "robot_value": self.robot_value,
            "agent_value": self.agent_value,
        }

    def sort_key(self) -> tuple[str, str, str, str, str]:
        """Sort order with None first (dataclass ordering cannot compare None with str)."""
        return (
            self.agent,
            self.subject,
            self.property,
            self.robot_value or "",
            self.agent_value or "",
        )


@dataclass(frozen=True)
class Scope:
    """Which humans (and which of their subjects) a divergence query compares.

    Every branch opens with one VALUES block binding ``?g`` (and ``?s``) together with the
    relations ``?p`` of that branch: Oxigraph drives the evaluation from a single VALUES
    block, but joins two separate ones only after evaluating the triple pattern unbound (a
    full scan, measured 100x slower on a few subjects). A *bound* scope leaves ``?g`` and
    ``?s`` to the caller's initial bindings (rdflib: one fixed text, parsed once, evaluated
    per changed pair; rdflib takes ~0.1 s to parse a new divergence query).
    """

    graphs: tuple[URIRef, ...] = ()
    pairs: tuple[tuple[URIRef, URIRef], ...] = ()
    bound: bool = False

    @property
    def full(self) -> bool:
        """Whole graphs (True) or a few subjects (False)."""
        return not self.pairs and not self.bound

    def block(self, predicates: Iterable[URIRef]) -> str:
        """``VALUES (?g ?p) {...}``, ``VALUES (?g ?s ?p) {...}`` or ``VALUES ?p {...}``."""
        preds = [iri(p) for p in predicates]
        if self.bound:
            return f"VALUES ?p {{ {' '.join(preds)} }}"
        if self.full:
            rows = " ".join(f"({iri(g)} {p})" for g in self.graphs for p in preds)
            return f"VALUES (?g ?p) {{ {rows} }}"
        rows = " ".join(f"({iri(g)} {iri(s)} {p})" for g, s in self.pairs for p in preds)
        return f"VALUES (?g ?s ?p) {{ {rows} }}"


def graphs_scope(graphs: Iterable[URIRef]) -> Scope:
    """Every subject of these humans' graphs."""
    return Scope(graphs=tuple(graphs))


def pairs_scope(pairs: Iterable[tuple[URIRef, URIRef]]) -> Scope:
    """Only these ``(human graph, subject)`` pairs."""
    return Scope(pairs=tuple(pairs))


BOUND_SCOPE = Scope(bound=True)
"""One ``(?g, ?s)`` pair given as initial bindings."""


def divergence_query(
    scope: Scope,
    functional: Iterable[URIRef],
    non_functional: Iterable[URIRef],
    belief_predicates: Iterable[URIRef],
    hash_joins: bool = True,
) -> str:
    """SELECT ?g ?s ?p ?rv ?av: every divergence within ``scope``.

    Args:
        scope: `graphs_scope` (whole graphs) or `pairs_scope` (changed subjects only).
        functional: functional spatial relations.
        non_functional: the other spatial relations.
        belief_predicates: predicates whose presence means the human holds a belief about
            the subject (the spatial relations and ``bahis:withdrawnBelief``).
        hash_joins: whether the store evaluates MINUS and joins on subqueries by hashing
            (Oxigraph) rather than by scanning (rdflib, for which correlated EXISTS tests
            with bound variables are faster at any scope).

    The four branches: (FA) she has a functional value the robot lacks, with the robot's
    value if any; (FR) the robot has a functional value and she has none for that relation
    but holds a belief about the subject; (NR) a non-functional value of the robot's she
    lacks, same condition; (NA) a non-functional value of hers the robot lacks.

    Over whole graphs the set differences are MINUS (Oxigraph hashes them) and "holds a
    belief" is a join on the few survivors; over a few subjects every test is a correlated
    (NOT) EXISTS, since Oxigraph evaluates MINUS's right side in full (measured: 40 ms vs
    0.3 ms for 5 subjects among 1000 x 5 humans).
    """
    functional, non_functional = list(functional), list(non_functional)
    known = ", ".join(iri(k) for k in belief_predicates)
    branches = []
    for predicates, is_functional in ((functional, True), (non_functional, False)):
        if not predicates:
            continue
        block = scope.block(predicates)
        if scope.full and hash_joins:
            robot_has = f"MINUS {{ {values('p', predicates)} GRAPH {ROBOT} {{ ?s ?p ?av }} }}"
            # she lacks a value (functional: any value; non-functional: this one)
            lacked = "?x" if is_functional else "?rv"
            she_lacks = f"MINUS {{ {block} GRAPH ?g {{ ?s ?p {lacked} }} }}"
            robot_side = (
                "{ SELECT DISTINCT ?g ?s ?p ?rv WHERE { { SELECT ?g ?s ?p ?rv WHERE { "
                f"{block} GRAPH {ROBOT} {{ ?s ?p ?rv }} {she_lacks} }} }} "
                f"GRAPH ?g {{ ?s ?k ?ko }} FILTER(?k IN ({known})) }} }}"
            )
        else:
            robot_has = f"FILTER NOT EXISTS {{ GRAPH {ROBOT} {{ ?s ?p ?av }} }}"
            lacked = "?x" if is_functional else "?rv"
            robot_side = (
                f"{{ {block} GRAPH {ROBOT} {{ ?s ?p ?rv }} "
                f"FILTER NOT EXISTS {{ GRAPH ?g {{ ?s ?p {lacked} }} }} "
                f"FILTER EXISTS {{ GRAPH ?g {{ ?s ?k ?ko }} FILTER(?k IN ({known})) }} }}"
            )
        with_robot_value = f" OPTIONAL {{ GRAPH {ROBOT} {{ ?s ?p ?rv }} }}" if is_functional else ""
        branches.append(f"{{ {block} GRAPH ?g {{ ?s ?p ?av }} {robot_has}{with_robot_value} }}")
        branches.append(robot_side)
    if not branches:
        return "SELECT ?g ?s ?p ?rv ?av WHERE { FILTER(false) }"
    return f"SELECT ?g ?s ?p ?rv ?av WHERE {{ {' UNION '.join(branches)} }}"


class DivergenceView:
    """The divergences of each human, kept per subject and refreshed for what changed.

    Every write goes through the knowledge base, so it knows which subjects changed in
    which graph: a change of the robot's facts about S dirties S for every human, a change
    of a human's belief about S dirties S for her. `KnowledgeBase.divergences` then runs one
    query for the dirty ``(human, subject)`` pairs of all humans (and one full query for the
    humans not computed yet) instead of comparing every fact again: on every dialogue turn
    the cost is that of what changed, not of the size of the world.

    Args:
        convert: turns a result row ``(g, s, p, rv, av)`` into a `Divergence`.
        max_pairs: above this many dirty subjects of one human, recompute her in full.
    """

    def __init__(
        self, convert: Callable[[tuple[str | None, ...]], Divergence], max_pairs: int = 256
    ) -> None:
        self._convert = convert
        self._max_pairs = max_pairs
        # graph -> subject IRI -> its divergences, sorted
        self._rows: dict[URIRef, dict[URIRef, list[Divergence]]] = {}
        self._dirty: dict[URIRef, set[URIRef]] = {}
        # graph -> all its divergences in order (rebuilt only for graphs that changed)
        self._flat: dict[URIRef, list[Divergence]] = {}

    def reset(self) -> None:
        """Forgets everything (after an import or a reopen)."""
        self._rows.clear()
        self._dirty.clear()
        self._flat.clear()

    def touch(self, graph: URIRef, subjects: Iterable[URIRef]) -> None:
        """A human's beliefs about ``subjects`` changed."""
        if graph in self._rows:
            self._dirty[graph].update(subjects)

    def touch_all(self, subjects: Iterable[URIRef]) -> None:
        """The robot's facts about ``subjects`` changed: dirty for every human."""
        subjects = list(subjects)
        for graph in self._rows:
            self._dirty[graph].update(subjects)

    def plan(self, graphs: Iterable[URIRef]) -> tuple[list[URIRef], list[tuple[URIRef, URIRef]]]:
        """``(graphs to compute in full, dirty (graph, subject) pairs to recompute)``."""
        full, pairs = [], []
        for graph in graphs:
            dirty = self._dirty.get(graph)
            if graph not in self._rows or len(dirty or ()) > self._max_pairs:
                full.append(graph)
            elif dirty:
                pairs += [(graph, s) for s in sorted(dirty)]
        return full, pairs

    def _group(self, rows: Iterable[tuple[str | None, ...]]) -> dict[URIRef, dict[URIRef, list]]:
        grouped: dict[URIRef, dict[URIRef, list[Divergence]]] = {}
        for row in rows:
            by_subject = grouped.setdefault(URIRef(row[0] or ""), {})
            by_subject.setdefault(URIRef(row[1] or ""), []).append(self._convert(row))
        for by_subject in grouped.values():
            for found in by_subject.values():
                found.sort(key=Divergence.sort_key)
        return grouped

    def store_full(self, graphs: Iterable[URIRef], rows: Iterable[tuple[str | None, ...]]) -> None:
        """Results of a full query over ``graphs``."""
        grouped = self._group(rows)
        for graph in graphs:
            self._rows[graph] = grouped.get(graph, {})
            self._dirty[graph] = set()
            self._flat.pop(graph, None)

    def store_pairs(
        self, pairs: Iterable[tuple[URIRef, URIRef]], rows: Iterable[tuple[str | None, ...]]
    ) -> None:
        """Results of a query over dirty pairs: replaces those pairs' rows."""
        for graph, subject in pairs:
            self._rows[graph].pop(subject, None)
            self._dirty[graph].discard(subject)
            self._flat.pop(graph, None)
        for graph, by_subject in self._group(rows).items():
            self._rows[graph].update(by_subject)

    def divergences(self, graphs: Iterable[URIRef]) -> list[Divergence]:
        """Every stored divergence of these graphs (given in agent order), sorted.

        Each graph's list is kept in (subject, property, values) order and rebuilt only when
        that graph changed, so concatenating them is the sorted answer.
        """
        result: list[Divergence] = []
        for graph in graphs:
            flat = self._flat.get(graph)
            if flat is None:
                by_subject = self._rows[graph]
                order = sorted(by_subject, key=lambda s: by_subject[s][0].subject)
                flat = self._flat[graph] = [d for s in order for d in by_subject[s]]
            result += flat
        return result
