"""Every malformed ontology ends in a Problem / one-line OntologyError naming file and term."""

from __future__ import annotations

from pathlib import Path

import pytest
from ontology_samples import PREFIXES, VALID_BODY

from ontology import OntologyError, Problem, Severity, load_domain, validate_ontology


def errors(path: Path) -> list[Problem]:
    return [p for p in validate_ontology(path) if p.is_error]


def test_a_valid_small_domain_has_no_problem(write_ttl):
    path = write_ttl(VALID_BODY)
    assert validate_ontology(path) == []
    assert load_domain(path).individuals["BLUE_VASE"].classes == ("Vase",)


# ---------------------------------------------------------------- unreadable files
@pytest.mark.parametrize(
    "name,content,reason",
    [
        ("typo.ttl", PREFIXES + "ex:a ex:b ex:c\nex:d ex:e ex:f .\n",
         ":8: not valid Turtle: expected '.'"),
        ("scenario.ttl", "name: flat\nrooms: []\n", ":1: not valid Turtle: Prefix"),
        ("picture.ttl", b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR", "not valid Turtle: a binary file"),
        ("latin1.ttl", "@prefix ex: <http://e#> . ex:a ex:b \"caf\xe9\" .".encode("latin-1"),
         "not valid Turtle: not UTF-8"),
        ("empty.ttl", PREFIXES, "no RDF triples"),
        ("page.owl", "<html><body>hello</body></html>", "not valid RDF/XML: no rdf:RDF element"),
        ("broken.rdf", '<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#">\n<a',
         ":2: not valid RDF/XML: "),
        ("owlxml.owl", '<?xml version="1.0"?>\n<Ontology xmlns="http://www.w3.org/2002/07/owl#"/>',
         "OWL/XML"),
        ("bad.nt", "<http://a> <http://b> .\n", "not valid N-Triples"),
    ],
)
def test_unreadable_files_name_the_file_and_the_reason(tmp_path: Path, name, content, reason):
    path = tmp_path / name
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content, encoding="utf-8")
    problems = validate_ontology(path)
    assert len(problems) == 1 and problems[0].file == str(path)
    assert reason in f"{str(path)}:{problems[0].line}: {problems[0].message}" or \
        reason in problems[0].message
    assert str(problems[0]).startswith(f"{path}:") and reason in str(problems[0])
    with pytest.raises(OntologyError) as raised:
        load_domain(path)
    message = str(raised.value)
    assert message.startswith(f"{path}:") and reason in message
    assert "\n" not in message and "Traceback" not in message


@pytest.mark.parametrize("name", ["flat.yaml", "picture.png", "notes"])
def test_unknown_extensions_are_refused(tmp_path: Path, name):
    path = tmp_path / name
    path.write_text("name: flat\n", encoding="utf-8")
    with pytest.raises(OntologyError, match=rf"^{path}: unsupported ontology file extension"):
        load_domain(path)
    assert "unsupported" in validate_ontology(path)[0].message


def test_missing_file(tmp_path: Path):
    with pytest.raises(OntologyError, match="no such ontology file"):
        load_domain(tmp_path / "nothere.ttl")


# ---------------------------------------------------------------- convention violations
VIOLATIONS = [
    ("ex:Pot a owl:Class ; rdfs:subClassOf bahis:MovableObject .",
     "Pot", 'class has no rdfs:label (the word people use for it): add rdfs:label "pot"'),
    ("ex:Gnome a owl:Class ; rdfs:label \"gnome\" .\nex:G1 a ex:Gnome .",
     "Gnome", "class is the type of G1 but is not under any core term"),
    ("ex:V2 a ex:Vaze .", "V2", "typed with unknown class Vaze (did you mean Vase?)"),
    ("ex:Size a owl:Class .\nex:hasSize a owl:ObjectProperty ; rdfs:subPropertyOf "
     'bahis:staticAttribute ; rdfs:label "size" ; rdfs:range ex:Size .',
     "hasSize", "attribute's range Size has no values"),
    ('ex:hasWeight a owl:ObjectProperty ; rdfs:subPropertyOf bahis:staticAttribute ; '
     'rdfs:label "weight" .', "hasWeight", "attribute has no rdfs:range"),
    ("ex:hasShape a owl:ObjectProperty ; rdfs:subPropertyOf bahis:staticAttribute ; "
     "rdfs:range ex:Shape .\nex:round a ex:Shape ; rdfs:label \"round\" .",
     "hasShape", "attribute has no rdfs:label"),
    ("ex:purple a bahis:Colour .", "purple", "value of hasColor has no rdfs:label"),
    ("ex:V3 a ex:Vase ; oro:hasColor ex:bleu .", "V3", "hasColor value bleu is not a Colour "
                                                      "(did you mean blue?)"),
    ('ex:V4 a ex:Vase ; oro:hasColor "blue" .', "V4", "hasColor value is the literal 'blue'"),
    ("ex:V5 a ex:Vase ; ex:hasColour ex:blue .", "V5",
     "uses undeclared property hasColour"),
    ("ex:V6 a ex:Vase ; oro:hasColour ex:blue .", "V6",
     "uses undeclared property hasColour (did you mean hasColor?)"),
    ("ex:red a bahis:Colour ; rdfs:label \"red\" .\nex:V7 a ex:Vase ; oro:hasColor ex:blue, "
     "ex:red .", "V7", "hasColor is functional but has 2 values"),
    ("ex:isUnder a owl:ObjectProperty ; rdfs:subPropertyOf bahis:spatialRelation .",
     "isUnder", "relation has no rdfs:label"),
    ("ex:CleanTask a owl:Class ; rdfs:subClassOf bahis:Task .", "CleanTask",
     "task has no rdfs:label"),
    ('<http://example.org/other#Vase> a owl:Class ; rdfs:subClassOf bahis:MovableObject ; '
     'rdfs:label "urn" .', "Vase", "local name Vase names several terms"),
    # what no reasoner would accept, found without Java
    ('ex:Jug a owl:Class ; rdfs:label "jug" ;\n    rdfs:subClassOf bahis:MoveableObject .', "Jug",
     "refers to bahis:MoveableObject, which the core does not define (did you mean "
     "bahis:MovableObject?)"),
    ('ex:Jug a owl:Class ; rdfs:subClassOf ex:Pitcher ; rdfs:label "jug" .\n'
     'ex:Pitcher a owl:Class ; rdfs:subClassOf ex:Ewer, bahis:MovableObject ; rdfs:label "p" .\n'
     'ex:Ewer a owl:Class ; rdfs:subClassOf ex:Jug ; rdfs:label "ewer" .', "Ewer",
     "rdfs:subClassOf cycle: Ewer -> Jug -> Pitcher -> Ewer"),
    ('ex:size a owl:Class, owl:ObjectProperty ; rdfs:label "size" .', "size",
     "is both a class and a property"),
    ('ex:Jug a owl:Class ; rdfs:subClassOf bahis:MovableObject ; rdfs:label "jug" .\n'
     'ex:Jug owl:disjointWith ex:Jug .', "Jug", "class is declared disjoint with itself"),
    ('ex:Jug a owl:Class ; rdfs:subClassOf ex:Vase, ex:Sideboard ; rdfs:label "jug" .', "Jug",
     "class is under both Furniture and MovableObject, which are disjoint"),
    ('ex:Urn a owl:Class ; rdfs:subClassOf bahis:MovableObject ; rdfs:label "urn" .\n'
     'ex:Urn owl:disjointWith ex:Vase .\nex:ODD a ex:Urn, ex:Vase .', "ODD",
     "is typed Urn and Vase, which the ontology declares disjoint: nothing can be both"),
]


@pytest.mark.parametrize("body,term,message", VIOLATIONS, ids=[v[1] for v in VIOLATIONS])
def test_violations_name_file_and_term(write_ttl, body, term, message):
    path = write_ttl(VALID_BODY + body + "\n")
    found = [p for p in errors(path) if p.term == term]
    assert found, validate_ontology(path)
    assert found[0].file == str(path)
    assert message in found[0].message
    assert str(found[0]).startswith(f"{path}:{found[0].line}: {term}: ")
    written = path.read_text(encoding="utf-8").splitlines()[found[0].line - 1]
    if "core does not define" in message:  # the line of the misspelt term itself
        assert "bahis:MoveableObject" in written
    else:
        assert term in written  # the line that writes the term
    with pytest.raises(OntologyError) as raised:
        load_domain(path)
    assert str(raised.value).startswith(f"{path}:") and "\n" not in str(raised.value)


def test_every_problem_is_reported_at_once(write_ttl):
    path = write_ttl(VALID_BODY + "\n".join(body for body, _, _ in VIOLATIONS[:6]) + "\n")
    terms = {p.term for p in errors(path)}
    assert {"Pot", "Gnome", "V2", "hasSize", "hasWeight", "hasShape"} <= terms
    with pytest.raises(OntologyError, match=r"and \d+ more errors: `bahis validate FILE`"):
        load_domain(path)


# ---------------------------------------------------------------- warnings
def test_confusing_words_are_warnings(write_ttl):
    path = write_ttl(VALID_BODY + 'ex:Urn a owl:Class ; rdfs:subClassOf bahis:MovableObject ; '
                                  'rdfs:label "urn" ; skos:altLabel "vase" .\n')
    problems = validate_ontology(path)
    assert [p.severity for p in problems] == [Severity.WARNING]
    assert "the word 'vase' names several terms: Urn (class), Vase (class)" in problems[0].message
    assert str(problems[0]).startswith(f"{path}:{problems[0].line}: Urn: warning: ")
    load_domain(path)  # warnings do not stop loading


def test_a_class_outside_the_core_that_nobody_uses_is_a_warning(write_ttl):
    path = write_ttl(VALID_BODY + 'ex:Idea a owl:Class ; rdfs:label "idea" .\n')
    problems = validate_ontology(path)
    assert [(p.term, p.severity) for p in problems] == [("Idea", Severity.WARNING)]


def test_an_individual_named_like_its_class_is_not_confusing(write_ttl):
    path = write_ttl(VALID_BODY + 'ex:Hall a owl:Class ; rdfs:subClassOf bahis:Room ; '
                                  'rdfs:label "hall" .\nex:HALL a ex:Hall ; rdfs:label "hall" .\n')
    assert validate_ontology(path) == []


def test_a_file_with_nothing_for_bahis_is_a_warning(write_ttl):
    path = write_ttl('ex:thing rdfs:label "thing" .\n')
    problems = validate_ontology(path)
    assert any("declares no class under the core terms" in p.message for p in problems)
    assert all(p.severity is Severity.WARNING for p in problems)
