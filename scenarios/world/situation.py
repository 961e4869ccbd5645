"""A scenario brought to life: the knowledge base, the geometric reasoner and the event clock.

`Situation` is the one place where the layers meet: it fills the static graph from the scenario's
individuals, builds the reasoner's scene from the scenario's geometry, and plays events, after
each of which the reasoner recomputes the robot's facts and what every human perceives. The
dialogue manager and the simulated users only ever see the result through the KB.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from functools import singledispatchmethod

from kb import Declaration, KBConfig, KnowledgeBase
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
from scenarios.errors import ScenarioError
from scenarios.format.loader import load_scenario
from scenarios.format.model import (
    AgentDef,
    Event,
    LookEvent,
    MoveEvent,
    OpenEvent,
    PlaceEvent,
    Scenario,
    ShapeDef,
    SwapEvent,
    TellEvent,
)
from scenarios.heap import bulk_build

__all__ = ["Situation", "SituationConfig", "load_scenario"]


@dataclass(frozen=True)
class SituationConfig:
    """How a scenario is brought to life: the store of the KB and the geometry's thresholds."""

    kb: KBConfig = field(default_factory=KBConfig)
    geometry: GeometryConfig = field(default_factory=GeometryConfig)


def _shape(shape: ShapeDef) -> Shape:
    if shape.kind == "box":
        return Shape.box(shape.size)
    if shape.kind == "cylinder":
        return Shape.cylinder(shape.radius, shape.height)
    return Shape.mesh(shape.path)


def _agent(agent: AgentDef) -> AgentSpec:
    return AgentSpec(name=agent.id, is_robot=agent.is_robot, position_xy=agent.position_xy,
                     yaw_deg=agent.yaw_deg, head_height=agent.head_height, fov_deg=agent.fov_deg,
                     view_range_m=agent.view_range_m, reach_m=agent.reach_m)


def scene_spec(scenario: Scenario) -> SceneSpec:
    """The reasoner's geometric input for a scenario (objects start at the origin: they are
    put in place by `Situation` with the reasoner's own placement rules)."""
    rooms = [RoomSpec(r.id, r.min_xy, r.max_xy, r.height) for r in scenario.rooms]
    doors = [DoorSpec(d.between, d.at_xy, d.width, d.height) for d in scenario.doors]
    bodies = [BodySpec(f.id, "furniture", _shape(f.shape), (*f.position_xy, 0.0), f.yaw_deg,
                       room=f.room, container_open=f.container_open) for f in scenario.furniture]
    bodies += [BodySpec(o.id, "object", _shape(o.shape), o.position_xyz or (0.0, 0.0, 0.0),
                        o.yaw_deg, container_open=o.container_open) for o in scenario.objects]
    agents = [_agent(scenario.robot), *(_agent(h) for h in scenario.humans)]
    return SceneSpec(rooms=rooms, doors=doors, bodies=bodies, agents=agents)


class Situation:
    """The KB and the reasoner of one scenario, before, during and after its event script.

    Args:
        scenario: a loaded scenario (`load_scenario`).
        config: store and geometry settings.

    Example:
        >>> situation = Situation(load_scenario("flat"))
        >>> situation.play()  # doctest: +ELLIPSIS
        [...]
        >>> sorted({d.subject for d in situation.kb.divergences("ALICE")})
        ['BROWN_BOOK']
    """

    def __init__(self, scenario: Scenario, config: SituationConfig | None = None) -> None:
        self.scenario = scenario
        self.config = config or SituationConfig()
        with bulk_build():  # what is built here lives as long as the situation
            self.kb = KnowledgeBase(scenario.domain, self.config.kb, rules=scenario.rules)
            self._add_individuals()
            self.reasoner = GeometricReasoner(self.kb, scene_spec(scenario),
                                              self.config.geometry)
            for obj in scenario.objects:
                if obj.on:
                    self.reasoner.place_on(obj.id, obj.on,
                                           offset_xy=obj.offset_xy or (0.0, 0.0))
                elif obj.in_:
                    self.reasoner.place_in(obj.id, obj.in_)
            self.step = 0
            self.reasoner.update(step=0, cause=f"{scenario.path.name}: initial state")
            self._inject_beliefs()
        self._next_event = 0

    @property
    def humans(self) -> tuple[str, ...]:
        """The humans' ids, in the scenario's order."""
        return tuple(h.id for h in self.scenario.humans)

    @property
    def robot(self) -> str:
        """The robot's id."""
        return self.scenario.robot.id

    def _add_individuals(self) -> None:
        kb, scenario = self.kb, self.scenario
        kb.add_individuals([
            *(Declaration(room.id, room.type, labels=room.labels) for room in scenario.rooms),
            *(Declaration(item.id, item.type, item.attributes, item.labels)
              for item in (*scenario.furniture, *scenario.objects)),
        ])
        kb.add_robot(scenario.robot.id)
        for human in scenario.humans:
            kb.add_human(human.id)

    def _inject_beliefs(self) -> None:
        """Scenario ``beliefs:`` become believed poses, so her facts follow from the same geometry.

        ``isOn`` a support or ``isIn`` a container gives a pose; a belief that only names a room
        or a neighbour has no pose of its own and is written as facts.
        """
        rooms = {room.id for room in self.scenario.rooms}
        for agent, beliefs in self.scenario.beliefs.items():
            for obj, relations in beliefs.items():
                cause = self.scenario.belief_cause(agent, obj)
                pose = None
                for relation, landmark in relations:
                    if relation == "isOn":
                        pose = self.reasoner.pose_on(obj, landmark)
                    elif relation == "isIn" and landmark not in rooms and pose is None:
                        pose = self.reasoner.pose_in(obj, landmark)
                if pose is not None:
                    self.reasoner.believe_pose(agent, obj, pose.xyz, pose.yaw_deg,
                                               step=self.step, cause=cause)
                else:
                    self.kb.inject(agent, {obj: list(relations)}, step=self.step, cause=cause)

    def play(self, events: Iterable[Event] | None = None) -> list:
        """Play the rest of the event script (or the given events); returns the update reports."""
        if events is None:
            events = self.scenario.events[self._next_event:]
            self._next_event = len(self.scenario.events)
        return [self.apply(event) for event in events]

    def apply(self, event: Event):
        """Apply one event to the world, then let the reasoner recompute facts and perception."""
        self.step += 1
        performers = self._do(event)
        return self.reasoner.update(step=self.step, cause=event.describe(),
                                    performers=performers or {})

    def _performed(self, by: str | None, *objects: str) -> dict[str, set[str]]:
        return {by: set(objects)} if by and by in self.humans else {}

    @singledispatchmethod
    def _do(self, event: Event) -> dict[str, set[str]]:
        raise ScenarioError(f"{event.describe()}: this kind of event cannot be played")

    @_do.register
    def _(self, event: MoveEvent) -> dict[str, set[str]]:
        if event.to_room:
            xy = next(r.centre for r in self.scenario.rooms if r.id == event.to_room)
        else:
            xy = event.to_xy
        self.reasoner.move_agent(event.agent, xy, yaw_deg=event.yaw_deg)
        return {}

    @_do.register
    def _(self, event: LookEvent) -> dict[str, set[str]]:
        self.reasoner.look_at(event.agent, event.at_id or event.at_xyz)
        return {}

    @_do.register
    def _(self, event: PlaceEvent) -> dict[str, set[str]]:
        if event.on:
            self.reasoner.place_on(event.object, event.on, offset_xy=event.offset_xy or (0.0, 0.0))
        elif event.in_:
            self.reasoner.place_in(event.object, event.in_)
        else:
            self.reasoner.set_pose(event.object, event.at_xyz, event.yaw_deg)
        return self._performed(event.by, event.object)

    @_do.register
    def _(self, event: SwapEvent) -> dict[str, set[str]]:
        self.reasoner.swap(event.a, event.b)
        return self._performed(event.by, event.a, event.b)

    @_do.register
    def _(self, event: OpenEvent) -> dict[str, set[str]]:
        self.reasoner.set_open(event.container, event.open)
        return self._performed(event.by, event.container)

    @_do.register
    def _(self, event: TellEvent) -> dict[str, set[str]]:
        self.kb.inform(event.agent, event.about, step=self.step, cause=event.describe())
        return {}
