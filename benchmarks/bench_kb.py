"""Benchmark of the knowledge base's queries: rdflib memory store vs Oxigraph.

Prints one JSON line per case::

    {"name": "divergence", "store": "oxigraph", "objects": 1000, "humans": 5,
     "median_s": ..., "p90_s": ..., "cpu_median_s": ..., "runs": ...}

(``cpu_median_s``: the process's CPU time, less sensitive than the wall time to other work on
a shared machine), then one final line with the speed-ups and the acceptance checks
(divergence for 1000 objects x 5 humans under 10 ms median on the default store, for the
incremental and the fresh query separately; at least 20x faster than rdflib memory at 500
objects).

The data are synthetic and built through the public API only: a generated `Domain` (object
types, tables, rooms, colours), the robot's facts (each object on a table, in a room, next to
another object) and each human's perceived beliefs, of which 10% diverge (the robot moved the
object afterwards) and 2% are withdrawn.

Cases:
- ``divergence``: `KnowledgeBase.divergences()` for all humans, as on a dialogue turn: the
  robot moved one object since the last call (untimed), the KB re-asks about what changed;
- ``divergence_one``: the same for one human;
- ``divergence_full``: ``divergences(fresh=True)``: the whole cross-graph query from scratch
  (the first call, or after an import): on Oxigraph the digest plan of `kb.divergence`, on
  rdflib the comparison of every fact;
- ``match``: "the <colour> <type> on <table>" in a human's view (individual landmark);
- ``match_class``: "the <colour> <type> on a table" (class landmark);
- ``match_subclass_path``: the same as ``match`` by hand with ``rdfs:subClassOf*`` instead
  of the materialised class closure (through `KnowledgeBase.sparql`), to measure the choice;
- ``perceive``: one human perceiving 100 objects of which 10 moved (the reasoner's write path).
- ``long_session`` (`long_session`): one subject of the robot's graph rewritten 20,000 times,
  to a state never seen before each time (the worst case: every rewrite leaves new dead
  entries in Oxigraph, `kb.compaction`) or cycling among six places (a robot watching the same
  room); the lookup of that subject (`KnowledgeBase.facts_about`), a scan of all its quads
  (digest included, through `KnowledgeBase.sparql`) and the divergence from scratch, at the
  start, at the end and at their worst (sampled every 1000 rewrites), without compaction, with
  the default compaction in memory, and on disk (``optimize()``); what the compactions cost
  (``compaction_share``: their time over the time of the rewrites, compactions included).
- ``write_session`` (`write_session`): the write path of a simulated session on 100 objects
  and 3 humans: from one world, each dialogue the robot moves three objects, every human sees
  them, one is told where one is and one withdraws a belief, then the world is reset (facts
  put back, records rewound), as a simulator does; CPU time per write call, with the write
  path's tables (`kb.backend.ox_quads`, the digests of `kb.updates`, the record terms of
  `kb.provenance`, the resolved items) and with every table keeping nothing.
- ``sparql_store`` (`sparql_store`): the cases above on the ``"sparql"`` store against a real
  ``oxigraph serve`` (skipped when the command is missing), beside the embedded store.

Usage: ``python benchmarks/bench_kb.py [--quick] [--case long_session|sparql_store|write_session]``
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.request
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np
from rdflib import OWL, RDF, RDFS, Graph, Literal, Namespace

from kb import Description, KBConfig, KnowledgeBase
from kb.config import CompactionConfig
from ontology.domain import (
    Attribute,
    AttributeValue,
    Domain,
    DomainClass,
    Kind,
    Relation,
    Words,
)
from ontology.vocabulary import BAHIS, ORO

NS = Namespace("http://example.org/bench#")
TYPES = [f"Type{i}" for i in range(10)]
COLOURS = ["red", "brown", "blue", "green", "white", "black", "yellow", "grey"]


def bench_domain() -> Domain:
    """A generated domain: 10 object types, tables, rooms, 8 colours, the core relations."""

    def cls(name: str, kinds: set[Kind], ancestors: set) -> DomainClass:
        words = Words(name.lower())
        return DomainClass(NS[name], name, words, frozenset(kinds), frozenset(ancestors))

    classes = {t: cls(t, {Kind.MOVABLE}, {BAHIS.MovableObject}) for t in TYPES}
    support = {BAHIS.Support, BAHIS.Furniture}
    classes["Table"] = cls("Table", {Kind.SUPPORT, Kind.FURNITURE}, support)
    classes["Room"] = DomainClass(BAHIS.Room, "Room", Words("room"), frozenset({Kind.ROOM}))
    classes["MovableObject"] = DomainClass(
        BAHIS.MovableObject, "MovableObject", Words("thing"), frozenset({Kind.MOVABLE})
    )
    colours = tuple(AttributeValue(NS[c], c, Words(c)) for c in COLOURS)
    attributes = {
        "hasColor": Attribute(ORO.hasColor, "hasColor", Words("colour"), BAHIS.Colour, colours)
    }
    spatial = BAHIS.spatialRelation
    relations = {
        "isOn": Relation(
            ORO.isOn, "isOn", Words("on"), True, False, True, frozenset({ORO.isAt, spatial})
        ),
        "isIn": Relation(
            ORO.isIn, "isIn", Words("in"), False, False, True, frozenset({ORO.isAt, spatial})
        ),
        "isNextTo": Relation(
            ORO.isNextTo, "isNextTo", Words("next to"), False, True, True, frozenset({spatial})
        ),
        "sees": Relation(ORO.sees, "sees", Words("sees"), spatial=False),
    }
    graph = Graph()
    for c in classes.values():
        graph.add((c.iri, RDF.type, OWL.Class))
        graph.add((c.iri, RDFS.label, Literal(c.words.label)))
        for a in c.ancestors:
            graph.add((c.iri, RDFS.subClassOf, a))
    return Domain(str(NS), (), graph, classes, attributes, relations, {})


class World:
    """The synthetic state: where each object truly is, and where each human believes it is."""

    def __init__(self, objects: int, humans: int, rng: np.random.Generator) -> None:
        self.objects = [f"OBJ_{i}" for i in range(objects)]
        self.tables = [f"TABLE_{i}" for i in range(max(2, objects // 10))]
        self.rooms = [f"ROOM_{i}" for i in range(5)]
        self.humans = [f"HUMAN_{i}" for i in range(humans)]
        self.type_of = {o: TYPES[int(rng.integers(len(TYPES)))] for o in self.objects}
        self.colour_of = {o: COLOURS[int(rng.integers(len(COLOURS)))] for o in self.objects}
        self.place: dict[str, int] = {}

    def facts(self, obj: str, table: int) -> list[tuple[str, str]]:
        return [
            ("isOn", self.tables[table]),
            ("isIn", self.rooms[table % len(self.rooms)]),
            ("isNextTo", self.objects[(self.objects.index(obj) + 1) % len(self.objects)]),
        ]


def build(
    store: str | KBConfig, objects: int, humans: int, seed: int = 7
) -> tuple[KnowledgeBase, World]:
    """A knowledge base filled through the public API."""
    rng = np.random.default_rng(seed)
    world = World(objects, humans, rng)
    config = store if isinstance(store, KBConfig) else KBConfig(store=store)
    kb = KnowledgeBase(bench_domain(), config)
    kb.add_robot("ROBOT")
    for h in world.humans:
        kb.add_human(h)
    for t in world.tables:
        kb.add_individual(t, "Table")
    for r in world.rooms:
        kb.add_individual(r, "Room")
    for o in world.objects:
        kb.add_individual(o, world.type_of[o], attributes={"hasColor": world.colour_of[o]})
    place = world.place
    place.update({o: int(rng.integers(len(world.tables))) for o in world.objects})
    seen = {o: world.facts(o, place[o]) for o in world.objects}
    for h in world.humans:
        kb.perceive(h, seen, step=1, cause="looked around")
    moved = rng.choice(objects, size=max(1, objects // 10), replace=False)
    for i in moved:  # the robot moved 10% of the objects while nobody looked
        o = world.objects[int(i)]
        place[o] = (place[o] + 1) % len(world.tables)
    kb.update_robot({o: world.facts(o, place[o]) for o in world.objects}, step=2, cause="moved")
    for h in world.humans:
        for i in rng.choice(objects, size=max(1, objects // 50), replace=False):
            kb.withdraw(h, world.objects[int(i)], step=3, cause="saw the place empty")
    return kb, world


def timed(
    fn: Callable[[], object],
    runs: int,
    setup: Callable[[int], object] | None = None,
    warmup: bool = True,
) -> dict[str, float | int]:
    """Median and 90th percentile of ``fn``'s wall time; ``setup(i)`` runs untimed first."""
    if warmup:  # query texts built, rdflib's parses cached
        if setup is not None:
            setup(-1)
        fn()
    times, cpu = [], []
    for i in range(runs):
        if setup is not None:
            setup(i)
        start, start_cpu = time.perf_counter(), time.process_time()
        fn()
        cpu.append(time.process_time() - start_cpu)
        times.append(time.perf_counter() - start)
    times.sort()
    return {
        "median_s": statistics.median(times),
        "p90_s": times[min(len(times) - 1, int(0.9 * len(times)))],
        "cpu_median_s": statistics.median(cpu),
        "runs": runs,
    }


def subclass_path_query(
    kb: KnowledgeBase, human: str, type_name: str, colour: str, table: str
) -> str:
    """``match`` written by hand with ``rdfs:subClassOf*`` instead of the materialised types."""
    ns = kb.domain.namespace
    return (
        "SELECT DISTINCT ?x WHERE { GRAPH graph:static { "
        f"?x a/rdfs:subClassOf* <{ns}{type_name}> . ?x oro:hasColor <{ns}{colour}> }} "
        f"GRAPH agent:{human} {{ ?x oro:isOn <{ns}{table}> }} }}"
    )


def run_case(
    store: str | KBConfig, objects: int, humans: int, runs: int, out: list[dict]
) -> None:
    """Builds one world and times every case on it."""
    kb, world = build(store, objects, humans)
    store = kb.store
    human = world.humans[0]
    probe = world.objects[0]
    table = world.tables[world.place[probe]]
    colour = {"hasColor": world.colour_of[probe]}
    by_landmark = Description(world.type_of[probe], colour, relations=(("isOn", table),))
    by_class = Description(world.type_of[probe], colour, relations=(("isOn", "Table"),))
    path_query = subclass_path_query(kb, human, world.type_of[probe], world.colour_of[probe], table)
    robot_path = kb.sparql(path_query.replace(f"agent:{human}", "graph:robot"))
    if kb.match(by_landmark) != sorted(r["x"].rsplit("#", 1)[1] for r in robot_path):
        raise RuntimeError("materialised and rdfs:subClassOf* matching disagree")
    sample = world.objects[:100]
    flip = [0]

    def perceive() -> None:
        # one human perceives 100 objects, 10 of which moved since she last looked
        flip[0] += 1
        shift = flip[0] % 2
        facts = {
            o: world.facts(o, (world.place[o] + (shift if i < 10 else 0)) % len(world.tables))
            for i, o in enumerate(sample)
        }
        kb.perceive(human, facts, step=10 + flip[0], cause="bench")

    moves = [0]

    def robot_moves_one(_: int) -> None:
        # a dialogue turn's worth of change: the robot moved one object (untimed)
        moves[0] += 1
        o = world.objects[(7 * moves[0]) % objects]
        world.place[o] = (world.place[o] + 1) % len(world.tables)
        kb.update_robot({o: world.facts(o, world.place[o])}, step=50 + moves[0])

    kb.divergences()
    slow = store == "memory" and objects * humans >= 2500
    cases: list[tuple[str, Callable[[], object], dict]] = [
        ("divergence", kb.divergences, {"runs": runs, "setup": robot_moves_one}),
        ("divergence_one", lambda: kb.divergences(human), {"runs": runs, "setup": robot_moves_one}),
        (
            "divergence_full",
            lambda: kb.divergences(fresh=True),
            {"runs": 1 if slow else runs, "warmup": not slow},
        ),
        ("match", lambda: kb.match(by_landmark, agent=human), {"runs": runs * 3}),
        ("match_class", lambda: kb.match(by_class, agent=human), {"runs": runs * 3}),
        ("match_subclass_path", lambda: kb.sparql(path_query), {"runs": runs * 3}),
        ("perceive", perceive, {"runs": runs}),
    ]
    for name, fn, options in cases:
        row = {"name": name, "store": store, "objects": objects, "humans": humans}
        row.update(timed(fn, **options))
        out.append(row)
        print(json.dumps(row), flush=True)
    kb.close()


def median_us(fn: Callable[[], object], runs: int) -> float:
    """The median wall time of ``fn`` in microseconds."""
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return round(statistics.median(times) * 1e6, 1)


def long_session(
    strategy: str, workload: str, objects: int, rewrites: int, samples: int, directory: Path
) -> dict:
    """One subject rewritten ``rewrites`` times (see the module docstring); one JSON row.

    Strategies: ``none`` (Oxigraph in memory, never compacted), ``memory`` (in memory, the
    default `CompactionConfig`), ``disk`` (on disk, the default compaction: ``optimize()``).
    """
    compaction = None if strategy == "none" else CompactionConfig()
    path = directory / f"{strategy}-{workload}" if strategy == "disk" else None
    kb, world = build(KBConfig(path=path, compaction=compaction), objects, 1)
    subject = world.objects[0]
    tables, others = world.tables, world.objects[1:]
    places = [(tables[t], others[t]) for t in range(6)]
    scan = f"SELECT ?p ?o WHERE {{ GRAPH graph:robot {{ ex:{subject} ?p ?o }} }}"

    def state(i: int) -> list[tuple[str, str]]:
        if workload == "cycling":
            table, neighbour = places[i % len(places)]
        else:  # (table, neighbour) never repeats within len(tables) * len(others) rewrites
            table, neighbour = tables[i % len(tables)], others[(i // len(tables)) % len(others)]
        return [("isOn", table), ("isNextTo", neighbour)]

    def measure(runs: int) -> dict[str, float]:
        return {
            "lookup": median_us(lambda: kb.facts_about(None, subject), runs),
            "scan": median_us(lambda: kb.sparql(scan), runs),
            "divergence_fresh": median_us(lambda: kb.divergences(fresh=True), 5),
        }

    start = measure(samples)
    worst = dict(start)
    writing = 0.0
    for i in range(1, rewrites + 1):
        begin = time.perf_counter()
        kb.update_robot({subject: state(i)}, step=i)
        writing += time.perf_counter() - begin
        # often enough to see every phase between two compactions (3 deletions a rewrite:
        # one every 500 rewrites of the subject)
        if i % 250 == 0:
            worst = {k: max(v, worst[k]) for k, v in measure(samples // 3).items()}
    end = measure(samples)
    # the store's own bookkeeping (not part of the KB's API): what compacting cost
    stats = getattr(kb._backend, "compaction", None)
    row: dict = {"name": "long_session", "strategy": strategy, "workload": workload,
                 "objects": objects, "quads": len(kb.quads()), "rewrites": rewrites}
    for key in start:
        row[f"{key}_start_us"] = start[key]
        row[f"{key}_end_us"] = end[key]
        row[f"{key}_max_us"] = worst[key]
    row["rewrites_s"] = round(writing, 2)
    row["compactions"] = stats.compactions if stats else 0
    row["compaction_s"] = round(stats.seconds, 3) if stats else 0.0
    row["compaction_share"] = round(row["compaction_s"] / writing, 3)
    kb.close()
    return row


class _Forgetful(dict):
    """A table that keeps nothing: every lookup misses, as if the table were not there."""

    def __setitem__(self, key: object, value: object) -> None:
        pass


WRITE_TABLES = (("kb.backend", "_QUADS"), ("kb.backend", "_TERMS"), ("kb.updates", "_DIGESTS"),
                ("kb.updates", "_TERMS"), ("kb.provenance", "_NODES"),
                ("kb.provenance", "_STEPS"), ("kb.provenance", "_CAUSES"))


def write_session(remember: bool, objects: int, humans: int, dialogues: int) -> dict:
    """The write path of a simulated session (see the module docstring); one JSON row.

    ``remember`` False swaps every table of the write path (`WRITE_TABLES`, and the knowledge
    base's resolved items) for one that keeps nothing: the same writes, everything worked out
    each time."""
    import importlib

    saved = {}
    for module, name in WRITE_TABLES:
        table = getattr(importlib.import_module(module), name, None)
        if table is None:  # an older checkout (run with its code to compare): no such table
            continue
        saved[(module, name)] = table
        table.clear()
        if not remember:
            setattr(importlib.import_module(module), name, _Forgetful())
    try:
        kb, world = build("oxigraph", objects, humans)
        if not remember:
            kb._resolved = _Forgetful()  # noqa: SLF001 - the benchmark's switch
        rng = np.random.default_rng(11)
        tables = len(world.tables)
        start = {o: world.facts(o, world.place[o]) for o in world.objects}
        mark = kb.provenance_mark()
        cpu, calls = 0.0, 0
        for dialogue in range(dialogues):
            picked = [world.objects[int(i)] for i in rng.choice(objects, size=3, replace=False)]
            moved = {o: world.facts(o, (world.place[o] + 1 + dialogue % 2) % tables)
                     for o in picked}
            begin = time.process_time()
            kb.update_robot(moved, step=10, cause="the robot moved them")
            for h in world.humans:
                kb.perceive(h, moved, step=11, cause="she saw them")
            kb.inform(world.humans[0], picked[0], step=12, cause="the robot said so")
            kb.withdraw(world.humans[-1], picked[1], step=13, cause="not there")
            kb.update_robot({o: start[o] for o in picked}, step=14, cause="reset")
            for h in world.humans:
                kb.inject(h, {o: start[o] for o in picked}, step=14, cause="reset")
            kb.rewind_provenance(mark)
            cpu += time.process_time() - begin
            calls += 4 + 2 * len(world.humans)
        kb.close()
    finally:
        for (module, name), table in saved.items():
            setattr(importlib.import_module(module), name, table)
    return {"name": "write_session", "tables": remember, "objects": objects, "humans": humans,
            "dialogues": dialogues, "write_calls": calls,
            "cpu_ms_per_write": round(cpu / calls * 1e3, 4)}


def run_write_session(quick: bool) -> list[dict]:
    """Both variants, interleaved (each three times), so that they see the same load."""
    rows = []
    for _ in range(3):
        for remember in (True, False):
            row = write_session(remember, 100, 3, 100 if quick else 400)
            rows.append(row)
            print(json.dumps(row), flush=True)
    return rows


def write_session_summary(rows: list[dict]) -> dict:
    best = {flag: min(r["cpu_ms_per_write"] for r in rows if r["tables"] is flag)
            for flag in (True, False)}
    return {"name": "write_session_summary", "cpu_ms_per_write": best[True],
            "without_tables_cpu_ms_per_write": best[False],
            "speedup": round(best[False] / best[True], 2)}


def run_long_session(quick: bool) -> list[dict]:
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for workload in ("new_states", "cycling"):
            for strategy in ("none", "memory", "disk"):
                if quick and strategy == "disk":
                    continue
                row = long_session(strategy, workload, objects=1000, rewrites=20_000,
                                   samples=100 if quick else 300, directory=Path(tmp))
                rows.append(row)
                print(json.dumps(row), flush=True)
    return rows


@contextmanager
def oxigraph_server() -> Iterator[str | None]:
    """``oxigraph serve`` in memory on a free loopback port; None when it is not installed."""
    import socket

    beside = Path(sys.executable).parent / "oxigraph"
    command = shutil.which("oxigraph") or (str(beside) if beside.is_file() else None)
    if command is None:
        yield None
        return
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    server = subprocess.Popen([command, "serve", "--bind", f"127.0.0.1:{port}"],
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        assert server.stdout is not None
        server.stdout.readline()  # "Listening for requests at ..."
        yield f"http://127.0.0.1:{port}"
    finally:
        server.terminate()
        server.wait()


def run_sparql_store(quick: bool) -> list[dict]:
    """The cases on the ``"sparql"`` store (a real server, loopback HTTP) beside the embedded
    Oxigraph store, on the same worlds."""
    rows: list[dict] = []
    grid = [(50, 1), (500, 5)] if quick else [(50, 1), (500, 5), (1000, 5)]
    with oxigraph_server() as url:
        if url is None:
            print(json.dumps({"name": "sparql_store", "skipped": "no oxigraph command"}))
            return rows
        for objects, humans in grid:
            run_case("oxigraph", objects, humans, 15, rows)
            run_case(KBConfig(store="sparql", url=url), objects, humans, 15, rows)
            request = urllib.request.Request(f"{url}/update", data=b"DROP ALL", headers={
                "Content-Type": "application/sparql-update"})
            urllib.request.urlopen(request, timeout=30).close()  # the next world starts empty
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small sizes and few runs (CI)")
    parser.add_argument("--case", choices=["long_session", "sparql_store", "write_session"],
                        help="only this case (the default runs the store comparison)")
    args = parser.parse_args(argv)
    if args.case == "long_session":
        print(json.dumps(long_session_summary(run_long_session(args.quick))), flush=True)
        return 0
    if args.case == "write_session":
        print(json.dumps(write_session_summary(run_write_session(args.quick))), flush=True)
        return 0
    if args.case == "sparql_store":
        print(json.dumps(sparql_summary(run_sparql_store(args.quick))), flush=True)
        return 0
    if args.quick:
        grid = [(50, 1), (50, 5), (500, 1), (500, 5), (1000, 5)]
    else:
        grid = [(50, 1), (50, 5), (500, 1), (500, 5), (1000, 5), (5000, 1), (5000, 5)]
    rows: list[dict] = []
    for objects, humans in grid:
        for store in ("memory", "oxigraph"):
            if args.quick and store == "memory" and objects > 500:
                continue  # rdflib takes ~15 s per full divergence query there
            if store == "memory":
                runs = 3 if objects >= 5000 else (5 if objects >= 500 else 15)
                if args.quick:
                    runs = 2 if objects >= 500 else 5
            else:
                runs = 15 if args.quick else 50
            run_case(store, objects, humans, runs, rows)
    print(json.dumps(summary(rows)), flush=True)
    return 0


def long_session_summary(rows: list[dict]) -> dict:
    """Whether the default (in memory, compacted) keeps the lookups within 2x of the start."""
    checks = {}
    for row in rows:
        if row["strategy"] == "memory":
            for key in ("lookup", "scan"):
                ratio = row[f"{key}_max_us"] / row[f"{key}_start_us"]
                checks[f"{row['workload']}_{key}_max_over_start"] = round(ratio, 2)
    return {"name": "long_session_summary", **checks,
            "within_2x": all(v <= 2.0 for v in checks.values())}


def sparql_summary(rows: list[dict]) -> dict:
    """Medians of the sparql store over the embedded one, per case and size."""
    medians = {(r["name"], r["store"], r["objects"], r["humans"]): r["median_s"] for r in rows}
    return {
        "name": "sparql_store_summary",
        "sparql_over_embedded": {
            f"{name}@{objects}x{humans}": round(median / medians[(name, "oxigraph", objects,
                                                                   humans)], 1)
            for (name, store, objects, humans), median in medians.items() if store == "sparql"
        },
    }


def summary(rows: list[dict]) -> dict:
    """Speed-ups of Oxigraph over rdflib memory, and the acceptance checks."""
    medians = {(r["name"], r["store"], r["objects"], r["humans"]): r["median_s"] for r in rows}
    speedups = {}
    for (name, store, objects, humans), median in medians.items():
        if store == "oxigraph" and (name, "memory", objects, humans) in medians:
            speedups[f"{name}@{objects}x{humans}"] = round(
                medians[(name, "memory", objects, humans)] / median, 1
            )
    cpu = {(r["name"], r["store"], r["objects"], r["humans"]): r["cpu_median_s"] for r in rows}
    default = KBConfig().store
    turn = medians.get(("divergence", default, 1000, 5))
    full = medians.get(("divergence_full", default, 1000, 5))
    full_at500 = [speedups.get(f"divergence_full@500x{h}") for h in (1, 5)]
    return {
        "name": "summary",
        "default_store": default,
        "oxigraph_speedup_over_memory": speedups,
        "divergence_1000x5_median_s": turn,
        "divergence_1000x5_under_10ms": turn is not None and turn < 0.010,
        "divergence_full_1000x5_median_s": full,
        "divergence_full_1000x5_cpu_median_s": cpu.get(("divergence_full", default, 1000, 5)),
        "divergence_full_1000x5_under_10ms": full is not None and full < 0.010,
        "divergence_full_500_speedup_at_least_20x": all(
            s is not None and s >= 20 for s in full_at500
        ),
    }


if __name__ == "__main__":
    raise SystemExit(main())
