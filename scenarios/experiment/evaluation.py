"""The experiment's parameters and results: `EvaluationConfig` and `EvaluationResult`.

`EvaluationResult` holds every test outcome of an evaluation (`scenarios.experiment.run.evaluate`),
by configuration, seed, error rate and training length, and computes from them what the report
shows: metrics pooled over seeds and test dialogues, means over seeds, paired differences
between configurations (the same test dialogues: same seed and index, hence the same task and
user), learning curves and their reference levels. What is read from them lives above:
`scenarios.experiment.findings` (the study's claims tested, the JSON document) and
`scenarios.experiment.report` (the text, ``report.md``, the plot), so this module depends on
neither.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from his.learning_config import KTDConfig
from ontology.errors import BahisError
from scenarios.experiment.training import FBSchedule, TrainingResult, experiment_ktd_config
from scenarios.simulation.metrics import (
    Estimate,
    KindMetrics,
    Outcome,
    confidence_interval,
    summarise,
)
from scenarios.simulation.profiles import EXPERT_PROFILES, TEST_PROFILES

CONFIGS = ("HDC", "BA-HDC", "LEARNT", "BA-LEARNT")
"""The four configurations of the study."""
BOUNDS = ("ORACLE", "RANDOM")
"""The sanity bounds on the same users."""
LEARNT_CONFIGS = ("LEARNT", "BA-LEARNT")
CONTROL = "LEARNT-FB"
"""A control beyond the study: the non-aware LEARNT learner given BA-LEARNT's schedule (its 20
adaptation dialogues are false-belief ones). It separates what LEARNT's training data cause
(the protocol shows LEARNT no false-belief task) from what a non-aware summary state allows."""
METRICS = ("avg_reward", "length", "success_rate", "belief_repair")

POLICY_NAMES: Mapping[str, str] = MappingProxyType({
    "HDC": "hdc", "BA-HDC": "ba-hdc", "LEARNT": "learnt", "BA-LEARNT": "ba-learnt",
    CONTROL: "learnt", "ORACLE": "oracle", "RANDOM": "random"})
"""Configuration -> policy name."""
BELIEF_AWARE: Mapping[str, bool] = MappingProxyType({
    "HDC": False, "BA-HDC": True, "LEARNT": False, "BA-LEARNT": True, CONTROL: False,
    "ORACLE": True, "RANDOM": True})
"""Configuration -> whether it runs on a belief-aware manager."""



class EvaluationError(BahisError, ValueError):
    """Bad evaluation parameters."""


def default_curve_points(curve_dialogues: int) -> tuple[int, ...]:
    """Test points of a learning curve up to ``curve_dialogues`` training dialogues: every 10
    up to the protocol's 60, then a few more, and the end.

    >>> default_curve_points(150)
    (0, 10, 20, 30, 40, 50, 60, 80, 100, 150)
    """
    later = (80, 100, 150, 200, 300, 500, 750, 1000, 1500, 2000)
    points = {0, 10, 20, 30, 40, 50, 60, curve_dialogues}
    points |= {p for p in later if p < curve_dialogues}
    return tuple(sorted(p for p in points if p <= curve_dialogues))


@dataclass(frozen=True)
class EvaluationConfig:
    """The experiment's parameters (the defaults fit in five minutes on two cores).

    Attributes:
        seeds: training seeds (each trains both learnt policies once).
        first_seed: the first training seed (seeds ``first_seed … first_seed + seeds − 1``).
        test_dialogues: test dialogues per configuration for the main table, over all seeds
            (``ceil(test_dialogues / seeds)`` per seed).
        fb_ratio: the share of false-belief test tasks.
        error_rate: the semantic error rate of the main table.
        error_rates: the rates of the error-rate table (the main rate reuses the main runs).
        sweep_dialogues: test dialogues per configuration at each other error rate, and in
            each condition of the asr channel.
        asr_conditions: the measured noise conditions of the ``asr`` error model tested beside
            the uniform rates (rows of the error-rate table; empty: none).
        error_model_file: the asr error model (None: the one shipped with bahis).
        curve_dialogues: how long the learning curves train (≥ the protocol's 60).
        curve_points: the training dialogue counts tested on the curves (None: derived by
            `default_curve_points`).
        curve_test_dialogues: test dialogues per seed at each curve point.
        classic, adaptation: the study's protocol (40 classic + 20 adaptation dialogues).
        ktd: the learners' hyperparameters (`scenarios.experiment.training.experiment_ktd_config`).
        test_seed_offset: test run seed = training seed + this.
        workers: worker processes.
        save_policies: with an output directory, save each learnt policy after the protocol
            (``policies/{learnt,ba-learnt,learnt-fb}-seed{S}.npz``).
        control: also train and test `CONTROL` (LEARNT with false-belief adaptation
            dialogues) for the protocol's length, on the main table's test dialogues.
        repair_bonus: when not 0, the trained configurations are trained once more for the
            protocol's length with this bonus in the reward for a repaired false belief
            (`scenarios.simulation.metrics.RewardConfig.repair_bonus`) and tested greedily on
            the main table's test dialogues (`EvaluationResult.bonus`); 0 (the default) runs
            nothing more.
    """

    seeds: int = 5
    first_seed: int = 0
    test_dialogues: int = 500
    fb_ratio: float = 0.3
    error_rate: float = 0.15
    error_rates: tuple[float, ...] = (0.0, 0.15, 0.3, 0.45)
    sweep_dialogues: int = 120
    asr_conditions: tuple[str, ...] = ("clean", "snr20", "snr10")
    error_model_file: str | None = None
    curve_dialogues: int = 150
    curve_points: tuple[int, ...] | None = None
    curve_test_dialogues: int = 24
    classic: int = 40
    adaptation: int = 20
    ktd: KTDConfig = field(default_factory=experiment_ktd_config)
    test_seed_offset: int = 10_000
    workers: int = 2
    save_policies: bool = False
    control: bool = True
    repair_bonus: float = 0.0

    def __post_init__(self) -> None:
        for name in ("seeds", "test_dialogues", "workers"):
            value = getattr(self, name)
            if not _is_int(value) or value < 1:
                raise EvaluationError(f"{name.replace('_', '-')} must be an integer >= 1, "
                                      f"got {value!r}")
        for name in ("sweep_dialogues", "curve_test_dialogues", "first_seed",
                     "test_seed_offset", "classic", "adaptation"):
            value = getattr(self, name)
            if not _is_int(value) or value < 0:
                raise EvaluationError(f"{name.replace('_', '-')} must be an integer >= 0, "
                                      f"got {value!r}")
        for rate in (self.fb_ratio, self.error_rate, *self.error_rates):
            if not isinstance(rate, (int, float)) or not 0.0 <= rate <= 1.0:
                raise EvaluationError(f"rates must be in [0, 1], got {rate!r}")
        if not _is_int(self.curve_dialogues) or self.curve_dialogues < self.protocol_length:
            raise EvaluationError(
                f"curve-dialogues must be an integer >= {self.protocol_length} (the protocol), "
                f"got {self.curve_dialogues!r}")
        if not all(isinstance(c, str) for c in self.asr_conditions):
            raise EvaluationError(f"asr conditions must be names, got {self.asr_conditions!r}")
        if isinstance(self.repair_bonus, bool) or not isinstance(self.repair_bonus, (int, float)) \
                or not math.isfinite(self.repair_bonus):
            raise EvaluationError(f"repair-bonus must be a number, got {self.repair_bonus!r}")
        if not isinstance(self.control, bool):
            raise EvaluationError(f"control must be True or False, got {self.control!r}")
        points = self.points
        if any(not _is_int(p) or p < 0 or p > self.curve_dialogues for p in points):
            raise EvaluationError(f"curve points must lie in [0, {self.curve_dialogues}], "
                                  f"got {list(points)}")

    @property
    def protocol_length(self) -> int:
        """Training dialogues of the protocol (the study: 60)."""
        return self.classic + self.adaptation

    @property
    def points(self) -> tuple[int, ...]:
        """The learning curves' test points (the protocol's end always included)."""
        points = self.curve_points or default_curve_points(self.curve_dialogues)
        return tuple(sorted({*points, self.protocol_length}))

    @property
    def seed_list(self) -> tuple[int, ...]:
        """The training seeds."""
        return tuple(range(self.first_seed, self.first_seed + self.seeds))

    @property
    def per_seed(self) -> int:
        """Main-table test dialogues per seed."""
        return math.ceil(self.test_dialogues / self.seeds)

    @property
    def sweep_per_seed(self) -> int:
        """Error-rate-table test dialogues per seed at each other rate."""
        return math.ceil(self.sweep_dialogues / self.seeds) if self.sweep_dialogues else 0

    def test_seed(self, seed: int) -> int:
        """The test run seed of a training seed."""
        return seed + self.test_seed_offset

    def schedule(self, config: str) -> FBSchedule:
        """The training schedule of a learnt configuration (or of the control)."""
        return FBSchedule(self.classic, self.adaptation,
                          adaptation_fb=config in ("BA-LEARNT", CONTROL),
                          after_fb_ratio=self.fb_ratio)

    @property
    def trained(self) -> tuple[str, ...]:
        """The configurations this evaluation trains: the learnt ones, and the control."""
        return (*LEARNT_CONFIGS, CONTROL) if self.control else LEARNT_CONFIGS

    def as_dict(self) -> dict[str, object]:
        """The parameters as plain values (in the JSON and the report)."""
        return {
            "seeds": list(self.seed_list), "test_dialogues_per_config": self.per_seed * self.seeds,
            "test_dialogues_per_seed": self.per_seed, "fb_ratio": self.fb_ratio,
            "error_rate": self.error_rate, "error_rates": list(self.error_rates),
            "sweep_dialogues_per_config": self.sweep_per_seed * self.seeds,
            "curve_dialogues": self.curve_dialogues, "curve_points": list(self.points),
            "curve_test_dialogues_per_seed": self.curve_test_dialogues,
            "training": {"classic": self.classic, "adaptation": self.adaptation,
                         "users": [p.name for p in EXPERT_PROFILES]},
            "test_users": [p.name for p in TEST_PROFILES],
            "ktd": self.ktd.as_dict(), "test_seed_offset": self.test_seed_offset,
            "workers": self.workers, "control": self.control,
            "repair_bonus": self.repair_bonus,
        }


def _is_int(value: object) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


@dataclass
class EvaluationResult:
    """The outcomes of an evaluation and everything computed from them.

    Attributes:
        scenario: the scenario's name or path.
        config: the parameters.
        main: configuration -> seed -> outcomes of the main table's test dialogues (the
            control's too, when run; `names` leaves it out of the study's tables).
        sweep: (configuration, error rate) -> seed -> outcomes (other rates than the main one).
        asr: asr condition -> configuration -> seed -> outcomes through the measured channel.
        curves: learnt configuration -> seed -> training dialogues -> outcomes of the curve's
            test dialogues.
        training: learnt configuration -> seed -> the training run (rewards, snapshots).
        elapsed_s: wall time.
        bonus: trained configuration -> seed -> outcomes of the main table's test dialogues
            of the policy trained with `EvaluationConfig.repair_bonus` (empty without).
    """

    scenario: str
    config: EvaluationConfig
    main: dict[str, dict[int, list[Outcome]]]
    sweep: dict[tuple[str, float], dict[int, list[Outcome]]]
    curves: dict[str, dict[int, dict[int, list[Outcome]]]]
    training: dict[str, dict[int, TrainingResult]]
    elapsed_s: float = 0.0
    asr: dict[str, dict[str, dict[int, list[Outcome]]]] = field(default_factory=dict)
    bonus: dict[str, dict[int, list[Outcome]]] = field(default_factory=dict)

    @property
    def names(self) -> tuple[str, ...]:
        """The configurations and bounds that were run, in table order."""
        return tuple(n for n in (*CONFIGS, *BOUNDS) if n in self.main)

    def outcomes(self, config: str, error_rate: float | None = None) -> list[Outcome]:
        """Every test outcome of a configuration at an error rate (the main one by default),
        seeds in order."""
        runs = self._runs(config, error_rate)
        return [o for seed in sorted(runs) for o in runs[seed]]

    def _runs(self, config: str, error_rate: float | None) -> dict[int, list[Outcome]]:
        if error_rate is None or math.isclose(error_rate, self.config.error_rate):
            return self.main[config]
        return self.sweep[(config, error_rate)]

    def bonus_metrics(self, config: str) -> dict[str, KindMetrics]:
        """CLASSIC, FB and ALL metrics of a configuration trained with the repair bonus (its
        Avg.R counted without the bonus: the greedy policy's behaviour does not depend on the
        test reward, so the columns compare with the main table's)."""
        runs = self.bonus[config]
        return summarise([o for seed in sorted(runs) for o in runs[seed]])

    def paired_bonus(self, config: str, kind: str = "fb",
                     metric: str = "belief_repair") -> Estimate:
        """The mean difference (trained with the repair bonus − without) over the same test
        dialogues, with its 95% t interval."""
        return _paired(self.bonus[config], self.main[config], kind, metric)

    def metrics(self, config: str, error_rate: float | None = None) -> dict[str, KindMetrics]:
        """CLASSIC, FB and ALL metrics pooled over seeds and test dialogues."""
        return summarise(self.outcomes(config, error_rate))

    def asr_metrics(self, config: str, condition: str) -> dict[str, KindMetrics]:
        """CLASSIC, FB and ALL metrics through the asr channel of one noise condition."""
        runs = self.asr[condition][config]
        return summarise([o for seed in sorted(runs) for o in runs[seed]])

    def seed_estimate(self, config: str, kind: str = "all", metric: str = "avg_reward",
                      error_rate: float | None = None) -> Estimate:
        """The mean over seeds of each seed's mean, with a t interval over seeds."""
        runs = self._runs(config, error_rate)
        means = [_mean(_values(runs[s], kind, metric)) for s in sorted(runs)]
        return confidence_interval([m for m in means if math.isfinite(m)])

    def paired(self, a: str, b: str, kind: str = "all", metric: str = "avg_reward",
               error_rate: float | None = None) -> Estimate:
        """The mean difference a − b over the same test dialogues (same seed and index: the
        same task and user), with its 95% t interval."""
        return _paired(self._runs(a, error_rate), self._runs(b, error_rate), kind, metric)

    def curve(self, config: str) -> dict[int, list[float]]:
        """Learning curve: training dialogues -> each seed's Avg.R on the curve's test set."""
        return {point: [_mean([o.reward for o in runs[point]])
                         for _, runs in sorted(self.curves[config].items())]
                for point in self.config.points
                if all(point in runs for runs in self.curves[config].values())}

    def curve_level(self, config: str) -> float:
        """A reference's Avg.R on the curves' test set (the first test dialogues of each seed)."""
        n = self.curve_size
        return _mean([o.reward for seed in sorted(self.main[config])
                      for o in self.main[config][seed] if o.index < n])

    @property
    def curve_size(self) -> int:
        """Test dialogues per seed behind each curve point."""
        return min(self.config.curve_test_dialogues, self.config.per_seed)

    def curve_seed_levels(self, config: str) -> list[float]:
        """A reference's Avg.R on each seed's curve test set."""
        n = self.curve_size
        return [_mean([o.reward for o in self.main[config][s] if o.index < n])
                for s in sorted(self.main[config])]


def _paired(runs_a: Mapping[int, list[Outcome]], runs_b: Mapping[int, list[Outcome]],
            kind: str, metric: str) -> Estimate:
    diffs: list[float] = []
    for seed in sorted(runs_a):
        by_index = {o.index: o for o in runs_b.get(seed, [])}
        for o in runs_a[seed]:
            other = by_index.get(o.index)
            if other is not None and (kind == "all" or o.kind == kind):
                diffs.append(_value(o, metric) - _value(other, metric))
    return confidence_interval([d for d in diffs if math.isfinite(d)])


def _value(outcome: Outcome, metric: str) -> float:
    if metric == "belief_repair":
        return float("nan") if outcome.repaired is None else float(outcome.repaired)
    if metric == "avg_reward":
        return float(outcome.reward)
    if metric == "length":
        return float(outcome.length)
    if metric == "success_rate":
        return 1.0 if outcome.success else 0.0
    raise EvaluationError(f"unknown metric {metric!r} (known: {', '.join(METRICS)})")


def _values(outcomes: Iterable[Outcome], kind: str, metric: str) -> list[float]:
    return [_value(o, metric) for o in outcomes if kind == "all" or o.kind == kind]


def _mean(values: Sequence[float]) -> float:
    return float(np.mean(values)) if len(values) else float("nan")


__all__ = [
    "BELIEF_AWARE",
    "BOUNDS",
    "CONFIGS",
    "CONTROL",
    "LEARNT_CONFIGS",
    "METRICS",
    "POLICY_NAMES",
    "EvaluationConfig",
    "EvaluationError",
    "EvaluationResult",
    "default_curve_points",
]
