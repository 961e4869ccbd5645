"""The knowledge base's errors, in the framework's one hierarchy.

`UnknownNameError` (from `ontology.errors`) is re-exported because most misuse of the KB is a
misspelt individual, agent, relation or store name, and callers should not need to know which
package defined it.
"""

from __future__ import annotations

from ontology.errors import BahisError, UnknownNameError


class KnowledgeBaseError(BahisError, ValueError):
    """Misuse of the knowledge base or unreadable data: a bad identifier, a conflicting
    declaration, a malformed SPARQL query, a corrupt dataset file. The message is one line."""


class StoreConflict(KnowledgeBaseError):
    """A write to a shared store did not happen because another process wrote first.

    The knowledge base catches it, brings its mirror up to date and runs the write again on
    the fresh state (`kb.knowledge_base`); a caller only sees it when the store keeps changing
    under every attempt."""


__all__ = ["KnowledgeBaseError", "StoreConflict", "UnknownNameError"]
