"""Benchmark of the simulation loop: simulated dialogues per second on the flat.

Prints one JSON line per case::

    {"name": "simulate", "policy": "ba-hdc", "workers": 2, "dialogues": 1000,
     "wall_s": ..., "dialogues_per_s": ..., "steady_dialogues_per_s": ...}

``wall_s`` includes starting the workers (imports, building the situation, playing the event
script); ``steady_dialogues_per_s`` is measured inside one worker process after warm-up and
multiplied by the number of workers, i.e. what long runs approach. A ``breakdown`` line splits
one dialogue's time between the dialogue manager (``respond``/``start``: belief update, policy,
generation), the execution in the world (fission and perception), the world reset, and the rest
(simulated user, channel, task sampling), with the manager's per-turn latency (median, p99).
The last line checks the target: >= 100 dialogues per second with 2 workers.

Usage: ``python benchmarks/bench_simulate.py [--dialogues N] [--policy P] [--quick]``
"""

from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np

from his.manager import DialogueManager
from scenarios.simulation import runner as simulate  # the runner calls execute through its module
from scenarios.simulation.runner import DialogueRunner, RunnerSpec, SimulationConfig, run_simulation

TARGET_PER_S = 100.0


def breakdown(policy: str, dialogues: int, seed: int = 1) -> dict[str, object]:
    """Where one dialogue's time goes, in one process."""
    spent = {"manager": 0.0, "execution": 0.0, "reset": 0.0}
    latencies: list[float] = []
    runner = DialogueRunner(RunnerSpec("flat", policy, SimulationConfig(), seed))
    respond, start, execute = DialogueManager.respond, DialogueManager.start, simulate.execute
    restore = runner.snapshot.restore

    def timed(function, key, record=False):
        def wrapper(*args, **kwargs):
            begin = time.perf_counter()
            result = function(*args, **kwargs)
            elapsed = time.perf_counter() - begin
            spent[key] += elapsed
            if record:
                latencies.append(elapsed)
            return result
        return wrapper

    for i in range(10):  # warm-up: caches, lazy imports
        runner.run(i)
    DialogueManager.respond = timed(respond, "manager", record=True)
    DialogueManager.start = timed(start, "manager")
    simulate.execute = timed(execute, "execution")
    runner.snapshot.restore = timed(restore, "reset")
    try:
        begin = time.perf_counter()
        for i in range(10, 10 + dialogues):
            runner.run(i)
        total = time.perf_counter() - begin
    finally:
        DialogueManager.respond, DialogueManager.start, simulate.execute = respond, start, execute
    ms = {k: round(1000 * v / dialogues, 2) for k, v in spent.items()}
    ms["other"] = round(1000 * total / dialogues - sum(ms.values()), 2)
    return {"name": "breakdown", "policy": policy, "dialogues": dialogues,
            "ms_per_dialogue": round(1000 * total / dialogues, 2), "ms": ms,
            "turns_per_dialogue": round(len(latencies) / dialogues + 1, 2),
            "manager_turn_median_ms": round(1000 * float(np.median(latencies)), 2),
            "manager_turn_p99_ms": round(1000 * float(np.quantile(latencies, 0.99)), 2),
            "steady_dialogues_per_s": round(dialogues / total, 2)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dialogues", type=int, default=1000)
    parser.add_argument("--policy", default="ba-hdc")
    parser.add_argument("--quick", action="store_true", help="200 dialogues")
    args = parser.parse_args()
    dialogues = 200 if args.quick else args.dialogues
    steady = breakdown(args.policy, min(dialogues, 300))
    print(json.dumps(steady), flush=True)
    results = {}
    for workers in (1, 2):
        result = run_simulation("flat", args.policy, dialogues, seed=1, workers=workers,
                                progress=False)
        results[workers] = result
        print(json.dumps({
            "name": "simulate", "policy": args.policy, "workers": workers,
            "dialogues": dialogues, "wall_s": round(result.elapsed_s, 3),
            "dialogues_per_s": round(result.dialogues_per_s, 2),
            "steady_dialogues_per_s": round(steady["steady_dialogues_per_s"] * workers, 2),
            "cores": os.cpu_count(),
        }), flush=True)
    same = results[1].outcomes == results[2].outcomes
    print(json.dumps({
        "name": "acceptance", "target_dialogues_per_s_2_workers": TARGET_PER_S,
        "dialogues_per_s_2_workers": round(results[2].dialogues_per_s, 2),
        "meets_target": results[2].dialogues_per_s >= TARGET_PER_S,
        "same_numbers_1_and_2_workers": same,
    }), flush=True)


if __name__ == "__main__":
    main()
