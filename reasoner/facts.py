"""The spatial facts of one world (the true one, or one human's believed one), kept up to date
incrementally.

A world is a pose per body and a mask of the bodies it contains. When a few bodies move, only the
subjects whose facts can change are recomputed: the moved ones, those that rested on / were in /
were next to them, and those the moved ones now come under or around. Callers get back the subjects
whose facts changed, which is what the knowledge base is written with (cheap updates).
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from reasoner.config import GeometryConfig
from reasoner.layout import Layout
from reasoner.memo import Transition, TransitionMemo, array_key, next_lineage
from reasoner.relations import (
    Arrangement,
    Placement,
    container_pairs,
    next_to_pairs,
    pick_container,
    pick_room,
    pick_support,
    support_pairs,
)
from reasoner.restorable import (
    ARRAY,
    CONSTANT,
    KEEP,
    LIST,
    SET_MAP,
    restorable,
    restore_state,
    save_state,
    saved_as,
)

RelationPair = tuple[str, str]
"""What a subject is related to: a (relation, object) pair, e.g. ("isOn", "KITCHEN_TABLE"); the
subject is given by where the pair is kept (the knowledge base's `kb.Fact` is the whole
(subject, relation, object) triple)."""


@restorable
class FactModel:
    """Facts of every present body of a world, by body index.

    Args:
        layout: the bodies' constants.
        config: the thresholds.

    The incremental refresh depends on the current support, container, room and neighbour
    sets as much as on the poses, so all of them are saved with the facts. A refresh from the
    same state with the same poses is computed once (`reasoner.memo`): ``lineage`` names the
    state, ``memo`` keeps what each refresh left.
    """

    layout: Layout = saved_as(CONSTANT)
    config: GeometryConfig = saved_as(CONSTANT)
    support: np.ndarray = saved_as(ARRAY)  # (N,) the body each rests on, -1 for none
    container: np.ndarray = saved_as(ARRAY)  # (N,) its innermost container, -1 for none
    room: np.ndarray = saved_as(ARRAY)  # (N,) its room (index into layout.room_names), -1
    next_to: dict[int, set[int]] = saved_as(SET_MAP)  # only bodies that have neighbours
    facts: list[tuple[RelationPair, ...]] = saved_as(LIST)
    started: bool = saved_as(KEEP)
    lineage: int = saved_as(KEEP)  # names this state (`reasoner.memo`)
    memo: TransitionMemo = saved_as(CONSTANT)  # remembered refreshes, kept across restores

    def __init__(self, layout: Layout, config: GeometryConfig) -> None:
        self.layout = layout
        self.config = config
        n = len(layout)
        self.support = np.full(n, -1)
        self.container = np.full(n, -1)
        self.room = np.full(n, -1)
        self.next_to = {}
        self.facts = [()] * n
        self.started = False
        self.lineage = next_lineage()
        self.memo = TransitionMemo(int(config.transition_memo_mb * 2**20))

    def refresh(self, pose: np.ndarray, present: np.ndarray,
                changed: Iterable[int] | None = None) -> set[int]:
        """Recompute after the bodies in ``changed`` moved, appeared or disappeared (None: all).

        The same refresh of the same state (same lineage, poses and presence bit for bit) is
        not computed again: the state it left is restored from the memo.

        Returns:
            The indices of the subjects whose facts changed.
        """
        moved = None if changed is None else tuple(sorted(set(changed)))
        if not self.memo.enabled:
            self.lineage = next_lineage()
            return self._refresh(pose, present, moved)
        key = ("refresh", self.lineage, array_key(pose), array_key(present), moved)
        found = self.memo.get(key)
        if found is not None:
            restore_state(self, found.state)
            return set(found.result)
        result = self._refresh(pose, present, moved)
        self.lineage = next_lineage()
        self.memo.put(key, Transition(save_state(self), frozenset(result)),
                      (key[2][2], key[3][2]))
        return result

    def _refresh(self, pose: np.ndarray, present: np.ndarray,
                 changed: tuple[int, ...] | None) -> set[int]:
        layout = self.layout
        if changed is None or not self.started:
            affected = np.arange(len(layout))
            self.started = True
        else:
            moved = np.array(changed, dtype=int)
            if len(moved) == 0:
                return set()
            affected = self._affected(pose, present, moved)
        if len(affected) == 0:
            return set()
        touched = set(affected.tolist())
        world = Arrangement(layout, pose, present)
        live = affected[present[affected]]
        self.support[affected] = -1
        self.container[affected] = -1
        self.room[affected] = -1
        if len(live):
            self.support[live] = pick_support(world, live, self.config)
            self.container[live] = pick_container(world, live)
            self.room[live] = pick_room(world, live)
        new_sets: dict[int, set[int]] = {int(i): set() for i in affected}
        near, neighbour = next_to_pairs(world, live, self.placement, self.config)
        for i, j in zip(near.tolist(), neighbour.tolist(), strict=True):
            new_sets[i].add(j)
        for i, new in new_sets.items():
            old = self.next_to.pop(i, set())
            for j in new - old:
                if j not in new_sets and layout.is_object[j]:
                    self.next_to.setdefault(j, set()).add(i)
                    touched.add(j)
            for j in old - new:
                if j not in new_sets:
                    self._forget_neighbour(j, i)
                    touched.add(j)
            if new:
                self.next_to[i] = new
        changed_subjects = set()
        for i in touched:
            facts = self._facts_of(i, present)
            if facts != self.facts[i]:
                self.facts[i] = facts
                changed_subjects.add(i)
        return changed_subjects

    def _forget_neighbour(self, i: int, j: int) -> None:
        neighbours = self.next_to.get(i)
        if neighbours is not None:
            neighbours.discard(j)
            if not neighbours:
                del self.next_to[i]

    def _affected(self, pose: np.ndarray, present: np.ndarray, moved: np.ndarray) -> np.ndarray:
        layout = self.layout
        affected = set(moved.tolist())
        # which bodies rest on or are in a moved one: a lookup table indexed by the support and
        # container ids (-1, none, reads the extra last entry, never marked), not np.isin
        # (which sorts both arrays every call)
        mark = np.zeros(len(layout) + 1, dtype=bool)
        mark[moved] = True
        refer = mark[self.support] | mark[self.container]
        affected.update(np.flatnonzero(refer).tolist())
        for i in moved.tolist():
            affected.update(self.next_to.get(i, ()))
        candidates = np.flatnonzero(present & layout.is_object)
        if len(candidates):
            world = Arrangement(layout, pose, present)
            comes_under, _ = support_pairs(world, candidates, moved, self.config)
            affected.update(candidates[comes_under].tolist())
            boxes = moved[layout.container[moved]]
            if len(boxes):
                held, _ = container_pairs(world, candidates, boxes)
                affected.update(candidates[held].tolist())
        return np.array(sorted(affected), dtype=int)

    def _facts_of(self, i: int, present: np.ndarray) -> tuple[RelationPair, ...]:
        if not present[i]:
            return ()
        names = self.layout.names
        facts: list[RelationPair] = []
        if self.support[i] >= 0:
            facts.append(("isOn", names[self.support[i]]))
        if self.container[i] >= 0:
            facts.append(("isIn", names[self.container[i]]))
        if self.room[i] >= 0:
            facts.append(("isIn", self.layout.room_names[self.room[i]]))
        facts.extend(("isNextTo", names[j]) for j in self.next_to.get(i, ()))
        return tuple(sorted(facts))

    @property
    def placement(self) -> Placement:
        """Where every body is held now (views of the live arrays, not copies)."""
        return Placement(self.support, self.container, self.room)

    def dependents(self, i: int) -> list[int]:
        """Bodies resting on or contained in body ``i``, recursively (what moves with it)."""
        found: list[int] = []
        frontier = [i]
        while frontier:
            current = frontier.pop()
            children = np.flatnonzero((self.support == current) | (self.container == current))
            for child in children.tolist():
                if child != i and child not in found:
                    found.append(child)
                    frontier.append(child)
        return found

    def inside_closed(self, open_: np.ndarray) -> np.ndarray:
        """``(N,)`` whether each body is inside a closed container, at any depth."""
        hidden = np.zeros(len(self.layout), dtype=bool)
        current = self.container.copy()
        for _ in range(len(self.layout)):
            inside = current >= 0
            if not inside.any():
                break
            hidden |= inside & ~open_[np.maximum(current, 0)]
            current = np.where(inside, self.container[np.maximum(current, 0)], -1)
        return hidden
