"""Reward and metrics with confidence intervals.

Reward (docs/experiment.md): −1 per system turn, +20 when the robot executes exactly the user's
command (right object, right destination); 0 otherwise (a wrong execution, the user giving up,
the turn cap, a goodbye).

How turns are counted here, consistently everywhere (README): **Length is the number of system
turns of the dialogue, every one of them: the greeting and the final execute (or goodbye)
included**, and by default every system turn is charged, so ``Avg.R = 20·SuccR − Length``
exactly. The study's Table 7.1 satisfies ``Avg.R ≈ 20·SuccR − Length + 2``: it did not charge
two of its turns; ``RewardConfig(uncharged_turns=2)`` reproduces that convention for a
side-by-side comparison (Length is unchanged, only the reward).

Metrics per task kind (CLASSIC, FB, ALL): Avg.R (mean cumulative reward), Length (mean system
turns) and SuccR (success rate), each with a 95% confidence interval. By default Avg.R and
Length get Student's t interval on the mean (``mean ± t₀.₉₇₅,ₙ₋₁ · s/√n``) and SuccR the Wilson
score interval (a proportion: it stays within [0, 1] and behaves near 0 and 1);
``method="bootstrap"`` gives a percentile bootstrap over dialogues for all three (``n_boot``
resamples, seeded) instead. With fewer than two dialogues the interval is the mean itself.

Belief repair (RepR): after every dialogue, whether the user's belief about the task object's
location agrees with the robot's (no divergence about it in the knowledge base), measured when
the dialogue ends, before the robot carries the command out (what the dialogue told her, not what
she sees afterwards). On FB tasks it is the share of false beliefs the dialogue repaired; classic
tasks start without one, so their rate says whether a dialogue ever leaves her misinformed. A
proportion with the Wilson interval, like SuccR. ``RewardConfig(repair_bonus=...)`` pays a bonus
when an FB dialogue ends with her belief repaired (0 by default: the study's reward).

The oracle and random bounds are in `scenarios.simulation.bounds`.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ontology.errors import BahisError

KINDS = ("classic", "fb", "all")
ENDS = ("executed", "wrong-execution", "gave-up", "turn-cap", "system-bye")
"""How a dialogue ended: the right command, another command, the user out of patience (she
said goodbye), the user's hard turn cap, the robot's goodbye."""


class MetricsError(BahisError, ValueError):
    """Bad metrics parameters."""


@dataclass(frozen=True)
class RewardConfig:
    """The reward of a dialogue.

    Attributes:
        turn_penalty: reward per charged system turn (subtracted).
        success_reward: reward of the right execution.
        uncharged_turns: system turns not charged (0 here; 2 in the study's table).
        repair_bonus: paid at the end of a false-belief dialogue that leaves the user's belief
            about the task object repaired (0: the study's reward, which never asks).
    """

    turn_penalty: float = 1.0
    success_reward: float = 20.0
    uncharged_turns: int = 0
    repair_bonus: float = 0.0

    def __post_init__(self) -> None:
        for name in ("turn_penalty", "success_reward", "repair_bonus"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not math.isfinite(value):
                raise MetricsError(f"RewardConfig.{name} must be a finite number, got {value!r}")

    def reward(self, length: int, success: bool, repaired: bool = False) -> float:
        """The cumulative reward of a dialogue of ``length`` system turns; ``repaired``: it was
        a false-belief dialogue and it ended with her belief repaired (`repair_bonus`).

        >>> RewardConfig(repair_bonus=5).reward(4, True, repaired=True)
        21.0
        """
        charged = max(0, length - self.uncharged_turns)
        total = (self.success_reward if success else 0.0) - self.turn_penalty * charged
        if repaired and self.repair_bonus:
            total += self.repair_bonus
        return total


@dataclass(frozen=True)
class Outcome:
    """The result of one simulated dialogue.

    Attributes:
        index: its index in the run (its seed is ``(run seed, index)``).
        kind: ``"classic"`` or ``"fb"``, observed at dialogue start.
        success: the executed command was the user's.
        length: system turns.
        reward: cumulative reward.
        end: how it ended (`ENDS`).
        profile: the simulated user's profile name.
        task: the task id.
        repaired: her belief about the task object's location agrees with the robot's when the
            dialogue ends (on an FB task: her false belief was repaired); None: not measured.
    """

    index: int
    kind: str
    success: bool
    length: int
    reward: float
    end: str
    profile: str = ""
    task: str = ""
    repaired: bool | None = None


@dataclass(frozen=True)
class Estimate:
    """A mean with its confidence interval."""

    mean: float
    lo: float
    hi: float
    n: int

    def as_list(self) -> list[float]:
        """``[mean, lo, hi]`` (the evaluate --json form)."""
        return [_round(self.mean), _round(self.lo), _round(self.hi)]

    def overlaps(self, other: Estimate) -> bool:
        """Whether two intervals overlap."""
        return not (self.hi < other.lo or other.hi < self.lo)


def _round(value: float) -> float:
    return round(float(value), 4) if math.isfinite(value) else float("nan")


def confidence_interval(values: Sequence[float], level: float = 0.95, method: str = "t",
                        rng: np.random.Generator | None = None, n_boot: int = 2000) -> Estimate:
    """The mean of ``values`` with a confidence interval (see the module docstring).

    >>> confidence_interval([1.0, 2.0, 3.0]).as_list()
    [2.0, -0.4841, 4.4841]
    """
    if method not in ("t", "bootstrap"):
        raise MetricsError(f"confidence interval method must be t or bootstrap, got {method!r}")
    if not 0 < level < 1:
        raise MetricsError(f"confidence level must be in (0, 1), got {level!r}")
    data = np.asarray(values, dtype=float)
    n = len(data)
    if n == 0:
        return Estimate(float("nan"), float("nan"), float("nan"), 0)
    mean = float(data.mean())
    if n < 2:
        return Estimate(mean, mean, mean, n)
    if method == "t":
        from scipy import stats  # imported when an interval is computed, not by every worker

        half = float(stats.t.ppf(0.5 + level / 2, n - 1) * data.std(ddof=1) / math.sqrt(n))
        return Estimate(mean, mean - half, mean + half, n)
    rng = rng or np.random.default_rng(0)
    means = data[rng.integers(0, n, size=(n_boot, n))].mean(axis=1)
    lo, hi = np.quantile(means, [0.5 - level / 2, 0.5 + level / 2])
    return Estimate(mean, float(lo), float(hi), n)


def wilson_interval(successes: int, n: int, level: float = 0.95) -> Estimate:
    """The Wilson score interval of a proportion.

    >>> wilson_interval(50, 100).as_list()
    [0.5, 0.4038, 0.5962]
    """
    if n == 0:
        return Estimate(float("nan"), float("nan"), float("nan"), 0)
    p = successes / n
    if n < 2:
        return Estimate(p, p, p, n)
    from scipy import stats  # imported when an interval is computed, not by every worker

    z = float(stats.norm.ppf(0.5 + level / 2))
    denominator = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denominator
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denominator
    lo = 0.0 if successes == 0 else max(0.0, centre - half)
    hi = 1.0 if successes == n else min(1.0, centre + half)
    return Estimate(p, lo, hi, n)


@dataclass(frozen=True)
class KindMetrics:
    """Avg.R, Length and SuccR of one task kind, and the belief repair rate (RepR, over the
    dialogues where it was measured; NaN when none)."""

    dialogues: int
    avg_reward: Estimate
    length: Estimate
    success_rate: Estimate
    belief_repair: Estimate = Estimate(float("nan"), float("nan"), float("nan"), 0)

    def as_json(self) -> dict[str, object]:
        """``{"dialogues", "avg_reward", "avg_length", "success_rate", "belief_repair",
        "ci": {...}}``."""
        return {
            "dialogues": self.dialogues,
            "avg_reward": _round(self.avg_reward.mean),
            "avg_length": _round(self.length.mean),
            "success_rate": _round(self.success_rate.mean),
            "belief_repair": _round(self.belief_repair.mean),
            "ci": {
                "avg_reward": [_round(self.avg_reward.lo), _round(self.avg_reward.hi)],
                "avg_length": [_round(self.length.lo), _round(self.length.hi)],
                "success_rate": [_round(self.success_rate.lo), _round(self.success_rate.hi)],
                "belief_repair": [_round(self.belief_repair.lo), _round(self.belief_repair.hi)],
            },
        }

    def as_table(self) -> dict[str, list[float]]:
        """The evaluate --json form: ``{"avg_reward": [mean, lo, hi], "length": ...,
        "success_rate": ..., "belief_repair": ...}``."""
        return {"avg_reward": self.avg_reward.as_list(), "length": self.length.as_list(),
                "success_rate": self.success_rate.as_list(),
                "belief_repair": self.belief_repair.as_list()}


def summarise(outcomes: Iterable[Outcome], level: float = 0.95, method: str = "t",
              seed: int = 0) -> dict[str, KindMetrics]:
    """Metrics for CLASSIC, FB and ALL dialogues."""
    outcomes = list(outcomes)
    result: dict[str, KindMetrics] = {}
    for kind in KINDS:
        chosen = [o for o in outcomes if kind == "all" or o.kind == kind]
        rng = np.random.default_rng([seed, KINDS.index(kind)])

        def ci(values: list[float], rng: np.random.Generator = rng) -> Estimate:
            return confidence_interval(values, level, method, rng)

        successes = [1.0 if o.success else 0.0 for o in chosen]
        repairs = [1.0 if o.repaired else 0.0 for o in chosen if o.repaired is not None]
        result[kind] = KindMetrics(
            dialogues=len(chosen),
            avg_reward=ci([o.reward for o in chosen]),
            length=ci([float(o.length) for o in chosen]),
            success_rate=(wilson_interval(int(sum(successes)), len(chosen), level)
                          if method == "t" else ci(successes)),
            belief_repair=(wilson_interval(int(sum(repairs)), len(repairs), level)
                           if method == "t" else ci(repairs)),
        )
    return result


def _cell(value: float, digits: int = 2) -> str:
    """A figure of `study_table`; "-" where there was no dialogue of the kind."""
    return f"{value:.{digits}f}" if math.isfinite(value) else "-"


def study_table(metrics: Mapping[str, Mapping[str, KindMetrics]],
                perceived: Mapping[str, Mapping[str, KindMetrics]] | None = None) -> str:
    """The study's Table 7.1 shape: one row per task kind, ``R / len / succ`` per configuration
    (``metrics``: configuration name -> `summarise` output), with the 95% intervals below.
    ``perceived`` (the same names) adds a fourth figure to each cell, ``perc``: its success
    rate (trials with people: what the participants answered, beside the judged success)."""
    names = list(metrics)
    extra = " / perc" if perceived is not None else ""
    header = ["task", *(f"{n} R / len / succ{extra}" for n in names)]
    rows = [header]
    for kind in KINDS:
        row = [kind.upper()]
        for name in names:
            m = metrics[name][kind]
            cell = (f"{_cell(m.avg_reward.mean)} / {_cell(m.length.mean)} / "
                    f"{_cell(m.success_rate.mean)}")
            if perceived is not None:
                cell += f" / {_cell(perceived[name][kind].success_rate.mean)}"
            row.append(cell)
        rows.append(row)
        ci = [""]
        for name in names:
            m = metrics[name][kind]
            cell = (f"[{_cell(m.avg_reward.lo, 1)},{_cell(m.avg_reward.hi, 1)}] "
                    f"[{_cell(m.length.lo, 1)},{_cell(m.length.hi, 1)}] "
                    f"[{_cell(m.success_rate.lo)},{_cell(m.success_rate.hi)}]")
            if perceived is not None:
                p = perceived[name][kind].success_rate
                cell += f" [{_cell(p.lo)},{_cell(p.hi)}]"
            ci.append(cell)
        rows.append(ci)
    widths = [max(len(r[i]) for r in rows) for i in range(len(header))]
    lines = ["  ".join(cell.ljust(w) for cell, w in zip(r, widths, strict=True)).rstrip()
             for r in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def ends(outcomes: Iterable[Outcome]) -> dict[str, int]:
    """How many dialogues ended each way."""
    counts = dict.fromkeys(ENDS, 0)
    for outcome in outcomes:
        counts[outcome.end] = counts.get(outcome.end, 0) + 1
    return counts


__all__ = [
    "ENDS",
    "KINDS",
    "Estimate",
    "KindMetrics",
    "MetricsError",
    "Outcome",
    "RewardConfig",
    "confidence_interval",
    "ends",
    "study_table",
    "summarise",
    "wilson_interval",
]
