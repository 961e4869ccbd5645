"""Benchmark of the simulation loop: simulated dialogues per second on the flat.

Prints one JSON line per case::

    {"name": "breakdown", "checkout": "this", "policy": "ba-hdc", "ms_per_dialogue": ...,
     "ms": {"manager": ..., "execution": ..., "reset": ..., "other": ...}, ...}
    {"name": "steady", "checkout": "this", "workers": 2, "dialogues_per_s": ..., ...}
    {"name": "simulate", "checkout": "this", "workers": 2, "wall_s": ..., ...}
    {"name": "outcomes", "checkout": "this", "seed": 1, "sha256": ...}

- ``breakdown`` splits one dialogue's time, in one process after warm-up, between the dialogue
  manager (``respond``/``start``: belief update, policy, generation), the execution in the
  world (fission and perception: only logged runs carry commands out, so 0 here, as in an
  unlogged ``bahis simulate``), the world reset, and the rest (simulated user, channel, task
  sampling), with the manager's per-turn latency (median, p99);
- ``steady`` is what long runs approach: every worker process builds its world and warms up,
  then all start together on their share of the dialogues; the rate is all dialogues over the
  slowest worker's time. ``cpu_ms_per_dialogue`` is the workers' CPU time per dialogue, which a
  loaded machine disturbs less than the wall time;
- ``simulate`` is `run_simulation` end to end, worker start-up included;
- ``outcomes`` hashes, for seeds 1-3, every dialogue's outcome (reward to the last bit) and its
  JSON-lines log (every turn's acts and texts): two checkouts that print the same hashes play
  the same dialogues.

With ``--baseline CHECKOUT`` (another clone or worktree of bahis, e.g. the commit before a
change) the same cases run on that code in subprocesses, interleaved with this checkout's so
that both see the same machine load, and a ``comparison`` line gives the speed-up and whether
the hashes agree. The last line checks the targets: >= 300 dialogues/s steady on one worker
and >= 600 on two.

Usage: ``python benchmarks/bench_simulate.py [--policy P] [--dialogues N] [--quick]
[--baseline CHECKOUT]``
"""

from __future__ import annotations

import argparse
import hashlib
import json
import multiprocessing
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

TARGET_PER_S = {1: 300.0, 2: 600.0}
SEEDS = (1, 2, 3)
HERE = Path(__file__).resolve()


def breakdown(policy: str, dialogues: int, seed: int = 1) -> dict[str, object]:
    """Where one dialogue's time goes, in one process."""
    import numpy as np

    from his.manager import DialogueManager
    from scenarios.simulation import runner as simulate  # the runner calls execute via its module
    from scenarios.simulation.runner import DialogueRunner, RunnerSpec, SimulationConfig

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
            "manager_turn_p99_ms": round(1000 * float(np.quantile(latencies, 0.99)), 2)}


def _steady_worker(policy: str, indices: range, barrier, results) -> None:
    from scenarios.simulation.runner import DialogueRunner, RunnerSpec, SimulationConfig

    runner = DialogueRunner(RunnerSpec("flat", policy, SimulationConfig(), 1))
    for i in range(10):
        runner.run(i)
    barrier.wait()
    wall, cpu = time.perf_counter(), time.process_time()
    for i in indices:
        runner.run(i)
    results.put((time.perf_counter() - wall, time.process_time() - cpu))


def steady(policy: str, dialogues: int, workers: int) -> dict[str, object]:
    """Dialogues per second once every worker is warm, all running at once."""
    context = multiprocessing.get_context("spawn")
    barrier, results = context.Barrier(workers), context.Queue()
    share = dialogues // workers
    processes = [context.Process(target=_steady_worker,
                                 args=(policy, range(10 + w * share, 10 + (w + 1) * share),
                                       barrier, results))
                 for w in range(workers)]
    for process in processes:
        process.start()
    timings = [results.get() for _ in processes]
    for process in processes:
        process.join()
    slowest = max(wall for wall, _ in timings)
    return {"name": "steady", "policy": policy, "workers": workers,
            "dialogues": share * workers,
            "dialogues_per_s": round(share * workers / slowest, 2),
            "cpu_ms_per_dialogue": round(1000 * sum(cpu for _, cpu in timings)
                                         / (share * workers), 2)}


def end_to_end(policy: str, dialogues: int, workers: int) -> dict[str, object]:
    """`run_simulation` as ``bahis simulate`` runs it, worker start-up included."""
    from scenarios.simulation.runner import run_simulation

    result = run_simulation("flat", policy, dialogues, seed=1, workers=workers, progress=False)
    return {"name": "simulate", "policy": policy, "workers": workers, "dialogues": dialogues,
            "wall_s": round(result.elapsed_s, 3),
            "dialogues_per_s": round(result.dialogues_per_s, 2)}


def outcomes(policy: str, dialogues: int, seed: int) -> dict[str, object]:
    """Hashes of every dialogue's outcome and log line for one seed."""
    from scenarios.simulation.runner import run_simulation

    with tempfile.TemporaryDirectory() as folder:
        log = Path(folder) / "log.jsonl"
        result = run_simulation("flat", policy, dialogues, seed=seed, workers=1,
                                log_path=log, progress=False)
        log_hash = hashlib.sha256(log.read_bytes()).hexdigest()
    outcome_hash = hashlib.sha256(repr(result.outcomes).encode()).hexdigest()
    return {"name": "outcomes", "policy": policy, "seed": seed, "dialogues": dialogues,
            "sha256": hashlib.sha256((outcome_hash + log_hash).encode()).hexdigest()}


CASES = {"breakdown": breakdown, "steady": steady, "simulate": end_to_end, "outcomes": outcomes}


def run_case(checkout: Path | None, case: str, *args: object) -> dict[str, object]:
    """One case, on this code (``checkout`` None) or in a subprocess on another checkout's."""
    if checkout is None:
        line = CASES[case](*args)
    else:
        environment = dict(os.environ, PYTHONPATH=str(checkout))
        done = subprocess.run([sys.executable, str(HERE), "--case", case,
                               json.dumps(args)], env=environment, cwd=checkout,
                              capture_output=True, text=True, check=False)
        if done.returncode != 0:
            raise SystemExit(f"bench_simulate: the baseline {checkout} failed on {case}: "
                             f"{done.stderr.strip().splitlines()[-1:]}")
        line = json.loads(done.stdout)
    return {**line, "checkout": "baseline" if checkout else "this"}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dialogues", type=int, default=1000)
    parser.add_argument("--policy", default="ba-hdc")
    parser.add_argument("--quick", action="store_true", help="200 dialogues")
    parser.add_argument("--baseline", type=Path, help="another bahis checkout to compare with")
    parser.add_argument("--case", help=argparse.SUPPRESS)
    parser.add_argument("arguments", nargs="?", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.case:  # a subprocess running one case on a baseline checkout
        print(json.dumps(CASES[args.case](*json.loads(args.arguments))))
        return
    if args.baseline is not None and not (args.baseline / "scenarios").is_dir():
        raise SystemExit(f"--baseline {args.baseline}: not a bahis checkout (no scenarios/)")
    dialogues = 200 if args.quick else args.dialogues
    checkouts = [None] + ([args.baseline.resolve()] if args.baseline else [])
    lines: list[dict[str, object]] = []

    def report(line: dict[str, object]) -> None:
        lines.append(line)
        print(json.dumps(line), flush=True)

    for checkout in checkouts:
        report(run_case(checkout, "breakdown", args.policy, min(dialogues, 300)))
    for workers in (1, 2):
        for checkout in checkouts:
            report(run_case(checkout, "steady", args.policy, dialogues, workers))
        for checkout in checkouts:
            report(run_case(checkout, "simulate", args.policy, dialogues, workers))
    for seed in SEEDS:
        for checkout in checkouts:
            report(run_case(checkout, "outcomes", args.policy, dialogues, seed))

    def pick(name: str, checkout: str, **match: object) -> list[dict[str, object]]:
        return [line for line in lines if line["name"] == name and line["checkout"] == checkout
                and all(line[k] == v for k, v in match.items())]

    rate = {w: pick("steady", "this", workers=w)[0]["dialogues_per_s"] for w in (1, 2)}
    if args.baseline:
        speedups = [float(pick("steady", "this", workers=w)[0]["dialogues_per_s"])
                    / float(pick("steady", "baseline", workers=w)[0]["dialogues_per_s"])
                    for w in (1, 2)]
        cpu = [float(pick("steady", "baseline", workers=w)[0]["cpu_ms_per_dialogue"])
               / float(pick("steady", "this", workers=w)[0]["cpu_ms_per_dialogue"])
               for w in (1, 2)]
        report({"name": "comparison", "baseline": str(args.baseline),
                "steady_speedup": {"1": round(speedups[0], 2), "2": round(speedups[1], 2)},
                "cpu_speedup_median": round(statistics.median(cpu), 2),
                "identical_outcomes_seeds_1_3": all(
                    pick("outcomes", "this", seed=s)[0]["sha256"]
                    == pick("outcomes", "baseline", seed=s)[0]["sha256"] for s in SEEDS)})
    report({"name": "acceptance", "targets_dialogues_per_s": TARGET_PER_S,
            "steady_dialogues_per_s": rate,
            "meets_target": all(float(rate[w]) >= TARGET_PER_S[w] for w in (1, 2))})


if __name__ == "__main__":
    main()
