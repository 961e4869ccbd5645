"""Where a human's beliefs differ from the robot's: SPARQL across the graphs, then pairing.

Semantics (docs/beliefs.md): only subjects the human *holds a belief about* count (she has
a spatial fact or a withdrawal marker about it); an object she never perceived is not a
divergence. Per (human, subject, relation) the query computes the two set differences: the
robot's values she lacks and her values the robot lacks. `pair_values` then puts one value of
each side into one row where that is unambiguous:

- functional relation (``isOn``): each side has at most one unmatched value, so the values
  differ in one row, None on the side that has none (a withdrawn belief has none);
- non-functional relation (``isIn``: container and room; ``isNextTo``): a robot's value and
  one of hers pair when their landmarks are of the same kind (`landmark_category`: the core
  category of the landmark's class in the Domain) and that kind has exactly one unmatched
  value on each side, so "in the kitchen" pairs with "in the bedroom" and "in the cupboard"
  with "in the toy box". Anything else (two objects she believes it is next to, two the robot
  knows) stays one row per value with None on the other side: kinds do not say which goes
  with which.

The pairing is a documented post-processing of the SPARQL rows, not SPARQL: it needs "exactly
one of that kind on each side", i.e. GROUP BY/COUNT over the set differences joined to the
static graph, which would evaluate the differences a second time in the query, while in
Python it is one pass over the few divergent rows with the kinds the knowledge base already
mirrors from the static graph (`kb.names`). It runs per (human, subject), so the incremental
refresh of `DivergenceView` keeps it.

Two plans, one result (the tests compare the stores on random histories):

- Oxigraph (`digest_query`): the candidates are the (human, subject) pairs whose
  ``bahis:spatialDigest`` (`kb.updates.with_digest`: a hash of the subject's compared facts,
  written with the facts; its presence in her graph is also the "she holds a belief" marker)
  differs from the robot's: one hashed MINUS over one triple per pair. The two set
  differences are then computed per candidate in a ``LATERAL`` block, which Oxigraph
  evaluates with ``?g`` and ``?s`` bound (index lookups on the subject).
  Why: Oxigraph's cost grows with every quad a pattern produces, so any query that compares
  every fact of every human is slow at 1000 objects x 5 humans, whatever its form (MINUS,
  FILTER NOT EXISTS, OPTIONAL/!BOUND); comparing one digest per subject first, then only
  the candidates' facts, is several times faster. The measurements of each form are on the
  performance page (docs/performance.md, "Why the code is shaped as it is").
- rdflib memory (`reference_query`): the plain comparison of every fact (correlated
  FILTER NOT EXISTS, which rdflib's nested-loop evaluator runs fastest), with the known-subject
  test on the facts themselves. It ignores the digests, so comparing the stores checks them.
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Iterable
from dataclasses import dataclass

from kb.backend import Row
from kb.queries import ROBOT, iri, values
from ontology.domain import Kind

KIND_ORDER: tuple[Kind, ...] = (
    Kind.ROOM,
    Kind.CONTAINER,
    Kind.SUPPORT,
    Kind.FURNITURE,
    Kind.MOVABLE,
    Kind.HUMAN,
    Kind.ROBOT,
)
"""Core categories from the most to the least specific place: a box is a container before it
is furniture, a table a support before it is furniture."""


def landmark_category(kinds: Collection[Kind]) -> Kind | None:
    """The one core category a landmark is paired by: the first of `KIND_ORDER` it has."""
    return next((k for k in KIND_ORDER if k in kinds), None)


@dataclass(frozen=True)
class Divergence:
    """One fact on which a human's belief differs from the robot's, in local names."""

    agent: str
    subject: str
    property: str
    robot_value: str | None
    agent_value: str | None

    def as_dict(self) -> dict[str, str | None]:
        """The JSON object of ``bahis divergence --json`` (docs/cli.md)."""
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


def pair_values(
    agent: str,
    subject: str,
    differences: Iterable[tuple[str, str | None, str | None]],
    functional: Collection[str],
    category: Callable[[str], Kind | None],
) -> list[Divergence]:
    """The divergences of one (human, subject) from its set differences, sorted.

    Args:
        agent, subject: local names.
        differences: ``(relation, robot_value, agent_value)``, one value None: a value on
            one side that the other lacks (local names).
        functional: names of the functional relations (always paired: one value a side).
        category: the landmark's core category (`landmark_category`), None when unknown
            (never paired).
    """
    sides: dict[str, tuple[list[str], list[str]]] = {}
    for relation, robot_value, agent_value in differences:
        robot, hers = sides.get(relation) or sides.setdefault(relation, ([], []))
        if robot_value is not None:
            robot.append(robot_value)
        elif agent_value is not None:
            hers.append(agent_value)
    found: list[Divergence] = []
    for relation, (robot, hers) in sides.items():
        if robot and hers:
            if len(robot) == len(hers) == 1:
                if relation in functional or _same_kind(robot[0], hers[0], category):
                    found.append(Divergence(agent, subject, relation, robot[0], hers[0]))
                    continue
            elif relation not in functional:
                _pair_by_category(agent, subject, relation, robot, hers, category, found)
        found += [Divergence(agent, subject, relation, value, None) for value in robot]
        found += [Divergence(agent, subject, relation, None, value) for value in hers]
    if len(found) > 1:
        found.sort(key=Divergence.sort_key)
    return found


def _same_kind(a: str, b: str, category: Callable[[str], Kind | None]) -> bool:
    kind = category(a)
    return kind is not None and kind == category(b)


def _pair_by_category(
    agent: str,
    subject: str,
    relation: str,
    robot: list[str],
    hers: list[str],
    category: Callable[[str], Kind | None],
    found: list[Divergence],
) -> None:
    """Moves the values whose kind has exactly one value on each side into ``found``."""
    theirs_by = _by_category(hers, category)
    for kind, mine in _by_category(robot, category).items():
        theirs = theirs_by.get(kind, [])
        if kind is not None and len(mine) == len(theirs) == 1:
            found.append(Divergence(agent, subject, relation, mine[0], theirs[0]))
            robot.remove(mine[0])
            hers.remove(theirs[0])


def _by_category(
    names: list[str], category: Callable[[str], Kind | None]
) -> dict[Kind | None, list[str]]:
    grouped: dict[Kind | None, list[str]] = {}
    for name in names:
        grouped.setdefault(category(name), []).append(name)
    return grouped


def digest_query(
    digest: str,
    spatial: Iterable[str],
    graphs: Iterable[str] = (),
    pairs: Iterable[tuple[str, str]] = (),
    every_human: bool = False,
) -> str:
    """SELECT ?g ?s ?p ?rv ?av: the set differences, for Oxigraph (see the module docstring).

    Args:
        digest: the digest predicate (`kb.updates.DIGEST`).
        spatial: the spatial relations compared.
        graphs: the humans' graphs, every subject of theirs (the full query) ...
        pairs: ... or only these ``(human graph, subject)`` pairs (the refresh after changes).
        every_human: ``graphs`` are all the humans' graphs, i.e. every graph holding digests
            but the robot's: one scan of the digests then (faster than a VALUES block over
            the graphs).

    The digest test: over whole graphs a MINUS, hashed once over the robot's digests; over a
    few pairs a correlated FILTER NOT EXISTS, since Oxigraph evaluates MINUS's right side in
    full (two orders of magnitude slower for a few subjects). The set differences run in a
    LATERAL block per candidate pair, where a MINUS is evaluated with ``?g`` and ``?s``
    bound, i.e. one index lookup (FILTER NOT EXISTS and OPTIONAL/!BOUND were slower there;
    docs/performance.md has the figures).
    """
    d, relations = iri(digest), ", ".join(iri(p) for p in spatial)
    if not relations:
        return "SELECT ?g ?s ?p ?rv ?av WHERE { FILTER(false) }"
    pairs = list(pairs)
    if pairs:
        rows = " ".join(f"({iri(g)} {iri(s)})" for g, s in pairs)
        candidates = (
            f"VALUES (?g ?s) {{ {rows} }} GRAPH ?g {{ ?s {d} ?d }} "
            f"FILTER NOT EXISTS {{ GRAPH {ROBOT} {{ ?s {d} ?d }} }}"
        )
    else:
        scope = f"FILTER(?g != {ROBOT})" if every_human else values("g", graphs)
        candidates = f"{scope} GRAPH ?g {{ ?s {d} ?d }} MINUS {{ GRAPH {ROBOT} {{ ?s {d} ?d }} }}"
    hers = (
        f"{{ GRAPH ?g {{ ?s ?p ?av }} FILTER(?p IN ({relations})) "
        f"MINUS {{ GRAPH {ROBOT} {{ ?s ?p ?av }} }} }}"
    )
    robots = (
        f"{{ GRAPH {ROBOT} {{ ?s ?p ?rv }} FILTER(?p IN ({relations})) "
        f"MINUS {{ GRAPH ?g {{ ?s ?p ?rv }} }} }}"
    )
    return (
        f"SELECT ?g ?s ?p ?rv ?av WHERE {{ {{ SELECT ?g ?s WHERE {{ {candidates} }} }} "
        f"LATERAL {{ {hers} UNION {robots} }} }}"
    )


def reference_query(
    spatial: Iterable[str],
    belief_predicates: Iterable[str],
    graphs: Iterable[str] | None = None,
) -> str:
    """SELECT ?g ?s ?p ?rv ?av: the set differences, comparing every fact (rdflib).

    Args:
        spatial: the spatial relations compared.
        belief_predicates: predicates whose presence means the human holds a belief about
            the subject (the knowledge base gives the digest: she asserted a compared fact;
            a fact she only derived does not count).
        graphs: the humans' graphs (a VALUES block binds ``?g`` together with ``?p``); None
            leaves ``?g`` and ``?s`` to initial bindings, one pair at a time (one fixed
            text, parsed once: rdflib parses a new divergence query slowly).
    """
    spatial = list(spatial)
    if not spatial:
        return "SELECT ?g ?s ?p ?rv ?av WHERE { FILTER(false) }"
    if graphs is None:
        block = values("p", spatial)
    else:
        rows = " ".join(f"({iri(g)} {iri(p)})" for g in graphs for p in spatial)
        block = f"VALUES (?g ?p) {{ {rows} }}"
    known = ", ".join(iri(k) for k in belief_predicates)
    hers = (
        f"{{ {block} GRAPH ?g {{ ?s ?p ?av }} "
        f"FILTER NOT EXISTS {{ GRAPH {ROBOT} {{ ?s ?p ?av }} }} "
        f"FILTER EXISTS {{ GRAPH ?g {{ ?s ?k ?ko }} FILTER(?k IN ({known})) }} }}"
    )
    robots = (
        f"{{ {block} GRAPH {ROBOT} {{ ?s ?p ?rv }} "
        f"FILTER NOT EXISTS {{ GRAPH ?g {{ ?s ?p ?rv }} }} "
        f"FILTER EXISTS {{ GRAPH ?g {{ ?s ?k ?ko }} FILTER(?k IN ({known})) }} }}"
    )
    return f"SELECT ?g ?s ?p ?rv ?av WHERE {{ {hers} UNION {robots} }}"


class DivergenceView:
    """The divergences of each human, kept per subject and refreshed for what changed.

    Every write goes through the knowledge base, so it knows which subjects changed in
    which graph: a change of the robot's facts about S dirties S for every human, a change
    of a human's belief about S dirties S for her. `KnowledgeBase.divergences` then runs one
    query for the dirty ``(human, subject)`` pairs of all humans (and one full query for the
    humans not computed yet) instead of comparing every fact again: on every dialogue turn
    the cost is that of what changed, not of the size of the world.

    Graphs and subjects are plain IRI strings (as the stores return them).

    Args:
        convert: turns the rows of one ``(graph, subject)`` into its sorted divergences
            (names and `pair_values`).
        max_pairs: above this many dirty subjects of one human, recompute her in full.
    """

    def __init__(
        self, convert: Callable[[str, str, list[Row]], list[Divergence]], max_pairs: int = 256
    ) -> None:
        self._convert = convert
        self._max_pairs = max_pairs
        # graph -> subject IRI -> its divergences, sorted
        self._rows: dict[str, dict[str, list[Divergence]]] = {}
        self._dirty: dict[str, set[str]] = {}
        # graph -> all its divergences in order (rebuilt only for graphs that changed)
        self._flat: dict[str, list[Divergence]] = {}

    def reset(self) -> None:
        """Forgets everything (after an import or a reopen)."""
        self._rows.clear()
        self._dirty.clear()
        self._flat.clear()

    def touch(self, graph: str, subjects: Iterable[str]) -> None:
        """A human's beliefs about ``subjects`` changed."""
        graph = str(graph)
        if graph in self._rows:
            self._dirty[graph].update(map(str, subjects))

    def touch_all(self, subjects: Iterable[str]) -> None:
        """The robot's facts about ``subjects`` changed: dirty for every human."""
        subjects = [str(s) for s in subjects]
        for graph in self._rows:
            self._dirty[graph].update(subjects)

    def plan(self, graphs: Iterable[str]) -> tuple[list[str], list[tuple[str, str]]]:
        """``(graphs to compute in full, dirty (graph, subject) pairs to recompute)``."""
        full, pairs = [], []
        for graph in map(str, graphs):
            dirty = self._dirty.get(graph)
            if graph not in self._rows or len(dirty or ()) > self._max_pairs:
                full.append(graph)
            elif dirty:
                pairs += [(graph, s) for s in sorted(dirty)]
        return full, pairs

    def _group(self, rows: Iterable[Row]) -> dict[str, dict[str, list[Divergence]]]:
        grouped: dict[str, dict[str, list[Row]]] = {}
        for row in rows:
            grouped.setdefault(row[0] or "", {}).setdefault(row[1] or "", []).append(row)
        convert = self._convert
        return {
            g: {s: convert(g, s, found) for s, found in by_subject.items()}
            for g, by_subject in grouped.items()
        }

    def store_full(self, graphs: Iterable[str], rows: Iterable[Row]) -> None:
        """Results of a full query over ``graphs``."""
        grouped = self._group(rows)
        for graph in map(str, graphs):
            self._rows[graph] = grouped.get(graph, {})
            self._dirty[graph] = set()
            self._flat.pop(graph, None)

    def store_pairs(self, pairs: Iterable[tuple[str, str]], rows: Iterable[Row]) -> None:
        """Results of a query over dirty pairs: replaces those pairs' rows."""
        for graph, subject in pairs:
            self._rows[graph].pop(subject, None)
            self._dirty[graph].discard(subject)
            self._flat.pop(graph, None)
        for graph, by_subject in self._group(rows).items():
            self._rows[graph].update(by_subject)

    def divergences(self, graphs: Iterable[str]) -> list[Divergence]:
        """Every stored divergence of these graphs (given in agent order), sorted.

        Each graph's list is kept in (subject, property, values) order and rebuilt only when
        that graph changed, so concatenating them is the sorted answer.
        """
        result: list[Divergence] = []
        for graph in map(str, graphs):
            flat = self._flat.get(graph)
            if flat is None:
                by_subject = self._rows[graph]
                order = sorted(by_subject, key=lambda s: by_subject[s][0].subject)
                flat = self._flat[graph] = [d for s in order for d in by_subject[s]]
            result += flat
        return result
