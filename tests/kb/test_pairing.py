"""Pairing the values of non-functional relations by landmark kind, and the digests the
Oxigraph divergence plan relies on."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from kb import Divergence, KBConfig, KnowledgeBase
from kb.divergence import landmark_category, pair_values
from ontology.domain import Domain, Kind


def zoned(world: KnowledgeBase) -> bool:
    """Whether the domain has the flat's zone rule (SWRL: what is in a room is in the room's
    zone), so that divergence also reports the derived ``inZone`` where the rooms differ."""
    return any(rule.name == "things are in the zone of their room" for rule in world.domain.rules)


def declare(kb: KnowledgeBase, name: str, cls: str) -> None:
    """Declares a thing unless the domain already does (flat declares KITCHEN_CUPBOARD)."""
    if name not in kb.individuals():
        kb.add_individual(name, cls)


def test_a_box_in_the_bedroom_moved_into_the_cupboard_in_the_kitchen(
    any_world: KnowledgeBase,
) -> None:
    world = any_world
    declare(world, "KITCHEN_CUPBOARD", "Box")
    world.perceive("ALICE", {"BLUE_MUG": [("isIn", "TOY_BOX"), ("isIn", "BEDROOM")]}, step=1)
    world.update_robot({"BLUE_MUG": [("isIn", "KITCHEN_CUPBOARD"), ("isIn", "KITCHEN")]}, step=2)
    expected = [
        Divergence("ALICE", "BLUE_MUG", "inZone", "SHARED_ZONE", "PRIVATE_ZONE"),  # derived
        Divergence("ALICE", "BLUE_MUG", "isIn", "KITCHEN", "BEDROOM"),  # room with room
        Divergence("ALICE", "BLUE_MUG", "isIn", "KITCHEN_CUPBOARD", "TOY_BOX"),  # container
    ][0 if zoned(world) else 1:]
    assert world.divergences() == expected
    assert world.divergences(fresh=True) == expected


def test_next_to_values_stay_unpaired_when_kinds_do_not_decide(world: KnowledgeBase) -> None:
    for name in ("GREEN_MUG", "WHITE_MUG"):
        world.add_individual(name, "Mug")
    world.update_robot({"BROWN_BOOK": [("isNextTo", "RED_BOOK"), ("isNextTo", "BLUE_MUG")]})
    world.perceive(
        "ALICE", {"BROWN_BOOK": [("isNextTo", "GREEN_MUG"), ("isNextTo", "WHITE_MUG")]}, step=1
    )
    world.perceive("BOB", {"BROWN_BOOK": [("isNextTo", "GREEN_MUG")]}, step=1)
    next_to = "isNextTo"
    assert world.divergences() == [
        # two movable things on each side: which one goes with which is not known
        Divergence("ALICE", "BROWN_BOOK", next_to, None, "GREEN_MUG"),
        Divergence("ALICE", "BROWN_BOOK", next_to, None, "WHITE_MUG"),
        Divergence("ALICE", "BROWN_BOOK", next_to, "BLUE_MUG", None),
        Divergence("ALICE", "BROWN_BOOK", next_to, "RED_BOOK", None),
        # two against one: no pairing either
        Divergence("BOB", "BROWN_BOOK", next_to, None, "GREEN_MUG"),
        Divergence("BOB", "BROWN_BOOK", next_to, "BLUE_MUG", None),
        Divergence("BOB", "BROWN_BOOK", next_to, "RED_BOOK", None),
    ]
    # one of a kind on each side does pair, the others stay alone
    world.perceive(
        "BOB", {"BROWN_BOOK": [("isNextTo", "GREEN_MUG"), ("isNextTo", "KITCHEN_TABLE")]}, step=2
    )
    world.update_robot(
        {"BROWN_BOOK": [("isNextTo", "BEDSIDE_TABLE"), ("isNextTo", "RED_BOOK")]}, step=2
    )
    assert world.divergences("BOB") == [
        Divergence("BOB", "BROWN_BOOK", next_to, "BEDSIDE_TABLE", "KITCHEN_TABLE"),
        Divergence("BOB", "BROWN_BOOK", next_to, "RED_BOOK", "GREEN_MUG"),
    ]


def test_withdrawn_stays_agent_value_none(world: KnowledgeBase) -> None:
    world.perceive("ALICE", {"BLUE_MUG": [("isIn", "TOY_BOX"), ("isIn", "BEDROOM")]}, step=1)
    world.update_robot({"BLUE_MUG": [("isOn", "KITCHEN_TABLE"), ("isIn", "KITCHEN")]}, step=2)
    world.withdraw("ALICE", "BLUE_MUG", step=3)
    assert world.divergences("ALICE") == [
        Divergence("ALICE", "BLUE_MUG", "isIn", "KITCHEN", None),
        Divergence("ALICE", "BLUE_MUG", "isOn", "KITCHEN_TABLE", None),
    ]


def test_pair_values_rules() -> None:
    kinds = {"KITCHEN": Kind.ROOM, "BEDROOM": Kind.ROOM, "BOX": Kind.CONTAINER, "TABLE": None}

    def pair(rows: list[tuple[str, str | None, str | None]]) -> list[Divergence]:
        return pair_values("A", "S", rows, {"isOn"}, kinds.get)

    # functional: always one row, whatever the kinds
    assert pair([("isOn", "TABLE", None), ("isOn", None, "BOX")]) == [
        Divergence("A", "S", "isOn", "TABLE", "BOX")
    ]
    # non-functional: different kinds, or an unknown kind, stay apart
    assert pair([("isIn", "BOX", None), ("isIn", None, "KITCHEN")]) == [
        Divergence("A", "S", "isIn", None, "KITCHEN"),
        Divergence("A", "S", "isIn", "BOX", None),
    ]
    assert len(pair([("isIn", "TABLE", None), ("isIn", None, "TABLE2")])) == 2
    # one side only: nothing to pair
    assert pair([("isIn", "KITCHEN", None)]) == [Divergence("A", "S", "isIn", "KITCHEN", None)]


def test_landmark_category_prefers_the_most_specific_place() -> None:
    assert landmark_category({Kind.FURNITURE, Kind.CONTAINER}) is Kind.CONTAINER
    assert landmark_category({Kind.FURNITURE, Kind.SUPPORT}) is Kind.SUPPORT
    assert landmark_category({Kind.ROOM}) is Kind.ROOM
    assert landmark_category(()) is None


def random_places(kb: KnowledgeBase, seed: int) -> None:
    """A seeded history mixing rooms, containers, supports and neighbours on both sides."""
    rng = np.random.default_rng(seed)
    declare(kb, "KITCHEN_CUPBOARD", "Box")
    things = ["BROWN_BOOK", "RED_BOOK", "BLUE_MUG"]
    rooms, boxes = ["KITCHEN", "BEDROOM"], ["TOY_BOX", "KITCHEN_CUPBOARD"]
    tables = ["BEDSIDE_TABLE", "KITCHEN_TABLE"]

    def facts() -> list[tuple[str, str]]:
        chosen = [("isIn", r) for r in rooms if rng.random() < 0.6]
        chosen += [("isIn", b) for b in boxes if rng.random() < 0.4]
        if rng.random() < 0.5:
            chosen.append(("isOn", tables[rng.integers(2)]))
        chosen += [("isNextTo", t) for t in [*things, *tables] if rng.random() < 0.25]
        return chosen

    for step in range(50):
        thing = things[rng.integers(3)]
        match rng.integers(5):
            case 0 | 1:
                kb.update_robot({thing: facts()}, step=step)
            case 2:
                kb.perceive(("ALICE", "BOB")[rng.integers(2)], {thing: facts()}, step=step)
            case 3:
                kb.withdraw("BOB", thing, step=step)
            case _:
                kb.tell("ALICE", {thing: facts()}, step=step)
        if step % 5 == 0:
            assert kb.divergences() == kb.divergences(fresh=True)


@pytest.mark.parametrize("seed", [4, 5, 6])
def test_both_stores_pair_alike(domain: Domain, make_world, seed: int) -> None:
    memory, oxigraph = (make_world(domain, store) for store in ("memory", "oxigraph"))
    for kb in (memory, oxigraph):
        random_places(kb, seed)
    assert memory.divergences() == oxigraph.divergences()
    assert memory.divergences(fresh=True) == oxigraph.divergences(fresh=True)
    assert memory.quads() == oxigraph.quads()  # digests included


DIGEST = "https://w3id.org/bahis/core#spatialDigest"


def digests(kb: KnowledgeBase, graph: str) -> dict[str, str]:
    rows = kb.sparql(f"SELECT ?s ?d WHERE {{ GRAPH {graph} {{ ?s <{DIGEST}> ?d }} }}")
    return {r["s"].rsplit("#", 1)[1]: r["d"] for r in rows}  # type: ignore[index]


def test_digests_mark_what_she_holds_a_belief_about(world: KnowledgeBase) -> None:
    world.perceive("ALICE", {"BROWN_BOOK": [("isOn", "BEDSIDE_TABLE"), ("isIn", "BEDROOM")]}, 1)
    robot, alice = digests(world, "graph:robot"), digests(world, "agent:ALICE")
    assert set(alice) == {"BROWN_BOOK"} == world.known_subjects("ALICE")
    assert alice["BROWN_BOOK"] == robot["BROWN_BOOK"]  # the same facts: the same digest
    assert set(robot) == {"BROWN_BOOK", "RED_BOOK", "BLUE_MUG"}
    world.withdraw("ALICE", "BROWN_BOOK", step=2)
    assert digests(world, "agent:ALICE")["BROWN_BOOK"] != robot["BROWN_BOOK"]
    world.perceive("ALICE", {"BROWN_BOOK": []}, step=3)  # nothing left: no digest
    assert digests(world, "agent:ALICE") == {}
    assert world.facts("ALICE") == {"ALICE": []}  # bookkeeping, not a fact


def test_missing_or_stale_digests_are_repaired_on_import(
    world: KnowledgeBase, tmp_path: Path
) -> None:
    world.perceive("ALICE", {"BROWN_BOOK": [("isOn", "KITCHEN_TABLE")]}, step=1)
    world.perceive("BOB", {"RED_BOOK": [("isOn", "KITCHEN_TABLE"), ("isIn", "KITCHEN")]}, step=1)
    path = tmp_path / "dataset.nq"
    world.export(path)
    lines = path.read_text().splitlines()
    kept = [line for line in lines if DIGEST not in line]
    # a hand-edited dataset: digests dropped, and BOB's RED_BOOK given a stale one
    stale = f"<{world.domain.namespace}RED_BOOK> <{DIGEST}> <urn:bahis:digest:0> "
    kept.append(stale + "<urn:bahis:graph:agent:BOB> .")
    path.write_text("\n".join(kept) + "\n")
    for store in ("memory", "oxigraph"):
        back = KnowledgeBase.import_(path, world.domain, KBConfig(store=store))
        assert back.quads() == world.quads()
        assert back.divergences(fresh=True) == world.divergences(fresh=True)
        back.close()
