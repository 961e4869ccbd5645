"""The triangle soups rays are cast into, built from the scene description.

`SceneGeometry.soup` poses any subset of the bodies (optionally with the floors and generated
walls) into one triangle soup with a face -> body map (body index, -1 for walls and floors), so a
hit can be told apart from the target itself. The ray caster keeps a large *cold* soup of
everything and a small *hot* soup of the bodies changed since (raycast.py). A closed container is
a closed mesh and hides its content; an open one has no lid. Agents are not occluders (their
bodies only matter for reach).
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import trimesh

from reasoner.config import GeometryConfig
from reasoner.shapes import Shape
from reasoner.spec import BodySpec, DoorSpec, RoomSpec
from reasoner.walls import WallBox, generate_walls

STRUCTURE = -1
"""Body id of wall and floor faces."""


@dataclass(frozen=True, eq=False)
class TriangleSoup:
    """World-frame triangles with the body each face belongs to."""

    vertices: np.ndarray  # (V, 3)
    faces: np.ndarray  # (F, 3) int
    face_body: np.ndarray  # (F,) int

    @property
    def empty(self) -> bool:
        """No triangles at all (a scene without objects)."""
        return len(self.faces) == 0

    def to_trimesh(self) -> trimesh.Trimesh:
        """A trimesh view (no processing: face order must match ``face_body``)."""
        return trimesh.Trimesh(self.vertices, self.faces, process=False)


_BOX_CORNERS = np.array([[0, 0, 0], [0, 0, 1], [0, 1, 0], [0, 1, 1], [1, 0, 0], [1, 0, 1],
                         [1, 1, 0], [1, 1, 1]], dtype=float)
_BOX_FACES = np.array([[1, 3, 0], [4, 1, 0], [0, 3, 2], [2, 4, 0], [1, 7, 3], [5, 1, 4], [5, 7, 1],
                       [3, 7, 2], [6, 4, 2], [2, 7, 6], [6, 5, 4], [7, 5, 6]], dtype=np.int64)
"""trimesh.creation.box's corners and triangles, in its order."""


def box_soup(centres: np.ndarray, sizes: np.ndarray) -> TriangleSoup:
    """Axis-aligned boxes ``(B, 3)`` centres and sides as one soup of walls and floors: the
    triangles trimesh.creation.box would make, bit for bit, but for all boxes at once (a
    trimesh per box is far slower for the walls and floors of many rooms)."""
    corners = (_BOX_CORNERS - 0.5)[None, :, :] * sizes[:, None, :] + centres[:, None, :]
    faces = _BOX_FACES[None, :, :] + 8 * np.arange(len(centres))[:, None, None]
    return TriangleSoup(corners.reshape(-1, 3), faces.reshape(-1, 3),
                        np.full(12 * len(centres), STRUCTURE, dtype=int))


class _Group:
    """Bodies whose local meshes are concatenated once and posed with one vectorised transform."""

    def __init__(self, meshes: Sequence[trimesh.Trimesh], bodies: Sequence[int],
                 fixed: TriangleSoup | None = None) -> None:
        local = [np.asarray(m.vertices, dtype=float) for m in meshes]
        counts = [len(v) for v in local]
        offsets = np.concatenate([[0], np.cumsum(counts)])[:-1] if counts else np.zeros(0, int)
        self.local = np.vstack(local) if local else np.zeros((0, 3))
        self.vertex_body = np.repeat(np.asarray(bodies, dtype=int), counts)
        faces = [np.asarray(m.faces, dtype=np.int64) + off
                 for m, off in zip(meshes, offsets, strict=True)]
        self.faces = np.vstack(faces) if faces else np.zeros((0, 3), dtype=np.int64)
        self.face_body = np.repeat(np.asarray(bodies, dtype=int), [len(m.faces) for m in meshes])
        self.fixed = fixed

    def posed(self, pose: np.ndarray) -> TriangleSoup:
        p = pose[self.vertex_body]
        cos, sin = np.cos(p[:, 3]), np.sin(p[:, 3])
        v = np.empty_like(self.local)
        v[:, 0] = cos * self.local[:, 0] - sin * self.local[:, 1] + p[:, 0]
        v[:, 1] = sin * self.local[:, 0] + cos * self.local[:, 1] + p[:, 1]
        v[:, 2] = self.local[:, 2] + p[:, 2]
        faces, face_body = self.faces, self.face_body
        if self.fixed is not None and not self.fixed.empty:
            faces = np.vstack([self.fixed.faces, faces + len(self.fixed.vertices)])
            face_body = np.concatenate([self.fixed.face_body, face_body])
            v = np.vstack([self.fixed.vertices, v])
        return TriangleSoup(v, faces, face_body)


@dataclass(frozen=True, eq=False)
class PosedBody:
    """One body's triangles at one pose, with what the hot soup reads of them.

    Attributes:
        soup: its triangles alone (vertex indices from 0).
        v0, e1, e2: ``(F, 3)`` each triangle's first corner and its two edges from it.
        centre, radius: the bounding sphere of its triangles' box (radius 1e-6 larger).
    """

    soup: TriangleSoup
    v0: np.ndarray
    e1: np.ndarray
    e2: np.ndarray
    centre: np.ndarray
    radius: float


def posed_body(soup: TriangleSoup) -> PosedBody:
    """The pieces of one body's posed triangles."""
    corners = soup.vertices[soup.faces]
    v0 = corners[:, 0]
    if len(corners):
        flat = corners.reshape(-1, 3)
        low, high = flat.min(axis=0), flat.max(axis=0)
        centre, radius = (low + high) / 2, float(np.linalg.norm(high - low) / 2 + 1e-6)
    else:
        centre, radius = np.zeros(3), 0.0
    return PosedBody(soup, v0, corners[:, 1] - v0, corners[:, 2] - v0, centre, radius)


_POSED_BODIES = 1024
"""Posed bodies a `SceneGeometry` remembers (least recently used first out): a few MB at most
(a body of a hundred triangles is about 10 kB posed); none when the config's
``transition_memo_mb`` is 0."""


class SceneGeometry:
    """Builds triangle soups of the bodies (and walls, floors) from poses and container states.

    Args:
        rooms, doors, bodies: the scene description.
        config: wall thickness, floor thickness, door height.
    """

    def __init__(self, rooms: Sequence[RoomSpec], doors: Sequence[DoorSpec],
                 bodies: Sequence[BodySpec], config: GeometryConfig) -> None:
        self.bodies = list(bodies)
        self.walls: list[WallBox] = generate_walls(
            rooms, doors, config.wall_thickness, config.door_height_m, config.wall_height_m
        )
        boxes = [(w.centre, w.size) for w in self.walls]
        for room in rooms:
            size = (room.max_xy[0] - room.min_xy[0], room.max_xy[1] - room.min_xy[1],
                    config.floor_thickness_m)
            boxes.append(((*room.centre, -config.floor_thickness_m / 2), size))
        self.structure = box_soup(np.array([c for c, _ in boxes], dtype=float).reshape(-1, 3),
                                  np.array([s for _, s in boxes], dtype=float).reshape(-1, 3))
        self._meshes: dict[tuple[Shape, bool], trimesh.Trimesh] = {}
        self._everything: tuple[tuple[bool, ...], _Group] | None = None
        self._posed: OrderedDict[tuple[int, bool, bytes], PosedBody] = OrderedDict()
        self.posed_limit = _POSED_BODIES if config.transition_memo_mb > 0 else 0

    def _mesh(self, i: int, open_: bool) -> trimesh.Trimesh:
        """Body ``i``'s local mesh, open or closed. Built once per distinct shape, not per body
        (never changed afterwards): a kitchen's thousands of cups share three meshes, where
        building one per body made the world build slow at thousands of objects."""
        key = (self.bodies[i].shape, open_)
        mesh = self._meshes.get(key)
        if mesh is None:
            mesh = self._meshes[key] = key[0].local_mesh(open_top=open_)
        return mesh

    def soup(self, members: Sequence[int], pose: np.ndarray, open_: np.ndarray,
             structure: bool = False) -> TriangleSoup:
        """The bodies ``members`` at their poses (with the walls and floors if ``structure``)."""
        members = list(members)
        state = tuple(bool(open_[i]) for i in members)
        if structure and len(members) == len(self.bodies):
            if self._everything is None or self._everything[0] != state:
                meshes = [self._mesh(i, s) for i, s in zip(members, state, strict=True)]
                self._everything = (state, _Group(meshes, members, self.structure))
            return self._everything[1].posed(pose)
        meshes = [self._mesh(i, s) for i, s in zip(members, state, strict=True)]
        return _Group(meshes, members, self.structure if structure else None).posed(pose)

    def posed(self, members: Sequence[int], pose: np.ndarray, open_: np.ndarray
              ) -> list[PosedBody]:
        """Each of the bodies ``members`` at its pose, alone: what the small soup of the
        bodies that changed is made of. A body posed before at the same pose (bit for bit)
        and lid is not posed again: the hot soup is rebuilt at every move, and all but the
        moved body are where they were at the last rebuild. Posing one body alone gives the
        same vertices as posing it among others (`_Group.posed` works vertex by vertex)."""
        found = []
        for i in members:
            key = (int(i), bool(open_[i]), pose[i].tobytes())
            piece = self._posed.get(key)
            if piece is None:
                piece = posed_body(_Group([self._mesh(i, key[1])], [i]).posed(pose))
                if self.posed_limit > 0:
                    self._posed[key] = piece
                    if len(self._posed) > self.posed_limit:
                        self._posed.popitem(last=False)
            else:
                self._posed.move_to_end(key)
            found.append(piece)
        return found

    def triangle_count(self, i: int, open_: bool) -> int:
        """Faces of body ``i``'s mesh (what rebuilding it costs)."""
        return len(self._mesh(i, open_).faces)

    def whole(self, pose: np.ndarray, open_: np.ndarray) -> trimesh.Scene:
        """A trimesh Scene of everything (for rendering or export), one node per body."""
        scene = trimesh.Scene()
        scene.add_geometry(self.structure.to_trimesh(), node_name="structure",
                           geom_name="structure")
        for i, body in enumerate(self.bodies):
            mesh = self._mesh(i, bool(open_[i])).copy()
            cos, sin = np.cos(pose[i, 3]), np.sin(pose[i, 3])
            matrix = np.eye(4)
            matrix[:2, :2] = [[cos, -sin], [sin, cos]]
            matrix[:3, 3] = pose[i, :3]
            mesh.apply_transform(matrix)
            scene.add_geometry(mesh, node_name=body.name, geom_name=body.name)
        return scene
