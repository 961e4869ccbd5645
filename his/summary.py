"""The summary space: what a policy sees of the belief, and which actions it chooses among.

HIS policies do not act on the full belief (partitions are open-ended) but on a small summary
(Young et al. 2010):

- ``b_top``, ``b_second``: the belief of the two best goals (continuous; see below);
- ``last_user_act``: the act type of the top hypothesis's last user act (``none`` before the
  user spoke);
- ``p_status``: how many objects the top partition matches in the robot's graph (``none``,
  ``unique``, ``non-unique``);
- ``h_status``: the grounding of the top hypothesis (``none``, ``informed``, ``grounded``,
  ``requested``; his/history.py);
- ``d_status`` (belief-aware only, else always ``none``): ``divergent`` when the top
  partition picks, in the user's effective view (`his.matching.Matcher.views`), an object
  the robot's view does not (she means something that is not where she believes),
  ``consistent`` when it does not, ``none`` when neither view has a match. That the robot
  sees more objects fitting than she knows of is no divergence: she holds no belief about
  them. Both views come from one query across the robot's and her graph
  (`kb.KnowledgeBase.match_views`), which says per object where it matches.

Deviations from the published HIS:

- ``b_top`` and ``b_second`` are the beliefs of the two best *goals*, a goal being the
  partitions that ask for the same command about the same objects (the same matches in the
  robot's view, and in the user's when belief-aware). Partitions are descriptions; once the
  user has accepted "the brown book", the partitions that still differ only in where she first
  said it was are one goal for the robot, and splitting b(top) between them made the rules
  offer an object she had already accepted. Partitions that match nothing stay apart.
- When belief-aware and divergent, the p-status counts the objects of the *user's* view, the
  ones she can mean, so that after a rejected inform-divergent-belief the rules offer the
  object she means rather than the robot's namesake. Without a divergence both views agree
  on the top partition, so classic dialogues get the same p-status with and without belief
  awareness (tests/his/test_manager.py checks whole dialogues are identical).

`SummaryState.vector` and `SUMMARY_SIGNATURE` are the contract with learnt policies:
a policy file stores the signature it was trained on and refuses another one.
"""

from __future__ import annotations

import operator
from collections.abc import Hashable, Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from his.acts import ACT_TYPES, DialogueAct
from his.belief import BeliefState
from his.history import H_STATUS, History
from his.matching import Matcher, Views
from his.partitions import Partition
from his.taskmodel import DESTINATION, OBJECT, TASK

SUMMARY_ACTIONS = (
    "greet",
    "request",
    "confirm",
    "confreq",
    "select",
    "offer",
    "execute",
    "inform",
    "inform-divergent-belief",
    "repeat",
    "bye",
)
"""The summary actions, in a fixed order (a learnt policy's action index)."""

USER_ACT_TYPES = ("none", *ACT_TYPES)
P_STATUS = ("none", "unique", "non-unique")
D_STATUS = ("none", "consistent", "divergent")

SUMMARY_SIGNATURE: Mapping[str, object] = MappingProxyType(
    {
        "version": 1,
        "continuous": ("b_top", "b_second"),
        "last_user_act": USER_ACT_TYPES,
        "p_status": P_STATUS,
        "h_status": H_STATUS,
        "d_status": D_STATUS,
        "actions": SUMMARY_ACTIONS,
    }
)
"""A stable description of the summary space: equal signatures, compatible policies."""


@dataclass(frozen=True)
class SummaryState:
    """What the policy sees of one turn's belief.

    Attributes:
        b_top: belief of the best partition.
        b_second: belief of the second best (0 when there is one partition).
        last_user_act: act type of the top hypothesis's last user act (`USER_ACT_TYPES`).
        p_status: matches of the top partition (`P_STATUS`).
        h_status: grounding of the top hypothesis (`his.history.H_STATUS`).
        d_status: belief divergence of the top partition (`D_STATUS`).
        turn: system turns so far (not a feature; for turn caps and logs).
    """

    b_top: float
    b_second: float
    last_user_act: str
    p_status: str
    h_status: str
    d_status: str = "none"
    turn: int = 0

    @staticmethod
    def feature_names() -> tuple[str, ...]:
        """Names of the entries of `vector`, in order."""
        names = ["b_top", "b_second"]
        names += [f"last_user_act={t}" for t in USER_ACT_TYPES]
        names += [f"p_status={t}" for t in P_STATUS]
        names += [f"h_status={t}" for t in H_STATUS]
        names += [f"d_status={t}" for t in D_STATUS]
        return tuple(names)

    def vector(self) -> np.ndarray:
        """The state as features: the two beliefs, then one-hot codes of the discrete parts.

        >>> SummaryState(0.9, 0.05, "inform", "unique", "informed").vector().shape
        (28,)
        """
        out = np.zeros(len(self.feature_names()))
        out[0], out[1] = self.b_top, self.b_second
        offset = 2
        for value, values in (
            (self.last_user_act, USER_ACT_TYPES),
            (self.p_status, P_STATUS),
            (self.h_status, H_STATUS),
            (self.d_status, D_STATUS),
        ):
            out[offset + values.index(value)] = 1.0
            offset += len(values)
        return out

    def as_dict(self) -> dict[str, object]:
        """The fields as plain values (for ``--json`` logs)."""
        return {
            "b_top": round(self.b_top, 4),
            "b_second": round(self.b_second, 4),
            "last_user_act": self.last_user_act,
            "p_status": self.p_status,
            "h_status": self.h_status,
            "d_status": self.d_status,
            "turn": self.turn,
        }


@dataclass(frozen=True)
class BeliefAnalysis:
    """Everything the compatibility test and the mapping need about one turn's belief.

    Attributes:
        top, b_top, second, b_second: the two best partitions and their beliefs.
        user_act, history: the top hypothesis's last user act and grounding history.
        robot: objects the top partition matches in the robot's graph.
        user: the same in the user's effective view (belief-aware only, else None).
        candidates: the objects the user can mean (``user`` when divergent, else ``robot``).
        divergent: the one object she means when it is not where she believes (the subject
            of an inform-divergent-belief), else None.
        belief: the belief itself (marginals, for choosing what to confirm).
    """

    top: Partition
    b_top: float
    second: Partition | None
    b_second: float
    user_act: DialogueAct | None
    history: History
    robot: frozenset[str]
    user: frozenset[str] | None
    candidates: tuple[str, ...]
    divergent: str | None
    p_status: str
    h_status: str
    d_status: str
    belief: BeliefState


_BELIEF = operator.itemgetter(1)
"""The belief of a ``(partition, belief)`` pair: without ties, sorting by it alone
(descending) gives the order of ``(-belief, partition key)`` without building the keys."""


def _goal_key(partition: Partition, matcher: Matcher, belief_aware: bool) -> Hashable:
    """Partitions with the same key are one goal for the robot: the same command about the
    same objects (in the robot's view, and in the user's when belief-aware)."""
    robot = matcher.mask(partition)  # the objects as masks: equal masks, equal sets
    user = matcher.user_mask(partition) if belief_aware else None
    if not robot and not user:
        return ("partition", partition.key)
    if user is not None and not user & ~robot:  # no divergence: the robot's objects decide
        user = None
    return (
        partition.positive(TASK), partition.excluded(TASK),
        partition.positive(DESTINATION), partition.excluded(DESTINATION), robot, user,
    )


def goals(
    belief: BeliefState, matcher: Matcher, belief_aware: bool
) -> list[tuple[Partition, float]]:
    """The goals, best first: each as its most believed partition and the summed belief."""
    first: dict[Hashable, Partition] = {}  # partitions come best first: the first is the best
    mass: dict[Hashable, float] = {}
    for partition, b in belief.partitions():
        key = _goal_key(partition, matcher, belief_aware)
        first.setdefault(key, partition)
        mass[key] = mass.get(key, 0.0) + b
    ranked = [(first[k], mass[k]) for k in first]
    if len(set(mass.values())) == len(ranked):  # no tie: the beliefs alone order them
        return sorted(ranked, key=_BELIEF, reverse=True)
    return sorted(ranked, key=lambda pb: (-pb[1], pb[0].key))


def d_status_of(views: Views) -> str:
    """The d-status of what the top partition picks: ``divergent`` when, in the user's
    effective view, it picks an object only her graph matches (she means something that is
    not where she believes), ``consistent`` when it picks something and nothing of hers
    diverges, ``none`` when it picks nothing in either view."""
    if views.hers_only:
        return "divergent"
    if views.robot or views.user:
        return "consistent"
    return "none"


def summarise_belief(
    belief: BeliefState, matcher: Matcher, belief_aware: bool, turn: int
) -> tuple[SummaryState, BeliefAnalysis]:
    """The summary state of a belief, and the analysis behind it."""
    ranking = goals(belief, matcher, belief_aware)
    top, b_top = ranking[0]
    second, b_second = ranking[1] if len(ranking) > 1 else (None, 0.0)
    user_act, history, _ = belief.best_hypothesis(top)
    user: frozenset[str] | None = None
    d_status = "none"
    divergent = None
    if belief_aware:
        views = matcher.views(top)
        robot, user = views.robot, views.user
        d_status = d_status_of(views)
        candidates = user if d_status == "divergent" else robot
        if d_status == "divergent" and len(user) == 1:
            divergent = next(iter(user))
    else:
        robot = candidates = matcher.match(top)
    p_status = "none" if not candidates else "unique" if len(candidates) == 1 else "non-unique"
    h_status = history.status(top, OBJECT)
    state = SummaryState(
        b_top=float(b_top),
        b_second=float(b_second),
        last_user_act=user_act.type if user_act is not None else "none",
        p_status=p_status,
        h_status=h_status,
        d_status=d_status,
        turn=turn,
    )
    analysis = BeliefAnalysis(
        top=top, b_top=b_top, second=second, b_second=b_second, user_act=user_act,
        history=history, robot=robot, user=user, candidates=tuple(sorted(candidates)),
        divergent=divergent, p_status=p_status, h_status=h_status, d_status=d_status,
        belief=belief,
    )
    return state, analysis
