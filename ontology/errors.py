"""One error hierarchy for the whole framework.

Every error a user can cause (a malformed file, an unknown name, a corrupt policy) is a
`BahisError`; the command line catches exactly this class and prints its one-line message with
exit code 2. Subclasses also extend the built-in exception a caller would already catch
(`ValueError`, `KeyError`), as scikit-learn's `NotFittedError` does.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable


class BahisError(Exception):
    """Base class of every error caused by bad input or misuse."""


class OntologyError(BahisError, ValueError):
    """An ontology file is unreadable or violates the ontology conventions (docs/ontology.md)."""


class UnknownNameError(BahisError, KeyError):
    """A name (class, individual, agent, attribute value...) that the domain does not know."""

    def __init__(self, what: str, name: str, known: Iterable[str] = (), *,
                 list_known: bool = False) -> None:
        """``list_known`` appends every known name (for short lists: users, policies)."""
        self.what = what
        self.name = name
        known = list(known)
        message = f"unknown {what} {name!r}"
        suggestion = did_you_mean(name, known)
        if suggestion:
            message += f" (did you mean {suggestion}?)"
        if list_known and known:
            message += f"; choose from {', '.join(known)}"
        super().__init__(message)

    def __str__(self) -> str:  # KeyError would quote the whole message
        return str(self.args[0])


def did_you_mean(name: str, known: Iterable[str]) -> str | None:
    """The closest known name to a misspelt one, or None when nothing is close.

    >>> did_you_mean("BEDSIDE_TABEL", ["BEDSIDE_TABLE", "KITCHEN_TABLE"])
    'BEDSIDE_TABLE'
    """
    choices = list(known)
    by_upper = {c.upper(): c for c in choices}
    close = difflib.get_close_matches(name.upper(), list(by_upper), n=1, cutoff=0.6)
    return by_upper[close[0]] if close else None


class OntologyFileError(OntologyError):
    """An ontology file that cannot be read at all (missing, not RDF, a syntax error).

    Carries the file, the line (of a syntax error, else None) and the reason apart, so that
    validation can list it as a problem; the message is ``FILE:LINE: reason``.
    """

    def __init__(self, file: str, reason: str, line: int | None = None) -> None:
        self.file = file
        self.reason = reason
        self.line = line
        where = f"{file}:{line}" if line is not None else file
        super().__init__(f"{where}: {reason}")


class RuleError(OntologyError):
    """A rule that cannot be read: an unknown atom or builtin, a head variable the body does not
    bind, a property the ontology does not declare, a CONSTRUCT query that does not parse.

    The message is one line naming the file and the rule: ``FILE: rule LABEL: problem`` for a
    rule of an ontology, ``FILE:LINE: problem`` for a query of a rule file.
    """

    def __init__(self, file: str, rule: str | None, problem: str, line: int | None = None
                 ) -> None:
        self.file = file
        self.rule = rule
        self.problem = problem
        self.line = line
        where = f"{file}:{line}" if line is not None else file
        what = f" rule {rule}:" if rule else ""
        super().__init__(f"{where}:{what} {problem}")
