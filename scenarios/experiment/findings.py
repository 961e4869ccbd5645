"""The study's figures, its three findings tested on our numbers, and the evaluate JSON.

`STUDY` holds Table 7.1 of the reference study. `findings` tests the
study's three findings as hypotheses on an `scenarios.experiment.run.EvaluationResult`, each with
the numbers behind it and a status (``reproduced``, ``partly reproduced``, ``not reproduced``);
`acceptance` checks the learning criteria the same way (the learning curves included).

Comparisons are *paired*: two configurations met the same test dialogues (same seed and index:
the same task and user profile), so the difference of their rewards is taken dialogue by
dialogue and its 95% t interval decides whether a difference is real ("significant": the
interval excludes 0) or within the noise. Means over seeds (each seed's mean, with a t
interval over the seeds) are given beside them, as the acceptance asks.

When a finding is not reproduced, `findings` also reports what the dialogues did (how they
ended: a wrong execution, the user giving up...), which is where the reason is to be read, and
measures it where it can: a learnt policy's CLASSIC loss seed by seed (training variance or a
systematic cost?); for finding 3, the control `scenarios.experiment.evaluation.CONTROL` (the
non-aware learner shown false-belief tasks in training) and the headroom left by the handcrafted
policies (the FB Avg.R that even a policy at the oracle's CLASSIC level would need to beat them).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from scenarios.experiment.evaluation import (
    BELIEF_AWARE,
    BOUNDS,
    CONFIGS,
    CONTROL,
    EvaluationResult,
)
from scenarios.simulation.metrics import ENDS, KINDS, Estimate, RewardConfig, ends

STUDY: Mapping[str, Mapping[str, tuple[float, float, float]]] = {
    "HDC": {"classic": (14.33, 4.81, 0.85), "fb": (9.78, 6.67, 0.72), "all": (12.97, 5.36, 0.82)},
    "BA-HDC": {"classic": (14.28, 4.86, 0.86), "fb": (13.05, 5.61, 0.83),
               "all": (13.92, 5.08, 0.85)},
    "LEARNT": {"classic": (17.62, 2.95, 0.93), "fb": (12.72, 5.94, 0.83),
               "all": (16.15, 3.85, 0.90)},
    "BA-LEARNT": {"classic": (17.69, 2.88, 0.93), "fb": (13.89, 4.78, 0.83),
                  "all": (16.55, 3.45, 0.90)},
}
"""Table 7.1 of the study: configuration -> task kind -> (Avg.R, Length, SuccR). Its Avg.R
does not charge two system turns (Avg.R ≈ 20·SuccR − Length + 2)."""

STUDY_REWARD = RewardConfig(uncharged_turns=2)
"""The study's way of counting the reward, for a like-for-like column."""

STATUSES = ("reproduced", "partly reproduced", "not reproduced")


def study_count_reward(result: EvaluationResult, config: str, kind: str) -> float:
    """A configuration's Avg.R counted as the study did (`STUDY_REWARD`: two turns not
    charged), over the test dialogues of one kind (``all``, ``classic``, ``fb``); NaN when
    there are none."""
    rewards = [STUDY_REWARD.reward(o.length, o.success) for o in result.outcomes(config)
               if kind == "all" or o.kind == kind]
    return float(np.mean(rewards)) if rewards else math.nan


@dataclass(frozen=True)
class Finding:
    """One hypothesis tested on the numbers.

    Attributes:
        key: a short id (``fb-belief-aware-better``...).
        claim: the study's claim.
        status: `STATUSES`.
        evidence: the numbers, one line per comparison.
        reason: why it is not (fully) reproduced, read from the dialogues; empty otherwise.
        data: the numbers as plain values (for the JSON).
    """

    key: str
    claim: str
    status: str
    evidence: tuple[str, ...]
    reason: str = ""
    data: dict[str, object] = field(default_factory=dict)

    def as_json(self) -> dict[str, object]:
        """Plain values."""
        return {"key": self.key, "claim": self.claim, "status": self.status,
                "evidence": list(self.evidence), "reason": self.reason, "data": self.data}


def _fmt(e: Estimate, digits: int = 2) -> str:
    return f"{e.mean:+.{digits}f} [{e.lo:+.{digits}f}, {e.hi:+.{digits}f}]"


def _status(hits: int, total: int, partial: int) -> str:
    if hits == total:
        return STATUSES[0]
    if hits > 0 or partial > 0:
        return STATUSES[1]
    return STATUSES[2]


def end_shares(result: EvaluationResult, config: str, kind: str) -> dict[str, float]:
    """How the test dialogues of a configuration ended, as shares
    (`scenarios.simulation.metrics.ENDS`)."""
    chosen = [o for o in result.outcomes(config) if kind == "all" or o.kind == kind]
    counts = ends(chosen)
    total = max(1, len(chosen))
    return {end: counts.get(end, 0) / total for end in ENDS}


def _pair(result: EvaluationResult, a: str, b: str, kind: str) -> dict[str, Estimate]:
    return {m: result.paired(a, b, kind, m) for m in ("avg_reward", "success_rate", "length")}


def _pair_line(a: str, b: str, kind: str, d: Mapping[str, Estimate]) -> str:
    return (f"{kind.upper()} {a} − {b}: Avg.R {_fmt(d['avg_reward'])}, SuccR "
            f"{_fmt(d['success_rate'])}, Length {_fmt(d['length'])} (paired, 95% CI)")


def _pair_data(d: Mapping[str, Estimate]) -> dict[str, list[float]]:
    return {m: e.as_list() for m, e in d.items()}


def _ends_reason(result: EvaluationResult, a: str, b: str, kind: str) -> str:
    ea, eb = end_shares(result, a, kind), end_shares(result, b, kind)
    parts = [f"{end} {ea[end]:.0%} vs {eb[end]:.0%}" for end in ENDS
             if abs(ea[end] - eb[end]) >= 0.05]
    if not parts:
        return ""
    return f"{kind.upper()} dialogues of {a} vs {b} ended: " + ", ".join(parts)


def _classic_reason(result: EvaluationResult, a: str, b: str) -> str:
    """Why ``a`` loses on CLASSIC tasks against ``b``: how the dialogues ended, and for learnt
    policies the difference seed by seed and the classic dialogues each was trained on (the
    protocol gives BA-LEARNT 20 fewer), which tell training variance from a systematic cost."""
    parts = [_ends_reason(result, a, b, "classic") or "significantly lower reward"]
    if a in result.training and b in result.training:
        seeds = sorted(set(result.main[a]) & set(result.main[b]))
        per_seed = []
        for seed in seeds:
            by_index = {o.index: o.reward for o in result.main[b][seed] if o.kind == "classic"}
            diffs = [o.reward - by_index[o.index] for o in result.main[a][seed]
                     if o.index in by_index and o.kind == "classic"]
            per_seed.append(f"{seed}: {np.mean(diffs):+.2f}" if diffs else f"{seed}: -")
        protocol = result.config.protocol_length
        classic = {n: sum(not result.config.schedule(n)(i) for i in range(protocol))
                   for n in (a, b)}
        parts.append(f"CLASSIC Avg.R {a} − {b} per training seed {', '.join(per_seed)}; "
                     f"classic training dialogues {a} {classic[a]}, {b} {classic[b]}")
    return f"{a} vs {b}: " + "; ".join(parts)


def _aware_pairs(result: EvaluationResult) -> list[tuple[str, str]]:
    """(belief-aware, non-aware) configuration pairs present in the result."""
    return [(a, b) for a, b in (("BA-HDC", "HDC"), ("BA-LEARNT", "LEARNT"))
            if a in result.main and b in result.main]


def finding_fb(result: EvaluationResult) -> Finding:
    """Finding 1: on FB tasks belief awareness helps (higher success, about a turn shorter),
    for the handcrafted and the learnt policies."""
    lines, data, reasons = [], {}, []
    hits = partial = 0
    pairs = _aware_pairs(result)
    for a, b in pairs:
        d = _pair(result, a, b, "fb")
        lines.append(_pair_line(a, b, "fb", d))
        data[f"{a} - {b}"] = _pair_data(d)
        better = d["avg_reward"].lo > 0
        full = better and d["success_rate"].mean > 0 and d["length"].mean < 0
        hits += full
        partial += better or d["avg_reward"].mean > 0
        if not full:
            why = _ends_reason(result, a, b, "fb")
            reasons.append(f"{a} vs {b}: " + (why or "the difference is within the noise"))
    return Finding("fb-belief-aware-better",
                   "On FB tasks, belief-aware beats non-aware (higher success, about one turn "
                   "shorter), for handcrafted and learnt policies.",
                   _status(hits, len(pairs), partial), tuple(lines), "; ".join(reasons), data)


def finding_classic(result: EvaluationResult) -> Finding:
    """Finding 2: on CLASSIC tasks belief awareness costs nothing (inside the CIs)."""
    lines, data, reasons = [], {}, []
    hits = 0
    pairs = _aware_pairs(result)
    for a, b in pairs:
        d = _pair(result, a, b, "classic")
        lines.append(_pair_line(a, b, "classic", d))
        data[f"{a} - {b}"] = _pair_data(d)
        costs_nothing = d["avg_reward"].hi >= 0  # not significantly worse
        hits += costs_nothing
        if not costs_nothing:
            reasons.append(_classic_reason(result, a, b))
    return Finding("classic-no-cost",
                   "On CLASSIC tasks, belief awareness costs nothing (differences inside the "
                   "CIs).", _status(hits, len(pairs), 0), tuple(lines), "; ".join(reasons), data)


def finding_learnt(result: EvaluationResult) -> Finding:
    """Finding 3: after 60 training dialogues the learnt policies beat the handcrafted ones
    overall (ALL Avg.R)."""
    lines, data, reasons = [], {}, []
    hits = partial = 0
    learnt = [a for a in ("LEARNT", "BA-LEARNT") if a in result.main]
    handcrafted = [b for b in ("HDC", "BA-HDC") if b in result.main]
    for a in learnt:
        failing, beaten_by = [], []
        for b in handcrafted:
            d = result.paired(a, b, "all", "avg_reward")
            sa, sb = result.seed_estimate(a), result.seed_estimate(b)
            lines.append(f"ALL Avg.R {a} − {b}: {_fmt(d)} (paired); means over seeds "
                         f"{sa.mean:.2f} [{sa.lo:.2f}, {sa.hi:.2f}] vs {sb.mean:.2f} "
                         f"[{sb.lo:.2f}, {sb.hi:.2f}]")
            data[f"{a} - {b}"] = {"avg_reward": d.as_list(),
                                  "seed_means": [sa.as_list(), sb.as_list()]}
            hits += d.lo > 0
            partial += d.mean > 0
            if d.lo <= 0:
                kinds = ", ".join(f"{k.upper()} {_fmt(result.paired(a, b, k, 'avg_reward'))}"
                                  for k in ("classic", "fb"))
                failing.append(f"vs {b} by kind {kinds}")
                beaten_by.append(b)
        if failing:
            shares = end_shares(result, a, "fb")
            ended = ", ".join(f"{e} {shares[e]:.0%}" for e in ENDS if shares[e] >= 0.005)
            reasons.append(f"{a}: " + "; ".join(failing) + f"; its FB dialogues ended {ended}"
                           + _shortfall_reason(result, a, beaten_by))
    return Finding("learnt-beat-handcrafted",
                   f"After {result.config.protocol_length} training dialogues, learnt policies "
                   "beat the handcrafted ones overall (ALL Avg.R).",
                   _status(hits, len(learnt) * len(handcrafted), partial), tuple(lines),
                   "; ".join(reasons), data)


def _kind_mean(result: EvaluationResult, config: str, kind: str) -> float:
    return result.metrics(config)[kind].avg_reward.mean


def _shortfall_reason(result: EvaluationResult, config: str, beaten_by: list[str]) -> str:
    """Why a learnt configuration does not beat the handcrafted ones in ``beaten_by``, from
    measurements: for a non-aware one, the control (the same learner shown false-belief tasks
    in training) and the headroom (the FB Avg.R that even a policy at the oracle's CLASSIC
    level would need); for a belief-aware one, how close the handcrafted one already is to
    the oracle."""
    parts = []
    has_oracle = "ORACLE" in result.main
    if BELIEF_AWARE[config]:
        if has_oracle:
            oracle = _kind_mean(result, "ORACLE", "all")
            parts.append("headroom: " + ", ".join(
                f"{b} is {oracle - _kind_mean(result, b, 'all'):.2f} below the oracle overall "
                f"({_kind_mean(result, b, 'all'):.2f} vs {oracle:.2f})" for b in beaten_by))
        return "".join(f". {p[0].upper()}{p[1:]}" for p in parts)
    if not result.config.schedule(config).adaptation_fb:
        parts.append(f"a non-aware summary state is the same on an FB task as on a classic one "
                     f"until an offer is refused (the robot's namesake matches, b(top) is high), "
                     f"and {config}'s {result.config.protocol_length} training dialogues had no "
                     "FB task, so it learnt to execute that namesake at once")
    if CONTROL in result.main:
        c = result.metrics(CONTROL)
        parts.append(f"the control {CONTROL} (the same learner given {result.config.adaptation} "
                     f"FB adaptation dialogues) scores CLASSIC {c['classic'].avg_reward.mean:.2f}, "
                     f"FB {c['fb'].avg_reward.mean:.2f}, ALL {c['all'].avg_reward.mean:.2f}; "
                     + ", ".join(f"{CONTROL} − {b} ALL {_fmt(result.paired(CONTROL, b))}"
                                 for b in beaten_by))
    if has_oracle:
        oracle = _kind_mean(result, "ORACLE", "classic")
        share = result.metrics("ORACLE")["classic"].dialogues / max(
            1, result.metrics("ORACLE")["all"].dialogues)
        if 0.0 < share < 1.0:
            needs = ", ".join(
                f"above {(_kind_mean(result, b, 'all') - share * oracle) / (1 - share):.2f} to "
                f"beat {b}" for b in beaten_by)
            non_aware = [config, *(n for n in ("HDC", CONTROL) if n in result.main)]
            best = max(non_aware, key=lambda n: _kind_mean(result, n, "fb"))
            parts.append(f"headroom: with {share:.0%} classic tasks, even a policy at the "
                         f"oracle's CLASSIC Avg.R ({oracle:.2f}) needs an FB Avg.R {needs} "
                         f"overall; the best non-aware FB Avg.R measured is "
                         f"{_kind_mean(result, best, 'fb'):.2f} ({best})")
    return "".join(f". {p[0].upper()}{p[1:]}" for p in parts)


def control_data(result: EvaluationResult) -> dict[str, object]:
    """The control's table and its paired differences (``evaluate --json``: ``control``)."""
    others = [n for n in ("LEARNT", "HDC", "BA-HDC") if n in result.main]
    return {"config": CONTROL, "table": _table(result.metrics(CONTROL)),
            "paired_avg_reward": {f"{CONTROL} - {b}": {k: result.paired(CONTROL, b, k).as_list()
                                                      for k in KINDS} for b in others}}


def findings(result: EvaluationResult) -> list[Finding]:
    """The study's three findings, tested."""
    return [finding_fb(result), finding_classic(result), finding_learnt(result)]


def curve_checks(result: EvaluationResult) -> list[Finding]:
    """The learning-curve criteria: BA-LEARNT reaches BA-HDC's Avg.R within the protocol's
    dialogues (median over seeds), and approaches the oracle with longer training."""
    checks: list[Finding] = []
    if "BA-LEARNT" not in result.curves or "BA-HDC" not in result.main:
        return checks
    curve = result.curve("BA-LEARNT")
    points = sorted(curve)
    protocol = result.config.protocol_length
    level = result.curve_level("BA-HDC")
    seed_levels = result.curve_seed_levels("BA-HDC")
    medians = {p: float(np.median(curve[p])) for p in points}
    reached = next((p for p in points if p <= protocol and medians[p] >= level), None)
    per_seed = []
    for i, level_i in enumerate(seed_levels):
        per_seed.append(next((p for p in points if curve[p][i] >= level_i), None))
    finite = [p if p is not None else math.inf for p in per_seed]
    median_first = float(np.median(finite)) if finite else math.inf
    status = STATUSES[0] if reached is not None else (
        STATUSES[1] if median_first <= points[-1] else STATUSES[2])
    checks.append(Finding(
        "curve-reaches-ba-hdc",
        f"BA-LEARNT reaches BA-HDC's Avg.R within {protocol} training dialogues (median over "
        "seeds).", status,
        (f"BA-HDC on the curve's test dialogues: {level:.2f}; BA-LEARNT median over seeds: "
         + ", ".join(f"{p}: {medians[p]:.2f}" for p in points),
         "first point at or above BA-HDC, per seed: "
         + ", ".join("never" if p is None else str(p) for p in per_seed)
         + f" (median {median_first:g})"),
        "" if reached is not None else
        f"the median curve stays below BA-HDC's level up to {protocol} dialogues",
        {"ba_hdc_level": round(level, 4), "median": {str(p): round(v, 4)
                                                     for p, v in medians.items()},
         "first_reached_per_seed": per_seed, "median_first_reached": median_first}))
    if "ORACLE" in result.main and points[-1] > protocol:
        oracle = result.curve_level("ORACLE")
        means = {p: float(np.mean(curve[p])) for p in points}
        gap_protocol, gap_end = oracle - means[protocol], oracle - means[points[-1]]
        closer = gap_end < gap_protocol
        checks.append(Finding(
            "curve-approaches-oracle",
            "With longer training BA-LEARNT approaches the oracle.",
            STATUSES[0] if closer else STATUSES[2],
            (f"oracle on the curve's test dialogues {oracle:.2f}; gap after {protocol} "
             f"dialogues {gap_protocol:.2f}, after {points[-1]} dialogues {gap_end:.2f} "
             "(mean over seeds)",),
            "" if closer else "the gap does not shrink with the training length tested",
            {"oracle_level": round(oracle, 4), "gap": {str(protocol): round(gap_protocol, 4),
                                                       str(points[-1]): round(gap_end, 4)}}))
    return checks


def acceptance(result: EvaluationResult) -> list[Finding]:
    """The learning criteria, tested (the learnt-vs-handcrafted one is finding 3)."""
    checks: list[Finding] = []
    if "BA-LEARNT" in result.main and "LEARNT" in result.main:
        d = _pair(result, "BA-LEARNT", "LEARNT", "fb")
        better = d["avg_reward"].lo > 0
        checks.append(Finding(
            "ba-learnt-beats-learnt-fb", "BA-LEARNT beats LEARNT on FB tasks.",
            STATUSES[0] if better else (STATUSES[1] if d["avg_reward"].mean > 0
                                        else STATUSES[2]),
            (_pair_line("BA-LEARNT", "LEARNT", "fb", d),),
            "" if better else _ends_reason(result, "BA-LEARNT", "LEARNT", "fb"),
            _pair_data(d)))
        d = _pair(result, "BA-LEARNT", "LEARNT", "classic")
        ok = d["avg_reward"].hi >= 0
        checks.append(Finding(
            "ba-learnt-classic-no-loss", "On CLASSIC tasks BA-LEARNT loses nothing against "
            "LEARNT.", STATUSES[0] if ok else STATUSES[2],
            (_pair_line("BA-LEARNT", "LEARNT", "classic", d),),
            "" if ok else _classic_reason(result, "BA-LEARNT", "LEARNT"),
            _pair_data(d)))
    return checks + curve_checks(result)


# ---------------------------------------------------------------------- the JSON


def _table(metrics: Mapping[str, object]) -> dict[str, object]:
    return {kind: metrics[kind].as_table() for kind in KINDS}  # type: ignore[attr-defined]


def asr_error_rates(result: EvaluationResult) -> dict[str, float]:
    """The measured semantic error rate of each asr condition the evaluation tested."""
    if not result.asr:
        return {}
    from scenarios.simulation.asr_model import load_asr_model

    model = load_asr_model(result.config.error_model_file)
    return {c: model.condition(c).error_rate for c in result.asr}


def asr_data(result: EvaluationResult) -> dict[str, object]:
    """The ``asr_channel`` object of the JSON: per condition, the measured error rate and the
    table of every configuration through that channel."""
    rates = asr_error_rates(result)
    return {"file": result.config.error_model_file or "bundled",
            "conditions": {c: {"measured_error_rate": round(rates[c], 4),
                               "table": {n: _table(result.asr_metrics(n, c))
                                         for n in result.names if n in result.asr[c]}}
                           for c in result.asr}}


REPAIR_PAIRS = (("BA-HDC", "HDC"), ("BA-LEARNT", "LEARNT"))
"""The belief-aware configurations' repair rates beside the non-aware ones'."""


def repair_lines(result: EvaluationResult) -> list[str]:
    """What the belief repair rate shows, one line each: BA-HDC's repair rate on FB tasks
    beside HDC's (and BA-LEARNT's beside LEARNT's), paired; and with
    `EvaluationConfig.repair_bonus`, what the learners trained with the bonus do."""
    lines = []
    for a, b in REPAIR_PAIRS:
        if a in result.main and b in result.main:
            ra, rb = (result.metrics(n)["fb"].belief_repair for n in (a, b))
            lines.append(f"FB repair rate {a} {ra.mean:.2f} [{ra.lo:.2f}, {ra.hi:.2f}] vs {b} "
                         f"{rb.mean:.2f} [{rb.lo:.2f}, {rb.hi:.2f}]: paired difference "
                         f"{_fmt(result.paired(a, b, 'fb', 'belief_repair'))}")
    bonus = result.config.repair_bonus
    for name in result.bonus:
        m, base = result.bonus_metrics(name)["fb"], result.metrics(name)["fb"]
        d = {metric: result.paired_bonus(name, "fb", metric)
             for metric in ("belief_repair", "success_rate", "length", "avg_reward")}
        lines.append(
            f"{name} trained with repair bonus {bonus:g}: FB repair {m.belief_repair.mean:.2f} "
            f"vs {base.belief_repair.mean:.2f} without ({_fmt(d['belief_repair'])}), FB SuccR "
            f"{m.success_rate.mean:.2f} vs {base.success_rate.mean:.2f} "
            f"({_fmt(d['success_rate'])}), FB Length {m.length.mean:.2f} vs "
            f"{base.length.mean:.2f} ({_fmt(d['length'])}), FB Avg.R without the bonus "
            f"{_fmt(d['avg_reward'])} (paired, 95% CI)")
    return lines


def repair_data(result: EvaluationResult) -> dict[str, object]:
    """The belief repair rates for the JSON: ``{"fb": {config: [mean, lo, hi]}, "paired":
    {"BA-HDC - HDC": [mean, lo, hi], ...}, "bonus": None or {"repair_bonus", "configs":
    {config: table}, "paired_fb": {config: {metric: [mean, lo, hi]}}}, "lines": [...]}``."""
    bonus = None
    if result.bonus:
        bonus = {
            "repair_bonus": result.config.repair_bonus,
            "configs": {n: _table(result.bonus_metrics(n)) for n in result.bonus},
            "paired_fb": {n: {m: result.paired_bonus(n, "fb", m).as_list()
                              for m in ("belief_repair", "success_rate", "length",
                                        "avg_reward")} for n in result.bonus},
        }
    return {
        "fb": {n: result.metrics(n)["fb"].belief_repair.as_list() for n in result.names},
        "paired": {f"{a} - {b}": result.paired(a, b, "fb", "belief_repair").as_list()
                   for a, b in REPAIR_PAIRS if a in result.main and b in result.main},
        "bonus": bonus,
        "lines": repair_lines(result),
    }


def document(result: EvaluationResult) -> dict[str, object]:
    """The ``evaluate --json`` document: ``{"configs": {"HDC": {"classic": {"avg_reward":
    [mean, lo, hi], "length": [...], "success_rate": [...]}, "fb": ..., "all": ...}, ...},
    "bounds": {"ORACLE": ..., "RANDOM": ...}, "study": ..., "seed_means": ...,
    "error_rates": ..., "learning_curves": ..., "findings": [...], "acceptance": [...],
    "control": {"config": "LEARNT-FB", "table": ..., "paired_avg_reward": ...} or None,
    "protocol": ..., "belief_repair": ... (`repair_data`), "elapsed_s": ...}``, and
    ``"asr_channel"`` (`asr_data`) when the measured speech channel was tested. Each table's
    cells also have ``"belief_repair"`` (the RepR rate, [mean, lo, hi])."""
    configs = {n: _table(result.metrics(n)) for n in CONFIGS if n in result.main}
    bounds = {n: _table(result.metrics(n)) for n in BOUNDS if n in result.main}
    study_count = {name: {kind: round(study_count_reward(result, name, kind), 4)
                          for kind in KINDS} for name in result.names}
    rates: dict[str, object] = {}
    for rate in result.config.error_rates:
        table = {}
        for name in result.names:
            try:
                table[name] = _table(result.metrics(name, rate))
            except KeyError:
                continue
        rates[f"{rate:g}"] = table
    curves: dict[str, object] = {}
    for name in result.curves:
        curve = result.curve(name)
        curves[name] = {
            "points": sorted(curve),
            "per_seed": {str(p): [round(v, 4) for v in values] for p, values in
                         sorted(curve.items())},
            "mean": [round(float(np.mean(curve[p])), 4) for p in sorted(curve)],
            "training_reward_moving_average": {
                str(seed): [round(float(v), 4) for v in run.curve(10)]
                for seed, run in sorted(result.training.get(name, {}).items())},
        }
    levels = {n: round(result.curve_level(n), 4) for n in ("HDC", "BA-HDC", "ORACLE")
              if n in result.main}
    extra = {"asr_channel": asr_data(result)} if result.asr else {}
    return {
        "configs": configs,
        "bounds": bounds,
        "study": {n: {k: dict(zip(METRIC_NAMES, v, strict=True)) for k, v in kinds.items()}
                  for n, kinds in STUDY.items()},
        "avg_reward_study_count": study_count,
        "seed_means": {n: {k: result.seed_estimate(n, k).as_list() for k in KINDS}
                       for n in result.names},
        "ends": {n: {k: end_shares(result, n, k) for k in KINDS} for n in result.names},
        "error_rates": rates,
        "learning_curves": {"curves": curves, "levels": levels,
                            "test_dialogues_per_seed": result.curve_size},
        "findings": [f.as_json() for f in findings(result)],
        "acceptance": [f.as_json() for f in acceptance(result)],
        "control": control_data(result) if CONTROL in result.main else None,
        "protocol": result.config.as_dict(),
        "scenario": result.scenario,
        "reward": "Avg.R = 20·SuccR − Length: every system turn charged (greeting and final "
                  "execute included); avg_reward_study_count leaves two turns uncharged as "
                  "the study did",
        "belief_repair": repair_data(result),
        "elapsed_s": round(result.elapsed_s, 2),
        **extra,
    }


METRIC_NAMES = ("avg_reward", "length", "success_rate")

__all__ = [
    "STATUSES",
    "STUDY",
    "STUDY_REWARD",
    "Finding",
    "acceptance",
    "asr_data",
    "asr_error_rates",
    "control_data",
    "curve_checks",
    "document",
    "end_shares",
    "findings",
    "repair_data",
    "repair_lines",
    "study_count_reward",
]
