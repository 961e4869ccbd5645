"""The small value types the knowledge base hands out: facts and belief bookkeeping."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, NamedTuple

How = Literal["perceived", "told", "injected", "withdrawn"]
"""Why a human's belief changed: she saw it, the robot told her, the scenario injected it, or
she saw that the thing is not where she believed (her belief became unknown)."""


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


@dataclass(frozen=True)
class BeliefRecord:
    """Why and when one human's belief about one subject changed (provenance).

    Answers "why does Alice believe the book is on the bedside table?": she perceived it at
    step 1 because of ``cause``.
    """

    agent: str
    subject: str
    how: str
    step: int
    cause: str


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
