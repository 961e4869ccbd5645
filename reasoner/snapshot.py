"""`ReasonerState`, the whole mutable state of a `GeometricReasoner`, and `ReasonerSnapshot`,
a saved copy of it.

The reasoner keeps everything that changes in one `ReasonerState`: its own bookkeeping (true
poses, dirty flags, the written-facts cache of the robot's graph, the "told" queue) and the
restorable parts it is made of (the true facts, the sight, every agent and every human's
believed world). Each field of each of them declares its copy rule once (reasoner/restorable.py),
and `GeometricReasoner.snapshot` / `restore` are `save_state` / `restore_state` of the whole:
a field added anywhere is saved by construction.

A simulation resets the world about a hundred times a second (`scenarios.world.snapshot`), so a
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

Cheap, because it copies small arrays and containers and *shares* what never changes once built
(`KEEP`, `CONSTANT`): the ray scenes (a built embree scene is only ever queried, so the snapshot
keeps a reference to the cold and hot soups in use, and a restore hands them back without
building anything), the layout, the configuration and the scene's meshes. The FCL reach model
wraps external objects; it is told the poses of the bodies and agents that differ from the
snapshot's, exactly as a move tells it.

Not in a snapshot: the knowledge base (restore its graphs yourself, as
`scenarios.world.snapshot.WorldSnapshot` does: the reasoner only writes what differs from what it
last wrote, so after a restore the graphs must be those of the snapshot's moment), and the counters
of work done (``RayCaster.rays_cast`` and ``cold_builds``, declared `COUNTER`, and
``ReachModel.fcl_calls``), which keep counting so that a benchmark sees the work of every
run; ``UpdateReport.rays`` is a difference within one update and does not depend on them.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass
from typing import Any

import numpy as np

from reasoner.agents import AgentState
from reasoner.facts import FactModel, RelationPair
from reasoner.perspective import BelievedWorld
from reasoner.restorable import (
    ARRAY,
    ARRAY_MAP,
    KEEP,
    LIST,
    MAPPING,
    OPTIONAL_SET,
    SET,
    SET_MAP,
    STATE,
    STATE_MAP,
    Saved,
    restorable,
    saved_as,
)
from reasoner.sight import Sight


@restorable
class ReasonerState:
    """Everything a `GeometricReasoner`'s future behaviour depends on (its constants aside:
    the scene, the layout, the configuration, the built geometry and the FCL objects)."""

    pose: np.ndarray = saved_as(ARRAY)  # (N, 4) true poses: x, y, z of the bottom, yaw
    open: np.ndarray = saved_as(ARRAY)  # (N,) containers' lids
    agents: dict[str, AgentState] = saved_as(STATE_MAP)
    truth: FactModel = saved_as(STATE)  # the true facts, the robot's
    truth_moved: set[int] | None = saved_as(OPTIONAL_SET)  # to refresh; None: everything
    sight: Sight = saved_as(STATE)
    worlds: dict[str, BelievedWorld] = saved_as(STATE_MAP)  # every human's
    first_update: bool = saved_as(KEEP)
    direct_moves: set[int] = saved_as(SET)  # moved since the last update (not carried along)
    seen_at_update: dict[str, np.ndarray] = saved_as(ARRAY_MAP)  # per human, at the last update
    scene_changed: bool = saved_as(KEEP)  # a body moved or a lid opened since the last update
    view_dirty: set[str] = saved_as(SET)  # agents who moved or turned since the last update
    belief_dirty: set[str] = saved_as(SET)  # humans told or given a belief since then
    robot_pending: set[int] = saved_as(SET)  # bodies whose true facts may need writing
    robot_written: dict[str, tuple[RelationPair, ...]] = saved_as(MAPPING)  # the robot's graph
    told: list[tuple[str, str, np.ndarray]] = saved_as(LIST)  # (human, subject, true pose
    # then) told, not yet applied; the poses are read-only
    told_applied: dict[str, set[int]] = saved_as(SET_MAP)  # applied since the last update


@dataclass(frozen=True, eq=False, repr=False)
class ReasonerSnapshot:
    """A `ReasonerState` saved by `GeometricReasoner.snapshot`; give it back to
    `GeometricReasoner.restore` of the same reasoner, as many times as needed.

    Opaque: what it holds is the reasoner's own bookkeeping and may change with it. A snapshot
    only restores the reasoner it was taken of (it shares that reasoner's ray scenes and
    refers to its bodies by index), and cannot be pickled (the ray scenes are embree objects).
    """

    owner: weakref.ReferenceType[Any]
    state: Saved
    description: str

    def __repr__(self) -> str:
        return f"ReasonerSnapshot({self.description})"


__all__ = ["ReasonerSnapshot", "ReasonerState"]
