"""The bundled flat and core: what the rest of bahis relies on."""

from __future__ import annotations

from pathlib import Path

import pytest
from rdflib import OWL, RDF, RDFS, Graph, URIRef

from ontology import (
    BAHIS,
    CORE_FILE,
    ORO,
    Domain,
    Kind,
    OntologyError,
    UnknownNameError,
    load_domain,
    validate_ontology,
)

FLAT = "http://example.org/flat#"
ROOMS = {"KITCHEN": "Kitchen", "LIVING_ROOM": "LivingRoom", "BEDROOM": "Bedroom"}
FURNITURE = {
    "KITCHEN_TABLE": "Table", "KITCHEN_COUNTER": "Counter", "KITCHEN_CUPBOARD": "Cupboard",
    "LIVING_ROOM_TABLE": "Table", "SHELF": "Shelf", "BEDSIDE_TABLE": "BedsideTable",
    "BED": "Bed", "TOY_BOX": "Box",
}
OBJECTS = {
    "RED_BOOK": "Book", "BROWN_BOOK": "Book", "BLUE_BOOK": "Book", "GREEN_BOOK": "Book",
    "RED_MUG": "Mug", "BLUE_MUG": "Mug", "WHITE_MUG": "Mug",
    "GREEN_BOTTLE": "Bottle", "BLUE_BOTTLE": "Bottle",
    "RED_BALL": "Ball", "YELLOW_BALL": "Ball", "BLUE_BALL": "Ball",
}


@pytest.fixture(scope="module")
def flat() -> Domain:
    return load_domain("flat")


def test_flat_is_valid_without_any_problem():
    assert validate_ontology("flat") == []


def test_namespace_is_the_domains(flat):
    assert flat.namespace == FLAT
    assert flat.iri("BROWN_BOOK") == URIRef(FLAT + "BROWN_BOOK")


def test_classes_and_kinds(flat):
    expected = {
        "Kitchen": {Kind.ROOM}, "LivingRoom": {Kind.ROOM}, "Bedroom": {Kind.ROOM},
        "Table": {Kind.SUPPORT, Kind.FURNITURE}, "BedsideTable": {Kind.SUPPORT, Kind.FURNITURE},
        "Counter": {Kind.SUPPORT, Kind.FURNITURE}, "Shelf": {Kind.SUPPORT, Kind.FURNITURE},
        "Bed": {Kind.SUPPORT, Kind.FURNITURE},
        "Cupboard": {Kind.CONTAINER, Kind.FURNITURE}, "Box": {Kind.CONTAINER, Kind.FURNITURE},
        "Book": {Kind.MOVABLE}, "Mug": {Kind.MOVABLE}, "Bottle": {Kind.MOVABLE},
        "Ball": {Kind.MOVABLE},
        # the core categories themselves
        "MovableObject": {Kind.MOVABLE}, "Furniture": {Kind.FURNITURE},
        "Support": {Kind.SUPPORT, Kind.FURNITURE}, "Container": {Kind.CONTAINER},
        "Room": {Kind.ROOM}, "Human": {Kind.HUMAN}, "Robot": {Kind.ROBOT},
    }
    assert {name: set(c.kinds) for name, c in flat.classes.items()} == expected


def test_ancestors_are_transitive(flat):
    bedside = flat.cls("BedsideTable")
    assert {URIRef(FLAT + "Table"), BAHIS.Support, BAHIS.Furniture} <= bedside.ancestors
    assert flat.is_subclass("BedsideTable", "Table")
    assert flat.is_subclass("BedsideTable", "Furniture")
    assert not flat.is_subclass("Table", "BedsideTable")
    # aligned KnowRob/SOMA classes are not bahis ancestors
    assert all("knowrob" not in a and "SOMA" not in a for a in bedside.ancestors)


def test_words_of_classes(flat):
    assert flat.cls("BedsideTable").words.label == "bedside table"
    assert set(flat.cls("BedsideTable").words.synonyms) == {"night stand", "nightstand", "bedside"}
    assert flat.cls("cup").name == "Mug"
    assert flat.cls("Night Stand").name == "BedsideTable"
    assert flat.cls("bookshelf").name == "Shelf"
    assert flat.cls("toy box").name == "Box"
    assert flat.cls("lounge").name == "LivingRoom"
    with pytest.raises(UnknownNameError, match="did you mean Book"):
        flat.cls("Bok")


def test_colour_attribute(flat):
    colour = flat.attribute("colour")
    assert colour.name == "hasColor" and colour.iri == ORO.hasColor
    assert colour.range == BAHIS.Colour and colour.functional
    assert set(colour.words.all()) == {"colour", "color"}
    assert [v.name for v in colour.values] == [
        "black", "blue", "brown", "green", "red", "white", "yellow"]
    assert colour.value("Brown").words.label == "brown"
    assert list(flat.attributes) == ["hasColor"]


def test_relations(flat):
    assert set(flat.relations) == {"isOn", "isIn", "isNextTo", "sees", "reaches"}
    on, inside, near = flat.relation("isOn"), flat.relation("isIn"), flat.relation("isNextTo")
    assert on.spatial and on.functional and not on.symmetric and ORO.isAt in on.parents
    assert inside.spatial and not inside.functional and ORO.isAt in inside.parents
    assert near.spatial and near.symmetric and not near.functional
    assert not flat.relation("sees").spatial and not flat.relation("reaches").spatial
    assert [r.name for r in flat.spatial_relations] == ["isIn", "isNextTo", "isOn"]
    assert on.words.label == "on" and "on top of" in on.words.synonyms
    assert inside.words.label == "in" and "inside" in inside.words.synonyms
    assert near.words.label == "next to" and {"beside", "near", "by"} <= set(near.words.synonyms)


def test_from_is_resolved_by_the_landmark_class(flat):
    """'from the cupboard' is isIn (a container), 'from the table' isOn (a support)."""
    holders = [r for r in flat.relations.values() if "from" in r.words.all()]
    assert {r.name for r in holders} == {"isIn", "isOn"}
    assert flat.relation("isIn").landmarks == {BAHIS.Container, BAHIS.Room}
    assert flat.relation("isOn").landmarks == {BAHIS.Support}

    def relation_for(landmark: str):
        ancestors = {flat.cls(landmark).iri} | flat.cls(landmark).ancestors
        return [r.name for r in holders if r.landmarks & ancestors]

    assert relation_for("Cupboard") == ["isIn"]
    assert relation_for("Kitchen") == ["isIn"]
    assert relation_for("BedsideTable") == ["isOn"]


def test_tasks_and_their_words(flat):
    assert set(flat.tasks) == {"BringTask", "MoveTask"}
    assert flat.task("bring").name == "BringTask"
    for word in ("fetch", "get", "give", "hand", "take me"):
        assert flat.task(word).name == "BringTask"
    for word in ("move", "put", "place", "carry"):
        assert flat.task(word).name == "MoveTask"
    with pytest.raises(UnknownNameError):
        flat.task("juggle")


def test_individuals_have_the_exact_ids_types_and_colours(flat):
    expected = {**ROOMS, **FURNITURE, **OBJECTS}
    assert {name: ind.classes for name, ind in flat.individuals.items()} == {
        name: (cls,) for name, cls in expected.items()}
    for name in OBJECTS:
        colour = name.split("_")[0].lower()
        assert dict(flat.individuals[name].attributes) == {"hasColor": colour}
    assert flat.individuals["KITCHEN"].words.label == "kitchen"
    assert flat.individuals["LIVING_ROOM"].words.all() == ("living room", "lounge")
    assert flat.individuals["LIVING_ROOM_TABLE"].words.all() == ("coffee table",)
    assert flat.individuals["BROWN_BOOK"].words is None  # named by class + colour


def test_flat_is_ambiguous_enough_for_the_study(flat):
    movable = [i for i in flat.individuals.values() if flat.is_a(i.classes[0], Kind.MOVABLE)]
    types = {i.classes[0] for i in movable}
    colours = {i.attributes["hasColor"] for i in movable}
    assert len(movable) >= 12 and len(types) >= 4 and len(colours) >= 4
    assert all(sum(i.classes[0] == t for i in movable) >= 2 for t in types)


def test_graph_holds_core_alignment_and_domain(flat):
    graph = flat.graph
    assert (BAHIS.Support, RDFS.subClassOf, BAHIS.Furniture) in graph
    knowrob = URIRef("http://knowrob.org/kb/knowrob.owl#isOntopOf")
    assert (ORO.isOn, RDFS.subPropertyOf, knowrob) in graph
    assert (URIRef(FLAT + "BROWN_BOOK"), ORO.hasColor, URIRef(FLAT + "brown")) in graph


def test_each_load_gets_its_own_graph():
    first = load_domain("flat")
    first.graph.remove((None, None, None))
    assert len(load_domain("flat").graph) > 400


def test_core_terms_all_have_labels():
    core = Graph().parse(CORE_FILE)
    kinds = (OWL.Class, OWL.ObjectProperty, OWL.DatatypeProperty, OWL.NamedIndividual)
    terms = {s for k in kinds for s in core.subjects(RDF.type, k)}
    assert len(terms) > 30
    missing = sorted(t for t in terms if (t, RDFS.label, None) not in core)
    assert missing == []
    for term in BAHIS.__annotations__:
        assert (BAHIS[term], None, None) in core, term
    for term in ORO.__annotations__:
        assert (ORO[term], None, None) in core, term


@pytest.mark.parametrize(("fmt", "suffix"), [("xml", ".owl"), ("xml", ".rdf"), ("nt", ".nt")])
def test_other_rdf_formats_give_the_same_domain(flat, tmp_path: Path, fmt, suffix):
    source = Graph().parse(Path(flat.sources[0]))
    path = tmp_path / f"flat{suffix}"
    source.serialize(path, format=fmt, encoding="utf-8")
    other = load_domain(path)
    assert other.namespace == FLAT
    assert set(other.classes) == set(flat.classes)
    assert set(other.individuals) == set(flat.individuals)
    assert other.attribute("hasColor").values == flat.attribute("hasColor").values


def test_several_files_are_merged(write_ttl):
    extra = write_ttl(
        '@prefix flat: <http://example.org/flat#> .\n'
        'flat:Vase a owl:Class ; rdfs:subClassOf bahis:MovableObject ; rdfs:label "vase" .\n'
        "flat:RED_VASE a flat:Vase ; oro:hasColor flat:red .\n"
    )
    domain = load_domain("flat", str(extra))
    assert domain.namespace == FLAT
    assert domain.individuals["RED_VASE"].attributes == {"hasColor": "red"}
    assert "BROWN_BOOK" in domain.individuals
    assert len(domain.sources) == 2


def test_unknown_bundled_name_suggests():
    with pytest.raises(OntologyError, match=r"unknown ontology 'flta' \(did you mean flat\?\)"):
        load_domain("flta")


def test_importing_ontology_does_not_import_owlready2():
    import subprocess
    import sys

    code = "import sys, ontology; ontology.load_domain('flat'); print('owlready2' in sys.modules)"
    root = Path(__file__).resolve().parents[2]
    out = subprocess.run([sys.executable, "-c", code], cwd=root, capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "False"
