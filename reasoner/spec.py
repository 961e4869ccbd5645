"""The scene description the reasoner is built from: rooms, doors, bodies and agents.

These are the reasoner's own input dataclasses; the scenario layer turns a YAML file into them, so
the reasoner never imports `scenarios`. `SceneSpec` checks cross-references (unknown rooms,
duplicate names) once, with one-line messages that name the field.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

from ontology.errors import UnknownNameError
from reasoner.errors import ReasonerError
from reasoner.shapes import Shape

BodyKind = Literal["furniture", "object"]


@dataclass(frozen=True)
class RoomSpec:
    """An axis-aligned floor rectangle; its walls are generated (walls.py)."""

    name: str
    min_xy: tuple[float, float]
    max_xy: tuple[float, float]
    height: float = 2.5

    def __post_init__(self) -> None:
        if not (self.max_xy[0] > self.min_xy[0] and self.max_xy[1] > self.min_xy[1]):
            raise ReasonerError(
                f"rooms.{self.name}: max {list(self.max_xy)} must exceed min {list(self.min_xy)}"
            )
        if not self.height > 0:
            raise ReasonerError(f"rooms.{self.name}.height: expected > 0, got {self.height}")

    @property
    def centre(self) -> tuple[float, float]:
        """The floor rectangle's centre (where ``move: ALICE, to: ROOM`` goes)."""
        return ((self.min_xy[0] + self.max_xy[0]) / 2, (self.min_xy[1] + self.max_xy[1]) / 2)


@dataclass(frozen=True)
class DoorSpec:
    """A gap of ``width`` in the wall shared by two rooms, centred on ``at_xy``."""

    rooms: tuple[str, str]
    at_xy: tuple[float, float]
    width: float = 0.9
    height: float | None = None  # None: GeometryConfig.door_height_m

    def __post_init__(self) -> None:
        if not self.width > 0:
            raise ReasonerError(f"doors {list(self.rooms)}.width: expected > 0, got {self.width}")


@dataclass(frozen=True)
class BodySpec:
    """A piece of furniture or a movable object.

    ``position_xyz`` is the centre of the body's footprint at its bottom (for furniture on the
    floor, z = 0); ``yaw_deg`` turns it about z. ``container_open`` is None for a body that is not
    a container, else whether its lid is open. ``room`` is required for furniture (the scenario
    says it) and ignored for objects (their room follows from where they are).
    """

    name: str
    kind: BodyKind
    shape: Shape
    position_xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    yaw_deg: float = 0.0
    room: str | None = None
    container_open: bool | None = None

    def __post_init__(self) -> None:
        if self.kind not in ("furniture", "object"):
            raise ReasonerError(
                f"bodies.{self.name}.kind: expected 'furniture' or 'object', got {self.kind!r}"
            )
        if len(self.position_xyz) != 3:
            raise ReasonerError(
                f"bodies.{self.name}.position_xyz: expected [x, y, z], "
                f"got {list(self.position_xyz)}"
            )


@dataclass(frozen=True)
class AgentSpec:
    """A human or the robot. Unset perception parameters take GeometryConfig's defaults."""

    name: str
    is_robot: bool = False
    position_xy: tuple[float, float] = (0.0, 0.0)
    yaw_deg: float = 0.0
    head_height: float | None = None
    fov_deg: float | None = None
    view_range_m: float | None = None
    reach_m: float | None = None
    pitch_deg: float = 0.0


@dataclass(frozen=True)
class SceneSpec:
    """Everything geometric about a place, validated as a whole."""

    rooms: Sequence[RoomSpec]
    doors: Sequence[DoorSpec] = ()
    bodies: Sequence[BodySpec] = ()
    agents: Sequence[AgentSpec] = ()

    def __post_init__(self) -> None:
        seen: set[str] = set()
        for item in (*self.rooms, *self.bodies, *self.agents):
            if item.name in seen:
                raise ReasonerError(f"scene: duplicate name {item.name!r}")
            seen.add(item.name)
        rooms = [room.name for room in self.rooms]
        if not rooms:
            raise ReasonerError("scene.rooms: expected at least one room")
        known = set(rooms)  # looked up per door and per piece of furniture
        for door in self.doors:
            for room in door.rooms:
                if room not in known:
                    raise UnknownNameError("room in door", room, rooms)
        for body in self.bodies:
            if body.kind == "furniture":
                if body.room is None:
                    raise ReasonerError(f"bodies.{body.name}.room: furniture needs a room")
                if body.room not in known:
                    raise UnknownNameError(f"room of {body.name}", body.room, rooms)
        if sum(1 for agent in self.agents if agent.is_robot) > 1:
            raise ReasonerError("scene.agents: expected at most one robot")
