"""Domain ontologies: the bundled core vocabulary and flat domain, and the loader that turns any
conforming OWL/Turtle file into a validated `Domain`.

>>> from ontology import load_domain, Kind
>>> flat = load_domain("flat")
>>> [c.name for c in flat.classes_of(Kind.MOVABLE) if c.name != "MovableObject"]
['Ball', 'Book', 'Bottle', 'Mug']
"""

from ontology.domain import (
    Attribute,
    AttributeValue,
    Domain,
    DomainClass,
    DomainIndividual,
    Kind,
    Relation,
    Words,
)
from ontology.errors import (
    BahisError,
    OntologyError,
    OntologyFileError,
    RuleError,
    UnknownNameError,
    did_you_mean,
)
from ontology.loader import load_domain, validate_ontology
from ontology.parsing import CORE_FILE, bundled_names
from ontology.validation import Problem, Severity
from ontology.vocabulary import BAHIS, GRAPH_ROBOT, GRAPH_STATIC, ORO, agent_graph

__all__ = [
    "Attribute",
    "AttributeValue",
    "BAHIS",
    "BahisError",
    "CORE_FILE",
    "Domain",
    "DomainClass",
    "DomainIndividual",
    "GRAPH_ROBOT",
    "GRAPH_STATIC",
    "Kind",
    "ORO",
    "OntologyError",
    "OntologyFileError",
    "Problem",
    "Relation",
    "RuleError",
    "Severity",
    "UnknownNameError",
    "Words",
    "agent_graph",
    "bundled_names",
    "did_you_mean",
    "load_domain",
    "validate_ontology",
]
