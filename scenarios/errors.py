"""Errors of scenario files, located to the file, line and field a person has to edit.

Scenario files are written by hand, so every problem names where it is in the form editors and
terminals understand, ``FILE:LINE: field.path: message``:

    flat.yaml:42: objects[3].on: unknown furniture 'BEDSIDE_TABEL' (did you mean BEDSIDE_TABLE?)

Validation collects every `Problem` of a file at once (`bahis validate` lists them all);
loading raises a `ScenarioError` carrying the first one as its message and all of them in
``problems``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from ontology.errors import BahisError


@dataclass(frozen=True)
class Problem:
    """One thing wrong in a scenario file.

    Attributes:
        file: the file as the user named it (short: ``flat.yaml``, ``scenarios/x.yaml``).
        line: 1-based line of the offending key or value; None for the file as a whole
            (missing, unreadable).
        field: the path of the offending field, e.g. ``objects[3].on`` (indices from 0);
            empty for the whole document.
        message: what is wrong, what was expected, and a suggestion when one is close.
    """

    file: str
    line: int | None
    field: str
    message: str

    def __str__(self) -> str:
        where = f"{self.file}:{self.line}" if self.line is not None else self.file
        if self.field:
            return f"{where}: {self.field}: {self.message}"
        return f"{where}: {self.message}"


class ScenarioError(BahisError, ValueError):
    """A scenario file that cannot be loaded (or played); the message is the first problem, in
    one line. It may also be raised with a ready message (``ScenarioError("flat.yaml:61: ...")``).

    Attributes:
        problem: the first problem (in file order).
        problems: every problem found in the file, the first included.
    """

    def __init__(self, problem: Problem | str, problems: Sequence[Problem] = ()) -> None:
        message = str(problem)
        if isinstance(problem, str):  # an already located one-line message
            problem = Problem("", None, "", problem)
        self.problem = problem
        self.problems = tuple(problems) or (problem,)
        super().__init__(message)

    @property
    def file(self) -> str:
        """The file as the user named it."""
        return self.problem.file

    @property
    def line(self) -> int | None:
        """The 1-based line of the first problem (None for the whole file)."""
        return self.problem.line

    @property
    def field(self) -> str:
        """The field path of the first problem."""
        return self.problem.field


__all__ = ["Problem", "ScenarioError"]
