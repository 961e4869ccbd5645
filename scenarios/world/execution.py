"""Fission: a system ``execute`` becomes non-verbal robot actions run in the simulated world.

The dialogue manager hands back a `Command` (bring X to the user, move X to D). Here it becomes
a plan of primitive actions (the study's robot had the same three): **moveTo** (the robot walks
up to a thing), **grasp** (it picks the object up: the object leaves its support and rides in
the robot's hand), **release** (it puts the object down: into the user's hand next to her for a
bring, on the destination's top or into it for a move), plus **open**/**close** when the object
is in, or goes into, a closed container.

The plan is run through the reasoner's public API (`move_agent`, `set_pose`, `place_on`,
`place_in`, `set_open`) and then `GeometricReasoner.update` recomputes the robot's facts and
what every human perceives: whoever sees the object arrive perceives it there, whoever sees the
place it was taken from (but not where it went) sees that it is gone (her belief is
withdrawn), whoever is away keeps the old belief, so a dialogue can *create* a divergence for
someone else (the robot tidies a mug away while Bob is in another room). By default perception
runs after the release and after closing a container (``ExecutionConfig.perceive_after``), so
once for most commands; adding ``"grasp"`` also lets people who see the pick-up, but not the
drop, perceive the object in the robot's hand, at the cost of a second update.

Whether a dialogue succeeded is decided by the command, not by the world: the executed command
must equal the user's intended one (`scenarios.simulation.tasks.Task.command`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from ontology.domain import Kind
from ontology.errors import BahisError

PRIMITIVES = ("moveTo", "grasp", "release", "open", "close")


class ExecutionError(BahisError, ValueError):
    """A command cannot be executed in this world (its object or destination is not in it)."""


@dataclass(frozen=True)
class ExecutionConfig:
    """Geometry of the robot's actions.

    Attributes:
        approach_m: how far from a thing's footprint the robot stops.
        hand_height_m: the height of an object held by the robot or handed to a user.
        handover_m: how far from the user the robot releases a brought object (within her
            reach, so she perceives it in her hand).
        perceive_after: the primitives after which the reasoner recomputes perception.
    """

    approach_m: float = 0.4
    hand_height_m: float = 0.9
    handover_m: float = 0.35
    perceive_after: tuple[str, ...] = ("release", "close")


@dataclass(frozen=True)
class Action:
    """One primitive action: what, on which thing, and where (``xy`` for moveTo)."""

    kind: str
    target: str
    xy: tuple[float, float] | None = None
    yaw_deg: float | None = None
    into: str | None = None

    def describe(self) -> str:
        """``moveTo(KITCHEN_TABLE)``, ``release(BROWN_BOOK, ALICE)``."""
        extra = f", {self.into}" if self.into else ""
        return f"{self.kind}({self.target}{extra})"


@dataclass(frozen=True)
class ExecutionReport:
    """What running a command did.

    Attributes:
        command: ``(action, object, destination)`` executed.
        plan: the primitive actions, in order.
        updates: the reasoner's reports of the perception updates.
        perceived: per human, the subjects she perceived anew.
        withdrawn: per human, the objects she saw were no longer where she believed.
    """

    command: tuple[str, str, str]
    plan: tuple[Action, ...]
    updates: tuple[Any, ...] = ()
    perceived: dict[str, tuple[str, ...]] = field(default_factory=dict)
    withdrawn: dict[str, tuple[str, ...]] = field(default_factory=dict)

    def as_dict(self) -> dict[str, object]:
        """The report as plain values (dialogue logs)."""
        return {"command": list(self.command), "plan": [a.describe() for a in self.plan],
                "perceived": {h: list(s) for h, s in self.perceived.items() if s},
                "withdrawn": {h: list(s) for h, s in self.withdrawn.items() if s}}


def _command(command: Any) -> tuple[str, str, str]:
    if isinstance(command, tuple):
        return (str(command[0]), str(command[1]), str(command[2]))
    return (command.action, command.object, command.to)


def _extent(situation: Any, name: str) -> float:
    """Half the footprint of a thing (from the scenario's shapes), 0.3 m for an agent."""
    try:
        thing = situation.scenario.thing(name)
    except KeyError:
        return 0.3
    shape = getattr(thing, "shape", None)
    if shape is None:
        return 0.3
    if shape.kind == "box" and shape.size is not None:
        return max(shape.size[0], shape.size[1]) / 2
    if shape.kind == "cylinder" and shape.radius is not None:
        return float(shape.radius)
    return 0.5


def _xy(situation: Any, name: str) -> tuple[float, float]:
    reasoner = situation.reasoner
    if name in situation.humans or name == situation.robot:
        pose = reasoner.agent_pose(name)
        return (pose.x, pose.y)
    pose = reasoner.pose_of(name)
    return (pose.x, pose.y)


def _approach(situation: Any, name: str, config: ExecutionConfig) -> tuple[tuple[float, float],
                                                                          float]:
    """Where the robot stands to act on a thing: between it and the middle of its room."""
    x, y = _xy(situation, name)
    room = situation.scenario.room_at((x, y))
    cx, cy = room.centre if room is not None else (x + 1.0, y)
    dx, dy = cx - x, cy - y
    norm = math.hypot(dx, dy)
    if norm < 1e-6:
        dx, dy, norm = 1.0, 0.0, 1.0
    distance = min(_extent(situation, name) + config.approach_m, norm)
    px, py = x + dx / norm * distance, y + dy / norm * distance
    yaw = math.degrees(math.atan2(y - py, x - px))
    return (px, py), yaw


def _kinds(situation: Any, name: str) -> frozenset[Kind]:
    kb = situation.kb
    cls = kb.domain.classes.get(kb.class_of(name))
    return cls.kinds if cls is not None else frozenset()


def _closed_holder(situation: Any, obj: str) -> str | None:
    """The closed container an object is in (robot's view), if any."""
    reasoner = situation.reasoner
    for _, landmark in situation.kb.facts_about(None, obj):
        if Kind.CONTAINER in _kinds(situation, landmark) and reasoner.is_open(landmark) is False:
            return landmark
    return None


def plan(situation: Any, command: Any, config: ExecutionConfig | None = None) -> list[Action]:
    """The primitive actions of a command in the current world."""
    config = config or ExecutionConfig()
    action, obj, to = _command(command)
    objects = {o.id for o in situation.scenario.objects}
    places = objects | {f.id for f in situation.scenario.furniture} | set(situation.humans)
    if obj not in objects:
        raise ExecutionError(f"cannot {action} {obj}: it is not an object of "
                             f"{situation.scenario.source}")
    if to not in places:
        raise ExecutionError(f"cannot {action} {obj} to {to}: no such place or person in "
                             f"{situation.scenario.source}")
    steps: list[Action] = []
    xy, yaw = _approach(situation, obj, config)
    steps.append(Action("moveTo", obj, xy, yaw))
    holder = _closed_holder(situation, obj)
    if holder:
        steps.append(Action("open", holder))
    steps.append(Action("grasp", obj))
    if holder:
        steps.append(Action("close", holder))
    xy, yaw = _approach(situation, to, config)
    steps.append(Action("moveTo", to, xy, yaw))
    closed_target = (action == "move" and Kind.CONTAINER in _kinds(situation, to)
                     and situation.reasoner.is_open(to) is False)
    if closed_target:
        steps.append(Action("open", to))
    steps.append(Action("release", obj, into=to))
    if closed_target:
        steps.append(Action("close", to))
    return steps


def execute(situation: Any, command: Any, config: ExecutionConfig | None = None,
            cause: str | None = None) -> ExecutionReport:
    """Run a command's plan in the situation's world, with perception updates.

    Args:
        situation: the `scenarios.world.situation.Situation`; its ``step`` advances by one per
        update. command: a `his.manager.Command` (or an ``(action, object, to)`` tuple).
        config: the geometry of the actions.
        cause: the provenance of what people perceive (default: the command).
    """
    config = config or ExecutionConfig()
    triple = _command(command)
    action, obj, to = triple
    cause = cause or f"robot executes {action} {obj} to {to}"
    steps = plan(situation, command, config)
    reasoner = situation.reasoner
    updates = []
    robot = situation.robot
    for step in steps:
        if step.kind == "moveTo":
            reasoner.move_agent(robot, step.xy, yaw_deg=step.yaw_deg)
        elif step.kind == "open":
            reasoner.set_open(step.target, True)
        elif step.kind == "close":
            reasoner.set_open(step.target, False)
        elif step.kind == "grasp":
            rx, ry = _xy(situation, robot)
            reasoner.set_pose(obj, (rx, ry, config.hand_height_m))
        elif step.kind == "release":
            _release(situation, obj, to, action, config)
        if step.kind in config.perceive_after:
            situation.step += 1
            updates.append(reasoner.update(step=situation.step,
                                           cause=f"{cause}: {step.describe()}"))
    perceived: dict[str, tuple[str, ...]] = {}
    withdrawn: dict[str, tuple[str, ...]] = {}
    for report in updates:
        for human, subjects in report.perceived.items():
            perceived[human] = tuple(dict.fromkeys((*perceived.get(human, ()), *subjects)))
        for human, subjects in report.withdrawn.items():
            withdrawn[human] = tuple(dict.fromkeys((*withdrawn.get(human, ()), *subjects)))
    return ExecutionReport(triple, tuple(steps), tuple(updates), perceived, withdrawn)


def _release(situation: Any, obj: str, to: str, action: str, config: ExecutionConfig) -> None:
    reasoner = situation.reasoner
    if action == "bring" or to in situation.humans:
        ux, uy = _xy(situation, to)
        rx, ry = _xy(situation, situation.robot)
        dx, dy = rx - ux, ry - uy
        norm = math.hypot(dx, dy) or 1.0
        reach = config.handover_m
        reasoner.set_pose(obj, (ux + dx / norm * reach, uy + dy / norm * reach,
                                config.hand_height_m))
        return
    kinds = _kinds(situation, to)
    if Kind.SUPPORT in kinds:
        reasoner.place_on(obj, to, offset_xy=_free_offset(situation, obj, to))
    elif Kind.CONTAINER in kinds:
        reasoner.place_in(obj, to)
    else:
        reasoner.place_on(obj, to)


def _free_offset(situation: Any, obj: str, support: str) -> tuple[float, float]:
    """Where on a support's top to put an object: the candidate spot farthest from what is
    already there (in the support's frame; the support does not turn in these scenes)."""
    reasoner = situation.reasoner
    sx, sy = _xy(situation, support)
    try:
        thing = situation.scenario.thing(support)
        size = thing.shape.size if thing.shape.kind == "box" else None
    except (KeyError, AttributeError):
        size = None
    hx, hy = ((size[0], size[1]) if size else (0.4, 0.4))
    hx, hy = hx * 0.3, hy * 0.3
    occupied = []
    for other in (o.id for o in situation.scenario.objects):
        if other == obj:
            continue
        if any(landmark == support for _, landmark in reasoner.relations_of(other)):
            pose = reasoner.pose_of(other)
            occupied.append((pose.x - sx, pose.y - sy))
    candidates = [(0.0, 0.0), (hx, 0.0), (-hx, 0.0), (0.0, hy), (0.0, -hy),
                  (hx, hy), (-hx, hy), (hx, -hy), (-hx, -hy)]
    if not occupied:
        return candidates[0]

    def clearance(c: tuple[float, float]) -> float:
        return min(math.hypot(c[0] - ox, c[1] - oy) for ox, oy in occupied)

    return max(candidates, key=clearance)


__all__ = ["PRIMITIVES", "Action", "ExecutionConfig", "ExecutionError", "ExecutionReport",
           "execute", "plan"]
