"""Rules: what follows from what an agent perceives, written by the domain's author, not in code.

Three sources compile to one rule language (`ontology.rules.model`): the OWL 2 RL axioms of the
loaded ontologies (`ontology.rules.owl`), SWRL rules stored in them (`ontology.rules.swrl`), and
SPARQL CONSTRUCT files a scenario names (`ontology.rules.construct`). `ontology.load_domain`
puts the first two in `Domain.rules`; the knowledge base maintains their closure in every
agent's graph (`kb.rules`).

>>> from ontology import load_domain
>>> [r.name for r in load_domain("flat").rules if r.origin == "swrl"]
['things are in the zone of their room']
"""

from __future__ import annotations

from collections.abc import Iterable

from rdflib import OWL, RDF, Graph, URIRef

from ontology.rules.construct import SEPARATOR, read_pattern, read_rule_file
from ontology.rules.model import COMPARISONS, Atom, Rule, Term, Test, Var, render
from ontology.rules.owl import MARKER_PROPERTIES, axiom_rules
from ontology.rules.swrl import SWRL, SWRLB, swrl_rules
from ontology.schema import Schema, local_name

_BUILT_IN = frozenset({RDF.type, OWL.sameAs, OWL.differentFrom})


def undeclared(rule: Rule, properties: Iterable[URIRef], classes: Iterable[URIRef]
               ) -> str | None:
    """Why a rule names a property or class the ontology does not declare (None: it does not).

    A misspelt property in a rule would silently derive nothing (or a fact nobody reads), so it
    is an error, with the closest declared name as a hint.
    """
    from ontology.errors import did_you_mean

    properties, classes = set(properties), set(classes)
    for atom in (*rule.body, *rule.head):
        if atom.predicate not in properties and atom.predicate not in _BUILT_IN:
            hint = did_you_mean(local_name(atom.predicate), [local_name(p) for p in properties])
            extra = f" (did you mean {hint}?)" if hint else ""
            return f"unknown property {local_name(atom.predicate)}{extra}: declare it in the " \
                   "ontology (a owl:ObjectProperty)"
        if atom.predicate == RDF.type and isinstance(atom.object, URIRef) and \
                atom.object not in classes:
            hint = did_you_mean(local_name(atom.object), [local_name(c) for c in classes])
            extra = f" (did you mean {hint}?)" if hint else ""
            return f"unknown class {local_name(atom.object)}{extra}: declare it in the ontology"
    return None


def declared_terms(graph: Graph) -> tuple[set[URIRef], set[URIRef]]:
    """The properties and classes a merged ontology graph declares (what rules may name)."""
    schema = Schema(graph, frozenset())
    return schema.declared_properties(), schema.declared_classes()


__all__ = [
    "COMPARISONS",
    "MARKER_PROPERTIES",
    "SEPARATOR",
    "SWRL",
    "SWRLB",
    "Atom",
    "Rule",
    "Term",
    "Test",
    "Var",
    "axiom_rules",
    "declared_terms",
    "read_pattern",
    "read_rule_file",
    "render",
    "swrl_rules",
    "undeclared",
]
