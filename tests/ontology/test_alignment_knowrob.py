"""The KnowRob/SOMA bridge names only terms that exist, of the right kind, in the generation it
targets, and none of the mappings that made the flat and the kitchen inconsistent with SOMA.

CI has no network, so the real files are not read here: `VERIFIED` lists the terms as they
were checked in them (KnowRob 2.x ``owl/knowrob.owl``; SOMA 2024 ``owl/SOMA-OBJ.owl`` and its
``owl/DUL.owl``). With ``BAHIS_SOMA_OWL`` set to the ``owl/`` folder of a SOMA clone, the last
test also runs HermiT on the real files (examples/check_knowrob_bridge.py, docs/knowrob.md).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from rdflib import OWL, RDF, RDFS, Graph, Namespace, URIRef

from ontology.parsing import ALIGNMENT_FILES
from ontology.vocabulary import BAHIS, ORO

KNOWROB = Namespace("http://knowrob.org/kb/knowrob.owl#")
SOMA = Namespace("http://www.ease-crc.org/ont/SOMA.owl#")
DUL = Namespace("http://www.ontologydesignpatterns.org/ont/dul/DUL.owl#")
ROOT = Path(__file__).resolve().parents[2]

VERIFIED: dict[URIRef, URIRef] = {
    # KnowRob 2.x, owl/knowrob.owl: each a sub-property of dul:hasLocation
    KNOWROB.isOntopOf: OWL.ObjectProperty,
    KNOWROB.isInsideOf: OWL.ObjectProperty,
    KNOWROB.isNextTo: OWL.ObjectProperty,
    # SOMA-OBJ.owl: domain and range dul:PhysicalObject; isInsideOf transitive
    SOMA.isOntopOf: OWL.ObjectProperty,
    SOMA.isInsideOf: OWL.ObjectProperty,
    SOMA.isDepositOf: OWL.ObjectProperty,
    SOMA.containsObject: OWL.ObjectProperty,
    SOMA.hasColor: OWL.ObjectProperty,  # range soma:Color, a per-object quality
    SOMA.DesignedContainer: OWL.Class,  # a dul:DesignedArtifact
    SOMA.DesignedFurniture: OWL.Class,
    SOMA.Room: OWL.Class,  # a dul:PhysicalPlace
    SOMA.ColorRegion: OWL.Class,  # a dul:PhysicalAttribute (a Region)
    SOMA.Color: OWL.Class,  # unsatisfiable in SOMA itself
    SOMA.Container: OWL.Class,  # a Role (dul:Role): disjoint from dul:PhysicalObject
    # DUL.owl
    DUL.hasLocation: OWL.ObjectProperty,
    DUL.nearTo: OWL.ObjectProperty,  # symmetric
    DUL.PhysicalObject: OWL.Class,
    DUL.PhysicalPlace: OWL.Class,
    DUL.PhysicalAgent: OWL.Class,  # an Agent and a PhysicalObject
    DUL.NaturalPerson: OWL.Class,  # a Person and a PhysicalAgent
}
"""Every KnowRob/SOMA/DUL term as found in the real files, with its kind."""

NEVER_IN_KNOWROB_2 = {
    KNOWROB.nextTo,  # in no KnowRob version
    KNOWROB.Container, KNOWROB.FurniturePiece, KNOWROB.RoomInAConstruction,  # 1.x only
    KNOWROB.Person, KNOWROB.Robot,
}
WRONG_TARGETS = {
    (BAHIS.Container, RDFS.subClassOf, SOMA.Container),  # a Role, not a physical container
    (BAHIS.Colour, RDFS.subClassOf, SOMA.Color),  # a per-object quality
    (ORO.hasColor, RDFS.subPropertyOf, SOMA.hasColor),  # points at that quality
}


@pytest.fixture(scope="module")
def bridge() -> Graph:
    graph = Graph()
    for path in ALIGNMENT_FILES:
        graph.parse(path)
    return graph


def foreign_terms(graph: Graph) -> set[URIRef]:
    terms = {t for triple in graph for t in triple if isinstance(t, URIRef)}
    return {t for t in terms if str(t).startswith((str(KNOWROB), str(SOMA), str(DUL)))}


def test_every_foreign_term_exists_and_is_declared_as_what_it_is(bridge: Graph) -> None:
    terms = foreign_terms(bridge)
    assert terms, "the bridge names no KnowRob, SOMA or DUL term"
    unknown = sorted(str(t) for t in terms - set(VERIFIED))
    assert unknown == [], f"not in the verified terms: {unknown}"
    wrong = sorted(str(t) for t in terms if (t, RDF.type, VERIFIED[t]) not in bridge)
    assert wrong == [], f"not declared as the kind they are: {wrong}"


def test_no_knowrob_1_term_and_no_wrong_soma_target(bridge: Graph) -> None:
    assert foreign_terms(bridge) & NEVER_IN_KNOWROB_2 == set()
    assert [t for t in WRONG_TARGETS if t in bridge] == []
    assert (None, None, SOMA.Container) not in bridge
    assert (None, None, SOMA.Color) not in bridge


def test_the_mappings_a_knowrob_2_user_needs(bridge: Graph) -> None:
    expected = [
        (ORO.isOn, RDFS.subPropertyOf, KNOWROB.isOntopOf),
        (ORO.isOn, RDFS.subPropertyOf, SOMA.isOntopOf),
        (ORO.isIn, RDFS.subPropertyOf, KNOWROB.isInsideOf),
        (ORO.isIn, RDFS.subPropertyOf, SOMA.isInsideOf),
        (ORO.isNextTo, RDFS.subPropertyOf, KNOWROB.isNextTo),
        (ORO.isAt, RDFS.subPropertyOf, DUL.hasLocation),
        (BAHIS.Container, RDFS.subClassOf, SOMA.DesignedContainer),
        (BAHIS.Furniture, RDFS.subClassOf, SOMA.DesignedFurniture),
        (BAHIS.Room, RDFS.subClassOf, SOMA.Room),
        (BAHIS.Colour, RDFS.subClassOf, SOMA.ColorRegion),
        (BAHIS.MovableObject, RDFS.subClassOf, DUL.PhysicalObject),
    ]
    assert [t for t in expected if t not in bridge] == []
    # a functional oro:isOn must not make KnowRob's and SOMA's relations functional
    assert (ORO.isOn, OWL.equivalentProperty, None) not in bridge


def test_it_says_which_generation_it_targets() -> None:
    text = ALIGNMENT_FILES[0].read_text(encoding="utf-8")
    assert "KnowRob 2.x" in text and "SOMA 2024" in text and "docs/knowrob.md" in text


@pytest.mark.skipif(not os.environ.get("BAHIS_SOMA_OWL"),
                    reason="set BAHIS_SOMA_OWL to the owl/ folder of a SOMA clone (and have Java)"
                    " to check the bridge with HermiT on the real files")
@pytest.mark.parametrize("scenario", ["flat", "examples/kitchen.yaml"])
def test_consistent_with_the_real_soma(scenario: str) -> None:
    command = [sys.executable, str(ROOT / "examples" / "check_knowrob_bridge.py"),
               os.environ["BAHIS_SOMA_OWL"], "--scenario", str(ROOT / scenario)
               if scenario.endswith(".yaml") else scenario]
    run = subprocess.run(command, capture_output=True, text=True, cwd=ROOT, check=False,
                         env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert run.stdout.startswith("consistent (") and "none unsatisfiable" in run.stdout, (
        run.stdout + run.stderr
    )
