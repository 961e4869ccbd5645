"""What happens and what is wanted: ``events``, ``beliefs`` and ``tasks`` of a scenario file
(docs/scenario-format.md, "Events", "Injected beliefs", "Tasks").

Each event is one mapping with exactly one action key (``move``, ``look``, ``place``, ``swap``,
``open``, ``close``, ``tell``) and that action's options. Every reference is checked against
the ids the file declares, so a misspelt id fails at load time with a suggestion, not halfway
through playback.
"""

from __future__ import annotations

from collections.abc import Callable

from ontology.domain import Kind, Relation
from ontology.errors import UnknownNameError
from scenarios.errors import Problem, ScenarioError
from scenarios.format.context import Context
from scenarios.format.fields import child
from scenarios.format.model import (
    Event,
    LookEvent,
    MoveEvent,
    OpenEvent,
    PlaceEvent,
    Scenario,
    SwapEvent,
    TaskDef,
    TellEvent,
)
from scenarios.format.yaml_lines import YList, YMap, YNode

AGENTS = ("robot", "human")
THINGS = ("furniture", "object", "robot", "human")
PLACES = ("room", "furniture", "object")
ACTIONS = {  # action key -> (other keys allowed, other keys required)
    "move": (("to", "yaw_deg"), ("to",)),
    "look": (("at",), ("at",)),
    "place": (("on", "in", "at", "offset", "yaw_deg", "by"), ()),
    "swap": (("by",), ()),
    "open": (("by",), ()),
    "close": (("by",), ()),
    "tell": (("about",), ("about",)),
}
TASK_ACTIONS = ("bring", "move")
TASK_KEYS = ("id", "user", "action", "object", "to")


def read_events(ctx: Context, node: YNode | None) -> list[Event]:
    """``events:``: the script, in order."""
    events = []
    for i, item in enumerate(ctx.checker.items(node, "events")):
        path = child("events", i)
        spec = ctx.checker.mapping(item, path, "an event mapping such as {move: ALICE, to: "
                                   "KITCHEN}")
        if spec is None:
            continue
        event = _event(ctx, spec, path)
        if event is not None:
            events.append(event)
    return events


def _event(ctx: Context, spec: YMap, path: str) -> Event | None:
    actions = [key for key in spec.keys() if key in ACTIONS]
    if len(actions) > 1:
        ctx.report(spec.line, path, f"one action per event, got {' and '.join(actions)}")
        return None
    if not actions:
        options = {key for keys, _ in ACTIONS.values() for key in keys}
        bad = ctx.checker.unknown_keys(spec, path, [*ACTIONS, *sorted(options)])
        if not bad:
            ctx.report(spec.line, path, f"missing the action: one of {', '.join(ACTIONS)}")
        return None
    action = actions[0]
    allowed, required = ACTIONS[action]
    before = len(ctx.checker.problems)
    ctx.checker.keys(spec, path, (action, *allowed), required)
    base = {"file": ctx.checker.file, "line": spec.line}
    event = _READERS[action](ctx, spec, path, base)
    return event if len(ctx.checker.problems) == before else None


def _move(ctx: Context, spec: YMap, path: str, base: dict) -> Event | None:
    agent = ctx.ref(spec.get("move"), child(path, "move"), AGENTS, "agent")
    to = spec.get("to")
    to_room = to_xy = None
    if isinstance(to, YList):
        to_xy = ctx.checker.vector(to, child(path, "to"), 2, limit=ctx.max_length)
    elif to is not None:
        to_room = ctx.ref(to, child(path, "to"), ("room",), "room")
    yaw = ctx.checker.number(spec.get("yaw_deg"), child(path, "yaw_deg"))
    if agent is None or (to_room is None and to_xy is None):
        return None
    xy = None if to_xy is None else (to_xy[0], to_xy[1])
    return MoveEvent(agent=agent, to_room=to_room, to_xy=xy, yaw_deg=yaw, **base)


def _look(ctx: Context, spec: YMap, path: str, base: dict) -> Event | None:
    agent = ctx.ref(spec.get("look"), child(path, "look"), AGENTS, "agent")
    at = spec.get("at")
    at_id = at_xyz = None
    if isinstance(at, YList):
        at_xyz = ctx.checker.vector(at, child(path, "at"), 3, limit=ctx.max_length)
    elif at is not None:
        at_id = ctx.ref(at, child(path, "at"), THINGS, "thing")
        if at_id is not None and at_id == agent:
            ctx.report(at.line, child(path, "at"), f"{agent} cannot look at itself")
            return None
    if agent is None or (at_id is None and at_xyz is None):
        return None
    xyz = None if at_xyz is None else (at_xyz[0], at_xyz[1], at_xyz[2])
    return LookEvent(agent=agent, at_id=at_id, at_xyz=xyz, **base)


def _place(ctx: Context, spec: YMap, path: str, base: dict) -> Event | None:
    obj = ctx.ref(spec.get("place"), child(path, "place"), ("object",), "object")
    given = [key for key in ("on", "in", "at") if key in spec]
    if len(given) != 1:
        detail = "" if not given else f", not both {given[0]!r} and {given[1]!r}"
        ctx.report(spec.line, path, f"give one of on, in or at{detail}")
        return None
    on = ctx.ref(spec.get("on"), child(path, "on"), ("furniture",), "furniture",
                 kind=Kind.SUPPORT)
    inside = ctx.ref(spec.get("in"), child(path, "in"), ("furniture", "object"), "container",
                     kind=Kind.CONTAINER)
    at = ctx.checker.vector(spec.get("at"), child(path, "at"), 3, limit=ctx.max_length)
    if inside is not None and inside == obj:
        ctx.report(spec.value_line("in"), child(path, "in"), f"{obj} cannot be in itself")
    offset = ctx.checker.vector(spec.get("offset"), child(path, "offset"), 2, limit=ctx.max_length)
    if "offset" in spec and "on" not in spec:
        ctx.report(spec.key_line("offset"), child(path, "offset"),
                   "an offset goes with on: (a shift from the support's centre)")
    yaw = ctx.checker.number(spec.get("yaw_deg"), child(path, "yaw_deg"))
    by = ctx.ref(spec.get("by"), child(path, "by"), AGENTS, "agent")
    if obj is None:
        return None
    return PlaceEvent(
        object=obj, on=on, in_=inside, at_xyz=None if at is None else (at[0], at[1], at[2]),
        offset_xy=None if offset is None else (offset[0], offset[1]), yaw_deg=yaw, by=by, **base,
    )


def _swap(ctx: Context, spec: YMap, path: str, base: dict) -> Event | None:
    node = spec.get("swap")
    where = child(path, "swap")
    if not isinstance(node, YList) or len(node.items) != 2:
        ctx.checker.expected(node, where, "a list of two object ids")
        return None
    a, b = (ctx.ref(item, child(where, i), ("object",), "object")
            for i, item in enumerate(node.items))
    by = ctx.ref(spec.get("by"), child(path, "by"), AGENTS, "agent")
    if a is None or b is None:
        return None
    if a == b:
        ctx.report(node.line, where, f"expected two different objects, got {a} twice")
        return None
    return SwapEvent(a=a, b=b, by=by, **base)


def _open_or_close(ctx: Context, spec: YMap, path: str, base: dict, *, is_open: bool
                   ) -> Event | None:
    key = "open" if is_open else "close"
    container = ctx.ref(spec.get(key), child(path, key), ("furniture", "object"), "container",
                        kind=Kind.CONTAINER)
    by = ctx.ref(spec.get("by"), child(path, "by"), AGENTS, "agent")
    if container is None:
        return None
    return OpenEvent(container=container, open=is_open, by=by, **base)


def _tell(ctx: Context, spec: YMap, path: str, base: dict) -> Event | None:
    agent = ctx.ref(spec.get("tell"), child(path, "tell"), ("human",), "human")
    about = ctx.ref(spec.get("about"), child(path, "about"), ("object",), "object")
    if agent is None or about is None:
        return None
    return TellEvent(agent=agent, about=about, **base)


_READERS: dict[str, Callable[[Context, YMap, str, dict], Event | None]] = {
    "move": _move,
    "look": _look,
    "place": _place,
    "swap": _swap,
    "open": lambda ctx, spec, path, base: _open_or_close(ctx, spec, path, base, is_open=True),
    "close": lambda ctx, spec, path, base: _open_or_close(ctx, spec, path, base, is_open=False),
    "tell": _tell,
}


# ------------------------------------------------------------ beliefs


def read_beliefs(ctx: Context, node: YNode | None
                 ) -> tuple[dict[str, dict[str, tuple[tuple[str, str], ...]]],
                            dict[tuple[str, str], int]]:
    """``beliefs: {HUMAN: {OBJECT: {relation: landmark}}}``: injected initial beliefs.

    Relations are the domain's spatial relations by local name (``isOn``); a non-functional
    one may take a list of landmarks (``isIn: [TOY_BOX, BEDROOM]``).

    Returns:
        The beliefs, and the line of each (agent, object) entry.
    """
    beliefs: dict[str, dict[str, tuple[tuple[str, str], ...]]] = {}
    lines: dict[tuple[str, str], int] = {}
    top = ctx.checker.mapping(node, "beliefs", "a mapping {HUMAN: {OBJECT: {relation: "
                              "landmark}}}")
    if top is None:
        return beliefs, lines
    for agent_entry in top.entries:
        agent_path = child("beliefs", agent_entry.key)
        agent = ctx.ref_name(agent_entry.key, agent_entry.key_line, agent_path, ("human",),
                             "human")
        objects = ctx.checker.mapping(agent_entry.value, agent_path,
                                      "a mapping {OBJECT: {relation: landmark}}")
        if objects is None:
            continue
        for object_entry in objects.entries:
            object_path = child(agent_path, object_entry.key)
            obj = ctx.ref_name(object_entry.key, object_entry.key_line, object_path,
                               ("object",), "object")
            facts = _belief_facts(ctx, object_entry.value, object_path, obj)
            if agent is not None and obj is not None and facts is not None:
                beliefs.setdefault(agent, {})[obj] = facts
                lines[(agent, obj)] = object_entry.key_line
    return beliefs, lines


def _belief_facts(ctx: Context, node: YNode, path: str, obj: str | None
                  ) -> tuple[tuple[str, str], ...] | None:
    relations = ctx.checker.mapping(node, path, "a mapping {relation: landmark}")
    if relations is None:
        return None
    if not relations.entries:
        ctx.report(relations.line, path, "expected at least one {relation: landmark}")
        return None
    facts: list[tuple[str, str]] = []
    ok = True
    for entry in relations.entries:
        where = child(path, entry.key)
        relation = _spatial_relation(ctx, entry.key, entry.key_line, where)
        if relation is None:
            ok = False
            continue
        items = entry.value.items if isinstance(entry.value, YList) else (entry.value,)
        if isinstance(entry.value, YList) and relation.functional and len(items) != 1:
            ctx.report(entry.value.line, where, f"{relation.name} is functional: give one "
                       f"landmark, got {len(items)}")
            ok = False
            continue
        for i, item in enumerate(items):
            item_path = child(where, i) if isinstance(entry.value, YList) else where
            landmark = ctx.ref(item, item_path, PLACES, "landmark")
            if landmark is None or not _landmark_fits(ctx, relation, landmark, item.line,
                                                      item_path):
                ok = False
                continue
            if landmark == obj:
                ctx.report(item.line, item_path, f"{obj} cannot be {relation.name} itself")
                ok = False
                continue
            facts.append((relation.name, landmark))
    return tuple(facts) if ok else None


def _spatial_relation(ctx: Context, name: str, line: int, path: str) -> Relation | None:
    domain = ctx.domain
    if domain is None:
        return None
    spatial = [r.name for r in domain.spatial_relations]
    try:
        relation = domain.relation(name)
    except UnknownNameError:
        ctx.report(line, path, str(UnknownNameError("spatial relation", name, spatial)))
        return None
    if not relation.spatial:
        ctx.report(line, path, f"{name} is not a spatial relation (expected one of "
                   f"{', '.join(spatial)})")
        return None
    return relation


def _landmark_fits(ctx: Context, relation: Relation, landmark: str, line: int, path: str
                   ) -> bool:
    """Whether a landmark is of a class the relation takes (``bahis:landmarkClass``)."""
    cls = ctx.domain_class(landmark)
    if not relation.landmarks or cls is None or ctx.domain is None:
        return True
    if cls.iri in relation.landmarks or cls.ancestors & relation.landmarks:
        return True
    names = sorted(c.name for c in ctx.domain.classes.values() if c.iri in relation.landmarks)
    ctx.report(line, path, f"{landmark} (a {cls.name}) cannot be the landmark of "
               f"{relation.name}: expected a {' or a '.join(names)}")
    return False


# ------------------------------------------------------------ tasks


def read_tasks(ctx: Context, node: YNode | None) -> list[TaskDef]:
    """``tasks:``: what users may ask for (``bring`` to the user, ``move`` to a place)."""
    tasks = []
    seen: dict[str, int] = {}
    for i, item in enumerate(ctx.checker.items(node, "tasks")):
        path = child("tasks", i)
        spec = ctx.checker.mapping(item, path, "a task mapping {id, user, action, object}")
        if spec is None:
            continue
        ctx.checker.keys(spec, path, TASK_KEYS, ("id", "user", "action", "object"))
        task_id = ctx.checker.string(spec.get("id"), child(path, "id"), "a task id")
        if task_id is not None and task_id in seen:
            ctx.report(spec.value_line("id"), child(path, "id"),
                       f"duplicate task id {task_id!r} (first at line {seen[task_id]})")
            task_id = None
        elif task_id is not None:
            seen[task_id] = spec.value_line("id")
        user = ctx.ref(spec.get("user"), child(path, "user"), ("human",), "human")
        action = ctx.checker.string(spec.get("action"), child(path, "action"), "an action")
        if action is not None and action not in TASK_ACTIONS:
            ctx.report(spec.value_line("action"), child(path, "action"),
                       str(UnknownNameError("action", action, TASK_ACTIONS))
                       + f" (expected {' or '.join(TASK_ACTIONS)})")
            action = None
        obj = ctx.ref(spec.get("object"), child(path, "object"), ("object",), "object")
        to = _task_target(ctx, spec, path, action)
        if task_id and user and action and obj and (to is not None or action == "bring"):
            tasks.append(TaskDef(task_id, user, action, obj, to, spec.line))
    return tasks


def _task_target(ctx: Context, spec: YMap, path: str, action: str | None) -> str | None:
    if action == "bring":
        if "to" in spec:
            ctx.report(spec.key_line("to"), child(path, "to"),
                       "bring takes the object to the user: use action: move to give a place")
        return None
    if action == "move" and "to" not in spec:
        ctx.report(spec.line, path, "missing required key 'to' (where to move the object)")
        return None
    to = ctx.ref(spec.get("to"), child(path, "to"), ("furniture", "object"), "place")
    kinds = ctx.kinds(to) if to else None
    if to and kinds is not None and not kinds & {Kind.SUPPORT, Kind.CONTAINER}:
        ctx.report(spec.value_line("to"), child(path, "to"),
                   f"{to} is neither a support nor a container: nothing can be put there")
        return None
    return to


__all__ = ["read_beliefs", "read_events", "read_tasks"]


def read_event(scenario: Scenario, document: str, file: str) -> Event:
    """One event given on its own (``{"move": "ALICE", "to": "BEDROOM"}`` as YAML or JSON
    text), read against the ids of a loaded scenario, as the script's events are.

    Raises:
        ScenarioError: the first problem, in one line (``file: event.to: unknown room ...``).
    """
    from scenarios.format.context import LoaderConfig, Thing
    from scenarios.format.fields import Checker
    from scenarios.format.yaml_lines import parse_yaml

    root, problems = parse_yaml(document, file)
    checker = Checker(file)
    checker.problems.extend(problems)
    ctx = Context(checker, scenario.domain, scenario.path.parent, LoaderConfig())
    declared = [(r, "room") for r in scenario.rooms]
    declared += [(f, "furniture") for f in scenario.furniture]
    declared += [(o, "object") for o in scenario.objects]
    for thing, category in declared:
        ctx.register(Thing(thing.id, category, 0, "", thing.type))
    ctx.register(Thing(scenario.robot.id, "robot", 0, ""))
    for human in scenario.humans:
        ctx.register(Thing(human.id, "human", 0, ""))
    event = None
    if not checker.problems:
        spec = checker.mapping(root, "event", 'an event mapping such as {"move": "ALICE", '
                               '"to": "KITCHEN"}')
        if spec is not None:
            event = _event(ctx, spec, "event")
    if event is None or checker.problems:
        problems = checker.problems or [Problem(file, None, "event", "not an event")]
        raise ScenarioError(problems[0], problems)
    return event
