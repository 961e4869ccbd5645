"""A file with thousands of bad references is checked in time linear in its size: every
reference is reported, and the cost of each does not grow with the ids declared before it."""

from __future__ import annotations

import time
from pathlib import Path

from scenarios import validate_scenario

N = 2000


def _scenario(bad: bool) -> str:
    """N tables and N books; with ``bad``, every table names a misspelt room (each after a new
    declaration) and every book a different unknown table."""
    rows = ["ontology: flat", "rooms:", "  - {id: KITCHEN, min: [0, 0], max: [50, 40]}",
            "furniture:"]
    for i in range(N):
        x, y = 0.5 + (i % 40) * 1.2, 0.5 + (i // 40) * 0.7
        room = "KITCHN" if bad else "KITCHEN"
        rows.append(f"  - {{id: TABLE_{i:05d}, type: Table, room: {room}, position: [{x:.1f}, "
                    f"{y:.1f}], shape: {{box: [1, 0.5, 0.7]}}}}")
    rows.append("objects:")
    for i in range(N):
        support = f"SHELF_{i:05d}" if bad else f"TABLE_{i:05d}"
        rows.append(f"  - {{id: BOOK_{i:05d}, type: Book, on: {support}}}")
    rows += ["agents:", "  robot: {id: ROBOT, position: [49.5, 39.5]}"]
    return "\n".join(rows) + "\n"


def _timed(path: Path) -> tuple[float, list[str]]:
    start = time.perf_counter()
    found = [str(p) for p in validate_scenario(path)]
    return time.perf_counter() - start, found


def test_thousands_of_bad_references_cost_no_more_than_good_ones(tmp_path: Path):
    good, bad = tmp_path / "good.yaml", tmp_path / "bad.yaml"
    good.write_text(_scenario(bad=False), encoding="utf-8")
    bad.write_text(_scenario(bad=True), encoding="utf-8")
    validate_scenario(good)  # the ontology parsed and cached for both
    good_time, good_problems = _timed(good)
    bad_time, bad_problems = _timed(bad)
    assert good_problems == []
    # when it was quadratic, the bad file took 40 times as long as the good one (4 s vs 164 s)
    assert bad_time < 2 * good_time + 5, (bad_time, good_time)
    assert len(bad_problems) == 2 * N
    assert bad_problems[0].endswith("furniture[0].room: unknown room 'KITCHN' (did you mean "
                                    "KITCHEN?)")
    assert bad_problems[N].endswith("objects[0].on: unknown furniture 'SHELF_00000' (did you "
                                    "mean TABLE_00000?)")
    # past the suggestion budget, still reported, without comparing it with every table
    assert bad_problems[-1].endswith(f"objects[{N - 1}].on: unknown furniture "
                                     f"'SHELF_{N - 1:05d}'")
