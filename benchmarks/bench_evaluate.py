"""Wall time of the default ``bahis evaluate flat`` (target: under five minutes on two cores).

Runs `scenarios.experiment.evaluate` with its defaults (5 seeds, 500 test dialogues per
configuration, the error-rate sweep, learning curves to 150 training dialogues) on 2 workers and
prints one JSON line::

    {"name": "evaluate", "scenario": "flat", "workers": 2, "wall_s": ..., "target_s": 300,
     "meets_target": true, "dialogues": {...}, "cores": 2, "load_avg_1m": ...}

``--quick`` measures `quick_evaluation` instead (the end of ``bahis demo``; target 120 s);
``--repeat`` runs it twice and adds whether the two tables are identical (the same seeds must
give the same table). It takes minutes: it is a benchmark, not a test.

    python benchmarks/bench_evaluate.py [--quick] [--workers N] [--repeat]
"""

from __future__ import annotations

import argparse
import json
import os
import time

from scenarios.experiment import EvaluationConfig, evaluate, quick_config
from scenarios.experiment.report import evaluation_json


def dialogues(config: EvaluationConfig) -> dict[str, int]:
    """How many dialogues of each sort the run has."""
    others = sum(1 for r in config.error_rates if r != config.error_rate)
    curve = min(config.curve_test_dialogues, config.per_seed) * (len(config.points) - 1)
    control = 1 if config.control else 0
    return {"test": (6 + control) * config.per_seed * config.seeds,
            "sweep": 6 * config.sweep_per_seed * config.seeds * others,
            "curve_test": 2 * curve * config.seeds,
            "training": (2 * config.curve_dialogues + control * config.protocol_length)
            * config.seeds}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="the demo's short version")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--repeat", action="store_true", help="run twice, compare the tables")
    args = parser.parse_args()
    config = quick_config(workers=args.workers) if args.quick \
        else EvaluationConfig(workers=args.workers)
    target = 120.0 if args.quick else 300.0
    start = time.perf_counter()
    result = evaluate("flat", config=config, progress=False)
    wall = time.perf_counter() - start
    line: dict[str, object] = {
        "name": "evaluate_quick" if args.quick else "evaluate", "scenario": "flat",
        "workers": args.workers, "wall_s": round(wall, 2), "target_s": target,
        "meets_target": wall < target, "dialogues": dialogues(config),
        "cores": os.cpu_count(), "load_avg_1m": round(os.getloadavg()[0], 2),
    }
    if args.repeat:
        again = evaluate("flat", config=config, progress=False)
        line["same_table"] = all(evaluation_json(again)[k] == evaluation_json(result)[k]
                                 for k in ("configs", "bounds", "control"))
    print(json.dumps(line), flush=True)


if __name__ == "__main__":
    main()
