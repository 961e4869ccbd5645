"""What every agent sees and reaches now, kept up to date cheaply.

Owns the ray caster (with its cold and hot triangle soups), the cached sample points of every
body and the FCL reach model. Callers report what changed (`body_changed`, `viewer_changed`);
`refresh` recomputes only what those changes can affect: everything for a viewer that moved or
turned; for the others, when bodies moved or a container opened, only the targets whose line of
sight passes near a changed body (its bounding sphere, before or after the change) or whose
hiding in a closed container changed; nothing when nothing changed. The extra targets of a
refresh (the places humans believe objects to be) go into the same ray batch. A refresh from a
state it was in before, with the same scene, viewers and extra targets, is not cast again: the
state it left and what it returned are restored (`reasoner.memo`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import replace

import numpy as np

from reasoner.agents import AgentState
from reasoner.config import GeometryConfig
from reasoner.facts import FactModel
from reasoner.geometry import box_centres, sample_points, unit_samples
from reasoner.layout import Layout
from reasoner.memo import Transition, TransitionMemo, array_key, floats, next_lineage
from reasoner.raycast import RayCaster
from reasoner.reach import ReachModel
from reasoner.restorable import (
    ARRAY,
    ARRAY_MAP,
    CONSTANT,
    KEEP,
    SET,
    STATE,
    frozen_copy,
    restorable,
    restore_state,
    save_state,
    saved_as,
)
from reasoner.scene import SceneGeometry
from reasoner.visibility import RayBatch, Targets


@restorable
class Sight:
    """Visibility and reach of every agent over the true scene.

    Args:
        geometry: builds the triangle soups.
        reach: the FCL reach model (bodies and agents already placed).
        layout: the bodies' constants.
        pose: the true poses ``(N, 4)`` at the start.
        config: thresholds and backend.

    Everything `refresh` depends on besides its arguments is saved: the results it updates
    incrementally, what is dirty, and the ray caster with its soups (shared, see `RayCaster`).
    Restoring this instead of marking what moved since keeps the next refresh exactly the one
    of the first time: the same rays, the same soups, the same results (marking would recast
    more, through the hot soup's float64 path). The reach model wraps FCL objects that follow
    the true poses: whoever restores the poses tells it (`GeometricReasoner.restore`).
    """

    geometry: SceneGeometry = saved_as(CONSTANT)
    reach_model: ReachModel = saved_as(CONSTANT)
    layout: Layout = saved_as(CONSTANT)
    unit: np.ndarray = saved_as(CONSTANT)  # (S, 3) the sample pattern in the unit box
    config: GeometryConfig = saved_as(KEEP)  # its ray_backend changes with set_backend
    caster: RayCaster = saved_as(STATE)
    samples: np.ndarray = saved_as(ARRAY)  # (N, S, 3) every body's sample points
    visible: dict[str, np.ndarray] = saved_as(ARRAY_MAP)  # per agent, (N,) what she sees
    reachable: dict[str, np.ndarray] = saved_as(ARRAY_MAP)  # per agent, (N,) what she reaches
    _raw: dict[str, np.ndarray] = saved_as(ARRAY_MAP)  # line of sight before container rules
    _last_pose: np.ndarray = saved_as(ARRAY)  # (N, 4) the poses at the last refresh
    _changed: set[int] = saved_as(SET)  # bodies changed since the last refresh
    hidden: np.ndarray = saved_as(ARRAY)  # (N,) inside a closed container
    last_rays: int = saved_as(KEEP)
    _stale_samples: set[int] = saved_as(SET)
    _hot: set[int] = saved_as(SET)  # bodies whose geometry changed since the cold soup
    _hot_dirty: bool = saved_as(KEEP)
    _cold_triangles: int = saved_as(KEEP)
    _scene_changed: bool = saved_as(KEEP)
    _view_dirty: set[str] = saved_as(SET)
    _all_dirty: bool = saved_as(KEEP)
    lineage: int = saved_as(KEEP)  # names this state (`reasoner.memo`)
    memo: TransitionMemo = saved_as(CONSTANT)  # remembered refreshes, kept across restores

    def __init__(self, geometry: SceneGeometry, reach: ReachModel, layout: Layout,
                 pose: np.ndarray, config: GeometryConfig) -> None:
        self.geometry = geometry
        self.reach_model = reach
        self.layout = layout
        self.config = config
        self.caster = RayCaster(config)
        self.unit = unit_samples(config.samples_per_object)
        self.samples = sample_points(pose, layout.half, self.unit, config.sample_shrink)
        n = len(layout)
        self.visible = {}
        self.reachable = {}
        self._raw = {}
        self._last_pose = pose.copy()
        self._changed = set()
        self.hidden = np.zeros(n, dtype=bool)
        self.last_rays = 0
        self._stale_samples = set()
        self._hot = set()
        self._hot_dirty = False
        self._cold_triangles = 0
        self._scene_changed = True
        self._view_dirty = set()
        self._all_dirty = True
        self.lineage = next_lineage()
        self.memo = TransitionMemo(int(config.transition_memo_mb * 2**20))

    @property
    def backend(self) -> str:
        """The ray backend in use."""
        return self.caster.backend

    def set_backend(self, backend: str) -> str:
        """Switch the ray backend; the ray scene is rebuilt at the next refresh."""
        self.config = replace(self.config, ray_backend=backend)
        self.caster.set_backend(self.config)
        self._hot.clear()
        self._hot_dirty = False
        self.lineage = next_lineage()  # other soups: nothing remembered applies
        self.memo.clear()
        return self.caster.backend

    def body_changed(self, i: int) -> None:
        """Body ``i`` moved, or opened / closed."""
        self._hot.add(i)
        self._hot_dirty = True
        self._stale_samples.add(i)
        self._changed.add(i)
        self._scene_changed = True
        self.lineage = self.memo.lineage_after(self.lineage, ("body", i))

    def viewer_changed(self, name: str) -> None:
        """Agent ``name`` moved or turned her head."""
        self._view_dirty.add(name)
        self.lineage = self.memo.lineage_after(self.lineage, ("viewer", name))

    def refresh(self, pose: np.ndarray, open_: np.ndarray, truth: FactModel,
                agents: Mapping[str, AgentState],
                extra: Sequence[tuple[str, Targets]] = ()) -> list[np.ndarray]:
        """Bring ``visible`` and ``reachable`` up to date; cast ``extra`` (viewer, targets) in
        the same batch and return what each of them sees. ``truth`` must be current.

        What it reads besides its own state is in the memo's key: the poses, the lids, the
        true facts' lineage, every agent's stance and the extra targets, bit for bit; the
        reach model follows the poses and the agents, and the soups are part of the state."""
        if not self.memo.enabled:
            self.lineage = next_lineage()
            return self._refresh(pose, open_, truth, agents, extra)
        key = ("refresh", self.lineage, truth.lineage, array_key(pose), array_key(open_),
               tuple((name, array_key(a.xy), floats(a.yaw, a.pitch, a.head, a.fov_deg,
                                                    a.view_range, a.reach))
                     for name, a in agents.items()),
               tuple((name, array_key(t.pose), array_key(t.half), array_key(t.body))
                     for name, t in extra))
        found = self.memo.get(key)
        if found is not None:
            restore_state(self, found.state)
            self.caster.rays_cast += found.counters[0]
            return [seen.copy() for seen in found.result]
        rays = self.caster.rays_cast
        seen = self._refresh(pose, open_, truth, agents, extra)
        self.lineage = next_lineage()
        self.memo.put(key, Transition(save_state(self), tuple(frozen_copy(s) for s in seen),
                                      (self.caster.rays_cast - rays,)),
                      (key[3][2], key[4][2]))
        return seen

    def _refresh(self, pose: np.ndarray, open_: np.ndarray, truth: FactModel,
                 agents: Mapping[str, AgentState], extra: Sequence[tuple[str, Targets]]
                 ) -> list[np.ndarray]:
        self._refresh_soups(pose, open_)
        if self._stale_samples:
            stale = np.array(sorted(self._stale_samples), dtype=int)
            self.samples[stale] = sample_points(pose[stale], self.layout.half[stale],
                                                self.unit, self.config.sample_shrink)
            self._stale_samples.clear()
        n = len(self.layout)
        full = [name for name in agents
                if self._all_dirty or name in self._view_dirty or name not in self._raw]
        partial: list[str] = []
        changed = np.zeros(n, dtype=bool)
        if self._scene_changed:
            hidden = truth.inside_closed(open_)
            changed[list(self._changed)] = True
            changed |= hidden != self.hidden
            self.hidden = hidden
            partial = [name for name in agents if name not in full]
        if not full and not partial and not extra:
            return []
        batch = RayBatch(self.unit, self.config.sample_shrink, self.config.occlusion_epsilon_m,
                         self.config.visible_fraction)
        everything = Targets(pose, self.layout.half, np.arange(n))
        batch.add_views([agents[name].viewer() for name in full], everything,
                        only=~self.hidden, points=self.samples)
        near = {name: self._near_changes(agents[name].eye, pose, changed) for name in partial}
        for name in partial:
            batch.add_views([agents[name].viewer()], everything, only=near[name] & ~self.hidden,
                            points=self.samples)
        for name, targets in extra:
            batch.add(agents[name].viewer(), targets)
        results = batch.cast(self.caster)
        self.last_rays = batch.ray_count
        for k, name in enumerate(full + partial):
            if name in near:
                raw = self._raw[name]
                raw[near[name]] = results[k][near[name]]
                redo = np.flatnonzero(changed & ~self.hidden)
            else:
                self._raw[name] = results[k]
                redo = np.flatnonzero(~self.hidden)
                self.reachable[name] = np.zeros(n, dtype=bool)
            self.visible[name] = self._container_rules(self._raw[name], truth.container, open_)
            agent = agents[name]
            reach = self.reachable[name]
            reach[self.hidden] = False
            reach[redo] = self.reach_model.reachable(name, agent.xy, agent.reach, pose, redo)
        self._last_pose[list(self._changed)] = pose[list(self._changed)]
        self._changed.clear()
        self._scene_changed = self._all_dirty = False
        self._view_dirty.clear()
        return results[len(full) + len(partial):]

    def _near_changes(self, eye: np.ndarray, pose: np.ndarray, changed: np.ndarray
                      ) -> np.ndarray:
        """``(N,)`` targets whose line of sight from ``eye`` may pass through a changed body,
        at its old or its new pose (bounding spheres), and the changed bodies themselves."""
        idx = np.flatnonzero(changed)
        if len(idx) == 0:
            return changed.copy()
        half = self.layout.half
        radius = np.linalg.norm(half, axis=1)
        spheres = np.vstack([box_centres(self._last_pose[idx], half[idx]),
                             box_centres(pose[idx], half[idx])])
        sphere_r = np.concatenate([radius[idx], radius[idx]])
        targets = box_centres(pose, half)
        seg = targets - eye  # (N, 3) from the eye to each target
        length2 = np.maximum(np.einsum("ij,ij->i", seg, seg), 1e-12)
        rel = spheres - eye  # (M, 3)
        t = np.clip((seg @ rel.T) / length2[:, None], 0.0, 1.0)  # (N, M)
        closest = eye + t[:, :, None] * seg[:, None, :]
        gap = np.linalg.norm(closest - spheres[None, :, :], axis=2)
        return changed | (gap <= (radius[:, None] + sphere_r[None, :])).any(axis=1)

    def _refresh_soups(self, pose: np.ndarray, open_: np.ndarray) -> None:
        """Rebuild the hot soup of changed bodies, or everything when the hot one grew big."""
        hot_triangles = sum(self.geometry.triangle_count(i, bool(open_[i]))
                            for i in self._hot) if self._hot_dirty else 0
        if (not self.caster.has_cold
                or hot_triangles > self.config.cold_rebuild_fraction * self._cold_triangles):
            everything = range(len(self.layout))
            soup = self.geometry.soup(everything, pose, open_, structure=True)
            self.caster.set_cold(soup, len(self.layout))
            self._cold_triangles = len(soup.faces)
            self._hot.clear()
        elif self._hot_dirty:
            members = sorted(self._hot)
            self.caster.set_hot_bodies(self.geometry.posed(members, pose, open_),
                                       np.array(members, dtype=int))
        self._hot_dirty = False

    def _container_rules(self, seen: np.ndarray, holder: np.ndarray,
                         open_: np.ndarray) -> np.ndarray:
        """Nothing in a closed container is seen; with ``open_container_reveals``, what is in an
        open container is seen when the container is."""
        seen = seen & ~self.hidden
        if self.config.open_container_reveals:
            inside = (holder >= 0) & ~self.hidden
            box = np.maximum(holder, 0)
            for _ in range(len(self.layout)):  # nested open containers, outside in
                reveal = inside & open_[box] & seen[box] & ~seen
                if not reveal.any():
                    break
                seen = seen | reveal
        return seen
