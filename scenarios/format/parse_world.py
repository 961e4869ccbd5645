"""The place and its inhabitants: ``shapes``, ``rooms``, ``doors``, ``furniture``, ``objects``
and ``agents`` of a scenario file (docs/scenario-format.md).

Each reader checks one section against the spec and the ontology and returns the definitions it
could build; problems go to the shared `Context`. Geometry is checked as far as a person would
notice from the file alone (a door off the shared wall, furniture outside its room, an object in
itself); what can be seen from where is the reasoner's business.
"""

from __future__ import annotations

from dataclasses import fields
from types import MappingProxyType

from ontology.domain import Kind
from scenarios.format.context import Context
from scenarios.format.fields import child
from scenarios.format.layout import check_rooms
from scenarios.format.model import AgentDef, DoorDef, FurnitureDef, ObjectDef, RoomDef, ShapeDef
from scenarios.format.yaml_lines import YList, YMap, YNode, YScalar

ROOM_KEYS = ("id", "type", "min", "max", "height", "label")
DOOR_KEYS = ("between", "at", "width", "height")
FURNITURE_KEYS = ("id", "type", "room", "position", "yaw_deg", "shape", "container", "label")
OBJECT_KEYS = ("id", "type", "on", "in", "position", "offset", "yaw_deg", "shape", "container",
               "label")
AGENT_KEYS = ("id", "position", "yaw_deg", "head_height", "fov_deg", "view_range_m", "reach_m")
PLACEMENTS = ("on", "in", "position")


def read_shapes(ctx: Context, node: YNode | None) -> dict[str, ShapeDef]:
    """``shapes: {Class: shape}``: default shapes per class (an extension of the spec)."""
    shapes = ctx.checker.mapping(node, "shapes", "a mapping of class names to shapes")
    if shapes is None:
        return {}
    for entry in shapes.entries:
        path = child("shapes", entry.key)
        cls = ctx.resolve_class(_key_node(entry.key, entry.key_line), path, None)
        shape = ctx.shape(entry.value, path)
        if cls is not None and shape is not None:
            ctx.shapes[cls] = shape
    return dict(ctx.shapes)


def read_rooms(ctx: Context, node: YNode | None) -> list[RoomDef]:
    """``rooms:``: axis-aligned floor rectangles."""
    rooms = []
    for i, item in enumerate(ctx.checker.items(node, "rooms")):
        path = child("rooms", i)
        room = ctx.checker.mapping(item, path, "a room mapping {id, min, max, height}")
        if room is None:
            continue
        ctx.checker.keys(room, path, ROOM_KEYS, ("id", "min", "max"))
        room_id = ctx.declare(room, path, "room")
        cls = ctx.class_of(room, path, "room", room_id)
        low = ctx.checker.vector(room.get("min"), child(path, "min"), 2, limit=ctx.max_length)
        high = ctx.checker.vector(room.get("max"), child(path, "max"), 2, limit=ctx.max_length)
        height = ctx.checker.number(room.get("height"), child(path, "height"), positive=True,
                                     limit=ctx.max_length)
        if height is None and "height" not in room:
            height = ctx.config.room_height_m
        labels = ctx.checker.words(room.get("label"), child(path, "label"))
        if low and high and not (low[0] < high[0] and low[1] < high[1]):
            line = room.value_line("max")
            ctx.report(line, child(path, "max"), f"max {_xy(high)} must be greater than min "
                       f"{_xy(low)} on both axes")
            continue
        if room_id and cls and low and high and height:
            ctx.classify(room_id, cls)
            rooms.append(RoomDef(room_id, cls, (low[0], low[1]), (high[0], high[1]), height,
                                 labels, room.line))
        else:
            ctx.rooms_complete = False
    check_rooms(ctx, rooms)
    return rooms


def read_doors(ctx: Context, node: YNode | None, rooms: dict[str, RoomDef]) -> list[DoorDef]:
    """``doors:``: gaps in the wall two rooms share."""
    doors = []
    for i, item in enumerate(ctx.checker.items(node, "doors")):
        path = child("doors", i)
        door = ctx.checker.mapping(item, path, "a door mapping {between, at, width}")
        if door is None:
            continue
        ctx.checker.keys(door, path, DOOR_KEYS, ("between", "at", "width"))
        between = _two_refs(ctx, door.get("between"), child(path, "between"), ("room",), "room")
        at = ctx.checker.vector(door.get("at"), child(path, "at"), 2, limit=ctx.max_length)
        width = ctx.checker.number(door.get("width"), child(path, "width"), positive=True,
                                   limit=ctx.max_length)
        height = ctx.checker.number(door.get("height"), child(path, "height"), positive=True,
                                    limit=ctx.max_length)
        if between is None or at is None or width is None or (height is None and "height" in door):
            continue
        pair = [rooms.get(between[0]), rooms.get(between[1])]
        if frozenset(between) in ctx.overlapping_rooms:
            continue  # reported as overlapping rooms: no shared wall to check the door against
        if pair[0] is not None and pair[1] is not None:
            tolerance = ctx.config.door_tolerance_m
            if not all(_wall_distance(room, at) <= tolerance for room in pair):
                ctx.report(door.value_line("at"), child(path, "at"),
                           f"{_xy(at)} is not on a wall shared by {between[0]} and {between[1]}")
                continue
            lowest = min(pair[0].height, pair[1].height)
            if height is not None and height > lowest:
                ctx.report(door.value_line("height"), child(path, "height"),
                           f"{height:g} m is higher than the rooms ({lowest:g} m)")
                continue
        doors.append(DoorDef(between, (at[0], at[1]), width,
                             2.0 if height is None else height, door.line))
    return doors


def read_furniture(ctx: Context, node: YNode | None, rooms: dict[str, RoomDef]
                   ) -> list[FurnitureDef]:
    """``furniture:``: landmarks with a footprint position, a shape and maybe a container."""
    result = []
    for i, item in enumerate(ctx.checker.items(node, "furniture")):
        path = child("furniture", i)
        piece = ctx.checker.mapping(item, path, "a furniture mapping {id, type, room, position, "
                                    "shape}")
        if piece is None:
            continue
        ctx.checker.missing_keys(piece, path, ("id", "position"))
        thing_id = ctx.declare(piece, path, "furniture")
        cls = ctx.class_of(piece, path, "furniture", thing_id)
        if thing_id and cls:
            ctx.classify(thing_id, cls)
        position = ctx.checker.vector(piece.get("position"), child(path, "position"), 2,
                                       limit=ctx.max_length)
        room = _room_of(ctx, piece, path, position, rooms)
        yaw = _yaw(ctx, piece, path)
        shape = _shape(ctx, piece, path, cls, required=True)
        container = _container(ctx, piece, path, cls)
        labels = ctx.checker.words(piece.get("label"), child(path, "label"))
        attributes = ctx.attributes(piece, path, FURNITURE_KEYS, thing_id)
        if thing_id and cls and position and room and shape and yaw is not None \
                and container is not False:
            result.append(FurnitureDef(
                thing_id, cls, room, (position[0], position[1]), yaw, shape,
                None if container is None else container[0], labels,
                MappingProxyType(attributes), piece.line,
            ))
    return result


def read_objects(ctx: Context, node: YNode | None, rooms: dict[str, RoomDef]
                 ) -> list[ObjectDef]:
    """``objects:``: movable things placed ``on`` a support, ``in`` a container or at a pose.

    Objects may be in other (movable) containers declared later in the file, so every id is
    registered before any ``on``/``in`` is resolved.
    """
    pending = []
    for i, item in enumerate(ctx.checker.items(node, "objects")):
        path = child("objects", i)
        obj = ctx.checker.mapping(item, path, "an object mapping {id, type, on|in|position}")
        if obj is None:
            continue
        ctx.checker.missing_keys(obj, path, ("id",))
        thing_id = ctx.declare(obj, path, "object")
        cls = ctx.class_of(obj, path, "object", thing_id)
        if thing_id and cls:
            ctx.classify(thing_id, cls)
        pending.append((path, obj, thing_id, cls))
    result = []
    where: dict[str, tuple[int, str]] = {}
    for path, obj, thing_id, cls in pending:
        built = _object(ctx, path, obj, thing_id, cls, rooms)
        if built is not None:
            result.append(built)
            where[built.id] = (obj.value_line("in"), child(path, "in"))
    _report_cycles(ctx, result, where)
    return result


def _object(ctx: Context, path: str, obj: YMap, thing_id: str | None, cls: str | None,
            rooms: dict[str, RoomDef]) -> ObjectDef | None:
    given = [k for k in PLACEMENTS if k in obj]
    if not given:
        ctx.report(obj.line, path, "missing its place: give one of on, in or position")
    elif len(given) > 1:
        line = obj.key_line(given[1])
        ctx.report(line, child(path, given[1]), f"give one of on, in or position, not both "
                   f"{given[0]!r} and {given[1]!r}")
    on = ctx.ref(obj.get("on"), child(path, "on"), ("furniture",), "furniture", kind=Kind.SUPPORT)
    inside = ctx.ref(obj.get("in"), child(path, "in"), ("furniture", "object"), "container",
                     kind=Kind.CONTAINER)
    position = ctx.checker.vector(obj.get("position"), child(path, "position"), 3,
                                  limit=ctx.max_length)
    if position is not None and _outside(ctx, position, rooms):
        ctx.report(obj.value_line("position"), child(path, "position"),
                   f"{_xy(position)} is not inside any room")
        position = None
    offset = ctx.checker.vector(obj.get("offset"), child(path, "offset"), 2, limit=ctx.max_length)
    if "offset" in obj and "on" not in obj:
        ctx.report(obj.key_line("offset"), child(path, "offset"),
                   "an offset goes with on: (a shift from the support's centre)")
        offset = None
    if inside is not None and inside == thing_id:
        ctx.report(obj.value_line("in"), child(path, "in"), f"{thing_id} cannot be in itself")
        inside = None
    yaw = _yaw(ctx, obj, path)
    shape = _shape(ctx, obj, path, cls, required=False)
    container = _container(ctx, obj, path, cls)
    labels = ctx.checker.words(obj.get("label"), child(path, "label"))
    attributes = ctx.attributes(obj, path, OBJECT_KEYS, thing_id)
    placements = [p for p in (on, inside, position) if p is not None]
    if (thing_id is None or cls is None or len(given) != 1 or len(placements) != 1
            or shape is None or yaw is None or container is False
            or (offset is None and "offset" in obj)):
        return None
    return ObjectDef(
        thing_id, cls, MappingProxyType(attributes), on=on, in_=inside,
        position_xyz=position, offset_xy=offset, yaw_deg=yaw, shape=shape, labels=labels,
        container_open=None if container is None else container[0], line=obj.line,
    )


def _report_cycles(ctx: Context, objects: list[ObjectDef], where: dict[str, tuple[int, str]]
                   ) -> None:
    """Objects in movable containers that end up inside themselves (A in B, B in A)."""
    inside = {obj.id: obj.in_ for obj in objects if obj.in_}
    reported: set[str] = set()
    for obj in objects:
        chain = [obj.id]
        current = inside.get(obj.id)
        while current is not None and current not in chain:
            chain.append(current)
            current = inside.get(current)
        if current == obj.id and not reported & set(chain):
            reported.update(chain)
            line, path = where[obj.id]
            ctx.report(line, path, f"{obj.id} would be inside itself: "
                       f"{' in '.join([*chain, obj.id])}")


def read_agents(ctx: Context, node: YNode | None, rooms: dict[str, RoomDef]
                ) -> tuple[AgentDef | None, list[AgentDef]]:
    """``agents: {robot: {...}, humans: [...]}``."""
    agents = ctx.checker.mapping(node, "agents", "a mapping {robot: {...}, humans: [...]}")
    if agents is None:
        return None, []
    ctx.checker.keys(agents, "agents", ("robot", "humans"), ("robot",))
    robot = None
    if "robot" in agents:
        robot = _agent(ctx, agents.get("robot"), "agents.robot", rooms, is_robot=True)
    humans = []
    for i, item in enumerate(ctx.checker.items(agents.get("humans"), "agents.humans")):
        human = _agent(ctx, item, child("agents.humans", i), rooms, is_robot=False)
        if human is not None:
            humans.append(human)
    return robot, humans


def _agent(ctx: Context, node: YNode | None, path: str, rooms: dict[str, RoomDef], *,
           is_robot: bool) -> AgentDef | None:
    agent = ctx.checker.mapping(node, path, "an agent mapping {id, position, yaw_deg}")
    if agent is None:
        return None
    ctx.checker.keys(agent, path, AGENT_KEYS, ("id", "position"))
    agent_id = ctx.declare(agent, path, "robot" if is_robot else "human")
    position = ctx.checker.vector(agent.get("position"), child(path, "position"), 2,
                                   limit=ctx.max_length)
    if position is not None and _outside(ctx, position, rooms):
        ctx.report(agent.value_line("position"), child(path, "position"),
                   f"{_xy(position)} is not inside any room")
        position = None
    values = {f.name: f.default for f in fields(AgentDef) if f.name in AGENT_KEYS[2:]}
    ok = True
    for key in values:
        if key not in agent:
            continue
        value = ctx.checker.number(agent.get(key), child(path, key), positive=key != "yaw_deg",
                                   limit=None if key in ("yaw_deg", "fov_deg") else
                                   ctx.max_length)
        if value is None:
            ok = False
        elif key == "fov_deg" and value > 360:
            ctx.report(agent.value_line(key), child(path, key),
                       f"a field of view is at most 360 degrees, got {value:g}")
            ok = False
        else:
            values[key] = value
    if agent_id is None or position is None or not ok:
        return None
    return AgentDef(agent_id, is_robot, (position[0], position[1]), line=agent.line, **values)


# ------------------------------------------------------------ shared pieces


def _room_of(ctx: Context, piece: YMap, path: str, position: tuple[float, ...] | None,
             rooms: dict[str, RoomDef]) -> str | None:
    """The ``room:`` of a piece of furniture (checked against its position), or the room its
    position is in."""
    if "room" in piece:
        room = ctx.ref(piece.get("room"), child(path, "room"), ("room",), "room")
        if room is not None and position is not None and room in rooms \
                and not rooms[room].contains(position):
            ctx.report(piece.value_line("position"), child(path, "position"),
                       f"{_xy(position)} is outside {room} ({_xy(rooms[room].min_xy)} to "
                       f"{_xy(rooms[room].max_xy)})")
            return None
        return room
    if position is None:
        return None
    room_def = next((r for r in rooms.values() if r.contains(position)), None)
    if room_def is None and not ctx.rooms_complete:
        return None  # its room may be one whose definition has a problem (already reported)
    if room_def is None:
        ctx.report(piece.value_line("position"), child(path, "position"),
                   f"{_xy(position)} is not inside any room")
        return None
    return room_def.id


def _outside(ctx: Context, xy: tuple[float, ...], rooms: dict[str, RoomDef]) -> bool:
    """Whether a point is outside every room (unknowable when a room failed to load)."""
    return ctx.rooms_complete and not any(room.contains(xy) for room in rooms.values())


def _yaw(ctx: Context, node: YMap, path: str) -> float | None:
    if "yaw_deg" not in node:
        return 0.0
    return ctx.checker.number(node.get("yaw_deg"), child(path, "yaw_deg"))


def _shape(ctx: Context, node: YMap, path: str, cls: str | None, *, required: bool
           ) -> ShapeDef | None:
    if "shape" in node:
        return ctx.shape(node.get("shape"), child(path, "shape"))
    default = ctx.default_shape(cls)
    if default is not None:
        return default
    if not required:
        return ctx.config.object_shape
    if cls is not None:
        ctx.report(node.line, path, f"missing required key 'shape' (or give {cls} a default "
                   "under shapes:)")
    return None


def _container(ctx: Context, node: YMap, path: str, cls: str | None
               ) -> tuple[bool] | None | bool:
    """``(open,)`` for a container, None for anything else, False after a problem."""
    is_container = (cls is not None and ctx.domain is not None
                    and Kind.CONTAINER in ctx.domain.classes[cls].kinds)
    if "container" not in node:
        return (ctx.config.container_open,) if is_container else None
    where = child(path, "container")
    spec = ctx.checker.mapping(node.get("container"), where, "{open: true|false}")
    if spec is None:
        return False
    ctx.checker.keys(spec, where, ("open",))
    is_open = ctx.checker.boolean(spec.get("open"), child(where, "open"))
    if is_open is None and "open" in spec:
        return False
    if cls is not None and not is_container:
        ctx.report(node.key_line("container"), where,
                   f"{cls} is not a container class in the ontology (make it a subclass of "
                   "bahis:Container to put things in it)")
        return False
    return (ctx.config.container_open if is_open is None else is_open,)


def _two_refs(ctx: Context, node: YNode | None, path: str, categories: tuple[str, ...],
              what: str) -> tuple[str, str] | None:
    if node is None:
        return None
    if not isinstance(node, YList) or len(node.items) != 2:
        ctx.checker.expected(node, path, f"a list of two {what} ids")
        return None
    first, second = (ctx.ref(item, child(path, i), categories, what)
                     for i, item in enumerate(node.items))
    if first is None or second is None:
        return None
    if first == second:
        ctx.report(node.line, path, f"expected two different {what}s, got {first} twice")
        return None
    return first, second


def _wall_distance(room: RoomDef, xy: tuple[float, ...]) -> float:
    """Distance from a point to the border of a room's rectangle."""
    (x0, y0), (x1, y1) = room.min_xy, room.max_xy
    x, y = xy[0], xy[1]
    if x0 <= x <= x1 and y0 <= y <= y1:
        return min(x - x0, x1 - x, y - y0, y1 - y)
    dx = max(x0 - x, 0.0, x - x1)
    dy = max(y0 - y, 0.0, y - y1)
    return (dx * dx + dy * dy) ** 0.5


def _xy(values: tuple[float, ...]) -> str:
    return "[" + ", ".join(f"{v:g}" for v in values) + "]"


def _key_node(key: str, line: int) -> YNode:
    return YScalar(key, key, line)


__all__ = ["read_agents", "read_doors", "read_furniture", "read_objects", "read_rooms",
           "read_shapes"]
