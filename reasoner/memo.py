"""Transitions of a restorable part computed once: the same state and the same inputs give the
saved result again.

A simulation restores the same world before every dialogue and the robot then carries out one
of a few dozen commands, so the reasoner computes the same sight and the same facts over and over
from the same state. A part that remembers its transitions (`Sight`, `FactModel`) carries a
*lineage*: an integer naming its state, handed out by `next_lineage` and saved and restored with
the rest of its state (`KEEP`), so after a restore the part names the saved state again. Every
change of the part goes through a transition keyed by ``(lineage, inputs)``:

- a computed one (a refresh) keeps, under its key, the part's saved state after it, its result
  and its new lineage; the next time the same key comes, the saved state is restored and the
  result given back instead of computing them;
- a marking one (`Sight.body_changed`) only needs its new lineage: the same change of the same
  state always gets the same one (`TransitionMemo.lineage_after`), so what follows it can be
  found again.

The key holds every input that is not part of the state, bit for bit (``ndarray.tobytes``,
floats packed), so a hit gives exactly what the computation would; lineages are unique in the
process (not per part), so a state restored from another part's save (every believed world
starts from the same furniture-only facts) never passes for one of this part's. A memo is
bounded (least recently used entries go first), so it costs a fixed amount of memory whatever
the run's length; with a bound of zero bytes nothing is kept and every transition is computed.
"""

from __future__ import annotations

import itertools
import struct
from collections import OrderedDict
from collections.abc import Hashable, Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

_LINEAGES = itertools.count(1)


def next_lineage() -> int:
    """A lineage no state of this process was named by before."""
    return next(_LINEAGES)


def floats(*values: float) -> bytes:
    """Floats as their exact bits (``0.0`` and ``-0.0`` differ, and a NaN never equals
    anything, as in what follows from them)."""
    return struct.pack(f"{len(values)}d", *values)


def array_key(array: np.ndarray) -> tuple[str, tuple[int, ...], bytes]:
    """An array's dtype, shape and bytes: equal exactly when the arrays are bit for bit."""
    return (array.dtype.str, array.shape, array.tobytes())


@dataclass(frozen=True)
class Transition:
    """What a computed transition leaves: the part's saved state after it (lineage included),
    the result it returned, and any counters it advanced (work done, not state)."""

    state: tuple[Any, ...]
    result: Any
    counters: tuple[int, ...] = ()


def _nbytes(value: Any) -> int:
    """A rough size of a saved value (arrays by their bytes, containers by their items)."""
    if isinstance(value, np.ndarray):
        return value.nbytes + 100
    if isinstance(value, dict):
        return 100 + sum(_nbytes(v) + 50 for v in value.values())
    if isinstance(value, (tuple, list, set, frozenset)):
        return 60 + sum(_nbytes(v) for v in value)
    return 50


class TransitionMemo:
    """The transitions of one part (see the module), least recently used first out.

    Args:
        budget_bytes: how much saved state it may hold (roughly); 0 keeps nothing.
    """

    def __init__(self, budget_bytes: int) -> None:
        self.budget = max(0, int(budget_bytes))
        self._computed: OrderedDict[Hashable, tuple[Transition, int]] = OrderedDict()
        self._marked: OrderedDict[Hashable, int] = OrderedDict()
        self._bytes = 0
        self._entry_bytes: int | None = None
        self.hits = 0
        self.misses = 0

    @property
    def enabled(self) -> bool:
        """Whether it keeps anything."""
        return self.budget > 0

    def lineage_after(self, lineage: int, change: Hashable) -> int:
        """The lineage of the state ``change`` makes of the state ``lineage``: always the same
        for the same pair while it is remembered, a new one otherwise."""
        if not self.budget:
            return next_lineage()
        key = (lineage, change)
        found = self._marked.get(key)
        if found is None:
            found = self._marked[key] = next_lineage()
            if len(self._marked) > max(64, self.budget // 200):
                self._marked.popitem(last=False)
        else:
            self._marked.move_to_end(key)
        return found

    def get(self, key: Hashable) -> Transition | None:
        """The transition computed for ``key``, if remembered."""
        entry = self._computed.get(key)
        if entry is None:
            self.misses += 1
            return None
        self._computed.move_to_end(key)
        self.hits += 1
        return entry[0]

    def put(self, key: Hashable, transition: Transition, key_bytes: Iterable[bytes] = ()
            ) -> None:
        """Remember a transition (dropping the oldest ones past the budget)."""
        if not self.budget:
            return
        if self._entry_bytes is None:  # one part's saved states are about the same size
            self._entry_bytes = _nbytes(transition.state) + _nbytes(transition.result) + 200
        size = self._entry_bytes + sum(len(b) for b in key_bytes)
        if size > self.budget:
            return
        old = self._computed.pop(key, None)
        if old is not None:
            self._bytes -= old[1]
        self._computed[key] = (transition, size)
        self._bytes += size
        while self._bytes > self.budget:
            _, (_, dropped) = self._computed.popitem(last=False)
            self._bytes -= dropped

    def clear(self) -> None:
        """Forget every transition (lineages already handed out stay valid names)."""
        self._computed.clear()
        self._marked.clear()
        self._bytes = 0


__all__ = ["Transition", "TransitionMemo", "array_key", "floats", "next_lineage"]
