"""What a merged ontology graph says, read with RDFS semantics: the shared analysis behind
`validate_ontology` and `load_domain`.

Both need the same answers (which classes fall under the core categories, which properties are
attributes or relations, what the words are), so they are computed once here and the two
modules only differ in what they do with them: report problems, or build a `Domain`.
Only ``rdfs:subClassOf`` and ``rdfs:subPropertyOf`` are followed (transitively); OWL inferences
(equivalences, domains, restrictions) come from HermiT when the caller asks for ``reason=True``.
"""

from __future__ import annotations

import re
from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass

from rdflib import OWL, RDF, RDFS, SKOS, XSD, Graph, Literal, URIRef

from ontology.domain import Kind, Words
from ontology.vocabulary import BAHIS, ORO

ROOTS: dict[URIRef, Kind] = {
    BAHIS.MovableObject: Kind.MOVABLE,
    BAHIS.Furniture: Kind.FURNITURE,
    BAHIS.Support: Kind.SUPPORT,
    BAHIS.Container: Kind.CONTAINER,
    BAHIS.Room: Kind.ROOM,
    ORO.Human: Kind.HUMAN,
    ORO.Robot: Kind.ROBOT,
}
"""The core categories a domain class must fall under, and the kind each one gives."""

ROOT_NAMES = "MovableObject, Furniture, Support, Container, Room, Human, Robot"

SYSTEM_NAMESPACES = frozenset(
    str(ns) for ns in (RDF._NS, RDFS._NS, OWL._NS, SKOS._NS, XSD._NS)
) | {
    "http://www.w3.org/XML/1998/namespace",
    "http://www.w3.org/2003/11/swrl#",  # SWRL rules (ontology.rules.swrl) and their builtins
    "http://www.w3.org/2003/11/swrlb#",
    "urn:swrl#",  # where owlready2 names rule variables
}
"""Namespaces of the languages themselves (never a domain's namespace, never a domain term)."""

CORE_NAMESPACES = frozenset({str(BAHIS._NS), str(ORO._NS)})

_CLASS_TYPES = (OWL.Class, RDFS.Class)
_PROPERTY_TYPES = (
    OWL.ObjectProperty, OWL.DatatypeProperty, OWL.AnnotationProperty, RDF.Property,
    OWL.FunctionalProperty, OWL.SymmetricProperty, OWL.TransitiveProperty,
    OWL.InverseFunctionalProperty,
)


def namespace_of(iri: URIRef) -> str:
    """The namespace part of an IRI: up to the last ``#`` or ``/``."""
    text = str(iri)
    cut = max(text.rfind("#"), text.rfind("/"))
    return text[: cut + 1]


def local_name(iri: URIRef) -> str:
    """The local name of an IRI (``Book`` for ``http://example.org/flat#Book``)."""
    return str(iri)[len(namespace_of(iri)) :]


def spoken_name(name: str) -> str:
    """A readable fallback word for a term without label: ``LivingRoom`` -> ``living room``."""
    spaced = re.sub(r"(?<=[a-z0-9])(?=[A-Z])", " ", name).replace("_", " ")
    return " ".join(spaced.lower().split())


def _english_first(literals: Iterable[Literal]) -> list[str]:
    """Texts of the English or untagged literals (English first), or all if there are none."""
    literals = [lit for lit in literals if isinstance(lit, Literal)]
    english = [lit for lit in literals if (lit.language or "").lower().startswith("en")]
    plain = [lit for lit in literals if not lit.language]
    chosen = english + plain or literals
    return [" ".join(str(lit).split()) for lit in chosen if str(lit).strip()]


@dataclass(frozen=True)
class Schema:
    """The analysis of one merged graph (core + alignment + domain files)."""

    graph: Graph
    foreign_namespaces: frozenset[str]

    # ---------------------------------------------------------------- words
    def labels(self, term: URIRef) -> list[str]:
        """The term's ``rdfs:label`` texts (English or untagged preferred)."""
        return _english_first(self.graph.objects(term, RDFS.label))

    def alt_labels(self, term: URIRef) -> list[str]:
        """The term's ``skos:altLabel`` texts."""
        return _english_first(self.graph.objects(term, SKOS.altLabel))

    def words(self, term: URIRef, required: bool = True) -> Words | None:
        """The term's words: its label, then the other labels and altLabels (sorted).

        Without any label, a term the person must name gets a word made from its local name
        (validation reports the missing label); an individual gets None (named by its class).
        """
        labels, alts = self.labels(term), self.alt_labels(term)
        if not labels and not alts:
            return Words(spoken_name(local_name(term))) if required else None
        label = labels[0] if labels else sorted(alts)[0]
        seen = {label.lower()}
        synonyms = []
        for word in sorted(labels[1:]) + sorted(alts):
            if word.lower() not in seen:
                seen.add(word.lower())
                synonyms.append(word)
        return Words(label, tuple(synonyms))

    def has_label(self, term: URIRef) -> bool:
        """Whether a person has a word for the term (an ``rdfs:label``)."""
        return bool(self.labels(term))

    # ---------------------------------------------------------------- hierarchy
    def _closure(self, start: URIRef, predicate: URIRef) -> frozenset[URIRef]:
        seen: set[URIRef] = set()
        todo = [start]
        while todo:
            node = todo.pop()
            for parent in self.graph.objects(node, predicate):
                if isinstance(parent, URIRef) and parent not in seen and parent != start:
                    seen.add(parent)
                    todo.append(parent)
        return frozenset(seen)

    def superclasses(self, cls: URIRef, ours: bool = False) -> frozenset[URIRef]:
        """Every named class above ``cls`` along ``rdfs:subClassOf`` (not ``cls`` itself);
        with ``ours``, only bahis, OpenRobots and domain classes (no aligned KnowRob/SOMA)."""
        found = self._closure(cls, RDFS.subClassOf)
        return frozenset(filter(self.is_ours, found)) if ours else found

    def superproperties(self, prop: URIRef, ours: bool = False) -> frozenset[URIRef]:
        """Every named property above ``prop`` along ``rdfs:subPropertyOf``."""
        found = self._closure(prop, RDFS.subPropertyOf)
        return frozenset(filter(self.is_ours, found)) if ours else found

    def subclasses(self, cls: URIRef) -> set[URIRef]:
        """``cls`` and every named class below it."""
        found, todo = {cls}, [cls]
        while todo:
            node = todo.pop()
            for child in self.graph.subjects(RDFS.subClassOf, node):
                if isinstance(child, URIRef) and child not in found:
                    found.add(child)
                    todo.append(child)
        return found

    def is_ours(self, term: URIRef) -> bool:
        """Whether a term belongs to bahis or the domain (not to an aligned foreign ontology)."""
        return namespace_of(term) not in self.foreign_namespaces

    def declared_classes(self) -> set[URIRef]:
        """Every named class the graph mentions as a class."""
        graph = self.graph
        found = {s for t in _CLASS_TYPES for s in graph.subjects(RDF.type, t)}
        for s, o in graph.subject_objects(RDFS.subClassOf):
            found.update((s, o))
        for s, o in graph.subject_objects(OWL.equivalentClass):
            found.update((s, o))
        found.update(graph.objects(None, RDFS.range))
        found.update(graph.objects(None, RDFS.domain))
        return {c for c in found if isinstance(c, URIRef) and namespace_of(c) not in
                SYSTEM_NAMESPACES}

    def declared_properties(self) -> set[URIRef]:
        """Every named property the graph declares or places in a property hierarchy."""
        graph = self.graph
        found = {s for t in _PROPERTY_TYPES for s in graph.subjects(RDF.type, t)}
        for s, o in graph.subject_objects(RDFS.subPropertyOf):
            found.update((s, o))
        return {p for p in found if isinstance(p, URIRef)}

    def category_classes(self) -> dict[URIRef, tuple[frozenset[Kind], frozenset[URIRef]]]:
        """Classes under a core category (the categories included): their kinds and ancestors."""
        result = {}
        for cls in self.declared_classes():
            if not self.is_ours(cls):
                continue
            ancestors = self.superclasses(cls, ours=True)
            kinds = frozenset(ROOTS[c] for c in ({cls} | ancestors) if c in ROOTS)
            if kinds:
                result[cls] = (kinds, ancestors)
        return result

    def task_classes(self) -> list[URIRef]:
        """Subclasses of ``bahis:Task`` (not Task itself): the commands people give."""
        return sorted(c for c in self.subclasses(BAHIS.Task) if c != BAHIS.Task and self.is_ours(c))

    def properties_under(self, root: URIRef) -> list[URIRef]:
        """Properties below ``root`` along ``rdfs:subPropertyOf`` (``root`` excluded)."""
        found, todo = set(), [root]
        while todo:
            node = todo.pop()
            for child in self.graph.subjects(RDFS.subPropertyOf, node):
                if isinstance(child, URIRef) and child not in found and child != root:
                    found.add(child)
                    todo.append(child)
        return sorted(p for p in found if self.is_ours(p))

    def attributes(self) -> list[URIRef]:
        """The static attributes (sub-properties of ``bahis:staticAttribute``).

        A core attribute the domain gives no values (``oro:hasColor`` in a domain without
        colours) is left out: it is not a slot of that domain.
        """
        return [
            p for p in self.properties_under(BAHIS.staticAttribute)
            if namespace_of(p) not in CORE_NAMESPACES
            or any(self.instances(r) for r in self.ranges(p))
        ]

    def relations(self) -> list[tuple[URIRef, bool]]:
        """The dynamic relations and whether each is spatial (else a perception relation)."""
        spatial = self.properties_under(BAHIS.spatialRelation)
        perception = [p for p in self.properties_under(BAHIS.perceptionRelation)
                      if p not in spatial]
        return [(p, True) for p in spatial] + [(p, False) for p in perception]

    def ranges(self, prop: URIRef) -> list[URIRef]:
        """The named ``rdfs:range`` classes of a property."""
        return sorted(r for r in self.graph.objects(prop, RDFS.range) if isinstance(r, URIRef))

    def instances(self, cls: URIRef) -> list[URIRef]:
        """Named individuals typed with ``cls`` or one of its subclasses."""
        found = set()
        for sub in self.subclasses(cls):
            found.update(s for s in self.graph.subjects(RDF.type, sub) if isinstance(s, URIRef))
        return sorted(found)

    def has_type(self, term: URIRef, rdf_type: URIRef) -> bool:
        """Whether the triple ``term rdf:type rdf_type`` is asserted."""
        return (term, RDF.type, rdf_type) in self.graph


def detect_namespace(domain_graphs: Iterable[Graph], excluded: Iterable[str] = ()) -> str | None:
    """The namespace most subjects of the domain files use (None when there is none).

    The ontology IRI itself (``http://example.org/flat``) counts for nothing: it is the subjects
    of the domain's classes and individuals that name its namespace.
    """
    skip = set(SYSTEM_NAMESPACES) | set(CORE_NAMESPACES) | set(excluded)
    counts: Counter[str] = Counter()
    for graph in domain_graphs:
        for subject in set(graph.subjects()):
            if isinstance(subject, URIRef):
                namespace = namespace_of(subject)
                if namespace not in skip and (subject, RDF.type, OWL.Ontology) not in graph:
                    counts[namespace] += 1
    if not counts:
        return None
    best = max(counts.values())
    return sorted(ns for ns, n in counts.items() if n == best)[0]


def foreign_namespaces(alignment_graphs: Iterable[Graph]) -> frozenset[str]:
    """Namespaces that only aligned ontologies (KnowRob, SOMA…) use: never domain terms."""
    found = set()
    for graph in alignment_graphs:
        for term in set(graph.subjects()) | set(graph.objects()):
            if isinstance(term, URIRef) and (term, RDF.type, OWL.Ontology) not in graph:
                found.add(namespace_of(term))
    return frozenset(found - CORE_NAMESPACES - SYSTEM_NAMESPACES)
