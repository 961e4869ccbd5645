"""Sally–Anne end to end, from an ontology and a scenario file the code has never seen.

The toys domain below is not bundled: marbles, baskets and boxes exist only in this test, so
these tests also show that nothing about the flat is written in code.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from scenarios import load_scenario
from scenarios.world.situation import Situation

TOYS_TTL = """\
@prefix ex: <http://example.org/toys#> .
@prefix bahis: <https://w3id.org/bahis/core#> .
@prefix oro: <http://kb.openrobots.org#> .
@prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
ex:Marble a owl:Class ; rdfs:subClassOf bahis:MovableObject ; rdfs:label "marble" .
ex:Basket a owl:Class ; rdfs:subClassOf bahis:Container, bahis:Furniture ; rdfs:label "basket" .
ex:Box a owl:Class ; rdfs:subClassOf bahis:Container, bahis:Furniture ; rdfs:label "box" .
ex:Wardrobe a owl:Class ; rdfs:subClassOf bahis:Support ; rdfs:label "wardrobe" .
ex:Playroom a owl:Class ; rdfs:subClassOf bahis:Room ; rdfs:label "playroom" .
ex:blue a bahis:Colour ; rdfs:label "blue" .
"""

SCENARIO = """\
name: sally-anne
ontology: toys.ttl
rooms:
  - {id: PLAYROOM, type: Playroom, min: [0, 0], max: [5, 4]}
  - {id: HALL, type: Playroom, min: [5, 0], max: [8, 4]}
doors:
  - {between: [PLAYROOM, HALL], at: [5, 0.6], width: 0.9}
furniture:
  - {id: BASKET, type: Basket, room: PLAYROOM, position: [1, 3], shape: {box: [0.5, 0.4, 0.4]},
     container: {open: true}}
  - {id: BOX, type: Box, room: PLAYROOM, position: [3.5, 3], shape: {box: [0.5, 0.4, 0.2]},
     container: {open: false}}
  - {id: WARDROBE, type: Wardrobe, room: PLAYROOM, position: [2.3, 1.6],
     shape: {box: [0.4, 1.4, 2.0]}}
objects:
  - {id: MARBLE, type: Marble, colour: blue, position: [1.5, 1.0, 0.0],
     shape: {box: [0.03, 0.03, 0.03]}}
agents:
  robot: {id: ROBOT, position: [4.5, 0.5], yaw_deg: 135}
  humans:
    - {id: SALLY, position: [1.0, 1.2], yaw_deg: 90}
    - {id: ANNE, position: [3.0, 1.0], yaw_deg: 90}
events:
  - {place: MARBLE, in: BASKET, by: SALLY}
  - {close: BASKET, by: SALLY}
  - {move: SALLY, to: [7.5, 2], yaw_deg: 0}
  - {open: BASKET, by: ANNE}
  - {place: MARBLE, in: BOX, by: ANNE}
  - {close: BASKET, by: ANNE}
  - {move: SALLY, to: [1.0, 1.2], yaw_deg: 90}
"""


@pytest.fixture()
def scenario_path(tmp_path: Path) -> Path:
    (tmp_path / "toys.ttl").write_text(TOYS_TTL, encoding="utf-8")
    path = tmp_path / "sally.yaml"
    path.write_text(SCENARIO, encoding="utf-8")
    return path


def divergences(situation: Situation, agent: str) -> dict[tuple[str, str], tuple]:
    return {(d.subject, d.property): (d.robot_value, d.agent_value)
            for d in situation.kb.divergences(agent)}


def test_sally_keeps_her_false_belief_about_the_marble_in_the_closed_basket(scenario_path):
    situation = Situation(load_scenario(scenario_path))
    situation.play()
    assert ("MARBLE", "isIn") in divergences(situation, "SALLY")
    robot_in = set(v for r, v in situation.kb.facts_about("ROBOT", "MARBLE") if r == "isIn")
    sally_in = set(v for r, v in situation.kb.facts_about("SALLY", "MARBLE") if r == "isIn")
    assert "BOX" in robot_in and "BASKET" in sally_in
    assert divergences(situation, "ANNE") == {}


def test_seeing_the_old_place_empty_withdraws_her_belief(scenario_path):
    situation = Situation(load_scenario(scenario_path))
    situation.play()
    situation.play(load_scenario_events(scenario_path, "  - {open: BASKET, by: ANNE}\n"))
    facts = situation.kb.facts_about("SALLY", "MARBLE")
    assert not any(value == "BASKET" for _, value in facts)
    rows = [d for d in situation.kb.divergences("SALLY") if d.subject == "MARBLE"]
    assert rows and all(d.agent_value is None for d in rows if d.robot_value == "BOX")
    assert [r.how for r in situation.kb.provenance("SALLY", "MARBLE")][-1] == "withdrawn"


def test_seeing_the_new_place_updates_her_belief(scenario_path):
    situation = Situation(load_scenario(scenario_path))
    situation.play()
    situation.play(load_scenario_events(scenario_path, "  - {open: BOX, by: ANNE}\n"
                                                       "  - {move: SALLY, to: [3.5, 1.8]}\n"
                                                       "  - {look: SALLY, at: BOX}\n"))
    assert divergences(situation, "SALLY") == {}
    assert ("isIn", "BOX") in situation.kb.facts_about("SALLY", "MARBLE")


def test_being_told_removes_the_divergence_with_provenance(scenario_path):
    situation = Situation(load_scenario(scenario_path))
    situation.play()
    situation.play(load_scenario_events(scenario_path, "  - {tell: SALLY, about: MARBLE}\n"))
    assert divergences(situation, "SALLY") == {}
    assert situation.kb.provenance("SALLY", "MARBLE")[-1].how == "told"


def test_an_object_she_never_perceived_is_no_divergence(scenario_path):
    text = scenario_path.read_text(encoding="utf-8").replace(
        "agents:", "  - {id: HIDDEN, type: Marble, in: BOX, shape: {box: [0.03, 0.03, 0.03]}}\n"
        "agents:")
    scenario_path.write_text(text, encoding="utf-8")
    situation = Situation(load_scenario(scenario_path))
    situation.play()
    assert "HIDDEN" not in situation.kb.known_subjects("SALLY")
    assert all(d.subject != "HIDDEN" for d in situation.kb.divergences())


def test_the_wardrobe_blocks_annes_view(scenario_path):
    situation = Situation(load_scenario(scenario_path))
    reasoner = situation.reasoner
    reasoner.move_agent("ANNE", (3.0, 1.6), yaw_deg=180)  # the tall wardrobe is between
    reasoner.look_at("ANNE", "BASKET")
    assert not reasoner.can_see("ANNE", "BASKET")
    reasoner.move_agent("ANNE", (1.0, 0.5), yaw_deg=90)
    reasoner.look_at("ANNE", "BASKET")
    assert reasoner.can_see("ANNE", "BASKET")


def load_scenario_events(path: Path, events_yaml: str):
    """Events written in YAML, parsed by the real loader (appended to a copy of the file)."""
    extra = path.with_name("extra.yaml")
    base = path.read_text(encoding="utf-8").split("events:")[0]
    extra.write_text(base + "events:\n" + events_yaml, encoding="utf-8")
    return load_scenario(extra).events
