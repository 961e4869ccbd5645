"""The ``bahis`` command as a user drives it: JSON shapes, the acceptance dialogue, bad input."""

from __future__ import annotations

import io
import json
import re
import sys
from pathlib import Path

import pytest

from scenarios.app.cli import main


def run(capsys, *argv: str, stdin: str | None = None, monkeypatch=None) -> tuple[int, str, str]:
    if stdin is not None:
        monkeypatch.setattr(sys, "stdin", io.StringIO(stdin))
    code = main(list(argv))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_divergence_reports_alices_false_belief_and_nothing_else(capsys):
    code, out, _ = run(capsys, "divergence", "flat", "--agent", "ALICE", "--json")
    assert code == 0
    rows = json.loads(out)
    assert {"agent": "ALICE", "subject": "BROWN_BOOK", "property": "isOn",
            "robot_value": "KITCHEN_TABLE", "agent_value": "BEDSIDE_TABLE"} in rows
    assert {row["subject"] for row in rows} == {"BROWN_BOOK"}
    # RED_BOOK now on her bedside table was never seen by her: not a divergence
    assert all(row["subject"] != "RED_BOOK" for row in rows)


def test_bob_who_watched_the_swap_has_no_divergence(capsys):
    code, out, _ = run(capsys, "divergence", "flat", "--agent", "BOB", "--json")
    assert code == 0 and json.loads(out) == []


def test_facts_json_shape_and_no_events(capsys):
    code, out, _ = run(capsys, "facts", "flat", "--no-events", "--json")
    facts = json.loads(out)
    assert code == 0 and set(facts) == {"ROBOT", "ALICE", "BOB"}
    assert ["BROWN_BOOK", "isOn", "BEDSIDE_TABLE"] in facts["ROBOT"]
    assert ["BROWN_BOOK", "isOn", "BEDSIDE_TABLE"] in facts["ALICE"]


def test_sparql_over_the_dataset(capsys):
    query = "SELECT ?o WHERE { GRAPH agent:ALICE { ?o oro:isOn ex:BEDSIDE_TABLE } }"
    code, out, _ = run(capsys, "sparql", "flat", query, "--json")
    assert code == 0
    values = [next(iter(row.values())) for row in json.loads(out)]
    assert any(v.endswith("BROWN_BOOK") for v in values)


def chat_json(capsys, monkeypatch, lines: str, *options: str) -> tuple[int, list[dict]]:
    """``bahis chat flat --json`` with ``lines`` on stdin: the exit code and the turns."""
    code, out, _ = run(capsys, "chat", "flat", *options, "--json", stdin=lines,
                       monkeypatch=monkeypatch)
    return code, [json.loads(line) for line in out.splitlines()]


def test_chat_acceptance_belief_aware(capsys, monkeypatch):
    lines = "bring me the book on my bedside table\nok, bring it to me\n"
    code, turns = chat_json(capsys, monkeypatch, lines, "--policy", "ba-hdc")
    assert code == 0
    assert turns[1]["summary_action"] == "inform-divergent-belief"
    assert turns[1]["act"].startswith("deny(")
    assert "kitchen" in turns[1]["text"] and "bedside table" in turns[1]["text"]
    assert turns[-1]["executed"] == {"action": "bring", "object": "BROWN_BOOK", "to": "ALICE"}
    assert len(turns) == 3


def test_chat_non_aware_needs_more_turns_and_offers_the_red_book(capsys, monkeypatch):
    lines = "bring me the book on my bedside table\nno, the brown one\nok, bring it to me\n"
    code, turns = chat_json(capsys, monkeypatch, lines, "--policy", "hdc")
    assert code == 0
    assert turns[1]["summary_action"] == "offer" and "red book" in turns[1]["text"]
    assert turns[-1]["executed"] == {"action": "bring", "object": "BROWN_BOOK", "to": "ALICE"}
    assert len(turns) > 3


def test_chat_survives_garbage(capsys, monkeypatch):
    lines = "\n@@@@ ###\n" + "blah " * 5000 + "\nzzkq wibble\n"
    code, turns = chat_json(capsys, monkeypatch, lines)
    assert code == 0 and len(turns) == 5
    assert all(t["text"] and t["executed"] is None for t in turns)


def test_render_writes_a_png(capsys, tmp_path: Path):
    out = tmp_path / "plan.png"
    code, printed, _ = run(capsys, "render", "flat", "--out", str(out), "--agent", "ALICE",
                           "--after-events")
    assert code == 0 and out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


FLAT_YAML = Path(__file__).resolve().parents[3] / "scenarios" / "data" / "flat.yaml"
BAD_SCENARIOS = {  # one defect each in an otherwise good file: (old, new, expected in message)
    "bad YAML": ("rooms:\n", "rooms: [\n", "yaml"),
    "unknown key": ("name: flat-swap", "name: flat-swap\nroooms: []", "roooms"),
    "wrong type": ("height: 2.5}", "height: tall}", "height"),
    "unknown type": ("type: Book, colour: red", "type: Bok, colour: red", "Bok"),
    "unknown colour": ("colour: brown", "colour: mauve", "mauve"),
    "negative size": ("shape: {box: [0.5, 0.4, 0.55]}", "shape: {box: [0.5, -0.4, 0.55]}",
                      "shape"),
    "unknown agent in event": ("{look: BOB, at: KITCHEN_TABLE}", "{look: BOBB, at: KITCHEN_TABLE}",
                               "BOBB"),
    "in a non-container": ("in: TOY_BOX}", "in: BED}", "BED"),
}


@pytest.mark.parametrize("case", sorted(BAD_SCENARIOS))
def test_bad_scenarios_end_in_one_line_and_exit_2(capsys, tmp_path: Path, case):
    old, new, needle = BAD_SCENARIOS[case]
    text = FLAT_YAML.read_text(encoding="utf-8")
    assert old in text
    path = tmp_path / "bad.yaml"
    path.write_text(text.replace(old, new, 1), encoding="utf-8")
    code, _, err = run(capsys, "facts", str(path))
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert "bad.yaml" in err and needle.lower() in err.lower()


def test_unknown_id_gets_a_did_you_mean(capsys, tmp_path: Path):
    text = FLAT_YAML.read_text(encoding="utf-8").replace("on: BEDSIDE_TABLE}", "on: BEDSIDE_TABEL}")
    path = tmp_path / "typo.yaml"
    path.write_text(text, encoding="utf-8")
    code, _, err = run(capsys, "divergence", str(path))
    assert code == 2
    assert "typo.yaml:" in err and "BEDSIDE_TABEL" in err and "did you mean BEDSIDE_TABLE" in err


def test_unknown_agent_is_an_error_not_a_new_graph(capsys):
    code, _, err = run(capsys, "divergence", "flat", "--agent", "ALIC")
    assert code == 2 and "ALICE" in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize(("name", "content", "needle"), [
    ("nolabel.ttl", "@prefix ex: <http://example.org/x#> .\n"
     "@prefix bahis: <https://w3id.org/bahis/core#> .\n"
     "@prefix owl: <http://www.w3.org/2002/07/owl#> .\n"
     "@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .\n"
     "ex:Vase a owl:Class ; rdfs:subClassOf bahis:MovableObject .\n", "label"),
    ("notrdf.ttl", "this is not { turtle at all", "not valid"),
    ("picture.owl", "\x89PNG\r\n\x1a\n garbage", "picture.owl"),
])
def test_validate_reports_bad_ontologies(capsys, tmp_path: Path, name, content, needle):
    path = tmp_path / name
    path.write_text(content, encoding="utf-8", errors="surrogateescape")
    code, out, err = run(capsys, "validate", str(path))
    assert code == 2 and "Traceback" not in out + err
    assert needle.lower() in (out + err).lower()


def test_validate_lists_every_problem_at_once(capsys, tmp_path: Path):
    text = (FLAT_YAML.read_text(encoding="utf-8")
            .replace("on: BEDSIDE_TABLE}", "on: BEDSIDE_TABEL}")
            .replace("type: Book, colour: red", "type: Bok, colour: red")
            .replace("name: flat-swap", "name: flat-swap\nextra_key: 1"))
    path = tmp_path / "many.yaml"
    path.write_text(text, encoding="utf-8")
    code, out, _ = run(capsys, "validate", str(path))
    assert code == 2
    problems = [line for line in out.splitlines() if line.startswith("many.yaml:") or
                str(path) in line]
    assert len(problems) >= 3
    assert any("BEDSIDE_TABEL" in p for p in problems) and any("Bok" in p for p in problems)
    assert any("extra_key" in p for p in problems)


def test_validate_accepts_the_bundled_files(capsys):
    assert run(capsys, "validate", str(FLAT_YAML))[0] == 0
    onto = Path(__file__).resolve().parents[3] / "ontology" / "data" / "flat.ttl"
    assert run(capsys, "validate", str(onto))[0] == 0


PARENT_FIRST_INPUTS = {  # a scenario that fails to load: (how to make it, expected in message)
    "missing file": (None, "no such scenario file"),
    "YAML error": (("rooms:\n", "rooms: [\n"), "yaml"),
    "unknown id": (("on: BEDSIDE_TABLE}", "on: BEDSIDE_TABEL}"), "did you mean BEDSIDE_TABLE"),
}


@pytest.mark.parametrize("case", sorted(PARENT_FIRST_INPUTS))
@pytest.mark.parametrize("command", [
    ["simulate", "--policy", "hdc", "--dialogues", "4"],
    ["evaluate", "--seeds", "1", "--test-dialogues", "6", "--curve-dialogues", "60"],
])
def test_a_bad_scenario_is_the_same_one_line_with_any_worker_count(capsys, tmp_path: Path,
                                                                  case, command):
    """Loaded in the parent first: never a worker's traceback ending in BrokenProcessPool."""
    change, needle = PARENT_FIRST_INPUTS[case]
    path = tmp_path / "scenario.yaml"
    if change is not None:
        text = FLAT_YAML.read_text(encoding="utf-8")
        assert change[0] in text
        path.write_text(text.replace(*change, 1), encoding="utf-8")
    errors = []
    for workers in ("1", "2"):
        code, out, err = run(capsys, command[0], str(path), *command[1:], "--workers", workers,
                             "--json")
        assert code == 2 and out == ""
        assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
        assert str(path) in err and needle.lower() in err.lower()
        errors.append(err)
    assert errors[0] == errors[1]


def test_yaml_and_turtle_errors_have_one_shape(capsys, tmp_path: Path):
    """``FILE:LINE: message`` for a YAML syntax error and a Turtle one alike."""
    (tmp_path / "bad.yaml").write_text("rooms: [\n  {id: A\n", encoding="utf-8")
    turtle = "@prefix ex: <http://e#> .\nex:a ex:b ex:c\nex:d ex:e ex:f .\n"
    (tmp_path / "bad.ttl").write_text(turtle, encoding="utf-8")
    for name, kind in (("bad.yaml", "invalid YAML"), ("bad.ttl", "not valid Turtle")):
        code, out, _ = run(capsys, "validate", str(tmp_path / name))
        assert code == 2
        assert re.fullmatch(rf"{re.escape(str(tmp_path / name))}:\d+: {kind}: .+", out.strip())


REPO = Path(__file__).resolve().parents[3]
SHIPPED = sorted(
    [*(REPO / "scenarios" / "data").glob("*.yaml"), *(REPO / "examples").glob("*.yaml"),
     *(p for p in (REPO / "ontology" / "data").glob("*.ttl"))],
    key=str)


@pytest.mark.parametrize("path", SHIPPED, ids=[p.name for p in SHIPPED])
def test_validate_accepts_every_bundled_scenario_example_and_ontology(capsys, path: Path):
    code, out, err = run(capsys, "validate", str(path))
    assert (code, out.strip(), err) == (0, f"{path}: ok", "")


def test_validate_accepts_the_bundled_names(capsys):
    from ontology import bundled_names
    from scenarios import bundled_scenarios

    for name in [*bundled_scenarios(), *bundled_names()]:
        assert run(capsys, "validate", name) == (0, f"{name}: ok\n", "")


def test_validate_a_bundled_scenario_name_checks_the_scenario(capsys, tmp_path: Path,
                                                                monkeypatch):
    """``bahis validate flat`` is the scenario flat (and its ontology), not only the domain."""
    import scenarios.format.loader as loader

    text = FLAT_YAML.read_text(encoding="utf-8")
    bad = text.replace("on: BEDSIDE_TABLE}", "on: BEDSIDE_TABLE, offset: [3, 0]}", 1)
    assert bad != text
    (tmp_path / "flat.yaml").write_text(bad, encoding="utf-8")
    monkeypatch.setattr(loader, "DATA_DIR", tmp_path)
    code, out, _ = run(capsys, "validate", "flat")
    assert code == 2
    assert "flat.yaml:" in out and "puts BROWN_BOOK's centre off BEDSIDE_TABLE's top" in out


def test_validate_a_scenario_lists_its_ontology_problems(capsys, tmp_path: Path):
    (tmp_path / "mine.ttl").write_text(
        "@prefix ex: <http://example.org/mine#> .\n"
        "@prefix bahis: <https://w3id.org/bahis/core#> .\n"
        "@prefix owl: <http://www.w3.org/2002/07/owl#> .\n"
        "@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .\n"
        'ex:Pot a owl:Class ; rdfs:label "pot" ;\n'
        "    rdfs:subClassOf bahis:MoveableObject .\n", encoding="utf-8")
    text = FLAT_YAML.read_text(encoding="utf-8").replace("ontology: flat", "ontology: mine.ttl", 1)
    (tmp_path / "s.yaml").write_text(text, encoding="utf-8")
    code, out, _ = run(capsys, "validate", str(tmp_path / "s.yaml"))
    assert code == 2
    lines = out.splitlines()
    assert lines[0] == (f"{tmp_path / 'mine.ttl'}:6: Pot: refers to bahis:MoveableObject, "
                        "which the core does not define (did you mean bahis:MovableObject?)")
    assert any(line.endswith("ontology: cannot load the ontology: its errors are listed above")
               for line in lines)
