"""Walls generated from the rooms' floor rectangles, with door gaps.

A scenario only gives floor rectangles and door positions (spec/scenario.md): every edge of every
room becomes a wall of the room's height, centred on the boundary; a door cuts a gap of its width
in every wall of its two rooms that it lies on, and a lintel closes the wall above the door.
Shared walls are generated once per room; the overlap is harmless for rays.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from reasoner.errors import ReasonerError
from reasoner.spec import DoorSpec, RoomSpec

_EPS = 1e-6


@dataclass(frozen=True)
class WallBox:
    """One axis-aligned box of wall: centre and full sizes (metres)."""

    centre: tuple[float, float, float]
    size: tuple[float, float, float]


@dataclass
class _Edge:
    room: str
    axis: int  # 0: the wall runs along x (constant y); 1: along y (constant x)
    coord: float
    start: float
    end: float
    height: float
    gaps: list[tuple[float, float, float]]  # (start, end, door height)


def _edges(room: RoomSpec, wall_height: float | None) -> list[_Edge]:
    (x0, y0), (x1, y1) = room.min_xy, room.max_xy
    h = room.height if wall_height is None else wall_height
    return [
        _Edge(room.name, 0, y0, x0, x1, h, []),
        _Edge(room.name, 0, y1, x0, x1, h, []),
        _Edge(room.name, 1, x0, y0, y1, h, []),
        _Edge(room.name, 1, x1, y0, y1, h, []),
    ]


def generate_walls(
    rooms: Sequence[RoomSpec],
    doors: Sequence[DoorSpec],
    thickness: float,
    door_height: float,
    wall_height: float | None = None,
) -> list[WallBox]:
    """The wall boxes of a place (``wall_height`` None: each room's height).

    Raises:
        ReasonerError: a door lies on no wall of either of its rooms.

    >>> from reasoner.spec import RoomSpec, DoorSpec
    >>> a = RoomSpec("A", (0, 0), (4, 4), 2.5); b = RoomSpec("B", (4, 0), (8, 4), 2.5)
    >>> len(generate_walls([a, b], [], 0.1, 2.0))
    8
    >>> len(generate_walls([a, b], [DoorSpec(("A", "B"), (4, 2))], 0.1, 2.0))  # 2 pieces + lintel
    12
    """
    edges = [edge for room in rooms for edge in _edges(room, wall_height)]
    by_room: dict[str, list[_Edge]] = {}
    for edge in edges:
        by_room.setdefault(edge.room, []).append(edge)
    for door in doors:
        hit = False
        height = door.height if door.height is not None else door_height
        # only its rooms' walls: looking at every wall for every door was quadratic in rooms
        for edge in (e for room in dict.fromkeys(door.rooms) for e in by_room.get(room, ())):
            across, along = door.at_xy[1 - edge.axis], door.at_xy[edge.axis]
            if abs(across - edge.coord) <= thickness / 2 + _EPS and (
                edge.start - _EPS <= along <= edge.end + _EPS
            ):
                start = max(edge.start, along - door.width / 2)
                end = min(edge.end, along + door.width / 2)
                edge.gaps.append((start, end, height))
                hit = True
        if not hit:
            raise ReasonerError(
                f"doors {list(door.rooms)}.at {list(door.at_xy)}: not on a wall of "
                f"{door.rooms[0]} or {door.rooms[1]}"
            )
    walls: list[WallBox] = []
    for edge in edges:
        walls.extend(_edge_boxes(edge, thickness))
    return walls


def _edge_boxes(edge: _Edge, thickness: float) -> list[WallBox]:
    boxes: list[WallBox] = []
    cursor, extend_start = edge.start, True
    pieces: list[tuple[float, float, bool, bool]] = []
    for start, end, _ in sorted(edge.gaps):
        if start > cursor:
            pieces.append((cursor, start, extend_start, False))
        cursor, extend_start = max(cursor, end), False
    if edge.end > cursor:
        pieces.append((cursor, edge.end, extend_start, True))
    for start, end, grow_start, grow_end in pieces:
        # extend at the room's corners so that perpendicular walls close the corner
        start -= thickness / 2 if grow_start else 0.0
        end += thickness / 2 if grow_end else 0.0
        boxes.append(_box(edge.axis, edge.coord, start, end, 0.0, edge.height, thickness))
    for start, end, door_height in edge.gaps:
        if door_height < edge.height and end > start:
            boxes.append(
                _box(edge.axis, edge.coord, start, end, door_height, edge.height, thickness)
            )
    return boxes


def _box(axis: int, coord: float, start: float, end: float, z0: float, z1: float,
         thickness: float) -> WallBox:
    along_centre, length = (start + end) / 2, end - start
    if axis == 0:
        centre = (along_centre, coord, (z0 + z1) / 2)
        size = (length, thickness, z1 - z0)
    else:
        centre = (coord, along_centre, (z0 + z1) / 2)
        size = (thickness, length, z1 - z0)
    return WallBox(centre, size)
