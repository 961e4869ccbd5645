"""Optional OWL classification with HermiT (through owlready2), for ``load_domain(reason=True)``.

bahis itself reads ontologies with RDFS semantics and must run without Java; a domain author
who wants OWL's inferences (types from property domains, classes defined by equivalence) or a
consistency check asks for HermiT. owlready2 is imported here only, when asked, and Java is
looked for then: a missing Java is a clear error on use, never on import.
The merged graph is handed to owlready2 as N-Triples in a temporary directory (owlready2's
Turtle writer produces empty files), in a private ``World`` so no state is
shared between calls.
"""

from __future__ import annotations

import shutil
import tempfile
from collections.abc import Collection, Sequence
from pathlib import Path

from rdflib import OWL, RDF, RDFS, Graph, URIRef

from ontology.errors import OntologyError
from ontology.schema import SYSTEM_NAMESPACES, local_name, namespace_of

_INFERENCES = "http://inferrences/"  # sic: owlready2's name for the graph of inferred facts


def java_available() -> bool:
    """Whether a ``java`` executable is on PATH (HermiT runs on the JVM)."""
    return shutil.which("java") is not None


def classify(
    graph: Graph, names: Sequence[str] = (), foreign: Collection[str] = frozenset()
) -> Graph:
    """A copy of ``graph`` with the types and subclass links HermiT infers added.

    Args:
        graph: the merged ontology (core, alignment and domain).
        names: how to call the domain files in messages.
        foreign: namespaces of aligned ontologies (KnowRob, SOMA): nothing inferred about
            their terms is kept.

    Raises:
        OntologyError: Java is missing, owlready2 cannot read the graph, or the ontology is
            inconsistent (with the individuals or classes that make it so, when they can be
            named) or has unsatisfiable classes.
    """
    where = ", ".join(names) or "core"
    if not java_available():
        raise OntologyError(
            f"{where}: HermiT needs Java, and no `java` is on PATH: install a Java runtime "
            "(e.g. apt-get install default-jre-headless) or load without reason=True"
        )
    import owlready2  # lazy: only reasoning needs it

    copy = Graph()
    copy += graph
    copy.remove((None, OWL.imports, None))  # everything is merged already; never download
    with tempfile.TemporaryDirectory(prefix="bahis-hermit-") as tmp:
        path = Path(tmp) / "domain.nt"
        copy.serialize(path, format="nt", encoding="utf-8")
        world = owlready2.World()
        try:
            world.get_ontology(path.as_uri()).load()
        except owlready2.OwlReadyOntologyParsingError as error:
            raise OntologyError(f"{where}: owlready2 cannot read the ontology: {error}") from None
        try:
            owlready2.sync_reasoner_hermit(world, infer_property_values=False, debug=0)
        except owlready2.OwlReadyInconsistentOntologyError:
            culprits = disjointness_clashes(graph)
            detail = f": {culprits}" if culprits else ""
            raise OntologyError(f"{where}: inconsistent under HermiT{detail}") from None
        except owlready2.OwlReadyJavaError as error:
            first = str(error).strip().splitlines()[-1:] or ["Java failed"]
            raise OntologyError(f"{where}: HermiT failed: {first[0][:200]}") from None
        unsatisfiable = sorted(
            local_name(URIRef(c.iri)) for c in world.inconsistent_classes()
            if hasattr(c, "iri") and namespace_of(URIRef(c.iri)) not in SYSTEM_NAMESPACES
        )
        if unsatisfiable:
            raise OntologyError(
                f"{where}: unsatisfiable classes under HermiT (no individual can belong to "
                f"them): {', '.join(unsatisfiable)}"
            )
        inferred = world.as_rdflib_graph().get_context(world.get_ontology(_INFERENCES))
        for subject, predicate, obj in inferred:
            if predicate not in (RDF.type, RDFS.subClassOf):
                continue
            if not (isinstance(subject, URIRef) and isinstance(obj, URIRef)):
                continue
            if {namespace_of(subject), namespace_of(obj)} & (set(foreign) | SYSTEM_NAMESPACES):
                continue
            copy.add((subject, predicate, obj))
    for triple in graph.triples((None, OWL.imports, None)):
        copy.add(triple)
    return copy


def disjointness_clashes(graph: Graph) -> str:
    """Individuals whose asserted types (with their superclasses) are declared disjoint: the
    usual cause of an inconsistent domain, named so the author knows where to look."""
    def ancestors(cls: URIRef) -> set[URIRef]:
        found, todo = {cls}, [cls]
        while todo:
            for parent in graph.objects(todo.pop(), RDFS.subClassOf):
                if isinstance(parent, URIRef) and parent not in found:
                    found.add(parent)
                    todo.append(parent)
        return found

    disjoint = {(a, b) for a, b in graph.subject_objects(OWL.disjointWith)}
    clashes = []
    subjects = {s for s in graph.subjects(RDF.type) if isinstance(s, URIRef)}
    for individual in sorted(subjects):
        types = set()
        for cls in graph.objects(individual, RDF.type):
            if isinstance(cls, URIRef):
                types |= ancestors(cls)
        for a, b in disjoint:
            if a in types and b in types:
                clashes.append(f"{local_name(individual)} is a {local_name(a)} and a "
                               f"{local_name(b)}, declared disjoint")
                break
    return "; ".join(clashes[:3])
