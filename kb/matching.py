"""Descriptions of things ("the brown book on the bedside table") and their SPARQL matching.

A `Description` is what the dialogue manager's partitions say about the object a person means.
Matching runs in one agent's view: the type (subclasses included: the static graph holds the
materialised class closure, see `kb.graphs`) and the static attributes come from the static
graph, which everyone shares; the relations to landmarks come from that agent's own graph, so
"the book on the bedside table" can be BROWN_BOOK for Alice and RED_BOOK for the robot.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

from rdflib import URIRef

from kb.errors import UnknownNameError
from kb.names import Names
from kb.queries import STATIC, TYPE, iri, values
from ontology.domain import Domain
from ontology.vocabulary import BAHIS

# "Any thing" when a description has no type: the core categories of things (not agents).
THING_CLASSES = (BAHIS.MovableObject, BAHIS.Furniture, BAHIS.Container, BAHIS.Room)


def _frozen_map(mapping: Mapping[str, object] | None, frozen_values: bool) -> Mapping:
    items = dict(mapping or {})
    if frozen_values:
        items = {k: frozenset([v] if isinstance(v, str) else v) for k, v in items.items()}
    return MappingProxyType(items)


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
        object.__setattr__(self, "attributes", _frozen_map(self.attributes, False))
        object.__setattr__(self, "exclude_attributes", _frozen_map(self.exclude_attributes, True))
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

    def _key(self) -> tuple:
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


def _relation_pattern(graph: str, c: LandmarkConstraint, var: str) -> str:
    path = f"({iri(c.predicate)}|^{iri(c.predicate)})" if c.symmetric else iri(c.predicate)
    if not c.is_class:
        return f"GRAPH {graph} {{ ?x {path} {iri(c.landmark)} }}"
    return (
        f"GRAPH {graph} {{ ?x {path} ?{var} }} GRAPH {STATIC} {{ ?{var} {TYPE} {iri(c.landmark)} }}"
    )


def match_query(
    graph: URIRef,
    types: Iterable[URIRef],
    attributes: Iterable[tuple[URIRef, URIRef]] = (),
    relations: Iterable[LandmarkConstraint] = (),
    exclude_attributes: Iterable[tuple[URIRef, Iterable[URIRef]]] = (),
    exclude_relations: Iterable[LandmarkConstraint] = (),
) -> str:
    """SELECT ?x of the things matching, in the view of the agent whose graph is ``graph``.

    ``types``: one class IRI (the description's type), or several meaning "any of them".
    """
    g = iri(graph)
    type_list = list(types)
    if len(type_list) == 1:
        static = [f"?x {TYPE} {iri(type_list[0])} ."]
    else:
        static = [f"{values('k', type_list)} ?x {TYPE} ?k ."]
    static += [f"?x {iri(a)} {iri(v)} ." for a, v in attributes]
    parts = [f"GRAPH {STATIC} {{ {' '.join(static)} }}"]
    parts += [_relation_pattern(g, c, f"l{i}") for i, c in enumerate(relations)]
    for i, (attribute, excluded) in enumerate(exclude_attributes):
        parts.append(
            f"FILTER NOT EXISTS {{ {values(f'e{i}', excluded)} "
            f"GRAPH {STATIC} {{ ?x {iri(attribute)} ?e{i} }} }}"
        )
    for i, c in enumerate(exclude_relations):
        parts.append(f"FILTER NOT EXISTS {{ {_relation_pattern(g, c, f'm{i}')} }}")
    return f"SELECT DISTINCT ?x WHERE {{ {' '.join(parts)} }}"


def resolve_description(
    description: Description, graph: URIRef, domain: Domain, names: Names
) -> str:
    """The matching query of a description in the view whose graph is ``graph``.

    Every name is resolved first (class, attribute and value by name or word; landmark as a
    known individual, else a class): an unknown one raises `UnknownNameError` with a
    suggestion, and only checked IRIs reach the text.
    """
    types = [domain.cls(description.type).iri] if description.type else THING_CLASSES
    attributes = []
    for key, value in description.attributes.items():
        attribute = domain.attribute(key)
        attributes.append((attribute.iri, attribute.value(value).iri))
    excluded = []
    for key, vals in description.exclude_attributes.items():
        attribute = domain.attribute(key)
        excluded.append((attribute.iri, [attribute.value(v).iri for v in sorted(vals)]))
    return match_query(
        graph,
        types,
        attributes,
        [_landmark(r, lm, domain, names) for r, lm in description.relations],
        excluded,
        [_landmark(r, lm, domain, names) for r, lm in description.exclude_relations],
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
