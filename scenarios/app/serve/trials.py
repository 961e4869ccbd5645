"""Trials with people (``bahis serve --trial --log DIR``): the study's user trial on the page.

A participant is given a task card (what to ask the robot for, and where she last saw the
object), talks to one of the four configurations (HDC, BA-HDC, LEARNT, BA-LEARNT) without being
told which, and answers the study's question at the end: was the task completed?

- **The schedule** (`assignment`): trial ``i`` belongs to block ``i // 4``; each block is a
  seeded random permutation of the four configurations, so after every four trials each
  configuration has had the same number, in an order nobody can guess. Whether a trial is a
  false-belief one is decided per block with the simulation's exact ratio
  (`scenarios.simulation.tasks.is_fb_index`, 30%), so every configuration gets the same share
  of false-belief tasks too.
- **The task** of trial ``i`` is drawn as the simulated experiment draws dialogue ``i``'s: the
  world is reset to the scenario after its event script (`scenarios.world.snapshot`), the
  `TaskSampler` draws from the trial's task stream (`scenarios.simulation.runner.streams`),
  and `scenarios.simulation.tasks.prepare` sets the false belief up in the participant's graph
  before the dialogue (an injected belief, or the event script's own swapped book).
- **The dialogue** is a session of the `Service` around a manager with the configuration's
  policy (the learnt ones built once, when the server starts): a command it executes runs in
  the world, and the stream and the page show it.
- **The log**: when she answers, one JSON line in the ``simulate --log`` record format with
  the trial's fields (`scenarios.app.trial_logs`): the configuration, the task, the judged
  success (the task's command executed: `scenarios.simulation.runner.judge`) and her answer.

One trial runs at a time (the world is shared): starting one abandons the trial under way,
which is not logged, and its place in the schedule goes to the next one. The trial counter
continues from the log, so a restarted server goes on with the same schedule.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from his import DialogueConfig, DialogueManager, SystemTurn
from his.generator import GenerationContext, Generator
from his.policy import Policy, make_policy
from ontology.errors import BahisError
from scenarios.app.serve.inputs import RequestError, read_field, read_object
from scenarios.app.serve.service import Service, Session
from scenarios.app.trial_logs import LOG_NAME, append_record, logged_seeds
from scenarios.experiment.evaluation import CONFIGS, POLICY_NAMES
from scenarios.simulation.bounds import begin_dialogue
from scenarios.simulation.metrics import RewardConfig
from scenarios.simulation.runner import judge, streams
from scenarios.simulation.tasks import (
    Task,
    TaskConfig,
    TaskSampler,
    belief_agrees,
    is_fb_index,
    prepare,
)
from scenarios.world.snapshot import WorldSnapshot

PolicyFactory = Callable[[], Policy]


class Endpoints(Protocol):
    """What `trial_routes` needs of the web layer (`scenarios.app.serve.web.Web`)."""

    def read(self, handler: Callable[[Any], Any]) -> Any:
        """A read-only JSON endpoint."""

    def write(self, handler: Callable[[Any, Any], Any]) -> Any:
        """A state-changing JSON endpoint (the token, the body)."""


@dataclass(frozen=True)
class TrialConfig:
    """How trials run.

    Attributes:
        log_dir: where the log (``trials.jsonl``) is appended.
        seed: seeds the schedule and the tasks.
        fb_ratio: the share of false-belief tasks (the study's 0.3).
        configurations: the configurations the schedule permutes.
    """

    log_dir: Path
    seed: int = 0
    fb_ratio: float = 0.3
    configurations: tuple[str, ...] = CONFIGS

    def __post_init__(self) -> None:
        unknown = [c for c in self.configurations if c not in POLICY_NAMES]
        if unknown or not self.configurations:
            raise BahisError(f"trial configurations: expected some of {', '.join(CONFIGS)}, "
                             f"got {', '.join(self.configurations) or 'none'}")


def assignment(seed: int, index: int, configurations: tuple[str, ...] = CONFIGS,
               fb_ratio: float = 0.3) -> tuple[str, bool]:
    """``(configuration, false-belief?)`` of trial ``index`` (see the module docstring).

    >>> blocks = [sorted(assignment(7, i)[0] for i in range(b * 4, b * 4 + 4)) for b in range(3)]
    >>> all(block == sorted(CONFIGS) for block in blocks)
    True
    """
    size = len(configurations)
    block, position = divmod(index, size)
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(block,)))
    order = rng.permutation(size)
    return configurations[int(order[position])], is_fb_index(block, fb_ratio)


def task_card(generator: Generator, kb: Any, task: Task) -> dict[str, str]:
    """What the participant reads: the request and where she last saw the object, from her
    own graph (what she believes, never where the robot sees it)."""
    context = GenerationContext(user=task.user)
    thing = generator.describe(task.object, context)
    if task.action == "bring":
        request = f"Ask the robot to bring you {thing}."
    else:
        request = f"Ask the robot to move {thing} to {generator.describe(str(task.to))}."
    located = [(r, v) for r, v in kb.facts_about(task.user, task.object)
               if r in generator.lexicon.location_relations]
    # the furniture rather than the room, when she knows both
    things = generator.lexicon.things
    located.sort(key=lambda fact: fact[1] in things and things[fact[1]].room)
    if located:
        relation, place = located[0]
        words = kb.domain.relations[relation].words
        where = (f"You last saw it {words.label if words else relation} "
                 f"{generator.describe(place)}.")
    else:
        where = "You do not know where it is."
    return {"user": task.user, "request": request, "object": thing, "where": where}


@dataclass
class Trial:
    """One trial under way."""

    id: str
    index: int
    configuration: str
    policy: str
    task: Task
    participant: str | None
    session: str
    manager: DialogueManager
    card: dict[str, str]
    started: float = field(default_factory=time.time)
    last: SystemTurn | None = None
    agrees: bool = True
    end: str | None = None


class Trials:
    """The study's protocol on a served world.

    Args:
        service: the service (its situation played: after the event script).
        config: the log directory, the seed, the ratio.
        policies: configuration -> the factory of its policy (the learnt ones, built once);
            a configuration without one uses the handcrafted policy of its name.

    Raises:
        BahisError: the log holds trials of another seed (the schedule would not continue).
    """

    def __init__(self, service: Service, config: TrialConfig,
                 policies: Mapping[str, PolicyFactory] | None = None) -> None:
        self.service = service
        self.config = config
        self.policies = dict(policies or {})
        self.log_path = Path(config.log_dir) / LOG_NAME
        seeds = logged_seeds(self.log_path)
        if seeds - {config.seed}:
            raise BahisError(f"{self.log_path}: holds trials scheduled with --seed "
                             f"{min(seeds - {config.seed})}; go on with that seed or log to "
                             "another directory")
        situation = service.situation
        kb = situation.kb
        with service.lock:
            self.sampler = TaskSampler(situation, TaskConfig(fb_ratio=config.fb_ratio))
            self.snapshot = WorldSnapshot(situation)
        self.generator = Generator(kb.domain, kb)
        self.logged = sum(1 for line in self._lines() if line.strip())
        self.current: Trial | None = None
        self._ids = 0

    def _lines(self) -> list[str]:
        if not self.log_path.exists():
            return []
        return self.log_path.read_text(encoding="utf-8").splitlines()

    # ------------------------------------------------------------------ the API
    def status(self) -> dict[str, Any]:
        """``GET /api/trials``: how many trials are logged, the one under way."""
        with self.service.lock:
            current = self.current
            return {"logged": self.logged, "log": str(self.log_path),
                    "current": None if current is None else self._public(current)}

    def start(self, document: Any) -> dict[str, Any]:
        """``POST /api/trials``: the next trial of the schedule: the world reset, the task
        drawn and set up, the dialogue opened (answered with the card and the greeting)."""
        body = read_object(document, "trial", ("participant",))
        participant = read_field(body, "participant", "trial", str, "a participant id", False)
        service = self.service
        with service.lock:
            if self.current is not None:
                self._abandon(self.current)
            index = self.logged
            configuration, fb = assignment(self.config.seed, index, self.config.configurations,
                                           self.config.fb_ratio)
            policy_name = POLICY_NAMES[configuration]
            rng = streams(self.config.seed, index)

            def set_up(situation: Any) -> Task:
                self.snapshot.restore()
                return prepare(situation, self.sampler.sample(rng["task"], fb))

            task = service.change(set_up)
            factory = self.policies.get(configuration)
            policy = factory() if factory is not None else make_policy(policy_name)
            situation = service.situation
            manager = DialogueManager(situation.kb, situation.kb.domain, task.user, policy,
                                      DialogueConfig.for_policy(policy_name),
                                      step=situation.step)
            begin_dialogue(policy, task, manager, rng["policy"])
            card = task_card(self.generator, situation.kb, task)
            opened = service.open_session(manager, policy_name)
            self._ids += 1
            trial = Trial(f"t{self._ids}", index, configuration, policy_name, task,
                          participant, opened["id"], manager, card,
                          last=manager.turns[-1] if manager.turns else None,
                          agrees=belief_agrees(situation.kb, task))
            self.current = trial
            return {**self._public(trial), "turn": opened["turn"]}

    def turn(self, tid: str, document: Any) -> dict[str, Any]:
        """``POST /api/trials/{id}/turns``: her turn, answered with the robot's; ``done``
        once the dialogue is over (the end question comes next)."""
        with self.service.lock:
            trial = self._trial(tid)
            if trial.end is not None:
                raise RequestError(f"trial {tid}: the dialogue is over: answer the end "
                                   "question", status=409)

            def observe(session: Session, answer: SystemTurn) -> None:
                trial.last = answer
                trial.agrees = belief_agrees(self.service.situation.kb, trial.task)

            answer = self.service.turn(trial.session, document, observe)
            if trial.last is not None and trial.last.executed is not None:
                trial.end = "executed"
            elif trial.manager.done:
                trial.end = "system-bye"
            return {"turn": answer, "done": trial.end is not None}

    def answer(self, tid: str, document: Any) -> dict[str, Any]:
        """``POST /api/trials/{id}/answer``: her answer to the end question
        (``{"completed": true}``); a dialogue still under way ends as given up. Logs the trial."""
        body = read_object(document, "answer", ("completed",))
        completed = body.get("completed")
        if not isinstance(completed, bool):
            raise RequestError("answer.completed: expected true or false, got "
                               f"{json.dumps(completed)[:60]}")
        with self.service.lock:
            trial = self._trial(tid)
            if trial.end is None:
                trial.end = "gave-up"
                session = self.service.session(trial.session)
                session.failed = "ended by the participant (gave up)"
            record = self._record(trial, completed)
            append_record(self.log_path, record)
            self.logged += 1
            self.current = None
            return {"logged": self.logged, "index": trial.index}

    # ------------------------------------------------------------------ pieces
    def _trial(self, tid: str) -> Trial:
        current = self.current
        if current is None or current.id != tid:
            raise RequestError(f"unknown trial {tid!r}" + (
                f" (the trial under way is {current.id})" if current else
                " (none is under way: start one)"), status=404)
        return current

    def _abandon(self, trial: Trial) -> None:
        session = self.service.session(trial.session)
        if not session.manager.done:
            session.failed = "abandoned: another trial started"

    @staticmethod
    def _public(trial: Trial) -> dict[str, Any]:
        """What the page may show (never the configuration)."""
        return {"id": trial.id, "index": trial.index, "participant": trial.participant,
                "card": trial.card, "done": trial.end is not None}

    def _record(self, trial: Trial, completed: bool) -> dict[str, Any]:
        task = trial.task
        end = str(trial.end)
        last = trial.last
        success = False
        if last is not None:
            _, success, end = judge(last, end, task)
        session = self.service.session(trial.session)
        said = [t for t in session.turns[1:]]
        turns = []
        for number, system in enumerate(trial.manager.turns):
            logged = system.as_json()
            logged["state"] = system.state.as_dict()
            user = None
            if number < len(said):
                user = {"act": None, "text": said[number]["user"],
                        "pointing": said[number]["gesture"],
                        "observed_pointing": said[number]["gesture"]}
            turns.append({"system": logged, "user": user})
        length = len(trial.manager.turns)
        repaired = trial.agrees
        reward = RewardConfig().reward(length, success, repaired=repaired and task.kind == "fb")
        return {
            "index": trial.index, "seed": self.config.seed, "policy": trial.policy,
            "profile": "person", "error_rate": None, "task": task.as_dict(), "turns": turns,
            "execution": session.turns[-1]["execution"] if session.turns else None,
            "success": success, "length": length, "reward": reward, "end": end,
            "repaired": repaired,
            "configuration": trial.configuration, "participant": trial.participant,
            "card": trial.card, "answer": "yes" if completed else "no",
            "perceived_success": completed,
            "started": _iso(trial.started), "finished": _iso(time.time()),
        }


def _iso(moment: float) -> str:
    return time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime(moment))


def learnt_policies(scenario: Any, files: Mapping[str, str], seed: int = 0,
                    announce: Callable[[str], None] | None = None
                    ) -> dict[str, PolicyFactory]:
    """The LEARNT and BA-LEARNT policies of a trial server, built once: loaded from
    ``files`` (policy name -> file), or trained with the study's protocol (60 dialogues,
    ``seed``), announced by ``announce`` and shown with a progress bar."""
    from scenarios.experiment.training import policy_factory

    policies: dict[str, PolicyFactory] = {}
    for configuration in ("LEARNT", "BA-LEARNT"):
        name = POLICY_NAMES[configuration]
        path = files.get(name)
        if path is None and announce is not None:
            announce(f"bahis serve: training the {configuration} policy for the trials (60 "
                     f"dialogues, the study's protocol, seed {seed}); pass --policy-file to "
                     "start at once")
        policies[configuration] = policy_factory(scenario, name, path, seed,
                                                 progress=announce is not None)
    return policies


def trial_routes(web: Endpoints, trials: Trials) -> list[Any]:
    """The routes of a trial server: the trial page at ``/`` and ``/api/trials...``."""
    from importlib import resources

    from starlette.requests import Request
    from starlette.responses import FileResponse, Response
    from starlette.routing import Route

    html = str(resources.files("scenarios.app.serve") / "static" / "trial.html")

    async def page(request: Request) -> Response:
        return FileResponse(html)

    return [
        Route("/", page),
        Route("/api/trials", web.read(lambda r: trials.status()), methods=["GET"]),
        Route("/api/trials", web.write(lambda d, r: trials.start(d)), methods=["POST"],
              name="start_trial"),
        Route("/api/trials/{tid}/turns",
              web.write(lambda d, r: trials.turn(r.path_params["tid"], d)), methods=["POST"]),
        Route("/api/trials/{tid}/answer",
              web.write(lambda d, r: trials.answer(r.path_params["tid"], d)), methods=["POST"]),
    ]


__all__ = ["TrialConfig", "Trials", "assignment", "learnt_policies", "task_card",
           "trial_routes"]
