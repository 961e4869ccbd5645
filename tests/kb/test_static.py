"""Static knowledge: individuals, agents, words, and the errors of declaring them."""

from __future__ import annotations

from pathlib import Path

import pytest

from kb import KBConfig, KnowledgeBase, KnowledgeBaseError, UnknownNameError
from kb.catalog import Catalog
from ontology.domain import Domain, Kind, Words
from ontology.errors import BahisError


def test_individuals_classes_attributes_and_words(any_world: KnowledgeBase) -> None:
    world = any_world
    assert world.class_of("BROWN_BOOK") == "Book"
    assert world.class_of("BEDSIDE_TABLE") == "BedsideTable"
    assert world.attributes_of("BROWN_BOOK") == {"hasColor": "brown"}
    assert world.attributes_of("KITCHEN") == {}
    assert world.words_of("BEDSIDE_TABLE") == Words("bedside table", ("night stand",))
    assert world.words_of("RED_BOOK") is None
    assert world.words_of("ALICE") == Words("Alice")


def test_individuals_by_kind(any_world: KnowledgeBase) -> None:
    world = any_world
    movable = world.individuals(Kind.MOVABLE)
    assert {"BROWN_BOOK", "RED_BOOK", "BLUE_MUG"} <= set(movable)
    assert movable == sorted(movable)
    assert "BEDSIDE_TABLE" in world.individuals(Kind.SUPPORT)
    assert "TOY_BOX" in world.individuals(Kind.CONTAINER)
    assert {"KITCHEN", "BEDROOM"} <= set(world.individuals(Kind.ROOM))
    assert world.individuals(Kind.HUMAN) == ["ALICE", "BOB"]
    assert "ALICE" not in world.individuals()
    assert world.robot == "ROBOT"
    assert world.humans == ("ALICE", "BOB")


def test_agents_are_typed_in_the_static_graph(world: KnowledgeBase) -> None:
    assert world.sparql(
        "ASK { GRAPH graph:static { ex:ALICE a oro:Human . ex:ROBOT a oro:Robot } }"
    )


def test_class_closure_is_materialised(world: KnowledgeBase) -> None:
    rows = world.sparql("SELECT ?x WHERE { GRAPH graph:static { ?x a bahis:MovableObject } }")
    assert {"BROWN_BOOK", "RED_BOOK", "BLUE_MUG"} <= {r["x"].rsplit("#", 1)[1] for r in rows}


def test_words_and_names_resolve(world: KnowledgeBase) -> None:
    world.add_individual("WHITE_MUG", "cup", attributes={"colour": "white"})
    assert world.class_of("WHITE_MUG") == "Mug"
    assert world.attributes_of("white_mug") == {"hasColor": "white"}  # case-insensitive


def test_redeclaring_consistently_is_a_no_op(any_world: KnowledgeBase) -> None:
    world = any_world
    before = world.quads()
    world.add_individual("BROWN_BOOK", "Book", attributes={"hasColor": "brown"})
    world.add_human("ALICE")
    assert world.quads() == before


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda kb: kb.add_individual("BROWN_BOOK", "Mug"), "already a Book"),
        (
            lambda kb: kb.add_individual("BROWN_BOOK", "Book", {"hasColor": "red"}),
            "already 'brown'",
        ),
        (lambda kb: kb.add_individual("ALICE", "Book"), "ALICE"),
        (lambda kb: kb.add_human("BROWN_BOOK"), "BROWN_BOOK"),
        (lambda kb: kb.add_robot("R2D2"), "already has robot ROBOT"),
        (lambda kb: kb.add_individual("brown_book", "Book"), "only by case"),
        (lambda kb: kb.add_individual("NEW", "Human"), "add_human"),
        (lambda kb: kb.add_individual("NEW", "Book", {"hasColor": ["red", "blue"]}), "functional"),
        (lambda kb: kb.add_individual("NEW", "Book", labels=[""]), "non-empty"),
        (lambda kb: kb.add_individual("1BAD", "Book"), "invalid individual id"),
    ],
)
def test_bad_declarations_raise_one_line(world: KnowledgeBase, call, message: str) -> None:
    with pytest.raises(KnowledgeBaseError) as error:
        call(world)
    assert message in str(error.value)
    assert "\n" not in str(error.value)


@pytest.mark.parametrize(
    ("call", "suggestion"),
    [
        (lambda kb: kb.add_individual("NEW", "Bok"), "Book"),
        (lambda kb: kb.add_individual("NEW", "Book", {"hasColour": "red"}), "hasColor"),
        (lambda kb: kb.add_individual("NEW", "Book", {"hasColor": "rde"}), "red"),
        (lambda kb: kb.class_of("BROWN_BOK"), "BROWN_BOOK"),
        (lambda kb: kb.perceive("ALICEE", {}, step=1), "ALICE"),
        (lambda kb: kb.facts("BOBB"), "BOB"),
        (lambda kb: kb.divergences("ROBOT"), None),
        (lambda kb: kb.update_robot({"BROWN_BOOK": [("isOnn", "KITCHEN_TABLE")]}), "isOn"),
        (lambda kb: kb.update_robot({"BROWN_BOOK": [("isOn", "KITCHEN_TABEL")]}), "KITCHEN_TABLE"),
    ],
)
def test_unknown_names_raise_with_suggestions(world: KnowledgeBase, call, suggestion) -> None:
    with pytest.raises(UnknownNameError) as error:
        call(world)
    assert isinstance(error.value, BahisError) and isinstance(error.value, KeyError)
    if suggestion:
        assert f"did you mean {suggestion}?" in str(error.value)


def test_an_unknown_agent_never_creates_a_graph(world: KnowledgeBase) -> None:
    with pytest.raises(UnknownNameError):
        world.perceive("CAROL", {"BROWN_BOOK": [("isOn", "KITCHEN_TABLE")]}, step=1)
    assert world.humans == ("ALICE", "BOB")
    assert not world.sparql("ASK { GRAPH agent:CAROL { ?s ?p ?o } }")


def test_robot_is_required_before_robot_updates(hand: Domain, store: str) -> None:
    kb = KnowledgeBase(hand, KBConfig(store=store))
    with pytest.raises(KnowledgeBaseError, match="add_robot"):
        kb.update_robot({})
    assert kb.facts() == {}


def test_ontology_individuals_are_known_without_declaring_them(hand: Domain, store: str) -> None:
    kb = KnowledgeBase(hand, KBConfig(store=store))
    assert kb.individuals() == ["SHELF"]
    assert kb.class_of("SHELF") == "Table"
    assert kb.words_of("SHELF") == Words("shelf")
    kb.add_individual("SHELF", "Table", labels=["rack"])
    assert kb.words_of("SHELF") == Words("shelf", ("rack",))


def test_the_bundled_flat_domain_plugs_in(store: str) -> None:
    from ontology import load_domain

    kb = KnowledgeBase(load_domain("flat"), KBConfig(store=store))
    assert {"BROWN_BOOK", "RED_BOOK", "BEDSIDE_TABLE", "KITCHEN_TABLE", "TOY_BOX"} <= set(
        kb.individuals()
    )
    assert kb.class_of("BEDSIDE_TABLE") == "BedsideTable"
    assert kb.attributes_of("RED_BOOK") == {"hasColor": "red"}
    assert kb.words_of("LIVING_ROOM_TABLE") == Words("coffee table")
    assert kb.individuals(Kind.ROOM) == ["BEDROOM", "KITCHEN", "LIVING_ROOM"]
    from kb import Description

    with pytest.raises(KnowledgeBaseError, match="no robot"):
        kb.match(Description(type="book"))  # the robot's view needs a robot
    kb.add_robot("ROBOT")
    books = kb.match(Description(type="book"))
    assert {"BROWN_BOOK", "RED_BOOK"} <= set(books) and "BLUE_MUG" not in books
    assert kb.match(Description(type="book", attributes={"colour": "brown"})) == ["BROWN_BOOK"]
    kb.close()


def test_only_by_case_counts_committed_names_and_survives_a_reopen(hand: Domain,
                                                                     tmp_path: Path) -> None:
    catalog = Catalog(hand)
    catalog.declare_individual("Book_1", "Book", None, ())  # declared, its write never made
    entry, _ = catalog.declare_individual("BOOK_1", "Book", None, ())
    catalog.names.add(entry)
    with pytest.raises(KnowledgeBaseError, match="'book_1': it differs from 'BOOK_1' only"):
        catalog.declare_individual("book_1", "Book", None, ())
    location = tmp_path / "store"
    with KnowledgeBase(hand, KBConfig(store="oxigraph", path=location)) as kb:
        kb.add_individual("BOOK_1", "Book")
    with KnowledgeBase(hand, KBConfig(store="oxigraph", path=location)) as reopened:
        with pytest.raises(KnowledgeBaseError, match="only by case"):
            reopened.add_individual("Book_1", "Book")
