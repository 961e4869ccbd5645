"""Checking a domain ontology against the ontology conventions (docs/ontology.md).

People author domains by hand or in Protégé and the rest of bahis trusts the `Domain` blindly,
so every violation is reported here at once, each naming the file and the term, with what to do:
a term a person must name without ``rdfs:label``, an individual typed with an unknown class or a
class outside the core categories, an attribute without range or values, an undeclared (misspelt)
property or core term, words that name two different things, and what no reasoner would accept:
a ``rdfs:subClassOf`` cycle, a class disjoint with itself or under two disjoint classes, a term
that is both a class and a property, an individual of two disjoint classes (checked here, along
``rdfs:subClassOf``, without Java). Errors stop `load_domain`; warnings do not. Each problem
names its file and, where the file writes the term, its line (`ontology.locate`).
"""

from __future__ import annotations

import enum
from collections import defaultdict, deque
from collections.abc import Iterable
from dataclasses import dataclass

from rdflib import OWL, RDF, RDFS, Graph, Literal, URIRef
from rdflib.term import Node

from ontology.errors import RuleError, did_you_mean
from ontology.locate import TermLines
from ontology.rules import declared_terms, swrl_rules, undeclared
from ontology.schema import (
    CORE_NAMESPACES,
    ROOT_NAMES,
    SYSTEM_NAMESPACES,
    Schema,
    local_name,
    namespace_of,
    spoken_name,
)
from ontology.vocabulary import BAHIS


class Severity(enum.Enum):
    """How bad a problem is: an error stops loading, a warning is only reported."""

    ERROR = "error"
    WARNING = "warning"


@dataclass(frozen=True)
class Problem:
    """One violation of the ontology conventions, in one file, about one term.

    Attributes:
        file: the file as the user named it.
        term: the local name of the term concerned (empty for the file as a whole).
        message: what is wrong and what to do.
        severity: an error stops `load_domain`, a warning does not.
        line: the 1-based line where the file writes the term, when it does.
    """

    file: str
    term: str
    message: str
    severity: Severity = Severity.ERROR
    line: int | None = None

    @property
    def is_error(self) -> bool:
        """Whether the problem stops `load_domain`."""
        return self.severity is Severity.ERROR

    def __str__(self) -> str:
        """``FILE:LINE: TERM: message``, the shape of a scenario's problems (``FILE: TERM:
        message`` when the line is unknown)."""
        located = f"{self.file}:{self.line}" if self.line is not None else self.file
        where = f"{located}: {self.term}: " if self.term else f"{located}: "
        prefix = "warning: " if self.severity is Severity.WARNING else ""
        return f"{where}{prefix}{self.message}"


def format_failure(errors: list[Problem]) -> str:
    """The one-line message of `load_domain`'s OntologyError: the first error and a count."""
    first = str(errors[0])
    rest = len(errors) - 1
    if rest:
        plural = "s" if rest > 1 else ""
        first += f" (and {rest} more error{plural}: `bahis validate FILE` lists all)"
    return first


def check(
    schema: Schema,
    domain_files: list[tuple[str, Graph]],
    core_display: str,
    *,
    lines: dict[str, TermLines] | None = None,
    core_terms: frozenset[URIRef] = frozenset(),
) -> list[Problem]:
    """Every problem of the merged graph, attributed to the domain file that defines each term.

    Args:
        schema: the analysis of the merged graph.
        domain_files: the domain files (as named in messages) and their own graphs.
        core_display: the name of the core file (for problems of core terms).
        lines: where each domain file writes its terms (problems then carry a line).
        core_terms: the terms the core and alignment files define; a term of the core's
            namespaces outside it is a misspelling (not checked when empty).
    """
    return _Checker(schema, domain_files, core_display, lines or {}, core_terms).run()


class _Checker:
    def __init__(self, schema: Schema, files: list[tuple[str, Graph]], core_display: str,
                 lines: dict[str, TermLines], core_terms: frozenset[URIRef]) -> None:
        self.schema = schema
        self.graph = schema.graph
        self.files = files
        self.core_display = core_display
        self.lines = lines
        self.core_terms = core_terms
        self.unknown_core: set[URIRef] = set()
        """Terms already reported as misspelt core terms (or as both a class and a property):
        reported once, and the classes under them are not reported again as outside the core."""
        self.problems: list[Problem] = []
        self.category = schema.category_classes()
        self.attributes = schema.attributes()
        self.relations = [p for p, _ in schema.relations()]
        self.tasks = schema.task_classes()
        self.range_classes: set[URIRef] = set()
        for attribute in self.attributes:
            for cls in schema.ranges(attribute):
                self.range_classes |= schema.subclasses(cls)

    # ---------------------------------------------------------------- helpers
    def file_of(self, term: URIRef) -> str | None:
        """The domain file defining the term (None for terms of the core only)."""
        for display, graph in self.files:
            if (term, None, None) in graph:
                return display
        for display, graph in self.files:
            if (None, None, term) in graph or (None, term, None) in graph:
                return display
        return None

    def report(self, term: URIRef | None, message: str, warning: bool = False,
               file: str | None = None, at: URIRef | None = None) -> None:
        """Record a problem about ``term``, located at the line writing ``at`` (a term of the
        offending statement) or else the line defining ``term``."""
        where = file or (self.file_of(term) if term is not None else None)
        if where is None:
            where = self.files[0][0] if self.files and term is None else self.core_display
        severity = Severity.WARNING if warning else Severity.ERROR
        name = local_name(term) if term is not None else ""
        located = self.lines.get(where)
        line = None
        if located is not None:
            line = (located.mention(at) if at is not None else None) or located.line(term)
        self.problems.append(Problem(where, name, message, severity, line))

    def in_domain_files(self, term: URIRef) -> bool:
        return any((term, None, None) in graph for _, graph in self.files)

    def domain_triples(self, predicate=None) -> Iterable[tuple]:
        for _, graph in self.files:
            yield from graph.triples((None, predicate, None))

    def need_label(self, term: URIRef, what: str) -> None:
        if not self.schema.has_label(term):
            hint = spoken_name(local_name(term))
            self.report(term, f"{what} has no rdfs:label (the word people use for it): "
                              f'add rdfs:label "{hint}"')

    # ---------------------------------------------------------------- checks
    def run(self) -> list[Problem]:
        self.check_core_terms()
        self.check_class_property_clashes()
        self.check_cycles()
        self.check_disjointness()
        self.check_labels()
        self.check_attributes()
        self.check_types()
        self.check_unused_classes()
        self.check_properties_declared()
        self.check_attribute_values()
        self.check_name_clashes()
        self.check_words()
        self.check_not_empty()
        self.check_rules()
        unique = list(dict.fromkeys(self.problems))
        return sorted(unique, key=lambda p: (p.severity is not Severity.ERROR, p.file,
                                             p.line or 0))

    def check_core_terms(self) -> None:
        """A term of the core's namespaces that the core does not define is a misspelling
        (``bahis:MoveableObject``): the classes under it would fall under no category, and a
        scenario using them would fail later with a misleading hint. The bahis namespace is
        closed; an OpenRobots term is reported only when it is close to one the core defines
        (a domain may use other OpenRobots terms)."""
        if not self.core_terms:
            return
        known: dict[str, list[str]] = defaultdict(list)
        for term in self.core_terms:
            known[namespace_of(term)].append(local_name(term))
        closed = str(BAHIS._NS)
        for display, graph in self.files:
            for subject, predicate, value in graph:
                for term in (subject, value):
                    if (not isinstance(term, URIRef) or term in self.core_terms
                            or term in self.unknown_core or namespace_of(term) not in
                            CORE_NAMESPACES or (term is value and predicate == RDF.type)):
                        continue  # an unknown type is reported by check_types
                    namespace = namespace_of(term)
                    hint = did_you_mean(local_name(term), known[namespace])
                    if namespace != closed and hint is None:
                        continue
                    self.unknown_core.add(term)
                    prefix = "bahis" if namespace == closed else "oro"
                    extra = f" (did you mean {prefix}:{hint}?)" if hint else ""
                    self.report(subject if isinstance(subject, URIRef) else None,
                                f"refers to {prefix}:{local_name(term)}, which the core does not "
                                f"define{extra}", file=display, at=term)

    def _under_unknown_core(self, cls: URIRef) -> bool:
        return bool(self.unknown_core & (self.schema.superclasses(cls) | {cls}))

    def check_class_property_clashes(self) -> None:
        """A term declared (or used) both as a class and as a property."""
        both = self.schema.declared_classes() & self.schema.declared_properties()
        for term in sorted(both):
            if self.in_domain_files(term):
                self.unknown_core.add(term)  # not reported again as a class outside the core
                self.report(term, "is both a class and a property: bahis refers to terms by "
                                  "local name, so one term cannot be both (use two names)")

    def check_cycles(self) -> None:
        """``rdfs:subClassOf`` cycles (A under B under A), each reported once."""
        reported: set[URIRef] = set()
        for display, graph in self.files:
            for cls in sorted({c for c in graph.subjects(RDFS.subClassOf)
                               if isinstance(c, URIRef)}):
                if cls in reported:
                    continue
                path = self._cycle(cls)
                if path is None:
                    continue
                reported.update(path)
                chain = " -> ".join(local_name(c) for c in [*path, cls])
                self.report(cls, f"rdfs:subClassOf cycle: {chain} (classes under each other "
                                 "are one class: keep one, or say owl:equivalentClass)",
                            file=display)

    def _cycle(self, start: URIRef) -> list[URIRef] | None:
        """The classes from ``start`` up to the one whose parent is ``start`` again (a
        breadth-first search, so the shortest cycle), or None."""
        previous: dict[URIRef, URIRef] = {}
        todo: deque[URIRef] = deque([start])
        while todo:
            node = todo.popleft()
            for parent in self.graph.objects(node, RDFS.subClassOf):
                if parent == start and node != start:
                    path = [node]
                    while path[-1] != start:
                        path.append(previous[path[-1]])
                    return path[::-1]
                if isinstance(parent, URIRef) and parent != start and parent not in previous:
                    previous[parent] = node
                    todo.append(parent)
        return None

    def _disjoint(self) -> dict[URIRef, set[URIRef]]:
        """Each class and the classes declared disjoint with it (``owl:disjointWith`` both ways
        and the members of ``owl:AllDisjointClasses``)."""
        pairs: dict[URIRef, set[URIRef]] = defaultdict(set)
        for a, b in self.graph.subject_objects(OWL.disjointWith):
            if isinstance(a, URIRef) and isinstance(b, URIRef):
                pairs[a].add(b)
                pairs[b].add(a)
        for group in self.graph.subjects(RDF.type, OWL.AllDisjointClasses):
            for head in self.graph.objects(group, OWL.members):
                members = self._list(head)
                for a in members:
                    pairs[a].update(b for b in members if b != a)
        return pairs

    def _list(self, head: object) -> list[URIRef]:
        """The named members of an RDF list (a cyclic or branching list ends where it loops)."""
        members: list[URIRef] = []
        seen: set[object] = set()
        while head is not None and head != RDF.nil and head not in seen:
            seen.add(head)
            first = self.graph.value(head, RDF.first)
            if isinstance(first, URIRef):
                members.append(first)
            head = self.graph.value(head, RDF.rest)
        return members

    def check_disjointness(self) -> None:
        """A class disjoint with itself, a class under two disjoint classes, an individual of
        two disjoint classes: each can have no members (what HermiT would call inconsistent or
        unsatisfiable, found here along ``rdfs:subClassOf`` only)."""
        disjoint = self._disjoint()
        if not disjoint:
            return
        for display, graph in self.files:
            for a, b in graph.subject_objects(OWL.disjointWith):
                if a == b and isinstance(a, URIRef):
                    self.report(a, "class is declared disjoint with itself (owl:disjointWith): "
                                   "it can have no members", file=display)
        declared = self.schema.declared_classes()
        for cls in sorted(c for c in declared if self.in_domain_files(c)):
            above = self.schema.superclasses(cls) | {cls}
            clash = self._clash(above, above, disjoint)
            if clash is not None:
                x, y = clash
                self.report(cls, f"class is under both {local_name(x)} and {local_name(y)}, "
                                 "which are disjoint (owl:disjointWith): it can have no members")
        for display, graph in self.files:
            for subject in sorted({s for s in graph.subjects(RDF.type) if isinstance(s, URIRef)}):
                types = sorted(t for t in self.graph.objects(subject, RDF.type)
                               if isinstance(t, URIRef) and t in declared)
                self._check_individual(subject, types, disjoint, display)

    def _check_individual(self, subject: URIRef, types: list[URIRef],
                          disjoint: dict[URIRef, set[URIRef]], display: str) -> None:
        if len(types) < 2:
            return
        above = {t: self.schema.superclasses(t) | {t} for t in types}
        for i, first in enumerate(types):
            for second in types[i + 1:]:
                clash = self._clash(above[first], above[second], disjoint)
                if clash is None:
                    continue
                x, y = clash
                because = ("" if {x, y} == {first, second} else
                           f" ({local_name(x)} and {local_name(y)} are)")
                self.report(subject, f"is typed {local_name(first)} and {local_name(second)}, "
                                     f"which the ontology declares disjoint{because}: nothing "
                                     "can be both", file=display)
                return

    @staticmethod
    def _clash(left: frozenset[URIRef] | set[URIRef], right: frozenset[URIRef] | set[URIRef],
               disjoint: dict[URIRef, set[URIRef]]) -> tuple[URIRef, URIRef] | None:
        """Two different classes, one from each set, declared disjoint (the first in order)."""
        for x in sorted(left):
            for y in sorted(disjoint.get(x, set()) & set(right)):
                if x != y:
                    return x, y
        return None

    def check_labels(self) -> None:
        for cls in sorted(self.category):
            self.need_label(cls, "class")
        for task in self.tasks:
            self.need_label(task, "task")
        for relation in self.relations:
            self.need_label(relation, "relation")
        for attribute in self.attributes:
            self.need_label(attribute, "attribute")

    def check_attributes(self) -> None:
        for attribute in self.attributes:
            ranges = self.schema.ranges(attribute)
            if not ranges:
                self.report(attribute, "attribute has no rdfs:range: declare the class of its "
                                       "values (e.g. rdfs:range ex:Material)")
                continue
            if len(ranges) > 1:
                names = ", ".join(local_name(r) for r in ranges)
                self.report(attribute, f"attribute has several ranges ({names}): its values are "
                                       "read from the first only", warning=True)
            values = self.schema.instances(ranges[0])
            if not values:
                self.report(attribute, f"attribute's range {local_name(ranges[0])} has no values: "
                                       f"declare them (ex:x a {local_name(ranges[0])} ; "
                                       'rdfs:label "x")')
            for value in values:
                self.need_label(value, f"value of {local_name(attribute)}")

    def _acceptable_type(self, cls: URIRef) -> bool:
        namespace = namespace_of(cls)
        return (cls in self.category or cls in self.range_classes or cls in self.tasks
                or namespace in CORE_NAMESPACES or namespace in SYSTEM_NAMESPACES)

    def check_types(self) -> None:
        declared = self.schema.declared_classes()
        known_names = sorted({local_name(c) for c in declared})
        for subject, _, cls in self.domain_triples(RDF.type):
            if not isinstance(cls, URIRef) or namespace_of(cls) in SYSTEM_NAMESPACES:
                continue
            if cls not in declared:
                hint = did_you_mean(local_name(cls), known_names)
                extra = f" (did you mean {hint}?)" if hint else ""
                self.report(subject if isinstance(subject, URIRef) else None,
                            f"typed with unknown class {local_name(cls)}{extra}: declare it "
                            f"(a owl:Class ; rdfs:subClassOf one of {ROOT_NAMES})")
            elif not self._acceptable_type(cls) and not self._under_unknown_core(cls):
                self.report(cls, f"class is the type of {local_name(subject)} but is not under "
                                 f"any core term ({ROOT_NAMES}): add rdfs:subClassOf one of them")

    def check_unused_classes(self) -> None:
        for display, graph in self.files:
            for cls in sorted(set(graph.subjects(RDF.type, OWL.Class))):
                if (not isinstance(cls, URIRef) or self._acceptable_type(cls)
                        or self._under_unknown_core(cls)):
                    continue
                if namespace_of(cls) in self.schema.foreign_namespaces:
                    continue
                if (None, RDF.type, cls) in self.graph:
                    continue  # reported by check_types
                self.report(cls, f"class is not under any core term ({ROOT_NAMES}) nor the "
                                 "range of an attribute: bahis ignores it", warning=True,
                            file=display)

    def check_properties_declared(self) -> None:
        declared = self.schema.declared_properties()
        names = sorted({local_name(p) for p in declared})
        own = {namespace_of(c) for c in self.category if self.in_domain_files(c)}
        own |= CORE_NAMESPACES
        seen = set()
        for display, graph in self.files:
            for subject, predicate in graph.subject_predicates():
                if predicate in declared or predicate in seen or namespace_of(predicate) not in own:
                    continue
                seen.add(predicate)
                hint = did_you_mean(local_name(predicate), names)
                extra = f" (did you mean {hint}?)" if hint else ""
                self.report(subject if isinstance(subject, URIRef) else None,
                            f"uses undeclared property {local_name(predicate)}{extra}",
                            file=display)

    def check_attribute_values(self) -> None:
        for attribute in self.attributes:
            ranges = self.schema.ranges(attribute)
            values = set(self.schema.instances(ranges[0])) if ranges else set()
            value_names = sorted(local_name(v) for v in values)
            functional = self.schema.has_type(attribute, OWL.FunctionalProperty)
            per_subject: dict[URIRef, int] = defaultdict(int)
            for subject, _, value in self.domain_triples(attribute):
                name = local_name(attribute)
                per_subject[subject] += 1
                if isinstance(value, Literal):
                    cls = local_name(ranges[0]) if ranges else "its range"
                    self.report(subject, f"{name} value is the literal {str(value)!r}: use an "
                                         f"individual of {cls} (e.g. ex:red)")
                elif ranges and value not in values:
                    hint = did_you_mean(local_name(value), value_names)
                    extra = f" (did you mean {hint}?)" if hint else ""
                    self.report(subject, f"{name} value {local_name(value)} is not a "
                                         f"{local_name(ranges[0])}{extra}")
            if functional:
                for subject, count in per_subject.items():
                    if count > 1:
                        self.report(subject, f"{local_name(attribute)} is functional but has "
                                             f"{count} values")

    def check_name_clashes(self) -> None:
        by_name: dict[str, set[URIRef]] = defaultdict(set)
        for term in [*self.category, *self.attributes, *self.relations, *self.tasks]:
            by_name[local_name(term)].add(term)
        for subject, _, cls in self.graph.triples((None, RDF.type, None)):
            if cls in self.category and isinstance(subject, URIRef):
                by_name[local_name(subject)].add(subject)
        for name, terms in sorted(by_name.items()):
            if len(terms) > 1:
                iris = ", ".join(sorted(str(t) for t in terms))
                self.report(sorted(terms)[-1], f"local name {name} names several terms ({iris}): "
                                               "bahis refers to terms by local name")

    def check_words(self) -> None:
        owners: dict[str, dict[URIRef, str]] = defaultdict(dict)

        def add(term: URIRef, what: str, required: bool = True) -> None:
            words = self.schema.words(term, required=required)
            for word in words.all() if words else ():
                owners[word.lower()].setdefault(term, what)

        for cls in self.category:
            add(cls, "class")
        for task in self.tasks:
            add(task, "task")
        for relation in self.relations:
            add(relation, "relation")
        for attribute in self.attributes:
            add(attribute, "attribute")
            for cls in self.schema.ranges(attribute)[:1]:
                for value in self.schema.instances(cls):
                    add(value, f"value of {local_name(attribute)}")
        for subject, _, cls in self.graph.triples((None, RDF.type, None)):
            if cls in self.category and isinstance(subject, URIRef):
                add(subject, "individual", required=False)
        for word, terms in sorted(owners.items()):
            if len(terms) > 1 and not self._harmless(terms):
                named = ", ".join(f"{local_name(t)} ({w})" for t, w in sorted(terms.items()))
                culprit = next((t for t in sorted(terms) if self.in_domain_files(t)),
                               sorted(terms)[0])
                self.report(culprit, f"the word {word!r} names several terms: {named}",
                            warning=True)

    def _harmless(self, terms: dict[URIRef, str]) -> bool:
        """Shared words that are not confusing: an individual named like its own class, and
        relations told apart by their landmark class ("from")."""
        relations = [t for t, what in terms.items() if what == "relation"]
        if len(relations) == len(terms) and all(
            (t, BAHIS.landmarkClass, None) in self.graph for t in relations
        ):
            return True
        individuals = [t for t, what in terms.items() if what == "individual"]
        classes = [t for t, what in terms.items() if what == "class"]
        if len(individuals) == 1 and len(individuals) + len(classes) == len(terms):
            types = set(self.graph.objects(individuals[0], RDF.type))
            ancestors = set(types)
            for cls in types:
                if isinstance(cls, URIRef):
                    ancestors |= self.schema.superclasses(cls)
            return all(cls in ancestors for cls in classes)
        return False

    def check_rules(self) -> None:
        """SWRL rules that cannot be read, or that name undeclared properties or classes."""
        properties, classes = declared_terms(self.graph)
        for found in swrl_rules(self.graph, self.file_of_node):
            if isinstance(found, RuleError):
                self.problems.append(Problem(found.file, f"rule {found.rule}", found.problem))
                continue
            problem = undeclared(found, properties, classes)
            if problem:
                self.problems.append(Problem(found.source, f"rule {found.name}", problem))

    def file_of_node(self, node: Node) -> str:
        """The domain file holding a (blank) node, else the first domain file."""
        for display, graph in self.files:
            if (node, None, None) in graph:
                return display
        return self.files[0][0] if self.files else self.core_display

    def check_not_empty(self) -> None:
        for display, graph in self.files:
            if not any((c, None, None) in graph for c in self.category) and not any(
                (None, RDF.type, c) in graph for c in self.category
            ):
                self.problems.append(Problem(
                    display, "", f"declares no class under the core terms ({ROOT_NAMES}) and no "
                                 "individual of one: is this a bahis domain?", Severity.WARNING))
