"""The ``"sparql"`` store: a knowledge base on any SPARQL 1.1 Query + Update endpoint.

Several processes (perception, dialogue, a planner) then share one knowledge base through a
server such as Oxigraph's own (``oxigraph serve --location DIR``, from the ``oxigraph``
package) or Fuseki. The backend speaks the SPARQL 1.1 Protocol itself over one keep-alive
HTTP connection per endpoint (``POST application/sparql-query`` with JSON results, ``POST
application/sparql-update``): the knowledge base already sends query texts and one update per
write, so nothing of rdflib's SPARQL stores is needed (through those, a ``Dataset`` query is
scoped to the default graph and misses every named graph).

**Never alone.** Each knowledge base keeps what it mirrors of the store (the names, the
dynamic graphs it diffs writes against, cached divergences, the provenance counter), which
another process's write makes stale. So every write also replaces a *revision token*
``<urn:bahis:store> <urn:bahis:store:revision> <urn:bahis:revision:UUID>`` in the graph
``urn:bahis:graph:writes``, in the same transaction, and:

- `changed_elsewhere` reads the token (one small query): when it is not the one this backend
  last wrote or saw, the knowledge base rebuilds its mirror from the store before it answers
  (`kb.knowledge_base`), so a reader always sees every committed write;
- a write is conditional on the token being the one the mirror reflects (``DELETE/INSERT ...
  WHERE`` the token is unchanged): a write computed from a stale mirror does nothing, and
  `apply` raises `StoreConflict`; the knowledge base then refreshes and writes again.
  Whether the write happened is read back from this writer's own mark (``<urn:bahis:writer:
  UUID> <urn:bahis:store:lastWrite> <token>``, which only this backend replaces, and removes
  on `close`), so a write followed at once by another process's is not mistaken for a failed
  one.

The writes graph is bookkeeping: `quads`, `dump` and `is_empty` leave it out. The store
holds named graphs only (the knowledge base never writes the default graph). How the server
frees deleted quads is its own affair (Oxigraph's server: run it with ``--location`` and
``oxigraph optimize`` now and then, `kb.compaction`).
"""

from __future__ import annotations

import http.client
import re
import urllib.parse
import uuid
from collections.abc import Iterable, Iterator, Mapping
from pathlib import Path

import pyoxigraph as ox
from rdflib import Dataset, URIRef
from rdflib.plugins.stores.sparqlstore import SPARQLUpdateStore

from kb.backend import (
    FORMATS,
    Quad,
    Row,
    capped,
    one_line,
    ox_quads,
    ox_value,
    quad_text,
    raw_result,
    solutions,
)
from kb.config import KBConfig
from kb.errors import KnowledgeBaseError, StoreConflict
from kb.queries import iri
from kb.query_check import prefixed

GRAPH_WRITES = ox.NamedNode("urn:bahis:graph:writes")
"""The bookkeeping graph of a shared store: the revision token and the writers' marks."""
STORE = ox.NamedNode("urn:bahis:store")
REVISION = ox.NamedNode("urn:bahis:store:revision")
LAST_WRITE = ox.NamedNode("urn:bahis:store:lastWrite")

_RESULTS = "application/sparql-results+json"
# What a web server that is not a SPARQL endpoint answers with (an error or a home page).
_WEB_PAGES = ("text/html", "application/xhtml+xml")
_LAYOUT = ("a SPARQL server's url gives url/query and url/update (Oxigraph's and Fuseki's "
           "layout); give query_endpoint= and update_endpoint= otherwise")
_ANY_RESULT = f"{_RESULTS}, application/n-triples;q=0.9, text/turtle;q=0.8"
_LATERAL_PROBE = "SELECT ?y WHERE { BIND(1 AS ?x) LATERAL { BIND(?x AS ?y) } }"
# Oxigraph's position of a syntax error ("error at 11:8: ...")
_POSITION = re.compile(r"at (\d+):(\d+)")
# An IRI, a string literal, or a variable: what `substitute` must tell apart in a query.
_TOKENS = re.compile(r"<[^<>\"{}|^`\\\s]*>|\"(?:[^\"\\\n]|\\.)*\"|[?$]([A-Za-z_][A-Za-z0-9_]*)")


def substitute(query: str, binding: Mapping[str, URIRef]) -> str:
    """``query`` with each bound variable replaced by its IRI (what rdflib's initBindings and
    Oxigraph's substitutions do), leaving IRIs and strings that merely contain ``?x`` alone.

    >>> substitute("SELECT ?p WHERE { GRAPH ?g { ?s ?p <urn:x?s> } }", {"s": URIRef("urn:a")})
    'SELECT ?p WHERE { GRAPH ?g { <urn:a> ?p <urn:x?s> } }'
    """

    def replace(match: re.Match[str]) -> str:
        name = match.group(1)
        return match.group(0) if name is None or name not in binding else iri(binding[name])

    return _TOKENS.sub(replace, query)


class _Endpoint:
    """One SPARQL endpoint: POST requests over a keep-alive connection (a new connection per
    request, as urllib opens, would add a TCP handshake to every query)."""

    def __init__(self, url: str, timeout_s: float) -> None:
        parts = urllib.parse.urlsplit(url)
        if parts.scheme not in ("http", "https") or not parts.hostname:
            raise KnowledgeBaseError(f"{url}: not an http(s) URL of a SPARQL endpoint")
        self.url = url
        self._target = (parts.path or "/") + (f"?{parts.query}" if parts.query else "")
        self._host = parts.hostname
        self._port = parts.port
        self._https = parts.scheme == "https"
        self._timeout = timeout_s
        self._connection: http.client.HTTPConnection | None = None

    def _connect(self) -> http.client.HTTPConnection:
        if self._https:
            return http.client.HTTPSConnection(self._host, self._port, timeout=self._timeout)
        return http.client.HTTPConnection(self._host, self._port, timeout=self._timeout)

    def post(
        self, body: str, content_type: str, accept: str | None = None
    ) -> tuple[int, str, bytes]:
        """(status, content type, body) of one POST; a one-line error naming the URL when the
        server cannot be reached. A kept-alive connection the server has closed meanwhile is
        reopened once (a resent update is harmless: `SparqlBackend.apply` is conditional)."""
        headers = {"Content-Type": f"{content_type}; charset=utf-8"}
        if accept:
            headers["Accept"] = accept
        payload = body.encode("utf-8")
        if self._connection is not None:
            try:
                return self._send(self._connection, payload, headers)
            except (http.client.RemoteDisconnected, BrokenPipeError, ConnectionResetError):
                pass  # the server closed the idle connection: one more try on a new one
        try:
            return self._send(self._connect(), payload, headers)
        except (OSError, http.client.HTTPException) as error:
            if isinstance(error, http.client.BadStatusLine) and not isinstance(
                error, http.client.RemoteDisconnected
            ):  # something listens there, but does not speak HTTP
                raise KnowledgeBaseError(
                    f"{self.url}: not an HTTP server, it answered {one_line(error, 60)!r}"
                ) from None
            reason = one_line(error) or type(error).__name__
            raise KnowledgeBaseError(
                f"{self.url}: cannot reach the SPARQL endpoint: {reason}"
            ) from None

    def _send(
        self, connection: http.client.HTTPConnection, payload: bytes, headers: dict[str, str]
    ) -> tuple[int, str, bytes]:
        self._connection = None
        try:
            connection.request("POST", self._target, body=payload, headers=headers)
            response = connection.getresponse()
            data = response.read()
        except BaseException:
            connection.close()
            raise
        if response.will_close:
            connection.close()
        else:
            self._connection = connection
        return response.status, response.getheader("Content-Type", ""), data

    def close(self) -> None:
        if self._connection is not None:
            self._connection.close()
            self._connection = None


def _media_type(content_type: str) -> str:
    return content_type.split(";", 1)[0].strip().lower()


def _not_sparql(url: str, status: int, content_type: str) -> KnowledgeBaseError:
    """The one-line error for a server that answers, but not as a SPARQL endpoint does."""
    answer = _media_type(content_type) or "no content type"
    return KnowledgeBaseError(
        f"{url}: not a SPARQL endpoint (HTTP {status}, it answered {answer}): {_LAYOUT}"
    )


class SparqlBackend:
    """A store on a SPARQL 1.1 server (`KBConfig.url`, or the two endpoints), shared.

    Raises (when opened):
        KnowledgeBaseError: no endpoint given, a path given, a URL that is not http(s), a
            server that cannot be reached or refuses updates (one line naming the URL).
    """

    name = "sparql"
    shared = True

    def __init__(self, config: KBConfig) -> None:
        if config.path is not None:
            raise KnowledgeBaseError(
                f"store 'sparql' takes a server's URL, not path={config.path}: use url=... "
                "(or store='oxigraph' for an on-disk store)"
            )
        endpoints = config.endpoints()
        if endpoints is None:
            raise KnowledgeBaseError(
                "store 'sparql' needs url='http://host:port' (endpoints url/query and "
                "url/update) or both query_endpoint= and update_endpoint="
            )
        self._query = _Endpoint(endpoints[0], config.timeout_s)
        self._update = _Endpoint(endpoints[1], config.timeout_s)
        self._writer = ox.NamedNode(f"urn:bahis:writer:{uuid.uuid4().hex}")
        self._rdflib: Dataset | None = None
        self._marked = False
        try:
            self._seen = self._tokens()
            self._post_update("INSERT DATA { }")  # refuses now if the server is read-only
            self.hash_joins = self._supports_lateral()
        except BaseException:
            self.close()
            raise

    # ------------------------------------------------------------------ the protocol
    def _post_query(
        self, query: str, accept: str = _RESULTS, prologue_lines: int = 0
    ) -> tuple[str, bytes]:
        status, content_type, data = self._query.post(query, "application/sparql-query", accept)
        if _media_type(content_type) in _WEB_PAGES:  # a web server, not a SPARQL one
            raise _not_sparql(self._query.url, status, content_type)
        if status == 400:  # the SPARQL protocol's answer to a malformed query
            text = one_line(data.decode(errors="replace"))
            if prologue_lines:  # positions in the user's text, not in the preset prefixes
                text = _POSITION.sub(
                    lambda m: f"at {int(m[1]) - prologue_lines}:{m[2]}", text, count=1
                )
            raise KnowledgeBaseError(f"SPARQL syntax error: {text}")
        if status != 200:
            self._http_error(self._query.url, status, content_type, data)
        return content_type, data

    def _post_update(self, update: str) -> None:
        status, content_type, data = self._update.post(update, "application/sparql-update")
        if status not in (200, 204):
            self._http_error(self._update.url, status, content_type, data)

    @staticmethod
    def _http_error(url: str, status: int, content_type: str, data: bytes) -> None:
        if status == 404:
            raise KnowledgeBaseError(f"{url}: HTTP 404, no SPARQL endpoint there: {_LAYOUT}")
        if _media_type(content_type) in _WEB_PAGES:  # an error page says nothing useful
            raise _not_sparql(url, status, content_type)
        text = one_line(data.decode(errors="replace")) or http.client.responses.get(status, "")
        raise KnowledgeBaseError(f"{url}: HTTP {status}: {text}")

    def _results(self, content_type: str, data: bytes) -> ox.QuerySolutions | ox.QueryBoolean:
        """The JSON results of one of the knowledge base's own queries."""
        if _media_type(content_type) not in (_RESULTS, "application/json"):
            raise _not_sparql(self._query.url, 200, content_type)
        try:
            parsed = ox.parse_query_results(data, format=ox.QueryResultsFormat.JSON)
        except (SyntaxError, ValueError) as error:
            raise KnowledgeBaseError(
                f"{self._query.url}: unreadable SPARQL results ({content_type}): {one_line(error)}"
            ) from None
        return parsed

    def _solutions(self, query: str) -> ox.QuerySolutions:
        return solutions(self._results(*self._post_query(query)))

    def _supports_lateral(self) -> bool:
        """Whether the server runs LATERAL (Oxigraph, Jena 4.7+): then the divergence query
        uses the digest plan (`kb.divergence`), else the plain SPARQL 1.1 one."""
        try:
            self._solutions(_LATERAL_PROBE)
        except KnowledgeBaseError:
            return False
        return True

    # ------------------------------------------------------------------ the revision token
    def _tokens(self) -> tuple[str, ...]:
        query = f"SELECT ?t WHERE {{ GRAPH {GRAPH_WRITES} {{ {STORE} {REVISION} ?t }} }}"
        return tuple(sorted(v for v in (ox_value(row[0]) for row in self._solutions(query)) if v))

    def changed_elsewhere(self) -> bool:
        tokens = self._tokens()
        if tokens == self._seen:
            return False
        self._seen = tokens
        return True

    # ------------------------------------------------------------------ Backend
    @property
    def dataset(self) -> Dataset:
        """rdflib's view of the server (``SPARQLUpdateStore``, union default graph), built
        on first use. rdflib's SPARQL stores are limited: ``GRAPH`` queries and
        ``get_graph(IRI)`` work; ``graph(IRI)`` sends CREATE GRAPH, and ``quads()`` sees
        nothing through Oxigraph's server. Prefer `KnowledgeBase.sparql`."""
        if self._rdflib is None:
            store = SPARQLUpdateStore(
                query_endpoint=self._query.url,
                update_endpoint=self._update.url,
                context_aware=True,
            )
            self._rdflib = Dataset(store=store, default_union=True)
        return self._rdflib

    def select(self, query: str) -> list[Row]:
        return [tuple([ox_value(t) for t in row]) for row in self._solutions(query)]

    def select_bound(self, query: str, bindings: Iterable[Mapping[str, URIRef]]) -> list[Row]:
        rows: list[Row] = []
        for binding in bindings:
            rows += self.select(substitute(query, binding))
        return rows

    def run(
        self, query: str, prefixes: Mapping[str, str], *, max_rows: int | None = None,
        compact: bool = False,
    ) -> bool | tuple[list[str], list[Row]]:
        prologue = "".join(f"PREFIX {p}: {iri(ns)}\n" for p, ns in prefixes.items())
        content_type, data = self._post_query(
            prologue + query, accept=_ANY_RESULT, prologue_lines=len(prefixes)
        )
        media = _media_type(content_type)
        try:
            results_format = ox.QueryResultsFormat.from_media_type(media)
            if results_format is not None:
                return raw_result(ox.parse_query_results(data, format=results_format), prefixes,
                                  max_rows=max_rows, compact=compact)
            rdf_format = ox.RdfFormat.from_media_type(media)
            if rdf_format is None:
                raise KnowledgeBaseError(
                    f"{self._query.url}: answered in {content_type!r}, which is neither SPARQL "
                    "results nor RDF"
                )
            triples: list[Row] = [
                tuple(prefixed(t.value, prefixes) if compact and isinstance(t, ox.NamedNode)
                      else t.value for t in (q.subject, q.predicate, q.object))
                for q in capped(ox.parse(data, format=rdf_format), max_rows)
            ]
        except (SyntaxError, ValueError) as error:
            raise KnowledgeBaseError(
                f"{self._query.url}: unreadable answer ({content_type}): {one_line(error)}"
            ) from None
        return ["subject", "predicate", "object"], triples

    def apply(self, remove: Iterable[Quad], add: Iterable[Quad]) -> None:
        self._write(ox_quads(remove), ox_quads(add))

    def compact(self) -> None:
        """Nothing to do here: the server manages its own storage."""

    def _write(self, removed: list[ox.Quad], added: list[ox.Quad]) -> None:
        """One conditional update: the change, and the token replaced, only if the token is
        still the one this backend last saw; then this writer's mark says whether it was.

        Raises:
            StoreConflict: another process wrote first; nothing was written.
        """
        if not removed and not added:
            return
        for quad in removed:
            if isinstance(quad.subject, ox.BlankNode) or isinstance(quad.object, ox.BlankNode):
                raise KnowledgeBaseError(
                    f"the sparql store cannot delete a blank node's triple ({quad}): "
                    "SPARQL deletes only named terms"
                )
        token = ox.NamedNode(f"urn:bahis:revision:{uuid.uuid4().hex}")
        mine = f"{self._writer} {LAST_WRITE}"
        seen = " ".join(f"{STORE} {REVISION} <{t}> ." for t in self._seen)
        # the token must be exactly the one(s) seen: those present, no other
        others = f"FILTER(?other NOT IN ({', '.join(f'<{t}>' for t in self._seen)}))"
        guard = (
            (f"GRAPH {GRAPH_WRITES} {{ {seen} }} " if self._seen else "")
            + f"FILTER NOT EXISTS {{ GRAPH {GRAPH_WRITES} {{ {STORE} {REVISION} ?other }} "
            + (others if self._seen else "")
            + " }"
        )
        update = (
            f"DELETE {{ GRAPH {GRAPH_WRITES} {{ {seen} {mine} ?mine }} "
            + " ".join(quad_text(q) for q in removed)
            + f" }} INSERT {{ GRAPH {GRAPH_WRITES} {{ {STORE} {REVISION} {token} . "
            + f"{mine} {token} }} "
            + " ".join(quad_text(q) for q in added)
            + f" }} WHERE {{ {guard} OPTIONAL {{ GRAPH {GRAPH_WRITES} {{ {mine} ?mine }} }} }}"
        )
        self._post_update(update)
        check = f"ASK {{ GRAPH {GRAPH_WRITES} {{ {self._writer} {LAST_WRITE} {token} }} }}"
        if not self._ask(check):
            raise StoreConflict(f"{self._update.url}: another process wrote first")
        self._seen = (token.value,)
        self._marked = True

    def _ask(self, query: str) -> bool:
        answer = self._results(*self._post_query(query))
        if not isinstance(answer, ox.QueryBoolean):
            raise KnowledgeBaseError(f"{self._query.url}: an ASK query got no boolean answer")
        return bool(answer)

    def _named_quads(self) -> Iterator[ox.Quad]:
        query = (
            f"SELECT ?s ?p ?o ?g WHERE {{ GRAPH ?g {{ ?s ?p ?o }} FILTER(?g != {GRAPH_WRITES}) }}"
        )
        for s, p, o, g in self._solutions(query):
            if not isinstance(p, ox.NamedNode) or not isinstance(g, ox.NamedNode | ox.BlankNode):
                raise KnowledgeBaseError(f"{self._query.url}: a quad with an unexpected term")
            if not isinstance(s, ox.NamedNode | ox.BlankNode) or not isinstance(
                o, ox.NamedNode | ox.BlankNode | ox.Literal
            ):
                raise KnowledgeBaseError(f"{self._query.url}: a quad with an unexpected term")
            yield ox.Quad(s, p, o, g)

    def quads(self) -> Iterator[tuple[str, str, str, str]]:
        for quad in self._named_quads():
            yield str(quad.subject), str(quad.predicate), str(quad.object), str(quad.graph_name)

    def dump(self, path: Path, fmt: str, prefixes: Mapping[str, str]) -> None:
        ox.serialize(list(self._named_quads()), str(path), FORMATS[fmt][1], prefixes=dict(prefixes))

    def load(self, path: Path, fmt: str) -> None:
        try:
            quads = list(ox.parse(path=str(path), format=FORMATS[fmt][1]))
        except (SyntaxError, ValueError) as error:
            raise KnowledgeBaseError(f"{path}: not a valid {fmt} file: {one_line(error)}") from None
        if any(isinstance(q.graph_name, ox.DefaultGraph) for q in quads):
            raise KnowledgeBaseError(
                f"{path}: holds triples in the default graph: a knowledge base's dataset has "
                "named graphs only"
            )
        self._write([], quads)

    def is_empty(self) -> bool:
        return not self._ask(
            f"ASK {{ GRAPH ?g {{ ?s ?p ?o }} FILTER(?g != {GRAPH_WRITES}) }}"
        )

    def close(self) -> None:
        """Removes this writer's mark (best effort: a crashed process leaves one triple) and
        closes the connections."""
        if self._marked:
            self._marked = False
            try:
                self._post_update(
                    f"DELETE WHERE {{ GRAPH {GRAPH_WRITES} {{ {self._writer} {LAST_WRITE} ?t }} }}"
                )
            except KnowledgeBaseError:
                pass  # the server is gone: nothing to clean, nothing to report on close
        self._query.close()
        self._update.close()
