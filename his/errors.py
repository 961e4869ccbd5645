"""The dialogue manager's errors, in the framework's one hierarchy.

Misuse of the dialogue manager (a policy that answers with an action it was not offered, a
turn after the dialogue ended, a domain whose slot names collide with the manager's own) is a
`DialogueError`. What a *user* says never raises: garbage becomes the ``null()`` act.
`UnknownNameError` (from `ontology.errors`) is re-exported because an unknown policy name or
user id is a misspelt name like any other, with a did-you-mean suggestion.
"""

from __future__ import annotations

from ontology.errors import BahisError, UnknownNameError


class DialogueError(BahisError, ValueError):
    """Misuse of the dialogue manager or of a policy; the message is one line."""


class PolicyError(DialogueError):
    """A policy broke its contract (an inadmissible action) or cannot be built as asked."""


__all__ = ["DialogueError", "PolicyError", "UnknownNameError"]
