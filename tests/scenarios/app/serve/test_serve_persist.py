"""``bahis serve --kb DIR`` survives ``kill -9``; ``--store sparql --kb URL`` keeps the KB in a
SPARQL server; the journal refuses what it cannot restore."""

from __future__ import annotations

import json
import signal

import pytest
from serve_support import start_server, stop_server

from kb import KBConfig
from scenarios.app.client import Client, ClientError, Dialogue
from scenarios.app.serve import Service
from scenarios.app.serve.journal import JOURNAL_NAME, Header, Journal, JournalError, empty_store
from scenarios.app.serve.run import open_world


def _everything(client: Client) -> dict[str, object]:
    """What a restart must keep: every agent's facts and divergence, the true poses, the
    provenance of every human's beliefs."""
    return {"facts": client.facts(), "divergence": client.divergence(), "world": client.world(),
            "provenance": {h: client.provenance(h) for h in ("ALICE", "BOB")}}


def test_kill_9_and_a_restart_keep_every_committed_fact(tmp_path):
    store = tmp_path / "kb"
    process, client = start_server("--kb", str(store))
    try:
        client.perceive(objects=[{"id": "GREEN_BOOK", "position": [11.4, 3.55, 0.55]}],
                        agents=[{"id": "BOB", "position": [6.0, 1.0], "yaw_deg": 45}])
        client.event({"move": "BOB", "to": "BEDROOM"})
        dialogue = client.dialogue("ALICE")
        told = dialogue.say("bring me the book on my bedside table")
        executed = dialogue.say("yes")
        assert told["summary_action"] == "inform-divergent-belief"
        assert executed["executed"] == {"action": "bring", "object": "BROWN_BOOK",
                                        "to": "ALICE"}
        # handed the book she was just told about, she believes it where she got it
        assert [d for d in client.divergence("ALICE") if d["subject"] == "BROWN_BOOK"] == []
        before = _everything(client)
    finally:
        process.send_signal(signal.SIGKILL)
        process.wait()
    kinds = [next(iter(e)) for e in map(json.loads, (store / JOURNAL_NAME).read_text()
                                        .splitlines()[1:])]
    assert kinds == ["perception", "event", "dialogue", "tell", "execute"]

    process, client = start_server("--kb", str(store))
    try:
        after = _everything(client)
        for key in before:
            assert after[key] == before[key], key
        with pytest.raises(ClientError, match="before the server restarted") as lost:
            Dialogue(client, dialogue.id, dialogue.user, {}).say("thanks")
        assert lost.value.status == 404
        assert client.dialogue("BOB").id != dialogue.id  # ids are not reused
    finally:
        stop_server(process)


@pytest.fixture
def service(request, flat_scenario):
    """Served from a SPARQL server for the test that asks for ``sparql_url`` (the ``live``
    server of conftest serves this one)."""
    url = request.getfixturevalue("sparql_url")
    situation, journal, replay = open_world(flat_scenario, KBConfig(store="sparql", url=url))
    assert journal is None and replay == []  # no journal: the store is the server's
    served = Service(situation)
    yield served
    served.close()
    situation.kb.close()


def test_the_kb_lives_in_a_sparql_server(flat_scenario, sparql_url, live):
    from kb import KnowledgeBase

    Client(live.url, token="s3cret").perceive(
        objects=[{"id": "BROWN_BOOK", "position": [11.3, 3.5, 0.55]}])
    # another process reading the SPARQL server sees what the post changed
    other = KnowledgeBase(flat_scenario.domain, KBConfig(store="sparql", url=sparql_url))
    try:
        assert ("isOn", "BEDSIDE_TABLE") in other.facts_about(None, "BROWN_BOOK")
        assert [d.as_dict() for d in other.divergences()] == live.service.divergence()
    finally:
        other.close()


def test_a_restart_replays_the_journal_in_process(flat_scenario, tmp_path):
    """The same restart without processes: a store rebuilt from its journal answers as the
    one that wrote it, and the journal's torn last line is dropped."""
    config = KBConfig(path=tmp_path / "kb")
    situation, journal, _ = open_world(flat_scenario, config)
    service = Service(situation, journal=journal)
    service.perceive({"objects": [{"id": "BROWN_BOOK", "position": [11.3, 3.5, 0.55]}]})
    service.event({"move": "BOB", "to": "BEDROOM"})
    before = (service.facts(), service.divergence(), service.world(),
              service.provenance("BOB"))
    service.close()
    situation.kb.close()
    with open(tmp_path / "kb" / JOURNAL_NAME, "a", encoding="utf-8") as torn:
        torn.write('{"perception": {"obje')  # the crash came in the middle of a line
    situation, journal, replay = open_world(flat_scenario, config)
    service = Service(situation, journal=journal)
    try:
        assert service.replay(replay) == 2
        assert (service.facts(), service.divergence(), service.world(),
                service.provenance("BOB")) == before
        with pytest.raises(JournalError, match="in use by another bahis serve"):
            Journal.reopen(tmp_path / "kb")
    finally:
        service.close()
        situation.kb.close()


def test_the_journal_refuses_what_it_cannot_restore(tmp_path):
    Journal.create(tmp_path, Header("flat-swap", True)).close()
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(JournalError, match="notes.txt, which is neither"):
        empty_store(tmp_path)
    (tmp_path / JOURNAL_NAME).write_text('{"journal": "bahis serve journal", "version": 1, '
                                         '"scenario": "flat-swap", "events_played": true}\n'
                                         'not json\n{"event": {}}\n')
    with pytest.raises(JournalError, match=r"bahis-serve.jsonl:2: not a JSON line"):
        Journal.reopen(tmp_path)
