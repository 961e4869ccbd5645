"""The line of an ontology file where a term is written, so that a problem reads like a
scenario's: ``garden.ttl:12: Rake: class has no rdfs:label``.

rdflib keeps no positions, so the file's text is scanned once for the names it writes: in
Turtle and N-Triples every ``<IRI>`` and ``prefix:local`` (expanded with the file's own
``@prefix`` lines), outside strings and comments; in RDF/XML the ``rdf:about``,
``rdf:resource`` and ``rdf:ID`` values and the element names. A term's line is the first line
where it starts a statement (its definition), else the first line that mentions it; None when
the file does not write it (a term of the core, or one built by a parser).
"""

from __future__ import annotations

import re
from pathlib import Path

from rdflib import URIRef

_TURTLE_TOKEN = re.compile(
    r'"""(?:[^"\\]|\\.|"(?!""))*"""'  # long strings (may span lines: counted below)
    r"|'''(?:[^'\\]|\\.|'(?!''))*'''"
    r'|"(?:[^"\\\n]|\\.)*"'
    r"|'(?:[^'\\\n]|\\.)*'"
    r"|<(?P<iri>[^<>\s]*)>"
    r"|(?P<comment>#[^\n]*)"
    r"|(?P<prefixed>(?<![\w:.-])(?P<prefix>[A-Za-z][\w.-]*)?:(?P<local>[\w-]*(?:\.[\w-]+)*))"
    r"|(?P<newline>\n)"
    r"|(?P<end>[.;,\[\]()])"
)
_PREFIX = re.compile(r"(?:@prefix|PREFIX)\s+([A-Za-z][\w.-]*)?:\s*<([^>]*)>", re.IGNORECASE)
_XMLNS = re.compile(r'xmlns:([\w.-]+)\s*=\s*"([^"]*)"')
_XML_BASE = re.compile(r'xml:base\s*=\s*"([^"]*)"')
_XML_NAME = re.compile(
    r'<(?P<tag>[\w.-]+:[\w.-]+)|rdf:(?P<attr>about|resource|ID)\s*=\s*"(?P<value>[^"]*)"')


class TermLines:
    """Where each term is first defined and first mentioned in one file."""

    def __init__(self, defined: dict[str, int], mentioned: dict[str, int]) -> None:
        self._defined = defined
        self._mentioned = mentioned

    @classmethod
    def read(cls, path: Path, fmt: str) -> TermLines:
        """Scan a file (``fmt`` is rdflib's parser name: turtle, nt, xml); an unreadable file
        locates nothing."""
        try:
            text = path.read_text(encoding="utf-8-sig", errors="replace")
        except OSError:
            return cls({}, {})
        if fmt == "xml":
            return cls(*_scan_xml(text))
        return cls(*_scan_turtle(text))

    def line(self, term: URIRef | str | None) -> int | None:
        """The line defining ``term``, else the first one mentioning it, else None."""
        if term is None:
            return None
        key = str(term)
        return self._defined.get(key) or self._mentioned.get(key)

    def mention(self, term: URIRef | str | None) -> int | None:
        """The first line mentioning ``term`` anywhere (as subject, predicate or object)."""
        if term is None:
            return None
        key = str(term)
        return self._mentioned.get(key) or self._defined.get(key)


def _scan_turtle(text: str) -> tuple[dict[str, int], dict[str, int]]:
    prefixes = {(m.group(1) or ""): m.group(2) for m in _PREFIX.finditer(text)}
    defined: dict[str, int] = {}
    mentioned: dict[str, int] = {}
    line = 1
    at_start = True  # the next name starts a statement (it is a subject)
    for match in _TURTLE_TOKEN.finditer(text):
        kind = match.lastgroup
        token = match.group(0)
        if kind == "newline":
            line += 1
            continue
        if kind == "comment":
            continue
        if kind == "end":
            if token == ".":
                at_start = True
            continue
        iri = None
        if kind == "iri":
            iri = match.group("iri")
        elif kind == "prefixed" or match.group("prefixed"):
            namespace = prefixes.get(match.group("prefix") or "")
            if namespace is not None:
                iri = namespace + match.group("local")
        if iri is not None:
            mentioned.setdefault(iri, line)
            if at_start:
                defined.setdefault(iri, line)
        at_start = False
        line += token.count("\n")
    return defined, mentioned


def _scan_xml(text: str) -> tuple[dict[str, int], dict[str, int]]:
    prefixes = {m.group(1): m.group(2) for m in _XMLNS.finditer(text)}
    base_match = _XML_BASE.search(text)
    base = base_match.group(1) if base_match else ""
    defined: dict[str, int] = {}
    mentioned: dict[str, int] = {}
    for number, row in enumerate(text.splitlines(), 1):
        for match in _XML_NAME.finditer(row):
            if match.group("tag"):
                prefix, _, local = match.group("tag").partition(":")
                if prefix in prefixes:
                    mentioned.setdefault(prefixes[prefix] + local, number)
                continue
            value = match.group("value")
            attr = match.group("attr")
            if attr == "ID":
                iri = (base.split("#")[0] + "#" + value) if base else value
            elif value.startswith("#"):
                iri = base.split("#")[0] + value
            else:
                iri = value
            mentioned.setdefault(iri, number)
            if attr in ("about", "ID"):
                defined.setdefault(iri, number)
    return defined, mentioned


__all__ = ["TermLines"]
