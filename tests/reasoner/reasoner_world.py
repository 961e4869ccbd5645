"""Small scenes built in code for the reasoner tests.

Two rooms side by side (BEDROOM 0..4 x 0..4, KITCHEN 4..8 x 0..4) with an optional door in the
shared wall at (4, 2); furniture and objects are named after individuals of the bundled flat
domain where it has them, so the same scenes also run against a real knowledge base.
"""

from __future__ import annotations

from collections.abc import Sequence

from kb import KBConfig, KnowledgeBase
from ontology.domain import Domain
from reasoner import (
    AgentSpec,
    BodySpec,
    DoorSpec,
    GeometricReasoner,
    GeometryConfig,
    RoomSpec,
    SceneSpec,
    Shape,
)

BOOK = Shape.box((0.2, 0.15, 0.04))
MARBLE = Shape.box((0.03, 0.03, 0.03))
ROOMS = (
    RoomSpec("BEDROOM", (0.0, 0.0), (4.0, 4.0), 2.5),
    RoomSpec("KITCHEN", (4.0, 0.0), (8.0, 4.0), 2.5),
)
ROOM_CLASSES = {"BEDROOM": "Bedroom", "KITCHEN": "Kitchen", "LIVING_ROOM": "LivingRoom"}
DOOR = DoorSpec(("BEDROOM", "KITCHEN"), (4.0, 2.0), 0.9)


def furniture(name: str, size: Sequence[float], xy: Sequence[float], room: str,
              container: bool | None = None, yaw: float = 0.0) -> BodySpec:
    """A box-shaped piece of furniture standing on the floor."""
    return BodySpec(name, "furniture", Shape.box(tuple(size)), (xy[0], xy[1], 0.0), yaw,
                    room=room, container_open=container)


def thing(name: str, shape: Shape = BOOK, xyz: Sequence[float] = (0.0, 0.0, 0.0),
          container: bool | None = None) -> BodySpec:
    """A movable object (placed later with place_on / place_in / set_pose)."""
    return BodySpec(name, "object", shape, tuple(xyz), container_open=container)


def human(name: str, xy: Sequence[float], yaw: float = 0.0, **kwargs: float) -> AgentSpec:
    """A human agent."""
    return AgentSpec(name, False, tuple(xy), yaw, **kwargs)


def robot(xy: Sequence[float] = (3.5, 0.5), yaw: float = 90.0) -> AgentSpec:
    """The robot (head at 1.2 m)."""
    return AgentSpec("ROBOT", True, tuple(xy), yaw, head_height=1.2)


def scene(bodies: Sequence[BodySpec], agents: Sequence[AgentSpec], door: bool = True,
          rooms: Sequence[RoomSpec] = ROOMS) -> SceneSpec:
    """A scene in the two rooms."""
    return SceneSpec(list(rooms), [DOOR] if door else [], list(bodies), list(agents))


def make_kb(domain: Domain, spec: SceneSpec, classes: dict[str, str]) -> KnowledgeBase:
    """A knowledge base holding the scene's rooms, bodies (with their classes) and agents."""
    kb = KnowledgeBase(domain, KBConfig(store="oxigraph"))
    for room in spec.rooms:
        kb.add_individual(room.name, ROOM_CLASSES[room.name])
    for body in spec.bodies:
        kb.add_individual(body.name, classes[body.name])
    for agent in spec.agents:
        (kb.add_robot if agent.is_robot else kb.add_human)(agent.name)
    return kb


def build(spec: SceneSpec, kb: KnowledgeBase | None = None,
          config: GeometryConfig | None = None) -> GeometricReasoner:
    """A reasoner over the scene (geometry only when ``kb`` is None)."""
    return GeometricReasoner(kb, spec, config or GeometryConfig())
