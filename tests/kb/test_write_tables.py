"""The write path's remembered work changes nothing but the work.

A knowledge base remembers, across writes and dialogues, the Oxigraph quad of each rdflib quad
and the Oxigraph term of each rdflib term (`kb.backend.ox_quads`), the digest of each set of
compared facts and each subject's share of its graph's digest (`kb.updates`), the terms of the
belief records (`kb.provenance`) and each resolved ``(relation, object)`` item. A simulated
session (dialogues from one restored world, the same states coming back) must leave exactly
the store, mirror, provenance and divergences that working everything out every time leaves.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import pytest

import kb.backend
import kb.provenance
import kb.updates
from kb import KnowledgeBase
from ontology.domain import Domain


class _Forgetful(dict[Any, Any]):
    """A table that never keeps anything: every lookup misses, as without the table."""

    def __setitem__(self, key: Any, value: Any) -> None:
        pass


_TABLES = [(kb.backend, "_QUADS"), (kb.backend, "_TERMS"), (kb.updates, "_DIGESTS"),
           (kb.updates, "_TERMS"), (kb.provenance, "_NODES"), (kb.provenance, "_STEPS"),
           (kb.provenance, "_CAUSES")]


@pytest.fixture
def fresh_tables() -> Iterator[None]:
    """Empty process-wide tables, so a test sees only its own knowledge bases' terms."""
    for module, name in _TABLES:
        getattr(module, name).clear()
    yield
    for module, name in _TABLES:
        getattr(module, name).clear()


def _state(world: KnowledgeBase) -> tuple[object, ...]:
    return (
        sorted(world.quads()),
        world.facts(),
        [d.as_dict() for d in world.divergences(fresh=True)],
        [d.as_dict() for d in world.divergences()],
        [world.revision(agent) for agent in (None, "ALICE", "BOB")],
        [(r.how, r.subject, r.step, r.cause, r.rule, r.fact)
         for agent in ("ALICE", "BOB") for r in world.provenance(agent, inferred=True)],
    )


def _session(world: KnowledgeBase) -> list[tuple[object, ...]]:
    """Three dialogues from one world: the robot moves a book, both humans see it (the same
    triples in two graphs), one is told, one withdraws a belief; then the world is reset and
    the records rewound, so the next dialogue writes the same quads, digests and records."""
    start = {"BROWN_BOOK": [("isOn", "BEDSIDE_TABLE"), ("isIn", "BEDROOM")]}
    moved = {"BROWN_BOOK": [("isOn", "KITCHEN_TABLE"), ("isIn", "KITCHEN")]}
    world.perceive("ALICE", start, step=0, cause="at first")
    world.perceive("BOB", start, step=0, cause="at first")
    mark = world.provenance_mark()
    states = []
    for dialogue in range(3):
        world.update_robot(moved, step=1, cause="the robot moved it")
        world.perceive("ALICE", moved, step=2, cause="she saw it")
        world.perceive("BOB", {"RED_BOOK": [("isOn", "BEDSIDE_TABLE")]}, step=2,
                       cause=f"dialogue {dialogue % 2}")
        world.withdraw("ALICE", "RED_BOOK", step=3, cause="not there")
        world.inform("BOB", "BROWN_BOOK", step=4, cause="the robot said so")
        states.append(_state(world))
        world.update_robot(start, step=5, cause="reset")
        world.inject("ALICE", start, step=5, cause="reset")
        world.inject("BOB", {**start, "RED_BOOK": []}, step=5, cause="reset")
        world.rewind_provenance(mark)
        states.append(_state(world))
    return states


@pytest.mark.parametrize(("domain", "store"), [("hand", "memory"), ("hand", "oxigraph"),
                                               ("flat", "oxigraph")], indirect=True)
def test_remembered_conversions_digests_and_terms_change_no_result(
    make_world: Any, domain: Domain, store: str, fresh_tables: None,
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    remembered = make_world(domain, store)
    with_tables = _session(remembered)
    remembered.close()
    if store == "oxigraph":
        assert kb.backend._QUADS and kb.backend._TERMS  # the session did use them
    assert kb.updates._DIGESTS and kb.provenance._NODES

    for module, name in _TABLES:
        monkeypatch.setattr(module, name, _Forgetful())
    worked_out = make_world(domain, store)
    worked_out._resolved = _Forgetful()
    assert _session(worked_out) == with_tables
    worked_out.close()


def test_tables_stay_bounded(
    monkeypatch: pytest.MonkeyPatch, make_world: Any, hand: Domain, fresh_tables: None
) -> None:
    monkeypatch.setattr(kb.backend, "_QUADS_MAX", 8)
    monkeypatch.setattr(kb.updates, "_DIGESTS_MAX", 4)
    monkeypatch.setattr(kb.provenance, "_TERMS_MAX", 2)
    world = make_world(hand, "oxigraph")
    states = _session(world)
    assert len(kb.backend._QUADS) <= 8 and len(kb.updates._DIGESTS) <= 4
    assert len(kb.updates._TERMS) <= 4 and len(kb.provenance._NODES) <= 2
    # the reset brings the same dataset back (the revisions count the writes)
    assert states[0][:4] != states[1][:4] and states[1][:4] == states[3][:4]
    world.close()
