"""What an agent sees: view cone from the head, range, and line of sight to sample points.

A target (a body at its true pose, or the place a human believes an object to be) is a box with
sample points inside it. A sample point counts when it is inside the viewer's cone (circular,
``fov/2`` around the gaze) and range, and the first thing the ray to it hits is the target itself,
or is no nearer than where the ray enters the target's box (minus ``occlusion_epsilon_m``): faces
behind or inside the target do not occlude it. The target is seen when the counted fraction of its
samples reaches ``visible_fraction``. Cheap culling (bounding sphere against cone and range) comes
first, then every remaining ray of every viewer goes into one `RayCaster.first_hits` call.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from reasoner.geometry import box_centres, dot3, ray_box_entry, sample_points
from reasoner.raycast import RayCaster

NO_BODY = -3
"""Target body id for a place that is no body (a believed pose)."""


@dataclass(frozen=True)
class Viewer:
    """An eye: position, unit gaze, cone half-angle cosine and range."""

    eye: np.ndarray  # (3,)
    gaze: np.ndarray  # (3,) unit
    half_fov_rad: float
    view_range: float


@dataclass(frozen=True, eq=False)
class Targets:
    """Boxes to look at: poses ``(T, 4)``, half-extents ``(T, 3)``, body ids ``(T,)``."""

    pose: np.ndarray
    half: np.ndarray
    body: np.ndarray

    def __len__(self) -> int:
        return len(self.pose)

    @cached_property
    def centres(self) -> np.ndarray:
        """``(T, 3)`` the boxes' centres (computed once, whatever the number of viewers)."""
        return box_centres(self.pose, self.half)

    @cached_property
    def radius(self) -> np.ndarray:
        """``(T,)`` the radii of the boxes' bounding spheres."""
        radius: np.ndarray = np.sqrt((self.half * self.half).sum(axis=1))
        return radius


def gaze_vector(yaw: float, pitch: float) -> np.ndarray:
    """Unit gaze of a head turned by yaw (about z, 0 along +x) and pitch (up positive)."""
    return np.array([np.cos(yaw) * np.cos(pitch), np.sin(yaw) * np.cos(pitch), np.sin(pitch)])


def coarse_cull(viewer: Viewer, targets: Targets) -> np.ndarray:
    """``(T,)`` targets whose bounding sphere may touch the cone within range."""
    return coarse_cull_all([viewer], targets)[0]


def coarse_cull_all(viewers: Sequence[Viewer], targets: Targets) -> np.ndarray:
    """``(V, T)`` per viewer, the targets whose bounding sphere may touch her cone within range.

    A cull only: a target left out has no sample point in the cone and range (the samples lie
    inside the box, so inside its bounding sphere, and strictly so unless ``sample_shrink`` is
    1), so rounding here never changes what is seen, only what is looked at."""
    return _cull(viewers, targets.centres, targets.radius)


def _cull(viewers: Sequence[Viewer], centres: np.ndarray, radius: np.ndarray) -> np.ndarray:
    """`coarse_cull_all` of the spheres ``centres`` ``(T, 3)``, ``radius`` ``(T,)``."""
    if len(centres) == 0 or not viewers:
        return np.zeros((len(viewers), len(centres)), dtype=bool)
    eyes = np.array([v.eye for v in viewers], dtype=float)
    gazes = np.array([v.gaze for v in viewers], dtype=float)
    offset = centres[None, :, :] - eyes[:, None, :]  # (V, T, 3)
    distance = np.sqrt(np.einsum("vtk,vtk->vt", offset, offset))
    in_range = distance - radius[None, :] <= np.array([v.view_range for v in viewers])[:, None]
    half_fov = np.array([v.half_fov_rad for v in viewers])
    with np.errstate(invalid="ignore", divide="ignore"):
        cos = np.einsum("vtk,vk->vt", offset, gazes) / distance
        angle = np.arccos(np.clip(cos, -1.0, 1.0))
        spread = np.arcsin(np.clip(radius[None, :] / np.maximum(distance, 1e-9), 0.0, 1.0))
    near = distance <= radius[None, :]
    cone = near | (angle - spread <= half_fov[:, None]) | (half_fov >= np.pi)[:, None]
    result: np.ndarray = in_range & cone
    return result


_CULL_FROM = 32
"""Targets from which a request culls by bounding spheres first (below, the cull costs more
than the rays' own cone and range test it saves; it never changes what is seen)."""


@dataclass
class _Request:
    """Viewers looking at the same chosen targets (one `RayBatch.add_views` call)."""

    viewers: list[Viewer]
    targets: Targets
    chosen: np.ndarray  # target indices that may be seen by one of the viewers
    points: np.ndarray  # (len(chosen), S, 3) their sample points
    picks: list[np.ndarray]  # per viewer, the positions in ``chosen`` her cone may reach


@dataclass
class RayBatch:
    """Collects the rays of several viewers' targets, casts them once, counts visible samples.

    Args:
        unit: unit-box sample pattern ``(S, 3)``.
        shrink: samples at this fraction of the half-extents.
        epsilon: tolerance on the target's entry distance.
        min_fraction: the visible fraction a target needs.

    The requests are only recorded when added: `cast` works out the rays of every (viewer,
    target, sample point) of all of them in one vectorised pass (the same arithmetic, element
    for element, as one pass per request: the view cone, the range, the target's entry
    distance), casts them in one `RayCaster.first_hits` call and counts each block's samples.
    """

    unit: np.ndarray
    shrink: float
    epsilon: float
    min_fraction: float
    _requests: list[_Request] = field(default_factory=list)
    _blocks: int = 0
    _count: int | None = 0

    def add(self, viewer: Viewer, targets: Targets, only: np.ndarray | None = None,
            points: np.ndarray | None = None) -> int:
        """Queue the rays of one viewer towards some targets; returns the block's handle."""
        return self.add_views([viewer], targets, only, points)[0]

    def add_views(self, viewers: Sequence[Viewer], targets: Targets,
                  only: np.ndarray | None = None, points: np.ndarray | None = None) -> list[int]:
        """Queue the rays of several viewers towards the same targets; returns one block handle
        per viewer (the index of its result in `cast`'s list).

        ``points`` ``(T, S, 3)`` are the targets' sample points when the caller caches them;
        ``only`` ``(T,)`` restricts the targets. Each viewer gets rays only towards the targets
        her own cone and range may reach (`coarse_cull_all`), not towards every target another
        viewer of the request may see.
        """
        if not viewers:
            return []
        candidates = np.arange(len(targets)) if only is None else np.flatnonzero(only)
        if len(candidates) > _CULL_FROM:  # most targets of a big place are out
            cull = _cull(viewers, targets.centres[candidates], targets.radius[candidates])
        else:  # a few: the cone test of the samples settles them as cheaply
            cull = np.ones((len(viewers), len(candidates)), dtype=bool)
        pick = cull.any(axis=0)
        chosen = candidates[pick]
        cull = cull[:, pick]
        if points is None:
            points = sample_points(targets.pose[chosen], targets.half[chosen], self.unit,
                                   self.shrink)
        else:
            points = points[chosen]
        picks = [np.flatnonzero(mine) for mine in cull]
        self._requests.append(_Request(list(viewers), targets, chosen, points, picks))
        self._count = None
        handles = list(range(self._blocks, self._blocks + len(viewers)))
        self._blocks += len(viewers)
        return handles

    @property
    def ray_count(self) -> int:
        """Rays queued so far."""
        if self._count is None:
            self._count = int(self._rays()[0].sum())
        return self._count

    def _rays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Every (viewer, chosen target) pair of every request, viewer by viewer: the mask of
        its samples that get a ray ``(P, S)``, the pairs' eyes ``(P, 3)``, the directions and
        distances to the samples ``(P, S, 3)``, ``(P, S)``, and the pair's target ``(P,)``
        (an index into its request's targets)."""
        samples = len(self.unit)
        eyes, gazes, cos_half, ranges, points, target = [], [], [], [], [], []
        for request in self._requests:
            for viewer, pick in zip(request.viewers, request.picks, strict=True):
                count = len(pick)
                eyes.append(np.broadcast_to(viewer.eye, (count, 3)))
                gazes.append(np.broadcast_to(viewer.gaze, (count, 3)))
                cos_half.append(np.full(count, np.cos(viewer.half_fov_rad)
                                        if viewer.half_fov_rad < np.pi else -2.0))
                ranges.append(np.full(count, float(viewer.view_range)))
                points.append(request.points[pick])
                target.append(request.chosen[pick])
        if not eyes:
            empty = np.zeros((0, samples, 3))
            return (np.zeros((0, samples), dtype=bool), np.zeros((0, 3)), empty,
                    np.zeros((0, samples)), np.zeros(0, dtype=int))
        eye = np.concatenate(eyes)
        offset = np.concatenate(points) - eye[:, None, :]
        distance = np.sqrt(dot3(offset, offset))
        with np.errstate(invalid="ignore", divide="ignore"):
            direction = offset / distance[..., None]
            cosine = dot3(direction, np.concatenate(gazes)[:, None, :])
        mask = (distance <= np.concatenate(ranges)[:, None]) & (distance > 1e-9)
        mask &= cosine >= np.concatenate(cos_half)[:, None]
        need = max(int(np.ceil(self.min_fraction * samples - 1e-9)), 1)
        mask &= (mask.sum(axis=1) >= need)[:, None]
        return mask, eye, direction, distance, np.concatenate(target)

    def cast(self, caster: RayCaster) -> list[np.ndarray]:
        """Cast everything; per block, a ``(T,)`` bool array: target seen."""
        mask, eye, direction, distance, target = self._rays()
        pair, sample = np.nonzero(mask)
        self._count = len(pair)
        if self._count:
            ray_pair = pair
            origins = eye[ray_pair]
            dirs = direction[pair, sample]
            dist = distance[pair, sample]
            # every request's targets in one table; the pair's row in it
            table = [r.targets for r in self._requests]
            base = np.concatenate([[0], np.cumsum([len(t) for t in table])[:-1]]).astype(int)
            sizes = [sum(len(pick) for pick in r.picks) for r in self._requests]
            row = (target + np.repeat(base, sizes))[ray_pair]
            pose = np.concatenate([t.pose for t in table])[row]
            half = np.concatenate([t.half for t in table])[row]
            body = np.concatenate([t.body for t in table]).astype(int)[row]
            centres = np.concatenate([t.centres for t in table])[row]
            entry = np.minimum(ray_box_entry(origins, dirs, centres, half, pose[:, 3]), dist)
            # runs of rays from one eye: one viewer's block of one request
            viewer_of = np.repeat(np.arange(self._blocks), _viewer_sizes(self._requests))
            block = viewer_of[ray_pair]
            starts = np.flatnonzero(np.concatenate([[True], block[1:] != block[:-1]]))
            stops = np.append(starts[1:], len(block))
            segments = list(zip(starts.tolist(), stops.tolist(), strict=True))
            hit, hit_dist = caster.first_hits(origins, dirs, limit=entry - self.epsilon,
                                              segments=segments)
            clear = (hit == body) | (hit_dist >= entry - self.epsilon)
        else:
            clear = np.zeros(0, dtype=bool)
        counts = np.zeros(mask.shape, dtype=bool)
        counts[mask] = clear
        seen_pair = counts.sum(axis=1) / len(self.unit) >= self.min_fraction - 1e-12
        any_ray = mask.any(axis=1)
        results = []
        offset = 0
        for request in self._requests:
            for pick in request.picks:
                count = len(pick)
                seen = np.zeros(len(request.targets), dtype=bool)
                rows = any_ray[offset:offset + count]
                seen[request.chosen[pick][rows]] = seen_pair[offset:offset + count][rows]
                results.append(seen)
                offset += count
        return results


def _viewer_sizes(requests: Sequence[_Request]) -> list[int]:
    return [len(pick) for r in requests for pick in r.picks]
