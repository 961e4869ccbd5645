"""Generated kitchen scenarios of any size, for the world-build benchmark (bench_perception.py).

A grid of kitchens (6 m x 5 m each, a door in every wall shared by two of them), each with four
counters along its long walls holding cups and bowls, a dining table with plates, a closed
cupboard and an open drawer with one thing each; the humans spread over the kitchens, each
facing into hers; the robot in the first. Everything is a class of the bundled ``kitchen``
ontology (ontology/data/kitchen.ttl), so the file loads with `scenarios.load_scenario` like any
hand-written scenario (spec/scenario.md).

>>> text = kitchen_scenario(objects=120, humans=2)
>>> text.count("type: KitchenRoom"), text.count(", on: ") + text.count(", in: ")
(2, 120)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

OBJECTS_PER_ROOM = 100
ROOM_SIZE = (6.0, 5.0)
MATERIALS = ("glass", "steel", "ceramic", "plastic")


@dataclass(frozen=True)
class _Slot:
    """Where one object of a room goes: ``on`` a support at an offset, or ``in`` a container."""

    relation: str
    furniture: str
    cls: str
    offset: tuple[float, float] | None = None


def _slots(room: str) -> list[_Slot]:
    """A room's places for objects, filled in this order (counters first, then the table)."""
    slots = [_Slot("in", f"{room}_CUPBOARD", "Bowl"), _Slot("in", f"{room}_DRAWER", "Cup")]
    for counter in range(4):
        for row in range(11):  # 2 x 11 on a 0.6 m x 2.0 m top
            for col in range(2):
                cls = "Cup" if (row + col) % 2 == 0 else "Bowl"
                slots.append(_Slot("on", f"{room}_COUNTER_{counter}", cls,
                                   (-0.14 + 0.28 * col, -0.9 + 0.18 * row)))
    for row in range(3):  # 4 x 3 plates on the 1.2 m x 0.8 m table
        for col in range(4):
            slots.append(_Slot("on", f"{room}_TABLE", "Plate",
                               (-0.42 + 0.28 * col, -0.26 + 0.26 * row)))
    return slots


def kitchen_scenario(objects: int, humans: int, name: str = "kitchens") -> str:
    """The YAML text of a scenario with ``objects`` movable things and ``humans`` humans.

    Rooms hold up to 100 objects each (`OBJECTS_PER_ROOM`), so the place grows with the count
    (10,000 objects: 100 kitchens, a 10 x 10 grid) and every human sees about the same.
    """
    rooms = max(1, math.ceil(objects / OBJECTS_PER_ROOM))
    columns = math.ceil(math.sqrt(rooms))
    width, depth = ROOM_SIZE
    origin = {}
    lines = [f"name: {name}", "ontology: kitchen", "", "shapes:",
             "  Cup: {cylinder: {radius: 0.04, height: 0.1}}",
             "  Bowl: {cylinder: {radius: 0.08, height: 0.07}}",
             "  Plate: {cylinder: {radius: 0.12, height: 0.02}}", "", "rooms:"]
    for r in range(rooms):
        x0, y0 = width * (r % columns), depth * (r // columns)
        origin[r] = (x0, y0)
        lines.append(f"  - {{id: K{r:03d}, type: KitchenRoom, min: [{x0:g}, {y0:g}], "
                     f"max: [{x0 + width:g}, {y0 + depth:g}]}}")
    lines += ["", "doors:"]
    for r in range(rooms):
        x0, y0 = origin[r]
        east, north = r + 1, r + columns
        if r % columns < columns - 1 and east < rooms:
            lines.append(f"  - {{between: [K{r:03d}, K{east:03d}], at: [{x0 + width:g}, "
                         f"{y0 + 1.0:g}], width: 0.9}}")
        if north < rooms:
            lines.append(f"  - {{between: [K{r:03d}, K{north:03d}], at: [{x0 + 3.0:g}, "
                         f"{y0 + depth:g}], width: 0.9}}")
    if lines[-1] == "doors:":
        lines[-1] = "doors: []"
    lines += ["", "furniture:"]
    for r in range(rooms):
        x0, y0 = origin[r]
        room = f"K{r:03d}"
        counters = ((0.4, 1.4), (0.4, 3.6), (5.6, 1.4), (5.6, 3.6))
        for c, (dx, dy) in enumerate(counters):
            lines.append(f"  - {{id: {room}_COUNTER_{c}, type: Counter, room: {room}, "
                         f"position: [{x0 + dx:g}, {y0 + dy:g}], shape: {{box: [0.6, 2.0, 0.9]}}}}")
        lines.append(f"  - {{id: {room}_TABLE, type: DiningTable, room: {room}, "
                     f"position: [{x0 + 3.0:g}, {y0 + 2.5:g}], shape: {{box: [1.2, 0.8, 0.75]}}}}")
        lines.append(f"  - {{id: {room}_CUPBOARD, type: Cupboard, room: {room}, "
                     f"position: [{x0 + 2.0:g}, {y0 + 4.75:g}], shape: {{box: [1.0, 0.4, 1.0]}}, "
                     f"container: {{open: false}}}}")
        lines.append(f"  - {{id: {room}_DRAWER, type: Drawer, room: {room}, "
                     f"position: [{x0 + 4.0:g}, {y0 + 4.75:g}], shape: {{box: [0.6, 0.4, 0.7]}}, "
                     f"container: {{open: true}}}}")
    lines += ["", "objects:"]
    count = 0
    for r in range(rooms):
        for slot in _slots(f"K{r:03d}")[:min(OBJECTS_PER_ROOM, objects - count)]:
            material = MATERIALS[count % len(MATERIALS)]
            where = f"{slot.relation}: {slot.furniture}"
            if slot.offset is not None:
                where += f", offset: [{slot.offset[0]:g}, {slot.offset[1]:g}]"
            lines.append(f"  - {{id: {slot.cls.upper()}_{count:05d}, type: {slot.cls}, {where}, "
                         f"material: {material}}}")
            count += 1
    x0, y0 = origin[0]
    lines += ["", "agents:", f"  robot: {{id: ROBOT, position: [{x0 + 3.0:g}, {y0 + 1.0:g}], "
              "yaw_deg: 90}", "  humans:"]
    for h in range(humans):
        x0, y0 = origin[h * rooms // humans]
        lines.append(f"    - {{id: H{h:03d}, position: [{x0 + 2.0 + 0.2 * (h % 5):g}, "
                     f"{y0 + 0.8:g}], yaw_deg: 90}}")
    return "\n".join(lines) + "\n"
