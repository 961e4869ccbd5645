"""What the dialogue manager needs from a knowledge base: the typed seam between `his` and `kb`.

The manager sees the world only through the knowledge base, so that the same code
runs on the simulated flat and on a robot whose KB is fed by real perception. These protocols
name exactly the part of `kb.KnowledgeBase` it reads and writes, in two layers:

- `LanguageKB`, what the language side reads (`his.lexicon`, `his.parser`, `his.gesture`,
  `his.generator`, `his.taskmodel`): the individuals with their class, static attributes and
  words, the agents, and the robot's facts about one thing ("the kitchen table" is the table
  in the kitchen);
- `DialogueKB`, what the dialogue manager itself adds (`his.manager`, `his.matching`): every
  fact of a view, matching a description in one view or in the robot's and the user's at
  once (the d-status), what a user holds beliefs about, whether a graph changed since it was
  read, and telling her what the robot knows.

They are structural: `kb.KnowledgeBase` satisfies them without inheriting from them (mypy
checks it below), and so can any other store of beliefs, a test double or a KB on another
robot. Names in and out are local names (``"BROWN_BOOK"``, ``"isOn"``); an agent of None is
the robot.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence, Set
from typing import TYPE_CHECKING, Protocol, runtime_checkable

from kb import Description, Fact, MatchSide, Revision
from ontology.domain import Kind, Words


@runtime_checkable
class LanguageKB(Protocol):
    """The individuals and the robot's facts the parser and the generator put into words."""

    @property
    def robot(self) -> str:
        """The robot's id; a `ontology.errors.BahisError` when the KB has no robot."""
        ...

    @property
    def humans(self) -> tuple[str, ...]:
        """The humans' ids (a destination that is one of them is "you", not a place)."""
        ...

    def individuals(self, kind: Kind | None = None) -> list[str]:
        """Sorted names of the things of a core category (None: every thing, no agents)."""
        ...

    def class_of(self, name: str) -> str:
        """The most specific class of an individual (``"Book"``)."""
        ...

    def attributes_of(self, name: str) -> Mapping[str, str | tuple[str, ...]]:
        """Its static attributes: one value, or the sorted values of a non-functional one."""
        ...

    def words_of(self, name: str) -> Words | None:
        """Its own words, or None when it is named by its class and attributes."""
        ...

    def facts_about(self, agent: str | None, subject: str) -> list[tuple[str, str]]:
        """``[(relation, object)]`` that ``agent`` (None: the robot) holds about ``subject``;
        a `ontology.errors.BahisError` for an unknown agent or subject."""
        ...


@runtime_checkable
class DialogueKB(LanguageKB, Protocol):
    """The knowledge base of one situated dialogue: matching, facts, divergence, telling."""

    def facts(self, agent: str | None = None) -> Mapping[str, Sequence[Fact]]:
        """Every dynamic fact of one agent's graph, keyed by the agent's id (the matcher reads
        a whole view at once: telling candidates apart needs the facts of many objects)."""
        ...

    def known_subjects(self, agent: str) -> Set[str]:
        """The things a human holds a belief about (a spatial fact or a withdrawal marker):
        an object she never perceived is no divergence."""
        ...

    def match(self, description: Description, agent: str | None = None) -> list[str]:
        """Sorted names of the things matching ``description`` in one agent's view."""
        ...

    def match_views(self, description: Description, agent: str) -> Mapping[str, MatchSide]:
        """Where ``description`` matches, by thing: only in the robot's view (``"robot"``),
        only in ``agent``'s (``"agent"``: she believes it there, the robot does not), or in
        both; one query across the two graphs (the d-status)."""
        ...

    def revision(self, agent: str | None = None) -> Revision:
        """Where an agent's graph stands: a digest of its spatial facts and withdrawal markers
        (equal digests, equal facts) and a count of the writes to it; costs no query, so the
        manager checks it before reading the graph again."""
        ...

    @property
    def declarations(self) -> int:
        """How many individuals and agents were declared so far (what was read of them holds
        while this is the same)."""
        ...

    def tell(
        self,
        agent: str,
        facts: Mapping[str, Iterable[tuple[str, str]]],
        step: int,
        cause: str = "",
    ) -> list[str]:
        """The robot told ``agent`` these facts (she accepted them): her graph now holds them,
        with provenance "told"; returns the subjects whose facts changed."""
        ...


if TYPE_CHECKING:  # mypy checks here that the knowledge base satisfies the protocol
    from kb import KnowledgeBase

    _KB_IS_A_DIALOGUE_KB: type[DialogueKB] = KnowledgeBase
