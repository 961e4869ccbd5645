"""What a knowledge base needs from a store (`Backend`), and the helpers every store shares.

A store is anything that runs the knowledge base's SPARQL texts and applies its writes: the
bundled ones are in `kb.stores` (rdflib memory, Oxigraph in process) and `kb.sparql_store`
(any SPARQL 1.1 Query + Update endpoint); a third party registers its own with
`kb.stores.register_store`.

Cells of a result row are strings (the IRI, or the lexical form of a literal) or None when the
variable is unbound: the knowledge base only ever asks for things whose kind it knows.
"""

from __future__ import annotations

import contextlib
import warnings
from collections.abc import Iterable, Iterator, Mapping
from pathlib import Path
from types import MappingProxyType
from typing import Protocol, TypeGuard, TypeVar

import pyoxigraph as ox
from rdflib import BNode, Dataset, Literal, URIRef
from rdflib.term import Node

from kb.errors import KnowledgeBaseError
from kb.query_check import prefixed

Quad = tuple[Node, Node, Node, URIRef]
"""(subject, predicate, object, graph) in rdflib terms."""
Row = tuple[str | None, ...]
"""One result row: each cell the IRI or literal's lexical form, or None when unbound."""

FORMATS: Mapping[str, tuple[str, ox.RdfFormat]] = MappingProxyType(
    {"trig": ("trig", ox.RdfFormat.TRIG), "nquads": ("nquads", ox.RdfFormat.N_QUADS)}
)
"""Dataset formats: our name -> (rdflib's plugin name, Oxigraph's format)."""


class Backend(Protocol):
    """The operations a knowledge base needs from a store."""

    name: str

    @property
    def dataset(self) -> Dataset:
        """The rdflib Dataset over the store."""

    @property
    def hash_joins(self) -> bool:
        """Whether the store hashes MINUS and evaluates LATERAL per row (Oxigraph): the
        divergence query then uses the digests (`kb.divergence.digest_query`)."""

    @property
    def shared(self) -> bool:
        """Whether other processes may write the same store (a SPARQL server): the knowledge
        base then checks `changed_elsewhere` before it trusts what it mirrors, and retries a
        write that raised `kb.errors.StoreConflict`."""

    def changed_elsewhere(self) -> bool:
        """Whether someone else wrote the store since this backend last wrote or asked
        (always False for a store only this process can open)."""

    def select(self, query: str) -> list[Row]:
        """Runs one of the knowledge base's own SELECT queries."""

    def select_bound(self, query: str, bindings: Iterable[Mapping[str, URIRef]]) -> list[Row]:
        """Runs one SELECT once per set of initial variable bindings; rows concatenated."""

    def run(
        self, query: str, prefixes: Mapping[str, str], *, max_rows: int | None = None,
        compact: bool = False,
    ) -> bool | tuple[list[str], list[Row]]:
        """Runs a user's raw query: a bool for ASK, (variables, rows) otherwise.

        Args:
            query: the text (already through `kb.query_check.check_query`).
            prefixes: the preset prefixes.
            max_rows: stop and raise once more rows than this come (None: no cap).
            compact: write IRIs under a preset prefix as ``prefix:local``.
        """

    def apply(self, remove: Iterable[Quad], add: Iterable[Quad]) -> None:
        """Removes then adds quads, as one transaction where the store has them."""

    def compact(self) -> None:
        """Gives back the memory that removed quads still hold, where the store keeps it."""

    def quads(self) -> Iterator[tuple[str, str, str, str]]:
        """Every quad as N-Triples strings (Oxigraph's formatting for every store, so plain and
        xsd:string literals compare equal), for comparison and counting."""

    def dump(self, path: Path, fmt: str, prefixes: Mapping[str, str]) -> None:
        """Writes the whole dataset to ``path`` in format ``fmt`` (a key of FORMATS)."""

    def load(self, path: Path, fmt: str) -> None:
        """Adds the quads of a dataset file; raises KnowledgeBaseError when it is corrupt."""

    def is_empty(self) -> bool:
        """Whether the store holds no quad at all (a new store, not a reopened one)."""

    def close(self) -> None:
        """Releases the store (the on-disk lock of an Oxigraph directory, a connection)."""


@contextlib.contextmanager
def rdflib_quiet() -> Iterator[None]:
    """Silence exactly the DeprecationWarnings rdflib 7.6 raises from its own internals.

    ``Dataset.query/update``, ``serialize(format="trig")`` and ``contexts()`` warn about
    rdflib's own use of ``Dataset.default_context``/``contexts``; the caller can do
    nothing about them. Every other warning still reaches the user.
    """
    with warnings.catch_warnings():
        warnings.filterwarnings(
            "ignore",
            message=r"Dataset\.(default_context|contexts) is deprecated",
            category=DeprecationWarning,
        )
        warnings.filterwarnings(
            "ignore", message=r".*ConjunctiveGraph is deprecated", category=DeprecationWarning
        )
        yield


def one_line(error: BaseException | str, limit: int = 200) -> str:
    """An exception's message squeezed onto one line (parsers print whole grammars)."""
    text = " ".join(str(error).split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


def bound(rows: Iterable[Row]) -> list[tuple[str, ...]]:
    """The rows of a query that binds every variable it selects (the knowledge base's own
    queries without OPTIONAL), typed as such.

    Raises:
        KnowledgeBaseError: a cell is unbound: the query is not of that kind.
    """
    found: list[tuple[str, ...]] = []
    for row in rows:
        if not _all_bound(row):
            raise KnowledgeBaseError(f"a query left a variable unbound: {row!r}")
        found.append(row)
    return found


def _all_bound(row: Row) -> TypeGuard[tuple[str, ...]]:
    return None not in row


OxTerm = ox.NamedNode | ox.BlankNode | ox.Literal
"""An Oxigraph term a quad's object may be."""


_NAMED: dict[str, ox.NamedNode] = {}
_NAMED_MAX = 50_000


def _named(iri: str) -> ox.NamedNode:
    """The Oxigraph IRI of a string, made once: a write converts the same few hundred names
    of a world over and over, and a lookup costs less than building the term. (The terms are
    immutable values; the table is emptied when it grows past `_NAMED_MAX`, since provenance
    records and digests bring new IRIs all the time.)"""
    node = _NAMED.get(iri)
    if node is None:
        if len(_NAMED) >= _NAMED_MAX:
            _NAMED.clear()
        node = _NAMED[iri] = ox.NamedNode(iri)
    return node


def to_ox(term: Node) -> OxTerm:
    """The Oxigraph term of an rdflib one."""
    if isinstance(term, URIRef):
        return _named(str(term))
    if isinstance(term, Literal):
        if term.language:
            return ox.Literal(str(term), language=term.language)
        datatype = ox.NamedNode(str(term.datatype)) if term.datatype else None
        return ox.Literal(str(term), datatype=datatype)
    if isinstance(term, BNode):
        return ox.BlankNode(str(term))
    raise KnowledgeBaseError(f"cannot store the RDF term {term!r}")


def ox_quad(s: Node, p: Node, o: Node, g: Node) -> ox.Quad:
    """The Oxigraph quad of an rdflib one (a literal only as the object)."""
    return ox.Quad(_ox_resource(s), _ox_iri(p), to_ox(o), _ox_resource(g))


_QUADS: dict[Quad, ox.Quad] = {}
_QUADS_MAX = 16_384


def ox_quads(quads: Iterable[Quad]) -> list[ox.Quad]:
    """The Oxigraph quads of rdflib ones (`ox_quad`), each made once: the perception loop
    writes and removes the same quads of a world over and over (an object put back where it
    was, a human seeing again what she saw, a simulator's world reset to the same state), and
    a lookup of the rdflib tuple costs a quarter of building the quad.

    Valid because an Oxigraph quad is an immutable value that depends only on the four rdflib
    terms, and the key compares them as rdflib does: same type and same text, and for a
    literal the same datatype. Quads whose object has a language tag are not kept (rdflib's
    literal equality ignores the tag's case, which the quad keeps). The table is emptied
    when it holds `_QUADS_MAX` quads (provenance records bring new ones all the time), so it
    stays within a few megabytes.
    """
    table, terms = _QUADS, _TERMS
    found: list[ox.Quad] = []
    append = found.append
    for quad in quads:
        converted = table.get(quad)
        if converted is None:
            s, p, o, g = quad
            subject, graph = terms.get(s), terms.get(g)
            predicate = terms.get(p)
            if type(predicate) is not ox.NamedNode:
                predicate = _ox_iri(p)
            # `type() is` first: a negative isinstance against rdflib's ABCs costs a microsecond
            iri = type(o) is URIRef
            obj: OxTerm | None = terms.get(o)
            if obj is None:
                obj = _resource(o) if iri or not isinstance(o, Literal) else to_ox(o)
            converted = ox.Quad(_resource(s) if subject is None else subject, predicate, obj,
                                _resource(g) if graph is None else graph)
            if iri or not (isinstance(o, Literal) and o.language):
                if len(table) >= _QUADS_MAX:
                    table.clear()
                table[quad] = converted
        append(converted)
    return found


_TERMS: dict[Node, ox.NamedNode | ox.BlankNode] = {}
"""The Oxigraph IRI or blank node of an rdflib one, found by the rdflib term itself: the write
path hands over the same term objects again and again, so the lookup is by identity, without
copying the text as `_named` does. Emptied like `_NAMED`."""


def _resource(term: Node) -> ox.NamedNode | ox.BlankNode:
    """`_ox_resource`, remembered in `_TERMS`."""
    node = _ox_resource(term)
    if len(_TERMS) >= _NAMED_MAX:
        _TERMS.clear()
    _TERMS[term] = node
    return node


def _ox_resource(term: Node) -> ox.NamedNode | ox.BlankNode:
    if isinstance(term, URIRef):
        return _named(str(term))
    if isinstance(term, BNode):
        return ox.BlankNode(str(term))
    raise KnowledgeBaseError(f"a subject or graph must be an IRI or a blank node, got {term!r}")


def _ox_iri(term: Node) -> ox.NamedNode:
    if isinstance(term, URIRef):
        return _named(str(term))
    raise KnowledgeBaseError(f"a predicate must be an IRI, got {term!r}")


def ox_value(term: OxTerm | ox.Triple | None) -> str | None:
    """A result cell: the IRI, blank node id or literal's lexical form, None when unbound."""
    return None if term is None or isinstance(term, ox.Triple) else term.value


def quad_text(quad: ox.Quad) -> str:
    """The quad in SPARQL Update syntax (``GRAPH <g> { s p o }``): N-Triples terms are valid
    SPARQL terms."""
    return f"GRAPH {quad.graph_name} {{ {quad.subject} {quad.predicate} {quad.object} }}"


def solutions(result: ox.QuerySolutions | ox.QueryBoolean | ox.QueryTriples) -> ox.QuerySolutions:
    """The solutions of one of the knowledge base's own SELECT queries."""
    if not isinstance(result, ox.QuerySolutions):
        raise KnowledgeBaseError("expected the solutions of a SELECT query")
    return result


def raw_result(
    result: ox.QuerySolutions | ox.QueryBoolean | ox.QueryTriples,
    prefixes: Mapping[str, str] | None = None, *, max_rows: int | None = None,
    compact: bool = False,
) -> bool | tuple[list[str], list[Row]]:
    """A user's query result from Oxigraph's objects (`Backend.run`): a bool for ASK,
    subject/predicate/object rows for CONSTRUCT and DESCRIBE, variables and rows otherwise;
    past ``max_rows`` rows it raises (`capped`), and with ``compact`` IRIs under one of
    ``prefixes`` are written ``prefix:local``."""

    def cell(term: OxTerm | ox.Triple | None) -> str | None:
        if compact and prefixes and isinstance(term, ox.NamedNode):
            return prefixed(term.value, prefixes)
        return str(term) if isinstance(term, ox.Triple) else ox_value(term)

    if isinstance(result, ox.QueryBoolean):
        return bool(result)
    if isinstance(result, ox.QueryTriples):
        triples: list[Row] = [(cell(t.subject), cell(t.predicate), cell(t.object))
                              for t in capped(result, max_rows)]
        return ["subject", "predicate", "object"], triples
    variables = [v.value for v in result.variables]
    return variables, [tuple(cell(t) for t in solution) for solution in capped(result, max_rows)]


T = TypeVar("T")


def capped(items: Iterable[T], max_rows: int | None) -> Iterator[T]:
    """The items of a streamed result, raising once there are more than ``max_rows`` (the
    store stops computing the rest)."""
    for count, item in enumerate(items, start=1):
        if max_rows is not None and count > max_rows:
            raise KnowledgeBaseError(
                f"the query gives more than {max_rows:,} rows and was stopped (max_rows; "
                "bahis sparql --max-rows N): add a LIMIT, or allow more"
            )
        yield item
