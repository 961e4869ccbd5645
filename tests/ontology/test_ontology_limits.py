"""The limits on what an ontology file may hold, and the malformed files rdflib used to crash
or print noise on: each is one line naming the file and the reason."""

from __future__ import annotations

from pathlib import Path

import pytest

from ontology import validate_ontology
from ontology.errors import OntologyFileError
from ontology.parsing import ParseLimits, parse, resolve

FLAT = Path(__file__).resolve().parents[2] / "ontology" / "data" / "flat.ttl"


def _reason(path: Path, limits: ParseLimits | None = None) -> str:
    with pytest.raises(OntologyFileError) as error:
        parse(resolve(path), limits)
    return error.value.reason


def test_deep_turtle_nesting_is_refused_at_its_line(tmp_path: Path) -> None:
    path = tmp_path / "deep.ttl"
    path.write_text(FLAT.read_text() + "\nflat:RED_BOOK flat:p " + "( " * 200 + "1" + " )" * 200
                    + " .\n", encoding="utf-8")
    lines = FLAT.read_text().count("\n") + 2
    with pytest.raises(OntologyFileError) as error:
        parse(resolve(path))
    assert error.value.line == lines
    assert str(error.value) == (f"{resolve(path).display}:{lines}: not valid Turtle: lists or "
                                "blank nodes nested deeper than 100 levels "
                                "(ParseLimits.max_depth)")
    assert len(parse(resolve(path), ParseLimits(max_depth=300))) > 200


def test_brackets_in_strings_iris_and_comments_do_not_count(tmp_path: Path) -> None:
    path = tmp_path / "strings.ttl"
    path.write_text(FLAT.read_text() + '\nflat:RED_BOOK flat:note "' + "([" * 300 + '" .\n'
                    + "# " + "(" * 300 + "\n", encoding="utf-8")
    assert len(parse(resolve(path))) > 200


def test_an_entity_bomb_is_refused_without_expanding(tmp_path: Path) -> None:
    entities = ['<!ENTITY a0 "lol">'] + [
        f'<!ENTITY a{i} "' + f"&a{i - 1};" * 10 + '">' for i in range(1, 10)]
    path = tmp_path / "bomb.rdf"
    path.write_text(
        '<?xml version="1.0"?>\n<!DOCTYPE rdf:RDF [\n' + "\n".join(entities) + "\n]>\n"
        '<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#" '
        'xmlns:rdfs="http://www.w3.org/2000/01/rdf-schema#">\n'
        '<rdf:Description rdf:about="http://example.org/x#A"><rdfs:label>&a9;</rdfs:label>'
        "</rdf:Description></rdf:RDF>\n", encoding="utf-8")
    assert "would expand to more than 1,000,000 characters" in _reason(path)


def test_namespace_entities_as_protege_writes_them_are_read(tmp_path: Path) -> None:
    path = tmp_path / "entities.rdf"
    path.write_text(
        '<?xml version="1.0"?>\n<!DOCTYPE rdf:RDF [\n'
        '<!ENTITY rdf "http://www.w3.org/1999/02/22-rdf-syntax-ns#">\n'
        '<!ENTITY rdfs "http://www.w3.org/2000/01/rdf-schema#">\n]>\n'
        '<rdf:RDF xmlns:rdf="&rdf;" xmlns:rdfs="&rdfs;">\n'
        '<rdf:Description rdf:about="http://example.org/x#A"><rdfs:label>a</rdfs:label>'
        "</rdf:Description></rdf:RDF>\n", encoding="utf-8")
    assert len(parse(resolve(path))) == 1
    assert "would expand" in _reason(path, ParseLimits(max_entity_expansion=10))


def test_truncated_turtle_and_bad_iris_are_one_line(tmp_path: Path, capsys) -> None:
    text = FLAT.read_text()
    truncated = tmp_path / "cut.ttl"
    truncated.write_text(text[: text.index("owl:distinctMembers (") + 21], encoding="utf-8")
    assert "ends in the middle of a statement" in _reason(truncated)
    spaced = tmp_path / "space.ttl"
    spaced.write_text(text.replace("flat:RED_BOOK a", "<http://example.org/flat#RED BOOK> a"),
                      encoding="utf-8")
    assert _reason(spaced) == ("not valid Turtle: the IRI <http://example.org/flat#RED BOOK> "
                               "contains a space, which an IRI cannot hold")
    assert capsys.readouterr().err == ""  # rdflib's "does not look like a valid URI" is silenced


def test_an_oversized_file_is_refused_unread(tmp_path: Path) -> None:
    path = tmp_path / "big.ttl"
    path.write_text(FLAT.read_text() + "# x\n" * 1000, encoding="utf-8")
    assert "more than the 5,000 an ontology file may have" in _reason(
        path, ParseLimits(max_bytes=5_000))
    assert [str(p) for p in validate_ontology(path)] == []
