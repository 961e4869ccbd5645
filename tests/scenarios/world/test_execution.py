"""Fission: executing commands in the world, perception by whoever sees it, and world reset."""

from __future__ import annotations

import pytest

from scenarios.format.model import MoveEvent
from scenarios.world import Situation, load_scenario
from scenarios.world.execution import ExecutionError, execute, plan
from scenarios.world.snapshot import WorldSnapshot


@pytest.fixture(scope="module")
def world():
    situation = Situation(load_scenario("flat"))
    situation.play()  # ALICE still believes BROWN_BOOK is on BEDSIDE_TABLE
    return situation, WorldSnapshot(situation)


@pytest.fixture
def flat(world):
    situation, snapshot = world
    yield situation
    snapshot.restore()


def kinds(steps):
    return [s.kind for s in steps]


def test_plans(flat):
    assert kinds(plan(flat, ("bring", "BROWN_BOOK", "ALICE"))) == [
        "moveTo", "grasp", "moveTo", "release"]
    assert kinds(plan(flat, ("move", "WHITE_MUG", "KITCHEN_TABLE"))) == [
        "moveTo", "open", "grasp", "close", "moveTo", "release"]
    assert kinds(plan(flat, ("move", "GREEN_BOOK", "TOY_BOX"))) == [
        "moveTo", "grasp", "moveTo", "open", "release", "close"]


def test_a_move_puts_the_object_on_the_destination(flat):
    report = execute(flat, ("move", "GREEN_BOOK", "SHELF"))
    assert ("isOn", "SHELF") in flat.kb.facts_about(None, "GREEN_BOOK")
    assert [a.describe() for a in report.plan][-1] == "release(GREEN_BOOK, SHELF)"


def test_a_brought_object_is_in_the_users_hands(flat):
    report = execute(flat, ("bring", "BROWN_BOOK", "ALICE"))
    assert "BROWN_BOOK" in report.perceived["ALICE"]
    assert "BROWN_BOOK" not in {d.subject for d in flat.kb.divergences("ALICE")}
    assert ("reaches", "BROWN_BOOK") in flat.kb.facts_about(None, "ALICE")


def test_executing_while_someone_is_away_creates_her_divergence(flat):
    assert ("isOn", "KITCHEN_COUNTER") in flat.kb.facts_about("BOB", "GREEN_BOTTLE")
    assert "GREEN_BOTTLE" not in {d.subject for d in flat.kb.divergences("BOB")}
    flat.apply(MoveEvent(agent="BOB", to_room="BEDROOM", yaw_deg=0.0))
    execute(flat, ("move", "GREEN_BOTTLE", "KITCHEN_TABLE"))
    rows = [d for d in flat.kb.divergences("BOB") if d.subject == "GREEN_BOTTLE"]
    assert any(d.property == "isOn" and d.robot_value == "KITCHEN_TABLE"
               and d.agent_value == "KITCHEN_COUNTER" for d in rows)


def test_the_watcher_sees_it_happen(flat):
    execute(flat, ("bring", "RED_BOOK", "BOB"))  # BOB watches the bedside table and gets it
    assert "RED_BOOK" not in {d.subject for d in flat.kb.divergences("BOB")}


def test_restore_gives_back_the_world_exactly(world):
    situation, snapshot = world
    kb, reasoner = situation.kb, situation.reasoner
    objects = sorted(kb.individuals())

    def state():
        return (kb.facts(), [d.as_dict() for d in kb.divergences()],
                {h: sorted(kb.known_subjects(h)) for h in kb.humans},
                [reasoner.pose_of(o) for o in reasoner.bodies],
                {h: [reasoner.believed_pose(h, o) for o in reasoner.bodies
                     if o in objects] for h in kb.humans},
                reasoner.agent_pose("ROBOT"), situation.step)

    before = state()
    reasoner.believe_pose("ALICE", "BLUE_MUG", reasoner.pose_on("BLUE_MUG", "BED").xyz)
    kb.tell("ALICE", {"BROWN_BOOK": kb.facts_about(None, "BROWN_BOOK")}, step=9)
    for command in (("bring", "BROWN_BOOK", "ALICE"), ("move", "RED_BALL", "KITCHEN_TABLE"),
                    ("move", "BLUE_BOOK", "TOY_BOX")):
        execute(situation, command)
    assert state() != before
    snapshot.restore()
    assert state() == before
    execute(situation, ("move", "GREEN_BOOK", "SHELF"))  # the restored reasoner still works
    assert ("isOn", "SHELF") in kb.facts_about(None, "GREEN_BOOK")
    snapshot.restore()
    assert state() == before


def test_a_command_about_something_not_in_the_world_is_refused(flat):
    with pytest.raises(ExecutionError, match="not an object"):
        execute(flat, ("bring", "KITCHEN_TABLE", "ALICE"))
    with pytest.raises(ExecutionError, match="no such place"):
        execute(flat, ("move", "BROWN_BOOK", "GARDEN"))


def test_a_reset_reads_the_robots_graph_only_when_something_wrote_it(world, monkeypatch):
    situation, snapshot = world
    kb = situation.kb
    snapshot.restore()
    before = kb.facts(kb.robot)
    read: list[object] = []
    facts = kb.facts
    monkeypatch.setattr(kb, "facts", lambda agent=None: read.append(agent) or facts(agent))
    for _ in range(2):  # the reset after a reset that rewrote the graph is not fooled either
        execute(situation, ("move", "GREEN_BOOK", "SHELF"))
        assert ("isOn", "SHELF") in kb.facts_about(None, "GREEN_BOOK")
        snapshot.restore()
        assert kb.robot in read and facts(kb.robot) == before
        read.clear()
    kb.tell("ALICE", {"BROWN_BOOK": kb.facts_about(None, "BROWN_BOOK")}, step=9)  # hers only
    snapshot.restore()
    assert kb.robot not in read
    assert {d.subject for d in kb.divergences("ALICE")} == {"BROWN_BOOK"}  # hers is back
