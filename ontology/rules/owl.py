"""OWL 2 RL axioms of the loaded ontologies as rules (the TBox part of the W3C rule set).

Each axiom becomes the instance-level rule the OWL 2 RL profile gives it (W3C, *OWL 2 Profiles*,
tables 4-9), with its predicates fixed, so that the knowledge base can index it:

- ``C rdfs:subClassOf D`` (cax-sco), ``owl:equivalentClass`` (cax-eqc1/2);
- ``P rdfs:subPropertyOf Q`` (prp-spo1), ``owl:equivalentProperty`` (prp-eqp1/2),
  ``owl:inverseOf`` (prp-inv1/2), ``owl:SymmetricProperty`` (prp-symp),
  ``owl:TransitiveProperty`` (prp-trp), ``owl:propertyChainAxiom`` (prp-spo2).

``owl:FunctionalProperty`` derives nothing here: bahis *replaces* a functional value when an
agent perceives a new one (the KB's update semantics) and does not infer ``owl:sameAs`` from two
values (the furniture is all different: a second value is a contradiction the update avoids,
not an equality). Restrictions (blank-node classes) are not read: the bundled ontologies use
none, and HermiT classifies them when ``load_domain(reason=True)`` is asked.

The marker super-properties that only classify relations (``bahis:spatialRelation``,
``bahis:perceptionRelation``, ``bahis:staticAttribute``, ``owl:topObjectProperty``) and the top
classes (``owl:Thing``) give no rule: a fact is never restated with them (this was the
knowledge base's hand-written super-property materialisation, which these rules replace).
"""

from __future__ import annotations

from collections.abc import Iterator

from rdflib import OWL, RDF, RDFS, Graph, URIRef
from rdflib.collection import Collection

from ontology.rules.model import Atom, Rule, Var
from ontology.schema import local_name
from ontology.vocabulary import BAHIS

MARKER_PROPERTIES = frozenset({
    BAHIS.spatialRelation, BAHIS.perceptionRelation, BAHIS.staticAttribute,
    OWL.topObjectProperty, OWL.topDataProperty,
})
"""Super-properties that classify relations; no fact is ever restated with them."""
TOP_CLASSES = frozenset({OWL.Thing, RDFS.Resource})

_X, _Y, _Z = Var("x"), Var("y"), Var("z")


def axiom_rules(graph: Graph) -> list[Rule]:
    """The rules of every OWL 2 RL axiom of ``graph`` this module reads, sorted by name."""
    unique = {(rule.body, rule.head): rule for rule in _rules(graph)}
    return sorted(unique.values(), key=lambda rule: rule.name)


def short(graph: Graph, term: URIRef) -> str:
    """``oro:isOn`` for a term of a bound namespace, else the local name."""
    text = graph.namespace_manager.normalizeUri(term)
    return text if not text.startswith("<") else local_name(term)


def _named(graph: Graph, predicate: URIRef) -> Iterator[tuple[URIRef, URIRef]]:
    for s, o in graph.subject_objects(predicate):
        if isinstance(s, URIRef) and isinstance(o, URIRef) and s != o:
            yield s, o


def _rules(graph: Graph) -> Iterator[Rule]:
    for sub, sup in _named(graph, RDFS.subPropertyOf):
        if sup not in MARKER_PROPERTIES:
            yield _restate(graph, sub, sup, "subPropertyOf")
    for a, b in _named(graph, OWL.equivalentProperty):
        yield _restate(graph, a, b, "equivalentProperty")
        yield _restate(graph, b, a, "equivalentProperty")
    for sub, sup in _named(graph, RDFS.subClassOf):
        if sup not in TOP_CLASSES:
            yield _restate_class(graph, sub, sup, "subClassOf")
    for a, b in _named(graph, OWL.equivalentClass):
        if a not in TOP_CLASSES and b not in TOP_CLASSES:
            yield _restate_class(graph, a, b, "equivalentClass")
            yield _restate_class(graph, b, a, "equivalentClass")
    for p, q in _named(graph, OWL.inverseOf):
        for a, b in ((p, q), (q, p)):
            name = f"{short(graph, p)} inverseOf {short(graph, q)} ({short(graph, a)})"
            yield Rule(name, (Atom(_X, a, _Y),), (Atom(_Y, b, _X),))
    for p in graph.subjects(RDF.type, OWL.SymmetricProperty):
        if isinstance(p, URIRef):
            yield Rule(f"{short(graph, p)} a SymmetricProperty", (Atom(_X, p, _Y),),
                       (Atom(_Y, p, _X),))
    for p in graph.subjects(RDF.type, OWL.TransitiveProperty):
        if isinstance(p, URIRef):
            yield Rule(f"{short(graph, p)} a TransitiveProperty",
                       (Atom(_X, p, _Y), Atom(_Y, p, _Z)), (Atom(_X, p, _Z),))
    for p, chain in graph.subject_objects(OWL.propertyChainAxiom):
        links = list(Collection(graph, chain))
        if isinstance(p, URIRef) and links and all(isinstance(q, URIRef) for q in links):
            variables = [Var(f"x{i}") for i in range(len(links) + 1)]
            body = tuple(Atom(variables[i], q, variables[i + 1])
                         for i, q in enumerate(links) if isinstance(q, URIRef))
            names = " o ".join(short(graph, q) for q in links if isinstance(q, URIRef))
            yield Rule(f"{short(graph, p)} propertyChainAxiom ({names})", body,
                       (Atom(variables[0], p, variables[-1]),))


def _restate(graph: Graph, sub: URIRef, sup: URIRef, axiom: str) -> Rule:
    return Rule(f"{short(graph, sub)} {axiom} {short(graph, sup)}", (Atom(_X, sub, _Y),),
                (Atom(_X, sup, _Y),), restates=True)


def _restate_class(graph: Graph, sub: URIRef, sup: URIRef, axiom: str) -> Rule:
    return Rule(f"{short(graph, sub)} {axiom} {short(graph, sup)}", (Atom(_X, RDF.type, sub),),
                (Atom(_X, RDF.type, sup),), restates=True)
