"""Building SPARQL texts safely.

The knowledge base never pastes a user's string into a query: names are first resolved to the
IRIs of known individuals, agents, classes and relations (`kb.names`), and every IRI that goes
into a text passes `iri()`, which refuses anything that could close the ``<...>`` and inject
SPARQL. Texts, not prepared queries, because Oxigraph only runs texts fast (a prepared rdflib
query falls back to rdflib's slow evaluator); the memory store caches what it parses. Every
pattern names its graph explicitly (no union default graph: rdflib and Oxigraph disagree on its
duplicates).
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping
from types import MappingProxyType

from rdflib import OWL, RDF, RDFS, SKOS, XSD, URIRef

from kb.errors import KnowledgeBaseError
from kb.graphs import GRAPH_PREFIX, GRAPH_PROVENANCE
from ontology.vocabulary import AGENT_GRAPH_PREFIX, BAHIS, GRAPH_ROBOT, GRAPH_STATIC, ORO

# Characters an IRIREF may not contain (SPARQL 1.1 grammar, rule IRIREF), plus whitespace.
_IRI_FORBIDDEN = re.compile(r'[\x00-\x20<>"{}|^`\\]')
_SCHEME = re.compile(r"^[A-Za-z][A-Za-z0-9+.-]*:")


def iri(term: str) -> str:
    """``<term>`` after checking that it is an absolute IRI that cannot break out of ``<>``.

    >>> iri("urn:bahis:graph:robot")
    '<urn:bahis:graph:robot>'
    """
    if not _SCHEME.match(term) or _IRI_FORBIDDEN.search(term):
        raise KnowledgeBaseError(f"invalid IRI {term!r}: refusing to put it into a query")
    return f"<{term}>"


def iris(terms: Iterable[str]) -> str:
    """Space-separated checked IRIs, for VALUES blocks."""
    return " ".join(iri(t) for t in terms)


def values(var: str, terms: Iterable[str]) -> str:
    """``VALUES ?var { <a> <b> }``; an empty list gives a block that matches nothing."""
    return f"VALUES ?{var} {{ {iris(terms)} }}"


STATIC = iri(GRAPH_STATIC)
ROBOT = iri(GRAPH_ROBOT)
PROVENANCE = iri(GRAPH_PROVENANCE)
TYPE = iri(RDF.type)

USER_PREFIXES: Mapping[str, str] = MappingProxyType(
    {
        "rdf": str(RDF),
        "rdfs": str(RDFS),
        "owl": str(OWL),
        "xsd": str(XSD),
        "skos": str(SKOS),
        "oro": str(ORO),
        "bahis": str(BAHIS),
        "graph": GRAPH_PREFIX,
        "agent": AGENT_GRAPH_PREFIX,
    }
)
"""Prefixes preset for users' raw queries (`KnowledgeBase.sparql`), besides ``ex:`` for the
domain's namespace: ``GRAPH graph:robot {...}``, ``GRAPH agent:ALICE {...}``."""


def user_prefixes(namespace: str) -> dict[str, str]:
    """The preset prefixes with the domain's namespace as ``ex:``.

    Not also as the empty prefix: rdflib keeps one prefix per namespace, and binding ``:``
    silently unbinds ``ex:``.
    """
    return {**USER_PREFIXES, "ex": namespace}


def graph_facts(graphs: Iterable[URIRef], predicates: Iterable[URIRef]) -> str:
    """Every ``(graph, subject, predicate, object)`` with one of these predicates.

    One UNION branch per graph with the graph's IRI written out: rdflib would otherwise
    evaluate ``GRAPH ?g`` over every graph of the dataset, the static one included.
    """
    p = values("p", predicates)
    branches = [f"{{ {p} GRAPH {iri(g)} {{ ?s ?p ?o }} BIND({iri(g)} AS ?g) }}" for g in graphs]
    return f"SELECT ?g ?s ?p ?o WHERE {{ {' UNION '.join(branches)} }}"


def subject_facts(graph: URIRef, subject: URIRef, predicates: Iterable[URIRef]) -> str:
    """``(predicate, object)`` of one subject in one graph."""
    return (
        f"SELECT ?p ?o WHERE {{ {values('p', predicates)} "
        f"GRAPH {iri(graph)} {{ {iri(subject)} ?p ?o }} }}"
    )


def known_subjects(graph: URIRef, predicates: Iterable[URIRef]) -> str:
    """Subjects of any of these predicates in one graph."""
    return (
        f"SELECT DISTINCT ?s WHERE {{ {values('p', predicates)} "
        f"GRAPH {iri(graph)} {{ ?s ?p ?o }} }}"
    )


def static_types() -> str:
    """Every ``(individual, type)`` of the static graph."""
    return f"SELECT ?s ?c WHERE {{ GRAPH {STATIC} {{ ?s {TYPE} ?c }} }}"


def declared_classes(classes: Iterable[URIRef]) -> str:
    """Which of these classes the static graph declares (``owl:Class``)."""
    return (
        f"SELECT ?c WHERE {{ {values('c', classes)} "
        f"GRAPH {STATIC} {{ ?c {TYPE} {iri(OWL.Class)} }} }}"
    )


def static_values(predicates: Iterable[URIRef]) -> str:
    """Every ``(individual, predicate, value)`` of the static graph for these predicates."""
    return f"SELECT ?s ?p ?o WHERE {{ {values('p', predicates)} GRAPH {STATIC} {{ ?s ?p ?o }} }}"


def dynamic_graphs() -> str:
    """Every quad of the robot's and the humans' graphs (to rebuild the write-side state)."""
    return (
        "SELECT ?g ?s ?p ?o WHERE { GRAPH ?g { ?s ?p ?o } "
        f'FILTER(?g = {ROBOT} || STRSTARTS(STR(?g), "{AGENT_GRAPH_PREFIX}")) }}'
    )


def static_terms(predicates: Iterable[URIRef]) -> str:
    """``(s, p, o, is_literal, datatype, language)`` of the static graph's triples with these
    predicates, blank nodes left out (what the rule engine needs to rebuild its terms)."""
    return (
        "SELECT ?s ?p ?o (isLiteral(?o) AS ?lit) (DATATYPE(?o) AS ?dt) (LANG(?o) AS ?lang) "
        f"WHERE {{ {values('p', predicates)} GRAPH {STATIC} {{ ?s ?p ?o }} "
        "FILTER(!isBlank(?s) && !isBlank(?o)) }"
    )


def inference_marks() -> str:
    """``(agent, s, p, o)`` of the marks of derived facts of assertable relations."""
    return (
        f"SELECT ?agent ?s ?p ?o WHERE {{ GRAPH {PROVENANCE} {{ ?m {TYPE} "
        f"{iri(BAHIS.Inference)} ; {iri(BAHIS.agent)} ?agent ; {iri(RDF.subject)} ?s ; "
        f"{iri(RDF.predicate)} ?p ; {iri(RDF.object)} ?o }} }}"
    )
