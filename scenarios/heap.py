"""`bulk_build`: fewer garbage collections while a large, long-lived structure is built.

Loading a scenario and building its `Situation` allocate millions of objects that all stay
alive (parsed nodes, the knowledge base's mirror and rule closures, the reasoner's scene).
Python's cyclic collector runs every 700 net allocations and, as the heap grows, keeps scanning
the whole of it again, in collections that find almost nothing to free: on a large world they
are a large part of the build. While the block runs the collector runs far less often (the
young generation every 100,000 allocations, the older ones 50 and 100 collections apart); it
still runs, so what does become cyclic garbage is still freed. Reference counting, which frees
everything else, is unaffected.
"""

from __future__ import annotations

import gc
from collections.abc import Iterator
from contextlib import contextmanager

BULK_THRESHOLDS = (100_000, 50, 100)
"""`gc.set_threshold` while `bulk_build` runs (never lower than the thresholds in force)."""


@contextmanager
def bulk_build() -> Iterator[None]:
    """Raises the collector's thresholds while the block runs, then restores them.

    Nested blocks (a scenario loaded while a situation is built) leave the outer one's
    thresholds in place; a program that set its own higher thresholds, or turned collection
    off, keeps its setting.

    >>> before = gc.get_threshold()
    >>> with bulk_build():
    ...     gc.get_threshold() >= before
    True
    >>> gc.get_threshold() == before
    True
    """
    old = gc.get_threshold()
    raised = tuple(max(now, bulk) for now, bulk in zip(old, BULK_THRESHOLDS, strict=True))
    if raised == old or old[0] == 0:  # 0: the program turned collection off
        yield
        return
    gc.set_threshold(*raised)
    try:
        yield
    finally:
        gc.set_threshold(*old)
