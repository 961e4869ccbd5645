"""Configuration of a knowledge base: which store, and where it lives."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class CompactionConfig:
    """When an Oxigraph store frees its deleted quads (`kb.compaction`: Oxigraph never does by
    itself, so a long session's lookups would slow down).

    Attributes:
        deletion_ratio: compact once the quads deleted since the last compaction reach this
            multiple of the live quads: bounds the slowdown of whole-graph scans.
        deletions_per_subject: ... or once one subject has had this many deleted: bounds the
            slowdown of the lookup of a subject the perception loop keeps rewriting.
            ``python benchmarks/bench_kb.py --case long_session`` measures both and their cost.
    """

    deletion_ratio: float = 1.0
    deletions_per_subject: int = 1500


@dataclass(frozen=True)
class KBConfig:
    """How a `KnowledgeBase` stores its dataset.

    Like a scikit-learn estimator's parameters, the fields are only stored here and validated
    when the knowledge base opens the store (one-line `KnowledgeBaseError`s naming the field),
    so a config can be built, compared and serialised freely.

    Attributes:
        store: a name of `kb.stores.STORES`: ``"oxigraph"`` (the default: on the benchmark of
            ``benchmarks/bench_kb.py`` it answers the full divergence query 100-300x and the
            matching queries 4-20x faster than rdflib), ``"memory"`` (rdflib's pure-Python
            memory store) or ``"sparql"`` (any SPARQL 1.1 Query + Update endpoint, shared
            with other processes), or one added with `kb.stores.register_store`.
        path: a directory for an on-disk Oxigraph store (persistent; reopening it restores
            the knowledge base); None keeps everything in memory.
        url: the base of a SPARQL server (``"sparql"`` store): its endpoints are
            ``url/query`` and ``url/update``, the layout of Oxigraph's server
            (``http://127.0.0.1:7878``) and of Fuseki's (``http://host:3030/DATASET``).
        query_endpoint, update_endpoint: the two endpoints given one by one (instead of
            ``url``), for servers laid out otherwise.
        timeout_s: how long the ``"sparql"`` store waits for the server on one request.
        compaction: when an Oxigraph store is compacted (in memory: copied into a fresh
            store; on disk: ``optimize()``), since Oxigraph never frees a deleted quad; None
            never compacts.
    """

    store: str = "oxigraph"
    path: Path | None = None
    url: str | None = None
    query_endpoint: str | None = None
    update_endpoint: str | None = None
    timeout_s: float = 30.0
    compaction: CompactionConfig | None = CompactionConfig()

    def endpoints(self) -> tuple[str, str] | None:
        """The (query, update) endpoints ``url`` or the two fields name; None when neither.

        >>> KBConfig(store="sparql", url="http://127.0.0.1:7878/").endpoints()
        ('http://127.0.0.1:7878/query', 'http://127.0.0.1:7878/update')
        """
        if self.url is not None:
            base = self.url.rstrip("/")
            return f"{base}/query", f"{base}/update"
        if self.query_endpoint is not None and self.update_endpoint is not None:
            return self.query_endpoint, self.update_endpoint
        return None
