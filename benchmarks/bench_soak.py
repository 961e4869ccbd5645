"""Soak benchmark: the memory of a long simulation stays flat, in the workers and the parent.

Runs ``--dialogues`` simulated dialogues on the flat with ``--workers`` worker processes (the
pool of ``bahis simulate``) and prints one JSON line per checkpoint (after ``--first``
dialogues, then at the end) with the resident memory (RSS, MB) of the parent and of each worker::

    {"name": "soak", "dialogues": 2000, "parent_mb": ..., "workers_mb": [..., ...]}

then a verdict line: every process's RSS at the end within ``--tolerance`` MB (30) of its RSS
at the first checkpoint. Nothing here is a test: it takes minutes (a 20,000-dialogue run is
tens of minutes on two busy cores). Linux only (it reads ``/proc``).

Usage: ``python benchmarks/bench_soak.py [--dialogues 20000] [--first 2000] [--workers 2]``
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

from scenarios.simulation import runner
from scenarios.simulation.runner import RunnerSpec, SimulationConfig


def rss_mb(pid: int) -> float:
    """Resident memory of a process (MB), from /proc."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return float("nan")


def children(pid: int) -> list[int]:
    """The direct children of a process."""
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rpartition(")")[2].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                found.append(int(entry.name))
    return sorted(found)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dialogues", type=int, default=20_000)
    parser.add_argument("--first", type=int, default=2_000)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--policy", default="ba-hdc")
    parser.add_argument("--tolerance", type=float, default=30.0)
    args = parser.parse_args()
    spec = RunnerSpec("flat", args.policy, SimulationConfig(), seed=1)
    collector = runner._Collector(None)  # what run_simulation keeps in the parent
    checkpoints = sorted({min(args.first, args.dialogues), args.dialogues})
    marks: list[dict[str, object]] = []
    pids: list[int] = []
    done = 0
    start = time.perf_counter()

    def measure(count: int) -> None:
        nonlocal done
        done += count
        while checkpoints and done >= checkpoints[0]:
            checkpoints.pop(0)
            if not pids:  # the workers: the children that hold a world (not the tracker)
                pids.extend(sorted(children(os.getpid()), key=rss_mb)[-args.workers:])
            mark = {"name": "soak", "dialogues": done, "parent_mb": round(rss_mb(os.getpid()), 1),
                    "workers_mb": [round(rss_mb(p), 1) for p in pids],
                    "elapsed_s": round(time.perf_counter() - start, 1)}
            marks.append(mark)
            print(json.dumps(mark), flush=True)

    runner._run_in_pool(spec, args.dialogues, args.workers, "spawn", collector, measure)
    if len(marks) < 2:
        return
    first, last = marks[0], marks[-1]
    growth = {"parent": float(last["parent_mb"]) - float(first["parent_mb"])}  # type: ignore[arg-type]
    for i, (a, b) in enumerate(zip(first["workers_mb"], last["workers_mb"], strict=False)):  # type: ignore[call-overload]
        growth[f"worker{i}"] = round(b - a, 1)
    print(json.dumps({"name": "soak-verdict", "from": first["dialogues"],
                      "to": last["dialogues"], "growth_mb": growth,
                      "within": all(g <= args.tolerance for g in growth.values()),
                      "tolerance_mb": args.tolerance}))


if __name__ == "__main__":
    main()
