"""The rule language every source compiles to: Horn rules over triple patterns.

OWL 2 RL axioms, SWRL rules and SPARQL CONSTRUCT queries all become `Rule`s: a body of triple
patterns (`Atom`) and comparisons (`Test`), and a head of triple patterns whose variables the
body binds. Every predicate is an IRI (a rule never ranges over properties), so the knowledge
base can index rules by the predicates they read and write, and an update that touches no
rule's predicate costs nothing (`kb.rules`).

>>> from rdflib import URIRef
>>> x, y = Var("x"), Var("y")
>>> on, at = URIRef("urn:on"), URIRef("urn:at")
>>> rule = Rule("isOn implies isAt", (Atom(x, on, y),), (Atom(x, at, y),))
>>> sorted(rule.variables())
['x', 'y']
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal as Choice

from rdflib import Literal, URIRef


@dataclass(frozen=True, slots=True)
class Var:
    """A rule variable (``?x``); two variables with one name are the same variable."""

    name: str

    def __str__(self) -> str:
        return f"?{self.name}"


Term = Var | URIRef | Literal
"""What a position of a pattern holds: a variable, an IRI or (in a body) a literal."""

Comparison = Choice["equal", "notEqual", "lessThan", "greaterThan", "lessThanOrEqual",
                    "greaterThanOrEqual"]
"""The comparisons a rule body may test (SWRL's ``swrlb:`` names; SPARQL's =, !=, <, >...)."""

COMPARISONS: tuple[Comparison, ...] = ("equal", "notEqual", "lessThan", "greaterThan",
                                       "lessThanOrEqual", "greaterThanOrEqual")

Origin = Choice["owl", "swrl", "construct"]
"""Where a rule was written: an OWL 2 RL axiom, a SWRL rule, a SPARQL CONSTRUCT file."""


@dataclass(frozen=True, slots=True)
class Atom:
    """One triple pattern ``subject predicate object``; the predicate is always an IRI."""

    subject: Term
    predicate: URIRef
    object: Term

    def variables(self) -> frozenset[str]:
        """The names of the variables it mentions."""
        return frozenset(t.name for t in (self.subject, self.object) if isinstance(t, Var))


@dataclass(frozen=True, slots=True)
class Test:
    """A comparison of two bound terms (``swrlb:notEqual(?x, ?y)``, ``FILTER(?x != ?y)``)."""

    op: Comparison
    left: Term
    right: Term

    def variables(self) -> frozenset[str]:
        """The names of the variables it mentions."""
        return frozenset(t.name for t in (self.left, self.right) if isinstance(t, Var))


@dataclass(frozen=True)
class Rule:
    """``body ∧ tests → head``, with where it was written.

    Attributes:
        name: how people recognise it: the rule's ``rdfs:label`` or IRI, ``FILE:LINE`` of a
            CONSTRUCT query, or the axiom (``isOn subPropertyOf isAt``). Provenance reports it.
        body: the patterns that must all match (at least one).
        head: the patterns derived for each match; every variable is bound by the body.
        tests: comparisons of body variables that must hold.
        origin: the source language.
        source: the file it was read from (empty for axioms: they have no one place).
        restates: the head says again what one body fact says, under a more general term
            (sub-property, equivalent property, subclass): the derived fact is no new
            information, so a property derived only this way is not compared on its own by
            divergence (its facts' differences already are, on the specific property).
    """

    name: str
    body: tuple[Atom, ...]
    head: tuple[Atom, ...]
    tests: tuple[Test, ...] = ()
    origin: Origin = "owl"
    source: str = ""
    restates: bool = False

    def variables(self) -> frozenset[str]:
        """The variables the body binds."""
        found: frozenset[str] = frozenset()
        for atom in self.body:
            found |= atom.variables()
        return found

    def unbound(self) -> list[str]:
        """Variables of the head or the tests that the body does not bind (must be none)."""
        bound = self.variables()
        used: set[str] = set()
        for part in (*self.head, *self.tests):
            used |= part.variables()
        return sorted(used - bound)

    def __str__(self) -> str:
        return self.name


def render(atoms: tuple[Atom, ...], local: dict[str, str] | None = None) -> str:
    """Atoms as SWRL-like text (``isOn(?x, ?f), zone(?f, ?z)``), IRIs by local name."""

    def show(term: Term) -> str:
        if isinstance(term, Var):
            return str(term)
        if isinstance(term, Literal):
            return repr(str(term)) if not term.datatype else str(term)
        text = str(term)
        return (local or {}).get(text) or text[max(text.rfind("#"), text.rfind("/")) + 1 :]

    parts = []
    for atom in atoms:
        pred = show(atom.predicate)
        if str(atom.predicate) == "http://www.w3.org/1999/02/22-rdf-syntax-ns#type":
            parts.append(f"{show(atom.object)}({show(atom.subject)})")
        else:
            parts.append(f"{pred}({show(atom.subject)}, {show(atom.object)})")
    return ", ".join(parts)
