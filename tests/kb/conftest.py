"""Fixtures for the knowledge base tests.

`hand_domain()` builds a `Domain` directly from the dataclasses of ontology/domain.py, in its
own namespace, so the tests also prove the KB works with any domain and not only the bundled
one; `flat_domain()` is the bundled flat domain through `ontology.load_domain`. Every
behavioural test runs on both stores.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator

import pytest
from rdflib import OWL, RDF, RDFS, Graph, Literal, Namespace, URIRef

from kb import KBConfig, KnowledgeBase
from ontology.domain import (
    Attribute,
    AttributeValue,
    Domain,
    DomainClass,
    DomainIndividual,
    Kind,
    Relation,
    Words,
)
from ontology.vocabulary import BAHIS, ORO

STORES = ("memory", "oxigraph")
TEST = Namespace("http://example.org/test#")


def _cls(name: str, kinds: set[Kind], ancestors: set[URIRef], words: str, iri=None) -> DomainClass:
    return DomainClass(
        iri or TEST[name], name, Words(words), frozenset(kinds), frozenset(ancestors)
    )


def hand_domain() -> Domain:
    """A small domain built by hand: books, mugs, tables, a box, two rooms, colours."""
    movable = {BAHIS.MovableObject}
    support = {BAHIS.Furniture, BAHIS.Support, ORO.PhysicalSupport}
    classes = {
        "MovableObject": _cls("MovableObject", {Kind.MOVABLE}, set(), "thing", BAHIS.MovableObject),
        "Furniture": _cls("Furniture", {Kind.FURNITURE}, set(), "furniture", BAHIS.Furniture),
        "Support": _cls(
            "Support", {Kind.SUPPORT, Kind.FURNITURE}, {BAHIS.Furniture}, "support", BAHIS.Support
        ),
        "Container": _cls("Container", {Kind.CONTAINER}, set(), "container", BAHIS.Container),
        "Room": _cls("Room", {Kind.ROOM}, set(), "room", BAHIS.Room),
        "Book": _cls("Book", {Kind.MOVABLE}, movable, "book"),
        "Novel": _cls("Novel", {Kind.MOVABLE}, {*movable, TEST.Book}, "novel"),
        "Mug": DomainClass(
            TEST.Mug, "Mug", Words("mug", ("cup",)), frozenset({Kind.MOVABLE}), frozenset(movable)
        ),
        "Table": _cls("Table", {Kind.SUPPORT, Kind.FURNITURE}, support, "table"),
        "BedsideTable": _cls(
            "BedsideTable", {Kind.SUPPORT, Kind.FURNITURE}, {*support, TEST.Table}, "bedside table"
        ),
        "Box": _cls(
            "Box", {Kind.CONTAINER, Kind.FURNITURE}, {BAHIS.Container, BAHIS.Furniture}, "box"
        ),
        "Kitchen": _cls("Kitchen", {Kind.ROOM}, {BAHIS.Room}, "kitchen"),
        "Bedroom": _cls("Bedroom", {Kind.ROOM}, {BAHIS.Room}, "bedroom"),
        "Human": _cls("Human", {Kind.HUMAN}, {ORO.Agent}, "person", ORO.Human),
        "Robot": _cls("Robot", {Kind.ROBOT}, {ORO.Agent}, "robot", ORO.Robot),
    }
    colours = tuple(AttributeValue(TEST[c], c, Words(c)) for c in ("red", "brown", "blue", "white"))
    attributes = {
        "hasColor": Attribute(
            ORO.hasColor, "hasColor", Words("colour", ("color",)), BAHIS.Colour, colours
        ),
    }
    spatial = BAHIS.spatialRelation
    relations = {
        "isOn": Relation(
            ORO.isOn, "isOn", Words("on"), functional=True, parents=frozenset({ORO.isAt, spatial})
        ),
        "isIn": Relation(ORO.isIn, "isIn", Words("in"), parents=frozenset({ORO.isAt, spatial})),
        "isNextTo": Relation(
            ORO.isNextTo, "isNextTo", Words("next to"), symmetric=True, parents=frozenset({spatial})
        ),
        "sees": Relation(ORO.sees, "sees", Words("sees"), spatial=False),
        "reaches": Relation(ORO.reaches, "reaches", Words("reaches"), spatial=False),
    }
    graph = Graph()
    for c in classes.values():
        graph.add((c.iri, RDF.type, OWL.Class))
        graph.add((c.iri, RDFS.label, Literal(c.words.label)))
    for v in colours:
        graph.add((v.iri, RDF.type, BAHIS.Colour))
    graph.add((ORO.isOn, RDFS.subPropertyOf, ORO.isAt))
    graph.add((ORO.isIn, RDFS.subPropertyOf, ORO.isAt))
    individuals = {
        # one individual the "ontology" declares itself
        "SHELF": DomainIndividual(TEST.SHELF, "SHELF", ("Table",), {}, Words("shelf")),
    }
    graph.add((TEST.SHELF, RDF.type, TEST.Table))
    graph.add((TEST.SHELF, RDFS.label, Literal("shelf")))
    return Domain(str(TEST), (), graph, classes, attributes, relations, individuals)


def flat_domain() -> Domain:
    from ontology import load_domain

    return load_domain("flat")


DOMAINS: dict[str, Callable[[], Domain]] = {"hand": hand_domain, "flat": flat_domain}
_CACHE: dict[str, Domain] = {}


def domain_named(name: str) -> Domain:
    """Domains are read-only: build each once per session."""
    if name not in _CACHE:
        _CACHE[name] = DOMAINS[name]()
    return _CACHE[name]


# The Sally-Anne cast, declared through the public API (flat declares most of it already;
# declaring again what the ontology declares must agree and be a no-op).
THINGS = [
    ("BROWN_BOOK", "Book", {"hasColor": "brown"}, ()),
    ("RED_BOOK", "Book", {"hasColor": "red"}, ()),
    ("BLUE_MUG", "Mug", {"hasColor": "blue"}, ()),
    ("BEDSIDE_TABLE", "BedsideTable", {}, ("bedside table", "night stand")),
    ("KITCHEN_TABLE", "Table", {}, ()),
    ("TOY_BOX", "Box", {}, ()),
    ("KITCHEN", "Kitchen", {}, ()),
    ("BEDROOM", "Bedroom", {}, ()),
]


def build_world(domain: Domain, store: str | KBConfig) -> KnowledgeBase:
    """A KB with ROBOT, ALICE, BOB and the things above, the books on their tables."""
    kb = KnowledgeBase(domain, store if isinstance(store, KBConfig) else KBConfig(store=store))
    kb.add_robot("ROBOT")
    kb.add_human("ALICE", labels=("Alice",))
    kb.add_human("BOB")
    for name, cls, attributes, labels in THINGS:
        kb.add_individual(name, cls, attributes=attributes, labels=labels)
    kb.update_robot(
        {
            "BROWN_BOOK": [("isOn", "BEDSIDE_TABLE"), ("isIn", "BEDROOM")],
            "RED_BOOK": [("isOn", "KITCHEN_TABLE"), ("isIn", "KITCHEN")],
            "BLUE_MUG": [("isIn", "TOY_BOX"), ("isIn", "BEDROOM")],
        },
        step=0,
        cause="initial state",
    )
    return kb


@pytest.fixture(params=STORES)
def store(request: pytest.FixtureRequest) -> str:
    return request.param


@pytest.fixture(params=list(DOMAINS))
def domain(request: pytest.FixtureRequest) -> Domain:
    return domain_named(request.param)


@pytest.fixture
def hand() -> Domain:
    return domain_named("hand")


@pytest.fixture
def make_world() -> Callable[[Domain, str | KBConfig], KnowledgeBase]:
    return build_world


@pytest.fixture
def world(hand: Domain, store: str) -> Iterator[KnowledgeBase]:
    """The cast on the hand-built domain, on each store."""
    kb = build_world(hand, store)
    yield kb
    kb.close()


@pytest.fixture
def any_world(domain: Domain, store: str) -> Iterator[KnowledgeBase]:
    """The cast on each domain (hand-built and the bundled flat one), on each store."""
    kb = build_world(domain, store)
    yield kb
    kb.close()
