"""Reading ontology files: bundled names and paths to RDF graphs, with one-line errors.

A person points bahis at a file by hand, so what can go wrong there (a missing file, a YAML file
given as ontology, a Turtle typo, OWL/XML saved from Protégé) must end in one line naming the
file and the reason, never in an rdflib traceback. Parsed files are cached per process on
(path, mtime, size): the bundled core and flat are read once, and an edited file is read again.
Callers get a fresh copy, so the cache is never visible to them.

Files are checked against `ParseLimits` before the parser sees them: their size, how deep
Turtle's lists and blank nodes nest (rdflib's parser recurses and overflows the stack near
1,000 levels), and how much an RDF/XML file's entity declarations would expand (a 1 KB
"billion laughs" file otherwise runs for minutes). External entities are never fetched. After
parsing, every IRI is checked, since rdflib accepts ``<http://x/a b>`` (with a warning printed
as noise) and the knowledge base's store then refuses it.
"""

from __future__ import annotations

import functools
import logging
import re
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from xml.sax import SAXException

from rdflib import Graph, URIRef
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
class ParseLimits:
    """What one ontology file may hold; beyond any of these it is refused in one line.

    Attributes:
        max_bytes: the size of the file (the bundled domains are a few KB; large
            ontologies such as SOMA are a few MB).
        max_depth: how deep Turtle's ``( )`` lists and ``[ ]`` blank nodes may nest.
        max_entity_expansion: how many characters an RDF/XML file's ``<!ENTITY>`` references
            may expand to in all (Protégé writes a few short namespace entities).
    """

    max_bytes: int = 16 * 1024 * 1024
    max_depth: int = 100
    max_entity_expansion: int = 1_000_000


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


def parse(source: Source, limits: ParseLimits | None = None) -> Graph:
    """A fresh graph with the file's triples; unreadable files raise a one-line OntologyError.

    Args:
        source: the file.
        limits: what the file may hold (`ParseLimits`; the defaults when None).
    """
    try:
        stat = source.path.stat()
    except OSError as error:
        raise OntologyFileError(source.display, f"cannot read ({error.strerror})") from None
    cached = _parse_cached(str(source.path.resolve()), stat.st_mtime_ns, stat.st_size,
                           limits or ParseLimits())
    if isinstance(cached, str):
        raise OntologyFileError(source.display, *_located(cached))
    graph = Graph()
    for prefix, namespace in cached.namespaces():
        graph.bind(prefix, namespace, override=True, replace=True)
    graph += cached
    return graph


@functools.lru_cache(maxsize=64)
def _parse_cached(path: str, mtime_ns: int, size: int, limits: ParseLimits) -> Graph | str:
    """The parsed file, or the one-line reason it could not be parsed (cached either way)."""
    del mtime_ns  # only part of the cache key: an edited file is parsed again
    file = Path(path)
    fmt = FORMATS[file.suffix.lower()]
    kind = FORMAT_NAMES[fmt]
    if size > limits.max_bytes:
        return (f"too large: {size:,} bytes, more than the {limits.max_bytes:,} an ontology file "
                "may have (ParseLimits.max_bytes)")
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
    beyond = _xml_entities(text, limits) if fmt == "xml" else _turtle_depth(text, limits)
    if beyond is not None:
        return f"not valid {kind}: {beyond}"
    graph = Graph()
    try:
        with _rdflib_warnings_silenced():
            graph.parse(data=text, format=fmt, publicID=file.as_uri())
    except SyntaxError as error:  # rdflib's Turtle BadSyntax
        return f"not valid {kind}: {_short_reason(error)}"
    except SAXException as error:
        return f"not valid {kind}: {_short_reason(error)}"
    except (RdflibError, ValueError, TypeError, AttributeError) as error:
        return f"not valid {kind}: {_short_reason(error)}"
    except IndexError:  # rdflib's Turtle parser reading past the end of a truncated file
        return f"not valid {kind}: the file ends in the middle of a statement (truncated?)"
    except RecursionError:  # nesting the depth check could not see (a form it does not scan)
        return f"not valid {kind}: nested too deeply to read"
    if len(graph) == 0:
        return f"not valid {kind}: no RDF triples (empty, or not an ontology)"
    bad = _bad_iri(graph)
    if bad is not None:
        return f"not valid {kind}: {bad}"
    return graph


_IRI_FORBIDDEN = re.compile(r'[\x00-\x20<>"{}|^`\\]')
"""Characters RFC 3987 does not allow anywhere in an IRI (a space among them)."""


def _bad_iri(graph: Graph) -> str | None:
    """Why one of the graph's IRIs is not an IRI (the first found), or None."""
    for triple in graph:
        for term in triple:
            if isinstance(term, URIRef):
                match = _IRI_FORBIDDEN.search(term)
                if match:
                    what = "a space" if match.group() == " " else repr(match.group())
                    return f"the IRI <{str(term)[:80]}> contains {what}, which an IRI cannot hold"
    return None


@contextmanager
def _rdflib_warnings_silenced() -> Iterator[None]:
    """rdflib logs "does not look like a valid URI" for every bad IRI it reads; `_bad_iri`
    reports the first in the file's one-line error instead."""
    logger = logging.getLogger("rdflib")
    level = logger.level
    logger.setLevel(logging.ERROR)
    try:
        yield
    finally:
        logger.setLevel(level)


_TURTLE_TOKEN = re.compile(
    r'"""(?:[^"\\]|\\.|"(?!""))*"""'
    r"|'''(?:[^'\\]|\\.|'(?!''))*'''"
    r'|"(?:[^"\\\n]|\\.)*"'
    r"|'(?:[^'\\\n]|\\.)*'"
    r"|<[^<>\s]*>|#[^\n]*|[(\[{]|[)\]}]"
)
"""Strings, IRIs and comments (skipped whole, so brackets inside them do not count), and the
brackets themselves."""


def _turtle_depth(text: str, limits: ParseLimits) -> str | None:
    """Why the file nests too deeply (with the line), or None."""
    depth = 0
    for match in _TURTLE_TOKEN.finditer(text):
        token = match.group()
        if token in "([{":
            depth += 1
            if depth > limits.max_depth:
                line = text.count("\n", 0, match.start()) + 1
                return (f"line {line}: lists or blank nodes nested deeper than "
                        f"{limits.max_depth} levels (ParseLimits.max_depth)")
        elif token in ")]}":
            depth -= 1
    return None


_ENTITY = re.compile(
    r"<!ENTITY\s+(%\s+)?([^\s%>]+)\s+(?:\"([^\"]*)\"|'([^']*)'|(SYSTEM|PUBLIC)\b[^>]*)\s*>"
)
_REFERENCE = re.compile(r"&([A-Za-z_][\w.-]*);")


def _xml_entities(text: str, limits: ParseLimits) -> str | None:
    """Why the file's entity declarations are refused (external or parameter entities, or
    references that would expand beyond the limit), or None."""
    values: dict[str, str] = {}
    for match in _ENTITY.finditer(text):
        parameter, name, double, single, external = match.groups()
        if external or parameter:
            what = "an external" if external else "a parameter"
            return f"{what} entity (<!ENTITY {'% ' if parameter else ''}{name} ...>) is not read"
        values[name] = double if double is not None else single
    if not values and "<!ENTITY" not in text:
        return None
    if not values:
        return "an entity declaration bahis cannot check (<!ENTITY ...>) is not read"
    sizes: dict[str, int] = {}

    def size(name: str, seen: frozenset[str]) -> int:
        if name not in values:  # a predefined entity (&amp;) or an unknown one (XML's error)
            return 1
        if name in seen:  # a recursive entity never ends
            return limits.max_entity_expansion + 1
        if name not in sizes:
            total = len(_REFERENCE.sub("", values[name]))
            for ref in _REFERENCE.findall(values[name]):
                total += size(ref, seen | {name})
                if total > limits.max_entity_expansion:
                    break
            sizes[name] = total
        return sizes[name]

    body = text[text.rfind("]>") + 2:]
    expansion = 0
    for ref in _REFERENCE.findall(body):
        expansion += size(ref, frozenset())
        if expansion > limits.max_entity_expansion:
            return (f"its entity references would expand to more than "
                    f"{limits.max_entity_expansion:,} characters "
                    "(ParseLimits.max_entity_expansion; an entity bomb?)")
    return None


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
