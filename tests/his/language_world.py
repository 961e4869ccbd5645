"""Worlds for the language tests (parser, generator, gestures).

- `flat_kb()`: the bundled flat with the issue-3 false-belief situation (ALICE believes the
  brown book is on the bedside table; the robot sees it on the kitchen table, and the red book
  on the bedside table), furniture placed in rooms, a few neighbours.
- `kitchen_kb()`: the kitchen domain of spec/ontology.md (cups, mugs, glass, "metal").
- `gadget_domain()`: a domain built by hand from the dataclasses with words no bundled
  ontology has ("gizmo", "crate", "under"), to prove no word is written in the code.
"""

from __future__ import annotations

from rdflib import Graph, Namespace

from kb import KnowledgeBase
from ontology import load_domain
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

GADGET = Namespace("http://example.org/gadgets#")


def flat_kb() -> KnowledgeBase:
    """The flat after the swap of issue 3 (see the module docstring)."""
    domain = load_domain("flat")
    kb = KnowledgeBase(domain)
    for ind in domain.individuals.values():
        kb.add_individual(ind.name, ind.classes[0], attributes=dict(ind.attributes))
    kb.add_robot("ROBOT")
    kb.add_human("ALICE")
    rooms = {
        "KITCHEN_TABLE": "KITCHEN", "KITCHEN_COUNTER": "KITCHEN", "KITCHEN_CUPBOARD": "KITCHEN",
        "LIVING_ROOM_TABLE": "LIVING_ROOM", "SHELF": "LIVING_ROOM", "TOY_BOX": "BEDROOM",
        "BEDSIDE_TABLE": "BEDROOM", "BED": "BEDROOM",
    }
    facts = {name: [("isIn", room)] for name, room in rooms.items()}
    facts.update({
        "BROWN_BOOK": [("isOn", "KITCHEN_TABLE"), ("isIn", "KITCHEN")],
        "RED_BOOK": [("isOn", "BEDSIDE_TABLE"), ("isIn", "BEDROOM"), ("isNextTo", "BLUE_MUG")],
        "BLUE_MUG": [("isOn", "BEDSIDE_TABLE"), ("isIn", "BEDROOM"), ("isNextTo", "RED_BOOK")],
        "BLUE_BOOK": [("isOn", "SHELF"), ("isIn", "LIVING_ROOM")],
        "GREEN_BOOK": [("isOn", "LIVING_ROOM_TABLE"), ("isIn", "LIVING_ROOM")],
        "RED_MUG": [("isIn", "KITCHEN_CUPBOARD"), ("isIn", "KITCHEN")],
        "RED_BALL": [("isIn", "TOY_BOX"), ("isIn", "BEDROOM")],
    })
    kb.update_robot(facts, step=3, cause="event 3: swap")
    kb.perceive("ALICE", {"BROWN_BOOK": [("isOn", "BEDSIDE_TABLE"), ("isIn", "BEDROOM")]},
                step=1, cause="she put it there")
    return kb


def kitchen_kb() -> KnowledgeBase:
    """The kitchen domain with the cups in the cupboard and on the counter."""
    kb = KnowledgeBase(load_domain("kitchen"))
    kb.add_robot("ROBOT")
    kb.add_human("ALICE")
    kb.update_robot({
        "GLASS_CUP": [("isIn", "CUPBOARD"), ("isIn", "KITCHEN")],
        "STEEL_CUP": [("isOn", "COUNTER"), ("isIn", "KITCHEN")],
        "BLUE_CUP": [("isOn", "TABLE"), ("isIn", "KITCHEN")],
    }, step=1, cause="setup")
    return kb


def _cls(name: str, kinds: set[Kind], ancestors: set, label: str, *syn: str,
         iri=None) -> DomainClass:
    return DomainClass(iri or GADGET[name], name, Words(label, syn), frozenset(kinds),
                       frozenset(ancestors))


def gadget_domain() -> Domain:
    """A workshop: gizmos and widgets on benches, in crates, under shelves."""
    support = {BAHIS.Support, BAHIS.Furniture, ORO.PhysicalSupport}
    container = {BAHIS.Container, BAHIS.Furniture, ORO.Container}
    classes = {
        "MovableObject": _cls("MovableObject", {Kind.MOVABLE}, set(), "thing",
                              iri=BAHIS.MovableObject),
        "Support": _cls("Support", {Kind.SUPPORT, Kind.FURNITURE}, {BAHIS.Furniture}, "support",
                        iri=BAHIS.Support),
        "Container": _cls("Container", {Kind.CONTAINER}, set(), "container", iri=BAHIS.Container),
        "Room": _cls("Room", {Kind.ROOM}, set(), "room", iri=BAHIS.Room),
        "Gizmo": _cls("Gizmo", {Kind.MOVABLE}, {BAHIS.MovableObject}, "gizmo", "doohickey"),
        "Widget": _cls("Widget", {Kind.MOVABLE}, {BAHIS.MovableObject}, "widget"),
        "Bench": _cls("Bench", {Kind.SUPPORT, Kind.FURNITURE}, support, "work bench", "bench"),
        "Crate": _cls("Crate", {Kind.CONTAINER, Kind.FURNITURE}, container, "crate"),
        "Lab": _cls("Lab", {Kind.ROOM}, {BAHIS.Room}, "lab", "workshop"),
    }
    size_values = (
        AttributeValue(GADGET.big, "big", Words("big", ("large",))),
        AttributeValue(GADGET.tiny, "tiny", Words("tiny", ("small",))),
    )
    attributes = {
        "hasSize": Attribute(GADGET.hasSize, "hasSize", Words("size"), GADGET.Size, size_values),
    }
    relations = {
        "isOn": Relation(ORO.isOn, "isOn", Words("on", ("from",)), functional=True,
                         landmarks=frozenset({BAHIS.Support})),
        "isIn": Relation(ORO.isIn, "isIn", Words("in", ("from",)),
                         landmarks=frozenset({BAHIS.Container, BAHIS.Room})),
        "isUnder": Relation(GADGET.isUnder, "isUnder", Words("under", ("beneath",))),
    }
    tasks = {
        "BringTask": DomainClass(BAHIS.BringTask, "BringTask", Words("fetch", ("grab me",)),
                                 frozenset(), frozenset({BAHIS.Task})),
        "MoveTask": DomainClass(BAHIS.MoveTask, "MoveTask", Words("stow", ("put away",)),
                                frozenset(), frozenset({BAHIS.Task})),
    }

    def ind(name: str, cls: str, **attrs: str) -> DomainIndividual:
        return DomainIndividual(GADGET[name], name, (cls,), attrs)

    individuals = {
        "BIG_GIZMO": ind("BIG_GIZMO", "Gizmo", hasSize="big"),
        "TINY_GIZMO": ind("TINY_GIZMO", "Gizmo", hasSize="tiny"),
        "WIDGET": ind("WIDGET", "Widget"),
        "BENCH": ind("BENCH", "Bench"),
        "CRATE": ind("CRATE", "Crate"),
        "LAB": ind("LAB", "Lab"),
    }
    return Domain(str(GADGET), (), Graph(), classes, attributes, relations, individuals,
                  tasks=tasks)
