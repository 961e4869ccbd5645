"""The perception decisions of one update for one human, as pure functions of the geometry.

- *Perceived*: every object she sees or reaches now, every object she moved herself, and every
  object just moved that she saw at the moment it was moved (at the previous update, which the
  caller runs after every event) or that was put on or in something she can see now
  (spec/scenario.md: who perceives an event is whoever, at that moment, can see the object or
  the place it is put; watching the robot take the book away tells her where it went).
- *Withdrawn*: an object she believes to be at a place she can see now (its believed box's
  sample points are in view and not occluded in the true scene) that is not there. A closed
  container hides the place (no evidence either way); an open one she sees into reveals it.
- *Written*: only the subjects whose facts changed since they were last written to her graph.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from reasoner.facts import RelationPair
from reasoner.layout import Layout
from reasoner.perspective import BelievedWorld
from reasoner.relations import Arrangement, Placement, pick_container


@dataclass(frozen=True, eq=False)
class TrueScene:
    """The true world of one update, as every human's perception needs it (``(N,)`` arrays).

    Attributes:
        layout: the bodies' constants.
        pose: ``(N, 4)`` true poses.
        open: containers' lids.
        hidden: bodies inside a closed container, at any depth.
        placement: where every body is truly held.
    """

    layout: Layout
    pose: np.ndarray
    open: np.ndarray
    hidden: np.ndarray
    placement: Placement


@dataclass(frozen=True, eq=False)
class Sighting:
    """What one human perceives with now (``(N,)`` masks over the bodies).

    Attributes:
        visible: what she sees now.
        reachable: what she reaches now.
        seen_before: what she saw at the previous update (None before the first).
    """

    visible: np.ndarray
    reachable: np.ndarray
    seen_before: np.ndarray | None


@dataclass(frozen=True, eq=False)
class BelievedPlaces:
    """The objects she believes to be where they are not, and whether she could see there.

    Attributes:
        index: the objects' body indices ``(K,)``.
        pose: her believed poses of them ``(K, 4)``.
        line_of_sight: whether enough of each believed place is in view and not occluded in
            the true scene ``(K,)``, before the container rules.
    """

    index: np.ndarray
    pose: np.ndarray
    line_of_sight: np.ndarray


def perceived_objects(scene: TrueScene, her: Sighting, moved_by_her: Iterable[int],
                      just_moved: Iterable[int]) -> set[int]:
    """Indices of the objects she perceives now (see the module docstring)."""
    objects = scene.layout.is_object
    visible, held = her.visible, scene.placement
    found = set(np.flatnonzero(objects & (visible | her.reachable)).tolist())
    found |= {i for i in moved_by_her if objects[i]}
    for i in just_moved:
        if her.seen_before is not None and her.seen_before[i]:
            found.add(i)
        elif any(h >= 0 and visible[h] for h in (held.support[i], held.container[i])):
            found.add(i)
    return found


def believed_places_seen(scene: TrueScene, her: Sighting, places: BelievedPlaces,
                         open_reveals: bool) -> np.ndarray:
    """``(K,)`` whether she sees each believed place, after the container rules: a closed
    container hides the place (no evidence either way, even when a line of sight reaches it);
    with ``open_reveals``, an open container she sees reveals it."""
    layout = scene.layout
    if not layout.container.any() or len(places.index) == 0:
        return places.line_of_sight
    everywhere = Arrangement(layout, scene.pose, np.ones(len(layout), dtype=bool))
    holder = pick_container(everywhere, places.index, row_pose=places.pose)
    result = places.line_of_sight.copy()
    for k, c in enumerate(holder.tolist()):
        if c < 0:
            continue
        if not scene.open[c] or scene.hidden[c]:
            result[k] = False  # a closed container hides the place: no evidence either way
        elif open_reveals and her.visible[c]:
            result[k] = True
    return result


def facts_to_write(world: BelievedWorld, layout: Layout, subjects: Iterable[int],
                   told: set[int], withdrawn: set[int]) -> dict[str, list[RelationPair]]:
    """Her facts about ``subjects`` that differ from what her graph holds, marked as written.

    Subjects she was just told about are marked without writing: the knowledge base already
    holds the told facts.
    """
    writes: dict[str, list[RelationPair]] = {}
    for i in told:
        world.written[i] = world.facts(i)
    for i in sorted(set(subjects) - told - withdrawn):
        if layout.is_object[i] and not world.present[i]:
            continue
        if not layout.is_object[i] and not world.known_furniture[i]:
            continue
        facts = world.facts(i)
        if world.written.get(i) != facts:
            writes[layout.names[i]] = list(facts)
            world.written[i] = facts
    return writes
