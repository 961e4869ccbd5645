"""Partitions of the user-goal space (Young et al. 2010).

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

import bisect
import operator
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from typing import Literal

Relation = Literal["yes", "no", "open"]

_EMPTY: frozenset[str] = frozenset()
_ROOT_HASH = hash("his.partitions.root")
_ORDER = operator.attrgetter("slot", "value", "positive")
"""The order of `Split` (its fields in turn), as a key function (computed in C)."""


_SINGLES: dict[str, frozenset[str]] = {}
_MAX_SINGLES = 65536


def _single(value: str) -> frozenset[str]:
    """``frozenset({value})``, one per value (values are the ontology's, a few hundred; the
    table is bounded anyway): most splits are a slot's first value, and sharing the set
    spares an allocation per child."""
    found = _SINGLES.get(value)
    if found is None:
        if len(_SINGLES) >= _MAX_SINGLES:
            _SINGLES.clear()
        found = _SINGLES[value] = frozenset((value,))
    return found


@dataclass(frozen=True, order=True, slots=True)
class Split:
    """One step of a lineage: the goal has ``slot=value`` (positive) or not (slotted: a
    dialogue creates thousands, and each would otherwise carry a dict)."""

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

    A partition built by `split` keeps a link to the partition it was split from (its
    `split_from`), so that what is derived from a partition (its matches, its prior) is
    derived from its parent's with one step, and its constraints and sort key are the
    parent's plus one split. The link only points up the tree: partitions form no reference
    cycles and are freed as soon as they are dropped, not by the garbage collector. It is not
    part of the identity (equality and hash are the lineage's) and is not pickled.
    """

    __slots__ = ("lineage", "_functional", "_pos", "_neg", "_hash", "_key", "_sorted", "_parent")

    def __init__(self, lineage: tuple[Split, ...] = (), functional: frozenset[str] = frozenset()):
        self.lineage = lineage
        self._functional = functional
        pos: dict[str, frozenset[str]] = {}
        neg: dict[str, frozenset[str]] = {}
        h = _ROOT_HASH
        for split in lineage:
            target = pos if split.positive else neg
            target[split.slot] = target.get(split.slot, frozenset()) | {split.value}
            h = hash((h, split.slot, split.value, split.positive))
        self._pos = pos
        self._neg = neg
        self._hash = h
        self._key: str | None = None
        self._sorted: tuple[Split, ...] | None = None
        self._parent: Partition | None = None

    def _child(self, split: Split) -> Partition:
        """``self`` with one more split, built from this partition's constraints (not from
        the whole lineage again)."""
        child = Partition.__new__(Partition)
        child.lineage = (*self.lineage, split)
        child._functional = self._functional
        pos, neg = self._pos, self._neg
        slot, value = split.slot, split.value
        if split.positive:
            values = pos.get(slot)
            pos = dict(pos)
            pos[slot] = _single(value) if values is None else values | {value}
        else:
            values = neg.get(slot)
            neg = dict(neg)
            neg[slot] = _single(value) if values is None else values | {value}
        child._pos = pos
        child._neg = neg
        child._hash = hash((self._hash, slot, value, split.positive))
        child._key = None
        child._sorted = None
        child._parent = self
        return child

    def __reduce__(self) -> tuple[type, tuple[tuple[Split, ...], frozenset[str]]]:
        return (Partition, (self.lineage, self._functional))

    # ------------------------------------------------------------------ identity
    def __eq__(self, other: object) -> bool:
        if self is other:
            return True
        return (
            isinstance(other, Partition)
            and other._hash == self._hash
            and other.lineage == self.lineage
        )

    def __hash__(self) -> int:
        return self._hash

    def __repr__(self) -> str:
        return f"Partition({self})"

    def __str__(self) -> str:
        return self.key

    @property
    def key(self) -> str:
        """A stable sort key (the sorted constraints), for deterministic orders."""
        if self._key is None:
            self._key = " & ".join([str(s) for s in self._sorted_splits()]) or "any goal"
        return self._key

    def _sorted_splits(self) -> tuple[Split, ...]:
        """The splits in `Split` order (a child inserts its last split into its parent's,
        when the parent has them)."""
        found = self._sorted
        if found is None:
            parent = self._parent
            if parent is not None and parent._sorted is not None:
                items = list(parent._sorted)
                bisect.insort(items, self.lineage[-1], key=_ORDER)
                found = tuple(items)
            else:
                found = tuple(sorted(self.lineage, key=_ORDER))
            self._sorted = found
        return found

    # ------------------------------------------------------------------ constraints
    def positive(self, slot: str) -> frozenset[str]:
        """The values the goal has for ``slot``."""
        return self._pos.get(slot, _EMPTY)

    def excluded(self, slot: str) -> frozenset[str]:
        """The values the goal does not have for ``slot``."""
        return self._neg.get(slot, _EMPTY)

    def value(self, slot: str) -> str | None:
        """The value of a slot when the partition fixes one (the first in sorted order)."""
        values = self._pos.get(slot)
        return min(values) if values else None

    def constrained(self) -> Iterator[str]:
        """Every slot the partition says something about."""
        return iter(sorted(set(self._pos) | set(self._neg)))

    def constrained_slots(self) -> frozenset[str]:
        """`constrained` as a set (no order to sort)."""
        return frozenset(self._pos.keys() | self._neg.keys())

    def positive_slots(self) -> tuple[str, ...]:
        """The slots with a positive value, sorted."""
        return tuple(sorted(self._pos))

    def has_positive(self, slots: frozenset[str]) -> bool:
        """Whether the partition gives a value to any of these slots."""
        return not slots.isdisjoint(self._pos)

    def relation(self, slot: str, value: str) -> Relation:
        """Whether every goal of the partition has ``slot=value`` ("yes"), none has ("no"),
        or the partition does not say ("open": a split on it would cut it in two)."""
        pos = self._pos.get(slot)
        if pos and value in pos:
            return "yes"
        neg = self._neg.get(slot)
        if neg and value in neg:
            return "no"
        if pos and slot in self._functional:
            return "no"
        return "open"

    def relations(self, items: Iterable[tuple[str, str]]) -> list[Relation]:
        """`relation` to each of ``items``, in order (one call for a turn's few items)."""
        pos, neg, functional = self._pos, self._neg, self._functional
        found: list[Relation] = []
        for slot, value in items:
            values = pos.get(slot)
            if values and value in values:
                found.append("yes")
            elif (excluded := neg.get(slot)) and value in excluded:
                found.append("no")
            elif values and slot in functional:
                found.append("no")
            else:
                found.append("open")
        return found

    # ------------------------------------------------------------------ tree operations
    def split(
        self, slot: str, value: str, splits: tuple[Split, Split] | None = None
    ) -> tuple[Partition, Partition] | None:
        """The two children ``self ∧ slot=value`` and ``self ∧ slot≠value``, or None when the
        partition already decides the item.

        ``splits`` are the two `Split` steps to use (``slot=value`` and ``slot!=value``), so
        that every partition split on one item shares them.
        """
        if self.relation(slot, value) != "open":
            return None
        if splits is None:
            splits = (Split(slot, value, True), Split(slot, value, False))
        return self._pair(splits)

    def _pair(self, splits: tuple[Split, Split]) -> tuple[Partition, Partition]:
        """`_child` of both splits of one item (``slot=value`` first)."""
        return self._child(splits[0]), self._child(splits[1])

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
        parent = self._parent
        if parent is not None:
            return parent._child(self.lineage[-1].flipped())
        return Partition((*self.lineage[:-1], self.lineage[-1].flipped()), self._functional)

    def parent(self) -> Partition | None:
        """The partition this one was split from (None for the root)."""
        if self._parent is not None:
            return self._parent
        if not self.lineage:
            return None
        parent = Partition(self.lineage[:-1], self._functional)
        self._parent = parent
        return parent

    @property
    def split_from(self) -> Partition | None:
        """The parent this partition is linked to (it was built by its `split`, or its
        `parent` was asked for), else None; a cheap look-up that never builds a partition."""
        return self._parent


class SortKey:
    """Orders partitions as their `Partition.key` does, but computes the keys only when it
    must compare two (in a tuple ``(belief, SortKey(p), ...)``, only on a tie of beliefs):
    most partitions a turn creates are never in a tie, and their key is never needed."""

    __slots__ = ("partition",)

    def __init__(self, partition: Partition) -> None:
        self.partition = partition

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, SortKey):
            return NotImplemented
        return self.partition is other.partition or self.partition.key == other.partition.key

    def __lt__(self, other: SortKey) -> bool:
        return self.partition.key < other.partition.key


def root(functional: frozenset[str]) -> Partition:
    """The partition of every goal."""
    return Partition((), functional)
