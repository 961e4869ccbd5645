"""Snapshot and restore of a `Situation`: the cheap world reset between simulated dialogues.

Thousands of dialogues start from the same world (the scenario after its event script), and
each may change it: a false belief injected for the task, the robot telling the user where an
object is, the robot executing a command that moves an object in front of some people and not
others. Rebuilding the situation for every dialogue costs a fifth of a second (the KB's static
graph, the trimesh/embree scene, the event script); restoring a snapshot costs about a
millisecond, and a run's numbers do not depend on which worker ran which dialogue.

- **Knowledge base**, through its public API only: the robot's graph is compared with the
  snapshot and the changed subjects rewritten (`kb.update_robot`); every human subject changed
  since the snapshot (tracked through `kb.subscribe`) gets its snapshot facts back
  (`kb.inject`, cause "simulation: reset"), or its withdrawal markers (`kb.withdraw`), or
  nothing (an empty update) when she held no belief. Provenance keeps the history (reset
  records included), which only the provenance graph sees.
- **Geometric reasoner**: its mutable state (true poses, agents, every human's believed world,
  what it last wrote to the KB, its pending changes) is pickled once and unpickled at each
  restore; its constants (layout, configuration, scene) are shared by reference, and so are
  the *live* objects that wrap external geometry (the sight with its embree ray caster, the FCL
  reach model): they stay as they are and are told, through their own change notifications
  (``body_changed``, ``viewer_changed``, ``set_body_pose``, ``set_agent``), which bodies and
  agents the restore moved, exactly as the reasoner tells them when something moves.

The reasoner part reaches into `GeometricReasoner` internals (attribute names of its constants,
``_pose``, ``_open``, ``_agents``), because the reasoner has no public snapshot yet; new state
added there is copied by default, and state that cannot be copied fails loudly
(`SnapshotError`). tests/scenarios/test_execution.py checks that a restored situation answers
every query as the snapshot did, and tests/scenarios/test_simulate.py that results do not depend
on the number of workers. Asked of the reasoner's owner: a public
``GeometricReasoner.snapshot()/restore()`` to replace `_ReasonerState`.
"""

from __future__ import annotations

import io
import pickle
from collections.abc import Callable
from typing import Any

import numpy as np

from ontology.errors import BahisError

SHARED = frozenset({
    "kb", "config", "spec", "layout", "_index", "_geometry", "humans", "robot", "_everything",
    "_told_lock",
})
"""Reasoner attributes that never change during a simulation: shared, never copied."""


def _is_live(value: Any) -> bool:
    """Objects that wrap external geometry and are kept up to date by change notifications
    (the sight with its ray caster: ``body_changed``/``viewer_changed``; the FCL reach model:
    ``set_body_pose``/``set_agent``): kept as they are and told what the restore moved."""
    return callable(getattr(value, "body_changed", None)) or callable(
        getattr(value, "set_body_pose", None))


class _ReasonerState:
    """A copy of a reasoner's mutable state, kept pickled (unpickling is several times faster
    than `copy.deepcopy`); shared and live objects are pickled by reference."""

    def __init__(self, reasoner: Any) -> None:
        state = {name: value for name, value in vars(reasoner).items()
                 if name not in SHARED and not _is_live(value)}
        buffer = io.BytesIO()
        pickler = pickle.Pickler(buffer, protocol=pickle.HIGHEST_PROTOCOL)
        keys = _references(reasoner)
        pickler.persistent_id = lambda obj: keys.get(id(obj))  # type: ignore[method-assign]
        try:
            pickler.dump(state)
        except (pickle.PicklingError, TypeError, AttributeError) as error:
            raise SnapshotError(f"cannot snapshot the reasoner's state: {error}") from error
        self.data = buffer.getvalue()

    def load(self, reasoner: Any) -> dict[str, Any]:
        """A fresh copy of the saved state."""
        objects = {key: getattr(reasoner, key) for key in _references(reasoner).values()}
        unpickler = pickle.Unpickler(io.BytesIO(self.data))
        unpickler.persistent_load = objects.__getitem__  # type: ignore[method-assign]
        return unpickler.load()

    def restore(self, reasoner: Any) -> None:
        before_pose, before_open = reasoner._pose, reasoner._open
        before_agents = {n: (a.xy.copy(), a.yaw, a.pitch, a.head)
                         for n, a in reasoner._agents.items()}
        for name, value in self.load(reasoner).items():
            setattr(reasoner, name, value)
        pose, opened = reasoner._pose, reasoner._open
        moved = np.flatnonzero((pose != before_pose).any(axis=1) | (opened != before_open))
        turned = [n for n, a in reasoner._agents.items()
                  if not (np.array_equal(before_agents[n][0], a.xy)
                          and before_agents[n][1:] == (a.yaw, a.pitch, a.head))]
        for value in vars(reasoner).values():
            if callable(getattr(value, "set_body_pose", None)):
                for i in moved.tolist():
                    value.set_body_pose(i, pose[i])
                for n in turned:
                    value.set_agent(n, reasoner._agents[n].xy, reasoner._agents[n].head)
            if callable(getattr(value, "body_changed", None)):
                for i in moved.tolist():
                    value.body_changed(i)
                for n in turned:
                    value.viewer_changed(n)


def _references(reasoner: Any) -> dict[int, str]:
    """id -> attribute name of the shared and live objects the state may refer to."""
    return {id(value): name for name, value in vars(reasoner).items()
            if name in SHARED or _is_live(value)}


class SnapshotError(BahisError, RuntimeError):
    """The world's state cannot be snapshot (a component holds state that cannot be copied)."""


class WorldSnapshot:
    """The state of a situation's KB and reasoner at one moment, to come back to.

    Args:
        situation: the `scenarios.world.Situation` (its ``kb``, ``reasoner`` and ``step``).

    Example:
        >>> snapshot = WorldSnapshot(situation)  # doctest: +SKIP
        >>> ... run a dialogue, execute its command ...  # doctest: +SKIP
        >>> snapshot.restore()  # doctest: +SKIP
    """

    def __init__(self, situation: Any) -> None:
        self.situation = situation
        kb = situation.kb
        self.kb = kb
        self.step = situation.step
        self.robot_facts = _by_subject(kb.facts(kb.robot)[kb.robot])
        self.human_facts: dict[str, dict[str, list[tuple[str, str]]]] = {}
        self.withdrawn: dict[str, dict[str, list[str]]] = {}
        for human in kb.humans:
            facts = _by_subject(kb.facts(human)[human])
            self.human_facts[human] = facts
            self.withdrawn[human] = {s: kb.withdrawn_relations(human, s)
                                     for s in sorted(kb.known_subjects(human) - set(facts))}
        self.reasoner = _ReasonerState(situation.reasoner)
        self._touched: set[tuple[str, str]] = set()
        self._unsubscribe: Callable[[], None] | None = kb.subscribe(self._note)

    def _note(self, change: Any) -> None:
        self._touched.add((change.agent, change.subject))

    @property
    def touched(self) -> frozenset[tuple[str, str]]:
        """(human, subject) pairs whose belief changed since the snapshot or the last restore."""
        return frozenset(self._touched)

    def restore(self) -> None:
        """Put the KB and the reasoner back as they were when the snapshot was taken."""
        kb = self.kb
        cause = "simulation: reset of the world between dialogues"
        robot = kb.robot
        now = _by_subject(kb.facts(robot)[robot])
        changed = {s: self.robot_facts.get(s, []) for s in set(now) | set(self.robot_facts)
                   if now.get(s, []) != self.robot_facts.get(s, [])}
        if changed:
            kb.update_robot(changed, step=self.step, cause=cause)
        touched, self._touched = sorted(self._touched), set()
        for human, subject in touched:
            facts = self.human_facts.get(human, {}).get(subject)
            markers = self.withdrawn.get(human, {}).get(subject)
            if facts is not None:
                kb.inject(human, {subject: facts}, step=self.step, cause=cause)
            elif markers:
                placeholder = self._placeholders(subject, markers)
                kb.inject(human, {subject: placeholder}, step=self.step, cause=cause)
                kb.withdraw(human, subject, step=self.step, cause=cause)
            else:
                kb.inject(human, {subject: []}, step=self.step, cause=cause)
        self._touched.clear()
        self.reasoner.restore(self.situation.reasoner)
        self.situation.step = self.step

    def _placeholders(self, subject: str, relations: list[str]) -> list[tuple[str, str]]:
        """One fact per withdrawn relation, to be withdrawn again (the markers are what
        matters, not the values)."""
        robot = dict(self.robot_facts.get(subject, []))
        fallback = next(iter(self.robot_facts))
        return [(r, robot.get(r, fallback)) for r in relations]

    def close(self) -> None:
        """Stop tracking changes (the snapshot can no longer restore human beliefs)."""
        if self._unsubscribe is not None:
            self._unsubscribe()
            self._unsubscribe = None


def _by_subject(facts: Any) -> dict[str, list[tuple[str, str]]]:
    grouped: dict[str, list[tuple[str, str]]] = {}
    for fact in facts:
        grouped.setdefault(fact.subject, []).append((fact.relation, fact.object))
    return {s: sorted(f) for s, f in grouped.items()}


__all__ = ["SHARED", "SnapshotError", "WorldSnapshot"]
