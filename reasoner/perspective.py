"""One human's believed world: the poses she believes objects to have, and the facts that follow.

SPARK's approach (DESIGN.md): keep each human's *believed poses* and compute her facts from them
with the same geometry as the robot's, so her facts are as consistent as the robot's. Furniture is
part of every believed world at its true pose (it does not move); an object is in her world only
once she perceived it, was told about it or had a belief injected, and leaves it when she sees that
it is not where she believed (withdrawal). The decisions of one update (what she perceives, what
she withdraws) are taken by the reasoner, which sees the true scene; this class applies them.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from reasoner.config import GeometryConfig
from reasoner.facts import FactModel, RelationPair
from reasoner.layout import Layout
from reasoner.restorable import (
    ARRAY,
    CONSTANT,
    MAPPING,
    SET,
    STATE,
    Saved,
    restorable,
    restore_state,
    save_state,
    saved_as,
)


@restorable
class BelievedWorld:
    """Believed poses and facts of one human.

    Args:
        name: the human's id.
        layout: the bodies' constants.
        true_pose: the true poses ``(N, 4)`` at the start (furniture is taken from it).
        config: the thresholds.
        furniture_facts: the saved facts of a world holding only the furniture at
            ``true_pose`` (`furniture_only`): every human starts from them, so they are
            computed once.

    What was last written to her graph and what is still to be refreshed or written are part
    of her state: without them, the first update after a restore would write (or skip) other
    subjects than the first time.
    """

    name: str = saved_as(CONSTANT)
    layout: Layout = saved_as(CONSTANT)
    config: GeometryConfig = saved_as(CONSTANT)
    pose: np.ndarray = saved_as(ARRAY)  # (N, 4) her believed poses (furniture: the true ones)
    present: np.ndarray = saved_as(ARRAY)  # (N,) in her world: furniture, believed objects
    known_furniture: np.ndarray = saved_as(ARRAY)  # (N,) furniture she perceived or was told
    model: FactModel = saved_as(STATE)
    written: dict[int, tuple[RelationPair, ...]] = saved_as(MAPPING)
    """Her facts as last written to the knowledge base, by subject."""
    _changed: set[int] = saved_as(SET)  # moved or withdrawn since the last refresh
    _unwritten: set[int] = saved_as(SET)  # facts changed since the last hand-over

    def __init__(self, name: str, layout: Layout, true_pose: np.ndarray, config: GeometryConfig,
                 furniture_facts: Saved) -> None:
        self.name = name
        self.layout = layout
        self.config = config
        self.pose = true_pose.copy()
        self.present = ~layout.is_object
        self.model = FactModel(layout, config)
        restore_state(self.model, furniture_facts)
        self.written = {}
        self.known_furniture = np.zeros(len(layout), dtype=bool)
        self._changed = set()
        self._unwritten = set()

    def believes(self) -> np.ndarray:
        """Indices of the objects she holds a believed pose for."""
        return np.flatnonzero(self.present & self.layout.is_object)

    def differs(self, true_pose: np.ndarray, indices: np.ndarray) -> np.ndarray:
        """``(len(indices),)`` whether her believed pose of each object is not the true one."""
        if len(indices) == 0:
            return np.zeros(0, dtype=bool)
        delta = self.pose[indices, :3] - true_pose[indices, :3]
        yaw = np.angle(np.exp(1j * (self.pose[indices, 3] - true_pose[indices, 3])))
        return (np.linalg.norm(delta, axis=1) > self.config.same_place_m) | (np.abs(yaw) > 0.1)

    def set_pose(self, i: int, pose: np.ndarray, carry: bool = True,
                 keep: Iterable[int] = ()) -> None:
        """She now believes object ``i`` is at ``pose``.

        With ``carry``, what she believes rests on or in it moves along (she saw the box carried
        away, so the marble she believes inside went with it), except the objects in ``keep``
        (those she perceives herself in the same update).
        """
        old = self.pose[i].copy()
        was_present = bool(self.present[i])
        moving = [i]
        if carry and was_present and self.config.carry_contents:
            kept = set(keep)
            moving += [j for j in self.model.dependents(i) if j not in kept]
        if was_present and len(moving) > 1:
            _apply_rigid(self.pose, moving[1:], old, pose)
        self.pose[i] = pose
        self.present[i] = True
        self._changed.update(moving)

    def withdraw(self, i: int) -> None:
        """She no longer knows where object ``i`` is."""
        self.present[i] = False
        self._changed.add(i)

    def refresh(self) -> set[int]:
        """Recompute the facts touched since the last call; the subjects whose facts changed
        (also kept for `take_unwritten`, so a query between two updates loses nothing)."""
        if not self._changed:
            return set()
        changed, self._changed = self._changed, set()
        subjects = self.model.refresh(self.pose, self.present, changed)
        self._unwritten |= subjects
        return subjects

    def take_unwritten(self) -> set[int]:
        """Refresh, then hand over every subject whose facts changed since the last hand-over."""
        self.refresh()
        subjects, self._unwritten = self._unwritten, set()
        return subjects

    def facts(self, i: int) -> tuple[RelationPair, ...]:
        """Her current facts about body ``i``."""
        return self.model.facts[i]


def furniture_only(layout: Layout, true_pose: np.ndarray, config: GeometryConfig) -> Saved:
    """The saved facts of a world that holds the furniture at its true pose and no object:
    where every human's world starts."""
    model = FactModel(layout, config)
    model.refresh(true_pose, ~layout.is_object)
    return save_state(model)


def _apply_rigid(pose: np.ndarray, indices: list[int], old: np.ndarray, new: np.ndarray) -> None:
    """Move ``indices`` by the rigid motion (about z) that takes pose ``old`` to ``new``."""
    turn = new[3] - old[3]
    cos, sin = np.cos(turn), np.sin(turn)
    for j in indices:
        dx, dy = pose[j, 0] - old[0], pose[j, 1] - old[1]
        pose[j, 0] = new[0] + cos * dx - sin * dy
        pose[j, 1] = new[1] + sin * dx + cos * dy
        pose[j, 2] += new[2] - old[2]
        pose[j, 3] += turn
