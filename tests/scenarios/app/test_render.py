"""``bahis render`` as a person reads it: a legend, one colour per human, views that stop at
walls, every object labelled with no label on another, small objects still visible."""

from __future__ import annotations

import itertools
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.colors import to_rgb

from scenarios.app.render import (
    MIN_MARK_FRACTION,
    draw_floor_plan,
    render_floor_plan,
    visible_polygon,
)
from scenarios.world.situation import Situation, load_scenario

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"


def _situation(scenario: str | Path, play: bool = True) -> Situation:
    situation = Situation(load_scenario(scenario))
    if play:
        situation.play()
    return situation


@pytest.fixture(scope="module")
def flat_plan():
    situation = _situation("flat")
    plan = draw_floor_plan(situation, agent="ALICE")
    yield situation, plan
    plt.close(plan.figure)


@pytest.fixture(scope="module")
def kitchen_plan():
    situation = _situation(EXAMPLES / "kitchen.yaml", play=False)
    plan = draw_floor_plan(situation)
    yield situation, plan
    plt.close(plan.figure)


def test_the_legend_names_every_kind_of_mark(flat_plan):
    _, plan = flat_plan
    legend = "\n".join(plan.legend)
    for needle in ("ROBOT (the robot)", "ALICE: what this human can see", "BOB: what this human",
                   "furniture", "closed container", "movable object", "wall",
                   "where ALICE believes an object is", "to where it really is"):
        assert needle in legend, needle


def test_each_human_has_a_colour_of_her_own(flat_plan, kitchen_plan):
    for situation, plan in (flat_plan, kitchen_plan):
        agents = [situation.robot, *situation.humans]
        rgb = [to_rgb(plan.colours[a]) for a in agents]
        assert len(set(rgb)) == len(agents)


def _inside_a_room(situation: Situation, points: np.ndarray, margin: float) -> np.ndarray:
    inside = np.zeros(len(points), dtype=bool)
    for room in situation.scenario.rooms:
        (x0, y0), (x1, y1) = room.min_xy, room.max_xy
        inside |= ((points[:, 0] >= x0 - margin) & (points[:, 0] <= x1 + margin)
                   & (points[:, 1] >= y0 - margin) & (points[:, 1] <= y1 + margin))
    return inside


def test_views_stop_at_walls(flat_plan, kitchen_plan):
    for situation, plan in (flat_plan, kitchen_plan):
        for name in (situation.robot, *situation.humans):
            who = situation.reasoner.agent_pose(name)
            unclipped = visible_polygon(who.x, who.y, who.yaw_deg, who.fov_deg,
                                        who.view_range_m, np.empty((0, 2, 2)))
            # the bare cone reaches beyond the outer walls ...
            assert not _inside_a_room(situation, unclipped, 0.3).all(), name
            # ... the drawn view never does
            assert _inside_a_room(situation, plan.views[name], 0.15).all(), name


def test_a_door_lets_the_view_through_and_a_wall_stops_it():
    wall = np.array([[[1.0, -5.0], [1.0, -0.5]], [[1.0, 0.5], [1.0, 5.0]]])  # a gap at |y|<0.5
    view = visible_polygon(0.0, 0.0, 0.0, 90.0, 6.0, wall, rays=181)[1:]
    slope = np.abs(view[:, 1] / view[:, 0])  # where each ray crosses x = 1: |y| = slope
    through, blocked = slope < 0.49, slope > 0.51
    assert through.any() and blocked.any()
    assert np.allclose(np.hypot(*view[through].T), 6.0)  # through the gap, to the range
    assert np.allclose(view[blocked, 0], 1.0)  # stopped at the wall


@pytest.mark.parametrize("which", ["flat_plan", "kitchen_plan"])
def test_every_object_is_labelled_and_no_label_overlaps_another(request, which):
    situation, plan = request.getfixturevalue(which)
    texts = [text for text, _ in plan.labels]
    for obj in situation.scenario.objects:
        assert obj.id in texts
    overlapping = [(a, b) for (a, box_a), (b, box_b) in itertools.combinations(plan.labels, 2)
                   if box_a.overlaps(box_b)]
    assert not overlapping


def test_small_objects_are_drawn_at_a_visible_size(kitchen_plan):
    situation, plan = kitchen_plan
    sides = {name: min(box.width, box.height) for name, box in plan.marks.items()}
    assert min(sides.values()) >= 6  # display pixels
    # a plate (24 cm across) is drawn as it is, a cup (8 cm) at the minimum size, not smaller
    pixels_per_m = sides["BLUE_PLATE"] / 0.24
    rooms = situation.scenario.rooms
    span = max(max(r.max_xy[0] for r in rooms) - min(r.min_xy[0] for r in rooms),
               max(r.max_xy[1] for r in rooms) - min(r.min_xy[1] for r in rooms))
    minimum = MIN_MARK_FRACTION * span * pixels_per_m
    assert minimum > 0.08 * pixels_per_m  # the cup is below the minimum ...
    assert sides["STEEL_CUP"] == pytest.approx(minimum, rel=0.02)  # ... and drawn at it


def test_a_movable_the_ontology_declares_but_the_scenario_does_not_place(tmp_path: Path):
    text = (EXAMPLES / "kitchen.yaml").read_text(encoding="utf-8")
    lines = [line for line in text.splitlines() if "GREEN_BOWL" not in line]
    scenario = tmp_path / "no-bowl.yaml"
    scenario.write_text("\n".join(lines) + "\n", encoding="utf-8")
    for rules in EXAMPLES.glob("*.rq"):  # the rule files it names, beside it
        (tmp_path / rules.name).write_bytes(rules.read_bytes())
    situation = _situation(scenario)
    out = render_floor_plan(situation, tmp_path / "plan.png", agent="ALICE")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
