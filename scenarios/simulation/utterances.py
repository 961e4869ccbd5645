"""What a simulated user says, in words: a small template realiser for user acts.

The simulated user decides in dialogue acts (`scenarios.simulation.user`); to exercise the whole
pipeline, parser included, she also says them. Sentence frames are plain English and live in
`UserPhrases` (language, not domain); every content word comes from the ontology and the KB
through the dialogue manager's own generator (`his.generator.Generator.noun_phrase`): class
labels, attribute value labels, relation words, task labels and individuals' labels. So a new
ontology is spoken without a code change, and the user uses exactly the words the robot uses.
On the flat, ``inform(task=BringTask,type=Book,isOn=BEDSIDE_TABLE)`` is said "bring me the book
on the bedside table", ``affirm(task=BringTask)`` "ok, bring it to me", ``negate(hasColor=brown)``
"no, the brown one", and a pointed object becomes "bring me that book @BLUE_BOTTLE".
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from his.acts import DialogueAct, Item
from his.generator import GenerationContext, Generator
from ontology.domain import Kind

TASK, DESTINATION, OBJECT, TYPE = "task", "to", "object", "type"


@dataclass(frozen=True)
class UserPhrases:
    """The sentence frames of a simulated user (English; no domain word).

    ``{verb}`` is a task label, ``{object}`` a noun phrase, ``{destination}`` a landmark's
    noun phrase, ``{more}`` what follows a yes or a no.
    """

    request_bring: str = "{verb} me {object}"
    request_move: str = "{verb} {object} to {destination}"
    request_verb: str = "{verb} me something"
    accept_bring: str = "ok, {verb} it to me"
    accept_move: str = "ok, {verb} it to {destination}"
    destination: str = "to {destination}"
    yes: str = "yes"
    no: str = "no"
    yes_more: str = "yes, {more}"
    no_more: str = "no, {more}"
    deictic: str = "that"
    one: str = "one"
    hello: str = "hello"
    bye: str = "goodbye"
    repeat: str = "sorry, can you say that again?"
    reqalts: str = "another one"
    null: str = "hmm"


class UserRealiser:
    """Says user acts in words.

    Args:
        generator: the dialogue manager's generator for the same KB (its noun phrases).
        user: the speaker (a destination equal to her is "me").
        phrases: the sentence frames.
    """

    def __init__(self, generator: Generator, user: str | None = None,
                 phrases: UserPhrases | None = None) -> None:
        self.generator = generator
        self.domain = generator.domain
        self.phrases = phrases or UserPhrases()
        self._context = GenerationContext(user=user)

    def text(self, act: DialogueAct, pointing: str | None = None) -> str:
        """The utterance of a user act; ``pointing`` (an individual) turns the object's noun
        phrase into a deictic one ("that book") and is appended as ``@ID`` for the parser."""
        p = self.phrases
        kind = act.type
        if kind in ("hello", "bye", "repeat", "reqalts", "null"):
            words = getattr(p, kind)
        elif kind == "inform":
            words = self._inform(act.items, pointing)
        elif kind in ("affirm", "negate"):
            words = self._answer(act, pointing)
        elif kind == "deny":
            words = f"{p.no}, {self._np(act.items, pointing)}"
        else:
            words = self._inform(act.items, pointing)
        if pointing:
            words = f"{words} @{pointing}"
        return words

    # ------------------------------------------------------------------ pieces
    def _task_word(self, task: str) -> str:
        found = self.domain.tasks.get(task)
        return found.words.label if found is not None else task.lower()

    def _is_move(self, items: Sequence[Item]) -> bool:
        return any(i.slot == DESTINATION for i in items)

    def _np(self, items: Sequence[Item], pointing: str | None) -> str:
        described = [i for i in items if i.slot not in (TASK, DESTINATION)]
        if pointing:
            noun = next((i.value for i in described if i.slot == TYPE and i.value), None)
            word = self.generator.noun_phrase([Item(TYPE, noun)], self._context).split()[-1] \
                if noun else self.phrases.one
            return f"{self.phrases.deictic} {word}"
        described = [i for i in described if i.slot != OBJECT]
        if not described:
            return "it"
        return self.generator.noun_phrase(_no_room_echo(described, self.generator), self._context)

    def _destination(self, items: Sequence[Item]) -> str | None:
        to = next((i.value for i in items if i.slot == DESTINATION and i.value), None)
        return self.generator.describe(to, self._context) if to else None

    def _inform(self, items: Sequence[Item], pointing: str | None) -> str:
        p = self.phrases
        task = next((i.value for i in items if i.slot == TASK and i.value), None)
        destination = self._destination(items)
        has_object = any(i.slot not in (TASK, DESTINATION) for i in items) or pointing
        if task is not None:
            verb = self._task_word(task)
            if not has_object:
                if destination:
                    return p.accept_move.format(verb=verb, destination=destination)
                return p.request_verb.format(verb=verb)
            obj = self._np(items, pointing)
            if destination:
                return p.request_move.format(verb=verb, object=obj, destination=destination)
            return p.request_bring.format(verb=verb, object=obj)
        parts = []
        if has_object:
            parts.append(self._np(items, pointing))
        if destination:
            parts.append(p.destination.format(destination=destination))
        return " ".join(parts) or p.null

    def _answer(self, act: DialogueAct, pointing: str | None) -> str:
        p = self.phrases
        yes = act.type == "affirm"
        items = act.items
        task = next((i.value for i in items if i.slot == TASK and i.value), None)
        if yes and task is not None and not any(
                i.slot not in (TASK, DESTINATION) for i in items):
            destination = self._destination(items)
            verb = self._task_word(task)
            if destination:
                return p.accept_move.format(verb=verb, destination=destination)
            return p.accept_bring.format(verb=verb)
        if not items and not pointing:
            return p.yes if yes else p.no
        more = self._inform(items, pointing)
        return (p.yes_more if yes else p.no_more).format(more=more)


def _no_room_echo(items: Sequence[Item], generator: Generator) -> list[Item]:
    """Drop a room item when a furniture landmark is also given: the generator's landmark
    phrase may already name the room ("the table in the kitchen"); saying it twice reads
    badly and the parser gets the room from the landmark phrase anyway."""
    relations = [i for i in items if i.slot in generator.domain.relations and i.value]
    rooms = [i for i in relations if _is_room(generator, i.value or "")]
    if not rooms or len(rooms) == len(relations):
        return list(items)
    return [i for i in items if i not in rooms]


def _is_room(generator: Generator, name: str) -> bool:
    try:
        cls = generator.kb.class_of(name)
    except (KeyError, ValueError):
        return False
    found = generator.domain.classes.get(cls)
    return found is not None and Kind.ROOM in found.kinds


__all__ = ["UserPhrases", "UserRealiser"]
