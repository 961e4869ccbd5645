"""Body shapes (box, cylinder, mesh file) and their trimesh / FCL geometry.

Every shape is *normalised* to the same local frame, whatever its source: the footprint's
bounding-box centre at the origin, the bottom at z = 0, z up. A body's pose is then the point its
footprint centre touches the ground (or the support) plus a yaw, which is exactly what a scenario
says (``position: [x, y]`` of furniture, ``on: TABLE``), and isOn/isIn only need the half-extents.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np
import trimesh

from reasoner.errors import ReasonerError

_CYLINDER_SECTIONS = 12


@dataclass(frozen=True)
class Shape:
    """A body's geometry. Build with `Shape.box`, `Shape.cylinder` or `Shape.mesh`.

    >>> Shape.box((1.2, 0.8, 0.75)).half_extents
    (0.6, 0.4, 0.375)
    """

    kind: str
    size: tuple[float, float, float] = (0.0, 0.0, 0.0)
    radius: float = 0.0
    height: float = 0.0
    path: Path | None = None

    @classmethod
    def box(cls, size: tuple[float, float, float]) -> Shape:
        """A box of side lengths (sx, sy, sz) in metres."""
        values = tuple(float(v) for v in size)
        if len(values) != 3 or min(values) <= 0:
            raise ReasonerError(f"shape.box: expected three sizes > 0, got {list(size)}")
        return cls("box", size=values)  # type: ignore[arg-type]

    @classmethod
    def cylinder(cls, radius: float, height: float) -> Shape:
        """A vertical cylinder."""
        if not (radius > 0 and height > 0):
            raise ReasonerError(
                f"shape.cylinder: expected radius and height > 0, got {radius}, {height}"
            )
        return cls("cylinder", radius=float(radius), height=float(height))

    @classmethod
    def mesh(cls, path: str | Path) -> Shape:
        """A mesh file (.stl, .obj, .glb, ... anything trimesh loads), normalised on load."""
        path = Path(path)
        if not path.is_file():
            raise ReasonerError(f"shape.mesh: no such file {str(path)!r}")
        return cls("mesh", path=path)

    @cached_property
    def _local_mesh(self) -> trimesh.Trimesh:
        if self.kind == "box":
            mesh = trimesh.creation.box(extents=self.size)
            mesh.apply_translation((0.0, 0.0, self.size[2] / 2))
        elif self.kind == "cylinder":
            mesh = trimesh.creation.cylinder(
                radius=self.radius, height=self.height, sections=_CYLINDER_SECTIONS
            )
            mesh.apply_translation((0.0, 0.0, self.height / 2))
        elif self.kind == "mesh":
            mesh = _load_mesh(self.path)
            low, high = mesh.bounds
            mesh.apply_translation((-(low[0] + high[0]) / 2, -(low[1] + high[1]) / 2, -low[2]))
        else:
            raise ReasonerError(f"shape: unknown kind {self.kind!r} (expected box, cylinder, mesh)")
        return mesh

    def local_mesh(self, open_top: bool = False) -> trimesh.Trimesh:
        """The normalised mesh; with ``open_top`` the upward faces at the top are removed (an open
        container: a box without its lid lets rays in)."""
        mesh = self._local_mesh
        if not open_top:
            return mesh.copy()
        top = mesh.bounds[1][2]
        normals_up = mesh.face_normals[:, 2] > 0.99
        at_top = np.abs(mesh.triangles_center[:, 2] - top) < 1e-6
        keep = ~(normals_up & at_top)
        return trimesh.Trimesh(mesh.vertices.copy(), mesh.faces[keep].copy(), process=False)

    @property
    def half_extents(self) -> tuple[float, float, float]:
        """Half the bounding box's sides in the local frame (hx, hy, hz)."""
        if self.kind == "box":
            return (self.size[0] / 2, self.size[1] / 2, self.size[2] / 2)
        if self.kind == "cylinder":
            return (self.radius, self.radius, self.height / 2)
        high = self._local_mesh.bounds[1]
        return (float(high[0]), float(high[1]), float(high[2]) / 2)

    @property
    def round_footprint(self) -> bool:
        """Whether the footprint is a disc (a cylinder) rather than a rectangle."""
        return self.kind == "cylinder"


def _load_mesh(path: Path | None) -> trimesh.Trimesh:
    try:
        loaded = trimesh.load(path, force="mesh")
    except (ValueError, OSError, KeyError, IndexError, TypeError) as error:
        raise ReasonerError(f"shape.mesh: cannot load {str(path)!r}: {error}") from None
    if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
        raise ReasonerError(f"shape.mesh: {str(path)!r} holds no triangles")
    return loaded
