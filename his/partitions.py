"""Partitions of the user-goal space (Young et al. 2010, spec/dialogue.md).

A partition is a set of user goals, written as the conjunction of the splits that carved it out
of the root ("any goal"): ``task=BringTask ∧ type=Book ∧ isOn=BEDSIDE_TABLE ∧ object≠RED_BOOK``.
The HIS papers draw it as a tree over the ontology's rules (task → object → its attributes,
location, destination); a conjunction of slot constraints is the same set of goals, flattened,
and makes the compatibility test of an act item with a partition a dictionary look-up.

Each partition remembers its *lineage* (the splits, in order), which is its identity. That is
what makes merging exact: two leaves whose lineages differ only in the sign of the last split
are siblings, and merging them gives back the partition they were split from. In a binary
tree such a pair always exists, so the number of partitions can always be brought under a cap
without leaving part of the goal space uncovered (pruning by deletion would).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import Literal

Relation = Literal["yes", "no", "open"]


@dataclass(frozen=True, order=True)
class Split:
    """One step of a lineage: the goal has ``slot=value`` (positive) or not."""

    slot: str
    value: str
    positive: bool

    def flipped(self) -> Split:
        """The complementary split (the sibling's last step)."""
        return Split(self.slot, self.value, not self.positive)

    def __str__(self) -> str:
        return f"{self.slot}{'=' if self.positive else '!='}{self.value}"


class Partition:
    """An immutable set of user goals, identified by its lineage of splits.

    Args:
        lineage: the splits from the root, in order; ``()`` is the root partition.
        functional: slot name → whether the slot takes one value at most (the task model's);
            a functional slot with a positive value rules out every other value.
    """

    __slots__ = ("lineage", "_functional", "_pos", "_neg", "_hash", "_key")

    def __init__(self, lineage: tuple[Split, ...] = (), functional: frozenset[str] = frozenset()):
        self.lineage = lineage
        self._functional = functional
        pos: dict[str, frozenset[str]] = {}
        neg: dict[str, frozenset[str]] = {}
        for split in lineage:
            target = pos if split.positive else neg
            target[split.slot] = target.get(split.slot, frozenset()) | {split.value}
        self._pos = pos
        self._neg = neg
        self._hash = hash(lineage)
        self._key: str | None = None

    # ------------------------------------------------------------------ identity
    def __eq__(self, other: object) -> bool:
        return isinstance(other, Partition) and other.lineage == self.lineage

    def __hash__(self) -> int:
        return self._hash

    def __repr__(self) -> str:
        return f"Partition({self})"

    def __str__(self) -> str:
        return " & ".join(str(s) for s in sorted(self.lineage)) or "any goal"

    @property
    def key(self) -> str:
        """A stable sort key (the sorted constraints), for deterministic orders."""
        if self._key is None:
            self._key = str(self)
        return self._key

    # ------------------------------------------------------------------ constraints
    def positive(self, slot: str) -> frozenset[str]:
        """The values the goal has for ``slot``."""
        return self._pos.get(slot, frozenset())

    def excluded(self, slot: str) -> frozenset[str]:
        """The values the goal does not have for ``slot``."""
        return self._neg.get(slot, frozenset())

    def value(self, slot: str) -> str | None:
        """The value of a slot when the partition fixes one (the first in sorted order)."""
        values = self._pos.get(slot)
        return min(values) if values else None

    def constrained(self) -> Iterator[str]:
        """Every slot the partition says something about."""
        return iter(sorted(set(self._pos) | set(self._neg)))

    def positive_slots(self) -> tuple[str, ...]:
        """The slots with a positive value, sorted."""
        return tuple(sorted(self._pos))

    def relation(self, slot: str, value: str) -> Relation:
        """Whether every goal of the partition has ``slot=value`` ("yes"), none has ("no"),
        or the partition does not say ("open": a split on it would cut it in two)."""
        if value in self._pos.get(slot, ()):
            return "yes"
        if value in self._neg.get(slot, ()):
            return "no"
        if slot in self._functional and self._pos.get(slot):
            return "no"
        return "open"

    # ------------------------------------------------------------------ tree operations
    def split(self, slot: str, value: str) -> tuple[Partition, Partition] | None:
        """The two children ``self ∧ slot=value`` and ``self ∧ slot≠value``, or None when the
        partition already decides the item."""
        if self.relation(slot, value) != "open":
            return None
        yes = Partition((*self.lineage, Split(slot, value, True)), self._functional)
        no = Partition((*self.lineage, Split(slot, value, False)), self._functional)
        return yes, no

    def dropping(self, slots: frozenset[str]) -> Partition:
        """The partition without its constraints on some slots (a relaxation: "a brown book"
        for "the brown book on the bedside table" when nothing is there)."""
        return Partition(tuple(s for s in self.lineage if s.slot not in slots), self._functional)

    @property
    def is_root(self) -> bool:
        """Whether this is the whole goal space."""
        return not self.lineage

    def sibling(self) -> Partition | None:
        """The partition split off together with this one (None for the root)."""
        if not self.lineage:
            return None
        return Partition((*self.lineage[:-1], self.lineage[-1].flipped()), self._functional)

    def parent(self) -> Partition | None:
        """The partition this one was split from (None for the root)."""
        if not self.lineage:
            return None
        return Partition(self.lineage[:-1], self._functional)

    @property
    def last_slot(self) -> str | None:
        """The slot of the last split (the one a merge with the sibling forgets)."""
        return self.lineage[-1].slot if self.lineage else None


def root(functional: frozenset[str]) -> Partition:
    """The partition of every goal."""
    return Partition((), functional)
