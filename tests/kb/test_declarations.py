"""Declaring many things at once (`KnowledgeBase.add_individuals`): the same knowledge base as
declaring them one by one, in one transaction, and nothing declared when one is invalid."""

from __future__ import annotations

from pathlib import Path

import pytest

from kb import Declaration, KBConfig, KnowledgeBase, KnowledgeBaseError, UnknownNameError
from kb.queries import user_prefixes
from ontology import load_domain
from ontology.rules import read_rule_file

# joins a dynamic fact with a static type: a declaration can derive in the agents' graphs
RULE = "CONSTRUCT { ?x ex:inZone ex:SHARED_ZONE } WHERE { ?x oro:isOn ?t . ?t a ex:Counter }\n"

BATCH = [
    Declaration("HALL", "Room", labels=["hall", "corridor"]),
    Declaration("HALL", "Kitchen"),  # refines the one just before, in the same batch
    Declaration("NEW_PLACE", "Counter"),  # refines an earlier declaration: the rule fires
    Declaration("PINK_BALL", "Ball", {"hasColor": "red"}),
    Declaration("RED_BOOK", "Book", labels="my book"),  # one the ontology declares
]


def _kb(tmp_path: Path, store: str) -> KnowledgeBase:
    domain = load_domain("flat")
    rule_file = tmp_path / "counters.rq"
    rule_file.write_text(RULE)
    kb = KnowledgeBase(domain, KBConfig(store=store),
                       rules=read_rule_file(rule_file, "counters.rq",
                                            user_prefixes(domain.namespace)))
    kb.add_robot("ROBOT")
    kb.add_human("ALICE")
    kb.add_individual("NEW_PLACE", "Support")
    kb.update_robot({"GREEN_BOTTLE": [("isOn", "NEW_PLACE")]}, step=1)
    kb.perceive("ALICE", {"GREEN_BOTTLE": [("isOn", "NEW_PLACE")]}, step=2)
    return kb


def _dataset(kb: KnowledgeBase, path: Path) -> set[str]:
    kb.export(path, format="nquads")
    return set(path.read_text().splitlines())


@pytest.mark.parametrize("store", ["oxigraph", "memory"])
def test_a_batch_makes_the_knowledge_base_one_by_one_declarations_make(
    tmp_path: Path, store: str
) -> None:
    one_by_one, batch = _kb(tmp_path, store), _kb(tmp_path, store)
    for declaration in BATCH:
        one_by_one.add_individual(*declaration)
    batch.add_individuals(BATCH)

    assert _dataset(batch, tmp_path / "b.nq") == _dataset(one_by_one, tmp_path / "a.nq")
    assert batch.inferences() == one_by_one.inferences()
    assert ["GREEN_BOTTLE", "inZone", "SHARED_ZONE", "counters.rq:1"] in [
        i.as_json() for i in batch.inferences("ALICE")["ALICE"]]
    assert batch.class_of("HALL") == "Kitchen" and batch.words_of("HALL") == \
        one_by_one.words_of("HALL")
    assert batch.attributes_of("PINK_BALL") == {"hasColor": "red"}
    assert batch.declarations == one_by_one.declarations


@pytest.mark.parametrize("bad", [
    Declaration("TEAPOT", "Teapot"),  # unknown class
    Declaration("HALL", "Book"),  # contradicts the earlier declaration in the batch
    Declaration("pink_ball", "Ball"),  # differs from an earlier one only by case
])
def test_an_invalid_declaration_declares_nothing_of_the_batch(
    tmp_path: Path, bad: Declaration
) -> None:
    kb = _kb(tmp_path, "oxigraph")
    before, words = _dataset(kb, tmp_path / "before.nq"), kb.words_of("RED_BOOK")
    with pytest.raises((UnknownNameError, KnowledgeBaseError)):
        kb.add_individuals([*BATCH, bad])
    assert _dataset(kb, tmp_path / "after.nq") == before
    assert "HALL" not in kb.individuals() and kb.class_of("NEW_PLACE") == "Support"
    assert kb.words_of("RED_BOOK") == words and "PINK_BALL" not in kb.individuals()
    kb.add_individuals(BATCH)  # and the knowledge base goes on as if it had not been asked
    assert kb.class_of("HALL") == "Kitchen"
