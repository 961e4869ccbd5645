"""The parser's intermediate meaning of one utterance, before it becomes dialogue acts.

A `Reading` is what the words say, still unresolved: the object's description, location
phrases whose landmarks are noun phrases ("on the kitchen table"), a destination, act cues.
Gesture fusion fills in what a pointing gesture adds (the pointed object, a pointed landmark),
then the parser resolves landmarks to individuals and turns the reading into acts. Keeping the
two steps apart lets the fusion rules see "that one" and "on that" as open slots.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from his.lexicon import Entry


@dataclass
class Phrase:
    """A landmark or destination noun phrase.

    ``heads`` are the class/individual words in order: the last is the head, earlier ones
    modify it ("kitchen table": the table in the kitchen). ``pointed`` is an individual a
    gesture named.
    """

    heads: list[Entry] = field(default_factory=list)
    values: list[tuple[str, str]] = field(default_factory=list)
    deictic: bool = False
    pointed: str | None = None

    def is_open(self) -> bool:
        """Nothing names the landmark yet: it waits for a gesture ("on that", "there")."""
        return not self.heads and not self.values and self.pointed is None

    def copy(self) -> Phrase:
        return Phrase(list(self.heads), list(self.values), self.deictic, self.pointed)


@dataclass
class Location:
    """A location phrase of the object: a relation and its landmark.

    ``relations`` are the candidate relations of the word ("from" -> isOn, isIn); empty when
    the user named a landmark without a relation word ("the bedside table book", a pointed
    table): the relation then follows from the landmark's class.
    """

    relations: tuple[str, ...]
    landmark: Phrase
    negated: bool = False
    start: int = 0  # index of its first word: a gesture fills it only if made after that

    def copy(self) -> Location:
        return Location(self.relations, self.landmark.copy(), self.negated, self.start)


@dataclass
class Reading:
    """One reading of an utterance (one choice of word senses and spellings)."""

    weight: float = 1.0
    cues: list[str] = field(default_factory=list)
    tasks: list[str] = field(default_factory=list)
    types: list[tuple[str, bool]] = field(default_factory=list)  # (class, negated)
    values: list[tuple[str, str, bool]] = field(default_factory=list)  # (attribute, value, neg)
    individuals: list[tuple[str, bool]] = field(default_factory=list)  # labelled objects
    deictic: bool = False  # "that one", "it"
    deictic_negated: bool = False  # "not that one"
    locations: list[Location] = field(default_factory=list)
    destination: Phrase | None = None
    destination_start: int = 0
    to_speaker: bool = False  # "to me"
    place: bool = False  # "there"
    where: bool = False
    what: bool = False
    attributes: list[str] = field(default_factory=list)  # attribute names said ("colour")
    bare_negation: bool = False  # a "not" that negated nothing
    content: int = 0  # words that meant something
    unknown: int = 0  # words that meant nothing (out of vocabulary)

    def describes_object(self) -> bool:
        """Whether the words describe the object (type, attribute value or own label)."""
        return bool(self.types or self.values or self.individuals)

    def copy(self) -> Reading:
        return Reading(
            weight=self.weight,
            cues=list(self.cues),
            tasks=list(self.tasks),
            types=list(self.types),
            values=list(self.values),
            individuals=list(self.individuals),
            deictic=self.deictic,
            deictic_negated=self.deictic_negated,
            locations=[loc.copy() for loc in self.locations],
            destination=self.destination.copy() if self.destination else None,
            destination_start=self.destination_start,
            to_speaker=self.to_speaker,
            place=self.place,
            where=self.where,
            what=self.what,
            attributes=list(self.attributes),
            bare_negation=self.bare_negation,
            content=self.content,
            unknown=self.unknown,
        )
