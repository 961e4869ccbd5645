"""The scenario loader: the bundled flat, and every kind of mistake a person makes in a file,
each reported as ``FILE:LINE: field: message`` with a suggestion when one is close."""

from __future__ import annotations

from pathlib import Path

import pytest

from ontology import BahisError, Kind
from scenarios import (
    LookEvent,
    MoveEvent,
    OpenEvent,
    PlaceEvent,
    ScenarioError,
    ShapeDef,
    SwapEvent,
    TellEvent,
    bundled_scenarios,
    load_scenario,
    validate_scenario,
)

BASE = """\
name: test
ontology: flat
rooms:
  - {id: KITCHEN, min: [0, 0], max: [5, 4], height: 2.5}
  - {id: BEDROOM, min: [5, 0], max: [9, 4]}
doors:
  - {between: [KITCHEN, BEDROOM], at: [5, 1], width: 0.9}
furniture:
  - {id: KITCHEN_TABLE, type: Table, room: KITCHEN, position: [2, 2], shape: {box: [1.2, 0.8, 0.75]}}
  - {id: BEDSIDE_TABLE, type: BedsideTable, room: BEDROOM, position: [8, 3], shape: {box: [0.5, 0.4, 0.55]}}
  - {id: TOY_BOX, type: Box, room: BEDROOM, position: [6, 1], shape: {box: [0.6, 0.4, 0.4]}, container: {open: false}}
objects:
  - {id: BROWN_BOOK, type: Book, colour: brown, on: BEDSIDE_TABLE}
  - {id: RED_BOOK, type: Book, colour: red, on: KITCHEN_TABLE}
  - {id: RED_BALL, type: Ball, colour: red, in: TOY_BOX}
agents:
  robot: {id: ROBOT, position: [3, 1]}
  humans:
    - {id: ALICE, position: [7, 2], yaw_deg: 90}
    - {id: BOB, position: [1, 1]}
events:
  - {look: ALICE, at: BEDSIDE_TABLE}
  - {move: ALICE, to: KITCHEN}
  - {swap: [BROWN_BOOK, RED_BOOK], by: ROBOT}
tasks:
  - {id: fetch-brown-book, user: ALICE, action: bring, object: BROWN_BOOK}
"""  # noqa: E501 (long flow mappings keep one definition per line)


def write(tmp_path: Path, text: str, name: str = "s.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def edit(old: str, new: str, text: str = BASE) -> str:
    assert old in text, old
    return text.replace(old, new, 1)


def line(text: str, snippet: str) -> int:
    """The 1-based line where a snippet first occurs."""
    return text[: text.index(snippet)].count("\n") + 1


def error(tmp_path: Path, text: str) -> str:
    path = write(tmp_path, text)
    with pytest.raises(ScenarioError) as caught:
        load_scenario(path)
    return str(caught.value)


def problems(tmp_path: Path, text: str) -> list[str]:
    return [str(p) for p in validate_scenario(write(tmp_path, text))]


# ---------------------------------------------------------------- the bundled flat


@pytest.fixture(scope="module")
def flat():
    return load_scenario("flat")


def test_flat_is_bundled_and_valid(flat):
    assert "flat" in bundled_scenarios()
    assert validate_scenario("flat") == []
    assert flat.source == "flat.yaml" and flat.path.name == "flat.yaml"
    assert flat.namespace == flat.domain.namespace


def test_flat_has_the_ids_the_team_relies_on(flat):
    assert [r.id for r in flat.rooms] == ["KITCHEN", "LIVING_ROOM", "BEDROOM"]
    assert {f.id for f in flat.furniture} == {
        "KITCHEN_TABLE", "KITCHEN_COUNTER", "KITCHEN_CUPBOARD", "LIVING_ROOM_TABLE", "SHELF",
        "BEDSIDE_TABLE", "BED", "TOY_BOX"}
    assert {o.id for o in flat.objects} == {
        "RED_BOOK", "BROWN_BOOK", "BLUE_BOOK", "GREEN_BOOK", "RED_MUG", "BLUE_MUG", "WHITE_MUG",
        "GREEN_BOTTLE", "BLUE_BOTTLE", "RED_BALL", "YELLOW_BALL", "BLUE_BALL"}
    assert flat.robot.id == "ROBOT" and flat.robot.is_robot
    assert [h.id for h in flat.humans] == ["ALICE", "BOB"]


def test_flat_sets_up_the_false_belief(flat):
    brown, red = flat.thing("BROWN_BOOK"), flat.thing("RED_BOOK")
    assert brown.on == "BEDSIDE_TABLE" and red.on == "KITCHEN_TABLE"
    assert brown.attributes == {"hasColor": "brown"} and brown.type == "Book"
    assert any(o.in_ == "TOY_BOX" and o.type == "Ball" for o in flat.objects)
    assert flat.thing("TOY_BOX").container_open is False
    assert flat.thing("KITCHEN_CUPBOARD").container_open is False
    assert flat.thing("KITCHEN_TABLE").container_open is None
    assert flat.thing("SHELF").shape.size[2] >= 1.7
    types = [o.type for o in flat.objects]
    assert all(types.count(t) >= 2 for t in set(types))
    assert flat.thing("BROWN_BOOK").shape == ShapeDef.box((0.2, 0.15, 0.04))
    assert flat.thing("RED_MUG").shape.kind == "cylinder"
    swaps = [e for e in flat.events if isinstance(e, SwapEvent)]
    assert [(s.a, s.b, s.by) for s in swaps] == [("BROWN_BOOK", "RED_BOOK", "ROBOT")]
    assert swaps[0].describe() == f"flat.yaml:{swaps[0].line}: swap BROWN_BOOK RED_BOOK by ROBOT"
    swap_at = flat.events.index(swaps[0])
    bob_looks = [(i, e.at_id) for i, e in enumerate(flat.events)
                 if isinstance(e, LookEvent) and e.agent == "BOB"]
    assert any(i < swap_at and at == "KITCHEN_TABLE" for i, at in bob_looks)  # watches the swap
    assert any(i > swap_at and at == "BEDSIDE_TABLE" for i, at in bob_looks)  # then checks
    first = flat.events[0]
    assert isinstance(first, LookEvent) and (first.agent, first.at_id) == ("ALICE",
                                                                           "BEDSIDE_TABLE")
    assert {t.id: (t.user, t.action, t.object) for t in flat.tasks}["fetch-brown-book"] == (
        "ALICE", "bring", "BROWN_BOOK")
    assert len(flat.tasks) >= 3
    assert {d.between for d in flat.doors} == {("KITCHEN", "LIVING_ROOM"),
                                               ("LIVING_ROOM", "BEDROOM")}


def test_flat_tables_are_far_from_the_door_lines(flat):
    """From where ALICE stands in the living room no straight line through a door reaches a
    table (a plan-view check; the reasoner does the real one)."""
    doors = {d.at_xy[0]: (d.at_xy[1] - d.width / 2, d.at_xy[1] + d.width / 2) for d in flat.doors}

    def through_doors(a, b):
        for x, (y0, y1) in doors.items():
            if (a[0] - x) * (b[0] - x) < 0:
                y = a[1] + (x - a[0]) / (b[0] - a[0]) * (b[1] - a[1])
                if not y0 <= y <= y1:
                    return False
        return True

    standing = [e.to_xy or flat.thing(e.to_room).centre for e in flat.events
                if isinstance(e, MoveEvent) and e.agent == "ALICE"]
    for xy in standing:
        for table in ("KITCHEN_TABLE", "BEDSIDE_TABLE"):
            piece = flat.thing(table)
            (cx, cy), (sx, sy, _) = piece.position_xy, piece.shape.size
            corners = [(cx + dx * sx / 2, cy + dy * sy / 2) for dx in (-1, 1) for dy in (-1, 1)]
            assert not any(through_doors(xy, c) for c in corners), (xy, table)


# ---------------------------------------------------------------- what a file can say


def test_small_scenario_loads_with_events_and_tasks(tmp_path):
    text = BASE + """\
  - {id: tidy, user: BOB, action: move, object: RED_BALL, to: KITCHEN_TABLE}
beliefs:
  BOB: {BROWN_BOOK: {isOn: KITCHEN_TABLE, isIn: [KITCHEN]}}
"""
    text = edit("  - {swap: [BROWN_BOOK, RED_BOOK], by: ROBOT}\n", """\
  - {swap: [BROWN_BOOK, RED_BOOK], by: ROBOT}
  - {place: RED_BALL, on: KITCHEN_TABLE, offset: [0.1, 0], by: BOB}
  - {place: RED_BALL, at: [1, 1, 0]}
  - {open: TOY_BOX}
  - {place: RED_BALL, in: TOY_BOX, by: ALICE}
  - {close: TOY_BOX, by: ALICE}
  - {look: BOB, at: [2, 2, 0.8]}
  - {move: BOB, to: [4, 3], yaw_deg: 180}
  - {tell: ALICE, about: BROWN_BOOK}
""", text)
    path = write(tmp_path, text)
    scenario = load_scenario(path)
    kinds = [type(e) for e in scenario.events]
    assert kinds == [LookEvent, MoveEvent, SwapEvent, PlaceEvent, PlaceEvent, OpenEvent,
                     PlaceEvent, OpenEvent, LookEvent, MoveEvent, TellEvent]
    place = scenario.events[3]
    assert (place.object, place.on, place.offset_xy, place.by) == ("RED_BALL", "KITCHEN_TABLE",
                                                                    (0.1, 0.0), "BOB")
    assert scenario.events[4].at_xyz == (1.0, 1.0, 0.0)
    assert [(e.open, e.by) for e in scenario.events if isinstance(e, OpenEvent)] == [
        (True, None), (False, "ALICE")]
    assert scenario.events[-2].describe() == f"{path}:{line(text, '{move: BOB')}: move BOB to " \
        "[4, 3] yaw 180"
    assert scenario.beliefs == {"BOB": {"BROWN_BOOK": (("isOn", "KITCHEN_TABLE"),
                                                       ("isIn", "KITCHEN"))}}
    assert scenario.belief_cause("BOB", "BROWN_BOOK") == (
        f"{path}:{line(text, '{BROWN_BOOK: {isOn')}: belief BOB BROWN_BOOK isOn KITCHEN_TABLE "
        "isIn KITCHEN")
    assert scenario.tasks[-1].to == "KITCHEN_TABLE"
    assert scenario.thing("BEDROOM").height == 2.5  # the default
    assert scenario.thing("KITCHEN").type == "Kitchen"  # from the ontology's individual
    assert scenario.thing("RED_BALL").shape == ShapeDef.box((0.15, 0.15, 0.15))  # generic


def test_individuals_the_ontology_declares_may_omit_type_and_attributes(tmp_path):
    text = edit("{id: BROWN_BOOK, type: Book, colour: brown, on:", "{id: BROWN_BOOK, on:")
    text = edit("{id: TOY_BOX, type: Box,", "{id: TOY_BOX,", text)
    scenario = load_scenario(write(tmp_path, text))
    book = scenario.thing("BROWN_BOOK")
    assert (book.type, dict(book.attributes)) == ("Book", {"hasColor": "brown"})
    assert scenario.thing("TOY_BOX").type == "Box"
    # the local name of an attribute works as well as its label, and a class by its word
    text = edit("colour: red, on: KITCHEN_TABLE", "hasColor: red, on: KITCHEN_TABLE")
    text = edit("{id: RED_BALL, type: Ball,", "{id: RED_BALL, type: ball,", text)
    scenario = load_scenario(write(tmp_path, text))
    assert scenario.thing("RED_BOOK").attributes == {"hasColor": "red"}
    assert scenario.thing("RED_BALL").type == "Ball"


def test_a_room_the_ontology_does_not_declare_is_a_plain_room(tmp_path):
    text = edit("  - {id: BEDROOM, min: [5, 0], max: [9, 4]}",
                "  - {id: BEDROOM, min: [5, 0], max: [9, 4]}\n"
                "  - {id: HALL, min: [9, 0], max: [10, 4]}")
    assert load_scenario(write(tmp_path, text)).thing("HALL").type == "Room"


def test_yaml_anchors_and_merge_keys(tmp_path):
    text = edit("    - {id: ALICE, position: [7, 2], yaw_deg: 90}\n"
                "    - {id: BOB, position: [1, 1]}",
                "    - &person {id: ALICE, position: [7, 2], yaw_deg: 90, fov_deg: 100}\n"
                "    - {<<: *person, id: BOB, position: [1, 1]}")
    bob = load_scenario(write(tmp_path, text)).agent("BOB")
    assert (bob.position_xy, bob.yaw_deg, bob.fov_deg) == ((1.0, 1.0), 90.0, 100.0)


def test_default_shapes_follow_subclasses(tmp_path):
    text = edit("objects:", "shapes:\n  Table: {box: [1, 1, 0.7]}\n  MovableObject: "
                "{cylinder: {radius: 0.05, height: 0.1}}\n  Ball: {box: [0.1, 0.1, 0.1]}\nobjects:")
    text = edit(", shape: {box: [0.5, 0.4, 0.55]}}", "}", text)  # BEDSIDE_TABLE: a Table
    scenario = load_scenario(write(tmp_path, text))
    assert scenario.thing("BEDSIDE_TABLE").shape == ShapeDef.box((1, 1, 0.7))
    assert scenario.thing("KITCHEN_TABLE").shape == ShapeDef.box((1.2, 0.8, 0.75))  # its own
    assert scenario.thing("RED_BALL").shape == ShapeDef.box((0.1, 0.1, 0.1))
    assert scenario.thing("RED_BOOK").shape == ShapeDef.cylinder(0.05, 0.1)
    assert set(scenario.shapes) == {"Table", "MovableObject", "Ball"}


def test_mesh_paths_are_relative_to_the_scenario_file(tmp_path):
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "table.stl").write_text("solid table\nendsolid table\n")
    text = edit("shape: {box: [1.2, 0.8, 0.75]}", "shape: {mesh: meshes/table.stl}")
    scenario = load_scenario(write(tmp_path, text))
    shape = scenario.thing("KITCHEN_TABLE").shape
    assert shape.kind == "mesh" and shape.path == (tmp_path / "meshes" / "table.stl").resolve()
    text = edit("shape: {box: [1.2, 0.8, 0.75]}", "shape: {mesh: meshes/missing.stl}")
    assert error(tmp_path, text) == (
        f"{tmp_path / 's.yaml'}:{line(text, 'missing.stl')}: furniture[0].shape.mesh: no such "
        "mesh file 'meshes/missing.stl' (paths are relative to the scenario file)")


# ---------------------------------------------------------------- another ontology


def test_the_kitchen_ontology_loads_with_no_code_change(tmp_path):
    text = """\
ontology: kitchen
rooms: [{id: KITCHEN, min: [0, 0], max: [4, 3]}]
furniture:
  - {id: COUNTER, room: KITCHEN, position: [1, 1], shape: {box: [2, 0.6, 0.9]}}
  - {id: CUPBOARD, type: Cupboard, position: [3, 2.5], shape: {box: [1, 0.5, 1]}, container: {open: false}}
objects:
  - {id: GLASS_CUP, in: CUPBOARD}
  - {id: MUG_2, type: mug, material: steel, colour: blue, on: COUNTER}
agents: {robot: {id: ROBOT, position: [2, 1.5]}, humans: [{id: ALICE, position: [3, 1]}]}
events: [{open: CUPBOARD, by: ALICE}]
tasks: [{id: glass, user: ALICE, action: bring, object: GLASS_CUP}]
"""  # noqa: E501
    scenario = load_scenario(write(tmp_path, text))
    assert scenario.namespace == "http://example.org/kitchen#"
    assert scenario.thing("GLASS_CUP").attributes == {"hasMaterial": "glass"}
    assert scenario.thing("MUG_2").attributes == {"hasMaterial": "steel", "hasColor": "blue"}
    assert scenario.thing("CUPBOARD").room == "KITCHEN"  # from its position
    bad = edit("material: steel", "material: stele", text)
    assert error(tmp_path, bad) == (f"{tmp_path / 's.yaml'}:{line(bad, 'stele')}: objects[1]."
                                    "material: unknown material 'stele' (did you mean steel?)")


TOYS_TTL = """\
@prefix toy:   <http://example.org/toys#> .
@prefix bahis: <https://w3id.org/bahis/core#> .
@prefix owl:   <http://www.w3.org/2002/07/owl#> .
@prefix rdfs:  <http://www.w3.org/2000/01/rdf-schema#> .
toy:Marble a owl:Class ; rdfs:subClassOf bahis:MovableObject ; rdfs:label "marble" .
toy:Basket a owl:Class ; rdfs:subClassOf bahis:Container, bahis:Furniture ; rdfs:label "basket" .
toy:Crate a owl:Class ; rdfs:subClassOf bahis:Support ; rdfs:label "crate" .
toy:Playroom a owl:Class ; rdfs:subClassOf bahis:Room ; rdfs:label "playroom" .
toy:Size a owl:Class ; rdfs:label "size" .
toy:hasSize a owl:ObjectProperty, owl:FunctionalProperty ; rdfs:subPropertyOf bahis:staticAttribute ;
    rdfs:range toy:Size ; rdfs:label "size" .
toy:Bag a owl:Class ; rdfs:subClassOf bahis:MovableObject, bahis:Container ; rdfs:label "bag" .
toy:big a owl:NamedIndividual, toy:Size ; rdfs:label "big" .
toy:small a owl:NamedIndividual, toy:Size ; rdfs:label "small" .
"""  # noqa: E501


def test_a_new_ontology_file_next_to_the_scenario(tmp_path):
    (tmp_path / "onto").mkdir()
    (tmp_path / "onto" / "toys.ttl").write_text(TOYS_TTL)
    text = """\
ontology: onto/toys.ttl
rooms: [{id: PLAYROOM, type: Playroom, min: [0, 0], max: [4, 4]}]
furniture:
  - {id: BASKET, type: Basket, room: PLAYROOM, position: [1, 1], shape: {box: [0.5, 0.5, 0.4]}, container: {open: true}}
  - {id: CRATE, type: Crate, room: PLAYROOM, position: [3, 3], shape: {cylinder: {radius: 0.3, height: 0.5}}}
objects:
  - {id: MARBLE, type: Marble, size: small, in: BASKET}
  - {id: BIG_MARBLE, type: Marble, hasSize: big, on: CRATE}
agents:
  robot: {id: R2, position: [2, 2]}
  humans: [{id: SALLY, position: [0.5, 3]}, {id: ANNE, position: [3.5, 0.5]}]
events:
  - {move: SALLY, to: [3, 1]}
  - {place: MARBLE, in: BASKET, by: ANNE}
beliefs: {SALLY: {MARBLE: {isIn: BASKET}}}
"""  # noqa: E501
    scenario = load_scenario(write(tmp_path, text, "sally.yaml"))
    assert scenario.namespace == "http://example.org/toys#"
    assert scenario.thing("MARBLE").attributes == {"hasSize": "small"}
    assert scenario.thing("BASKET").container_open is True
    assert scenario.thing("CRATE").shape == ShapeDef.cylinder(0.3, 0.5)
    assert scenario.domain.is_a("Basket", Kind.CONTAINER)
    assert scenario.name == "sally"
    bags = edit("  - {id: BIG_MARBLE,", "  - {id: BAG, type: Bag, in: BAG_2}\n"
                "  - {id: BAG_2, type: Bag, in: BAG, container: {open: true}}\n"
                "  - {id: BIG_MARBLE,", text)
    assert error(tmp_path, bags) == (
        f"{tmp_path / 's.yaml'}:{line(bags, 'in: BAG_2')}: objects[1].in: BAG would be inside "
        "itself: BAG in BAG_2 in BAG")
    bags = edit("{id: MARBLE, type: Marble, size: small, in: BASKET}",
                "{id: MARBLE, type: Bag, in: MARBLE}", text)
    assert error(tmp_path, bags) == (
        f"{tmp_path / 's.yaml'}:{line(bags, 'in: MARBLE')}: objects[0].in: MARBLE cannot be in "
        "itself")
    bags = edit("{id: MARBLE, type: Marble, size: small, in: BASKET}",
                "{id: MARBLE, type: Bag, on: CRATE, container: {open: true}}", text)
    assert load_scenario(write(tmp_path, bags)).thing("MARBLE").container_open is True
    bad = edit("in: BASKET}\n  - {id: BIG", "on: BASKET}\n  - {id: BIG", text)
    assert error(tmp_path, bad) == (
        f"{tmp_path / 's.yaml'}:{line(bad, 'on: BASKET')}: objects[0].on: BASKET (a Basket) is "
        "not a support in the ontology: nothing can be on it")


# ---------------------------------------------------------------- files and syntax


def test_unknown_bundled_name_and_missing_file(tmp_path):
    with pytest.raises(ScenarioError, match=r"^flta: unknown scenario 'flta' \(did you mean "
                       r"flat\?\)"):
        load_scenario("flta")
    missing = tmp_path / "nope.yaml"
    assert [str(p) for p in validate_scenario(missing)] == [f"{missing}: no such scenario file"]


def test_yaml_syntax_error_has_its_line(tmp_path):
    text = edit("  - {id: BOB, position: [1, 1]}", "  - {id: BOB, position: [1, 1]")
    message = error(tmp_path, text)
    assert message.startswith(f"{tmp_path / 's.yaml'}:")
    assert "invalid YAML" in message
    assert int(message.split(":")[1]) in (line(text, "BOB"), line(text, "BOB") + 1)


def test_top_level_must_be_a_mapping(tmp_path):
    assert problems(tmp_path, "- a\n- b\n") == [
        f"{tmp_path / 's.yaml'}:1: expected a mapping of scenario keys (ontology, rooms, "
        "furniture, objects, agents, ...), got a list of 2"]
    assert problems(tmp_path, "# nothing\n") == [
        f"{tmp_path / 's.yaml'}: empty file: expected a mapping of scenario keys (ontology, "
        "rooms, furniture, objects, agents, ...)"]


def test_duplicate_yaml_keys(tmp_path):
    text = edit("{id: RED_BOOK, type: Book, colour: red,", "{id: RED_BOOK, type: Book, colour: "
                "red, colour: blue,")
    assert error(tmp_path, text) == (f"{tmp_path / 's.yaml'}:{line(text, 'colour: blue')}: "
                                     "objects[1].colour: duplicate key 'colour' (first given at "
                                     f"line {line(text, 'colour: blue')})")


def test_recursive_alias(tmp_path):
    text = BASE + "extra: &loop [*loop]\n"
    found = problems(tmp_path, text)
    assert any("recursive alias" in p for p in found)


# ---------------------------------------------------------------- keys and types


@pytest.mark.parametrize(
    ("old", "new", "snippet", "expected"),
    [
        ("furniture:", "furnitur:", "furnitur:",
         "furnitur: unknown key 'furnitur' (did you mean furniture?)"),
        ("height: 2.5}", "hieght: 2.5}", "hieght",
         "rooms[0].hieght: unknown key 'hieght' (did you mean height?)"),
        ("colour: red, on: KITCHEN", "colr: red, on: KITCHEN", "colr",
         "objects[1].colr: unknown key or attribute 'colr' (did you mean color?)"),
        ("{id: BOB, position: [1, 1]}", "{id: BOB, position: [1, 1], fov: 90}", "fov:",
         "agents.humans[1].fov: unknown key 'fov' (did you mean fov_deg?)"),
        ("{move: ALICE, to: KITCHEN}", "{mvoe: ALICE, to: KITCHEN}", "mvoe",
         "events[1].mvoe: unknown key 'mvoe' (did you mean move?)"),
        ("{move: ALICE, to: KITCHEN}", "{move: ALICE, to: KITCHEN, by: BOB}", "by: BOB",
         "events[1].by: unknown key 'by' (expected one of move, to, yaw_deg)"),
        ("shape: {box: [1.2, 0.8, 0.75]}", "shape: {bx: [1.2, 0.8, 0.75]}", "bx",
         "furniture[0].shape.bx: unknown key 'bx' (did you mean box?)"),
        ("{open: false}}", "{opne: false}}", "opne",
         "furniture[2].container.opne: unknown key 'opne' (did you mean open?)"),
    ],
)
def test_unknown_keys_at_every_level(tmp_path, old, new, snippet, expected):
    text = edit(old, new)
    assert error(tmp_path, text) == f"{tmp_path / 's.yaml'}:{line(text, snippet)}: {expected}"


@pytest.mark.parametrize(
    ("old", "new", "snippet", "expected"),
    [
        ("ontology: flat\n", "", "name: test", "missing required key 'ontology'"),
        ("{id: KITCHEN, min: [0, 0], ", "{id: KITCHEN, ", "{id: KITCHEN,",
         "rooms[0]: missing required key 'min'"),
        ("  robot: {id: ROBOT, position: [3, 1]}\n", "", "agents:",
         "agents: missing required key 'robot'"),
        ("{id: RED_BALL, type: Ball, colour: red, in: TOY_BOX}", "{id: RED_BALL, type: Ball}",
         "RED_BALL", "objects[2]: missing its place: give one of on, in or position"),
        ("{id: KITCHEN_TABLE, type: Table,", "{type: Table,", "{type: Table",
         "furniture[0]: missing required key 'id'"),
        ("{id: KITCHEN_TABLE, type: Table, room: KITCHEN, position: [2, 2], shape: {box: [1.2, "
         "0.8, 0.75]}}", "{id: KITCHEN_TABLE, type: Table, room: KITCHEN, position: [2, 2]}",
         "KITCHEN_TABLE, type",
         "furniture[0]: missing required key 'shape' (or give Table a default under shapes:)"),
        ("{id: fetch-brown-book, user: ALICE, action: bring, object: BROWN_BOOK}",
         "{id: tidy, user: ALICE, action: move, object: BROWN_BOOK}", "tidy",
         "tasks[0]: missing required key 'to' (where to move the object)"),
        ("{id: RED_BOOK, type: Book,", "{id: PINK_BOOK,", "PINK_BOOK",
         "objects[1]: missing required key 'type'"),
    ],
)
def test_missing_required_keys(tmp_path, old, new, snippet, expected):
    text = edit(old, new)
    assert error(tmp_path, text) == f"{tmp_path / 's.yaml'}:{line(text, snippet)}: {expected}"


@pytest.mark.parametrize(
    ("old", "new", "snippet", "expected"),
    [
        ("position: [2, 2]", "position: [2, two]", "two",
         "furniture[0].position: expected a list of 2 numbers, got 'two' in the list"),
        ("position: [2, 2]", "position: 2", "position: 2,",
         "furniture[0].position: expected a list of 2 numbers, got 2 (a number)"),
        ("{id: ROBOT, position: [3, 1]}", "{id: ROBOT, position: [3, 1, 0]}", "ROBOT",
         "agents.robot.position: expected a list of 2 numbers, got a list of 3"),
        ("height: 2.5}", "height: tall}", "tall",
         "rooms[0].height: expected a number, got 'tall'"),
        ("{open: false}", "{open: maybe}", "maybe",
         "furniture[2].container.open: expected true or false, got 'maybe'"),
        ("yaw_deg: 90}", "yaw_deg: [90]}", "yaw_deg: [90]",
         "agents.humans[0].yaw_deg: expected a number, got a list of 1"),
        ("doors:\n  - {between: [KITCHEN, BEDROOM], at: [5, 1], width: 0.9}\n", "doors: KITCHEN\n",
         "doors:", "doors: expected a list, got 'KITCHEN'"),
        ("{id: ALICE, position: [7, 2], yaw_deg: 90}", "ALICE", "ALICE",
         "agents.humans[0]: expected an agent mapping {id, position, yaw_deg}, got 'ALICE'"),
        ("at: [5, 1], width: 0.9", "at: [5, 1], width: .nan", ".nan",
         "doors[0].width: expected a number, got .nan (a number)"),
    ],
)
def test_wrong_types(tmp_path, old, new, snippet, expected):
    text = edit(old, new)
    assert error(tmp_path, text) == f"{tmp_path / 's.yaml'}:{line(text, snippet)}: {expected}"


@pytest.mark.parametrize(
    ("old", "new", "snippet", "expected"),
    [
        ("{box: [1.2, 0.8, 0.75]}", "{box: [1.2, -0.8, 0.75]}", "-0.8",
         "furniture[0].shape.box: expected a list of 3 positive numbers, got [1.2, -0.8, 0.75]"),
        ("width: 0.9", "width: -0.9", "-0.9", "doors[0].width: expected a positive number, "
         "got -0.9"),
        ("{box: [0.6, 0.4, 0.4]}", "{cylinder: {radius: 0, height: 0.4}}", "radius: 0",
         "furniture[2].shape.cylinder.radius: expected a positive number, got 0"),
        ("min: [0, 0], max: [5, 4], height: 2.5", "min: [0, 0], max: [5, 4], height: 0",
         "height: 0", "rooms[0].height: expected a positive number, got 0"),
        ("{id: BOB, position: [1, 1]}", "{id: BOB, position: [1, 1], reach_m: -1}", "reach_m",
         "agents.humans[1].reach_m: expected a positive number, got -1"),
        ("max: [5, 4]", "max: [0, 4]", "max: [0, 4]",
         "rooms[0].max: max [0, 4] must be greater than min [0, 0] on both axes"),
        ("{id: BOB, position: [1, 1]}", "{id: BOB, position: [1, 1], fov_deg: 400}", "fov_deg",
         "agents.humans[1].fov_deg: a field of view is at most 360 degrees, got 400"),
    ],
)
def test_negative_sizes_and_bad_ranges(tmp_path, old, new, snippet, expected):
    text = edit(old, new)
    assert error(tmp_path, text) == f"{tmp_path / 's.yaml'}:{line(text, snippet)}: {expected}"


# ---------------------------------------------------------------- ids and references


@pytest.mark.parametrize(
    ("old", "new", "snippet", "expected"),
    [
        ("{id: RED_BOOK,", "{id: KITCHEN,", "{id: KITCHEN, type: Book",
         "objects[1].id: duplicate id 'KITCHEN' (already a room at rooms[0], line 4)"),
        ("{id: BOB, position", "{id: ALICE, position", "{id: ALICE, position: [1",
         "agents.humans[1].id: duplicate id 'ALICE' (already a human at agents.humans[0], "
         "line 19)"),
        ("{id: RED_BOOK,", "{id: 'RED BOOK',", "RED BOOK",
         "objects[1].id: invalid id 'RED BOOK': use letters, digits, '_' and '-', starting "
         "with a letter or '_'"),
        ("on: BEDSIDE_TABLE}", "on: BEDSIDE_TABEL}", "BEDSIDE_TABEL",
         "objects[0].on: unknown furniture 'BEDSIDE_TABEL' (did you mean BEDSIDE_TABLE?)"),
        ("room: BEDROOM, position: [8, 3]", "room: BEDRUM, position: [8, 3]", "BEDRUM",
         "furniture[1].room: unknown room 'BEDRUM' (did you mean BEDROOM?)"),
        ("in: TOY_BOX}", "in: TOYBOX}", "TOYBOX",
         "objects[2].in: unknown container 'TOYBOX' (did you mean TOY_BOX?)"),
        ("in: TOY_BOX}", "in: KITCHEN_TABLE}", "in: KITCHEN_TABLE",
         "objects[2].in: KITCHEN_TABLE (a Table) is not a container in the ontology: nothing "
         "can be in it"),
        ("on: KITCHEN_TABLE}", "on: TOY_BOX}", "on: TOY_BOX",
         "objects[1].on: TOY_BOX (a Box) is not a support in the ontology: nothing can be on it"),
        ("on: KITCHEN_TABLE}", "on: RED_BALL}", "on: RED_BALL",
         "objects[1].on: 'RED_BALL' is an object, not furniture"),
        ("{between: [KITCHEN, BEDROOM]", "{between: [KITCHEN, KICHEN]", "KICHEN",
         "doors[0].between[1]: unknown room 'KICHEN' (did you mean KITCHEN?)"),
        ("{between: [KITCHEN, BEDROOM]", "{between: [KITCHEN, KITCHEN]", "between",
         "doors[0].between: expected two different rooms, got KITCHEN twice"),
    ],
)
def test_ids_and_references(tmp_path, old, new, snippet, expected):
    text = edit(old, new)
    assert error(tmp_path, text) == f"{tmp_path / 's.yaml'}:{line(text, snippet)}: {expected}"


def test_every_reference_to_a_misspelt_id_is_reported_and_suggestions_follow_declarations(
        tmp_path):
    """Each reference to a misspelt id is reported, with the same suggestion; the ids behind a
    suggestion are those of the right kind, which needs the classes read after the ids."""
    text = edit("  - {id: RED_BALL, type: Ball, colour: red, in: TOY_BOX}",
                "  - {id: RED_BALL, type: Ball, colour: red, in: TOY_BOX}\n"
                "  - {id: BLUE_BALL, type: Ball, on: BEDSIDE_TABEL}\n"
                "  - {id: GREEN_BALL, type: Ball, in: BLUE_BALLL}")
    text = edit("on: BEDSIDE_TABLE}", "on: BEDSIDE_TABEL}", text)
    found = problems(tmp_path, text)
    assert [p.split(": ", 1)[1] for p in found] == [
        "objects[0].on: unknown furniture 'BEDSIDE_TABEL' (did you mean BEDSIDE_TABLE?)",
        "objects[3].on: unknown furniture 'BEDSIDE_TABEL' (did you mean BEDSIDE_TABLE?)",
        "objects[4].in: unknown container 'BLUE_BALLL'"]  # BLUE_BALL is close, but a Ball


def test_only_containers_hold_things(tmp_path):
    text = edit("{id: RED_BALL, type: Ball, colour: red, in: TOY_BOX}",
                "{id: RED_BALL, type: Ball, colour: red, in: RED_BALL}")
    assert error(tmp_path, text) == (
        f"{tmp_path / 's.yaml'}:{line(text, 'in: RED_BALL')}: objects[2].in: RED_BALL (a Ball) "
        "is not a container in the ontology: nothing can be in it")


# ---------------------------------------------------------------- the ontology


@pytest.mark.parametrize(
    ("old", "new", "snippet", "expected"),
    [
        ("{id: RED_BOOK, type: Book,", "{id: RED_BOOK, type: Bok,", "Bok",
         "objects[1].type: unknown object type 'Bok' (did you mean Book?)"),
        ("{id: KITCHEN_TABLE, type: Table,", "{id: KITCHEN_TABLE, type: Tabel,", "Tabel",
         "furniture[0].type: unknown furniture type 'Tabel' (did you mean Table?)"),
        ("{id: KITCHEN, min", "{id: KITCHEN, type: Kitchn, min", "Kitchn",
         "rooms[0].type: unknown room type 'Kitchn' (did you mean Kitchen?)"),
        ("{id: RED_BALL, type: Ball,", "{id: MY_TABLE, type: Table,", "MY_TABLE",
         "objects[2].type: Table is not a object class in the ontology (it is a support and "
         "furniture)"),
        ("colour: red, on: KITCHEN", "colour: rde, on: KITCHEN", "rde",
         "objects[1].colour: unknown colour 'rde' (did you mean red?)"),
        ("colour: red, on: KITCHEN", "colour: purple, on: KITCHEN", "purple",
         "objects[1].colour: unknown colour 'purple' (expected one of black, blue, brown, green, "
         "red, white, yellow)"),
        ("{id: BROWN_BOOK, type: Book, colour: brown,", "{id: BROWN_BOOK, type: Book, colour: "
         "red,", "colour: red, on: BEDSIDE",
         "objects[0].colour: red conflicts with the ontology, which gives BROWN_BOOK colour "
         "brown"),
        ("{id: BROWN_BOOK, type: Book,", "{id: BROWN_BOOK, type: Mug,", "Mug",
         "objects[0].type: type Mug conflicts with the ontology, which declares BROWN_BOOK a "
         "Book"),
        ("{id: RED_BALL, type: Ball,", "{id: SHELF, type: Ball,", "SHELF",
         "objects[2]: SHELF is declared in the ontology as a Shelf, not an object"),
        ("{open: false}}", "{open: false}}\n  - {id: LAMP, type: Table, position: [1, 3], "
         "shape: {box: [1, 1, 1]}, container: {open: true}}", "container: {open: true}",
         "furniture[3].container: Table is not a container class in the ontology (make it a "
         "subclass of bahis:Container to put things in it)"),
    ],
)
def test_classes_and_attributes_come_from_the_ontology(tmp_path, old, new, snippet, expected):
    text = edit(old, new)
    assert error(tmp_path, text) == f"{tmp_path / 's.yaml'}:{line(text, snippet)}: {expected}"


def test_ontology_errors_point_at_the_ontology_line(tmp_path):
    text = edit("ontology: flat", "ontology: flta")
    message = error(tmp_path, text)
    assert message.startswith(f"{tmp_path / 's.yaml'}:2: ontology: cannot load the ontology: ")
    assert "did you mean flat?" in message
    text = edit("ontology: flat", "ontology: domains/missing.ttl")
    assert error(tmp_path, text).startswith(
        f"{tmp_path / 's.yaml'}:2: ontology: cannot load the ontology: ")
    (tmp_path / "broken.ttl").write_text("this is not turtle")
    text = edit("ontology: flat", "ontology: broken.ttl")
    message = error(tmp_path, text)
    assert message.startswith(f"{tmp_path / 's.yaml'}:2: ontology: cannot load the ontology: ")
    assert "\n" not in message


def test_namespace(tmp_path):
    text = edit("ontology: flat", "ontology: flat\nnamespace: http://example.org/mine#")
    assert load_scenario(write(tmp_path, text)).namespace == "http://example.org/mine#"
    text = edit("ontology: flat", "ontology: flat\nnamespace: mine")
    assert error(tmp_path, text) == (
        f"{tmp_path / 's.yaml'}:3: namespace: 'mine' is not a namespace IRI (an absolute IRI "
        "ending in '#' or '/', e.g. http://example.org/flat#)")


# ---------------------------------------------------------------- geometry


@pytest.mark.parametrize(
    ("old", "new", "snippet", "expected"),
    [
        ("at: [5, 1]", "at: [3, 1]", "at: [3, 1]",
         "doors[0].at: [3, 1] is not on a wall shared by KITCHEN and BEDROOM"),
        ("room: KITCHEN, position: [2, 2]", "room: KITCHEN, position: [7, 2]", "[7, 2], shape",
         "furniture[0].position: [7, 2] is outside KITCHEN ([0, 0] to [5, 4])"),
        ("{id: ROBOT, position: [3, 1]}", "{id: ROBOT, position: [30, 1]}", "[30, 1]",
         "agents.robot.position: [30, 1] is not inside any room"),
        ("in: TOY_BOX}", "position: [20, 1, 0]}", "[20, 1, 0]",
         "objects[2].position: [20, 1, 0] is not inside any room"),
        ("width: 0.9}", "width: 0.9, height: 3}", "height: 3",
         "doors[0].height: 3 m is higher than the rooms (2.5 m)"),
        ("on: BEDSIDE_TABLE}", "on: BEDSIDE_TABLE, in: TOY_BOX}", "in: TOY_BOX}\n",
         "objects[0].in: give one of on, in or position, not both 'on' and 'in'"),
        ("in: TOY_BOX}", "in: TOY_BOX, offset: [0.1, 0]}", "offset",
         "objects[2].offset: an offset goes with on: (a shift from the support's centre)"),
    ],
)
def test_geometry_that_does_not_fit(tmp_path, old, new, snippet, expected):
    text = edit(old, new)
    assert error(tmp_path, text) == f"{tmp_path / 's.yaml'}:{line(text, snippet)}: {expected}"


@pytest.mark.parametrize(
    ("old", "new", "snippet", "expected"),
    [
        ("position: [8, 3], shape", "position: [6.2, 1.1], shape", "{id: TOY_BOX",
         "furniture[2].position: TOY_BOX overlaps BEDSIDE_TABLE (furniture[1], line 10) by "
         "0.3 m: furniture cannot interpenetrate"),
        ("room: KITCHEN, position: [2, 2]", "room: KITCHEN, position: [4.7, 2]", "[4.7, 2]",
         "furniture[0].position: KITCHEN_TABLE crosses a wall of KITCHEN: its footprint spans "
         "[4.1, 1.6] to [5.3, 2.4], the room [0, 0] to [5, 4]"),
        ("{id: BOB, position: [1, 1]}", "{id: BOB, position: [2.1, 2.1]}", "[2.1, 2.1]",
         "agents.humans[1].position: [2.1, 2.1] is inside KITCHEN_TABLE (furniture[0], line 9): "
         "an agent stands on the floor, beside furniture"),
        ("on: BEDSIDE_TABLE}", "on: BEDSIDE_TABLE, offset: [0.3, 0]}", "offset: [0.3",
         "objects[0].offset: [0.3, 0] puts BROWN_BOOK's centre off BEDSIDE_TABLE's top, so it "
         "would not be on it (keep the offset |dx| <= 0.25 and |dy| <= 0.2)"),
        ("colour: red, in: TOY_BOX}", "colour: red, in: TOY_BOX, shape: {box: [0.3, 0.3, 0.9]}}",
         "box: [0.3, 0.3, 0.9]",
         "objects[2].in: RED_BALL (0.9 m high) does not fit in TOY_BOX (0.4 m high): its centre "
         "would be above the top, so it would not be in it"),
        ("shape: {box: [1.2, 0.8, 0.75]}", "shape: {box: [1e200, 0.8, 0.75]}", "1e200",
         "furniture[0].shape.box: expected sizes and coordinates of at most 1000 m, got "
         "[1e+200, 0.8, 0.75] (a bound of bahis: LoaderConfig.max_length_m)"),
        ("{id: ROBOT, position: [3, 1]}", "{id: ROBOT, position: [3, 1], reach_m: 1e200}",
         "1e200", "agents.robot.reach_m: expected sizes and coordinates of at most 1000 m, got "
                  "1e200 (a bound of bahis: LoaderConfig.max_length_m)"),
    ],
    ids=["furniture-overlap", "furniture-wall", "agent-in-furniture", "offset-off-support",
         "too-big-for-container", "huge-furniture", "huge-reach"],
)
def test_geometry_a_person_would_see_is_wrong(tmp_path, old, new, snippet, expected):
    text = edit(old, new)
    assert problems(tmp_path, text) == [f"{tmp_path / 's.yaml'}:{line(text, snippet)}: "
                                        f"{expected}"]


def test_overlapping_rooms_are_reported_as_such_not_as_a_door_fault(tmp_path):
    text = edit("{id: BEDROOM, min: [5, 0]", "{id: BEDROOM, min: [4, 0]")
    assert problems(tmp_path, text) == [
        f"{tmp_path / 's.yaml'}:5: rooms[1]: BEDROOM overlaps KITCHEN (rooms[0], line 4): their "
        "floors share [4, 0] to [5, 4]; rooms may share a wall, not floor"]


def test_furniture_flush_with_walls_and_each_other_is_fine(tmp_path):
    """Touching is not overlapping: a table against the wall, a box against the table, a
    rotated table whose corners stay inside, an object at the very edge of its support."""
    text = edit("room: KITCHEN, position: [2, 2]", "room: KITCHEN, position: [4.4, 2]")
    text = edit("{open: false}}", "{open: false}}\n  - {id: SIDE, type: Table, room: KITCHEN, "
                "position: [3.5, 2], yaw_deg: 90, shape: {box: [0.8, 0.6, 0.7]}}", text)
    text = edit("on: BEDSIDE_TABLE}", "on: BEDSIDE_TABLE, offset: [0.25, -0.2]}", text)
    assert problems(tmp_path, text) == []


# ---------------------------------------------------------------- events, beliefs, tasks


@pytest.mark.parametrize(
    ("old", "new", "snippet", "expected"),
    [
        ("{look: ALICE, at: BEDSIDE_TABLE}", "{look: ALISE, at: BEDSIDE_TABLE}", "ALISE",
         "events[0].look: unknown agent 'ALISE' (did you mean ALICE?)"),
        ("{move: ALICE, to: KITCHEN}", "{move: ALICE, to: KITCHEN_TABLE}", "to: KITCHEN_TABLE",
         "events[1].to: 'KITCHEN_TABLE' is furniture, not a room"),
        ("{move: ALICE, to: KITCHEN}", "{move: ALICE, look: BOB, to: KITCHEN}", "look: BOB",
         "events[1]: one action per event, got move and look"),
        ("{move: ALICE, to: KITCHEN}", "{to: KITCHEN}", "{to: KITCHEN}",
         "events[1]: missing the action: one of move, look, place, swap, open, close, tell"),
        ("by: ROBOT}", "by: ROBTO}", "ROBTO",
         "events[2].by: unknown agent 'ROBTO' (did you mean ROBOT?)"),
        ("{swap: [BROWN_BOOK, RED_BOOK]", "{swap: [BROWN_BOOK, BROWN_BOOK]", "swap: [BROWN_BOOK, B",
         "events[2].swap: expected two different objects, got BROWN_BOOK twice"),
        ("{swap: [BROWN_BOOK, RED_BOOK]", "{swap: BROWN_BOOK", "swap: BROWN_BOOK",
         "events[2].swap: expected a list of two object ids, got 'BROWN_BOOK'"),
        ("{move: ALICE, to: KITCHEN}", "{tell: ROBOT, about: RED_BOOK}", "tell: ROBOT",
         "events[1].tell: 'ROBOT' is the robot, not a human"),
        ("{move: ALICE, to: KITCHEN}", "{tell: BOB, about: RED_BOK}", "RED_BOK",
         "events[1].about: unknown object 'RED_BOK' (did you mean RED_BOOK?)"),
        ("{move: ALICE, to: KITCHEN}", "{open: KITCHEN_TABLE}", "open: KITCHEN_TABLE",
         "events[1].open: KITCHEN_TABLE (a Table) is not a container in the ontology: nothing "
         "can be in it"),
        ("{move: ALICE, to: KITCHEN}", "{place: RED_BOOK, on: TOY_BOX, by: BOB}", "on: TOY_BOX, by",
         "events[1].on: TOY_BOX (a Box) is not a support in the ontology: nothing can be on it"),
        ("{move: ALICE, to: KITCHEN}", "{place: RED_BOOK, by: BOB}", "place: RED_BOOK, by",
         "events[1]: give one of on, in or at"),
        ("{move: ALICE, to: KITCHEN}", "{place: KITCHEN_TABLE, on: TOY_BOX}",
         "place: KITCHEN_TABLE", "events[1].place: 'KITCHEN_TABLE' is furniture, not an object"),
        ("{look: ALICE, at: BEDSIDE_TABLE}", "{look: ALICE, at: ALICE}", "at: ALICE",
         "events[0].at: ALICE cannot look at itself"),
    ],
)
def test_events(tmp_path, old, new, snippet, expected):
    text = edit(old, new)
    assert error(tmp_path, text) == f"{tmp_path / 's.yaml'}:{line(text, snippet)}: {expected}"


@pytest.mark.parametrize(
    ("beliefs", "snippet", "expected"),
    [
        ("{ALISE: {BROWN_BOOK: {isOn: BEDSIDE_TABLE}}}", "ALISE",
         "beliefs.ALISE: unknown human 'ALISE' (did you mean ALICE?)"),
        ("{ROBOT: {BROWN_BOOK: {isOn: BEDSIDE_TABLE}}}", "ROBOT: {",
         "beliefs.ROBOT: 'ROBOT' is the robot, not a human"),
        ("{ALICE: {BROWN_BOK: {isOn: BEDSIDE_TABLE}}}", "BROWN_BOK",
         "beliefs.ALICE.BROWN_BOK: unknown object 'BROWN_BOK' (did you mean BROWN_BOOK?)"),
        ("{ALICE: {BROWN_BOOK: {isOnn: BEDSIDE_TABLE}}}", "isOnn",
         "beliefs.ALICE.BROWN_BOOK.isOnn: unknown spatial relation 'isOnn' (did you mean isOn?)"),
        ("{ALICE: {BROWN_BOOK: {sees: BEDSIDE_TABLE}}}", "sees",
         "beliefs.ALICE.BROWN_BOOK.sees: sees is not a spatial relation (expected one of isIn, "
         "isNextTo, isOn)"),
        ("{ALICE: {BROWN_BOOK: {isOn: BEDSIDE_TABEL}}}", "BEDSIDE_TABEL",
         "beliefs.ALICE.BROWN_BOOK.isOn: unknown landmark 'BEDSIDE_TABEL' (did you mean "
         "BEDSIDE_TABLE?)"),
        ("{ALICE: {BROWN_BOOK: {isOn: [BEDSIDE_TABLE, KITCHEN_TABLE]}}}", "isOn",
         "beliefs.ALICE.BROWN_BOOK.isOn: isOn is functional: give one landmark, got 2"),
        ("{ALICE: {BROWN_BOOK: {isOn: KITCHEN}}}", "isOn",
         "beliefs.ALICE.BROWN_BOOK.isOn: KITCHEN (a Kitchen) cannot be the landmark of isOn: "
         "expected a Support"),
        ("{ALICE: {BROWN_BOOK: {}}}", "BROWN_BOOK",
         "beliefs.ALICE.BROWN_BOOK: expected at least one {relation: landmark}"),
        ("{ALICE: [BROWN_BOOK]}", "ALICE",
         "beliefs.ALICE: expected a mapping {OBJECT: {relation: landmark}}, got a list of 1"),
    ],
)
def test_beliefs(tmp_path, beliefs, snippet, expected):
    text = BASE + f"beliefs: {beliefs}\n"
    at = line(text, "beliefs:")
    assert error(tmp_path, text) == f"{tmp_path / 's.yaml'}:{at}: {expected}"
    assert snippet in beliefs


def test_beliefs_across_lines(tmp_path):
    text = BASE + "beliefs:\n  ALICE:\n    BROWN_BOOK: {isOn: BEDSIDE_TABLE}\n    RED_BOOK:\n" \
        "      isOn: TOY_BOX\n"
    assert error(tmp_path, text) == (
        f"{tmp_path / 's.yaml'}:{line(text, 'isOn: TOY_BOX')}: beliefs.ALICE.RED_BOOK.isOn: "
        "TOY_BOX (a Box) cannot be the landmark of isOn: expected a Support")


@pytest.mark.parametrize(
    ("old", "new", "snippet", "expected"),
    [
        ("action: bring", "action: fetch", "fetch",
         "tasks[0].action: unknown action 'fetch' (expected bring or move)"),
        ("action: bring, object: BROWN_BOOK}", "action: bring, object: BROWN_BOOK, to: "
         "KITCHEN_TABLE}", "to: KITCHEN_TABLE}",
         "tasks[0].to: bring takes the object to the user: use action: move to give a place"),
        ("user: ALICE, action: bring", "user: ROBOT, action: bring", "user: ROBOT",
         "tasks[0].user: 'ROBOT' is the robot, not a human"),
        ("object: BROWN_BOOK}", "object: BROWN_BOOK}\n  - {id: fetch-brown-book, user: BOB, "
         "action: bring, object: RED_BOOK}", "user: BOB",
         "tasks[1].id: duplicate task id 'fetch-brown-book' (first at line 26)"),
    ],
)
def test_tasks(tmp_path, old, new, snippet, expected):
    text = edit(old, new)
    assert error(tmp_path, text) == f"{tmp_path / 's.yaml'}:{line(text, snippet)}: {expected}"


# ---------------------------------------------------------------- all problems at once


def test_validate_lists_every_problem_in_file_order(tmp_path):
    text = edit("height: 2.5}", "hieght: 2.5}")
    text = edit("on: BEDSIDE_TABLE}", "on: BEDSIDE_TABEL}", text)
    text = edit("{id: RED_BOOK, type: Book,", "{id: RED_BOOK, type: Bok,", text)
    text = edit("by: ROBOT}", "by: ROBTO}", text)
    text = edit("action: bring", "action: fetch", text)
    found = validate_scenario(write(tmp_path, text))
    assert [(p.line, p.field) for p in found] == [
        (line(text, "hieght"), "rooms[0].hieght"),
        (line(text, "BEDSIDE_TABEL"), "objects[0].on"),
        (line(text, "Bok"), "objects[1].type"),
        (line(text, "ROBTO"), "events[2].by"),
        (line(text, "fetch"), "tasks[0].action"),
    ]
    assert all(p.file == str(tmp_path / "s.yaml") for p in found)
    with pytest.raises(ScenarioError) as caught:
        load_scenario(tmp_path / "s.yaml")
    assert caught.value.problem == found[0] and caught.value.problems == tuple(found)
    assert str(caught.value) == str(found[0])


def test_scenario_error_is_a_value_error_and_a_bahis_error(tmp_path):
    with pytest.raises(ValueError):
        load_scenario(write(tmp_path, "name: [\n"))
    with pytest.raises(BahisError) as caught:
        load_scenario(write(tmp_path, "name: x\n"))
    assert caught.value.line == 1 and caught.value.field == ""  # type: ignore[attr-defined]


def test_a_misspelt_section_is_still_read_so_its_ids_do_not_cascade(tmp_path):
    text = edit("furniture:", "furnitur:")
    found = problems(tmp_path, text)
    assert found == [f"{tmp_path / 's.yaml'}:{line(text, 'furnitur:')}: furnitur: unknown key "
                     "'furnitur' (did you mean furniture?)"]


def test_a_loaded_domain_can_be_shared_and_ontologies_listed(tmp_path, flat):
    path = write(tmp_path, BASE)
    assert load_scenario(path, domain=flat.domain).domain is flat.domain
    text = edit("ontology: flat", "ontology: [flat]")
    assert load_scenario(write(tmp_path, text)).domain.namespace == flat.domain.namespace


def test_yaml_1_1_booleans_stay_names_where_names_are_expected(tmp_path):
    text = edit("{id: BOB, position: [1, 1]}", "{id: NO, position: [1, 1]}")
    text = edit("user: ALICE, action: bring", "user: NO, action: bring", text)
    scenario = load_scenario(write(tmp_path, text))
    assert scenario.humans[1].id == "NO" and scenario.tasks[0].user == "NO"
