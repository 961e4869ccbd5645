"""The Sally-Anne false-belief situation at the level of the knowledge base."""

from __future__ import annotations

from kb import Divergence, KnowledgeBase


def zoned(world: KnowledgeBase) -> bool:
    """Whether the domain has the flat's zone rule (SWRL: what is in a room is in the room's
    zone), so that divergence also reports the derived ``inZone`` where the rooms differ."""
    return any(rule.name == "things are in the zone of their room" for rule in world.domain.rules)

ON_BEDSIDE = [("isOn", "BEDSIDE_TABLE"), ("isIn", "BEDROOM")]
ON_KITCHEN = [("isOn", "KITCHEN_TABLE"), ("isIn", "KITCHEN")]


def play(kb: KnowledgeBase) -> None:
    """ALICE sees the brown book on the bedside table and leaves; the robot swaps the books
    while BOB watches."""
    kb.perceive("ALICE", {"BROWN_BOOK": ON_BEDSIDE}, step=1, cause="event 1: look")
    kb.perceive("BOB", {"BROWN_BOOK": ON_BEDSIDE, "RED_BOOK": ON_KITCHEN}, step=1, cause="look")
    swap = {"BROWN_BOOK": ON_KITCHEN, "RED_BOOK": ON_BEDSIDE}
    kb.update_robot(swap, step=3, cause="event 3: swap")
    kb.perceive("BOB", swap, step=3, cause="event 3: BOB watches the swap")


def is_on(divergences: list[Divergence]) -> list[Divergence]:
    return [d for d in divergences if d.property == "isOn"]


def test_alice_holds_a_false_belief_about_the_brown_book(any_world: KnowledgeBase) -> None:
    world = any_world
    play(world)
    found = world.divergences("ALICE")
    assert is_on(found) == [
        Divergence("ALICE", "BROWN_BOOK", "isOn", "KITCHEN_TABLE", "BEDSIDE_TABLE")
    ]
    assert found[0].as_dict().keys() == {
        "agent",
        "subject",
        "property",
        "robot_value",
        "agent_value",
    }
    assert {d.subject for d in found} == {"BROWN_BOOK"}  # never saw RED_BOOK, BLUE_MUG


def test_one_row_per_relation_with_both_values(any_world: KnowledgeBase) -> None:
    """isIn is not functional, but her one room and the robot's one room pair up."""
    world = any_world
    play(world)
    assert world.divergences("ALICE") == [
        Divergence("ALICE", "BROWN_BOOK", "inZone", "SHARED_ZONE", "PRIVATE_ZONE"),  # derived
        Divergence("ALICE", "BROWN_BOOK", "isIn", "KITCHEN", "BEDROOM"),
        Divergence("ALICE", "BROWN_BOOK", "isOn", "KITCHEN_TABLE", "BEDSIDE_TABLE"),
    ][0 if zoned(world) else 1:]
    assert world.divergences("ALICE", fresh=True) == world.divergences("ALICE")


def test_bob_who_watched_the_swap_has_no_divergence(any_world: KnowledgeBase) -> None:
    world = any_world
    play(world)
    assert world.divergences("BOB") == []
    assert {d.agent for d in world.divergences()} == {"ALICE"}


def test_an_object_never_perceived_is_not_a_divergence(any_world: KnowledgeBase) -> None:
    world = any_world
    play(world)
    assert "RED_BOOK" not in world.known_subjects("ALICE")
    assert all(d.subject != "RED_BOOK" for d in world.divergences("ALICE"))


def test_withdrawal_gives_agent_value_none(any_world: KnowledgeBase) -> None:
    world = any_world
    play(world)
    assert world.withdraw("ALICE", "BROWN_BOOK", step=5, cause="sees the bedside table empty")
    assert world.facts_about("ALICE", "BROWN_BOOK") == []
    assert world.withdrawn_relations("ALICE", "BROWN_BOOK") == ["isIn", "isOn"]
    assert "BROWN_BOOK" in world.known_subjects("ALICE")
    assert world.divergences("ALICE") == [
        Divergence("ALICE", "BROWN_BOOK", "inZone", "SHARED_ZONE", None),  # derived
        Divergence("ALICE", "BROWN_BOOK", "isIn", "KITCHEN", None),
        Divergence("ALICE", "BROWN_BOOK", "isOn", "KITCHEN_TABLE", None),
    ][0 if zoned(world) else 1:]
    assert world.divergences("ALICE")[0].as_dict()["agent_value"] is None
    assert not world.withdraw("ALICE", "BROWN_BOOK", step=6)  # nothing left to withdraw


def test_tell_removes_the_divergence_and_records_provenance(any_world: KnowledgeBase) -> None:
    world = any_world
    play(world)
    world.tell("ALICE", {"BROWN_BOOK": ON_KITCHEN}, step=7, cause="inform-divergent-belief")
    assert world.divergences("ALICE") == []
    assert [(r.how, r.step) for r in world.provenance("ALICE", "BROWN_BOOK")] == [
        ("perceived", 1),
        ("told", 7),
    ]
    assert world.provenance("ALICE", "BROWN_BOOK")[-1].cause == "inform-divergent-belief"


def test_inform_tells_the_robots_own_facts(any_world: KnowledgeBase) -> None:
    world = any_world
    play(world)
    world.withdraw("ALICE", "BROWN_BOOK", step=5)
    assert world.inform("ALICE", "BROWN_BOOK", step=8, cause="tell event") == ["BROWN_BOOK"]
    assert world.facts_about("ALICE", "BROWN_BOOK") == world.facts_about(None, "BROWN_BOOK")
    assert world.withdrawn_relations("ALICE", "BROWN_BOOK") == []
    assert world.divergences() == []
    assert [r.how for r in world.provenance("ALICE", "BROWN_BOOK")] == [
        "perceived",
        "withdrawn",
        "told",
    ]


def test_returning_and_seeing_the_new_place_updates_the_belief(any_world: KnowledgeBase) -> None:
    world = any_world
    play(world)
    world.perceive("ALICE", {"BROWN_BOOK": ON_KITCHEN}, step=9, cause="sees the kitchen table")
    assert world.divergences() == []
    assert world.value("ALICE", "BROWN_BOOK", "isOn") == "KITCHEN_TABLE"
