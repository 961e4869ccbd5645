"""What a user's raw SPARQL text may do, checked before any parser sees it.

`KnowledgeBase.sparql` runs queries people type, or paste from elsewhere, so the text is read
as untrusted input:

- **Updates are refused** (INSERT, DELETE, LOAD, CLEAR, DROP, ...): the dataset is written only
  through the knowledge base's own methods, which keep provenance and digests consistent.
- **SERVICE is refused** unless allowed (`QueryLimits.allow_service`): a federated query reaches
  out over the network and waits on the remote server for as long as it takes.
- **Nesting and size are bounded**: Oxigraph's parser and planner recurse, and a query nested
  a few thousand levels deep (``{ { { ...``, ``((((...``) or chaining a few thousand UNION,
  OPTIONAL or MINUS clauses, ``||`` terms or path steps crashes the whole process with a stack
  overflow (a segmentation fault, no message). `QueryLimits.max_depth` bounds the nesting of
  ``{ } ( ) [ ]`` and `QueryLimits.max_operators` the operators and clauses, far above what a
  hand-written query needs and far below where the parser fails.
- **Results are capped** (`QueryLimits.max_rows`, when set): the rows stream from the store and
  the query stops once the cap is passed, instead of collecting a cross product of millions.

The scan is lexical (strings, IRIs and comments are skipped whole), so it costs microseconds
and cannot itself be made to recurse. What a scan cannot bound is time: a query can be small
and still slow (an ``ORDER BY`` over a cross product); the ``bahis sparql`` command runs each
query in a child process with a deadline and a memory ceiling for that.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass

from kb.errors import KnowledgeBaseError
from ontology.errors import did_you_mean


@dataclass(frozen=True)
class QueryLimits:
    """What a raw query may do (`KnowledgeBase.sparql`).

    Attributes:
        allow_service: run ``SERVICE`` clauses (federated queries over the network).
        max_depth: how deep ``{ }``, ``( )`` and ``[ ]`` may nest (Oxigraph's parser
            overflows its stack above about 2,000).
        max_operators: how many operators and clauses (UNION, OPTIONAL, MINUS, FILTER,
            ``.``, ``;``, ``,``, ``||``, ``&&``, path steps, ...) the text may hold (a few
            thousand chained ones overflow the parser's stack).
        max_rows: the most rows (or triples) a query may give; None for no cap.
    """

    allow_service: bool = False
    max_depth: int = 100
    max_operators: int = 1_000
    max_rows: int | None = None


READ_FORMS = ("SELECT", "ASK", "CONSTRUCT", "DESCRIBE")
UPDATE_FORMS = ("INSERT", "DELETE", "LOAD", "CLEAR", "CREATE", "DROP", "COPY", "MOVE", "ADD",
                "WITH")
_CLAUSES = frozenset({"UNION", "OPTIONAL", "MINUS", "FILTER", "BIND", "GRAPH", "SERVICE",
                      "EXISTS", "VALUES"})

_TOKEN = re.compile(
    r'(?P<string>"""(?:[^"\\]|\\.|"(?!""))*"""'
    r"|'''(?:[^'\\]|\\.|'(?!''))*'''"
    r'|"(?:[^"\\\n]|\\.)*"'
    r"|'(?:[^'\\\n]|\\.)*')"
    r'|(?P<iri><[^<>"{}|^`\\\x00-\x20]*>)'
    r"|(?P<comment>#[^\n]*)"
    r"|(?P<variable>[?$]\w+)"
    r"|(?P<prefixed>(?:[A-Za-z][\w.-]*)?:(?:[\w%:-]|\\.|\.(?=[\w%:-]))*)"
    r"|(?P<word>[A-Za-z_]\w*)"
    r"|(?P<number>\d+(?:\.\d*)?(?:[eE][+-]?\d+)?|\.\d+(?:[eE][+-]?\d+)?)"
    r"|(?P<open>[{(\[])|(?P<close>[})\]])"
    r"|(?P<operator>\|\||&&|!=|<=|>=|\^\^|[.;,|/^!+\-*=<>])"
    r"|(?P<space>\s+)"
    r"|(?P<other>.)",
    re.S,
)


def check_query(query: str, limits: QueryLimits) -> str:
    """The query's form (``"SELECT"``, ``"ASK"``, ...) once the text passes the limits.

    Raises:
        KnowledgeBaseError: an update, a refused SERVICE, nesting or operators beyond the
            limits (one line, with where).
    """
    form: str | None = None
    depth = operators = 0
    expect_prologue_term = 0
    for match in _TOKEN.finditer(query):
        kind = match.lastgroup
        if kind in ("space", "comment"):
            continue
        token = match.group()
        if kind == "word":
            word = token.upper()
            if form is None:
                if word in ("PREFIX", "BASE"):
                    expect_prologue_term = 2 if word == "PREFIX" else 1
                    continue
                if word in UPDATE_FORMS:
                    raise KnowledgeBaseError(
                        f"SPARQL updates are refused ({word} ...): a query only reads the "
                        f"dataset ({', '.join(READ_FORMS[:-1])} or {READ_FORMS[-1]})"
                    )
                if word not in READ_FORMS:
                    hint = did_you_mean(word, READ_FORMS)
                    raise KnowledgeBaseError(
                        f"SPARQL syntax error at {_where(query, match.start())}: expected "
                        f"SELECT, ASK, CONSTRUCT or DESCRIBE, got {token!r}"
                        + (f" (did you mean {hint}?)" if hint else "")
                    )
                form = word
            if word == "SERVICE" and not limits.allow_service:
                raise KnowledgeBaseError(
                    f"SPARQL SERVICE is refused ({_where(query, match.start())}): it queries "
                    "another server over the network; allow it explicitly "
                    "(QueryLimits.allow_service, bahis sparql --allow-service)"
                )
            if word in _CLAUSES:
                operators += 1
        elif form is None and expect_prologue_term:
            expect_prologue_term -= 1
            continue
        elif kind == "open":
            depth += 1
            if depth > limits.max_depth:
                raise KnowledgeBaseError(
                    f"SPARQL query nested deeper than {limits.max_depth} levels of {{ }} ( ) [ ] "
                    f"({_where(query, match.start())}; QueryLimits.max_depth)"
                )
        elif kind == "close":
            depth -= 1
        elif kind == "operator":
            operators += 1
        if operators > limits.max_operators:
            raise KnowledgeBaseError(
                f"SPARQL query too long: more than {limits.max_operators:,} operators and "
                f"clauses (UNION, OPTIONAL, '.', '||', ...) ({_where(query, match.start())}; "
                "QueryLimits.max_operators)"
            )
    if form is None:
        raise KnowledgeBaseError("SPARQL syntax error: an empty query (expected SELECT, ASK, "
                                 "CONSTRUCT or DESCRIBE)")
    return form


def _where(query: str, offset: int) -> str:
    line = query.count("\n", 0, offset) + 1
    column = offset - (query.rfind("\n", 0, offset) + 1) + 1
    return f"line {line}, column {column}"


_POSITION = re.compile(r"error at (\d+):(\d+): ")


def readable_syntax_error(message: str, query: str, prefixes: Mapping[str, str]) -> str:
    """Oxigraph's syntax error as one line a person reads: where, the text there, and what was
    expected, without the Unicode character classes of its grammar (which fill several lines
    and used to be cut in the middle).

    >>> readable_syntax_error("error at 1:27: expected one of Prefix not found, ['%'], [':']",
    ...                       "SELECT * WHERE { ?s nope:p ?o }", {"ex": "http://x#"})
    "SPARQL syntax error at line 1, column 21: unknown prefix 'nope:' (preset: ex)"
    """
    position = _POSITION.match(message)
    if position is None:
        return f"SPARQL syntax error: {_clip(' '.join(message.split()))}"
    line, column = int(position.group(1)), int(position.group(2))
    rest = message[position.end():]
    lines = query.splitlines() or [""]
    text = lines[line - 1] if 0 < line <= len(lines) else ""
    if "Prefix not found" in rest:
        prefix = _prefix_before(text, column)
        if prefix is not None:
            start = text.rfind(prefix + ":", 0, column) + 1
            preset = ", ".join(sorted(prefixes))
            return (f"SPARQL syntax error at line {line}, column {start}: unknown prefix "
                    f"'{prefix}:' (preset: {preset})")
    expected = _alternatives(rest.removeprefix("expected one of ").removeprefix("expected "))
    near = text[max(0, column - 1):][:30].strip()
    near_text = f" near {near!r}" if near else " at the end"
    shown = ", ".join(expected[:10]) + (", ..." if len(expected) > 10 else "")
    return _clip(f"SPARQL syntax error at line {line}, column {column}{near_text}: expected "
                 f"{'one of ' if len(expected) > 1 else ''}{shown or 'something else'}")


def _prefix_before(text: str, column: int) -> str | None:
    found = None
    for match in re.finditer(r"([A-Za-z][\w.-]*)?:", text[:column]):
        found = match.group(1) or ""
    return found


def _alternatives(text: str) -> list[str]:
    """The expected tokens of an Oxigraph message, without its character classes
    (``['A' ..= 'Z' | ...]``, ``[_]``), which can hold commas themselves."""
    items: list[str] = []
    depth = 0
    current = ""
    quoted = False
    for char in text:
        if char == '"' and depth == 0:
            quoted = not quoted
        if not quoted:
            if char == "[":
                depth += 1
            elif char == "]":
                depth -= 1
            elif char == "," and depth == 0:
                items.append(current.strip())
                current = ""
                continue
        current += char
    items.append(current.strip())
    return [" ".join(item.split()) for item in items if item and not item.startswith("[")]


_LOCAL_NAME = re.compile(r"^[A-Za-z0-9_](?:[\w.-]*[\w-])?$")


def prefixed(iri_text: str, prefixes: Mapping[str, str]) -> str:
    """An IRI as ``prefix:local`` under the longest matching prefix, when its local part is a
    plain name; otherwise the IRI unchanged (for people reading results).

    >>> prefixed("http://example.org/flat#SHELF", {"ex": "http://example.org/flat#"})
    'ex:SHELF'
    >>> prefixed("http://example.org/other/SHELF", {"ex": "http://example.org/flat#"})
    'http://example.org/other/SHELF'
    """
    best: tuple[int, str] | None = None
    for prefix, namespace in prefixes.items():
        if iri_text.startswith(namespace) and _LOCAL_NAME.match(iri_text[len(namespace):]):
            if best is None or len(namespace) > best[0]:
                best = (len(namespace), prefix)
    if best is None:
        return iri_text
    return f"{best[1]}:{iri_text[best[0]:]}"


def _clip(text: str, limit: int = 240) -> str:
    return text if len(text) <= limit else text[: limit - 3] + "..."


__all__ = ["QueryLimits", "check_query", "prefixed", "readable_syntax_error"]
