"""First hits of many rays at once, on embree or on trimesh's pure-Python intersector.

Line of sight needs the *distance* of the first hit and *what* was hit (trimesh's
``intersects_any`` treats rays as infinite lines, true whenever anything lies anywhere along
them). Each soup's ``intersects_first`` gives the first triangle; the distance comes from the
triangle's plane, in float64 (embree works in float32); the face -> body map says what was hit.
A *cold* soup holds everything and a small *hot* one what changed since (see `RayCaster`), so
moving a cup rebuilds neither the walls nor the other objects.
"""

from __future__ import annotations

import importlib.util

import numpy as np

from reasoner.config import GeometryConfig
from reasoner.errors import ReasonerError
from reasoner.geometry import dot3
from reasoner.restorable import ARRAY, COUNTER, KEEP, frozen_copy, restorable, saved_as
from reasoner.scene import PosedBody, TriangleSoup

NO_HIT = -2
"""Body id of a ray that hit nothing."""


def embree_available() -> bool:
    """Whether embreex can be imported (trimesh then uses Embree)."""
    return importlib.util.find_spec("embreex") is not None


def resolve_backend(config: GeometryConfig) -> str:
    """The backend actually used: "embree" or "python".

    Raises:
        ReasonerError: embree was asked for but embreex is not installed.
    """
    if config.ray_backend == "python":
        return "python"
    if embree_available():
        return "embree"
    if config.ray_backend == "embree":
        raise ReasonerError(
            "GeometryConfig.ray_backend: 'embree' needs the embreex package "
            "(pip install embreex), or use ray_backend='python'"
        )
    return "python"


_PYTHON_CHUNK = 64
"""Rays per call to trimesh's pure-Python intersector: it tests every triangle whose box meets a
ray's box, so its memory grows with rays x triangles (24 GB for one update of 1000 objects in one
call); chunks keep it to a few hundred MB."""


class _Soup:
    def __init__(self, soup: TriangleSoup, backend: str) -> None:
        self.soup = soup
        self.chunk = _PYTHON_CHUNK if backend == "python" else None
        self.intersector = None
        if soup.empty:
            return
        mesh = soup.to_trimesh()
        if backend == "embree":
            from trimesh.ray.ray_pyembree import RayMeshIntersector
        else:
            from trimesh.ray.ray_triangle import RayMeshIntersector
        self.intersector = RayMeshIntersector(mesh)
        corners = soup.vertices[soup.faces]
        self.normal = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
        self.offset = np.einsum("ij,ij->i", self.normal, corners[:, 0])

    def first(self, origins: np.ndarray, directions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        count = len(origins)
        body = np.full(count, NO_HIT, dtype=int)
        dist = np.full(count, np.inf)
        if self.intersector is None or count == 0:
            return body, dist
        if self.chunk is None:
            tri = np.asarray(self.intersector.intersects_first(origins, directions),
                             dtype=np.int64)
        else:
            tri = np.concatenate([
                np.asarray(self.intersector.intersects_first(origins[k:k + self.chunk],
                                                             directions[k:k + self.chunk]),
                           dtype=np.int64)
                for k in range(0, count, self.chunk)])
        hit = np.flatnonzero(tri >= 0)
        faces = tri[hit]
        normal = self.normal[faces]
        denom = dot3(directions[hit], normal)
        with np.errstate(divide="ignore", invalid="ignore"):
            along = (self.offset[faces] - dot3(origins[hit], normal)) / denom
        along = np.where(np.isfinite(along), np.abs(along), 0.0)
        body[hit] = self.soup.face_body[faces]
        dist[hit] = along
        return body, dist


_DIRECT_PAIRS = 200_000
"""Up to this many ray x triangle pairs, a small soup is intersected directly in numpy."""


class _HotSoup:
    """The small soup of changed bodies. Building an embree scene for it at every change would
    cost more than intersecting the few rays that come near it directly (Moller-Trumbore,
    double-sided like embree); when many rays come near a big hot soup, trimesh's intersector
    is built for it after all.

    The direct test runs on the (ray, triangle) pairs of the bodies each ray passes near
    (`RayCaster` finds them with bounding spheres), not on every ray x every triangle: a
    triangle of a body whose sphere the ray misses, or that begins beyond what the caller
    looks at, cannot give the hit that decides the line of sight. Each pair's arithmetic is
    the same products and sums (`dot3`, cross products) as on the full matrix, element for
    element, and of several hits at one distance the first triangle wins, as with the full
    matrix.
    """

    def __init__(self, soup: TriangleSoup, backend: str, bodies: np.ndarray | None = None
                 ) -> None:
        if bodies is None:
            bodies = np.unique(soup.face_body)
        self.soup = soup
        self.backend = backend
        corners = soup.vertices[soup.faces]
        self.v0 = corners[:, 0]
        self.e1 = corners[:, 1] - self.v0
        self.e2 = corners[:, 2] - self.v0
        self._indexed: _Soup | None = None
        # the faces of each body (``bodies``: the soup's bodies, sorted), in face order
        column = np.searchsorted(bodies, soup.face_body)
        self._by_body = np.argsort(column, kind="stable")
        counts = np.bincount(column, minlength=len(bodies))
        self._body_start = np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(np.int64)
        self._body_faces = counts.astype(np.int64)
        self._in_order = bool((np.diff(column) >= 0).all())  # pairs come out sorted by face

    @classmethod
    def of_bodies(cls, soup: TriangleSoup, backend: str, pieces: list[PosedBody]) -> _HotSoup:
        """The hot soup of ``soup``, the concatenation of ``pieces`` (bodies in increasing
        order, each posed alone): their corners and edges are taken as they are."""
        hot = cls.__new__(cls)
        hot.soup, hot.backend, hot._indexed = soup, backend, None
        hot.v0 = np.vstack([p.v0 for p in pieces])
        hot.e1 = np.vstack([p.e1 for p in pieces])
        hot.e2 = np.vstack([p.e2 for p in pieces])
        faces = np.array([len(p.soup.faces) for p in pieces if len(p.soup.faces)],
                         dtype=np.int64)
        hot._by_body = np.arange(len(soup.faces))
        hot._body_start = np.concatenate([[0], np.cumsum(faces)[:-1]]).astype(np.int64)
        hot._body_faces = faces
        hot._in_order = True
        return hot

    def first(self, origins: np.ndarray, directions: np.ndarray,
              near: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """First hit of each ray. ``near`` ``(R, B)``: which of the soup's bodies each ray may
        hit before its limit (None: all)."""
        faces = len(self.v0)
        if len(origins) * faces > _DIRECT_PAIRS:
            if self._indexed is None:
                self._indexed = _Soup(self.soup, self.backend)
            return self._indexed.first(origins, directions)
        body = np.full(len(origins), NO_HIT, dtype=int)
        dist = np.full(len(origins), np.inf)
        if len(origins) == 0 or faces == 0:
            return body, dist
        if near is None:
            near = np.ones((len(origins), len(self._body_faces)), dtype=bool)
        ray, column = np.nonzero(near)  # sorted by ray, then body
        count = self._body_faces[column]
        ray = np.repeat(ray, count)
        face = self._by_body[np.repeat(self._body_start[column], count) + _ranks(count)]
        if not self._in_order:
            order = np.lexsort((face, ray))
            ray, face = ray[order], face[order]
        d = directions[ray]
        e1, e2 = self.e1[face], self.e2[face]
        p = np.cross(d, e2)
        det = dot3(p, e1)
        ok = np.abs(det) > 1e-12
        inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
        s = origins[ray] - self.v0[face]
        u = dot3(s, p) * inv
        q = np.cross(s, e1)
        v = dot3(d, q) * inv
        t = dot3(e2, q) * inv
        hit = ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 1e-9)
        t = np.where(hit, t, np.inf)
        if not len(ray):
            return body, dist
        start = np.flatnonzero(np.concatenate([[True], ray[1:] != ray[:-1]]))
        nearest = np.minimum.reduceat(t, start)
        per_pair = np.repeat(nearest, np.diff(np.append(start, len(ray))))
        best = np.flatnonzero((t == per_pair) & np.isfinite(t))  # hits at the least distance
        first = best[np.concatenate([[True], ray[best][1:] != ray[best][:-1]])] if len(
            best) else best
        body[ray[first]] = self.soup.face_body[face[first]]
        dist[ray[first]] = t[first]
        return body, dist


def _ranks(count: np.ndarray) -> np.ndarray:
    """``0 .. count[i] - 1`` for every i, concatenated."""
    ranks: np.ndarray = np.arange(int(count.sum())) - np.repeat(np.cumsum(count) - count, count)
    return ranks


_STEP_PAST_M = 1e-3
_MAX_PASSES = 16


@restorable
class RayCaster:
    """Casts batches of rays into a *cold* soup (everything, rebuilt rarely) and a *hot* soup
    (the bodies changed since the cold one was built, rebuilt when they change).

    Building an embree scene costs time per triangle in embreex, so rebuilding everything
    because one cup moved would dominate an update. Instead the moved body's old triangles stay
    in the cold soup, marked stale: a ray whose first cold hit is stale is cast again from just
    past that hit, until it hits something current or nothing; its new triangles are in the hot
    soup; the nearer of the two hits wins.

    The soups are saved by reference, not copied: once built they are only queried (their
    lazily built intersectors give the same hits whoever builds them), and sharing them is what
    makes a restore cost nothing in embree.

    Args:
        config: chooses the backend (``ray_backend``).
    """

    backend: str = saved_as(KEEP)
    _cold: _Soup | None = saved_as(KEEP)
    _hot: _HotSoup | None = saved_as(KEEP)
    _stale: np.ndarray = saved_as(ARRAY)  # (bodies + 3,) cold bodies whose triangles are old
    _hot_centres: np.ndarray = saved_as(KEEP)  # read-only, replaced and never changed
    _hot_radii: np.ndarray = saved_as(KEEP)
    rays_cast: int = saved_as(COUNTER)
    cold_builds: int = saved_as(COUNTER)

    def __init__(self, config: GeometryConfig) -> None:
        self.rays_cast = 0
        self.cold_builds = 0
        self.set_backend(config)

    def set_backend(self, config: GeometryConfig) -> None:
        """Use ``config.ray_backend`` from now on: the soups are built again when needed."""
        self.backend = resolve_backend(config)
        self._cold = None
        self._hot = None
        self._stale = np.zeros(0, dtype=bool)
        self._hot_centres = frozen_copy(np.zeros((0, 3)))
        self._hot_radii = frozen_copy(np.zeros(0))

    @property
    def has_cold(self) -> bool:
        """Whether a cold soup was built."""
        return self._cold is not None

    def set_cold(self, soup: TriangleSoup, bodies: int) -> None:
        """Replace the cold soup (every body and the structure); nothing is stale or hot."""
        self._cold = _Soup(soup, self.backend)
        self._hot = None
        self._stale = np.zeros(bodies + 3, dtype=bool)  # index = body id + 3 (ids >= -3)
        self.cold_builds += 1

    def set_hot_bodies(self, pieces: list[PosedBody], changed: np.ndarray) -> None:
        """`set_hot` from the bodies ``changed`` (sorted) posed one by one: their triangles
        concatenated in that order are the soup of them all, face for face, and each one's
        sphere is the one `set_hot` works out of the soup."""
        counts = [len(p.soup.vertices) for p in pieces]
        offsets = np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(np.int64)
        if not pieces:
            self.set_hot(TriangleSoup(np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64),
                                      np.zeros(0, dtype=int)), changed)
            return
        soup = TriangleSoup(np.vstack([p.soup.vertices for p in pieces]),
                            np.vstack([p.soup.faces + off
                                       for p, off in zip(pieces, offsets, strict=True)]),
                            np.concatenate([p.soup.face_body for p in pieces]))
        with_faces = [p for p in pieces if len(p.soup.faces)]
        self._hot = _HotSoup.of_bodies(soup, self.backend, pieces)
        self._hot_centres = frozen_copy(np.array([p.centre for p in with_faces],
                                                 dtype=float).reshape(-1, 3))
        self._hot_radii = frozen_copy(np.array([p.radius for p in with_faces], dtype=float))
        self._stale[:] = False
        self._stale[np.asarray(changed, dtype=int) + 3] = True

    def set_hot(self, soup: TriangleSoup, changed: np.ndarray) -> None:
        """The current geometry of the bodies ``changed`` since the cold soup was built."""
        bodies = np.unique(soup.face_body)
        self._hot = _HotSoup(soup, self.backend, bodies)
        # each body's box over its triangles' corners (min and max are exact in any order)
        order = np.argsort(soup.face_body, kind="stable")
        corners = soup.vertices[soup.faces[order]]  # (F, 3, 3), grouped by body
        start = np.searchsorted(soup.face_body[order], bodies)
        lows = np.minimum.reduceat(corners.min(axis=1), start) if len(start) else corners
        highs = np.maximum.reduceat(corners.max(axis=1), start) if len(start) else corners
        centres, radii = [], []
        for low, high in zip(lows, highs, strict=True):
            centres.append((low + high) / 2)
            radii.append(np.linalg.norm(high - low) / 2 + 1e-6)
        # read-only: snapshots share them (they are replaced, never changed)
        self._hot_centres = frozen_copy(np.array(centres, dtype=float).reshape(-1, 3))
        self._hot_radii = frozen_copy(np.array(radii, dtype=float))
        self._stale[:] = False
        self._stale[np.asarray(changed, dtype=int) + 3] = True

    def first_hits(self, origins: np.ndarray, directions: np.ndarray,
                   limit: np.ndarray | None = None,
                   segments: list[tuple[int, int]] | None = None
                   ) -> tuple[np.ndarray, np.ndarray]:
        """Body hit first by each ray (``NO_HIT`` for none) and its distance, ``(R,)`` each.

        ``directions`` must be unit vectors. With ``limit`` ``(R,)``, only what lies before it
        matters to the caller (line of sight to a target): a ray is not followed past a stale
        hit beyond its limit (reported as NO_HIT), nor cast into the hot soup when nothing of
        it lies before the limit. ``segments`` are ``(start, stop)`` runs of rays sharing one
        origin (a viewer's eye): they let the hot soup be culled per eye with one product.
        """
        body = np.full(len(origins), NO_HIT, dtype=int)
        dist = np.full(len(origins), np.inf)
        if limit is None:
            limit = np.full(len(origins), np.inf)
        self.rays_cast += len(origins)
        if self._cold is not None:
            body, dist = self._cold.first(origins, directions)
            stale = self._stale[body + 3]
            far = stale & (dist >= limit)
            body[far], dist[far] = NO_HIT, np.inf
            todo = np.flatnonzero(stale & ~far)
            passes = 0
            while len(todo) and passes < _MAX_PASSES:
                start = dist[todo] + _STEP_PAST_M
                b, d = self._cold.first(origins[todo] + directions[todo] * start[:, None],
                                        directions[todo])
                body[todo], dist[todo] = b, start + d
                stale = self._stale[b + 3]
                far = todo[stale & (dist[todo] >= limit[todo])]
                body[far], dist[far] = NO_HIT, np.inf
                todo = todo[stale & (dist[todo] < limit[todo])]
                passes += 1
            body[todo], dist[todo] = NO_HIT, np.inf
        if self._hot is not None and len(self._hot_radii):
            reach = np.minimum(dist, limit)
            if segments is None:
                segments = [(k, k + 1) for k in range(len(origins))]
            near_parts, bodies_parts = [], []
            for start, stop in segments:
                bodies_near = self._near_hot(origins[start], directions[start:stop],
                                             reach[start:stop])
                rows = bodies_near.any(axis=1)
                near_parts.append(start + np.flatnonzero(rows))
                bodies_parts.append(bodies_near[rows])
            near = np.concatenate(near_parts) if near_parts else np.zeros(0, dtype=int)
            bodies = (np.vstack(bodies_parts) if bodies_parts
                      else np.zeros((0, len(self._hot_radii)), dtype=bool))
            b, d = self._hot.first(origins[near], directions[near], bodies)
            nearer = d < dist[near]
            body[near[nearer]], dist[near[nearer]] = b[nearer], d[nearer]
        return body, dist

    def _near_hot(self, eye: np.ndarray, directions: np.ndarray, reach: np.ndarray) -> np.ndarray:
        """``(n, H)`` which rays from ``eye`` pass within which hot body's bounding sphere
        before ``reach``."""
        offset = self._hot_centres - eye
        distance = np.linalg.norm(offset, axis=1)
        inside = distance <= self._hot_radii
        with np.errstate(divide="ignore", invalid="ignore"):
            unit = offset / distance[:, None]
            cos_cone = np.sqrt(np.clip(1.0 - (self._hot_radii / distance) ** 2, 0.0, 1.0))
        along = directions @ offset.T  # (n, H) distance of closest approach along each ray
        cosine = directions @ unit.T
        ahead = along - self._hot_radii[None, :] <= reach[:, None]
        near: np.ndarray = ((cosine >= cos_cone[None, :]) & ahead) | inside[None, :]
        return near
