"""Rules compiled for incremental evaluation: indexed by predicate, with join orders.

Every rule is compiled twice. As a *trigger* per body atom: when a triple of that atom's
predicate arrives (or goes), the atom is bound to it and the other atoms are joined in an order
fixed here (the most bound atom first, so each step is one hash lookup). As a *producer* per
head atom: to ask whether a triple is still derived some other way (truth maintenance), the head
is bound to it and the whole body is joined. An update therefore only looks at the rules whose
predicates it touches.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from typing import Protocol

from rdflib import RDF, Literal, URIRef
from rdflib.term import Node

from kb.rules.index import Triple
from ontology.domain import Domain
from ontology.parsing import core_sources, parse
from ontology.rules.model import Atom, Rule, Term, Test, Var
from ontology.rules.owl import MARKER_PROPERTIES, axiom_rules
from ontology.schema import foreign_namespaces, namespace_of

Binding = dict[str, Node]


class Facts(Protocol):
    """What a join reads: the triples of one agent's graph together with the static graph."""

    def match(self, s: Node | None, p: Node, o: Node | None) -> Iterator[tuple[Node, Node]]:
        """(subject, object) of the triples matching the pattern (None: unbound)."""
        ...

    def __contains__(self, triple: Triple) -> bool: ...


Source = int | Node
"""Where a head term of a one-atom rule comes from: the trigger's position (0 subject,
2 object) or a constant."""


@dataclass(frozen=True)
class Step:
    """One compiled entry: the rule, the atom bound first, and the atoms joined after it.

    ``direct``, for a trigger whose rule has that one body atom, no comparison, and a binding
    that always succeeds (a variable subject, a constant or other variable object): the head
    atoms as (subject source, predicate, object source), so that the triple's conclusions are
    built without a binding (most OWL axioms are such rules: ``isOn subPropertyOf isAt``).
    For a producer of such a rule whose head binds the body's variables (`_inverse`): the
    body atom the same way, the one premise that can derive the head triple.
    """

    rule: Rule
    bound: Atom
    rest: tuple[Atom, ...]
    direct: tuple[tuple[Source, URIRef, Source], ...] | None = None


def _direct(rule: Rule, atom: Atom) -> tuple[tuple[Source, URIRef, Source], ...] | None:
    """`Step.direct` of a rule's body atom, or None."""
    s, o = atom.subject, atom.object
    if len(rule.body) != 1 or rule.tests or not isinstance(s, Var) or s == o:
        return None
    where = {s.name: 0, **({o.name: 2} if isinstance(o, Var) else {})}

    def source(term: Term) -> Source | None:
        return where.get(term.name) if isinstance(term, Var) else term

    heads = []
    for head in rule.head:
        hs, ho = source(head.subject), source(head.object)
        if hs is None or ho is None:
            return None
        heads.append((hs, head.predicate, ho))
    return tuple(heads)


def _inverse(rule: Rule, head: Atom) -> tuple[tuple[Source, URIRef, Source], ...] | None:
    """`Step.direct` of a producer: for a rule of one body atom and no comparison, whose head
    atom binds every variable of the body (a variable subject, a constant or other variable
    object), the body triple built from the head triple's positions. Binding the head then
    always succeeds, and the join is one membership test of that triple."""
    s, o = head.subject, head.object
    if len(rule.body) != 1 or rule.tests or not isinstance(s, Var) or s == o:
        return None
    where = {s.name: 0, **({o.name: 2} if isinstance(o, Var) else {})}
    body = rule.body[0]
    subject = where.get(body.subject.name) if isinstance(body.subject, Var) else body.subject
    obj = where.get(body.object.name) if isinstance(body.object, Var) else body.object
    if subject is None or obj is None:
        return None
    return ((subject, body.predicate, obj),)


def _order(atoms: Iterable[Atom], known: set[str]) -> tuple[Atom, ...]:
    """Join order: repeatedly the atom with the most positions bound (constants count)."""
    todo, order, known = list(atoms), [], set(known)
    while todo:
        best = max(todo, key=lambda atom: _bound_positions(atom, known))
        todo.remove(best)
        order.append(best)
        known |= best.variables()
    return tuple(order)


def _bound_positions(atom: Atom, known: set[str]) -> int:
    return sum(1 for t in (atom.subject, atom.object) if not isinstance(t, Var) or t.name in known)


class Program:
    """A set of rules indexed by the predicates they read and write.

    Args:
        rules: the rules, in a stable order (derivations are found in this order, so the
            rule a derived fact is credited with does not depend on hashing).
    """

    def __init__(self, rules: Sequence[Rule]) -> None:
        self.rules = tuple(rules)
        # keyed by (predicate, constant object or None): the many class rules of an ontology
        # (``?x rdf:type C``) are then found by their class, not tried on every type triple
        self._triggers: dict[tuple[URIRef, Node | None], list[Step]] = {}
        self._producers: dict[tuple[URIRef, Node | None], list[Step]] = {}
        for rule in self.rules:
            for i, atom in enumerate(rule.body):
                rest = rule.body[:i] + rule.body[i + 1:]
                step = Step(rule, atom, _order(rest, set(atom.variables())), _direct(rule, atom))
                self._triggers.setdefault(_key(atom), []).append(step)
            for atom in rule.head:
                step = Step(rule, atom, _order(rule.body, set(atom.variables())),
                            _inverse(rule, atom))
                self._producers.setdefault(_key(atom), []).append(step)
        self.reads = frozenset(p for p, _ in self._triggers)
        self.writes = frozenset(p for p, _ in self._producers)
        self._by_predicate = (_by_predicate(self._triggers), _by_predicate(self._producers))

    def triggers(self, triple: Triple) -> list[Step]:
        """The compiled body atoms a triple can match (its predicate, and object if constant)."""
        found = self._by_predicate[0].get(triple[1], _NONE)
        return _lookup(self._triggers, triple) if found is None else found

    def producers(self, triple: Triple) -> list[Step]:
        """The compiled head atoms that can derive a triple."""
        found = self._by_predicate[1].get(triple[1], _NONE)
        return _lookup(self._producers, triple) if found is None else found

    def dynamic(self, spatial: Iterable[URIRef]) -> frozenset[URIRef]:
        """The dynamic properties: the spatial ones, and those a rule derives from them.

        A property derived only by restating rules (``isOn subPropertyOf isAt``) is not
        dynamic on its own: each of its facts repeats one of a dynamic property, whose
        divergence is already reported. It still carries dependence on to the rules that read
        it (a rule over ``isAt`` derives a dynamic property).
        """
        spatial = frozenset(spatial)
        depends: set[Node] = set(spatial)
        dynamic: set[Node] = set(spatial)
        changed = True
        while changed:
            changed = False
            for rule in self.rules:
                if not any(a.predicate in depends for a in rule.body):
                    continue
                for atom in rule.head:
                    if atom.predicate not in depends:
                        depends.add(atom.predicate)
                        changed = True
                    if not rule.restates and atom.predicate not in dynamic:
                        dynamic.add(atom.predicate)
                        changed = True
        return frozenset(p for p in dynamic if isinstance(p, URIRef))


def domain_rules(domain: Domain, extra: Sequence[Rule] = ()) -> tuple[Rule, ...]:
    """Every rule of a knowledge base: the OWL 2 RL axioms of the domain's graph, its
    relations' declared parents (a domain built in code may state them only there), its SWRL
    rules, then ``extra`` (a scenario's CONSTRUCT files); a rule stated twice counts once.

    The OWL axioms that name a term of an aligned vocabulary (the KnowRob/SOMA bridge:
    ``oro:isOn owl:equivalentProperty knowrob:isOntopOf``, ``isAt subPropertyOf
    dul:hasLocation``) are left out, unless a SWRL or CONSTRUCT rule reads such a term: they
    name bahis's relations for the tools of that family, which read bahis's data through the
    bridge, and restating every fact of every graph under each of those names would multiply
    the writes.
    """
    parents = [
        Rule(f"{relation.name} subPropertyOf {parent.split('#')[-1]}",
             (Atom(_X, relation.iri, _Y),), (Atom(_X, parent, _Y),), restates=True)
        for relation in domain.relations.values()
        for parent in sorted(relation.parents) if parent not in MARKER_PROPERTIES
    ]
    user = (*domain.rules, *extra)
    axioms = _without_aligned(tuple(axiom_rules(domain.graph)) + tuple(parents), user)
    unique: dict[tuple[tuple[Atom, ...], tuple[Atom, ...], tuple[Test, ...]], Rule] = {}
    for rule in (*axioms, *user):
        unique.setdefault((rule.body, rule.head, rule.tests), rule)
    return tuple(unique.values())


def _without_aligned(axioms: tuple[Rule, ...], user: Sequence[Rule]) -> tuple[Rule, ...]:
    """The axioms without those naming an aligned term no user rule needs (see above)."""
    foreign = foreign_namespaces(parse(s) for s in core_sources()[1:])

    def aligned(atoms: Iterable[Atom]) -> set[URIRef]:
        return {t for t in _terms(atoms) if namespace_of(t) in foreign}

    needed = {t for rule in user for t in aligned(rule.body)}
    grew = bool(needed)
    while grew:  # what concludes a needed term is needed, and so are its premises
        grew = False
        for rule in axioms:
            if aligned(rule.head) & needed and not aligned(rule.body) <= needed:
                needed |= aligned(rule.body)
                grew = True
    return tuple(r for r in axioms if aligned(r.head) | aligned(r.body) <= needed)


def _terms(atoms: Iterable[Atom]) -> list[URIRef]:
    """The vocabulary terms atoms name: a type atom's class, another atom's predicate."""
    return [a.object if a.predicate == RDF.type and isinstance(a.object, URIRef)
            else a.predicate for a in atoms]


_X, _Y = Var("x"), Var("y")


def _key(atom: Atom) -> tuple[URIRef, Node | None]:
    return (atom.predicate, None if isinstance(atom.object, Var) else atom.object)


_NONE: list[Step] = []


def _by_predicate(table: dict[tuple[URIRef, Node | None], list[Step]]
                  ) -> dict[Node, list[Step] | None]:
    """Per predicate of ``table``, its steps when none of them names a constant object (the
    same for every triple of the predicate: one lookup instead of `_lookup`'s two), None when
    some do (`_lookup` then picks by the object). A predicate not in it has no step."""
    found: dict[Node, list[Step] | None] = {}
    for p, o in table:
        if o is not None:
            found[p] = None
        elif p not in found:
            found[p] = table[(p, None)]
    return found


def _lookup(table: dict[tuple[URIRef, Node | None], list[Step]], triple: Triple) -> list[Step]:
    p, o = triple[1], triple[2]
    if not isinstance(p, URIRef):
        return []
    exact = table.get((p, o))
    loose = table.get((p, None))
    if exact is None:
        return loose or []
    return exact + loose if loose else exact


def bind(atom: Atom, triple: Triple, binding: Binding | None = None) -> Binding | None:
    """The binding that makes ``atom`` equal ``triple`` (extending ``binding``), or None."""
    found = dict(binding) if binding else {}
    for term, value in ((atom.subject, triple[0]), (atom.predicate, triple[1]),
                        (atom.object, triple[2])):
        if isinstance(term, Var):
            known = found.get(term.name)
            if known is None:
                found[term.name] = value
            elif known is not value and known != value:
                return None
        elif term is not value and term != value:  # identity first: rdflib's == is Python
            return None
    return found


def _value(term: Term, binding: Binding) -> Node | None:
    return binding.get(term.name) if isinstance(term, Var) else term


def join(atoms: tuple[Atom, ...], binding: Binding, facts: Facts, k: int = 0
         ) -> Iterator[Binding]:
    """Every extension of ``binding`` that matches ``atoms[k:]`` in ``facts``."""
    if k == len(atoms):
        yield binding
        return
    atom = atoms[k]
    s, o = _value(atom.subject, binding), _value(atom.object, binding)
    same = isinstance(atom.subject, Var) and atom.subject == atom.object
    for found_s, found_o in facts.match(s, atom.predicate, o):
        if same and found_s != found_o:
            continue
        extended = binding
        if s is None or o is None:
            extended = dict(binding)
            if s is None and isinstance(atom.subject, Var):
                extended[atom.subject.name] = found_s
            if o is None and isinstance(atom.object, Var):
                extended[atom.object.name] = found_o
        yield from join(atoms, extended, facts, k + 1)


def instantiate(atom: Atom, binding: Binding) -> Triple:
    """The triple an atom names under a binding that binds all its variables."""
    s, o = _value(atom.subject, binding), _value(atom.object, binding)
    if s is None or o is None:
        raise KeyError(f"unbound variable in {atom}")
    return (s, atom.predicate, o)


def passes(tests: tuple[Test, ...], binding: Binding) -> bool:
    """Whether every comparison holds under a binding that binds their variables."""
    for test in tests:
        left, right = _value(test.left, binding), _value(test.right, binding)
        if left is None or right is None or not _compare(test.op, left, right):
            return False
    return True


def _compare(op: str, left: Node, right: Node) -> bool:
    if op in ("equal", "notEqual"):
        same = left == right
        if isinstance(left, Literal) and isinstance(right, Literal):
            same = left.eq(right) if left.datatype and right.datatype else same
        return same if op == "equal" else not same
    if not (isinstance(left, Literal) and isinstance(right, Literal)):
        return False
    a, b = left.toPython(), right.toPython()
    try:
        if op == "lessThan":
            return bool(a < b)
        if op == "greaterThan":
            return bool(a > b)
        if op == "lessThanOrEqual":
            return bool(a <= b)
        return bool(a >= b)
    except TypeError:  # values of incomparable types (a number and a date): the test fails
        return False
