"""`GeometricReasoner`: the true facts for the robot and perspective taking for every human.

The reasoner owns the true poses of every body and the believed poses of every human. After each
change of the world the caller runs `update`, which

1. recomputes the true isOn / isIn / isNextTo facts of the bodies that can have changed and
   writes the changed subjects to the robot's graph, together with what every agent sees and
   reaches (subject = the agent);
2. for every human: every object she sees or reaches now (or moved herself, or saw being put
   somewhere she can see) is perceived: her believed pose becomes the true one; every object she
   believes to be somewhere she can see now, but is not there, is withdrawn (a closed container
   hides its content, so believing the marble is in the closed box and looking at the box is no
   evidence against); her facts are recomputed from her believed poses with the same relation
   code as the robot's, and only the subjects whose facts changed are written to her graph.

All rays of an update (every viewer's targets and every checked believed place) go into one
first-hit query; the walls and furniture are built once; nothing is recomputed for agents and
bodies that did not move, and an update after which nothing changed returns at once.

`snapshot` / `restore` save and put back the whole mutable state, incremental caches included,
so that a restored reasoner replays exactly; reasoner/snapshot.py explains what is kept and why.
"""

from __future__ import annotations

import math
import threading
import time
import weakref
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import trimesh

from ontology.errors import UnknownNameError
from reasoner.agents import AgentState
from reasoner.config import GeometryConfig
from reasoner.errors import ReasonerError
from reasoner.facts import FactModel, RelationPair
from reasoner.geometry import box_centres
from reasoner.layout import Layout
from reasoner.perception import (
    BelievedPlaces,
    Sighting,
    TrueScene,
    believed_places_seen,
    facts_to_write,
    perceived_objects,
)
from reasoner.perspective import BelievedWorld, furniture_only
from reasoner.reach import ReachModel
from reasoner.restorable import restore_state, save_state
from reasoner.scene import SceneGeometry
from reasoner.sight import Sight
from reasoner.snapshot import ReasonerSnapshot, ReasonerState
from reasoner.spec import SceneSpec
from reasoner.state import AgentPose, Pose, UpdateReport
from reasoner.visibility import NO_BODY, Targets
from reasoner.walls import WallBox

if TYPE_CHECKING:  # the reasoner only calls the KB; it never needs its classes at run time
    from kb import KnowledgeBase

_CONTAINER_CLEARANCE_M = 0.005


@dataclass(frozen=True)
class _Moment:
    """One update as every human's perspective sees it: its provenance (step, cause), whether
    it is the first, and the true scene after it."""

    step: int
    cause: str
    first: bool
    scene: TrueScene


class GeometricReasoner:
    """Geometry of a place, perspective taking, and the facts written to the knowledge base.

    Args:
        kb: the knowledge base to write to (its individuals and agents must already be added);
            None computes geometry only (no writes), e.g. for rendering.
        scene: rooms, doors, bodies and agents.
        config: thresholds and the ray backend.

    Poses follow `Pose`: ``(x, y, z)`` is the footprint centre at the body's bottom, ``yaw_deg``
    0 along +x. Placements made before the first `update` are the initial state: nobody
    perceives them as events.
    """

    def __init__(self, kb: KnowledgeBase | None, scene: SceneSpec,
                 config: GeometryConfig | None = None) -> None:
        self.kb = kb
        self.config = config = config or GeometryConfig()
        self.spec = scene
        bodies = list(scene.bodies)
        self.layout = Layout.build(bodies, scene.rooms)
        self._index = {body.name: i for i, body in enumerate(bodies)}
        pose = np.array([[*body.position_xyz, math.radians(body.yaw_deg)] for body in bodies],
                        dtype=float).reshape(-1, 4)
        self._geometry = SceneGeometry(scene.rooms, scene.doors, bodies, config)
        self._reach = ReachModel(bodies, self.layout.half, config)
        for i in range(len(bodies)):
            self._reach.set_body_pose(i, pose[i])
        agents = {spec.name: AgentState.from_spec(spec, config) for spec in scene.agents}
        for agent in agents.values():
            self._reach.set_agent(agent.name, agent.xy, agent.head)
        self.humans: tuple[str, ...] = tuple(a.name for a in scene.agents if not a.is_robot)
        robots = [a.name for a in scene.agents if a.is_robot]
        self.robot: str | None = robots[0] if robots else None
        n = len(bodies)
        self._everything = np.ones(n, dtype=bool)
        self._objects = np.flatnonzero(self.layout.is_object)
        self._told_lock = threading.Lock()  # the KB may notify from another thread
        start = furniture_only(self.layout, pose, config)
        self._state = ReasonerState(
            pose=pose,
            open=np.array([bool(body.container_open) for body in bodies], dtype=bool),
            agents=agents,
            truth=FactModel(self.layout, config),
            truth_moved=None,
            sight=Sight(self._geometry, self._reach, self.layout, pose, config),
            worlds={h: BelievedWorld(h, self.layout, pose, config, start) for h in self.humans},
            first_update=True,
            direct_moves=set(),
            seen_at_update={},
            scene_changed=True,
            view_dirty=set(agents),
            belief_dirty=set(self.humans),
            robot_pending=set(range(n)),
            robot_written={},
            told=[],
            told_applied={},
        )
        if kb is not None:
            kb.on_belief_change(self._on_change)

    # ------------------------------------------------------------------ names
    def _body(self, name: str) -> int:
        try:
            return self._index[name]
        except KeyError:
            raise UnknownNameError("body", name, self._index) from None

    def _object(self, name: str, what: str = "object") -> int:
        i = self._body(name)
        if not self.layout.is_object[i]:
            raise ReasonerError(f"{what} {name!r} is furniture; furniture does not move")
        return i

    def _agent(self, name: str) -> AgentState:
        try:
            return self._state.agents[name]
        except KeyError:
            raise UnknownNameError("agent", name, self._state.agents) from None

    # ------------------------------------------------------------------ properties
    @property
    def ray_backend(self) -> str:
        """The ray backend in use: "embree" or "python"."""
        return self._state.sight.backend

    @property
    def last_rays(self) -> int:
        """Rays cast by the last visibility refresh."""
        return self._state.sight.last_rays

    def set_ray_backend(self, backend: str) -> str:
        """Switch the ray backend ("embree", "python" or "auto"); the ray scene is rebuilt at the
        next query. Results do not depend on the backend, only the speed does (the benchmark
        builds a large state with embree, then times the pure-Python one). Returns the backend
        now in use."""
        return self._state.sight.set_backend(backend)

    @property
    def bodies(self) -> tuple[str, ...]:
        """Every body's name (furniture and objects), in scene order."""
        return self.layout.names

    @property
    def walls(self) -> list[WallBox]:
        """The generated wall boxes (for rendering)."""
        return list(self._geometry.walls)

    def trimesh_scene(self) -> trimesh.Scene:
        """The whole scene as a trimesh Scene (walls and floors, then one node per body)."""
        return self._geometry.whole(self._state.pose, self._state.open)

    def pose_of(self, name: str) -> Pose:
        """A body's true pose."""
        return Pose.from_array(self._state.pose[self._body(name)])

    def size_of(self, name: str) -> tuple[float, float, float]:
        """A body's bounding-box sides (sx, sy, sz) in its own frame."""
        half = self.layout.half[self._body(name)]
        return (2 * float(half[0]), 2 * float(half[1]), 2 * float(half[2]))

    def footprint(self, name: str, human: str | None = None) -> list[tuple[float, float]] | None:
        """The four floor-plan corners of a body at its true pose, or where ``human`` believes
        it is (None when she holds no belief): what a floor-plan renderer draws."""
        i = self._body(name)
        if human is None or not self.layout.is_object[i]:
            pose = self._state.pose[i]
        else:
            world = self._world(human)
            self._apply_told()
            if not world.present[i]:
                return None
            pose = world.pose[i]
        hx, hy = self.layout.half[i, :2]
        corners = [(hx, hy), (-hx, hy), (-hx, -hy), (hx, -hy)]
        return [(float(pose[0] + dx), float(pose[1] + dy))
                for dx, dy in (_rotate(c, pose[3]) for c in corners)]

    def is_open(self, container: str) -> bool | None:
        """Whether a container is open (None for a body that is no container)."""
        i = self._body(container)
        return bool(self._state.open[i]) if self.layout.container[i] else None

    def agent_pose(self, name: str) -> AgentPose:
        """An agent's position, heading and perception parameters."""
        a = self._agent(name)
        return AgentPose(a.name, a.is_robot, float(a.xy[0]), float(a.xy[1]),
                         math.degrees(a.yaw), math.degrees(a.pitch), a.head, a.fov_deg,
                         a.view_range, a.reach, self._room_at(a.xy))

    def room_centre(self, room: str) -> tuple[float, float]:
        """The centre of a room's floor (where ``move: ALICE, to: ROOM`` goes)."""
        for spec in self.spec.rooms:
            if spec.name == room:
                return spec.centre
        raise UnknownNameError("room", room, [r.name for r in self.spec.rooms])

    def _room_at(self, xy: np.ndarray) -> str | None:
        inside = ((xy >= self.layout.room_min - 1e-9) & (xy <= self.layout.room_max + 1e-9)).all(1)
        hits = np.flatnonzero(inside)
        return self.layout.room_names[hits[0]] if len(hits) else None

    # ------------------------------------------------------------------ poses
    def pose_on(self, obj: str, support: str, offset_xy: Sequence[float] = (0.0, 0.0),
                yaw_deg: float | None = None) -> Pose:
        """The pose that puts ``obj`` on the top of ``support`` (furniture or an object),
        ``offset_xy`` metres from the top's centre in the support's own frame. Moves nothing."""
        i, s = self._body(obj), self._body(support)
        if i == s:
            raise ReasonerError(f"place_on: {obj!r} cannot be on itself")
        sp = self._state.pose[s]
        dx, dy = _rotate(offset_xy, sp[3])
        z = sp[2] + 2 * self.layout.half[s, 2]
        yaw = math.degrees(self._state.pose[i, 3]) if yaw_deg is None else yaw_deg
        return Pose(float(sp[0] + dx), float(sp[1] + dy), float(z), float(yaw))

    def pose_in(self, obj: str, container: str, offset_xy: Sequence[float] = (0.0, 0.0),
                yaw_deg: float | None = None) -> Pose:
        """The pose that puts ``obj`` on the inner bottom of ``container``. Moves nothing."""
        i, c = self._body(obj), self._body(container)
        if not self.layout.container[c]:
            raise ReasonerError(f"place_in: {container!r} is not a container")
        if i == c:
            raise ReasonerError(f"place_in: {obj!r} cannot be in itself")
        cp = self._state.pose[c]
        dx, dy = _rotate(offset_xy, cp[3])
        yaw = math.degrees(self._state.pose[i, 3]) if yaw_deg is None else yaw_deg
        return Pose(float(cp[0] + dx), float(cp[1] + dy), float(cp[2] + _CONTAINER_CLEARANCE_M),
                    float(yaw))

    def place_on(self, obj: str, support: str, offset_xy: Sequence[float] = (0.0, 0.0),
                 yaw_deg: float | None = None) -> Pose:
        """Put ``obj`` on ``support`` (see `pose_on`); returns the new pose."""
        pose = self.pose_on(obj, support, offset_xy, yaw_deg)
        self._check_not_carried(obj, support)
        return self.set_pose(obj, pose.xyz, pose.yaw_deg)

    def place_in(self, obj: str, container: str, offset_xy: Sequence[float] = (0.0, 0.0),
                 yaw_deg: float | None = None) -> Pose:
        """Put ``obj`` in ``container`` (see `pose_in`); returns the new pose."""
        pose = self.pose_in(obj, container, offset_xy, yaw_deg)
        self._check_not_carried(obj, container)
        return self.set_pose(obj, pose.xyz, pose.yaw_deg)

    def _check_not_carried(self, obj: str, place: str) -> None:
        if self.layout.is_object[self._body(obj)] and self._body(place) in self._carried(
                self._body(obj)):
            raise ReasonerError(f"cannot put {obj} on/in {place}: {place} rests on or in {obj}")

    def set_pose(self, obj: str, xyz: Sequence[float], yaw_deg: float | None = None) -> Pose:
        """Move an object; what rests on or in it moves along (``carry_contents``), except
        before the first `update` (initial placement, when unplaced objects may overlap)."""
        i = self._object(obj)
        if len(xyz) != 3 or not all(math.isfinite(float(v)) for v in xyz):
            raise ReasonerError(f"set_pose {obj}: expected a finite [x, y, z], got {list(xyz)}")
        new = np.array([*map(float, xyz), self._state.pose[i, 3] if yaw_deg is None
                        else math.radians(yaw_deg)])
        return self._move(i, new, self._carried(i))

    def _carried(self, i: int) -> list[int]:
        if not self.config.carry_contents or self._state.first_update:
            return []
        self._refresh_truth()
        return self._state.truth.dependents(i)

    def _move(self, i: int, new: np.ndarray, carried: Sequence[int]) -> Pose:
        pose = self._state.pose
        old = pose[i].copy()
        for j in carried:
            turn = new[3] - old[3]
            dx, dy = _rotate(pose[j, :2] - old[:2], turn)
            pose[j, :3] = [new[0] + dx, new[1] + dy, pose[j, 2] + new[2] - old[2]]
            pose[j, 3] += turn
        pose[i] = new
        for j in (i, *carried):
            self._moved(j)
        self._state.direct_moves.add(i)
        return Pose.from_array(new)

    def swap(self, first: str, second: str) -> tuple[Pose, Pose]:
        """Exchange two objects' poses (each takes the other's footprint centre and yaw, so a
        book swapped with a mug lands on the mug's table); returns their new poses."""
        i, j = self._object(first), self._object(second)
        carried_i = [k for k in self._carried(i) if k != j]
        carried_j = [k for k in self._carried(j) if k != i]
        pose_i, pose_j = self._state.pose[i].copy(), self._state.pose[j].copy()
        return self._move(i, pose_j, carried_i), self._move(j, pose_i, carried_j)

    def _moved(self, i: int) -> None:
        self._reach.set_body_pose(i, self._state.pose[i])
        if self._state.truth_moved is not None:
            self._state.truth_moved.add(i)
        self._state.sight.body_changed(i)
        self._state.scene_changed = True

    def set_open(self, container: str, open_: bool) -> None:
        """Open or close a container (a closed one hides its content)."""
        i = self._body(container)
        if not self.layout.container[i]:
            raise ReasonerError(f"set_open: {container!r} is not a container")
        if bool(self._state.open[i]) == bool(open_):
            return
        self._state.open[i] = bool(open_)
        self._state.sight.body_changed(i)
        self._state.scene_changed = True

    # ------------------------------------------------------------------ agents
    def move_agent(self, name: str, xy: Sequence[float], yaw_deg: float | None = None) -> None:
        """Move an agent to ``xy`` (metres); ``yaw_deg`` None keeps the heading."""
        agent = self._agent(name)
        if len(xy) != 2:
            raise ReasonerError(f"move_agent {name}: expected [x, y], got {list(xy)}")
        agent.xy = np.array(xy, dtype=float)
        if yaw_deg is not None:
            agent.yaw = math.radians(yaw_deg)
        self._reach.set_agent(name, agent.xy, agent.head)
        self._state.sight.viewer_changed(name)
        self._state.view_dirty.add(name)

    def set_head_height(self, name: str, height: float) -> None:
        """Set the height of an agent's eyes (metres above the floor), e.g. from perception."""
        agent = self._agent(name)
        if not (math.isfinite(height) and height > 0):
            raise ReasonerError(f"set_head_height {name}: expected a positive height, got "
                                f"{height}")
        agent.head = float(height)
        self._reach.set_agent(name, agent.xy, agent.head)
        self._state.sight.viewer_changed(name)
        self._state.view_dirty.add(name)

    def look_at(self, name: str, target: str | Sequence[float]) -> None:
        """Turn an agent's head towards a body, another agent's head, or a point ``[x, y(, z)]``."""
        agent = self._agent(name)
        if isinstance(target, str):
            if target in self._state.agents:
                point = self._state.agents[target].eye
            else:
                i = self._body(target)
                point = box_centres(self._state.pose[i:i + 1], self.layout.half[i:i + 1])[0]
        else:
            values = [float(v) for v in target]
            if len(values) not in (2, 3):
                raise ReasonerError(f"look_at {name}: expected [x, y] or [x, y, z], got {values}")
            point = np.array(values + ([agent.head] if len(values) == 2 else []))
        offset = point - agent.eye
        horizontal = math.hypot(offset[0], offset[1])
        if horizontal < 1e-9 and abs(offset[2]) < 1e-9:
            return
        if horizontal > 1e-9:
            agent.yaw = math.atan2(offset[1], offset[0])
        agent.pitch = math.atan2(offset[2], horizontal)
        self._state.sight.viewer_changed(name)
        self._state.view_dirty.add(name)

    # ------------------------------------------------------------------ queries
    def relations_of(self, name: str) -> list[RelationPair]:
        """The true facts about a body (isOn / isIn / isNextTo), or an agent's isIn / sees /
        reaches facts, as (relation, object) pairs."""
        if name in self._state.agents:
            self._refresh_geometry()
            return list(self._agent_facts(name))
        i = self._body(name)
        self._refresh_truth()
        return list(self._state.truth.facts[i])

    def believed_relations(self, human: str, obj: str) -> list[RelationPair]:
        """A human's facts about a body, computed from her believed poses (empty: no belief)."""
        world = self._world(human)
        self._apply_told()
        world.refresh()
        return list(world.facts(self._body(obj)))

    def believed_pose(self, human: str, obj: str) -> Pose | None:
        """Where a human believes an object is (None: no belief, or withdrawn)."""
        world = self._world(human)
        i = self._body(obj)
        self._apply_told()
        return Pose.from_array(world.pose[i]) if world.present[i] else None

    def can_see(self, agent: str, thing: str) -> bool:
        """Whether ``agent`` sees body ``thing`` now (view cone, range, line of sight)."""
        self._agent(agent)
        i = self._body(thing)
        self._refresh_geometry()
        return bool(self._state.sight.visible[agent][i])

    def can_reach(self, agent: str, thing: str) -> bool:
        """Whether ``thing`` is within the agent's reach (FCL distance from the body axis)."""
        self._agent(agent)
        i = self._body(thing)
        self._refresh_geometry()
        return bool(self._state.sight.reachable[agent][i])

    def visible_to(self, agent: str) -> list[str]:
        """Every body the agent sees now, in scene order."""
        self._agent(agent)
        self._refresh_geometry()
        return [self.layout.names[i] for i in np.flatnonzero(self._state.sight.visible[agent])]

    def _world(self, human: str) -> BelievedWorld:
        try:
            return self._state.worlds[human]
        except KeyError:
            raise UnknownNameError("human", human, self._state.worlds) from None

    # ------------------------------------------------------------------ beliefs
    def believe_pose(self, human: str, obj: str, xyz: Sequence[float], yaw_deg: float = 0.0,
                     step: int = 0, cause: str = "injected belief") -> list[RelationPair]:
        """Inject a belief: ``human`` believes ``obj`` is at this pose, whatever the geometry
        (a scenario's ``beliefs:``). Her facts follow from the pose and go to the knowledge base
        through ``kb.inject``; returns her facts about ``obj``. Use `pose_on` / `pose_in` to
        turn ``{isOn: BEDSIDE_TABLE}`` into a pose."""
        world = self._world(human)
        i = self._object(obj, "believe_pose:")
        world.set_pose(i, np.array([*map(float, xyz), math.radians(yaw_deg)]), carry=False)
        changed = world.take_unwritten()
        writes = facts_to_write(world, self.layout, changed | {i}, told=set(), withdrawn=set())
        if writes and self.kb is not None:
            self.kb.inject(human, writes, step=step, cause=cause)
        self._state.belief_dirty.add(human)
        return list(world.facts(i))

    def _on_change(self, change: object) -> None:
        """KB subscription: a human told where something is now believes its true pose."""
        if getattr(change, "how", None) != "told":
            return
        agent, subject = getattr(change, "agent", None), getattr(change, "subject", None)
        if agent in self._state.worlds and subject in self._index:
            # where it is *now*: what she was told, even if it moves before the next update
            pose = self._state.pose[self._index[subject]].copy()
            pose.flags.writeable = False
            with self._told_lock:
                self._state.told.append((agent, subject, pose))

    def _apply_told(self) -> dict[str, set[int]]:
        """Move the believed poses of what humans were told (queued by `_on_change`); returns
        everything applied since the last update (those subjects are not rewritten)."""
        with self._told_lock:
            told, self._state.told = self._state.told, []
        applied = self._state.told_applied
        for human, subject, pose in told:
            world, i = self._state.worlds[human], self._index[subject]
            if self.layout.is_object[i]:
                world.set_pose(i, pose.copy(), carry=False)
            else:
                world.known_furniture[i] = True
            applied.setdefault(human, set()).add(i)
            self._state.belief_dirty.add(human)
        return applied

    # ------------------------------------------------------------------ snapshot
    def snapshot(self) -> ReasonerSnapshot:
        """The reasoner's whole mutable state now, to come back to with `restore`.

        Everything its future behaviour depends on is in it, because it is `ReasonerState`
        saved field by field (reasoner/snapshot.py says why each part is needed): true poses,
        open/closed, every agent's position and gaze, every human's believed world (poses,
        withdrawn objects, known furniture, facts, what was last written to her graph), the
        true facts, the written-facts cache of the robot's graph, every dirty flag and pending
        change, the "told" queue, and the sight's incremental state with the ray soups in use
        (shared, not copied). Costs a few array copies; builds nothing.

        The knowledge base is not in it: restore it separately to the same moment.

        Example:
            >>> from reasoner import BodySpec, RoomSpec, SceneSpec, Shape
            >>> r = GeometricReasoner(None, SceneSpec(
            ...     [RoomSpec("ROOM", (0, 0), (4, 4))],
            ...     bodies=[BodySpec("TABLE", "furniture", Shape.box((1, 1, 0.7)), (1, 1, 0),
            ...                      room="ROOM"),
            ...             BodySpec("SHELF", "furniture", Shape.box((1, 0.4, 1.5)), (3, 3, 0),
            ...                      room="ROOM"),
            ...             BodySpec("MUG", "object", Shape.cylinder(0.04, 0.1))]))
            >>> _ = r.place_on("MUG", "TABLE"); _ = r.update(0, "start")
            >>> snap = r.snapshot()
            >>> _ = r.place_on("MUG", "SHELF"); _ = r.update(5, "moved")
            >>> r.restore(snap)  # as if the move had never happened
            >>> r.relations_of("MUG")
            [('isIn', 'ROOM'), ('isOn', 'TABLE')]
        """
        with self._told_lock:
            saved = save_state(self._state)
        description = (f"{len(self.layout)} bodies, {len(self._state.agents)} agents, "
                       f"{len(self._state.worlds)} believed worlds")
        return ReasonerSnapshot(weakref.ref(self), saved, description)

    def restore(self, snapshot: ReasonerSnapshot) -> None:
        """Put the reasoner back exactly as it was when ``snapshot`` was taken.

        The same calls after a restore give the same update reports (``elapsed_s`` aside: it is
        wall time) and the same knowledge-base writes as after the snapshot the first time,
        provided the knowledge base is restored to that moment too (the reasoner writes only what
        differs from what it last wrote). Restoring twice is the same as once, and a snapshot
        can be restored any number of times (it is never changed).

        Cheap, since a simulation resets the world before each dialogue (a fraction of a
        dialogue turn on the flat, docs/performance.md): every field is copied back by
        its rule, the ray soups of the snapshot are used again as they are (no embree scene is
        built), and the FCL reach model, which wraps external objects, is told only the bodies
        and agents whose pose differs from the snapshot's.

        Raises:
            ReasonerError: ``snapshot`` is not a `ReasonerSnapshot` of this reasoner.
        """
        if not isinstance(snapshot, ReasonerSnapshot):
            raise ReasonerError(f"restore: expected a ReasonerSnapshot from snapshot(), got "
                                f"{type(snapshot).__name__}")
        if snapshot.owner() is not self:
            raise ReasonerError("restore: the snapshot was taken of another GeometricReasoner; "
                                "a snapshot only restores the reasoner it was taken of")
        state = self._state
        pose, stands = state.pose, {name: a.xy for name, a in state.agents.items()}
        with self._told_lock:
            restore_state(state, snapshot.state)
        # a restore gives every array a fresh copy, so the old ones still say where things were
        for i in np.flatnonzero(~_same_bits(pose, state.pose)).tolist():
            self._reach.set_body_pose(i, state.pose[i])
        for name, agent in state.agents.items():
            if agent.xy.tobytes() != stands[name].tobytes():
                self._reach.set_agent(name, agent.xy, agent.head)

    # ------------------------------------------------------------------ geometry refresh
    def _refresh_truth(self) -> None:
        state = self._state
        if state.truth_moved is None:
            state.robot_pending |= state.truth.refresh(state.pose, self._everything, None)
            state.truth_moved = set()
        elif state.truth_moved:
            moved, state.truth_moved = state.truth_moved, set()
            state.robot_pending |= state.truth.refresh(state.pose, self._everything, moved)

    def _refresh_geometry(self, extra: Sequence[tuple[str, Targets]] = ()) -> list[np.ndarray]:
        self._refresh_truth()
        state = self._state
        return state.sight.refresh(state.pose, state.open, state.truth, state.agents, extra)

    def _agent_facts(self, name: str) -> tuple[RelationPair, ...]:
        names = self.layout.names
        facts: list[RelationPair] = []
        if self.config.agent_room_facts:
            room = self._room_at(self._state.agents[name].xy)
            if room is not None:
                facts.append(("isIn", room))
        sight = self._state.sight
        facts += [("sees", names[i]) for i in np.flatnonzero(sight.visible[name])]
        facts += [("reaches", names[i]) for i in np.flatnonzero(sight.reachable[name])]
        return tuple(sorted(facts))

    # ------------------------------------------------------------------ the update
    def update(self, step: int, cause: str,
               performers: Mapping[str, set[str] | Sequence[str]] | None = None) -> UpdateReport:
        """Recompute the facts and every human's perception after the world changed.

        Args:
            step: the step number recorded as provenance.
            cause: why (recorded as provenance, e.g. "event 3: swap").
            performers: per agent, the objects she moved herself (she knows where she put them,
                seen or not). Entries for the robot are accepted and ignored.

        Returns:
            What changed, per graph.
        """
        start = time.perf_counter()
        state = self._state
        moved_by = self._check_performers(performers or {})
        told = self._apply_told()
        state.told_applied = {}
        first = state.first_update
        if first:
            state.direct_moves.clear()  # placements before the first update are the start state
        rays_before = state.sight.caster.rays_cast
        quiet = not (first or state.scene_changed or state.view_dirty or state.belief_dirty
                     or moved_by or told or state.robot_pending or state.truth_moved)
        if quiet:
            return UpdateReport(step, cause, backend=self.ray_backend,
                                elapsed_s=time.perf_counter() - start)
        check = [h for h in self.humans
                 if first or state.scene_changed or h in state.view_dirty
                 or h in state.belief_dirty]
        candidates: dict[str, np.ndarray] = {}
        extra: list[tuple[str, Targets]] = []
        elsewhere: dict[str, np.ndarray] = {}
        for human in check:
            world = state.worlds[human]
            elsewhere[human] = self._elsewhere(world)
            believed = world.believes()
            cand = believed[elsewhere[human][believed]]
            if len(cand):
                candidates[human] = cand
                extra.append((human, Targets(world.pose[cand], self.layout.half[cand],
                                             np.full(len(cand), NO_BODY))))
        seen = dict(zip([h for h, _ in extra], self._refresh_geometry(extra), strict=True))
        places = {h: BelievedPlaces(cand, state.worlds[h].pose[cand], seen[h])
                  for h, cand in candidates.items()}
        robot_changed = self._write_robot(step, cause)
        moment = _Moment(step, cause, first, TrueScene(self.layout, state.pose, state.open,
                                                      state.sight.hidden, state.truth.placement))
        perceived: dict[str, tuple[str, ...]] = {}
        withdrawn: dict[str, tuple[str, ...]] = {}
        for human in self.humans:
            perceived[human], withdrawn[human] = self._perspective(
                human, moment, moved_by.get(human, set()), told.get(human, set()),
                places.get(human), elsewhere.get(human))
        state.first_update = False
        for human in self.humans:  # "at that moment" for the next event's watchers
            state.seen_at_update[human] = state.sight.visible[human].copy()
        state.direct_moves.clear()
        state.scene_changed = False
        state.view_dirty.clear()
        state.belief_dirty.clear()
        return UpdateReport(step, cause, robot_changed, perceived, withdrawn,
                            rays=state.sight.caster.rays_cast - rays_before,
                            backend=self.ray_backend,
                            elapsed_s=time.perf_counter() - start)

    def _check_performers(self, performers: Mapping[str, set[str] | Sequence[str]]
                          ) -> dict[str, set[int]]:
        moved_by: dict[str, set[int]] = {}
        for agent, objects in performers.items():
            self._agent(agent)
            indices = {self._body(obj) for obj in objects}
            if agent in self._state.worlds:
                moved_by[agent] = indices
        return moved_by

    def _write_robot(self, step: int, cause: str) -> tuple[str, ...]:
        state = self._state
        writes: dict[str, list[RelationPair]] = {}
        for i in sorted(state.robot_pending):
            name, facts = self.layout.names[i], state.truth.facts[i]
            if state.robot_written.get(name) != facts:
                writes[name] = list(facts)
                state.robot_written[name] = facts
        state.robot_pending.clear()
        for name in state.agents:
            facts = self._agent_facts(name)
            if state.robot_written.get(name) != facts:
                writes[name] = list(facts)
                state.robot_written[name] = facts
        if writes and self.kb is not None:
            self.kb.update_robot(writes, step=step, cause=cause)
        return tuple(writes)

    def _elsewhere(self, world: BelievedWorld) -> np.ndarray:
        """``(N,)`` the objects whose believed pose in ``world`` is not the true one (one test
        of every object, read by the believed places and by the perception that follows)."""
        objects = self._objects
        differs = np.zeros(len(self.layout), dtype=bool)
        differs[objects] = world.differs(self._state.pose, objects)
        return differs

    def _perspective(self, human: str, moment: _Moment, moved_by: set[int], told: set[int],
                     places: BelievedPlaces | None, elsewhere: np.ndarray | None
                     ) -> tuple[tuple[str, ...], tuple[str, ...]]:
        state, layout = self._state, self.layout
        world, sight = state.worlds[human], state.sight
        if elsewhere is None:  # her world and the true poses are as they were in `update`
            elsewhere = self._elsewhere(world)
        her = Sighting(sight.visible[human], sight.reachable[human],
                       state.seen_at_update.get(human))
        perceive = perceived_objects(moment.scene, her, moved_by, state.direct_moves)
        ordered = np.array(sorted(perceive), dtype=int)
        update = ordered[~world.present[ordered] | elsewhere[ordered]]
        for i in update.tolist():
            world.set_pose(i, state.pose[i].copy(), carry=True, keep=perceive)
        gone: list[int] = []
        if places is not None:
            seen = believed_places_seen(moment.scene, her, places,
                                        self.config.open_container_reveals)
            for i, seen_place in zip(places.index.tolist(), seen.tolist(), strict=True):
                if seen_place and i not in perceive and world.present[i]:
                    world.withdraw(i)
                    gone.append(i)
        # told about and then perceived elsewhere in the same update (the robot handed her what
        # it had just told her about): her graph holds the told facts, so what she perceived is
        # written, not taken for already written
        perceived_after_telling = told & set(update.tolist())
        for i in perceived_after_telling:
            world.written.pop(i, None)
        told = told - perceived_after_telling
        changed = world.take_unwritten()
        furniture = ~layout.is_object & ~world.known_furniture
        furniture &= her.visible | (self.config.humans_know_furniture and moment.first)
        new_furniture = set(np.flatnonzero(furniture).tolist())
        world.known_furniture[list(new_furniture)] = True
        writes = facts_to_write(world, layout, changed | new_furniture, told, set(gone))
        if writes and self.kb is not None:
            self.kb.perceive(human, writes, step=moment.step, cause=moment.cause)
        for i in gone:
            world.written.pop(i, None)
            if self.kb is not None:
                self.kb.withdraw(human, layout.names[i], step=moment.step, cause=moment.cause)
        return tuple(writes), tuple(layout.names[i] for i in gone)


def _same_bits(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``(N,)`` whether rows of two ``(N, K)`` float arrays are bitwise equal (``-0.0`` and
    ``0.0`` differ, as they may in what follows from them: telling the FCL model about a body
    whose pose merely compares equal would not be exact)."""
    return (a.view(np.uint64) == b.view(np.uint64)).all(axis=1)


def _rotate(xy: Sequence[float] | np.ndarray, angle: float) -> tuple[float, float]:
    cos, sin = math.cos(angle), math.sin(angle)
    return (cos * float(xy[0]) - sin * float(xy[1]), sin * float(xy[0]) + cos * float(xy[1]))
