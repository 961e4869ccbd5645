"""The framework's own vocabulary as namespace objects.

Only core terms live here: the bundled core ontology defines them, and a
misspelt term fails loudly at import time instead of silently creating a new IRI. Nothing of
any particular domain (books, tables, colours) belongs in this module.
"""

from __future__ import annotations

from rdflib import Namespace, URIRef
from rdflib.namespace import DefinedNamespace

GRAPH_STATIC = URIRef("urn:bahis:graph:static")
GRAPH_ROBOT = URIRef("urn:bahis:graph:robot")
AGENT_GRAPH_PREFIX = "urn:bahis:graph:agent:"


def agent_graph(agent_id: str) -> URIRef:
    """The named graph holding what one human believes: ``urn:bahis:graph:agent:ID``."""
    return URIRef(AGENT_GRAPH_PREFIX + agent_id)


class BAHIS(DefinedNamespace):
    """Terms of the bundled core vocabulary ``https://w3id.org/bahis/core#``."""

    _NS = Namespace("https://w3id.org/bahis/core#")
    _fail = True

    MovableObject: URIRef
    Furniture: URIRef
    Support: URIRef
    Container: URIRef
    Room: URIRef
    Colour: URIRef
    staticAttribute: URIRef
    spatialRelation: URIRef
    perceptionRelation: URIRef
    landmarkClass: URIRef  # annotation: the classes of landmarks a spatial relation applies to
    # the commands people give (their words are the classes' labels)
    Task: URIRef
    BringTask: URIRef
    MoveTask: URIRef
    # belief bookkeeping (written by the knowledge base)
    withdrawnBelief: URIRef
    spatialDigest: URIRef
    Inference: URIRef
    BeliefRecord: URIRef
    BeliefOrigin: URIRef
    agent: URIRef
    about: URIRef
    how: URIRef
    step: URIRef
    cause: URIRef
    perceived: URIRef
    told: URIRef
    withdrawn: URIRef
    injected: URIRef


class ORO(DefinedNamespace):
    """The OpenRobots ontology terms bahis reuses (``http://kb.openrobots.org#``)."""

    _NS = Namespace("http://kb.openrobots.org#")
    _fail = True

    Human: URIRef
    Robot: URIRef
    Agent: URIRef
    Container: URIRef
    PhysicalSupport: URIRef
    isAt: URIRef
    isOn: URIRef
    isIn: URIRef
    isNextTo: URIRef
    sees: URIRef
    reaches: URIRef
    hasColor: URIRef
