"""A corpus of malformed scenario and ontology files: what a careless or hostile author writes.

Each case is one or more files derived from the bundled flat (its scenario YAML and its Turtle
domain), broken in one way: bombs (billion laughs, alias and merge bombs, an RDF/XML entity
bomb), deep nesting, NUL bytes, truncation, huge numbers, bad IRIs, oversized files, cycles and
contradictions. Every file must give one line on stderr and exit code 2 from ``bahis validate``,
``bahis facts`` and ``bahis demo``, quickly and in bounded memory
(``test_malformed_files.py``).

Run it to look at the files::

    python tests/malformed/malformed_corpus.py OUT_DIR
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
FLAT_YAML = REPO / "scenarios" / "data" / "flat.yaml"
FLAT_TTL = REPO / "ontology" / "data" / "flat.ttl"


@dataclass(frozen=True)
class Case:
    """One malformed input.

    Attributes:
        name: the case's id (also the stem of its files).
        kind: ``"scenario"`` (the broken file is the YAML) or ``"ontology"`` (the broken file
            is the domain; a copy of the flat scenario points at it for facts and demo).
        suffix: the broken file's suffix.
        make: the broken file's bytes.
        semantic: the file parses but says something impossible (a contradiction the
            validator must find) rather than being unreadable.
    """

    name: str
    kind: str
    suffix: str
    make: Callable[[], bytes]
    semantic: bool = False


def _flat_yaml() -> str:
    return FLAT_YAML.read_text(encoding="utf-8")


def _flat_ttl() -> str:
    return FLAT_TTL.read_text(encoding="utf-8")


def _yaml(body: str) -> bytes:
    return body.encode("utf-8")


def _with_section(text: str, key: str, value: str) -> str:
    """The flat scenario with one more top-level key (``tasks:`` and the like are known keys)."""
    return text + f"\n{key}: {value}\n"


# ------------------------------------------------------------------ scenario files


def nul_byte() -> bytes:
    text = _flat_yaml()
    cut = text.index("furniture:")
    return _yaml(text[:cut] + "\x00" + text[cut:])


def deep_flow_sequence() -> bytes:
    depth = 1000
    return _yaml("ontology: flat\nrooms: " + "[" * depth + "]" * depth + "\n")


def deep_flow_mapping() -> bytes:
    depth = 800
    return _yaml("ontology: flat\nrooms: " + "{a: " * depth + "1" + "}" * depth + "\n")


def deep_block_nesting() -> bytes:
    depth = 600
    body = "".join(" " * (i + 1) + f"k{i}:\n" for i in range(depth)) + " " * (depth + 1) + "x\n"
    return _yaml("ontology: flat\nrooms:\n" + body)


def huge_integer() -> bytes:
    text = _flat_yaml().replace("shape: {box: [1.2, 0.8, 0.75]}",
                                "shape: {box: [1" + "0" * 309 + ", 0.8, 0.75]}", 1)
    return _yaml(text)


def huge_float() -> bytes:
    text = _flat_yaml().replace("position: [2.0, 3.0]", "position: [1e400, 3.0]", 1)
    return _yaml(text)


def billion_laughs() -> bytes:
    lines = ["ontology: flat", 'a0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    for i in range(1, 10):
        lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]")
    lines.append("rooms: *a9")
    return _yaml("\n".join(lines) + "\n")


def alias_bomb() -> bytes:
    big = "[" + ", ".join(f"x{i}" for i in range(2000)) + "]"
    lines = ["ontology: flat", f"big: &big {big}", "rooms: [" + ", ".join(["*big"] * 5000) + "]"]
    return _yaml("\n".join(lines) + "\n")


def merge_bomb() -> bytes:
    lines = ["ontology: flat", "m0: &m0 {a: 1, b: 2}"]
    for i in range(1, 25):
        lines.append(f"m{i}: &m{i} {{<<: [*m{i - 1}, *m{i - 1}], k{i}: {i}}}")
    lines.append("rooms: [*m24]")
    return _yaml("\n".join(lines) + "\n")


def recursive_alias() -> bytes:
    return _yaml("ontology: flat\nrooms: &r [*r]\n")


def truncated_yaml() -> bytes:
    text = _flat_yaml()
    cut = text.index("objects:") + 60
    return _yaml(text[:cut])


def not_utf8_yaml() -> bytes:
    return _flat_yaml().replace("flat-swap", "flat-\udcff", 1).encode("utf-8", "surrogateescape")


def binary_yaml() -> bytes:
    return bytes(range(256)) * 64


def oversized_yaml() -> bytes:
    # a valid scenario padded with a comment to just over the default size limit
    filler = "# " + "x" * 1000 + "\n"
    return _yaml(_flat_yaml() + filler * (17 * 1024))


def huge_furniture() -> bytes:
    text = _flat_yaml().replace("shape: {box: [1.0, 0.6, 0.45]}",
                                "shape: {box: [1e200, 0.6, 0.45]}", 1)
    return _yaml(text)


def huge_position() -> bytes:
    text = _flat_yaml().replace("position: [7.5, 3.75]", "position: [1e200, 3.75]", 1)
    return _yaml(text)


def huge_integer_digits() -> bytes:
    text = _flat_yaml().replace("yaw_deg: 0", "yaw_deg: " + "7" * 5000, 1)
    return _yaml(text)


def bad_namespace_iri() -> bytes:
    return _yaml(_flat_yaml().replace("ontology: flat",
                                      'ontology: flat\nnamespace: "http://example.org/fl<a>t#"', 1))


def unknown_tag() -> bytes:
    return _yaml(_flat_yaml().replace("ontology: flat", "ontology: !!python/object:os.system ls",
                                      1))


# ------------------------------------------------------------------ ontology files


def _ttl(text: str) -> bytes:
    return text.encode("utf-8")


def deep_list_ttl() -> bytes:
    depth = 5000
    return _ttl(_flat_ttl() + "\nflat:RED_BOOK flat:deep " + "( " * depth + "1" + " )" * depth
                + " .\n")


def deep_bnode_ttl() -> bytes:
    depth = 5000
    return _ttl(_flat_ttl() + "\nflat:RED_BOOK flat:deep " + "[ flat:deep " * depth + "1"
                + " ]" * depth + " .\n")


def truncated_ttl() -> bytes:
    text = _flat_ttl()
    cut = text.index("flat:Mug a owl:Class") + len("flat:Mug a owl:Cl")
    return _ttl(text[:cut])


def truncated_in_list_ttl() -> bytes:
    text = _flat_ttl()
    cut = text.index("owl:distinctMembers (") + len("owl:distinctMembers (")
    return _ttl(text[:cut])


def iri_with_space_ttl() -> bytes:
    return _ttl(_flat_ttl().replace("flat:RED_BOOK a owl:NamedIndividual",
                                    "<http://example.org/flat#RED BOOK> a owl:NamedIndividual",
                                    1))


def nul_ttl() -> bytes:
    text = _flat_ttl()
    cut = text.index("flat:Kitchen a owl:Class")
    return _ttl(text[:cut] + "\x00" + text[cut:])


def oversized_ttl() -> bytes:
    filler = "# " + "x" * 1000 + "\n"
    return _ttl(_flat_ttl() + filler * (17 * 1024))


def entity_bomb_rdf() -> bytes:
    entities = ['<!ENTITY lol "lol">']
    for i in range(1, 10):
        previous = "lol" if i == 1 else f"lol{i - 1}"
        entities.append(f'<!ENTITY lol{i} "' + f"&{previous};" * 10 + '">')
    return (
        '<?xml version="1.0"?>\n<!DOCTYPE rdf:RDF [\n' + "\n".join(entities) + "\n]>\n"
        '<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#"\n'
        '         xmlns:rdfs="http://www.w3.org/2000/01/rdf-schema#">\n'
        '  <rdf:Description rdf:about="http://example.org/flat#RED_BOOK">\n'
        "    <rdfs:label>&lol9;</rdfs:label>\n"
        "  </rdf:Description>\n</rdf:RDF>\n"
    ).encode()


def external_entity_rdf() -> bytes:
    return (
        b'<?xml version="1.0"?>\n<!DOCTYPE rdf:RDF [ <!ENTITY xxe SYSTEM "file:///etc/passwd"> ]>\n'
        b'<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#"\n'
        b'         xmlns:rdfs="http://www.w3.org/2000/01/rdf-schema#">\n'
        b'  <rdf:Description rdf:about="http://example.org/flat#RED_BOOK">\n'
        b"    <rdfs:label>&xxe;</rdfs:label>\n"
        b"  </rdf:Description>\n</rdf:RDF>\n"
    )


def truncated_rdf() -> bytes:
    return (
        b'<?xml version="1.0"?>\n'
        b'<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#"\n'
        b'         xmlns:rdfs="http://www.w3.org/2000/01/rdf-schema#">\n'
        b'  <rdf:Description rdf:about="http://example.org/flat#RED_BOOK">\n'
        b"    <rdfs:label>red bo"
    )


def bad_ntriples() -> bytes:
    return b"<http://example.org/flat#A> <http://example.org/flat#p> <http://example.org/fl\n"


def subclass_cycle_ttl() -> bytes:
    return _ttl(_flat_ttl() + "\nflat:Book rdfs:subClassOf flat:Novel .\n"
                "flat:Novel a owl:Class ; rdfs:subClassOf flat:Book ; rdfs:label \"novel\" .\n")


def class_also_property_ttl() -> bytes:
    return _ttl(_flat_ttl() + "\nflat:Book a owl:ObjectProperty .\n")


def self_disjoint_ttl() -> bytes:
    return _ttl(_flat_ttl() + "\nflat:Book owl:disjointWith flat:Book .\n")


def disjoint_individual_ttl() -> bytes:
    return _ttl(_flat_ttl() + "\nflat:RED_BOOK a flat:Mug .\n")


CASES: tuple[Case, ...] = (
    Case("nul_byte", "scenario", ".yaml", nul_byte),
    Case("deep_flow_sequence", "scenario", ".yaml", deep_flow_sequence),
    Case("deep_flow_mapping", "scenario", ".yaml", deep_flow_mapping),
    Case("deep_block_nesting", "scenario", ".yaml", deep_block_nesting),
    Case("huge_integer", "scenario", ".yaml", huge_integer),
    Case("huge_float", "scenario", ".yaml", huge_float),
    Case("billion_laughs", "scenario", ".yaml", billion_laughs),
    Case("alias_bomb", "scenario", ".yaml", alias_bomb),
    Case("merge_bomb", "scenario", ".yaml", merge_bomb),
    Case("recursive_alias", "scenario", ".yaml", recursive_alias),
    Case("truncated_yaml", "scenario", ".yaml", truncated_yaml),
    Case("not_utf8_yaml", "scenario", ".yaml", not_utf8_yaml),
    Case("binary_yaml", "scenario", ".yaml", binary_yaml),
    Case("oversized_yaml", "scenario", ".yaml", oversized_yaml),
    Case("huge_integer_digits", "scenario", ".yaml", huge_integer_digits),
    Case("bad_namespace_iri", "scenario", ".yaml", bad_namespace_iri),
    Case("unknown_tag", "scenario", ".yaml", unknown_tag),
    Case("huge_position", "scenario", ".yaml", huge_position),
    Case("huge_furniture", "scenario", ".yaml", huge_furniture, semantic=True),
    Case("deep_list_ttl", "ontology", ".ttl", deep_list_ttl),
    Case("deep_bnode_ttl", "ontology", ".ttl", deep_bnode_ttl),
    Case("truncated_ttl", "ontology", ".ttl", truncated_ttl),
    Case("truncated_in_list_ttl", "ontology", ".ttl", truncated_in_list_ttl),
    Case("iri_with_space_ttl", "ontology", ".ttl", iri_with_space_ttl),
    Case("nul_ttl", "ontology", ".ttl", nul_ttl),
    Case("oversized_ttl", "ontology", ".ttl", oversized_ttl),
    Case("entity_bomb_rdf", "ontology", ".rdf", entity_bomb_rdf),
    Case("external_entity_rdf", "ontology", ".rdf", external_entity_rdf),
    Case("truncated_rdf", "ontology", ".rdf", truncated_rdf),
    Case("bad_ntriples", "ontology", ".nt", bad_ntriples),
    Case("subclass_cycle_ttl", "ontology", ".ttl", subclass_cycle_ttl, semantic=True),
    Case("class_also_property_ttl", "ontology", ".ttl", class_also_property_ttl, semantic=True),
    Case("self_disjoint_ttl", "ontology", ".ttl", self_disjoint_ttl, semantic=True),
    Case("disjoint_individual_ttl", "ontology", ".ttl", disjoint_individual_ttl, semantic=True),
)
"""Every case, scenario files first."""


@dataclass(frozen=True)
class Written:
    """A case on disk: the file ``bahis validate`` checks and the scenario facts/demo load."""

    case: Case
    validate: Path
    scenario: Path


def write_case(case: Case, out: Path) -> Written:
    """Writes one case's files into ``out`` (created when missing)."""
    out.mkdir(parents=True, exist_ok=True)
    broken = out / f"{case.name}{case.suffix}"
    broken.write_bytes(case.make())
    if case.kind == "scenario":
        return Written(case, broken, broken)
    scenario = out / f"{case.name}.scenario.yaml"
    scenario.write_text(
        _flat_yaml().replace("ontology: flat", f"ontology: {broken.name}", 1), encoding="utf-8"
    )
    return Written(case, broken, scenario)


def write_corpus(out: Path) -> list[Written]:
    """Writes every case into ``out``."""
    return [write_case(case, out) for case in CASES]


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: python tests/malformed/malformed_corpus.py OUT_DIR")
    for written in write_corpus(Path(sys.argv[1])):
        print(written.validate)
