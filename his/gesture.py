"""Rule-based fusion of speech with a pointing gesture.

In chat a gesture is an ``@ID`` token ("bring me that @RED_BOOK"); on a robot it would come
from a pointing detector. The rules, in the order they are tried:

1. A location phrase still waiting for its landmark ("the book on that", "next to this one")
   takes the pointed thing as landmark; a location whose landmark is a class the pointed
   individual belongs to ("on the table" + a pointed table) is refined to it.
2. Pointing at furniture, a container or a room: an open destination ("to", "there") takes it;
   a command that has a destination (a move) without one gets it as destination (or, less
   likely, as the object's location, unless the object is already pointed at); otherwise the
   described object is on/in it (relation from the landmark's class: ``isOn`` for a support,
   ``isIn`` for a container or a room).
3. Pointing at an object: "that one", "it" or no description -> the pointed object, or with
   lower confidence one of its neighbours (the robot's ``isNextTo`` facts: pointing is
   imprecise); a spoken description keeps only the candidates it fits, and when none fits,
   speech and gesture become two competing hypotheses. "not that one" rules the pointed
   object out.

A pointed object becomes ``object=ID`` (the task model's identity slot) plus its static
description (``type``, attribute values), which everyone shares; "not that one" becomes
``deny(object=ID)`` (an ``object!=ID`` item when positive values come with it). A gesture
fills a waiting phrase only if it was made after the phrase's first word, so in
"put @RED_BOOK on @SHELF" the book is the object and the shelf the place.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass

from his.acts import Item
from his.frames import Location, Phrase, Reading
from his.kb_protocol import LanguageKB
from his.lexicon import Lexicon, Thing, normalise, robot_facts
from ontology.errors import BahisError

_POINTING = re.compile(r"@([^\W\d][\w\-]*)")


class GestureConfigError(BahisError, ValueError):
    """A gesture fusion parameter is out of range."""


@dataclass(frozen=True)
class GestureConfig:
    """How much a pointing gesture is trusted.

    Attributes:
        pointed_weight: share of the pointed object itself; the rest goes to its neighbours.
        speech_weight: share of the spoken description when it contradicts the gesture.
        destination_weight: share of the destination reading when a move command is combined
            with pointing at furniture and nothing says whether it is the destination.
        max_neighbours: neighbours of a pointed object considered.
    """

    pointed_weight: float = 0.8
    speech_weight: float = 0.6
    destination_weight: float = 0.7
    max_neighbours: int = 4

    def __post_init__(self) -> None:
        for name in ("pointed_weight", "speech_weight", "destination_weight"):
            value = getattr(self, name)
            if not 0.0 < value <= 1.0:
                raise GestureConfigError(f"GestureConfig.{name} must be in (0, 1], got {value!r}")
        if self.max_neighbours < 0:
            raise GestureConfigError(f"GestureConfig.max_neighbours must be >= 0, got "
                                     f"{self.max_neighbours!r}")


def extract_pointing(text: str) -> tuple[str, tuple[str, ...]]:
    """Split a chat line into its words and its ``@ID`` pointing gestures.

    >>> extract_pointing("bring me that @RED_BOOK please")
    ('bring me that  please', ('RED_BOOK',))
    """
    ids = tuple(_POINTING.findall(text))
    return (_POINTING.sub("", text) if ids else text), ids


def locate_pointing(text: str) -> tuple[str, tuple[tuple[str, int], ...]]:
    """Like `extract_pointing`, with the position of each gesture: the number of words
    before it, so that "put @RED_BOOK on @SHELF" puts the book on the shelf.

    >>> locate_pointing("put @RED_BOOK on @SHELF")
    ('put  on ', (('RED_BOOK', 1), ('SHELF', 2)))
    """
    found = []
    for match in _POINTING.finditer(text):
        before = _POINTING.sub("", text[: match.start()])
        found.append((match.group(1), len(normalise(before))))
    return (_POINTING.sub("", text) if found else text), tuple(found)


class GestureFusion:
    """Applies the fusion rules to parser readings (see the module docstring)."""

    def __init__(
        self,
        lexicon: Lexicon,
        kb: LanguageKB | None = None,
        config: GestureConfig | None = None,
        destination_tasks: Iterable[str] = ("MoveTask",),
    ) -> None:
        self.lexicon = lexicon
        self.kb = kb
        self.config = config or GestureConfig()
        self.destination_tasks = frozenset(destination_tasks)

    def fuse(
        self, reading: Reading, pointed: str, position: int | None = None
    ) -> list[tuple[Reading, float]]:
        """The readings (with relative weights) of speech plus a gesture at ``pointed``.

        Args:
            reading: what the words say.
            pointed: the individual pointed at; an unknown id leaves the reading unchanged
                (a gesture at nothing adds nothing).
            position: how many words came before the gesture (None: unknown); a phrase
                waiting for a landmark takes only a gesture made after its first word.
        """
        name = self.lexicon.individual(pointed)
        if name is None:
            return [(reading, 1.0)]
        thing = self.lexicon.things[name]
        waiting = self._refine_landmark(reading, thing, position)
        if waiting is not None:
            return [(waiting, 1.0)]
        if thing.landmark and not thing.movable:
            return self._at_landmark(reading, thing)
        if thing.movable:
            return self._at_object(reading, thing)
        return [(reading, 1.0)]

    def identify(self, name: str) -> list[Item]:
        """The static description of an individual that goes with its ``object`` item: its
        class and attribute values (``type=Book``, ``hasColor=red``), which everyone shares,
        so that partitions described by type and colour stay consistent with the gesture."""
        thing = self.lexicon.things[name]
        items = [] if thing.cls in self.lexicon.generic_classes else [Item("type", thing.cls)]
        for attribute, values in sorted(thing.attributes.items()):
            items += [Item(attribute, value) for value in values]
        return items

    # rules ------------------------------------------------------------------------------------
    def _refine_landmark(
        self, reading: Reading, thing: Thing, position: int | None
    ) -> Reading | None:
        """Rule 1: a location phrase waiting for this landmark, or naming its class."""
        for i, loc in enumerate(reading.locations):
            phrase = loc.landmark
            if position is not None and position <= loc.start:  # made before the phrase
                continue
            fits_class = bool(phrase.heads) and phrase.heads[-1].value in thing.classes
            if phrase.pointed is None and (phrase.is_open() or phrase.deictic or fits_class):
                fused = reading.copy()
                fused.locations[i].landmark = Phrase(pointed=thing.name)
                return fused
        dest = reading.destination
        after = position is None or position > reading.destination_start
        if dest is not None and after and dest.pointed is None and thing.landmark and (
            dest.is_open() or dest.deictic or (dest.heads and dest.heads[-1].value in thing.classes)
        ):
            fused = reading.copy()
            fused.destination = Phrase(pointed=thing.name)
            return fused
        return None

    def _at_landmark(self, reading: Reading, thing: Thing) -> list[tuple[Reading, float]]:
        """Rule 2: pointing at furniture, a container or a room."""
        moving = bool(self.destination_tasks.intersection(reading.tasks))
        if reading.place or (moving and reading.destination is None and not reading.to_speaker):
            as_destination = reading.copy()
            as_destination.destination = Phrase(pointed=thing.name)
            if reading.place:
                return [(as_destination, 1.0)]
            as_location = reading.copy()
            as_location.locations.append(Location((), Phrase(pointed=thing.name)))
            identified = any(not negated for _, negated in reading.individuals)
            w = 1.0 if identified else self.config.destination_weight
            return [(as_destination, w), (as_location, 1.0 - w)] if w < 1 else [(as_destination, 1)]
        fused = reading.copy()
        fused.locations.append(Location((), Phrase(pointed=thing.name)))
        return [(fused, 1.0)]

    def _at_object(self, reading: Reading, thing: Thing) -> list[tuple[Reading, float]]:
        """Rule 3: pointing at an object (or, imprecisely, at one next to it)."""
        cfg = self.config
        candidates = [(thing.name, cfg.pointed_weight)]
        neighbours = self._neighbours(thing.name)
        if neighbours:
            share = (1.0 - cfg.pointed_weight) / len(neighbours)
            candidates += [(n, share) for n in neighbours]
        else:
            candidates = [(thing.name, 1.0)]
        if reading.describes_object() and not reading.deictic_negated:
            fitting = [(n, w) for n, w in candidates if self._fits(reading, n)]
            if not fitting:  # speech or gesture: the gesture's reading drops the words' object
                pointed = self._with_object(reading, thing.name, negated=False, replace=True)
                return [(reading, cfg.speech_weight), (pointed, 1.0 - cfg.speech_weight)]
            candidates = fitting
        if reading.deictic_negated:  # "not that one": only the pointed object is ruled out
            return [(self._with_object(reading, thing.name, negated=True), 1.0)]
        return [(self._with_object(reading, n, negated=False), w) for n, w in candidates]

    # helpers ----------------------------------------------------------------------------------
    def _neighbours(self, name: str) -> list[str]:
        proximity = set(self.lexicon.proximity_relations)
        found = []
        for relation, other in robot_facts(self.kb, name):
            thing = self.lexicon.things.get(other)
            if relation in proximity and thing is not None and thing.movable and other != name:
                if other not in found:
                    found.append(other)
        return sorted(found)[: self.config.max_neighbours]

    def _fits(self, reading: Reading, name: str) -> bool:
        thing = self.lexicon.things[name]
        for cls, negated in reading.types:
            if cls not in self.lexicon.generic_classes and (cls in thing.classes) == negated:
                return False
        for attribute, value, negated in reading.values:
            if (value in thing.attributes.get(attribute, ())) == negated:
                return False
        return all((ind == name) != negated for ind, negated in reading.individuals)

    def _with_object(self, reading: Reading, name: str, negated: bool,
                     replace: bool = False) -> Reading:
        """The reading with the pointed object named (``object=ID``, or ``object!=ID`` for
        "not that one"); ``replace`` drops the spoken description of the object."""
        fused = reading.copy()
        if replace:
            fused.types, fused.values, fused.individuals = [], [], []
        fused.deictic = False
        fused.deictic_negated = False
        fused.individuals = [(i, n) for i, n in fused.individuals if i != name]
        fused.individuals.append((name, negated))
        return fused
