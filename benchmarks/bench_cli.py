"""CLI start-up: how long a user waits for ``bahis`` before any work is done.

Prints one JSON line per case. The alternatives in the same run: the bare interpreter (the floor
nobody can beat) and an eager import of everything the commands use (what ``bahis --help`` would
cost if the CLI imported its dependencies at the top instead of inside each command).

    python benchmarks/bench_cli.py [--runs N]
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time

CASES = {
    "python_baseline": [sys.executable, "-c", "pass"],
    "bahis_help": [sys.executable, "-m", "scenarios.app.cli", "--help"],
    "eager_imports": [sys.executable, "-c",
                      "import scenarios.world, scenarios.app.chat, scenarios.app.render, his"],
    "bahis_divergence_flat": [sys.executable, "-m", "scenarios.app.cli", "divergence", "flat",
                              "--json"],
}


def measure(command: list[str], runs: int) -> list[float]:
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        subprocess.run(command, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        times.append(time.perf_counter() - start)
    return times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=7)
    args = parser.parse_args()
    for name, command in CASES.items():
        times = measure(command, args.runs)
        print(json.dumps({"name": name, "median_s": round(statistics.median(times), 4),
                          "min_s": round(min(times), 4), "runs": args.runs}), flush=True)


if __name__ == "__main__":
    main()
