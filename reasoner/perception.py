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

import numpy as np

from reasoner.facts import Fact
from reasoner.layout import Layout
from reasoner.perspective import BelievedWorld
from reasoner.relations import container_matrix


def perceived_objects(layout: Layout, visible: np.ndarray, reachable: np.ndarray,
                      moved_by_her: Iterable[int], just_moved: Iterable[int],
                      seen_before: np.ndarray | None, support: np.ndarray,
                      container: np.ndarray) -> set[int]:
    """Indices of the objects she perceives now (see the module docstring).

    ``seen_before`` is what she saw at the previous update (None before the first).
    """
    objects = layout.is_object
    found = set(np.flatnonzero(objects & (visible | reachable)).tolist())
    found |= {i for i in moved_by_her if objects[i]}
    for i in just_moved:
        if seen_before is not None and seen_before[i]:
            found.add(i)
        elif any(h >= 0 and visible[h] for h in (support[i], container[i])):
            found.add(i)
    return found


def believed_places_seen(layout: Layout, true_pose: np.ndarray, open_: np.ndarray,
                         hidden: np.ndarray, visible: np.ndarray, believed_pose: np.ndarray,
                         candidates: np.ndarray, seen: np.ndarray,
                         open_reveals: bool) -> np.ndarray:
    """Whether she sees each candidate's believed place, after the container rules.

    Args:
        believed_pose: her believed poses ``(len(candidates), 4)``.
        seen: the line-of-sight result for those places.
    """
    boxes = np.flatnonzero(layout.container)
    if len(boxes) == 0 or len(candidates) == 0:
        return seen
    inside = container_matrix(layout, true_pose, np.ones(len(layout), dtype=bool), candidates,
                              boxes, row_pose=believed_pose)
    volume = np.where(inside, layout.volume[boxes][None, :], np.inf)
    holder = np.where(inside.any(axis=1), boxes[volume.argmin(axis=1)], -1)
    result = seen.copy()
    for k, c in enumerate(holder.tolist()):
        if c < 0:
            continue
        if not open_[c] or hidden[c]:
            result[k] = False  # a closed container hides the place: no evidence either way
        elif open_reveals and visible[c]:
            result[k] = True
    return result


def facts_to_write(world: BelievedWorld, layout: Layout, subjects: Iterable[int],
                   told: set[int], withdrawn: set[int]) -> dict[str, list[Fact]]:
    """Her facts about ``subjects`` that differ from what her graph holds, marked as written.

    Subjects she was just told about are marked without writing: the knowledge base already
    holds the told facts.
    """
    writes: dict[str, list[Fact]] = {}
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
