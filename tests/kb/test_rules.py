"""Rules in the knowledge base: per-agent closure, truth maintenance, provenance, reopening.

The acceptance scenario: a domain file written by owlready2 with a SWRL rule and an
``owl:inverseOf``, and a CONSTRUCT rule file; each agent's graph holds what follows from its own
facts only, divergence reports the derived property, and telling her the truth removes the
stale derivations and adds the new ones in the same update. Truth maintenance is checked
against a from-scratch recomputation on random histories, with a symmetric and transitive
property (cycles of support, which DRed handles and support counting would not).
"""

from __future__ import annotations

import random
from pathlib import Path

import pytest
from rdflib import URIRef

from kb import KBConfig, KnowledgeBase
from kb.queries import user_prefixes
from ontology import load_domain
from ontology.rules import read_rule_file

FLAT = "http://example.org/flat#"
STORES = ("memory", "oxigraph")


def owlready2_file(path: Path) -> Path:
    """A domain file as owlready2 writes it: an inverse property and a SWRL rule."""
    import owlready2 as owl

    world = owl.World()
    onto = world.get_ontology("http://example.org/flat")
    oro = onto.get_namespace("http://kb.openrobots.org#")
    flat = onto.get_namespace(FLAT)
    with onto:
        with oro:
            class isOn(owl.ObjectProperty):  # noqa: N801 - the ontology's name
                pass

            class isIn(owl.ObjectProperty):  # noqa: N801
                pass
        with flat:
            class supports(owl.ObjectProperty):  # noqa: N801
                inverse_property = isOn

            class keptIn(owl.ObjectProperty):  # noqa: N801
                pass
        rule = owl.Imp(namespace=flat)
        rule.set_as_rule("supports(?t, ?x), isIn(?t, ?r) -> keptIn(?x, ?r)", namespaces=[flat, oro])
        rule.label = ["things are kept in the room of their support"]
    out = path / "flat-rules.owl"
    onto.save(str(out), format="rdfxml")
    return out


RULE_FILE = """# rule: a room holds what is kept in it
CONSTRUCT { ?r ex:holds ?x } WHERE { ?x ex:keptIn ?r }
"""

EXTRA_TTL = """@prefix flat: <http://example.org/flat#> .
@prefix oro: <http://kb.openrobots.org#> .
@prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
flat:holds a owl:ObjectProperty ; rdfs:label "holds" .
flat:closeTo a owl:ObjectProperty, owl:SymmetricProperty, owl:TransitiveProperty ;
    rdfs:label "close to" .
oro:isNextTo rdfs:subPropertyOf flat:closeTo .
"""


@pytest.fixture(scope="module")
def rules_domain(tmp_path_factory: pytest.TempPathFactory):
    path = tmp_path_factory.mktemp("rules")
    extra = path / "extra.ttl"
    extra.write_text(EXTRA_TTL)
    domain = load_domain("flat", owlready2_file(path), extra)
    rule_file = path / "holds.rq"
    rule_file.write_text(RULE_FILE)
    rules = read_rule_file(rule_file, "holds.rq", user_prefixes(domain.namespace))
    return domain, tuple(rules)


def make_kb(rules_domain, store: str) -> KnowledgeBase:
    domain, rules = rules_domain
    kb = KnowledgeBase(domain, KBConfig(store=store), rules=rules)
    kb.add_robot("ROBOT")
    kb.add_human("ALICE")
    kb.add_human("BOB")
    return kb


def graph(kb: KnowledgeBase, name: str) -> set[tuple[str, str, str]]:
    """Every triple of a graph, local names (digests left out)."""
    rows = kb.sparql(f"SELECT ?s ?p ?o WHERE {{ GRAPH {name} {{ ?s ?p ?o }} }}")
    assert isinstance(rows, list)
    short = {k: v.rsplit("#", 1)[-1] for row in rows for k, v in row.items() if v}
    del short
    return {tuple(str(row[k]).rsplit("#", 1)[-1] for k in "spo")  # type: ignore[misc]
            for row in rows if not str(row["p"]).endswith("spatialDigest")}


def test_the_domain_reads_the_owlready2_rule(rules_domain) -> None:
    domain, rules = rules_domain
    swrl = [r for r in domain.rules if r.name == "things are kept in the room of their support"]
    assert len(swrl) == 1 and swrl[0].origin == "swrl"
    assert [r.name for r in rules] == ["a room holds what is kept in it"]


@pytest.mark.parametrize("store", STORES)
def test_each_agent_derives_from_its_own_facts_and_telling_replaces_the_derivations(
    rules_domain, store: str
) -> None:
    kb = make_kb(rules_domain, store)
    kb.perceive("ALICE", {"BROWN_BOOK": [("isOn", "BEDSIDE_TABLE")],
                          "BEDSIDE_TABLE": [("isIn", "BEDROOM")],
                          "KITCHEN_TABLE": [("isIn", "KITCHEN")]}, step=1)
    kb.update_robot({"BROWN_BOOK": [("isOn", "KITCHEN_TABLE")],
                     "KITCHEN_TABLE": [("isIn", "KITCHEN")],
                     "BEDSIDE_TABLE": [("isIn", "BEDROOM")]}, step=3)
    alice, robot = graph(kb, "agent:ALICE"), graph(kb, "graph:robot")
    # inverseOf, then the SWRL rule on it, then the CONSTRUCT rule on that: in her graph ...
    assert {("BEDSIDE_TABLE", "supports", "BROWN_BOOK"), ("BROWN_BOOK", "keptIn", "BEDROOM"),
            ("BEDROOM", "holds", "BROWN_BOOK")} <= alice
    # ... from her facts only, never the robot's (and the other way round)
    assert not {("BROWN_BOOK", "keptIn", "KITCHEN"), ("KITCHEN", "holds", "BROWN_BOOK"),
                ("KITCHEN_TABLE", "supports", "BROWN_BOOK")} & alice
    assert {("KITCHEN_TABLE", "supports", "BROWN_BOOK"), ("BROWN_BOOK", "keptIn", "KITCHEN"),
            ("KITCHEN", "holds", "BROWN_BOOK")} <= robot
    assert not {t for t in robot if t[2] == "BROWN_BOOK" and t[0] == "BEDSIDE_TABLE"}
    assert graph(kb, "agent:BOB") == set()
    rows = {(d.subject, d.property): (d.robot_value, d.agent_value)
            for d in kb.divergences("ALICE")}
    assert rows[("BROWN_BOOK", "keptIn")] == ("KITCHEN", "BEDROOM")  # a derived divergence
    assert rows[("BROWN_BOOK", "isOn")] == ("KITCHEN_TABLE", "BEDSIDE_TABLE")
    events = []
    kb.subscribe("?x ex:keptIn ?r", events.append, agents="ALICE", on="both")
    kb.inform("ALICE", "BROWN_BOOK", step=7)  # one update
    assert [(e.step, e.added, e.removed) for e in events] == [
        (7, ({"r": "KITCHEN", "x": "BROWN_BOOK"},), ({"r": "BEDROOM", "x": "BROWN_BOOK"},))]
    alice = graph(kb, "agent:ALICE")
    assert ("BROWN_BOOK", "keptIn", "BEDROOM") not in alice
    assert ("BEDROOM", "holds", "BROWN_BOOK") not in alice
    assert ("BEDSIDE_TABLE", "supports", "BROWN_BOOK") not in alice
    assert {("BROWN_BOOK", "keptIn", "KITCHEN"), ("KITCHEN", "holds", "BROWN_BOOK"),
            ("KITCHEN_TABLE", "supports", "BROWN_BOOK")} <= alice
    assert not [d for d in kb.divergences("ALICE") if d.subject == "BROWN_BOOK"]


@pytest.mark.parametrize("store", STORES)
def test_derived_facts_carry_their_rule_and_the_premises_time(rules_domain, store: str) -> None:
    kb = make_kb(rules_domain, store)
    kb.perceive("ALICE", {"BEDSIDE_TABLE": [("isIn", "BEDROOM")]}, step=2)
    kb.perceive("ALICE", {"BROWN_BOOK": [("isOn", "BEDSIDE_TABLE")]}, step=5)
    records = kb.provenance("ALICE", "BROWN_BOOK", inferred=True)
    assert [r.how for r in records] == ["perceived", "inferred"]
    kept = records[-1]
    assert (kept.rule, kept.fact, kept.step) == (
        "things are kept in the room of their support", ("keptIn", "BEDROOM"), 5)
    assert "BEDSIDE_TABLE supports BROWN_BOOK" in kept.cause
    assert [r.how for r in kb.provenance("ALICE", "BROWN_BOOK")] == ["perceived"]
    inferences = kb.inferences("ALICE")["ALICE"]
    assert ("BROWN_BOOK", "isAt", "BEDSIDE_TABLE") in {i[:3] for i in inferences}  # restated


def _random_history(kb: KnowledgeBase, rng: random.Random, steps: int) -> dict:
    """Random perceptions, robot updates and withdrawals; returns what is asserted."""
    things = ["BROWN_BOOK", "RED_BOOK", "BLUE_MUG", "RED_BALL", "GREEN_BOOK"]
    supports = ["KITCHEN_TABLE", "BEDSIDE_TABLE", "SHELF", "BED"]
    rooms = ["KITCHEN", "BEDROOM", "LIVING_ROOM"]
    asserted: dict[str, dict[str, list[tuple[str, str]]]] = {"ROBOT": {}, "ALICE": {}, "BOB": {}}
    for step in range(1, steps + 1):
        agent = rng.choice(["ROBOT", "ALICE", "BOB"])
        subject = rng.choice(things + supports)
        facts: list[tuple[str, str]] = []
        if subject in supports:
            facts = [("isIn", rng.choice(rooms))] if rng.random() < 0.8 else []
        elif rng.random() < 0.85:
            facts = [("isOn", rng.choice(supports))]
            facts += [("isNextTo", n) for n in rng.sample(things, 2) if n != subject]
        if agent != "ROBOT" and rng.random() < 0.1 and asserted[agent].get(subject):
            kb.withdraw(agent, subject, step=step)
            asserted[agent].pop(subject)  # compared as a marker below
            continue
        if agent == "ROBOT":
            kb.update_robot({subject: facts}, step=step)
        else:
            kb.perceive(agent, {subject: facts}, step=step)
        asserted[agent][subject] = facts
    return asserted


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_truth_maintenance_equals_a_fresh_closure_on_random_histories(rules_domain, seed: int
                                                                     ) -> None:
    rng = random.Random(seed)
    kb = make_kb(rules_domain, "oxigraph")
    _random_history(kb, rng, 60)
    fresh = make_kb(rules_domain, "oxigraph")
    for agent in ("ROBOT", "ALICE", "BOB"):
        facts = kb.facts(agent)[agent]
        derived = {i[:3] for i in kb.inferences(agent)[agent]}
        by_subject: dict[str, list[tuple[str, str]]] = {}
        for fact in facts:
            if tuple(fact) not in derived:
                by_subject.setdefault(fact.subject, []).append((fact.relation, fact.object))
        if agent == "ROBOT":
            fresh.update_robot(by_subject, step=1)
        else:
            fresh.perceive(agent, by_subject, step=1)
            for subject in sorted(kb.known_subjects(agent)):
                relations = kb.withdrawn_relations(agent, subject)
                if relations:
                    fresh.perceive(agent, {subject: [(r, "KITCHEN") for r in relations]}, step=1)
                    fresh.withdraw(agent, subject, step=1)
    for name in ("graph:robot", "agent:ALICE", "agent:BOB"):
        assert graph(kb, name) == graph(fresh, name), name
    assert kb.divergences() == fresh.divergences(fresh=True)


def test_a_cycle_of_support_goes_when_its_premise_goes(rules_domain) -> None:
    kb = make_kb(rules_domain, "memory")
    kb.update_robot({"RED_BOOK": [("isNextTo", "BLUE_MUG")],
                     "BLUE_MUG": [("isNextTo", "RED_BALL")]}, step=1)
    robot = graph(kb, "graph:robot")
    assert {("RED_BOOK", "closeTo", "RED_BALL"), ("RED_BALL", "closeTo", "RED_BOOK"),
            ("BLUE_MUG", "isNextTo", "RED_BOOK")} <= robot  # transitive, symmetric
    kb.update_robot({"RED_BOOK": []}, step=2)
    robot = graph(kb, "graph:robot")
    assert not {t for t in robot if "RED_BOOK" in (t[0], t[2])}
    assert ("RED_BALL", "closeTo", "BLUE_MUG") in robot


def test_a_derived_fact_of_a_domain_relation_stays_derived_after_reopening(
    rules_domain, tmp_path: Path
) -> None:
    domain, rules = rules_domain
    config = KBConfig(store="oxigraph", path=tmp_path / "kb")
    with KnowledgeBase(domain, config, rules=rules) as kb:
        kb.add_robot("ROBOT")
        kb.update_robot({"RED_BOOK": [("isNextTo", "BLUE_MUG")]}, step=1)
        assert kb.facts_about(None, "BLUE_MUG") == [("isNextTo", "RED_BOOK")]  # symmetric
    with KnowledgeBase(domain, config, rules=rules) as kb:
        assert kb.facts_about(None, "BLUE_MUG") == [("isNextTo", "RED_BOOK")]
        kb.update_robot({"RED_BOOK": [("isNextTo", "RED_BALL")]}, step=2)
        assert kb.facts_about(None, "BLUE_MUG") == []  # it was derived, not perceived
        assert kb.facts_about(None, "RED_BALL") == [("isNextTo", "RED_BOOK")]


def test_the_static_graph_is_closed_and_a_later_declaration_fires_the_rules(
    tmp_path: Path,
) -> None:
    domain = load_domain("flat")
    rule_file = tmp_path / "rooms.rq"
    rule_file.write_text("CONSTRUCT { ?r ex:inZone ?z } WHERE { ?r ex:zone ?z }\n")
    rules = read_rule_file(rule_file, "rooms.rq", user_prefixes(domain.namespace))
    kb = KnowledgeBase(domain, rules=rules)
    assert kb.sparql("ASK { GRAPH graph:static { ex:BEDROOM ex:inZone ex:PRIVATE_ZONE } }")
    kb.add_robot("ROBOT")
    kb.add_individual("ATTIC", "Bedroom")
    kb.update_robot({"RED_BOOK": [("isIn", "ATTIC")]}, step=1)
    assert ("RED_BOOK", "inZone", "PRIVATE_ZONE") not in {
        i[:3] for i in kb.inferences("ROBOT")["ROBOT"]}  # the attic has no zone


def test_the_aligned_vocabularies_names_are_not_restated() -> None:
    """The KnowRob/SOMA bridge names bahis's terms for tools that read it; the KB does not
    write every fact again under those names (the flat's own isAt still holds)."""
    kb = KnowledgeBase(load_domain("flat"))
    kb.add_robot("ROBOT")
    kb.update_robot({"RED_BOOK": [("isOn", "KITCHEN_TABLE")]}, step=1)
    assert kb.sparql("ASK { GRAPH graph:robot { ex:RED_BOOK oro:isAt ex:KITCHEN_TABLE } }")
    assert not kb.sparql("ASK { GRAPH ?g { ?s <http://knowrob.org/kb/knowrob.owl#isOntopOf> "
                         "?o } }")
    assert not kb.sparql("ASK { GRAPH graph:static { ex:KITCHEN_TABLE a "
                         "<http://knowrob.org/kb/knowrob.owl#FurniturePiece> } }")


def test_a_rule_that_reads_an_aligned_name_gets_it(tmp_path: Path) -> None:
    domain = load_domain("flat")
    rule_file = tmp_path / "knowrob.rq"
    rule_file.write_text("CONSTRUCT { ?x ex:inZone ex:SHARED_ZONE } WHERE "
                         "{ ?x <http://knowrob.org/kb/knowrob.owl#isOntopOf> ?t }\n")
    rules = read_rule_file(rule_file, "knowrob.rq", user_prefixes(domain.namespace))
    kb = KnowledgeBase(domain, rules=rules)
    kb.add_robot("ROBOT")
    kb.update_robot({"RED_BOOK": [("isOn", "KITCHEN_TABLE")]}, step=1)
    assert ("RED_BOOK", "inZone", "SHARED_ZONE") in {
        i[:3] for i in kb.inferences("ROBOT")["ROBOT"]}


@pytest.mark.parametrize("store", STORES)
def test_subscriptions_fire_in_order_and_a_raising_callback_breaks_nothing(
    rules_domain, store: str
) -> None:
    kb = make_kb(rules_domain, store)
    seen, bob = [], []

    def broken(event) -> None:
        raise RuntimeError("a subscriber bug")

    bad = kb.subscribe("?x oro:isOn ?t", broken)
    good = kb.subscribe("?x oro:isOn ?t . ?t a ex:Table", seen.append, on="both")
    kb.subscribe([("?x", "oro:isOn", "?t")], bob.append, agents=["BOB"])
    kb.perceive("ALICE", {"BROWN_BOOK": [("isOn", "BEDSIDE_TABLE")]}, step=1)
    kb.perceive("ALICE", {"BROWN_BOOK": [("isOn", "SHELF")]}, step=2)
    kb.update_robot({"RED_BOOK": [("isOn", "KITCHEN_TABLE")]}, step=3)
    assert kb.value("ALICE", "BROWN_BOOK", "isOn") == "SHELF"  # the updates happened
    assert kb.subscription_errors(bad) == 3
    assert [(e.agent, e.step, e.added, e.removed) for e in seen] == [
        ("ALICE", 1, ({"t": "BEDSIDE_TABLE", "x": "BROWN_BOOK"},), ()),
        ("ALICE", 2, (), ({"t": "BEDSIDE_TABLE", "x": "BROWN_BOOK"},)),  # a shelf is no table
        ("ROBOT", 3, ({"t": "KITCHEN_TABLE", "x": "RED_BOOK"},), ()),
    ]
    assert bob == []
    kb.unsubscribe(good)
    kb.update_robot({"RED_BOOK": []}, step=4)
    assert len(seen) == 3
    with pytest.raises(KeyError, match="unknown subscription"):
        kb.unsubscribe(good)


def test_the_divergence_subscription_reports_appearing_and_resolved(rules_domain) -> None:
    kb = make_kb(rules_domain, "oxigraph")
    events = []
    kb.subscribe("divergence", events.append, agents="ALICE", on="both")
    kb.perceive("ALICE", {"BROWN_BOOK": [("isOn", "BEDSIDE_TABLE")]}, step=1)
    kb.update_robot({"BROWN_BOOK": [("isOn", "KITCHEN_TABLE")]}, step=2)
    kb.inform("ALICE", "BROWN_BOOK", step=3)
    changes = [(e.step, {d["property"] for d in e.added}, {d["property"] for d in e.removed})
               for e in events]
    assert changes[0][0] == 1 and changes[-1][0] == 3
    assert "isOn" in changes[-1][2] and not changes[-1][1]  # resolved
    assert kb.divergences("ALICE") == []


def test_initial_solutions_and_unknown_agents(rules_domain) -> None:
    kb = make_kb(rules_domain, "memory")
    kb.update_robot({"RED_BOOK": [("isOn", "KITCHEN_TABLE")]}, step=1)
    first = []
    kb.subscribe("?x oro:isAt ?t", first.append, agents="ROBOT", initial=True)
    assert [e.added for e in first] == [({"t": "KITCHEN_TABLE", "x": "RED_BOOK"},)]
    with pytest.raises(KeyError, match="unknown agent"):
        kb.subscribe("?x oro:isOn ?t", first.append, agents="CAROL")
    with pytest.raises(ValueError, match="pattern"):
        kb.subscribe("?x oro:isOn", first.append)


def test_inference_marks_use_the_provenance_graph_only(rules_domain) -> None:
    kb = make_kb(rules_domain, "oxigraph")
    kb.update_robot({"RED_BOOK": [("isNextTo", "BLUE_MUG")]}, step=1)
    rows = kb.sparql("SELECT ?s WHERE { GRAPH <urn:bahis:graph:provenance> { ?m a "
                     "bahis:Inference ; rdf:subject ?s } }")
    assert rows == [{"s": str(URIRef(FLAT + "BLUE_MUG"))}]
