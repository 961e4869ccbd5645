"""Tasks of simulated dialogues: what a user wants, and whether her belief about it is false.

A task is a command a user wants executed: ``bring`` an object to her, or ``move`` it to a
place. Whether it is *false-belief* (FB) is not chosen but observed: a task is
FB when, at dialogue start, the user's belief about the task object diverges from the robot's
(`kb.divergences`), and *classic* otherwise. `TaskSampler` therefore draws tasks from three pools
of the world as it stands after the scenario's event script:

- **classic**: objects a user holds a belief about that agrees with the robot's (objects she
  never perceived are left out unless ``TaskConfig.unknown_objects``: she could only name them
  by their static attributes);
- **divergence**: the user's actual divergences after the events (the study's swapped book);
- **injected**: as in the reference study, a false belief injected into her graph just before
  the dialogue: she believes an object she knows is where the robot sees another object of the
  same type (or, when there is none, on another support). The belief goes through the reasoner
  (`GeometricReasoner.believe_pose`), so her facts follow from a believed pose with the same
  geometry as everything else.

A dialogue is FB with probability ``fb_ratio``, drawn exactly: dialogue ``i`` of a run is FB when
``floor((i+1)·r) > floor(i·r)``, so a run of N dialogues has ``round(N·r)`` FB tasks whatever the
seed, and the two configurations of an experiment see the same task sequence.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from ontology.domain import Kind
from ontology.errors import BahisError

TASK_KINDS = ("classic", "fb")
ACTIONS = ("bring", "move")
ORIGINS = ("classic", "divergence", "injected", "scenario")


class TaskError(BahisError, ValueError):
    """A task or a task configuration is impossible in this scenario."""


@dataclass(frozen=True)
class Task:
    """One user goal.

    Attributes:
        id: a readable id (``bring-BROWN_BOOK-ALICE``).
        user: the human who asks.
        action: ``"bring"`` (to her) or ``"move"`` (to ``to``).
        object: the object she means (her intended object in the true world).
        to: the destination of a move; None for a bring.
        origin: which pool it came from (`ORIGINS`).
        injected: beliefs to give her before the dialogue: ``((object, (x, y, z, yaw_deg)),)``
            believed poses (empty for tasks that need none).
        kind: ``"classic"`` or ``"fb"`` as sampled; `classify` gives the observed one.
    """

    id: str
    user: str
    action: str
    object: str
    to: str | None = None
    origin: str = "classic"
    injected: tuple[tuple[str, tuple[float, float, float, float]], ...] = ()
    kind: str = "classic"

    def __post_init__(self) -> None:
        if self.action not in ACTIONS:
            raise TaskError(f"task {self.id}: action must be bring or move, got {self.action!r}")
        if self.action == "move" and not self.to:
            raise TaskError(f"task {self.id}: a move needs a destination (to)")

    @property
    def destination(self) -> str:
        """Where the object must end: the user for a bring, ``to`` for a move."""
        return self.user if self.action == "bring" else str(self.to)

    @property
    def command(self) -> tuple[str, str, str]:
        """``(action, object, destination)``: what a successful dialogue executes."""
        return (self.action, self.object, self.destination)

    def as_dict(self) -> dict[str, object]:
        """The task as plain values (dialogue logs)."""
        return {"id": self.id, "user": self.user, "action": self.action, "object": self.object,
                "to": self.to, "origin": self.origin, "kind": self.kind,
                "injected": [[o, list(p)] for o, p in self.injected]}

    @classmethod
    def from_dict(cls, data: Mapping[str, object]) -> Task:
        """The inverse of `as_dict` (replaying a log)."""
        injected = tuple((str(o), tuple(float(v) for v in p))  # type: ignore[union-attr]
                         for o, p in data.get("injected", ()))  # type: ignore[union-attr]
        return cls(id=str(data["id"]), user=str(data["user"]), action=str(data["action"]),
                   object=str(data["object"]), to=data.get("to"),  # type: ignore[arg-type]
                   origin=str(data.get("origin", "classic")), injected=injected,  # type: ignore[arg-type]
                   kind=str(data.get("kind", "classic")))


@dataclass(frozen=True)
class TaskConfig:
    """How tasks are drawn.

    Attributes:
        fb_ratio: the share of false-belief tasks (experiment.md: 0.3).
        move_ratio: the share of move tasks; the others are bring tasks.
        injected_share: among FB tasks, the share made by injecting a false belief when the
            event script leaves actual divergences (all FB tasks are injected when it leaves
            none, all come from divergences when nothing can be injected).
        unknown_objects: classic tasks may be about objects the user holds no belief about.
        users: the humans who ask (None: every human of the scenario).
    """

    fb_ratio: float = 0.3
    move_ratio: float = 0.3
    injected_share: float = 0.5
    unknown_objects: bool = False
    users: tuple[str, ...] | None = None

    def __post_init__(self) -> None:
        for name in ("fb_ratio", "move_ratio", "injected_share"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not 0.0 <= value <= 1.0:
                raise TaskError(f"TaskConfig.{name} must be in [0, 1], got {value!r}")


def is_fb_index(index: int, fb_ratio: float) -> bool:
    """Whether dialogue ``index`` of a run is a false-belief one (exact stratified ratio).

    >>> sum(is_fb_index(i, 0.3) for i in range(1000))
    300
    """
    return math.floor((index + 1) * fb_ratio + 1e-9) > math.floor(index * fb_ratio + 1e-9)


@dataclass
class _Pools:
    classic: list[tuple[str, str]] = field(default_factory=list)
    divergence: list[tuple[str, str]] = field(default_factory=list)
    injectable: list[tuple[str, str]] = field(default_factory=list)


class TaskSampler:
    """Draws tasks in one world, as it stands when the sampler is built.

    Build it once after the event script (`Situation.play`); the pools are computed then and
    every `sample` afterwards only draws.

    Args:
        situation: the `scenarios.world.situation.Situation` (its KB and reasoner).
        config: ratios and restrictions.

    Raises:
        TaskError: the scenario offers no task at all for these users.
    """

    def __init__(self, situation: object, config: TaskConfig | None = None) -> None:
        self.situation = situation
        self.config = config = config or TaskConfig()
        kb = situation.kb  # type: ignore[attr-defined]
        self.kb = kb
        self.domain = kb.domain
        humans = tuple(situation.humans)  # type: ignore[attr-defined]
        users = config.users or humans
        unknown = [u for u in users if u not in humans]
        if unknown:
            raise TaskError(f"TaskConfig.users: unknown human(s) {', '.join(unknown)} "
                            f"(humans: {', '.join(humans)})")
        self.users = tuple(users)
        scenario = situation.scenario  # type: ignore[attr-defined]
        in_world = {o.id for o in scenario.objects} | {f.id for f in scenario.furniture}
        movable = set(kb.individuals(Kind.MOVABLE)) & in_world
        self.objects = tuple(sorted(movable))
        places = set(kb.individuals(Kind.SUPPORT)) | set(kb.individuals(Kind.CONTAINER))
        self.places = tuple(sorted((places & in_world) - movable))
        self.supports = frozenset(kb.individuals(Kind.SUPPORT)) & in_world - movable
        self.pools = self._pools()
        if not (self.pools.classic or self.pools.divergence or self.pools.injectable):
            raise TaskError(f"{situation.scenario.source}: no object any of "  # type: ignore[attr-defined]
                            f"{', '.join(self.users)} could ask for")

    # ------------------------------------------------------------------ pools
    def _pools(self) -> _Pools:
        kb = self.kb
        pools = _Pools()
        divergent = {(d.agent, d.subject) for d in kb.divergences() if d.subject in self.objects}
        for user in self.users:
            known = kb.known_subjects(user)
            for obj in self.objects:
                if (user, obj) in divergent:
                    pools.divergence.append((user, obj))
                elif obj in known:
                    pools.classic.append((user, obj))
                    if self._landmark(obj) is not None and self._alternatives(obj):
                        pools.injectable.append((user, obj))
                elif self.config.unknown_objects:
                    pools.classic.append((user, obj))
        if not pools.classic and not self.config.unknown_objects:
            pools.classic = [(u, o) for u in self.users for o in self.objects
                             if (u, o) not in divergent]
        return pools

    def _landmark(self, obj: str) -> str | None:
        """The support or container an object is on/in (robot's view), or None."""
        for _, landmark in self.kb.facts_about(None, obj):
            if landmark in self.places:
                return landmark
        return None

    def _alternatives(self, obj: str) -> list[tuple[str, str | None]]:
        """Where a false belief about ``obj`` can put it: ``(place, same-type object there)``
        first for places holding an object of its type (the study's confusion), then other
        supports. Sorted, so draws are reproducible."""
        kb = self.kb
        here = self._landmark(obj)
        cls = kb.class_of(obj)
        same: list[tuple[str, str | None]] = []
        for other in self.objects:
            if other == obj or kb.class_of(other) != cls:
                continue
            there = self._landmark(other)
            if there is not None and there != here and there in self.supports:
                same.append((there, other))
        if same:
            return sorted(same)
        return [(p, None) for p in sorted(self.supports) if p != here]

    # ------------------------------------------------------------------ drawing
    def sample(self, rng: np.random.Generator, fb: bool) -> Task:
        """One task; ``fb`` asks for a false-belief one (a classic one when none exists).

        The destination of a move is a support or container other than where the robot sees
        the object. The task's `kind` is the intended one; `classify` checks it in the KB.
        """
        pools = self.pools
        origin = "classic"
        if fb and (pools.divergence or pools.injectable):
            inject = bool(pools.injectable) and (
                not pools.divergence or rng.random() < self.config.injected_share)
            origin = "injected" if inject else "divergence"
        pool = {"classic": pools.classic, "divergence": pools.divergence,
                "injected": pools.injectable}[origin]
        if not pool:
            pool, origin = (pools.divergence or pools.injectable), "divergence"
        user, obj = pool[int(rng.integers(len(pool)))]
        injected: tuple[tuple[str, tuple[float, float, float, float]], ...] = ()
        if origin == "injected":
            injected = (self._false_belief(obj, rng),)
        action, to = "bring", None
        if rng.random() < self.config.move_ratio:
            here = self._landmark(obj)
            options = [p for p in self.places if p != here]
            if options:
                action, to = "move", options[int(rng.integers(len(options)))]
        kind = "fb" if origin in ("divergence", "injected") else "classic"
        suffix = f"-{to}" if to else ""
        return Task(id=f"{action}-{obj}{suffix}-{user}", user=user, action=action, object=obj,
                    to=to, origin=origin, injected=injected, kind=kind)

    def _false_belief(self, obj: str, rng: np.random.Generator
                      ) -> tuple[str, tuple[float, float, float, float]]:
        reasoner = self.situation.reasoner  # type: ignore[attr-defined]
        options = self._alternatives(obj)
        place, other = options[int(rng.integers(len(options)))]
        if other is not None:  # she believes it where its namesake really is
            pose = reasoner.pose_of(other)
        else:
            pose = reasoner.pose_on(obj, place)
        return (obj, (pose.x, pose.y, pose.z, pose.yaw_deg))

    def tasks(self, rng: np.random.Generator, count: int, fb_ratio: float | None = None
              ) -> list[Task]:
        """``count`` tasks with the exact FB share of `is_fb_index`."""
        ratio = self.config.fb_ratio if fb_ratio is None else fb_ratio
        return [self.sample(rng, is_fb_index(i, ratio)) for i in range(count)]


def scenario_tasks(situation: object) -> list[Task]:
    """The scenario file's own ``tasks:`` as `Task` objects (kind decided by `classify`)."""
    scenario = situation.scenario  # type: ignore[attr-defined]
    return [Task(id=t.id, user=t.user, action=t.action, object=t.object, to=t.to,
                 origin="scenario") for t in scenario.tasks]


def prepare(situation: object, task: Task, step: int | None = None) -> Task:
    """Give the user the task's injected beliefs, then classify the task in the KB.

    Returns the task with its observed `kind`.
    """
    reasoner = situation.reasoner  # type: ignore[attr-defined]
    step = situation.step if step is None else step  # type: ignore[attr-defined]
    for obj, (x, y, z, yaw) in task.injected:
        reasoner.believe_pose(task.user, obj, (x, y, z), yaw, step=step,
                              cause=f"simulation: {task.id}: injected false belief about {obj}")
    return classify(situation.kb, task)  # type: ignore[attr-defined]


def classify(kb: object, task: Task) -> Task:
    """The task with ``kind`` observed: ``fb`` iff the user's belief about the object diverges
    from the robot's now."""
    divergent = any(d.subject == task.object for d in kb.divergences(task.user))  # type: ignore[attr-defined]
    kind = "fb" if divergent else "classic"
    if kind == task.kind:
        return task
    return Task(id=task.id, user=task.user, action=task.action, object=task.object, to=task.to,
                origin=task.origin, injected=task.injected, kind=kind)


def belief_agrees(kb: object, task: Task) -> bool:
    """Whether the user's belief about the task object's location agrees with the robot's now
    (no divergence about it): at the end of an FB dialogue, whether her false belief was
    repaired."""
    return not any(d.subject == task.object for d in kb.divergences(task.user))  # type: ignore[attr-defined]


def task_counts(tasks: Sequence[Task]) -> dict[str, int]:
    """How many tasks of each kind."""
    return {kind: sum(1 for t in tasks if t.kind == kind) for kind in TASK_KINDS}


__all__ = [
    "ACTIONS",
    "ORIGINS",
    "TASK_KINDS",
    "Task",
    "TaskConfig",
    "TaskError",
    "TaskSampler",
    "belief_agrees",
    "classify",
    "is_fb_index",
    "prepare",
    "scenario_tasks",
    "task_counts",
]
