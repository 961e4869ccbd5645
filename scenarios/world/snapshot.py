"""Snapshot and restore of a `Situation`: the cheap world reset between simulated dialogues.

Thousands of dialogues start from the same world (the scenario after its event script), and
each may change it: a false belief injected for the task, the robot telling the user where an
object is, the robot executing a command that moves an object in front of some people and not
others. Rebuilding the situation for every dialogue costs a fifth of a second (the KB's static
graph, the trimesh/embree scene, the event script); restoring a snapshot costs about a
millisecond, and a run's numbers do not depend on which worker ran which dialogue.

- **Knowledge base**, through its public API only: the robot's graph is compared with the
  snapshot and the changed subjects rewritten (`kb.update_robot`), unless its `kb.revision`
  says nothing wrote it since the last reset (then it still holds the snapshot's facts: the
  usual case, a dialogue whose command was not carried out); every human subject changed
  since the snapshot (tracked through `kb.on_belief_change`) gets its snapshot facts back
  (`kb.inject`, cause "simulation: reset"), or its withdrawal markers (`kb.withdraw`), or
  nothing (an empty update) when she held no belief. The provenance graph is rewound to the
  snapshot (`kb.rewind_provenance`): the records a dialogue and its reset wrote are forgotten,
  so the provenance of an object after thousands of dialogues is what it was after the first
  and a long run's memory stays flat.
- **Geometric reasoner**, through its public API: `GeometricReasoner.snapshot` once, and
  `GeometricReasoner.restore` at each reset. The reasoner puts back everything its future
  behaviour depends on (true poses, agents, every human's believed world, what it last wrote to
  the KB, its pending changes and the sight's incremental state), reuses the ray scenes it had
  built, and tells its FCL reach model what the restore moved. Both parts go back to the same
  moment, which keeps them consistent: the reasoner writes only what differs from what it last
  wrote, so its record of what it wrote must describe the KB's graphs. The reasoner is restored
  last, so that nothing the KB's reset notifies (`kb.on_belief_change`) stays queued in it.

tests/scenarios/world/test_execution.py checks that a restored situation answers every query as the
snapshot did, tests/scenarios/simulation/test_runner.py that results do not depend on the number of
workers, and tests/reasoner/test_snapshot.py that a restored reasoner replays byte for byte.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any


class WorldSnapshot:
    """The state of a situation's KB and reasoner at one moment, to come back to.

    Args:
        situation: the `scenarios.world.situation.Situation` (its ``kb``, ``reasoner``,
            ``step``).

    Example:
        >>> from scenarios.format.model import TellEvent
        >>> from scenarios.world import Situation, load_scenario
        >>> situation = Situation(load_scenario("flat"))
        >>> _ = situation.play()
        >>> snapshot = WorldSnapshot(situation)
        >>> _ = situation.apply(TellEvent(agent="ALICE", about="BROWN_BOOK"))  # the truth
        >>> situation.kb.divergences("ALICE")
        []
        >>> snapshot.restore()
        >>> sorted({d.subject for d in situation.kb.divergences("ALICE")})
        ['BROWN_BOOK']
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
        self.reasoner = situation.reasoner.snapshot()
        self.provenance = kb.provenance_mark()
        self._robot_revision = kb.revision(kb.robot)  # the robot's graph as of the snapshot
        self._touched: set[tuple[str, str]] = set()
        self._unsubscribe: Callable[[], None] | None = kb.on_belief_change(self._note)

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
        # the same count of writes and digest: nothing changed the robot's graph since it last
        # held the snapshot's facts, so there is nothing to compare (the count only grows in a
        # KB that owns its store, as a situation's does: only a store shared with another
        # process makes the KB rebuild its mirror and count again)
        if kb.revision(robot) != self._robot_revision:
            now = _by_subject(kb.facts(robot)[robot])
            # sorted: the same writes in every process (a set of strings is in PYTHONHASHSEED
            # order)
            subjects = sorted(set(now) | set(self.robot_facts))
            changed = {s: self.robot_facts.get(s, []) for s in subjects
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
        self.situation.reasoner.restore(self.reasoner)
        self.situation.step = self.step
        kb.rewind_provenance(self.provenance)
        self._robot_revision = kb.revision(robot)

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


__all__ = ["WorldSnapshot"]
