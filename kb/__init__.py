"""The knowledge base: one RDF dataset with a static graph, the robot's graph and one graph
per human, updated by perception, telling and withdrawal with provenance, queried in SPARQL
(description matching in any agent's view, belief divergence across graphs).

Design decisions (see each module for the why):

- Graphs: ``urn:bahis:graph:static`` (ontology, every individual's types, attributes and
  words; agents typed ``oro:Human``/``oro:Robot``), ``urn:bahis:graph:robot``,
  ``urn:bahis:graph:agent:ID``, and ``urn:bahis:graph:provenance`` (``bahis:BeliefRecord``
  nodes). Every query names its graphs; the default graph stays empty.
- No entailment at query time, materialisation at write time: each individual is typed with
  its class and all its ancestors (matching "a book" also finds novels), and what the rules
  derive from each agent's facts is written into that agent's graph (`kb.rules`: OWL 2 RL
  axioms such as ``isOn``/``isIn`` -> ``oro:isAt``, SWRL, CONSTRUCT files), maintained
  incrementally with truth maintenance, so raw SPARQL users get the derived answers. `facts`
  reports the domain's relations, `divergences` every dynamic property, derived ones included.
- Subscriptions (`KnowledgeBase.subscribe`): basic graph patterns over one agent's graph,
  evaluated from each update's change; the built-in ``"divergence"`` one.
- Writes are diffs against a mirror of the dynamic graphs: only changed triples are written
  (one transaction), unchanged beliefs record no provenance and notify nobody.
- Divergences are kept per (human, subject) and refreshed by one SPARQL query over what
  changed; ``divergences(fresh=True)`` runs the whole cross-graph query. Values of a
  non-functional relation pair up by landmark kind (the kitchen vs the bedroom: one row).
  Each subject also carries a ``bahis:spatialDigest`` of its compared facts in each graph,
  written with them, so that Oxigraph compares facts only where the digests differ.
- The dialogue manager's d-status is one query across two graphs (`KnowledgeBase.match_views`:
  per thing, where a description matches), and its caches are keyed by
  `KnowledgeBase.revision` (a digest of a graph's spatial facts, kept by the write-side
  mirror: no query), so a new dialogue on an unchanged world reads nothing.
- Default store: Oxigraph (``KBConfig(store="oxigraph")``), 100-300x faster than rdflib's
  memory store on the full divergence query (benchmarks/bench_kb.py), in memory or on disk
  (``path=``), compacted as deletions pile up (`kb.compaction`). Stores are a public registry
  (`register_store`); ``"sparql"`` puts the KB on a SPARQL 1.1 server that several processes
  share, each seeing the others' writes before it answers (`kb.sparql_store`, `kb.sharing`).

>>> from kb import KnowledgeBase, KBConfig, Description
"""

from kb.config import KBConfig
from kb.divergence import Divergence
from kb.errors import KnowledgeBaseError, UnknownNameError
from kb.knowledge_base import KnowledgeBase
from kb.matching import Description, MatchSide
from kb.query_check import QueryLimits
from kb.records import BeliefChange, BeliefRecord, Declaration, Fact, Inference, Revision
from kb.rules.subscriptions import Event
from kb.stores import STORES, register_store

__all__ = [
    "STORES",
    "BeliefChange",
    "BeliefRecord",
    "Declaration",
    "Description",
    "Divergence",
    "Event",
    "Fact",
    "Inference",
    "KBConfig",
    "KnowledgeBase",
    "KnowledgeBaseError",
    "MatchSide",
    "QueryLimits",
    "Revision",
    "UnknownNameError",
    "register_store",
]
