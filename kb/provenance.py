"""Provenance of human beliefs, stored as RDF in ``urn:bahis:graph:provenance``.

Each change of a human's belief about a subject is one ``bahis:BeliefRecord`` node:

    <urn:bahis:record:000000007> a bahis:BeliefRecord ;
        bahis:agent ex:ALICE ; bahis:about ex:BROWN_BOOK ; bahis:how bahis:perceived ;
        bahis:step 1 ; bahis:cause "event 1: look ALICE at BEDSIDE_TABLE" .

Records are IRIs numbered in creation order (not blank nodes), so they survive an export and
an import unchanged and sort oldest first.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TypeVar

from rdflib import RDF, Literal, URIRef

from kb.backend import Quad
from kb.graphs import GRAPH_PROVENANCE, record_iri
from kb.queries import PROVENANCE, iri
from kb.records import How
from ontology.vocabulary import BAHIS

HOW_TERMS: dict[How, URIRef] = {
    "perceived": BAHIS.perceived,
    "told": BAHIS.told,
    "injected": BAHIS.injected,
    "withdrawn": BAHIS.withdrawn,
}
_HOW_NAMES = {str(term): name for name, term in HOW_TERMS.items()}


_TYPE, _RECORD = RDF.type, BAHIS.BeliefRecord
_AGENT, _ABOUT, _HOW, _STEP, _CAUSE = (BAHIS.agent, BAHIS.about, BAHIS.how, BAHIS.step,
                                       BAHIS.cause)
_TERMS_MAX = 4096
_NODES: dict[int, URIRef] = {}
_STEPS: dict[int, Literal] = {}
_CAUSES: dict[str, Literal] = {}


def record_quads(
    seq: int, agent: URIRef, subject: URIRef, how: How, step: int, cause: str
) -> list[Quad]:
    """The quads of one belief record.

    The terms are made once and reused (the record IRI of a number, the literal of a step or
    a cause; each table emptied when it holds `_TERMS_MAX`): a simulator rewinds the records
    after each dialogue and writes the same numbers, steps and causes again, and the same
    term objects make the store's conversion of the quads a lookup (`kb.backend.ox_quads`).
    Terms are immutable values, so a reused one is the one that would be made.
    """
    node = _cached(_NODES, seq, record_iri)
    g = GRAPH_PROVENANCE
    return [
        (node, _TYPE, _RECORD, g),
        (node, _AGENT, agent, g),
        (node, _ABOUT, subject, g),
        (node, _HOW, HOW_TERMS[how], g),
        (node, _STEP, _cached(_STEPS, step, Literal), g),
        (node, _CAUSE, _cached(_CAUSES, cause, Literal), g),
    ]


K = TypeVar("K")
T = TypeVar("T")


def _cached(table: dict[K, T], key: K, make: Callable[[K], T]) -> T:
    found = table.get(key)
    if found is None:
        if len(table) >= _TERMS_MAX:
            table.clear()
        found = table[key] = make(key)
    return found


def records_query(agent: URIRef | None = None, subject: URIRef | None = None) -> str:
    """``(record, agent, subject, how, step, cause)`` of the records, optionally filtered."""
    a = iri(agent) if agent is not None else "?agent"
    s = iri(subject) if subject is not None else "?subject"
    return (
        "SELECT ?r ?agent ?subject ?how ?step ?cause WHERE { "
        f"GRAPH {PROVENANCE} {{ ?r {iri(RDF.type)} {iri(BAHIS.BeliefRecord)} ; "
        f"{iri(BAHIS.agent)} {a} ; {iri(BAHIS.about)} {s} ; {iri(BAHIS.how)} ?how ; "
        f"{iri(BAHIS.step)} ?step . OPTIONAL {{ ?r {iri(BAHIS.cause)} ?cause }} }} "
        + (f"BIND({a} AS ?agent) " if agent is not None else "")
        + (f"BIND({s} AS ?subject) " if subject is not None else "")
        + "}"
    )


def last_record_query() -> str:
    """Every record IRI (the knowledge base continues numbering after the highest)."""
    return (
        f"SELECT ?r WHERE {{ GRAPH {PROVENANCE} {{ ?r {iri(RDF.type)} "
        f"{iri(BAHIS.BeliefRecord)} }} }}"
    )


def how_name(term: str | None) -> str:
    """``perceived``... from the IRI of a ``bahis:how`` value."""
    return _HOW_NAMES.get(term or "", term or "")
