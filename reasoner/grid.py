"""Which rectangles of the floor plan overlap: candidate pairs in time linear in the bodies.

The spatial relations hold only between bodies close to each other on the floor plan (a cup is
on the counter under it, next to the cups around it, in the room around it), so testing every
row body against every column body is mostly wasted, and quadratic: at 10,000 objects the
float64 temporaries of one (N, N) test took 2 GB. The relations (relations.py) give every body a
rectangle that bounds where its relation can hold, take the pairs whose rectangles overlap from
`overlapping_pairs`, and run their exact test on those pairs only, with the same arithmetic as
on the full matrix: the answers do not depend on which pairs were candidates.

`overlapping_pairs` hashes the column rectangles into a uniform grid and looks up the cells of
every row rectangle; a small problem is not worth a grid, and tests every pair at once.
"""

from __future__ import annotations

import numpy as np

ALL_PAIRS = 20_000
"""Up to this many row x column pairs, every pair is tested in one broadcast comparison:
building a grid costs more (measured on a crowded 326-body world: at 3,000 pairs the grid took
twice as long, at 30,000 as long, at 100,000 half as long)."""


def overlapping_pairs(row_lo: np.ndarray, row_hi: np.ndarray, col_lo: np.ndarray,
                      col_hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Every (row, column) whose closed axis-aligned rectangles overlap.

    Args:
        row_lo, row_hi: ``(R, 2)`` lower and upper corners of the row rectangles (a point is a
            rectangle whose corners coincide).
        col_lo, col_hi: ``(C, 2)`` the same for the columns.

    Returns:
        ``(k, j)``: positions into the rows and the columns, sorted by row, then column.

    >>> lo = np.array([[0.0, 0.0], [5.0, 5.0]])
    >>> k, j = overlapping_pairs(lo, lo + 1, np.array([[0.5, 0.5]]), np.array([[2.0, 2.0]]))
    >>> k.tolist(), j.tolist()
    ([0], [0])
    """
    if len(row_lo) * len(col_lo) <= ALL_PAIRS:
        every = np.ones((len(row_lo), len(col_lo)), dtype=bool)
        for axis in range(2):  # not one (R, C, 2) test: all() over an axis of 2 is slow
            every &= row_lo[:, None, axis] <= col_hi[None, :, axis]
            every &= col_lo[None, :, axis] <= row_hi[:, None, axis]
        k, j = np.nonzero(every)
        return k, j
    k, j = _grid_candidates(row_lo, row_hi, col_lo, col_hi)
    overlap = np.ones(len(k), dtype=bool)
    for axis in range(2):
        overlap &= row_lo[k, axis] <= col_hi[j, axis]
        overlap &= col_lo[j, axis] <= row_hi[k, axis]
    return k[overlap], j[overlap]


def _grid_candidates(row_lo: np.ndarray, row_hi: np.ndarray, col_lo: np.ndarray,
                     col_hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pairs that share a grid cell (a superset of the overlapping ones), unique and sorted.

    The cell is the larger of the rows' and the columns' median side (rows that are points
    have none), bounded below by 1/64 of the largest side, so that no rectangle covers more
    than 65 x 65 cells: a rectangle covers a few cells, a cell holds a few rectangles.
    """
    row_sides, col_sides = (row_hi - row_lo).max(axis=1), (col_hi - col_lo).max(axis=1)
    largest = max(float(row_sides.max()), float(col_sides.max()))
    cell = max(float(np.median(row_sides)), float(np.median(col_sides)), largest / 64, 1e-6)
    origin = np.minimum(row_lo.min(axis=0), col_lo.min(axis=0))
    top = np.maximum(row_hi.max(axis=0), col_hi.max(axis=0))
    height = int(np.floor((top[1] - origin[1]) / cell)) + 1
    col_owner, col_key = _cells(col_lo, col_hi, origin, cell, height)
    order = np.argsort(col_key, kind="stable")
    col_owner, col_key = col_owner[order], col_key[order]
    row_owner, row_key = _cells(row_lo, row_hi, origin, cell, height)
    start = np.searchsorted(col_key, row_key, side="left")
    count = np.searchsorted(col_key, row_key, side="right") - start
    k = np.repeat(row_owner, count)
    j = col_owner[np.repeat(start, count) + _ranks(count)]
    pair = np.unique(k * len(col_lo) + j)
    return pair // len(col_lo), pair % len(col_lo)


def _cells(lo: np.ndarray, hi: np.ndarray, origin: np.ndarray, cell: float,
           height: int) -> tuple[np.ndarray, np.ndarray]:
    """Every (rectangle, cell key) of the cells each rectangle covers."""
    first = np.floor((lo - origin) / cell).astype(np.int64)
    span = np.floor((hi - origin) / cell).astype(np.int64) - first + 1
    count = span[:, 0] * span[:, 1]
    owner = np.repeat(np.arange(len(lo)), count)
    rank = _ranks(count)
    x = first[owner, 0] + rank // span[owner, 1]
    y = first[owner, 1] + rank % span[owner, 1]
    return owner, x * height + y


def _ranks(count: np.ndarray) -> np.ndarray:
    """``0 .. count[i] - 1`` for every i, concatenated."""
    ranks: np.ndarray = np.arange(int(count.sum())) - np.repeat(np.cumsum(count) - count, count)
    return ranks
