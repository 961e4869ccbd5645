"""Benchmark of one dialogue turn: parse + belief update + summary + policy + mapping + KB
queries + generation, i.e. `DialogueManager.respond`.

Prints one JSON line per case::

    {"name": "turn_ba-hdc", "objects": 12, "median_s": ..., "p99_s": ..., "runs": ...}

for the bundled flat (12 objects, its false-belief situation) and for a generated
flat with 200 objects, for each handcrafted policy and for both pooled (``turn``). Each
dialogue starts afresh (`DialogueManager.start` re-reads the knowledge base), so the figures
include the KB queries of a dialogue's first turns, not only warm caches. The false beliefs are
injected again after every dialogue (BA-HDC tells the user the truth).

The scripted turns are clean (one reading each). The ``simulated_*`` lines time the turns the
manager gets in ``bahis simulate`` on the bundled flat scenario: the simulated users' acts
through the error channel, N-best lists of up to five readings (`scenarios.simulation.runner`),
which is where the belief update works hardest; they add ``ms_per_dialogue`` (the manager's time per
dialogue, greeting included) and ``full_gcs`` (full collections of the garbage collector
during the case: each pauses the whole process for tens of ms and lands in some turn's p99).

``--clock cpu`` times with `time.process_time` (the CPU time of this process), less noisy on
a shared machine than the default wall clock. Exit code 1 when the flat misses the targets
(median < 10 ms, p99 < 50 ms per turn), scripted or simulated.

Usage: ``python benchmarks/bench_dialogue.py [--quick] [--clock wall|cpu]``
"""

from __future__ import annotations

import argparse
import gc
import json
import statistics
import sys
import time
from collections.abc import Callable

from his import DialogueConfig, DialogueManager, make_policy
from kb import KnowledgeBase
from ontology import load_domain

ROOMS = {
    "KITCHEN_TABLE": "KITCHEN", "KITCHEN_COUNTER": "KITCHEN", "KITCHEN_CUPBOARD": "KITCHEN",
    "LIVING_ROOM_TABLE": "LIVING_ROOM", "SHELF": "LIVING_ROOM", "TOY_BOX": "BEDROOM",
    "BEDSIDE_TABLE": "BEDROOM", "BED": "BEDROOM",
}
FLAT_PLACES = {
    "BROWN_BOOK": "KITCHEN_TABLE", "RED_BOOK": "BEDSIDE_TABLE", "BLUE_BOOK": "SHELF",
    "GREEN_BOOK": "LIVING_ROOM_TABLE", "RED_MUG": "KITCHEN_COUNTER", "BLUE_MUG": "KITCHEN_TABLE",
    "WHITE_MUG": "KITCHEN_COUNTER", "GREEN_BOTTLE": "KITCHEN_COUNTER",
    "BLUE_BOTTLE": "LIVING_ROOM_TABLE", "RED_BALL": "BED", "YELLOW_BALL": "BED",
    "BLUE_BALL": "SHELF",
}
FLAT_SCRIPTS = [
    ["bring me the book on my bedside table", "no, the brown one", "ok, bring it to me"],
    ["bring me a book", "the green one", "yes"],
    ["move the white mug", "to the shelf", "yes"],
    ["bring me the ball", "the yellow one", "yes"],
    ["asdf qwerty", "bring me the blue bottle", "no", "the green bottle", "yes"],
    ["where is the blue book?", "bring it to me", "yes"],
    ["bring me the mug on the kitchen table", "yes"],
    ["bring me that @RED_MUG", "yes"],
]
BIG_SCRIPTS = [
    ["bring me the red book on the bed", "no", "the one on the kitchen table", "yes"],
    ["bring me a mug", "the blue one", "the one on the shelf", "yes", "yes"],
    ["move the green ball to the shelf", "yes"],
    ["fetch the white bottle from the counter", "yes"],
]


def _located(name: str, support: str) -> list[tuple[str, str]]:
    return [("isOn", support), ("isIn", ROOMS[support])]


def flat_world() -> tuple[KnowledgeBase, dict]:
    """The flat with the swapped books; returns the KB and the false beliefs to re-inject."""
    kb = KnowledgeBase(load_domain("flat"))
    kb.add_robot("ROBOT")
    kb.add_human("ALICE")
    facts = {n: [("isIn", r)] for n, r in ROOMS.items()}
    objects = {n: _located(n, s) for n, s in FLAT_PLACES.items()}
    kb.update_robot({**facts, **objects}, step=2, cause="setup")
    kb.perceive("ALICE", objects, step=1, cause="she looked around")
    beliefs = {"BROWN_BOOK": _located("BROWN_BOOK", "BEDSIDE_TABLE"),
               "RED_BOOK": _located("RED_BOOK", "KITCHEN_TABLE")}
    kb.inject("ALICE", beliefs, step=1, cause="before the swap")
    return kb, beliefs


def big_world(objects: int) -> tuple[KnowledgeBase, dict]:
    """The flat's furniture with ``objects`` generated objects (4 types x 7 colours)."""
    kb = KnowledgeBase(load_domain("flat"))
    kb.add_robot("ROBOT")
    kb.add_human("ALICE")
    types = ["Book", "Mug", "Bottle", "Ball"]
    colours = ["red", "brown", "blue", "green", "white", "yellow", "black"]
    supports = ["KITCHEN_TABLE", "KITCHEN_COUNTER", "LIVING_ROOM_TABLE", "SHELF",
                "BEDSIDE_TABLE", "BED"]
    facts = {n: [("isIn", r)] for n, r in ROOMS.items()}
    located = {}
    for i in range(objects):
        name = f"OBJ_{i:03d}"
        kb.add_individual(name, types[i % 4], {"hasColor": colours[(i // 4) % 7]})
        located[name] = _located(name, supports[(i // 28) % len(supports)])
    kb.update_robot({**facts, **located}, step=2, cause="setup")
    kb.perceive("ALICE", located, step=1, cause="she looked around")
    beliefs = {"OBJ_000": _located("OBJ_000", "BED")}
    kb.inject("ALICE", beliefs, step=1, cause="before it was moved")
    return kb, beliefs


def measure(kb: KnowledgeBase, beliefs: dict, scripts: list[list[str]], policy: str,
            repeats: int, clock: Callable[[], float] = time.perf_counter) -> list[float]:
    """Seconds per `respond` over every turn of every script, ``repeats`` times."""
    manager = DialogueManager(kb, kb.domain, "ALICE", make_policy(policy),
                              DialogueConfig.for_policy(policy))
    times = []
    for _ in range(repeats):
        for script in scripts:
            manager.start()
            for utterance in script:
                if manager.done:
                    break
                start = clock()
                manager.respond(utterance)
                times.append(clock() - start)
            kb.inject("ALICE", beliefs, step=1, cause="reset for the benchmark")
    return times


def simulated(policy: str, dialogues: int,
              clock: Callable[[], float] = time.perf_counter) -> tuple[list[float], float, int]:
    """Seconds per `respond` over the turns of ``dialogues`` simulated dialogues on the
    bundled flat, the manager's seconds per dialogue (`start` included), and the number of
    full garbage collections meanwhile."""
    from scenarios.simulation.runner import DialogueRunner, RunnerSpec, SimulationConfig

    runner = DialogueRunner(RunnerSpec("flat", policy, SimulationConfig(), seed=1))
    for index in range(10):  # warm-up: imports, query compilation, the KB's caches
        runner.run(index)
    times: list[float] = []
    spent = [0.0]
    respond, start = DialogueManager.respond, DialogueManager.start

    def timed(function: Callable, record: bool) -> Callable:
        def wrapper(*args: object, **kwargs: object) -> object:
            begin = clock()
            result = function(*args, **kwargs)
            elapsed = clock() - begin
            spent[0] += elapsed
            if record:
                times.append(elapsed)
            return result
        return wrapper

    full = [0]

    def count(phase: str, info: dict) -> None:
        if phase == "start" and info["generation"] == 2:
            full[0] += 1

    DialogueManager.respond = timed(respond, True)  # type: ignore[method-assign]
    DialogueManager.start = timed(start, False)  # type: ignore[method-assign]
    gc.callbacks.append(count)
    try:
        for index in range(10, 10 + dialogues):
            runner.run(index)
    finally:
        DialogueManager.respond, DialogueManager.start = respond, start  # type: ignore[method-assign]
        gc.callbacks.remove(count)
    return times, spent[0] / dialogues, full[0]


def line(name: str, objects: int, times: list[float]) -> dict[str, object]:
    ordered = sorted(times)
    p99 = ordered[min(len(ordered) - 1, int(round(0.99 * (len(ordered) - 1))))]
    return {"name": name, "objects": objects, "median_s": statistics.median(ordered),
            "p99_s": p99, "runs": len(ordered)}


def meets_targets(result: dict[str, object]) -> bool:
    """The targets: median < 10 ms and p99 < 50 ms per turn."""
    return result["median_s"] < 0.010 and result["p99_s"] < 0.050  # type: ignore[operator]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repetitions")
    parser.add_argument("--clock", choices=("wall", "cpu"), default="wall",
                        help="wall clock (default) or this process's CPU time")
    args = parser.parse_args()
    clock = time.process_time if args.clock == "cpu" else time.perf_counter
    repeats = 3 if args.quick else 15
    ok = True
    for objects, build, scripts in ((12, flat_world, FLAT_SCRIPTS),
                                    (200, lambda: big_world(200), BIG_SCRIPTS)):
        kb, beliefs = build()
        measure(kb, beliefs, scripts, "hdc", 1)  # warm-up: imports, query compilation
        pooled: list[float] = []
        for policy in ("hdc", "ba-hdc"):
            times = measure(kb, beliefs, scripts, policy, repeats, clock)
            pooled += times
            print(json.dumps(line(f"turn_{policy}", objects, times)), flush=True)
        result = line("turn", objects, pooled)
        print(json.dumps(result), flush=True)
        if objects == 12:
            ok = meets_targets(result)
    pooled = []
    for policy in ("hdc", "ba-hdc"):
        times, per_dialogue, full_gcs = simulated(policy, 60 if args.quick else 300, clock)
        pooled += times
        result = {**line(f"simulated_{policy}", 12, times),
                  "ms_per_dialogue": round(1000 * per_dialogue, 3), "full_gcs": full_gcs}
        print(json.dumps(result), flush=True)
    result = line("simulated", 12, pooled)
    print(json.dumps(result), flush=True)
    ok = ok and meets_targets(result)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
