"""The experiment (``bahis evaluate``, docs/experiment.md): Table 7.1 reproduced at scale.

For each training seed, LEARNT and BA-LEARNT are learnt online from scratch with the study's
protocol (`scenarios.experiment.training`: 40 classic dialogues, then 20 adaptation dialogues, with
the two expert users) and tested greedily; HDC, BA-HDC and the oracle and random bounds are tested
on the very same test dialogues: the six test profiles in turn, 30% false-belief tasks, the test
run seed of training seed ``s`` being ``s + test_seed_offset`` (dialogue ``i`` has the same task
and user for every configuration: paired comparisons). ``test_dialogues`` per configuration
are split evenly over the seeds, so the table's 95% intervals (pooled over the test dialogues
of every seed: Student's t for Avg.R and Length, Wilson for SuccR, `scenarios.simulation.metrics`)
reflect both test noise and training variance; the findings also give the seed-level view
(the mean over seeds with a t interval over seeds) and paired differences.

A control beyond the study (`scenarios.experiment.evaluation.CONTROL`, ``LEARNT-FB``): the non-aware
learner trained with BA-LEARNT's schedule (its 20 adaptation dialogues false-belief ones) and
tested on the same dialogues, so that finding 3's reason can tell what LEARNT's training data
cost it from what a summary state without d-status allows (``control=False`` leaves it out).

Beyond the study: the same table across semantic error rates (``error_rates``; the policies
trained once, tested at each rate) and through the measured speech channel (``asr_conditions``:
the ``asr`` error model of each noise condition, `scenarios.simulation.asr_model`), and learning
curves: the learnt policies are trained on to
``curve_dialogues`` (after the protocol's 60, both see the test mix of 30% false-belief tasks)
and their weights at ``curve_points`` are tested greedily on the first
``curve_test_dialogues`` test dialogues of each seed, with HDC, BA-HDC and the oracle on the
same dialogues as reference levels.

Everything runs as independent jobs (one training run, or one block of test dialogues) in
``workers`` processes; each job is a function of its parameters only (seeded streams per
dialogue, the policy's ties broken by the dialogue's own stream), so the numbers do not depend
on the number of workers or on the order the jobs finish: the same seeds give the same table.

The pieces: `scenarios.experiment.evaluation` (`EvaluationConfig`, `EvaluationResult`),
`scenarios.experiment.jobs` (the jobs and the worker processes), `scenarios.experiment.findings`
(the study's figures, the findings, the JSON), `scenarios.experiment.report` (text, ``report.md``,
the plot). The defaults are sized to finish in under five minutes on two cores
(benchmarks/bench_evaluate.py); ``curve_dialogues`` up to 1000 gives the long curves.

Example:

    result = evaluate("flat", seeds=5, test_dialogues=500, out_dir="results/")
    print(text_summary(result))                # the table and the findings
    evaluation_json(result)["configs"]["BA-LEARNT"]["fb"]["avg_reward"]   # [mean, lo, hi]

(`text_summary`, `evaluation_json` and `write_outputs` are in `scenarios.experiment.report`.)
"""

from __future__ import annotations

import shutil
import time
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

from ontology.files import locked, remove_stale, replace_folder, temporary_path
from scenarios.backends import LOCAL, Backend
from scenarios.experiment.evaluation import EvaluationConfig, EvaluationError, EvaluationResult
from scenarios.experiment.jobs import assemble, run_jobs
from scenarios.experiment.report import JSON, PLOT, REPORT, write_outputs
from scenarios.format.model import Scenario
from scenarios.world.situation import load_scenario


def evaluate(
    scenario: str | Path | Scenario = "flat",
    seeds: int | None = None,
    test_dialogues: int | None = None,
    workers: int | None = None,
    error_rates: Sequence[float] | None = None,
    out_dir: str | Path | None = None,
    *,
    config: EvaluationConfig | None = None,
    progress: bool = True,
    mp_context: str = "spawn",
    backend: Backend = LOCAL,
) -> EvaluationResult:
    """Run the experiment (docs/experiment.md).

    Args:
        scenario: a bundled name (``"flat"``), a scenario file, or a loaded `Scenario`.
        seeds, test_dialogues, workers, error_rates: override the config's fields.
        out_dir: write the report, the JSON, the plots and the policies there, as one set:
            they are written to a temporary sibling folder that then replaces ``out_dir``
            as a whole (a killed run leaves the previous set, never a mix). The folder must
            be new, empty or a previous evaluation's, and is locked while the run writes it.
        config: every other parameter (`EvaluationConfig` defaults when None).
        progress: a tqdm progress bar on stderr (in test dialogues and training dialogues).
        mp_context: ``"spawn"`` (default) or ``"fork"`` for the worker processes.
        backend: local worker processes (the default) or a Ray cluster
            (`scenarios.backends.Backend`): the same jobs, the same numbers.

    Raises:
        EvaluationError: bad parameters, or an output folder holding other files.
        BahisError: a bad scenario (loaded here before any worker starts), or another run
            writing the same output folder.
    """
    config = config or EvaluationConfig()
    changes: dict[str, Any] = {}
    if seeds is not None:
        changes["seeds"] = seeds
    if test_dialogues is not None:
        changes["test_dialogues"] = test_dialogues
    if workers is not None:
        changes["workers"] = workers
    if error_rates is not None:
        changes["error_rates"] = tuple(float(r) for r in error_rates)
    config = replace(config, **changes) if changes else config
    if config.asr_conditions and config.sweep_dialogues:  # a bad model file fails here, at once
        from scenarios.simulation.asr_model import load_asr_model

        model = load_asr_model(config.error_model_file)
        for condition in config.asr_conditions:
            model.condition(condition)
    reference = str(scenario.path) if isinstance(scenario, Scenario) else str(scenario)
    # loaded here first: a bad scenario is one line in this process, never a broken pool
    loaded = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
    if out_dir is None:
        return _run(loaded, reference, config, None, progress, mp_context, backend)
    out = Path(out_dir).absolute()
    check_output_folder(out)
    with locked(out, "write the results"):
        remove_stale(out)
        staging = temporary_path(out)
        staging.mkdir(parents=True)
        try:
            result = _run(loaded, reference, config, staging, progress, mp_context, backend)
            replace_folder(staging, out)
        finally:
            if staging.exists():
                shutil.rmtree(staging, ignore_errors=True)
    return result


OUTPUTS = frozenset({JSON, PLOT, REPORT, "policies"})
"""What an evaluation writes in its output folder (the folder is replaced as a whole)."""


def check_output_folder(out: Path) -> None:
    """An output folder must be new, empty or a previous evaluation's: it is replaced as a
    whole, so anything else in it would be lost.

    Raises:
        EvaluationError: ``out`` is a file, or holds files an evaluation did not write.
    """
    if out.exists() and not out.is_dir():
        raise EvaluationError(f"--out {out}: not a folder")
    if Path.cwd().resolve().is_relative_to(out.resolve()):
        raise EvaluationError(f"--out {out}: the current folder (or one above it) cannot be "
                              "replaced by the results: choose a new or empty folder")
    if not out.is_dir():
        return
    others = sorted(p.name for p in out.iterdir() if p.name not in OUTPUTS)
    if others:
        shown = ", ".join(others[:3]) + (f" and {len(others) - 3} more" if len(others) > 3
                                          else "")
        raise EvaluationError(
            f"--out {out}: holds files an evaluation did not write ({shown}); the results "
            "replace the folder as a whole: choose a new or empty folder"
        )


def _run(scenario: Scenario, reference: str, config: EvaluationConfig, out: Path | None,
         progress: bool, mp_context: str, backend: Backend) -> EvaluationResult:
    policy_dir = None
    if out is not None and config.save_policies:
        policy_dir = out / "policies"
        policy_dir.mkdir(exist_ok=True)
    start = time.perf_counter()
    results = run_jobs(scenario, reference, config, policy_dir, progress, mp_context, backend)
    result = assemble(reference, config, results, time.perf_counter() - start)
    if out is not None:
        write_outputs(result, out)
    return result


def quick_config(seconds_budget: float = 90.0, workers: int = 2) -> EvaluationConfig:
    """The parameters of `quick_evaluation`: 3 seeds, the protocol's 60 training dialogues,
    no error-rate sweep, a short curve (0, 20, 40, 60); test dialogues sized to the budget
    (240 per configuration at the default budget; docs/performance.md gives its wall time).
    The sizes, hence the numbers, depend on the budget only, never on the machine's speed."""
    if not isinstance(seconds_budget, (int, float)) or seconds_budget <= 0:
        raise EvaluationError(f"seconds budget must be > 0, got {seconds_budget!r}")
    scale = min(1.0, seconds_budget / 90.0)
    per_seed = max(12, int(round(80 * scale / 6)) * 6)  # whole rounds of the six profiles
    return EvaluationConfig(seeds=3, test_dialogues=3 * per_seed, error_rates=(),
                            sweep_dialogues=0, asr_conditions=(), curve_dialogues=60,
                            curve_points=(0, 20, 40, 60),
                            curve_test_dialogues=max(6, per_seed * 3 // 8), workers=workers)


def quick_evaluation(scenario: str | Path | Scenario = "flat", seconds_budget: float = 90.0,
                     workers: int = 2, out_dir: str | Path | None = None,
                     progress: bool = True) -> EvaluationResult:
    """A short version of `evaluate` for ``bahis demo`` (`quick_config`)."""
    return evaluate(scenario, out_dir=out_dir, config=quick_config(seconds_budget, workers),
                    progress=progress)


__all__ = ["OUTPUTS", "check_output_folder", "evaluate", "quick_config", "quick_evaluation"]
