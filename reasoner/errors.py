"""Errors of the geometric reasoner.

A scene that cannot be built (a door on no wall, a container flag on a solid, an unknown body)
is a user's mistake in a scenario, so it is a `BahisError` the command line reports in one line.
"""

from __future__ import annotations

from ontology.errors import BahisError


class ReasonerError(BahisError, ValueError):
    """The scene description or a reasoner call is inconsistent (one line, names the field)."""
