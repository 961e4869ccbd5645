"""Remembered transitions (`reasoner.memo`): a reasoner that restores what it computed before
reports, writes and answers exactly what one that computes everything does, and does remember
(the world reset of a simulation replays the same commands from the same state)."""

from __future__ import annotations

from dataclasses import replace

import pytest
from reasoner_world import build
from test_snapshot import CONFIGS, RecordingKB, setup, spec

from reasoner import GeometryConfig
from reasoner.memo import Transition, TransitionMemo


def _open_box(r, kb):
    r.set_open("TOY_BOX", True)


def _bring_book(r, kb):
    r.place_on("BROWN_BOOK", "KITCHEN_TABLE")


def _alice_to_kitchen(r, kb):
    r.move_agent("ALICE", (5.0, 3.0), 0.0)
    r.look_at("ALICE", "RED_BOOK")


def _alice_there_and_back(r, kb):
    """The same stance as at the start, reached through a move: only the lineage differs."""
    pose = r.agent_pose("ALICE")
    r.move_agent("ALICE", (5.0, 3.0), 0.0)
    r.move_agent("ALICE", (pose.x, pose.y), pose.yaw_deg)


def _beliefs(r, kb):
    pose = r.pose_on("BLUE_BALL", "BEDSIDE_TABLE")
    r.believe_pose("ALICE", "BLUE_BALL", pose.xyz, pose.yaw_deg, step=13, cause="injected")
    kb.tell("BOB", {"RED_BOOK": [("isOn", "KITCHEN_TABLE"), ("isIn", "KITCHEN")]}, step=13,
            cause="told")


def _swap(r, kb):
    r.swap("RED_BOOK", "BROWN_BOOK")


def _hide_book(r, kb):
    r.place_in("BROWN_BOOK", "TOY_BOX")


SCRIPTS = {
    "open": [_open_box], "bring": [_bring_book], "open+bring": [_open_box, _bring_book],
    "alice": [_alice_to_kitchen], "there-and-back": [_alice_there_and_back],
    "beliefs": [_beliefs], "swap": [_swap], "hide": [_hide_book],
    "hide+open": [_hide_book, _open_box], "beliefs+bring": [_beliefs, _bring_book],
    "nothing": [],
}
ORDER = ["nothing", "bring", "open", "bring", "open+bring", "alice", "there-and-back", "beliefs",
         "open", "swap", "hide", "hide+open", "beliefs", "alice", "beliefs+bring", "bring", "hide",
         "there-and-back", "open+bring", "swap", "hide+open"]


def _dialogues(config: GeometryConfig) -> tuple[list[str], list[str], object]:
    """Every script of ORDER from the same snapshot (as a simulation's dialogues): the update
    reports, the writes, and every query's answer after each."""
    kb = RecordingKB()
    r = build(spec(), kb, config)
    setup(r)
    snap = r.snapshot()
    reports: list[str] = []
    for step, name in enumerate(ORDER, start=20):
        r.restore(snap)
        kb.writes.append(f"--- {name}")
        for part in SCRIPTS[name]:
            part(r, kb)
        performers = {"ROBOT": {"BROWN_BOOK"}} if "bring" in name else None
        reports.append(repr(replace(r.update(step, name, performers), elapsed_s=0.0)))
        r.place_on("RED_BOOK", "BEDSIDE_TABLE")  # and a move no script made before
        reports.append(repr(replace(r.update(step, "after", None), elapsed_s=0.0)))
        for body in r.bodies:
            reports.append(repr((body, r.relations_of(body), r.is_open(body))))
            for agent in ("ROBOT", "ALICE", "BOB"):
                reports.append(repr((agent, body, r.can_see(agent, body),
                                     r.can_reach(agent, body))))
            for who in ("ALICE", "BOB"):
                reports.append(repr((who, body, r.believed_relations(who, body))))
    return reports, kb.writes, r


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_remembering_changes_nothing_but_the_work(name):
    config = CONFIGS[name]
    computed, computed_writes, _ = _dialogues(replace(config, transition_memo_mb=0))
    remembered, remembered_writes, r = _dialogues(config)
    assert remembered == computed
    assert remembered_writes == computed_writes
    state = r._state
    assert state.sight.memo.hits >= 5  # the repeated dialogues were restored, not cast
    assert state.truth.memo.hits >= 5
    assert sum(w.model.memo.hits for w in state.worlds.values()) >= 5
    assert state.sight.memo.misses and state.truth.memo.misses  # and new ones computed


def test_off_remembers_nothing():
    _, _, r = _dialogues(replace(GeometryConfig(), transition_memo_mb=0))
    assert r._state.sight.memo.hits == r._state.truth.memo.hits == 0


def test_the_memo_stays_within_its_budget():
    memo = TransitionMemo(budget_bytes=10_000)
    for k in range(100):
        memo.put(("key", k), Transition((bytes(100),), frozenset()), [bytes(1000)])
    assert memo._bytes <= memo.budget
    assert memo.get(("key", 99)) is not None  # the newest kept,
    assert memo.get(("key", 0)) is None  # the oldest gone
    assert memo.lineage_after(1, "a") == memo.lineage_after(1, "a") != memo.lineage_after(1, "b")


def test_negative_budget_is_refused():
    with pytest.raises(ValueError, match="transition_memo_mb"):
        GeometryConfig(transition_memo_mb=-1)
