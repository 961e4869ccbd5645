"""Simulated dialogues at scale: `run_simulation` behind ``bahis simulate``.

One dialogue: reset the world (`scenarios.world.snapshot`), draw a task
(`scenarios.simulation.tasks`: FB or classic by the exact ratio, injected beliefs applied), pick
the user profile (round-robin over the profiles), let the simulated user
(`scenarios.simulation.user`) talk to the dialogue manager through the error channel
(`scenarios.simulation.channel`), score the robot's command (`scenarios.simulation.metrics`)
and, when logging, carry it out in the world for the log (`scenarios.world.execution`;
`SimulationConfig.execute`).

Reproducibility: every random draw of dialogue ``i`` comes from generators spawned from
``SeedSequence(seed, spawn_key=(i,))`` (task, user, channel, policy: one stream each), and
the world is restored exactly before each dialogue, so a run's numbers depend on the seed only,
not on the number of workers or on which worker ran which dialogue; two policies run with the
same seed see the same tasks and users (paired comparison).

Parallelism: dialogues are split into chunks run by worker processes
(`concurrent.futures.ProcessPoolExecutor`, ``spawn`` by default, ``fork`` optional; or Ray tasks,
`scenarios.backends`); each worker loads the scenario, plays its event script and builds its
managers once, then only resets.

Logs: with ``log_path`` one JSON line per dialogue, in index order, written as the run goes
(a killed run keeps the dialogues it logged): the task, the profile, and
every turn's system act, text, summary action and summary state, the user's meant act, words,
gesture and the N-best list the manager received, then the execution and the outcome.
`replay` re-runs logged dialogues through a fresh manager and checks it answers the same.
"""

from __future__ import annotations

import gc
import json
import math
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, wait
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from itertools import islice
from pathlib import Path
from typing import Any

import numpy as np

from his.acts import DialogueAct, Hypothesis, NBest
from his.config import DialogueConfig
from his.generator import Generator
from his.lexicon import Lexicon
from his.manager import Command, DialogueManager, SystemTurn
from his.parser import Parser
from his.policy import Policy, make_policy
from his.taskmodel import TaskModel
from ontology.errors import BahisError
from scenarios.backends import LOCAL, Backend, executor
from scenarios.format.model import Scenario
from scenarios.progress import progress_bar
from scenarios.simulation.asr_model import load_asr_model
from scenarios.simulation.bounds import begin_dialogue, bound_policy
from scenarios.simulation.channel import Channel, ChannelConfig
from scenarios.simulation.metrics import KindMetrics, Outcome, RewardConfig, ends, summarise
from scenarios.simulation.profiles import TEST_PROFILES, UserProfile
from scenarios.simulation.tasks import (
    Task,
    TaskConfig,
    TaskSampler,
    belief_agrees,
    is_fb_index,
    prepare,
)
from scenarios.simulation.user import SimulatedUser, UserTurn
from scenarios.simulation.utterances import UserRealiser
from scenarios.world.execution import ExecutionConfig, ExecutionError, execute
from scenarios.world.situation import Situation, load_scenario
from scenarios.world.snapshot import WorldSnapshot

STREAMS = ("task", "user", "channel", "policy")
"""The independent random streams of one dialogue, in spawn order."""


class SimulationError(BahisError, ValueError):
    """Bad simulation parameters."""


@dataclass(frozen=True)
class SimulationConfig:
    """Everything that shapes a run besides the policy and the seed.

    Attributes:
        fb_ratio: share of false-belief tasks.
        error_rate: the channel's semantic error rate (a profile's own rate wins).
        profiles: the simulated users, used round-robin (dialogue ``i`` has profile
            ``i mod len(profiles)``).
        text: users speak in words through the manager's parser (the whole pipeline) instead
            of handing it N-best lists of acts; the channel's top hypothesis is what is said.
        execute: carry executed commands out in the world (fission and perception) for the
            log's ``execution`` report. Only logged dialogues do: no outcome depends on what the
            command changes (reward, success and belief repair are decided when it is issued)
            and the world is reset before the next dialogue, so an unlogged run would compute
            a report nobody reads and then undo it (see `DialogueRunner.run`).
        tasks, channel, execution, reward: the components' own configs (the channel's error
            rate and the tasks' FB ratio are overridden by the fields above).
        dialogue: the manager's config; None: `DialogueConfig.for_policy`.
    """

    fb_ratio: float = 0.3
    error_rate: float = 0.15
    profiles: tuple[UserProfile, ...] = TEST_PROFILES
    text: bool = False
    execute: bool = True
    tasks: TaskConfig = field(default_factory=TaskConfig)
    channel: ChannelConfig = field(default_factory=ChannelConfig)
    execution: ExecutionConfig = field(default_factory=ExecutionConfig)
    reward: RewardConfig = field(default_factory=RewardConfig)
    dialogue: DialogueConfig | None = None

    def __post_init__(self) -> None:
        for name in ("fb_ratio", "error_rate"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not 0.0 <= value <= 1.0:
                raise SimulationError(f"{name.replace('_', '-')} must be in [0, 1], got {value!r}")
        if not self.profiles:
            raise SimulationError("at least one user profile is needed")


def _scenario_ref(scenario: str | Path | Scenario) -> str:
    if isinstance(scenario, Scenario):
        return str(scenario.path)
    return str(scenario)


def _policy(name: str, factory: Callable[[], Policy] | None) -> Policy:
    if factory is not None:
        return factory()
    key = name.strip().lower()
    if key in ("oracle", "random"):
        return bound_policy(key)
    return make_policy(key)


@dataclass
class Turn:
    """One exchange of a dialogue as logged."""

    system: dict[str, object]
    user: dict[str, object] | None = None


@dataclass(frozen=True)
class Heard:
    """What the manager receives of one user turn, and how the log records it.

    Attributes:
        said: the manager's input: words (text runs) or an N-best list of acts.
        record: the log's view of the turn (what she meant and said, what was heard), or None
            when not logging.
    """

    said: str | NBest
    record: dict[str, object] | None


def streams(seed: int, index: int) -> dict[str, np.random.Generator]:
    """The random streams (`STREAMS`) of dialogue ``index`` of a run seeded ``seed``:
    independent children of ``SeedSequence(seed, spawn_key=(index,))``."""
    children = np.random.SeedSequence(seed, spawn_key=(index,)).spawn(len(STREAMS))
    return {name: np.random.default_rng(s) for name, s in zip(STREAMS, children, strict=True)}


def dialogue_end(turn: SystemTurn, manager: DialogueManager, profile: UserProfile,
                 gave_up: bool) -> str | None:
    """How a dialogue ends right after this system turn, if it does (`ENDS`): the command
    issued, the manager done (the user gave up earlier, or the robot said goodbye), or the
    user's turn cap reached; None while it goes on."""
    if turn.executed is not None:
        return "executed"
    if manager.done:
        return "gave-up" if gave_up else "system-bye"
    if len(manager.turns) >= profile.max_turns:
        return "turn-cap"
    return None


def judge(turn: SystemTurn, end: str, task: Task) -> tuple[Command | None, bool, str]:
    """``(command, success, end)`` of an ended dialogue: the command its last turn issued
    (when it ended so), whether it is exactly the user's, and the end, a wrong command
    turning "executed" into "wrong-execution"."""
    command = turn.executed if end == "executed" else None
    success = command is not None and (command.action, command.object, command.to) \
        == task.command
    if command is not None and not success:
        end = "wrong-execution"
    return command, success, end


@dataclass(frozen=True)
class RunnerSpec:
    """What a worker needs to build its `DialogueRunner` (picklable).

    Attributes:
        scenario: a bundled scenario name, a path, or a loaded `Scenario`.
        policy_name: the policy (``hdc``, ``ba-hdc``, ``oracle``, ``random``, or a label for
            ``policy_factory``'s policy).
        config: the run's configuration.
        seed: the run's seed.
        policy_factory: builds the policy (learnt policies); must be picklable for workers.
        log: keep the turn-by-turn record of each dialogue.
    """

    scenario: str | Path | Scenario
    policy_name: str
    config: SimulationConfig
    seed: int
    policy_factory: Callable[[], Policy] | None = None
    log: bool = False


class DialogueRunner:
    """One worker's world and managers, running dialogues one after another.

    Args:
        spec: the scenario, the policy, the configuration, the seed and whether to log.
    """

    def __init__(self, spec: RunnerSpec) -> None:
        scenario = spec.scenario
        loaded = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
        self.situation = situation = Situation(loaded)
        situation.play()
        self.config = config = spec.config
        self.seed = spec.seed
        self.log = spec.log
        self.policy_name = spec.policy_name
        self.policy = _policy(spec.policy_name, spec.policy_factory)
        kb = situation.kb
        self.kb = kb
        self.model = TaskModel.from_kb(kb, kb.domain)
        lexicon = Lexicon.from_kb(kb, kb.domain)
        self.parser = Parser(lexicon)
        self.generator = Generator(kb.domain, kb, lexicon=lexicon)
        self.sampler = TaskSampler(situation, replace(config.tasks, fb_ratio=config.fb_ratio))
        self.snapshot = WorldSnapshot(situation)
        self._channels: dict[tuple[float, ChannelConfig], Channel] = {}
        self._managers: dict[str, DialogueManager] = {}
        self._realisers: dict[str, UserRealiser] = {}
        dialogue = config.dialogue or DialogueConfig(belief_aware=self.policy.belief_aware)
        if self.policy.belief_aware and not dialogue.belief_aware:
            dialogue = replace(dialogue, belief_aware=True)
        self.dialogue_config = dialogue

    # ------------------------------------------------------------------ components
    def channel(self, error_rate: float, config: ChannelConfig | None = None) -> Channel:
        """The channel at one error rate (cached), with the run's channel config or another
        (an environment's own error model)."""
        key = (error_rate, config or self.config.channel)
        if key not in self._channels:
            self._channels[key] = Channel(self.model, self.kb,
                                          replace(key[1], error_rate=error_rate))
        return self._channels[key]

    def manager(self, user: str) -> DialogueManager:
        """The dialogue manager of one user (built once, restarted per dialogue)."""
        if user not in self._managers:
            self._managers[user] = DialogueManager(
                self.kb, self.kb.domain, user, self.policy, self.dialogue_config,
                parser=self.parser, generator=self.generator, step=self.situation.step)
        return self._managers[user]

    def realiser(self, user: str) -> UserRealiser:
        """The words of one user."""
        if user not in self._realisers:
            self._realisers[user] = UserRealiser(self.generator, user)
        return self._realisers[user]

    def streams(self, index: int) -> dict[str, np.random.Generator]:
        """The random streams of dialogue ``index`` (`STREAMS`)."""
        return streams(self.seed, index)

    # ------------------------------------------------------------------ one dialogue
    def run(self, index: int) -> tuple[Outcome, dict[str, object] | None]:
        """Dialogue ``index``: its outcome, and its log record when logging.

        The world is reset afterwards, so the next dialogue starts from the snapshot whatever
        this one did. The robot's command is carried out in the world only when logging (its
        report is part of the log record): the outcome is judged when the command is issued,
        and the reset would undo what it changed, so without a log the execution and its
        perception updates would be work whose every effect is thrown away. A run gives the
        same outcomes with and without a log (tests/scenarios/simulation/test_runner.py).
        """
        try:
            return self._run(index)
        finally:
            self.snapshot.restore()

    def _run(self, index: int) -> tuple[Outcome, dict[str, object] | None]:
        config = self.config
        rngs = self.streams(index)
        task = prepare(self.situation, self.sampler.sample(
            rngs["task"], is_fb_index(index, config.fb_ratio)))
        profile = config.profiles[index % len(config.profiles)]
        error_rate = profile.channel_error_rate(config.error_rate)
        channel = self.channel(error_rate)
        realiser = self.realiser(task.user) if config.text or self.log else None
        user = SimulatedUser(self.kb, task, profile, rngs["user"], self.model, realiser)
        manager = self.manager(task.user)
        begin_dialogue(self.policy, task, manager, rngs["policy"])
        turn = manager.start()
        turns = [Turn(self._system(turn))] if self.log else []
        gave_up = False
        while (end := dialogue_end(turn, manager, profile, gave_up)) is None:
            said = user.respond(turn.act)
            if said is None:  # she said goodbye (gave up) or the robot did
                end = "gave-up" if gave_up else "system-bye"
                break
            gave_up = gave_up or said.gave_up
            heard = self._hear(said, channel, rngs["channel"], task.user)
            turn = manager.respond(heard.said)
            if self.log:
                turns[-1].user = heard.record
                turns.append(Turn(self._system(turn)))
        command, success, end = judge(turn, end, task)
        agrees = belief_agrees(self.kb, task)  # before the command is carried out
        # only the log reads what the command does to the world (`SimulationConfig.execute`)
        report = self._execute(command, index) if command is not None and self.log else None
        length = len(manager.turns)
        reward = config.reward.reward(length, success, repaired=agrees and task.kind == "fb")
        outcome = Outcome(index, task.kind, success, length, reward, end, profile.name, task.id,
                          agrees)
        if not self.log:
            return outcome, None
        return outcome, {
            "index": index, "seed": self.seed, "policy": self.policy_name,
            "profile": profile.name, "error_rate": error_rate, "task": task.as_dict(),
            "turns": [{"system": t.system, "user": t.user} for t in turns],
            "execution": report,
            "success": success, "length": length, "reward": outcome.reward, "end": end,
            "repaired": agrees,
        }

    def _hear(self, said: UserTurn, channel: Channel, rng: np.random.Generator,
              user: str) -> Heard:
        """The user's turn through the channel: in text runs the words of the channel's top
        hypothesis (the manager parses them), otherwise the N-best list itself."""
        if self.config.text:
            heard = channel.speech(said.act, rng)[0][0]
            pointing = channel.point(said.pointing, rng) if said.pointing else None
            text = self.realiser(user).text(heard, pointing)
            return Heard(text, {"act": str(said.meant), "text": text, "pointing": said.pointing,
                                "observed_pointing": pointing, "heard": str(heard)}
                         if self.log else None)
        observation = channel.observe(said, rng)
        return Heard(observation.nbest, {
            "act": str(said.meant), "text": said.text, "pointing": said.pointing,
            "observed_pointing": observation.pointing,
            "nbest": [[str(h.act), round(h.confidence, 6)] for h in observation.nbest],
        } if self.log else None)

    def _execute(self, command: Command, index: int) -> dict[str, object] | None:
        """Carry the command out in the world (when the run executes): its report."""
        if not self.config.execute:
            return None
        try:
            return execute(self.situation, command, self.config.execution,
                           cause=f"simulated dialogue {index}: {command.action} "
                                 f"{command.object} to {command.to}").as_dict()
        except ExecutionError as error:  # the manager named something not in the world
            return {"command": [command.action, command.object, command.to],
                    "error": str(error)}

    @staticmethod
    def _system(turn: SystemTurn) -> dict[str, object]:
        data = turn.as_json()
        data["state"] = turn.state.as_dict()
        return data


# ---------------------------------------------------------------------- workers

@contextmanager
def long_lived_heap() -> Iterator[None]:
    """Keep what exists now out of the garbage collector while the block runs.

    A played world is ~10^5 long-lived objects that every full collection would scan again
    (pauses that set the p99 of a simulated turn); frozen, collections only look at what each
    dialogue allocates. Unfrozen at the end, so a process that builds many runners one after
    another (tests, notebooks, the experiment's jobs) gets their memory back.
    """
    gc.freeze()
    try:
        yield
    finally:
        gc.unfreeze()


_RUNNER: DialogueRunner | None = None


def _init_worker(spec: RunnerSpec) -> None:
    global _RUNNER  # one runner per worker process, built once (not shared state)
    _RUNNER = DialogueRunner(spec)
    gc.freeze()  # for the worker's lifetime: the runner is all it holds (`long_lived_heap`)


def _run_chunk(indices: Sequence[int]) -> list[tuple[Outcome, dict[str, object] | None]]:
    if _RUNNER is None:
        raise SimulationError("a simulation worker ran a chunk before its runner was built")
    return [_RUNNER.run(i) for i in indices]


def _chunks(count: int, workers: int) -> list[list[int]]:
    size = max(1, min(25, math.ceil(count / (workers * 8))))
    return [list(range(start, min(count, start + size))) for start in range(0, count, size)]


@dataclass
class SimulationResult:
    """The outcome of a run.

    Attributes:
        policy: the policy's name.
        outcomes: one `Outcome` per dialogue, by index.
        metrics: CLASSIC, FB and ALL metrics.
        config: the run's configuration.
        seed: the run's seed.
        elapsed_s: wall time of the dialogues (worker start-up included).
        workers: worker processes used.
    """

    policy: str
    outcomes: list[Outcome]
    metrics: dict[str, KindMetrics]
    config: SimulationConfig
    seed: int
    elapsed_s: float = 0.0
    workers: int = 1

    @property
    def dialogues(self) -> int:
        """How many dialogues ran."""
        return len(self.outcomes)

    @property
    def dialogues_per_s(self) -> float:
        """Throughput of the run."""
        return self.dialogues / self.elapsed_s if self.elapsed_s > 0 else float("nan")

    def as_json(self, extended: bool = False) -> dict[str, object]:
        """The ``simulate --json`` document (docs/cli.md):

            {"policy", "dialogues", "avg_reward", "avg_length", "success_rate",
             "by_task": {"classic": {...}, "fb": {...}}, "belief_repair"}

        each ``by_task`` entry with the same four figures, its ``dialogues`` and ``ci`` (the
        95% intervals); ``belief_repair`` is the share of dialogues that end with the user's
        belief about the task object agreeing with the robot's (on FB tasks: repaired).
        ``extended`` adds the ALL intervals, the run's parameters, how the dialogues ended and
        the throughput.
        """
        overall = self.metrics["all"]
        document: dict[str, object] = {
            "policy": self.policy,
            "dialogues": self.dialogues,
            "avg_reward": round(overall.avg_reward.mean, 4),
            "avg_length": round(overall.length.mean, 4),
            "success_rate": round(overall.success_rate.mean, 4),
            "by_task": {"classic": self.metrics["classic"].as_json(),
                        "fb": self.metrics["fb"].as_json()},
            "belief_repair": round(overall.belief_repair.mean, 4),
        }
        if self.config.channel.error_model != "uniform":
            channel = self.config.channel
            document["error_model"] = {"model": channel.error_model,
                                       "condition": channel.asr_condition,
                                       "file": channel.error_model_file or "bundled"}
        if extended:
            document["ci"] = overall.as_json()["ci"]
            document["seed"] = self.seed
            document["fb_ratio"] = self.config.fb_ratio
            document["error_rate"] = self.config.error_rate
            document["profiles"] = [p.name for p in self.config.profiles]
            document["ends"] = ends(self.outcomes)
            document["workers"] = self.workers
            document["elapsed_s"] = round(self.elapsed_s, 3)
            document["dialogues_per_s"] = round(self.dialogues_per_s, 2)
        return document


def run_simulation(
    scenario: str | Path | Scenario,
    policy_name: str,
    dialogues: int = 1000,
    *,
    fb_ratio: float = 0.3,
    error_rate: float = 0.15,
    seed: int = 0,
    workers: int = 1,
    policy_factory: Callable[[], Policy] | None = None,
    log_path: str | Path | None = None,
    progress: bool = True,
    config: SimulationConfig | None = None,
    mp_context: str = "spawn",
    backend: Backend = LOCAL,
) -> SimulationResult:
    """Run simulated dialogues and measure them.

    Args:
        scenario: a bundled name (``"flat"``), a scenario file, or a loaded `Scenario`.
        policy_name: ``hdc``, ``ba-hdc``, ``oracle``, ``random`` (or a label when
            ``policy_factory`` builds the policy).
        dialogues: how many.
        fb_ratio: the share of false-belief tasks.
        error_rate: the channel's semantic error rate.
        seed: the run's seed.
        workers: worker processes (1: in this process).
        policy_factory: a picklable callable returning the `Policy` (learnt policies).
        log_path: write one JSON line per dialogue there, as the dialogues finish.
        progress: a tqdm progress bar on stderr.
        config: the rest of the configuration (its fb_ratio/error_rate are replaced by the
            arguments).
        mp_context: ``"spawn"`` (default, safe everywhere) or ``"fork"``.
        backend: where the chunks of dialogues run: local worker processes (the default) or
            a Ray cluster (`scenarios.backends.Backend`); the same numbers either way.

    Raises:
        SimulationError: bad numbers of dialogues or workers, or a bad ratio.
        BahisError: a bad scenario (loaded here before any worker starts).
    """
    if not isinstance(dialogues, int) or dialogues < 1:
        raise SimulationError(f"dialogues must be a positive integer, got {dialogues!r}")
    if not isinstance(workers, int) or workers < 1:
        raise SimulationError(f"workers must be a positive integer, got {workers!r}")
    config = replace(config or SimulationConfig(), fb_ratio=fb_ratio, error_rate=error_rate)
    if config.channel.error_model == "asr":  # a bad file is one line here, not in a worker
        load_asr_model(config.channel.error_model_file).condition(config.channel.asr_condition)
    loaded = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
    # loaded here first: a bad scenario is one line in this process, never a broken pool
    here = workers == 1 and backend.local
    spec = RunnerSpec(loaded if here else _scenario_ref(scenario), policy_name,
                      config, seed, policy_factory, log=log_path is not None)
    start = time.perf_counter()
    collector = _Collector(log_path)
    bar = progress_bar(dialogues, f"simulate {policy_name}", progress, delay=1.0)
    try:
        if here:
            _run_here(spec, dialogues, collector, bar.update)
        else:
            _run_in_pool(spec, dialogues, workers, mp_context, collector, bar.update, backend)
    finally:
        bar.close()
        collector.close()
    elapsed = time.perf_counter() - start
    outcomes = collector.outcomes()
    return SimulationResult(policy_name, outcomes, summarise(outcomes, seed=seed), config, seed,
                            elapsed, workers)


Results = list[tuple[Outcome, dict[str, object] | None]]


class _Collector:
    """What the parent keeps of a run as the dialogues come in: the outcomes (a few hundred
    bytes each), and the log, streamed to its file in index order as soon as the dialogues
    before are in (a killed run keeps what it logged; nothing else is held until the end)."""

    def __init__(self, log_path: str | Path | None) -> None:
        self._outcomes: list[Outcome] = []
        self._waiting: dict[int, dict[str, object] | None] = {}
        self._next = 0
        self._log = Path(log_path).open("w", encoding="utf-8") if log_path is not None \
            else None

    def add(self, results: Results) -> None:
        """Take in some finished dialogues (any order)."""
        for outcome, entry in results:
            self._outcomes.append(outcome)
            if self._log is not None:
                self._waiting[outcome.index] = entry
        if self._log is None:
            return
        lines = []
        while self._next in self._waiting:
            lines.append(json.dumps(self._waiting.pop(self._next), ensure_ascii=False) + "\n")
            self._next += 1
        if lines:
            self._log.write("".join(lines))
            self._log.flush()

    def outcomes(self) -> list[Outcome]:
        """Every outcome so far, by index."""
        return sorted(self._outcomes, key=lambda o: o.index)

    def close(self) -> None:
        if self._log is not None:
            self._log.close()
            self._log = None


def _run_here(spec: RunnerSpec, dialogues: int, collector: _Collector,
              done: Callable[[int], object]) -> None:
    runner = DialogueRunner(spec)
    with long_lived_heap():
        for index in range(dialogues):
            collector.add([runner.run(index)])
            done(1)


def _run_in_pool(spec: RunnerSpec, dialogues: int, workers: int, mp_context: str,
                 collector: _Collector, done: Callable[[int], object],
                 backend: Backend = LOCAL) -> None:
    """The chunks on a pool (local processes or Ray), at most two per worker in flight:
    finished chunks go to the collector at once, so the parent holds neither every future nor
    every result."""
    chunks = iter(_chunks(dialogues, workers))
    with executor(backend, workers, _init_worker, (spec,), mp_context) as pool:
        running = {pool.submit(_run_chunk, chunk) for chunk in islice(chunks, 2 * workers)}
        while running:
            finished, running = wait(running, return_when=FIRST_COMPLETED)
            for future in finished:
                chunk = future.result()
                collector.add(chunk)
                done(len(chunk))
                running |= {pool.submit(_run_chunk, c) for c in islice(chunks, 1)}


def compare(scenario: str | Path | Scenario, policies: Sequence[str] = ("hdc", "ba-hdc"),
            dialogues: int = 200, seed: int = 0, workers: int = 1, progress: bool = False,
            **kwargs: Any) -> dict[str, SimulationResult]:
    """The same run (same seed, so the same tasks and users) for several policies; with
    `scenarios.simulation.metrics.study_table` it prints the HDC vs BA-HDC table of ``bahis demo``:

        results = compare("flat", ("hdc", "ba-hdc"), dialogues=200)
        print(study_table({p: r.metrics for p, r in results.items()}))
    """
    return {policy: run_simulation(scenario, policy, dialogues, seed=seed, workers=workers,
                                   progress=progress, **kwargs) for policy in policies}


# ---------------------------------------------------------------------- logs and replay


def read_log(path: str | Path) -> Iterator[dict[str, Any]]:
    """The dialogue records of a JSON-lines log, in order."""
    with Path(path).open(encoding="utf-8") as lines:
        for number, line in enumerate(lines, 1):
            if line.strip():
                try:
                    yield json.loads(line)
                except json.JSONDecodeError as error:
                    raise SimulationError(f"{path}:{number}: not a JSON line ({error.msg})"
                                          ) from None


@dataclass(frozen=True)
class Replay:
    """A logged dialogue re-run: whether the manager answered every turn as logged."""

    index: int
    turns: int
    matches: bool
    first_mismatch: int | None = None
    logged: str | None = None
    replayed: str | None = None


def replay(log_path: str | Path, scenario: str | Path | Scenario,
           policy_factory: Callable[[], Policy] | None = None,
           indices: Sequence[int] | None = None) -> list[Replay]:
    """Feed logged user turns (N-best lists, or words in text runs) to a fresh manager and
    compare its system acts with the logged ones.

    The world is restored and the task's injected beliefs re-applied for each dialogue; the
    random bound's choices come from the logged seed and index.
    """
    records = [r for r in read_log(log_path) if indices is None or r["index"] in indices]
    if not records:
        return []
    first = records[0]
    config = SimulationConfig(error_rate=float(first.get("error_rate", 0.0)))
    runner = DialogueRunner(RunnerSpec(scenario, str(first["policy"]), config,
                                       int(first["seed"]), policy_factory))
    replays = []
    for record in records:
        try:
            replays.append(_replay_one(runner, record))
        finally:
            runner.snapshot.restore()
    return replays


def _replay_one(runner: DialogueRunner, record: dict[str, Any]) -> Replay:
    task = prepare(runner.situation, Task.from_dict(record["task"]))
    manager = runner.manager(task.user)
    begin_dialogue(runner.policy, task, manager, runner.streams(int(record["index"]))["policy"])
    turns = record["turns"]
    system = manager.start()
    for number, logged in enumerate(turns):
        if str(system.act) != logged["system"]["act"]:
            return Replay(record["index"], number, False, number, logged["system"]["act"],
                          str(system.act))
        said = logged.get("user")
        if said is None or manager.done:
            break
        if "nbest" in said:
            nbest = NBest(Hypothesis(DialogueAct.parse(a), float(c)) for a, c in said["nbest"])
            system = manager.respond(nbest)
        else:
            system = manager.respond(said["text"])
    return Replay(record["index"], len(turns), True)


__all__ = [
    "STREAMS",
    "DialogueRunner",
    "Heard",
    "Replay",
    "RunnerSpec",
    "SimulationConfig",
    "SimulationError",
    "SimulationResult",
    "compare",
    "dialogue_end",
    "judge",
    "long_lived_heap",
    "read_log",
    "replay",
    "run_simulation",
    "streams",
]
