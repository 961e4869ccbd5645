"""Small vectorised geometry helpers shared by relations, visibility and reach.

Poses are ``(N, 4)`` float arrays ``x, y, z, yaw`` (yaw in radians) of each body's footprint
centre at its bottom, and shapes are described by their local half-extents ``(N, 3)`` (shapes.py
normalises every mesh so that its bounding box is centred on the footprint, bottom at z = 0).
"""

from __future__ import annotations

import numpy as np


def box_centres(pose: np.ndarray, half: np.ndarray) -> np.ndarray:
    """Centres of the bodies' bounding boxes, ``(N, 3)``."""
    centres = pose[:, :3].copy()
    centres[:, 2] += half[:, 2]
    return centres


def dot3(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The dot products of 3-vectors along the last axis of ``a`` and ``b`` (broadcast).

    The sum is taken as ``(a0 b0 + a2 b2) + a1 b1``: the order in which numpy's einsum (``"ij,
    ij->i"``, ``"psk,pk->ps"``...) adds the three products, so the same bits as the einsum the
    ray code used before, in less time once there are a few thousand rows (the samples of an
    update's targets).
    """
    out: np.ndarray = a[..., 0] * b[..., 0]
    out += a[..., 2] * b[..., 2]
    out += a[..., 1] * b[..., 1]
    return out


def unit_samples(count: int) -> np.ndarray:
    """Deterministic sample points in the unit box ``[-1, 1]^3``: centre, face centres, corners,
    then interior points of a Halton sequence, ``(count, 3)``.

    >>> unit_samples(3).tolist()
    [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]]
    """
    fixed = [(0.0, 0.0, 0.0)]
    for axis in range(3):
        for sign in (1.0, -1.0):
            point = [0.0, 0.0, 0.0]
            point[axis] = sign
            fixed.append(tuple(point))
    fixed += [(sx, sy, sz) for sx in (1.0, -1.0) for sy in (1.0, -1.0) for sz in (1.0, -1.0)]
    points = np.array(fixed[:count], dtype=float)
    extra = count - len(points)
    if extra > 0:
        halton = np.array([[_halton(i + 1, base) for base in (2, 3, 5)] for i in range(extra)])
        points = np.vstack([points, 2 * halton - 1])
    return points


def _halton(index: int, base: int) -> float:
    result, fraction = 0.0, 1.0
    while index > 0:
        fraction /= base
        result += fraction * (index % base)
        index //= base
    return result


def sample_points(pose: np.ndarray, half: np.ndarray, unit: np.ndarray,
                  shrink: float) -> np.ndarray:
    """World sample points of each body's bounding box, ``(N, S, 3)``."""
    local = unit[None, :, :] * (half[:, None, :] * shrink)
    cos, sin = np.cos(pose[:, 3])[:, None], np.sin(pose[:, 3])[:, None]
    world = np.empty_like(local)
    world[..., 0] = cos * local[..., 0] - sin * local[..., 1]
    world[..., 1] = sin * local[..., 0] + cos * local[..., 1]
    world[..., 2] = local[..., 2]
    return world + box_centres(pose, half)[:, None, :]


def ray_box_entry(origins: np.ndarray, directions: np.ndarray, centres: np.ndarray,
                  half: np.ndarray, yaw: np.ndarray) -> np.ndarray:
    """Distance along each ray at which it enters its own oriented box (slab method), ``(R,)``.

    0 when the origin is inside the box, ``inf`` when the ray misses it. Directions are unit.
    """
    cos, sin = np.cos(yaw), np.sin(yaw)
    rx, ry = origins[:, 0] - centres[:, 0], origins[:, 1] - centres[:, 1]
    local_o = (cos * rx + sin * ry, cos * ry - sin * rx, origins[:, 2] - centres[:, 2])
    dx, dy = directions[:, 0], directions[:, 1]
    local_d = (cos * dx + sin * dy, cos * dy - sin * dx, directions[:, 2])
    near = np.full(len(origins), -np.inf)
    far = np.full(len(origins), np.inf)
    for axis in range(3):
        o, d, h = local_o[axis], local_d[axis], half[:, axis]
        d = np.where(np.abs(d) < 1e-12, 1e-12, d)
        t1, t2 = (-h - o) / d, (h - o) / d
        np.maximum(near, np.minimum(t1, t2), out=near)
        np.minimum(far, np.maximum(t1, t2), out=far)
    miss = (near > far) | (far < 0)
    return np.where(miss, np.inf, np.maximum(near, 0.0))


def in_footprint_of(points_xy: np.ndarray, pose: np.ndarray, half: np.ndarray,
                    round_: np.ndarray) -> np.ndarray:
    """Whether each point lies over the footprint (rectangle or disc) of its body: ``(P,)``
    for points ``(P, 2)`` and, for each, its body's pose ``(P, 4)``, half-extents ``(P, 3)``
    and disc flag ``(P,)``.

    >>> pose = np.array([[0.0, 0.0, 0.0, np.pi / 2]] * 2)  # a 2 x 1 table turned a quarter
    >>> in_footprint_of(np.array([[0.0, 0.9], [0.9, 0.0]]), pose,
    ...                 np.array([[1.0, 0.5, 0.4]] * 2), np.array([False, False])).tolist()
    [True, False]
    """
    cos, sin = np.cos(pose[:, 3]), np.sin(pose[:, 3])
    dx, dy = points_xy[:, 0] - pose[:, 0], points_xy[:, 1] - pose[:, 1]
    local_x, local_y = cos * dx + sin * dy, -sin * dx + cos * dy
    rect = (np.abs(local_x) <= half[:, 0]) & (np.abs(local_y) <= half[:, 1])
    radius = half[:, 0]
    disc = (local_x * local_x + local_y * local_y) <= radius * radius  # x * x is x**2, exactly
    return np.where(round_, disc, rect)
