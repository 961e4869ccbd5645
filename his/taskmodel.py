"""The task model: which slots a user goal has and which values each slot takes.

Everything comes from the `Domain` and the knowledge base, nothing from code, so a new
ontology plugs in unchanged (docs/ontology.md):

- ``task``: the commands, the subclasses of ``bahis:Task`` (``BringTask``, ``MoveTask`` and any
  domain specialisation of them). What a command *does* is the core vocabulary's business: a
  task under ``bahis:BringTask`` brings the object to the user, one under ``bahis:MoveTask``
  moves it to a destination. A task under neither is ignored (the robot could not execute it).
- ``type``: the object classes (``Kind.MOVABLE``, the core ``MovableObject`` itself left out).
- one slot per static attribute (``hasColor``, ``hasMaterial``), its values the attribute's.
- one slot per spatial relation (``isOn``, ``isIn``, ``isNextTo``), its values the landmarks:
  individuals of the relation's ``bahis:landmarkClass`` classes (any non-agent individual when
  it declares none). A landmark class name (``Table``: "on a table") is accepted too, because
  `kb.match` matches any instance of it.
- ``to``: the destination of a move (supports and containers).
- ``object``: the identity of the object. HIS's restaurant systems had ``name``; here it is what
  an offer, a pointing gesture or a divergent-belief statement names, and what `execute` needs.
  Type and attributes are static and shared by everyone, location is a belief and may be false:
  once the identity is fixed, a partition matches that individual whatever location the user
  first gave (see his/matching.py).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from functools import cached_property
from types import MappingProxyType
from typing import Literal

from his.errors import DialogueError
from his.kb_protocol import LanguageKB
from ontology.domain import Domain, Kind
from ontology.vocabulary import BAHIS

SlotKind = Literal["task", "type", "attribute", "relation", "destination", "object"]

TASK = "task"
TYPE = "type"
DESTINATION = "to"
OBJECT = "object"
RESERVED = (TASK, TYPE, DESTINATION, OBJECT)

ACTIONS = {BAHIS.BringTask: "bring", BAHIS.MoveTask: "move"}
"""What the core commands do; a domain task inherits the action of its core ancestor."""


@dataclass(frozen=True)
class Slot:
    """One slot of the user goal.

    Attributes:
        name: the slot name used in dialogue acts (``hasColor``).
        kind: what the slot describes.
        values: the values a user or the system may give it, sorted.
        functional: at most one value at a time (false for ``isIn``: an object is in its box
            and in its room).
        classes: class names also accepted as values (landmark classes of a relation).
    """

    name: str
    kind: SlotKind
    values: tuple[str, ...]
    functional: bool = True
    classes: frozenset[str] = frozenset()

    def accepts(self, value: str) -> bool:
        """Whether ``value`` is a value of this slot (an individual, a class or a name)."""
        return value in self.value_set or value in self.classes

    @cached_property
    def value_set(self) -> frozenset[str]:
        """The values as a set (built once)."""
        return frozenset(self.values)

    @property
    def size(self) -> int:
        """How many values the slot has (at least 1), for the uniform part of the prior."""
        return max(1, len(self.values))


class TaskModel:
    """The slots of a user goal for one domain and one knowledge base.

    Build it with `TaskModel.from_kb`; it is read-only afterwards. ``root_type`` names the
    core class of movable objects (what "any object" matches).
    """

    def __init__(
        self,
        slots: Iterable[Slot],
        actions: Mapping[str, str],
        objects: Iterable[str],
        class_ancestors: Mapping[str, frozenset[str]],
        root_type: str | None = None,
    ) -> None:
        ordered = list(slots)
        names = [s.name for s in ordered]
        duplicates = sorted({n for n in names if names.count(n) > 1})
        if duplicates:
            raise DialogueError(
                f"task model: slot name(s) {', '.join(duplicates)} used twice (an attribute or "
                f"relation named like one of the manager's slots {', '.join(RESERVED)}?)"
            )
        self.slots: Mapping[str, Slot] = MappingProxyType({s.name: s for s in ordered})
        self.actions: Mapping[str, str] = MappingProxyType(dict(actions))
        self.objects: tuple[str, ...] = tuple(sorted(objects))
        self._ancestors = MappingProxyType(dict(class_ancestors))
        self.root_type = root_type

    @classmethod
    def from_kb(cls, kb: LanguageKB, domain: Domain) -> TaskModel:
        """The task model of a domain, with the individuals the knowledge base holds.

        Args:
            kb: the knowledge base (its individuals give the objects and landmarks).
            domain: the `Domain` it was built from (classes, attributes, relations, tasks).
        """
        actions: dict[str, str] = {}
        for name, task in sorted(domain.tasks.items()):
            for core, action in ACTIONS.items():
                if task.iri == core or core in task.ancestors:
                    actions[name] = action
                    break
        if not actions:
            raise DialogueError(
                "task model: the domain has no task under bahis:BringTask or bahis:MoveTask "
                "(is the core vocabulary loaded?)"
            )
        by_iri = {c.iri: c for c in domain.classes.values()}
        ancestors = {
            c.name: frozenset(by_iri[a].name for a in c.ancestors if a in by_iri) | {c.name}
            for c in domain.classes.values()
        }
        movable_types = sorted(
            c.name for c in domain.classes_of(Kind.MOVABLE) if c.iri != BAHIS.MovableObject
        )
        objects = sorted(kb.individuals(Kind.MOVABLE))
        places = set()
        for kind in (Kind.FURNITURE, Kind.SUPPORT, Kind.CONTAINER, Kind.ROOM):
            places.update(kb.individuals(kind))
        class_of = {n: kb.class_of(n) for n in sorted(places | set(objects))}

        slots = [
            Slot(TASK, "task", tuple(sorted(actions))),
            Slot(TYPE, "type", tuple(movable_types)),
        ]
        for attribute in sorted(domain.attributes.values(), key=lambda a: a.name):
            slots.append(
                Slot(
                    attribute.name,
                    "attribute",
                    tuple(v.name for v in attribute.values),
                    functional=attribute.functional,
                )
            )
        for relation in sorted(domain.spatial_relations, key=lambda r: r.name):
            if relation.landmarks:
                landmark_classes = {
                    c.name
                    for c in domain.classes.values()
                    if c.iri in relation.landmarks or c.ancestors & relation.landmarks
                }
                values = sorted(n for n in places if class_of.get(n) in landmark_classes)
            else:
                landmark_classes = {
                    c.name for c in domain.classes.values()
                    if c.kinds & {Kind.FURNITURE, Kind.SUPPORT, Kind.CONTAINER, Kind.ROOM}
                }
                values = sorted(places | set(objects))
            slots.append(
                Slot(
                    relation.name,
                    "relation",
                    tuple(values),
                    functional=relation.functional,
                    classes=frozenset(landmark_classes),
                )
            )
        destinations = {
            n for n in places
            if class_of.get(n) in domain.classes
            and domain.classes[class_of[n]].kinds & {Kind.SUPPORT, Kind.CONTAINER}
        }
        slots.append(Slot(DESTINATION, "destination", tuple(sorted(destinations))))
        slots.append(Slot(OBJECT, "object", tuple(objects)))
        root = next(
            (c.name for c in domain.classes.values() if c.iri == BAHIS.MovableObject), None
        )
        return cls(slots, actions, objects, ancestors, root)

    # ------------------------------------------------------------------ queries
    def slot(self, name: str) -> Slot | None:
        """The slot of that name, or None (an act may carry slots the model does not know)."""
        return self.slots.get(name)

    def of_kind(self, *kinds: SlotKind) -> tuple[Slot, ...]:
        """The slots of these kinds, in model order."""
        return tuple(s for s in self.slots.values() if s.kind in kinds)

    @property
    def description_slots(self) -> tuple[Slot, ...]:
        """The slots that describe the object: type, attributes, relations."""
        return self.of_kind("type", "attribute", "relation")

    def accepts(self, slot: str, value: str) -> bool:
        """Whether ``slot=value`` is meaningful in this model."""
        found = self.slots.get(slot)
        return found is not None and found.accepts(value)

    def action(self, task: str) -> str | None:
        """``"bring"`` or ``"move"`` for a task name, None for an unknown one."""
        return self.actions.get(task)

    def needs_destination(self, task: str) -> bool:
        """Whether a command of this task needs the ``to`` slot (a move does, a bring does not:
        it goes to the user)."""
        return self.actions.get(task) == "move"

    def is_subclass(self, class_name: str, ancestor: str) -> bool:
        """Whether a class is ``ancestor`` or one of its subclasses (names of the domain)."""
        return ancestor in self._ancestors.get(class_name, frozenset({class_name}))
