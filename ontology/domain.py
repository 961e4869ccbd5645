"""The validated, read-only view of a domain ontology that the rest of bahis works from.

`ontology.load_domain` builds a `Domain` from OWL/Turtle files; the knowledge base, the
geometric reasoner and the dialogue manager read object types, attributes, relations and words
from it and never from code, so a new ontology plugs in without edits.
Names are the local names of IRIs (``Book``, ``hasColor``, ``BROWN_BOOK``).
"""

from __future__ import annotations

import enum
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from rdflib import Graph, URIRef

from ontology.errors import UnknownNameError

if TYPE_CHECKING:  # ontology.rules reads the schema, which builds on this module
    from ontology.rules.model import Rule


class Kind(enum.Enum):
    """The core categories a domain class can fall under (several at once are allowed)."""

    MOVABLE = "MovableObject"
    FURNITURE = "Furniture"
    SUPPORT = "Support"
    CONTAINER = "Container"
    ROOM = "Room"
    HUMAN = "Human"
    ROBOT = "Robot"


@dataclass(frozen=True)
class Words:
    """What a person may say for a term: the label the robot says, other words it understands."""

    label: str
    synonyms: tuple[str, ...] = ()

    def all(self) -> tuple[str, ...]:
        """The label first, then the synonyms."""
        return (self.label, *self.synonyms)


@dataclass(frozen=True)
class DomainClass:
    """A class under one of the core categories (an object type, a kind of furniture, a room)."""

    iri: URIRef
    name: str
    words: Words
    kinds: frozenset[Kind]
    ancestors: frozenset[URIRef] = frozenset()


@dataclass(frozen=True)
class AttributeValue:
    """One value of a static attribute (``red`` for colour), an individual of the range class."""

    iri: URIRef
    name: str
    words: Words


@dataclass(frozen=True)
class Attribute:
    """A static attribute (sub-property of ``bahis:staticAttribute``) and its values."""

    iri: URIRef
    name: str
    words: Words
    range: URIRef
    values: tuple[AttributeValue, ...]
    functional: bool = True

    def value(self, name_or_word: str) -> AttributeValue:
        """The value with that local name or word (case-insensitive)."""
        key = name_or_word.strip().lower()
        for value in self.values:
            if value.name.lower() == key or key in (w.lower() for w in value.words.all()):
                return value
        raise UnknownNameError(f"value of {self.name}", name_or_word, [v.name for v in self.values])


@dataclass(frozen=True)
class Relation:
    """A dynamic relation: spatial (``isOn``…, beliefs may diverge on it) or perception."""

    iri: URIRef
    name: str
    words: Words
    functional: bool = False
    symmetric: bool = False
    spatial: bool = True
    parents: frozenset[URIRef] = frozenset()
    landmarks: frozenset[URIRef] = frozenset()
    """Classes of the landmarks it applies to (``bahis:landmarkClass``): how a word shared by
    several relations ("from") is resolved — isIn for a container or a room, isOn for a support."""


@dataclass(frozen=True)
class DomainIndividual:
    """An individual declared in the ontology itself (with its types and static attributes)."""

    iri: URIRef
    name: str
    classes: tuple[str, ...]
    attributes: Mapping[str, str] = field(default_factory=dict)
    words: Words | None = None


@dataclass(frozen=True, eq=False)
class Domain:
    """Everything bahis knows about a domain before any scenario is played.

    ``graph`` holds the ontology triples (core, alignment and domain files) that go into the
    knowledge base's static graph.
    """

    namespace: str
    sources: tuple[Path, ...]
    graph: Graph
    classes: Mapping[str, DomainClass]
    attributes: Mapping[str, Attribute]
    relations: Mapping[str, Relation]
    individuals: Mapping[str, DomainIndividual]
    tasks: Mapping[str, DomainClass] = field(default_factory=dict)
    """The commands a person may give (subclasses of ``bahis:Task``: ``BringTask``, ``MoveTask``
    …) with their words, so that no verb is written in code."""
    rules: tuple[Rule, ...] = ()
    """The SWRL rules the ontologies state (`ontology.rules.swrl`). With the OWL 2 RL axioms of
    ``graph`` (`ontology.rules.owl`, compiled by the knowledge base) they are what follows from
    facts in every agent's graph."""

    def iri(self, name: str) -> URIRef:
        """The IRI of a local name in the domain namespace (no check that it exists)."""
        return URIRef(self.namespace + name)

    def cls(self, name: str) -> DomainClass:
        """A class by local name or word, case-insensitive; unknown names raise with a hint."""
        if name in self.classes:
            return self.classes[name]
        key = name.strip().lower()
        for candidate in self.classes.values():
            if candidate.name.lower() == key or key in (w.lower() for w in candidate.words.all()):
                return candidate
        raise UnknownNameError("class", name, self.classes)

    def attribute(self, name: str) -> Attribute:
        """A static attribute by local name (``hasColor``) or word (``colour``)."""
        if name in self.attributes:
            return self.attributes[name]
        key = name.strip().lower()
        for candidate in self.attributes.values():
            if candidate.name.lower() == key or key in (w.lower() for w in candidate.words.all()):
                return candidate
        raise UnknownNameError("attribute", name, self.attributes)

    def relation(self, name: str) -> Relation:
        """A dynamic relation by local name (``isOn``)."""
        try:
            return self.relations[name]
        except KeyError:
            raise UnknownNameError("relation", name, self.relations) from None

    def task(self, name: str) -> DomainClass:
        """A task by local name (``BringTask``) or word (``bring``, ``fetch``), case-insensitive."""
        if name in self.tasks:
            return self.tasks[name]
        key = name.strip().lower()
        for candidate in self.tasks.values():
            if candidate.name.lower() == key or key in (w.lower() for w in candidate.words.all()):
                return candidate
        raise UnknownNameError("task", name, self.tasks)

    def classes_of(self, kind: Kind) -> list[DomainClass]:
        """Every class that falls under a core category, in a stable order."""
        return sorted((c for c in self.classes.values() if kind in c.kinds), key=lambda c: c.name)

    def is_a(self, class_name: str, kind: Kind) -> bool:
        """Whether a class falls under a core category."""
        return kind in self.cls(class_name).kinds

    def is_subclass(self, class_name: str, ancestor_name: str) -> bool:
        """Whether ``class_name`` is ``ancestor_name`` or one of its subclasses."""
        cls, ancestor = self.cls(class_name), self.cls(ancestor_name)
        return cls.iri == ancestor.iri or ancestor.iri in cls.ancestors

    @property
    def spatial_relations(self) -> list[Relation]:
        """The relations beliefs may diverge on."""
        return [r for r in self.relations.values() if r.spatial]
