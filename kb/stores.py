"""The pluggable RDF stores behind a knowledge base, registered by name.

The bundled stores (`STORES`), each running the knowledge base's queries and writes the way
that is fast on it:

- ``"memory"``: rdflib's memory store; SPARQL texts are parsed once and kept (rdflib parses
  slowly), writes are plain ``add``/``remove``.
- ``"oxigraph"``: Oxigraph through oxrdflib (``Dataset(store=OxigraphStore(...))``), in memory
  or on disk (``KBConfig(path=...)``). Queries go to the Oxigraph store as strings
  (a prepared rdflib query on this store silently falls back to rdflib's slow
  evaluator), results come back as Oxigraph terms without rdflib's conversion, a write is one
  SPARQL update (one transaction), and the store is compacted as deletions pile up
  (`kb.compaction`).
- ``"sparql"``: any SPARQL 1.1 Query + Update endpoint (`kb.sparql_store`), which several
  processes share.

A third party adds its own with `register_store`; a factory takes the `KBConfig` and returns
a `kb.backend.Backend`.
"""

from __future__ import annotations

import contextlib
import re
import sys
from collections.abc import Callable, Iterable, Iterator, Mapping
from pathlib import Path
from types import MappingProxyType
from typing import NoReturn

import pyoxigraph as ox
from oxrdflib import OxigraphStore
from pyparsing import ParseException
from rdflib import Dataset, Graph, URIRef
from rdflib.exceptions import ParserError
from rdflib.plugins.parsers.notation3 import BadSyntax
from rdflib.plugins.sparql.processor import prepareQuery
from rdflib.plugins.sparql.sparql import Query
from rdflib.query import Result, ResultRow
from rdflib.term import Node

from kb.backend import (
    FORMATS,
    Backend,
    Quad,
    Row,
    capped,
    one_line,
    ox_quads,
    ox_value,
    quad_text,
    raw_result,
    rdflib_quiet,
    solutions,
    to_ox,
)
from kb.compaction import Compaction, CompactionStats
from kb.config import KBConfig
from kb.errors import KnowledgeBaseError, UnknownNameError
from kb.query_check import prefixed, readable_syntax_error
from kb.sparql_store import SparqlBackend

_PREPARED_CACHE_SIZE = 512
_PARSER_STACK = 10_000
"""Python frames rdflib may use on a user's query: its SPARQL grammar takes about thirty per
level of nesting, so a query within `kb.query_check.QueryLimits.max_depth` needs more than
Python's default of 1,000."""


@contextlib.contextmanager
def _deep_stack() -> Iterator[None]:
    """Room for rdflib's recursive parser and evaluator on a user's nested query; a query that
    still runs out is one line, not a traceback."""
    old = sys.getrecursionlimit()
    sys.setrecursionlimit(max(old, _PARSER_STACK))
    try:
        yield
    except RecursionError:
        raise KnowledgeBaseError(
            "SPARQL query nested too deeply for the memory store: use the default store "
            "(oxigraph) or simplify it"
        ) from None
    finally:
        sys.setrecursionlimit(old)


def refuse_fields(config: KBConfig, store: str, fields: Iterable[str], hint: str) -> None:
    """A one-line error when ``config`` sets a field that ``store`` does not take."""
    for name in fields:
        value = getattr(config, name)
        if value is not None:
            raise KnowledgeBaseError(f"store {store!r} does not take {name}={value}: {hint}")


class MemoryBackend:
    """rdflib's pure-Python memory store (no dependency beyond rdflib, slow on big graphs)."""

    name = "memory"
    hash_joins = False

    shared = False

    def __init__(self, config: KBConfig) -> None:
        if config.path is not None:
            raise KnowledgeBaseError(
                f"store 'memory' cannot live on disk (path={config.path}): use store='oxigraph'"
            )
        refuse_fields(config, self.name, ("url", "query_endpoint", "update_endpoint"),
                      "a SPARQL server is store='sparql'")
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

    def changed_elsewhere(self) -> bool:
        return False  # only this process holds an rdflib memory store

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

    def run(
        self, query: str, prefixes: Mapping[str, str], *, max_rows: int | None = None,
        compact: bool = False,
    ) -> bool | tuple[list[str], list[Row]]:
        try:
            self._checker.query(query, prefixes=dict(prefixes))
        except SyntaxError as error:
            raise KnowledgeBaseError(readable_syntax_error(str(error), query, prefixes)) from None
        try:
            with _deep_stack():
                prepared = self._prepare(query, prefixes)
        except ParseException as error:
            raise KnowledgeBaseError(f"SPARQL syntax error: {one_line(error)}") from None

        def cell(term: Node | None) -> str | None:
            if term is None:
                return None
            if compact and isinstance(term, URIRef):
                return prefixed(str(term), prefixes)
            return str(term)

        try:
            with rdflib_quiet(), _deep_stack():
                result = self.dataset.query(prepared)
                if result.type == "ASK":
                    return bool(result.askAnswer)
                if result.type in ("CONSTRUCT", "DESCRIBE"):
                    graph = result.graph if result.graph is not None else ()
                    triples: list[Row] = [
                        (cell(s), cell(p), cell(o)) for s, p, o in capped(graph, max_rows)
                    ]
                    return ["subject", "predicate", "object"], triples
                variables = [str(v) for v in result.vars or ()]
                rows: list[Row] = [
                    tuple(cell(v) for v in row)
                    for row in capped(result, max_rows)
                    if isinstance(row, ResultRow)
                ]
                return variables, rows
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
                    str(to_ox(s)),
                    str(to_ox(p)),
                    str(to_ox(o)),
                    str(to_ox(graph.identifier)),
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


def _result_rows(result: Result) -> list[Row]:
    """The rows of an rdflib SELECT result, each cell a string or None (unbound)."""
    return [
        tuple(None if v is None else str(v) for v in row)
        for row in result
        if isinstance(row, ResultRow)
    ]


class OxigraphBackend:
    """Oxigraph (Rust) through oxrdflib: in memory, or persistent in ``config.path``.

    An on-disk directory is locked by the process that opens it, so the store is never shared
    and never changes behind the knowledge base's back; share a KB between processes through
    ``oxigraph serve`` and the ``"sparql"`` store instead.
    """

    name = "oxigraph"
    hash_joins = True
    shared = False

    def __init__(self, config: KBConfig) -> None:
        refuse_fields(config, self.name, ("url", "query_endpoint", "update_endpoint"),
                      "a SPARQL server is store='sparql'")
        self._on_disk = config.path is not None
        try:
            self._store = ox.Store(str(config.path)) if config.path is not None else ox.Store()
        except OSError as error:
            raise KnowledgeBaseError(
                f"{config.path}: cannot open the Oxigraph store: {one_line(error)}"
            ) from None
        self._rdflib_store = OxigraphStore(store=self._store)
        self.dataset = Dataset(store=self._rdflib_store)
        self._compaction = Compaction(config.compaction, self._size, self._compact)

    @property
    def compaction(self) -> CompactionStats:
        """What compacting this store has cost so far."""
        return self._compaction.stats

    def _size(self) -> int:
        return len(self._store)

    def _compact(self) -> None:
        """Frees the deleted quads (`kb.compaction`): on disk a RocksDB compaction; in memory
        a copy of the live quads into a fresh store, swapped in under the rdflib Dataset so
        that a caller holding `dataset` keeps reading the same (live) data."""
        if self._on_disk:
            self._store.optimize()
            return
        fresh = ox.Store()
        fresh.bulk_extend(self._store)
        self._store = fresh
        self._rdflib_store._store = fresh

    def changed_elsewhere(self) -> bool:
        return False  # the directory lock keeps other processes out

    def select(self, query: str) -> list[Row]:
        # a list inside tuple(): 30% faster than a generator on the divergence rows
        found = solutions(self._store.query(query))
        return [tuple([None if t is None else t.value for t in row]) for row in found]

    def select_bound(self, query: str, bindings: Iterable[Mapping[str, URIRef]]) -> list[Row]:
        rows: list[Row] = []
        for binding in bindings:
            subs: dict[ox.Variable, ox.NamedNode | ox.BlankNode | ox.Literal | ox.Triple] = {
                ox.Variable(k): ox.NamedNode(str(v)) for k, v in binding.items()
            }
            found = solutions(self._store.query(query, substitutions=subs))
            rows += [tuple(ox_value(t) for t in solution) for solution in found]
        return rows

    def run(
        self, query: str, prefixes: Mapping[str, str], *, max_rows: int | None = None,
        compact: bool = False,
    ) -> bool | tuple[list[str], list[Row]]:
        try:
            return raw_result(self._store.query(query, prefixes=dict(prefixes)), prefixes,
                              max_rows=max_rows, compact=compact)
        except SyntaxError as error:
            raise KnowledgeBaseError(readable_syntax_error(str(error), query, prefixes)) from None
        except OSError as error:
            raise KnowledgeBaseError(f"SPARQL query failed: {one_line(error)}") from None

    def apply(self, remove: Iterable[Quad], add: Iterable[Quad]) -> None:
        remove = list(remove)
        removed = ox_quads(remove)
        added = ox_quads(add)
        if not removed:
            if added:
                self._store.extend(added)  # one transaction
        elif not self._on_disk:
            # In memory no crash can leave half a change, and the lock keeps readers out until
            # both steps are done: removing quad by quad costs half of writing and parsing a
            # SPARQL update.
            remove_one = self._store.remove
            for quad in removed:
                remove_one(quad)
            if added:
                self._store.extend(added)
        else:
            # One SPARQL update is one transaction: on disk, a crash never leaves half a change.
            text = "DELETE DATA { " + " ".join(quad_text(q) for q in removed) + " }"
            if added:
                text += " ; INSERT DATA { " + " ".join(quad_text(q) for q in added) + " }"
            self._store.update(text)
        self._compaction.deleted(remove)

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
        """Frees the deleted quads now (`_compact`), at a moment the caller knows to be quiet
        (a simulator between two dialogues), besides the compactions the bounds of
        `kb.compaction` trigger."""
        self._compact()

    def close(self) -> None:
        # The directory lock goes with the last reference to the Oxigraph store.
        self._store.flush()
        self._rdflib_store._store = None
        del self._store


class ClosedBackend:
    """What a closed knowledge base holds: every use is a clear error, not a crash."""

    def __init__(self, name: str) -> None:
        self.name = name

    def __getattr__(self, attribute: str) -> NoReturn:
        raise KnowledgeBaseError(f"the knowledge base ({self.name} store) is closed")


StoreFactory = Callable[[KBConfig], Backend]
"""Builds a store from the knowledge base's config (validating the fields it uses)."""

_FACTORIES: dict[str, StoreFactory] = {
    "memory": MemoryBackend,
    "oxigraph": OxigraphBackend,
    "sparql": SparqlBackend,
}
STORES: Mapping[str, StoreFactory] = MappingProxyType(_FACTORIES)
"""Store name -> factory: a read-only view of the registry `register_store` adds to."""

_STORE_NAME = re.compile(r"^[a-z][a-z0-9_-]*$")


def register_store(
    name: str, factory: StoreFactory, *, replace: bool = False
) -> Callable[[], None]:
    """Makes ``KBConfig(store=name)`` build its store with ``factory(config)``.

    The registry is the one process-wide table of the knowledge base (like rdflib's store
    plugins): register when the module that provides the store is imported.

    Args:
        name: a lower-case name (letters, digits, ``-``, ``_``).
        factory: takes the `KBConfig`, validates the fields it uses (one-line
            `KnowledgeBaseError`s) and returns a `kb.backend.Backend`.
        replace: allow replacing a registered name (the bundled ones included).

    Returns:
        A function that undoes the registration (puts back what it replaced).

    Raises:
        KnowledgeBaseError: an invalid name, a factory that is not callable, or a name that is
            taken without ``replace``.

    >>> from kb import KBConfig
    >>> unregister = register_store("memory-too", lambda config: MemoryBackend(KBConfig()))
    >>> "memory-too" in STORES
    True
    >>> unregister(); "memory-too" in STORES
    False
    """
    if not isinstance(name, str) or not _STORE_NAME.match(name):
        raise KnowledgeBaseError(
            f"a store name is lower-case letters, digits, '-' and '_', got {name!r}"
        )
    if not callable(factory):
        raise KnowledgeBaseError(f"store {name!r}: the factory must be callable, got {factory!r}")
    if name in _FACTORIES and not replace:
        raise KnowledgeBaseError(
            f"store {name!r} is already registered: pass replace=True to replace it"
        )
    previous = _FACTORIES.get(name)
    _FACTORIES[name] = factory

    def unregister() -> None:
        if _FACTORIES.get(name) is factory:
            if previous is None:
                del _FACTORIES[name]
            else:
                _FACTORIES[name] = previous

    return unregister


def open_store(config: KBConfig) -> Backend:
    """The backend a config names; unknown names raise with a suggestion."""
    try:
        factory = STORES[config.store]
    except KeyError:
        raise UnknownNameError("store", config.store, STORES) from None
    return factory(config)


__all__ = [
    "FORMATS",
    "STORES",
    "Backend",
    "ClosedBackend",
    "MemoryBackend",
    "OxigraphBackend",
    "Quad",
    "Row",
    "SparqlBackend",
    "StoreFactory",
    "open_store",
    "register_store",
]
