"""Dialogue acts: the semantic currency between parser, dialogue manager and generator.

An act is a type (``inform``, ``request``, ``negate``...) and a tuple of slot items, written in
the usual HIS notation ``inform(task=BringTask,type=Book,isOn=BEDSIDE_TABLE)``, ``request(isOn)``,
``affirm()``, ``negate(hasColor=red)`` (a negation carrying the user's correction) or
``inform(hasColor!=red)`` (the user rules a value out). The text form is the one the chat JSON
and the logs show, so `DialogueAct.parse` is its exact inverse.

The parser does not return one act but an `NBest` list: alternative readings with confidences
summing to one, which the belief update weighs (Young et al. 2010).

Conventions shared by the parser (his/parser.py), the dialogue manager and the generator
(his/generator.py). Slots: ``task`` (a task class), ``type`` (an object class), one slot per
static attribute (``hasColor``), one per spatial relation (``isOn``: a landmark individual or a
landmark class), ``to`` (a destination), ``object`` (an individual: pointed, offered, executed).

User acts: ``inform(...)``; ``affirm()`` / ``affirm(task=BringTask)`` ("ok, bring it to me":
a yes may carry items); ``negate()`` / ``negate(hasColor=red)`` ("no, the red one": the
correction rides on the negate); ``deny(hasColor=red)`` ("not the red one": only values ruled
out; with positive values too, exclusions are ``!=`` items of the inform/negate);
``deny(object=RED_BOOK)`` ("not that one" + pointing); ``request(isIn,isOn,type=Book)``
("where is the book?"); ``reqalts()``, ``hello()``, ``bye()``, ``repeat()``, ``null()``.

System acts: ``request(slot,...)``, ``confirm(...)``, ``confreq(...,slot)``,
``select(slot=a,slot=b,...)`` (the slot with several values is the choice),
``offer(object=X)``, ``execute(task=T,object=X,to=Y)``, ``inform(object=X[,rel=landmark])``
(``object=none``: nothing matches), ``deny(object=X,rel=landmark|rel!=landmark,...)``: the
relation items the robot's graph does not hold (or ``!=`` ones) are the user's false belief,
the others and the robot's facts say where X is now.
"""

from __future__ import annotations

import functools
import math
import re
from collections.abc import Iterable, Iterator
from dataclasses import dataclass

from ontology.errors import BahisError

ACT_TYPES = (
    "hello",
    "inform",
    "request",
    "confirm",
    "confreq",
    "select",
    "affirm",
    "negate",
    "deny",
    "offer",
    "execute",
    "repeat",
    "reqalts",
    "bye",
    "null",
)

_NAME = re.compile(r"[A-Za-z_][\w.\-]*\Z")
_VALUE = re.compile(r"[\w.:\-]+\Z")
_ACT_TEXT = re.compile(r"\s*([A-Za-z_]+)\s*(?:\((.*)\))?\s*\Z", re.DOTALL)
_ITEM_TEXT = re.compile(r"\s*([^\s=!,()]+)\s*(?:(!?=)\s*([^\s,()]+))?\s*\Z")


class DialogueActError(BahisError, ValueError):
    """A dialogue act (or its text form) is malformed: unknown type, bad slot or value."""


@functools.total_ordering
@dataclass(frozen=True)
class Item:
    """One slot item: ``slot=value``, ``slot!=value`` (negated) or a bare ``slot`` (requests)."""

    slot: str
    value: str | None = None
    negated: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.slot, str) or not _NAME.match(self.slot):
            raise DialogueActError(f"invalid slot name {self.slot!r} in a dialogue act item")
        value = self.value
        if value is not None and (not isinstance(value, str) or not _VALUE.match(value)):
            raise DialogueActError(f"invalid value {self.value!r} for slot {self.slot!r}")
        if self.negated and self.value is None:
            raise DialogueActError(f"negated item {self.slot!r} needs a value")

    def __str__(self) -> str:
        if self.value is None:
            return self.slot
        return f"{self.slot}{'!=' if self.negated else '='}{self.value}"

    def sort_key(self) -> tuple[str, bool, str, bool]:
        """Orders items by slot, then bare before valued, then value, then polarity."""
        return (self.slot, self.value is not None, self.value or "", self.negated)

    def __lt__(self, other: object) -> bool:
        if not isinstance(other, Item):
            return NotImplemented
        return self.sort_key() < other.sort_key()


@dataclass(frozen=True, eq=False)
class DialogueAct:
    """A dialogue act. Items keep the order they were given in for display, but two acts are
    equal (and hash alike) when their types and *sets* of items agree, so the parser's
    alternative readings merge whatever order the words came in."""

    type: str
    items: tuple[Item, ...] = ()

    def __post_init__(self) -> None:
        if self.type not in ACT_TYPES:
            raise DialogueActError(
                f"unknown dialogue act type {self.type!r} (known: {', '.join(ACT_TYPES)})"
            )
        items = tuple(self.items)
        for item in items:
            if not isinstance(item, Item):
                raise DialogueActError(f"dialogue act item {item!r} is not an Item")
        # drop exact duplicates, keep first occurrence order
        object.__setattr__(self, "items", tuple(dict.fromkeys(items)))

    # construction -------------------------------------------------------------------------
    @classmethod
    def make(cls, act_type: str, /, *requests: str, **slots: str) -> DialogueAct:
        """Shorthand: ``DialogueAct.make("inform", type="Book", hasColor="red")``,
        ``DialogueAct.make("request", "isOn")`` (bare slots first, then ``slot=value``)."""
        items = [Item(slot) for slot in requests]
        items += [Item(slot, value) for slot, value in slots.items()]
        return cls(act_type, tuple(items))

    @classmethod
    def null(cls) -> DialogueAct:
        """The act of an utterance nothing could be made of."""
        return cls("null")

    @classmethod
    def parse(cls, text: str) -> DialogueAct:
        """The act written in HIS notation; the inverse of ``str(act)``.

        Raises:
            DialogueActError: the text is not an act (unknown type, bad item syntax).
        """
        if not isinstance(text, str):
            raise DialogueActError(f"dialogue act text must be a str, got {type(text).__name__}")
        match = _ACT_TEXT.match(text)
        if not match:
            raise DialogueActError(f"malformed dialogue act {text[:80]!r}")
        act_type, body = match.group(1), match.group(2)
        items: list[Item] = []
        if body is not None and body.strip():
            for part in body.split(","):
                item = _ITEM_TEXT.match(part)
                if not item:
                    raise DialogueActError(f"malformed item {part.strip()!r} in {text[:80]!r}")
                slot, op, value = item.groups()
                if op is not None and value is None:
                    raise DialogueActError(f"item {part.strip()!r} has no value in {text[:80]!r}")
                items.append(Item(slot, value, negated=op == "!="))
        return cls(act_type, tuple(items))

    # queries ------------------------------------------------------------------------------
    def value(self, slot: str) -> str | None:
        """The first positive value given for a slot, or None."""
        for item in self.items:
            if item.slot == slot and item.value is not None and not item.negated:
                return item.value
        return None

    def values(self, slot: str) -> tuple[str, ...]:
        """Every positive value given for a slot (an inform may name two landmarks)."""
        return tuple(
            i.value for i in self.items if i.slot == slot and i.value is not None and not i.negated
        )

    def excluded(self, slot: str) -> tuple[str, ...]:
        """The values ruled out (``slot!=value``) for a slot."""
        return tuple(i.value for i in self.items if i.slot == slot and i.negated and i.value)

    def slots(self) -> tuple[str, ...]:
        """The distinct slots the act mentions, in order."""
        return tuple(dict.fromkeys(item.slot for item in self.items))

    def __contains__(self, slot: object) -> bool:
        return any(item.slot == slot for item in self.items)

    def with_items(self, *items: Item) -> DialogueAct:
        """The same act with more items."""
        return DialogueAct(self.type, (*self.items, *items))

    # identity -----------------------------------------------------------------------------
    def _key(self) -> tuple[str, tuple[Item, ...]]:
        return (self.type, tuple(sorted(self.items)))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, DialogueAct):
            return NotImplemented
        return self._key() == other._key()

    def __hash__(self) -> int:
        return hash(self._key())

    def __str__(self) -> str:
        return f"{self.type}({','.join(str(item) for item in self.items)})"

    def __repr__(self) -> str:
        return f"DialogueAct.parse({str(self)!r})"


@dataclass(frozen=True)
class Hypothesis:
    """One reading of a user utterance and how confident the recogniser/parser is of it."""

    act: DialogueAct
    confidence: float

    def __str__(self) -> str:
        return f"{self.act} {self.confidence:.3f}"


class NBest(tuple[Hypothesis, ...]):
    """Alternative readings of one user turn, best first, confidences normalised to sum 1.

    Equal acts are merged (confidences added); readings with zero confidence are dropped; an
    empty list becomes the certain ``null()`` act, so the dialogue manager never sees an empty
    N-best. Ties are ordered by the act's text, so the order is deterministic.
    """

    __slots__ = ()

    def __new__(
        cls, hypotheses: Iterable[Hypothesis | tuple[DialogueAct, float]] = ()
    ) -> NBest:
        merged: dict[DialogueAct, float] = {}
        for hyp in hypotheses:
            act, confidence = (hyp.act, hyp.confidence) if isinstance(hyp, Hypothesis) else hyp
            if not isinstance(act, DialogueAct):
                raise DialogueActError(f"N-best entry {act!r} is not a DialogueAct")
            confidence = float(confidence)
            if not math.isfinite(confidence) or confidence < 0:
                raise DialogueActError(f"confidence {confidence!r} of {act} is not a finite p >= 0")
            if confidence > 0:
                merged[act] = merged.get(act, 0.0) + confidence
        total = sum(merged.values())
        if not merged or total <= 0:
            return super().__new__(cls, (Hypothesis(DialogueAct.null(), 1.0),))
        ranked = sorted(merged.items(), key=lambda kv: (-kv[1], str(kv[0])))
        return super().__new__(cls, tuple(Hypothesis(a, c / total) for a, c in ranked))

    @classmethod
    def of(cls, act: DialogueAct | str) -> NBest:
        """A certain N-best list of one act (an act or its text form)."""
        return cls(((DialogueAct.parse(act) if isinstance(act, str) else act, 1.0),))

    @property
    def best(self) -> DialogueAct:
        """The most confident act."""
        return self[0].act

    def acts(self) -> tuple[DialogueAct, ...]:
        """The acts, best first."""
        return tuple(h.act for h in self)

    def __iter__(self) -> Iterator[Hypothesis]:
        return super().__iter__()

    def __str__(self) -> str:
        return " | ".join(str(h) for h in self)

    def __repr__(self) -> str:
        return f"NBest({list(self)!r})"
