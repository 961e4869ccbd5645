"""What people say to the robot in one domain: the recogniser's vocabulary and training text.

Nothing here is written for a domain. The sentences are what the simulated users say
(`scenarios.simulation.utterances.UserRealiser`: the manager's own generator, so the words are
the ontology's labels, the task model's commands and the individuals' labels) for acts
enumerated from the task model and the robot's graph:

- requests: every command with every object's type, alone and with each of its static
  attributes, each of its locations, and one attribute with one location; every type with
  every landmark of every location relation ("bring me the book on the bed", so a false belief
  can be said); a move with every destination;
- answers: yes / no alone and carrying each of those descriptions without the type ("no, the
  brown one"), an acceptance of each command ("ok, bring it to me");
- the bare acts (hello, goodbye, say that again, another one).

Each sentence is then said again with every synonym (``skos:altLabel``) of each domain phrase in
it, one substitution at a time ("bring me the cup" → "bring me the mug"), and with each of the
function-word file's ``determiners`` where the generator's article stands ("the book on my
bedside table": people speak of their own furniture, the generator never does). The act cues of the
function-word file (his/data/english.yaml: "yeah", "go ahead", "never mind"...) are sentences of
their own, and every word the parser knows is in the vocabulary, so "could you please bring me
the red book" is recognisable though no sentence says it: the n-gram model built from this text
(`scenarios.app.speech.recognition`) backs off to shorter contexts.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from importlib import resources
from typing import Protocol

import yaml

from his.acts import DialogueAct, Item
from his.lexicon import Lexicon, Sense, normalise
from his.manager import DialogueManager
from his.taskmodel import DESTINATION, OBJECT, TASK, TYPE, TaskModel
from scenarios.simulation.utterances import UserRealiser

_DOMAIN_SENSES = frozenset({Sense.TASK, Sense.CLASS, Sense.INDIVIDUAL, Sense.VALUE,
                            Sense.ATTRIBUTE, Sense.RELATION})
_BARE_ACTS = ("hello", "bye", "repeat", "reqalts", "affirm", "negate")

Synonyms = Mapping[tuple[str, ...], tuple[tuple[str, ...], ...]]
"""Domain phrase -> the other phrases with the same domain meanings."""


class Individuals(Protocol):
    """What the sentences read from the knowledge base."""

    @property
    def robot(self) -> str: ...

    def class_of(self, name: str) -> str: ...

    def attributes_of(self, name: str) -> Mapping[str, str | tuple[str, ...]]: ...

    def facts_about(self, agent: str | None, subject: str) -> list[tuple[str, str]]: ...


@dataclass(frozen=True)
class DomainLanguage:
    """The words and sentences of one domain, normalised like the parser's input.

    Attributes:
        sentences: word strings, one per sentence (the language model's training text).
        words: every word that may be recognised: the parser's vocabulary and the sentences'.
    """

    sentences: tuple[str, ...]
    words: frozenset[str]

    @classmethod
    def of(cls, manager: DialogueManager) -> DomainLanguage:
        """The language of a dialogue manager's domain, knowledge base and user."""
        lexicon = manager.parser.lexicon
        realiser = UserRealiser(manager.generator, manager.user)
        said = {_words(realiser.text(act)) for act in domain_acts(manager)}
        said |= {" ".join(key) for key, entries in lexicon.phrases.items()
                 if any(e.sense is Sense.CUE for e in entries) and _alphabetic(key)}
        table = synonym_table(lexicon)
        article = lexicon.templates.get("article", "")
        determiners = english_determiners()
        sentences = set(said)
        for sentence in said:
            sentences.update(synonym_variants(sentence, table))
            sentences.update(word_variants(sentence, article, determiners))
        sentences.discard("")
        words = {w for key in lexicon.phrases for w in key if w.isalpha()}
        words |= {w for s in sentences for w in s.split()}
        return cls(tuple(sorted(sentences)), frozenset(words))


def domain_acts(manager: DialogueManager) -> Iterator[DialogueAct]:
    """The user acts whose words train the recogniser (see the module docstring)."""
    model, kb = manager.model, manager.kb
    location = manager.parser.lexicon.location_relations
    destinations = model.slot(DESTINATION).values if model.slot(DESTINATION) else ()  # type: ignore[union-attr]
    descriptions: list[list[Item]] = []
    for obj in model.objects:
        descriptions += _descriptions(kb, model, obj, location)
    landmarks = [Item(slot.name, value) for slot in model.of_kind("relation")
                 if slot.name in location for value in slot.values]
    types = model.slot(TYPE).values if model.slot(TYPE) else ()  # type: ignore[union-attr]
    for task, action in model.actions.items():
        for items in descriptions:
            if action == "move":  # every destination after the type alone, one after more
                for destination in destinations if len(items) == 1 else destinations[:1]:
                    yield DialogueAct("inform", (Item(TASK, task), *items,
                                                 Item(DESTINATION, destination)))
            else:
                yield DialogueAct("inform", (Item(TASK, task), *items))
        for noun, landmark in itertools.product(types, landmarks):
            items = (Item(TASK, task), Item(TYPE, noun), landmark)
            if action == "move" and destinations:
                items += (Item(DESTINATION, destinations[0]),)
            yield DialogueAct("inform", items)
        yield DialogueAct("affirm", (Item(TASK, task),))
    for items in descriptions:
        rest = tuple(i for i in items if i.slot != TYPE)
        if rest:
            yield DialogueAct("inform", rest)
            yield DialogueAct("affirm", rest)
            yield DialogueAct("negate", rest)
    for kind in _BARE_ACTS:
        yield DialogueAct(kind)


def _descriptions(kb: Individuals, model: TaskModel, obj: str,
                  location: Sequence[str]) -> list[list[Item]]:
    """An object's type alone, with each static attribute, with each location the robot sees
    it at, and with one attribute and one location."""
    noun = Item(TYPE, kb.class_of(obj))
    attributes = [Item(slot, value) for slot, values in sorted(kb.attributes_of(obj).items())
                  for value in ((values,) if isinstance(values, str) else values)
                  if model.accepts(slot, value)]
    places = [Item(relation, value) for relation, value in sorted(kb.facts_about(kb.robot, obj))
              if relation in location and model.accepts(relation, value)]
    found = [[noun]] + [[noun, a] for a in attributes] + [[noun, p] for p in places]
    if attributes and places:
        found.append([noun, attributes[0], places[0]])
    return [items for items in found if all(i.slot != OBJECT for i in items)]


def synonym_variants(sentence: str, synonyms: Synonyms) -> Iterator[str]:
    """The sentence with each domain phrase in it replaced by each of its synonyms, one
    substitution at a time (phrases found by longest match, as the parser finds them)."""
    longest = max((len(k) for k in synonyms), default=0)
    words = sentence.split()
    start = 0
    while start < len(words):
        for length in range(min(longest, len(words) - start), 0, -1):
            key = tuple(words[start:start + length])
            if key in synonyms:
                for other in synonyms[key]:
                    variant = [*words[:start], *other, *words[start + length:]]
                    if all(a != b for a, b in itertools.pairwise(variant)):  # "take me me"
                        yield " ".join(variant)
                start += length
                break
        else:
            start += 1


def word_variants(sentence: str, word: str, others: Iterable[str]) -> Iterator[str]:
    """The sentence with one occurrence of ``word`` replaced by each of ``others``.

    >>> list(word_variants("the book on the bed", "the", ["my"]))
    ['my book on the bed', 'the book on my bed']
    """
    words = sentence.split()
    for index, found in enumerate(words):
        if found == word:
            for other in others:
                yield " ".join([*words[:index], other, *words[index + 1:]])


def english_determiners() -> tuple[str, ...]:
    """The ``determiners`` of the function-word file (his/data/english.yaml)."""
    text = resources.files("his").joinpath("data/english.yaml").read_text("utf-8")
    data = yaml.load(text, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader)) or {}
    return tuple(str(w) for w in data.get("determiners") or ())


def synonym_table(lexicon: Lexicon) -> Synonyms:
    """Domain phrase -> the other phrases with exactly the same domain meanings ("cup" ->
    "mug" when the ontology gives the class both labels)."""
    meanings: dict[tuple[str, ...], frozenset[tuple[object, ...]]] = {}
    for key, entries in lexicon.phrases.items():
        senses = frozenset((e.sense, e.value, e.slot, e.relations) for e in entries
                           if e.sense in _DOMAIN_SENSES)
        if senses and _alphabetic(key):
            meanings[key] = senses
    groups: dict[frozenset[tuple[object, ...]], list[tuple[str, ...]]] = {}
    for key, senses in meanings.items():
        groups.setdefault(senses, []).append(key)
    return {key: tuple(sorted(k for k in groups[senses] if k != key))
            for key, senses in meanings.items() if len(groups[senses]) > 1}


def _words(text: str) -> str:
    return " ".join(w for w in normalise(text) if w.isalpha())


def _alphabetic(key: Iterable[str]) -> bool:
    return all(w.isalpha() for w in key)


__all__ = ["DomainLanguage", "Individuals", "Synonyms", "domain_acts", "english_determiners",
           "synonym_table", "synonym_variants", "word_variants"]
