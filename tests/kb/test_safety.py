"""SPARQL injection and the raw SPARQL face."""

from __future__ import annotations

import pytest

from kb import Description, KnowledgeBase, KnowledgeBaseError, UnknownNameError
from kb.queries import iri

EVIL = [
    "X> } ; DROP ALL ; #",
    "BROWN_BOOK> ?p ?o } UNION { ?s ?p ?o",
    'BROWN_BOOK" . }',
    "BROWN_BOOK\n}",
    "<http://evil/>",
]


@pytest.mark.parametrize("name", EVIL)
def test_hostile_names_never_reach_a_query(world: KnowledgeBase, name: str) -> None:
    before = world.quads()
    with pytest.raises(UnknownNameError):
        world.match(Description(type="Book", relations=(("isOn", name),)))
    with pytest.raises(UnknownNameError):
        world.match(Description(type="Book"), agent=name)
    with pytest.raises(UnknownNameError):
        world.divergences(name)
    with pytest.raises(UnknownNameError):
        world.facts_about("ALICE", name)
    with pytest.raises(UnknownNameError):
        world.perceive("ALICE", {"BROWN_BOOK": [("isOn", name)]}, step=1)
    with pytest.raises(UnknownNameError):
        world.update_robot({name: []})
    with pytest.raises(KnowledgeBaseError, match="invalid"):
        world.add_individual(name, "Book")
    with pytest.raises(KnowledgeBaseError, match="invalid"):
        world.add_human(name)
    assert world.quads() == before


def test_hostile_causes_are_stored_as_literals(world: KnowledgeBase) -> None:
    cause = '" } ; DROP ALL ; INSERT DATA { <a> <b> "c'
    world.perceive("ALICE", {"BROWN_BOOK": [("isOn", "BEDSIDE_TABLE")]}, step=1, cause=cause)
    world.withdraw("ALICE", "BROWN_BOOK", step=2, cause=cause)  # a delete+insert update
    assert [r.cause for r in world.provenance("ALICE", "BROWN_BOOK")] == [cause, cause]
    assert world.facts()["ROBOT"]


def test_iri_checks_refuse_breaking_characters() -> None:
    assert iri("http://example.org/flat#BROWN_BOOK") == "<http://example.org/flat#BROWN_BOOK>"
    for bad in ["http://x/> } DROP ALL", "no-scheme", "http://x/ y", 'http://x/"', "http://x/{"]:
        with pytest.raises(KnowledgeBaseError):
            iri(bad)


def test_sparql_select_ask_construct(world: KnowledgeBase) -> None:
    rows = world.sparql("SELECT ?s ?o WHERE { GRAPH graph:robot { ?s oro:isOn ?o } } ORDER BY ?s")
    ns = world.domain.namespace
    assert rows == [
        {"s": ns + "BROWN_BOOK", "o": ns + "BEDSIDE_TABLE"},
        {"s": ns + "RED_BOOK", "o": ns + "KITCHEN_TABLE"},
    ]
    assert world.sparql("ASK { GRAPH graph:robot { ex:RED_BOOK oro:isOn ex:KITCHEN_TABLE } }")
    assert world.sparql("ASK { GRAPH agent:ALICE { ?s ?p ?o } }") is False
    triples = world.sparql(
        "CONSTRUCT { ?s oro:isOn ?o } WHERE { GRAPH graph:robot { ?s oro:isOn ?o } }"
    )
    assert {t["object"] for t in triples} == {ns + "BEDSIDE_TABLE", ns + "KITCHEN_TABLE"}
    optional = world.sparql(
        "SELECT ?s ?x WHERE { GRAPH graph:robot { ?s oro:isOn ?o OPTIONAL { ?s oro:sees ?x } } }"
    )
    assert all(r["x"] is None for r in optional)


@pytest.mark.parametrize(
    "query",
    [
        "SELEKT * WHERE { ?s ?p ?o }",
        "SELECT * WHERE { ?s nope:p ?o }",
        "SELECT * WHERE { ?s ?p ?o ",
        "INSERT DATA { <urn:a> <urn:b> <urn:c> }",
        "DROP ALL",
    ],
)
def test_sparql_errors_are_one_line(world: KnowledgeBase, query: str) -> None:
    before = world.quads()
    with pytest.raises(KnowledgeBaseError) as error:
        world.sparql(query)
    message = str(error.value)
    assert message.startswith("SPARQL syntax error") and "\n" not in message
    assert len(message) <= 250
    assert world.quads() == before  # sparql() never writes


def test_sparql_needs_a_string(world: KnowledgeBase) -> None:
    with pytest.raises(KnowledgeBaseError):
        world.sparql(None)  # type: ignore[arg-type]
