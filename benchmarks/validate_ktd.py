"""The validation study behind the experiment's discount γ = 1
(`scenarios.experiment.training.experiment_ktd_config`).

Trains and tests LEARNT and BA-LEARNT with the study's protocol under a few KTD-SARSA settings,
on validation seeds kept apart from the ones the report uses (training seeds 100–104, test run
seeds offset by 20000, so no reported test dialogue is seen), and prints one JSON line per
setting::

    {"name": "validate_ktd", "variant": "gamma=1", "ktd": {...}, "all_avg_reward": {"HDC": ...,
     "BA-HDC": ..., "LEARNT": ..., "BA-LEARNT": ...}, "paired": {"BA-LEARNT - BA-HDC":
     [mean, lo, hi], ...}, "wall_s": ...}

Each setting takes about 20 s on two cores. It is an experiment, not a test.

    python benchmarks/validate_ktd.py [--seeds 5] [--test-dialogues 500] [--workers 2]
"""

from __future__ import annotations

import argparse
import json
import time

from scenarios.experiment import EvaluationConfig, evaluate
from scenarios.experiment.training import experiment_ktd_config

VARIANTS: dict[str, dict[str, float]] = {
    "gamma=0.95": {"gamma": 0.95},
    "gamma=0.99": {"gamma": 0.99},
    "gamma=1": {"gamma": 1.0},
}
"""Settings compared, as changes to `experiment_ktd_config()`."""

PAIRS = (("BA-LEARNT", "BA-HDC"), ("BA-LEARNT", "HDC"), ("LEARNT", "HDC"), ("LEARNT", "BA-HDC"))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--test-dialogues", type=int, default=500)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    for variant, changes in VARIANTS.items():
        config = EvaluationConfig(
            seeds=args.seeds, first_seed=100, test_seed_offset=20_000,
            test_dialogues=args.test_dialogues, error_rates=(), sweep_dialogues=0,
            curve_dialogues=60, curve_points=(0,), curve_test_dialogues=0, control=False,
            ktd=experiment_ktd_config(**changes), workers=args.workers)
        start = time.perf_counter()
        result = evaluate("flat", config=config, progress=False)
        line = {
            "name": "validate_ktd", "variant": variant, "ktd": config.ktd.as_dict(),
            "all_avg_reward": {n: round(result.metrics(n)["all"].avg_reward.mean, 2)
                               for n in ("HDC", "BA-HDC", "LEARNT", "BA-LEARNT")},
            "paired": {f"{a} - {b}": result.paired(a, b).as_list() for a, b in PAIRS},
            "wall_s": round(time.perf_counter() - start, 2),
        }
        print(json.dumps(line), flush=True)


if __name__ == "__main__":
    main()
