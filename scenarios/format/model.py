"""A parsed, validated scenario: frozen dataclasses that mirror the scenario format.

`scenarios.load_scenario` builds these from a YAML file; the world, the geometric reasoner's
scene and the knowledge base are built from them, never from the YAML. Every definition keeps
the ``line`` it came from, and every event can say where it was written (`Event.describe`), so
provenance in the knowledge base points back into the file ("flat.yaml:61: swap BROWN_BOOK
RED_BOOK by ROBOT").

Names are the scenario's ids (local names in the domain namespace); classes, attributes and
attribute values are the ontology's local names (``Book``, ``hasColor``, ``brown``), whatever
word the file used for them.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

from ontology.domain import Domain
from ontology.rules.model import Rule

Vec2 = tuple[float, float]
Vec3 = tuple[float, float, float]



def _empty() -> Mapping[str, str]:
    return MappingProxyType({})


def _fmt(values: tuple[float, ...]) -> str:
    return "[" + ", ".join(f"{v:g}" for v in values) + "]"


@dataclass(frozen=True)
class ShapeDef:
    """The geometry of a body: a box, an upright cylinder or a mesh file.

    Attributes:
        kind: ``"box"``, ``"cylinder"`` or ``"mesh"``.
        size: box extents along x, y, z (metres), boxes only.
        radius: cylinder radius, cylinders only.
        height: cylinder height, cylinders only.
        path: absolute path of the mesh file (written relative to the scenario file), meshes only.
    """

    kind: str
    size: Vec3 | None = None
    radius: float | None = None
    height: float | None = None
    path: Path | None = None

    @classmethod
    def box(cls, size: Vec3) -> ShapeDef:
        """A box of extents ``(x, y, z)``."""
        return cls("box", size=(float(size[0]), float(size[1]), float(size[2])))

    @classmethod
    def cylinder(cls, radius: float, height: float) -> ShapeDef:
        """An upright cylinder."""
        return cls("cylinder", radius=float(radius), height=float(height))

    @classmethod
    def mesh(cls, path: Path) -> ShapeDef:
        """A mesh file (.stl, .obj, .glb...), read by the reasoner."""
        return cls("mesh", path=Path(path))

    def describe(self) -> str:
        """The shape as it would be written in a scenario file."""
        if self.kind == "box" and self.size is not None:
            return f"box {_fmt(self.size)}"
        if self.kind == "cylinder":
            return f"cylinder r={self.radius:g} h={self.height:g}"
        return f"mesh {self.path}"


@dataclass(frozen=True)
class RoomDef:
    """A room: an axis-aligned floor rectangle; walls are generated on its border."""

    id: str
    type: str
    min_xy: Vec2
    max_xy: Vec2
    height: float
    labels: tuple[str, ...] = ()
    line: int = 0

    @property
    def centre(self) -> Vec2:
        """The middle of the floor (where ``move: X, to: ROOM`` goes)."""
        return ((self.min_xy[0] + self.max_xy[0]) / 2, (self.min_xy[1] + self.max_xy[1]) / 2)

    def contains(self, xy: tuple[float, ...], margin: float = 0.0) -> bool:
        """Whether a floor point is inside the rectangle grown by ``margin``."""
        return (self.min_xy[0] - margin <= xy[0] <= self.max_xy[0] + margin
                and self.min_xy[1] - margin <= xy[1] <= self.max_xy[1] + margin)


@dataclass(frozen=True)
class DoorDef:
    """A gap of ``width`` in the wall shared by two rooms, centred at ``at_xy``."""

    between: tuple[str, str]
    at_xy: Vec2
    width: float
    height: float = 2.0
    line: int = 0


@dataclass(frozen=True)
class FurnitureDef:
    """A piece of furniture (a landmark that does not move).

    Attributes:
        position_xy: centre of the footprint on the floor.
        container_open: None when it is not a container, else whether it is open (a closed
            container hides its content).
        attributes: static attributes, ``{attribute: value}`` by local names.
    """

    id: str
    type: str
    room: str
    position_xy: Vec2
    yaw_deg: float
    shape: ShapeDef
    container_open: bool | None = None
    labels: tuple[str, ...] = ()
    attributes: Mapping[str, str] = field(default_factory=_empty)
    line: int = 0

    @property
    def is_container(self) -> bool:
        """Whether things can be in it."""
        return self.container_open is not None


@dataclass(frozen=True)
class ObjectDef:
    """A movable object and where it starts: exactly one of ``on``, ``in_``, ``position_xyz``.

    Attributes:
        attributes: static attributes, ``{attribute: value}`` by local names
            (``{"hasColor": "brown"}``), the ontology's own when the file gives none.
        on: the support it rests on; ``offset_xy`` shifts it from the support's centre.
        in_: the container it is in (furniture or a movable container).
        position_xyz: an explicit pose, as written (the reasoner's body convention).
        container_open: None unless the object is itself a container (a movable box).
    """

    id: str
    type: str
    attributes: Mapping[str, str] = field(default_factory=_empty)
    on: str | None = None
    in_: str | None = None
    position_xyz: Vec3 | None = None
    offset_xy: Vec2 | None = None
    yaw_deg: float = 0.0
    shape: ShapeDef = field(default_factory=lambda: ShapeDef.box((0.15, 0.15, 0.15)))
    labels: tuple[str, ...] = ()
    container_open: bool | None = None
    line: int = 0


@dataclass(frozen=True)
class AgentDef:
    """The robot or a human: where they stand, where they look, what they can perceive."""

    id: str
    is_robot: bool
    position_xy: Vec2
    yaw_deg: float = 0.0
    head_height: float = 1.6
    fov_deg: float = 120.0
    view_range_m: float = 8.0
    reach_m: float = 1.0
    line: int = 0


# ---------------------------------------------------------------- events


@dataclass(frozen=True, kw_only=True)
class Event:
    """One step of the script. ``file`` and ``line`` say where it was written."""

    file: str = ""
    line: int = 0

    def summary(self) -> str:
        """What happens, in the file's words ("swap BROWN_BOOK RED_BOOK by ROBOT")."""
        raise NotImplementedError

    def describe(self) -> str:
        """The cause recorded with the beliefs it changes: ``FILE:LINE: summary``."""
        return f"{self.file}:{self.line}: {self.summary()}"


def _by(by: str | None) -> str:
    return f" by {by}" if by else ""


@dataclass(frozen=True, kw_only=True)
class MoveEvent(Event):
    """An agent walks to a room's centre (``to_room``) or to a floor point (``to_xy``)."""

    agent: str
    to_room: str | None = None
    to_xy: Vec2 | None = None
    yaw_deg: float | None = None

    def summary(self) -> str:
        target = self.to_room if self.to_room else _fmt(self.to_xy or ())
        yaw = f" yaw {self.yaw_deg:g}" if self.yaw_deg is not None else ""
        return f"move {self.agent} to {target}{yaw}"


@dataclass(frozen=True, kw_only=True)
class LookEvent(Event):
    """An agent turns the head towards a thing (``at_id``) or a point (``at_xyz``)."""

    agent: str
    at_id: str | None = None
    at_xyz: Vec3 | None = None

    def summary(self) -> str:
        return f"look {self.agent} at {self.at_id or _fmt(self.at_xyz or ())}"


@dataclass(frozen=True, kw_only=True)
class PlaceEvent(Event):
    """Someone (``by``, or nobody in particular) puts an object on, in or at a place."""

    object: str
    on: str | None = None
    in_: str | None = None
    at_xyz: Vec3 | None = None
    offset_xy: Vec2 | None = None
    yaw_deg: float | None = None
    by: str | None = None

    def summary(self) -> str:
        if self.on:
            where = f"on {self.on}"
        elif self.in_:
            where = f"in {self.in_}"
        else:
            where = f"at {_fmt(self.at_xyz or ())}"
        return f"place {self.object} {where}{_by(self.by)}"


@dataclass(frozen=True, kw_only=True)
class SwapEvent(Event):
    """Two objects exchange their places (each takes the other's pose)."""

    a: str
    b: str
    by: str | None = None

    def summary(self) -> str:
        return f"swap {self.a} {self.b}{_by(self.by)}"


@dataclass(frozen=True, kw_only=True)
class OpenEvent(Event):
    """A container is opened (``open=True``, ``open:`` in the file) or closed (``close:``)."""

    container: str
    open: bool
    by: str | None = None

    def summary(self) -> str:
        return f"{'open' if self.open else 'close'} {self.container}{_by(self.by)}"


@dataclass(frozen=True, kw_only=True)
class TellEvent(Event):
    """The robot informs a human of an object's true location."""

    agent: str
    about: str

    def summary(self) -> str:
        return f"tell {self.agent} about {self.about}"


@dataclass(frozen=True)
class TaskDef:
    """What a user may ask for: ``bring`` the object to the user, or ``move`` it ``to`` a place."""

    id: str
    user: str
    action: str
    object: str
    to: str | None = None
    line: int = 0


Beliefs = Mapping[str, Mapping[str, tuple[tuple[str, str], ...]]]
"""agent -> object -> ((relation, landmark), ...), e.g. ``{"ALICE": {"BROWN_BOOK":
(("isOn", "BEDSIDE_TABLE"),)}}``."""


@dataclass(frozen=True, eq=False)
class Scenario:
    """Everything a scenario file says, validated against its domain.

    Attributes:
        name: the file's ``name:`` (the file stem when absent).
        path: the absolute path of the file.
        source: the file as named in messages and causes (``flat.yaml``).
        domain: the loaded ontology.
        namespace: where the ids live (the ontology's namespace unless the file sets one).
        beliefs: injected initial beliefs of humans (``beliefs:``).
        belief_lines: ``(agent, object) -> line`` of each injected belief, for causes.
        shapes: default shapes per class (``shapes:``), applied along subclasses.
        rules: the rules of the files under ``rules:`` (SPARQL CONSTRUCT), which the
            knowledge base applies with the ontology's own (`ontology.rules`).
    """

    name: str
    path: Path
    source: str
    domain: Domain
    namespace: str
    rooms: tuple[RoomDef, ...]
    doors: tuple[DoorDef, ...]
    furniture: tuple[FurnitureDef, ...]
    objects: tuple[ObjectDef, ...]
    robot: AgentDef
    humans: tuple[AgentDef, ...]
    events: tuple[Event, ...] = ()
    beliefs: Beliefs = field(default_factory=lambda: MappingProxyType({}))
    tasks: tuple[TaskDef, ...] = ()
    shapes: Mapping[str, ShapeDef] = field(default_factory=lambda: MappingProxyType({}))
    belief_lines: Mapping[tuple[str, str], int] = field(
        default_factory=lambda: MappingProxyType({})
    )
    rules: tuple[Rule, ...] = ()

    @property
    def agents(self) -> tuple[AgentDef, ...]:
        """The robot first, then the humans."""
        return (self.robot, *self.humans)

    def agent(self, agent_id: str) -> AgentDef:
        """An agent by id (KeyError when unknown)."""
        for agent in self.agents:
            if agent.id == agent_id:
                return agent
        raise KeyError(agent_id)

    def thing(self, thing_id: str) -> RoomDef | FurnitureDef | ObjectDef | AgentDef:
        """Any definition by id: room, furniture, object or agent (KeyError when unknown)."""
        for group in (self.rooms, self.furniture, self.objects, self.agents):
            for item in group:
                if item.id == thing_id:
                    return item
        raise KeyError(thing_id)

    def room_at(self, xy: tuple[float, ...]) -> RoomDef | None:
        """The room whose floor contains a point (the first one on a shared wall)."""
        return next((room for room in self.rooms if room.contains(xy)), None)

    def belief_cause(self, agent: str, obj: str) -> str:
        """The cause to record with an injected belief.

        ``FILE:LINE: belief ALICE BROWN_BOOK isOn BEDSIDE_TABLE`` (the line of the object's entry).
        """
        line = self.belief_lines.get((agent, obj), 0)
        facts = self.beliefs.get(agent, {}).get(obj, ())
        said = " ".join(f"{relation} {landmark}" for relation, landmark in facts)
        return f"{self.source}:{line}: belief {agent} {obj} {said}".rstrip()


__all__ = [
    "AgentDef",
    "Beliefs",
    "DoorDef",
    "Event",
    "FurnitureDef",
    "LookEvent",
    "MoveEvent",
    "ObjectDef",
    "OpenEvent",
    "PlaceEvent",
    "RoomDef",
    "Scenario",
    "ShapeDef",
    "SwapEvent",
    "TaskDef",
    "TellEvent",
]
