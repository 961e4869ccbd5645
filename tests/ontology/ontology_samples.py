"""Sample Turtle snippets shared by the ontology tests (a module of its own name, not
conftest, so that it cannot clash with another package's test helpers)."""

PREFIXES = """\
@prefix ex:    <http://example.org/test#> .
@prefix bahis: <https://w3id.org/bahis/core#> .
@prefix oro:   <http://kb.openrobots.org#> .
@prefix owl:   <http://www.w3.org/2002/07/owl#> .
@prefix rdfs:  <http://www.w3.org/2000/01/rdf-schema#> .
@prefix skos:  <http://www.w3.org/2004/02/skos/core#> .
"""

VALID_BODY = """
ex:Vase a owl:Class ; rdfs:subClassOf bahis:MovableObject ; rdfs:label "vase" .
ex:Sideboard a owl:Class ; rdfs:subClassOf bahis:Support ; rdfs:label "sideboard" .
ex:blue a bahis:Colour ; rdfs:label "blue" .
ex:BLUE_VASE a ex:Vase ; oro:hasColor ex:blue .
"""
