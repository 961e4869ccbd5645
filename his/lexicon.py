"""The parser's and generator's vocabulary, derived from the ontology and the knowledge base.

Every domain word comes from an ``rdfs:label`` or ``skos:altLabel``: object classes, attribute
values, spatial relations, commands (the ``bahis:Task`` subclasses) and the individuals' own
labels. A small language-general file (``his/data/english.yaml``) adds the English function
words (yes, no, not, that one, to, me, the...) and the generator's sentence templates, so a new
ontology brings its words with it and the code holds none.

The lexicon is built once per knowledge base (after the scenario's individuals were added) and
precomputes everything a parse needs: a phrase table for longest-match lookup of multi-word
labels, and a deletion index for typo correction in constant time per word.
"""

from __future__ import annotations

import enum
import functools
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from importlib import resources
from types import MappingProxyType

import yaml

from his.kb_protocol import LanguageKB
from ontology.domain import Domain, Kind, Words
from ontology.errors import BahisError
from ontology.vocabulary import BAHIS, ORO

# Tokens are runs of letters/digits (any script), with inner apostrophes ("don't", "alice's"),
# or one punctuation mark that separates phrases. Compiled once at import.
_TOKEN = re.compile(r"[^\W_]+(?:['\u2019][^\W_]+)*|[,.;!?]")

_MOVE_TASK = BAHIS._NS["MoveTask"]  # the core command whose destination is a place
_LANDMARK_KINDS = frozenset({Kind.FURNITURE, Kind.SUPPORT, Kind.CONTAINER, Kind.ROOM})
_AGENT_KINDS = frozenset({Kind.HUMAN, Kind.ROBOT})
_CORE_CATEGORIES = frozenset(
    str(iri)
    for iri in (BAHIS.MovableObject, BAHIS.Furniture, BAHIS.Support, BAHIS.Container, BAHIS.Room)
) | {str(ORO.Container), str(ORO.PhysicalSupport)}


def normalise(text: str) -> list[str]:
    """Lower-case word tokens of a text, the same way for user input and for labels.

    Possessive ``'s`` is dropped ("alice's" -> "alice", "that's" -> "that") and other
    apostrophes are removed ("don't" -> "dont"), so the English file can spell phrases the
    natural way.

    >>> normalise("No, that's Alice's RED book!")
    ['no', ',', 'that', 'alice', 'red', 'book', '!']
    """
    tokens = []
    for raw in _TOKEN.findall(text.lower()):
        if "'" in raw or "\u2019" in raw:
            raw = raw.replace("\u2019", "'")
            raw = raw[:-2] if raw.endswith("'s") else raw.replace("'", "")
        tokens.append(raw)
    return tokens


class LexiconError(BahisError, ValueError):
    """The language file is malformed (a phrase that is not a string, a section of the wrong
    shape)."""


class Sense(enum.Enum):
    """What a word or phrase means to the parser."""

    TASK = "task"  # a command (value = task class name)
    CLASS = "class"  # an object type or a kind of landmark (value = class name)
    INDIVIDUAL = "individual"  # an individual's own label (value = individual name)
    VALUE = "value"  # a static attribute value (slot = attribute, value = value name)
    ATTRIBUTE = "attribute"  # the name of an attribute ("colour"), for requests
    RELATION = "relation"  # a spatial relation word (relations = candidates, e.g. "from")
    CUE = "cue"  # sets the act type (value = affirm, negate, hello, bye, repeat, reqalts)
    NEGATION = "negation"  # rules the next value out ("not")
    DEICTIC = "deictic"  # "that one", "it": the pointed thing, or the thing under discussion
    PLACE = "place"  # "there": the pointed place
    DESTINATION = "destination"  # "to", "onto": a destination follows
    SPEAKER = "speaker"  # "me": the user as destination
    WHERE = "where"  # asks for a location
    WHAT = "what"  # asks for an attribute value
    SEPARATOR = "separator"  # ends a phrase and a negation's scope
    FILLER = "filler"  # understood and ignored


@dataclass(frozen=True)
class Entry:
    """One meaning of a phrase; a phrase may have several (then the parser branches)."""

    sense: Sense
    value: str = ""
    slot: str = ""
    relations: tuple[str, ...] = ()
    weight: float = 1.0


@dataclass(frozen=True)
class Thing:
    """An individual as language sees it: its class (and ancestors) and static attributes."""

    name: str
    cls: str
    classes: frozenset[str]
    attributes: Mapping[str, tuple[str, ...]]  # attribute -> its values (one when functional)
    words: Words | None
    movable: bool
    landmark: bool
    room: bool
    agent: bool


@dataclass(frozen=True)
class EnglishWords:
    """The language-general part of the lexicon (his/data/english.yaml)."""

    phrases: Mapping[tuple[str, ...], tuple[Entry, ...]]
    known: frozenset[str]
    templates: Mapping[str, str]

    @classmethod
    def load(cls, data: Mapping[str, object] | None = None) -> EnglishWords:
        """The bundled English file, or an equivalent mapping (another language, a test)."""
        if data is None:
            return _bundled_english()
        if not isinstance(data, Mapping):
            raise LexiconError(f"english.yaml: expected a mapping of sections, got {data!r:.80}")
        phrases: dict[tuple[str, ...], list[Entry]] = {}

        def strings(section: str, words: object) -> list[str]:
            if words is None:
                return []
            if not isinstance(words, list) or not all(isinstance(w, str) for w in words):
                raise LexiconError(
                    f"english.yaml: {section}: expected a list of strings (quote yes/no/on/off)"
                    f", got {words!r:.80}"
                )
            return words

        def section(name: str) -> Mapping[object, object]:
            found = data.get(name)
            if found is None:
                return {}
            if not isinstance(found, Mapping):
                raise LexiconError(f"english.yaml: {name}: expected a mapping, got {found!r:.80}")
            return found

        def add(words: Iterable[str], entry: Entry) -> None:
            for word in words:
                key = tuple(normalise(word))
                if key and entry not in phrases.setdefault(key, []):
                    phrases[key].append(entry)

        for act_type, words in section("acts").items():
            add(strings(f"acts.{act_type}", words), Entry(Sense.CUE, str(act_type)))
        simple = {
            "negation": Sense.NEGATION,
            "deictic": Sense.DEICTIC,
            "place": Sense.PLACE,
            "destination": Sense.DESTINATION,
            "speaker": Sense.SPEAKER,
            "where": Sense.WHERE,
            "what": Sense.WHAT,
            "fillers": Sense.FILLER,
        }
        for key, sense in simple.items():
            add(strings(key, data.get(key)), Entry(sense))
        for word in strings("separators", data.get("separators")):
            phrase = tuple(normalise(word)) or (word,)
            phrases.setdefault(phrase, []).append(Entry(Sense.SEPARATOR))
        known_words = strings("known", data.get("known"))
        known = frozenset(w for word in known_words for w in normalise(word))
        templates = {str(k): str(v) for k, v in section("templates").items()}
        return cls(
            MappingProxyType({k: tuple(v) for k, v in phrases.items()}),
            known,
            MappingProxyType(templates),
        )


@functools.cache
def _bundled_english() -> EnglishWords:
    """The bundled English file, read once per process (it is immutable package data)."""
    text = resources.files("his").joinpath("data/english.yaml").read_text("utf-8")
    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
    return EnglishWords.load(yaml.load(text, Loader=loader))


@dataclass(frozen=True, eq=False)
class Lexicon:
    """Words -> meanings for one domain and one knowledge base, precomputed for fast parsing.

    Build it with `Lexicon.from_kb` (or `Lexicon.from_domain` when the individuals are only
    those the ontology declares). Read-only afterwards: a parse never changes it.
    """

    domain: Domain
    phrases: Mapping[tuple[str, ...], tuple[Entry, ...]]
    max_phrase: int
    vocabulary: frozenset[str]
    known: frozenset[str]
    things: Mapping[str, Thing]
    templates: Mapping[str, str]
    relation_landmarks: Mapping[str, frozenset[str]]
    location_relations: tuple[str, ...]
    proximity_relations: tuple[str, ...]
    generic_classes: frozenset[str]
    destination_tasks: frozenset[str]
    closures: Mapping[str, frozenset[str]]
    _deletions: Mapping[str, tuple[str, ...]] = field(repr=False)
    _by_upper: Mapping[str, str] = field(repr=False)
    kb: LanguageKB | None = field(default=None, repr=False)
    """The knowledge base the individuals came from (None for `from_domain`); the parser and
    the generator read the robot's facts from it."""

    # construction ---------------------------------------------------------------------------
    @classmethod
    def from_kb(
        cls, kb: LanguageKB, domain: Domain, english: EnglishWords | None = None
    ) -> Lexicon:
        """The lexicon of a knowledge base's individuals (the scenario's and the ontology's).

        Args:
            kb: the knowledge base (its ``individuals``, ``class_of``, ``attributes_of`` and
                ``words_of``; the parser and the generator read the robot's facts from it).
            domain: the domain the knowledge base was built from.
            english: the function words and templates; the bundled English by default.
        """
        things = {}
        for name in kb.individuals():
            cls_name = kb.class_of(name)
            things[name] = (cls_name, dict(kb.attributes_of(name)), kb.words_of(name))
        return cls._build(domain, things, english, kb)

    @classmethod
    def from_domain(cls, domain: Domain, english: EnglishWords | None = None) -> Lexicon:
        """The lexicon of the individuals the ontology itself declares (no knowledge base)."""
        things = {}
        for ind in domain.individuals.values():
            if ind.classes:
                things[ind.name] = (ind.classes[0], dict(ind.attributes), ind.words)
        return cls._build(domain, things, english)

    @classmethod
    def _build(
        cls,
        domain: Domain,
        raw_things: Mapping[str, tuple[str, Mapping[str, str | Iterable[str]], Words | None]],
        english: EnglishWords | None,
        kb: LanguageKB | None = None,
    ) -> Lexicon:
        english = english or EnglishWords.load()
        iri_name = {str(c.iri): c.name for c in domain.classes.values()}
        closure: dict[str, frozenset[str]] = {}
        for c in domain.classes.values():
            names = {c.name} | {iri_name[str(a)] for a in c.ancestors if str(a) in iri_name}
            closure[c.name] = frozenset(names)
        generic = frozenset(
            c.name for c in domain.classes.values() if str(c.iri) in _CORE_CATEGORIES
        )

        things: dict[str, Thing] = {}
        for name, (cls_name, attributes, words) in raw_things.items():
            dclass = domain.classes.get(cls_name)
            kinds = dclass.kinds if dclass is not None else frozenset()
            things[name] = Thing(
                name=name,
                cls=cls_name,
                classes=closure.get(cls_name, frozenset({cls_name})),
                attributes=MappingProxyType({
                    a: (v,) if isinstance(v, str) else tuple(v) for a, v in attributes.items()
                }),
                words=words,
                movable=Kind.MOVABLE in kinds,
                landmark=bool(kinds & _LANDMARK_KINDS),
                room=Kind.ROOM in kinds,
                agent=bool(kinds & _AGENT_KINDS),
            )

        domain_phrases: dict[tuple[str, ...], list[Entry]] = {}

        def add(words: Words | None, entry: Entry) -> None:
            if words is None:
                return
            for i, word in enumerate(words.all()):
                key = tuple(normalise(word))
                if not key:
                    continue
                weighted = Entry(entry.sense, entry.value, entry.slot, entry.relations,
                                 1.0 if i == 0 else 0.95)
                bucket = domain_phrases.setdefault(key, [])
                if all((e.sense, e.value, e.slot) != (entry.sense, entry.value, entry.slot)
                       for e in bucket):
                    bucket.append(weighted)

        for task in domain.tasks.values():
            add(task.words, Entry(Sense.TASK, task.name))
        for c in domain.classes.values():
            if c.kinds & _AGENT_KINDS or not c.kinds & (_LANDMARK_KINDS | {Kind.MOVABLE}):
                continue
            add(c.words, Entry(Sense.CLASS, c.name))
        for attribute in domain.attributes.values():
            add(attribute.words, Entry(Sense.ATTRIBUTE, slot=attribute.name))
            for value in attribute.values:
                add(value.words, Entry(Sense.VALUE, value.name, attribute.name))
        relation_words: dict[tuple[str, ...], list[str]] = {}
        for relation in domain.spatial_relations:
            for word in relation.words.all():
                key = tuple(normalise(word))
                if key and relation.name not in relation_words.setdefault(key, []):
                    relation_words[key].append(relation.name)
        for key, relation_names in relation_words.items():
            domain_phrases.setdefault(key, []).append(
                Entry(Sense.RELATION, relations=tuple(relation_names))
            )
        for thing in things.values():
            if not thing.agent:
                add(thing.words, Entry(Sense.INDIVIDUAL, thing.name))

        # An individual's own label beats the class word it shares ("kitchen": KITCHEN, not
        # the class Kitchen): the class reading could only resolve to the same individual.
        for key, bucket in domain_phrases.items():
            inds = [things[e.value] for e in bucket if e.sense is Sense.INDIVIDUAL]
            if inds:
                domain_phrases[key] = [
                    e for e in bucket
                    if not (e.sense is Sense.CLASS and any(e.value in t.classes for t in inds))
                ]

        phrases: dict[tuple[str, ...], tuple[Entry, ...]] = {}
        for key in set(domain_phrases) | set(english.phrases):
            ours = domain_phrases.get(key, [])
            theirs = list(english.phrases.get(key, ()))
            if ours:  # a domain word is never a mere filler ("can" may be a class)
                theirs = [Entry(e.sense, e.value, e.slot, e.relations, 0.5 * e.weight)
                          for e in theirs if e.sense is not Sense.FILLER]
            phrases[key] = tuple(ours + theirs)

        vocabulary = frozenset(w for key in phrases for w in key if w.isalpha())
        deletions: dict[str, set[str]] = {}
        for word in vocabulary:
            if len(word) >= 3:
                for variant in _variants(word):
                    deletions.setdefault(variant, set()).add(word)

        relation_landmarks = {}
        for relation in domain.spatial_relations:
            landmarks = relation.landmarks
            names = {iri_name[str(i)] for i in landmarks if str(i) in iri_name}
            relation_landmarks[relation.name] = frozenset(names)
        location = tuple(r for r, lm in relation_landmarks.items() if lm)
        proximity = tuple(r.name for r in domain.spatial_relations if r.symmetric)
        return cls(
            domain=domain,
            phrases=MappingProxyType(phrases),
            max_phrase=max((len(k) for k in phrases), default=1),
            vocabulary=vocabulary,
            known=english.known,
            things=MappingProxyType(things),
            templates=english.templates,
            relation_landmarks=MappingProxyType(relation_landmarks),
            location_relations=location or tuple(relation_landmarks),
            proximity_relations=proximity,
            generic_classes=generic,
            destination_tasks=frozenset(
                t.name for t in domain.tasks.values()
                if t.iri == _MOVE_TASK or _MOVE_TASK in t.ancestors
            ),
            closures=MappingProxyType(closure),
            _deletions=MappingProxyType({k: tuple(sorted(v)) for k, v in deletions.items()}),
            _by_upper=MappingProxyType({n.upper(): n for n in things}),
            kb=kb,
        )

    # queries --------------------------------------------------------------------------------
    def corrections(self, token: str) -> tuple[str, ...]:
        """Vocabulary words within one edit (Damerau-Levenshtein, adjacent transposition) of an
        unknown word, best first; empty for known words and words shorter than four letters."""
        if len(token) < 4 or token in self.vocabulary or token in self.known or not token.isalpha():
            return ()
        found: set[str] = set()
        for variant in _variants(token):
            found.update(self._deletions.get(variant, ()))
        close = [w for w in found if w != token and _within_one_edit(token, w)]
        # prefer equal length (a substitution or transposition), then the alphabet, so the
        # result is deterministic
        return tuple(sorted(close, key=lambda w: (abs(len(w) - len(token)), w)))

    def individual(self, name: str) -> str | None:
        """The known individual of a pointed or typed id, case-insensitive (None if unknown)."""
        if name in self.things:
            return name
        return self._by_upper.get(name.upper())

    def instances(self, class_name: str) -> list[str]:
        """The individuals of a class or of its subclasses, sorted."""
        return sorted(t.name for t in self.things.values() if class_name in t.classes)

    def fits(self, relation: str, thing_classes: frozenset[str]) -> bool:
        """Whether a landmark of these classes may be the object of a relation (its
        ``bahis:landmarkClass``; a relation that declares none takes any landmark)."""
        allowed = self.relation_landmarks.get(relation, frozenset())
        return not allowed or bool(allowed & thing_classes)

    def class_closure(self, class_name: str) -> frozenset[str]:
        """A class and its ancestors, by name."""
        return self.closures.get(class_name, frozenset({class_name}))

    def is_movable_class(self, class_name: str) -> bool:
        """Whether a class is an object type (a subclass of ``bahis:MovableObject``)."""
        dclass = self.domain.classes.get(class_name)
        return dclass is not None and Kind.MOVABLE in dclass.kinds

    def is_landmark_class(self, class_name: str) -> bool:
        """Whether a class is furniture, a container or a room."""
        dclass = self.domain.classes.get(class_name)
        return dclass is not None and bool(dclass.kinds & _LANDMARK_KINDS)


def _variants(word: str) -> set[str]:
    """The word and every string one deletion away (the SymSpell index keys)."""
    return {word} | {word[:i] + word[i + 1:] for i in range(len(word))}


def _within_one_edit(a: str, b: str) -> bool:
    """Optimal-string-alignment distance <= 1 (one insertion, deletion, substitution or
    transposition of adjacent letters)."""
    if a == b:
        return True
    la, lb = len(a), len(b)
    if abs(la - lb) > 1:
        return False
    if la == lb:
        diff = [i for i in range(la) if a[i] != b[i]]
        if len(diff) == 1:
            return True
        return len(diff) == 2 and diff[1] == diff[0] + 1 and a[diff[0]] == b[diff[1]] \
            and a[diff[1]] == b[diff[0]]
    short, long_ = (a, b) if la < lb else (b, a)
    i = 0
    while i < len(short) and short[i] == long_[i]:
        i += 1
    return short[i:] == long_[i + 1:]


def robot_facts(kb: LanguageKB | None, subject: str) -> list[tuple[str, str]]:
    """The robot's dynamic facts ``(relation, object)`` about a subject; empty without a
    knowledge base, a robot or facts (language degrades to the static description)."""
    if kb is None:
        return []
    try:
        robot = kb.robot
    except BahisError:
        return []
    return agent_facts(kb, robot, subject) if robot else []


def agent_facts(kb: LanguageKB | None, agent: str, subject: str) -> list[tuple[str, str]]:
    """What one agent's graph holds about a subject, ``[(relation, object)]``; empty when the
    knowledge base has no such agent or subject."""
    if kb is None:
        return []
    try:
        return [(str(r), str(o)) for r, o in kb.facts_about(agent, subject)]
    except BahisError:
        return []
