"""The outputs of ``bahis evaluate``: the terminal summary, ``report.md``, the learning-curve
plot and the JSON, each written atomically (a temporary file in the same directory, then
``os.replace``), so an interrupted run never leaves half a report where a whole one was.

The plot uses Matplotlib's object API on an Agg canvas (no pyplot, no global backend switch):
left, the greedy test Avg.R of the learnt policies against the number of training dialogues
(mean over seeds, band ± one standard deviation over seeds) with HDC, BA-HDC and the oracle on
the same test dialogues as horizontal lines; right, the reward of the training dialogues
themselves (moving average over 10, exploration included, with the expert users).
"""

from __future__ import annotations

import io
import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from scenarios.experiment.evaluation import CONFIGS, CONTROL, LEARNT_CONFIGS, EvaluationResult
from scenarios.experiment.findings import (
    STUDY,
    Finding,
    acceptance,
    asr_error_rates,
    document,
    end_shares,
    findings,
    repair_lines,
    study_count_reward,
)
from scenarios.experiment.jobs import Bench
from scenarios.files import atomic_write_bytes, atomic_write_text
from scenarios.simulation.metrics import ENDS, KINDS, Estimate, study_table

if TYPE_CHECKING:
    from matplotlib.figure import Figure

REPORT = "report.md"
JSON = "evaluation.json"
PLOT = "learning_curves.png"
_LABEL = {"classic": "CLASSIC", "fb": "FB", "all": "ALL"}


def clean_json(value: object) -> object:
    """The document with NaN and infinities as null (strict JSON)."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {str(k): clean_json(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [clean_json(v) for v in value]
    if isinstance(value, (np.floating, np.integer)):
        return clean_json(value.item())
    return value


def evaluation_json(result: EvaluationResult) -> dict[str, object]:
    """The ``evaluate --json`` document (`scenarios.experiment.findings.document`), strict JSON:
    NaN and infinities as null."""
    return {str(key): clean_json(value) for key, value in document(result).items()}


# ---------------------------------------------------------------------- text


def _num(value: float, digits: int = 2) -> str:
    return f"{value:.{digits}f}" if math.isfinite(value) else "-"


def _ci(e: Estimate, digits: int = 2) -> str:
    if not math.isfinite(e.mean):
        return "-"
    return f"{e.mean:.{digits}f} [{e.lo:.{digits}f}, {e.hi:.{digits}f}]"


def study_shaped(result: EvaluationResult) -> str:
    """Our table in the study's shape (`scenarios.simulation.metrics.study_table`)."""
    return study_table({name: result.metrics(name) for name in result.names})


def study_figures() -> str:
    """The study's Table 7.1 in the same shape."""
    names = list(STUDY)
    rows = [["task", *(f"{n} R / len / succ" for n in names)]]
    for kind in KINDS:
        rows.append([_LABEL[kind], *(" / ".join(f"{v:.2f}" for v in STUDY[n][kind])
                                     for n in names)])
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip()
             for r in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def _status_line(f: Finding) -> str:
    return f"[{f.status}] {f.claim}"


def text_summary(result: EvaluationResult) -> str:
    """The table, the study's figures and the findings, for the terminal (``bahis evaluate``
    and the end of ``bahis demo``)."""
    c = result.config
    out = [
        f"Evaluation on {result.scenario}: {c.seeds} training seed(s) x (LEARNT, BA-LEARNT) "
        f"trained {c.classic}+{c.adaptation} dialogues with the expert users; "
        f"{c.per_seed * c.seeds} test dialogues per configuration (six test users, "
        f"{c.fb_ratio:.0%} FB, error rate {c.error_rate:g}); {result.elapsed_s:.0f} s",
        "",
        "Ours (Avg.R / Length / SuccR, 95% CIs below; every system turn charged):",
        study_shaped(result),
        "",
        "The study's Table 7.1 (two turns not charged: add 2 to our Avg.R to compare):",
        study_figures(),
        "",
        "Findings:",
    ]
    for f in findings(result):
        out.append("  " + _status_line(f))
        out += [f"      {line}" for line in f.evidence]
        if f.reason:
            out.append(f"      reason: {f.reason}")
    out.append("Belief repair (RepR: her belief about the task object agrees with the robot's "
               "when the dialogue ends):")
    out += [f"  {line}" for line in repair_lines(result)]
    checks = acceptance(result)
    if checks:
        out.append("Learning and acceptance checks:")
        for f in checks:
            out.append("  " + _status_line(f))
            out += [f"      {line}" for line in f.evidence]
    return "\n".join(out)


# ---------------------------------------------------------------------- markdown


def _md_table(headers: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    lines = ["| " + " | ".join(headers) + " |", "| " + " | ".join("---" for _ in headers) + " |"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def _metric_tables(result: EvaluationResult) -> list[str]:
    parts = []
    metrics = {n: result.metrics(n) for n in result.names}
    for title, attr in (("Avg.R", "avg_reward"), ("Length (system turns)", "length"),
                        ("SuccR", "success_rate"),
                        ("RepR (belief repair: her belief about the task object agrees with "
                         "the robot's at the end)", "belief_repair")):
        rows = [[_LABEL[k], *(_ci(getattr(metrics[n][k], attr)) for n in result.names)]
                for k in KINDS]
        parts.append(f"**{title}** (mean [95% CI])\n\n" + _md_table(["task", *result.names],
                                                                      rows))
    return parts


def _comparison(result: EvaluationResult) -> str:
    rows = []
    for name in STUDY:
        if name not in result.main:
            continue
        metrics = result.metrics(name)
        for kind in KINDS:
            study_count = study_count_reward(result, name, kind)
            m = metrics[kind]
            s = STUDY[name][kind]
            rows.append([name, _LABEL[kind], _num(m.avg_reward.mean), _num(study_count),
                         _num(s[0]), _num(m.length.mean), _num(s[1]),
                         _num(m.success_rate.mean), _num(s[2]), _num(m.belief_repair.mean)])
    return _md_table(["config", "task", "Avg.R ours", "Avg.R ours, study's count",
                      "Avg.R study", "Length ours", "Length study", "SuccR ours",
                      "SuccR study", "RepR ours"], rows)


def _seed_table(result: EvaluationResult) -> str:
    seeds = list(result.config.seed_list)
    rows = []
    for name in result.names:
        runs = result.main[name]
        per_seed = [np.mean([o.reward for o in runs[s]]) if runs.get(s) else math.nan
                    for s in seeds]
        rows.append([name, *(_num(float(v)) for v in per_seed),
                     _ci(result.seed_estimate(name, "all")),
                     _ci(result.seed_estimate(name, "fb")),
                     _ci(result.seed_estimate(name, "classic"))])
    return _md_table(["config", *(f"seed {s}" for s in seeds), "ALL (over seeds)",
                      "FB (over seeds)", "CLASSIC (over seeds)"], rows)


def _finding_md(number: str, f: Finding) -> str:
    lines = [f"### {number} {f.claim}", "", f"**{f.status.capitalize()}.**", ""]
    lines += [f"- {line}" for line in f.evidence]
    if f.reason:
        lines += ["", f"Reason (from the dialogues): {f.reason}"]
    return "\n".join(lines)


def _rates_table(result: EvaluationResult) -> str:
    rows = []

    def row(label: str, m: dict) -> list[str]:
        return [label, name, _num(m["classic"].avg_reward.mean), _num(m["fb"].avg_reward.mean),
                _ci(m["all"].avg_reward), _num(m["all"].length.mean),
                _num(m["all"].success_rate.mean), str(m["all"].dialogues)]

    for rate in result.config.error_rates:
        for name in result.names:
            try:
                m = result.metrics(name, rate)
            except KeyError:
                continue
            rows.append(row(f"{rate:g}", m))
    rates = asr_error_rates(result)
    for condition in result.asr:
        for name in result.names:
            if name in result.asr[condition]:
                rows.append(row(f"asr {condition} (measured {rates[condition]:.2f})",
                                result.asr_metrics(name, condition)))
    return _md_table(["error rate", "config", "CLASSIC Avg.R", "FB Avg.R", "ALL Avg.R [CI]",
                      "ALL Length", "ALL SuccR", "dialogues"], rows)


def _curve_table(result: EvaluationResult) -> str:
    names = [n for n in ("LEARNT", "BA-LEARNT") if n in result.curves]
    curves = {n: result.curve(n) for n in names}
    points = sorted(set().union(*(set(c) for c in curves.values()))) if curves else []
    rows = []
    for p in points:
        row = [str(p)]
        for n in names:
            values = curves[n].get(p, [])
            if values:
                sd = float(np.std(values, ddof=1)) if len(values) > 1 else 0.0
                row.append(f"{np.mean(values):.2f} ± {sd:.2f} (median {np.median(values):.2f})")
            else:
                row.append("-")
        rows.append(row)
    levels = ", ".join(f"{n} {result.curve_level(n):.2f}" for n in ("HDC", "BA-HDC", "ORACLE")
                       if n in result.main)
    return (_md_table(["training dialogues", *(f"{n} Avg.R (mean ± sd over seeds)"
                                              for n in names)], rows)
            + f"\n\nReference levels on the same test dialogues: {levels}.")


def _ends_table(result: EvaluationResult) -> str:
    rows = []
    for name in result.names:
        for kind in ("classic", "fb"):
            shares = end_shares(result, name, kind)
            rows.append([name, _LABEL[kind], *(f"{shares[e]:.0%}" for e in ENDS)])
    return _md_table(["config", "task", *ENDS], rows)


def _control_section(result: EvaluationResult) -> str:
    """The control beside the configurations it explains, and its paired differences."""
    c = result.config
    names = [n for n in ("HDC", "BA-HDC", "LEARNT", CONTROL) if n in result.main]
    rows = []
    for name in names:
        m = result.metrics(name)
        rows.append([name, *(f"{_ci(m[k].avg_reward)} / {m[k].length.mean:.2f} / "
                             f"{m[k].success_rate.mean:.2f}" for k in KINDS)])
    paired = [f"- {CONTROL} − {b}: " + ", ".join(
        f"{_LABEL[k]} {_ci(result.paired(CONTROL, b, k))}" for k in KINDS)
        for b in names if b != CONTROL]
    return "\n".join([
        f"Not in the study. {CONTROL} is the non-aware LEARNT learner trained with "
        f"BA-LEARNT's schedule: {c.classic} classic dialogues, then {c.adaptation} "
        "false-belief ones, with the same expert users and seeds; tested greedily on the main "
        "table's dialogues. It tells what LEARNT's training data cost it (the study's protocol "
        "shows LEARNT no false-belief task) from what a summary state without d-status allows.",
        "", _md_table(["config", *(f"{_LABEL[k]} Avg.R [CI] / Length / SuccR" for k in KINDS)],
                      rows),
        "", "Paired differences of Avg.R (95% CI):", "", *paired])


RECOMMENDED_SEEDS = 5
"""Fewer training seeds than this and the over-seeds interval says little (`seed_interval_note`)."""


def seed_interval_note(seeds: int) -> str:
    """How to read the "(over seeds)" intervals of the seeds table, for ``seeds`` seeds."""
    note = ("The \"(over seeds)\" columns are the mean of the seeds' means with a 95% Student's t "
            "interval over those means, so they say how much the result depends on training, "
            f"not on the test dialogues; {seeds} seed{'s' if seeds != 1 else ''} give "
            f"{max(seeds - 1, 0)} degree{'s' if seeds != 2 else ''} of freedom.")
    if seeds < 2:
        return note + (" With one seed there is no spread to measure: the interval is the mean "
                       "itself, not a sign of certainty. Run at least "
                       f"{RECOMMENDED_SEEDS} seeds (`--seeds {RECOMMENDED_SEEDS}`) to see how "
                       "much training varies.")
    if seeds < RECOMMENDED_SEEDS:
        from scipy import stats

        factor = float(stats.t.ppf(0.975, seeds - 1) / stats.norm.ppf(0.975))
        return note + (f" With only {seeds} seeds the interval is wide ({factor:.1f} times as "
                       "wide as the same spread would give with many seeds) and its own width "
                       "is uncertain: a difference it does not show may still be there. Use at "
                       f"least {RECOMMENDED_SEEDS} seeds (`--seeds {RECOMMENDED_SEEDS}`, the "
                       "default) before drawing conclusions from it; the pooled intervals above "
                       "rest on every test dialogue and stay narrow.")
    return note


def _repair_section(result: EvaluationResult) -> str:
    """The belief repair rates, and the run with the repair bonus when there is one."""
    c = result.config
    parts = [
        "Not in the study, whose reward never asks whether the person still believes something "
        "false after the dialogue. RepR is the share of test dialogues that end (before the "
        "robot carries the command out) with the user's belief about the task object's "
        "location agreeing with the robot's; on FB tasks, the share of false beliefs the "
        "dialogue repaired (Wilson 95% CIs).", "",
        _md_table(["task", *result.names],
                  [[_LABEL[k], *(_ci(result.metrics(n)[k].belief_repair) for n in result.names)]
                   for k in KINDS]), ""]
    if result.bonus:
        names = list(result.bonus)
        rows = []
        for name in names:
            for label, metrics in ((name, result.metrics(name)),
                                   (f"{name} + repair bonus", result.bonus_metrics(name))):
                rows.append([label, *(f"{_ci(metrics[k].avg_reward)} / {metrics[k].length.mean:.2f}"
                                      f" / {metrics[k].success_rate.mean:.2f} / "
                                      f"{metrics[k].belief_repair.mean:.2f}" for k in KINDS)])
        parts += [
            f"### Rewarding repair: a bonus of {c.repair_bonus:g}", "",
            f"The trained configurations trained again for the protocol's {c.protocol_length} "
            f"dialogues (same seeds, schedules and users) with a bonus of {c.repair_bonus:g} "
            "at the end of every false-belief dialogue that leaves her belief repaired "
            "(`RewardConfig(repair_bonus=...)`), then tested greedily on the main table's "
            "dialogues. Avg.R is counted without the bonus, as in the main table.", "",
            _md_table(["config", *(f"{_LABEL[k]} Avg.R [CI] / Length / SuccR / RepR"
                                   for k in KINDS)], rows), ""]
    parts += ["What it shows:", "", *(f"- {line}" for line in repair_lines(result))]
    return "\n".join(parts)


def markdown(result: EvaluationResult, plot: str | None = PLOT,
             examples: dict[str, str] | None = None) -> str:
    """The whole report (``examples``: `failure_examples`)."""
    c = result.config
    parts = [
        f"# bahis evaluation: {result.scenario}",
        "",
        f"Protocol: for each of {c.seeds} training seeds "
        f"({', '.join(map(str, c.seed_list))}), LEARNT and BA-LEARNT learnt online from "
        f"scratch by KTD-SARSA with Bonus-Greedy exploration: {c.classic} classic dialogues, "
        f"then {c.adaptation} adaptation dialogues (classic for LEARNT, false-belief for "
        "BA-LEARNT) with the two expert users. Test: the six test user profiles in turn, "
        f"{c.fb_ratio:.0%} false-belief tasks, semantic error rate {c.error_rate:g}, "
        f"{c.per_seed} test dialogues per seed and configuration ({c.per_seed * c.seeds} per "
        "configuration), the same dialogues (task, user) for every configuration; learnt "
        "policies greedy. 95% CIs pooled over the test dialogues of every seed (Student's t "
        "for Avg.R and Length, Wilson for SuccR).",
        "",
        "Reward: −1 per system turn, +20 when the robot executes exactly the user's command. "
        "Length counts every system turn, the greeting and the final execute included, and "
        "every turn is charged, so Avg.R = 20·SuccR − Length. The study did not charge two "
        "turns (its cells satisfy Avg.R ≈ 20·SuccR − Length + 2); the column \"study's "
        "count\" recomputes ours that way.",
        "",
        f"KTD-SARSA: {json.dumps(c.ktd.as_dict())}.",
        "",
        f"Wall time: {result.elapsed_s:.0f} s with {c.workers} worker process(es).",
        "",
        "## The table (ours)",
        "",
        "```",
        study_shaped(result),
        "```",
        "",
        *(p + "\n" for p in _metric_tables(result)),
        "## Beside the study's Table 7.1",
        "",
        _comparison(result),
        "",
        "## Means over seeds (Avg.R)",
        "",
        _seed_table(result),
        "",
        seed_interval_note(c.seeds),
        "",
        "## The study's findings",
        "",
    ]
    for i, f in enumerate(findings(result), 1):
        parts += [_finding_md(f"{i}.", f), ""]
    checks = acceptance(result)
    if checks:
        parts += ["## Learning and the other acceptance checks", ""]
        for f in checks:
            parts += [_finding_md("-", f), ""]
    if CONTROL in result.main:
        parts += [f"## A control: LEARNT with false-belief adaptation ({CONTROL})", "",
                  _control_section(result), ""]
    parts += ["## Belief repair", "", _repair_section(result), ""]
    if c.error_rates:
        parts += ["## Across semantic error rates", "",
                  f"The same policies tested at each rate ({c.sweep_per_seed * c.seeds} test "
                  f"dialogues per configuration; the main rate {c.error_rate:g} reuses the "
                  "main runs). Rows marked asr go through the channel measured on bahis's own "
                  "recogniser (the asr error model of each noise condition, its measured "
                  "semantic error rate in brackets) instead of the uniform one.", "",
                  _rates_table(result), ""]
    if result.curves:
        parts += ["## Learning curves", "",
                  f"Greedy test Avg.R after n training dialogues, on the first "
                  f"{result.curve_size} test dialogues of each seed; after {c.protocol_length} "
                  f"dialogues both policies train on with the test mix ({c.fb_ratio:.0%} FB), "
                  f"up to {c.curve_dialogues}.", ""]
        if plot:
            parts += [f"![learning curves]({plot})", ""]
        parts += [_curve_table(result), ""]
    parts += ["## How the test dialogues ended", "", _ends_table(result), ""]
    if examples:
        parts += ["## Failed false-belief dialogues, one per configuration", "",
                  "The user's act as meant, and what the robot heard when the channel "
                  "confused it.", ""]
        for name, text in examples.items():
            parts += [f"**{name}**, {text.splitlines()[0]}", "", "```",
                      *text.splitlines()[1:], "```", ""]
    return "\n".join(parts)


def failure_examples(result: EvaluationResult) -> dict[str, str]:
    """The first failed false-belief test dialogue of each configuration (first seed),
    replayed as text: where to read why a configuration fails."""
    seed = result.config.seed_list[0]
    bench: Bench | None = None
    examples: dict[str, str] = {}
    for name in CONFIGS:
        failed = [o for o in result.main.get(name, {}).get(seed, [])
                  if o.kind == "fb" and not o.success]
        if not failed:
            continue
        weights = None
        if name in LEARNT_CONFIGS:
            weights = result.training[name][seed].snapshots[result.config.protocol_length]
        bench = bench or Bench(result.scenario, result.config)
        outcome, text = bench.transcript(name, seed, failed[0].index, weights)
        note = "" if outcome == failed[0] else " (replay differs from the run!)"
        examples[name] = (f"test dialogue {failed[0].index} of seed {seed}: {outcome.end}, "
                          f"{outcome.length} turns{note}\n{text}")
    return examples


# ---------------------------------------------------------------------- plot


def png_bytes(figure: Figure) -> bytes:
    """A matplotlib figure laid out and rendered as PNG bytes, to be written atomically."""
    figure.tight_layout()
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png")
    return buffer.getvalue()


def plot_png(result: EvaluationResult) -> bytes:
    """The learning curves as a PNG (see the module docstring)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=(11, 4.2), dpi=110)
    FigureCanvasAgg(figure)
    left, right = figure.subplots(1, 2)
    colours = {"LEARNT": "tab:blue", "BA-LEARNT": "tab:red"}
    for name in ("LEARNT", "BA-LEARNT"):
        if name not in result.curves:
            continue
        curve = result.curve(name)
        points = sorted(curve)
        values = np.array([curve[p] for p in points], dtype=float)
        mean = values.mean(axis=1)
        sd = values.std(axis=1, ddof=1) if values.shape[1] > 1 else np.zeros_like(mean)
        left.plot(points, mean, marker="o", color=colours[name], label=name)
        left.fill_between(points, mean - sd, mean + sd, color=colours[name], alpha=0.2)
        runs = result.training.get(name, {})
        if runs:
            curves = np.array([run.curve(10) for _, run in sorted(runs.items())])
            x = np.arange(1, curves.shape[1] + 1)
            m = curves.mean(axis=0)
            s = curves.std(axis=0, ddof=1) if curves.shape[0] > 1 else np.zeros_like(m)
            right.plot(x, m, color=colours[name], label=name)
            right.fill_between(x, m - s, m + s, color=colours[name], alpha=0.2)
    styles = {"HDC": ("tab:gray", "--"), "BA-HDC": ("tab:green", "--"),
              "ORACLE": ("black", ":")}
    for name, (colour, style) in styles.items():
        if name in result.main:
            left.axhline(result.curve_level(name), color=colour, linestyle=style,
                         label=f"{name} ({result.curve_level(name):.1f})")
    for axis in (left, right):
        axis.axvline(result.config.protocol_length, color="0.6", linewidth=0.8)
        axis.set_xlabel("training dialogues")
        axis.grid(alpha=0.3)
    left.set_ylabel("test Avg.R (greedy, six test users)")
    left.set_title("Greedy test reward (mean ± sd over seeds)")
    right.set_ylabel("training reward (moving average of 10)")
    right.set_title("Online training reward, expert users")
    left.legend(fontsize=8, loc="lower right")
    right.legend(fontsize=8, loc="lower right")
    return png_bytes(figure)


def write_outputs(result: EvaluationResult, out_dir: Path) -> dict[str, Path]:
    """``report.md``, ``evaluation.json`` and ``learning_curves.png`` in ``out_dir``."""
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = {"json": atomic_write_text(out_dir / JSON,
                                       json.dumps(evaluation_json(result), indent=1,
                                                  ensure_ascii=False) + "\n")}
    plot = None
    if result.curves:
        paths["plot"] = atomic_write_bytes(out_dir / PLOT, plot_png(result))
        plot = PLOT
    paths["report"] = atomic_write_text(out_dir / REPORT,
                                        markdown(result, plot, failure_examples(result)))
    return paths


__all__ = [
    "JSON",
    "PLOT",
    "REPORT",
    "clean_json",
    "evaluation_json",
    "failure_examples",
    "markdown",
    "plot_png",
    "seed_interval_note",
    "study_figures",
    "study_shaped",
    "text_summary",
    "write_outputs",
]
