"""The small value types the knowledge base hands out: facts and belief bookkeeping."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Literal, NamedTuple

How = Literal["perceived", "told", "injected", "withdrawn"]
"""Why a human's belief changed: she saw it, the robot told her, the scenario injected it, or
she saw that the thing is not where she believed (her belief became unknown)."""


class Declaration(NamedTuple):
    """One thing to declare with `KnowledgeBase.add_individuals`: the arguments of
    `KnowledgeBase.add_individual`.

    >>> Declaration("BROWN_BOOK", "Book", {"hasColor": "brown"})
    Declaration(name='BROWN_BOOK', cls='Book', attributes={'hasColor': 'brown'}, labels=())
    """

    name: str
    cls: str
    attributes: Mapping[str, str | Iterable[str]] | None = None
    labels: str | Iterable[str] = ()


class Revision(NamedTuple):
    """Where one agent's graph stands (`KnowledgeBase.revision`), for readers that keep what
    they read from it.

    Attributes:
        digest: a hash (128 bits, hex) of the graph's compared facts: its spatial facts and
            withdrawal markers. Equal digests mean equal such facts, whatever happened in
            between (a world reset gives the digest back), so a reader may key what it
            derived from them by the digest. Other facts (``sees``, ``reaches``) are not in it.
        writes: how many writes changed the graph since the knowledge base was opened; equal
            before and after a read means nothing was written meanwhile.
    """

    digest: str
    writes: int


class Fact(NamedTuple):
    """One dynamic fact ``(subject, relation, object)`` in local names.

    A tuple, so ``json.dumps`` writes it as the ``["RED_BOOK", "isOn", "KITCHEN_TABLE"]`` the
    ``facts --json`` shape asks for (docs/cli.md).
    """

    subject: str
    relation: str
    object: str


class Inference(NamedTuple):
    """One fact the rules derive in an agent's graph (`KnowledgeBase.inferences`), local names.

    Attributes:
        subject, relation, object: the fact (``relation`` the property's local name).
        rule: the rule's name (its label or IRI, ``FILE:LINE``, or the OWL axiom).
        step: the premises' time: the latest step at which one of them was asserted.
        premises: the rule and the facts it was derived from, as text.
        iri: the property's IRI.
    """

    subject: str
    relation: str
    object: str
    rule: str
    step: int
    premises: str
    iri: str

    def as_json(self) -> list[str]:
        """``[subject, relation, object, rule]``: a `Fact` with the rule as a fourth element
        (the ``facts --json`` shape of a derived fact)."""
        return [self.subject, self.relation, self.object, self.rule]


@dataclass(frozen=True)
class BeliefRecord:
    """Why and when one agent's belief about one subject is what it is (provenance).

    Answers "why does Alice believe the book is on the bedside table?": she perceived it at
    step 1 because of ``cause``; "why does she believe it is in her private zone?": it was
    ``inferred`` by ``rule`` from the premises named in ``cause``, which hold since ``step``.

    Attributes:
        agent, subject: whose belief, about what (local names).
        how: ``perceived``, ``told``, ``injected``, ``withdrawn`` or ``inferred``.
        step: when (for an inferred fact, the premises' time).
        cause: why (the event or dialogue turn; for an inferred fact, its premises).
        rule: the rule that derived it (inferred facts only).
        fact: ``(relation, object)`` derived (inferred facts only).
    """

    agent: str
    subject: str
    how: str
    step: int
    cause: str
    rule: str = ""
    fact: tuple[str, str] | None = None


@dataclass(frozen=True)
class BeliefChange:
    """Notification sent to `KnowledgeBase.subscribe` callbacks after a human's belief changed.

    The geometric reasoner uses it to move the human's believed pose of ``subject`` when she
    was told where it is.
    """

    agent: str
    subject: str
    how: How
    step: int
    cause: str = ""
