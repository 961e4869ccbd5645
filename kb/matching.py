"""Descriptions of things ("the brown book on the bedside table") and their SPARQL matching.

A `Description` is what the dialogue manager's partitions say about the object a person means.
Matching runs in one agent's view: the type (subclasses included: the static graph holds the
materialised class closure, see `kb.graphs`) and the static attributes come from the static
graph, which everyone shares; the relations to landmarks come from that agent's own graph, so
"the book on the bedside table" can be BROWN_BOOK for Alice and RED_BOOK for the robot.

`views_query` matches one description in the robot's view and in a human's at once, and says
per thing where it matches (`MatchSide`): the dialogue manager's d-status, whether what she
describes is what the robot sees, is one query across the two graphs.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Literal

from rdflib import URIRef

from kb.errors import UnknownNameError
from kb.names import Names
from kb.queries import STATIC, TYPE, iri, values
from ontology.domain import Domain
from ontology.vocabulary import BAHIS

# "Any thing" when a description has no type: the core categories of things (not agents).
THING_CLASSES = (BAHIS.MovableObject, BAHIS.Furniture, BAHIS.Container, BAHIS.Room)


def _read_only(mapping: Mapping[str, str] | None) -> Mapping[str, str]:
    return MappingProxyType(dict(mapping or {}))


def _read_only_sets(
    mapping: Mapping[str, str | Iterable[str]] | None,
) -> Mapping[str, frozenset[str]]:
    """A read-only copy whose values are sets (one value may be given as a string)."""
    return MappingProxyType({
        k: frozenset([v] if isinstance(v, str) else v) for k, v in (mapping or {}).items()
    })


@dataclass(frozen=True)
class Description:
    """What is known of the thing a person means; every part is optional.

    Names are local names or words (``"Book"`` or ``"book"``, ``"hasColor"`` or ``"colour"``,
    ``"brown"``); landmarks are individual names (``"BEDSIDE_TABLE"``) or class names
    (``"Table"``: on any table).

    Attributes:
        type: the class (its subclasses match too); None for any thing (not agents).
        attributes: attribute -> value the thing must have.
        relations: ``(relation, landmark)`` pairs the thing must be in, in the agent's view.
        exclude_attributes: attribute -> values the thing must not have (HIS complement
            partitions: "a book that is not red or brown"); a thing without the attribute
            passes.
        exclude_relations: ``(relation, landmark)`` pairs the thing must not be in.

    >>> Description(type="Book", attributes={"hasColor": "brown"}) == Description(
    ...     type="Book", attributes={"hasColor": "brown"})
    True
    """

    type: str | None = None
    attributes: Mapping[str, str] = field(default_factory=dict)
    relations: tuple[tuple[str, str], ...] = ()
    exclude_attributes: Mapping[str, frozenset[str]] = field(default_factory=dict)
    exclude_relations: tuple[tuple[str, str], ...] = ()

    def __post_init__(self) -> None:
        # Read-only copies: a description is a value (hashable, safe to cache).
        object.__setattr__(self, "attributes", _read_only(self.attributes))
        object.__setattr__(self, "exclude_attributes", _read_only_sets(self.exclude_attributes))
        object.__setattr__(self, "relations", tuple(tuple(r) for r in self.relations))
        object.__setattr__(
            self, "exclude_relations", tuple(tuple(r) for r in self.exclude_relations)
        )

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Description):
            return NotImplemented
        return self._key() == other._key()

    def __hash__(self) -> int:
        return hash(self._key())

    def _key(self) -> tuple[object, ...]:
        return (
            self.type,
            tuple(sorted(self.attributes.items())),
            self.relations,
            tuple(sorted((k, tuple(sorted(v))) for k, v in self.exclude_attributes.items())),
            self.exclude_relations,
        )


@dataclass(frozen=True)
class LandmarkConstraint:
    """A resolved ``(relation, landmark)``: IRIs only, safe to put into a query."""

    predicate: URIRef
    landmark: URIRef
    is_class: bool = False
    symmetric: bool = False


@dataclass(frozen=True)
class ResolvedDescription:
    """A `Description` with every name resolved to a checked IRI (`resolve_description`).

    Attributes:
        types: one class IRI (the description's type), or several meaning "any of them".
        attributes: ``(attribute, value)`` pairs the thing has (static graph).
        relations: landmark constraints that hold in the view's graph.
        exclude_attributes: ``(attribute, values)`` the thing has none of.
        exclude_relations: landmark constraints that do not hold in the view's graph.
    """

    types: tuple[URIRef, ...]
    attributes: tuple[tuple[URIRef, URIRef], ...] = ()
    relations: tuple[LandmarkConstraint, ...] = ()
    exclude_attributes: tuple[tuple[URIRef, tuple[URIRef, ...]], ...] = ()
    exclude_relations: tuple[LandmarkConstraint, ...] = ()


MatchSide = Literal["robot", "agent", "both"]
"""Where a description matches (`views_query`): only in the robot's view, only in the
agent's, or in both."""


def _relation_pattern(graph: str, c: LandmarkConstraint, var: str) -> str:
    path = f"({iri(c.predicate)}|^{iri(c.predicate)})" if c.symmetric else iri(c.predicate)
    if not c.is_class:
        return f"GRAPH {graph} {{ ?x {path} {iri(c.landmark)} }}"
    return (
        f"GRAPH {graph} {{ ?x {path} ?{var} }} GRAPH {STATIC} {{ ?{var} {TYPE} {iri(c.landmark)} }}"
    )


def _static_patterns(description: ResolvedDescription) -> list[str]:
    """The part of a match that reads the static graph only: type, attributes, exclusions."""
    if len(description.types) == 1:
        static = [f"?x {TYPE} {iri(description.types[0])} ."]
    else:
        static = [f"{values('k', description.types)} ?x {TYPE} ?k ."]
    static += [f"?x {iri(a)} {iri(v)} ." for a, v in description.attributes]
    parts = [f"GRAPH {STATIC} {{ {' '.join(static)} }}"]
    for i, (attribute, excluded) in enumerate(description.exclude_attributes):
        parts.append(
            f"FILTER NOT EXISTS {{ {values(f'e{i}', excluded)} "
            f"GRAPH {STATIC} {{ ?x {iri(attribute)} ?e{i} }} }}"
        )
    return parts


def _view_patterns(description: ResolvedDescription, graph: str, prefix: str) -> list[str]:
    """The part of a match that reads one agent's graph: the relations to landmarks that must
    and must not hold there (landmark variables prefixed, so two views do not share them)."""
    parts = [
        _relation_pattern(graph, c, f"{prefix}l{i}") for i, c in enumerate(description.relations)
    ]
    for i, c in enumerate(description.exclude_relations):
        parts.append(f"FILTER NOT EXISTS {{ {_relation_pattern(graph, c, f'{prefix}m{i}')} }}")
    return parts


def match_query(description: ResolvedDescription, graph: URIRef) -> str:
    """SELECT ?x of the things matching, in the view of the agent whose graph is ``graph``."""
    parts = [*_static_patterns(description), *_view_patterns(description, iri(graph), "")]
    return f"SELECT DISTINCT ?x WHERE {{ {' '.join(parts)} }}"


def views_query(description: ResolvedDescription, robot: URIRef, agent: URIRef) -> str:
    """SELECT ?x ?robot ?agent: every thing matching in the robot's view or in the agent's,
    with where it matches (two booleans), in one query over both graphs.

    The static part (type, attributes) is matched once; each view's relations are an EXISTS
    on that candidate in its own graph, so a thing that matches in both is one row, and
    "only in hers" is read off the row, not computed as the difference of two results.
    """
    robot_side = " ".join(_view_patterns(description, iri(robot), "r"))
    agent_side = " ".join(_view_patterns(description, iri(agent), "a"))
    parts = [
        *_static_patterns(description),
        f"BIND(EXISTS {{ {robot_side} }} AS ?robot)",
        f"BIND(EXISTS {{ {agent_side} }} AS ?agent)",
        "FILTER(?robot || ?agent)",
    ]
    return f"SELECT DISTINCT ?x ?robot ?agent WHERE {{ {' '.join(parts)} }}"


def match_side(robot: str | None, agent: str | None) -> MatchSide:
    """The `MatchSide` of one row of `views_query` (its two booleans as the store writes them)."""
    in_robot, in_agent = robot == "true", agent == "true"
    if in_robot and in_agent:
        return "both"
    return "robot" if in_robot else "agent"


def resolve_description(
    description: Description, domain: Domain, names: Names
) -> ResolvedDescription:
    """The description with every name resolved (class, attribute and value by name or word;
    landmark as a known individual, else a class): an unknown one raises `UnknownNameError`
    with a suggestion, and only checked IRIs reach a query text.
    """
    types = (domain.cls(description.type).iri,) if description.type else THING_CLASSES
    attributes = []
    for key, value in description.attributes.items():
        attribute = domain.attribute(key)
        attributes.append((attribute.iri, attribute.value(value).iri))
    excluded = []
    for key, vals in description.exclude_attributes.items():
        attribute = domain.attribute(key)
        excluded.append((attribute.iri, tuple(attribute.value(v).iri for v in sorted(vals))))
    return ResolvedDescription(
        types,
        tuple(attributes),
        tuple(_landmark(r, lm, domain, names) for r, lm in description.relations),
        tuple(excluded),
        tuple(_landmark(r, lm, domain, names) for r, lm in description.exclude_relations),
    )


def _landmark(
    relation_name: str, landmark: str, domain: Domain, names: Names
) -> LandmarkConstraint:
    relation = domain.relation(relation_name)
    entry = None
    if isinstance(landmark, str):
        entry = names.get(landmark)
        if entry is None:
            try:
                entry = names.resolve(landmark)
            except UnknownNameError:
                entry = None
    if entry is not None:
        return LandmarkConstraint(relation.iri, entry.iri, False, relation.symmetric)
    try:
        cls = domain.cls(landmark)
    except UnknownNameError:
        known = [e.name for e in names] + list(domain.classes)
        raise UnknownNameError("landmark", str(landmark), known) from None
    return LandmarkConstraint(relation.iri, cls.iri, True, relation.symmetric)
