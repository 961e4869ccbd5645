"""The policy interface every dialogue policy implements, and the registry of named policies.

As in Stable-Baselines3, the public `Policy.act` validates and wraps one abstract `_act`, so
handcrafted and learnt policies share one contract: given the summary state and the admissible
summary actions (the compatibility test's output), return one of them. The registry maps
names to factories by import path, loaded on first use (like rdflib's plugins), so adding a
policy is one line here and no module is imported before it is asked for; an unknown name
raises with a did-you-mean suggestion. ``"learnt"`` and ``"ba-learnt"`` are the KTD-SARSA
policies (his/learnt.py).
"""

from __future__ import annotations

import importlib
from abc import ABC, abstractmethod
from collections.abc import Mapping, Sequence
from types import MappingProxyType

from his.errors import PolicyError, UnknownNameError
from his.summary import SUMMARY_ACTIONS, SummaryState


class Policy(ABC):
    """Chooses a summary action from the summary state.

    Subclasses implement `_act`; they set ``name`` and ``belief_aware`` (True when the policy
    reads the d-status or uses inform-divergent-belief, so it needs a belief-aware manager).
    """

    name: str = "policy"
    belief_aware: bool = False

    def act(self, state: SummaryState, admissible: Sequence[str]) -> str:
        """The summary action to take.

        Args:
            state: this turn's summary state.
            admissible: the summary actions the compatibility test allows (non-empty).

        Raises:
            PolicyError: ``admissible`` is empty or names an unknown action, or the policy
                chose an action that is not admissible.
        """
        offered = tuple(admissible)
        if not offered:
            raise PolicyError(f"policy {self.name!r}: no admissible summary action to choose from")
        unknown = [a for a in offered if a not in SUMMARY_ACTIONS]
        if unknown:
            raise PolicyError(
                f"policy {self.name!r}: unknown summary action(s) {', '.join(unknown)} "
                f"(known: {', '.join(SUMMARY_ACTIONS)})"
            )
        action = self._act(state, offered)
        if action not in offered:
            raise PolicyError(
                f"policy {self.name!r} chose {action!r}, which is not admissible "
                f"(admissible: {', '.join(offered)})"
            )
        return action

    @abstractmethod
    def _act(self, state: SummaryState, admissible: tuple[str, ...]) -> str:
        """The policy's choice among ``admissible`` (validated by `act`)."""

    def __repr__(self) -> str:
        return f"{type(self).__name__}(name={self.name!r}, belief_aware={self.belief_aware})"


POLICIES: Mapping[str, tuple[str, str, Mapping[str, object]]] = MappingProxyType(
    {
        "hdc": ("his.handcrafted", "HandcraftedPolicy", MappingProxyType({"belief_aware": False})),
        "ba-hdc": (
            "his.handcrafted", "HandcraftedPolicy", MappingProxyType({"belief_aware": True})
        ),
        # KTD-SARSA (his/learnt.py): fresh with rng=..., or loaded with path=...
        "learnt": ("his.learnt", "build_learnt_policy", MappingProxyType({"belief_aware": False})),
        "ba-learnt": (
            "his.learnt", "build_learnt_policy", MappingProxyType({"belief_aware": True})
        ),
    }
)
"""Policy name → (module, factory, default keyword arguments)."""


def policy_names() -> tuple[str, ...]:
    """The registered policy names."""
    return tuple(POLICIES)


def make_policy(name: str, **kwargs: object) -> Policy:
    """A policy by name (``"hdc"``, ``"ba-hdc"``, ``"learnt"``, ``"ba-learnt"``), built with
    keyword arguments (the factory's: ``config=`` for the handcrafted ones).

    >>> make_policy("ba-hdc").belief_aware
    True

    Raises:
        UnknownNameError: no policy of that name (with a did-you-mean suggestion).
        PolicyError: the factory did not produce a `Policy`.
    """
    key = name.strip().lower() if isinstance(name, str) else name
    if key not in POLICIES:
        raise UnknownNameError("policy", str(name), POLICIES)
    module, factory_name, defaults = POLICIES[key]
    factory = getattr(importlib.import_module(module), factory_name)
    policy = factory(**{**defaults, **kwargs})
    if not isinstance(policy, Policy):
        raise PolicyError(f"policy {name!r}: {module}.{factory_name} did not build a Policy")
    return policy
