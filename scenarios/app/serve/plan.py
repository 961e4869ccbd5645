"""The plan of a situation as JSON: what the page draws (the geometry ``bahis render`` draws).

Positions are metres in the scenario's frame; a body's ``position`` is its footprint centre at
its bottom (``[x, y, z]``, the perception input's convention), ``half`` its footprint's half
sizes, ``yaw_deg`` its heading. A human's view cone is a polygon clipped at the walls that
reach her eye height (rays cast in the plane at even angles across her field of view).

The labels are placed here, not in the browser, with ``bahis render``'s rules
(`scenarios.app.layout`: the same texts in the same order, the same offsets, no label on
another); their sizes are estimated from the font size, in points mapped to metres so that the
plan, drawn across a page about 1,300 pixels wide, shows a 5.5-point label about 12 pixels
high, and the page draws every line at exactly the width it was given.
"""

from __future__ import annotations

import functools
import math
from typing import Any

import numpy as np

from ontology import Kind
from scenarios.app.layout import (
    Box,
    LabelPlacer,
    LabelRequest,
    agent_colours,
    leader_end,
    needs_leader,
    plan_labels,
    text_extent,
    text_width_em,
)
from scenarios.app.render import _colour
from scenarios.world.situation import Situation

CONE_RAYS = 48
"""Rays of a view cone polygon (its resolution at the walls)."""
CONE_RANGE_M = 8.0
"""The longest drawn view (the reasoner's range may be larger than any room)."""
PAGE_PT = (580.0, 250.0)
"""The page's plan in points across and down: the scale of labels to the plan (see above)."""
MARGIN_M = 0.3
"""The plan's margin around the rooms (the page's drawing has the same)."""
AGENT_RADIUS_M = 0.2
"""An agent's marker on the page."""
LABEL_PAD_PT = 1.0
"""Space kept around every label's text."""


def _round(values: Any) -> list[float]:
    return [round(float(v), 3) for v in values]


def _half(situation: Situation) -> dict[str, tuple[float, float, float]]:
    return {body.name: body.shape.half_extents for body in situation.reasoner.spec.bodies}


def body_json(situation: Situation, name: str, half: dict[str, Any]) -> dict[str, Any]:
    """One object's or piece of furniture's true pose and footprint."""
    pose = situation.reasoner.pose_of(name)
    return {"id": name, "type": situation.kb.class_of(name), "position": _round(pose.xyz),
            "yaw_deg": round(pose.yaw_deg, 2), "half": _round(half[name][:2]),
            "colour": _css(_colour(situation, name))}


def _css(colour: str) -> str:
    """A matplotlib colour as CSS: a CSS colour name as it is ("brown"), anything else (a grey
    level such as "0.55", which CSS does not read) as hex."""
    from matplotlib.colors import CSS4_COLORS, to_hex

    return colour if colour in CSS4_COLORS else str(to_hex(colour))


def objects_json(situation: Situation) -> list[dict[str, Any]]:
    """The movable objects' true poses."""
    half = _half(situation)
    return [body_json(situation, name, half) for name in situation.kb.individuals(Kind.MOVABLE)]


def _wall_boxes(situation: Situation, height: float) -> np.ndarray:
    """``[xmin, ymin, xmax, ymax]`` of the walls that stand at ``height``."""
    boxes = [(w.centre[0] - w.size[0] / 2, w.centre[1] - w.size[1] / 2,
              w.centre[0] + w.size[0] / 2, w.centre[1] + w.size[1] / 2)
             for w in situation.reasoner.walls
             if w.centre[2] - w.size[2] / 2 <= height <= w.centre[2] + w.size[2] / 2]
    return np.array(boxes, dtype=float).reshape(-1, 4)


def view_cone(situation: Situation, agent: str) -> list[list[float]]:
    """The agent's view cone as a polygon (its eye first), clipped at the walls."""
    who = situation.reasoner.agent_pose(agent)
    reach = min(who.view_range_m, CONE_RANGE_M)
    angles = np.radians(np.linspace(who.yaw_deg - who.fov_deg / 2,
                                    who.yaw_deg + who.fov_deg / 2, CONE_RAYS))
    dx, dy = np.cos(angles), np.sin(angles)
    boxes = _wall_boxes(situation, who.head_height)
    distance = np.full(len(angles), reach)
    if len(boxes):
        with np.errstate(divide="ignore", invalid="ignore"):
            # slab test of every ray against every box: entry = max of the per-axis entries
            tx1 = (boxes[None, :, 0] - who.x) / dx[:, None]
            tx2 = (boxes[None, :, 2] - who.x) / dx[:, None]
            ty1 = (boxes[None, :, 1] - who.y) / dy[:, None]
            ty2 = (boxes[None, :, 3] - who.y) / dy[:, None]
        enter = np.maximum(np.minimum(tx1, tx2), np.minimum(ty1, ty2))
        leave = np.minimum(np.maximum(tx1, tx2), np.maximum(ty1, ty2))
        hit = (enter <= leave) & (leave > 0) & np.isfinite(enter)
        enter = np.where(hit, np.maximum(enter, 0.0), np.inf)
        distance = np.minimum(distance, enter.min(axis=1))
    points = [[round(who.x, 3), round(who.y, 3)]]
    points += [[round(float(who.x + d * c), 3), round(float(who.y + d * s), 3)]
               for d, c, s in zip(distance, dx, dy, strict=True)]
    return points


def agents_json(situation: Situation) -> list[dict[str, Any]]:
    """``GET /api/agents``: every agent's pose, perception parameters and view cone."""
    result = []
    colours = agent_colours(situation)
    for name in (situation.robot, *situation.humans):
        who = situation.reasoner.agent_pose(name)
        result.append({"id": name, "kind": "robot" if who.is_robot else "human",
                       "colour": colours[name],
                       "position": _round((who.x, who.y)), "yaw_deg": round(who.yaw_deg, 2),
                       "head_height": round(who.head_height, 3), "fov_deg": who.fov_deg,
                       "view_range_m": who.view_range_m, "room": who.room,
                       "view": view_cone(situation, name)})
    return result


def world_json(situation: Situation, agent: str | None = None) -> dict[str, Any]:
    """``GET /api/world``: rooms, walls, doors, furniture, objects, agents and the labels
    (with ``agent``, also those of her misplaced beliefs)."""
    half = _half(situation)
    scenario, reasoner = situation.scenario, situation.reasoner
    walls = [{"min": _round((w.centre[0] - w.size[0] / 2, w.centre[1] - w.size[1] / 2)),
              "max": _round((w.centre[0] + w.size[0] / 2, w.centre[1] + w.size[1] / 2))}
             for w in reasoner.walls if w.centre[2] - w.size[2] / 2 <= 0.5]  # not lintels
    furniture = []
    for item in scenario.furniture:
        entry = body_json(situation, item.id, half)
        entry["open"] = reasoner.is_open(item.id)
        furniture.append(entry)
    return {
        "name": scenario.name, "step": situation.step,
        "rooms": [{"id": r.id, "type": r.type, "min": _round(r.min_xy), "max": _round(r.max_xy)}
                  for r in scenario.rooms],
        "doors": [{"between": list(d.between), "at": _round(d.at_xy), "width": d.width}
                  for d in scenario.doors],
        "walls": walls, "furniture": furniture, "objects": objects_json(situation),
        "agents": agents_json(situation), "labels": labels_json(situation, agent),
    }


def plan_frame(situation: Situation) -> Box:
    """The drawn area: the rooms and a margin (the page's view box)."""
    rooms = situation.scenario.rooms
    return Box(min(r.min_xy[0] for r in rooms) - MARGIN_M,
               min(r.min_xy[1] for r in rooms) - MARGIN_M,
               max(r.max_xy[0] for r in rooms) + MARGIN_M,
               max(r.max_xy[1] for r in rooms) + MARGIN_M)


def metres_per_point(situation: Situation) -> float:
    """The scale of the page's labels: how many metres of the plan a point is."""
    frame = plan_frame(situation)
    return max(frame.width / PAGE_PT[0], frame.height / PAGE_PT[1])


def _obstacles(situation: Situation) -> list[Box]:
    """What labels keep off: the agents' markers and the objects' footprints (their bounding
    boxes, turned as they lie)."""
    reasoner = situation.reasoner
    boxes = []
    for name in (situation.robot, *situation.humans):
        who = reasoner.agent_pose(name)
        boxes.append(Box(who.x - AGENT_RADIUS_M, who.y - AGENT_RADIUS_M,
                         who.x + AGENT_RADIUS_M, who.y + AGENT_RADIUS_M))
    half = _half(situation)
    for name in situation.kb.individuals(Kind.MOVABLE):
        if name not in half:
            continue
        pose = reasoner.pose_of(name)
        hx, hy = half[name][:2]
        c, s = abs(math.cos(math.radians(pose.yaw_deg))), abs(math.sin(math.radians(pose.yaw_deg)))
        ex, ey = hx * c + hy * s, hx * s + hy * c
        boxes.append(Box(pose.x - ex, pose.y - ey, pose.x + ex, pose.y + ey))
    return boxes


def _label_box(request: LabelRequest, offset: tuple[float, float], *, scale: float,
               bold: bool) -> Box:
    width, height = (v * scale for v in text_extent(request, bold))
    x = request.anchor[0] + offset[0] * scale
    y = request.anchor[1] + offset[1] * scale
    x0 = x if request.align == "left" else x - width / 2
    return Box(x0, y - height / 2, x0 + width, y + height / 2).padded(LABEL_PAD_PT * scale)


def labels_json(situation: Situation, agent: str | None = None) -> list[dict[str, Any]]:
    """Every label of the plan, placed (`scenarios.app.layout`): its text lines with their
    baselines and widths, its box, its font size (metres) and colour, and a leader line
    ``[[x, y], [x, y]]`` when it stands away from what it names."""
    scale = metres_per_point(situation)
    placer = LabelPlacer(obstacles=_obstacles(situation), frame=plan_frame(situation))
    result = []
    for request in plan_labels(situation, agent):
        bold = request.kind in ("room", "agent")
        offset, box = placer.place(request.text,
                                   functools.partial(_label_box, request, scale=scale, bold=bold),
                                   request.offsets)
        size = request.size_pt * scale
        pad = LABEL_PAD_PT * scale
        inner = box.padded(-pad)
        lines = []
        for i, line in enumerate(request.text.split("\n")):
            width = text_width_em(line, bold) * size
            x = inner.x0 if request.align == "left" else (inner.x0 + inner.x1 - width) / 2
            baseline = inner.y1 - 0.8 * size - i * request.line_spacing * size
            lines.append({"text": line, "x": round(x, 3), "y": round(baseline, 3),
                          "width": round(width, 3)})
        leader = None
        if needs_leader(request, offset):
            leader = [_round(request.anchor), _round(leader_end(request.anchor, box))]
        result.append({"kind": request.kind, "of": request.of, "text": request.text,
                       "colour": request.colour, "size": round(size, 4), "bold": bold,
                       "box": _round((box.x0, box.y0, box.x1, box.y1)), "lines": lines,
                       "leader": leader})
    return result


def beliefs_json(situation: Situation, agent: str) -> list[dict[str, Any]]:
    """Where a human believes each object is, beside where it is (objects she has no belief
    about are left out)."""
    reasoner = situation.reasoner
    result = []
    for name in situation.kb.individuals(Kind.MOVABLE):
        believed = reasoner.believed_pose(agent, name)
        if believed is None:
            continue
        true = reasoner.pose_of(name)
        moved = math.dist((believed.x, believed.y), (true.x, true.y)) > 0.05
        result.append({"id": name, "position": _round(believed.xyz),
                       "true_position": _round(true.xyz), "differs": moved})
    return result
