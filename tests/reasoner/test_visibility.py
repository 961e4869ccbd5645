"""View cone, range, occlusion by walls / furniture / closed containers, reach, ray backends."""

from __future__ import annotations

import math

import numpy as np
import pytest
from reasoner_world import BOOK, MARBLE, build, furniture, human, scene, thing

from reasoner import GeometryConfig, RoomSpec, Shape, embree_available
from reasoner.geometry import sample_points, unit_samples
from reasoner.raycast import RayCaster
from reasoner.visibility import NO_BODY, RayBatch, Targets

CUBE = Shape.box((0.1, 0.1, 0.1))
HALL = (RoomSpec("BEDROOM", (0.0, 0.0), (12.0, 12.0), 2.5),)


def hall(bodies, agents, config=None):
    """A reasoner in one big room with no door."""
    return build(scene(bodies, agents, door=False, rooms=HALL), config=config)


def at_head_height(r, name, distance, bearing_deg, eye=(1.0, 6.0)):
    """Put a cube at head height, ``distance`` from the eye, ``bearing_deg`` off the +x axis."""
    angle = math.radians(bearing_deg)
    r.set_pose(name, (eye[0] + distance * math.cos(angle), eye[1] + distance * math.sin(angle),
                      1.6 - 0.05))


@pytest.mark.parametrize(("bearing", "seen"), [(0, True), (55, True), (65, False), (-65, False)])
def test_just_inside_and_just_outside_the_view_cone(bearing, seen):
    r = hall([thing("BLUE_BALL", CUBE)], [human("ALICE", (1.0, 6.0), 0.0)])
    at_head_height(r, "BLUE_BALL", 3.0, bearing)
    assert r.can_see("ALICE", "BLUE_BALL") is seen


def test_fov_is_per_agent_and_turning_the_head_brings_it_in_view():
    agents = [human("ALICE", (1.0, 6.0), 0.0, fov_deg=100.0), human("BOB", (1.0, 6.0), 0.0)]
    r = build(scene([thing("BLUE_BALL", CUBE)], agents, door=False, rooms=HALL))
    at_head_height(r, "BLUE_BALL", 3.0, 55)
    assert (r.can_see("ALICE", "BLUE_BALL"), r.can_see("BOB", "BLUE_BALL")) == (False, True)
    r.look_at("ALICE", "BLUE_BALL")
    assert r.can_see("ALICE", "BLUE_BALL")


def test_view_range():
    r = hall([thing("BLUE_BALL", CUBE)], [human("ALICE", (1.0, 6.0), 0.0)])
    at_head_height(r, "BLUE_BALL", 7.9, 0)
    assert r.can_see("ALICE", "BLUE_BALL")
    at_head_height(r, "BLUE_BALL", 8.2, 0)
    assert not r.can_see("ALICE", "BLUE_BALL")


BEDSIDE = furniture("BEDSIDE_TABLE", (0.5, 0.4, 0.5), (1.0, 3.0), "BEDROOM")
TABLE = furniture("KITCHEN_TABLE", (1.2, 0.8, 0.75), (6.0, 2.0), "KITCHEN")


@pytest.mark.parametrize(("door", "alice", "seen"), [
    (False, (2.0, 2.0), False),  # wall between the rooms
    (True, (2.0, 2.0), True),  # in line with the door gap (1.55 < y < 2.45 at x = 4)
    (True, (3.5, 3.6), False),  # the line crosses the wall at y = 3.3, beside the gap
])
def test_walls_block_the_view_except_through_a_door(door, alice, seen):
    bodies = [TABLE, thing("RED_BOOK")]
    r = build(scene(bodies, [human("ALICE", alice, 0.0)], door=door))
    r.place_on("RED_BOOK", "KITCHEN_TABLE")
    r.look_at("ALICE", "RED_BOOK")
    assert r.can_see("ALICE", "RED_BOOK") is seen
    assert r.can_see("ALICE", "KITCHEN_TABLE") is seen


def test_a_tall_shelf_hides_what_is_behind_it():
    shelf = furniture("SHELF", (0.4, 1.5, 2.0), (2.5, 3.0), "BEDROOM")
    bodies = [BEDSIDE, shelf, thing("BROWN_BOOK")]
    alice = human("ALICE", (3.5, 3.0), 180.0)
    r = build(scene(bodies, [alice]))
    r.place_on("BROWN_BOOK", "BEDSIDE_TABLE")
    assert not r.can_see("ALICE", "BROWN_BOOK")
    assert r.can_see("ALICE", "SHELF")
    r.move_agent("ALICE", (3.5, 1.2))
    r.look_at("ALICE", "BEDSIDE_TABLE")
    assert r.can_see("ALICE", "BROWN_BOOK")


def test_other_objects_occlude_too():
    big = thing("BLUE_BOOK", Shape.box((0.6, 0.6, 0.6)))
    r = build(scene([thing("BLUE_BALL", CUBE), big], [human("ALICE", (1.0, 6.0), 0.0)],
                    door=False, rooms=HALL))
    at_head_height(r, "BLUE_BALL", 4.0, 0)
    r.set_pose("BLUE_BOOK", (3.0, 6.0, 1.2))
    assert not r.can_see("ALICE", "BLUE_BALL")
    assert r.can_see("ALICE", "BLUE_BOOK")


def test_closed_container_hides_its_content_an_open_one_does_not():
    box = furniture("TOY_BOX", (0.5, 0.4, 0.4), (2.0, 2.0), "BEDROOM", container=False)
    r = build(scene([box, thing("BLUE_BALL", MARBLE)], [human("ALICE", (0.8, 2.0), 0.0)]))
    r.place_in("BLUE_BALL", "TOY_BOX")
    r.look_at("ALICE", "TOY_BOX")
    assert r.can_see("ALICE", "TOY_BOX")
    assert not r.can_see("ALICE", "BLUE_BALL")
    assert not r.can_reach("ALICE", "BLUE_BALL")
    r.set_open("TOY_BOX", True)
    assert r.can_see("ALICE", "BLUE_BALL")
    r.set_open("TOY_BOX", False)
    assert not r.can_see("ALICE", "BLUE_BALL")


def test_open_container_without_the_reveal_rule_is_pure_line_of_sight():
    box = furniture("TOY_BOX", (0.5, 0.4, 0.4), (2.0, 2.0), "BEDROOM", container=True)
    config = GeometryConfig(open_container_reveals=False)
    low = human("ALICE", (0.5, 2.0), 0.0, head_height=0.3)  # eye below the rim
    high = human("BOB", (1.2, 2.0), 0.0)
    r = build(scene([box, thing("BLUE_BALL", MARBLE)], [low, high]), config=config)
    r.place_in("BLUE_BALL", "TOY_BOX")
    r.look_at("BOB", "TOY_BOX")
    assert not r.can_see("ALICE", "BLUE_BALL")
    assert r.can_see("BOB", "BLUE_BALL")


def test_reach_within_one_metre_from_the_body_axis():
    bodies = [TABLE, thing("RED_BOOK"), thing("BLUE_BOOK")]
    r = build(scene(bodies, [human("BOB", (6.0, 0.9), 90.0)]))
    r.place_on("RED_BOOK", "KITCHEN_TABLE", (0.0, -0.2))  # 0.9 m away, on the table
    r.place_on("BLUE_BOOK", "KITCHEN_TABLE", (0.0, 0.35))  # 1.45 m away
    assert r.can_reach("BOB", "RED_BOOK")
    assert not r.can_reach("BOB", "BLUE_BOOK")
    assert r.can_reach("BOB", "KITCHEN_TABLE")  # its edge is 0.7 m away (FCL distance)
    r.move_agent("BOB", (6.0, 0.2))  # table edge 1.4 m away, centre 1.8 m
    assert not r.can_reach("BOB", "KITCHEN_TABLE")
    r.move_agent("BOB", (7.3, 1.0))  # the corner (6.6, 1.6) is 0.92 m away, the centre 1.6 m
    assert r.can_reach("BOB", "KITCHEN_TABLE")
    assert r._reach.fcl_calls > 0


def test_robot_sees_and_reaches_facts_are_about_every_agent():
    bodies = [BEDSIDE, thing("BROWN_BOOK")]
    r = build(scene(bodies, [human("ALICE", (1.0, 2.2), 90.0)]))
    r.place_on("BROWN_BOOK", "BEDSIDE_TABLE")
    facts = r.relations_of("ALICE")
    assert ("sees", "BROWN_BOOK") in facts and ("reaches", "BROWN_BOOK") in facts
    assert ("isIn", "BEDROOM") in facts


def random_scene(backend: str, seed: int = 3, **config):
    rng = np.random.default_rng(seed)
    tables = [furniture(f"T{i}", (1.0, 0.6, rng.uniform(0.5, 1.8)),
                        (1.0 + 2.0 * (i % 4), 1.0 + 2.0 * (i // 4)),
                        "BEDROOM" if i % 4 < 2 else "KITCHEN") for i in range(8)]
    books = [thing(f"B{i}", BOOK) for i in range(40)]
    agents = [human(f"H{i}", tuple(rng.uniform(0.3, 7.7, 2)), float(rng.uniform(0, 360)))
              for i in range(4)]
    r = build(scene([*tables, *books], agents),
              config=GeometryConfig(ray_backend=backend, **config))
    for i in range(40):
        r.place_on(f"B{i}", f"T{rng.integers(8)}", tuple(rng.uniform(-0.4, 0.4, 2)))
    return r


@pytest.mark.skipif(not embree_available(), reason="embreex not installed")
def test_both_ray_backends_see_the_same_things():
    fast, slow = random_scene("embree"), random_scene("python")
    assert (fast.ray_backend, slow.ray_backend) == ("embree", "python")
    agents = ("H0", "H1", "H2", "H3")
    seen = [fast.visible_to(agent) for agent in agents]
    assert seen == [slow.visible_to(agent) for agent in agents]
    assert sum(map(len, seen)) > 10
    assert fast.set_ray_backend("python") == "python"
    fast.move_agent("H0", (4.0, 2.0))
    slow.move_agent("H0", (4.0, 2.0))
    assert fast.visible_to("H0") == slow.visible_to("H0")


def test_low_walls_can_be_seen_over():
    bodies = [TABLE, thing("RED_BOOK")]
    spec = scene(bodies, [human("ALICE", (2.0, 1.0), 0.0)], door=False)
    high = build(spec)
    low = build(spec, config=GeometryConfig(wall_height_m=1.0))
    for r in (high, low):
        r.place_on("RED_BOOK", "KITCHEN_TABLE")
    assert not high.can_see("ALICE", "RED_BOOK")
    assert low.can_see("ALICE", "RED_BOOK")


@pytest.mark.parametrize("fraction", [0.1, 100.0])  # 100: the patched scene is never rebuilt
def test_moving_objects_gives_the_visibility_of_a_scene_built_afresh(fraction):
    """The ray scene is patched, not rebuilt, when objects move (raycast.py): check it."""
    rng = np.random.default_rng(11)
    r = random_scene("auto", seed=5, cold_rebuild_fraction=fraction)
    r.update(0, "start")
    names = [f"B{i}" for i in range(40)]
    tables = [f"T{i}" for i in range(8)]
    for step in range(25):
        for name in rng.choice(names, size=2, replace=False):
            r.place_on(str(name), str(rng.choice(tables)), tuple(rng.uniform(-0.4, 0.4, 2)))
        if step % 5 == 4:
            fresh = random_scene("auto", seed=5)
            for name in names:
                pose = r.pose_of(name)
                fresh.set_pose(name, pose.xyz, pose.yaw_deg)
            for agent in ("H0", "H1", "H2", "H3"):
                assert r.visible_to(agent) == fresh.visible_to(agent)
    assert (r._state.sight.caster.cold_builds > 1) is (fraction < 1)


FRACTION_EYE = np.array([0.5, 2.0, 1.1])
FRACTION_TARGET = (3.0, 2.0, 1.0, 25.0)  # a 0.2 m cube in the air, turned so no samples align
FRACTION_BOARD_X = 1.75  # a thin tall board between the eye and the cube, across the view
FRACTION_SAMPLES = 20  # each sample point is 5% of the cube
CUBE_20 = Shape.box((0.2, 0.2, 0.2))


def _board_crossings() -> np.ndarray:
    """Where the ray from the eye to each sample point of the cube meets the board's slab
    (the lowest y over its thickness): the board hides the samples whose crossing is below its
    edge."""
    x, y, z, yaw = FRACTION_TARGET
    pose = np.array([[x, y, z, math.radians(yaw)]])
    points = sample_points(pose, np.full((1, 3), 0.1), unit_samples(FRACTION_SAMPLES),
                           GeometryConfig().sample_shrink)[0]
    along = [(slab - FRACTION_EYE[0]) / (points[:, 0] - FRACTION_EYE[0])
             for slab in (FRACTION_BOARD_X - 0.01, FRACTION_BOARD_X + 0.01)]
    return np.minimum(*(FRACTION_EYE[1] + (points[:, 1] - FRACTION_EYE[1]) * t for t in along))


@pytest.mark.parametrize(("visible_samples", "seen"), [(2, False), (3, False), (4, True),
                                                       (6, True)])
def test_seen_from_a_fifth_of_the_sample_points_in_line_of_sight(visible_samples, seen):
    """visible_fraction (0.2): 10% and 15% of the cube in line of sight is not seeing it, 20%
    and 30% is. The board's edge is put between two sample points' lines of sight, so it hides
    exactly the others."""
    crossings = np.sort(_board_crossings())[::-1]
    low, high = crossings[visible_samples], crossings[visible_samples - 1]
    assert high - low > 0.003  # the edge passes millimetres away from every line of sight
    edge = (low + high) / 2
    board = furniture("SHELF", (0.02, edge - 0.3, 2.0), (FRACTION_BOARD_X, (edge + 0.3) / 2),
                      "BEDROOM")
    config = GeometryConfig(samples_per_object=FRACTION_SAMPLES)
    r = build(scene([board, thing("BLUE_BALL", CUBE_20)],
                    [human("ALICE", FRACTION_EYE[:2], 0.0, head_height=FRACTION_EYE[2])]),
              config=config)
    x, y, z, yaw = FRACTION_TARGET
    r.set_pose("BLUE_BALL", (x, y, z), yaw)
    assert int((crossings > edge).sum()) == visible_samples
    assert r.can_see("ALICE", "SHELF")
    assert r.can_see("ALICE", "BLUE_BALL") is seen



def test_one_batch_of_many_requests_sees_what_one_batch_per_viewer_sees():
    """A ray batch works out every viewer's rays of every request in one pass: each block's
    answer is the one a batch of that viewer alone gives (each looks along her own gaze, from
    her own eye, at her own targets), and they are not all the same answer."""
    rng = np.random.default_rng(11)
    bodies = [thing(f"CUBE_{k}", CUBE) for k in range(24)]
    agents = [human("ALICE", (1.0, 6.0), 0.0), human("BOB", (11.0, 6.0), 180.0),
              human("CAROL", (6.0, 1.0), 90.0, fov_deg=60.0)]
    r = hall(bodies, agents)
    for body in bodies:
        r.set_pose(body.name, (*rng.uniform(1.5, 10.5, 2), rng.uniform(0.0, 2.0)))
    r.update(0, "start")
    sight, config = r._state.sight, r.config
    viewers = [r._state.agents[a.name].viewer() for a in agents]
    everything = Targets(r._state.pose, r.layout.half, np.arange(len(r.layout)))
    places = Targets(np.column_stack([rng.uniform(1, 11, (9, 2)), rng.uniform(0, 2, 9),
                                      np.zeros(9)]), np.full((9, 3), 0.1), np.full(9, NO_BODY))

    def batch():
        return RayBatch(sight.unit, config.sample_shrink, config.occlusion_epsilon_m,
                        config.visible_fraction)

    together = batch()
    together.add_views(viewers, everything, points=sight.samples)
    together.add(viewers[2], everything, only=np.arange(len(r.layout)) % 2 == 0)
    together.add(viewers[0], places)
    together.add(viewers[1], places)
    seen = together.cast(sight.caster)
    alone = []
    for viewer in viewers:
        one = batch()
        one.add(viewer, everything, points=sight.samples)
        alone.append(one.cast(sight.caster)[0])
    for viewer, targets, only in ((viewers[2], everything, np.arange(len(r.layout)) % 2 == 0),
                                  (viewers[0], places, None), (viewers[1], places, None)):
        one = batch()
        one.add(viewer, targets, only=only)
        alone.append(one.cast(sight.caster)[0])
    assert [s.tolist() for s in seen] == [s.tolist() for s in alone]
    assert len({tuple(s.tolist()) for s in seen[:3]}) == 3 and seen[3].any() and not seen[3].all()
    for k, agent in enumerate(agents):
        assert seen[k].tolist() == [r.can_see(agent.name, name) for name in r.bodies]


def test_bodies_posed_one_by_one_make_the_hot_soup_of_them_all_remembered_by_pose_and_lid():
    """The small soup of the changed bodies is assembled from each body posed alone (kept
    between rebuilds): the same triangles, corners, edges and spheres as posing them together,
    for either lid; posing the same body again at the same pose and lid reuses it."""
    box = furniture("TOY_BOX", (0.5, 0.4, 0.4), (2.0, 2.0), "BEDROOM", container=False)
    r = build(scene([box, thing("BLUE_BALL", MARBLE), thing("RED_BOOK")],
                    [human("ALICE", (0.8, 2.0), 0.0)]))
    r.place_in("BLUE_BALL", "TOY_BOX")
    r.set_pose("RED_BOOK", (3.0, 1.0, 0.3), 30.0)
    geometry, pose = r._geometry, r._state.pose
    members = np.array(sorted(r.bodies.index(n) for n in ("TOY_BOX", "BLUE_BALL", "RED_BOOK")))
    for lid in (False, True, False):
        open_ = r._state.open.copy()
        open_[r.bodies.index("TOY_BOX")] = lid
        together, alone = RayCaster(GeometryConfig()), RayCaster(GeometryConfig())
        for caster in (together, alone):
            caster.set_cold(geometry.soup(range(len(r.bodies)), pose, open_, structure=True),
                            len(r.bodies))
        together.set_hot(geometry.soup(members, pose, open_), members)
        pieces = geometry.posed(members, pose, open_)
        assert all(a is b for a, b in zip(pieces, geometry.posed(members, pose, open_),
                                          strict=True))  # remembered
        alone.set_hot_bodies(pieces, members)
        for field in ("vertices", "faces", "face_body"):
            assert (getattr(alone._hot.soup, field).tobytes()
                    == getattr(together._hot.soup, field).tobytes())
        for field in ("v0", "e1", "e2"):
            assert getattr(alone._hot, field).tobytes() == getattr(together._hot, field).tobytes()
        assert alone._hot_centres.tobytes() == together._hot_centres.tobytes()
        assert alone._hot_radii.tobytes() == together._hot_radii.tobytes()
    closed, opened = (geometry.posed(members[:1], pose, np.array([lid] * len(r.bodies)))[0]
                      for lid in (False, True))
    assert len(closed.soup.faces) != len(opened.soup.faces)  # the lid is part of the key
