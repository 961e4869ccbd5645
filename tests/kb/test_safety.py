"""SPARQL injection and the raw SPARQL face."""

from __future__ import annotations

import pytest

from kb import Description, KnowledgeBase, KnowledgeBaseError, QueryLimits, UnknownNameError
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


@pytest.mark.parametrize(
    "query",
    [
        "INSERT DATA { <urn:a> <urn:b> <urn:c> }",
        "PREFIX x: <urn:x#>\nDELETE WHERE { ?s ?p ?o }",
        "DROP ALL",
        "# a comment first\nload <http://example.org/evil.ttl>",
    ],
)
def test_updates_are_refused_as_updates(world: KnowledgeBase, query: str) -> None:
    before = world.quads()
    with pytest.raises(KnowledgeBaseError, match=r"^SPARQL updates are refused \(\w+ \.\.\.\)"):
        world.sparql(query)
    assert world.quads() == before


def test_service_is_refused_unless_allowed(world: KnowledgeBase) -> None:
    query = "SELECT * WHERE { SERVICE <http://127.0.0.1:1/sparql> { ?s ?p ?o } }"
    with pytest.raises(KnowledgeBaseError, match="SERVICE is refused"):
        world.sparql(query)
    # a variable, a string or an IRI named "service" is not the keyword
    assert world.sparql('ASK { GRAPH graph:robot { ?service ?p "SERVICE <x>" } }') is False
    with pytest.raises(KnowledgeBaseError, match="SPARQL query failed|SPARQL"):
        world.sparql(query, limits=QueryLimits(allow_service=True))


@pytest.mark.parametrize(
    ("query", "message"),
    [
        ("SELECT * WHERE " + "{ " * 101 + "?s ?p ?o" + " }" * 101, "nested deeper than 100"),
        ("SELECT * WHERE { ?s ?p ?o FILTER(" + "(" * 101 + "1" + ")" * 101 + ") }",
         "nested deeper than 100"),
        ("SELECT * WHERE { " + " UNION ".join(["{ ?s ?p ?o }"] * 1001) + " }",
         "more than 1,000 operators"),
        ("SELECT * WHERE { ?s ?p ?o FILTER(" + " || ".join(["?o = 1"] * 600) + ") }",
         "more than 1,000 operators"),
    ],
)
def test_deep_and_long_queries_are_refused_before_parsing(
    world: KnowledgeBase, query: str, message: str
) -> None:
    with pytest.raises(KnowledgeBaseError, match=message):
        world.sparql(query)


def test_limits_are_configurable_and_strings_do_not_count(world: KnowledgeBase) -> None:
    nested = "SELECT * WHERE " + "{ " * 30 + "GRAPH graph:robot { ?s ?p ?o }" + " }" * 30
    assert world.sparql(nested)  # far below the default
    with pytest.raises(KnowledgeBaseError, match="nested deeper than 20"):
        world.sparql(nested, limits=QueryLimits(max_depth=20))
    brackets = '"' + "{(" * 500 + '"'
    assert world.sparql(f"ASK {{ GRAPH graph:robot {{ ?s ?p {brackets} }} }}") is False


def test_the_row_cap_stops_a_cross_product(world: KnowledgeBase) -> None:
    cross = ("SELECT * WHERE { GRAPH graph:static { ?a ?b ?c } GRAPH graph:static { ?d ?e ?f } "
             "GRAPH graph:static { ?g ?h ?i } }")
    with pytest.raises(KnowledgeBaseError, match="more than 50 rows"):
        world.sparql(cross, limits=QueryLimits(max_rows=50))
    rows = world.sparql("SELECT ?s WHERE { GRAPH graph:robot { ?s oro:isOn ?o } }",
                        limits=QueryLimits(max_rows=2))
    assert len(rows) == 2  # exactly at the cap is fine


def test_prefixed_results_for_people(world: KnowledgeBase) -> None:
    query = "SELECT ?s ?o WHERE { GRAPH graph:robot { ?s oro:isOn ?o } } ORDER BY ?s"
    rows = world.sparql(query, prefixed=True)
    assert rows == [{"s": "ex:BROWN_BOOK", "o": "ex:BEDSIDE_TABLE"},
                    {"s": "ex:RED_BOOK", "o": "ex:KITCHEN_TABLE"}]
    labels = world.sparql('SELECT ?l WHERE { GRAPH graph:static { ?x rdfs:label ?l } } LIMIT 3',
                          prefixed=True)
    assert labels and all(":" not in row["l"] for row in labels)  # literals stay as they are


def test_syntax_errors_name_the_place_not_the_grammar(world: KnowledgeBase) -> None:
    with pytest.raises(KnowledgeBaseError) as error:
        world.sparql("SELECT * WHERE {\n  ?s nope:p ?o }")
    assert str(error.value).startswith("SPARQL syntax error at line 2, column 6: unknown prefix "
                                       "'nope:' (preset: agent, bahis, ex,")
    with pytest.raises(KnowledgeBaseError) as error:
        world.sparql("SELECT ?x WHERE { ?s ?p ?o FILTER(?o = ) }")
    message = str(error.value)
    assert "at line 1, column" in message and "expected one of" in message and "NOT" in message
    assert "[" not in message and "\\u" not in message
    with pytest.raises(KnowledgeBaseError, match="got 'SELEKT' \\(did you mean SELECT\\?\\)"):
        world.sparql("SELEKT * WHERE { ?s ?p ?o }")
