"""`load_domain`: from ontology files (or bundled names) to a validated `Domain`.

The loader always adds the bundled core vocabulary and its alignment files, checks the domain
against the ontology conventions (`ontology.validation`) and refuses to build a domain with errors,
so the knowledge base and the dialogue manager never meet a class without words or an attribute
without values. Everything it builds comes from the ontology: no domain term is written here.

>>> domain = load_domain("flat")
>>> domain.cls("cup").name, sorted(domain.attribute("colour").words.all())
('Mug', ['color', 'colour'])
"""

from __future__ import annotations

from pathlib import Path
from types import MappingProxyType

from rdflib import OWL, RDF, Graph, URIRef
from rdflib.term import Node

from ontology.domain import (
    Attribute,
    AttributeValue,
    Domain,
    DomainClass,
    DomainIndividual,
    Relation,
)
from ontology.errors import OntologyError, OntologyFileError
from ontology.locate import TermLines
from ontology.parsing import Source, core_sources, parse, resolve
from ontology.rules import Rule, swrl_rules
from ontology.schema import Schema, detect_namespace, foreign_namespaces, local_name
from ontology.validation import Problem, check, format_failure
from ontology.vocabulary import BAHIS


def load_domain(*paths_or_names: str | Path, reason: bool = False) -> Domain:
    """Read, validate and index a domain ontology.

    Args:
        *paths_or_names: bundled domain names (``"flat"``, ``"kitchen"``) or paths to
            ``.ttl``/``.owl``/``.rdf``/``.nt`` files, merged in order; the core vocabulary and
            the KnowRob/SOMA alignment are always added.
        reason: classify with HermiT first (needs Java), so that inferred types count (an
            individual typed only through a property's domain, a class defined by equivalence).
            An inconsistent ontology raises.

    Returns:
        The `Domain`: its namespace, classes with kinds, attributes with values, relations,
        individuals, tasks and words; ``domain.graph`` holds every triple (core included).

    Raises:
        OntologyError: an unknown name, an unreadable file, or a violation of the ontology
            conventions (one line: the first error, and how many more there are).
    """
    sources = [resolve(item) for item in paths_or_names]
    loaded = load_sources(sources)
    errors = [p for p in loaded.problems if p.is_error]
    if errors:
        raise OntologyError(format_failure(errors))
    graph = loaded.graph
    if reason:
        from ontology.reasoning import classify  # lazy: owlready2 and Java only when asked

        graph = classify(graph, [s.display for s in sources], loaded.schema.foreign_namespaces)
        schema = Schema(graph, loaded.schema.foreign_namespaces)
        loaded = _Loaded(graph, schema, loaded.namespace, loaded.problems, loaded.swrl)
    return _build(loaded, tuple(s.path for s in sources))


class _Loaded:
    """The merged graph of some sources, its analysis and its problems."""

    def __init__(self, graph: Graph, schema: Schema, namespace: str, problems: list[Problem],
                 swrl: tuple[Rule, ...] = ()):
        self.graph = graph
        self.schema = schema
        self.namespace = namespace
        self.problems = problems
        self.swrl = swrl


def load_sources(sources: list[Source]) -> _Loaded:
    """Parse the sources with the core and alignment, and check them (no exception on problems
    in the content; unreadable files raise)."""
    core = core_sources()
    graphs = {source: parse(source) for source in [*core, *sources]}
    merged = Graph()
    for part in graphs.values():
        for prefix, namespace in part.namespaces():
            merged.bind(prefix, namespace, override=False)
        merged += part
    foreign = foreign_namespaces(graphs[s] for s in core[1:])
    namespace = detect_namespace((graphs[s] for s in sources), foreign) or str(BAHIS._NS)
    schema = Schema(merged, foreign)
    domain_files = [(s.display, graphs[s]) for s in sources]
    lines = {s.display: TermLines.read(s.path, s.format) for s in sources}
    core_terms = frozenset(term for s in core for term in graphs[s].subjects()
                           if isinstance(term, URIRef))
    problems = check(schema, domain_files, core_display=core[0].display, lines=lines,
                     core_terms=core_terms)
    displays = [(s.display, g) for s, g in graphs.items()]

    def file_of(node: Node) -> str:
        return next((d for d, g in displays if (node, None, None) in g), displays[0][0])

    swrl = tuple(r for r in swrl_rules(merged, file_of) if isinstance(r, Rule))
    return _Loaded(merged, schema, namespace, problems, swrl)


def validate_ontology(*paths_or_names: str | Path) -> list[Problem]:
    """Every problem of ontology files (checked together with the core), errors first.

    Args:
        *paths_or_names: paths to ``.ttl``/``.owl``/``.rdf``/``.nt`` files, or bundled names,
            checked as one domain (as `load_domain` merges them).

    Returns:
        The problems, errors before warnings; an empty list means the files are a valid domain.
        A file that cannot be read at all gives a single problem without term (with the line
        of a syntax error).
    """
    try:
        loaded = load_sources([resolve(item) for item in paths_or_names])
    except OntologyFileError as error:
        return [Problem(error.file, "", error.reason, line=error.line)]
    return loaded.problems


def _build(loaded: _Loaded, paths: tuple[Path, ...]) -> Domain:
    schema = loaded.schema
    category = schema.category_classes()
    classes = {}
    for iri, (kinds, ancestors) in sorted(category.items()):
        classes[local_name(iri)] = DomainClass(iri, local_name(iri), schema.words(iri), kinds,
                                               ancestors)
    tasks = {}
    for iri in schema.task_classes():
        tasks[local_name(iri)] = DomainClass(iri, local_name(iri), schema.words(iri), frozenset(),
                                             schema.superclasses(iri, ours=True))
    attributes = {}
    for iri in schema.attributes():
        ranges = schema.ranges(iri)
        if not ranges:
            continue
        values = tuple(
            AttributeValue(v, local_name(v), schema.words(v))
            for v in sorted({v for r in ranges for v in schema.instances(r)}, key=local_name)
        )
        attributes[local_name(iri)] = Attribute(
            iri, local_name(iri), schema.words(iri), ranges[0], values,
            functional=schema.has_type(iri, OWL.FunctionalProperty),
        )
    relations = {}
    for iri, spatial in schema.relations():
        landmarks = frozenset(
            o for o in loaded.graph.objects(iri, BAHIS.landmarkClass) if isinstance(o, URIRef)
        )
        relations[local_name(iri)] = Relation(
            iri, local_name(iri), schema.words(iri),
            functional=schema.has_type(iri, OWL.FunctionalProperty),
            symmetric=schema.has_type(iri, OWL.SymmetricProperty),
            spatial=spatial, parents=schema.superproperties(iri, ours=True), landmarks=landmarks,
        )
    individuals = _individuals(schema, classes, attributes)
    return Domain(
        rules=loaded.swrl,
        namespace=loaded.namespace,
        sources=paths,
        graph=loaded.graph,
        classes=MappingProxyType(classes),
        attributes=MappingProxyType(attributes),
        relations=MappingProxyType(relations),
        individuals=MappingProxyType(individuals),
        tasks=MappingProxyType(tasks),
    )


def _individuals(
    schema: Schema, classes: dict[str, DomainClass], attributes: dict[str, Attribute]
) -> dict[str, DomainIndividual]:
    by_iri = {c.iri: c for c in classes.values()}
    graph = schema.graph
    found: dict[URIRef, list[DomainClass]] = {}
    for subject, rdf_type in graph.subject_objects(RDF.type):
        if isinstance(subject, URIRef) and rdf_type in by_iri and subject not in by_iri:
            found.setdefault(subject, []).append(by_iri[rdf_type])
    result = {}
    for iri in sorted(found, key=local_name):
        types = found[iri]
        # the most specific types only: BEDSIDE_TABLE is a BedsideTable (a Table, too)
        specific = sorted(
            c.name for c in types if not any(c.iri in other.ancestors for other in types)
        )
        values = {}
        for attribute in attributes.values():
            objects = sorted(local_name(o) for o in graph.objects(iri, attribute.iri)
                             if isinstance(o, URIRef))
            if objects:
                values[attribute.name] = objects[0]
        result[local_name(iri)] = DomainIndividual(
            iri, local_name(iri), tuple(specific), MappingProxyType(values),
            schema.words(iri, required=False),
        )
    return result


__all__ = ["load_domain", "load_sources", "validate_ontology"]
