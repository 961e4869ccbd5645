"""The store registry, and both stores giving the same answers."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from kb import STORES, Description, KBConfig, KnowledgeBase, KnowledgeBaseError, UnknownNameError
from ontology.domain import Domain


def test_registry_names_and_default() -> None:
    assert set(STORES) >= {"memory", "oxigraph", "sparql"}
    assert KBConfig().store == "oxigraph"


def test_unknown_store_suggests(hand: Domain) -> None:
    with pytest.raises(UnknownNameError, match="unknown store 'oxygraph' .did you mean oxigraph"):
        KnowledgeBase(hand, KBConfig(store="oxygraph"))


def test_memory_store_has_no_path(hand: Domain, tmp_path: Path) -> None:
    with pytest.raises(KnowledgeBaseError, match="cannot live on disk"):
        KnowledgeBase(hand, KBConfig(store="memory", path=tmp_path))


def test_store_name_and_dataset(world: KnowledgeBase, store: str) -> None:
    assert world.store == store
    names = {str(g.identifier) for g in world.dataset.graphs()}
    assert {"urn:bahis:graph:static", "urn:bahis:graph:robot"} <= names


def random_history(kb: KnowledgeBase, seed: int) -> None:
    rng = np.random.default_rng(seed)
    things = ["BROWN_BOOK", "RED_BOOK", "BLUE_MUG"]
    places = [
        [("isOn", "BEDSIDE_TABLE"), ("isIn", "BEDROOM")],
        [("isOn", "KITCHEN_TABLE"), ("isIn", "KITCHEN")],
        [("isIn", "TOY_BOX"), ("isIn", "BEDROOM")],
    ]
    for step in range(40):
        thing, place = things[rng.integers(3)], places[rng.integers(3)]
        match rng.integers(4):
            case 0:
                kb.update_robot({thing: place}, step=step)
            case 1:
                kb.perceive("ALICE", {thing: place}, step=step, cause=f"step {step}")
            case 2:
                kb.withdraw("BOB", thing, step=step)
            case _:
                kb.tell("BOB", {thing: place}, step=step)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_both_stores_give_the_same_answers(domain: Domain, make_world, seed: int) -> None:
    kbs = [make_world(domain, store) for store in ("memory", "oxigraph")]
    for kb in kbs:
        random_history(kb, seed)
    descriptions = [
        Description(type="Book", relations=(("isOn", "Table"),)),
        Description(type="Book", exclude_relations=(("isIn", "KITCHEN"),)),
        Description(relations=(("isIn", "BEDROOM"),)),
    ]
    memory, oxigraph = kbs
    assert memory.quads() == oxigraph.quads()  # the same triples, literals included
    assert memory.facts() == oxigraph.facts()
    assert memory.divergences() == oxigraph.divergences()
    for agent in ("ALICE", "BOB"):
        assert memory.provenance(agent) == oxigraph.provenance(agent)
        assert memory.known_subjects(agent) == oxigraph.known_subjects(agent)
        for description in descriptions:
            assert memory.match(description, agent) == oxigraph.match(description, agent)
