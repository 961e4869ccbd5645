"""The named graphs of the dataset and the static triples that go into them.

The dataset has these graphs: ``urn:bahis:graph:static`` (the ontology, and every
individual's types, static attributes and words, perceived or not), ``urn:bahis:graph:robot``
(the robot's dynamic facts) and ``urn:bahis:graph:agent:ID`` (what one human believes). The
knowledge base adds ``urn:bahis:graph:provenance`` for the belief records, so an exported
dataset still answers "why does Alice believe this?".

rdflib's SPARQL does no entailment, so the static graph is *materialised*: an individual gets an
``rdf:type`` triple for its class and for every ancestor of it (``BROWN_BOOK a ex:Book,
bahis:MovableObject``), and matching "a book" is one triple pattern instead of an
``rdfs:subClassOf*`` path (benchmarks/bench_kb.py measures both).
"""

from __future__ import annotations

from collections.abc import Iterable

from rdflib import OWL, RDF, RDFS, SKOS, Graph, Literal, URIRef

from kb.backend import Quad
from ontology.domain import DomainClass, Relation
from ontology.vocabulary import BAHIS, GRAPH_STATIC

GRAPH_PREFIX = "urn:bahis:graph:"
GRAPH_PROVENANCE = URIRef(GRAPH_PREFIX + "provenance")
RECORD_PREFIX = "urn:bahis:record:"

Triple = tuple[URIRef, URIRef, URIRef | Literal]

# Super-properties that only classify relations; a fact is never restated with them.
_MARKER_PROPERTIES = frozenset(
    {
        BAHIS.spatialRelation,
        BAHIS.perceptionRelation,
        BAHIS.staticAttribute,
        OWL.topObjectProperty,
        OWL.topDataProperty,
    }
)
_TOP_CLASSES = frozenset({OWL.Thing, RDFS.Resource})


def type_closure(cls: DomainClass) -> list[URIRef]:
    """The class and its ancestors, most specific first (owl:Thing left out)."""
    return [cls.iri, *sorted(a for a in cls.ancestors if a not in _TOP_CLASSES and a != cls.iri)]


def individual_triples(
    iri: URIRef,
    cls: DomainClass,
    attributes: Iterable[tuple[URIRef, URIRef]],
    labels: Iterable[str],
) -> list[Triple]:
    """Static triples of one individual: materialised types, attribute values, words.

    The first label is the ``rdfs:label`` (the word the robot says), the others
    ``skos:altLabel`` (words it understands), as the ontology conventions ask of every term.
    """
    triples: list[Triple] = [(iri, RDF.type, c) for c in type_closure(cls)]
    triples += [(iri, attribute, value) for attribute, value in attributes]
    for i, label in enumerate(labels):
        triples.append((iri, RDFS.label if i == 0 else SKOS.altLabel, Literal(label)))
    return triples


def super_properties(domain_graph: Graph, relation: Relation) -> tuple[URIRef, ...]:
    """Properties a fact of ``relation`` also implies (``isOn`` -> ``oro:isAt``), transitively.

    Read from the relation's declared parents and the ontology's ``rdfs:subPropertyOf``; the
    marker super-properties (``bahis:spatialRelation``...) are left out. The knowledge base
    writes these implied facts too, so a raw SPARQL user asking for ``oro:isAt`` gets the
    answers an RDFS reasoner would give.
    """
    found: set[URIRef] = set(relation.parents)
    frontier = [relation.iri, *relation.parents]
    while frontier:
        for parent in domain_graph.objects(frontier.pop(), RDFS.subPropertyOf):
            if isinstance(parent, URIRef) and parent not in found:
                found.add(parent)
                frontier.append(parent)
    found.discard(relation.iri)
    return tuple(sorted(found - _MARKER_PROPERTIES))


def static_graph_of(domain_graph: Graph) -> list[Quad]:
    """The ontology's triples as quads of the static graph."""
    return [(s, p, o, GRAPH_STATIC) for s, p, o in domain_graph]


def record_iri(seq: int) -> URIRef:
    """The IRI of the ``seq``-th belief record (zero-padded: IRI order is creation order)."""
    return URIRef(f"{RECORD_PREFIX}{seq:09d}")


def record_seq(iri: str) -> int:
    """The sequence number of a record IRI (0 for IRIs that are not ours)."""
    tail = iri[len(RECORD_PREFIX) :] if iri.startswith(RECORD_PREFIX) else ""
    return int(tail) if tail.isdigit() else 0

