"""The grounding history of a hypothesis (Young et al. 2010).

Each node of the goal tree (here: each slot of a partition) carries a grounding state driven
deterministically by the pair (system act, user act):

========================  ==========================================================
state                     reached when
========================  ==========================================================
``initial``               nothing was said about the slot
``user-informed``         the user gave the value once
``system-informed``       the system mentioned the value (offer, confirm, inform...)
``grounded``              both sides said it: the user affirmed the system's value, or
                          repeated a value she or the system had given
``denied``                the user rejected the system's value for this slot
========================  ==========================================================

``user-requested`` is kept as a set of requested slots apart from the value states, because a
request is about a slot whatever its value ("where is it?"), and is cleared by the system's
next inform. The history is part of a hypothesis, not of the partition, because whether a
value is grounded depends on which reading of the user's turn was right.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from his.acts import DialogueAct
from his.partitions import Partition

INITIAL = "initial"
USER_INFORMED = "user-informed"
SYSTEM_INFORMED = "system-informed"
GROUNDED = "grounded"
DENIED = "denied"
STATES = (INITIAL, USER_INFORMED, SYSTEM_INFORMED, GROUNDED, DENIED)

H_STATUS = ("none", "informed", "grounded", "requested")
"""The h-status of the summary state, from the top hypothesis's history."""

PROPOSING = frozenset({"confirm", "confreq", "offer", "select"})
"""System acts whose items are proposals the user can affirm or negate."""
INFORMING = frozenset({"inform", "deny"})
"""System acts that state facts about one object (``object=X``) the user can accept."""


@dataclass(frozen=True)
class History:
    """Grounding states per slot (only the non-initial ones) and the user's pending requests."""

    states: tuple[tuple[str, str], ...] = ()
    requested: frozenset[str] = frozenset()

    # Histories are keys of every hypothesis (hashed many times per turn): the hash is
    # computed once. It is kept out of pickles, since string hashes differ between processes.
    def __hash__(self) -> int:
        try:
            found: int = self.__dict__["_hash"]
            return found
        except KeyError:
            h = hash((self.states, self.requested))
            object.__setattr__(self, "_hash", h)
            return h

    def __reduce__(self) -> tuple[type, tuple[tuple[tuple[str, str], ...], frozenset[str]]]:
        return (History, (self.states, self.requested))

    def state(self, slot: str) -> str:
        """The grounding state of a slot."""
        for name, state in self.states:
            if name == slot:
                return state
        return INITIAL

    def as_dict(self) -> dict[str, str]:
        """Slot → state (non-initial ones)."""
        return dict(self.states)

    def keeping(self, slots: frozenset[str]) -> History:
        """The history once a merge made the partition forget every slot not in ``slots``
        (itself when it has no other)."""
        states = tuple(s for s in self.states if s[0] in slots)
        if len(states) == len(self.states):
            return self
        return History(states, self.requested)

    def status(self, partition: Partition, object_slot: str) -> str:
        """The h-status: ``requested`` (the user asked something not yet answered),
        ``grounded`` (the object's identity is grounded, or every value the partition fixes
        is), ``informed`` (the user gave values not yet grounded) or ``none``."""
        if self.requested:
            return "requested"
        states = dict(self.states)
        if partition.value(object_slot) and states.get(object_slot) == GROUNDED:
            return "grounded"
        fixed = [s for s in partition.positive_slots() if s != object_slot]
        if fixed and all(states.get(s) == GROUNDED for s in fixed):
            return "grounded"
        if any(states.get(s) in (USER_INFORMED, GROUNDED) for s in partition.positive_slots()):
            return "informed"
        return "none"


def proposed_items(act: DialogueAct | None, object_slot: str) -> tuple[tuple[str, str], ...]:
    """The (slot, value) pairs of a system act that are claims about the user's goal.

    Offers, confirmations and selections propose every value they carry; an inform or a deny
    about one object proposes only its identity (its location items are facts about the world,
    not about what the user wants).
    """
    if act is None:
        return ()
    if act.type in PROPOSING:
        return tuple((i.slot, i.value) for i in act.items if i.value is not None and not i.negated)
    if act.type in INFORMING:
        return tuple(
            (i.slot, i.value) for i in act.items
            if i.slot == object_slot and i.value is not None and not i.negated
        )
    return ()


def alternatives(act: DialogueAct | None) -> tuple[tuple[str, str], ...]:
    """The alternatives of a ``select``: the items whose slot repeats (the others, such as
    the type in "which book: the red or the brown one?", are context); none without an act."""
    if act is None:
        return ()
    slots = [i.slot for i in act.items if i.value is not None]
    return tuple(
        (i.slot, i.value) for i in act.items
        if i.value is not None and not i.negated and slots.count(i.slot) > 1
    )


class Transition:
    """What one turn does to a hypothesis's history, for one reading of the user's turn,
    prepared once for every hypothesis.

    What a turn does to a history depends on the partition only through its relation
    (``yes``/``no``/``open``) to a few items, `items`; `content` takes those relations, so
    the belief update computes them once per partition and shares the result among the
    partitions (and histories) that agree on them.

    Args:
        user_act: this reading of the user's turn.
        system_act: the system act the user answered (None on the first turn).
        accepted: the user accepted an inform/deny about an object (affirmed it, or went on
            without objecting; see `his.belief.ObservationModel.accepts`).
        object_slot: the name of the identity slot.
        known_slot: the slots of the task model (items of other slots are ignored).
    """

    __slots__ = ("items", "_proposals", "_informing", "_affirm", "_deny", "_accepted",
                 "_requests", "_informs")

    def __init__(
        self,
        user_act: DialogueAct,
        system_act: DialogueAct | None,
        *,
        accepted: bool,
        object_slot: str,
        known_slot: frozenset[str],
    ) -> None:
        proposals = proposed_items(system_act, object_slot)
        self._proposals = proposals
        self._informing = system_act is not None and system_act.type in INFORMING
        kind = user_act.type
        self._affirm = kind == "affirm" and system_act is not None and system_act.type != "select"
        self._deny = kind in ("negate", "reqalts") and system_act is not None and (
            system_act.type in ("confirm", "confreq", "offer")
        )
        self._accepted = (
            tuple(p for p in proposals if p[0] == object_slot) if accepted else ()
        )
        requests: list[str] = []
        informs: list[tuple[str, str]] = []
        for item in user_act.items:
            if item.slot not in known_slot:
                continue
            if item.value is None:
                if kind == "request":
                    requests.append(item.slot)
                continue
            if not item.negated:
                informs.append((item.slot, item.value))
        self._requests = tuple(requests)
        self._informs = tuple(informs)
        self.items: tuple[tuple[str, str], ...] = tuple(dict.fromkeys((*proposals, *informs)))

    def content(
        self, history: History, relation: Mapping[tuple[str, str], str]
    ) -> tuple[tuple[tuple[str, str], ...], frozenset[str]] | None:
        """The next history's ``(states, requested)``, given the partition's relation to each
        of `items`; None when it is the same history (the belief registers histories by
        content)."""
        states = dict(history.states)
        changed = False  # whether a state was set to another value than it had
        for pair in self._proposals:
            if relation[pair] == "yes" and states.get(pair[0], INITIAL) == INITIAL:
                states[pair[0]] = SYSTEM_INFORMED
                changed = True
        if self._affirm:
            for pair in self._proposals:
                if relation[pair] == "yes" and states.get(pair[0]) != GROUNDED:
                    states[pair[0]] = GROUNDED
                    changed = True
        elif self._deny:
            for pair in self._proposals:
                if relation[pair] == "no" and states.get(pair[0]) != DENIED:
                    states[pair[0]] = DENIED
                    changed = True
        for pair in self._accepted:
            if relation[pair] == "yes" and states.get(pair[0]) != GROUNDED:
                states[pair[0]] = GROUNDED
                changed = True
        for pair in self._informs:
            if relation[pair] != "yes":
                continue
            current = states.get(pair[0], INITIAL)
            state = GROUNDED if current in (USER_INFORMED, SYSTEM_INFORMED, GROUNDED) else (
                USER_INFORMED)
            if current != state:
                states[pair[0]] = state
                changed = True
        requested = frozenset() if self._informing else history.requested
        if self._requests:
            requested = requested.union(self._requests)
        # unchanged states are the history's own, sorted as every history of a belief is
        after = tuple(sorted(states.items())) if changed else history.states
        if after == history.states and requested == history.requested:
            return None
        return after, requested
