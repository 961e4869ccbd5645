"""isOn / isIn / isNextTo from geometry, their thresholds, and incremental recomputation."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from reasoner_world import BOOK, MARBLE, build, furniture, human, scene, thing

from reasoner import GeometryConfig, ReasonerError, Shape, grid
from reasoner.facts import FactModel

TABLE = furniture("KITCHEN_TABLE", (1.2, 0.8, 0.75), (6.0, 2.0), "KITCHEN")
BEDSIDE = furniture("BEDSIDE_TABLE", (0.5, 0.4, 0.5), (1.0, 3.0), "BEDROOM")


def reasoner(*bodies, config=None):
    return build(scene([TABLE, BEDSIDE, *bodies], [human("ALICE", (2.0, 2.0))]), config=config)


def test_object_on_a_table_is_on_it_and_in_its_room():
    r = reasoner(thing("BROWN_BOOK"))
    pose = r.place_on("BROWN_BOOK", "KITCHEN_TABLE", offset_xy=(0.3, -0.1))
    assert (pose.x, pose.y, pose.z) == pytest.approx((6.3, 1.9, 0.75))
    assert r.relations_of("BROWN_BOOK") == [("isIn", "KITCHEN"), ("isOn", "KITCHEN_TABLE")]
    assert r.relations_of("KITCHEN_TABLE") == [("isIn", "KITCHEN")]


@pytest.mark.parametrize(("gap", "tolerance", "on"), [
    (0.04, 0.05, True), (0.06, 0.05, False), (0.06, 0.1, True), (-0.04, 0.05, True),
])
def test_is_on_tolerance_on_the_vertical_gap(gap, tolerance, on):
    r = reasoner(thing("BROWN_BOOK"), config=GeometryConfig(on_tolerance_m=tolerance))
    r.set_pose("BROWN_BOOK", (6.0, 2.0, 0.75 + gap))
    assert (("isOn", "KITCHEN_TABLE") in r.relations_of("BROWN_BOOK")) is on


def test_is_on_needs_the_centre_over_the_footprint():
    r = reasoner(thing("BROWN_BOOK"))
    r.place_on("BROWN_BOOK", "KITCHEN_TABLE", offset_xy=(0.59, 0.0))
    assert ("isOn", "KITCHEN_TABLE") in r.relations_of("BROWN_BOOK")
    r.place_on("BROWN_BOOK", "KITCHEN_TABLE", offset_xy=(0.61, 0.0))  # centre past the edge
    assert ("isOn", "KITCHEN_TABLE") not in r.relations_of("BROWN_BOOK")


def test_footprint_follows_the_support_yaw():
    turned = furniture("KITCHEN_TABLE", (1.2, 0.8, 0.75), (6.0, 2.0), "KITCHEN", yaw=90.0)
    r = build(scene([turned, thing("BROWN_BOOK")], []))
    r.set_pose("BROWN_BOOK", (6.0, 2.55, 0.75))  # 0.55 along the table's long side, now y
    assert ("isOn", "KITCHEN_TABLE") in r.relations_of("BROWN_BOOK")
    r.set_pose("BROWN_BOOK", (6.55, 2.0, 0.75))  # past the short half-side, now along x
    assert ("isOn", "KITCHEN_TABLE") not in r.relations_of("BROWN_BOOK")


def test_stacked_objects_rest_on_each_other():
    r = reasoner(thing("BROWN_BOOK"), thing("RED_BOOK"))
    r.place_on("BROWN_BOOK", "KITCHEN_TABLE")
    r.place_on("RED_BOOK", "BROWN_BOOK")
    assert r.relations_of("RED_BOOK") == [("isIn", "KITCHEN"), ("isOn", "BROWN_BOOK")]
    assert ("isOn", "KITCHEN_TABLE") in r.relations_of("BROWN_BOOK")
    assert ("isNextTo", "BROWN_BOOK") not in r.relations_of("RED_BOOK")


def test_in_a_container_and_in_the_room():
    box = furniture("TOY_BOX", (0.5, 0.4, 0.4), (2.0, 1.0), "BEDROOM", container=False)
    r = build(scene([box, thing("BLUE_BALL", MARBLE)], []))
    r.place_in("BLUE_BALL", "TOY_BOX")
    assert r.relations_of("BLUE_BALL") == [("isIn", "BEDROOM"), ("isIn", "TOY_BOX")]
    r.place_on("BLUE_BALL", "TOY_BOX")  # on the lid: on it, not in it
    assert r.relations_of("BLUE_BALL") == [("isIn", "BEDROOM"), ("isOn", "TOY_BOX")]


def test_innermost_container_when_nested():
    big = furniture("KITCHEN_CUPBOARD", (1.0, 0.6, 1.0), (6.0, 3.0), "KITCHEN", container=True)
    small = thing("TOY_BOX", Shape.box((0.3, 0.3, 0.2)), container=True)
    r = build(scene([big, small, thing("BLUE_BALL", MARBLE)], []))
    r.place_in("TOY_BOX", "KITCHEN_CUPBOARD")
    r.place_in("BLUE_BALL", "TOY_BOX")
    assert r.relations_of("BLUE_BALL") == [("isIn", "KITCHEN"), ("isIn", "TOY_BOX")]
    assert r.relations_of("TOY_BOX") == [("isIn", "KITCHEN"), ("isIn", "KITCHEN_CUPBOARD")]


def test_next_to_is_symmetric_and_size_relative():
    mug = Shape.cylinder(0.04, 0.1)
    r = reasoner(thing("BROWN_BOOK"), thing("RED_BOOK"), thing("BLUE_MUG", mug),
                 thing("WHITE_MUG", mug))
    r.place_on("BROWN_BOOK", "KITCHEN_TABLE", (-0.4, 0.0))
    r.place_on("RED_BOOK", "KITCHEN_TABLE", (-0.1, 0.0))  # 0.3 m apart: books are 0.2 m wide
    r.place_on("BLUE_MUG", "KITCHEN_TABLE", (0.3, 0.2))
    r.place_on("WHITE_MUG", "KITCHEN_TABLE", (0.3, -0.1))  # 0.3 m apart: mugs are 0.08 m wide
    assert ("isNextTo", "RED_BOOK") in r.relations_of("BROWN_BOOK")
    assert ("isNextTo", "BROWN_BOOK") in r.relations_of("RED_BOOK")
    assert ("isNextTo", "WHITE_MUG") not in r.relations_of("BLUE_MUG")
    r.place_on("RED_BOOK", "KITCHEN_TABLE", (0.45, 0.0))
    assert ("isNextTo", "RED_BOOK") not in r.relations_of("BROWN_BOOK")
    assert ("isNextTo", "BROWN_BOOK") not in r.relations_of("RED_BOOK")


def test_next_to_needs_the_same_level_room_and_container():
    box = furniture("TOY_BOX", (0.3, 0.3, 0.3), (3.6, 2.0), "BEDROOM", container=True)
    r = reasoner(thing("BROWN_BOOK"), thing("RED_BOOK"), thing("BLUE_BALL", MARBLE), box)
    r.set_pose("BROWN_BOOK", (3.9, 2.0, 0.0))  # on the bedroom floor
    r.set_pose("RED_BOOK", (4.15, 2.0, 0.0))  # on the kitchen floor, 0.25 m away
    assert ("isNextTo", "RED_BOOK") not in r.relations_of("BROWN_BOOK")
    r.set_pose("RED_BOOK", (3.9, 2.3, 0.3))  # same room, 0.3 m higher
    assert ("isNextTo", "RED_BOOK") not in r.relations_of("BROWN_BOOK")
    r.place_in("BLUE_BALL", "TOY_BOX")  # bottom at 0.005, 0.3 m away, but in a box
    assert ("isNextTo", "BLUE_BALL") not in r.relations_of("BROWN_BOOK")
    assert ("isNextTo", "TOY_BOX") in r.relations_of("BROWN_BOOK")  # furniture as neighbour
    assert r.relations_of("TOY_BOX") == [("isIn", "BEDROOM")]  # furniture: only its room


def test_contents_move_with_their_support_or_container():
    tray = thing("BLUE_BOOK", Shape.box((0.4, 0.3, 0.03)))
    r = reasoner(tray, thing("BLUE_MUG", Shape.cylinder(0.04, 0.1)))
    r.place_on("BLUE_BOOK", "KITCHEN_TABLE")
    r.place_on("BLUE_MUG", "BLUE_BOOK", (0.1, 0.0))
    r.update(0, "start")  # before the first update, placing is setting up: nothing is carried
    r.place_on("BLUE_BOOK", "BEDSIDE_TABLE")
    assert r.relations_of("BLUE_MUG") == [("isIn", "BEDROOM"), ("isOn", "BLUE_BOOK")]
    assert r.pose_of("BLUE_MUG").x == pytest.approx(1.1)


def test_furniture_does_not_move_and_unknown_names_suggest():
    r = reasoner(thing("BROWN_BOOK"))
    with pytest.raises(ReasonerError, match="furniture"):
        r.set_pose("KITCHEN_TABLE", (1, 1, 0))
    with pytest.raises(KeyError, match="did you mean BROWN_BOOK"):
        r.relations_of("BROWN_BOK")
    with pytest.raises(ReasonerError, match="not a container"):
        r.place_in("BROWN_BOOK", "KITCHEN_TABLE")


def test_incremental_facts_equal_a_full_recomputation():
    rng = np.random.default_rng(7)
    tables = [furniture(f"T{i}", (1.0, 0.6, 0.7), (1.0 + 2 * (i % 3), 1.0 + 2 * (i // 3)),
                        "BEDROOM" if i % 3 == 0 else "KITCHEN") for i in range(6)]
    books = [thing(f"B{i}", BOOK) for i in range(30)]
    r = build(scene([*tables, *books], []))
    for step in range(40):
        for i in rng.choice(30, size=3, replace=False):
            support = f"T{rng.integers(6)}" if rng.random() < 0.7 else f"B{rng.integers(30)}"
            if support != f"B{i}":
                r.place_on(f"B{i}", support, tuple(rng.uniform(-0.3, 0.3, 2)))
        if step % 5 == 0:
            incremental = [r.relations_of(name) for name in r.bodies]
            fresh = FactModel(r.layout, r.config)
            fresh.refresh(r._state.pose, np.ones(len(r.bodies), dtype=bool))
            assert incremental == [list(f) for f in fresh.facts]


def test_swap_exchanges_places_and_keeps_what_rests_on_them():
    mug = thing("BLUE_MUG", Shape.cylinder(0.04, 0.1))
    r = reasoner(thing("BROWN_BOOK"), thing("RED_BOOK"), mug)
    r.place_on("BROWN_BOOK", "BEDSIDE_TABLE")
    r.place_on("RED_BOOK", "KITCHEN_TABLE")
    r.place_on("BLUE_MUG", "RED_BOOK")
    r.update(0, "start")
    r.swap("BROWN_BOOK", "RED_BOOK")
    assert ("isOn", "KITCHEN_TABLE") in r.relations_of("BROWN_BOOK")
    assert ("isOn", "BEDSIDE_TABLE") in r.relations_of("RED_BOOK")
    assert ("isOn", "RED_BOOK") in r.relations_of("BLUE_MUG")  # carried along
    with pytest.raises(ReasonerError, match="rests on or in"):
        r.place_on("RED_BOOK", "BLUE_MUG")


def test_mesh_shapes_are_normalised_to_footprint_and_bottom(tmp_path):
    table = trimesh.creation.box(extents=(1.0, 0.6, 0.7))
    table.apply_translation((10.0, -3.0, 5.0))  # anywhere in its file's frame
    path = tmp_path / "table.stl"
    table.export(path)
    shape = Shape.mesh(path)
    assert shape.half_extents == pytest.approx((0.5, 0.3, 0.35))
    desk = furniture("KITCHEN_TABLE", (1, 1, 1), (6.0, 2.0), "KITCHEN")
    desk = type(desk)(desk.name, "furniture", shape, desk.position_xyz, room="KITCHEN")
    r = build(scene([desk, thing("BROWN_BOOK")], [human("BOB", (6.0, 1.2), 90.0)]))
    assert r.place_on("BROWN_BOOK", "KITCHEN_TABLE").z == pytest.approx(0.7)
    assert ("isOn", "KITCHEN_TABLE") in r.relations_of("BROWN_BOOK")
    assert r.can_see("BOB", "BROWN_BOOK") and r.can_reach("BOB", "KITCHEN_TABLE")
    with pytest.raises(ReasonerError, match="no such file"):
        Shape.mesh(tmp_path / "missing.stl")


def test_sizes_and_footprints_for_rendering():
    r = reasoner(thing("BROWN_BOOK"))
    r.place_on("BROWN_BOOK", "KITCHEN_TABLE", yaw_deg=90.0)
    assert r.size_of("KITCHEN_TABLE") == pytest.approx((1.2, 0.8, 0.75))
    corners = np.array(r.footprint("BROWN_BOOK"))
    assert corners[:, 0].max() - corners[:, 0].min() == pytest.approx(0.15)  # turned 90 degrees
    assert r.footprint("BROWN_BOOK", human="ALICE") is None  # she holds no belief yet


def _crowded_world(rng: np.random.Generator):
    """Two rooms of turned tables and open or closed boxes, 300 things on them, in them, on one
    another and on the floor, some of them absent (a human's world)."""
    furniture_ = [furniture(f"T{i}", (1.0, 0.6, 0.7), (0.7 + 1.3 * (i % 6), 0.7 + 1.3 * (i // 6)),
                            "BEDROOM" if i % 6 < 3 else "KITCHEN", yaw=float(rng.uniform(0, 90)))
                  for i in range(18)]
    furniture_ += [furniture(f"BOX{i}", (0.5, 0.4, 0.4), (0.5 + 1.0 * i, 3.6),
                             "BEDROOM" if i < 4 else "KITCHEN", container=bool(i % 2))
                   for i in range(8)]
    shapes = (BOOK, MARBLE, Shape.cylinder(0.04, 0.1), Shape.box((0.3, 0.3, 0.2)))
    things = [thing(f"O{i}", shapes[i % 4], container=(i % 4 == 3) or None) for i in range(300)]
    r = build(scene([*furniture_, *things], []))
    for i in range(300):
        where = rng.random()
        if where < 0.5:
            r.place_on(f"O{i}", f"T{rng.integers(18)}", tuple(rng.uniform(-0.4, 0.4, 2)))
        elif where < 0.65:
            r.place_in(f"O{i}", f"BOX{rng.integers(8)}")
        elif where < 0.85 and i > 10:
            r.place_on(f"O{i}", f"O{rng.integers(i)}", tuple(rng.uniform(-0.05, 0.05, 2)))
        else:
            r.set_pose(f"O{i}", (*rng.uniform(0.2, 7.8, 1), *rng.uniform(0.2, 3.8, 1), 0.0),
                       float(rng.uniform(0, 360)))
    present = rng.random(len(r.bodies)) < 0.9
    present[:26] = True  # furniture is in every world
    return r, present


def test_relations_on_the_grid_equal_those_of_every_pair(monkeypatch):
    """The grid only chooses which pairs get the exact test: the facts of a crowded world
    (turned footprints, discs, stacks, nested containers, absent things) are those of testing
    every pair."""
    r, present = _crowded_world(np.random.default_rng(3))

    def facts(all_pairs: int) -> tuple[list, list]:
        monkeypatch.setattr(grid, "ALL_PAIRS", all_pairs)
        model = FactModel(r.layout, r.config)
        model.refresh(r._state.pose, present)
        placement = [model.support.tolist(), model.container.tolist(), model.room.tolist()]
        return placement, list(model.facts)

    every_pair, on_the_grid = facts(10**9), facts(0)
    assert on_the_grid == every_pair
    placement, found = every_pair
    assert sum(s >= 0 for s in placement[0]) > 100 and sum(c >= 0 for c in placement[1]) > 50
    assert sum(("isNextTo" in {relation for relation, _ in f}) for f in found) > 100
