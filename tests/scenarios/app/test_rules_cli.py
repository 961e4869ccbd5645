"""Rules from the command line: ``bahis watch``, ``facts --json`` marking derived facts, a
scenario's ``rules:`` and the one-line errors of rules that cannot be read."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

from scenarios.app.cli import main

ROOT = Path(__file__).resolve().parents[3]

BAD_SWRL = """@prefix ex: <http://example.org/bad#> .
@prefix bahis: <https://w3id.org/bahis/core#> .
@prefix oro: <http://kb.openrobots.org#> .
@prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
@prefix swrl: <http://www.w3.org/2003/11/swrl#> .
ex:Book a owl:Class ; rdfs:subClassOf bahis:MovableObject ; rdfs:label "book" .
ex:inZone a owl:ObjectProperty ; rdfs:label "in zone" .
<urn:swrl#x> a swrl:Variable . <urn:swrl#r> a swrl:Variable . <urn:swrl#z> a swrl:Variable .
[] a swrl:Imp ; rdfs:label "objects inherit the zone" ;
   swrl:body ( [ a swrl:IndividualPropertyAtom ; swrl:propertyPredicate oro:isIn ;
                 swrl:argument1 <urn:swrl#x> ; swrl:argument2 <urn:swrl#r> ] ) ;
   swrl:head ( [ a swrl:IndividualPropertyAtom ; swrl:propertyPredicate ex:inZone ;
                 swrl:argument1 <urn:swrl#x> ; swrl:argument2 <urn:swrl#z> ] ) .
[] a swrl:Imp ; rdfs:label "misspelt" ;
   swrl:body ( [ a swrl:IndividualPropertyAtom ; swrl:propertyPredicate ex:inZon ;
                 swrl:argument1 <urn:swrl#x> ; swrl:argument2 <urn:swrl#r> ] ) ;
   swrl:head ( [ a swrl:ClassAtom ; swrl:classPredicate ex:Book ; swrl:argument1 <urn:swrl#x> ] ) .
"""


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_watch_prints_added_and_removed_solutions_in_order(capsys) -> None:
    code, out, _ = run(capsys, "watch", "flat", "?book oro:isOn ex:KITCHEN_TABLE",
                       "--agent", "ROBOT", "--json")
    events = [json.loads(line) for line in out.splitlines()]
    assert code == 0
    assert events == [
        {"time": 0, "agent": "ROBOT", "added": [{"book": "RED_BOOK"}], "removed": []},
        {"time": 4, "agent": "ROBOT", "added": [{"book": "BROWN_BOOK"}],
         "removed": [{"book": "RED_BOOK"}]},
    ]
    code, out, _ = run(capsys, "watch", "flat", "?book oro:isOn ex:KITCHEN_TABLE",
                       "--agent", "ROBOT")
    assert out.splitlines() == ["t=0 ROBOT + book=RED_BOOK", "t=4 ROBOT + book=BROWN_BOOK",
                                "t=4 ROBOT - book=RED_BOOK"]


def test_watch_divergence_and_a_bad_pattern(capsys) -> None:
    code, out, _ = run(capsys, "watch", "flat", "divergence", "--agent", "ALICE", "--json")
    added = [row for line in out.splitlines() for row in json.loads(line)["added"]]
    assert code == 0
    assert {"agent": "ALICE", "subject": "BROWN_BOOK", "property": "inZone",
            "robot_value": "SHARED_ZONE", "agent_value": "PRIVATE_ZONE"} in added
    code, _, err = run(capsys, "watch", "flat", "?book oro:isOn")
    assert code == 2 and err.count("\n") == 1 and "pattern" in err


def test_facts_json_marks_derived_facts_with_their_rule(capsys) -> None:
    code, out, _ = run(capsys, "facts", "flat", "--agent", "ALICE", "--json")
    facts = json.loads(out)["ALICE"]
    assert code == 0
    assert ["BROWN_BOOK", "isOn", "BEDSIDE_TABLE"] in facts  # asserted: three elements
    assert ["BROWN_BOOK", "inZone", "PRIVATE_ZONE", "things are in the zone of their room"] \
        in facts
    assert not [f for f in facts if f[1] == "isAt"]  # restatements are not listed


def test_a_scenarios_rule_file_derives_in_each_agents_graph(capsys) -> None:
    code, out, _ = run(capsys, "divergence", str(ROOT / "examples" / "kitchen.yaml"), "--json")
    assert code == 0
    assert {"agent": "ALICE", "subject": "GLASS_CUP", "property": "inArea",
            "robot_value": "STORAGE_AREA", "agent_value": "PREPARATION_AREA"} in json.loads(out)


def test_unreadable_swrl_rules_are_one_line_errors_from_validate(capsys, tmp_path) -> None:
    path = tmp_path / "bad.ttl"
    path.write_text(BAD_SWRL)
    code, out, _ = run(capsys, "validate", str(path))
    lines = out.splitlines()
    assert code == 2
    assert f"{path}: rule objects inherit the zone: variable ?z is not bound by the body" \
        in lines
    assert any(line.startswith(f"{path}: rule misspelt: unknown property inZon (did you mean "
                               "inZone?)") for line in lines)


def scenario_with_rules(tmp_path: Path, rule_text: str) -> Path:
    shutil.copy(ROOT / "examples" / "kitchen.yaml", tmp_path / "kitchen.yaml")
    (tmp_path / "kitchen-areas.rq").write_text(rule_text)
    return tmp_path / "kitchen.yaml"


def test_unreadable_construct_rules_fail_every_command_with_exit_2(capsys, tmp_path) -> None:
    path = scenario_with_rules(tmp_path, "# areas\n\nCONSTRUCT { ?x ex:inArea ?a } WHERE {\n")
    for argv in (["validate", str(path)], ["facts", str(path)], ["watch", str(path), "?x ?p ?o"]):
        code, out, err = run(capsys, *argv)
        message = (out + err).strip().splitlines()
        assert code == 2, argv
        assert any("rules[0]: kitchen-areas.rq:" in line and "not a SPARQL query" in line
                   for line in message), message
    path = scenario_with_rules(tmp_path, "CONSTRUCT { ?x ex:inArea ?b } WHERE { ?x ex:area ?a }")
    code, out, _ = run(capsys, "validate", str(path))
    assert code == 2 and "kitchen-areas.rq:1: variable ?b of the template is not bound" in out
    path = scenario_with_rules(tmp_path, "CONSTRUCT { ?x ex:inAria ?a } WHERE { ?x ex:area ?a }")
    code, _, err = run(capsys, "facts", str(path))
    assert code == 2 and "rule kitchen-areas.rq:1: unknown property inAria (did you mean " \
        "inArea?)" in err and err.count("\n") == 1
