"""Configuration of the dialogue manager: one frozen dataclass, validated on construction.

Every number that shapes a dialogue lives here, not in module constants, so an
experiment can state exactly which manager it ran and two managers with equal configs behave
identically. The handcrafted rules' thresholds are part of it because the rules and the belief
they read are tuned together: a threshold on b(top) means nothing without the ε and the pruning
that produced b(top).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass, fields
from typing import TYPE_CHECKING, TypeVar

from his.errors import DialogueError

if TYPE_CHECKING:
    from _typeshed import DataclassInstance

Config = TypeVar("Config", bound="DataclassInstance")


def strict_from_dict(
    cls: type[Config], data: Mapping[str, object], error: type[Exception]
) -> Config:
    """Rebuild a config dataclass from `asdict` output, refusing unknown keys with ``error``
    (a saved file written by another version must not be half-read silently); the values are
    checked by the dataclass's own validation."""
    unknown = sorted(set(data) - {f.name for f in fields(cls)})
    if unknown:
        raise error(f"{cls.__name__}: unknown field(s) {', '.join(unknown)}")
    build: Callable[..., Config] = cls
    return build(**data)


@dataclass(frozen=True)
class DialogueConfig:
    """How the HIS belief is kept and how the handcrafted rules read it.

    Attributes:
        belief_aware: compute the d-status (the top partition matched in the user's graph as
            well as in the robot's) and allow the summary action inform-divergent-belief.
            False is the study's HDC/LEARNT belief state, True its BA-HDC/BA-LEARNT one.
        max_partitions: the cap on partitions; beyond it the least believed sibling pair is
            merged back into the partition it was split from (Young et al. 2010), so the cost
            of a turn is bounded however long the dialogue.
        max_hypotheses: the cap on hypotheses (partition x last user act x history); the
            surplus is folded into the best hypothesis of the same partition, so no partition
            loses its support and no belief mass is lost.
        epsilon: P(u|p) of one user-act item inconsistent with a partition (the M
            of the HIS observation model, per item): how often a user says something
            contrary to her goal.
        prior_smoothing: weight of the uniform "ontology volume" in a partition's prior,
            mixed with the share of the robot's objects that match it, so a description the
            robot's model does not match (a false belief) keeps some mass.
        min_belief: hypotheses below this belief are folded into their partition's best one.
        max_nbest: N-best hypotheses beyond this are dropped (confidences renormalised).
        max_turns: system turns after which the manager says goodbye (the study's turn cap).
        execute_threshold: b(top) the handcrafted rules need to execute a grounded command.
        offer_threshold: b(top) they need to offer (or select, or inform) rather than confirm.
        confirm_threshold: below it they ask again (request) rather than confirm.
        divergence_threshold: b(top) BA-HDC needs to state a divergent belief.
    """

    belief_aware: bool = False
    max_partitions: int = 32
    max_hypotheses: int = 64
    epsilon: float = 0.01
    prior_smoothing: float = 0.3
    min_belief: float = 1e-5
    max_nbest: int = 5
    max_turns: int = 20
    execute_threshold: float = 0.8
    offer_threshold: float = 0.6
    confirm_threshold: float = 0.3
    divergence_threshold: float = 0.6

    def __post_init__(self) -> None:
        for name in ("max_partitions", "max_hypotheses", "max_nbest", "max_turns"):
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool) or value < 1:
                raise DialogueError(
                    f"DialogueConfig.{name}: expected an integer >= 1, got {value!r}"
                )
        if self.max_partitions < 2:
            raise DialogueError(
                f"DialogueConfig.max_partitions: expected >= 2 (a partition and its complement), "
                f"got {self.max_partitions}"
            )
        if self.max_hypotheses < self.max_partitions:
            raise DialogueError(
                f"DialogueConfig.max_hypotheses: expected >= max_partitions "
                f"({self.max_partitions}), got {self.max_hypotheses}"
            )
        probabilities = (
            "epsilon", "prior_smoothing", "min_belief", "execute_threshold", "offer_threshold",
            "confirm_threshold", "divergence_threshold",
        )
        for name in probabilities:
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or isinstance(value, bool) or not (
                math.isfinite(value) and 0.0 <= value <= 1.0
            ):
                raise DialogueError(
                    f"DialogueConfig.{name}: expected a number in [0, 1], got {value!r}"
                )
        if not 0.0 < self.epsilon < 1.0:
            raise DialogueError(
                f"DialogueConfig.epsilon: expected 0 < epsilon < 1, got {self.epsilon}"
            )
        if not isinstance(self.belief_aware, bool):
            raise DialogueError(
                f"DialogueConfig.belief_aware: expected a bool, got {self.belief_aware!r}"
            )

    @classmethod
    def for_policy(cls, policy: str, **overrides: object) -> DialogueConfig:
        """The config a named policy runs with: belief-aware for the ``ba-`` policies, with
        other fields as given (an unknown field is a `DialogueError`).

        >>> DialogueConfig.for_policy("ba-hdc").belief_aware
        True
        """
        aware = policy.strip().lower().startswith("ba-")
        return strict_from_dict(cls, {"belief_aware": aware, **overrides}, DialogueError)

    def as_dict(self) -> dict[str, object]:
        """The fields as plain values (for saved policies and experiment reports)."""
        return asdict(self)

    @classmethod
    def from_dict(cls, data: Mapping[str, object]) -> DialogueConfig:
        """The inverse of `as_dict`; unknown keys are an error, not silently ignored."""
        return strict_from_dict(cls, data, DialogueError)
