"""`GeometricReasoner.snapshot` / `restore`: exact (a restored reasoner replays byte for byte),
complete (every piece of its state comes back), cheap (no ray scene is built), and refusing
snapshots of another reasoner."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import replace
from types import SimpleNamespace

import fcl
import numpy as np
import pytest
from reasoner_world import MARBLE, build, furniture, human, make_kb, robot, scene, thing

from reasoner import GeometricReasoner, GeometryConfig, ReasonerError, ReasonerSnapshot
from reasoner.restorable import CONSTANT, copy_rule

CLASSES = {
    "BEDSIDE_TABLE": "BedsideTable", "KITCHEN_TABLE": "Table", "TOY_BOX": "Box",
    "BLUE_BALL": "Ball", "BROWN_BOOK": "Book", "RED_BOOK": "Book",
}
WRITES = ("update_robot", "perceive", "tell", "inject", "withdraw")
CONFIGS = {
    "rebuilds": GeometryConfig(),  # this small scene's cold soup is rebuilt at most updates
    "hot-soup": GeometryConfig(cold_rebuild_fraction=1e9),  # moved bodies stay in the hot one
}


def spec():
    """Two rooms, a closed toy box with a marble, two books, the robot and two humans."""
    bodies = [
        furniture("BEDSIDE_TABLE", (0.5, 0.4, 0.5), (1.0, 1.0), "BEDROOM"),
        furniture("TOY_BOX", (0.4, 0.4, 0.3), (2.5, 1.0), "BEDROOM", container=False),
        furniture("KITCHEN_TABLE", (1.2, 0.8, 0.75), (6.0, 2.0), "KITCHEN"),
        thing("BROWN_BOOK"), thing("RED_BOOK"), thing("BLUE_BALL", MARBLE),
    ]
    agents = [robot((6.0, 0.5), 90.0), human("ALICE", (2.0, 3.0), -90.0),
              human("BOB", (6.0, 3.5), -90.0)]
    return scene(bodies, agents)


class RecordingKB:
    """What the reasoner writes, in order (the reasoner never reads the KB back); ``tell``
    notifies the subscribers like the real one, so told beliefs take the reasoner's path."""

    def __init__(self) -> None:
        self.writes: list[str] = []
        self._callbacks: list[Callable[[object], None]] = []

    def on_belief_change(self, callback: Callable[[object], None]) -> Callable[[], None]:
        self._callbacks.append(callback)
        return lambda: self._callbacks.remove(callback)

    def _record(self, name: str, *args: object, **kwargs: object) -> None:
        self.writes.append(repr((name, args, sorted(kwargs.items()))))

    def update_robot(self, facts, step=0, cause=""):
        self._record("update_robot", facts, step=step, cause=cause)

    def perceive(self, agent, facts, step, cause=""):
        self._record("perceive", agent, facts, step=step, cause=cause)

    def inject(self, agent, facts, step, cause=""):
        self._record("inject", agent, facts, step=step, cause=cause)

    def withdraw(self, agent, subject, step, cause=""):
        self._record("withdraw", agent, subject, step=step, cause=cause)

    def tell(self, agent, facts, step, cause=""):
        self._record("tell", agent, facts, step=step, cause=cause)
        for subject in facts:
            for callback in self._callbacks:
                callback(SimpleNamespace(agent=agent, subject=subject, how="told", step=step))


class SwitchableKB:
    """A real KB in front of which the tests switch to a scratch KB while they disturb the
    world between a snapshot and its restore: that stands for the KB's own reset (not the
    reasoner's job; scenarios.world.snapshot does it), so the real KB ends up with the snapshot's
    writes and the replay's, as after a fresh replay."""

    def __init__(self, real, scratch) -> None:
        self.real, self.scratch, self.target = real, scratch, real
        self.writes: list[str] = []

    def on_belief_change(self, callback):
        if self.scratch is not None:
            self.scratch.on_belief_change(callback)
        return self.real.on_belief_change(callback)

    def __getattr__(self, name):
        method = getattr(self.target, name)
        if name not in WRITES:
            return method

        def write(*args, **kwargs):
            self.writes.append(repr((name, args, sorted(kwargs.items()))))
            return method(*args, **kwargs)
        return write


def setup(r: GeometricReasoner) -> None:
    """The start: books on the tables, the marble in the closed box; Bob wrongly believes the
    brown book is on the kitchen table."""
    r.place_on("BROWN_BOOK", "BEDSIDE_TABLE")
    r.place_on("RED_BOOK", "KITCHEN_TABLE", offset_xy=(0.3, 0.0))
    r.place_in("BLUE_BALL", "TOY_BOX")
    r.update(0, "start")
    pose = r.pose_on("BROWN_BOOK", "KITCHEN_TABLE", offset_xy=(-0.3, 0.1))
    r.believe_pose("BOB", "BROWN_BOOK", pose.xyz, pose.yaw_deg, step=1, cause="injected")
    r.update(1, "beliefs")


def disturb(r: GeometricReasoner, kb) -> None:
    """Everything a dialogue may do: move objects and agents, open a container, inject and tell
    beliefs, withdraw them; some of it left pending (no update after it)."""
    r.place_on("BROWN_BOOK", "KITCHEN_TABLE")
    r.update(10, "the robot brings the book", {"ROBOT": {"BROWN_BOOK"}})
    r.move_agent("ALICE", (5.0, 3.0), 0.0)
    r.look_at("ALICE", "RED_BOOK")
    r.update(11, "Alice goes to the kitchen")
    r.set_open("TOY_BOX", True)
    r.update(12, "the box is opened")
    pose = r.pose_on("BLUE_BALL", "BEDSIDE_TABLE")
    r.believe_pose("ALICE", "BLUE_BALL", pose.xyz, pose.yaw_deg, step=13, cause="injected")
    kb.tell("BOB", {"RED_BOOK": [("isOn", "KITCHEN_TABLE"), ("isIn", "KITCHEN")]}, step=13,
            cause="told")
    r.update(13, "beliefs")
    r.swap("RED_BOOK", "BROWN_BOOK")
    r.update(14, "Bob swaps the books", {"BOB": {"RED_BOOK", "BROWN_BOOK"}})
    # pending, no update after them: a move, a turn, an injected and a told belief
    r.set_pose("BLUE_BALL", (3.0, 3.0, 0.0), 45.0)
    r.move_agent("BOB", (2.0, 2.0))
    r.believe_pose("BOB", "RED_BOOK", pose.xyz, pose.yaw_deg, step=15, cause="injected")
    kb.tell("ALICE", {"BLUE_BALL": [("isIn", "BEDROOM")]}, step=15, cause="told")
    assert r.believed_relations("ALICE", "BLUE_BALL") == [("isIn", "BEDROOM")]  # not written


def replay(r: GeometricReasoner, kb) -> list[str]:
    """The same calls after the snapshot, the first time and after each restore: what they
    return (update reports without their wall time, queries)."""
    out: list[str] = []

    def update(step: int, cause: str, performers=None) -> None:
        out.append(repr(replace(r.update(step, cause, performers), elapsed_s=0.0)))

    update(20, "first update after the snapshot")
    r.place_in("BROWN_BOOK", "TOY_BOX")
    update(21, "Alice hides the book", {"ALICE": {"BROWN_BOOK"}})
    r.move_agent("BOB", (2.0, 3.0), -90.0)
    update(22, "Bob comes to the bedroom")
    r.set_open("TOY_BOX", True)
    update(23, "the box is opened")
    kb.tell("ALICE", {"RED_BOOK": [("isOn", "KITCHEN_TABLE"), ("isIn", "KITCHEN")]}, step=24,
            cause="told")
    r.move_agent("BOB", (6.0, 3.5), 90.0)  # back in the kitchen, facing the wall
    pose = r.pose_on("BLUE_BALL", "KITCHEN_TABLE")
    r.believe_pose("BOB", "BLUE_BALL", pose.xyz, pose.yaw_deg, step=24, cause="injected")
    r.look_at("ROBOT", "TOY_BOX")
    update(24, "beliefs")
    for body in r.bodies:
        out.append(repr((body, r.pose_of(body), r.relations_of(body), r.is_open(body))))
        for agent in ("ROBOT", "ALICE", "BOB"):
            out.append(repr((agent, body, r.can_see(agent, body), r.can_reach(agent, body))))
        for who in ("ALICE", "BOB"):
            out.append(repr((who, body, r.believed_pose(who, body),
                             r.believed_relations(who, body))))
    for agent in ("ROBOT", "ALICE", "BOB"):
        out.append(repr((r.agent_pose(agent), r.relations_of(agent))))
    return out


def state(value: object, shared: str = "identity", _path: frozenset[int] = frozenset()) -> object:
    """A comparable picture of everything an object holds, walked generically so that state a
    future change adds is checked without naming it: arrays by their bytes, FCL objects by
    their transforms, the reasoner's objects field by field (slotted or not), counters of work
    done left out.

    Built objects a restore must share (the ray soups, the layout, the scene's geometry) are
    compared by identity with ``shared="identity"`` (the same reasoner before and after a
    restore); with ``shared="content"`` (two reasoners that must be in the same state) they are
    compared by their triangles, and the fields the parts declare `CONSTANT` are left out (the
    same by construction; SceneGeometry's mesh cache depends on what was drawn before)."""
    if value is None or isinstance(value, bool | int | str):
        return value
    if isinstance(value, float):
        return ("float", value.hex())
    if isinstance(value, np.ndarray | np.generic):
        array = np.asarray(value)
        return ("array", array.dtype.str, array.shape, array.tobytes())
    if isinstance(value, set | frozenset):
        return ("set", tuple(sorted(value, key=repr)))
    if id(value) in _path:
        return ("cycle", type(value).__name__)
    path = _path | {id(value)}
    if isinstance(value, dict):
        return ("dict", tuple((k, state(v, shared, path)) for k, v in value.items()))
    if isinstance(value, list | tuple):
        return (type(value).__name__, tuple(state(v, shared, path) for v in value))
    if isinstance(value, fcl.CollisionObject):
        return ("fcl", value.getTranslation().tobytes(), value.getRotation().tobytes())
    kind = type(value)
    if kind.__name__ in SHARED_TYPES and shared == "identity":
        return ("same", kind.__name__, id(value))
    if kind.__module__.startswith("reasoner.") and (hasattr(value, "__dict__")
                                                   or dataclasses.is_dataclass(value)):
        return (kind.__name__, tuple((k, state(v, shared, path))
                                     for k, v in sorted(_attributes(value, shared).items())
                                     if k not in COUNTERS))
    return ("opaque", kind.__name__)  # the KB, a lock, an embree scene: not the reasoner's


def _attributes(value: object, shared: str) -> dict[str, object]:
    if not hasattr(value, "__slots__"):
        return vars(value)
    return {f.name: getattr(value, f.name) for f in dataclasses.fields(value)
            if not (shared == "content" and copy_rule(f) is CONSTANT)}


SHARED_TYPES = {"Layout", "SceneGeometry", "_Soup", "_HotSoup", "TriangleSoup", "SceneSpec"}
"""Constants and built ray scenes: the same objects before and after a restore."""
COUNTERS = {"rays_cast", "cold_builds", "fcl_calls", "_indexed", "memo", "lineage"}
"""Counters of work done, the hot soup's lazily built index (a cache: the same hits), and the
remembered transitions with the lineage that names a state to them (`reasoner.memo`: a cache and
a name, not content; tests/reasoner/test_memo.py checks them)."""


@pytest.fixture(params=sorted(CONFIGS))
def config(request) -> GeometryConfig:
    """Both ways the ray caster keeps up with moves."""
    return CONFIGS[request.param]


@pytest.fixture
def world(flat, config):
    """A reasoner on a real KB (behind a switch), after the setup."""
    layout = spec()
    kb = SwitchableKB(make_kb(flat, layout, CLASSES), make_kb(flat, layout, CLASSES))
    r = build(layout, kb, config)
    setup(r)
    return r, kb


def test_restore_replays_like_a_fresh_reasoner(flat, config, world):
    """Restored after a disturbance, the reasoner is in the state of one that played only up to
    the snapshot, and stays so: the same state field by field, the same reports, the same
    writes and the same knowledge base as that fresh replay."""
    fresh_kb = SwitchableKB(make_kb(flat, spec(), CLASSES), None)
    fresh = build(spec(), fresh_kb, config)
    setup(fresh)
    fresh_kb.writes.clear()
    at_snapshot = state(fresh._state, "content")
    expected = replay(fresh, fresh_kb)

    r, kb = world
    snap = r.snapshot()
    kb.target = kb.scratch
    disturb(r, kb)
    kb.target = kb.real
    assert state(r._state, "content") != at_snapshot
    r.restore(snap)
    kb.writes.clear()
    assert state(r._state, "content") == at_snapshot
    assert replay(r, kb) == expected
    assert state(r._state, "content") == state(fresh._state, "content")
    assert kb.writes == fresh_kb.writes
    assert kb.real.facts() == fresh_kb.real.facts()
    assert kb.real.divergences() == fresh_kb.real.divergences()
    # not a trivial replay: Bob ends with a false belief (the ball, so the book next to it)
    assert {d.subject for d in kb.real.divergences("BOB")} == {"BLUE_BALL", "BROWN_BOOK"}


def test_restore_replays_the_first_time_exactly_and_is_idempotent(config):
    kb = RecordingKB()
    r = build(spec(), kb, config)
    setup(r)
    snap = r.snapshot()
    kb.writes.clear()
    first, first_writes = replay(r, kb), list(kb.writes)
    assert first_writes
    for restores in (1, 2):
        disturb(r, kb)
        for _ in range(restores):
            r.restore(snap)
        kb.writes.clear()
        assert replay(r, kb) == first
        assert kb.writes == first_writes


def test_snapshot_with_pending_changes_keeps_them(config):
    """Moves and a told belief not yet followed by an update are part of the state: the next
    update after a restore perceives and writes them as the first time."""
    kb = RecordingKB()
    r = build(spec(), kb, config)
    setup(r)
    r.place_on("RED_BOOK", "BEDSIDE_TABLE")
    r.move_agent("BOB", (2.0, 3.0), -90.0)
    kb.tell("ALICE", {"BROWN_BOOK": [("isOn", "KITCHEN_TABLE")]}, step=5, cause="told")
    snap = r.snapshot()
    kb.writes.clear()
    first, first_writes = replay(r, kb), list(kb.writes)
    disturb(r, kb)
    r.restore(snap)
    kb.writes.clear()
    assert replay(r, kb) == first
    assert kb.writes == first_writes


def test_restore_brings_back_every_piece_of_state(world):
    r, kb = world
    before = state(r)
    snap = r.snapshot()
    kb.target = kb.scratch
    disturb(r, kb)
    assert state(r) != before
    r.restore(snap)
    assert state(r) == before
    r.restore(snap)
    assert state(r) == before


def test_restore_builds_no_ray_scene(config):
    """The snapshot's ray soups are used again as they are, whatever was built since."""
    kb = RecordingKB()
    r = build(spec(), kb, config)
    setup(r)
    caster = r._state.sight.caster
    cold = caster._cold
    snap = r.snapshot()
    builds = caster.cold_builds
    replay(r, kb)
    first_builds = caster.cold_builds - builds
    disturb(r, kb)
    r.set_ray_backend("python")  # a new caster, and a new cold soup at the next update
    r.update(30, "after the switch")
    r.restore(snap)
    assert r._state.sight.caster is caster and caster._cold is cold
    assert r.ray_backend == caster.backend
    builds = caster.cold_builds
    replay(r, kb)
    assert caster.cold_builds - builds == first_builds


def test_snapshot_of_another_reasoner_is_refused(world):
    r, _ = world
    other = build(spec(), RecordingKB())
    with pytest.raises(ReasonerError, match="another GeometricReasoner"):
        r.restore(other.snapshot())
    with pytest.raises(ReasonerError, match="expected a ReasonerSnapshot"):
        r.restore(object())  # type: ignore[arg-type]


def test_snapshot_is_read_only_and_shares_no_live_array(world):
    r, _ = world
    snap = r.snapshot()
    assert isinstance(snap, ReasonerSnapshot) and "6 bodies" in repr(snap)
    saved = list(_arrays(snap.state))
    live = list(_arrays(state_arrays(r._state)))
    assert saved and all(not a.flags.writeable for a in saved)
    r.restore(snap)
    assert not any(np.shares_memory(a, b) for a in saved for b in live)
    before = [a.copy() for a in saved]
    r.set_pose("BROWN_BOOK", (3.0, 3.0, 0.0))
    r.update(40, "moved")
    assert r.pose_of("BROWN_BOOK").x == 3.0
    assert all(np.array_equal(a, b) for a, b in zip(saved, before, strict=True))


def _arrays(value: object):
    """Every numpy array in a nest of tuples, lists and dicts."""
    if isinstance(value, np.ndarray):
        yield value
    elif isinstance(value, dict):
        for item in value.values():
            yield from _arrays(item)
    elif isinstance(value, list | tuple | set | frozenset):
        for item in value:
            yield from _arrays(item)


def state_arrays(part: object) -> list[object]:
    """The live values of a restorable part's fields, nested parts walked too."""
    values = []
    for f in dataclasses.fields(part):
        value = getattr(part, f.name)
        if dataclasses.is_dataclass(value) and hasattr(value, "__slots__"):
            values.append(state_arrays(value))
        elif isinstance(value, dict) and value and all(
                dataclasses.is_dataclass(v) for v in value.values()):
            values.append([state_arrays(v) for v in value.values()])
        else:
            values.append(value)
    return values
