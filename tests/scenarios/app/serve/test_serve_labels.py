"""The page's plan reads like ``bahis render``'s: the server places every label with render's
rules (no label on another, none on an agent, none cut off at the edge), every human has her
own colour, and both drawings label the same things in the same colours."""

from __future__ import annotations

import itertools
from pathlib import Path

import matplotlib.pyplot as plt
import pytest

from scenarios.app.layout import Box
from scenarios.app.render import draw_floor_plan
from scenarios.app.serve.plan import plan_frame, world_json
from scenarios.world.situation import Situation, load_scenario

KITCHEN = Path(__file__).resolve().parents[4] / "examples" / "kitchen.yaml"


@pytest.fixture(scope="module")
def flat(flat_scenario):
    situation = Situation(flat_scenario)
    situation.play()
    return situation


def _boxes(world):
    return [(label["kind"], label["of"], Box(*label["box"])) for label in world["labels"]]


def _check_readable(situation, world):
    boxes = _boxes(world)
    overlapping = [(a[1], b[1]) for a, b in itertools.combinations(boxes, 2)
                   if a[2].overlaps(b[2])]
    assert overlapping == []
    frame = plan_frame(situation)
    cut = [of for _, of, box in boxes
           if not (frame.x0 <= box.x0 and box.x1 <= frame.x1 and frame.y0 <= box.y0
                   and box.y1 <= frame.y1)]
    assert cut == []
    on_agents = [(of, agent["id"]) for _, of, box in boxes for agent in world["agents"]
                 if box.overlaps(Box(agent["position"][0] - 0.2, agent["position"][1] - 0.2,
                                     agent["position"][0] + 0.2, agent["position"][1] + 0.2))]
    assert on_agents == []
    labelled = {(kind, of) for kind, of, _ in boxes}
    for kind, things in (("room", world["rooms"]), ("furniture", world["furniture"]),
                         ("object", world["objects"]), ("agent", world["agents"])):
        assert {(kind, t["id"]) for t in things} <= labelled, kind


def test_no_label_covers_another_in_the_flat_where_robot_and_alice_stand_together(flat):
    robot, alice = (flat.reasoner.agent_pose(a) for a in ("ROBOT", "ALICE"))
    assert abs(robot.x - alice.x) < 0.6 and abs(robot.y - alice.y) < 0.6  # side by side
    world = world_json(flat, "ALICE")
    _check_readable(flat, world)
    beliefs = [label for label in world["labels"] if label["kind"] == "belief"]
    assert [b["of"] for b in beliefs] == ["BROWN_BOOK"]
    assert beliefs[0]["text"] == "ALICE believes: BROWN_BOOK"
    assert not [label for label in world_json(flat)["labels"] if label["kind"] == "belief"]


def test_no_label_covers_another_in_the_kitchen():
    situation = Situation(load_scenario(KITCHEN))
    world = world_json(situation)
    _check_readable(situation, world)
    # a steel cup has no colour word: grey, in a form CSS reads (not matplotlib's "0.55")
    colours = {o["id"]: o["colour"] for o in world["objects"]}
    assert colours["STEEL_CUP"] == "#8c8c8c" and colours["BLUE_CUP"] == "blue"


def test_every_human_her_own_colour_and_the_same_labels_as_render(flat):
    world = world_json(flat, "ALICE")
    colours = {agent["id"]: agent["colour"] for agent in world["agents"]}
    assert len(set(colours.values())) == len(colours) == 3  # BOB is not ALICE's colour
    drawn = draw_floor_plan(flat, agent="ALICE")
    try:
        assert drawn.colours == colours
        assert [text for text, _ in drawn.labels] == [label["text"]
                                                       for label in world["labels"]]
    finally:
        plt.close(drawn.figure)
    alice = next(label for label in world["labels"] if label["of"] == "ALICE")
    belief = next(label for label in world["labels"] if label["kind"] == "belief")
    assert alice["colour"] == belief["colour"] == colours["ALICE"]


def test_a_label_moved_away_from_its_object_has_a_leader_to_it(flat):
    world = world_json(flat)
    where = {o["id"]: o["position"][:2] for o in world["objects"]}
    led = [label for label in world["labels"] if label["leader"] is not None]
    assert led  # the flat's small objects crowd their furniture: some labels must move
    for label in led:
        start, end = label["leader"]
        box = Box(*label["box"]).padded(1e-3)
        assert label["kind"] == "object" and start == pytest.approx(where[label["of"]])
        assert box.x0 <= end[0] <= box.x1 and box.y0 <= end[1] <= box.y1
