"""The ray caster's pieces agree with each other and with trimesh: direct numpy intersection,
the walls and floors built without trimesh."""

from __future__ import annotations

import numpy as np
import trimesh

from reasoner import GeometryConfig
from reasoner.geometry import dot3
from reasoner.raycast import NO_HIT, RayCaster, _HotSoup, _Soup
from reasoner.scene import STRUCTURE, TriangleSoup, box_soup


def boxes_soup(rng: np.random.Generator, count: int) -> TriangleSoup:
    meshes, bodies = [], []
    for i in range(count):
        box = trimesh.creation.box(extents=rng.uniform(0.1, 0.6, 3))
        box.apply_translation(rng.uniform(0, 5, 3))
        meshes.append(box)
        bodies += [i] * len(box.faces)
    mesh = trimesh.util.concatenate(meshes)
    return TriangleSoup(np.asarray(mesh.vertices), np.asarray(mesh.faces), np.array(bodies))


def test_direct_intersection_matches_trimesh():
    rng = np.random.default_rng(2)
    soup = boxes_soup(rng, 12)
    origins = np.tile([2.5, 2.5, 6.0], (300, 1)) + rng.normal(0, 0.5, (300, 3))
    aims = soup.vertices[soup.faces[rng.integers(len(soup.faces), size=300)]].mean(axis=1)
    directions = aims + rng.normal(0, 0.05, (300, 3)) - origins
    directions /= np.linalg.norm(directions, axis=1)[:, None]
    backend = RayCaster(GeometryConfig()).backend
    direct_body, direct_dist = _HotSoup(soup, backend).first(origins, directions)
    body, dist = _Soup(soup, backend).first(origins, directions)
    assert (direct_body == body).mean() > 0.99  # grazing edge hits may differ
    same = (direct_body == body) & np.isfinite(dist)
    assert same.sum() > 200
    assert np.allclose(direct_dist[same], dist[same], atol=1e-4)


def test_walls_and_floors_are_the_triangles_trimesh_makes():
    rng = np.random.default_rng(5)
    centres, sizes = rng.uniform(-10, 10, (40, 3)), rng.uniform(0.01, 6, (40, 3))
    centres[0] = 0.0  # trimesh skips an identity transform
    boxes = [trimesh.creation.box(extents=size,
                                  transform=trimesh.transformations.translation_matrix(centre))
             for centre, size in zip(centres, sizes, strict=True)]
    merged = trimesh.util.concatenate(boxes)
    soup = box_soup(centres, sizes)
    assert soup.vertices.tobytes() == np.asarray(merged.vertices, dtype=float).tobytes()
    assert soup.faces.tobytes() == np.asarray(merged.faces, dtype=np.int64).tobytes()
    assert (soup.face_body == STRUCTURE).all()


def _every_triangle(soup: TriangleSoup, origins, directions):
    """The hot soup's direct test as one rays x triangles matrix (what it computed before it
    tested only the triangles of the bodies each ray passes near): the reference."""
    corners = soup.vertices[soup.faces]
    v0, e1, e2 = corners[:, 0], corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]
    p = np.cross(directions[:, None, :], e2[None, :, :])
    det = np.einsum("rfk,fk->rf", p, e1)
    ok = np.abs(det) > 1e-12
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    s = origins[:, None, :] - v0[None, :, :]
    u = np.einsum("rfk,rfk->rf", s, p) * inv
    q = np.cross(s, e1[None, :, :])
    v = np.einsum("rk,rfk->rf", directions, q) * inv
    t = np.einsum("fk,rfk->rf", e2, q) * inv
    t = np.where(ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 1e-9), t, np.inf)
    nearest = t.argmin(axis=1)
    found = np.isfinite(t[np.arange(len(origins)), nearest])
    body = np.where(found, soup.face_body[nearest], NO_HIT)
    return body, np.where(found, t[np.arange(len(origins)), nearest], np.inf)


def test_the_hot_soup_tests_only_near_bodies_and_gives_the_same_hits_bit_for_bit():
    """Pairs of (ray, triangle of a body the ray passes near) give exactly the hits of every
    ray x every triangle, ties included: two bodies share one box, so every ray that hits one
    hits the other at the same distance, and the first in face order (the lower body) wins."""
    rng = np.random.default_rng(7)
    soup = boxes_soup(rng, 6)
    twin = TriangleSoup(np.vstack([soup.vertices, soup.vertices[:8]]),
                        np.vstack([soup.faces, soup.faces[:12] + len(soup.vertices)]),
                        np.concatenate([soup.face_body, np.full(12, 6)]))
    origins = np.tile([2.5, 2.5, 6.0], (400, 1)) + rng.normal(0, 0.5, (400, 3))
    aims = twin.vertices[twin.faces[rng.integers(len(twin.faces), size=400)]].mean(axis=1)
    directions = aims + rng.normal(0, 0.1, (400, 3)) - origins
    directions /= np.linalg.norm(directions, axis=1)[:, None]
    expected_body, expected_dist = _every_triangle(twin, origins, directions)
    assert (expected_body == 0).sum() > 20 and not (expected_body == 6).any()  # ties: body 0
    caster = RayCaster(GeometryConfig())
    caster.set_cold(twin, 7)
    caster.set_hot(twin, np.unique(twin.face_body))
    hot = caster._hot
    near = np.vstack([caster._near_hot(o, d[None, :], np.array([np.inf]))
                      for o, d in zip(origins, directions, strict=True)])
    for bodies in (None, near):
        for lo, hi in ((0, 400), (0, 1), (17, 18), (40, 100)):  # chunks small enough for pairs
            body, dist = hot.first(origins[lo:hi], directions[lo:hi],
                                   None if bodies is None else bodies[lo:hi])
            assert body.tobytes() == expected_body[lo:hi].tobytes()
            assert dist.tobytes() == expected_dist[lo:hi].tobytes()


def test_dot3_adds_the_products_as_einsum_does():
    """The ray code's dot products give einsum's bits (the code used einsum before)."""
    rng = np.random.default_rng(3)
    a, b = rng.normal(size=(5000, 3)) * 1e3, rng.normal(size=(5000, 3))
    assert dot3(a, b).tobytes() == np.einsum("ij,ij->i", a, b).tobytes()
    c = rng.normal(size=(300, 16, 3))
    assert dot3(c, b[:300, None, :]).tobytes() == np.einsum("psk,pk->ps", c, b[:300]).tobytes()
