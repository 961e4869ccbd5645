"""The ray caster's pieces agree with each other and with trimesh: direct numpy intersection,
the walls and floors built without trimesh."""

from __future__ import annotations

import numpy as np
import trimesh

from reasoner import GeometryConfig
from reasoner.raycast import RayCaster, _HotSoup, _Soup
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
