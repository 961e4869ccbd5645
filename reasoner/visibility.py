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

import numpy as np

from reasoner.geometry import box_centres, ray_box_entry, sample_points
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


def gaze_vector(yaw: float, pitch: float) -> np.ndarray:
    """Unit gaze of a head turned by yaw (about z, 0 along +x) and pitch (up positive)."""
    return np.array([np.cos(yaw) * np.cos(pitch), np.sin(yaw) * np.cos(pitch), np.sin(pitch)])


def coarse_cull(viewer: Viewer, targets: Targets) -> np.ndarray:
    """``(T,)`` targets whose bounding sphere may touch the cone within range."""
    if len(targets) == 0:
        return np.zeros(0, dtype=bool)
    centres = box_centres(targets.pose, targets.half)
    radius = np.linalg.norm(targets.half, axis=1)
    offset = centres - viewer.eye
    distance = np.linalg.norm(offset, axis=1)
    in_range = distance - radius <= viewer.view_range
    if viewer.half_fov_rad >= np.pi:
        return in_range
    with np.errstate(invalid="ignore", divide="ignore"):
        cos = (offset @ viewer.gaze) / distance
        angle = np.arccos(np.clip(cos, -1.0, 1.0))
        spread = np.arcsin(np.clip(radius / np.maximum(distance, 1e-9), 0.0, 1.0))
    near = distance <= radius
    return in_range & (near | (angle - spread <= viewer.half_fov_rad))


@dataclass
class _Block:
    targets: Targets
    chosen: np.ndarray  # target indices with rays
    first_ray: int
    mask: np.ndarray  # (len(chosen), S) samples that got a ray


@dataclass
class RayBatch:
    """Collects the rays of several viewers' targets, casts them once, counts visible samples.

    Args:
        unit: unit-box sample pattern ``(S, 3)``.
        shrink: samples at this fraction of the half-extents.
        epsilon: tolerance on the target's entry distance.
        min_fraction: the visible fraction a target needs.
    """

    unit: np.ndarray
    shrink: float
    epsilon: float
    min_fraction: float
    blocks: list[_Block] = field(default_factory=list)
    _origins: list[np.ndarray] = field(default_factory=list)
    _dirs: list[np.ndarray] = field(default_factory=list)
    _entry_target: list[np.ndarray] = field(default_factory=list)
    _target_body: list[np.ndarray] = field(default_factory=list)
    _count: int = 0

    def add(self, viewer: Viewer, targets: Targets, only: np.ndarray | None = None,
            points: np.ndarray | None = None) -> int:
        """Queue the rays of one viewer towards some targets; returns the block's handle."""
        return self.add_views([viewer], targets, only, points)[0]

    def add_views(self, viewers: Sequence[Viewer], targets: Targets,
                  only: np.ndarray | None = None, points: np.ndarray | None = None) -> list[int]:
        """Queue the rays of several viewers towards the same targets, vectorised over all of
        them; returns one block handle per viewer.

        ``points`` ``(T, S, 3)`` are the targets' sample points when the caller caches them;
        ``only`` ``(T,)`` restricts the targets.
        """
        if not viewers:
            return []
        samples = len(self.unit)
        pick = np.zeros(len(targets), dtype=bool)
        for viewer in viewers:  # cheap sphere test first: most targets of a big place are out
            pick |= coarse_cull(viewer, targets)
        if only is not None:
            pick &= only
        chosen = np.flatnonzero(pick)
        if points is None:
            points = sample_points(targets.pose[chosen], targets.half[chosen], self.unit,
                                   self.shrink)
        else:
            points = points[chosen]
        eyes = np.array([v.eye for v in viewers], dtype=float)
        gazes = np.array([v.gaze for v in viewers], dtype=float)
        cos_half = np.array([np.cos(v.half_fov_rad) if v.half_fov_rad < np.pi else -2.0
                             for v in viewers])
        ranges = np.array([v.view_range for v in viewers])
        offset = points[None, :, :, :] - eyes[:, None, None, :]
        distance = np.sqrt(np.einsum("vtsk,vtsk->vts", offset, offset))
        with np.errstate(invalid="ignore", divide="ignore"):
            direction = offset / distance[..., None]
            cosine = np.einsum("vtsk,vk->vts", direction, gazes)
        mask = (distance <= ranges[:, None, None]) & (distance > 1e-9)
        mask &= cosine >= cos_half[:, None, None]
        need = max(int(np.ceil(self.min_fraction * samples - 1e-9)), 1)
        mask &= (mask.sum(axis=2) >= need)[:, :, None]
        v_idx, t_idx, s_idx = np.nonzero(mask)
        if len(v_idx):
            origins = eyes[v_idx]
            dirs = direction[v_idx, t_idx, s_idx]
            dist = distance[v_idx, t_idx, s_idx]
            target = chosen[t_idx]
            centres = box_centres(targets.pose[target], targets.half[target])
            entry = ray_box_entry(origins, dirs, centres, targets.half[target],
                                  targets.pose[target, 3])
            self._origins.append(origins)
            self._dirs.append(dirs)
            self._entry_target.append(np.minimum(entry, dist))
            self._target_body.append(targets.body[target])
        handles = []
        for k in range(len(viewers)):
            rows = mask[k].any(axis=1)
            block = _Block(targets, chosen[rows], self._count, mask[k][rows])
            self._count += int(block.mask.sum())
            self.blocks.append(block)
            handles.append(len(self.blocks) - 1)
        return handles

    @property
    def ray_count(self) -> int:
        """Rays queued so far."""
        return self._count

    def cast(self, caster: RayCaster) -> list[np.ndarray]:
        """Cast everything; per block, a ``(T,)`` bool array: target seen."""
        if self._count:
            origins = np.vstack(self._origins)
            dirs = np.vstack(self._dirs)
            entry = np.concatenate(self._entry_target)
            target_body = np.concatenate(self._target_body)
            segments = [(b.first_ray, b.first_ray + int(b.mask.sum())) for b in self.blocks
                        if b.mask.any()]
            body, dist = caster.first_hits(origins, dirs, limit=entry - self.epsilon,
                                           segments=segments)
            clear = (body == target_body) | (dist >= entry - self.epsilon)
        else:
            clear = np.zeros(0, dtype=bool)
        results = []
        samples = len(self.unit)
        for block in self.blocks:
            seen = np.zeros(len(block.targets), dtype=bool)
            if len(block.chosen):
                n = int(block.mask.sum())
                counts = np.zeros(block.mask.shape, dtype=bool)
                counts[block.mask] = clear[block.first_ray:block.first_ray + n]
                fraction = counts.sum(axis=1) / samples
                seen[block.chosen] = fraction >= self.min_fraction - 1e-12
            results.append(seen)
        return results
