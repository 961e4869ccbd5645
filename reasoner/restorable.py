"""Copies of the reasoner's state for snapshots: read-only once saved, writable once restored.

Used by every part that saves its state (facts, believed worlds, the ray caster, the sight)
and by the reasoner's snapshot, which therefore depends on none of them at import time.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np


def frozen_copy(array: np.ndarray) -> np.ndarray:
    """A read-only copy: a snapshot's arrays are restored from many times and must never be
    changed by the reasoner they were restored into (restores copy them back)."""
    copy = np.array(array, copy=True)
    copy.flags.writeable = False
    return copy


def frozen_arrays(arrays: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Read-only copies of a name -> array mapping, in the same order."""
    return {name: frozen_copy(value) for name, value in arrays.items()}


def live_arrays(arrays: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Writable copies of a snapshot's name -> array mapping, in the same order."""
    return {name: value.copy() for name, value in arrays.items()}


def same_bits(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``(N,)`` whether rows of two ``(N, K)`` float arrays are bitwise equal (``-0.0`` and
    ``0.0`` differ, as they may in what follows from them: telling the FCL model about a body
    whose pose merely compares equal would not be exact)."""
    return (a.view(np.uint64) == b.view(np.uint64)).all(axis=1)
