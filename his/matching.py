"""Matching partitions against the knowledge base, with the caches that keep a turn cheap.

HIS's "database" is the robot's graph: a partition's *p-status* says whether its description
matches no object, one or several there, and splitting a partition shares its belief by the
number of objects each half matches. The d-status matches the same
description in the user's graph as well (SPARQL matching in both views).

Three ways to match:

- ``candidates``: for priors, which are needed for every partition a split creates. A
  description is a conjunction, so its matching set is the intersection of the sets of its
  atoms (one ``slot=value`` each), minus the sets of its excluded atoms. Atoms are few (the
  values mentioned in the dialogue): a relation atom is one cached `kb.match` in the view's
  graph, a type or attribute atom is read from the KB's registry of static attributes
  (`kb.class_of`, `kb.attributes_of`: no query), and a new partition costs set operations only.
- ``match``: the whole description of the top partition in one `kb.match` in the robot's view
  (the p-status), cached by description.
- ``views``: the same description in the robot's view and in the user's at once, one
  `kb.match_views` query across the two graphs that says per object where it matches (the
  d-status: what she describes that the robot does not see there), cached by description.

The identity rule: a partition that fixes ``object=X`` matches X alone, provided X has the
partition's type and static attributes; its *location* constraints are not checked. Type and
attributes are static and everyone knows them; a location is a belief, possibly false, that
the identity has superseded once the system named the object and the user accepted it. This
is what lets "the book on my bedside table" end as BROWN_BOOK although the robot sees it on
the kitchen table.

Inside, object sets are bit masks over the sorted universe (an int per set, one bit per
object): a turn builds the sets of a hundred new partitions, and an ``&`` of two ints is much
cheaper than a new frozenset (nor does it feed the garbage collector). The public methods
return frozensets, built once per distinct mask.

What was read from a graph is kept per *state* of the graph, keyed by the digest of its
spatial facts and withdrawal markers (`kb.revision`, read from the KB's write-side mirror
without a query): that is all a match depends on besides the static graph. `refresh` (a new
dialogue, or the KB changed under a running one: `DialogueManager.refresh`) only makes each
view check its digest again when next needed; a graph is read again (one `kb.facts` query, and
`kb.known_subjects` for a user) only in a state it was not seen in among the last few. So a
new dialogue on an unchanged world reads nothing, and the thousands of dialogues of a
simulation, which start from the same world (reset between dialogues), query each relation
once. Static knowledge is read again only when the KB received a declaration
(`kb.declarations`).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from types import MappingProxyType

from his.kb_protocol import DialogueKB
from his.partitions import Partition, Split
from his.taskmodel import OBJECT, TYPE, TaskModel
from kb import Description, MatchSide, Revision
from ontology.domain import Kind

ROBOT_VIEW = ""
"""The view key of the robot's graph (a human's view is keyed by her id)."""

_STATES = 8
"""How many states of each view's graph the matcher keeps the matches of."""

_FULL_CACHE = 512
"""At most this many whole-description matches are kept per state of a view."""

class _View:
    """What the matcher read from one view's graph in one state of it.

    Attributes:
        digest: the state (`kb.Revision.digest`); None when the KB wrote to the graph while
            it was being read (the view then serves one refresh only).
        facts: subject -> its spatial facts ``(relation, landmark)``, sorted.
        known: the things a user holds a belief about (None for the robot).
        atoms: ``(relation, landmark)`` -> mask of the objects in that relation.
        full: description -> the objects matching it (the robot's view).
        sides: (the robot's digest, description) -> where it matches in the robot's view and
            this one, by object (a user's view).
    """

    __slots__ = ("digest", "facts", "known", "atoms", "full", "sides")

    def __init__(
        self,
        digest: str | None,
        facts: dict[str, tuple[tuple[str, str], ...]],
        known: frozenset[str] | None,
    ) -> None:
        self.digest = digest
        self.facts = facts
        self.known = known
        self.atoms: dict[tuple[str, str], int] = {}
        self.full: dict[Description, frozenset[str]] = {}
        self.sides: dict[tuple[str, Description], Mapping[str, MatchSide]] = {}


@dataclass(frozen=True)
class Views:
    """What a partition picks in the robot's view and in the user's (`Matcher.views`).

    Attributes:
        robot: the objects it matches in the robot's view.
        user: those it picks in the user's effective view (see `Matcher.views`).
        hers_only: those of ``user`` that only her graph matches: she means an object that
            is not where she believes (the d-status is ``divergent`` exactly when there is
            one).
    """

    robot: frozenset[str]
    user: frozenset[str]
    hers_only: frozenset[str]


class Matcher:
    """Cached matching of partitions in the robot's and one user's view.

    Args:
        kb: the knowledge base.
        model: the task model (which slots describe the object, of which kind).
        user: the id of the human the dialogue is with.

    ``queries`` counts the queries it sent to the knowledge base (a new dialogue on an
    unchanged world sends none).
    """

    def __init__(self, kb: DialogueKB, model: TaskModel, user: str) -> None:
        self.kb = kb
        self.model = model
        self.user = user
        self._relations = frozenset(s.name for s in model.of_kind("relation"))
        self._attributes = frozenset(s.name for s in model.of_kind("attribute"))
        self._any = model.root_type
        self._static_slots = frozenset((TYPE, *self._attributes))
        self._filter_slots = (TYPE, *sorted(self._attributes))
        self._sorted_relations = tuple(sorted(self._relations))
        self.queries = 0
        self.generation = 0
        self._declarations = -1
        self.refresh()

    def refresh(self) -> None:
        """Check the knowledge base again when next needed (a new dialogue, or the KB
        changed): each view compares its graph's digest with those it has read, and only a
        new state of a graph is read (see the module docstring).

        ``generation`` counts the refreshes, so that caches built on top of the matcher
        (`his.belief.GoalPrior`) know when to forget theirs.
        """
        self.generation += 1
        declarations = self.kb.declarations
        if declarations != self._declarations:  # new individuals: nothing read before holds
            self._declarations = declarations
            self._read_universe()
        self._views: dict[str, _View] = {}  # the views checked since this refresh
        # per partition: [robot's view, user's own view, user's effective view] (None: not
        # computed yet); one record per partition keeps a turn's look-ups few
        self._nodes: dict[Partition, list[int | None]] = {}
        self._descriptions: dict[Partition, Description] = {}
        self._known_mask: int | None = None

    def _read_universe(self) -> None:
        """The movable objects, and empty caches of what derives from static knowledge."""
        names = tuple(sorted(self.kb.individuals(Kind.MOVABLE)))
        self._universe = frozenset(names)
        self._names = names
        self._bits = {name: 1 << i for i, name in enumerate(names)}
        self._all = (1 << len(names)) - 1
        self._sets: dict[int, frozenset[str]] = {}
        self._static: dict[str, tuple[str, Mapping[str, tuple[str, ...]]]] = {}
        self._static_atoms: dict[tuple[str, str], int] = {}
        self._stash: dict[str, dict[str, _View]] = {}

    def _view(self, view: str) -> _View:
        """The state of a view's graph, checked once per refresh (see the module docstring)."""
        found = self._views.get(view)
        if found is None:
            found = self._views[view] = self._state(view)
        return found

    def _state(self, view: str) -> _View:
        """The view's graph as it is now: the one read before in a state of the same digest
        (no query), else read now; the last few states of each graph are kept."""
        agent = self.kb.robot if view == ROBOT_VIEW else view
        before = self.kb.revision(agent)
        stash = self._stash.setdefault(view, {})
        found = stash.pop(before.digest, None)
        if found is None:
            found = self._read(view, agent, before)
        if found.digest is not None:
            stash[found.digest] = found  # the most recent last
            while len(stash) > _STATES:
                del stash[next(iter(stash))]
        return found

    def _read(self, view: str, agent: str, before: Revision) -> _View:
        """A view's spatial facts (one query), and for a user the things she knows (one
        more); keyed by the digest read ``before``, unless the KB wrote to the graph since."""
        kb = self.kb
        rows = kb.facts(agent)
        self.queries += 1
        collected: dict[str, list[tuple[str, str]]] = {}
        for facts in rows.values():
            for subject, relation, obj in facts:
                if relation in self._relations:
                    collected.setdefault(subject, []).append((relation, obj))
        known = None
        if view != ROBOT_VIEW:
            known = frozenset(kb.known_subjects(view))
            self.queries += 1
        unchanged = kb.revision(agent).writes == before.writes
        graph = {k: tuple(sorted(v)) for k, v in collected.items()}
        return _View(before.digest if unchanged else None, graph, known)

    # ------------------------------------------------------------------ objects
    @property
    def universe(self) -> frozenset[str]:
        """Every movable object of the knowledge base."""
        return self._universe

    def static(self, name: str) -> tuple[str, Mapping[str, tuple[str, ...]]]:
        """An object's class and static attributes (every value of each, sorted)."""
        found = self._static.get(name)
        if found is None:
            cls = self.kb.class_of(name)
            raw = self.kb.attributes_of(name)
            attributes = {
                k: (v,) if isinstance(v, str) else tuple(sorted(v)) for k, v in raw.items()
            }
            found = (cls, MappingProxyType(attributes))
            self._static[name] = found
        return found

    def facts(self, name: str, view: str = ROBOT_VIEW) -> tuple[tuple[str, str], ...]:
        """The spatial facts ``(relation, landmark)`` about an object in one view.

        The whole graph of a view is read at once (one `kb.facts` query) the first time a
        turn needs it: telling candidates apart needs the facts of many objects.
        """
        return self._view(view).facts.get(name, ())

    def known(self) -> frozenset[str]:
        """The things the user holds a belief about (spatial fact or withdrawn marker)."""
        return self._view(self.user).known or frozenset()

    # ------------------------------------------------------------------ masks
    def _mask(self, things: Iterable[str]) -> int:
        """The mask of the objects of the universe among ``things`` (others are ignored)."""
        bits = self._bits
        mask = 0
        for thing in things:
            mask |= bits.get(thing, 0)
        return mask

    def objects(self, mask: int) -> frozenset[str]:
        """The objects of a mask (`mask`, `user_mask`), as a set built once per mask."""
        found = self._sets.get(mask)
        if found is None:
            names = self._names
            found = frozenset(names[i] for i in range(mask.bit_length()) if mask >> i & 1)
            self._sets[mask] = found
        return found

    # ------------------------------------------------------------------ atoms and candidates
    def _atom(self, slot: str, value: str, view: str) -> int:
        if slot in self._relations:
            atoms = self._view(view).atoms
            found = atoms.get((slot, value))
            if found is None:
                agent = None if view == ROBOT_VIEW else view
                found = self._mask(
                    self._query(Description(type=self._any, relations=((slot, value),)), agent)
                )
                atoms[(slot, value)] = found
            return found
        key2 = (slot, value)
        found = self._static_atoms.get(key2)
        if found is None:  # static knowledge: read from the KB's registry, no query needed
            if slot == TYPE:
                found = self._mask(
                    x for x in self._names if self.model.is_subclass(self.static(x)[0], value)
                )
            else:
                found = self._mask(
                    x for x in self._names if value in self.static(x)[1].get(slot, ())
                )
            self._static_atoms[key2] = found
        return found

    def _query(self, description: Description, agent: str | None) -> frozenset[str]:
        self.queries += 1
        return frozenset(self.kb.match(description, agent=agent)) & self._universe

    def _static_filter(self, partition: Partition, things: int) -> int:
        result = things
        for slot in self._filter_slots:
            for value in partition.positive(slot):
                result &= self._atom(slot, value, ROBOT_VIEW)
            for value in partition.excluded(slot):
                result &= ~self._atom(slot, value, ROBOT_VIEW)
        return result

    def mask(self, partition: Partition) -> int:
        """`candidates` as a mask (bit i: the i-th object of the sorted universe).

        The set is an intersection of atoms (and complements of atoms), so a partition split
        from one whose set is known costs one operation: the atom of its last split.
        """
        return self._robot(partition, self._record(partition))

    def _record(self, partition: Partition) -> list[int | None]:
        """The partition's masks as far as known: the robot's view, the user's own, her
        effective view (`user_mask`); made empty on first use."""
        node = self._nodes.get(partition)
        if node is None:
            node = self._nodes[partition] = [None, None, None]
        return node

    def _robot(self, partition: Partition, node: list[int | None]) -> int:
        """`mask` from the partition's record ``node``, filled in if need be."""
        found = node[0]
        if found is None:
            found = node[0] = self._fill(partition, 0, ROBOT_VIEW)
        return found

    def _fill(self, partition: Partition, index: int, view: str) -> int:
        """The mask of one view (``index`` in the node) from the parent's, which is filled
        first if need be (a partition split off by a task or destination split, which needs
        no matching, has none yet): one operation per level instead of the whole algebra."""
        parent = partition.split_from
        if parent is None:
            return self._scratch(partition, view)
        last = partition.lineage[-1]
        if last.positive and last.slot == OBJECT:
            return self._scratch(partition, view)  # the identity starts afresh
        parent_node = self._record(parent)
        known = parent_node[index]
        if known is None:
            known = parent_node[index] = self._fill(parent, index, view)
        result = self._derived(partition, known, last, view)
        return self._scratch(partition, view) if result is None else result

    def either_mask(self, partition: Partition) -> int:
        """What fits in either view (the robot's, or the user's as `user_mask` reads it):
        `mask` and `user_mask` from one look-up of the partition's record."""
        node = self._record(partition)
        robot = self._robot(partition, node)
        user = node[2]
        if user is None:
            user = self._user_mask(partition, node)
        return robot | user

    def _single_masks(self, yes: Partition, no: Partition, either: bool) -> tuple[int, int]:
        if either:
            return self.either_mask(yes), self.either_mask(no)
        return self.mask(yes), self.mask(no)

    def splitter(
        self, slot: str, value: str, either: bool
    ) -> Callable[[Partition, Partition], tuple[int, int]]:
        """`mask` (``either``: `either_mask`) of both children of every split on ``slot=value``
        (``yes``, its last split positive, and ``no``) until the next
        `refresh`, with what depends on the item only (its atoms, read when first needed)
        worked out once.

        The same masks as matching each child would give, by the same rules (`_derived`,
        `_effective`): a child's mask is the parent's and the split's atom, so both come from
        one look-up of the parent instead of one per child and view. A positive identity
        split, or a pair not built by `Partition.split` from one parent, takes the general
        path."""
        nodes, user, effective, fill = self._nodes, self.user, self._effective, self._fill
        record_of, robot_of = self._record, self._robot
        static = slot in self._static_slots
        relation = slot in self._relations
        atoms: list[int] = []  # the robot's atom, then (a relation, either) the user's

        def atom_of(view: int) -> int:
            while len(atoms) <= view:
                atoms.append(self._atom(
                    slot, value, ROBOT_VIEW if static or not atoms else user))
            return atoms[view]

        def split(yes: Partition, no: Partition) -> tuple[int, int]:
            parent = yes.split_from
            last = yes.lineage[-1] if yes.lineage else None
            if (parent is None or last is None or no.split_from is not parent
                    or not last.positive or last.slot != slot or last.value != value
                    or slot == OBJECT):
                return self._single_masks(yes, no, either)
            record = record_of(parent)
            robot = robot_of(parent, record)
            identity = bool(parent.positive(OBJECT))  # the children's too: not split on it
            # the command selects no object, nor a location once the identity is fixed
            passes = not static and (not relation or identity)
            if passes:
                robot_yes = robot_no = robot
            else:
                atom = atom_of(0)
                robot_yes, robot_no = robot & atom, robot & ~atom
            if not either:
                nodes[yes] = [robot_yes, None, None]
                nodes[no] = [robot_no, None, None]
                return robot_yes, robot_no
            if identity:  # the identity's objects are the robot's in both views
                nodes[yes] = [robot_yes, None, robot_yes]
                nodes[no] = [robot_no, None, robot_no]
                return robot_yes, robot_no
            hers = record[1]
            if hers is None:
                hers = record[1] = fill(parent, 1, user)
            if passes:
                hers_yes = hers_no = hers
            else:
                mine = atom_of(0) if static else atom_of(1)
                hers_yes, hers_no = hers & mine, hers & ~mine
            user_yes = effective(yes, hers_yes, robot_yes)
            user_no = effective(no, hers_no, robot_no)
            nodes[yes] = [robot_yes, hers_yes, user_yes]
            nodes[no] = [robot_no, hers_no, user_no]
            return robot_yes | user_yes, robot_no | user_no

        return split

    def _derived(self, partition: Partition, parent: int, split: Split, view: str) -> int | None:
        """`mask` of a partition from its parent's and its last split; None when a positive
        identity makes it start afresh."""
        slot, value, positive = split.slot, split.value, split.positive
        if slot == OBJECT:
            return None if positive else parent & ~self._bits.get(value, 0)
        if slot in self._static_slots:
            atom = self._atom(slot, value, ROBOT_VIEW)
        elif slot in self._relations:
            if partition.positive(OBJECT):  # the identity rule: location is not checked
                return parent
            atom = self._atom(slot, value, view)
        else:  # the command (task, destination) does not select objects
            return parent
        return parent & atom if positive else parent & ~atom

    def _scratch(self, partition: Partition, view: str) -> int:
        identity = partition.positive(OBJECT)
        if identity:
            result = self._static_filter(partition, self._mask(identity))
        else:
            result = self._static_filter(partition, self._all)
            for slot in self._sorted_relations:
                for value in partition.positive(slot):
                    result &= self._atom(slot, value, view)
                for value in partition.excluded(slot):
                    result &= ~self._atom(slot, value, view)
        return result & ~self._mask(partition.excluded(OBJECT))

    def candidates(self, partition: Partition) -> frozenset[str]:
        """The objects the partition's goals are about, in the robot's view (atom algebra)."""
        return self.objects(self.mask(partition))

    # ------------------------------------------------------------------ whole descriptions
    def description(self, partition: Partition) -> Description:
        """The partition's object description as a `kb.Description` (type exclusions and the
        identity are applied by `match` on top of it)."""
        found = self._descriptions.get(partition)
        if found is None:
            found = self._descriptions[partition] = self._description(partition)
        return found

    def _description(self, partition: Partition) -> Description:
        types = partition.positive(TYPE)
        attributes = {a: v for a in sorted(self._attributes) if (v := partition.value(a))}
        relations = tuple(
            (r, v) for r in sorted(self._relations) for v in sorted(partition.positive(r))
        )
        exclude_attributes = {
            a: partition.excluded(a) for a in sorted(self._attributes) if partition.excluded(a)
        }
        exclude_relations = tuple(
            (r, v) for r in sorted(self._relations) for v in sorted(partition.excluded(r))
        )
        return Description(
            type=min(types) if types else self._any,
            attributes=attributes,
            relations=relations,
            exclude_attributes=exclude_attributes,
            exclude_relations=exclude_relations,
        )

    def match(self, partition: Partition) -> frozenset[str]:
        """The objects matching the partition in the robot's view, by one `kb.match` of its
        whole description (the identity rule and the static filters applied on top)."""
        if partition.positive(OBJECT):
            return self.candidates(partition)
        description = self.description(partition)
        full = self._view(ROBOT_VIEW).full
        found = full.get(description)
        if found is None:
            self.queries += 1
            found = frozenset(self.kb.match(description)) & self._universe
            if len(full) >= _FULL_CACHE:
                full.clear()
            full[description] = found
        return self.objects(self._refined(partition, self._mask(found)))

    def views(self, partition: Partition) -> Views:
        """What the partition picks in the robot's view and in the user's *effective* view,
        from one `kb.match_views` query of its whole description across the two graphs, which
        says per object whether it matches in the robot's graph, in hers, or in both.

        Her effective view: her own beliefs for the things she holds beliefs about; for the
        others (an object she never perceived is not a divergence) the
        robot's facts, since she would accept them. When the description gives a location,
        an object she does not know is only a candidate if none she knows fits: "the book on
        my bedside table" is the one she saw there, not one put there since that she has
        never seen. Without a divergence her view is a subset of the robot's matches
        (`his.summary` then uses the robot's). With the identity (``object=X``) both views
        are X's: its location no longer matters.
        """
        if partition.positive(OBJECT):
            robot = self.candidates(partition)
            return Views(robot, robot, frozenset())
        sides = self._sides(self.description(partition))
        robot_mask = self._refined(partition, self._mask(
            x for x, side in sides.items() if side != "agent"))
        hers = self._refined(partition, self._mask(
            x for x, side in sides.items() if side != "robot"))
        hers_only = self._mask(x for x, side in sides.items() if side == "agent")
        user = self._effective(partition, hers, robot_mask)
        return Views(self.objects(robot_mask), self.objects(user), self.objects(user & hers_only))

    def _sides(self, description: Description) -> Mapping[str, MatchSide]:
        """`kb.match_views` in the robot's and the user's view, cached per state of both."""
        robot, hers = self._view(ROBOT_VIEW), self._view(self.user)
        key = None if robot.digest is None or hers.digest is None else (
            robot.digest, description)
        found = hers.sides.get(key) if key is not None else None
        if found is None:
            self.queries += 1
            found = {
                x: side for x, side in self.kb.match_views(description, self.user).items()
                if x in self._universe
            }
            if key is not None:
                if len(hers.sides) >= _FULL_CACHE:
                    hers.sides.clear()
                hers.sides[key] = found
        return found

    def _refined(self, partition: Partition, things: int) -> int:
        """The constraints a `kb.Description` cannot carry, applied to its matches: excluded
        types, further values of the type or of a non-functional attribute, excluded objects."""
        result = things
        for value in partition.excluded(TYPE):
            result &= ~self._atom(TYPE, value, ROBOT_VIEW)
        for attribute in self._attributes:  # several positive values of a non-functional one
            for value in sorted(partition.positive(attribute))[1:]:
                result &= self._atom(attribute, value, ROBOT_VIEW)
        for value in sorted(partition.positive(TYPE))[1:]:
            result &= self._atom(TYPE, value, ROBOT_VIEW)
        return result & ~self._mask(partition.excluded(OBJECT))

    def _effective(self, partition: Partition, hers: int, robot: int) -> int:
        """The user's effective view as a mask, from the partition's objects in her graph and
        in the robot's (see `views`)."""
        if self._known_mask is None:
            self._known_mask = self._mask(self.known())
        known = self._known_mask
        mine = hers & known  # the objects she knows that fit, in her beliefs
        unknown = robot & ~known  # those she knows nothing about that fit, in the robot's
        if partition.has_positive(self._relations):
            # she said where it is: she means an object she believes there, if there is
            # one; she cannot describe by its location an object she has never seen
            return mine or unknown
        return mine | unknown

    def user_mask(self, partition: Partition) -> int:
        """The objects the partition picks in the user's effective view (see `views`), as a
        mask, by atom algebra."""
        node = self._record(partition)
        found = node[2]
        if found is None:
            found = self._user_mask(partition, node)
        return found

    def _user_mask(self, partition: Partition, node: list[int | None]) -> int:
        robot = self._robot(partition, node)
        if partition.positive(OBJECT):
            found = robot
        else:
            hers = node[1]
            if hers is None:
                hers = node[1] = self._fill(partition, 1, self.user)
            found = self._effective(partition, hers, robot)
        node[2] = found
        return found
