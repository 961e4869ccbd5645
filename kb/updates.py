"""Writing dynamic facts: replacement per subject, implied super-properties, withdrawal.

A knowledge base keeps a mirror of its dynamic graphs (graph -> subject -> the set of
``(predicate, object)`` pairs stored), so an update is a diff: only the triples that change are
written, in one store transaction, and a subject whose facts did not change records no
provenance and notifies nobody (the reasoner re-perceives the same objects many times a
second). The mirror is rebuilt from the store whenever a dataset is opened or imported.

Semantics (docs/beliefs.md):
- an update *replaces* every fact of each listed subject in that graph, so a functional
  relation (``isOn``) is replaced, never accumulated, and a subject's withdrawal markers go;
- what the facts imply (``isOn`` -> ``oro:isAt``, and every rule of the domain) is derived by
  the rule engine (`kb.rules`) and written with them, in the same transaction;
- a withdrawal removes the human's spatial facts about the subject and keeps one marker
  ``<subject> bahis:withdrawnBelief <relation>`` per relation she had, so she still *holds a
  belief* about it (that she does not know where it is), which divergence reports as null;
- every subject with compared facts (spatial facts, withdrawal markers) also gets one digest
  triple ``<subject> bahis:spatialDigest <urn:bahis:digest:HEX>`` in the same graph, the hash
  of exactly those facts (`with_digest`). It is bookkeeping for the divergence query, written
  in the same transaction as the facts: in a human's graph it marks that she holds a belief
  about the subject, and equal digests in her graph and the robot's mean "no divergence",
  so the full query compares facts only where digests differ (`kb.divergence`).
"""

from __future__ import annotations

import hashlib
import operator
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import SupportsIndex

from rdflib import URIRef

from kb.backend import Quad
from kb.errors import KnowledgeBaseError
from kb.names import Names
from kb.records import Revision
from ontology.domain import Domain
from ontology.vocabulary import BAHIS

Pair = tuple[URIRef, URIRef]
"""(predicate, object) of one stored triple of a subject."""
WITHDRAWN = BAHIS.withdrawnBelief
DIGEST = BAHIS.spatialDigest
"""``<subject> bahis:spatialDigest <urn:bahis:digest:HEX>``: see `with_digest`."""
DIGEST_PREFIX = "urn:bahis:digest:"

FactsInput = Mapping[str, Iterable[tuple[str, str]] | Mapping[str, str]]
"""``{subject: [(relation, object), ...]}``, or ``{subject: {relation: object}}`` (the shape of
a scenario's ``beliefs:``)."""


def withdrawn(current: frozenset[Pair], spatial: frozenset[URIRef]) -> frozenset[Pair]:
    """The asserted pairs left after a withdrawal: non-spatial facts, old and new markers
    (what the rules derived from the withdrawn facts goes with them, `kb.rules`)."""
    markers = {(WITHDRAWN, p) for p, _ in current if p in spatial}
    kept = {(p, o) for p, o in current if p not in spatial}
    return frozenset(kept | markers)


def with_digest(
    pairs: Iterable[Pair],
    compared: frozenset[URIRef],
    current: frozenset[Pair] = frozenset(),
    known: bool = True,
) -> frozenset[Pair]:
    """``pairs`` with their digest: any old digest pair replaced by the hash of the compared
    pairs (those whose predicate is in ``compared``), or none when there is nothing compared
    or the subject is not ``known`` (in a human's graph: she asserted no compared fact about
    it, she only derived some: deriving that the red book is next to the brown one is not
    holding a belief about where the red book is).

    ``current`` (the stored pairs of the subject) is returned as it is when it holds exactly
    ``pairs`` and a digest: on the perception path most subjects did not change, and need no
    hashing.

    The hash (BLAKE2b, 128 bits, of the sorted N-Triples-like lines ``<p> <o>``) depends only
    on the compared facts, not on their history or the store, so the robot's graph and a
    human's hold the same digest for a subject exactly when they agree on every compared fact
    (a collision has probability 2^-128). The digest is an IRI, not a literal, so that the
    mirror, the diffs and both stores handle it like any other object.
    """
    pairs = frozenset(pairs)
    if known and len(current) == len(pairs) + 1:
        extra = current - pairs
        if len(extra) == 1 and next(iter(extra))[0] in _DIGEST_ONLY:
            return current
    kept = {pair for pair in pairs if pair[0] not in _DIGEST_ONLY}
    if known:
        facts = frozenset(pair for pair in kept if pair[0] in compared)
        if facts:
            kept.add(_digest_pair(facts))
    return frozenset(kept)


_DIGEST_ONLY = frozenset({DIGEST})
"""Membership in a set compares hashes first: cheaper than rdflib's ``==`` for each pair."""
_DIGESTS: dict[frozenset[Pair], Pair] = {}
_DIGESTS_MAX = 16_384


def _digest_pair(facts: frozenset[Pair]) -> Pair:
    """The digest pair of a subject's compared facts (`with_digest`), worked out once per set
    of facts (the table is emptied when it holds `_DIGESTS_MAX`): the perception loop and a
    simulator's world resets bring the same few states of each subject back over and over.
    The digest depends on the facts' text alone, so a remembered one is the one the hash
    would give; and the same pair object each time lets the mirror and the store's
    conversion find it by identity."""
    found = _DIGESTS.get(facts)
    if found is None:
        lines = sorted(f"<{p}> <{o}>" for p, o in facts)
        digest = hashlib.blake2b("\n".join(lines).encode(), digest_size=16).hexdigest()
        found = (DIGEST, URIRef(DIGEST_PREFIX + digest))
        if len(_DIGESTS) >= _DIGESTS_MAX:
            _DIGESTS.clear()
        _DIGESTS[facts] = found
    return found


def check_step(step: object) -> int:
    """A valid step number (numpy integers accepted, bools not)."""
    if type(step) is int and step >= 0:  # the usual case, without the Protocol check
        return step
    if isinstance(step, bool) or not isinstance(step, SupportsIndex):
        raise KnowledgeBaseError(f"step must be a non-negative integer, got {step!r}")
    value = operator.index(step)
    if value < 0:
        raise KnowledgeBaseError(f"step must be a non-negative integer, got {step!r}")
    return value


def check_cause(cause: object) -> str:
    """A valid cause (free text)."""
    if not isinstance(cause, str):
        raise KnowledgeBaseError(f"cause must be a string, got {cause!r}")
    return cause


Resolved = tuple[Pair, str | None, str]
"""A resolved ``(relation, object)`` item: its pair, the relation's name when it is
functional, the object's name."""
_RESOLVED_MAX = 8192


def resolve_facts(
    facts: FactsInput, names: Names, domain: Domain,
    memo: dict[tuple[str, str], Resolved] | None = None,
) -> dict[URIRef, frozenset[Pair]]:
    """Resolves ``{subject: facts}`` into the pairs to assert, validating everything first so
    that an error leaves the store untouched: known subjects, relations and objects, one value
    per functional relation. (What they imply, ``isOn`` -> ``oro:isAt`` among others, the
    rules derive: `kb.rules`.)

    On the perception path (the reasoner calls it for every human many times a second):
    exact names are plain dictionary hits; only unusual spellings go through resolution.
    ``memo`` (the caller's, emptied whenever a name may have changed) keeps each valid item's
    resolution, so the next time the item is one lookup, and the same pair object (which the
    later steps then find by identity).
    """
    if not isinstance(facts, Mapping):
        raise KnowledgeBaseError(f"facts must be a mapping subject -> facts, got {facts!r}")
    relations = domain.relations
    desired: dict[URIRef, frozenset[Pair]] = {}
    for subject_name, raw in facts.items():
        subject = names.get(subject_name) or names.resolve(subject_name, "subject")
        # a list first: a negative isinstance against the Mapping ABC costs a microsecond
        items = raw if type(raw) is list else raw.items() if isinstance(raw, Mapping) else raw
        pairs: set[Pair] = set()
        functional: dict[str, URIRef] = {}
        for item in items:
            found = None
            if memo is not None:
                try:
                    found = memo.get(item)
                except TypeError:  # unhashable: not a valid item, said below
                    pass
            if found is None:
                if isinstance(item, str) or len(item) != 2:
                    raise KnowledgeBaseError(
                        f"facts of {subject.name}: expected (relation, object) pairs, got "
                        f"{item!r}"
                    )
                relation_name, obj_name = item
                relation = relations.get(relation_name) or domain.relation(relation_name)
                obj = names.get(obj_name) or names.resolve(obj_name,
                                                            f"object of {relation.name}")
                found = ((relation.iri, obj.iri),
                         relation.name if relation.functional else None, obj.name)
                if memo is not None and type(item) is tuple:
                    if len(memo) >= _RESOLVED_MAX:
                        memo.clear()
                    memo[item] = found
            pair, functional_name, name = found
            if functional_name is not None:
                iri = pair[1]
                known = functional.setdefault(functional_name, iri)
                if known is not iri and known != iri:
                    raise KnowledgeBaseError(
                        f"facts of {subject.name}: {functional_name} is functional: got "
                        f"{names.name_of(str(known))} and {name}"
                    )
            pairs.add(pair)
        desired[subject.iri] = frozenset(pairs)
    return desired


@dataclass
class Diff:
    """What one update changes in one graph."""

    graph: URIRef
    removed: list[Quad] = field(default_factory=list)
    added: list[Quad] = field(default_factory=list)
    new: dict[URIRef, frozenset[Pair]] = field(default_factory=dict)

    @property
    def changed(self) -> list[URIRef]:
        """Subjects whose stored pairs change, in the order they were given."""
        return list(self.new)


class GraphMirror:
    """The mirror of the dynamic graphs (robot and humans): graph -> subject -> stored pairs.

    Not anyone's beliefs (those are the graphs themselves): the triples the store holds, kept
    in Python so that a write is a diff. It also keeps, per graph, the `Revision` readers use
    to tell whether the graph changed since they read it: a count of the committed writes, and
    a digest of the whole graph's compared facts, updated per changed subject from the
    subject's own digest (`with_digest`), so neither costs a query nor grows with the graph.
    """

    def __init__(self) -> None:
        self._graphs: dict[URIRef, dict[URIRef, frozenset[Pair]]] = {}
        self._digests: dict[URIRef, int] = {}
        self._writes: dict[URIRef, int] = {}

    def pairs(self, graph: URIRef, subject: URIRef) -> frozenset[Pair]:
        """The stored pairs of a subject in a graph (empty when none)."""
        return self._graphs.get(graph, {}).get(subject, frozenset())

    def subjects(self, graph: URIRef) -> dict[URIRef, frozenset[Pair]]:
        """Every subject of a graph with its pairs (a copy)."""
        return dict(self._graphs.get(graph, {}))

    def graphs(self) -> list[URIRef]:
        """The graphs holding any subject."""
        return list(self._graphs)

    def revision(self, graph: URIRef) -> Revision:
        """The graph's revision: its writes so far and the digest of its compared facts."""
        return Revision(f"{self._digests.get(graph, 0):032x}", self._writes.get(graph, 0))

    def load(self, rows: Iterable[tuple[str, ...]]) -> None:
        """Rebuilds the mirror from ``(graph, subject, predicate, object)`` rows of the store."""
        graphs: dict[URIRef, dict[URIRef, set[Pair]]] = {}
        for g, s, p, o in rows:
            graphs.setdefault(URIRef(g), {}).setdefault(URIRef(s), set()).add(
                (URIRef(p), URIRef(o))
            )
        self._graphs = {
            g: {s: frozenset(pairs) for s, pairs in subjects.items()}
            for g, subjects in graphs.items()
        }
        self._digests = {}
        for graph, subjects in self._graphs.items():
            digest = 0
            for subject, pairs in subjects.items():
                digest ^= _subject_term(subject, pairs)
            self._digests[graph] = digest
        self._writes = {}

    def diff(self, graph: URIRef, desired: Mapping[URIRef, frozenset[Pair]]) -> Diff:
        """The triples to remove and add so each listed subject has exactly ``desired`` pairs."""
        result = Diff(graph)
        for subject, pairs in desired.items():
            current = self.pairs(graph, subject)
            if current == pairs:
                continue
            result.removed += [(subject, p, o, graph) for p, o in current - pairs]
            result.added += [(subject, p, o, graph) for p, o in pairs - current]
            result.new[subject] = pairs
        return result

    def commit(self, diff: Diff) -> None:
        """Records a diff once the store has applied it."""
        if not diff.new:
            return
        graph = diff.graph
        subjects = self._graphs.setdefault(graph, {})
        digest = self._digests.get(graph, 0)
        for subject, pairs in diff.new.items():
            digest ^= _subject_term(subject, subjects.get(subject, frozenset()))
            digest ^= _subject_term(subject, pairs)
            if pairs:
                subjects[subject] = pairs
            else:
                subjects.pop(subject, None)
        self._digests[graph] = digest
        self._writes[graph] = self._writes.get(graph, 0) + 1


def _subject_term(subject: URIRef, pairs: frozenset[Pair]) -> int:
    """A subject's share of its graph's digest: a 128-bit hash of the subject and its own
    digest (0 without compared facts). The shares of a graph's subjects are XORed, so a
    change of one subject updates the graph's digest in O(1); the subject is part of the
    hash so that two subjects swapping their facts change it too. Remembered per (subject,
    digest) in `_TERMS`: a pure function of their text."""
    for predicate, digest in pairs:
        if predicate in _DIGEST_ONLY:
            key = (subject, digest)
            term = _TERMS.get(key)
            if term is None:
                text = f"{subject} {digest}".encode()
                term = int.from_bytes(hashlib.blake2b(text, digest_size=16).digest(), "big")
                if len(_TERMS) >= _DIGESTS_MAX:
                    _TERMS.clear()
                _TERMS[key] = term
            return term
    return 0


_TERMS: dict[tuple[URIRef, URIRef], int] = {}
"""`_subject_term` of (subject, digest), each hashed once (emptied like `_DIGESTS`)."""
