"""The kitchen domain: another ontology, other words and another attribute, no code change."""

from __future__ import annotations

from ontology import Kind, load_domain, validate_ontology


def test_kitchen_is_valid():
    assert validate_ontology("kitchen") == []


def test_kitchen_loads_with_its_own_classes_words_and_material():
    kitchen = load_domain("kitchen")
    assert kitchen.namespace == "http://example.org/kitchen#"
    movable = {c.name for c in kitchen.classes_of(Kind.MOVABLE)} - {"MovableObject"}
    assert movable == {"Cup", "Plate", "Bowl"}
    assert kitchen.cls("mug").name == "Cup"
    assert kitchen.is_a("Cupboard", Kind.CONTAINER) and kitchen.is_a("Cupboard", Kind.FURNITURE)
    assert kitchen.is_a("Counter", Kind.SUPPORT)
    material = kitchen.attribute("material")
    assert material.name == "hasMaterial" and material.functional
    assert [v.name for v in material.values] == ["ceramic", "glass", "plastic", "steel"]
    assert material.value("metal").name == "steel"
    assert set(kitchen.attributes) == {"hasColor", "hasMaterial"}
    assert kitchen.individuals["GLASS_CUP"].attributes == {"hasMaterial": "glass"}
    assert kitchen.individuals["BLUE_CUP"].attributes == {"hasMaterial": "ceramic",
                                                          "hasColor": "blue"}
    assert "Book" not in kitchen.classes


def test_a_domain_without_colours_has_no_colour_slot(write_ttl):
    path = write_ttl('ex:Vase a owl:Class ; rdfs:subClassOf bahis:MovableObject ; '
                     'rdfs:label "vase" .\n')
    domain = load_domain(path)
    assert domain.attributes == {}
    assert domain.namespace == "http://example.org/test#"
