"""The experiment's work as independent jobs, run in worker processes.

A job is one training run (a learnt configuration and a seed, trained to the learning curves'
length, with weight snapshots at the curve points; the control, and the runs with the reward's
repair bonus (`EvaluationConfig.repair_bonus`), only to the protocol's length) or one block of
test dialogues (a configuration, a seed, an error rate, a number of dialogues, optionally one
user profile, and for a learnt configuration the weights to act greedily on). Each job is a
function of its parameters only: test dialogue ``i`` of seed ``s`` draws from
``SeedSequence(s + test_seed_offset, spawn_key=(i,))``, learnt policies break ties with the
dialogue's own stream, and every process resets the world before each dialogue; so the results
do not depend on how many workers there are nor on the order in which jobs finish. Training
jobs are queued first; when one finishes, the test jobs of its policy are queued (`dispatch`,
which `scenarios.experiment.sweep` shares).

Each worker process holds one `Bench` (the played scenario and its environments), built once
by the pool's initializer; the workers are local processes or Ray tasks (`scenarios.backends`),
the same jobs either way.
"""

from __future__ import annotations

import gc
import math
from collections.abc import Callable, Mapping
from concurrent.futures import FIRST_COMPLETED, Future, wait
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from his.learnt import LearntPolicy
from his.policy import Policy, make_policy
from scenarios.backends import LOCAL, Backend, executor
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
from scenarios.progress import progress_bar
from scenarios.simulation.bounds import bound_policy
from scenarios.simulation.channel import ChannelConfig
from scenarios.simulation.metrics import Outcome, RewardConfig
from scenarios.simulation.profiles import TEST_PROFILES
from scenarios.simulation.profiles import profile as user_profile
from scenarios.simulation.runner import SimulationConfig, long_lived_heap


@dataclass(frozen=True)
class _TrainJob:
    config: str
    seed: int
    repair_bonus: float = 0.0  # the reward's repair bonus (`EvaluationConfig.repair_bonus`)

    @property
    def key(self) -> tuple[object, ...]:
        return ("train-bonus" if self.repair_bonus else "train", self.config, self.seed)


@dataclass(frozen=True)
class _TestJob:
    purpose: str  # "main", "sweep", "asr", "curve" or "bonus"
    config: str
    seed: int
    error_rate: float
    dialogues: int
    point: int | None = None  # training dialogues behind the weights (learnt configs)
    weights: np.ndarray | None = field(default=None, compare=False, repr=False)
    condition: str | None = None  # the asr channel's noise condition ("asr" jobs)
    profile: str | None = None  # one test user instead of the six in turn (sweep cells)

    @property
    def key(self) -> tuple[object, ...]:
        key = (self.purpose, self.config, self.seed, self.error_rate, self.point)
        if self.profile is not None:
            return (*key, self.profile)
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
        self._envs: dict[tuple[bool, float, bool, str | None, str | None], DialogueEnv] = {}

    def env(self, aware: bool, error_rate: float, render: bool = False,
            condition: str | None = None, profile: str | None = None) -> DialogueEnv:
        """The test environment of a manager kind at an error rate, or through the asr
        channel of a noise condition, with the six test users in turn or one profile
        (cached)."""
        key = (aware, error_rate, render, condition, profile)
        if key not in self._envs:
            channel = ChannelConfig() if condition is None else ChannelConfig(
                error_model="asr", asr_condition=condition,
                error_model_file=self.config.error_model_file)
            users = TEST_PROFILES if profile is None else (user_profile(profile),)
            simulation = SimulationConfig(fb_ratio=self.config.fb_ratio, error_rate=error_rate,
                                          profiles=users, channel=channel)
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

        short = job.config == CONTROL or bool(job.repair_bonus)  # the protocol's length only
        simulation = SimulationConfig(reward=RewardConfig(repair_bonus=job.repair_bonus)) \
            if job.repair_bonus else None
        result = train(self.scenario, POLICY_NAMES[job.config],
                       config.protocol_length if short else config.curve_dialogues,
                       job.seed, fb_schedule=config.schedule(job.config), config=config.ktd,
                       progress=False,
                       checkpoints=(config.protocol_length,) if short else config.points,
                       world=self.world, on_dialogue=None if job.repair_bonus else save,
                       simulation=simulation)
        return replace(result, policy=None)

    def test(self, job: _TestJob) -> list[Outcome]:
        """Test one configuration on the first ``dialogues`` test dialogues of a seed."""
        policy = self.policy(job.config, job.weights)
        env = self.env(BELIEF_AWARE[job.config], job.error_rate, condition=job.condition,
                       profile=job.profile)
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
    if config.repair_bonus:
        jobs += [_TrainJob(c, s, config.repair_bonus) for s in config.seed_list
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


def _bonus_jobs(config: EvaluationConfig, name: str, seed: int,
                result: TrainingResult) -> list[_TestJob]:
    protocol = config.protocol_length
    return [_TestJob("bonus", name, seed, config.error_rate, config.per_seed, protocol,
                     result.snapshots[protocol])]


def _cost(job: _TrainJob | _TestJob, config: EvaluationConfig) -> int:
    if isinstance(job, _TrainJob):
        short = job.config == CONTROL or job.repair_bonus
        return config.protocol_length if short else config.curve_dialogues
    return job.dialogues


def total_cost(config: EvaluationConfig) -> int:
    fixed = len(CONFIGS) + len(BOUNDS) - len(LEARNT_CONFIGS)
    others = sum(1 for r in config.error_rates if not math.isclose(r, config.error_rate))
    per_config = config.per_seed + (others + len(config.asr_conditions)) * config.sweep_per_seed
    curve = min(config.curve_test_dialogues, config.per_seed) * (len(config.points) - 1)
    learnt = config.curve_dialogues + per_config + curve
    control = config.protocol_length + config.per_seed if config.control else 0
    bonus = len(config.trained) * (config.protocol_length + config.per_seed) \
        if config.repair_bonus else 0
    return config.seeds * (fixed * per_config + len(LEARNT_CONFIGS) * learnt + control + bonus)


Job = _TrainJob | _TestJob
Results = dict[tuple[object, ...], object]


def run_jobs(scenario: str | Path | Scenario, reference: str, config: EvaluationConfig,
              policy_dir: Path | None, progress: bool, mp_context: str,
              backend: Backend = LOCAL) -> Results:
    def follow_up(key: tuple[object, ...], value: object) -> list[_TestJob]:
        if key[0] == "train":
            assert isinstance(value, TrainingResult)  # a training job's result
            return _jobs_after_training(config, str(key[1]), int(key[2]), value)  # type: ignore[call-overload]
        if key[0] == "train-bonus":
            assert isinstance(value, TrainingResult)  # a training job's result
            return _bonus_jobs(config, str(key[1]), int(key[2]), value)  # type: ignore[call-overload]
        return []

    return dispatch(scenario, reference, config, policy_dir, _jobs_before_training(config),
                    follow_up, total_cost(config), "evaluate", progress, mp_context, backend)


def dispatch(scenario: str | Path | Scenario, reference: str, config: EvaluationConfig,
             policy_dir: Path | None, jobs: list[Job],
             follow_up: Callable[[tuple[object, ...], object], list[_TestJob]],
             total: int, label: str, progress: bool, mp_context: str,
             backend: Backend = LOCAL) -> Results:
    """Run ``jobs`` and the jobs ``follow_up(key, result)`` adds as results come in (a
    training run's test blocks), in this process (one local worker) or on a backend's
    workers: every result by its job's key."""
    bar = progress_bar(total, label, progress, delay=0.5)
    results: Results = {}
    pending = list(jobs)
    try:
        if config.workers == 1 and backend.local:
            bench = Bench(scenario, config, policy_dir)
            with long_lived_heap():
                while pending:
                    job = pending.pop(0)
                    key, value = bench.run(job)
                    results[key] = value
                    pending += follow_up(key, value)
                    bar.update(_cost(job, config))
        else:
            with executor(backend, config.workers, _init_worker,
                          (reference, config, policy_dir), mp_context) as pool:
                running: dict[Future, Job] = {pool.submit(_run_job, job): job
                                              for job in pending}
                while running:
                    done, _ = wait(running, return_when=FIRST_COMPLETED)
                    for future in done:
                        job = running.pop(future)
                        key, value = future.result()
                        results[key] = value
                        for follow in follow_up(key, value):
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
    bonus: dict[str, dict[int, list[Outcome]]] = {}
    for key in sorted(results, key=repr):
        value = results[key]
        purpose, name, seed = str(key[0]), str(key[1]), int(key[2])  # type: ignore[call-overload]
        if purpose == "train-bonus":
            continue
        if purpose == "train":
            training.setdefault(name, {})[seed] = value  # type: ignore[assignment]
        elif purpose == "bonus":
            bonus.setdefault(name, {})[seed] = value  # type: ignore[assignment]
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
    ordered_bonus = {n: dict(sorted(bonus[n].items())) for n in config.trained if n in bonus}
    return EvaluationResult(reference, config, ordered, sweep, curves, training, elapsed,
                            ordered_asr, ordered_bonus)


__all__ = ["Bench", "assemble", "dispatch", "run_jobs", "total_cost"]
