"""The ``"sparql"`` store against a real ``oxigraph serve``: the same answers as the embedded
store, its errors, several knowledge bases (and processes) sharing one server."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from collections.abc import Iterable
from pathlib import Path

import pytest
from rdflib import URIRef
from test_export import canonical, history, same_state
from test_stores import random_history

from kb import (
    Description,
    KBConfig,
    KnowledgeBase,
    KnowledgeBaseError,
    register_store,
)
from kb.backend import Quad, rdflib_quiet
from kb.errors import StoreConflict
from kb.sharing import CONFLICT_ATTEMPTS, RefreshingLock
from kb.sparql_store import SparqlBackend
from ontology.domain import Domain

ROOT = Path(__file__).resolve().parents[2]


def sparql(url: str) -> KBConfig:
    return KBConfig(store="sparql", url=url)


DESCRIPTIONS = [
    Description(type="Book", relations=(("isOn", "Table"),)),
    Description(type="Book", exclude_relations=(("isIn", "KITCHEN"),)),
    Description(relations=(("isIn", "BEDROOM"),)),
]


def same_answers(a: KnowledgeBase, b: KnowledgeBase) -> None:
    assert canonical(a.quads()) == canonical(b.quads())  # the server relabels blank nodes
    assert a.facts() == b.facts()
    assert a.divergences() == b.divergences()
    assert a.divergences(fresh=True) == b.divergences(fresh=True)
    for agent in ("ALICE", "BOB"):
        assert a.provenance(agent) == b.provenance(agent)
        assert a.known_subjects(agent) == b.known_subjects(agent)
        assert a.revision(agent).digest == b.revision(agent).digest
        for description in DESCRIPTIONS:
            assert a.match(description, agent) == b.match(description, agent)
            assert a.match_views(description, agent) == b.match_views(description, agent)


@pytest.mark.parametrize("seed", [1, 2])
def test_same_answers_as_the_embedded_store(
    domain: Domain, make_world, sparql_url: str, seed: int
) -> None:
    embedded, served = make_world(domain, "oxigraph"), make_world(domain, sparql(sparql_url))
    assert served.store == "sparql"
    for kb in (embedded, served):
        random_history(kb, seed)
    same_answers(embedded, served)
    served.close()


def test_plain_sparql_plan_without_lateral(hand: Domain, make_world, sparql_url: str) -> None:
    """A server without LATERAL gets the SPARQL 1.1 divergence plan (per-pair substitutions):
    registered as a third-party store, which also exercises the public registry."""

    def plain(config: KBConfig) -> SparqlBackend:
        backend = SparqlBackend(config)
        backend.hash_joins = False
        return backend

    unregister = register_store("sparql-plain", plain)
    try:
        embedded = make_world(hand, "memory")
        served = make_world(hand, KBConfig(store="sparql-plain", url=sparql_url))
        for kb in (embedded, served):
            random_history(kb, 3)
        same_answers(embedded, served)
        served.close()
    finally:
        unregister()


def test_raw_queries_of_every_form(world: KnowledgeBase, sparql_url: str, make_world) -> None:
    served = make_world(world.domain, sparql(sparql_url))
    queries = [
        "SELECT ?s ?o WHERE { GRAPH graph:robot { ?s oro:isOn ?o } } ORDER BY ?s",
        "ASK { GRAPH graph:robot { ex:BROWN_BOOK oro:isAt ex:BEDSIDE_TABLE } }",
        "CONSTRUCT { ?s oro:isOn ?o } WHERE { GRAPH graph:robot { ?s oro:isOn ?o } }",
        "SELECT ?l WHERE { GRAPH graph:static { ex:BEDSIDE_TABLE rdfs:label ?l } }",
    ]
    for query in queries:
        expected, got = world.sparql(query), served.sparql(query)
        if isinstance(expected, list) and isinstance(got, list):
            key = lambda row: sorted(row.items())  # noqa: E731 - CONSTRUCT has no order
            assert sorted(got, key=key) == sorted(expected, key=key)
        else:
            assert got == expected
    with pytest.raises(KnowledgeBaseError) as error:
        served.sparql("SELECT ?x WHERE {\n  ?x ?y\n}")
    message = str(error.value)
    assert message.startswith("SPARQL syntax error") and "\n" not in message
    assert "at 3:" in message  # the position in the user's text, not after the presets
    served.close()


def test_config_errors_are_one_line(hand: Domain, tmp_path: Path) -> None:
    cases = [
        (KBConfig(store="sparql"), "needs url="),
        (KBConfig(store="sparql", path=tmp_path), "not path="),
        (KBConfig(store="sparql", url="ftp://host"), "not an http"),
        (KBConfig(store="oxigraph", url="http://127.0.0.1:7878"), "does not take url="),
        (KBConfig(store="memory", url="http://127.0.0.1:7878"), "does not take url="),
    ]
    for config, expected in cases:
        with pytest.raises(KnowledgeBaseError, match=expected) as error:
            KnowledgeBase(hand, config)
        assert "\n" not in str(error.value)


def test_unreachable_and_wrong_endpoints_name_the_url(
    hand: Domain, sparql_url: str, closed_url: str
) -> None:
    closed = closed_url
    with pytest.raises(KnowledgeBaseError, match=f"{closed}/query: cannot reach") as error:
        KnowledgeBase(hand, sparql(closed))
    assert "\n" not in str(error.value)
    with pytest.raises(KnowledgeBaseError, match="HTTP 404, no SPARQL endpoint there"):
        KnowledgeBase(hand, sparql(f"{sparql_url}/nothing"))
    with pytest.raises(KnowledgeBaseError, match="HTTP 404"):  # the update endpoint, checked too
        KnowledgeBase(hand, KBConfig(store="sparql", query_endpoint=f"{sparql_url}/query",
                                     update_endpoint=f"{sparql_url}/nothing"))


@pytest.mark.parametrize(("kind", "expected"), [
    ("web_page", "/query: not a SPARQL endpoint (HTTP 200, it answered text/html)"),
    ("no_post", "/query: not a SPARQL endpoint (HTTP 501, it answered text/html)"),
    ("not_http", "/query: not an HTTP server, it answered 'SSH-2.0-OpenSSH_9.2'"),
])
def test_a_server_that_is_not_a_sparql_endpoint_is_named(
    hand: Domain, not_sparql: dict[str, str], kind: str, expected: str
) -> None:
    with pytest.raises(KnowledgeBaseError) as error:
        KnowledgeBase(hand, sparql(not_sparql[kind]))
    message = str(error.value)
    assert message.startswith(not_sparql[kind]) and expected in message
    assert "\n" not in message and "<html" not in message.lower()


def test_a_reader_sees_every_write_of_another_knowledge_base(
    hand: Domain, make_world, sparql_url: str
) -> None:
    writer = make_world(hand, sparql(sparql_url))
    with KnowledgeBase(hand, sparql(sparql_url)) as reader:
        assert reader.humans == ("ALICE", "BOB") and reader.divergences() == []
        before = reader.revision("ALICE")
        writer.perceive("ALICE", {"BROWN_BOOK": [("isOn", "BEDSIDE_TABLE")]}, step=1)
        writer.update_robot({"BROWN_BOOK": [("isOn", "KITCHEN_TABLE")]}, step=2)
        assert [(d.subject, d.robot_value, d.agent_value) for d in reader.divergences()] == [
            ("BROWN_BOOK", "KITCHEN_TABLE", "BEDSIDE_TABLE")
        ]
        assert reader.revision("ALICE") != before
        declared = reader.declarations
        writer.add_individual("GREEN_MUG", "Mug", attributes={"hasColor": "blue"})
        writer.add_human("CAROL")
        assert "GREEN_MUG" in reader.individuals() and "CAROL" in reader.humans
        assert reader.declarations > declared
        # the reader writes too, from what it sees: the writer then sees that
        reader.inform("ALICE", "BROWN_BOOK", step=3, cause="told by the reader")
        assert writer.divergences("ALICE") == []
        assert [r.how for r in writer.provenance("ALICE", "BROWN_BOOK")] == ["perceived", "told"]
    writer.close()


def test_a_stale_write_is_refused_and_nothing_is_written(sparql_url: str) -> None:
    first, second = SparqlBackend(sparql(sparql_url)), SparqlBackend(sparql(sparql_url))
    quad: Quad = (URIRef("urn:test:a"), URIRef("urn:test:p"), URIRef("urn:test:b"),
                  URIRef("urn:bahis:graph:robot"))
    stored = ("<urn:test:a>", "<urn:test:p>", "<urn:test:b>", "<urn:bahis:graph:robot>")
    first.apply((), [quad])
    with pytest.raises(StoreConflict):
        second.apply([quad], [])  # computed before it knew of the first write
    assert stored in set(second.quads())
    assert second.changed_elsewhere() and not second.changed_elsewhere()
    second.apply([quad], [])
    assert stored not in set(first.quads())
    assert first.changed_elsewhere()
    for backend in (first, second):
        backend.close()


class RacingBackend(SparqlBackend):
    """A backend that lets ``other`` write just before each of its first ``races`` writes:
    the race between a refresh and a write, made deterministic."""

    def __init__(self, config: KBConfig, other: KnowledgeBase, races: int) -> None:
        super().__init__(KBConfig(store="sparql", url=config.url))
        self.other, self.races = other, races

    def apply(self, remove: Iterable[Quad], add: Iterable[Quad]) -> None:
        if self.races > 0:
            self.races -= 1
            self.other.update_robot({"RED_BOOK": [("isOn", "BEDSIDE_TABLE")]}, step=self.races)
            self.other.update_robot({"RED_BOOK": [("isOn", "KITCHEN_TABLE")]}, step=self.races)
        super().apply(remove, add)


def test_a_write_that_loses_a_race_is_retried_on_the_fresh_state(
    hand: Domain, make_world, sparql_url: str
) -> None:
    other = make_world(hand, sparql(sparql_url))
    unregister = register_store("sparql-racing", lambda c: RacingBackend(c, other, races=2))
    try:
        kb = KnowledgeBase(hand, KBConfig(store="sparql-racing", url=sparql_url))
        changed = kb.perceive("ALICE", {"BROWN_BOOK": [("isOn", "BEDSIDE_TABLE")]}, step=7)
        assert changed == ["BROWN_BOOK"]
        # one record, none lost or doubled by the two refused attempts
        assert [(r.how, r.step) for r in other.provenance("ALICE")] == [("perceived", 7)]
        assert other.values("ALICE", "BROWN_BOOK", "isOn") == ["BEDSIDE_TABLE"]
        kb.close()
    finally:
        unregister()
    unregister = register_store(
        "sparql-racing", lambda c: RacingBackend(c, other, races=CONFLICT_ATTEMPTS)
    )
    try:
        hopeless = KnowledgeBase(hand, KBConfig(store="sparql-racing", url=sparql_url))
        with pytest.raises(KnowledgeBaseError, match=f"each of {CONFLICT_ATTEMPTS} attempts"):
            hopeless.tell("BOB", {"BROWN_BOOK": [("isOn", "KITCHEN_TABLE")]}, step=8)
        hopeless.close()
    finally:
        unregister()
    other.close()


def test_refreshing_lock_refreshes_once_per_outermost_entry() -> None:
    calls: list[int] = []
    lock = RefreshingLock(lambda: calls.append(1))
    with lock:
        assert lock.nested
        with lock:
            pass
    assert calls == [1] and not lock.nested
    lock.acquire()  # closing takes the lock without asking the store
    lock.release()
    assert calls == [1]


def test_export_import_and_the_rdflib_view(
    any_world: KnowledgeBase, domain: Domain, sparql_url: str, tmp_path: Path
) -> None:
    history(any_world)
    path = tmp_path / "dataset.nq"
    any_world.export(path)
    served = KnowledgeBase.import_(path, domain, sparql(sparql_url))
    same_state(any_world, served)
    again = tmp_path / "again.trig"
    served.export(again)  # the writes graph is bookkeeping: not exported
    assert "urn:bahis:graph:writes" not in again.read_text()
    assert canonical(KnowledgeBase.import_(again, domain).quads()) == canonical(any_world.quads())
    with rdflib_quiet():
        robot = served.dataset.get_graph(URIRef("urn:bahis:graph:robot"))
    assert robot is not None and len(robot) > 0
    with pytest.raises(KnowledgeBaseError, match="holds data"):
        KnowledgeBase.import_(path, domain, sparql(sparql_url))
    served.close()


def test_close_leaves_only_the_revision(hand: Domain, make_world, sparql_url: str) -> None:
    kb = make_world(hand, sparql(sparql_url))
    kb.close()
    kb.close()
    with pytest.raises(KnowledgeBaseError, match="closed"):
        kb.divergences()
    with KnowledgeBase(hand, sparql(sparql_url)) as probe:
        rows = probe.sparql("SELECT ?p WHERE { GRAPH <urn:bahis:graph:writes> { ?s ?p ?o } }")
    assert rows == [{"p": "urn:bahis:store:revision"}]


PLAYER = """
import sys
from kb import KBConfig
from scenarios.world.situation import Situation, SituationConfig, load_scenario
config = SituationConfig(kb=KBConfig(store="sparql", url=sys.argv[1]))
situation = Situation(load_scenario("flat"), config)
print("ready", flush=True)
sys.stdin.readline()
situation.play()
situation.kb.close()
print("played", flush=True)
"""

ASKER = """
import json, sys
from kb import KBConfig, KnowledgeBase
from ontology import load_domain
kb = KnowledgeBase(load_domain("flat"), KBConfig(store="sparql", url=sys.argv[1]))
for line in sys.stdin:
    print(json.dumps([d.as_dict() for d in kb.divergences("ALICE")]), flush=True)
kb.close()
"""


def test_two_processes_share_one_server(sparql_url: str) -> None:
    """One process plays the flat's perception updates into the server, another asks
    divergence: opened before the events, it sees them when it asks after."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}

    def spawn(code: str) -> subprocess.Popen[str]:
        return subprocess.Popen([sys.executable, "-c", textwrap.dedent(code), sparql_url],
                                stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
                                env=env, cwd=ROOT)

    def ask(process: subprocess.Popen[str]) -> list[dict[str, str | None]]:
        assert process.stdin is not None and process.stdout is not None
        process.stdin.write("?\n")
        process.stdin.flush()
        return json.loads(process.stdout.readline())

    player = spawn(PLAYER)
    assert player.stdout is not None and player.stdin is not None
    assert player.stdout.readline().strip() == "ready"  # the initial state is in the server
    asker = spawn(ASKER)
    try:
        assert ask(asker) == []  # before the events: Alice believes what the robot knows
        player.stdin.write("go\n")
        player.stdin.flush()
        assert player.stdout.readline().strip() == "played"
        rows = ask(asker)
        assert {r["subject"] for r in rows} == {"BROWN_BOOK"}
        assert {"agent": "ALICE", "subject": "BROWN_BOOK", "property": "isOn",
                "robot_value": "KITCHEN_TABLE", "agent_value": "BEDSIDE_TABLE"} in rows
        from scenarios.world.situation import Situation, load_scenario

        embedded = Situation(load_scenario("flat"))
        embedded.play()
        assert rows == [d.as_dict() for d in embedded.kb.divergences("ALICE")]
    finally:
        for process in (player, asker):
            if process.stdin is not None:
                process.stdin.close()
            process.wait(timeout=60)
    assert (player.returncode, asker.returncode) == (0, 0)
