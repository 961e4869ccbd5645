"""The experiment's work as independent jobs, run in worker processes.

A job is one training run (a learnt configuration and a seed, trained to the learning curves'
length, with weight snapshots at the curve points; the control only to the protocol's length)
or one block of test dialogues (a configuration, a seed, an error rate, a number of dialogues,
and for a learnt configuration the weights to act greedily on). Each job is a function of its
parameters only: test dialogue ``i`` of seed ``s`` draws from
``SeedSequence(s + test_seed_offset, spawn_key=(i,))``, learnt policies break ties with the
dialogue's own stream, and every process resets the world before each dialogue; so the results
do not depend on how many workers there are nor on the order in which jobs finish. Training
jobs are queued first; when one finishes, the test jobs of its policy are queued.

Each worker process holds one `Bench` (the played scenario and its environments), built once
by the pool's initializer.
"""

from __future__ import annotations

import gc
import math
from collections.abc import Callable, Mapping
from concurrent.futures import FIRST_COMPLETED, Future, wait
from dataclasses import dataclass, field, replace
from multiprocessing import get_context
from pathlib import Path

import numpy as np

from his.learnt import LearntPolicy
from his.policy import Policy, make_policy
from scenarios.experiment.evaluation import (
    BELIEF_AWARE,
    BOUNDS,
    CONFIGS,
    CONTROL,
    LEARNT_CONFIGS,
    POLICY_NAMES,
    EvaluationConfig,
    EvaluationError,
    EvaluationResult,
)
from scenarios.experiment.gym_env import DialogueEnv, DialogueEnvConfig, SimulatedWorld, play
from scenarios.experiment.training import FrozenPolicy, TrainingResult, train
from scenarios.format.model import Scenario
from scenarios.processes import worker_pool
from scenarios.progress import progress_bar
from scenarios.simulation.bounds import bound_policy
from scenarios.simulation.channel import ChannelConfig
from scenarios.simulation.metrics import Outcome
from scenarios.simulation.profiles import TEST_PROFILES
from scenarios.simulation.runner import SimulationConfig, long_lived_heap


@dataclass(frozen=True)
class _TrainJob:
    config: str
    seed: int

    @property
    def key(self) -> tuple[object, ...]:
        return ("train", self.config, self.seed)


@dataclass(frozen=True)
class _TestJob:
    purpose: str  # "main", "sweep", "asr" or "curve"
    config: str
    seed: int
    error_rate: float
    dialogues: int
    point: int | None = None  # training dialogues behind the weights (learnt configs)
    weights: np.ndarray | None = field(default=None, compare=False, repr=False)
    condition: str | None = None  # the asr channel's noise condition ("asr" jobs)

    @property
    def key(self) -> tuple[object, ...]:
        key = (self.purpose, self.config, self.seed, self.error_rate, self.point)
        return key if self.condition is None else (*key, self.condition)


class Bench:
    """One process's world and environments, running the experiment's jobs.

    Args:
        scenario: the scenario (a name or path in worker processes).
        config: the experiment's parameters.
        policy_dir: where to save the learnt policies (None: not saved).
    """

    def __init__(self, scenario: str | Path | Scenario, config: EvaluationConfig,
                 policy_dir: Path | None = None) -> None:
        self.scenario = scenario
        self.config = config
        self.policy_dir = policy_dir
        self.world = SimulatedWorld(scenario)
        self._envs: dict[tuple[bool, float, bool, str | None], DialogueEnv] = {}

    def env(self, aware: bool, error_rate: float, render: bool = False,
            condition: str | None = None) -> DialogueEnv:
        """The test environment of a manager kind at an error rate, or through the asr
        channel of a noise condition (cached)."""
        key = (aware, error_rate, render, condition)
        if key not in self._envs:
            channel = ChannelConfig() if condition is None else ChannelConfig(
                error_model="asr", asr_condition=condition,
                error_model_file=self.config.error_model_file)
            simulation = SimulationConfig(fb_ratio=self.config.fb_ratio, error_rate=error_rate,
                                          profiles=TEST_PROFILES, channel=channel)
            self._envs[key] = DialogueEnv(self.scenario, DialogueEnvConfig(aware, simulation),
                                          render_mode="ansi" if render else None,
                                          world=self.world)
        return self._envs[key]

    def transcript(self, config: str, seed: int, index: int,
                   weights: np.ndarray | None = None) -> tuple[Outcome, str]:
        """Replay one main-table test dialogue and return it as text."""
        env = self.env(BELIEF_AWARE[config], self.config.error_rate, render=True)
        outcome = play(env, self.policy(config, weights), seed=self.config.test_seed(seed),
                       index=index)
        return outcome, env.render() or ""

    def run(self, job: _TrainJob | _TestJob) -> tuple[tuple[object, ...], object]:
        """Run one job: its key and its result."""
        if isinstance(job, _TrainJob):
            return job.key, self.train(job)
        return job.key, self.test(job)

    def train(self, job: _TrainJob) -> TrainingResult:
        """Train one learnt configuration for one seed to the curves' length (the control:
        to the protocol's)."""
        config = self.config
        save: Callable[[int, LearntPolicy], None] | None = None
        if self.policy_dir is not None:
            path = self.policy_dir / f"{job.config.lower()}-seed{job.seed}.npz"

            def save(done: int, policy: LearntPolicy, path: Path = path) -> None:
                if done == config.protocol_length:
                    policy.save(path)

        control = job.config == CONTROL
        result = train(self.scenario, POLICY_NAMES[job.config],
                       config.protocol_length if control else config.curve_dialogues,
                       job.seed, fb_schedule=config.schedule(job.config), config=config.ktd,
                       progress=False,
                       checkpoints=(config.protocol_length,) if control else config.points,
                       world=self.world, on_dialogue=save)
        return replace(result, policy=None)

    def test(self, job: _TestJob) -> list[Outcome]:
        """Test one configuration on the first ``dialogues`` test dialogues of a seed."""
        policy = self.policy(job.config, job.weights)
        env = self.env(BELIEF_AWARE[job.config], job.error_rate, condition=job.condition)
        seed = self.config.test_seed(job.seed)
        return [play(env, policy, seed=seed, index=i) for i in range(job.dialogues)]

    def policy(self, config: str, weights: np.ndarray | None) -> Policy:
        """The policy of a configuration (learnt ones: greedy with the given weights)."""
        if config in BOUNDS:
            return bound_policy(POLICY_NAMES[config])
        if config in (*LEARNT_CONFIGS, CONTROL):
            if weights is None:
                raise EvaluationError(f"{config} needs trained weights")
            return FrozenPolicy(POLICY_NAMES[config], weights, self.config.ktd)()
        return make_policy(POLICY_NAMES[config])


_BENCH: Bench | None = None


def _init_worker(scenario: str, config: EvaluationConfig, policy_dir: Path | None) -> None:
    global _BENCH  # one bench per worker process, built once by the pool initializer
    _BENCH = Bench(scenario, config, policy_dir)
    gc.freeze()  # for the worker's lifetime: see `scenarios.simulation.runner.long_lived_heap`


def _run_job(job: _TrainJob | _TestJob) -> tuple[tuple[object, ...], object]:
    assert _BENCH is not None  # set by the pool initializer, never by user input
    return _BENCH.run(job)


def _jobs_before_training(config: EvaluationConfig) -> list[_TrainJob | _TestJob]:
    jobs: list[_TrainJob | _TestJob] = [_TrainJob(c, s) for s in config.seed_list
                                        for c in config.trained]
    for name in (*CONFIGS, *BOUNDS):
        if name in LEARNT_CONFIGS:
            continue
        for seed in config.seed_list:
            jobs.append(_TestJob("main", name, seed, config.error_rate, config.per_seed))
            jobs += _sweep_jobs(config, name, seed, None)
            jobs += _asr_jobs(config, name, seed, None)
    return jobs


def _sweep_jobs(config: EvaluationConfig, name: str, seed: int,
                weights: np.ndarray | None) -> list[_TestJob]:
    if not config.sweep_per_seed:
        return []
    return [_TestJob("sweep", name, seed, rate, config.sweep_per_seed,
                     config.protocol_length if weights is not None else None, weights)
            for rate in config.error_rates if not math.isclose(rate, config.error_rate)]


def _asr_jobs(config: EvaluationConfig, name: str, seed: int,
              weights: np.ndarray | None) -> list[_TestJob]:
    if not config.sweep_per_seed:
        return []
    return [_TestJob("asr", name, seed, config.error_rate, config.sweep_per_seed,
                     config.protocol_length if weights is not None else None, weights, condition)
            for condition in config.asr_conditions]


def _jobs_after_training(config: EvaluationConfig, name: str, seed: int,
                         result: TrainingResult) -> list[_TestJob]:
    protocol = config.protocol_length
    weights = result.snapshots[protocol]
    jobs = [_TestJob("main", name, seed, config.error_rate, config.per_seed, protocol, weights)]
    if name == CONTROL:  # the control is only compared on the main table's dialogues
        return jobs
    jobs += _sweep_jobs(config, name, seed, weights)
    jobs += _asr_jobs(config, name, seed, weights)
    size = min(config.curve_test_dialogues, config.per_seed)
    if size:
        jobs += [_TestJob("curve", name, seed, config.error_rate, size, p, result.snapshots[p])
                 for p in config.points if p != protocol]
    return jobs


def _cost(job: _TrainJob | _TestJob, config: EvaluationConfig) -> int:
    if isinstance(job, _TrainJob):
        return config.protocol_length if job.config == CONTROL else config.curve_dialogues
    return job.dialogues


def total_cost(config: EvaluationConfig) -> int:
    fixed = len(CONFIGS) + len(BOUNDS) - len(LEARNT_CONFIGS)
    others = sum(1 for r in config.error_rates if not math.isclose(r, config.error_rate))
    per_config = config.per_seed + (others + len(config.asr_conditions)) * config.sweep_per_seed
    curve = min(config.curve_test_dialogues, config.per_seed) * (len(config.points) - 1)
    learnt = config.curve_dialogues + per_config + curve
    control = config.protocol_length + config.per_seed if config.control else 0
    return config.seeds * (fixed * per_config + len(LEARNT_CONFIGS) * learnt + control)


def run_jobs(scenario: str | Path | Scenario, reference: str, config: EvaluationConfig,
              policy_dir: Path | None, progress: bool, mp_context: str
              ) -> dict[tuple[object, ...], object]:
    bar = progress_bar(total_cost(config), "evaluate", progress, delay=0.5)
    results: dict[tuple[object, ...], object] = {}

    def follow_up(key: tuple[object, ...], value: object) -> list[_TestJob]:
        results[key] = value
        if key[0] == "train":
            assert isinstance(value, TrainingResult)  # a training job's result
            return _jobs_after_training(config, str(key[1]), int(key[2]), value)  # type: ignore[call-overload]
        return []

    pending = _jobs_before_training(config)
    try:
        if config.workers == 1:
            bench = Bench(scenario, config, policy_dir)
            with long_lived_heap():
                while pending:
                    job = pending.pop(0)
                    pending += follow_up(*bench.run(job))
                    bar.update(_cost(job, config))
        else:
            context = get_context(mp_context)
            with worker_pool(config.workers, context, _init_worker,
                             (reference, config, policy_dir)) as pool:
                running: dict[Future, _TrainJob | _TestJob] = {
                    pool.submit(_run_job, job): job for job in pending}
                while running:
                    done, _ = wait(running, return_when=FIRST_COMPLETED)
                    for future in done:
                        job = running.pop(future)
                        for follow in follow_up(*future.result()):
                            running[pool.submit(_run_job, follow)] = follow
                        bar.update(_cost(job, config))
    finally:
        bar.close()
    return results


def assemble(reference: str, config: EvaluationConfig,
              results: Mapping[tuple[object, ...], object], elapsed: float) -> EvaluationResult:
    main: dict[str, dict[int, list[Outcome]]] = {}
    sweep: dict[tuple[str, float], dict[int, list[Outcome]]] = {}
    asr: dict[str, dict[str, dict[int, list[Outcome]]]] = {}
    curves: dict[str, dict[int, dict[int, list[Outcome]]]] = {}
    training: dict[str, dict[int, TrainingResult]] = {}
    for key in sorted(results, key=repr):
        value = results[key]
        purpose, name, seed = str(key[0]), str(key[1]), int(key[2])  # type: ignore[call-overload]
        if purpose == "train":
            training.setdefault(name, {})[seed] = value  # type: ignore[assignment]
        elif purpose == "main":
            main.setdefault(name, {})[seed] = value  # type: ignore[assignment]
        elif purpose == "sweep":
            sweep.setdefault((name, float(key[3])), {})[seed] = value  # type: ignore[arg-type]
        elif purpose == "asr":
            asr.setdefault(str(key[5]), {}).setdefault(name, {})[seed] = value  # type: ignore[assignment]
        else:
            curves.setdefault(name, {}).setdefault(seed, {})[int(key[4])] = value  # type: ignore[call-overload]
    size = min(config.curve_test_dialogues, config.per_seed)
    for name in LEARNT_CONFIGS:
        for seed, outcomes in main.get(name, {}).items():
            curves.setdefault(name, {}).setdefault(seed, {})[config.protocol_length] = [
                o for o in outcomes if o.index < size]
    ordered = {n: dict(sorted(main[n].items())) for n in (*CONFIGS, *BOUNDS, CONTROL)
               if n in main}
    ordered_asr = {c: {n: dict(sorted(asr[c][n].items())) for n in (*CONFIGS, *BOUNDS)
                       if n in asr[c]} for c in config.asr_conditions if c in asr}
    return EvaluationResult(reference, config, ordered, sweep, curves, training, elapsed,
                            ordered_asr)


__all__ = ["Bench", "assemble", "run_jobs", "total_cost"]
