"""Configuration of a knowledge base: which store, and where it lives."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class KBConfig:
    """How a `KnowledgeBase` stores its dataset.

    Like a scikit-learn estimator's parameters, the fields are only stored here and validated
    when the knowledge base opens the store, so a config can be built, compared and serialised
    freely.

    Attributes:
        store: a name of `kb.stores.STORES`: ``"oxigraph"`` (the default: on the benchmark of
            ``benchmarks/bench_kb.py`` it answers the full divergence query 100-300x and the
            matching queries 4-20x faster than rdflib) or ``"memory"`` (rdflib's
            pure-Python memory store).
        path: a directory for an on-disk Oxigraph store (persistent; reopening it restores
            the knowledge base); None keeps everything in memory.
    """

    store: str = "oxigraph"
    path: Path | None = None
