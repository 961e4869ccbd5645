"""SPARQL CONSTRUCT rule files (a scenario's ``rules:``).

A file holds one CONSTRUCT query, or several separated by a line ``#---``. The WHERE clause sees
one agent's graph together with the static graph, so the query names no graph; the template is
what the rule derives into that agent's graph. Prefixes ``rdf``, ``rdfs``, ``owl``, ``xsd``,
``skos``, ``oro``, ``bahis`` and ``ex`` (the domain's namespace) are preset, as for
`kb.KnowledgeBase.sparql`.

A rule is a Horn rule, so the WHERE clause is what a Horn body can say: triple patterns with
IRI predicates (sequence paths ``a/b`` included), ``UNION`` (one rule per branch) and
``FILTER`` comparisons (``=``, ``!=``, ``<``, ``>``, ``<=``, ``>=``, joined by ``&&``).
``OPTIONAL``, ``MINUS``, ``NOT EXISTS``, ``BIND``, aggregates and variable predicates are
refused with the reason: a rule's conclusions must only grow with its premises (monotonic), which
is what lets the knowledge base maintain them incrementally. Each query is one rule named
``FILE:LINE`` (the line of its first keyword), unless a comment line ``# rule: NAME`` precedes it.
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Iterator, Mapping
from pathlib import Path

from pyparsing import ParseException
from rdflib import BNode, Literal, URIRef
from rdflib.paths import SequencePath
from rdflib.plugins.sparql import prepareQuery
from rdflib.plugins.sparql.parserutils import CompValue
from rdflib.term import Node, Variable

from ontology.errors import RuleError
from ontology.rules.model import Atom, Comparison, Rule, Term, Test, Var

SEPARATOR = "#---"
_OPS: dict[str, Comparison] = {"=": "equal", "!=": "notEqual", "<": "lessThan",
                               ">": "greaterThan", "<=": "lessThanOrEqual",
                               ">=": "greaterThanOrEqual"}
_NAME = re.compile(r"^\s*#\s*rule:\s*(.+?)\s*$")
_KEYWORD = re.compile(r"^\s*(PREFIX|BASE|CONSTRUCT)\b", re.I)


def read_rule_file(path: Path, display: str, prefixes: Mapping[str, str]) -> list[Rule]:
    """The rules of one file; the first problem raises a `RuleError` (``FILE:LINE: ...``)."""
    try:
        text = path.read_bytes().decode("utf-8-sig")
    except FileNotFoundError:
        raise RuleError(display, None, "no such rule file") from None
    except OSError as error:
        raise RuleError(display, None, f"cannot read ({error.strerror})") from None
    except UnicodeDecodeError as error:
        raise RuleError(display, None, f"not UTF-8 text (byte {error.start})") from None
    rules = [rule for chunk in _chunks(text) for rule in _rules(chunk, display, prefixes)]
    if not rules:
        raise RuleError(display, None, "no CONSTRUCT query in the file")
    return rules


class _Chunk:
    def __init__(self, text: str, first_line: int, name: str | None, keyword_line: int) -> None:
        self.text = text
        self.first_line = first_line
        self.name = name
        self.keyword_line = keyword_line


def _chunks(text: str) -> Iterator[_Chunk]:
    lines = text.splitlines()
    start = 0
    for i in [*(i for i, line in enumerate(lines) if line.strip() == SEPARATOR), len(lines)]:
        part = lines[start:i]
        if any(line.strip() and not line.strip().startswith("#") for line in part):
            name = next((m.group(1) for line in part if (m := _NAME.match(line))), None)
            keyword = next((j for j, line in enumerate(part) if _KEYWORD.match(line)), 0)
            yield _Chunk("\n".join(part), start + 1, name, start + keyword + 1)
        start = i + 1


def _rules(chunk: _Chunk, display: str, prefixes: Mapping[str, str]) -> list[Rule]:
    name = chunk.name or f"{display}:{chunk.keyword_line}"
    try:
        query = prepareQuery(chunk.text, initNs=dict(prefixes))
    except ParseException as error:
        line = chunk.first_line + error.lineno - 1
        raise RuleError(display, None, f"not a SPARQL query: {_short(error)}", line) from None
    except Exception as error:  # rdflib raises bare Exceptions for an unknown prefix
        raise RuleError(display, None, f"not a SPARQL query: {error}", chunk.keyword_line
                        ) from None
    algebra = query.algebra
    if algebra.name != "ConstructQuery":
        kind = algebra.name.replace("Query", "").upper()
        raise RuleError(display, None, f"a rule is a CONSTRUCT query, got {kind}",
                        chunk.keyword_line)
    try:
        head = tuple(_triple(t) for t in algebra.template)
        alternatives = list(_pattern(algebra.p))
    except _Unsupported as error:
        raise RuleError(display, None, str(error), chunk.keyword_line) from None
    rules = []
    for i, (body, tests) in enumerate(alternatives):
        label = name if len(alternatives) == 1 else f"{name} (branch {i + 1})"
        rule = Rule(label, tuple(body), head, tuple(tests), origin="construct", source=display)
        unbound = rule.unbound()
        if unbound:
            raise RuleError(display, None, f"variable ?{unbound[0]} of the template is not "
                            "bound by the WHERE clause", chunk.keyword_line)
        if not body:
            raise RuleError(display, None, "the WHERE clause has no triple pattern",
                            chunk.keyword_line)
        rules.append(rule)
    return rules


class _Unsupported(Exception):
    pass


def _short(error: ParseException) -> str:
    return f"{error.msg} (column {error.col})"


def _term(node: Node) -> Term:
    if isinstance(node, Variable):
        return Var(str(node))
    if isinstance(node, URIRef | Literal):
        return node
    if isinstance(node, BNode):
        raise _Unsupported("blank nodes are not supported in a rule: use a variable or an IRI")
    raise _Unsupported(f"unsupported term {node!r}")


def _triple(triple: tuple[Node, Node, Node]) -> Atom:
    s, p, o = triple
    if not isinstance(p, URIRef):
        raise _Unsupported("a rule's predicates must be IRIs (no variable predicate)")
    return Atom(_term(s), p, _term(o))


_fresh = itertools.count()


def _triples(triple: tuple[Node, object, Node]) -> list[Atom]:
    s, p, o = triple
    if isinstance(p, SequencePath):
        steps = list(p.args)
        nodes: list[Node] = [s, *(Variable(f"_path{next(_fresh)}") for _ in steps[1:]), o]
        return [a for i, q in enumerate(steps) for a in _triples((nodes[i], q, nodes[i + 1]))]
    if not isinstance(p, URIRef):
        raise _Unsupported("a rule's predicates must be IRIs or sequences of IRIs (no "
                           "variable predicate, no *, +, ?, | or ^ path)")
    return [Atom(_term(s), p, _term(o))]


Alternative = tuple[list[Atom], list[Test]]


def _pattern(node: CompValue) -> Iterator[Alternative]:
    """The WHERE clause in disjunctive form: one (atoms, tests) per UNION branch."""
    name = node.name
    if name in ("Project", "Distinct", "Reduced"):
        yield from _pattern(node.p)
    elif name == "BGP":
        atoms = [a for t in node.triples for a in _triples(t)]
        yield atoms, []
    elif name == "Join":
        for (a1, t1), (a2, t2) in itertools.product(_pattern(node.p1), _pattern(node.p2)):
            yield a1 + a2, t1 + t2
    elif name == "Union":
        yield from _pattern(node.p1)
        yield from _pattern(node.p2)
    elif name == "Filter":
        tests = _tests(node.expr)
        for atoms, more in _pattern(node.p):
            yield atoms, more + tests
    else:
        what = {"LeftJoin": "OPTIONAL", "Minus": "MINUS", "Extend": "BIND",
                "Graph": "GRAPH", "Group": "GROUP BY / aggregates",
                "AggregateJoin": "aggregates", "ToMultiSet": "VALUES or a sub-query",
                "Slice": "LIMIT / OFFSET", "OrderBy": "ORDER BY"}.get(name, name)
        raise _Unsupported(f"{what} is not supported in a rule (rules are monotonic Horn "
                           "rules: triple patterns, UNION and FILTER comparisons)")


def _tests(expr: object) -> list[Test]:
    if isinstance(expr, CompValue) and expr.name == "ConditionalAndExpression":
        return [t for part in [expr.expr, *(expr.other or [])] for t in _tests(part)]
    if isinstance(expr, CompValue) and expr.name == "RelationalExpression" and \
            expr.op in _OPS and not isinstance(expr.other, list):
        return [Test(_OPS[expr.op], _operand(expr.expr), _operand(expr.other))]
    if isinstance(expr, CompValue) and expr.name == "Builtin_NOTEXISTS":
        raise _Unsupported("NOT EXISTS is not supported in a rule (rules are monotonic)")
    raise _Unsupported("only comparisons (=, !=, <, >, <=, >=) joined by && may be filtered "
                       "in a rule")


def _operand(node: object) -> Term:
    if isinstance(node, Variable | URIRef | Literal):
        return _term(node)
    raise _Unsupported("a FILTER comparison takes variables, IRIs or literals")


def read_pattern(
    text: str, prefixes: Mapping[str, str]
) -> tuple[tuple[Atom, ...], tuple[Test, ...]]:
    """A basic graph pattern (``?x oro:isOn ?t . ?t a ex:Table``, FILTER comparisons allowed)
    as atoms and tests; a pattern that is not one raises a one-line `RuleError`."""
    try:
        query = prepareQuery(f"SELECT * WHERE {{ {text} }}", initNs=dict(prefixes))
    except ParseException as error:
        raise RuleError("pattern", None, f"not a SPARQL basic graph pattern: {_short(error)}"
                        ) from None
    except Exception as error:  # rdflib raises bare Exceptions for an unknown prefix
        raise RuleError("pattern", None, f"not a SPARQL basic graph pattern: {error}") from None
    try:
        alternatives = list(_pattern(query.algebra.p))
    except _Unsupported as error:
        raise RuleError("pattern", None, str(error)) from None
    if len(alternatives) != 1 or not alternatives[0][0]:
        raise RuleError("pattern", None, "expected triple patterns (and FILTER comparisons), "
                        "without UNION")
    atoms, tests = alternatives[0]
    return tuple(atoms), tuple(tests)
