"""``bahis serve``'s HTTP API through the ASGI test client: reads, writes, the token, the
read-only SPARQL endpoint, dialogue sessions, one-line 4xx errors and the lock."""

from __future__ import annotations

import threading

from serve_support import TOKEN
from starlette.testclient import TestClient

from scenarios.app.serve.web import make_app

FALSE_BELIEF = "bring me the book on my bedside table"


def test_agents_and_world_describe_the_flat(client):
    agents = client.get("/api/agents").json()
    assert [(a["id"], a["kind"]) for a in agents] == [("ROBOT", "robot"), ("ALICE", "human"),
                                                      ("BOB", "human")]
    alice = agents[1]
    assert alice["position"] == [6.8, 2.6] and alice["yaw_deg"] == 90.0
    world = client.get("/api/world").json()
    assert [r["id"] for r in world["rooms"]] == ["KITCHEN", "LIVING_ROOM", "BEDROOM"]
    book = next(o for o in world["objects"] if o["id"] == "BROWN_BOOK")
    assert book["position"][:2] == [2.2, 3.1] or abs(book["position"][0] - 2.0) < 0.5
    assert book["colour"] == "brown" and len(world["walls"]) > 4


def test_the_view_cone_stops_at_the_walls(client):
    alice = next(a for a in client.get("/api/agents").json() if a["id"] == "ALICE")
    # she stands in the living room (5 < x < 10, y < 4) facing north: nothing drawn beyond it
    for x, y in alice["view"]:
        assert 4.8 <= x <= 10.2 and y <= 4.2


def test_facts_and_divergence_have_the_cli_shapes(client):
    facts = client.get("/api/facts", params={"agent": "ALICE"}).json()
    assert ["BROWN_BOOK", "isOn", "BEDSIDE_TABLE"] in facts["ALICE"]
    rows = client.get("/api/divergence", params={"agent": "ALICE"}).json()
    assert {"agent": "ALICE", "subject": "BROWN_BOOK", "property": "isOn",
            "robot_value": "KITCHEN_TABLE", "agent_value": "BEDSIDE_TABLE"} in rows
    beliefs = client.get("/api/beliefs", params={"agent": "ALICE"}).json()
    book = next(b for b in beliefs if b["id"] == "BROWN_BOOK")
    assert book["differs"] and book["position"] != book["true_position"]


def test_unknown_ids_and_bad_input_answer_one_line_4xx(client):
    cases = [
        (client.get("/api/divergence", params={"agent": "ALICEE"}), 404, "did you mean ALICE"),
        (client.post("/api/perception", content=b"{not json"), 400, "invalid JSON"),
        (client.post("/api/perception", json={"objects": [{"id": "BROWN_BOK",
                                                           "position": [1, 2, 0]}]}),
         404, "did you mean BROWN_BOOK"),
        (client.post("/api/perception", json={"objects": [{"id": "BROWN_BOOK",
                                                           "position": [1, "x", 0]}]}),
         400, "perception.objects[0].position"),
        (client.post("/api/perception", json={"agents": [{"id": "ALICE", "position": [1, 2],
                                                          "yaw_deg": "north"}]}),
         400, "perception.agents[0].yaw_deg"),
        (client.post("/api/events", json={"move": "ALICE", "to": "BEDROM"}), 400,
         "did you mean BEDROOM"),
        (client.post("/api/dialogues", json={"user": "ALICE", "policy": "ba-hcd"}), 400,
         "did you mean ba-hdc"),
        (client.post("/api/dialogues/d99/turns", json={"text": "hi"}), 404, "unknown dialogue"),
        (client.post("/api/dialogues", json=["ALICE"]), 400, "expected a JSON object"),
        (client.get("/api/nothing"), 404, "/api/nothing"),
    ]
    for response, status, words in cases:
        assert response.status_code == status, (response.status_code, response.text)
        error = response.json()["error"]
        assert words in error and "\n" not in error and "Traceback" not in error


def test_writes_need_the_token_reads_do_not(service):
    with TestClient(make_app(service, TOKEN)) as anonymous:
        assert anonymous.get("/api/divergence").status_code == 200
        assert anonymous.get("/api/sparql", params={"query": "ASK { }"}).status_code == 200
        for path, body in [("/api/perception", {"agents": [{"id": "ALICE",
                                                            "position": [11, 2]}]}),
                           ("/api/events", {"move": "ALICE", "to": "BEDROOM"}),
                           ("/api/dialogues", {"user": "ALICE"})]:
            response = anonymous.post(path, json=body)
            assert response.status_code == 401 and "Bearer" in response.json()["error"]
            wrong = anonymous.post(path, json=body, headers={"Authorization": "Bearer nope"})
            assert wrong.status_code == 401
        assert service.situation.step == 7  # nothing was applied


def test_sparql_answers_queries_across_graphs_and_refuses_updates(client):
    query = ("SELECT ?g ?place WHERE { GRAPH ?g { ?book oro:isOn ?place . "
             "FILTER(STRENDS(STR(?book), 'BROWN_BOOK')) } } ORDER BY ?g")
    for response in (client.get("/api/sparql", params={"query": query}),
                     client.post("/api/sparql", data={"query": query}),
                     client.post("/api/sparql", content=query,
                                 headers={"Content-Type": "application/sparql-query"})):
        assert response.status_code == 200, response.text
        assert response.headers["content-type"].startswith("application/sparql-results+json")
        bindings = response.json()["results"]["bindings"]
        places = {b["g"]["value"].rsplit(":", 1)[-1]: b["place"]["value"].rsplit("#", 1)[-1]
                  for b in bindings}
        assert places == {"ALICE": "BEDSIDE_TABLE", "BOB": "KITCHEN_TABLE",
                          "robot": "KITCHEN_TABLE"}
        assert bindings[0]["g"]["type"] == "uri"
    before = client.app.state.service.situation.kb.quads()
    refused = [
        client.get("/api/sparql", params={"query": "INSERT DATA { <urn:a> <urn:b> <urn:c> }"}),
        client.post("/api/sparql", data={"update": "CLEAR ALL"}),
        client.post("/api/sparql", content="DROP ALL",
                    headers={"Content-Type": "application/sparql-update"}),
        client.get("/api/sparql", params={"query": "LOAD <http://example.org/x.ttl>"}),
        client.get("/api/sparql", params={
            "query": "SELECT * WHERE { SERVICE <http://127.0.0.1:9/q> { ?s ?p ?o } }"}),
    ]
    for response in refused:
        assert response.status_code == 403, response.text
        assert "refused" in response.json()["error"]
    assert client.app.state.service.situation.kb.quads() == before
    broken = client.get("/api/sparql", params={"query": "SELEC ?x WHERE {"})
    assert broken.status_code == 400 and "syntax" in broken.json()["error"]


def test_a_perception_post_changes_facts_and_divergence(client):
    # ALICE (in the living room, facing north) cannot see the living-room table: GREEN_BOOK
    # leaves it for the bedside table behind her back
    response = client.post("/api/perception", json={"objects": [
        {"id": "GREEN_BOOK", "position": [11.4, 3.55, 0.55]}]})
    assert response.status_code == 200, response.text
    changed = {c["agent"]: c for c in response.json()["changed"]}
    assert ["GREEN_BOOK", "isOn", "BEDSIDE_TABLE"] in changed["ROBOT"]["added"]
    assert "ALICE" not in response.json()["perceived"]
    rows = client.get("/api/divergence", params={"agent": "ALICE"}).json()
    assert {"agent": "ALICE", "subject": "GREEN_BOOK", "property": "isOn",
            "robot_value": "BEDSIDE_TABLE", "agent_value": "LIVING_ROOM_TABLE"} in rows


def test_an_event_is_played_like_a_script_event(client):
    response = client.post("/api/events", json={"move": "ALICE", "to": "BEDROOM"})
    assert response.status_code == 200, response.text
    alice = next(a for a in client.get("/api/agents").json() if a["id"] == "ALICE")
    assert alice["room"] == "BEDROOM"


def test_dialogue_sessions_are_independent(client):
    first = client.post("/api/dialogues", json={"user": "ALICE", "policy": "ba-hdc"}).json()
    second = client.post("/api/dialogues", json={"user": "ALICE", "policy": "hdc"}).json()
    assert first["id"] != second["id"] and first["turn"]["summary_action"] == "greet"
    aware = client.post(f"/api/dialogues/{first['id']}/turns", json={"text": FALSE_BELIEF})
    plain = client.post(f"/api/dialogues/{second['id']}/turns", json={"text": FALSE_BELIEF})
    assert aware.json()["summary_action"] == "inform-divergent-belief"
    assert plain.json()["summary_action"] != "inform-divergent-belief"
    assert "kitchen" in aware.json()["text"]
    listed = {d["id"]: d for d in client.get("/api/dialogues").json()}
    assert listed[first["id"]]["turns"] == 2 and listed[second["id"]]["policy"] == "hdc"
    assert client.get(f"/api/dialogues/{first['id']}").json()["turns"][1]["user"] == FALSE_BELIEF


def test_an_executed_command_changes_the_world(client):
    sid = client.post("/api/dialogues", json={"user": "ALICE"}).json()["id"]
    client.post(f"/api/dialogues/{sid}/turns", json={"text": FALSE_BELIEF})
    turn = client.post(f"/api/dialogues/{sid}/turns", json={"text": "ok, bring it to me"}).json()
    assert turn["executed"] == {"action": "bring", "object": "BROWN_BOOK", "to": "ALICE"}
    book = next(o for o in client.get("/api/world").json()["objects"] if o["id"] == "BROWN_BOOK")
    assert 6.0 < book["position"][0] < 7.6  # handed to her in the living room
    rows = client.get("/api/divergence", params={"agent": "ALICE"}).json()
    assert not [r for r in rows if r["agent_value"] == "BEDSIDE_TABLE"]  # she saw it come
    over = client.post(f"/api/dialogues/{sid}/turns", json={"text": "thanks"})
    assert over.status_code == 409 and "over" in over.json()["error"]


def test_a_pointing_gesture_is_checked_and_used(client):
    sid = client.post("/api/dialogues", json={"user": "BOB"}).json()["id"]
    bad = client.post(f"/api/dialogues/{sid}/turns", json={"text": "that", "gesture": "SHELFF"})
    assert bad.status_code == 404 and "did you mean SHELF" in bad.json()["error"]
    turn = client.post(f"/api/dialogues/{sid}/turns",
                       json={"text": "bring me that", "gesture": "RED_MUG"}).json()
    assert "RED_MUG" in turn["act"]


def test_a_crash_in_one_session_leaves_the_others_working(client, monkeypatch):
    service = client.app.state.service
    broken = client.post("/api/dialogues", json={"user": "ALICE"}).json()["id"]
    healthy = client.post("/api/dialogues", json={"user": "BOB"}).json()["id"]

    def crash(*args, **kwargs):
        raise RuntimeError("policy exploded")

    monkeypatch.setattr(service.session(broken).manager, "respond", crash)
    response = client.post(f"/api/dialogues/{broken}/turns", json={"text": "hello"})
    assert response.status_code == 500 and "policy exploded" in response.json()["error"]
    again = client.post(f"/api/dialogues/{broken}/turns", json={"text": "hello"})
    assert again.status_code == 409
    fine = client.post(f"/api/dialogues/{healthy}/turns", json={"text": "bring me the red book"})
    assert fine.status_code == 200 and fine.json()["turn"] == 2
    assert client.get("/api/divergence").status_code == 200


def test_a_divergence_read_never_sees_half_an_update(service):
    """Readers in threads while perception posts move BROWN_BOOK back and forth under BOB's
    eyes: every read equals the divergence of one whole state, never the robot's graph
    updated and BOB's not yet."""
    kitchen = {"objects": [{"id": "BROWN_BOOK", "position": [2.0, 3.0, 0.75]}]}
    bedside = {"objects": [{"id": "BROWN_BOOK", "position": [11.4, 3.55, 0.55]}]}
    # BOB (after the script, in the bedroom) watches the bedside table: each move rewrites the
    # robot's graph, then his
    whole = set()
    for document in (bedside, kitchen):
        service.perceive(document)
        whole.add(tuple(map(str, service.divergence())))
    seen: list[tuple[str, ...]] = []
    stop = threading.Event()

    def read() -> None:
        while not stop.is_set():
            seen.append(tuple(map(str, service.divergence())))

    readers = [threading.Thread(target=read) for _ in range(2)]
    for reader in readers:
        reader.start()
    for _ in range(6):
        service.perceive(bedside)
        service.perceive(kitchen)
    stop.set()
    for reader in readers:
        reader.join(timeout=30)
    assert seen and set(seen) <= whole


def test_twenty_sessions_interleaved_with_perception_over_http(live):
    """20 dialogue sessions in threads, each two turns, while perception posts move a book
    back and forth over real HTTP: no error, no lost turn, every session's turns in order."""
    import httpx

    headers = {"Authorization": f"Bearer {TOKEN}"}
    errors: list[str] = []
    results: dict[str, list[int]] = {}

    def talk(user: str) -> None:
        with httpx.Client(base_url=live.url, headers=headers, timeout=120) as http:
            opened = http.post("/api/dialogues", json={"user": user})
            if opened.status_code != 200:
                errors.append(opened.text)
                return
            sid = opened.json()["id"]
            numbers = [opened.json()["turn"]["turn"]]
            for text in ("bring me the book on my bedside table", "the brown one"):
                turn = http.post(f"/api/dialogues/{sid}/turns", json={"text": text})
                if turn.status_code != 200:
                    errors.append(turn.text)
                    return
                numbers.append(turn.json()["turn"])
            results[sid] = numbers

    def perceive() -> None:
        with httpx.Client(base_url=live.url, headers=headers, timeout=120) as http:
            for i in range(6):
                x = 2.0 + 0.1 * (i % 2)
                answer = http.post("/api/perception", json={"objects": [
                    {"id": "GREEN_BOOK", "position": [x, 2.9, 0.75]}]})
                if answer.status_code != 200:
                    errors.append(answer.text)

    threads = [threading.Thread(target=talk, args=(("ALICE", "BOB")[i % 2],))
               for i in range(20)]
    threads.append(threading.Thread(target=perceive))
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(timeout=300)
    assert errors == []
    assert len(results) == 20 and all(numbers == [1, 2, 3] for numbers in results.values())
    listed = {d["id"]: d["turns"] for d in live.service.dialogues()}
    assert all(listed[sid] == 3 for sid in results)


def test_serve_starts_after_the_event_script_unless_told(monkeypatch):
    import scenarios.app.serve.run as run
    from scenarios.app.cli import main

    steps = []
    monkeypatch.setattr(run, "serve", lambda situation, **options: steps.append(
        (situation.step, options["port"], options["token"])) or 0)
    assert main(["serve", "flat", "--port", "8123", "--token", "t"]) == 0
    assert main(["serve", "flat", "--no-events"]) == 0
    assert steps == [(7, 8123, "t"), (0, 8000, None)]


def test_a_port_in_use_is_a_one_line_error(service):
    import socket

    import pytest

    from ontology.errors import BahisError
    from scenarios.app.serve.run import serve

    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        with pytest.raises(BahisError, match=f"--port {port}: cannot listen on 127.0.0.1"):
            serve(service.situation, port=port)
