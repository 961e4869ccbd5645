"""The HIS belief: hypotheses (partition, last user act, history) and their update.

One turn (Young et al. 2010):

1. **Split.** Every value the system's last act proposed and every value any reading of the
   user's turn mentions splits each partition that does not decide it. The two halves share
   the partition's belief by their prior mass; splitting adds no information.
2. **Observe.** b′(p, u′, d′) ∝ P(o|u′) · M(u′, p, a_m) · Σ b(p, ·, d), where P(o|u′) is the
   N-best confidence, M is 1 when the reading is consistent with p and the system act and a
   factor ε per inconsistency otherwise, and d′ follows deterministically (his/history.py).
3. **Prune.** Hypotheses beyond the cap (or below a floor) are folded into the best hypothesis
   of their partition, so no partition loses its support; partitions beyond the cap are merged
   sibling pair by sibling pair, least believed first, back into the partition they were split
   from. The cost of a turn is bounded by the caps, however long the dialogue.

Deviations from the published HIS, and why:

- The user-act type prior P(type(u′)|type(a_m)) is uniform: the parser's confidences already
  rank the readings of one turn, and the consistency of a reading's type with the system act
  is in M (an affirm of an offer the partition contradicts costs ε, a negate of one it agrees
  with too). A hand-set table per pair of act types would add dozens of parameters.
- M is ε per inconsistent item (and per contradicted proposal) rather than one ε: a reading
  that contradicts a partition twice is less likely than one that does once.
- The prior of a split is P(child) normalised over the two children rather than over the
  parent: the identity rule (his/matching.py) makes object counts non-additive, and the
  normalised form is what keeps the split belief-preserving anyway.
- The prior of an object description mixes the share of the robot's objects it matches with
  a uniform "ontology volume" (weight ``prior_smoothing``): a description that matches nothing
  in the robot's model (a user's false belief) still gets mass, so a user who insists can
  still be understood. When belief-aware, the objects it matches in the user's effective view
  count too (the "database" is both graphs): without that, the robot's counts outweighed what
  a false-belief user kept saying ("the brown one" for the book on her bedside table) as soon
  as the speech channel was noisy. Without a divergence both views give the same counts.
- Accepting without a "yes": after the system informed or denied something about an object X,
  a user who affirms, or goes on with an inform that does not contradict X's type and static
  attributes ("ok, bring it to me"), is taken to accept X as her object (factor ε for the
  partitions that exclude X); so is one who answers an offer of X by only giving the command
  ("bring it to me"). A "no" to a deny (she insists on her belief) still accepts X as the
  object she means, only not the information: her graph is told only after a yes or an
  inform. A "no" to an inform about X rejects X, as a "no" to an offer does.
- A user ``deny(hasColor=red)`` rules the values out (the parser's notation): its items are
  read as ``hasColor!=red``.
- When a noisy turn would multiply partitions beyond twice the cap, splitting already merges
  the least believed pairs between items; their undecided items are then treated as
  consistent (M = 1), which only touches partitions of negligible belief.
"""

from __future__ import annotations

import enum
import heapq
import itertools
import operator
from collections import defaultdict
from collections.abc import Callable, Iterable, Sequence
from typing import NamedTuple

from his import history as hist
from his.acts import DialogueAct, NBest
from his.config import DialogueConfig
from his.history import History
from his.matching import Matcher
from his.partitions import Partition, SortKey, Split, root
from his.taskmodel import DESTINATION, OBJECT, TASK, TaskModel


class _Unseen(enum.Enum):
    """The sentinel of a look-up that found nothing yet (None is a cached answer)."""

    UNSEEN = enum.auto()


_UNSEEN = _Unseen.UNSEEN

_COMMAND_KINDS = ("task", "destination")
"""The slot kinds whose split shares are uniform volumes (`GoalPrior.split_ratio`); the others
describe the object."""

_PRODUCTS = 4096
"""At most this many ontology volumes are remembered (`GoalPrior._product`)."""

_BELIEF = operator.itemgetter(1)
"""The belief of a ``(key, belief)`` item: without ties, sorting by it alone (descending)
gives the order of the full key, without building a key per item."""

Key = tuple[int, int, int]
"""A hypothesis: its partition, its last user act, its history, each as an index into the
belief's registry of those seen in this dialogue (partitions, acts and histories hash slowly,
and the same few recur in every hypothesis of a turn)."""


class GoalPrior:
    """The prior mass of partitions, for sharing belief when one is split.

    Task and destination values are uniform (the ontology gives no reason to prefer a
    command); object descriptions mix the share of matching objects with the uniform volume
    (see the module docstring). The matching objects are the robot's; when belief-aware, also
    those the description fits in the user's effective view, since she describes her object
    from her own beliefs (without a divergence the two sets are the same).
    """

    def __init__(
        self, model: TaskModel, matcher: Matcher, smoothing: float, belief_aware: bool = False
    ) -> None:
        self.model = model
        self.matcher = matcher
        self.smoothing = smoothing
        self.belief_aware = belief_aware
        self._object_slots = tuple(s for s in model.slots.values()
                                   if s.kind in ("type", "attribute", "relation", "object"))
        self._sizes = {name: (slot.size, slot.functional) for name, slot in model.slots.items()}
        self._object_slot_sizes = tuple(
            (s.name, *self._sizes[s.name]) for s in self._object_slots
        )
        self._slot_index = {s.name: i for i, s in enumerate(self._object_slots)}
        self._kinds = {name: slot.kind for name, slot in model.slots.items()}
        self._volumes: dict[Partition, tuple[float, ...]] = {}
        self._products: dict[tuple[float, ...], float] = {}

    def forget(self) -> None:
        """Drop the cached volumes (a new dialogue: its partitions are new ones)."""
        self._volumes = {}

    def _factors(self, partition: Partition) -> tuple[float, ...]:
        """The uniform volume of each object slot (their product, in slot order, is the
        ontology volume); a partition split from another differs from it in the split slot's
        factor only."""
        found = self._volumes.get(partition)
        if found is not None:
            return found
        parent = partition.split_from
        if parent is not None:  # from the parent's (worked out first if need be)
            known = self._volumes.get(parent) or self._factors(parent)
            slot = partition.lineage[-1].slot
            index = self._slot_index.get(slot)
            if index is None:
                found = known
            else:
                _, n, functional = self._object_slot_sizes[index]
                factor = self._volume_of(partition, slot, n, functional)
                found = (*known[:index], factor, *known[index + 1:])
        else:
            volume_of = self._volume_of
            found = tuple(
                volume_of(partition, name, n, functional)
                for name, n, functional in self._object_slot_sizes
            )
        self._volumes[partition] = found
        return found

    def _volume(self, partition: Partition, slot_name: str) -> float:
        n, functional = self._sizes[slot_name]
        return self._volume_of(partition, slot_name, n, functional)

    @staticmethod
    def _volume_of(partition: Partition, slot_name: str, n: int, functional: bool) -> float:
        pos, neg = partition.positive(slot_name), partition.excluded(slot_name)
        if functional:
            if pos:
                return 1.0 / n
            return max(0, n - len(neg)) / n
        return (1.0 / n) ** len(pos) * (1.0 - 1.0 / n) ** len(neg)

    def _object_mass(self, partition: Partition) -> float:
        """The prior mass of a partition's object description (she describes from her
        beliefs: when belief-aware, what fits in either view counts)."""
        matcher = self.matcher
        if self.belief_aware:
            matching = matcher.either_mask(partition)
        else:
            matching = matcher.mask(partition)
        share = matching.bit_count() / max(1, len(matcher.universe))
        volume = 1.0
        for factor in self._factors(partition):
            volume *= factor
        return (1.0 - self.smoothing) * share + self.smoothing * volume

    def _child_factors(
        self, yes: Partition, no: Partition
    ) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """`_factors` of two siblings from their parent's at once (they differ from it in
        the split slot's factor only)."""
        parent = yes.split_from
        if parent is None or no.split_from is not parent:
            return self._factors(yes), self._factors(no)
        volumes = self._volumes
        known = volumes.get(parent) or self._factors(parent)
        slot = yes.lineage[-1].slot
        index = self._slot_index.get(slot)
        if index is None:
            found_yes = found_no = known
        else:
            _, n, functional = self._object_slot_sizes[index]
            head, tail = known[:index], known[index + 1:]
            found_yes = (*head, self._volume_of(yes, slot, n, functional), *tail)
            found_no = (*head, self._volume_of(no, slot, n, functional), *tail)
        volumes[yes], volumes[no] = found_yes, found_no
        return found_yes, found_no

    def _product(self, factors: tuple[float, ...]) -> float:
        """The ontology volume: the factors' product, in slot order. What it saves: the
        factors are functions of how many values each slot fixes or excludes, so a dialogue's
        thousands of partitions have a few dozen factor tuples; the product of a tuple is
        remembered (bounded; the same float as the loop, which runs on a miss)."""
        found = self._products.get(factors)
        if found is None:
            found = 1.0
            for factor in factors:
                found *= factor
            if len(self._products) >= _PRODUCTS:
                self._products.clear()
            self._products[factors] = found
        return found

    def split_ratio(self, yes: Partition, no: Partition, slot: str) -> float:
        """The share of the parent's belief that goes to ``yes`` (``no`` is its sibling),
        each child's mass worked out on its own (`sharer` is the fast path)."""
        kind = self._kinds[slot]
        if kind in _COMMAND_KINDS:
            w_yes, w_no = self._volume(yes, slot), self._volume(no, slot)
        else:
            w_yes, w_no = self._object_mass(yes), self._object_mass(no)
        total = w_yes + w_no
        ratio = 0.5 if total <= 0 else w_yes / total
        return min(max(ratio, 1e-6), 1.0 - 1e-6)

    def sharer(self, slot: str, value: str) -> Callable[[Partition, Partition], float]:
        """`split_ratio` for every pair of children split on ``slot=value`` until the
        matcher is refreshed, to the last bit, with what depends on the item only worked out
        once: both children's matches from one read of the parent's
        (`his.matching.Matcher.splitter`), their volumes from the parent's
        (`_child_factors`)."""
        if self._kinds[slot] in _COMMAND_KINDS:
            n, functional = self._sizes[slot]
            volume_of = self._volume_of

            def command_share(yes: Partition, no: Partition) -> float:
                w_yes = volume_of(yes, slot, n, functional)
                w_no = volume_of(no, slot, n, functional)
                total = w_yes + w_no
                ratio = 0.5 if total <= 0 else w_yes / total
                return min(max(ratio, 1e-6), 1.0 - 1e-6)

            return command_share
        matcher = self.matcher
        masks = matcher.splitter(slot, value, self.belief_aware)
        objects = max(1, len(matcher.universe))
        smoothing, product, child_factors = self.smoothing, self._product, self._child_factors

        def object_share(yes: Partition, no: Partition) -> float:
            matching_yes, matching_no = masks(yes, no)
            factors_yes, factors_no = child_factors(yes, no)
            w_yes = (1.0 - smoothing) * (matching_yes.bit_count() / objects) + (
                smoothing * product(factors_yes))
            w_no = (1.0 - smoothing) * (matching_no.bit_count() / objects) + (
                smoothing * product(factors_no))
            total = w_yes + w_no
            ratio = 0.5 if total <= 0 else w_yes / total
            return min(max(ratio, 1e-6), 1.0 - 1e-6)

        return object_share


class ObservationModel:
    """M(u, p, a_m): how consistent a reading of the user's turn is with a partition."""

    def __init__(self, model: TaskModel, matcher: Matcher, epsilon: float) -> None:
        self.model = model
        self.matcher = matcher
        self.epsilon = epsilon

    def items(self, act: DialogueAct) -> list[tuple[str, str, bool]]:
        """The valued items of a user act the task model knows, as (slot, value, negated)."""
        found = []
        for item in act.items:
            if item.value is None or not self.model.accepts(item.slot, item.value):
                continue
            negated = item.negated or act.type == "deny"
            found.append((item.slot, item.value, negated))
        return found

    def accepts(self, act: DialogueAct, system_act: DialogueAct | None) -> str | None:
        """The object X the user accepts without a plain "yes", or None.

        After an inform or deny about X: she affirms, or goes on with an inform that does not
        contradict X's type and static attributes (she may still repeat where she thought it
        was). After a deny (X is not where she believes), even a "no" that does not contradict
        them: she insists on her belief, but X is still the object she means. After an offer
        of X: she goes on with an inform that only gives the command ("bring it to me");
        re-describing the object is not an acceptance.
        """
        if system_act is None:
            return None
        allowed = ("affirm", "inform", "negate") if system_act.type == "deny" else (
            "affirm", "inform")
        if act.type not in allowed:
            return None
        target = system_act.value(OBJECT)
        if target is None or not self.model.accepts(OBJECT, target):
            return None
        items = self.items(act)
        if system_act.type == "offer":
            if act.type != "inform" or not items:
                return None
            for slot, value, negated in items:
                if self.model.slots[slot].kind not in ("task", "destination") or negated:
                    return None
                if value != (system_act.value(slot) or value):
                    return None
            return target
        if system_act.type not in hist.INFORMING:
            return None
        cls, attributes = self.matcher.static(target)
        for slot, value, negated in items:
            kind = self.model.slots[slot].kind
            if kind == "object":
                holds = value == target
            elif kind == "type":
                holds = self.model.is_subclass(cls, value)
            elif kind == "attribute":
                holds = value in attributes.get(slot, ())
            else:
                continue
            if holds == negated:
                return None
        return target

    def prepare(
        self, act: DialogueAct, system_act: DialogueAct | None, accepted: str | None
    ) -> Callable[[Partition], float]:
        """M(u, p, a_m) for one reading and system act, as a function of the partition (a
        product of 1s and εs): what does not depend on the partition is worked out once, for
        every partition of the turn."""
        eps = self.epsilon
        user = self.matcher.user
        needs_destination = self.model.needs_destination
        items = [
            (slot, value, negated, slot == DESTINATION and not negated and value != user)
            for slot, value, negated in self.items(act)
        ]
        kind = act.type
        proposals: list[tuple[str, str]] = []
        rule = None
        if system_act is not None:
            proposals = [
                (s, v) for s, v in hist.proposed_items(system_act, OBJECT)
                if self.model.accepts(s, v)
            ]
            if system_act.type in ("confirm", "confreq", "offer"):
                if kind == "affirm":
                    rule = "affirm"
                elif kind in ("negate", "reqalts"):
                    rule = "all-held"
            elif system_act.type == "select" and kind in ("negate", "reqalts"):
                rule = "select"
            elif system_act.type == "inform" and kind in ("negate", "reqalts"):
                rule = "inform"
        alternatives = hist.alternatives(system_act) if rule == "select" else ()

        def m_of(partition: Partition) -> float:
            relation = partition.relation
            m = 1.0
            for slot, value, negated, elsewhere in items:
                related = relation(slot, value)
                if related == "open":
                    continue
                if (related == "yes") == negated:
                    m *= eps
                elif elsewhere:
                    # a destination other than her means a move: a bring has none
                    task = partition.value(TASK)
                    if task is not None and not needs_destination(task):
                        m *= eps
            if rule == "affirm":
                held = [relation(s, v) == "yes" for s, v in proposals]
                m *= eps ** sum(1 for h in held if not h)
            elif rule == "all-held":
                held = [relation(s, v) == "yes" for s, v in proposals]
                if held and all(held):
                    m *= eps
            elif rule == "select":
                if any(relation(s, v) == "yes" for s, v in alternatives):
                    m *= eps
            elif rule == "inform":
                # "the brown book is on the kitchen table" - "no": not that one
                if proposals and all(relation(s, v) == "yes" for s, v in proposals):
                    m *= eps
            if accepted is not None and relation(OBJECT, accepted) != "yes":
                m *= eps
            return m

        return m_of


class _Reading(NamedTuple):
    """One reading of the user's turn, prepared for the belief update."""

    uid: int
    """The reading's index in the belief's registry of user acts."""
    confidence: float
    """P(o|u′)."""
    transition: hist.Transition
    """What the reading does to a history."""
    m_of: Callable[[Partition], float]
    """M(u′, p, a_m)."""


class _Successors:
    """``(u′, d′, P(o|u′), M(u′, p, a_m))`` of each reading of a turn, for the hypotheses
    ``(p, ·, d)``: the terms of the observation step (`BeliefState._observe`).

    What it saves: M and the next history read a partition only through its relation to the
    turn's few relevant items (`BeliefState._relevant_items`) and its task. Partitions that
    agree on those (a *signature*) share both, so M is computed once per signature and
    reading, and the next history once per (history, signature) and reading, instead of once
    per hypothesis and reading; a turn's ~60 hypotheses have a handful of signatures. Measured
    on the simulated turns of benchmarks/bench_dialogue.py (CPU time, 300 dialogues per
    policy): without the sharing the median turn takes 8% longer, a whole dialogue 7%.
    """

    def __init__(
        self,
        parts: Sequence[Partition],
        histories: Sequence[History],
        content_id: Callable[[tuple[tuple[str, str], ...], frozenset[str]], int],
        relevant: tuple[tuple[str, str], ...],
        readings: Sequence[_Reading],
    ) -> None:
        self._parts = parts
        self._histories = histories
        self._content_id = content_id
        self._relevant = relevant
        self._readings = readings
        self._of_partition: dict[int, int] = {}  # partition -> its signature's index
        self._signatures: dict[tuple[str | None, ...], int] = {}
        self._likelihoods: list[list[float]] = []  # per signature: M of each reading
        self._relations: list[dict[tuple[str, str], str]] = []  # per signature
        # per signature and reading: its relation to the items the reading's transition reads
        self._reads: list[list[tuple[str, ...]]] = []
        self._found: dict[tuple[int, int], list[tuple[int, int, float, float]]] = {}
        # (reading, history, what its transition reads) -> the next history
        self._contents: dict[tuple[int, int, tuple[str, ...]], int] = {}

    def weigh(self, mass: dict[tuple[int, int], float]) -> dict[Key, float]:
        """P(o|u′) · M(u′, p, a_m) · ``mass[(p, d)]`` summed into each successor
        ``(p, u′, d′)`` (not normalised); ``mass`` is Σ_u b(p, u, d)."""
        new: dict[Key, float] = {}
        get = new.get
        of_partition, found_of = self._of_partition, self._found
        signature, successors = self._signature, self._next
        for (p, d), b in mass.items():
            sid = of_partition.get(p)
            if sid is None:
                sid = signature(p)
            found = found_of.get((d, sid))
            if found is None:
                found = found_of[(d, sid)] = successors(d, sid)
            for uid, d2, confidence, m in found:
                key = (p, uid, d2)
                new[key] = get(key, 0.0) + b * confidence * m
        return new

    def _signature(self, p: int) -> int:
        """The index of a partition's signature; M is computed for its first partition."""
        sid = self._of_partition.get(p)
        if sid is None:
            partition = self._parts[p]
            related = partition.relations(self._relevant)
            signature = (partition.value(TASK), *related)
            sid = self._signatures.get(signature)
            if sid is None:
                sid = self._signatures[signature] = len(self._likelihoods)
                self._likelihoods.append([r.m_of(partition) for r in self._readings])
                relation: dict[tuple[str, str], str] = dict(
                    zip(self._relevant, related, strict=True)
                )
                self._relations.append(relation)
                self._reads.append([
                    tuple([relation[item] for item in r.transition.items])
                    for r in self._readings
                ])
            self._of_partition[p] = sid
        return sid

    def _next(self, d: int, sid: int) -> list[tuple[int, int, float, float]]:
        """The successors of the hypotheses of history ``d`` and signature ``sid``: a
        transition reads only its own items (`his.history.Transition.items`), so signatures
        that agree on them share its next history."""
        history, relation = self._histories[d], self._relations[sid]
        contents = self._contents
        found = []
        for i, (reading, m, reads) in enumerate(
            zip(self._readings, self._likelihoods[sid], self._reads[sid], strict=True)
        ):
            key = (i, d, reads)
            d2 = contents.get(key)
            if d2 is None:
                after = reading.transition.content(history, relation)
                d2 = contents[key] = d if after is None else self._content_id(*after)
            found.append((reading.uid, d2, reading.confidence, m))
        return found


class BeliefState:
    """The distribution over hypotheses, with its update and its bounds.

    Args:
        model: the task model.
        matcher: the cached KB matcher (priors).
        config: caps, ε and smoothing.

    Inside, a hypothesis is a key of three small ints: its partition, its last user act and
    its history, each an index into this dialogue's registry of them (`Key`). A turn touches
    every hypothesis several times (split, merge, observe, prune), and ints hash and compare
    in C, where partitions and histories would call Python code each time. The partitions of
    a dialogue are the nodes of one tree (splitting a partition twice on the same item gives
    the same children), so each is one object, registered by identity when it is split off,
    with the indices of its parent and sibling; histories are registered by their content.
    The registries live as long as the dialogue (`reset` drops them).
    """

    def __init__(self, model: TaskModel, matcher: Matcher, config: DialogueConfig) -> None:
        self.model = model
        self.config = config
        self.prior = GoalPrior(model, matcher, config.prior_smoothing, config.belief_aware)
        self.observation = ObservationModel(model, matcher, config.epsilon)
        self._functional = frozenset(s.name for s in model.slots.values() if s.functional)
        self._slot_names = frozenset(model.slots)
        # the group of constraints a split's shares read (`_split_all`): the object slots
        # together (group 0), each command slot alone
        commands = [s.name for s in model.slots.values() if s.kind in _COMMAND_KINDS]
        self._group: dict[str, int] = dict.fromkeys(model.slots, 0)
        self._group.update({name: i for i, name in enumerate(commands, start=1)})
        self._n_groups = 1 + len(commands)
        self.reset()

    def reset(self) -> None:
        """Back to one hypothesis: any goal, no user act yet, an empty history."""
        self._acts: list[DialogueAct | None] = [None]
        self._act_ids: dict[DialogueAct, int] = {}
        self._parts: list[Partition] = []
        self._part_ids: dict[int, int] = {}  # id(partition) -> index; _parts keeps them alive
        self._histories: list[History] = []
        self._history_ids: dict[tuple[tuple[tuple[str, str], ...], frozenset[str]], int] = {}
        # (slot, value) -> partition -> the index of its child slot=value (the one of
        # slot!=value is the next), or -1 when the partition decides the item
        self._children: dict[tuple[str, str], dict[int, int]] = {}
        self._up: list[int] = []  # the index of each partition's parent (-1: the root)
        self._twin: list[int] = []  # the index of each partition's sibling (-1: the root)
        self._positive: list[bool] = []  # whether its last split is positive (the root: no)
        # per partition, the node of each group of constraints (`_split_all`): itself when
        # its last split is in the group, else its parent's node (the root: itself)
        self._nodes: list[tuple[int, ...]] = []
        # (slot, value) -> group node -> the share of slot=value (`_split_all`)
        self._shares: dict[tuple[str, str], dict[int, float]] = {}
        self._shares_generation = self.prior.matcher.generation
        self._hyps: dict[Key, float] = {
            (self._part_id(root(self._functional)), 0, self._history_id(History())): 1.0
        }
        self._ranking: list[tuple[Partition, float]] | None = None
        self.prior.forget()

    def _act_id(self, act: DialogueAct) -> int:
        found = self._act_ids.get(act)
        if found is None:
            found = self._act_ids[act] = len(self._acts)
            self._acts.append(act)
        return found

    def _part_id(self, partition: Partition, up: int = -1, twin: int = -1) -> int:
        found = self._part_ids.get(id(partition))
        if found is None:
            found = self._part_ids[id(partition)] = len(self._parts)
            self._parts.append(partition)
            self._up.append(up)
            self._twin.append(twin)
            lineage = partition.lineage
            self._positive.append(bool(lineage) and lineage[-1].positive)
            if up < 0:
                self._nodes.append((found,) * self._n_groups)
            else:
                nodes = list(self._nodes[up])
                nodes[self._group[lineage[-1].slot]] = found
                self._nodes.append(tuple(nodes))
        return found


    def _history_id(self, history: History) -> int:
        return self._content_id(history.states, history.requested, history)

    def _content_id(
        self,
        states: tuple[tuple[str, str], ...],
        requested: frozenset[str],
        history: History | None = None,
    ) -> int:
        key = (states, requested)
        found = self._history_ids.get(key)
        if found is None:
            found = self._history_ids[key] = len(self._histories)
            self._histories.append(history if history is not None else History(states, requested))
        return found

    # ------------------------------------------------------------------ reading
    @property
    def n_hypotheses(self) -> int:
        """How many hypotheses the belief holds now."""
        return len(self._hyps)

    @property
    def n_partitions(self) -> int:
        """How many partitions the belief holds now."""
        return len({p for p, _, _ in self._hyps})

    def _ranked(self) -> list[tuple[Key, float]]:
        """The hypotheses best first: by belief, then partition key, then user act."""
        items = list(self._hyps.items())
        if len(set(map(_BELIEF, items))) == len(items):  # no tie: the beliefs alone order them
            return sorted(items, key=_BELIEF, reverse=True)
        parts = self._parts
        return sorted(items, key=lambda kv: (-kv[1], SortKey(parts[kv[0][0]]), kv[0][1]))

    def hypotheses(self) -> list[tuple[Partition, DialogueAct | None, History, float]]:
        """Every hypothesis with its belief, best first (deterministic order)."""
        parts, acts, histories = self._parts, self._acts, self._histories
        return [(parts[p], acts[u], histories[d], b) for (p, u, d), b in self._ranked()]

    def partitions(self) -> list[tuple[Partition, float]]:
        """Partitions with their belief (summed over their hypotheses), best first."""
        if self._ranking is None:
            mass: dict[int, float] = defaultdict(float)
            for (p, _, _), b in self._hyps.items():
                mass[p] += b
            parts = self._parts
            items = list(mass.items())
            if len(set(map(_BELIEF, items))) == len(items):  # no tie
                ranked = sorted(items, key=_BELIEF, reverse=True)
            else:
                ranked = sorted(items, key=lambda kv: (-kv[1], SortKey(parts[kv[0]])))
            self._ranking = [(parts[p], b) for p, b in ranked]
        return self._ranking

    def best_hypothesis(self, partition: Partition) -> tuple[DialogueAct | None, History, float]:
        """The most believed (last user act, history) of a partition of this belief (one
        that `partitions` or `hypotheses` returned); KeyError for any other."""
        pid = self._part_ids.get(id(partition))
        best: tuple[int, int, float] | None = None
        if pid is not None:
            for (p, u, d), b in self._hyps.items():
                if p == pid and (best is None or b > best[2] or (b == best[2] and u < best[0])):
                    best = (u, d, b)
        if best is None:
            raise KeyError(partition)
        return self._acts[best[0]], self._histories[best[1]], best[2]

    def marginal(self, slot: str, value: str) -> float:
        """The belief that the goal has ``slot=value``."""
        return sum(b for p, b in self.partitions() if p.relation(slot, value) == "yes")

    # ------------------------------------------------------------------ update
    def update(self, nbest: NBest, system_act: DialogueAct | None) -> None:
        """One turn (see the module docstring): split on the values the turn mentions, weigh
        every hypothesis by the observation, then prune and merge back under the caps."""
        readings = self._readings(nbest)
        for slot, value in self._split_items(system_act, readings):  # 1. split
            if self._split_all(slot, value) > 2 * self.config.max_partitions:  # very noisy
                self._merge_down(self.config.max_partitions)
        observed = self._observe(readings, system_act)  # 2. observe
        if observed is None:  # cannot happen with epsilon > 0: keep the old belief
            return
        self._hyps = observed
        self._ranking = None
        self._prune()  # 3. prune and merge

    def _readings(self, nbest: NBest) -> list[tuple[DialogueAct, float]]:
        """The readings the update weighs (at most ``max_nbest``) and their P(o|u′), the
        confidences renormalised over them."""
        readings = list(nbest)[: self.config.max_nbest]
        total = sum(h.confidence for h in readings) or 1.0
        return [(h.act, h.confidence / total) for h in readings]

    def _observe(
        self, readings: Sequence[tuple[DialogueAct, float]], system_act: DialogueAct | None
    ) -> dict[Key, float] | None:
        """b′(p, u′, d′) ∝ P(o|u′) · M(u′, p, a_m) · Σ_u b(p, u, d), normalised; None when
        nothing is left to normalise."""
        new = self._successors(readings, system_act).weigh(self._mass_without_user_act())
        norm = sum(new.values())
        if norm <= 0:
            return None
        return {key: b / norm for key, b in new.items()}

    def _mass_without_user_act(self) -> dict[tuple[int, int], float]:
        """Σ_u b(p, u, d) per (partition, history): the new user act replaces the last one."""
        mass: dict[tuple[int, int], float] = {}
        for (p, _, d), b in self._hyps.items():
            mass[(p, d)] = mass.get((p, d), 0.0) + b
        return mass

    def _successors(
        self, readings: Sequence[tuple[DialogueAct, float]], system_act: DialogueAct | None
    ) -> _Successors:
        """Each reading of the turn prepared once for every hypothesis: its registered act,
        P(o|u′), the history transition and M as a function of the partition."""
        acts = [act for act, _ in readings]
        accepted = [self.observation.accepts(act, system_act) for act in acts]
        prepared = [
            _Reading(
                uid=self._act_id(act),
                confidence=confidence,
                # a "no" to a deny moves the belief but grounds nothing
                transition=hist.Transition(
                    act, system_act, accepted=thing is not None and act.type != "negate",
                    object_slot=OBJECT, known_slot=self._slot_names,
                ),
                m_of=self.observation.prepare(act, system_act, thing),
            )
            for (act, confidence), thing in zip(readings, accepted, strict=True)
        ]
        relevant = self._relevant_items(system_act, acts, accepted)
        return _Successors(self._parts, self._histories, self._content_id, relevant, prepared)

    def _relevant_items(
        self,
        system_act: DialogueAct | None,
        acts: Sequence[DialogueAct],
        accepted: Iterable[str | None],
    ) -> tuple[tuple[str, str], ...]:
        """Every (slot, value) whose relation to a partition `ObservationModel.prepare`'s M or
        `his.history.Transition` reads this turn: the system act's proposals and
        alternatives, the readings' values, the objects they accept."""
        relevant: dict[tuple[str, str], None] = dict.fromkeys(
            hist.proposed_items(system_act, OBJECT)
        )
        if system_act is not None:
            relevant.update(dict.fromkeys(hist.alternatives(system_act)))
        for act in acts:
            for item in act.items:
                if item.value is not None:
                    relevant[(item.slot, item.value)] = None
        for thing in accepted:
            if thing is not None:
                relevant[(OBJECT, thing)] = None
        return tuple(relevant)

    def _split_items(
        self, system_act: DialogueAct | None, readings: Sequence[tuple[DialogueAct, float]]
    ) -> list[tuple[str, str]]:
        """The values to split on: the system's proposals first, then the user's, by weight."""
        weight: dict[tuple[str, str], float] = {}
        for slot, value in hist.proposed_items(system_act, OBJECT):
            if self.model.accepts(slot, value):
                weight[(slot, value)] = 2.0
        for act, confidence in readings:
            for slot, value, _ in self.observation.items(act):
                weight[(slot, value)] = weight.get((slot, value), 0.0) + confidence
        return sorted(weight, key=lambda k: (-weight[k], k))

    def _child(self, p: int, splits: tuple[Split, Split], known: dict[int, int]) -> int:
        """The index of a partition's child ``slot=value`` (``slot!=value`` is the next
        index), or -1 when the partition decides the item; ``known`` is the item's registry
        of children (`_children`).

        A partition split on an item twice (in two turns, or after a merge) gets the same
        two children back, so the partitions of a dialogue stay the nodes of one tree: its
        children are registered once per item.
        """
        found = known.get(p)
        if found is None:
            split = splits[0]
            children = self._parts[p].split(split.slot, split.value, splits)
            found = -1 if children is None else self._register_children(p, *children)
            known[p] = found
        return found

    def _register_children(self, p: int, yes: Partition, no: Partition) -> int:
        """`_part_id` of a partition's two new children at once (new objects: never
        registered before), with their group nodes; the index of ``yes``."""
        n = len(self._parts)
        self._parts += (yes, no)
        ids = self._part_ids
        ids[id(yes)], ids[id(no)] = n, n + 1
        self._up += (p, p)
        self._twin += (n + 1, n)
        self._positive += (True, False)
        nodes = list(self._nodes[p])
        group = self._group[yes.lineage[-1].slot]
        nodes[group] = n
        first = tuple(nodes)
        nodes[group] = n + 1
        self._nodes += (first, tuple(nodes))
        return n

    def _split_all(self, slot: str, value: str) -> int:
        """Splits every partition that leaves ``slot=value`` open: each hypothesis's belief
        goes to its partition's two children by their shares, their prior masses
        (`GoalPrior.split_ratio`; splitting adds no information).

        The children and the shares of a partition are worked out once per call (a
        partition has several hypotheses), the children once per dialogue (`_child`).

        A share reads only one group of the partition's constraints: those on the object
        slots for an object split (its prior masses: the matches and the ontology volume),
        those on the split slot for a command split (uniform volumes). Partitions whose
        constraints in that group are the same, because they were split from one node of
        the group by splits of other groups only (`_nodes`), get the same share to the last
        bit, so it is worked out once per group node and item, until the matcher is
        refreshed (the matches may have changed). On the simulated flat dialogues this
        skips about one share in eight.
        """
        splits = (Split(slot, value, True), Split(slot, value, False))
        known = self._children.setdefault((slot, value), {})
        generation = self.prior.matcher.generation
        if generation != self._shares_generation:  # the matches changed: so did the shares
            self._shares = {}
            self._shares_generation = generation
        shares = self._shares.setdefault((slot, value), {})
        group, nodes = self._group[slot], self._nodes
        parts, ratio, child = self._parts, self.prior.sharer(slot, value), self._child
        halves: dict[int, tuple[int, float, float] | None] = {}
        hyps: dict[Key, float] = {}
        get = hyps.get
        for key, b in self._hyps.items():
            p, u, d = key
            split = halves.get(p, _UNSEEN)
            if split is _UNSEEN:
                yes = child(p, splits, known)
                if yes < 0:
                    split = None
                else:
                    node = nodes[p][group]
                    r = shares.get(node)
                    if r is None:
                        r = shares[node] = ratio(parts[yes], parts[yes + 1])
                    split = (yes, r, 1.0 - r)
                halves[p] = split
            if split is None:  # the partition decides the item: the hypothesis stays
                hyps[key] = get(key, 0.0) + b
                continue
            yes, r, not_r = split
            key = (yes, u, d)
            hyps[key] = get(key, 0.0) + b * r
            key = (yes + 1, u, d)
            hyps[key] = get(key, 0.0) + b * not_r
        self._hyps = hyps
        self._ranking = None
        return len(halves) + sum(1 for split in halves.values() if split is not None)

    # ------------------------------------------------------------------ bounds
    def _prune(self) -> None:
        self._merge_down(self.config.max_partitions)
        ranked = self._ranked()
        best: dict[int, Key] = {}
        for key, _ in ranked:
            best.setdefault(key[0], key)
        kept: dict[Key, float] = {key: 0.0 for key in best.values()}
        budget = self.config.max_hypotheses - len(kept)
        floor = self.config.min_belief
        rest = len(ranked)
        for i, (key, b) in enumerate(ranked):
            if key in kept:  # the best hypothesis of its partition: always kept
                kept[key] += b
            elif budget > 0 and b >= floor:
                kept[key] = b
                budget -= 1
            else:  # folded into its partition's best hypothesis: no mass lost
                kept[best[key[0]]] += b
                rest = i + 1
                break
        # no budget left, or below the floor (and so is every later one, best first): each
        # of the others is folded into its partition's best (a best one into itself), in order
        for key, b in ranked[rest:]:
            kept[best[key[0]]] += b
        self._hyps = kept
        self._ranking = None

    def _merge_down(self, cap: int) -> None:
        """Merges sibling pairs, least believed first, until at most ``cap`` partitions.

        The merges are planned on the partition masses (`_plan_merges`), then applied to the
        hypotheses in one pass (`_apply_merges`), so the cost is O(P log P) however many
        merges a turn needs.
        """
        replaced = self._plan_merges(cap)
        if replaced:
            self._apply_merges(replaced)

    def _plan_merges(self, cap: int) -> dict[int, int]:
        """Which partition each merged one goes into: sibling pairs popped from a heap by
        mass (a merged pair may make its parent mergeable with the parent's sibling)."""
        mass: dict[int, float] = defaultdict(float)
        for (p, _, _), b in self._hyps.items():
            mass[p] += b
        if len(mass) <= cap:
            return {}
        parts, up, twin, positive = self._parts, self._up, self._twin, self._positive
        counter = itertools.count()
        # the pairs of sibling leaves; a heap of unique entries (the counter) pops in the
        # same order however it was built
        heap = [
            (b + mass[s], SortKey(parts[p]), next(counter), p, s)
            for p, b in list(mass.items())
            if positive[p] and (s := twin[p]) in mass
        ]
        heapq.heapify(heap)

        def push(p: int) -> None:
            s = twin[p]
            if s < 0 or s not in mass:
                return
            yes, no = (p, s) if positive[p] else (s, p)
            entry = (mass[yes] + mass[no], SortKey(parts[yes]), next(counter), yes, no)
            heapq.heappush(heap, entry)

        replaced: dict[int, int] = {}
        while len(mass) > cap and heap:
            _, _, _, yes, no = heapq.heappop(heap)
            if yes not in mass or no not in mass:
                continue
            q = up[yes]
            if q < 0:  # the root has no sibling: cannot happen
                break
            mass[q] = mass.pop(yes) + mass.pop(no)
            replaced[yes] = replaced[no] = q
            push(q)
        return replaced

    def _apply_merges(self, replaced: dict[int, int]) -> None:
        """Moves each hypothesis of a merged partition into the partition it was merged into;
        its history forgets the slots that partition no longer constrains.

        The target of each partition (``targets``), the slots of each target (``slots``)
        and each trimmed history (``trimmed``, by the slots kept: a trimmed history depends
        on nothing else) are worked out once, not per hypothesis: merged partitions share
        their targets and their hypotheses share a few histories. Measured on the simulated turns of
        benchmarks/bench_dialogue.py: without them the median turn takes 8% longer, a whole
        dialogue 10%.
        """
        histories, history_id, parts = self._histories, self._history_id, self._parts
        hyps: dict[Key, float] = {}
        get = hyps.get
        targets: dict[int, tuple[int, frozenset[str]]] = {}  # merged partition -> its target
        slots: dict[int, frozenset[str]] = {}  # target -> the slots it constrains
        trimmed: dict[tuple[int, frozenset[str]], int] = {}  # (history, slots kept) -> history
        for key, b in self._hyps.items():
            p = key[0]
            if p in replaced:  # merged (a partition is replaced by its parent, never itself)
                target = targets.get(p)
                if target is None:
                    q = replaced[p]
                    while q in replaced:
                        q = replaced[q]
                    kept = slots.get(q)
                    if kept is None:
                        kept = slots[q] = parts[q].constrained_slots()
                    target = targets[p] = (q, kept)
                q, kept = target
                d = key[2]
                d2 = trimmed.get((d, kept))
                if d2 is None:
                    d2 = trimmed[(d, kept)] = history_id(histories[d].keeping(kept))
                key = (q, key[1], d2)
            hyps[key] = get(key, 0.0) + b
        self._hyps = hyps
        self._ranking = None

    # ------------------------------------------------------------------ inspection
    def describe(self, limit: int = 5) -> list[str]:
        """The best partitions as text, for logs and debugging."""
        return [f"{b:.3f} {p}" for p, b in self.partitions()[:limit]]

