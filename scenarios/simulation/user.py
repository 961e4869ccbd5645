"""The agenda-based simulated user (Schatzmann et al. 2007), situated in her own beliefs.

A simulated user has a goal (a `scenarios.simulation.tasks.Task`: bring or move an object, and
where) and describes it **from her own belief graph**: the object's type and static attributes are
shared by everyone (static graph), but its location is what *she* believes (``kb.facts_about(user,
object)``), so a user with a false belief names the object by where she thinks it is ("the book
on my bedside table"), exactly the situation the belief-aware dialogue manager is for.

Her behaviour is an **agenda**: a stack of pending user acts. It starts with her request (the
command and as much of the description as her profile says at once) over the rest of the
description; each system act pushes her answer on top, and each turn she pops acts until her
profile's budget of items per turn is spent. Answers to every system act of the dialogue
manager (his/actions.py):

==============================  ==========================================================
system act                      her answer
==============================  ==========================================================
``hello()``                     her request (again, if she already made it)
``request(slot, ...)``          ``inform(slot=value)`` from her goal and beliefs (a location
                                she does not know: the object's attributes instead)
``confirm(...)``/``confreq``    ``affirm()`` (optionally repeating the values; a confreq's
                                question answered on the affirm) or ``negate(correction)``
``select(s=a, s=b)``            ``inform(s=right)`` (``negate(s=right)`` when neither is)
``offer``/``execute``           ``affirm()`` for her object, else ``negate(what tells hers
                                apart)`` ("no, the brown one")
``inform(object=X, where)``     X hers: she accepts the location (``affirm(task)`` "ok, bring
                                it to me") or, when it contradicts her belief, accepts with
                                probability ``p_revise`` else insists (``negate(her belief)``);
                                ``object=none``: she rephrases with what she has not said
``deny(object=X, ...)``         the divergent-belief statement: revise with ``p_revise``
                                (``affirm(task)``) or insist; about another object: negate
``bye()``                       the dialogue is over
anything else                   she repeats her last act
==============================  ==========================================================

Patience: every system act that repeats an earlier one costs one unit; when none is left she
gives up (``bye()``, a failure). The hard turn cap is the simulation loop's (profile
``max_turns``). With a `scenarios.simulation.utterances.UserRealiser` she also says her acts in
words.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from his.acts import DialogueAct, Item
from his.taskmodel import DESTINATION, OBJECT, TASK, TYPE, TaskModel
from ontology.domain import Kind
from scenarios.simulation.profiles import UserProfile
from scenarios.simulation.tasks import Task
from scenarios.simulation.utterances import UserRealiser

_PLACES = frozenset({Kind.FURNITURE, Kind.SUPPORT, Kind.CONTAINER})
NONE = "none"
"""The ``object`` value of the system's "there is no such object" inform."""


@dataclass(frozen=True)
class UserTurn:
    """One turn of the simulated user.

    Attributes:
        act: what she says (without the pointed item).
        pointing: the individual she points at, or None.
        gesture_slot: the slot the gesture fills (``object`` when she points at the object, a
            location relation when she points at the landmark), None without pointing.
        text: her words (None when she has no realiser).
        gave_up: she ran out of patience (her act is ``bye()``).
    """

    act: DialogueAct
    pointing: str | None = None
    gesture_slot: str | None = None
    text: str | None = None
    gave_up: bool = False

    @property
    def meant(self) -> DialogueAct:
        """Her act with the pointed item: what she means (the channel's true act)."""
        if self.pointing and self.gesture_slot:
            return self.act.with_items(Item(self.gesture_slot, self.pointing))
        return self.act


class SimulatedUser:
    """One simulated user pursuing one task.

    Args:
        kb: the knowledge base (her graph, the robot's graph, the static graph).
        task: her goal.
        profile: how she talks.
        rng: her own seeded generator (pointing and revision draws).
        model: the dialogue manager's task model of the same KB (slot kinds and values).
        realiser: says her acts in words; None: acts only.

    Example:
        >>> from his.taskmodel import TaskModel
        >>> from scenarios.simulation.profiles import profile
        >>> from scenarios.world import Situation, load_scenario
        >>> situation = Situation(load_scenario("flat"))
        >>> _ = situation.play()
        >>> kb = situation.kb
        >>> task = Task("fetch", "ALICE", "bring", "BROWN_BOOK")
        >>> user = SimulatedUser(kb, task, profile("terse"), np.random.default_rng(0),
        ...                      TaskModel.from_kb(kb, kb.domain))
        >>> print(user.respond(DialogueAct("hello")).act)
        inform(task=BringTask,type=Book)
    """

    def __init__(self, kb: object, task: Task, profile: UserProfile, rng: np.random.Generator,
                 model: TaskModel, realiser: UserRealiser | None = None) -> None:
        self.kb = kb
        self.domain = kb.domain  # type: ignore[attr-defined]
        self.task = task
        self.profile = profile
        self.rng = rng
        self.model = model
        self.realiser = realiser
        self.task_name = _task_name(model, self.domain, task.action)
        self.cls: str = kb.class_of(task.object)  # type: ignore[attr-defined]
        self.attributes: dict[str, tuple[str, ...]] = {
            a: (v,) if isinstance(v, str) else tuple(v)
            for a, v in kb.attributes_of(task.object).items()  # type: ignore[attr-defined]
            if model.slot(a) is not None
        }
        self._relations = frozenset(s.name for s in model.of_kind("relation"))
        self._spatial = frozenset(r.name for r in self.domain.spatial_relations)
        self.patience = profile.patience
        self.agenda: list[DialogueAct] = []
        self.said: set[Item] = set()
        self.seen: list[DialogueAct] = []
        self.last: UserTurn | None = None
        self.gave_up = False
        self.done = False
        self.revised = False
        self._stated: tuple[tuple[str, str], ...] | None = None
        self._beliefs: tuple[tuple[str, str], ...] | None = None
        self._locations: dict[tuple[tuple[str, str], ...], list[Item]] = {}
        self._push(self._request(self.profile.first_items))

    # ------------------------------------------------------------------ her view
    def beliefs(self) -> tuple[tuple[str, str], ...]:
        """Where she believes the object is: her spatial facts about it (after she accepted
        the robot's statement, what the robot said)."""
        if self._stated is not None:
            return self._stated
        if self._beliefs is None:
            facts = self.kb.facts_about(self.task.user, self.task.object)  # type: ignore[attr-defined]
            self._beliefs = tuple((r, o) for r, o in facts if r in self._spatial
                                  and r in self._relations)
        return self._beliefs

    def _kinds(self, name: str) -> frozenset[Kind]:
        cls = self.domain.classes.get(self.kb.class_of(name))  # type: ignore[attr-defined]
        return cls.kinds if cls is not None else frozenset()

    def location_items(self) -> list[Item]:
        """Her believed location as items, most telling first: the furniture it is on or in,
        then the room; facts about other movable objects (next to the mug) are not used."""
        beliefs = self.beliefs()
        cached = self._locations.get(beliefs)
        if cached is None:
            cached = self._locations[beliefs] = self._rank_locations(beliefs)
        return list(cached)

    def _rank_locations(self, beliefs: tuple[tuple[str, str], ...]) -> list[Item]:
        ranked = []
        for relation, landmark in beliefs:
            kinds = self._kinds(landmark)
            if Kind.ROOM in kinds:
                group = 1
            elif kinds & _PLACES and Kind.MOVABLE not in kinds:
                group = 0
            else:
                continue
            rel = self.domain.relations[relation]
            ranked.append(((group, rel.symmetric, not rel.functional, relation, landmark),
                           Item(relation, landmark)))
        ranked.sort()
        items = [item for _, item in ranked]
        primary = [i for i in items if not self.domain.relations[i.slot].symmetric]
        return (primary or items)[:2]

    def description(self) -> list[Item]:
        """Her description of the object, in the order she gives it (`UserProfile.reference`)."""
        attributes = [Item(a, v) for a, values in sorted(self.attributes.items()) for v in values]
        location = self.location_items()
        head = [Item(TYPE, self.cls)]
        if self.profile.reference == "location":
            return head + location[:1] + attributes + location[1:]
        return head + attributes + location

    def sees(self, thing: str) -> bool:
        """Whether she sees a thing now (the robot's perception facts about her)."""
        facts = self.kb.facts_about(None, self.task.user)  # type: ignore[attr-defined]
        return ("sees", thing) in facts or ("reaches", thing) in facts

    # ------------------------------------------------------------------ judging system items
    def judge(self, item: Item) -> bool | None:
        """Whether an item of a system act is true of her goal (None: she cannot tell)."""
        if item.value is None:
            return None
        if item.negated:
            verdict = self.judge(Item(item.slot, item.value))
            return None if verdict is None else not verdict
        slot, value = item.slot, item.value
        if slot == TASK:
            return self.model.action(value) == self.task.action
        if slot == TYPE:
            return self.model.is_subclass(self.cls, value)
        if slot == DESTINATION:
            return value == self.task.destination
        if slot == OBJECT:
            return value == self.task.object
        if slot in self._relations:
            believed = [o for r, o in self.beliefs() if r == slot]
            if not believed:
                return None
            return value in believed or any(self.model.is_subclass(
                self.kb.class_of(o), value) for o in believed)  # type: ignore[attr-defined]
        if slot in self.attributes:
            return value in self.attributes[slot]
        if self.model.slot(slot) is not None and self.model.slot(slot).kind == "attribute":
            return False  # she knows her object has no such value
        return None

    def correction(self, item: Item) -> list[Item]:
        """The right value(s) for the slot of a wrong item."""
        slot = item.slot
        if slot == TASK:
            return self._command_items()
        if slot == TYPE:
            return [Item(TYPE, self.cls)]
        if slot == DESTINATION:
            return self._command_items()
        if slot == OBJECT:
            return self.distinguish(item.value or NONE)
        if slot in self._relations:
            return [Item(r, o) for r, o in self.beliefs() if r == slot]
        if slot in self.attributes:
            return [Item(slot, v) for v in self.attributes[slot]]
        return []

    def distinguish(self, other: str) -> list[Item]:
        """What tells her object apart from ``other``: type, then static attributes (everyone
        sees them), then where she believes hers is."""
        if other == NONE or other not in set(self.model.objects):
            return self.description()[: self._budget()]
        items: list[Item] = []
        if self.kb.class_of(other) != self.cls:  # type: ignore[attr-defined]
            items.append(Item(TYPE, self.cls))
        theirs = self.kb.attributes_of(other)  # type: ignore[attr-defined]
        for attribute, values in sorted(self.attributes.items()):
            own = theirs.get(attribute)
            own = (own,) if isinstance(own, str) else tuple(own or ())
            items += [Item(attribute, v) for v in values if v not in own]
        if not items:
            items = self.location_items()[:1]
        return items[: self._budget()]

    def _budget(self) -> int:
        return max(1, self.profile.items_per_turn)

    def _command_items(self) -> list[Item]:
        items = [Item(TASK, self.task_name)]
        if self.task.action == "move" and self.task.to:
            items.append(Item(DESTINATION, self.task.to))
        return items

    # ------------------------------------------------------------------ agenda
    def _request(self, count: int) -> DialogueAct:
        return DialogueAct("inform", (*self._command_items(), *self.description()[:count]))

    def _push(self, *acts: DialogueAct) -> None:
        for act in reversed(acts):
            self.agenda.append(act)

    def respond(self, system_act: DialogueAct) -> UserTurn | None:
        """Her turn after a system act; None when the dialogue is over (the system said bye).

        Raises nothing on odd acts: an act she cannot make sense of gets her last act again.
        """
        if self.done:
            return None
        if system_act.type == "bye":
            self.done = True
            return None
        first = not self.seen
        if system_act in self.seen and system_act.type != "hello":
            self.patience -= 1
        elif system_act.type == "hello" and not first:
            self.patience -= 1
        self.seen.append(system_act)
        if self.patience < 0:
            self.gave_up = True
            self.done = True
            return self._turn(DialogueAct("bye"), gave_up=True)
        if not first:
            self._receive(system_act)
        return self._pop_turn(system_act)

    def _receive(self, act: DialogueAct) -> None:
        handler = {
            "hello": self._on_hello, "request": self._on_request, "confirm": self._on_confirm,
            "confreq": self._on_confirm, "select": self._on_select, "offer": self._on_offer,
            "execute": self._on_offer, "inform": self._on_inform, "deny": self._on_deny,
        }.get(act.type)
        if handler is None:
            self._push(self.last.act if self.last else self._request(self.profile.first_items))
        else:
            handler(act)

    def _pop_turn(self, system_act: DialogueAct) -> UserTurn:
        """Pop her answer (or her request) and top it up with pending description items
        until her budget of items per turn is spent."""
        pending = self._pending()
        if self.agenda:
            act = self.agenda.pop()
        elif pending:
            act = DialogueAct("inform", tuple(pending[: self._budget()]))
        else:
            act = self._request(max(self.profile.first_items, self._budget()))
        is_request = act.type == "inform" and act.value(TASK) is not None
        top_up = act.type in ("inform", "affirm") or (act.type == "negate"
                                                      and self.profile.corrections)
        if top_up and act.value(TASK) is None:
            items = list(act.items)
            for item in pending:
                if len(items) >= self._budget():
                    break
                if item not in items and all(i.slot != item.slot for i in items):
                    items.append(item)
            act = DialogueAct(act.type, tuple(items))
        pointing, slot = (self._point(act) if is_request else (None, None))
        if pointing is not None and slot == OBJECT:
            act = DialogueAct(act.type, tuple(i for i in act.items
                                              if i.slot in (TASK, DESTINATION, TYPE)))
        elif pointing is not None and slot is not None:
            act = DialogueAct(act.type, tuple(i for i in act.items
                                              if not (i.slot == slot and i.value == pointing)))
        self.said.update(i for i in act.items if not i.negated and i.value is not None)
        if pointing is not None and slot is not None:
            self.said.add(Item(slot, pointing))
        return self._turn(act, pointing, slot)

    def _pending(self) -> list[Item]:
        """Description items she has not said yet and still believes (the bottom of her
        agenda, given voluntarily when a turn leaves room)."""
        return [i for i in self.description() if i not in self.said and self.judge(i) is not False]

    def _turn(self, act: DialogueAct, pointing: str | None = None, slot: str | None = None,
              gave_up: bool = False) -> UserTurn:
        text = self.realiser.text(act, pointing) if self.realiser is not None else None
        turn = UserTurn(act, pointing, slot if pointing else None, text, gave_up)
        self.last = turn
        return turn

    def _point(self, act: DialogueAct) -> tuple[str | None, str | None]:
        """Whether she points, and at what: the object if she sees it, else the landmark she
        believes it is on when she sees that."""
        if self.profile.pointing <= 0.0 or self.rng.random() >= self.profile.pointing:
            return None, None
        if self.sees(self.task.object):
            return self.task.object, OBJECT
        location = self.location_items()
        if location and location[0] in act.items and self.sees(location[0].value or ""):
            return location[0].value, location[0].slot
        return None, None

    # ------------------------------------------------------------------ answers
    def _answer(self, slots: Iterable[str]) -> list[Item]:
        items: list[Item] = []
        for slot in slots:
            if slot == TASK:
                items += self._command_items()
            elif slot == TYPE:
                items.append(Item(TYPE, self.cls))
            elif slot == DESTINATION:
                items += self._command_items()
            elif slot == OBJECT:
                items += [i for i in self.description() if i.slot not in self._relations]
            elif slot in self._relations:
                known = [Item(r, o) for r, o in self.beliefs() if r == slot]
                items += known or self.location_items()[:1] or self._unsaid_static()
            elif slot in self.attributes:
                items += [Item(slot, v) for v in self.attributes[slot]]
            else:
                items += self._unsaid_static()
        return list(dict.fromkeys(items))

    def _unsaid_static(self) -> list[Item]:
        static = [i for i in self.description() if i.slot not in self._relations]
        unsaid = [i for i in static if i not in self.said]
        return (unsaid or static)[: self._budget()]

    def _on_hello(self, act: DialogueAct) -> None:
        self._push(self._request(max(self.profile.first_items, self._budget())))

    def _context_wrong(self, items: Sequence[Item]) -> list[Item]:
        return [i for i in items if i.value is not None and self.judge(i) is False]

    def _negate(self, wrong: Sequence[Item]) -> DialogueAct:
        if not self.profile.corrections:
            return DialogueAct("negate")
        items: list[Item] = []
        for item in wrong:
            items += [i for i in self.correction(item) if i not in items]
        return DialogueAct("negate", tuple(items[: max(self._budget(), 1)]))

    def _on_request(self, act: DialogueAct) -> None:
        wrong = self._context_wrong(act.items)
        if wrong:
            self._push(self._negate(wrong))
            return
        asked = [i.slot for i in act.items if i.value is None] or [TASK]
        if asked == [TASK]:
            self._push(self._request(max(self.profile.first_items, self._budget())))
            return
        self._push(DialogueAct("inform", tuple(self._answer(asked))))

    def _on_confirm(self, act: DialogueAct) -> None:
        given = [i for i in act.items if i.value is not None]
        asked = [i.slot for i in act.items if i.value is None]
        wrong = self._context_wrong(given)
        if wrong:
            self._push(self._negate(wrong))
            return
        items = list(given) if self.profile.affirm_items else []
        items += [i for i in self._answer(asked) if i not in items]
        self._push(DialogueAct("affirm", tuple(items)))

    def _on_select(self, act: DialogueAct) -> None:
        counts: dict[str, int] = {}
        for item in act.items:
            counts[item.slot] = counts.get(item.slot, 0) + 1
        alternatives = [i for i in act.items if counts[i.slot] > 1]
        context = [i for i in act.items if counts[i.slot] == 1]
        wrong = self._context_wrong(context)
        if wrong or not alternatives:
            self._push(self._negate(wrong) if wrong else
                       DialogueAct("inform", tuple(self._unsaid_static())))
            return
        right = [i for i in alternatives if self.judge(i) is True]
        if right:
            item = right[0]
            if item.slot == OBJECT:
                others = [i.value for i in alternatives if i.value != item.value]
                said = self._separating(others)
                self._push(DialogueAct("inform", tuple(said)))
            else:
                self._push(DialogueAct("inform", (item,)))
            return
        unknown = [i for i in alternatives if self.judge(i) is None]
        if unknown:
            self._push(DialogueAct("inform", tuple(self._unsaid_static())))
        else:
            self._push(self._negate(alternatives[:1]))

    def _separating(self, others: Sequence[str | None]) -> list[Item]:
        items: list[Item] = []
        for other in others:
            items += [i for i in self.distinguish(other or NONE) if i not in items]
        return items[: self._budget()] or [Item(TYPE, self.cls)]

    def _on_offer(self, act: DialogueAct) -> None:
        wrong = self._context_wrong(act.items)
        if not wrong:
            self._push(DialogueAct("affirm"))
            return
        self._push(self._negate(wrong))

    def _accept(self, act: DialogueAct) -> None:
        """She takes the robot's word for where her object is."""
        self.revised = True
        stated = tuple((i.slot, i.value) for i in act.items
                       if i.slot in self._relations and i.value and not i.negated)
        if stated:
            self._stated = stated
        self._push(DialogueAct("affirm", tuple(self._command_items())))

    def _insist(self) -> None:
        location = self.location_items()
        self._push(DialogueAct("negate", tuple(location[:1])) if location
                   else DialogueAct("negate"))

    def _on_inform(self, act: DialogueAct) -> None:
        thing = act.value(OBJECT)
        if thing == NONE or thing is None:
            self._push(DialogueAct("inform", tuple(self._unsaid_static())))
            return
        if thing != self.task.object:
            self._push(self._negate([Item(OBJECT, thing)]))
            return
        stated = [i for i in act.items if i.slot in self._relations and i.value]
        contradicts = any(self.judge(i) is False for i in stated)
        if not contradicts or self.rng.random() < self.profile.p_revise:
            self._accept(act)
        else:
            self._insist()

    def _on_deny(self, act: DialogueAct) -> None:
        thing = act.value(OBJECT)
        if thing is not None and thing != self.task.object:
            self._push(self._negate([Item(OBJECT, thing)]))
            return
        if self.rng.random() < self.profile.p_revise:
            self._accept(act)
        else:
            self._insist()


def _task_name(model: TaskModel, domain: object, action: str) -> str:
    """The task class of an action: the most general one (the core ``BringTask``)."""
    names = [n for n, a in model.actions.items() if a == action]
    if not names:
        raise ValueError(f"the domain has no task for the action {action!r}")
    tasks = domain.tasks  # type: ignore[attr-defined]
    return min(names, key=lambda n: (len(tasks[n].ancestors) if n in tasks else 0, n))


__all__ = ["NONE", "SimulatedUser", "UserTurn"]
