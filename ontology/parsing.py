"""Reading ontology files: bundled names and paths to RDF graphs, with one-line errors.

A person points bahis at a file by hand, so what can go wrong there (a missing file, a YAML file
given as ontology, a Turtle typo, OWL/XML saved from Protégé) must end in one line naming the
file and the reason, never in an rdflib traceback. Parsed files are cached per process on
(path, mtime, size): the bundled core and flat are read once, and an edited file is read again.
Callers get a fresh copy, so the cache is never visible to them.
"""

from __future__ import annotations

import functools
import re
from dataclasses import dataclass
from pathlib import Path
from xml.sax import SAXException

from rdflib import Graph
from rdflib.exceptions import Error as RdflibError

from ontology.errors import OntologyError, OntologyFileError, did_you_mean

DATA_DIR = Path(__file__).resolve().parent / "data"
CORE_FILE = DATA_DIR / "core.ttl"
ALIGNMENT_FILES = (DATA_DIR / "alignment-knowrob.ttl",)
"""Alignment files added to every domain by default (kept apart from the core)."""

FORMATS = {".ttl": "turtle", ".owl": "xml", ".rdf": "xml", ".nt": "nt", ".xml": "xml"}
"""rdflib parser per file extension."""

FORMAT_NAMES = {"turtle": "Turtle", "xml": "RDF/XML", "nt": "N-Triples"}


@dataclass(frozen=True)
class Source:
    """One ontology file to read: where it is and how to call it in messages."""

    path: Path
    display: str
    bundled: bool = False

    @property
    def format(self) -> str:
        """The rdflib parser name, from the extension."""
        return FORMATS[self.path.suffix.lower()]


def bundled_names() -> list[str]:
    """The domains that can be named by stem (``flat``, ``kitchen``), excluding core files."""
    reserved = {CORE_FILE.stem, *(p.stem for p in ALIGNMENT_FILES)}
    return sorted(
        p.stem for p in DATA_DIR.iterdir() if p.suffix in FORMATS and p.stem not in reserved
    )


def resolve(path_or_name: str | Path) -> Source:
    """A bundled name or a path as a `Source`; unknown names and extensions raise OntologyError."""
    text = str(path_or_name)
    path = Path(path_or_name)
    looks_like_path = isinstance(path_or_name, Path) or path.suffix or "/" in text or "\\" in text
    if not looks_like_path:
        for suffix in (".ttl", ".owl", ".rdf"):
            candidate = DATA_DIR / f"{text}{suffix}"
            if candidate.is_file() and text in bundled_names():
                return Source(candidate, candidate.name, bundled=True)
        hint = did_you_mean(text, bundled_names())
        known = ", ".join(bundled_names())
        extra = f" (did you mean {hint.lower()}?)" if hint else ""
        raise OntologyError(
            f"unknown ontology {text!r}{extra}: give a bundled name ({known}) or a path to a "
            ".ttl/.owl/.rdf/.nt file"
        )
    if path.suffix.lower() not in FORMATS:
        raise OntologyFileError(
            text,
            f"unsupported ontology file extension {path.suffix or '(none)'!r} "
            "(expected .ttl, .owl, .rdf or .nt)",
        )
    if not path.is_file():
        raise OntologyFileError(text, "no such ontology file")
    return Source(path, text)


def core_sources(alignment: bool = True) -> list[Source]:
    """The core file and (by default) the alignment files every domain is loaded with."""
    files = [CORE_FILE, *(ALIGNMENT_FILES if alignment else ())]
    return [Source(p, p.name, bundled=True) for p in files]


def parse(source: Source) -> Graph:
    """A fresh graph with the file's triples; unreadable files raise a one-line OntologyError."""
    try:
        stat = source.path.stat()
    except OSError as error:
        raise OntologyFileError(source.display, f"cannot read ({error.strerror})") from None
    cached = _parse_cached(str(source.path.resolve()), stat.st_mtime_ns, stat.st_size)
    if isinstance(cached, str):
        raise OntologyFileError(source.display, *_located(cached))
    graph = Graph()
    for prefix, namespace in cached.namespaces():
        graph.bind(prefix, namespace, override=True, replace=True)
    graph += cached
    return graph


@functools.lru_cache(maxsize=64)
def _parse_cached(path: str, mtime_ns: int, size: int) -> Graph | str:
    """The parsed file, or the one-line reason it could not be parsed (cached either way)."""
    del mtime_ns, size  # only part of the cache key: an edited file is parsed again
    file = Path(path)
    fmt = FORMATS[file.suffix.lower()]
    kind = FORMAT_NAMES[fmt]
    try:
        data = file.read_bytes()
    except OSError as error:
        return f"cannot read ({error.strerror})"
    if b"\x00" in data[:4096]:
        return f"not valid {kind}: a binary file, not an ontology"
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        return f"not valid {kind}: not UTF-8 text (byte {error.start})"
    if fmt == "xml" and _is_owl_xml(text):
        return (
            "not valid RDF/XML: this is OWL/XML, which bahis does not read; save it as "
            "RDF/XML or Turtle (Protégé: File > Save as)"
        )
    if fmt == "xml" and "http://www.w3.org/1999/02/22-rdf-syntax-ns#" not in text[:20000]:
        return "not valid RDF/XML: no rdf:RDF element (is this an RDF file?)"
    graph = Graph()
    try:
        graph.parse(data=text, format=fmt, publicID=file.as_uri())
    except SyntaxError as error:  # rdflib's Turtle BadSyntax
        return f"not valid {kind}: {_short_reason(error)}"
    except SAXException as error:
        return f"not valid {kind}: {_short_reason(error)}"
    except (RdflibError, ValueError, TypeError, AttributeError) as error:
        return f"not valid {kind}: {_short_reason(error)}"
    if len(graph) == 0:
        return f"not valid {kind}: no RDF triples (empty, or not an ontology)"
    return graph


def _located(reason: str) -> tuple[str, int | None]:
    """A parse failure's reason without its ``line N:`` part, and N (None without one)."""
    found = re.match(r"(not valid [^:]+: )line (\d+): (.*)", reason, re.S)
    if found is None:
        return reason, None
    return found.group(1) + found.group(3), int(found.group(2))


def _is_owl_xml(text: str) -> bool:
    head = text[:2000]
    return bool(re.search(r"<(\w+:)?Ontology\b", head)) and "rdf:RDF" not in head


def _short_reason(error: BaseException) -> str:
    """rdflib's multi-line parser message cut to what a person needs: line and reason."""
    message = str(error)
    line = re.search(r"at line (\d+)", message)
    bad = re.search(r"Bad syntax \((.*?)\) at \^", message, re.S)
    if bad:
        reason = bad.group(1)
    else:
        sax = re.match(r"[^:]*:(\d+):(\d+): (.*)", message)
        if sax:
            return f"line {sax.group(1)}: {sax.group(3).strip()}"
        reason = message.strip().splitlines()[0] if message.strip() else type(error).__name__
    reason = " ".join(reason.split())
    if len(reason) > 120:
        reason = reason[:117] + "..."
    return f"line {line.group(1)}: {reason}" if line else reason
