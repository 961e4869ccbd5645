"""`ReasonerSnapshot`: the whole mutable state of a `GeometricReasoner` at one moment.

A simulation resets the world about a hundred times a second (scenarios/snapshot.py), so a
restore must be both *exact* (the same calls after it give byte-identical update reports and
knowledge-base writes as the first time, whatever happened in between) and *cheap* (a tenth
of a millisecond or two for the flat, not the fifth of a second a rebuild costs).

Exact, because it puts back the state of every incremental cache, not only the poses: the
reasoner's dirty flags and written-facts caches, each human's believed world, and the sight's
bookkeeping (which viewers and bodies are dirty, the hot/cold ray soups, the cached sample
points and line-of-sight results). Putting back only the poses and *marking* what moved would
give the same facts in most cases, but the next update would recompute (and count) rays the
first run did not cast, through other code paths (a moved body's triangles go into the hot soup,
intersected in float64, instead of the cold embree one in float32), so a sample point on the
edge of visibility could come out differently, and ``UpdateReport.rays`` would differ anyway.

Cheap, because it copies small arrays and containers and *shares* what never changes once built:
the ray scenes (a built embree scene is only ever queried, so the snapshot keeps a reference to
the cold and hot soups in use, and a restore hands them back without building anything), the
layout, the configuration and the scene's meshes. The FCL reach model wraps external objects;
it is told the poses of the bodies and agents that differ from the snapshot's, exactly as a move
tells it.

Not in a snapshot: the knowledge base (restore its graphs yourself, as
`scenarios.snapshot.WorldSnapshot` does: the reasoner only writes what differs from what it last
wrote, so after a restore the graphs must be those of the snapshot's moment), and the counters
of work done (``RayCaster.rays_cast``, ``cold_builds``, ``ReachModel.fcl_calls``), which keep
counting so that a benchmark sees the work of every run; ``UpdateReport.rays`` is a difference
within one update and does not depend on them.
"""

from __future__ import annotations

import weakref
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from reasoner.facts import Fact, FactState
from reasoner.perspective import WorldState
from reasoner.sight import SightState


@dataclass(frozen=True, eq=False, repr=False)
class AgentSnapshot:
    """The mutable part of one agent (its perception parameters never change)."""

    name: str
    xy: np.ndarray
    yaw: float
    pitch: float
    head: float


@dataclass(frozen=True, eq=False, repr=False)
class ReasonerSnapshot:
    """Everything a `GeometricReasoner`'s future behaviour depends on, from
    `GeometricReasoner.snapshot`; give it back to `GeometricReasoner.restore` of the same
    reasoner, as many times as needed.

    Opaque: the fields are the reasoner's own bookkeeping and may change with it. A snapshot
    only restores the reasoner it was taken of (it shares that reasoner's ray scenes and
    refers to its bodies by index), and cannot be pickled (the ray scenes are embree objects).
    """

    owner: weakref.ReferenceType[Any]
    pose: np.ndarray
    open_: np.ndarray
    agents: tuple[AgentSnapshot, ...]
    truth: FactState
    truth_moved: frozenset[int] | None
    sight: SightState
    worlds: Mapping[str, WorldState]
    first_update: bool
    direct_moves: frozenset[int]
    seen_at_update: Mapping[str, np.ndarray]
    update_scene_changed: bool
    update_view_dirty: frozenset[str]
    belief_dirty: frozenset[str]
    robot_pending: frozenset[int]
    robot_written: Mapping[str, tuple[Fact, ...]]
    told: tuple[tuple[str, str], ...]
    told_applied: Mapping[str, frozenset[int]]

    def __repr__(self) -> str:
        return (f"ReasonerSnapshot({len(self.pose)} bodies, {len(self.agents)} agents, "
                f"{len(self.worlds)} believed worlds)")


__all__ = ["AgentSnapshot", "ReasonerSnapshot"]
