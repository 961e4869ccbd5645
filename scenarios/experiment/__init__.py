"""The experiment: learning policies online (`training`), testing every configuration on the
same simulated dialogues (`jobs`, in worker processes), and reading the results (`evaluation`
holds the parameters and outcomes, `findings` tests the study's claims, `report` writes the
tables, ``report.md`` and the plots). `gym_env` exposes the same dialogue as a Gymnasium
environment. `run.evaluate` is the entry point behind ``bahis evaluate``.
"""

from scenarios.experiment.evaluation import (
    BOUNDS,
    CONFIGS,
    LEARNT_CONFIGS,
    EvaluationConfig,
    EvaluationError,
    EvaluationResult,
    default_curve_points,
)
from scenarios.experiment.run import evaluate, quick_config, quick_evaluation

__all__ = [
    "BOUNDS",
    "CONFIGS",
    "LEARNT_CONFIGS",
    "EvaluationConfig",
    "EvaluationError",
    "EvaluationResult",
    "default_curve_points",
    "evaluate",
    "quick_config",
    "quick_evaluation",
]
