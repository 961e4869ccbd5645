"""Benchmark of a full perception update: true facts + perspective taking for every agent.

Prints one JSON line per case::

    {"name": "perception_update", "backend": "embree", "objects": 100, "humans": 3,
     "median_s": ..., "p90_s": ..., "runs": ..., "cpu_median_s": ..., "rays_median": ...,
     "writes_median": ...}

(``median_s``/``p90_s`` are wall times; ``cpu_median_s`` is this process's CPU time, which a
loaded machine disturbs less.)

then one final line with the acceptance check (100 objects and 3 humans at most 2 ms median with
embree, wall time; ``cpu_median_s`` beside it).

The place: three rooms side by side (6 m x 5 m each) with doors, in each four tables, a tall
shelf, a closed and an open box; N objects spread over their tops and into the boxes; three
humans and the robot; a real `KnowledgeBase` (its default store) receives every write.

Cases (for each backend and size):
- ``perception_first_update``: the first update, which writes everything (one run);
- ``perception_update``: between two updates every human walks a little (sometimes to another
  room) and looks at a piece of furniture, and the robot moves one object: the update recomputes
  visibility for every agent, the moved object's facts, and writes what each human now perceives
  or withdraws;
- ``perception_update_humans_only``: the same without the moved object;
- ``perception_update_no_change``: an update after which nothing moved (the quiet path).

The pure-Python backend (trimesh's ``ray_triangle``) is 100-1000x slower: its first update is
only timed up to 100 objects (10 with ``--quick``); beyond, the state is built with embree and
the backend switched (`GeometricReasoner.set_ray_backend`) before the timed updates.

- ``perception_restore``: `GeometricReasoner.restore` of a snapshot taken before the timed
  updates, after an update (``after_update``) and again at once (``nothing_moved``): the world
  reset a simulation makes before every dialogue.

Then the world build at scale, each run in a fresh process so that its peak RSS is the build's::

    {"name": "world_build", "objects": 10000, "humans": 10, "yaml_parser": "libyaml",
     "wall_s": ..., "load_s": ..., "situation_s": ..., "peak_rss_mb": ..., "meets_target": ...}

A generated kitchen scenario (kitchens.py: 100 objects a kitchen) is written to a file, then
timed from the file to a `Situation` after its first perception: `load_scenario` (YAML with
lines, validation) and `Situation` (knowledge base, reasoner, first update). ``wall_s`` is the
median over runs, ``peak_rss_mb`` the largest (imports included: ``imports_rss_mb`` is what the
process held before the build). 100, 1,000 and 10,000 objects show that it grows linearly; the
target (10,000 objects x 10 humans under 10 s and 600 MB) is checked on libyaml's YAML, and the
pure-Python YAML composer is timed beside it.

Usage: ``python benchmarks/bench_perception.py [--quick]`` (``--quick``: 10 and 100 objects,
fewer runs, one world build per size).
"""

from __future__ import annotations

import argparse
import json
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml
from kitchens import kitchen_scenario

from kb import KnowledgeBase
from ontology import load_domain
from ontology.domain import Domain
from reasoner import (
    AgentSpec,
    BodySpec,
    DoorSpec,
    GeometricReasoner,
    GeometryConfig,
    RoomSpec,
    SceneSpec,
    Shape,
    embree_available,
)

ROOMS = (("KITCHEN", "Kitchen"), ("LIVING_ROOM", "LivingRoom"), ("BEDROOM", "Bedroom"))
TYPES = ("Book", "Mug", "Ball", "Bottle")
SHAPES = {
    "Book": Shape.box((0.2, 0.15, 0.04)),
    "Mug": Shape.cylinder(0.04, 0.1),
    "Ball": Shape.box((0.06, 0.06, 0.06)),
    "Bottle": Shape.cylinder(0.035, 0.25),
}
HUMANS = ("ALICE", "BOB", "CAROL")


def place(objects: int) -> tuple[SceneSpec, dict[str, str]]:
    """The three-room scene and the ontology class of every body."""
    rooms, bodies, classes = [], [], {}
    for k, (room, cls) in enumerate(ROOMS):
        x0 = 6.0 * k
        rooms.append(RoomSpec(room, (x0, 0.0), (x0 + 6.0, 5.0), 2.5))
        classes[room] = cls
        for t, (dx, dy) in enumerate(((1.5, 1.2), (4.5, 1.2), (1.5, 3.8), (4.5, 3.8))):
            name = f"{room}_TABLE_{t}"
            bodies.append(BodySpec(name, "furniture", Shape.box((1.2, 0.8, 0.75)),
                                   (x0 + dx, dy, 0.0), room=room))
            classes[name] = "Table"
        bodies.append(BodySpec(f"{room}_SHELF", "furniture", Shape.box((0.4, 1.2, 1.8)),
                               (x0 + 3.0, 2.5, 0.0), room=room))
        classes[f"{room}_SHELF"] = "Shelf"
        for b, (dx, is_open) in enumerate(((0.5, False), (5.5, True))):
            name = f"{room}_BOX_{b}"
            bodies.append(BodySpec(name, "furniture", Shape.box((0.5, 0.5, 0.4)),
                                   (x0 + dx, 2.5, 0.0), room=room, container_open=is_open))
            classes[name] = "Box"
    for i in range(objects):
        cls = TYPES[i % len(TYPES)]
        name = f"OBJ_{i:04d}"
        bodies.append(BodySpec(name, "object", SHAPES[cls]))
        classes[name] = cls
    doors = [DoorSpec((ROOMS[k][0], ROOMS[k + 1][0]), (6.0 * (k + 1), 2.5), 1.0)
             for k in range(len(ROOMS) - 1)]
    agents = [AgentSpec("ROBOT", True, (9.0, 0.5), 90.0, head_height=1.2)]
    agents += [AgentSpec(h, False, (3.0 + 6.0 * k, 0.5), 90.0) for k, h in enumerate(HUMANS)]
    return SceneSpec(rooms, doors, bodies, agents), classes


def build(domain: Domain, objects: int, backend: str, rng: np.random.Generator
          ) -> tuple[GeometricReasoner, list[str], list[str]]:
    """A reasoner over a fresh knowledge base, objects placed at random on / in furniture."""
    spec, classes = place(objects)
    kb = KnowledgeBase(domain)
    for name, cls in classes.items():
        kb.add_individual(name, cls)
    kb.add_robot("ROBOT")
    for h in HUMANS:
        kb.add_human(h)
    r = GeometricReasoner(kb, spec, GeometryConfig(ray_backend=backend))
    furniture = [b.name for b in spec.bodies if b.kind == "furniture"]
    names = [b.name for b in spec.bodies if b.kind == "object"]
    for name in names:
        scatter(r, name, furniture, rng)
    return r, furniture, names


def scatter(r: GeometricReasoner, name: str, furniture: list[str],
            rng: np.random.Generator) -> None:
    """Put an object somewhere plausible: on a table or shelf, or in a box."""
    target = furniture[int(rng.integers(len(furniture)))]
    if r.is_open(target) is not None:
        r.place_in(name, target, tuple(rng.uniform(-0.15, 0.15, 2)))
    else:
        r.place_on(name, target, tuple(rng.uniform(-0.4, 0.4, 2) * (0.4 if "SHELF" in target
                                                                    else 1.0)))


def wander(r: GeometricReasoner, furniture: list[str], rng: np.random.Generator) -> None:
    """Every human takes a step (sometimes into another room) and looks at some furniture."""
    for h in HUMANS:
        pose = r.agent_pose(h)
        if rng.random() < 0.2:
            k = int(rng.integers(len(ROOMS)))
            xy = (6.0 * k + rng.uniform(0.5, 5.5), rng.uniform(0.3, 0.6))
        else:
            xy = (float(np.clip(pose.x + rng.uniform(-0.5, 0.5), 0.3, 17.7)),
                  float(np.clip(pose.y + rng.uniform(-0.2, 0.2), 0.3, 0.8)))
        r.move_agent(h, xy)
        room = r.agent_pose(h).room
        mine = [f for f in furniture if room and f.startswith(room)] or furniture
        r.look_at(h, mine[int(rng.integers(len(mine)))])


def timed(r: GeometricReasoner, step: int, cause: str) -> tuple[float, int, int, float]:
    """Wall time, rays, subjects written, and CPU time of one update."""
    start, cpu = time.perf_counter(), time.process_time()
    report = r.update(step, cause)
    elapsed, cpu = time.perf_counter() - start, time.process_time() - cpu
    writes = len(report.robot_changed) + sum(len(v) for v in report.perceived.values())
    writes += sum(len(v) for v in report.withdrawn.values())
    return elapsed, report.rays, writes, cpu


def row(name: str, backend: str, objects: int,
        samples: list[tuple[float, int, int, float]]) -> dict:
    times = sorted(s[0] for s in samples)
    return {
        "name": name, "backend": backend, "objects": objects, "humans": len(HUMANS),
        "median_s": statistics.median(times),
        "p90_s": times[min(len(times) - 1, int(0.9 * len(times)))],
        "runs": len(times),
        "cpu_median_s": statistics.median(s[3] for s in samples),
        "rays_median": statistics.median(s[1] for s in samples),
        "writes_median": statistics.median(s[2] for s in samples),
    }


def bench(domain: Domain, objects: int, backend: str, runs: int, seed: int,
          time_first: bool = True) -> list[dict]:
    """Time the cases; with ``time_first`` False the state (first update, warm-up) is built
    with embree and the backend switched before the timed updates (the pure-Python backend
    takes minutes for a first update of 1000 objects)."""
    rng = np.random.default_rng(seed)
    r, furniture, names = build(domain, objects, backend if time_first else "auto", rng)
    first = [timed(r, 0, "start")]
    step = 1
    moving, humans_only, quiet = [], [], []
    for _ in range(2):  # warm-up: caches, first beliefs
        wander(r, furniture, rng)
        r.update(step, "warm-up")
        step += 1
    if not time_first:  # switch, and let the new backend build its index before timing
        r.set_ray_backend(backend)
        wander(r, furniture, rng)
        r.update(step, "warm-up")
        step += 1
    for _ in range(runs):
        wander(r, furniture, rng)
        scatter(r, names[int(rng.integers(len(names)))], furniture, rng)
        moving.append(timed(r, step, "robot moves an object"))
        step += 1
        quiet.append(timed(r, step, "nothing"))
        step += 1
        wander(r, furniture, rng)
        humans_only.append(timed(r, step, "humans move"))
        step += 1
    rows = [row("perception_first_update", backend, objects, first)] if time_first else []
    rows += [row("perception_update", backend, objects, moving),
            row("perception_update_humans_only", backend, objects, humans_only),
            row("perception_update_no_change", backend, objects, quiet)]
    for item in rows:
        print(json.dumps(item), flush=True)
    return rows


def bench_restore(domain: Domain, objects: int, runs: int, seed: int) -> dict:
    """Time `GeometricReasoner.restore` after an update, and when nothing moved since."""
    rng = np.random.default_rng(seed)
    r, furniture, names = build(domain, objects, "auto", rng)
    r.update(0, "start")
    snapshot = r.snapshot()
    after, unmoved = [], []
    for step in range(1, runs + 1):
        wander(r, furniture, rng)
        scatter(r, names[int(rng.integers(len(names)))], furniture, rng)
        r.update(step, "a dialogue moves things")
        start = time.perf_counter()
        r.restore(snapshot)
        after.append(time.perf_counter() - start)
        start = time.perf_counter()
        r.restore(snapshot)
        unmoved.append(time.perf_counter() - start)
    item = {"name": "perception_restore", "objects": objects, "humans": len(HUMANS),
            "after_update_median_s": statistics.median(after),
            "nothing_moved_median_s": statistics.median(unmoved), "runs": runs}
    print(json.dumps(item), flush=True)
    return item


ACCEPTANCE_MEDIAN_S = 0.002
"""The perception update's target: 100 objects x 3 humans, embree, median wall time."""


@dataclass(frozen=True)
class Target:
    """The world build the issue asks for: 10,000 objects x 10 humans, from the file to the
    first perception in under 10 s and 600 MB."""

    objects: int = 10_000
    humans: int = 10
    wall_s: float = 10.0
    peak_rss_mb: float = 600.0


TARGET = Target()


def build_world(path: Path, yaml_parser: str) -> dict:
    """In this (fresh) process: the scenario file to a `Situation` after its first perception.

    Imports come first and are not timed; the peak RSS is the process's, imports included.
    """
    from scenarios.format.context import LoaderConfig
    from scenarios.world import Situation, load_scenario

    imports_rss = _peak_rss_mb()
    start, cpu = time.perf_counter(), time.process_time()
    scenario = load_scenario(path, config=LoaderConfig(yaml_parser=yaml_parser))
    loaded = time.perf_counter()
    Situation(scenario)
    end = time.perf_counter()
    return {"wall_s": end - start, "cpu_s": time.process_time() - cpu, "load_s": loaded - start,
            "situation_s": end - loaded, "peak_rss_mb": _peak_rss_mb(),
            "imports_rss_mb": imports_rss}


def _peak_rss_mb() -> float:
    """This process's peak resident set size. Linux's VmHWM belongs to the process image, so a
    child started by a big benchmark process does not report its parent's peak (getrusage's
    ru_maxrss carries it across exec); elsewhere, ru_maxrss."""
    status = Path("/proc/self/status")
    if status.exists():
        for line in status.read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024  # kB
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # kB on Linux, B on macOS


def bench_world_build(objects: int, humans: int, yaml_parser: str, runs: int,
                      folder: Path) -> dict:
    """Build the generated kitchens ``runs`` times, each in a fresh process."""
    path = folder / f"kitchens_{objects}_{humans}.yaml"
    if not path.exists():
        path.write_text(kitchen_scenario(objects, humans), encoding="utf-8")
    samples = []
    for _ in range(runs):
        child = subprocess.run(
            [sys.executable, __file__, "--build-world", str(path), "--yaml-parser", yaml_parser],
            check=True, capture_output=True, text=True)
        samples.append(json.loads(child.stdout.strip().splitlines()[-1]))
    item: dict = {"name": "world_build", "objects": objects, "humans": humans,
                  "yaml_parser": yaml_parser, "runs": runs}
    for key in ("wall_s", "cpu_s", "load_s", "situation_s"):
        item[key] = statistics.median(s[key] for s in samples)
    item["median_s"] = item["wall_s"]
    item["peak_rss_mb"] = max(s["peak_rss_mb"] for s in samples)
    item["imports_rss_mb"] = max(s["imports_rss_mb"] for s in samples)
    if (objects, humans) == (TARGET.objects, TARGET.humans):
        item["target"] = {"wall_s": TARGET.wall_s, "peak_rss_mb": TARGET.peak_rss_mb}
        item["meets_target"] = (item["wall_s"] < TARGET.wall_s
                                and item["peak_rss_mb"] < TARGET.peak_rss_mb)
    print(json.dumps(item), flush=True)
    return item


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="10 and 100 objects, fewer runs")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--build-world", type=Path, help=argparse.SUPPRESS)  # a child's work
    parser.add_argument("--yaml-parser", default="auto", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.build_world is not None:
        print(json.dumps(build_world(args.build_world, args.yaml_parser)), flush=True)
        return 0
    domain = load_domain("flat")
    sizes = (10, 100) if args.quick else (10, 100, 1000)
    backends = ["python"]
    if embree_available():
        backends.insert(0, "embree")
    rows: list[dict] = []
    for objects in sizes:
        for backend in backends:
            if backend == "embree":
                runs, time_first = (30 if args.quick else 100), True
            elif args.quick:
                runs, time_first = {10: 3, 100: 1}[objects], objects <= 10
            else:
                runs, time_first = {10: 20, 100: 5, 1000: 1}[objects], objects <= 100
            rows += bench(domain, objects, backend, runs, args.seed,
                          time_first or not embree_available())
    target = next((r for r in rows if r["name"] == "perception_update"
                   and r["backend"] == "embree" and r["objects"] == 100), None)
    summary = {"name": "acceptance", "case": "perception_update, embree, 100 objects, 3 humans",
               "target_median_s": ACCEPTANCE_MEDIAN_S,
               "median_s": target["median_s"] if target else None,
               "cpu_median_s": target["cpu_median_s"] if target else None,
               "ok": bool(target and target["median_s"] <= ACCEPTANCE_MEDIAN_S)}
    print(json.dumps(summary), flush=True)
    bench_restore(domain, 100, 50 if args.quick else 200, args.seed)
    parsers = ["libyaml", "python"] if yaml.__with_libyaml__ else ["python"]
    with tempfile.TemporaryDirectory() as folder:
        for objects in (100, 1_000, TARGET.objects):
            for yaml_parser in parsers:
                bench_world_build(objects, TARGET.humans, yaml_parser,
                                  1 if args.quick else 3, Path(folder))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
