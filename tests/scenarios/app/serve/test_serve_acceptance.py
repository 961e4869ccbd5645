"""The acceptance script: ``bahis serve flat`` in its own process (a real uvicorn on a free
loopback port), driven by the Python client.

After the event script the brown book is on the kitchen table and ALICE, in the living room
facing north, still believes it is on her bedside table. The robot tells her where it is (a
``tell`` event), so she believes what is true; then a perception post moves BROWN_BOOK onto
BEDSIDE_TABLE, which she cannot see: her divergence appears in the stream and in
``/api/divergence``, a dialogue as ALICE gets the inform-divergent-belief answer,
``/api/sparql`` answers a SELECT across graphs and refuses an UPDATE, and a write without the
token is 401.
"""

from __future__ import annotations

import pytest
from serve_support import start_server, stop_server

from scenarios.app.client import Client, ClientError

TOKEN = "acceptance-token"


@pytest.fixture
def server():
    process, client = start_server(token=TOKEN)
    yield client, process
    stop_server(process)


def test_the_acceptance_script(server):
    client, process = server
    assert {d["subject"] for d in client.divergence("ALICE")} == {"BROWN_BOOK"}
    client.event({"tell": "ALICE", "about": "BROWN_BOOK"})
    assert client.divergence("ALICE") == []
    with client.stream(timeout=60) as stream:
        answer = client.perceive(objects=[{"id": "BROWN_BOOK", "position": [11.3, 3.5, 0.55]}])
        assert "ALICE" not in answer["perceived"]
        appeared = None
        for event in stream:
            if event.type == "divergence" and event.data["agent"] == "ALICE":
                appeared = event.data["appeared"]
                break
    expected = {"agent": "ALICE", "subject": "BROWN_BOOK", "property": "isOn",
                "robot_value": "BEDSIDE_TABLE", "agent_value": "KITCHEN_TABLE"}
    assert expected in appeared
    assert expected in client.divergence("ALICE")
    assert [d.as_dict() for d in client.divergences("ALICE")] == client.divergence("ALICE")

    dialogue = client.dialogue("ALICE", policy="ba-hdc")
    assert dialogue.greeting["summary_action"] == "greet"
    turn = dialogue.say("bring me the book on the kitchen table")
    assert turn["summary_action"] == "inform-divergent-belief"
    assert "bedroom" in turn["text"]

    rows = client.sparql("SELECT ?g ?place WHERE { GRAPH ?g { ?book oro:isOn ?place . "
                         "FILTER(STRENDS(STR(?book), 'BROWN_BOOK')) } }")
    places = {row["g"].rsplit(":", 1)[-1]: row["place"].rsplit("#", 1)[-1] for row in rows}
    assert places == {"ALICE": "KITCHEN_TABLE", "BOB": "BEDSIDE_TABLE", "robot": "BEDSIDE_TABLE"}
    with pytest.raises(ClientError) as refused:
        client.sparql("DELETE WHERE { GRAPH ?g { ?s ?p ?o } }")
    assert refused.value.status == 403
    assert expected in client.divergence("ALICE")  # the update did nothing

    anonymous = Client(client.url)
    with pytest.raises(ClientError) as unauthorised:
        anonymous.perceive(agents=[{"id": "ALICE", "position": [11.0, 1.5]}])
    assert unauthorised.value.status == 401
    assert process.poll() is None
