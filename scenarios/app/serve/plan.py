"""The plan of a situation as JSON: what the page draws (the geometry ``bahis render`` draws).

Positions are metres in the scenario's frame; a body's ``position`` is its footprint centre at
its bottom (``[x, y, z]``, the perception input's convention), ``half`` its footprint's half
sizes, ``yaw_deg`` its heading. A human's view cone is a polygon clipped at the walls that
reach her eye height (rays cast in the plane at even angles across her field of view).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ontology import Kind
from scenarios.app.render import _colour
from scenarios.world.situation import Situation

CONE_RAYS = 48
"""Rays of a view cone polygon (its resolution at the walls)."""
CONE_RANGE_M = 8.0
"""The longest drawn view (the reasoner's range may be larger than any room)."""


def _round(values: Any) -> list[float]:
    return [round(float(v), 3) for v in values]


def _half(situation: Situation) -> dict[str, tuple[float, float, float]]:
    return {body.name: body.shape.half_extents for body in situation.reasoner.spec.bodies}


def body_json(situation: Situation, name: str, half: dict[str, Any]) -> dict[str, Any]:
    """One object's or piece of furniture's true pose and footprint."""
    pose = situation.reasoner.pose_of(name)
    return {"id": name, "type": situation.kb.class_of(name), "position": _round(pose.xyz),
            "yaw_deg": round(pose.yaw_deg, 2), "half": _round(half[name][:2]),
            "colour": _colour(situation, name)}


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
    for name in (situation.robot, *situation.humans):
        who = situation.reasoner.agent_pose(name)
        result.append({"id": name, "kind": "robot" if who.is_robot else "human",
                       "position": _round((who.x, who.y)), "yaw_deg": round(who.yaw_deg, 2),
                       "head_height": round(who.head_height, 3), "fov_deg": who.fov_deg,
                       "view_range_m": who.view_range_m, "room": who.room,
                       "view": view_cone(situation, name)})
    return result


def world_json(situation: Situation) -> dict[str, Any]:
    """``GET /api/world``: rooms, walls, doors, furniture, objects and agents."""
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
        "agents": agents_json(situation),
    }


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
