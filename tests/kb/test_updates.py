"""Dynamic facts: replacement, implied super-properties, provenance, notifications."""

from __future__ import annotations

import numpy as np
import pytest

from kb import BeliefChange, BeliefRecord, Fact, KBConfig, KnowledgeBase, KnowledgeBaseError


def test_functional_relation_is_replaced_not_accumulated(world: KnowledgeBase) -> None:
    world.update_robot({"BROWN_BOOK": [("isOn", "KITCHEN_TABLE")]}, step=1)
    assert world.values(None, "BROWN_BOOK", "isOn") == ["KITCHEN_TABLE"]
    assert world.value("ROBOT", "BROWN_BOOK", "isOn") == "KITCHEN_TABLE"


def test_an_update_replaces_every_fact_of_a_listed_subject_only(world: KnowledgeBase) -> None:
    world.update_robot({"BROWN_BOOK": [("isOn", "KITCHEN_TABLE")]}, step=1)
    assert world.facts_about(None, "BROWN_BOOK") == [("isOn", "KITCHEN_TABLE")]
    assert world.facts_about(None, "RED_BOOK") == [("isIn", "KITCHEN"), ("isOn", "KITCHEN_TABLE")]
    world.update_robot({"BROWN_BOOK": []}, step=2)
    assert world.facts_about(None, "BROWN_BOOK") == []


def test_facts_of_every_agent_sorted(world: KnowledgeBase) -> None:
    world.perceive("ALICE", {"BLUE_MUG": {"isIn": "TOY_BOX"}}, step=1)
    facts = world.facts()
    assert list(facts) == ["ROBOT", "ALICE", "BOB"]
    assert facts["ALICE"] == [Fact("BLUE_MUG", "isIn", "TOY_BOX")]
    assert facts["BOB"] == []
    assert facts["ROBOT"] == sorted(facts["ROBOT"])
    assert Fact("BLUE_MUG", "isIn", "BEDROOM") in facts["ROBOT"]
    assert world.facts("ALICE") == {"ALICE": facts["ALICE"]}


def test_non_functional_relation_holds_several_values(world: KnowledgeBase) -> None:
    assert world.values(None, "BLUE_MUG", "isIn") == ["BEDROOM", "TOY_BOX"]
    with pytest.raises(KnowledgeBaseError, match="use values"):
        world.value(None, "BLUE_MUG", "isIn")
    assert world.value(None, "BLUE_MUG", "isOn") is None


def test_two_values_of_a_functional_relation_are_rejected(world: KnowledgeBase) -> None:
    before = world.facts()
    with pytest.raises(KnowledgeBaseError, match="isOn is functional"):
        world.update_robot(
            {"RED_BOOK": [], "BROWN_BOOK": [("isOn", "KITCHEN_TABLE"), ("isOn", "BEDSIDE_TABLE")]}
        )
    assert world.facts() == before  # validated before anything was written


def test_implied_super_properties_are_materialised(world: KnowledgeBase) -> None:
    rows = world.sparql(
        "SELECT ?o WHERE { GRAPH graph:robot { ex:BROWN_BOOK oro:isAt ?o } } ORDER BY ?o"
    )
    assert [r["o"].rsplit("#", 1)[1] for r in rows] == ["BEDROOM", "BEDSIDE_TABLE"]
    assert all(f.relation != "isAt" for f in world.facts()["ROBOT"])  # not a domain relation
    world.update_robot({"BROWN_BOOK": [("isOn", "KITCHEN_TABLE")]}, step=1)
    rows = world.sparql("SELECT ?o WHERE { GRAPH graph:robot { ex:BROWN_BOOK oro:isAt ?o } }")
    assert [r["o"].rsplit("#", 1)[1] for r in rows] == ["KITCHEN_TABLE"]


def test_perception_facts_have_the_agent_as_subject(world: KnowledgeBase) -> None:
    world.update_robot({"ALICE": [("sees", "BROWN_BOOK"), ("reaches", "BROWN_BOOK")]}, step=1)
    assert world.facts_about(None, "ALICE") == [("reaches", "BROWN_BOOK"), ("sees", "BROWN_BOOK")]
    assert world.divergences() == []  # not spatial


def test_provenance_records_every_change_oldest_first(world: KnowledgeBase) -> None:
    world.inject("ALICE", {"BROWN_BOOK": {"isOn": "BEDSIDE_TABLE"}}, step=0, cause="beliefs:")
    world.perceive("ALICE", {"BROWN_BOOK": [("isOn", "KITCHEN_TABLE")]}, step=2, cause="saw it")
    world.withdraw("ALICE", "BROWN_BOOK", step=3, cause='looked "there"\nagain')
    assert world.provenance("ALICE", "BROWN_BOOK") == [
        BeliefRecord("ALICE", "BROWN_BOOK", "injected", 0, "beliefs:"),
        BeliefRecord("ALICE", "BROWN_BOOK", "perceived", 2, "saw it"),
        BeliefRecord("ALICE", "BROWN_BOOK", "withdrawn", 3, 'looked "there"\nagain'),
    ]
    assert world.provenance("BOB") == []


def test_rewinding_the_provenance_forgets_later_records_only(world: KnowledgeBase) -> None:
    world.perceive("ALICE", {"BROWN_BOOK": [("isOn", "BEDSIDE_TABLE")]}, step=1, cause="saw")
    mark = world.provenance_mark()
    before, quads = world.provenance("ALICE"), world.quads()
    for step in range(2, 40):  # a long run: every reset adds records
        world.tell("ALICE", {"BROWN_BOOK": [("isOn", "KITCHEN_TABLE")]}, step=step)
        world.inject("ALICE", {"BROWN_BOOK": [("isOn", "BEDSIDE_TABLE")]}, step=step)
        assert world.rewind_provenance(mark) == 2
    assert world.provenance("ALICE") == before
    assert world.quads() == quads  # the beliefs are as they were too
    world.perceive("BOB", {"RED_BOOK": [("isOn", "KITCHEN_TABLE")]}, step=50, cause="after")
    assert [r.step for r in world.provenance("BOB")] == [50]  # numbering goes on from the mark
    assert world.rewind_provenance(mark) == 1 and world.provenance("BOB") == []
    with pytest.raises(KnowledgeBaseError, match="not a mark of this knowledge base"):
        world.rewind_provenance(mark - 1)  # before the first mark: never remembered


def test_an_unchanged_belief_records_nothing(world: KnowledgeBase) -> None:
    facts = {"BROWN_BOOK": [("isOn", "BEDSIDE_TABLE")]}
    assert world.perceive("ALICE", facts, step=1) == ["BROWN_BOOK"]
    assert world.perceive("ALICE", facts, step=2) == []
    assert len(world.provenance("ALICE", "BROWN_BOOK")) == 1


def test_provenance_is_rdf_in_its_own_graph(world: KnowledgeBase) -> None:
    world.perceive("ALICE", {"BROWN_BOOK": [("isOn", "BEDSIDE_TABLE")]}, step=1, cause="c")
    rows = world.sparql(
        "SELECT ?how ?step WHERE { GRAPH graph:provenance { ?r a bahis:BeliefRecord ; "
        "bahis:agent ex:ALICE ; bahis:about ex:BROWN_BOOK ; bahis:how ?how ; bahis:step ?step } }"
    )
    assert rows == [{"how": "https://w3id.org/bahis/core#perceived", "step": "1"}]


def test_subscribers_hear_each_human_change(world: KnowledgeBase) -> None:
    heard: list[BeliefChange] = []
    unsubscribe = world.on_belief_change(heard.append)
    world.update_robot({"BROWN_BOOK": [("isOn", "KITCHEN_TABLE")]}, step=1)  # robot: silent
    world.perceive("ALICE", {"BROWN_BOOK": [("isOn", "BEDSIDE_TABLE")]}, step=2, cause="saw")
    world.perceive("ALICE", {"BROWN_BOOK": [("isOn", "BEDSIDE_TABLE")]}, step=3)  # unchanged
    world.tell("BOB", {"RED_BOOK": [("isOn", "KITCHEN_TABLE")]}, step=4, cause="told")
    world.withdraw("ALICE", "BROWN_BOOK", step=5)
    unsubscribe()
    world.inject("ALICE", {"RED_BOOK": [("isOn", "KITCHEN_TABLE")]}, step=6)
    assert [(c.agent, c.subject, c.how, c.step) for c in heard] == [
        ("ALICE", "BROWN_BOOK", "perceived", 2),
        ("BOB", "RED_BOOK", "told", 4),
        ("ALICE", "BROWN_BOOK", "withdrawn", 5),
    ]


def test_callbacks_may_query_the_knowledge_base(world: KnowledgeBase) -> None:
    seen: list[list[tuple[str, str]]] = []
    world.on_belief_change(
        lambda change: seen.append(world.facts_about(change.agent, change.subject))
    )
    world.tell("ALICE", {"BROWN_BOOK": [("isOn", "KITCHEN_TABLE")]}, step=1)
    assert seen == [[("isOn", "KITCHEN_TABLE")]]


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda kb: kb.perceive("ALICE", {"BROWN_BOOK": [("isOn", "X")]}, step=-1), "step"),
        (lambda kb: kb.perceive("ALICE", {}, step="1"), "step"),
        (lambda kb: kb.perceive("ALICE", {}, step=True), "step"),
        (lambda kb: kb.perceive("ALICE", {}, step=1, cause=3), "cause"),
        (lambda kb: kb.perceive("ALICE", [("isOn", "KITCHEN")], step=1), "mapping"),
        (lambda kb: kb.perceive("ALICE", {"BROWN_BOOK": ["isOn"]}, step=1), "pairs"),
        (lambda kb: kb.perceive("ALICE", {"BROWN_BOOK": [("isOn",)]}, step=1), "pairs"),
    ],
)
def test_malformed_updates_raise_one_line(world: KnowledgeBase, call, message: str) -> None:
    with pytest.raises(KnowledgeBaseError, match=message):
        call(world)


def test_the_robot_is_not_a_human(world: KnowledgeBase) -> None:
    with pytest.raises(KeyError, match="unknown human 'ROBOT'"):
        world.perceive("ROBOT", {}, step=1)


def test_a_revision_follows_the_spatial_facts_not_their_history(world: KnowledgeBase) -> None:
    start = world.revision()
    assert world.revision("ROBOT") == start
    world.update_robot({"BROWN_BOOK": [("isOn", "KITCHEN_TABLE")]}, step=1)
    moved = world.revision()
    assert moved.digest != start.digest and moved.writes == start.writes + 1
    world.update_robot({"BROWN_BOOK": [("isOn", "KITCHEN_TABLE")]}, step=2)  # no change
    assert world.revision() == moved
    world.update_robot({"BROWN_BOOK": [("isOn", "BEDSIDE_TABLE"), ("isIn", "BEDROOM")]}, step=3)
    back = world.revision()
    assert back.digest == start.digest and back.writes == moved.writes + 1
    world.update_robot({"ALICE": [("sees", "BROWN_BOOK")]}, step=4)  # not a spatial fact
    assert world.revision().digest == start.digest
    assert world.revision().writes == back.writes + 1


def test_a_revision_is_per_graph_and_sees_withdrawals(world: KnowledgeBase) -> None:
    alice, bob = world.revision("ALICE"), world.revision("BOB")
    assert alice.digest == bob.digest  # neither believes anything yet
    world.perceive("ALICE", {"BROWN_BOOK": [("isOn", "BEDSIDE_TABLE")]}, step=1)
    believed = world.revision("ALICE")
    assert believed.digest != alice.digest and world.revision("BOB") == bob
    world.withdraw("ALICE", "BROWN_BOOK", step=2)
    assert world.revision("ALICE").digest not in (alice.digest, believed.digest)


def test_two_subjects_swapping_their_facts_change_the_digest(world: KnowledgeBase) -> None:
    before = world.revision().digest
    world.update_robot(
        {"BROWN_BOOK": [("isOn", "KITCHEN_TABLE"), ("isIn", "KITCHEN")],
         "RED_BOOK": [("isOn", "BEDSIDE_TABLE"), ("isIn", "BEDROOM")]},
        step=1,
    )
    assert world.revision().digest != before


def test_declarations_count_what_was_declared(world: KnowledgeBase) -> None:
    before = world.declarations
    world.add_individual("GREEN_MUG", "Mug", {"hasColor": "white"})
    world.add_human("CAROL")
    assert world.declarations == before + 2


def test_the_kept_digest_equals_one_computed_from_the_stored_facts(
    world: KnowledgeBase, tmp_path
) -> None:
    # a random history of writes, then the same dataset read back from a file: the digest
    # kept incrementally per changed subject is the one recomputed from every stored fact
    rng = np.random.default_rng(5)
    things = ["BROWN_BOOK", "RED_BOOK", "BLUE_MUG"]
    places = [("isOn", "KITCHEN_TABLE"), ("isOn", "BEDSIDE_TABLE"), ("isIn", "TOY_BOX"),
              ("isIn", "KITCHEN"), ("isIn", "BEDROOM")]
    for step in range(1, 60):
        thing = things[int(rng.integers(len(things)))]
        facts = [places[int(i)] for i in rng.choice(len(places), size=2, replace=False)]
        if facts[0][0] == facts[1][0] == "isOn":
            facts = facts[:1]
        who = int(rng.integers(4))
        if who == 0:
            world.update_robot({thing: facts}, step=step)
        elif who == 3:
            world.withdraw("ALICE", thing, step=step)
        else:
            world.perceive(("ALICE", "BOB")[who - 1], {thing: facts}, step=step)
    path = tmp_path / "history.trig"
    world.export(path)
    back = KnowledgeBase.import_(path, world.domain, KBConfig(store=world.store))
    for agent in ("ROBOT", "ALICE", "BOB"):
        assert back.revision(agent).digest == world.revision(agent).digest, agent
    back.close()
