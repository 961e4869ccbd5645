"""The read-only SPARQL 1.1 Protocol endpoint: which requests are queries, and their results.

A request is read with rdflib's SPARQL grammar before anything runs: a text that parses as an
update (``INSERT``, ``DELETE``, ``LOAD``, ``CLEAR``...) is refused with 403, and so is a query
with a ``SERVICE`` clause (it would make the server fetch from elsewhere); a text that is
neither is a syntax error (400). Results are the SPARQL 1.1 Query Results JSON format; values
come from `kb.KnowledgeBase.sparql` as strings, so an IRI is told from a literal by its form
(a scheme, a colon, no space) and literals carry no datatype.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from typing import Any

from scenarios.app.serve.service import RequestError

_IRI = re.compile(r"^[A-Za-z][A-Za-z0-9+.-]*:[^\s<>\"{}|\\^`]+$")


def _names(node: Any) -> Iterator[str]:
    from rdflib.plugins.sparql.parserutils import CompValue

    if isinstance(node, CompValue):
        yield node.name
        for value in node.values():
            yield from _names(value)
    elif isinstance(node, list | tuple) or hasattr(node, "asList"):
        for value in node:
            yield from _names(value)


def check_query(text: str) -> None:
    """Raises `RequestError` (403) for an update or a SERVICE clause, (400) for a text that
    is no SPARQL at all; returns for a query this endpoint runs."""
    from pyparsing import ParseBaseException
    from rdflib.plugins.sparql.parser import parseQuery, parseUpdate

    if not text.strip():
        raise RequestError("sparql: empty query")
    try:
        parsed = parseQuery(text)
    except ParseBaseException as error:
        try:
            parseUpdate(text)
        except ParseBaseException:
            message = " ".join(str(error).split())
            raise RequestError(f"sparql: syntax error: {message[:200]}") from None
        raise RequestError("sparql: SPARQL Update (INSERT, DELETE, LOAD, CLEAR...) is refused: "
                           "this endpoint is read-only", status=403) from None
    if "ServiceGraphPattern" in set(_names(parsed)):
        raise RequestError("sparql: SERVICE is refused: this endpoint does not query other "
                           "endpoints", status=403)


def _term(value: str | None) -> dict[str, str] | None:
    if value is None:
        return None
    if value.startswith("_:"):
        return {"type": "bnode", "value": value[2:]}
    if _IRI.match(value):
        return {"type": "uri", "value": value}
    return {"type": "literal", "value": value}


def results_json(result: list[dict[str, str | None]] | bool,
                 variables: list[str] | None = None) -> dict[str, Any]:
    """SPARQL 1.1 Query Results JSON: ``{"head": {"vars": [...]}, "results": {"bindings":
    [...]}}``, or ``{"head": {}, "boolean": b}`` for ASK.

    >>> results_json([{"o": "http://x.org/a", "n": "2"}])["results"]["bindings"][0]["o"]
    {'type': 'uri', 'value': 'http://x.org/a'}
    >>> results_json(True)
    {'head': {}, 'boolean': True}
    """
    if isinstance(result, bool):
        return {"head": {}, "boolean": result}
    names = variables if variables is not None else (list(result[0]) if result else [])
    bindings = []
    for row in result:
        terms = {name: _term(value) for name, value in row.items()}
        bindings.append({name: term for name, term in terms.items() if term is not None})
    return {"head": {"vars": names}, "results": {"bindings": bindings}}

