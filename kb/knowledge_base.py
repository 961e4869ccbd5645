"""`KnowledgeBase`: the robot's world model and each human's beliefs, on one RDF dataset.

The facade owns a store (`kb.stores`), a registry of names (`kb.names`) and a mirror of the
dynamic graphs (`kb.updates`); the SPARQL lives in `kb.queries`, `kb.matching`,
`kb.divergence` and `kb.provenance`. Every public method takes and returns local names
(``"BROWN_BOOK"``, ``"isOn"``), resolves them against what the KB knows before anything
reaches a query, and runs under one re-entrant lock: one writer (perception) and any number of
readers (dialogue) can share a knowledge base across threads.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from types import TracebackType

from rdflib import OWL, RDF, Dataset, URIRef
from rdflib import Literal as RdfLiteral

from kb.backend import Backend, Quad, Row, bound
from kb.catalog import Catalog
from kb.config import KBConfig
from kb.divergence import (
    Divergence,
    DivergenceView,
    digest_query,
    landmark_category,
    pair_values,
    reference_query,
)
from kb.errors import KnowledgeBaseError, UnknownNameError
from kb.export import check_format, read_into, write_atomically
from kb.graphs import record_seq
from kb.matching import (
    Description,
    MatchSide,
    match_query,
    match_side,
    resolve_description,
    views_query,
)
from kb.names import HUMAN, ROBOT, Individual, Names, local_name
from kb.provenance import how_name, record_quads, records_query
from kb.queries import (
    USER_PREFIXES,
    declared_classes,
    dynamic_graphs,
    inference_marks,
    known_subjects,
    static_terms,
    subject_facts,
    user_prefixes,
)
from kb.query_check import QueryLimits, check_query
from kb.records import (
    BeliefChange,
    BeliefRecord,
    Declaration,
    Fact,
    How,
    Inference,
    Revision,
)
from kb.rules import Derivations, Plan, Program, RuleEngine, domain_rules
from kb.rules.index import Triple
from kb.rules.subscriptions import Event, Hub, On, all_solutions, deliver, rendered
from kb.sharing import Lock, RefreshingLock, retry_on_conflict
from kb.stores import ClosedBackend, open_store
from kb.updates import (
    DIGEST,
    WITHDRAWN,
    Diff,
    FactsInput,
    GraphMirror,
    Pair,
    Resolved,
    check_cause,
    check_step,
    resolve_facts,
    with_digest,
    withdrawn,
)
from ontology.domain import Domain, Kind, Words
from ontology.rules import read_pattern
from ontology.rules.model import Rule
from ontology.vocabulary import (
    AGENT_GRAPH_PREFIX,
    GRAPH_ROBOT,
    GRAPH_STATIC,
    agent_graph,
)

_MATCH_CACHE_SIZE = 1024
_ROBOT_GRAPH = frozenset({GRAPH_ROBOT})
"""Tested by membership on the write path: hashes differ for a human's graph, so no rdflib
``==`` (a Python call) is made."""
_COMPACT_AFTER = 20_000
"""Quads removed (since the last compaction) after which `rewind_provenance` compacts the
store (`kb.stores.Backend.compact`): a copy of the live quads every few hundred dialogues."""


class KnowledgeBase:
    """Static knowledge, the robot's facts and every human's beliefs, with provenance.

    Args:
        domain: the validated domain (`ontology.load_domain`): classes, attributes, relations
            and words come from it, never from code.
        config: which store; the default is Oxigraph in memory.

    Example (the bundled flat domain declares the books and tables):

    >>> from ontology import load_domain
    >>> kb = KnowledgeBase(load_domain("flat"), KBConfig(store="oxigraph"))
    >>> kb.add_robot("ROBOT"); kb.add_human("ALICE")
    >>> kb.perceive("ALICE", {"BROWN_BOOK": [("isOn", "BEDSIDE_TABLE")]}, step=1)
    ['BROWN_BOOK']
    >>> kb.update_robot({"BROWN_BOOK": [("isOn", "KITCHEN_TABLE")]}, step=3, cause="swap")
    ['BROWN_BOOK']
    >>> [d.as_dict() for d in kb.divergences("ALICE")]  # doctest: +NORMALIZE_WHITESPACE
    [{'agent': 'ALICE', 'subject': 'BROWN_BOOK', 'property': 'isOn',
      'robot_value': 'KITCHEN_TABLE', 'agent_value': 'BEDSIDE_TABLE'}]
    >>> kb.match(Description(type="book", relations=(("isOn", "BEDSIDE_TABLE"),)), "ALICE")
    ['BROWN_BOOK']
    >>> [(r.how, r.step) for r in kb.provenance("ALICE", "BROWN_BOOK")]
    [('perceived', 1)]
    """

    def __init__(
        self, domain: Domain, config: KBConfig | None = None, rules: Sequence[Rule] = ()
    ) -> None:
        self._open(domain, config or KBConfig(), source=None, rules=rules)

    # ------------------------------------------------------------------ opening, closing
    def _open(
        self,
        domain: Domain,
        config: KBConfig,
        source: tuple[Path, str] | None,
        rules: Sequence[Rule] = (),
    ) -> None:
        self._domain = domain
        self._config = config
        self._backend: Backend = open_store(config)
        # on a store other processes write, entering the lock first catches up (kb.sharing)
        self._lock: Lock = (
            RefreshingLock(self._refresh) if self._backend.shared else threading.RLock()
        )
        self._catalog = Catalog(domain)
        self._mirror = GraphMirror()
        self._subscribers: list[Callable[[BeliefChange], None]] = []
        self._seq = 0
        # belief records written since the oldest `provenance_mark` (None: no mark yet)
        self._journal: list[tuple[int, list[Quad]]] | None = None
        self._journal_start = 0
        self._churn = 0  # quads removed since the store was last compacted
        self._declarations = 0
        self._match_cache: dict[tuple[Description, URIRef, URIRef | None], str] = {}
        self._categories: dict[str, Kind | None] = {}
        self._graph_agents: tuple[Names, int, dict[URIRef, URIRef]] | None = None
        self._human_graphs: dict[str, URIRef] = {}
        self._resolved: dict[tuple[str, str], Resolved] = {}
        self._resolved_for: tuple[Names, int] | None = None
        self._divergence_cache: dict[tuple[str, ...], str] = {}
        self._divergence_view = DivergenceView(self._to_divergences)
        relations = list(domain.relations.values())
        self._relation_by_iri = {str(r.iri): r for r in relations}
        self._spatial = frozenset(r.iri for r in relations if r.spatial)
        self._rules = domain_rules(domain, rules)
        program = Program(self._rules)
        # divergence compares every dynamic property: spatial, or derived from one by a rule
        self._dynamic = program.dynamic(self._spatial)
        # what a digest covers: the facts divergence compares, and the withdrawal markers
        self._compared = self._dynamic | {WITHDRAWN}
        self._functional = frozenset(
            local_name(p) for p in self._dynamic if (p, RDF.type, OWL.FunctionalProperty)
            in domain.graph
        )
        self._assertable = frozenset(r.iri for r in relations) | {WITHDRAWN}
        self._derivations = Derivations(RuleEngine(program), self._assertable)
        self._prefixes = user_prefixes(domain.namespace)
        self._hub = Hub()
        try:
            self._fill(source)
        except BaseException:
            self._backend.close()  # release an on-disk store's lock at once, then re-raise
            raise

    @retry_on_conflict
    def _fill(self, source: tuple[Path, str] | None) -> None:
        """Imports ``source``, or writes the ontology into a new store, then mirrors it."""
        self._backend.changed_elsewhere()  # a shared store: start from its current revision
        if source is not None:
            if not self._backend.is_empty():
                where = self._config.path or self._config.url or "the store"
                raise KnowledgeBaseError(
                    f"{where}: cannot import {source[0]} into a store that holds data"
                )
            read_into(self._backend, *source)
            self._sync(static=True)
        elif self._backend.is_empty():
            self._populate()
            self._sync(static=False)
        else:
            self._check_domain()
            self._sync(static=True)

    def _check_domain(self) -> None:
        """A store that holds data must hold this domain's knowledge base: reading another
        domain's (a flat's store opened with the kitchen) would silently show its facts
        under names this domain does not have."""
        own = [c.iri for c in self._domain.classes.values()
               if str(c.iri).startswith(self._domain.namespace)]
        if own and not self._backend.select(declared_classes(own)):
            where = self._config.path or self._config.url or "the store"
            raise KnowledgeBaseError(
                f"{where}: holds the knowledge base of another domain, none of the classes of "
                f"{self._domain.namespace}: open it with its own domain, or use an empty store"
            )

    def _refresh(self) -> None:
        """Rebuilds the mirror when another process wrote the shared store (`kb.sharing`):
        called on entering the lock, so every method sees every write committed before it."""
        if self._backend.changed_elsewhere():
            self._sync(static=True)
            self._declarations += 1  # readers re-read names: others may have declared some

    def _populate(self) -> None:
        """Writes the ontology, the individuals it declares and the static graph's closure
        under the rules into the static graph."""
        quads = self._catalog.ontology_quads()
        engine = self._derivations.engine
        derived = engine.load_static([(s, p, o) for s, p, o, _ in quads])
        self._backend.apply((), [*quads, *((s, p, o, GRAPH_STATIC) for s, p, o in derived)])

    def _sync(self, static: bool) -> None:
        """Rebuilds the registry, the write-side mirror and the closures from the store's
        contents (``static``: the static closure too, from the store)."""
        self._catalog.sync(self._backend.select)
        self._mirror.load(bound(self._backend.select(dynamic_graphs())))
        if static:
            self._load_static()
        records = self._backend.select(records_query())
        self._seq = max((record_seq(r[0] or "") for r in records), default=0)
        steps: dict[tuple[str, str], int] = {}
        for _, agent, subject, _, step, _ in records:
            key = (agent or "", subject or "")
            steps[key] = max(steps.get(key, 0), int(step or 0))
        self._load_graphs(steps)
        self._journal = None
        self._match_cache.clear()
        self._categories.clear()
        self._divergence_cache.clear()
        self._divergence_view.reset()

    def _load_static(self) -> None:
        """Restarts the static closure from the static graph; writes what it lacks."""
        engine = self._derivations.engine
        rows = self._backend.select(static_terms(sorted(engine.tracked))) if engine.tracked \
            else []
        triples: list[Triple] = []
        for s, p, o, literal, datatype, language in rows:
            if s is None or p is None or o is None:
                continue
            if literal == "true":
                kind = URIRef(datatype) if datatype and not language else None
                triples.append((URIRef(s), URIRef(p), RdfLiteral(o, lang=language or None,
                                                                 datatype=kind)))
            else:
                triples.append((URIRef(s), URIRef(p), URIRef(o)))
        derived = engine.load_static(triples)
        if derived:
            self._backend.apply((), [(s, p, o, GRAPH_STATIC) for s, p, o in derived])

    def _agent_graphs(self) -> dict[URIRef, URIRef]:
        """graph -> agent IRI, for the robot and every human (kept while the agents are)."""
        names = self._names
        cached = self._graph_agents
        if cached is not None and cached[0] is names and cached[1] == names.agent_version:
            return cached[2]
        robots = names.agents(ROBOT)
        found = {GRAPH_ROBOT: robots[0].iri} if robots else {}
        found.update({self._human_graph(e.name): e.iri for e in names.agents(HUMAN)})
        self._graph_agents = (names, names.agent_version, found)
        return found

    def _load_graphs(self, steps: Mapping[tuple[str, str], int]) -> None:
        """Splits every agent graph into asserted and derived, restarts its closure and writes
        the digests and derived triples every subject should have where they are missing or
        stale.

        Derived are the triples of predicates only rules write, and those marked as derived
        (`kb.rules.derivations`); the rest was asserted. A dataset this knowledge base wrote
        is already right; one written by hand, by another tool or with other rules may not
        be, and the Oxigraph divergence plan trusts the digests (`kb.divergence`). One
        transaction, nothing when all agree.
        """
        derivations = self._derivations
        engine = derivations.engine
        agents = self._agent_graphs()
        graph_of = {str(iri): graph for graph, iri in agents.items()}
        marked: set[tuple[URIRef, str, str, str]] = set()
        for agent, s, p, o in bound(self._backend.select(inference_marks())):
            graph = graph_of.get(agent)
            if graph is not None:
                marked.add((graph, s, p, o))
        only_derived = engine.tracked - derivations.assertable
        diffs = []
        for graph, agent in agents.items():
            asserted: dict[URIRef, frozenset[Pair]] = {}
            for subject, pairs in self._mirror.subjects(graph).items():
                asserted[subject] = frozenset(
                    (p, o) for p, o in pairs if p != DIGEST and p not in only_derived
                    and (graph, str(subject), str(p), str(o)) not in marked
                )
            subject_steps = {s: steps.get((str(agent), str(s)), 0) for s in asserted}
            derivations.load(graph, asserted, subject_steps)
            subjects = set(self._mirror.subjects(graph)) | set(engine.derived_subjects(graph))
            expected = {
                s: self._with_digest(graph, derivations.stored(graph, s),
                                     derivations.asserted(graph, s))
                for s in subjects
            }
            diff = self._mirror.diff(graph, expected)
            if diff.new:
                diffs.append(diff)
        if diffs:
            self._backend.apply(
                [q for d in diffs for q in d.removed], [q for d in diffs for q in d.added]
            )
            for diff in diffs:
                self._mirror.commit(diff)

    @property
    def _names(self) -> Names:
        return self._catalog.names

    @classmethod
    def import_(
        cls,
        path: str | Path,
        domain: Domain,
        config: KBConfig | None = None,
        format: str | None = None,  # noqa: A002 - the name of the interface
        rules: Sequence[Rule] = (),
    ) -> KnowledgeBase:
        """A knowledge base holding a dataset exported by `export` (TriG or N-Quads).

        Args:
            path: the file; its suffix (.trig, .nq) gives the format unless ``format`` does.
            domain: the domain the dataset was made with.
            config: the store to load it into (must be empty).
            rules: the rules beyond the domain's (a scenario's CONSTRUCT files), as given to
                the constructor when the dataset was made.

        Raises:
            KnowledgeBaseError: the file is missing or corrupt (one line naming the file).
        """
        path = Path(path)
        kb = cls.__new__(cls)
        kb._open(domain, config or KBConfig(), source=(path, check_format(format, path)),
                 rules=rules)
        return kb

    def export(self, path: str | Path, format: str | None = None) -> None:  # noqa: A002
        """Writes the whole dataset (every graph, provenance included) atomically.

        Args:
            path: the target file.
            format: ``"trig"`` or ``"nquads"``; None: from the suffix (.nq -> N-Quads),
                TriG otherwise.
        """
        path = Path(path)
        fmt = check_format(format, path, default="trig")
        prefixes = {
            k: v
            for k, v in self._prefixes.items()
            if k in USER_PREFIXES and k not in ("graph", "agent")
        }
        prefixes["ex"] = self._domain.namespace
        with self._lock:
            write_atomically(self._backend, path, fmt, prefixes)

    def close(self) -> None:
        """Releases the store (an on-disk Oxigraph directory can then be reopened); any
        later use raises KnowledgeBaseError. Closing twice is harmless."""
        self._lock.acquire()  # not `with`: on a shared store that would query the server
        try:
            if not isinstance(self._backend, ClosedBackend):
                self._backend.close()
                self._backend = ClosedBackend(self._backend.name)
        finally:
            self._lock.release()

    def _require_open(self) -> None:
        """A closed knowledge base answers nothing, not even what its mirror still holds."""
        if isinstance(self._backend, ClosedBackend):
            raise KnowledgeBaseError(f"the knowledge base ({self._backend.name} store) is closed")

    def __enter__(self) -> KnowledgeBase:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

    def __repr__(self) -> str:
        return (
            f"KnowledgeBase(store={self._backend.name!r}, individuals="
            f"{len(self._names.of_kind(None))}, humans={list(self.humans)})"
        )

    # ------------------------------------------------------------------ static knowledge
    @property
    def domain(self) -> Domain:
        """The domain this knowledge base was built on."""
        return self._domain

    @property
    def config(self) -> KBConfig:
        """The configuration it was opened with."""
        return self._config

    @property
    def store(self) -> str:
        """The name of the store in use (``"oxigraph"``, ``"memory"``, ``"sparql"``...)."""
        return self._backend.name

    @property
    def dataset(self) -> Dataset:
        """The underlying rdflib Dataset, for reading with rdflib's tools.

        Do not write into it: the knowledge base mirrors its dynamic graphs and would not see
        the change. Use the update methods.
        """
        return self._backend.dataset

    @retry_on_conflict
    def add_individual(
        self,
        name: str,
        cls: str,
        attributes: Mapping[str, str | Iterable[str]] | None = None,
        labels: str | Iterable[str] = (),
    ) -> None:
        """Declares a thing (object, furniture, room) in the static graph.

        Declaring again an individual the KB already knows (e.g. one the ontology declares)
        is allowed when it agrees: the same class or a more general one (a more specific one
        refines it), the same values of functional attributes; new labels are added.

        Args:
            name: its id (the scenario's ``id``), a safe local name.
            cls: its class, by local name or word (``"Book"``, ``"book"``).
            attributes: static attribute -> value(s), by local name or word
                (``{"hasColor": "brown"}`` or ``{"colour": "brown"}``).
            labels: its own words (scenario ``label:``): the first becomes its
                ``rdfs:label``, the others ``skos:altLabel``.

        Raises:
            UnknownNameError: unknown class, attribute or value.
            KnowledgeBaseError: invalid id, or a declaration that contradicts an earlier one.
        """
        self._add_individuals([Declaration(name, cls, attributes, labels)])

    def add_individuals(self, declarations: Iterable[Declaration]) -> None:
        """Declares several things (`add_individual` for each, in order) in one transaction.

        Each declaration sees the earlier ones (a later one may refine an earlier one), and
        the rules derive what follows from each in turn, as in that loop; the store is
        written once, and subscribers receive one event per agent graph for the whole batch.
        Thousands of declarations are several times faster this way.

        Args:
            declarations: `Declaration` (name, class, attributes, labels) tuples.

        Raises:
            UnknownNameError, KnowledgeBaseError: as `add_individual`, for the first invalid
                declaration; none of them is then declared.

        Example:
            >>> from ontology import load_domain
            >>> kb = KnowledgeBase(load_domain("flat"))
            >>> kb.add_individuals([Declaration("RED_BALL", "Ball", {"hasColor": "red"}),
            ...                     Declaration("HALL", "Room")])
            >>> kb.class_of("RED_BALL"), kb.attributes_of("RED_BALL")
            ('Ball', {'hasColor': 'red'})
        """
        self._add_individuals([Declaration(*d) for d in declarations])

    @retry_on_conflict
    def _add_individuals(self, declarations: Sequence[Declaration]) -> None:
        with self._lock:
            names = self._names  # after entering: a shared store may have re-read them
            previous: dict[str, Individual | None] = {}
            groups: list[list[Quad]] = []
            regrouped = False
            try:
                for name, cls, attributes, labels in declarations:
                    entry, quads = self._catalog.declare_individual(name, cls, attributes,
                                                                    labels)
                    before = names.get(entry.name)
                    if entry.name not in previous:
                        previous[entry.name] = before
                    if before is not None and landmark_category(before.cls.kinds) != \
                            landmark_category(entry.cls.kinds):
                        regrouped = True  # a refined class may pair values differently
                    names.add(entry)  # the next declarations see it
                    groups.append(quads)
                if groups:
                    self._write_static(groups)
            except BaseException:
                for name, old in previous.items():  # nothing was written: no new names
                    names.restore(name, old)
                raise
            self._declarations += len(groups)
            self._match_cache.clear()
            self._categories.clear()
            if regrouped:
                self._divergence_view.reset()
        self._deliver()

    def add_human(self, name: str, labels: str | Iterable[str] = ()) -> None:
        """Declares a human: typed ``oro:Human`` in the static graph, with her own graph.

        Agents are never created implicitly: an update or query naming an agent that was not
        added raises `UnknownNameError`.
        """
        self._add_agent(name, HUMAN, labels)

    def add_robot(self, name: str, labels: str | Iterable[str] = ()) -> None:
        """Declares the robot (one per knowledge base), typed ``oro:Robot``."""
        self._add_agent(name, ROBOT, labels)

    @retry_on_conflict
    def _add_agent(self, name: str, kind: str, labels: str | Iterable[str]) -> None:
        with self._lock:
            entry, quads = self._catalog.declare_agent(name, kind, labels)
            graph = GRAPH_ROBOT if kind == ROBOT else self._human_graph(entry.name)
            if graph not in self._derivations.engine.graphs():
                self._derivations.load(graph, {}, {})
            self._names.add(entry)
            self._write_static([quads])
            self._declarations += 1
            self._divergence_cache.clear()
            self._categories.clear()
        self._deliver()

    def _write_static(self, groups: list[list[Quad]]) -> None:
        """Writes static quads (in groups, one per declaration) with what the rules derive
        from them, in the static graph and in every agent's graph, as one transaction."""
        derived, plans = self._derivations.add_static(
            ([(s, p, o) for s, p, o, _ in quads] for quads in groups), self._agent_graphs())
        diffs = [self._diff(plan) for plan in plans]
        removed = [q for d in diffs for q in d.removed]
        removed += [q for p in plans for q in p.marks_removed]
        added = [*(q for quads in groups for q in quads), *derived,
                 *(q for d in diffs for q in d.added), *(q for p in plans for q in p.marks_added)]
        self._backend.apply(removed, added)
        for plan, diff in zip(plans, diffs, strict=True):
            self._commit(plan, diff, 0)

    def _diff(self, plan: Plan) -> Diff:
        """The store diff of a plan: its subjects' stored pairs with their digests."""
        mirror, graph = self._mirror, plan.graph
        desired = {}
        for subject, pairs in plan.stored.items():
            asserted = plan.asserted.get(subject)
            if asserted is None:
                asserted = self._derivations.asserted(graph, subject)
            current = mirror.pairs(graph, subject)
            desired[subject] = self._with_digest(graph, pairs, asserted, current)
        return mirror.diff(graph, desired)

    def _with_digest(
        self,
        graph: URIRef,
        pairs: frozenset[Pair],
        asserted: frozenset[Pair],
        current: frozenset[Pair] = frozenset(),
    ) -> frozenset[Pair]:
        """A subject's stored pairs with its digest (`kb.updates.with_digest`). In a human's
        graph only when she asserted a compared fact about it (``asserted``: its asserted
        pairs): only then does she hold a belief about it, whatever else she derives."""
        compared = self._compared
        known = graph in _ROBOT_GRAPH or any(p in compared for p, _ in asserted)
        return with_digest(pairs, compared, current, known=known)

    def _commit(self, plan: Plan, diff: Diff, step: int) -> None:
        """Records a plan and its diff once the store has applied them, and queues the
        subscriptions' events (delivered by `_deliver` once the lock is released)."""
        self._derivations.commit(plan)
        self._mirror.commit(diff)
        if plan.graph in _ROBOT_GRAPH:
            self._divergence_view.touch_all(diff.changed)
        else:
            self._divergence_view.touch(plan.graph, diff.changed)
        if self._hub:
            self._hub.collect(plan.graph, self._agent_of(plan.graph), plan.change, step,
                              self._derivations.engine.view(plan.graph), self._render)
            if diff.changed and self._hub.divergence:
                self._watch_divergences(step)

    @property
    def robot(self) -> str:
        """The robot's id; KnowledgeBaseError when none was added."""
        with self._lock:
            robots = self._names.agents(ROBOT)
        if not robots:
            raise KnowledgeBaseError("the knowledge base has no robot: call add_robot first")
        return robots[0].name

    @property
    def humans(self) -> tuple[str, ...]:
        """The humans' ids, sorted."""
        with self._lock:
            return tuple(e.name for e in self._names.agents(HUMAN))

    def individuals(self, kind: Kind | None = None) -> list[str]:
        """Sorted names of the things of a core category (None: every thing, no agents)."""
        with self._lock:
            return self._names.of_kind(kind)

    def class_of(self, name: str) -> str:
        """The most specific class of an individual or agent (``"Book"``)."""
        with self._lock:
            return self._names.resolve(name).cls.name

    def attributes_of(self, name: str) -> dict[str, str | tuple[str, ...]]:
        """Static attributes by local names: ``{"hasColor": "brown"}``.

        A functional attribute gives its value; a non-functional one with several values
        gives the sorted tuple of them.
        """
        with self._lock:
            entry = self._names.resolve(name)
        return {k: v[0] if len(v) == 1 else v for k, v in sorted(entry.attributes.items())}

    def words_of(self, name: str) -> Words | None:
        """The individual's own words (scenario ``label:`` or ontology labels), or None when
        it has none and is named by its class and attributes ("the red book")."""
        with self._lock:
            return self._names.resolve(name).words

    # ------------------------------------------------------------------ dynamic updates
    @retry_on_conflict
    def update_robot(self, facts: FactsInput, step: int = 0, cause: str = "") -> list[str]:
        """Replaces the robot's facts about each listed subject, in one transaction.

        Args:
            facts: ``{subject: [(relation, object), ...]}``; an agent is the subject of its
                perception facts (``{"ALICE": [("sees", "BROWN_BOOK")]}``); an empty list
                removes every fact of the subject.
            step, cause: when and why (not recorded for the robot, kept for symmetry).

        Returns:
            The subjects whose facts changed.
        """
        check_step(step)
        check_cause(cause)
        with self._lock:
            robot = self._names.resolve(self.robot, "robot", agent=ROBOT)
            desired = self._resolve(facts)
            changed, _ = self._write(robot, GRAPH_ROBOT, desired, None, step, "")
        self._deliver()
        return changed

    def perceive(self, agent: str, facts: FactsInput, step: int, cause: str = "") -> list[str]:
        """She saw it: replaces her facts about each listed subject (provenance "perceived")."""
        return self._update_human(agent, facts, step, cause, "perceived")

    def tell(self, agent: str, facts: FactsInput, step: int, cause: str = "") -> list[str]:
        """The robot told her: like `perceive`, provenance "told"."""
        return self._update_human(agent, facts, step, cause, "told")

    def inject(self, agent: str, facts: FactsInput, step: int, cause: str = "") -> list[str]:
        """A scenario's ``beliefs:``: like `perceive`, provenance "injected"."""
        return self._update_human(agent, facts, step, cause, "injected")

    @retry_on_conflict
    def inform(self, agent: str, subject: str, step: int, cause: str = "") -> list[str]:
        """The robot tells her where ``subject`` is: its own spatial facts, as "told"."""
        with self._lock:
            entry = self._names.resolve(subject, "subject")
            pairs = self._mirror.pairs(GRAPH_ROBOT, entry.iri)
            facts = [
                (self._relation_by_iri[str(p)].name, self._names.name_of(str(o)))
                for p, o in sorted(pairs)
                if p in self._spatial
            ]
            return self._update_human(agent, {entry.name: facts}, step, cause, "told")

    @retry_on_conflict
    def withdraw(self, agent: str, subject: str, step: int, cause: str = "") -> bool:
        """She saw that ``subject`` is not where she believed: her belief becomes unknown.

        Her spatial facts about it are removed and a ``bahis:withdrawnBelief`` marker is kept
        for each relation she had, so she still holds a belief about it (divergence reports
        ``agent_value`` None). Returns False, and records nothing, when she had no spatial
        belief about it to withdraw.
        """
        step = check_step(step)
        check_cause(cause)
        with self._lock:
            human = self._names.resolve(agent, "human", agent=HUMAN)
            entry = self._names.resolve(subject, "subject")
            graph = self._human_graph(human.name)
            current = self._derivations.asserted(graph, entry.iri)
            new = withdrawn(current, self._spatial)
            changed, notes = self._write(human, graph, {entry.iri: new}, "withdrawn", step, cause)
        self._notify(notes)
        return bool(changed)

    @retry_on_conflict
    def _update_human(
        self, agent: str, facts: FactsInput, step: int, cause: str, how: How
    ) -> list[str]:
        step = check_step(step)
        check_cause(cause)
        with self._lock:
            human = self._names.resolve(agent, "human", agent=HUMAN)
            desired = self._resolve(facts)
            changed, notes = self._write(human, self._human_graph(human.name), desired, how,
                                         step, cause)
        self._notify(notes)
        return changed

    def _write(
        self,
        agent: Individual,
        graph: URIRef,
        desired: Mapping[URIRef, frozenset[Pair]],
        how: How | None,
        step: int,
        cause: str,
    ) -> tuple[list[str], list[BeliefChange]]:
        """Replaces the asserted facts of the listed subjects, maintains what the rules derive
        from them (`kb.rules`), and applies the diff and its provenance records as one store
        transaction.

        Each subject's digest (`kb.updates.with_digest`) is part of its desired pairs, so it
        changes exactly when the compared facts do, in the same transaction. A subject whose
        asserted facts do not change costs one comparison and records nothing.
        """
        plan = self._derivations.plan(graph, agent.iri, desired, step)
        if not plan.asserted:
            return [], []
        diff = self._diff(plan)
        records: list[Quad] = []
        notes: list[BeliefChange] = []
        changed = [self._names.name_of(str(s)) or "" for s in plan.asserted]
        if how is not None:
            for subject, name in zip(plan.asserted, changed, strict=True):
                self._seq += 1
                quads = record_quads(self._seq, agent.iri, subject, how, step, cause)
                if self._journal is not None:
                    self._journal.append((self._seq, quads))
                records += quads
                notes.append(BeliefChange(agent.name, name, how, step, cause))
        self._backend.apply(
            diff.removed + plan.marks_removed, diff.added + records + plan.marks_added
        )
        self._churn += len(diff.removed) + len(plan.marks_removed)
        self._commit(plan, diff, step)
        return changed, notes

    def on_belief_change(self, callback: Callable[[BeliefChange], None]) -> Callable[[], None]:
        """Calls ``callback(change)`` after each change of a human's asserted belief about a
        subject (perceived, told, injected, withdrawn); `subscribe` watches patterns.

        Callbacks run in the writer's thread, after the change is committed and outside the
        lock (they may query the KB). Returns a function that unsubscribes.
        """
        with self._lock:
            self._subscribers.append(callback)

        def unsubscribe() -> None:
            with self._lock:
                if callback in self._subscribers:
                    self._subscribers.remove(callback)

        return unsubscribe

    def _notify(self, notes: list[BeliefChange]) -> None:
        self._deliver()
        if not notes:
            return
        with self._lock:
            subscribers = list(self._subscribers)
        for note in notes:
            for callback in subscribers:
                callback(note)

    # ------------------------------------------------------------------ subscriptions
    def subscribe(
        self,
        pattern: str | Sequence[tuple[str, str, str]],
        callback: Callable[[Event], None],
        agents: str | Iterable[str] | None = None,
        on: On = "added",
        initial: bool = False,
    ) -> int:
        """Calls ``callback(event)`` whenever the solutions of a pattern change in an agent's
        graph (`kb.rules.subscriptions`).

        Args:
            pattern: a SPARQL basic graph pattern (``"?x oro:isOn ?t . ?t a ex:Table"``,
                the preset prefixes of `sparql`, FILTER comparisons allowed), or its triples
                (``[("?x", "oro:isOn", "?t")]``), evaluated against one agent's graph with
                the static graph, asserted and derived facts alike; or ``"divergence"``: the
                built-in subscription to divergences appearing and being resolved (solutions
                are `Divergence.as_dict` rows, agents are humans).
            callback: receives an `Event` per update and agent whose solutions changed: the
                agent, the update's step, the new and the vanished solutions (by name).
                Callbacks run after the update is committed, outside the lock (they may
                query or write the KB); one that raises is logged and counted
                (`subscription_errors`) and breaks neither the update nor other subscribers.
            agents: an agent's id or several; None: every agent, present and future.
            on: ``"added"`` (new solutions), ``"removed"`` (vanished ones) or ``"both"``.
            initial: deliver the solutions that hold now as a first event (step 0).

        Returns:
            The subscription's id (for `unsubscribe`).

        Raises:
            OntologyError: the pattern is not a basic graph pattern (one line).
            UnknownNameError: an unknown agent.
        """
        if on not in ("added", "removed", "both"):
            raise KnowledgeBaseError(f"on must be 'added', 'removed' or 'both', got {on!r}")
        with self._lock:
            graphs = None
            if agents is not None:
                names = [agents] if isinstance(agents, str) else list(agents)
                graphs = frozenset(self._view(a)[1] for a in names)
            if pattern == "divergence":
                sid = self._subscribe_divergence(callback, graphs, on, initial)
            else:
                sid = self._subscribe_pattern(pattern, callback, graphs, on, initial)
        self._deliver()
        return sid

    def _subscribe_pattern(self, pattern: str | Sequence[tuple[str, str, str]],
                           callback: Callable[[Event], None], graphs: frozenset[URIRef] | None,
                           on: On, initial: bool) -> int:
        text = pattern if isinstance(pattern, str) else " . ".join(" ".join(t) for t in pattern)
        # the domain files' own prefixes (flat:, soma:...) too, then the preset ones
        prefixes = {p: str(n) for p, n in self._domain.graph.namespaces() if p}
        atoms, tests = read_pattern(text, {**prefixes, **self._prefixes})
        engine = self._derivations.engine
        new = sorted({a.predicate for a in atoms} - engine.tracked)
        if new:
            static = [(URIRef(s), URIRef(p), URIRef(o) if lit != "true" else RdfLiteral(o))
                      for s, p, o, lit, _, _ in self._backend.select(static_terms(new))
                      if s and p and o]
            asserted = [
                (graph, [((s, p, o), 0) for s, pairs in
                         self._derivations.asserted_subjects(graph).items() for p, o in pairs])
                for graph in engine.graphs()
            ]
            engine.track(new, static, asserted)
        subscription = self._hub.add(atoms, tests, callback, graphs, on, " ".join(text.split()))
        if initial:
            for graph in engine.graphs():
                if subscription.watches(graph):
                    found = all_solutions(atoms, tests, engine.view(graph))
                    self._hub.queue(subscription, Event(subscription.id, self._agent_of(graph),
                                                        0, rendered(found, self._render)))
        return subscription.id

    def _subscribe_divergence(self, callback: Callable[[Event], None],
                              graphs: frozenset[URIRef] | None, on: On, initial: bool) -> int:
        subscription = self._hub.add((), (), callback, graphs, on, "divergence")
        seen: dict[str, set[tuple[str, str, str, str | None, str | None]]] = {}
        self._hub.divergence[subscription.id] = seen
        for d in self.divergences():
            if subscription.watches(agent_graph(d.agent)):
                seen.setdefault(d.agent, set()).add(_row(d))
        if initial:
            for agent, rows in sorted(seen.items()):
                added = tuple(_as_dict(r) for r in sorted(rows, key=_row_key))
                self._hub.queue(subscription, Event(subscription.id, agent, 0, added))
        return subscription.id

    def _watch_divergences(self, step: int) -> None:
        """Queues the divergences that appeared or were resolved, per subscription and human
        (the refresh is incremental: `divergences` asks only what changed)."""
        now: dict[str, set[tuple[str, str, str, str | None, str | None]]] = {}
        for d in self.divergences():
            now.setdefault(d.agent, set()).add(_row(d))
        for sid, seen in self._hub.divergence.items():
            subscription = self._hub.get(sid)
            if subscription is None:
                continue
            for agent in sorted(set(now) | set(seen)):
                if not subscription.watches(agent_graph(agent)):
                    continue
                before, after = seen.get(agent, set()), now.get(agent, set())
                if before == after:
                    continue
                added = tuple(_as_dict(r) for r in sorted(after - before, key=_row_key))
                removed = tuple(_as_dict(r) for r in sorted(before - after, key=_row_key))
                if subscription.on == "added":
                    removed = ()
                elif subscription.on == "removed":
                    added = ()
                self._hub.queue(subscription, Event(sid, agent, step, added, removed))
                seen[agent] = set(after)

    def unsubscribe(self, subscription: int) -> None:
        """Ends a subscription (its pending events are not delivered).

        Raises:
            UnknownNameError: no subscription has that id.
        """
        with self._lock:
            if not self._hub.remove(subscription):
                raise UnknownNameError("subscription", str(subscription),
                                       [str(i) for i in self._hub.ids()])

    def subscription_errors(self, subscription: int) -> int:
        """How many times a subscription's callback raised (each was logged)."""
        with self._lock:
            found = self._hub.get(subscription)
            if found is None:
                raise UnknownNameError("subscription", str(subscription),
                                       [str(i) for i in self._hub.ids()])
            return found.errors

    def _deliver(self) -> None:
        """Delivers the queued subscription events, outside the lock."""
        if not self._hub:
            return
        with self._lock:
            pending = self._hub.take()
        for subscription, event in pending:
            deliver(subscription, event)

    def _agent_of(self, graph: URIRef) -> str:
        text = str(graph)
        return self.robot if graph == GRAPH_ROBOT else text[len(AGENT_GRAPH_PREFIX):]

    def _render(self, term: object) -> str:
        text = str(term)
        return (self._names.name_of(text) or text) if isinstance(term, URIRef) else text

    # ------------------------------------------------------------------ queries
    def _view(self, agent: str | None) -> tuple[Individual, URIRef]:
        """The agent and the graph of its view (None: the robot)."""
        if agent is None:
            agent = self.robot
        entry = self._names.resolve(agent, "agent", agent="any")
        if entry.agent == ROBOT:
            return entry, GRAPH_ROBOT
        if entry.agent == HUMAN:
            return entry, self._human_graph(entry.name)
        known = [e.name for e in self._names if e.agent]
        raise UnknownNameError("agent", str(agent), known)

    def _resolve(self, facts: FactsInput) -> dict[URIRef, frozenset[Pair]]:
        """`kb.updates.resolve_facts` with this knowledge base's memo of resolved items, kept
        while the registry of names is the same and no declaration came (one may refine or
        add a name)."""
        state = (self._names, self._declarations)
        if self._resolved_for is None or self._resolved_for[0] is not state[0] \
                or self._resolved_for[1] != state[1]:
            self._resolved.clear()
            self._resolved_for = state
        return resolve_facts(facts, self._names, self._domain, self._resolved)

    def _human_graph(self, name: str) -> URIRef:
        """A human's graph IRI, the same object every time: the write path's dictionaries and
        the store's conversion (`kb.backend.ox_quads`) then find it by identity, without
        comparing the text."""
        graph = self._human_graphs.get(name)
        if graph is None:
            graph = self._human_graphs[name] = agent_graph(name)
        return graph

    def _relation_name(self, iri: str) -> str:
        relation = self._relation_by_iri.get(iri)
        return relation.name if relation else local_name(iri)

    def facts(self, agent: str | None = None) -> dict[str, list[Fact]]:
        """Every dynamic fact of one agent's graph, or of every agent (robot first).

        Only the domain's relations are reported (not the implied super-properties the KB
        also stores, unless the domain lists them). Facts are sorted. Read from the write-side
        mirror, which holds exactly what the store's dynamic graphs hold (every write goes
        through it, and it is rebuilt whenever the store may have changed otherwise): no
        query.
        """
        with self._lock:
            self._require_open()
            views = self._views(agent)
            result: dict[str, list[Fact]] = {entry.name: [] for entry, _ in views}
            name_of, relations = self._names.name_of, self._relation_by_iri
            for entry, graph in views:
                found = result[entry.name]
                for subject, pairs in self._mirror.subjects(graph).items():
                    name = name_of(str(subject))
                    found += [Fact(name, relations[p].name, name_of(str(o)))
                              for p, o in map(_as_strings, pairs) if p in relations]
        return {name: sorted(facts) for name, facts in result.items()}

    def facts_about(self, agent: str | None, subject: str) -> list[tuple[str, str]]:
        """``[(relation, object)]`` that ``agent`` (None: the robot) holds about ``subject``
        (from the write-side mirror, like `facts`: no query)."""
        with self._lock:
            self._require_open()
            _, graph = self._view(agent)
            entry = self._names.resolve(subject, "subject")
            name_of, relations = self._names.name_of, self._relation_by_iri
            return sorted((relations[p].name, name_of(o))
                          for p, o in map(_as_strings, self._mirror.pairs(graph, entry.iri))
                          if p in relations)

    def values(self, agent: str | None, subject: str, relation: str) -> list[str]:
        """Sorted objects of ``subject``'s ``relation`` in that agent's view."""
        name = self._domain.relation(relation).name
        return [o for r, o in self.facts_about(agent, subject) if r == name]

    def value(self, agent: str | None, subject: str, relation: str) -> str | None:
        """The one object of ``subject``'s ``relation`` in that agent's view, or None.

        Raises:
            KnowledgeBaseError: the relation has several values there (use `values`).
        """
        found = self.values(agent, subject, relation)
        if len(found) > 1:
            raise KnowledgeBaseError(
                f"{subject} has {len(found)} {relation} values {found}: use values()"
            )
        return found[0] if found else None

    def withdrawn_relations(self, agent: str, subject: str) -> list[str]:
        """The relations of ``subject`` whose value ``agent`` no longer knows (withdrawn)."""
        with self._lock:
            _, graph = self._view(agent)
            entry = self._names.resolve(subject, "subject")
            rows = bound(self._backend.select(subject_facts(graph, entry.iri, [WITHDRAWN])))
            return sorted(self._relation_name(o) for _, o in rows)

    def known_subjects(self, agent: str) -> set[str]:
        """Things the agent holds a belief about: she asserted (perceived, was told, was
        injected) a spatial fact about it, or withdrew one (the subjects with a digest).

        An object a human never perceived (nor was told or injected about) is not among them,
        and is therefore never a divergence; nor is one she only derived something about
        (the symmetric ``isNextTo`` of a book she saw beside it).
        """
        with self._lock:
            _, graph = self._view(agent)
            rows = bound(self._backend.select(known_subjects(graph, [DIGEST])))
            return {self._names.name_of(s) for (s,) in rows}

    def revision(self, agent: str | None = None) -> Revision:
        """Where one agent's graph (None: the robot's) stands: how many writes changed it, and
        a digest of its spatial facts and withdrawal markers (`kb.records.Revision`).

        Read from the write-side mirror, no query: a reader that keeps what it derived from a
        graph (the dialogue manager's matches) checks it before reading the graph again, and
        finds what it derived from an earlier state with the same digest (a world reset).
        """
        with self._lock:
            _, graph = self._view(agent)
            return self._mirror.revision(graph)

    @property
    def declarations(self) -> int:
        """How many declarations (`add_individual`, `add_human`, `add_robot`) the knowledge base
        received since it was opened: what a reader read of the individuals still holds while
        this count is the same."""
        return self._declarations

    def divergences(self, agent: str | None = None, fresh: bool = False) -> list[Divergence]:
        """Where a human's (or every human's) beliefs differ from the robot's facts.

        SPARQL across the graphs, for all humans at once, over every spatial relation of the
        domain (semantics in `kb.divergence`): the values one side has and the other lacks,
        then one row with both values where they pair up (a functional relation; the one
        room the robot knows and the one room she believes). The answers are kept per
        (human, subject) and only what changed since the last call is asked again (one query
        for all humans); ``fresh=True`` recomputes everything from scratch (on Oxigraph
        through the subjects' digests, `kb.updates.with_digest`). Sorted by agent, subject,
        property, values (None first).
        """
        with self._lock:
            if agent is None:
                humans = self._names.agents(HUMAN)
            else:
                humans = [self._names.resolve(agent, "human", agent=HUMAN)]
            if not humans:
                return []
            graphs = [str(agent_graph(h.name)) for h in humans]
            view = self._divergence_view
            pairs: list[tuple[str, str]]
            if fresh:
                full, pairs = graphs, []
            else:
                full, pairs = view.plan(graphs)
            if full:
                key = tuple(full)
                query = self._divergence_cache.get(key)
                if query is None:
                    every = len(full) == len(self._names.agents(HUMAN))
                    query = self._divergence_cache[key] = self._divergence_query(full, every)
                view.store_full(full, self._backend.select(query))
            if pairs:
                view.store_pairs(pairs, self._select_pairs(pairs))
            return view.divergences(graphs)  # humans are sorted: the result is sorted

    def _to_divergences(self, graph: str, subject: str, rows: list[Row]) -> list[Divergence]:
        """The sorted divergences of one (human graph, subject) from its set differences."""
        name_of = self._names.name_of
        relation = self._relation_name
        return pair_values(
            graph[len(AGENT_GRAPH_PREFIX) :],
            name_of(subject) or "",
            [(relation(p or ""), name_of(rv), name_of(av)) for _, _, p, rv, av in rows],
            self._functional,
            self._landmark_category,
        )

    def _landmark_category(self, name: str) -> Kind | None:
        """The core category a landmark pairs by (cached: the query's rows repeat a few)."""
        try:
            return self._categories[name]
        except KeyError:
            entry = self._names.get(name)
            kind = landmark_category(entry.cls.kinds) if entry is not None else None
            self._categories[name] = kind
            return kind

    def _select_pairs(self, pairs: list[tuple[str, str]]) -> list[Row]:
        """Divergence rows of a few (human graph, subject) pairs, the way the store is fast:
        one query for all of them on Oxigraph; on rdflib one fixed query evaluated per pair
        (rdflib parses a new text slowly)."""
        if self._backend.hash_joins:
            return self._backend.select(digest_query(DIGEST, self._spatial_iris(), pairs=pairs))
        query = self._divergence_cache.get(())
        if query is None:
            query = self._divergence_cache[()] = self._reference_query()
        bindings = [{"g": URIRef(g), "s": URIRef(s)} for g, s in pairs]
        return self._backend.select_bound(query, bindings)

    def _divergence_query(self, graphs: list[str], every_human: bool) -> str:
        """The full query over these humans' graphs, planned for the store (`kb.divergence`)."""
        if self._backend.hash_joins:
            return digest_query(DIGEST, self._spatial_iris(), graphs, every_human=every_human)
        return self._reference_query(graphs)

    def _reference_query(self, graphs: list[str] | None = None) -> str:
        """The rdflib plan (`kb.divergence.reference_query`): she holds a belief about the
        subjects with a digest (an asserted compared fact); None: one pair given as initial
        bindings."""
        return reference_query(self._spatial_iris(), [DIGEST], graphs=graphs)

    def _spatial_iris(self) -> list[URIRef]:
        """The properties divergence compares: every dynamic one (`Program.dynamic`)."""
        return sorted(self._dynamic)

    def match(self, description: Description, agent: str | None = None) -> list[str]:
        """Sorted names of the things matching ``description`` in ``agent``'s view.

        Type and attributes come from the static graph; relations to landmarks from the
        agent's graph (None: the robot's).

        Raises:
            UnknownNameError: unknown class, attribute, value, relation or landmark.
        """
        with self._lock:
            _, graph = self._view(agent)
            query = self._cached_query(description, graph, None)
            return sorted(self._names.name_of(x) or "" for (x,) in self._backend.select(query))

    def match_views(self, description: Description, agent: str) -> dict[str, MatchSide]:
        """Where ``description`` matches in the robot's view and in ``agent``'s: each thing
        that matches in either, sorted by name, with ``"robot"``, ``"agent"`` or ``"both"``.

        One SPARQL query across the two graphs (`kb.matching.views_query`): the static part
        once, each graph's relations as an EXISTS on the candidate. What she describes and the
        robot does not see there is ``"agent"``: the dialogue manager's d-status is read off
        these rows. The robot's side equals `match` in its view, the agent's `match` in hers.

        Raises:
            UnknownNameError: an unknown agent, class, attribute, value, relation or landmark.
        """
        with self._lock:
            _, robot = self._view(None)
            _, graph = self._view(agent)
            query = self._cached_query(description, graph, robot)
            rows = self._backend.select(query)
            name_of = self._names.name_of
            found = {name_of(x) or "": match_side(r, a) for x, r, a in rows}
        return dict(sorted(found.items()))

    def _cached_query(
        self, description: Description, graph: URIRef, robot: URIRef | None
    ) -> str:
        """The matching query in ``graph`` (`match_query`), or in it and the robot's graph at
        once (`views_query`), built once per description: resolving names costs more than
        the query on Oxigraph."""
        key = (description, graph, robot)
        query = self._match_cache.get(key)
        if query is None:
            resolved = resolve_description(description, self._domain, self._names)
            if robot is None:
                query = match_query(resolved, graph)
            else:
                query = views_query(resolved, robot, graph)
            if len(self._match_cache) >= _MATCH_CACHE_SIZE:
                self._match_cache.clear()
            self._match_cache[key] = query
        return query

    def provenance(
        self, agent: str, subject: str | None = None, inferred: bool = False
    ) -> list[BeliefRecord]:
        """Why and when ``agent``'s beliefs (about ``subject``, or all) are what they are.

        The records of every change of a human's asserted beliefs, oldest first (perceived,
        told, injected, withdrawn: the history, so the last record is the latest change).
        With ``inferred``, then one record per fact the rules currently derive in the agent's
        graph, of a dynamic property or a domain relation (restatements such as ``isAt`` are
        left out: `inferences` has every derived fact): ``how="inferred"``, the rule's name in
        ``rule``, the fact in ``fact``, the premises' time as ``step``, the premises in
        ``cause``, by subject and fact. The robot has only the latter.
        """
        with self._lock:
            entry, graph = self._view(agent)
            about = self._names.resolve(subject, "subject") if subject is not None else None
            found: list[BeliefRecord] = []
            if entry.agent == HUMAN:
                rows = self._backend.select(records_query(entry.iri, about.iri if about else None))
                for _, _, s, how, step, cause in sorted(rows, key=lambda r: record_seq(r[0] or "")):
                    name = self._names.name_of(s) or ""
                    found.append(BeliefRecord(entry.name, name, how_name(how), int(step or 0),
                                              cause or ""))
            if not inferred:
                return found
            for inference in self._inferences(graph, about.iri if about else None, True):
                found.append(BeliefRecord(
                    entry.name, inference.subject, "inferred", inference.step,
                    inference.premises, rule=inference.rule,
                    fact=(inference.relation, inference.object),
                ))
            return found

    def inferences(self, agent: str | None = None, dynamic: bool = False
                   ) -> dict[str, list[Inference]]:
        """The facts the rules derive (and nobody asserted) in one agent's graph, or in every
        agent's (robot first), sorted.

        Args:
            agent: an agent's id; None: every agent.
            dynamic: only facts of dynamic properties (the domain's relations and what rules
                derive from them, `facts` plus the new ones), not the restatements of them
                under super-properties and equivalent terms (``isAt``).
        """
        with self._lock:
            views = self._views(agent)
            return {entry.name: self._inferences(graph, None, dynamic) for entry, graph in views}

    def _views(self, agent: str | None) -> list[tuple[Individual, URIRef]]:
        """One agent's view, or every agent's (the robot first)."""
        if agent is not None:
            return [self._view(agent)]
        views = [self._view(None)] if self._names.agents(ROBOT) else []
        return views + [self._view(h) for h in self.humans]

    def _inferences(self, graph: URIRef, subject: URIRef | None, dynamic: bool
                    ) -> list[Inference]:
        """The derived-only facts of a graph (about one subject), optionally only those of
        dynamic properties and the domain's relations."""
        name_of = self._names.name_of
        keep = self._dynamic | self._assertable if dynamic else None
        found = []
        for (s, p, o), support in self._derivations.engine.inferences(graph):
            if (subject is not None and s != subject) or (keep is not None and p not in keep):
                continue
            premises = "; ".join(
                f"{name_of(str(a)) or a} {local_name(str(b))} {name_of(str(c)) or c}"
                for a, b, c in support.premises
            )
            found.append(Inference(
                name_of(str(s)) or str(s), self._relation_name(str(p)), name_of(str(o)) or str(o),
                support.rule.name, support.step, f"{support.rule.name}: {premises}",
                URIRef(str(p)),
            ))
        return found

    def provenance_mark(self) -> int:
        """A point in the belief history to come back to with `rewind_provenance`: the
        number of records written so far.

        From the first mark on, the knowledge base remembers the records it writes until a
        rewind forgets them (a simulator that resets its world between dialogues rewinds
        after each, so the provenance graph does not grow with the number of dialogues).
        """
        with self._lock:
            if self._journal is None:
                self._journal = []
                self._journal_start = self._seq
            return self._seq

    def rewind_provenance(self, mark: int) -> int:
        """Removes the belief records written after ``mark`` (from `provenance_mark`), so
        `provenance` answers as it did then; the beliefs themselves are not touched. Returns
        how many records were removed. Now and then (after many removals) it also compacts
        the store, whose in-memory Oxigraph version would otherwise keep every removed quad.

        Raises:
            KnowledgeBaseError: ``mark`` is not a mark of this knowledge base.
        """
        with self._lock:
            journal = self._journal
            if journal is None or isinstance(mark, bool) or not isinstance(mark, int) \
                    or not self._journal_start <= mark <= self._seq:
                raise KnowledgeBaseError(
                    f"cannot rewind the provenance to {mark!r}: not a mark of this knowledge "
                    "base (take one with provenance_mark())"
                )
            keep = [entry for entry in journal if entry[0] <= mark]
            removed = [q for seq, quads in journal if seq > mark for q in quads]
            if removed:
                self._backend.apply(removed, ())
            self._journal = keep
            self._seq = mark
            self._churn += len(removed)
            if self._churn > _COMPACT_AFTER:  # a safe point: between two dialogues
                self._backend.compact()
                self._churn = 0
            return len(journal) - len(keep)

    def sparql(
        self, query: str, *, limits: QueryLimits | None = None, prefixed: bool = False
    ) -> list[dict[str, str | None]] | bool:
        """Runs a user's raw SPARQL 1.1 query (SELECT, ASK, CONSTRUCT, DESCRIBE) as it is.

        Prefixes are preset: rdf, rdfs, owl, xsd, skos, oro, bahis, ``ex:`` for the domain's
        namespace, ``graph:`` (``graph:static``, ``graph:robot``) and ``agent:``
        (``agent:ALICE``). The default graph is empty: name graphs with ``GRAPH``. Values are
        full IRIs or literal lexical forms; CONSTRUCT gives subject/predicate/object rows.

        The text is untrusted input (`kb.query_check`): updates are refused, and so is
        ``SERVICE`` unless ``limits.allow_service``; nesting and length are bounded before the
        parser sees them; with ``limits.max_rows`` the rows stream and the query stops past
        the cap. Time is not bounded here: run the call in a child process with a deadline
        where that matters (``bahis sparql`` does).

        Args:
            query: the SPARQL text.
            limits: what the query may do (`QueryLimits`; its defaults when None).
            prefixed: write IRIs under a preset prefix as ``ex:SHELF`` (for people reading
                the results); full IRIs otherwise.

        Raises:
            KnowledgeBaseError: a syntax error, a refused update or SERVICE, a query beyond
                the limits or past the row cap (one line).
        """
        if not isinstance(query, str):
            raise KnowledgeBaseError(f"a SPARQL query must be a string, got {query!r}")
        limits = limits or QueryLimits()
        check_query(query, limits)
        with self._lock:
            result = self._backend.run(query, self._prefixes, max_rows=limits.max_rows,
                                       compact=prefixed)
        if isinstance(result, bool):
            return result
        variables, rows = result
        return [dict(zip(variables, row, strict=True)) for row in rows]

    def quads(self) -> set[tuple[str, str, str, str]]:
        """Every quad of the dataset in N-Triples form (for comparing datasets)."""
        with self._lock:
            return set(self._backend.quads())


DivergenceRow = tuple[str, str, str, str | None, str | None]


def _row(d: Divergence) -> DivergenceRow:
    return (d.agent, d.subject, d.property, d.robot_value, d.agent_value)


def _row_key(row: DivergenceRow) -> tuple[str, ...]:
    return tuple(v or "" for v in row)


def _as_dict(row: DivergenceRow) -> dict[str, str | None]:
    keys = ("agent", "subject", "property", "robot_value", "agent_value")
    return dict(zip(keys, row, strict=True))


def _as_strings(pair: Pair) -> tuple[str, str]:
    """A mirrored (predicate, object) pair as the strings a query row holds."""
    return str(pair[0]), str(pair[1])
