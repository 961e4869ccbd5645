"""Compaction of the Oxigraph store: when it happens, and that it changes no answer."""

from __future__ import annotations

from pathlib import Path

import pytest
from rdflib import URIRef
from test_stores import random_history

from kb import KBConfig, KnowledgeBase
from kb.backend import Quad
from kb.compaction import Compaction
from kb.config import CompactionConfig
from ontology.domain import Domain

G = URIRef("urn:bahis:graph:robot")


def quads(subject: str, n: int) -> list[Quad]:
    return [(URIRef(subject), URIRef("urn:p"), URIRef(f"urn:o{i}"), G) for i in range(n)]


def policy(config: CompactionConfig | None, live: int = 100) -> tuple[Compaction, list[int]]:
    runs: list[int] = []
    return Compaction(config, lambda: live, lambda: runs.append(1)), runs


def test_one_subject_rewritten_often_triggers_it() -> None:
    compaction, runs = policy(CompactionConfig(deletion_ratio=100.0, deletions_per_subject=10))
    for _ in range(3):
        compaction.deleted(quads("urn:a", 3))
    assert runs == []
    compaction.deleted(quads("urn:a", 1))  # the tenth deletion of urn:a
    assert runs == [1] and compaction.stats.deletions == 0
    for i in range(30):  # thirty subjects, once each: no subject reaches ten
        compaction.deleted(quads(f"urn:s{i}", 1))
    assert runs == [1] and compaction.stats.deletions == 30


def test_many_deletions_against_the_live_quads_trigger_it() -> None:
    compaction, runs = policy(CompactionConfig(deletion_ratio=0.5, deletions_per_subject=1000))
    for i in range(49):
        compaction.deleted(quads(f"urn:s{i}", 1))
    assert runs == []
    compaction.deleted(quads("urn:last", 1))  # 50 = 0.5 x 100 live quads
    assert runs == [1] and compaction.stats.compactions == 1


def test_none_never_compacts() -> None:
    compaction, runs = policy(None)
    compaction.deleted(quads("urn:a", 10_000))
    assert runs == [] and compaction.stats.compactions == 0


@pytest.mark.parametrize("on_disk", [False, True])
def test_compacted_store_gives_the_same_answers(
    hand: Domain, make_world, tmp_path: Path, on_disk: bool
) -> None:
    eager = CompactionConfig(deletion_ratio=0.01, deletions_per_subject=5)
    compacted = make_world(hand, KBConfig(path=tmp_path / "kb" if on_disk else None,
                                          compaction=eager))
    plain = make_world(hand, KBConfig(compaction=None))
    for kb in (compacted, plain):
        random_history(kb, 4)
        for step in range(30):  # one subject back and forth
            kb.update_robot({"RED_BOOK": [("isOn", ["KITCHEN_TABLE", "BEDSIDE_TABLE"][step % 2])]},
                            step=100 + step)
    assert compacted._backend.compaction.compactions > 5  # the store's own bookkeeping
    assert compacted.quads() == plain.quads()
    assert compacted.facts() == plain.facts()
    assert compacted.divergences() == plain.divergences()
    assert compacted.divergences(fresh=True) == plain.divergences(fresh=True)
    assert compacted.provenance("ALICE") == plain.provenance("ALICE")
    # the rdflib view handed out before a compaction reads the live store
    robot = compacted.dataset.graph(G)
    assert len(robot) == len(plain.dataset.graph(G)) > 0
    compacted.close()
    if on_disk:
        with KnowledgeBase(hand, KBConfig(path=tmp_path / "kb")) as reopened:
            assert reopened.facts() == plain.facts()
