"""Summary actions: the compatibility test, and the mapping back to full system acts.

A policy picks a *summary* action (`his.summary.SUMMARY_ACTIONS`); `admissible` rejects those
the top hypotheses cannot support, and `Mapper.act` turns the chosen one into a system act by
the heuristics of HIS (Young et al. 2010).

System acts, in the notation of his/acts.py (``object`` names an individual):

====================================  ====================================================
summary action                        system act
====================================  ====================================================
greet                                 ``hello()``
request                               ``request(slot, <context>)``: the next missing slot:
                                      the task, then what tells the candidates apart, then
                                      the destination of a move. Context items (``task``,
                                      ``type``, attributes, or ``object`` when known) say
                                      what the question is about: ``request(to,task=MoveTask,
                                      object=RED_MUG)`` "Where should I move the red mug?"
confirm                               ``confirm(slot=value[,type=T])``: the least believed
                                      value of the top partition not yet grounded
confreq                               ``confreq(slot=value, slot2)``: confirm + request
select                                ``select(slot=v1,slot=v2[,type=T])``: the alternatives
                                      are the items whose slot repeats, between the top
                                      candidates (or the two best partitions)
offer                                 ``offer(task=T,object=X[,to=D])``: the whole command
                                      (a misheard task is caught); the task is proposed when
                                      she named only the object
execute                               ``execute(task=T,object=X,to=D)``: the command (``to``
                                      is the user for a bring)
inform                                ``inform(object=X,isOn=L)``: the answer to a request
                                      ("where is it?"), or, when nothing matches, the one
                                      object that fits once the location (maybe a false
                                      belief) is dropped; else ``inform(object=none,type=T,
                                      ...)`` "Sorry, I cannot find ..." (once per partition)
inform-divergent-belief               ``deny(object=X,isOn!=B,isOn=L,isIn=R)``: X is not
                                      where the user believes (``!=`` items, what she said),
                                      it is at the robot's facts
repeat                                the previous system act again (after the greeting:
                                      ``request(task)``)
bye                                   ``bye()``
====================================  ====================================================

An inform or deny about X carries the robot's facts of X; when the user accepts it, the
manager tells her graph those facts (`kb.tell`, provenance "told").

The compatibility test also refuses to ask the same question twice in a row (the act the
action maps to equals the previous system act): that is what ``repeat`` is for, and without it
a policy could loop on a question the user cannot answer.
"""

from __future__ import annotations

import functools
import weakref
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Concatenate, ParamSpec, TypeVar

from his.acts import DialogueAct, Item
from his.history import GROUNDED
from his.matching import Matcher
from his.partitions import Partition
from his.summary import SUMMARY_ACTIONS, BeliefAnalysis, SummaryState
from his.taskmodel import DESTINATION, OBJECT, TASK, TYPE, TaskModel
from ontology.domain import Kind

T = TypeVar("T")
P = ParamSpec("P")

_MAY_REPEAT = frozenset({"greet", "execute", "repeat", "bye"})

NONE = "none"
"""The ``object`` value of an inform that nothing matches (never an individual's id)."""


@dataclass
class Memory:
    """What the system itself said (the same in every hypothesis, so kept once).

    Attributes:
        started: the dialogue has begun (the greeting, or the user spoke first).
        last_act: the previous system act (what the user answers; what repeat repeats).
        denied: objects the system has already stated a divergent belief about.
        unmatched: partitions (keys) the system has said it cannot find anything for.
        turn: system turns so far.
    """

    started: bool = False
    last_act: DialogueAct | None = None
    denied: set[str] = field(default_factory=set)
    unmatched: set[str] = field(default_factory=set)
    turn: int = 0


@dataclass(frozen=True)
class Mapped:
    """A summary action mapped to a system act.

    Attributes:
        act: the system act.
        command: ``(action, object, destination)`` when the act executes a command.
        tell: ``(object, facts)`` the user will be told once she accepts the act.
    """

    act: DialogueAct
    command: tuple[str, str, str | None] | None = None
    tell: tuple[str, tuple[tuple[str, str], ...]] | None = None


def _per_analysis(
    method: Callable[Concatenate[Mapper, BeliefAnalysis, P], T],
) -> Callable[Concatenate[Mapper, BeliefAnalysis, P], T]:
    """Memoises a `Mapper` method for the current analysis: the compatibility test maps
    several actions per turn, and each needs the same analysis of the top partition. Each
    mapper keeps the results of its latest analysis (held weakly: a dead manager frees it)."""
    memos: weakref.WeakKeyDictionary[Mapper, tuple[BeliefAnalysis, dict[object, T]]] = (
        weakref.WeakKeyDictionary()
    )

    def wrapper(
        self: Mapper, analysis: BeliefAnalysis, /, *args: P.args, **kwargs: P.kwargs
    ) -> T:
        memo = memos.get(self)
        if memo is None or memo[0] is not analysis:
            memo = memos[self] = (analysis, {})
        key = (args, tuple(kwargs.items()))
        results = memo[1]
        if key not in results:
            results[key] = method(self, analysis, *args, **kwargs)
        return results[key]

    functools.update_wrapper(wrapper, method)
    return wrapper


class Mapper:
    """The compatibility test and the mapping, for one task model and one matcher."""

    def __init__(self, model: TaskModel, matcher: Matcher, belief_aware: bool) -> None:
        self.model = model
        self.matcher = matcher
        self.belief_aware = belief_aware
        self._attributes = tuple(s.name for s in model.of_kind("attribute"))
        self._relations = tuple(s.name for s in model.of_kind("relation"))
        self._rooms = frozenset(matcher.kb.individuals(Kind.ROOM))

    # ------------------------------------------------------------------ shared analysis
    def _command(self, top: Partition) -> tuple[str | None, str | None, bool]:
        """(task, destination, complete) of the top partition."""
        task = top.value(TASK)
        destination = top.value(DESTINATION)
        complete = task is not None and (
            not self.model.needs_destination(task) or destination is not None
        )
        return task, destination, complete

    def _values(self, thing: str, slot: str) -> frozenset[str]:
        """What an object has for a slot, in the robot's view."""
        if slot in self._relations:
            return frozenset(o for r, o in self.matcher.facts(thing) if r == slot)
        cls, attributes = self.matcher.static(thing)
        if slot == TYPE:
            return frozenset({cls})
        return frozenset(attributes.get(slot, ()))

    def _offered_task(self, top: Partition) -> str | None:
        """The task an offer proposes: the top partition's when its command is complete;
        when the user described an object without saying what to do, the first task that
        needs no more than what she said (a bring, or a move when she gave a destination)."""
        task, destination, complete = self._command(top)
        if task is not None:
            return task if complete else None
        for name in self.model.actions:
            if name in top.excluded(TASK):
                continue
            if self.model.needs_destination(name) == (destination is not None):
                return name
        return None

    @_per_analysis
    def _discriminating(
        self, analysis: BeliefAnalysis, things: tuple[str, ...] | None = None
    ) -> str | None:
        """The slot whose values tell the candidates (or ``things``) apart best (attributes
        before relations; most distinct values first); None when they are indistinguishable."""
        candidates = analysis.candidates if things is None else things
        if len(candidates) < 2:
            return None
        best: tuple[int, int, str] | None = None
        for order, slot in enumerate((*self._attributes, *self._relations)):
            if analysis.top.positive(slot):
                continue
            distinct = {self._values(c, slot) for c in candidates}
            distinct.discard(frozenset())
            if len(distinct) >= 2 and (best is None or len(distinct) > best[0]):
                best = (len(distinct), -order, slot)
        return best[2] if best else None

    @_per_analysis
    def referent(self, analysis: BeliefAnalysis) -> str | None:
        """The object the command is about: the one candidate, or the first of candidates
        nothing tells apart (any of them will do)."""
        if len(analysis.candidates) == 1:
            return analysis.candidates[0]
        if analysis.candidates and self._discriminating(analysis) is None:
            return analysis.candidates[0]
        return None

    @_per_analysis
    def _request_slot(self, analysis: BeliefAnalysis) -> str | None:
        top = analysis.top
        task, destination, _ = self._command(top)
        if task is None:
            return TASK
        if len(analysis.candidates) != 1 and self.referent(analysis) is None:
            if not top.positive(TYPE) and not top.positive(OBJECT):
                return TYPE
            # nothing matches: ask what tells apart the objects that fit once the location,
            # which may be a false belief, is dropped
            things = None if analysis.candidates else tuple(sorted(self._relaxed(analysis.top)))
            slot = self._discriminating(analysis, things)
            if slot is not None:
                return slot
        if self.model.needs_destination(task) and destination is None:
            return DESTINATION
        return None

    @_per_analysis
    def _confirm_item(self, analysis: BeliefAnalysis) -> tuple[str, str] | None:
        top, history, belief = analysis.top, analysis.history, analysis.belief
        # once the object itself is grounded, its description no longer matters: only the
        # command (task, destination) is worth confirming
        identified = top.value(OBJECT) is not None and history.state(OBJECT) == GROUNDED
        best: tuple[float, int, str, str] | None = None
        for order, slot in enumerate(self.model.slots):
            if slot == OBJECT or history.state(slot) == GROUNDED:
                continue
            if identified and slot not in (TASK, DESTINATION):
                continue
            for value in sorted(top.positive(slot)):
                score = belief.marginal(slot, value)
                if best is None or (score, order) < (best[0], best[1]):
                    best = (score, order, slot, value)
        return (best[2], best[3]) if best else None

    @_per_analysis
    def _select_items(self, analysis: BeliefAnalysis) -> tuple[Item, ...] | None:
        candidates = analysis.candidates
        if 2 <= len(candidates) <= 3:
            slot = self._discriminating(analysis)
            if slot is not None:
                values = []
                for thing in candidates:
                    own = sorted(self._values(thing, slot))
                    if own and own[0] not in values:
                        values.append(own[0])
                if len(values) == len(candidates):
                    return (*self._context(analysis.top), *(Item(slot, v) for v in values))
        second = analysis.second
        if second is not None and analysis.b_second > 0:
            for slot in self.model.slots:  # the command is confirmed, not selected
                if slot in (OBJECT, TASK, DESTINATION) or not self.model.slots[slot].functional:
                    continue
                a, b = analysis.top.value(slot), second.value(slot)
                if a and b and a != b:
                    return (Item(slot, a), Item(slot, b))
        return None

    def _context(self, top: Partition) -> tuple[Item, ...]:
        """The type of the top partition, to say what a question is about."""
        kind = top.value(TYPE)
        return (Item(TYPE, kind),) if kind else ()

    # ------------------------------------------------------------------ compatibility
    def admissible(
        self, state: SummaryState, analysis: BeliefAnalysis, memory: Memory
    ) -> list[str]:
        """The summary actions the top hypotheses support, in `SUMMARY_ACTIONS` order."""
        if not memory.started:
            return ["greet"]
        _, _, complete = self._command(analysis.top)
        referent = self.referent(analysis)
        ok = {"bye"}
        if memory.last_act is not None:
            ok.add("repeat")
        request = self._request_slot(analysis) is not None
        confirm = self._confirm_item(analysis) is not None
        if request:
            ok.add("request")
        if confirm:
            ok.add("confirm")
        if request and confirm:
            ok.add("confreq")
        if self._select_items(analysis) is not None:
            ok.add("select")
        if referent is not None and complete:
            ok.add("execute")
        if referent is not None and self._offered_task(analysis.top) is not None:
            ok.add("offer")
        if state.h_status == "requested" and referent is not None:
            ok.add("inform")
        if not analysis.candidates and self._describes(analysis.top) and (
            analysis.top.key not in memory.unmatched or len(self._relaxed(analysis.top)) == 1
        ):
            ok.add("inform")
        if (
            self.belief_aware
            and analysis.divergent is not None
            and analysis.divergent not in memory.denied
        ):
            ok.add("inform-divergent-belief")
        # never the same question twice in a row: "repeat" is there for that
        for action in sorted(ok - _MAY_REPEAT):
            if self.act(action, analysis, memory).act == memory.last_act:
                ok.discard(action)
        return [a for a in SUMMARY_ACTIONS if a in ok]

    def _describes(self, top: Partition) -> bool:
        return any(
            top.positive(s.name) for s in self.model.description_slots
        ) or bool(top.positive(OBJECT))

    # ------------------------------------------------------------------ mapping
    def act(self, action: str, analysis: BeliefAnalysis, memory: Memory) -> Mapped:
        """The system act of a summary action (which must be admissible)."""
        top = analysis.top
        task, destination, _ = self._command(top)
        if action == "greet":
            return Mapped(DialogueAct("hello"))
        if action == "bye":
            return Mapped(DialogueAct("bye"))
        if action == "repeat":
            last = memory.last_act
            if last is None or last.type == "hello":  # "What can I do for you?"
                return Mapped(DialogueAct("request", (Item(TASK),)))
            return Mapped(last)
        if action in ("offer", "execute"):
            thing = self.referent(analysis) or analysis.candidates[0]
            task = self._offered_task(top) if action == "offer" else task
            task = task or next(iter(self.model.actions))
            moving = self.model.needs_destination(task)
            to = destination if moving else self.matcher.user
            # the command is always said, so that a misheard one can be caught:
            # "Do you want me to bring the red book?"
            items = [Item(TASK, task), Item(OBJECT, thing)]
            if to and (action == "execute" or moving):
                items.append(Item(DESTINATION, to))
            act = DialogueAct(action, tuple(items))
            if action == "execute":
                return Mapped(act, command=(self.model.action(task) or "bring", thing, to))
            return Mapped(act)
        if action == "request":
            slot = self._request_slot(analysis) or TASK
            return Mapped(DialogueAct("request", (Item(slot), *self._about(analysis, slot))))
        if action in ("confirm", "confreq"):
            found = self._confirm_item(analysis)
            slot, value = found if found else (TASK, task or "")
            items = [Item(slot, value)]
            if slot == DESTINATION and task:
                items.insert(0, Item(TASK, task))
            if slot != TYPE:
                items += self._context(top)
            if action == "confreq":
                items.append(Item(self._request_slot(analysis) or TASK))
            return Mapped(DialogueAct(action, tuple(items)))
        if action == "select":
            return Mapped(DialogueAct("select", self._select_items(analysis) or ()))
        if action == "inform":
            return self._inform(analysis)
        if action == "inform-divergent-belief":
            return self._deny(analysis)
        raise ValueError(f"unknown summary action {action!r}")  # guarded by the policy

    def _about(self, analysis: BeliefAnalysis, slot: str) -> tuple[Item, ...]:
        """Context items of a request: the task, and the object (its id when known, else
        its type and attributes as said)."""
        top = analysis.top
        items: list[Item] = []
        task = top.value(TASK)
        if task and slot != TASK:
            items.append(Item(TASK, task))
        thing = self.referent(analysis) if slot == DESTINATION else None
        if thing:
            items.append(Item(OBJECT, thing))
            return tuple(items)
        for s in (TYPE, *self._attributes):
            if s != slot and top.value(s):
                items.append(Item(s, top.value(s) or ""))
        return tuple(items)

    def _located(self, thing: str) -> tuple[tuple[str, str], ...]:
        return self.matcher.facts(thing)

    def _shown(self, facts: tuple[tuple[str, str], ...]) -> list[tuple[str, str]]:
        """The facts worth saying: the furniture it is on or in (its room goes without
        saying, the generator names it with the furniture), else its room."""
        specific = [(r, o) for r, o in facts if o not in self._rooms]
        return specific or list(facts)

    def _inform(self, analysis: BeliefAnalysis) -> Mapped:
        top = analysis.top
        thing = self.referent(analysis) if analysis.candidates else None
        if thing is None and not analysis.candidates:
            relaxed = self._relaxed(top)
            if len(relaxed) == 1:
                thing = next(iter(relaxed))
        if thing is None:
            items = [Item(OBJECT, NONE)]
            for described in self.model.description_slots:
                for value in sorted(top.positive(described.name)):
                    items.append(Item(described.name, value))
            return Mapped(DialogueAct("inform", tuple(items)))
        asked = analysis.history.requested
        facts = self._located(thing)
        items = [Item(OBJECT, thing)]
        static = [s for s in asked if s not in self._relations and s != OBJECT]
        for slot in static:
            for value in sorted(self._values(thing, slot)):
                items.append(Item(slot, value))
        if not static or any(s in self._relations for s in asked):
            items += [Item(r, o) for r, o in self._shown(facts)]
        return Mapped(DialogueAct("inform", tuple(items)), tell=(thing, facts) if facts else None)

    def _relaxed(self, top: Partition) -> frozenset[str]:
        """Objects fitting the top partition once its location is dropped (static only),
        and, if none does, once the objects she rejected are allowed again (a "no" may have
        been misheard, or meant the location)."""
        static = self.matcher.candidates(top.dropping(frozenset(self._relations)))
        if static:
            return static
        return self.matcher.candidates(top.dropping(frozenset((*self._relations, OBJECT))))

    def _deny(self, analysis: BeliefAnalysis) -> Mapped:
        thing = analysis.divergent or (analysis.candidates[0] if analysis.candidates else "")
        facts = self._located(thing)
        wrong = [
            (r, v) for r in self._relations for v in sorted(analysis.top.positive(r))
            if (r, v) not in facts
        ]
        if not wrong:  # she described it otherwise: state her diverging facts
            believed = self.matcher.facts(thing, self.matcher.user)
            wrong = [(r, v) for r, v in believed if (r, v) not in facts]
        items = [Item(OBJECT, thing)]
        items += [Item(r, v, negated=True) for r, v in wrong]
        items += [Item(r, o) for r, o in facts]
        return Mapped(DialogueAct("deny", tuple(items)), tell=(thing, facts) if facts else None)


def first_admissible(preferences: Sequence[str], admissible: Sequence[str]) -> str | None:
    """The first preferred action that is admissible."""
    for action in preferences:
        if action in admissible:
            return action
    return None
