"""The pluggable RDF stores behind a knowledge base, registered by name.

Both stores hold one `rdflib.Dataset` (so the rest of rdflib's tooling works on either), but
each runs the knowledge base's queries and writes the way that is fast on it:

- ``"memory"``: rdflib's memory store; SPARQL texts are parsed once and kept (rdflib parses
  slowly, DESIGN.md), writes are plain ``add``/``remove``.
- ``"oxigraph"``: Oxigraph through oxrdflib (``Dataset(store=OxigraphStore(...))``), in memory
  or on disk. Queries go to the Oxigraph store as strings (LIBRARIES.md: a prepared rdflib
  query on this store silently falls back to rdflib's slow evaluator), results come back as
  Oxigraph terms without rdflib's conversion, and a write is one SPARQL update (one
  transaction).

Cells of a result row are strings (the IRI, or the lexical form of a literal) or None when the
variable is unbound: the knowledge base only ever asks for things whose kind it knows.
"""

from __future__ import annotations

import contextlib
import warnings
from collections.abc import Callable, Iterable, Iterator, Mapping
from pathlib import Path
from types import MappingProxyType
from typing import NoReturn, Protocol, TypeGuard

import pyoxigraph as ox
from oxrdflib import OxigraphStore
from pyparsing import ParseException
from rdflib import BNode, Dataset, Graph, Literal, URIRef
from rdflib.exceptions import ParserError
from rdflib.plugins.parsers.notation3 import BadSyntax
from rdflib.plugins.sparql.processor import prepareQuery
from rdflib.plugins.sparql.sparql import Query
from rdflib.query import Result, ResultRow
from rdflib.term import Node

from kb.config import KBConfig
from kb.errors import KnowledgeBaseError, UnknownNameError

Quad = tuple[Node, Node, Node, URIRef]
"""(subject, predicate, object, graph) in rdflib terms."""
Row = tuple[str | None, ...]
"""One result row: each cell the IRI or literal's lexical form, or None when unbound."""

FORMATS: Mapping[str, tuple[str, ox.RdfFormat]] = MappingProxyType(
    {"trig": ("trig", ox.RdfFormat.TRIG), "nquads": ("nquads", ox.RdfFormat.N_QUADS)}
)
"""Dataset formats: our name -> (rdflib's plugin name, Oxigraph's format)."""

_PREPARED_CACHE_SIZE = 512


@contextlib.contextmanager
def rdflib_quiet() -> Iterator[None]:
    """Silence exactly the DeprecationWarnings rdflib 7.6 raises from its own internals.

    LIBRARIES.md: ``Dataset.query/update``, ``serialize(format="trig")`` and ``contexts()``
    warn about rdflib's own use of ``Dataset.default_context``/``contexts``; the caller can do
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


def one_line(error: BaseException, limit: int = 200) -> str:
    """An exception's message squeezed onto one line (parsers print whole grammars)."""
    text = " ".join(str(error).split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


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

    def select(self, query: str) -> list[Row]:
        """Runs one of the knowledge base's own SELECT queries."""

    def select_bound(self, query: str, bindings: Iterable[Mapping[str, URIRef]]) -> list[Row]:
        """Runs one SELECT once per set of initial variable bindings; rows concatenated."""

    def run(self, query: str, prefixes: Mapping[str, str]) -> bool | tuple[list[str], list[Row]]:
        """Runs a user's raw query: a bool for ASK, (variables, rows) otherwise."""

    def apply(self, remove: Iterable[Quad], add: Iterable[Quad]) -> None:
        """Removes then adds quads, as one transaction where the store has them."""

    def quads(self) -> Iterator[tuple[str, str, str, str]]:
        """Every quad as N-Triples strings (Oxigraph's formatting for both stores, so plain and
        xsd:string literals compare equal), for comparison and counting."""

    def dump(self, path: Path, fmt: str, prefixes: Mapping[str, str]) -> None:
        """Writes the whole dataset to ``path`` in format ``fmt`` (a key of FORMATS)."""

    def load(self, path: Path, fmt: str) -> None:
        """Adds the quads of a dataset file; raises KnowledgeBaseError when it is corrupt."""

    def is_empty(self) -> bool:
        """Whether the store holds no quad at all (a new store, not a reopened one)."""

    def close(self) -> None:
        """Releases the store (the on-disk lock of an Oxigraph directory)."""

    def compact(self) -> None:
        """Gives back the memory that removed quads still hold, where the store keeps it."""


class MemoryBackend:
    """rdflib's pure-Python memory store (no dependency beyond rdflib, slow on big graphs)."""

    name = "memory"
    hash_joins = False

    def __init__(self, config: KBConfig) -> None:
        if config.path is not None:
            raise KnowledgeBaseError(
                f"store 'memory' cannot live on disk (path={config.path}): use store='oxigraph'"
            )
        self.dataset = Dataset(store="Memory")
        self._graphs: dict[URIRef, Graph] = {}
        self._prepared: dict[str, Query] = {}
        # rdflib reports some errors in users' queries (an undeclared prefix) as a bare
        # Exception; an empty Oxigraph store checks the syntax first, with a clear message.
        self._checker = ox.Store()

    def _graph(self, iri: URIRef) -> Graph:
        graph = self._graphs.get(iri)
        if graph is None:
            graph = self._graphs[iri] = self.dataset.graph(iri)
        return graph

    def _prepare(self, query: str, prefixes: Mapping[str, str] | None = None) -> Query:
        prepared = self._prepared.get(query) if prefixes is None else None
        if prepared is None:
            prepared = prepareQuery(query, initNs=dict(prefixes or {}))
            if prefixes is None:
                if len(self._prepared) >= _PREPARED_CACHE_SIZE:
                    self._prepared.clear()
                self._prepared[query] = prepared
        return prepared

    def select(self, query: str) -> list[Row]:
        with rdflib_quiet():
            return _result_rows(self.dataset.query(self._prepare(query)))

    def select_bound(self, query: str, bindings: Iterable[Mapping[str, URIRef]]) -> list[Row]:
        prepared = self._prepare(query)
        rows: list[Row] = []
        with rdflib_quiet():
            for binding in bindings:
                rows += _result_rows(self.dataset.query(prepared, initBindings=dict(binding)))
        return rows

    def run(self, query: str, prefixes: Mapping[str, str]) -> bool | tuple[list[str], list[Row]]:
        try:
            self._checker.query(query, prefixes=dict(prefixes))
        except SyntaxError as error:
            raise KnowledgeBaseError(f"SPARQL syntax error: {one_line(error)}") from None
        try:
            prepared = self._prepare(query, prefixes)
        except ParseException as error:
            raise KnowledgeBaseError(f"SPARQL syntax error: {one_line(error)}") from None
        try:
            with rdflib_quiet():
                result = self.dataset.query(prepared)
                if result.type == "ASK":
                    return bool(result.askAnswer)
                if result.type in ("CONSTRUCT", "DESCRIBE"):
                    graph = result.graph if result.graph is not None else ()
                    triples: list[Row] = [(str(s), str(p), str(o)) for s, p, o in graph]
                    return ["subject", "predicate", "object"], triples
                variables = [str(v) for v in result.vars or ()]
                return variables, _result_rows(result)
        except OSError as error:  # e.g. a SERVICE clause whose endpoint cannot be reached
            raise KnowledgeBaseError(f"SPARQL query failed: {one_line(error)}") from None

    def apply(self, remove: Iterable[Quad], add: Iterable[Quad]) -> None:
        for s, p, o, g in remove:
            self._graph(g).remove((s, p, o))
        additions = [(s, p, o, self._graph(g)) for s, p, o, g in add]
        if additions:
            self.dataset.addN(additions)

    def quads(self) -> Iterator[tuple[str, str, str, str]]:
        for graph in list(self.dataset.graphs()):
            for s, p, o in graph:
                yield (
                    str(_to_ox(s)),
                    str(_to_ox(p)),
                    str(_to_ox(o)),
                    str(_to_ox(graph.identifier)),
                )

    def dump(self, path: Path, fmt: str, prefixes: Mapping[str, str]) -> None:
        for prefix, namespace in prefixes.items():
            self.dataset.bind(prefix, namespace, override=True)
        with rdflib_quiet():
            self.dataset.serialize(destination=str(path), format=FORMATS[fmt][0])

    def load(self, path: Path, fmt: str) -> None:
        try:
            with rdflib_quiet():
                self.dataset.parse(source=str(path), format=FORMATS[fmt][0])
        except (BadSyntax, ParserError, SyntaxError, ValueError) as error:
            # ValueError includes UnicodeDecodeError (a binary file)
            raise KnowledgeBaseError(f"{path}: not a valid {fmt} file: {one_line(error)}") from None
        self._graphs.clear()

    def is_empty(self) -> bool:
        return all(len(g) == 0 for g in self.dataset.graphs())

    def close(self) -> None:
        self._graphs.clear()

    def compact(self) -> None:
        """Nothing to do: rdflib's memory store frees removed triples."""


def _to_ox(term: Node) -> ox.NamedNode | ox.BlankNode | ox.Literal:
    if isinstance(term, URIRef):
        return ox.NamedNode(str(term))
    if isinstance(term, Literal):
        if term.language:
            return ox.Literal(str(term), language=term.language)
        datatype = ox.NamedNode(str(term.datatype)) if term.datatype else None
        return ox.Literal(str(term), datatype=datatype)
    if isinstance(term, BNode):
        return ox.BlankNode(str(term))
    raise KnowledgeBaseError(f"cannot store the RDF term {term!r}")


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


def _result_rows(result: Result) -> list[Row]:
    """The rows of an rdflib SELECT result, each cell a string or None (unbound)."""
    return [
        tuple(None if v is None else str(v) for v in row)
        for row in result
        if isinstance(row, ResultRow)
    ]


def _ox_quad(s: Node, p: Node, o: Node, g: Node) -> ox.Quad:
    """The Oxigraph quad of an rdflib one (a literal only as the object)."""
    return ox.Quad(_ox_resource(s), _ox_iri(p), _to_ox(o), _ox_resource(g))


def _ox_resource(term: Node) -> ox.NamedNode | ox.BlankNode:
    if isinstance(term, URIRef):
        return ox.NamedNode(str(term))
    if isinstance(term, BNode):
        return ox.BlankNode(str(term))
    raise KnowledgeBaseError(f"a subject or graph must be an IRI or a blank node, got {term!r}")


def _ox_iri(term: Node) -> ox.NamedNode:
    if isinstance(term, URIRef):
        return ox.NamedNode(str(term))
    raise KnowledgeBaseError(f"a predicate must be an IRI, got {term!r}")


def _ox_value(term: ox.NamedNode | ox.BlankNode | ox.Literal | None) -> str | None:
    return None if term is None else term.value


def _solutions(result: ox.QuerySolutions | ox.QueryBoolean | ox.QueryTriples) -> ox.QuerySolutions:
    """The solutions of one of the knowledge base's own SELECT queries."""
    if not isinstance(result, ox.QuerySolutions):
        raise KnowledgeBaseError("expected the solutions of a SELECT query")
    return result


class OxigraphBackend:
    """Oxigraph (Rust) through oxrdflib: in memory, or persistent in ``config.path``."""

    name = "oxigraph"
    hash_joins = True

    def __init__(self, config: KBConfig) -> None:
        try:
            self._store = ox.Store(str(config.path)) if config.path is not None else ox.Store()
        except OSError as error:
            raise KnowledgeBaseError(
                f"{config.path}: cannot open the Oxigraph store: {one_line(error)}"
            ) from None
        self._rdflib_store = OxigraphStore(store=self._store)
        self.dataset = Dataset(store=self._rdflib_store)
        self._in_memory = config.path is None

    def select(self, query: str) -> list[Row]:
        # a list inside tuple(): 30% faster than a generator on the divergence rows
        solutions = _solutions(self._store.query(query))
        return [tuple([None if t is None else t.value for t in row]) for row in solutions]

    def select_bound(self, query: str, bindings: Iterable[Mapping[str, URIRef]]) -> list[Row]:
        rows: list[Row] = []
        for binding in bindings:
            subs: dict[ox.Variable, ox.NamedNode | ox.BlankNode | ox.Literal | ox.Triple] = {
                ox.Variable(k): ox.NamedNode(str(v)) for k, v in binding.items()
            }
            solutions = _solutions(self._store.query(query, substitutions=subs))
            rows += [tuple(_ox_value(t) for t in solution) for solution in solutions]
        return rows

    def run(self, query: str, prefixes: Mapping[str, str]) -> bool | tuple[list[str], list[Row]]:
        try:
            result = self._store.query(query, prefixes=dict(prefixes))
            if isinstance(result, ox.QueryBoolean):
                return bool(result)
            if isinstance(result, ox.QueryTriples):
                triples: list[Row] = [
                    (t.subject.value, t.predicate.value, t.object.value) for t in result
                ]
                return ["subject", "predicate", "object"], triples
            variables = [v.value for v in result.variables]
            return variables, [tuple(_ox_value(t) for t in solution) for solution in result]
        except SyntaxError as error:
            raise KnowledgeBaseError(f"SPARQL syntax error: {one_line(error)}") from None
        except OSError as error:
            raise KnowledgeBaseError(f"SPARQL query failed: {one_line(error)}") from None

    def apply(self, remove: Iterable[Quad], add: Iterable[Quad]) -> None:
        removed = [_ox_quad(s, p, o, g) for s, p, o, g in remove]
        added = [_ox_quad(s, p, o, g) for s, p, o, g in add]
        if not removed:
            if added:
                self._store.extend(added)  # one transaction
            return
        # One SPARQL update is one transaction: on disk, a crash never leaves half a change.
        text = "DELETE DATA { " + " ".join(_quad_text(q) for q in removed) + " }"
        if added:
            text += " ; INSERT DATA { " + " ".join(_quad_text(q) for q in added) + " }"
        self._store.update(text)

    def quads(self) -> Iterator[tuple[str, str, str, str]]:
        for quad in self._store:
            yield str(quad.subject), str(quad.predicate), str(quad.object), str(quad.graph_name)

    def dump(self, path: Path, fmt: str, prefixes: Mapping[str, str]) -> None:
        self._store.dump(str(path), format=FORMATS[fmt][1], prefixes=dict(prefixes))

    def load(self, path: Path, fmt: str) -> None:
        try:
            self._store.load(path=str(path), format=FORMATS[fmt][1])
        except (SyntaxError, ValueError) as error:
            raise KnowledgeBaseError(f"{path}: not a valid {fmt} file: {one_line(error)}") from None

    def is_empty(self) -> bool:
        return len(self._store) == 0

    def compact(self) -> None:
        """Oxigraph's in-memory store keeps a version of every removed quad (about 25 bytes
        each, for good): a long run of updates grows it without bound. Copying the live quads
        into a fresh store lets the old one go (measured: flat memory instead of +2.5 MB per
        100,000 removals). The rdflib Dataset keeps working: its oxrdflib store is pointed at
        the new Oxigraph store (oxrdflib keeps it in ``_store``). On disk: nothing to do."""
        if not self._in_memory:
            return
        fresh = ox.Store()
        fresh.extend(list(self._store))
        self._store = fresh
        self._rdflib_store._store = fresh

    def close(self) -> None:
        # The directory lock goes with the last reference to the Oxigraph store.
        self._store.flush()
        self._rdflib_store._store = None
        del self._store


def _quad_text(quad: ox.Quad) -> str:
    return f"GRAPH {quad.graph_name} {{ {quad.subject} {quad.predicate} {quad.object} }}"


class ClosedBackend:
    """What a closed knowledge base holds: every use is a clear error, not a crash."""

    def __init__(self, name: str) -> None:
        self.name = name

    def __getattr__(self, attribute: str) -> NoReturn:
        raise KnowledgeBaseError(f"the knowledge base ({self.name} store) is closed")


STORES: Mapping[str, Callable[[KBConfig], Backend]] = MappingProxyType(
    {"memory": MemoryBackend, "oxigraph": OxigraphBackend}
)
"""Store name -> factory taking the config (rdflib's plugin idea, without global mutation)."""


def open_store(config: KBConfig) -> Backend:
    """The backend a config names; unknown names raise with a suggestion."""
    try:
        factory = STORES[config.store]
    except KeyError:
        raise UnknownNameError("store", config.store, STORES) from None
    return factory(config)
