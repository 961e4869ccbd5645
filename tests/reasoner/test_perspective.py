"""Perspective taking against a real knowledge base: Sally-Anne, returning, withdrawal, telling."""

from __future__ import annotations

import numpy as np
import pytest
from reasoner_world import MARBLE, build, furniture, human, make_kb, robot, scene, thing

from reasoner import GeometryConfig
from reasoner.visibility import NO_BODY, RayBatch, Targets

CLASSES = {
    "BEDSIDE_TABLE": "BedsideTable", "KITCHEN_TABLE": "Table", "LIVING_ROOM_TABLE": "Table",
    "TOY_BOX": "Box", "BOX_B": "Box", "BLUE_BALL": "Ball", "BROWN_BOOK": "Book",
    "RED_BOOK": "Book", "SHELF": "Shelf",
}


def rows(kb, agent):
    """Her divergences as ``{(subject, property, side, value)}``, side "robot" or "agent": how
    the knowledge base pairs the values of a non-functional relation into rows is its own
    business (kb.divergence). Only the spatial relations the reasoner computes: what the
    ontology's rules derive from them (the flat's zones) is not the reasoner's business."""
    found = set()
    spatial = {r.name for r in kb.domain.spatial_relations}
    for d in kb.divergences(agent):
        if d.property not in spatial:
            continue
        if d.robot_value is not None:
            found.add((d.subject, d.property, "robot", d.robot_value))
        if d.agent_value is not None:
            found.add((d.subject, d.property, "agent", d.agent_value))
    return found


@pytest.fixture
def sally_anne(flat):
    bodies = [
        furniture("TOY_BOX", (0.4, 0.4, 0.3), (1.5, 1.0), "BEDROOM", container=False),
        furniture("BOX_B", (0.4, 0.4, 0.3), (2.5, 1.0), "BEDROOM", container=False),
        thing("BLUE_BALL", MARBLE),
    ]
    agents = [robot((6.0, 2.0), 0.0), human("SALLY", (2.0, 3.0), -90.0),
              human("ANNE", (2.4, 3.0), -90.0)]
    spec = scene(bodies, agents)
    kb = make_kb(flat, spec, CLASSES)
    r = build(spec, kb)
    r.place_on("BLUE_BALL", "TOY_BOX")  # on the lid, in view of both
    r.update(0, "start")
    return r, kb


def test_sally_anne_with_closed_boxes(sally_anne):
    r, kb = sally_anne
    assert kb.facts_about("SALLY", "BLUE_BALL") == [("isIn", "BEDROOM"), ("isOn", "TOY_BOX")]
    r.place_in("BLUE_BALL", "TOY_BOX")
    report = r.update(1, "Sally puts the marble in the box", {"SALLY": {"BLUE_BALL"}})
    assert report.perceived["SALLY"] == ("BLUE_BALL",)
    assert report.perceived["ANNE"] == ("BLUE_BALL",)  # she watched the box it was put in
    r.move_agent("SALLY", (6.0, 2.0), 0.0)
    r.update(2, "Sally leaves")
    r.place_in("BLUE_BALL", "BOX_B")
    report = r.update(3, "Anne moves the marble", {"ANNE": {"BLUE_BALL"}})
    assert report.perceived["SALLY"] == ()
    assert kb.facts_about(None, "BLUE_BALL") == [("isIn", "BEDROOM"), ("isIn", "BOX_B")]
    assert kb.facts_about("SALLY", "BLUE_BALL") == [("isIn", "BEDROOM"), ("isIn", "TOY_BOX")]
    assert rows(kb, "SALLY") == {("BLUE_BALL", "isIn", "robot", "BOX_B"),
                                 ("BLUE_BALL", "isIn", "agent", "TOY_BOX")}
    assert rows(kb, "ANNE") == set()
    # she comes back and looks at the closed box: no evidence against her belief
    r.move_agent("SALLY", (2.0, 3.0), -90.0)
    r.look_at("SALLY", "TOY_BOX")
    report = r.update(4, "Sally returns")
    assert r.can_see("SALLY", "TOY_BOX")
    assert report.withdrawn["SALLY"] == ()
    assert kb.facts_about("SALLY", "BLUE_BALL") == [("isIn", "BEDROOM"), ("isIn", "TOY_BOX")]
    # the box is opened: she sees the marble is not in it
    r.set_open("TOY_BOX", True)
    report = r.update(5, "Anne opens the toy box")
    assert report.withdrawn["SALLY"] == ("BLUE_BALL",)
    assert rows(kb, "SALLY") == {("BLUE_BALL", "isIn", "robot", "BOX_B"),
                                 ("BLUE_BALL", "isIn", "robot", "BEDROOM")}
    assert all(d.agent_value is None for d in kb.divergences("SALLY"))
    assert r.believed_pose("SALLY", "BLUE_BALL") is None
    # and when the other box is opened she sees where it is
    r.set_open("BOX_B", True)
    report = r.update(6, "Anne opens her box")
    assert report.perceived["SALLY"] == ("BLUE_BALL",)
    assert rows(kb, "SALLY") == set()


BEDSIDE = furniture("BEDSIDE_TABLE", (0.5, 0.4, 0.5), (1.0, 3.0), "BEDROOM")
DESK = furniture("LIVING_ROOM_TABLE", (1.0, 0.5, 0.7), (3.0, 0.6), "BEDROOM")
KITCHEN_TABLE = furniture("KITCHEN_TABLE", (1.2, 0.8, 0.75), (6.0, 2.0), "KITCHEN")


@pytest.fixture
def books(flat):
    bodies = [BEDSIDE, DESK, KITCHEN_TABLE, thing("BROWN_BOOK"), thing("RED_BOOK")]
    agents = [robot((3.5, 3.5), 180.0), human("ALICE", (2.0, 2.5), 150.0),
              human("BOB", (6.0, 0.8), 90.0)]
    spec = scene(bodies, agents)
    kb = make_kb(flat, spec, CLASSES)
    r = build(spec, kb)
    r.place_on("BROWN_BOOK", "BEDSIDE_TABLE")
    r.place_on("RED_BOOK", "KITCHEN_TABLE")
    r.update(0, "start")
    return r, kb


def test_each_human_perceives_what_she_sees(books):
    r, kb = books
    assert kb.facts_about("ALICE", "BROWN_BOOK") == [("isIn", "BEDROOM"),
                                                     ("isOn", "BEDSIDE_TABLE")]
    assert kb.facts_about("ALICE", "RED_BOOK") == []
    assert "RED_BOOK" not in kb.known_subjects("ALICE")
    assert kb.facts_about("BOB", "RED_BOOK") == [("isIn", "KITCHEN"), ("isOn", "KITCHEN_TABLE")]
    assert kb.divergences() == []
    robot_view = kb.facts_about(None, "ALICE")
    assert ("sees", "BROWN_BOOK") in robot_view and ("isIn", "BEDROOM") in robot_view
    assert kb.provenance("ALICE", "BROWN_BOOK")[0].how == "perceived"


def test_returning_human_sees_the_new_position(books):
    r, kb = books
    r.move_agent("ALICE", (6.0, 3.6), 0.0)  # to the kitchen, facing the wall
    r.update(1, "Alice leaves")
    r.place_on("BROWN_BOOK", "LIVING_ROOM_TABLE")
    report = r.update(2, "the robot moves the book")
    assert report.robot_changed[0] == "BROWN_BOOK"
    assert rows(kb, "ALICE") == {("BROWN_BOOK", "isOn", "robot", "LIVING_ROOM_TABLE"),
                                 ("BROWN_BOOK", "isOn", "agent", "BEDSIDE_TABLE")}
    r.move_agent("ALICE", (2.0, 2.0))
    r.look_at("ALICE", "LIVING_ROOM_TABLE")  # she sees the desk, not the bedside table
    report = r.update(3, "Alice comes back")
    assert not r.can_see("ALICE", "BEDSIDE_TABLE")
    assert "BROWN_BOOK" in report.perceived["ALICE"]  # (and RED_BOOK, through the door)
    assert rows(kb, "ALICE") == set()
    assert kb.facts_about("ALICE", "BROWN_BOOK") == kb.facts_about(None, "BROWN_BOOK")


def test_seeing_the_old_place_empty_withdraws_the_belief(books):
    r, kb = books
    r.look_at("ALICE", (0.0, 0.0, 1.0))  # she turns away
    r.update(1, "Alice looks away")
    assert not r.can_see("ALICE", "BEDSIDE_TABLE")
    r.place_on("BROWN_BOOK", "KITCHEN_TABLE", (-0.3, 0.0))
    report = r.update(2, "the robot takes the book to the kitchen", {"ROBOT": {"BROWN_BOOK"}})
    assert report.withdrawn["ALICE"] == () and report.perceived["ALICE"] == ()
    assert report.perceived["BOB"] == ("BROWN_BOOK", "RED_BOOK")  # the book, and its new neighbour
    r.look_at("ALICE", "BEDSIDE_TABLE")
    report = r.update(3, "Alice looks at the bedside table")
    assert report.withdrawn["ALICE"] == ("BROWN_BOOK",)
    divergences = [d.as_dict() for d in kb.divergences("ALICE")]
    assert {"agent": "ALICE", "subject": "BROWN_BOOK", "property": "isOn",
            "robot_value": "KITCHEN_TABLE", "agent_value": None} in divergences
    assert [rec.how for rec in kb.provenance("ALICE", "BROWN_BOOK")] == ["perceived", "withdrawn"]
    assert r.update(4, "nothing changed").changed is False


def test_a_told_belief_stays_consistent_with_the_geometry(books):
    r, kb = books
    r.move_agent("ALICE", (2.0, 2.0), -90.0)  # facing away from the bedside table
    r.update(1, "Alice turns away")
    r.place_on("BROWN_BOOK", "KITCHEN_TABLE", (-0.3, 0.0))
    r.update(2, "the robot moves the book")
    assert rows(kb, "ALICE")
    kb.inform("ALICE", "BROWN_BOOK", step=3, cause="the robot tells Alice")
    assert rows(kb, "ALICE") == set()
    assert r.believed_pose("ALICE", "BROWN_BOOK") == r.pose_of("BROWN_BOOK")  # at once
    report = r.update(3, "after telling")
    assert report.perceived["ALICE"] == () and report.withdrawn["ALICE"] == ()
    assert [rec.how for rec in kb.provenance("ALICE", "BROWN_BOOK")] == ["perceived", "told"]
    assert r.believed_pose("ALICE", "BROWN_BOOK") == r.pose_of("BROWN_BOOK")
    r.look_at("ALICE", "BEDSIDE_TABLE")  # the old place is empty, as she was told
    report = r.update(4, "Alice looks at the bedside table")
    assert report.withdrawn["ALICE"] == ()
    r.move_agent("ALICE", (5.0, 1.0))
    r.look_at("ALICE", "BROWN_BOOK")
    report = r.update(5, "Alice goes to the kitchen")
    assert r.can_see("ALICE", "BROWN_BOOK") and report.withdrawn["ALICE"] == ()
    assert rows(kb, "ALICE") == set()
    assert kb.facts_about("ALICE", "BROWN_BOOK") == kb.facts_about(None, "BROWN_BOOK")
    assert [rec.how for rec in kb.provenance("ALICE", "BROWN_BOOK")][:2] == ["perceived", "told"]


def test_what_she_perceives_after_being_told_replaces_what_she_was_told(books):
    """Told where the book is, she then watches it being put back where she first believed it
    before the next update (the robot hands her what it has just told her about): her graph
    says what she saw, not what she was told."""
    r, kb = books
    r.move_agent("ALICE", (2.0, 2.0), -90.0)  # facing away from the bedside table
    r.place_on("BROWN_BOOK", "KITCHEN_TABLE", (-0.3, 0.0))
    r.update(1, "the robot moves the book while she looks away")
    kb.inform("ALICE", "BROWN_BOOK", step=2, cause="the robot tells Alice")
    assert kb.facts_about("ALICE", "BROWN_BOOK") == kb.facts_about(None, "BROWN_BOOK")
    r.look_at("ALICE", "BEDSIDE_TABLE")
    r.place_on("BROWN_BOOK", "BEDSIDE_TABLE")
    report = r.update(2, "the robot puts the book back in front of her")
    assert report.perceived["ALICE"] == ("BROWN_BOOK",)
    assert kb.facts_about("ALICE", "BROWN_BOOK") == [("isIn", "BEDROOM"),
                                                     ("isOn", "BEDSIDE_TABLE")]
    assert rows(kb, "ALICE") == set()
    assert [rec.how for rec in kb.provenance("ALICE", "BROWN_BOOK")][-2:] == [
        "told", "perceived"]


def test_she_believes_what_she_was_told_not_where_it_went_unseen_afterwards(books):
    """Told where the book is, she does not see it moved elsewhere before the next update: she
    believes the told place, and seeing that place empty later withdraws her belief."""
    r, kb = books
    r.move_agent("ALICE", (2.0, 2.0), -90.0)
    r.place_on("BROWN_BOOK", "KITCHEN_TABLE", (-0.3, 0.0))
    r.update(1, "the robot moves the book while she looks away")
    told_pose = r.pose_of("BROWN_BOOK")
    kb.inform("ALICE", "BROWN_BOOK", step=2, cause="the robot tells Alice")
    r.place_on("BROWN_BOOK", "BEDSIDE_TABLE")  # behind her
    report = r.update(2, "the robot takes the book back to the bedroom")
    assert report.perceived["ALICE"] == ()
    assert r.believed_pose("ALICE", "BROWN_BOOK") == told_pose
    assert ("isOn", "KITCHEN_TABLE") in kb.facts_about("ALICE", "BROWN_BOOK")
    r.look_at("ALICE", "KITCHEN_TABLE")
    report = r.update(3, "she looks at the kitchen table")
    assert report.withdrawn["ALICE"] == ("BROWN_BOOK",)


def test_injected_belief_is_kept_until_seen_otherwise(books):
    r, kb = books
    r.look_at("ALICE", (0.0, 0.0, 1.0))
    pose = r.pose_on("RED_BOOK", "BEDSIDE_TABLE", (0.1, 0.0))
    facts = r.believe_pose("ALICE", "RED_BOOK", pose.xyz, pose.yaw_deg, step=1,
                           cause="scenario beliefs")
    assert ("isOn", "BEDSIDE_TABLE") in facts
    assert ("isNextTo", "BROWN_BOOK") in facts
    assert ("BROWN_BOOK", "isNextTo", "agent", "RED_BOOK") in rows(kb, "ALICE")
    assert {("RED_BOOK", "isOn", "robot", "KITCHEN_TABLE"),
            ("RED_BOOK", "isOn", "agent", "BEDSIDE_TABLE")} <= rows(kb, "ALICE")
    assert kb.provenance("ALICE", "RED_BOOK")[-1].how == "injected"
    report = r.update(1, "nothing she can see")
    assert report.withdrawn["ALICE"] == ()
    r.look_at("ALICE", "BEDSIDE_TABLE")
    report = r.update(2, "Alice looks at the bedside table")
    assert report.withdrawn["ALICE"] == ("RED_BOOK",)
    assert rows(kb, "ALICE") == {("RED_BOOK", "isOn", "robot", "KITCHEN_TABLE"),
                                 ("RED_BOOK", "isIn", "robot", "KITCHEN")}


def test_updates_write_only_what_changed(books):
    r, kb = books
    assert r.update(1, "again").changed is False
    r.move_agent("BOB", (6.0, 0.7))  # a step: still sees and reaches the same
    report = r.update(2, "Bob steps back")
    assert report.robot_changed == () and report.perceived == {"ALICE": (), "BOB": ()}
    r.set_pose("RED_BOOK", r.pose_of("RED_BOOK").xyz)  # put back where it was
    assert r.update(3, "nothing moved really").robot_changed == ()


def test_python_backend_gives_the_same_beliefs(flat):
    def play(backend):
        bodies = [BEDSIDE, DESK, KITCHEN_TABLE, thing("BROWN_BOOK"), thing("RED_BOOK")]
        spec = scene(bodies, [robot(), human("ALICE", (2.0, 2.5), 150.0),
                              human("BOB", (6.0, 0.8), 90.0)])
        kb = make_kb(flat, spec, CLASSES)
        r = build(spec, kb, GeometryConfig(ray_backend=backend))
        r.place_on("BROWN_BOOK", "BEDSIDE_TABLE")
        r.place_on("RED_BOOK", "KITCHEN_TABLE")
        r.update(0, "start")
        r.move_agent("ALICE", (3.0, 2.0), 0.0)
        r.update(1, "Alice goes to the door")
        r.place_on("BROWN_BOOK", "KITCHEN_TABLE", (-0.4, 0.0))
        r.place_on("RED_BOOK", "BEDSIDE_TABLE")
        r.update(2, "swap")
        return kb.facts(), [d.as_dict() for d in kb.divergences()]

    assert play("embree") == play("python")


def test_the_flat_swap_watched_by_bob_and_missed_by_alice(books):
    """Alice saw the brown book and left; the robot swaps the books while Bob watches the kitchen
    table (he sees the red book taken away and the brown one arrive): Alice alone diverges."""
    r, kb = books
    r.move_agent("ALICE", (6.0, 3.6), 0.0)
    r.update(1, "Alice goes to the kitchen corner, facing the wall")
    assert not r.can_see("ALICE", "KITCHEN_TABLE")
    assert r.can_see("BOB", "RED_BOOK") and not r.can_see("BOB", "BEDSIDE_TABLE")
    r.swap("BROWN_BOOK", "RED_BOOK")
    report = r.update(2, "the robot swaps the books", {"ROBOT": {"BROWN_BOOK", "RED_BOOK"}})
    assert report.perceived["BOB"] == ("BROWN_BOOK", "RED_BOOK")
    assert rows(kb, "BOB") == set()
    assert rows(kb, "ALICE") == {("BROWN_BOOK", "isOn", "robot", "KITCHEN_TABLE"),
                                 ("BROWN_BOOK", "isOn", "agent", "BEDSIDE_TABLE"),
                                 ("BROWN_BOOK", "isIn", "robot", "KITCHEN"),
                                 ("BROWN_BOOK", "isIn", "agent", "BEDROOM")}
    r.move_agent("ALICE", (2.5, 2.0), -90.0)  # back, facing neither table
    r.update(3, "Alice comes back")
    assert not r.can_see("ALICE", "BEDSIDE_TABLE") and not r.can_see("ALICE", "KITCHEN_TABLE")
    assert ("BROWN_BOOK", "isOn", "agent", "BEDSIDE_TABLE") in rows(kb, "ALICE")
    assert "RED_BOOK" not in kb.known_subjects("ALICE")


def _line_of_sight_to_belief(r, human, obj) -> bool:
    """Whether enough of the place ``human`` believes ``obj`` to be is in her view and not
    occluded in the true scene (the ray test alone, before the container rules)."""
    sight, config = r._state.sight, r.config
    i = r.bodies.index(obj)
    place = Targets(r._state.worlds[human].pose[[i]], r.layout.half[[i]], np.array([NO_BODY]))
    batch = RayBatch(sight.unit, config.sample_shrink, config.occlusion_epsilon_m,
                     config.visible_fraction)
    batch.add(r._state.agents[human].viewer(), place)
    return bool(batch.cast(sight.caster)[0][0])


def test_a_closed_box_is_no_evidence_even_when_a_line_of_sight_reaches_inside():
    """The book lies in a box that fits it closely: its lid and walls are within the occlusion
    tolerance of the book's box, so rays reach the believed place. Closed, the box still hides
    the place: no withdrawal; open and empty, she sees the book is not there."""
    box = furniture("TOY_BOX", (0.22, 0.17, 0.055), (2.0, 2.0), "BEDROOM", container=False)
    bodies = [box, KITCHEN_TABLE, thing("BROWN_BOOK")]
    r = build(scene(bodies, [human("SALLY", (2.0, 2.6), -90.0)], door=False))
    r.place_on("BROWN_BOOK", "KITCHEN_TABLE")  # truly in the kitchen, out of her sight
    r.update(0, "start")
    pose = r.pose_in("BROWN_BOOK", "TOY_BOX")
    r.believe_pose("SALLY", "BROWN_BOOK", pose.xyz, pose.yaw_deg, step=1, cause="injected")
    r.look_at("SALLY", "TOY_BOX")
    report = r.update(2, "Sally looks at the closed box")
    assert r.can_see("SALLY", "TOY_BOX") and not r.is_open("TOY_BOX")
    assert _line_of_sight_to_belief(r, "SALLY", "BROWN_BOOK")
    assert report.withdrawn["SALLY"] == ()
    assert r.believed_relations("SALLY", "BROWN_BOOK") == [("isIn", "BEDROOM"),
                                                           ("isIn", "TOY_BOX")]
    r.set_open("TOY_BOX", True)
    report = r.update(3, "the box is opened")
    assert report.withdrawn["SALLY"] == ("BROWN_BOOK",)
    assert r.believed_pose("SALLY", "BROWN_BOOK") is None
