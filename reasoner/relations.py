"""isOn, isIn and isNextTo from poses: vectorised predicates over pairs of bodies near each other.

The same code computes the robot's true facts and each human's facts from her *believed* poses
(SPARK's approach), so her facts stay as consistent as the robot's. Definitions (DESIGN.md):

- isOn(A, B): A's centre is over B's top footprint and ``|A.zmin - B.zmax| < on_tolerance_m``
  (and A's bottom is above B's middle); of several candidates the closest in z (then the
  smallest) wins: isOn is functional.
- isIn(A, C): A's centre is inside container C's box (the innermost one when nested), and
  isIn(A, room): A's centre is over the room's rectangle.
- isNextTo(A, B): same room, same container, bottoms within ``next_to_level_m``, neither on the
  other, horizontal centre distance below ``(e_A + e_B)/2 + next_to_factor * min(e_A, e_B)``.

Every function takes an `Arrangement` of the world (the poses and a ``present`` mask: in a
human's world, objects she holds no belief about are absent and can be nobody's support or
neighbour). Each tests only the pairs of bodies whose rectangles on the floor plan bound where
its relation can hold (grid.py), so the cost is linear in the bodies, not quadratic; the exact
test of a pair is the same whichever pairs are candidates.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from reasoner.config import GeometryConfig
from reasoner.geometry import box_centres, in_footprint_of
from reasoner.grid import overlapping_pairs
from reasoner.layout import Layout


@dataclass(frozen=True, eq=False)
class Arrangement:
    """One world's bodies as the relations see them: the true world, or a human's believed one.

    Attributes:
        layout: the bodies' constants.
        pose: ``(N, 4)`` poses (x, y, z of the bottom, yaw).
        present: ``(N,)`` the bodies in this world.
    """

    layout: Layout
    pose: np.ndarray
    present: np.ndarray


@dataclass(frozen=True, eq=False)
class Placement:
    """Where every body of a world is held, ``(N,)`` each, ``-1`` for none: the support it rests
    on, its innermost container, its room (an index into ``Layout.room_names``)."""

    support: np.ndarray
    container: np.ndarray
    room: np.ndarray


_MARGIN = 1e-9
"""Rectangles are widened by this (relative and absolute) so that rounding in an exact test
never accepts a pair the rectangles left out."""


def support_pairs(world: Arrangement, rows: np.ndarray, cols: np.ndarray,
                  config: GeometryConfig) -> tuple[np.ndarray, np.ndarray]:
    """``(k, j)`` the positions in ``rows`` and ``cols`` of every row body that rests on a
    column body (before choosing one), sorted by row, then column."""
    layout, pose, present, half = world.layout, world.pose, world.present, world.layout.half
    centres = box_centres(pose[rows], half[rows])
    k, j = _over_footprints(world, centres, cols)
    a, b = rows[k], cols[j]
    over = in_footprint_of(centres[k, :2], pose[b], half[b], layout.round[b])
    gap = np.abs(pose[a, 2] - (pose[b, 2] + 2 * half[b, 2]))
    ok = over & (gap < config.on_tolerance_m) & present[b]
    # A rests on B only from above: A's bottom is over B's middle (bodies that interpenetrate,
    # e.g. all at the origin before they are placed, do not rest on one another)
    ok &= pose[a, 2] > pose[b, 2] + half[b, 2]
    ok &= a != b
    return k[ok], j[ok]


def container_pairs(world: Arrangement, rows: np.ndarray, cols: np.ndarray,
                    row_pose: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """``(k, j)`` the positions in ``rows`` and ``cols`` of every row body whose centre is
    inside a column container's box, sorted by row, then column.

    ``row_pose`` ``(R, 4)`` replaces the rows' poses (a believed pose tested against the true
    containers).
    """
    layout, pose, present, half = world.layout, world.pose, world.present, world.layout.half
    centres = box_centres(pose[rows] if row_pose is None else row_pose, half[rows])
    k, j = _over_footprints(world, centres, cols)
    a, b = rows[k], cols[j]
    over = in_footprint_of(centres[k, :2], pose[b], half[b], layout.round[b])
    z = centres[k, 2]
    inside = over & (z >= pose[b, 2]) & (z <= pose[b, 2] + 2 * half[b, 2])
    bigger = layout.volume[b] > layout.volume[a]
    ok = inside & bigger & layout.container[b] & present[b] & (a != b)
    return k[ok], j[ok]


def _over_footprints(world: Arrangement, centres: np.ndarray, cols: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray]:
    """Candidate (row, column) positions: the row centre is within the column footprint's
    bounding circle (its rectangle whatever the yaw; a disc's is its own)."""
    radius = world.layout.footprint_radius[cols, None] * (1 + _MARGIN) + _MARGIN
    middle = world.pose[cols, :2]
    points = centres[:, :2]
    return overlapping_pairs(points, points, middle - radius, middle + radius)


def pick_support(world: Arrangement, rows: np.ndarray, config: GeometryConfig) -> np.ndarray:
    """The support each row body rests on, ``-1`` for none, ``(R,)``: of several, the closest
    in z, then the smallest, then the first."""
    layout, pose = world.layout, world.pose
    k, b = support_pairs(world, rows, np.flatnonzero(world.present), config)
    top = pose[b, 2] + 2 * layout.half[b, 2]
    area = 4 * layout.half[b, 0] * layout.half[b, 1]
    return _best(len(rows), k, b, np.abs(pose[rows[k], 2] - top) + 1e-9 * area)


def pick_container(world: Arrangement, rows: np.ndarray,
                   row_pose: np.ndarray | None = None) -> np.ndarray:
    """The innermost container each row body is in, ``-1`` for none, ``(R,)`` (``row_pose`` as
    in `container_pairs`)."""
    cols = world.layout.containers
    cols = cols[world.present[cols]]
    k, j = container_pairs(world, rows, cols, row_pose)
    return _best(len(rows), k, cols[j], world.layout.volume[cols[j]])


def _best(rows: int, k: np.ndarray, body: np.ndarray, score: np.ndarray) -> np.ndarray:
    """``(rows,)`` per row, the body of its pair of least score (ties: the lowest body), -1
    for a row without pairs."""
    best = np.full(rows, -1)
    if len(k):
        order = np.lexsort((body, score, k))
        first = np.ones(len(order), dtype=bool)
        first[1:] = k[order][1:] != k[order][:-1]
        best[k[order][first]] = body[order][first]
    return best


def pick_room(world: Arrangement, rows: np.ndarray) -> np.ndarray:
    """The room each row body is in (furniture: the room the scenario gives; of overlapping
    rooms, the first), ``(R,)``."""
    layout, pose = world.layout, world.pose
    xy = box_centres(pose[rows], layout.half[rows])[:, :2]
    k, j = overlapping_pairs(xy, xy, layout.room_min - 1e-9, layout.room_max + 1e-9)
    first = np.ones(len(k), dtype=bool)  # the pairs come sorted by row, then room
    first[1:] = k[1:] != k[:-1]
    found = np.full(len(rows), -1)
    found[k[first]] = j[first]
    fixed = layout.fixed_room[rows]
    return np.where(fixed >= 0, fixed, found)


def next_to_pairs(world: Arrangement, rows: np.ndarray, placed: Placement,
                  config: GeometryConfig) -> tuple[np.ndarray, np.ndarray]:
    """``(a, b)``: every row object ``a`` and body ``b`` next to each other (furniture takes part
    only as an object's neighbour), sorted by ``a``, then ``b``; symmetric by construction.

    ``placed`` is where every body of the world is held now. Candidates: a row's square of
    half side ``(1/2 + factor) e_a`` around its centre overlaps a body's of half side ``e_b / 2``
    (``e`` the larger side of a footprint), as the bound ``(e_a + e_b) / 2 + factor min(e_a,
    e_b)`` is no larger than their sum.
    """
    layout, pose, present = world.layout, world.pose, world.present
    support, container, room = placed.support, placed.container, placed.room
    centres = box_centres(pose, layout.half)
    extent = layout.extent
    live = rows[layout.is_object[rows] & present[rows]]
    cols = np.flatnonzero(present)
    reach = (0.5 + max(config.next_to_factor, 0.0)) * extent[live] * (1 + _MARGIN) + _MARGIN
    own = 0.5 * extent[cols] * (1 + _MARGIN) + _MARGIN
    k, j = overlapping_pairs(centres[live, :2] - reach[:, None], centres[live, :2] + reach[:, None],
                             centres[cols, :2] - own[:, None], centres[cols, :2] + own[:, None])
    a, b = live[k], cols[j]
    delta = centres[a, :2] - centres[b, :2]
    distance = np.sqrt((delta**2).sum(axis=1))
    e_a, e_b = extent[a], extent[b]
    bound = (e_a + e_b) / 2 + config.next_to_factor * np.minimum(e_a, e_b)
    level = np.abs(pose[a, 2] - pose[b, 2]) < config.next_to_level_m
    ok = (distance < bound) & level
    ok &= (room[a] == room[b]) & (room[a] >= 0)
    ok &= container[a] == container[b]
    ok &= (support[a] != b) & (support[b] != a)
    ok &= a != b
    return a[ok], b[ok]
