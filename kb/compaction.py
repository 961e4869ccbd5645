"""Keeping an Oxigraph store's lookups flat over a long session of rewrites.

Oxigraph 0.5 never frees a deleted quad: its in-memory store keeps every deleted quad in its
indexes (marked dead), and its on-disk store leaves RocksDB tombstones until a compaction. A
perception loop rewrites the same subjects for hours, so a lookup slows down with the number
of *distinct* quads ever deleted in its index range: on this machine a subject rewritten
20,000 times to new values went from 1.3 us to 1,050 us (pyoxigraph ``quads_for_pattern``;
alternating between two values only 1.2 -> 29 us, since each quad is one dead entry however
often it is deleted). ``Store.optimize()`` does nothing in memory.

The remedy, measured in ``benchmarks/bench_kb.py`` (case ``long_session``):

- in memory, copy the live quads into a fresh store (``bulk_extend``, ~2 us per quad) and
  drop the old one;
- on disk, ``optimize()`` (a RocksDB compaction, ~0.1-0.2 s even for a small store).

`Compaction` decides when: once the quads deleted since the last compaction reach ``ratio``
times the quads the store held then, so a scan never reads more than ``1 + ratio`` entries
per live one and the copying costs at most ``1 / ratio`` quad copies per deletion
(amortised O(1)). Contents never change, and every query the knowledge base asks is ordered
or compared as a set, so a compaction changes no answer.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field


@dataclass
class CompactionStats:
    """What compaction cost so far (read by the benchmark and `KnowledgeBase.store_stats`)."""

    compactions: int = 0
    seconds: float = 0.0
    deleted: int = 0
    """Quads deleted since the last compaction."""


@dataclass
class Compaction:
    """When to compact a store, and the bookkeeping of doing it.

    Args:
        ratio: compact once the deletions since the last compaction reach ``ratio`` times
            the live quads counted then; None never compacts.
        size: counts the store's live quads (called only when compacting: it is a scan).
        compact: does the compaction.
    """

    ratio: float | None
    size: Callable[[], int]
    compact: Callable[[], None]
    stats: CompactionStats = field(default_factory=CompactionStats)
    _budget: int = 0

    def __post_init__(self) -> None:
        self._budget = self._budget_for(self.size()) if self.ratio is not None else 0

    def _budget_for(self, live: int) -> int:
        return max(1, int((self.ratio or 0.0) * live))

    def deleted(self, count: int) -> None:
        """Counts ``count`` deleted quads, and compacts when they reach the budget."""
        if self.ratio is None or count == 0:
            return
        stats = self.stats
        stats.deleted += count
        if stats.deleted < self._budget:
            return
        start = time.perf_counter()
        self.compact()
        self._budget = self._budget_for(self.size())
        stats.seconds += time.perf_counter() - start
        stats.compactions += 1
        stats.deleted = 0
