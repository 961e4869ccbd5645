"""Geometry of a place and perspective taking: which facts hold, who sees and reaches what.

`GeometricReasoner` builds a trimesh scene (rooms with generated walls and door gaps, furniture,
containers, objects) and FCL objects from a `SceneSpec`, computes isOn / isIn / isNextTo from
poses, visibility (view cone + line of sight, embree when available) and reachability, and writes
the robot's facts and each human's perceived facts to the knowledge base. `snapshot` and
`restore` save and put back its whole state exactly and cheaply (a simulation's world reset).

>>> from reasoner import GeometricReasoner, SceneSpec, RoomSpec, BodySpec, AgentSpec, Shape
>>> scene = SceneSpec(
...     rooms=[RoomSpec("KITCHEN", (0, 0), (5, 4), 2.5)],
...     bodies=[BodySpec("TABLE", "furniture", Shape.box((1.2, 0.8, 0.75)), (2.5, 2.0, 0.0),
...                      room="KITCHEN"),
...             BodySpec("MUG", "object", Shape.cylinder(0.04, 0.1))],
...     agents=[AgentSpec("ALICE", position_xy=(0.5, 2.0), yaw_deg=0)])
>>> r = GeometricReasoner(None, scene)  # no knowledge base: geometry only
>>> r.place_on("MUG", "TABLE").z
0.75
>>> r.relations_of("MUG")
[('isIn', 'KITCHEN'), ('isOn', 'TABLE')]
>>> r.can_see("ALICE", "MUG"), r.can_reach("ALICE", "MUG")
(True, False)
"""

from reasoner.config import GeometryConfig
from reasoner.errors import ReasonerError
from reasoner.facts import RelationPair
from reasoner.raycast import embree_available
from reasoner.reasoner import GeometricReasoner
from reasoner.shapes import Shape
from reasoner.snapshot import ReasonerSnapshot
from reasoner.spec import AgentSpec, BodySpec, DoorSpec, RoomSpec, SceneSpec
from reasoner.state import AgentPose, Pose, UpdateReport
from reasoner.walls import WallBox

__all__ = [
    "AgentPose",
    "AgentSpec",
    "BodySpec",
    "DoorSpec",
    "GeometricReasoner",
    "GeometryConfig",
    "Pose",
    "ReasonerError",
    "ReasonerSnapshot",
    "RelationPair",
    "RoomSpec",
    "SceneSpec",
    "Shape",
    "UpdateReport",
    "WallBox",
    "embree_available",
]
