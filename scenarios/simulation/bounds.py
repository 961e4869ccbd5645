"""The sanity bounds on the same users, and how any policy is told that a dialogue begins.

- `OraclePolicy` knows the user's goal. Among the actions the manager admits it executes as soon
  as the execute would carry exactly her command, and otherwise prefers an offer, an inform or an
  inform-divergent-belief *about her object*; failing those it follows the belief-aware
  handcrafted rules, with every action about another object removed. It runs on a belief-aware
  manager. An upper bound for the handcrafted configurations, not a proof of optimality.
- `RandomPolicy` picks uniformly among the admissible actions (a lower bound).

`begin_dialogue` is the one place that knows what a policy needs before a dialogue: the bounds
get the task, the manager and the dialogue's own random stream; a learnt policy breaks its ties
with that stream and resets its per-dialogue learning state. The simulation runner, its replay
and the Gymnasium episodes all call it, so the three run a policy the same way.
"""

from __future__ import annotations

import numpy as np

from his.actions import Mapped
from his.handcrafted import HandcraftedPolicy
from his.learnt import LearntPolicy
from his.manager import DialogueManager
from his.policy import Policy
from his.summary import SummaryState
from ontology.errors import BahisError
from scenarios.simulation.tasks import Task


class BoundError(BahisError, ValueError):
    """An unknown bound policy."""


class BoundPolicy(Policy):
    """A policy that is told each dialogue's task, manager and random stream before it starts."""

    def begin(self, task: Task, manager: DialogueManager, rng: np.random.Generator) -> None:
        """Prepare for the next dialogue."""


class RandomPolicy(BoundPolicy):
    """A uniformly random choice among the admissible summary actions (the lower bound).

    Args:
        rng: the generator until the first dialogue begins; each dialogue then brings its own
            (`begin`), for reproducibility.
        belief_aware: run on a belief-aware manager (inform-divergent-belief is admissible).
    """

    def __init__(self, rng: np.random.Generator | None = None, belief_aware: bool = True) -> None:
        self.rng = rng or np.random.default_rng(0)
        self.belief_aware = bool(belief_aware)
        self.name = "random"

    def begin(self, task: Task, manager: DialogueManager, rng: np.random.Generator) -> None:
        """Draw this dialogue's choices from its own stream."""
        self.rng = rng

    def _act(self, state: SummaryState, admissible: tuple[str, ...]) -> str:
        return admissible[int(self.rng.integers(len(admissible)))]


class OraclePolicy(BoundPolicy):
    """A policy that knows the user's goal (the upper bound; see the module docstring).

    `begin` gives it the task and the manager before each dialogue: the oracle previews what
    each admissible action would say (`DialogueManager.mapper`) to keep the ones about her
    object.
    """

    ABOUT_OBJECT = ("inform-divergent-belief", "offer", "inform")

    def __init__(self) -> None:
        self.belief_aware = True
        self.name = "oracle"
        self._rules = HandcraftedPolicy(belief_aware=True)
        self._goal: tuple[str, str, str] | None = None
        self._manager: DialogueManager | None = None

    def begin(self, task: Task, manager: DialogueManager, rng: np.random.Generator) -> None:
        """The goal of the next dialogue and its manager."""
        self._goal = task.command
        self._manager = manager

    def _act(self, state: SummaryState, admissible: tuple[str, ...]) -> str:
        manager = self._manager
        if self._goal is None or manager is None:
            return self._rules.act(state, admissible)

        def preview(action: str) -> Mapped:  # what it would say now, without saying it
            return manager.mapper.act(action, manager.analysis, manager.memory)

        action, obj, to = self._goal
        if "greet" in admissible:
            return "greet"
        if "execute" in admissible:
            command = preview("execute").command
            if command is not None and (command[0], command[1],
                                        command[2] or manager.user) == (action, obj, to):
                return "execute"
        wrong: set[str] = {"execute"}
        for candidate in self.ABOUT_OBJECT:
            if candidate not in admissible:
                continue
            about = preview(candidate).act.value("object")
            if about == obj and not (candidate == "offer" and action == "move"
                                     and preview(candidate).act.value("to") != to):
                return candidate
            if about is not None:
                wrong.add(candidate)
        rest = tuple(a for a in admissible if a not in wrong and a != "bye") or admissible
        return self._rules.act(state, rest)


def bound_policy(name: str, rng: np.random.Generator | None = None) -> BoundPolicy:
    """``"oracle"`` or ``"random"``."""
    if name == "oracle":
        return OraclePolicy()
    if name == "random":
        return RandomPolicy(rng)
    raise BoundError(f"unknown bound policy {name!r} (expected oracle or random)")


def begin_dialogue(policy: Policy, task: Task, manager: DialogueManager,
                   rng: np.random.Generator) -> None:
    """Tell ``policy`` that a dialogue about ``task`` begins, with ``rng`` its random stream."""
    if isinstance(policy, BoundPolicy):
        policy.begin(task, manager, rng)
    elif isinstance(policy, LearntPolicy):
        policy.rng = rng
        policy.begin_dialogue()


__all__ = ["BoundError", "BoundPolicy", "OraclePolicy", "RandomPolicy", "begin_dialogue",
           "bound_policy"]
