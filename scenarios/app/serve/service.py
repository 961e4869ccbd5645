"""The service behind ``bahis serve``: one situation, its dialogue sessions, and what changed.

Everything that reads or writes the world goes through one lock (`Service.lock`), so a reader
never sees half of an update: a perception post rewrites the robot's graph and then every
human's, and a divergence read waits for both. Writes are short (one reasoner update), which
is what makes a single writer enough here.

What changed is learnt from the knowledge base's own subscriptions (`kb.KnowledgeBase.subscribe`):
one per domain relation (``facts`` events: the solutions added and removed per agent) and the
built-in ``"divergence"`` one (``divergence`` events: rows appeared and resolved). They are
collected while the lock is held, so each write publishes exactly what *it* changed, in order,
to every listener (the stream), together with ``world`` (the new true poses) and ``turn``
(a dialogue turn) events.

With a `scenarios.app.serve.journal.Journal`, every committed write is also appended to it
(before it is answered), as the normalised input that reproduces it, and `Service.replay`
applies such entries again: how ``bahis serve --kb DIR`` comes back after a restart.

A learnt policy without a policy file is trained (once, then shared by the sessions) outside
the lock: the other requests go on meanwhile.
"""

from __future__ import annotations

import itertools
import json
import threading
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, TypeVar

from his import DialogueConfig, DialogueManager, NBest, SystemTurn
from kb.rules.subscriptions import Event as KBEvent
from ontology.errors import BahisError, UnknownNameError
from scenarios.app.serve import plan
from scenarios.app.serve.inputs import RequestError, read_field, read_object, read_vector
from scenarios.app.serve.journal import Journal
from scenarios.world.situation import Situation

Listener = Callable[[str, dict[str, Any]], None]
"""Receives every published event: its type (``facts``, ``divergence``, ``turn``, ``world``)
and its data."""

POLICIES = ("hdc", "ba-hdc", "learnt", "ba-learnt")
PERCEPTION_CAUSE = "perception (POST /api/perception)"
EVENTS_SOURCE = "POST /api/events"  # an event's provenance names it (replays included)
EXPORT_FORMATS = {"trig": "application/trig", "nquads": "application/n-quads"}

T = TypeVar("T")
TurnObserver = Callable[["Session", SystemTurn], None]
"""Called with a session and the robot's answer, before an executed command is carried out."""


@dataclass(frozen=True)
class ServiceConfig:
    """How the service runs.

    Attributes:
        max_sessions: dialogue sessions kept at once (the oldest finished one is dropped to
            make room; when none is finished a new one is refused with 429).
        policy_file: the trained policy the ``learnt`` / ``ba-learnt`` sessions load.
    """

    max_sessions: int = 64
    policy_file: str | None = None


@dataclass
class Session:
    """One dialogue: its manager (its own policy and user) and the turns so far."""

    id: str
    user: str
    policy: str
    manager: DialogueManager
    turns: list[dict[str, Any]]
    seen_step: int
    failed: str | None = None

    def as_json(self) -> dict[str, Any]:
        """The session as ``GET /api/dialogues/{id}`` answers it."""
        return {"id": self.id, "user": self.user, "policy": self.policy,
                "done": self.manager.done, "failed": self.failed, "turns": self.turns}


class Net:
    """What a sequence of additions and removals changed in the end (each item once)."""

    def __init__(self) -> None:
        self.added: dict[Any, None] = {}
        self.removed: dict[Any, None] = {}

    def add(self, items: Any) -> None:
        """Items that appeared (cancelling an earlier removal)."""
        for item in items:
            if self.removed.pop(item, 0) == 0:
                self.added[item] = None

    def remove(self, items: Any) -> None:
        """Items that went (cancelling an earlier addition)."""
        for item in items:
            if self.added.pop(item, 0) == 0:
                self.removed[item] = None

    def added_sorted(self) -> list[Any]:
        """The net additions, sorted."""
        return sorted(self.added, key=str)

    def removed_sorted(self) -> list[Any]:
        """The net removals, sorted."""
        return sorted(self.removed, key=str)

    def __bool__(self) -> bool:
        return bool(self.added or self.removed)


class Service:
    """The world of one scenario, served.

    Args:
        situation: a loaded (and usually played) situation.
        config: limits and policies.

    Example:
        >>> from scenarios.world.situation import load_scenario
        >>> situation = Situation(load_scenario("flat"))
        >>> _ = situation.play()
        >>> service = Service(situation)
        >>> sorted({row["subject"] for row in service.divergence("ALICE")})
        ['BROWN_BOOK']
        >>> service.close()
    """

    def __init__(self, situation: Situation, config: ServiceConfig | None = None,
                 journal: Journal | None = None) -> None:
        self.situation = situation
        self.config = config or ServiceConfig()
        self.journal = journal
        self.lock = threading.RLock()
        self._training = threading.Lock()  # one learnt policy trained at a time
        self._factories: dict[str, Callable[[], Any]] = {}
        self._before_restart = 0  # dialogue ids up to this one were opened before a restart
        self._listeners: list[Listener] = []
        self._sessions: dict[str, Session] = {}
        self._ids = itertools.count(1)
        self._batch: list[tuple[str, KBEvent]] = []
        kb = situation.kb
        self._subscriptions: list[int] = []
        for name, relation in sorted(kb.domain.relations.items()):
            self._subscriptions.append(kb.subscribe(
                [("?s", f"<{relation.iri}>", "?o")], self._collector(name), on="both"))
        self._subscriptions.append(kb.subscribe("divergence", self._collector("divergence"),
                                                on="both"))

    def _collector(self, name: str) -> Callable[[KBEvent], None]:
        """A subscription's callback: keeps its events for the write under way."""

        def collect(event: KBEvent) -> None:
            self._batch.append((name, event))

        return collect

    def close(self) -> None:
        """Ends the knowledge-base subscriptions (and closes the journal)."""
        with self.lock:
            for subscription in self._subscriptions:
                self.situation.kb.unsubscribe(subscription)
            self._subscriptions = []
            if self.journal is not None:
                self.journal.close()
                self.journal = None

    # ------------------------------------------------------------------ the journal
    def _commit(self, entry: dict[str, Any]) -> None:
        """Journals one write that succeeded (durable before it is answered)."""
        if self.journal is None:
            return
        try:
            self.journal.append({**entry, "step": self.situation.step})
        except OSError as error:
            raise RequestError(f"the write was applied but could not be journaled "
                               f"({error.strerror}): a restart would lose it", status=500) from None

    def replay(self, entries: list[dict[str, Any]], where: str = "journal") -> int:
        """Applies journaled writes again, in order (a restart); returns how many. Nothing is
        journaled or published meanwhile.

        Raises:
            JournalError: an entry that is not one or does not replay to its recorded step
                (the scenario changed since it was journaled).
        """
        from scenarios.app.serve.journal import JournalError
        from scenarios.world.execution import execute

        situation = self.situation
        with self.lock:
            journal, self.journal = self.journal, None
            try:
                for number, entry in enumerate(entries, 2):
                    at = f"{where}:{number}"
                    try:
                        if "perception" in entry:
                            self._perceived(entry["perception"])
                        elif "event" in entry:
                            self._apply_event(entry["event"], EVENTS_SOURCE)
                        elif "play" in entry:
                            situation.play()
                        elif "tell" in entry:
                            situation.kb.tell(entry["tell"], {entry["about"]: [
                                (str(r), str(o)) for r, o in entry["facts"]]},
                                step=int(entry["at"]), cause=str(entry["cause"]))
                        elif "execute" in entry:
                            execute(situation, tuple(entry["execute"]))
                        elif "dialogue" in entry:
                            number_of = int(str(entry["dialogue"]).lstrip("d"))
                            self._before_restart = max(self._before_restart, number_of)
                        else:
                            raise JournalError(f"{at}: unknown entry {json.dumps(entry)[:60]}")
                    except (KeyError, TypeError, ValueError) as error:
                        raise JournalError(f"{at}: malformed entry ({error!r})") from None
                    except BahisError as error:
                        if isinstance(error, JournalError):
                            raise
                        raise JournalError(f"{at}: does not replay ({error})") from None
                    if situation.step != entry.get("step"):
                        raise JournalError(
                            f"{at}: replays to step {situation.step}, journaled at step "
                            f"{entry.get('step')} (was the scenario changed since?)")
                self._batch = []  # what the replay changed is the state, not news
                self._ids = itertools.count(self._before_restart + 1)
            finally:
                self.journal = journal
        return len(entries)

    # ------------------------------------------------------------------ listeners
    def listen(self, listener: Listener) -> Callable[[], None]:
        """Calls ``listener(type, data)`` for every event published; returns the function that
        stops it. Listeners are called with the lock held, in the order of the writes."""
        with self.lock:
            self._listeners.append(listener)

        def stop() -> None:
            with self.lock:
                if listener in self._listeners:
                    self._listeners.remove(listener)

        return stop

    def _publish(self, kind: str, data: dict[str, Any]) -> None:
        for listener in list(self._listeners):
            listener(kind, data)

    def _flush(self, world_changed: bool) -> list[dict[str, Any]]:
        """Publishes what the last write changed; returns its ``facts`` changes."""
        batch, self._batch = self._batch, []
        step = self.situation.step
        # one write may be several knowledge-base updates (the robot's graph, then each
        # human's): what appeared and went again within the write cancels out
        facts_net: dict[str, Net] = {}
        rows_net: dict[str, Net] = {}
        for name, event in batch:
            if name == "divergence":
                net = rows_net.setdefault(event.agent, Net())
                net.add(tuple(r.items()) for r in event.added)
                net.remove(tuple(r.items()) for r in event.removed)
            else:
                net = facts_net.setdefault(event.agent, Net())
                net.add((r.get("s"), name, r.get("o")) for r in event.added)
                net.remove((r.get("s"), name, r.get("o")) for r in event.removed)
        facts = [{"agent": agent, "time": step, "added": [list(f) for f in net.added_sorted()],
                  "removed": [list(f) for f in net.removed_sorted()]}
                 for agent, net in facts_net.items() if net]
        for entry in facts:
            self._publish("facts", entry)
        for agent, net in rows_net.items():
            if net:
                self._publish("divergence", {
                    "agent": agent, "time": step,
                    "appeared": [dict(r) for r in net.added_sorted()],
                    "resolved": [dict(r) for r in net.removed_sorted()]})
        if world_changed:
            self._publish("world", {"time": step, "objects": plan.objects_json(self.situation),
                                    "agents": plan.agents_json(self.situation)})
        return facts

    # ------------------------------------------------------------------ reads
    def _agent(self, agent: str | None, humans_only: bool = False) -> str | None:
        if agent is None:
            return None
        known = self.situation.humans if humans_only else (self.situation.robot,
                                                           *self.situation.humans)
        if agent not in known:
            raise UnknownNameError("human" if humans_only else "agent", agent, known)
        return agent

    def agents(self) -> list[dict[str, Any]]:
        """``GET /api/agents``."""
        with self.lock:
            return plan.agents_json(self.situation)

    def world(self, agent: str | None = None) -> dict[str, Any]:
        """``GET /api/world`` (``agent``: a human whose misplaced beliefs are labelled)."""
        with self.lock:
            return plan.world_json(self.situation, self._agent(agent, humans_only=True))

    def facts(self, agent: str | None = None) -> dict[str, list[list[str]]]:
        """``GET /api/facts``: the ``bahis facts --json`` document."""
        from scenarios.app.tables import marked_facts

        with self.lock:
            return marked_facts(self.situation.kb, self._agent(agent))

    def divergence(self, agent: str | None = None) -> list[dict[str, str | None]]:
        """``GET /api/divergence``: the ``bahis divergence --json`` document."""
        with self.lock:
            return [d.as_dict() for d in
                    self.situation.kb.divergences(self._agent(agent, humans_only=True))]

    def beliefs(self, agent: str) -> list[dict[str, Any]]:
        """``GET /api/beliefs``: where a human believes the objects are."""
        with self.lock:
            return plan.beliefs_json(self.situation, str(self._agent(agent, humans_only=True)))

    def sparql(self, query: str) -> list[dict[str, str | None]] | bool:
        """A read-only query (the caller has checked it is one)."""
        with self.lock:
            return self.situation.kb.sparql(query)

    # ------------------------------------------------------------------ writes
    def perceive(self, document: Any) -> dict[str, Any]:
        """``POST /api/perception``: new true poses, then one reasoner update."""
        body = read_object(document, "perception", ("objects", "agents"))
        objects = read_field(body, "objects", "perception", list, "a list of objects", False) or []
        agents = read_field(body, "agents", "perception", list, "a list of agents", False) or []
        situation = self.situation
        known = [o.id for o in situation.scenario.objects]
        moves: list[tuple[str, tuple[float, ...], float | None]] = []
        for i, entry in enumerate(objects):
            where = f"perception.objects[{i}]"
            item = read_object(entry, where, ("id", "position", "yaw_deg"))
            name = read_field(item, "id", where, str, "an object id")
            if name not in known:
                raise UnknownNameError("object", name, known)
            position = read_vector(item, "position", where, 3)
            yaw = read_field(item, "yaw_deg", where, (int, float), "a number", False)
            moves.append((name, position or (), None if yaw is None else float(yaw)))
        walks: list[tuple[str, tuple[float, ...], float | None, float | None]] = []
        for i, entry in enumerate(agents):
            where = f"perception.agents[{i}]"
            item = read_object(entry, where, ("id", "position", "yaw_deg", "head_height"))
            name = str(self._agent(read_field(item, "id", where, str, "an agent id")))
            position = read_vector(item, "position", where, 2)
            yaw = read_field(item, "yaw_deg", where, (int, float), "a number", False)
            head = read_field(item, "head_height", where, (int, float), "a number", False)
            if head is not None and not 0 < head < 3:
                raise RequestError(f"{where}.head_height: expected metres in (0, 3), got {head}")
            walks.append((name, position or (), None if yaw is None else float(yaw),
                          None if head is None else float(head)))
        if not moves and not walks:
            raise RequestError("perception: nothing perceived (give objects or agents)")
        normalised = {
            "objects": [{"id": n, "position": list(p), "yaw_deg": y} for n, p, y in moves],
            "agents": [{"id": n, "position": list(p), "yaw_deg": y, "head_height": h}
                       for n, p, y, h in walks]}
        with self.lock:
            report = self._perceived(normalised)
            changed = self._flush(world_changed=True)
            self._commit({"perception": normalised})
            return {"time": situation.step, "changed": changed,
                    "perceived": {h: list(s) for h, s in report.perceived.items() if s},
                    "withdrawn": {h: list(s) for h, s in report.withdrawn.items() if s}}

    def _perceived(self, body: Mapping[str, Any]) -> Any:
        """Applies a validated perception body: the new poses, then one reasoner update."""
        situation = self.situation
        reasoner = situation.reasoner
        for item in body["objects"]:
            reasoner.set_pose(item["id"], tuple(item["position"]), item["yaw_deg"])
        for item in body["agents"]:
            reasoner.move_agent(item["id"], tuple(item["position"]), yaw_deg=item["yaw_deg"])
            if item["head_height"] is not None:
                reasoner.set_head_height(item["id"], item["head_height"])
        situation.step += 1
        return reasoner.update(step=situation.step, cause=PERCEPTION_CAUSE)

    def event(self, document: Any) -> dict[str, Any]:
        """``POST /api/events``: one scenario event, in its YAML shape as JSON."""
        with self.lock:
            event, report = self._apply_event(document, EVENTS_SOURCE)
            changed = self._flush(world_changed=True)
            self._commit({"event": document})
            return {"time": self.situation.step, "event": event.describe(), "changed": changed,
                    "perceived": {h: list(s) for h, s in report.perceived.items() if s},
                    "withdrawn": {h: list(s) for h, s in report.withdrawn.items() if s}}

    def change(self, write: Callable[[Situation], T]) -> T:
        """Runs ``write(situation)`` under the lock, then publishes what it changed (as after
        an event); returns what ``write`` returns. For a caller's own kind of write (a trial
        resetting the world and setting up a false belief)."""
        with self.lock:
            result = write(self.situation)
            self._flush(world_changed=True)
            return result

    def _apply_event(self, document: Any, where: str) -> tuple[Any, Any]:
        from scenarios.format.parse_script import read_event

        event = read_event(self.situation.scenario, json.dumps(document), where)
        return event, self.situation.apply(event)

    def play(self, document: Any = None) -> dict[str, Any]:
        """``POST /api/play``: the rest of the scenario's event script (none once played)."""
        read_object({} if document is None else document, "play", ())
        with self.lock:
            reports = self.situation.play()
            changed = self._flush(world_changed=bool(reports))
            if reports:
                self._commit({"play": len(reports)})
            return {"time": self.situation.step, "played": [r.cause for r in reports],
                    "changed": changed}

    def provenance(self, agent: str, subject: str | None = None,
                   inferred: bool = False) -> list[dict[str, Any]]:
        """``GET /api/provenance``: `kb.KnowledgeBase.provenance` records as JSON."""
        from dataclasses import asdict

        with self.lock:
            kb = self.situation.kb
            if subject is not None and subject not in kb.individuals():
                raise UnknownNameError("subject", subject, kb.individuals())
            return [{**asdict(r), "fact": list(r.fact) if r.fact else None}
                    for r in kb.provenance(str(self._agent(agent)), subject, inferred)]

    def export(self, fmt: str = "trig") -> bytes:
        """``GET /api/export``: the whole dataset as TriG or N-Quads."""
        import tempfile
        from pathlib import Path

        if fmt not in EXPORT_FORMATS:
            raise RequestError(f"export: format must be one of {', '.join(EXPORT_FORMATS)}, "
                               f"got {fmt!r}")
        with tempfile.TemporaryDirectory(prefix="bahis-export-") as scratch:
            path = Path(scratch) / f"dataset.{'nq' if fmt == 'nquads' else 'trig'}"
            with self.lock:
                self.situation.kb.export(path, format=fmt)
            return path.read_bytes()

    # ------------------------------------------------------------------ dialogues
    def open_dialogue(self, document: Any) -> dict[str, Any]:
        """``POST /api/dialogues``: a new session, answered with the greeting."""
        body = read_object(document, "dialogue", ("user", "policy"))
        user = read_field(body, "user", "dialogue", str, "a human's id", False)
        policy = read_field(body, "policy", "dialogue", str, "a policy name", False) or "ba-hdc"
        if policy not in POLICIES:
            from ontology.errors import did_you_mean

            hint = did_you_mean(policy, POLICIES)
            raise RequestError(f"dialogue.policy: unknown policy {policy!r}"
                               + (f" (did you mean {hint}?)" if hint else "")
                               + f"; expected one of {', '.join(POLICIES)}")
        if user is not None:
            self._agent(user, humans_only=True)
        chosen = self._policy(policy)  # may train a policy: outside the lock
        with self.lock:
            self._make_room()
            situation = self.situation
            manager = DialogueManager(situation.kb, situation.kb.domain,
                                      user or situation.humans[0], chosen,
                                      DialogueConfig.for_policy(policy), step=situation.step)
            session = Session(f"d{next(self._ids)}", manager.user, policy, manager, [],
                              self.situation.step)
            turn = self._record(session, manager.start(), None, None)
            self._sessions[session.id] = session
            self._commit({"dialogue": session.id})
            return {"id": session.id, "user": session.user, "policy": policy, "turn": turn}

    def open_session(self, manager: DialogueManager, policy: str) -> dict[str, Any]:
        """A session around a manager the caller built (its own policy object), answered as
        ``POST /api/dialogues`` is."""
        with self.lock:
            self._make_room()
            session = Session(f"d{next(self._ids)}", manager.user, policy, manager, [],
                              self.situation.step)
            turn = self._record(session, manager.start(), None, None)
            self._sessions[session.id] = session
            return {"id": session.id, "user": session.user, "policy": policy, "turn": turn}

    def _policy(self, name: str) -> Any:
        """A new policy object for one session. A learnt one comes from the server's policy
        file, or, without one, from a policy trained on the first request and kept: the
        training holds no lock the other requests need."""
        from his import make_policy

        if name not in ("learnt", "ba-learnt"):
            return make_policy(name)
        with self._training:
            factory = self._factories.get(name)
            if factory is None:
                from scenarios.experiment import training

                if self.config.policy_file is None:
                    import sys

                    print(f"bahis serve: no --policy-file: training a {name} policy for the "
                          "first such session (the study's 60 dialogues); the server answers "
                          "other requests meanwhile", file=sys.stderr, flush=True)
                factory = training.policy_factory(self.situation.scenario, name,
                                                  self.config.policy_file, progress=False)
                self._factories[name] = factory
        return factory()

    def _make_room(self) -> None:
        if len(self._sessions) < self.config.max_sessions:
            return
        for sid, session in self._sessions.items():
            if session.manager.done or session.failed:
                del self._sessions[sid]
                return
        raise RequestError(f"too many open dialogues ({self.config.max_sessions}): finish one",
                           status=429)

    def session(self, sid: str) -> Session:
        """A session by id (404 when there is none)."""
        with self.lock:
            found = self._sessions.get(sid)
            if found is None:
                number = sid[1:] if sid.startswith("d") else ""
                if number.isdigit() and 0 < int(number) <= self._before_restart:
                    raise RequestError(f"unknown dialogue {sid!r}: it was opened before the "
                                       "server restarted (dialogues do not survive a restart; "
                                       "what they did does)", status=404)
                raise RequestError(f"unknown dialogue {sid!r}", status=404)
            return found

    def dialogues(self) -> list[dict[str, Any]]:
        """``GET /api/dialogues``: the open sessions, without their turns."""
        with self.lock:
            return [{"id": s.id, "user": s.user, "policy": s.policy, "done": s.manager.done,
                     "turns": len(s.turns)} for s in self._sessions.values()]

    def turn(self, sid: str, document: Any, observe: TurnObserver | None = None
             ) -> dict[str, Any]:
        """``POST /api/dialogues/{id}/turns``: the user's turn, answered with the robot's; an
        executed command is run in the world (and the observers' beliefs follow).
        ``observe(session, answer)`` sees the answer before the command is carried out."""
        body = read_object(document, "turn", ("text", "gesture"))
        text = read_field(body, "text", "turn", str, "the user's words")
        gesture = read_field(body, "gesture", "turn", str, "an individual's id or null", False)
        with self.lock:
            session = self.live_session(sid)
            self.check_gesture(gesture)
            return self.answer(session, text, text, gesture, observe=observe)

    def live_session(self, sid: str) -> Session:
        """A session that can take a turn (404 unknown, 409 over or failed)."""
        with self.lock:
            session = self.session(sid)
            if session.failed:
                raise RequestError(f"dialogue {sid} failed earlier ({session.failed}): open a "
                                   "new one", status=409)
            if session.manager.done:
                raise RequestError(f"dialogue {sid} is over: open a new one", status=409)
            return session

    def check_gesture(self, gesture: str | None) -> None:
        """A pointing target must be an individual of the world (404 with did-you-mean)."""
        if gesture is not None and gesture not in self.situation.kb.individuals():
            raise UnknownNameError("gesture target", gesture, self.situation.kb.individuals())

    def answer(self, session: Session, user_input: str | NBest, text: str | None,
               gesture: str | None, heard: dict[str, Any] | None = None,
               observe: TurnObserver | None = None) -> dict[str, Any]:
        """The robot's answer to one user turn of a live session, which the caller has taken
        the lock for: typed words or an N-best list of acts (a recognised recording, whose
        record ``heard`` is kept with the turn); ``observe(session, answer)`` sees the answer
        before an executed command is run in the world."""
        from scenarios.world.execution import execute

        manager = session.manager
        if session.seen_step != self.situation.step:
            manager.refresh()  # the world changed since its last turn
        told_before = len(manager.told)
        changes: list[Any] = []
        stop = self.situation.kb.on_belief_change(
            lambda change: changes.append(change) if change.how == "told" else None)
        try:
            reply = manager.respond(user_input, gesture)
        except BahisError:
            raise
        except Exception as error:  # noqa: BLE001 - one session's crash stays in it
            session.failed = f"{type(error).__name__}: {error}"
            raise RequestError(f"dialogue {session.id} failed: {session.failed}",
                               status=500) from None
        finally:
            stop()
            self._commit_tells(session.user, manager.told[told_before:], changes)
        if observe is not None:
            observe(session, reply)
        executed = None
        if reply.executed is not None:
            command = reply.executed
            report = execute(self.situation, command)
            executed = report.as_dict()
            self._commit({"execute": [command.action, command.object, command.to],
                          "dialogue": session.id})
        session.seen_step = self.situation.step
        turn = self._record(session, reply, text, gesture, executed, heard)
        self._flush(world_changed=executed is not None)
        return turn

    def _commit_tells(self, user: str, told: list[Any], changes: list[Any]) -> None:
        """Journals what a turn told its user (`his.DialogueManager.told`), with the step and
        cause the knowledge base recorded."""
        for subject, facts in told:
            change = next((c for c in changes if c.subject == subject), None)
            if change is not None:
                changes.remove(change)
            self._commit({"tell": user, "about": subject,
                          "facts": [list(pair) for pair in facts],
                          "cause": change.cause if change else "dialogue: told",
                          "at": change.step if change else self.situation.step})

    def _record(self, session: Session, answer: SystemTurn, text: str | None,
                gesture: str | None, executed: dict[str, Any] | None = None,
                heard: dict[str, Any] | None = None) -> dict[str, Any]:
        turn = answer.as_json()
        entry = {"user": text, "gesture": gesture, "system": turn, "execution": executed}
        if heard is not None:
            entry["heard"] = heard
        session.turns.append(entry)
        self._publish("turn", {"dialogue": session.id, "user": session.user, "text": text,
                               "gesture": gesture, "system": turn, "done": answer.done,
                               "execution": executed})
        return turn
