"""A Python client of ``bahis serve``, for scripts and robot processes (standard library only).

It speaks the server's JSON API: what each agent believes, where beliefs diverge, SPARQL
queries, perception and event inputs, dialogue sessions, and the live event stream::

    from scenarios.app.client import Client

    bahis = Client("http://127.0.0.1:8000", token="s3cret")
    for d in bahis.divergences("ALICE"):
        print(d.as_dict())    # {'agent': 'ALICE', 'subject': 'BROWN_BOOK', ...}

    with bahis.stream() as events:          # connected: nothing posted from now on is missed
        bahis.perceive(objects=[{"id": "BROWN_BOOK", "position": [2.0, 3.0, 0.75]}])
        for event in events:
            if event.type == "divergence":
                print(event.data["appeared"])
                break

    dialogue = bahis.dialogue("ALICE", policy="ba-hdc")
    print(dialogue.greeting["text"])
    print(dialogue.say("bring me the book on my bedside table")["text"])

It also speaks the part of `scenarios.world.Situation` and `kb.KnowledgeBase` a script reading
beliefs uses (``play()``, ``.kb``, ``divergences``, ``provenance``, ``export``), so a script
written against a situation in process runs against a server with its construction line
changed to ``situation = Client(url)``.

Errors the server answers (4xx/5xx) raise `ClientError` with its one-line message and status.
"""

from __future__ import annotations

import json
import urllib.error
import urllib.parse
import urllib.request
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import TracebackType
from typing import Any

from kb.divergence import Divergence
from kb.records import BeliefRecord
from ontology.errors import BahisError


class ClientError(BahisError, RuntimeError):
    """The server refused a request (``status``: its HTTP status) or could not be reached
    (``status`` 0)."""

    def __init__(self, message: str, status: int = 0) -> None:
        super().__init__(message)
        self.status = status


@dataclass(frozen=True)
class StreamEvent:
    """One Server-Sent Event: ``type`` (``facts``, ``divergence``, ``turn``, ``world``),
    its ``data`` and its ``id`` (a counter per stream)."""

    type: str
    data: dict[str, Any]
    id: str | None = None


class EventStream:
    """The open event stream (`Client.stream`): iterate over its `StreamEvent`s; close it (or
    use it as a context manager) when done."""

    def __init__(self, response: Any) -> None:
        self._response = response
        self._lines = iter(response)
        self._first_comment = self._read_comment()

    def _read_comment(self) -> str:
        """The server's opening comment: after it the stream is registered on the server."""
        line = next(self._lines, b"").decode("utf-8").rstrip("\r\n")
        next(self._lines, b"")
        return line

    def __iter__(self) -> Iterator[StreamEvent]:
        kind, data, ident = "message", list[str](), None
        for raw in self._lines:
            line = raw.decode("utf-8").rstrip("\r\n")
            if not line:
                if data:
                    yield StreamEvent(kind, json.loads("\n".join(data)), ident)
                    if kind == "overflow":
                        return
                kind, data, ident = "message", [], None
            elif line.startswith(":"):
                continue
            else:
                name, _, value = line.partition(":")
                value = value[1:] if value.startswith(" ") else value
                if name == "event":
                    kind = value
                elif name == "data":
                    data.append(value)
                elif name == "id":
                    ident = value

    def close(self) -> None:
        """Disconnects."""
        self._response.close()

    def __enter__(self) -> EventStream:
        return self

    def __exit__(self, kind: type[BaseException] | None, error: BaseException | None,
                 trace: TracebackType | None) -> None:
        self.close()


@dataclass
class Dialogue:
    """A dialogue session on the server: its ``id``, the robot's ``greeting``, and `say`."""

    client: Client
    id: str
    user: str
    greeting: dict[str, Any]
    turns: list[dict[str, Any]] = field(default_factory=list)

    def say(self, text: str, gesture: str | None = None) -> dict[str, Any]:
        """The user's turn (``gesture``: the id of what she points at); returns the robot's
        (the ``chat --json`` object: turn, summary_action, act, text, executed)."""
        turn: dict[str, Any] = self.client._request("POST", f"/api/dialogues/{self.id}/turns",
                                                    {"text": text, "gesture": gesture})
        self.turns.append(turn)
        return turn


class Client:
    """The client of one server.

    Args:
        url: the server's address, e.g. ``http://127.0.0.1:8000``.
        token: the server's ``--token`` (needed for perception, events and dialogues).
        timeout: seconds to wait for an answer.
    """

    def __init__(self, url: str, token: str | None = None, timeout: float = 30.0) -> None:
        self.url = url.rstrip("/")
        self.token = token
        self.timeout = timeout

    # ------------------------------------------------------------------ plumbing
    def _open(self, method: str, path: str, body: Any = None,
              timeout: float | None = None) -> Any:
        data = None if body is None else json.dumps(body).encode("utf-8")
        request = urllib.request.Request(f"{self.url}{path}", data=data, method=method)
        if data is not None:
            request.add_header("Content-Type", "application/json")
        if self.token is not None:
            request.add_header("Authorization", f"Bearer {self.token}")
        try:
            return urllib.request.urlopen(request, timeout=timeout or self.timeout)
        except urllib.error.HTTPError as error:
            try:
                message = json.loads(error.read()).get("error", error.reason)
            except (ValueError, AttributeError):
                message = str(error.reason)
            raise ClientError(f"{method} {path}: {error.code}: {message}", error.code) from None
        except urllib.error.URLError as error:
            raise ClientError(f"{self.url}: cannot connect ({error.reason})") from None

    def _request(self, method: str, path: str, body: Any = None) -> Any:
        with self._open(method, path, body) as response:
            return json.loads(response.read())

    # ------------------------------------------------------------------ as a situation
    @property
    def kb(self) -> Client:
        """The server's knowledge base: this client (`divergences`, `provenance`, `export`,
        `sparql`... as `kb.KnowledgeBase` has them), as ``situation.kb`` in process."""
        return self

    def play(self) -> list[str]:
        """Plays the rest of the server's event script (nothing once played, which a server
        does when it starts unless told not to); returns the events played."""
        result: list[str] = self._request("POST", "/api/play", {})["played"]
        return result

    @staticmethod
    def _query(path: str, **params: str | None) -> str:
        given = {k: v for k, v in params.items() if v is not None}
        return f"{path}?{urllib.parse.urlencode(given)}" if given else path

    # ------------------------------------------------------------------ reads
    def agents(self) -> list[dict[str, Any]]:
        """Every agent: id, kind, position, yaw_deg, view cone..."""
        result: list[dict[str, Any]] = self._request("GET", "/api/agents")
        return result

    def world(self) -> dict[str, Any]:
        """Rooms, walls, doors, furniture, objects (true poses) and agents."""
        result: dict[str, Any] = self._request("GET", "/api/world")
        return result

    def facts(self, agent: str | None = None) -> dict[str, list[list[str]]]:
        """Each agent's facts (the ``bahis facts --json`` document)."""
        result: dict[str, list[list[str]]] = self._request(
            "GET", self._query("/api/facts", agent=agent))
        return result

    def divergence(self, agent: str | None = None) -> list[dict[str, str | None]]:
        """Where humans' beliefs differ from the robot's (``bahis divergence --json`` rows)."""
        result: list[dict[str, str | None]] = self._request(
            "GET", self._query("/api/divergence", agent=agent))
        return result

    def divergences(self, agent: str | None = None) -> list[Divergence]:
        """`divergence` as `kb.Divergence` objects, as `kb.KnowledgeBase.divergences` gives
        them in process."""
        return [Divergence(str(row["agent"]), str(row["subject"]), str(row["property"]),
                           row["robot_value"], row["agent_value"])
                for row in self.divergence(agent)]

    def provenance(self, agent: str, subject: str | None = None,
                   inferred: bool = False) -> list[BeliefRecord]:
        """Why and when ``agent`` believes what she does (about ``subject``): the
        `kb.BeliefRecord`s `kb.KnowledgeBase.provenance` gives in process."""
        rows = self._request("GET", self._query("/api/provenance", agent=agent, subject=subject,
                                                inferred="true" if inferred else None))
        return [BeliefRecord(row["agent"], row["subject"], row["how"], int(row["step"]),
                             row["cause"], row.get("rule", ""),
                             tuple(row["fact"]) if row.get("fact") else None)
                for row in rows]

    def export(self, path: str | Path, format: str | None = None) -> None:  # noqa: A002
        """Writes the server's whole dataset to ``path`` (atomically), as
        `kb.KnowledgeBase.export`: ``format`` ``"trig"`` or ``"nquads"``; None: from the
        suffix (.nq -> N-Quads), TriG otherwise."""
        from scenarios.files import atomic_write_bytes

        path = Path(path)
        if format is None:
            format = "nquads" if path.suffix.lower() == ".nq" else "trig"  # noqa: A001
        with self._open("GET", self._query("/api/export", format=format)) as response:
            data = response.read()
        atomic_write_bytes(path, data)

    def beliefs(self, agent: str) -> list[dict[str, Any]]:
        """Where a human believes each object is, beside its true position."""
        result: list[dict[str, Any]] = self._request(
            "GET", self._query("/api/beliefs", agent=agent))
        return result

    def sparql(self, query: str) -> list[dict[str, str | None]] | bool:
        """A SPARQL query: SELECT rows (variable -> value), or ASK's answer."""
        document = self._request("GET", self._query("/api/sparql", query=query))
        if "boolean" in document:
            return bool(document["boolean"])
        names = document["head"].get("vars", [])
        return [{name: row[name]["value"] if name in row else None for name in names}
                for row in document["results"]["bindings"]]

    # ------------------------------------------------------------------ writes
    def perceive(self, objects: Sequence[Mapping[str, Any]] = (),
                 agents: Sequence[Mapping[str, Any]] = ()) -> dict[str, Any]:
        """New true poses: objects ``{"id", "position": [x, y, z], "yaw_deg"}``, agents
        ``{"id", "position": [x, y], "yaw_deg", "head_height"}``; returns what changed."""
        body: dict[str, Any] = {}
        if objects:
            body["objects"] = [dict(o) for o in objects]
        if agents:
            body["agents"] = [dict(a) for a in agents]
        result: dict[str, Any] = self._request("POST", "/api/perception", body)
        return result

    def event(self, event: Mapping[str, Any]) -> dict[str, Any]:
        """One scenario event, e.g. ``{"move": "ALICE", "to": "BEDROOM"}``."""
        result: dict[str, Any] = self._request("POST", "/api/events", dict(event))
        return result

    def dialogue(self, user: str | None = None, policy: str = "ba-hdc") -> Dialogue:
        """A new dialogue session as ``user`` (default: the first human)."""
        answer = self._request("POST", "/api/dialogues", {"user": user, "policy": policy})
        return Dialogue(self, answer["id"], answer["user"], answer["turn"])

    # ------------------------------------------------------------------ the stream
    def stream(self, limit: int | None = None, timeout: float | None = None) -> EventStream:
        """Connects to the event stream (``limit``: the server ends it after that many
        events; ``timeout``: seconds one read may wait — the server sends a keepalive every
        15 s)."""
        path = self._query("/api/stream", limit=None if limit is None else str(limit))
        return EventStream(self._open("GET", path, timeout=timeout or self.timeout))

    def events(self, limit: int | None = None) -> Iterator[StreamEvent]:
        """The stream's events as they come (connects on the first ``next``)."""
        with self.stream(limit) as events:
            yield from events


__all__ = ["Client", "ClientError", "Dialogue", "EventStream", "StreamEvent"]
