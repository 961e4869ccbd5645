"""The checks of `scenarios.format.geometry` applied to a file's rooms, furniture, objects and
agents, each problem located at the definition a person has to edit.

Overlapping rooms are checked as soon as the rooms are read, so that a door between them is
not also reported as off their shared wall; the rest once every section is read.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from scenarios.format.context import Context
from scenarios.format.fields import child
from scenarios.format.geometry import (
    Box,
    Footprint,
    box_overlap,
    candidate_pairs,
    footprint,
    outside,
    overlap_depth,
    size_of,
    volume_of,
)
from scenarios.format.model import AgentDef, FurnitureDef, ObjectDef, RoomDef, ShapeDef


def check_rooms(ctx: Context, rooms: Sequence[RoomDef]) -> None:
    """Two rooms whose floors overlap (sharing a wall is fine), reported at the later one."""
    boxes: list[Box] = [(room.min_xy, room.max_xy) for room in rooms]
    margin = ctx.config.overlap_tolerance_m
    reported: set[int] = set()
    for i, j in candidate_pairs(boxes):
        dx, dy = box_overlap(boxes[i], boxes[j])
        if dx <= margin or dy <= margin or j in reported:
            continue
        reported.add(j)
        first, second = rooms[i], rooms[j]
        ctx.overlapping_rooms.add(frozenset((first.id, second.id)))
        low = (max(boxes[i][0][0], boxes[j][0][0]), max(boxes[i][0][1], boxes[j][0][1]))
        high = (min(boxes[i][1][0], boxes[j][1][0]), min(boxes[i][1][1], boxes[j][1][1]))
        ctx.report(second.line, _path(ctx, second.id), f"{second.id} overlaps {first.id} "
                   f"({_where(ctx, first.id)}): their floors share {_xy(low)} to {_xy(high)}; "
                   "rooms may share a wall, not floor")


def check_layout(ctx: Context, rooms: Sequence[RoomDef], furniture: Sequence[FurnitureDef],
                 objects: Sequence[ObjectDef], agents: Sequence[AgentDef]) -> None:
    """Furniture through walls or into each other, agents inside furniture, objects whose
    ``on``/``in`` the reasoner would not find."""
    by_room = {room.id: room for room in rooms}
    outlines = {piece.id: footprint(piece.shape, piece.position_xy, piece.yaw_deg)
                for piece in furniture}
    _furniture(ctx, furniture, outlines, by_room)
    _agents(ctx, agents, furniture, outlines)
    _objects(ctx, objects, furniture, outlines)


def _furniture(ctx: Context, furniture: Sequence[FurnitureDef],
               outlines: dict[str, Footprint | None], rooms: dict[str, RoomDef]) -> None:
    margin = ctx.config.overlap_tolerance_m
    shaped = [(piece, outline) for piece in furniture
              if (outline := outlines[piece.id]) is not None]
    for piece, outline in shaped:
        room = rooms.get(piece.room)
        if room is not None and outside(outline.bounds, (room.min_xy, room.max_xy), margin):
            low, high = outline.bounds
            ctx.report(piece.line, child(_path(ctx, piece.id), "position"),
                       f"{piece.id} crosses a wall of {room.id}: its footprint spans "
                       f"{_xy(low)} to {_xy(high)}, the room {_xy(room.min_xy)} to "
                       f"{_xy(room.max_xy)}")
    reported: set[int] = set()
    for i, j in candidate_pairs([outline.bounds for _, outline in shaped]):
        if j in reported:
            continue
        depth = overlap_depth(shaped[i][1], shaped[j][1])
        if depth > margin:
            reported.add(j)
            piece, other = shaped[j][0], shaped[i][0]
            ctx.report(piece.line, child(_path(ctx, piece.id), "position"),
                       f"{piece.id} overlaps {other.id} ({_where(ctx, other.id)}) by "
                       f"{depth:.3g} m: furniture cannot interpenetrate")


def _agents(ctx: Context, agents: Sequence[AgentDef], furniture: Sequence[FurnitureDef],
            outlines: dict[str, Footprint | None]) -> None:
    shaped = [(piece, outline) for piece in furniture
              if (outline := outlines[piece.id]) is not None]
    if not shaped or not agents:
        return
    boxes: list[Box] = [outline.bounds for _, outline in shaped]
    boxes += [(agent.position_xy, agent.position_xy) for agent in agents]
    margin = ctx.config.overlap_tolerance_m
    reported: set[str] = set()
    for i, j in candidate_pairs(boxes):
        if i >= len(shaped) or j < len(shaped):
            continue  # furniture with furniture, or agent with agent
        agent = agents[j - len(shaped)]
        piece, outline = shaped[i]
        if agent.id in reported or outline.signed_distance(agent.position_xy) >= -margin:
            continue
        reported.add(agent.id)
        ctx.report(agent.line, child(_path(ctx, agent.id), "position"),
                   f"{_xy(agent.position_xy)} is inside {piece.id} ({_where(ctx, piece.id)}): "
                   "an agent stands on the floor, beside furniture")


def _objects(ctx: Context, objects: Sequence[ObjectDef], furniture: Sequence[FurnitureDef],
             outlines: dict[str, Footprint | None]) -> None:
    pieces = {piece.id: piece for piece in furniture}
    movables = {obj.id: obj for obj in objects}
    for obj in objects:
        if obj.on is not None and obj.offset_xy is not None and obj.on in pieces:
            _offset(ctx, obj, pieces[obj.on], outlines[obj.on])
        if obj.in_ is not None:
            container = pieces.get(obj.in_) or movables.get(obj.in_)
            if container is not None:
                _fits(ctx, obj, container.id, container.shape)


def _offset(ctx: Context, obj: ObjectDef, support: FurnitureDef, top: Footprint | None) -> None:
    """The object's centre must be over the support's top for isOn to hold."""
    if top is None or obj.offset_xy is None:
        return
    dx, dy = obj.offset_xy
    cos, sin = math.cos(math.radians(support.yaw_deg)), math.sin(math.radians(support.yaw_deg))
    x, y = support.position_xy
    centre = (x + cos * dx - sin * dy, y + sin * dx + cos * dy)
    if top.signed_distance(centre) <= 0:
        return
    size = size_of(support.shape)
    within = (f"within {top.radius:g} m of its centre" if not top.corners or size is None else
              f"|dx| <= {size[0] / 2:g} and |dy| <= {size[1] / 2:g}")
    ctx.report(obj.line, child(_path(ctx, obj.id), "offset"),
               f"{_xy(obj.offset_xy)} puts {obj.id}'s centre off {support.id}'s top, so it "
               f"would not be on it (keep the offset {within})")


def _fits(ctx: Context, obj: ObjectDef, container: str, shape_of_container: ShapeDef) -> None:
    """For isIn to hold, the object's centre must be inside the container's box (placed on its
    bottom: half the object's height below its top) and the object must be the smaller."""
    inner, outer = size_of(obj.shape), size_of(shape_of_container)
    small, large = volume_of(obj.shape), volume_of(shape_of_container)
    if inner is None or outer is None or small is None or large is None:
        return
    where = child(_path(ctx, obj.id), "in")
    if inner[2] / 2 >= outer[2]:
        ctx.report(obj.line, where, f"{obj.id} ({inner[2]:g} m high) does not fit in "
                   f"{container} ({outer[2]:g} m high): its centre would be above the top, "
                   "so it would not be in it")
    elif small >= large:
        ctx.report(obj.line, where, f"{obj.id} ({small:.3g} m3) is not smaller than "
                   f"{container} ({large:.3g} m3), so it would not be in it")


def _path(ctx: Context, thing_id: str) -> str:
    thing = ctx.things.get(thing_id)
    return thing.path if thing is not None else thing_id


def _where(ctx: Context, thing_id: str) -> str:
    thing = ctx.things.get(thing_id)
    return f"{thing.path}, line {thing.line}" if thing is not None else thing_id


def _xy(values: Sequence[float]) -> str:
    return "[" + ", ".join(f"{v:g}" for v in values) + "]"


__all__ = ["check_layout", "check_rooms"]
