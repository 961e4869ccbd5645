"""What an agent can reach: FCL distance from the body axis to the thing, within ``reach_m``.

The agent is a thin vertical capsule along the body axis, from near the floor to the shoulders
(head height - 0.2 m): reaching 1 m from that axis covers a table top at arm's length and an object
on the floor in front of the feet. FCL objects are created once and moved with ``setTransform``
(``CollisionManager.min_distance_single`` rebuilds its geometry at every call, 20x
slower). A vectorised bound on the distance between the axis and each thing's bounding sphere
settles most pairs without calling FCL at all.
"""

from __future__ import annotations

from collections.abc import Sequence

import fcl
import numpy as np

from reasoner.config import GeometryConfig
from reasoner.geometry import box_centres
from reasoner.spec import BodySpec

_SHOULDER_DROP_M = 0.2


def _geometry(body: BodySpec) -> tuple[fcl.CollisionGeometry, bool]:
    """FCL geometry of a body; True when centred on its box (primitives), False when in the
    normalised local frame (meshes)."""
    shape = body.shape
    if shape.kind == "box":
        return fcl.Box(*shape.size), True
    if shape.kind == "cylinder":
        return fcl.Cylinder(shape.radius, shape.height), True
    mesh = shape.local_mesh()
    model = fcl.BVHModel()
    model.beginModel(len(mesh.vertices), len(mesh.faces))
    model.addSubModel(np.asarray(mesh.vertices, dtype=float), np.asarray(mesh.faces, dtype=int))
    model.endModel()
    return model, False


class ReachModel:
    """Persistent FCL objects for the bodies and the agents.

    Args:
        bodies: the scene's bodies (same order as the layout).
        half: their half-extents ``(N, 3)``.
        config: probe radius.
    """

    def __init__(self, bodies: Sequence[BodySpec], half: np.ndarray,
                 config: GeometryConfig) -> None:
        self.half = half
        self.radius = np.linalg.norm(half, axis=1)
        self.probe_radius = config.reach_probe_radius_m
        self._objects: list[fcl.CollisionObject] = []
        self._centred: list[bool] = []
        for body in bodies:
            geometry, centred = _geometry(body)
            self._objects.append(fcl.CollisionObject(geometry, fcl.Transform()))
            self._centred.append(centred)
        self._agents: dict[str, tuple[fcl.CollisionObject, float, float]] = {}
        self.fcl_calls = 0

    def set_body_pose(self, i: int, pose: np.ndarray) -> None:
        """Move body ``i``'s FCL object to ``pose`` (x, y, z bottom, yaw)."""
        cos, sin = np.cos(pose[3]), np.sin(pose[3])
        rotation = np.array([[cos, -sin, 0.0], [sin, cos, 0.0], [0.0, 0.0, 1.0]])
        translation = np.array(pose[:3], dtype=float)
        if self._centred[i]:
            translation[2] += self.half[i, 2]
        self._objects[i].setTransform(fcl.Transform(rotation, translation))

    def set_agent(self, name: str, xy: Sequence[float], head_height: float) -> None:
        """Place (or create) an agent's body-axis capsule."""
        bottom = self.probe_radius
        top = max(bottom + 0.01, head_height - _SHOULDER_DROP_M)
        entry = self._agents.get(name)
        if entry is None or abs(entry[2] - top) > 1e-12:
            capsule = fcl.Capsule(self.probe_radius, top - bottom)
            entry = (fcl.CollisionObject(capsule, fcl.Transform()), bottom, top)
            self._agents[name] = entry
        obj, bottom, top = entry
        obj.setTransform(fcl.Transform(np.eye(3), [xy[0], xy[1], (bottom + top) / 2]))
        self._agents[name] = (obj, bottom, top)

    def reachable(self, name: str, xy: Sequence[float], reach: float, pose: np.ndarray,
                  candidates: np.ndarray) -> np.ndarray:
        """``(len(candidates),)`` whether each candidate body is within ``reach`` of the agent.

        ``pose`` is the ``(N, 4)`` true pose array (for the bound); FCL objects must be current.
        """
        obj, bottom, top = self._agents[name]
        result = np.zeros(len(candidates), dtype=bool)
        if len(candidates) == 0:
            return result
        centres = box_centres(pose[candidates], self.half[candidates])
        horizontal = np.hypot(centres[:, 0] - xy[0], centres[:, 1] - xy[1])
        vertical = np.maximum(0.0, np.maximum(bottom - centres[:, 2], centres[:, 2] - top))
        axis_to_centre = np.hypot(horizontal, vertical) - self.probe_radius
        lower = axis_to_centre - self.radius[candidates]
        sure = axis_to_centre <= reach
        unsure = ~sure & (lower <= reach)
        result[sure] = True
        request = fcl.DistanceRequest()
        for k in np.flatnonzero(unsure).tolist():
            self.fcl_calls += 1
            distance = fcl.distance(obj, self._objects[int(candidates[k])], request,
                                    fcl.DistanceResult())
            result[k] = distance <= reach
        return result
