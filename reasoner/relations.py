"""isOn, isIn and isNextTo from poses: vectorised predicates over rows x columns of bodies.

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
neighbour).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from reasoner.config import GeometryConfig
from reasoner.geometry import box_centres, in_footprint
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


def support_matrix(world: Arrangement, rows: np.ndarray, cols: np.ndarray,
                   config: GeometryConfig) -> np.ndarray:
    """``(R, C)`` whether row body rests on column body (before choosing one)."""
    layout, pose, present = world.layout, world.pose, world.present
    centres = box_centres(pose[rows], layout.half[rows])
    over = in_footprint(centres[:, :2], pose[cols], layout.half[cols], layout.round[cols])
    top = pose[cols, 2] + 2 * layout.half[cols, 2]
    gap = np.abs(pose[rows, 2][:, None] - top[None, :])
    ok = over & (gap < config.on_tolerance_m) & present[cols][None, :]
    # A rests on B only from above: A's bottom is over B's middle (bodies that interpenetrate,
    # e.g. all at the origin before they are placed, do not rest on one another)
    ok &= pose[rows, 2][:, None] > (pose[cols, 2] + layout.half[cols, 2])[None, :]
    return ok & (rows[:, None] != cols[None, :])


def container_matrix(world: Arrangement, rows: np.ndarray, cols: np.ndarray,
                     row_pose: np.ndarray | None = None) -> np.ndarray:
    """``(R, C)`` whether row body's centre is inside column container's box.

    ``row_pose`` ``(R, 4)`` replaces the rows' poses (a believed pose tested against the true
    containers).
    """
    layout, pose, present = world.layout, world.pose, world.present
    centres = box_centres(pose[rows] if row_pose is None else row_pose, layout.half[rows])
    over = in_footprint(centres[:, :2], pose[cols], layout.half[cols], layout.round[cols])
    bottom = pose[cols, 2]
    top = bottom + 2 * layout.half[cols, 2]
    z = centres[:, 2][:, None]
    inside = over & (z >= bottom[None, :]) & (z <= top[None, :])
    bigger = layout.volume[cols][None, :] > layout.volume[rows][:, None]
    usable = (layout.container[cols] & present[cols])[None, :]
    return inside & bigger & usable & (rows[:, None] != cols[None, :])


def pick_support(world: Arrangement, rows: np.ndarray, config: GeometryConfig) -> np.ndarray:
    """The support each row body rests on, ``-1`` for none, ``(R,)``."""
    layout, pose = world.layout, world.pose
    cols = np.arange(len(layout))
    ok = support_matrix(world, rows, cols, config)
    if ok.size == 0:
        return np.full(len(rows), -1)
    top = pose[:, 2] + 2 * layout.half[:, 2]
    gap = np.abs(pose[rows, 2][:, None] - top[None, :])
    area = 4 * layout.half[:, 0] * layout.half[:, 1]
    score = np.where(ok, gap + 1e-9 * area[None, :], np.inf)
    best = score.argmin(axis=1)
    return np.where(ok.any(axis=1), best, -1)


def pick_container(world: Arrangement, rows: np.ndarray,
                   row_pose: np.ndarray | None = None) -> np.ndarray:
    """The innermost container each row body is in, ``-1`` for none, ``(R,)`` (``row_pose`` as
    in `container_matrix`)."""
    layout = world.layout
    cols = np.flatnonzero(layout.container)
    if len(cols) == 0 or len(rows) == 0:
        return np.full(len(rows), -1)
    ok = container_matrix(world, rows, cols, row_pose)
    score = np.where(ok, layout.volume[cols][None, :], np.inf)
    return np.where(ok.any(axis=1), cols[score.argmin(axis=1)], -1)


def pick_room(world: Arrangement, rows: np.ndarray) -> np.ndarray:
    """The room each row body is in (furniture: the room the scenario gives), ``(R,)``."""
    layout, pose = world.layout, world.pose
    if len(layout.room_names) == 0 or len(rows) == 0:
        return np.full(len(rows), -1)
    xy = box_centres(pose[rows], layout.half[rows])[:, :2]
    inside = ((xy[:, None, :] >= layout.room_min[None, :, :] - 1e-9)
              & (xy[:, None, :] <= layout.room_max[None, :, :] + 1e-9)).all(axis=2)
    found = np.where(inside.any(axis=1), inside.argmax(axis=1), -1)
    fixed = layout.fixed_room[rows]
    return np.where(fixed >= 0, fixed, found)


def next_to_matrix(world: Arrangement, rows: np.ndarray, placed: Placement,
                   config: GeometryConfig) -> np.ndarray:
    """``(R, N)`` isNextTo between row objects and every body; symmetric by construction.

    ``placed`` is where every body of the world is held now.
    """
    layout, pose, present = world.layout, world.pose, world.present
    support, container, room = placed.support, placed.container, placed.room
    cols = np.arange(len(layout))
    centres = box_centres(pose, layout.half)
    delta = centres[rows, None, :2] - centres[None, :, :2]
    distance = np.sqrt((delta**2).sum(axis=2))
    extent = layout.extent
    e_r, e_c = extent[rows][:, None], extent[None, :]
    bound = (e_r + e_c) / 2 + config.next_to_factor * np.minimum(e_r, e_c)
    level = np.abs(pose[rows, 2][:, None] - pose[None, :, 2]) < config.next_to_level_m
    ok = (distance < bound) & level
    ok &= room[rows][:, None] == room[None, :]
    ok &= room[rows][:, None] >= 0
    ok &= container[rows][:, None] == container[None, :]
    ok &= support[rows][:, None] != cols[None, :]
    ok &= support[None, :] != rows[:, None]
    ok &= present[None, :] & present[rows][:, None]
    ok &= layout.is_object[rows][:, None]
    # furniture takes part only as a neighbour of an object
    ok &= rows[:, None] != cols[None, :]
    return ok
