"""Geometry a person would see is wrong on a floor plan, checked before anything is built.

The reasoner trusts the scenario's geometry: two rooms sharing floor, a table through a wall, a
person standing inside a wardrobe or a book put beside its table by a large ``offset`` all load
and play, with facts that silently differ from what the file says (the book is on nothing). So
the loader checks, on the floor plan (everything stands on the floor, z up):

- rooms: two rectangles may share a wall, not floor;
- furniture: its footprint (a box's rotated rectangle, a cylinder's disc) stays inside its room
  and does not interpenetrate another piece;
- agents: nobody stands inside a piece of furniture;
- objects: ``on`` with an ``offset`` keeps the object's centre over the support's top (else the
  reasoner's isOn does not hold), and ``in`` a container the object fits (its centre below the
  container's top and a smaller volume, else isIn does not hold).

A mesh's true outline is not known without loading it (and a table's legs leave room for a
chair), so mesh shapes are left out of these checks. Pairs are found with a uniform grid over
the bounding rectangles, so the cost grows with the number of bodies, not its square.
"""

from __future__ import annotations

import math
import statistics
from collections import defaultdict
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

from scenarios.format.model import ShapeDef

Point = tuple[float, float]
Box = tuple[Point, Point]
_MAX_CELLS = 64
"""A rectangle covering more grid cells than this is compared with every other one instead
(a very large room among small ones must not fill the grid)."""


@dataclass(frozen=True)
class Footprint:
    """A body's outline on the floor: a convex polygon (counter-clockwise) or a disc."""

    centre: Point
    corners: tuple[Point, ...] = ()
    radius: float = 0.0

    @property
    def bounds(self) -> Box:
        """The axis-aligned rectangle around the outline."""
        if not self.corners:
            (x, y), r = self.centre, self.radius
            return (x - r, y - r), (x + r, y + r)
        xs = [c[0] for c in self.corners]
        ys = [c[1] for c in self.corners]
        return (min(xs), min(ys)), (max(xs), max(ys))

    def signed_distance(self, point: Point) -> float:
        """Distance from a point to the outline: negative inside (minus the depth)."""
        if not self.corners:
            return math.dist(point, self.centre) - self.radius
        inside = -math.inf
        outside = math.inf
        n = len(self.corners)
        for i in range(n):
            a, b = self.corners[i], self.corners[(i + 1) % n]
            dx, dy = b[0] - a[0], b[1] - a[1]
            length = math.hypot(dx, dy)
            inside = max(inside, (dy * (point[0] - a[0]) - dx * (point[1] - a[1])) / length)
            outside = min(outside, _segment_distance(point, a, b))
        return inside if inside <= 0 else outside


def footprint(shape: ShapeDef, xy: Sequence[float], yaw_deg: float) -> Footprint | None:
    """The outline of a box or cylinder standing at ``xy``; None for a mesh."""
    centre = (float(xy[0]), float(xy[1]))
    if shape.kind == "cylinder" and shape.radius is not None:
        return Footprint(centre, radius=shape.radius)
    if shape.kind != "box" or shape.size is None:
        return None
    hx, hy = shape.size[0] / 2, shape.size[1] / 2
    cos, sin = math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg))
    corners = tuple((centre[0] + cos * x - sin * y, centre[1] + sin * x + cos * y)
                    for x, y in ((hx, hy), (-hx, hy), (-hx, -hy), (hx, -hy)))
    return Footprint(centre, corners)


def overlap_depth(a: Footprint, b: Footprint) -> float:
    """How deep two outlines interpenetrate (> 0), or minus their gap (<= 0)."""
    if not a.corners and not b.corners:
        return a.radius + b.radius - math.dist(a.centre, b.centre)
    if not a.corners or not b.corners:
        disc, polygon = (a, b) if not a.corners else (b, a)
        return disc.radius - polygon.signed_distance(disc.centre)
    depth = math.inf
    for polygon in (a, b):  # separating axes: the edge normals of both
        n = len(polygon.corners)
        for i in range(n):
            p, q = polygon.corners[i], polygon.corners[(i + 1) % n]
            axis = (q[1] - p[1], p[0] - q[0])
            length = math.hypot(*axis)
            axis = (axis[0] / length, axis[1] / length)
            lo_a, hi_a = _project(a.corners, axis)
            lo_b, hi_b = _project(b.corners, axis)
            depth = min(depth, min(hi_a, hi_b) - max(lo_a, lo_b))
    return depth


def size_of(shape: ShapeDef) -> tuple[float, float, float] | None:
    """A box's or cylinder's bounding sides (x, y, z); None for a mesh."""
    if shape.kind == "box" and shape.size is not None:
        return shape.size
    if shape.kind == "cylinder" and shape.radius is not None and shape.height is not None:
        return (2 * shape.radius, 2 * shape.radius, shape.height)
    return None


def volume_of(shape: ShapeDef) -> float | None:
    """The bounding-box volume the reasoner compares to decide what is inside what."""
    size = size_of(shape)
    return None if size is None else size[0] * size[1] * size[2]


def outside(box: Box, room: Box, margin: float) -> bool:
    """Whether a rectangle reaches more than ``margin`` past a room's rectangle."""
    (x0, y0), (x1, y1) = box
    (rx0, ry0), (rx1, ry1) = room
    return x0 < rx0 - margin or y0 < ry0 - margin or x1 > rx1 + margin or y1 > ry1 + margin


def box_overlap(a: Box, b: Box) -> tuple[float, float]:
    """The sides of the intersection of two rectangles (negative when they are apart)."""
    return (min(a[1][0], b[1][0]) - max(a[0][0], b[0][0]),
            min(a[1][1], b[1][1]) - max(a[0][1], b[0][1]))


def candidate_pairs(boxes: Sequence[Box]) -> Iterator[tuple[int, int]]:
    """Every ``(i, j)``, ``i < j``, whose closed rectangles overlap, in order of ``j`` then ``i``.

    The rectangles are hashed into a grid of cells the size of a typical rectangle; one that
    covers many cells is compared with all the others directly.
    """
    if not boxes:
        return
    sides = [max(hi[0] - lo[0], hi[1] - lo[1]) for lo, hi in boxes]
    cell = max(statistics.median(sides), 1e-6)
    grid: dict[tuple[int, int], list[int]] = defaultdict(list)
    big: list[int] = []
    for j, (lo, hi) in enumerate(boxes):
        x0, y0 = math.floor(lo[0] / cell), math.floor(lo[1] / cell)
        x1, y1 = math.floor(hi[0] / cell), math.floor(hi[1] / cell)
        cells = [(x, y) for x in range(x0, x1 + 1) for y in range(y0, y1 + 1)] \
            if (x1 - x0 + 1) * (y1 - y0 + 1) <= _MAX_CELLS else None
        seen: set[int] = set()
        earlier = [i for c in cells for i in grid.get(c, ())] if cells is not None \
            else range(j)
        for i in sorted({*earlier, *big}):
            if i not in seen and _touch(boxes[i], boxes[j]):
                seen.add(i)
                yield i, j
        if cells is None:
            big.append(j)
        else:
            for c in cells:
                grid[c].append(j)


def _touch(a: Box, b: Box) -> bool:
    return a[0][0] <= b[1][0] and b[0][0] <= a[1][0] and a[0][1] <= b[1][1] \
        and b[0][1] <= a[1][1]


def _project(corners: Sequence[Point], axis: Point) -> tuple[float, float]:
    values = [c[0] * axis[0] + c[1] * axis[1] for c in corners]
    return min(values), max(values)


def _segment_distance(p: Point, a: Point, b: Point) -> float:
    dx, dy = b[0] - a[0], b[1] - a[1]
    length2 = dx * dx + dy * dy
    t = 0.0 if length2 == 0 else max(0.0, min(1.0, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy)
                                                 / length2))
    return math.dist(p, (a[0] + t * dx, a[1] + t * dy))


__all__ = ["Footprint", "box_overlap", "candidate_pairs", "footprint", "outside",
           "overlap_depth", "size_of", "volume_of"]
