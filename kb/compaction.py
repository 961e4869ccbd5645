"""Keeping an Oxigraph store's lookups flat over a long session of rewrites.

Oxigraph 0.5 never frees a deleted quad: its in-memory store keeps every deleted quad in its
indexes (marked dead), and its on-disk store leaves RocksDB tombstones until a compaction. A
perception loop rewrites the same subjects for hours, and a lookup slows down with the number
of *distinct* quads deleted in its index range: a subject rewritten 20,000 times to new values
is looked up about 800 times slower than at the start (pyoxigraph ``quads_for_pattern``),
while one moved back and forth between two places hardly slows down (a quad deleted again is
the same dead entry). ``Store.optimize()`` does nothing in memory.

The remedy (``benchmarks/bench_kb.py``, case ``long_session``, measures the problem and what
the remedy costs):

- in memory, copy the live quads into a fresh store (``bulk_extend``) and drop the old one;
- on disk, ``optimize()`` (a RocksDB compaction, costlier than the copy even when small).

`Compaction` decides when, from the quads deleted since the last compaction: when they reach
``deletion_ratio`` times the live quads, so that a scan over whole graphs (the divergence
query's) never reads more than ``1 + deletion_ratio`` entries per live one, at a copying cost
of at most ``1 / deletion_ratio`` quads per deletion; or when one subject has had
``deletions_per_subject`` of them, so that the lookup of a subject the perception loop keeps
rewriting stays as fast as at the start. Every deletion counts, not only of quads never seen
again: a quad deleted and inserted again and again slows its lookups down too (the benchmark's
``cycling`` workload), only less than ever new ones (``new_states``). Contents never change,
and every query the knowledge base asks is ordered or compared as a set, so a compaction
changes no answer.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

from rdflib.term import Node

from kb.backend import Quad
from kb.config import CompactionConfig


@dataclass
class CompactionStats:
    """What compaction cost so far (the benchmark reads it)."""

    compactions: int = 0
    seconds: float = 0.0
    deletions: int = 0
    """Quads deleted since the last compaction."""


@dataclass
class Compaction:
    """When to compact one store, and the bookkeeping of doing it.

    Args:
        config: the bounds; None never compacts.
        size: counts the store's live quads (called only when compacting: it is a scan).
        compact: does the compaction.
    """

    config: CompactionConfig | None
    size: Callable[[], int]
    compact: Callable[[], None]
    stats: CompactionStats = field(default_factory=CompactionStats)
    _budget: int = 0
    _by_subject: dict[Node, int] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.config is not None:
            self._budget = self._budget_for(self.size())

    def _budget_for(self, live: int) -> int:
        return max(1, int((self.config.deletion_ratio if self.config else 0.0) * live))

    def deleted(self, removed: Iterable[Quad]) -> None:
        """Counts one write's deleted quads, and compacts when they reach a bound."""
        config = self.config
        if config is None:
            return
        by_subject, worst, count = self._by_subject, 0, 0
        get = by_subject.get
        for quad in removed:
            subject = quad[0]
            seen = by_subject[subject] = get(subject, 0) + 1
            if seen > worst:
                worst = seen
            count += 1
        if not count:
            return
        self.stats.deletions += count
        if self.stats.deletions >= self._budget or worst >= config.deletions_per_subject:
            self._run()

    def _run(self) -> None:
        start = time.perf_counter()
        self.compact()
        self._budget = self._budget_for(self.size())
        self._by_subject.clear()
        self.stats.seconds += time.perf_counter() - start
        self.stats.compactions += 1
        self.stats.deletions = 0
