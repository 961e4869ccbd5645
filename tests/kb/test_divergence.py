"""Divergence semantics, and the incremental refresh agreeing with a full recomputation."""

from __future__ import annotations

import numpy as np

from kb import Divergence, KnowledgeBase


def test_functional_value_missing_on_either_side(world: KnowledgeBase) -> None:
    # She believes the mug is on the kitchen table; the robot has it in the box (no isOn).
    world.perceive(
        "ALICE",
        {"BLUE_MUG": [("isOn", "KITCHEN_TABLE"), ("isIn", "TOY_BOX"), ("isIn", "BEDROOM")]},
        step=1,
    )
    assert world.divergences("ALICE") == [
        Divergence("ALICE", "BLUE_MUG", "isOn", None, "KITCHEN_TABLE")
    ]
    # She knows the book is in the bedroom, but not what it is on: the robot knows more.
    world.perceive("ALICE", {"BROWN_BOOK": [("isIn", "BEDROOM")]}, step=2)
    assert Divergence("ALICE", "BROWN_BOOK", "isOn", "BEDSIDE_TABLE", None) in world.divergences()


def test_non_functional_values_pair_by_landmark_kind(world: KnowledgeBase) -> None:
    # the robot has the mug in the toy box, in the bedroom
    world.perceive("BOB", {"BLUE_MUG": [("isIn", "TOY_BOX"), ("isIn", "KITCHEN")]}, step=1)
    assert world.divergences("BOB") == [
        Divergence("BOB", "BLUE_MUG", "isIn", "BEDROOM", "KITCHEN"),  # a room for a room
    ]
    # she only knows a room: the box the robot knows stays one row, None on her side
    world.perceive("ALICE", {"BLUE_MUG": [("isIn", "KITCHEN")]}, step=2)
    assert world.divergences("ALICE") == [
        Divergence("ALICE", "BLUE_MUG", "isIn", "BEDROOM", "KITCHEN"),
        Divergence("ALICE", "BLUE_MUG", "isIn", "TOY_BOX", None),
    ]


def test_all_humans_at_once_equals_each_human(world: KnowledgeBase) -> None:
    world.perceive("ALICE", {"BROWN_BOOK": [("isOn", "KITCHEN_TABLE")]}, step=1)
    world.perceive("BOB", {"RED_BOOK": [("isOn", "BEDSIDE_TABLE")]}, step=1)
    everyone = world.divergences()
    assert everyone == world.divergences("ALICE") + world.divergences("BOB")
    assert {d.agent for d in everyone} == {"ALICE", "BOB"}


def test_divergence_follows_changes_on_both_sides(world: KnowledgeBase) -> None:
    world.perceive(
        "ALICE", {"BROWN_BOOK": [("isOn", "BEDSIDE_TABLE"), ("isIn", "BEDROOM")]}, step=1
    )
    assert world.divergences() == []
    world.update_robot({"BROWN_BOOK": [("isOn", "KITCHEN_TABLE"), ("isIn", "BEDROOM")]}, step=2)
    assert len(world.divergences()) == 1
    world.update_robot({"BROWN_BOOK": [("isOn", "BEDSIDE_TABLE"), ("isIn", "BEDROOM")]}, step=3)
    assert world.divergences() == []
    world.withdraw("ALICE", "BROWN_BOOK", step=4)
    assert {(d.property, d.agent_value) for d in world.divergences()} == {
        ("isOn", None),
        ("isIn", None),
    }


def test_results_are_copies(world: KnowledgeBase) -> None:
    world.perceive("ALICE", {"BROWN_BOOK": [("isOn", "KITCHEN_TABLE")]}, step=1)
    first = world.divergences()
    first.clear()
    assert len(world.divergences()) == 2  # isOn differs, isIn unknown to her


def test_incremental_refresh_equals_full_recomputation(world: KnowledgeBase) -> None:
    """A seeded random history of updates on both sides: after each step, the divergences
    kept up to date from the changed subjects equal those recomputed from scratch."""
    rng = np.random.default_rng(3)
    things = ["BROWN_BOOK", "RED_BOOK", "BLUE_MUG"]
    supports = ["BEDSIDE_TABLE", "KITCHEN_TABLE", "TOY_BOX"]
    rooms = ["KITCHEN", "BEDROOM"]

    def random_facts() -> list[tuple[str, str]]:
        facts = []
        if rng.random() < 0.7:
            facts.append(("isOn", supports[rng.integers(3)]))
        facts += [("isIn", r) for r in rooms if rng.random() < 0.5]
        if rng.random() < 0.3:
            facts.append(("isNextTo", things[rng.integers(3)]))
        return facts

    for step in range(60):
        thing = things[rng.integers(3)]
        action = rng.integers(4)
        if action == 0:
            world.update_robot({thing: random_facts()}, step=step)
        elif action == 1:
            world.perceive(("ALICE", "BOB")[rng.integers(2)], {thing: random_facts()}, step=step)
        elif action == 2:
            world.withdraw(("ALICE", "BOB")[rng.integers(2)], thing, step=step)
        else:
            world.tell("BOB", {thing: random_facts()}, step=step)
        if step % 3 == 0:
            assert world.divergences() == world.divergences(fresh=True)
            assert world.divergences("BOB") == world.divergences("BOB", fresh=True)
