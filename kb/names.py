"""The individuals and agents a knowledge base knows, by name.

Every name a caller passes (an individual, an agent, a landmark) is resolved here to a known
entry before anything reaches a query: an unknown or misspelt name raises `UnknownNameError`
with a suggestion, so a typo never becomes a new individual or a new agent graph (a
pitfall of KnowledgeCore), and nothing raw is ever pasted into SPARQL.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from typing import overload

from rdflib import URIRef

from kb.errors import KnowledgeBaseError, UnknownNameError
from ontology.domain import DomainClass, Kind, Words

# A safe local name: letters, digits, '_', '-', '.', not starting with a digit-free symbol
# that SPARQL or Turtle would read specially (scenario ids look like BROWN_BOOK, BOOK_1).
_IDENTIFIER = re.compile(r"^[A-Za-z_][A-Za-z0-9_\-.]*(?<!\.)$")

HUMAN = "human"
ROBOT = "robot"


def check_identifier(name: object, what: str) -> str:
    """``name`` when it is a safe local name; a one-line KnowledgeBaseError otherwise."""
    if not isinstance(name, str) or not _IDENTIFIER.match(name):
        raise KnowledgeBaseError(
            f"invalid {what} id {name!r}: use letters, digits, '_', '-' and '.' "
            "(starting with a letter or '_')"
        )
    return name


def local_name(iri: str) -> str:
    """The part of an IRI after its last ``#``, ``/`` or ``:``."""
    for sep in ("#", "/", ":"):
        if sep in iri:
            return iri.rsplit(sep, 1)[1]
    return iri


@dataclass
class Individual:
    """What the static graph says about one individual (or agent), mirrored for fast lookups.

    Attributes:
        name: the local name (the scenario id).
        iri: its IRI.
        cls: its most specific class.
        attributes: attribute name -> value names (one value for functional attributes).
        words: its own words (scenario ``label:``), or None when it is named by its class.
        agent: ``"human"``, ``"robot"`` or None for things.
    """

    name: str
    iri: URIRef
    cls: DomainClass
    attributes: dict[str, tuple[str, ...]] = field(default_factory=dict)
    words: Words | None = None
    agent: str | None = None


class Names:
    """Name -> `Individual`, and IRI -> name for turning query results back into names."""

    def __init__(self) -> None:
        self._by_name: dict[str, Individual] = {}
        self._by_iri: dict[str, str] = {}
        self._by_upper: dict[str, str] = {}
        self._agents: dict[str, dict[str, Individual]] = {}  # kind -> name -> entry
        self.agent_version = 0
        """Counts the changes of the agents (for caches of what depends on them)."""

    def __contains__(self, name: object) -> bool:
        return name in self._by_name

    def __iter__(self) -> Iterator[Individual]:
        return iter(self._by_name.values())

    def add(self, individual: Individual) -> None:
        """Adds or replaces an entry."""
        before = self._by_name.get(individual.name)
        if before is not None and before.agent is not None:
            self._agents[before.agent].pop(before.name, None)
            self.agent_version += 1
        if individual.agent is not None:
            self._agents.setdefault(individual.agent, {})[individual.name] = individual
            self.agent_version += 1
        self._by_name[individual.name] = individual
        self._by_iri[str(individual.iri)] = individual.name
        self._by_upper.setdefault(individual.name.upper(), individual.name)

    def restore(self, name: str, previous: Individual | None) -> None:
        """Puts back the entry a thing had before `add` replaced it (None: it had none), when
        the write that declared it failed. Things only: agents are never restored."""
        entry = self._by_name.pop(name, None)
        if entry is not None and self._by_iri.get(str(entry.iri)) == name:
            del self._by_iri[str(entry.iri)]
        if self._by_upper.get(name.upper()) == name:
            del self._by_upper[name.upper()]
        if previous is not None:
            self.add(previous)

    def get(self, name: str) -> Individual | None:
        """The entry of exactly this name, or None."""
        return self._by_name.get(name) if isinstance(name, str) else None

    def resolve(
        self, name: object, what: str = "individual", agent: str | None = "any"
    ) -> Individual:
        """The entry a caller means by ``name``: exact, else case-insensitive.

        Args:
            name: what the caller wrote.
            what: how to call it in the error message.
            agent: ``"any"`` for every entry, None for things only, ``"human"`` or
                ``"robot"`` for that kind of agent only.

        Raises:
            UnknownNameError: nothing of that kind has this name (with a suggestion).
        """
        entry = None
        if isinstance(name, str):
            entry = self._by_name.get(name)
            if entry is None:
                exact = self._by_upper.get(name.upper())
                entry = self._by_name.get(exact) if exact else None
        if entry is not None and (agent == "any" or entry.agent == agent):
            return entry
        known = [e.name for e in self._by_name.values() if agent == "any" or e.agent == agent]
        raise UnknownNameError(what, str(name), known)

    @overload
    def name_of(self, iri: str) -> str: ...

    @overload
    def name_of(self, iri: None) -> None: ...

    def name_of(self, iri: str | None) -> str | None:
        """The name of an IRI from a query result (its local name when it is not ours)."""
        if iri is None:
            return None
        return self._by_iri.get(iri) or local_name(iri)

    def iris(self, names: Iterable[str]) -> list[URIRef]:
        """IRIs of already resolved names."""
        return [self._by_name[n].iri for n in names]

    def agents(self, kind: str) -> list[Individual]:
        """Agents of one kind, sorted by name."""
        found = self._agents.get(kind)
        return sorted(found.values(), key=lambda e: e.name) if found else []

    def of_kind(self, kind: Kind | None) -> list[str]:
        """Sorted names of things (agents only when ``kind`` is HUMAN/ROBOT) of a category."""
        if kind is None:
            return sorted(e.name for e in self._by_name.values() if e.agent is None)
        return sorted(e.name for e in self._by_name.values() if kind in e.cls.kinds)
