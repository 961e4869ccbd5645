"""Optional HermiT classification: consistency of the bundled files, inconsistency reported,
inferred types used, and a clear error when Java is missing."""

from __future__ import annotations

import shutil

import pytest
from ontology_samples import VALID_BODY

from ontology import Kind, OntologyError, load_domain

needs_java = pytest.mark.skipif(shutil.which("java") is None, reason="HermiT needs java on PATH")


@needs_java
@pytest.mark.parametrize("name", ["flat", "kitchen"])
def test_bundled_domains_are_consistent_under_hermit(name):
    domain = load_domain(name, reason=True)
    assert domain.individuals == load_domain(name).individuals


def test_disjoint_types_are_reported_without_java(write_ttl):
    path = write_ttl(VALID_BODY + "ex:Vase owl:disjointWith ex:Sideboard .\n"
                                  "ex:ODD a ex:Vase, ex:Sideboard .\n")
    with pytest.raises(OntologyError, match=r"ODD: is typed Sideboard and Vase, which the "
                                            r"ontology declares disjoint"):
        load_domain(path)


@needs_java
def test_an_inconsistency_only_hermit_sees_is_reported(write_ttl):
    """Disjointness reached through owl:equivalentClass, which the RDFS reading does not
    follow: HermiT finds it."""
    path = write_ttl(VALID_BODY + 'ex:Jug a owl:Class ; rdfs:subClassOf bahis:MovableObject ; '
                                  'rdfs:label "jug" .\n'
                                  "ex:Jar a owl:Class ; owl:equivalentClass ex:Vase .\n"
                                  "ex:Jar owl:disjointWith ex:Jug .\n"
                                  "ex:ODD a ex:Vase, ex:Jug .\n")
    load_domain(path)  # RDFS reading does not notice
    with pytest.raises(OntologyError, match=r"inconsistent under HermiT"):
        load_domain(path, reason=True)


def test_core_disjointness_is_checked(write_ttl):
    path = write_ttl(VALID_BODY + "ex:CHIMERA a ex:Vase, ex:Sideboard .\n")
    with pytest.raises(OntologyError, match=r"CHIMERA: is typed Sideboard and Vase, which the "
                                            r"ontology declares disjoint \(Furniture and "
                                            r"MovableObject are\)"):
        load_domain(path)


@needs_java
def test_hermit_infers_types(write_ttl):
    """A class defined by equivalence: HermiT finds its individuals, RDFS reading does not."""
    path = write_ttl(VALID_BODY + """
ex:BlueVase a owl:Class ; rdfs:label "blue vase" ; rdfs:subClassOf ex:Vase ;
    owl:equivalentClass [ owl:intersectionOf ( ex:Vase
        [ a owl:Restriction ; owl:onProperty oro:hasColor ; owl:hasValue ex:blue ] ) ] .
ex:SOMETHING a ex:Vase ; oro:hasColor ex:blue .
""")
    plain = load_domain(path)
    reasoned = load_domain(path, reason=True)
    assert plain.individuals["SOMETHING"].classes == ("Vase",)
    assert reasoned.individuals["SOMETHING"].classes == ("BlueVase",)
    assert reasoned.is_a("BlueVase", Kind.MOVABLE)


def test_missing_java_is_a_clear_error_on_use(monkeypatch):
    import ontology.reasoning

    monkeypatch.setattr(ontology.reasoning.shutil, "which", lambda name: None)
    load_domain("flat")  # without reasoning nothing needs Java
    with pytest.raises(OntologyError, match=r"^flat.ttl: HermiT needs Java"):
        load_domain("flat", reason=True)
