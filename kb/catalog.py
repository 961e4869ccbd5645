"""The static knowledge of a knowledge base: which individuals and agents exist, their class,
attributes and words.

The static graph is the truth; the `Catalog` keeps it mirrored in `Names` so that every name
a caller passes is resolved (and every declaration checked) in Python before anything reaches
a query, and rebuilds that mirror from the store when a dataset is reopened or imported.
Declaring computes the triples to write; the knowledge base writes them, then commits the
entry, so a failed write never leaves a name without its triples.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping

from rdflib import RDFS, SKOS, URIRef

from kb.errors import KnowledgeBaseError
from kb.graphs import Triple, individual_triples, static_graph_of
from kb.names import HUMAN, ROBOT, Individual, Names, check_identifier, local_name
from kb.queries import static_types, static_values
from kb.stores import Quad, Row, bound
from ontology.domain import Domain, DomainClass, Kind, Words
from ontology.vocabulary import GRAPH_STATIC, ORO

_AGENT_CLASSES = {HUMAN: (ORO.Human, "Human", Kind.HUMAN), ROBOT: (ORO.Robot, "Robot", Kind.ROBOT)}


def labels_of(labels: str | Iterable[str] | None, name: str) -> tuple[str, ...]:
    """Validated words: one string or several, none empty."""
    items = (labels,) if isinstance(labels, str) else tuple(labels or ())
    for label in items:
        if not isinstance(label, str) or not label.strip():
            raise KnowledgeBaseError(f"{name}: labels must be non-empty strings, got {label!r}")
    return tuple(label.strip() for label in items)


def merge_words(old: Words | None, new: tuple[str, ...]) -> Words | None:
    """Old words first (the label stays the label), then the new ones not yet there."""
    words = list(old.all()) if old else []
    words += [w for w in new if w not in words]
    return Words(words[0], tuple(words[1:])) if words else None


def _static(triples: Iterable[Triple]) -> list[Quad]:
    return [(*t, GRAPH_STATIC) for t in triples]


class Catalog:
    """Individuals and agents by name, for one domain."""

    def __init__(self, domain: Domain) -> None:
        self.domain = domain
        self.names = Names()
        self._class_by_iri = {str(c.iri): c for c in domain.classes.values()}
        self._folded: dict[str, str] = {}
        """Upper-cased name -> the name declared under it, for the only-by-case check (looked
        up, not compared with every earlier name: that scan took 12 s at 5,000 objects).
        A name enters at declaration, before the knowledge base commits its entry, so a hit is
        confirmed against `names` (a failed write leaves no entry)."""

    def ontology_quads(self) -> list[Quad]:
        """The ontology and the types of the individuals it declares (class closure)."""
        quads: list[Quad] = static_graph_of(self.domain.graph)
        for individual in self.domain.individuals.values():
            for class_name in individual.classes:
                cls = self.domain.classes.get(class_name)
                if cls is not None:
                    quads += _static(individual_triples(individual.iri, cls, (), ()))
        return quads

    def sync(self, select: Callable[[str], list[Row]]) -> None:
        """Rebuilds the names from the static graph (``select`` runs a query on the store)."""
        types: dict[str, set[str]] = {}
        agents: dict[str, str] = {}
        for s, c in bound(select(static_types())):
            if c in (str(ORO.Human), str(ORO.Robot)):
                agents[s] = HUMAN if c == str(ORO.Human) else ROBOT
            if c in self._class_by_iri or s in agents:
                types.setdefault(s, set()).add(c)
        attributes: dict[str, dict[str, list[str]]] = {}
        by_iri = {str(a.iri): a for a in self.domain.attributes.values()}
        for s, p, o in bound(select(static_values([URIRef(i) for i in by_iri]))):
            attribute = by_iri[p]
            value = next((v.name for v in attribute.values if str(v.iri) == o), local_name(o))
            attributes.setdefault(s, {}).setdefault(attribute.name, []).append(value)
        labels: dict[str, dict[str, list[str]]] = {}
        for s, p, o in bound(select(static_values([RDFS.label, SKOS.altLabel]))):
            labels.setdefault(s, {}).setdefault(p, []).append(o)
        names = Names()
        for s, classes in sorted(types.items()):
            cls = self._most_specific(classes, agents.get(s))
            if cls is None:
                continue
            words = labels.get(s, {})
            main = sorted(words.get(str(RDFS.label), []))
            all_words = main + sorted(set(words.get(str(SKOS.altLabel), [])) - set(main[:1]))
            names.add(
                Individual(
                    name=local_name(s),
                    iri=URIRef(s),
                    cls=cls,
                    attributes={k: tuple(sorted(v)) for k, v in attributes.get(s, {}).items()},
                    words=Words(all_words[0], tuple(all_words[1:])) if all_words else None,
                    agent=agents.get(s),
                )
            )
        self.names = names
        self._folded = {}
        for entry in names:
            self._folded.setdefault(entry.name.upper(), entry.name)

    def _most_specific(self, classes: set[str], agent: str | None) -> DomainClass | None:
        if agent is not None:
            return self.agent_class(agent)
        known = [self._class_by_iri[c] for c in classes if c in self._class_by_iri]
        leaves = [c for c in known if not any(c.iri in other.ancestors for other in known)]
        return min(leaves, key=lambda c: c.name) if leaves else None

    def agent_class(self, agent: str) -> DomainClass:
        """The domain's class for humans or robots (oro:Human / oro:Robot), or a stand-in."""
        iri, name, kind = _AGENT_CLASSES[agent]
        cls = self._class_by_iri.get(str(iri))
        return cls if cls is not None else self._core_agent_class(agent)

    @staticmethod
    def _core_agent_class(agent: str) -> DomainClass:
        iri, name, kind = _AGENT_CLASSES[agent]
        return DomainClass(iri, name, Words(name.lower()), frozenset({kind}))

    def declare_individual(
        self,
        name: str,
        cls: str,
        attributes: Mapping[str, str | Iterable[str]] | None,
        labels: str | Iterable[str],
    ) -> tuple[Individual, list[Quad]]:
        """The entry and static quads of a thing; validates against earlier declarations."""
        check_identifier(name, "individual")
        dcls = self.domain.cls(cls)
        if dcls.kinds & {Kind.HUMAN, Kind.ROBOT}:
            raise KnowledgeBaseError(
                f"{name}: {dcls.name} is an agent class: use add_human/add_robot"
            )
        resolved: dict[str, tuple[tuple[str, URIRef, URIRef], ...]] = {}
        for key, raw in (attributes or {}).items():
            attribute = self.domain.attribute(key)
            given = (raw,) if isinstance(raw, str) else tuple(raw)
            if attribute.functional and len(given) != 1:
                raise KnowledgeBaseError(
                    f"{name}: {attribute.name} is functional: expected one value, got {list(given)}"
                )
            resolved[attribute.name] = tuple(
                (value.name, attribute.iri, value.iri) for value in map(attribute.value, given)
            )
        words = labels_of(labels, name)
        existing = self._existing(name, agent=None)
        if existing is not None:
            dcls = self._merge_class(existing, dcls)
            merged = dict(existing.attributes)
            for attr_name, values in resolved.items():
                new = tuple(sorted({v[0] for v in values}))
                old = merged.get(attr_name)
                if old and old != new and self.domain.attributes[attr_name].functional:
                    raise KnowledgeBaseError(
                        f"{name}: {attr_name} is already {old[0]!r}, cannot make it {new[0]!r}"
                    )
                merged[attr_name] = tuple(sorted({*(old or ()), *new}))
            iri = existing.iri
        else:
            merged = {k: tuple(sorted(v[0] for v in vs)) for k, vs in resolved.items()}
            iri = self.domain.iri(name)
        all_words = merge_words(existing.words if existing else None, words)
        pairs = [(a, v) for values in resolved.values() for _, a, v in values]
        triples = individual_triples(iri, dcls, pairs, all_words.all() if all_words else ())
        return Individual(name, iri, dcls, merged, all_words, None), _static(triples)

    def declare_agent(
        self, name: str, kind: str, labels: str | Iterable[str]
    ) -> tuple[Individual, list[Quad]]:
        """The entry and static quads of a human or the robot (typed oro:Human/oro:Robot)."""
        check_identifier(name, kind)
        words = labels_of(labels, name)
        if kind == ROBOT:
            robots = self.names.agents(ROBOT)
            if robots and robots[0].name != name:
                raise KnowledgeBaseError(
                    f"cannot add robot {name!r}: the knowledge base already has robot "
                    f"{robots[0].name}"
                )
        existing = self._existing(name, agent=kind)
        cls = self.agent_class(kind)
        iri = existing.iri if existing else self.domain.iri(name)
        all_words = merge_words(existing.words if existing else None, words)
        triples = individual_triples(iri, cls, (), all_words.all() if all_words else ())
        if cls.iri != _AGENT_CLASSES[kind][0]:
            triples += individual_triples(iri, self._core_agent_class(kind), (), ())
        return Individual(name, iri, cls, {}, all_words, kind), _static(triples)

    def _existing(self, name: str, agent: str | None) -> Individual | None:
        """The entry already declared under ``name`` (None), checking it is the same kind."""
        existing = self.names.get(name)
        if existing is None:
            clash = self._folded.get(name.upper())
            if clash is not None and clash != name and self.names.get(clash) is not None:
                raise KnowledgeBaseError(
                    f"cannot add {name!r}: it differs from {clash!r} only by case"
                )
            self._folded[name.upper()] = name
            return None
        if existing.agent != agent:
            what = existing.agent or f"individual of class {existing.cls.name}"
            raise KnowledgeBaseError(f"cannot add {name!r} as {agent or 'a thing'}: it is a {what}")
        return existing

    @staticmethod
    def _merge_class(existing: Individual, cls: DomainClass) -> DomainClass:
        if cls.iri == existing.cls.iri or cls.iri in existing.cls.ancestors:
            return existing.cls
        if existing.cls.iri in cls.ancestors:
            return cls
        raise KnowledgeBaseError(
            f"cannot add {existing.name!r} as a {cls.name}: it is already a {existing.cls.name}"
        )
