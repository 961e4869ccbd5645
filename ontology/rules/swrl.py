"""SWRL rules stored in an ontology, in the RDF form Protégé and owlready2 write.

A rule is a ``swrl:Imp`` node (usually a blank node, with an optional ``rdfs:label``) whose
``swrl:body`` and ``swrl:head`` are RDF lists of atoms; a variable is an IRI typed
``swrl:Variable`` (owlready2 writes ``urn:swrl#x``). Atoms read:

============================  ====================================  =========================
atom                          in a body                             in a head
============================  ====================================  =========================
``swrl:ClassAtom``            ``?x rdf:type C``                     ``?x rdf:type C``
``swrl:IndividualPropertyAtom`` ``?x P ?y``                         ``?x P ?y``
``swrl:DatavaluedPropertyAtom`` ``?x P ?v`` (a data value)          not supported
``swrl:SameIndividualAtom``   ``?x = ?y``                           ``?x owl:sameAs ?y``
``swrl:DifferentIndividualsAtom`` ``?x != ?y``                      ``?x owl:differentFrom ?y``
``swrl:BuiltinAtom``          ``swrlb:equal``, ``notEqual``,        not supported
                              ``lessThan``, ``greaterThan``,
                              ``lessThanOrEqual``, ``greaterThanOrEqual``
============================  ====================================  =========================

A data value in a head is refused because an agent's graph holds relations between individuals
(what the geometric reasoner and the dialogue see), and the KB's mirror of those graphs keeps
IRIs only. Problems are `RuleError`s naming the file and the rule (its label, its IRI, or its
text when it has neither).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import replace

from rdflib import OWL, RDF, RDFS, BNode, Graph, Literal, Namespace, URIRef
from rdflib.collection import Collection
from rdflib.term import Node

from ontology.errors import RuleError
from ontology.rules.model import COMPARISONS, Atom, Comparison, Rule, Term, Test, Var, render

SWRL = Namespace("http://www.w3.org/2003/11/swrl#")
SWRLB = Namespace("http://www.w3.org/2003/11/swrlb#")

_BUILTINS: dict[URIRef, Comparison] = {SWRLB[name]: name for name in COMPARISONS}


def swrl_rules(graph: Graph, file_of: Callable[[Node], str]) -> Iterator[Rule | RuleError]:
    """Every ``swrl:Imp`` of ``graph`` as a `Rule`, or the `RuleError` saying why it cannot be
    read (``file_of`` names the file that holds a node), in a stable order."""
    imps = sorted(graph.subjects(RDF.type, SWRL.Imp), key=lambda n: _sort_key(graph, n))
    for number, imp in enumerate(imps, start=1):
        try:
            yield replace(_rule(graph, imp, number), source=file_of(imp))
        except _Unreadable as error:
            yield RuleError(file_of(imp), error.rule, error.problem)


class _Unreadable(Exception):
    def __init__(self, rule: str, problem: str) -> None:
        super().__init__(problem)
        self.rule = rule
        self.problem = problem


def _sort_key(graph: Graph, imp: Node) -> tuple[str, str]:
    label = next((str(o) for o in graph.objects(imp, RDFS.label)), "")
    return (label, "" if isinstance(imp, BNode) else str(imp))


def _rule(graph: Graph, imp: Node, number: int) -> Rule:
    label = next((str(o) for o in graph.objects(imp, RDFS.label)), None)
    name = label or (str(imp) if isinstance(imp, URIRef) else f"#{number}")
    body_atoms, head_atoms = _list(graph, imp, SWRL.body, name), _list(graph, imp, SWRL.head, name)
    body: list[Atom] = []
    tests: list[Test] = []
    for node in body_atoms:
        part = _atom(graph, node, name, in_head=False)
        if isinstance(part, Test):
            tests.append(part)
        else:
            body.append(part)
    head = [_atom(graph, node, name, in_head=True) for node in head_atoms]
    if not body:
        raise _Unreadable(name, "the body has no atom that matches facts")
    if not head:
        raise _Unreadable(name, "the head is empty")
    heads = tuple(a for a in head if isinstance(a, Atom))
    rule = Rule(name, tuple(body), heads, tuple(tests), origin="swrl")
    if not label and not isinstance(imp, URIRef):
        rule = replace(rule, name=f"{render(rule.body)} -> {render(rule.head)}")
    unbound = rule.unbound()
    if unbound:
        raise _Unreadable(rule.name, f"variable ?{unbound[0]} is not bound by the body")
    return rule


def _list(graph: Graph, imp: Node, predicate: URIRef, name: str) -> list[Node]:
    head = graph.value(imp, predicate)
    if head is None:
        raise _Unreadable(name, f"no swrl:{predicate.split('#')[-1]}")
    return list(Collection(graph, head)) if head != RDF.nil else []


def _atom(graph: Graph, node: Node, name: str, in_head: bool) -> Atom | Test:
    kind = graph.value(node, RDF.type)
    a1, a2 = graph.value(node, SWRL.argument1), graph.value(node, SWRL.argument2)
    where = "head" if in_head else "body"
    if kind == SWRL.ClassAtom:
        cls = graph.value(node, SWRL.classPredicate)
        if not isinstance(cls, URIRef):
            raise _Unreadable(name, "a ClassAtom without swrl:classPredicate")
        return Atom(_term(graph, a1, name), RDF.type, cls)
    if kind in (SWRL.IndividualPropertyAtom, SWRL.DatavaluedPropertyAtom):
        prop = graph.value(node, SWRL.propertyPredicate)
        if not isinstance(prop, URIRef):
            raise _Unreadable(name, "a property atom without swrl:propertyPredicate")
        if in_head and kind == SWRL.DatavaluedPropertyAtom:
            raise _Unreadable(name, "a DatavaluedPropertyAtom in the head is not supported "
                              "(agents' graphs relate individuals)")
        return Atom(_term(graph, a1, name), prop, _term(graph, a2, name))
    if kind in (SWRL.SameIndividualAtom, SWRL.DifferentIndividualsAtom):
        same = kind == SWRL.SameIndividualAtom
        left, right = _term(graph, a1, name), _term(graph, a2, name)
        if in_head:
            return Atom(left, OWL.sameAs if same else OWL.differentFrom, right)
        return Test("equal" if same else "notEqual", left, right)
    if kind == SWRL.BuiltinAtom:
        builtin = graph.value(node, SWRL.builtin)
        op = _BUILTINS.get(builtin) if isinstance(builtin, URIRef) else None
        if op is None:
            known = ", ".join(f"swrlb:{c}" for c in COMPARISONS)
            shown = str(builtin).split("#")[-1] if builtin is not None else "(none)"
            raise _Unreadable(name, f"unsupported builtin {shown} (supported: {known})")
        if in_head:
            raise _Unreadable(name, f"builtin swrlb:{op} in the {where}: builtins only test")
        args_node = graph.value(node, SWRL.arguments)
        args = list(Collection(graph, args_node)) if args_node is not None else []
        if len(args) != 2:
            raise _Unreadable(name, f"swrlb:{op} takes 2 arguments, got {len(args)}")
        return Test(op, _term(graph, args[0], name), _term(graph, args[1], name))
    shown = str(kind).split("#")[-1] if kind is not None else "an untyped node"
    raise _Unreadable(name, f"unknown atom {shown} in the {where}")


def _term(graph: Graph, node: Node | None, name: str) -> Term:
    if node is None:
        raise _Unreadable(name, "an atom lacks an argument")
    if isinstance(node, Literal):
        return node
    if isinstance(node, URIRef):
        if (node, RDF.type, SWRL.Variable) in graph:
            text = str(node)
            return Var(text[max(text.rfind("#"), text.rfind("/")) + 1 :])
        return node
    raise _Unreadable(name, "an argument is a blank node (expected a variable or an individual)")
