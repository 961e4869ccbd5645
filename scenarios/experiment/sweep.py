"""``bahis sweep``: the experiment's configurations over seeds × error rates × user profiles.

A *cell* is one configuration (HDC, BA-HDC, LEARNT, BA-LEARNT, or a bound) tested on
``dialogues`` test dialogues with one seed, one semantic error rate and one simulated user
profile. The learnt configurations are trained once per seed with the study's protocol (40
classic + 20 adaptation dialogues with the expert users, `scenarios.experiment.training`) and
tested greedily in each of their cells. The jobs are the experiment's own
(`scenarios.experiment.jobs`: one training run, or one block of test dialogues), so a cell gives
exactly the numbers `bahis evaluate`'s machinery gives for the same parameters, and they run on
the local worker processes or on a Ray cluster (`scenarios.backends`) with the same result.

Test dialogue ``i`` of a cell with seed ``s`` draws from ``SeedSequence(s + test_seed_offset,
spawn_key=(i,))``: the cells of one seed, error rate and profile meet the same tasks, whatever
the configuration (paired). A profile with its own error rate (the expert users) is heard at
that rate in every cell.

Outputs (`write_sweep`): ``sweep.md`` and ``sweep.json`` (one row per cell: Avg.R, Length, SuccR
with 95% CIs, and the FB belief repair rate), ``sweep.png`` (SuccR and FB repair rate against the
error rate, one panel per profile, one line per configuration, pooled over seeds with the 95%
interval as a band).

Example::

    result = run_sweep("flat", SweepConfig(seeds=(0, 1), error_rates=(0.0, 0.3),
                                           profiles=("terse", "verbose")))
    write_sweep(result, Path("sweep/"))
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

from scenarios.backends import LOCAL, Backend
from scenarios.experiment.evaluation import (
    BOUNDS,
    CONFIGS,
    LEARNT_CONFIGS,
    EvaluationConfig,
    EvaluationError,
)
from scenarios.experiment.jobs import Job, _TestJob, _TrainJob, dispatch
from scenarios.experiment.report import clean_json, png_bytes
from scenarios.experiment.training import TrainingResult
from scenarios.files import atomic_write_bytes, atomic_write_text
from scenarios.format.model import Scenario
from scenarios.simulation.metrics import KindMetrics, Outcome, summarise
from scenarios.simulation.profiles import TEST_PROFILES
from scenarios.simulation.profiles import profile as user_profile

JSON = "sweep.json"
MARKDOWN = "sweep.md"
PLOT = "sweep.png"

Cell = tuple[str, int, float, str]
"""(configuration, seed, error rate, profile)."""


@dataclass(frozen=True)
class SweepConfig:
    """The grid of a sweep.

    Attributes:
        seeds: the seeds (training seeds of the learnt configurations; test seed = seed +
            ``test_seed_offset``).
        error_rates: the channel's semantic error rates.
        profiles: simulated user profiles by name (`scenarios.simulation.profiles.PROFILES`).
        configs: the configurations (and bounds: ORACLE, RANDOM) to test.
        dialogues: test dialogues per cell.
        fb_ratio: the share of false-belief test tasks.
        workers: local worker processes (on Ray started here: its CPUs).
        test_seed_offset: as in `EvaluationConfig`.
    """

    seeds: tuple[int, ...] = (0, 1, 2)
    error_rates: tuple[float, ...] = (0.0, 0.15, 0.3, 0.45)
    profiles: tuple[str, ...] = tuple(p.name for p in TEST_PROFILES)
    configs: tuple[str, ...] = CONFIGS
    dialogues: int = 60
    fb_ratio: float = 0.3
    workers: int = 2
    test_seed_offset: int = 10_000
    evaluation: EvaluationConfig = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        for name in ("seeds", "error_rates", "profiles", "configs"):
            value = getattr(self, name)
            if not isinstance(value, tuple) or not value:
                raise EvaluationError(f"sweep {name.replace('_', '-')}: at least one value "
                                      f"is needed, got {value!r}")
            if len(set(value)) != len(value):
                raise EvaluationError(f"sweep {name.replace('_', '-')}: a value is repeated "
                                      f"in {list(value)}")
        for seed in self.seeds:
            if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
                raise EvaluationError(f"sweep seeds must be integers >= 0, got {seed!r}")
        for name in self.profiles:
            user_profile(name)  # unknown names raise with a did-you-mean
        known = (*CONFIGS, *BOUNDS)
        for name in self.configs:
            if name not in known:
                raise EvaluationError(f"sweep configs: unknown configuration {name!r} "
                                      f"(known: {', '.join(known)})")
        if isinstance(self.dialogues, bool) or not isinstance(self.dialogues, int) \
                or self.dialogues < 1:
            raise EvaluationError(f"sweep dialogues must be an integer >= 1, "
                                  f"got {self.dialogues!r}")
        # the experiment's parameters behind the jobs (validates the rates and the workers)
        object.__setattr__(self, "evaluation", EvaluationConfig(
            seeds=1, test_dialogues=self.dialogues, fb_ratio=self.fb_ratio,
            error_rate=self.error_rates[0], error_rates=tuple(self.error_rates),
            sweep_dialogues=0, asr_conditions=(), curve_dialogues=60, curve_points=(60,),
            curve_test_dialogues=0, workers=self.workers,
            test_seed_offset=self.test_seed_offset, control=False))

    @property
    def cells(self) -> list[Cell]:
        """Every cell, in table order."""
        return [(c, s, r, p) for c in self.configs for s in self.seeds
                for r in self.error_rates for p in self.profiles]

    def as_dict(self) -> dict[str, object]:
        """The grid as plain values."""
        return {"seeds": list(self.seeds), "error_rates": list(self.error_rates),
                "profiles": list(self.profiles), "configs": list(self.configs),
                "dialogues_per_cell": self.dialogues, "fb_ratio": self.fb_ratio,
                "workers": self.workers, "test_seed_offset": self.test_seed_offset,
                "training": {"classic": self.evaluation.classic,
                             "adaptation": self.evaluation.adaptation}}


@dataclass
class SweepResult:
    """The outcomes of every cell of a sweep.

    Attributes:
        scenario: the scenario's name or path.
        config: the grid.
        cells: cell -> its test outcomes, by index.
        elapsed_s: wall time.
        backend: where it ran.
    """

    scenario: str
    config: SweepConfig
    cells: dict[Cell, list[Outcome]]
    elapsed_s: float = 0.0
    backend: str = "local"

    def metrics(self, cell: Cell) -> dict[str, KindMetrics]:
        """CLASSIC, FB and ALL metrics of one cell."""
        return summarise(self.cells[cell])

    def pooled(self, config: str, error_rate: float, profile: str) -> dict[str, KindMetrics]:
        """The metrics of a configuration at a rate and a profile, pooled over the seeds."""
        return summarise([o for s in self.config.seeds
                          for o in self.cells[(config, s, error_rate, profile)]])

    def rows(self) -> list[dict[str, object]]:
        """One row per cell: its parameters, the ALL table ([mean, lo, hi]) and the FB
        success and belief repair rates."""
        rows = []
        for cell in self.config.cells:
            config, seed, rate, profile = cell
            m = self.metrics(cell)
            rows.append({"config": config, "seed": seed, "error_rate": rate,
                         "profile": profile, "dialogues": m["all"].dialogues,
                         "fb_dialogues": m["fb"].dialogues, **m["all"].as_table(),
                         "fb_success_rate": m["fb"].success_rate.as_list(),
                         "fb_belief_repair": m["fb"].belief_repair.as_list()})
        return rows

    def as_json(self) -> dict[str, object]:
        """``{"scenario", "sweep": {the grid}, "cells": [rows], "backend", "elapsed_s"}``
        (strict JSON: NaN as null)."""
        document = {"scenario": self.scenario, "sweep": self.config.as_dict(),
                    "cells": self.rows(), "backend": self.backend,
                    "elapsed_s": round(self.elapsed_s, 2)}
        return clean_json(document)  # type: ignore[return-value]


def run_sweep(scenario: str | Path | Scenario = "flat", config: SweepConfig | None = None, *,
              progress: bool = True, mp_context: str = "spawn",
              backend: Backend = LOCAL) -> SweepResult:
    """Train the learnt configurations once per seed and test every cell.

    Args:
        scenario: a bundled name (``"flat"``), a scenario file, or a loaded `Scenario`.
        config: the grid (`SweepConfig` defaults when None).
        progress: a progress bar on stderr.
        mp_context: the local pool's start method.
        backend: local worker processes or a Ray cluster: the same numbers.
    """
    config = config or SweepConfig()
    evaluation = config.evaluation
    protocol = evaluation.protocol_length
    grid = [(r, p) for r in config.error_rates for p in config.profiles]
    learnt = [c for c in config.configs if c in LEARNT_CONFIGS]
    jobs: list[Job] = [_TrainJob(c, s) for s in config.seeds for c in learnt]
    jobs += [_TestJob("cell", c, s, r, config.dialogues, profile=p)
             for c in config.configs if c not in LEARNT_CONFIGS
             for s in config.seeds for r, p in grid]

    def follow_up(key: tuple[object, ...], value: object) -> list[_TestJob]:
        if key[0] != "train":
            return []
        assert isinstance(value, TrainingResult)  # a training job's result
        weights = value.snapshots[protocol]
        return [_TestJob("cell", str(key[1]), int(key[2]), r, config.dialogues,  # type: ignore[call-overload]
                         protocol, weights, profile=p) for r, p in grid]

    total = len(config.cells) * config.dialogues + len(learnt) * len(config.seeds) * protocol
    reference = str(scenario.path) if isinstance(scenario, Scenario) else str(scenario)
    start = time.perf_counter()
    results = dispatch(scenario, reference, evaluation, None, jobs, follow_up, total, "sweep",
                       progress, mp_context, backend)
    cells: dict[Cell, list[Outcome]] = {}
    for key, value in results.items():
        if key[0] == "cell":
            cell = (str(key[1]), int(key[2]), float(key[3]), str(key[5]))  # type: ignore[call-overload, arg-type]
            cells[cell] = value  # type: ignore[assignment]
    return SweepResult(reference, config, cells, time.perf_counter() - start, backend.name)


# ---------------------------------------------------------------------- outputs


def _ci(values: object) -> str:
    mean, lo, hi = values  # type: ignore[misc]
    if mean is None or not math.isfinite(mean):
        return "-"
    return f"{mean:.2f} [{lo:.2f}, {hi:.2f}]"


def markdown(result: SweepResult, plot: str | None = PLOT) -> str:
    """The sweep's table (one row per cell) and plot, as markdown."""
    c = result.config
    lines = [
        f"# bahis sweep: {result.scenario}",
        "",
        f"{len(c.configs)} configuration(s) × {len(c.seeds)} seed(s) × {len(c.error_rates)} "
        f"error rate(s) × {len(c.profiles)} profile(s) = {len(c.cells)} cells of "
        f"{c.dialogues} test dialogues ({c.fb_ratio:.0%} false-belief tasks). Learnt "
        f"configurations trained once per seed ({c.evaluation.classic} classic + "
        f"{c.evaluation.adaptation} adaptation dialogues with the expert users), tested "
        "greedily. 95% CIs: Student's t for Avg.R and Length, Wilson for the rates. FB RepR: "
        "the share of false-belief dialogues that end with the user's belief about the task "
        "object agreeing with the robot's.",
        "",
        f"Wall time: {result.elapsed_s:.0f} s on the {result.backend} backend.",
        "",
    ]
    if plot:
        lines += [f"![SuccR and FB repair rate against the error rate]({plot})", ""]
    headers = ["config", "seed", "error rate", "profile", "dialogues", "Avg.R", "Length",
               "SuccR", "FB SuccR", "FB RepR"]
    lines += ["| " + " | ".join(headers) + " |", "| " + " | ".join("---" for _ in headers)
              + " |"]
    for row in clean_json(result.rows()):  # type: ignore[union-attr]
        lines.append("| " + " | ".join([
            str(row["config"]), str(row["seed"]), f"{row['error_rate']:g}", str(row["profile"]),
            str(row["dialogues"]), _ci(row["avg_reward"]), _ci(row["length"]),
            _ci(row["success_rate"]), _ci(row["fb_success_rate"]),
            _ci(row["fb_belief_repair"])]) + " |")
    return "\n".join(lines) + "\n"


COLOURS = {"HDC": "tab:blue", "BA-HDC": "tab:orange", "LEARNT": "tab:green",
           "BA-LEARNT": "tab:red", "ORACLE": "tab:gray", "RANDOM": "tab:brown"}


def plot_png(result: SweepResult) -> bytes:
    """SuccR (top row) and the FB repair rate (bottom row) against the error rate, one column
    per profile, one line per configuration, pooled over seeds, the 95% interval as a band."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    c = result.config
    columns = len(c.profiles)
    figure = Figure(figsize=(max(5.0, 3.2 * columns), 6.2), dpi=100)
    FigureCanvasAgg(figure)
    axes = figure.subplots(2, columns, squeeze=False, sharex=True, sharey=True)
    rates = list(c.error_rates)
    for column, profile in enumerate(c.profiles):
        for row, (kind, attr, label) in enumerate((("all", "success_rate", "SuccR"),
                                                   ("fb", "belief_repair", "FB RepR"))):
            ax = axes[row][column]
            for config in c.configs:
                estimates = [getattr(result.pooled(config, r, profile)[kind], attr)
                             for r in rates]
                colour = COLOURS.get(config)
                ax.plot(rates, [e.mean for e in estimates], marker="o", color=colour,
                        label=config)
                ax.fill_between(rates, [e.lo for e in estimates], [e.hi for e in estimates],
                                color=colour, alpha=0.15, linewidth=0)
            ax.set_ylim(-0.02, 1.02)
            ax.grid(alpha=0.3)
            if row == 0:
                ax.set_title(profile)
            else:
                ax.set_xlabel("semantic error rate")
            if column == 0:
                ax.set_ylabel(label)
    axes[0][0].legend(fontsize=8, loc="lower left")
    figure.suptitle(f"{result.scenario}: {len(c.seeds)} seed(s) × {c.dialogues} dialogues per "
                    "cell, pooled over seeds (95% CI bands)", fontsize=10)
    return png_bytes(figure)


def write_sweep(result: SweepResult, out_dir: Path) -> dict[str, Path]:
    """``sweep.md``, ``sweep.json`` and ``sweep.png`` in ``out_dir`` (atomically)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    return {
        "json": atomic_write_text(out_dir / JSON, json.dumps(result.as_json(), indent=1,
                                                             ensure_ascii=False) + "\n"),
        "plot": atomic_write_bytes(out_dir / PLOT, plot_png(result)),
        "markdown": atomic_write_text(out_dir / MARKDOWN, markdown(result)),
    }


__all__ = ["JSON", "MARKDOWN", "PLOT", "SweepConfig", "SweepResult", "markdown", "plot_png",
           "run_sweep", "write_sweep"]
