"""What the sections of a scenario file share while it is parsed: ids, classes and references.

Every id declared in the file (rooms, furniture, objects, agents) is registered with its
category and ontology class, so that a reference anywhere else (``on:``, ``in:``, an event's
agent, a belief's landmark) is checked against the right set of ids, with a did-you-mean over
that set, and against the ontology's kinds (only a `Kind.SUPPORT` can carry things, only a
`Kind.CONTAINER` can hold them). Nothing here knows any domain term: classes, attributes and
their words all come from the `Domain`.
"""

from __future__ import annotations

import re
from collections import Counter, defaultdict
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

from ontology.domain import Attribute, Domain, DomainClass, Kind
from ontology.errors import UnknownNameError, did_you_mean
from ontology.vocabulary import BAHIS
from scenarios.format.fields import Checker, child
from scenarios.format.model import ShapeDef
from scenarios.format.yaml_lines import YamlLimits, YamlParser, YMap, YNode


@dataclass(frozen=True)
class LoaderConfig:
    """Defaults the loader applies where a file says nothing (generic, never domain-specific).

    Attributes:
        object_shape: the shape of an object whose file gives none, neither in the object nor
            for its class under ``shapes:``.
        room_height_m: the height of a room without ``height:``.
        container_open: whether a container without ``container: {open: ...}`` is open.
        door_tolerance_m: how far from both rooms' walls a door's ``at:`` may be.
        yaml_parser: which YAML composer reads the file (`YamlParser`: libyaml's when PyYAML
            has it; "python" for the pure-Python one, the same trees, 6 times slower).
        limits: the size, nesting, aliases and expanded values a file may have (`YamlLimits`).
        suggestion_budget: how many known ids the did-you-means of one file may compare
            against in all (each unknown name costs as many as there are ids it could be);
            past it, unknown ids are reported without a suggestion, so that a file with
            hundreds of thousands of distinct unknown ids is checked in linear time.
        overlap_tolerance_m: how far rooms may share floor, furniture interpenetrate or reach
            past its room's wall, and an agent stand inside furniture, before it is an error.
        max_length_m: the largest size or coordinate (in absolute value) a file may give:
            beyond a kilometre the ray caster's single precision loses millimetres, and a value
            like 1e200 is a typo, not a place.
    """

    object_shape: ShapeDef = field(default_factory=lambda: ShapeDef.box((0.15, 0.15, 0.15)))
    room_height_m: float = 2.5
    container_open: bool = False
    door_tolerance_m: float = 0.3
    yaml_parser: YamlParser = "auto"
    limits: YamlLimits = YamlLimits()
    overlap_tolerance_m: float = 0.01
    max_length_m: float = 1000.0
    suggestion_budget: int = 50_000


CATEGORY_KINDS: dict[str, frozenset[Kind]] = {
    "room": frozenset({Kind.ROOM}),
    "furniture": frozenset({Kind.FURNITURE, Kind.SUPPORT, Kind.CONTAINER}),
    "object": frozenset({Kind.MOVABLE}),
}
"""Which core categories a class must fall under to type a room, furniture or an object."""

_NOUN = {"room": "a room", "furniture": "furniture", "object": "an object", "robot": "the robot",
         "human": "a human"}
_KIND_NOUN = {Kind.MOVABLE: "a movable object", Kind.FURNITURE: "furniture",
              Kind.SUPPORT: "a support", Kind.CONTAINER: "a container", Kind.ROOM: "a room",
              Kind.HUMAN: "a human", Kind.ROBOT: "a robot"}
MESH_SUFFIXES = (".stl", ".obj", ".glb", ".gltf", ".ply", ".off")
SHAPE_KINDS = ("box", "cylinder", "mesh")
_ID = re.compile(r"^[^\W\d][\w-]*$")


@dataclass
class Thing:
    """A declared id: its category (room, furniture, object, robot, human) and class."""

    id: str
    category: str
    line: int
    path: str
    cls: str | None = None


class Context:
    """The registry of ids and the domain-aware readers shared by the section parsers."""

    def __init__(
        self, checker: Checker, domain: Domain | None, base_dir: Path, config: LoaderConfig
    ) -> None:
        self.checker = checker
        self.domain = domain
        self.base_dir = base_dir
        self.config = config
        self.things: dict[str, Thing] = {}
        """Every declared id; changed only through `declare` and `classify`."""
        self._by_category: dict[str, list[Thing]] = defaultdict(list)
        self._position: dict[str, int] = {}
        self._declared: Counter[str] = Counter()
        self._classified: Counter[str] = Counter()
        """How many ids (and classes of ids) each category has been given so far: the version
        of its id list."""
        self._ids: dict[tuple[tuple[str, ...], Kind | None],
                        tuple[tuple[int, ...], tuple[str, ...]]] = {}
        self._unknown: dict[tuple[str, str, tuple[str, ...], Kind | None],
                            tuple[tuple[int, ...], str]] = {}
        """`ids` and the messages of unknown references, with the versions of the categories
        they were computed from: they stay valid until an id of those categories is declared
        (or classified, for a kind). Rebuilding them at every unknown reference made a file
        with many of them quadratic (each furniture's ``room:`` after each declaration)."""
        self._suggestions_left = config.suggestion_budget
        """How many known ids did-you-means may still compare against (see
        `LoaderConfig.suggestion_budget`)."""
        self.shapes: dict[str, ShapeDef] = {}
        self.rooms_complete = True
        """False when a room could not be built: "outside every room" is then not reported."""
        self.overlapping_rooms: set[frozenset[str]] = set()
        """Pairs of rooms whose floors overlap (reported once; their doors are not checked)."""

    @property
    def max_length(self) -> float:
        """The largest size or coordinate a file may give (`LoaderConfig.max_length_m`)."""
        return self.config.max_length_m

    def report(self, line: int | None, path: str, message: str) -> None:
        """Record one problem."""
        self.checker.report(line, path, message)

    # ------------------------------------------------------------ ids

    def declare(self, node: YMap, path: str, category: str) -> str | None:
        """Read the ``id:`` of a definition and register it (unique across the whole file)."""
        id_node = node.get("id")
        name = self.checker.string(id_node, child(path, "id"), "an id")
        if name is None or id_node is None:
            return None
        if not _ID.match(name):
            self.report(id_node.line, child(path, "id"), f"invalid id {name!r}: use letters, "
                        "digits, '_' and '-', starting with a letter or '_'")
            return None
        if name in self.things:
            first = self.things[name]
            self.report(id_node.line, child(path, "id"), f"duplicate id {name!r} (already "
                        f"{_NOUN[first.category]} at {first.path}, line {first.line})")
            return None
        thing = self.things[name] = Thing(name, category, id_node.line, path)
        self._by_category[category].append(thing)
        self._position[name] = len(self._position)
        self._declared[category] += 1
        return name

    def register(self, thing: Thing) -> None:
        """Register an id known from elsewhere (a scenario already loaded, whose events are
        read later), so that references and their did-you-means see it like a declared one."""
        self.things[thing.id] = thing
        self._by_category[thing.category].append(thing)
        self._position[thing.id] = len(self._position)
        self._declared[thing.category] += 1
        if thing.cls is not None:
            self._classified[thing.category] += 1

    def classify(self, thing_id: str, cls: str) -> None:
        """Record the ontology class of a declared id."""
        thing = self.things[thing_id]
        thing.cls = cls
        self._classified[thing.category] += 1

    def _version(self, categories: tuple[str, ...], kind: Kind | None) -> tuple[int, ...]:
        declared = tuple(self._declared[c] for c in categories)
        if kind is None:
            return declared
        return declared + tuple(self._classified[c] for c in categories)

    def ids(self, *categories: str, kind: Kind | None = None) -> tuple[str, ...]:
        """Declared ids of some categories (and of a kind, when their class is known), in
        declaration order."""
        key = (categories, kind)
        version = self._version(categories, kind)
        cached = self._ids.get(key)
        if cached is not None and cached[0] == version:
            return cached[1]
        things = [t for c in dict.fromkeys(categories) for t in self._by_category[c]]
        if len(set(categories)) > 1:  # in declaration order, as a person reads the file
            things.sort(key=lambda t: self._position[t.id])
        found = tuple(t.id for t in things if kind is None or self._has_kind(t, kind) is not False)
        self._ids[key] = (version, found)
        return found

    def kinds(self, thing_id: str) -> frozenset[Kind] | None:
        """The kinds of a declared id's class, or None when its class is unknown."""
        thing = self.things.get(thing_id)
        if thing is None or thing.cls is None or self.domain is None:
            return None
        return self.domain.classes[thing.cls].kinds

    def domain_class(self, thing_id: str) -> DomainClass | None:
        """The ontology class of a declared id, when known."""
        thing = self.things.get(thing_id)
        if thing is None or thing.cls is None or self.domain is None:
            return None
        return self.domain.classes[thing.cls]

    def _has_kind(self, thing: Thing, kind: Kind) -> bool | None:
        kinds = self.kinds(thing.id)
        return None if kinds is None else kind in kinds

    # ------------------------------------------------------------ references

    def ref(
        self,
        node: YNode | None,
        path: str,
        categories: Iterable[str],
        what: str,
        *,
        kind: Kind | None = None,
    ) -> str | None:
        """A reference to a declared id of some categories (and of a kind, e.g. a support)."""
        if node is None:
            return None
        name = self.checker.string(node, path, f"the id of {what}")
        if name is None:
            return None
        return self.ref_name(name, node.line, path, categories, what, kind=kind)

    def ref_name(
        self,
        name: str,
        line: int,
        path: str,
        categories: Iterable[str],
        what: str,
        *,
        kind: Kind | None = None,
    ) -> str | None:
        """`ref` for a name already read (a mapping key, for instance)."""
        categories = tuple(categories)
        thing = self.things.get(name)
        if thing is None:
            self.report(line, path, self._unknown_message(what, name, categories, kind))
            return None
        if thing.category not in categories:
            self.report(line, path, f"{name!r} is {_NOUN[thing.category]}, not {_a(what)}")
            return None
        if kind is not None and self._has_kind(thing, kind) is False:
            self.report(line, path, f"{name} (a {thing.cls}) is not {_KIND_NOUN[kind]} in the "
                        f"ontology{_KIND_HINT.get(kind, '')}")
            return None
        return name

    def _unknown_message(self, what: str, name: str, categories: tuple[str, ...],
                         kind: Kind | None) -> str:
        """``unknown furniture 'X' (did you mean Y?)``, computed once per name and version of
        the ids; past the suggestion budget, without the did-you-mean."""
        key = (what, name, categories, kind)
        version = self._version(categories, kind)
        cached = self._unknown.get(key)
        if cached is not None and cached[0] == version:
            return cached[1]
        known = self.ids(*categories, kind=kind)
        if self._suggestions_left > 0:  # the first one always gets its did-you-mean
            self._suggestions_left -= len(known)
        else:
            known = ()
        message = str(UnknownNameError(what, name, known))
        self._unknown[key] = (version, message)
        return message

    # ------------------------------------------------------------ classes and attributes

    def class_of(self, node: YMap, path: str, category: str, thing_id: str | None) -> str | None:
        """The ontology class of a definition: its ``type:``, or the ontology's own.

        An individual the ontology declares may omit ``type:``; when both give one they must
        agree (one a subclass of the other). A room without either is a plain core ``Room``.
        """
        domain = self.domain
        if domain is None:
            return None
        allowed = CATEGORY_KINDS[category]
        individual = domain.individuals.get(thing_id) if thing_id else None
        declared = [c for c in (individual.classes if individual else ()) if c in domain.classes]
        fitting = [c for c in declared if domain.classes[c].kinds & allowed]
        if declared and not fitting:
            self.report(node.line, path, f"{thing_id} is declared in the ontology as a "
                        f"{' and '.join(declared)}, not {_NOUN[category]}")
            return None
        type_node = node.get("type")
        if type_node is None:
            if fitting:
                return fitting[0]
            if category == "room":  # an undeclared room is a plain core bahis:Room
                return next((c.name for c in domain.classes.values() if c.iri == BAHIS.Room),
                            None)
            self.checker.missing_keys(node, path, ["type"])
            return None
        cls = self.resolve_class(type_node, child(path, "type"), category)
        if cls is not None and fitting and not any(
            domain.is_subclass(cls, c) or domain.is_subclass(c, cls) for c in fitting
        ):
            self.report(type_node.line, child(path, "type"), f"type {cls} conflicts with the "
                        f"ontology, which declares {thing_id} a {' and '.join(fitting)}")
            return None
        return cls

    def resolve_class(self, node: YNode, path: str, category: str | None) -> str | None:
        """A class by local name or word; ``category`` restricts it (room, furniture, object)."""
        domain = self.domain
        name = self.checker.string(node, path, "a class name")
        if name is None or domain is None:
            return None
        allowed = CATEGORY_KINDS[category] if category else frozenset(Kind)
        candidates = [c for c in domain.classes.values() if c.kinds & allowed]
        found = _find_class(name, candidates) or _find_class(name, domain.classes.values())
        noun = f"{category} type" if category else "class"
        if found is None:
            self.report(node.line, path, str(UnknownNameError(noun, name, [c.name for c in
                                                                           candidates])))
            return None
        if not found.kinds & allowed:
            kinds = " and ".join(sorted(_KIND_NOUN[k] for k in found.kinds)) or "no category"
            self.report(node.line, path, f"{found.name} is not a {category} class in the "
                        f"ontology (it is {kinds})")
            return None
        return found.name

    def attributes(
        self, node: YMap, path: str, reserved: Iterable[str], thing_id: str | None
    ) -> dict[str, str]:
        """The static attributes of a definition: its keys that are not ``reserved``.

        Keys are attribute local names or words (``colour`` = ``hasColor``); values must be
        among the attribute's values. The ontology's own values for a declared individual are
        added, and a value that contradicts them is a problem.
        """
        reserved = list(reserved)
        domain = self.domain
        if domain is None:
            return {}
        words = [w for a in domain.attributes.values() for w in (a.name, *a.words.all())]
        values: dict[str, str] = {}
        lines: dict[str, tuple[int, str]] = {}
        for entry in node.entries:
            if entry.key in reserved:
                continue
            where = child(path, entry.key)
            attribute = _find_attribute(domain, entry.key)
            if attribute is None:
                hint = did_you_mean(entry.key, [*reserved, *words])
                more = (f" (did you mean {hint}?)" if hint
                        else f" (expected one of {', '.join(reserved)} or an attribute: "
                             f"{', '.join(sorted(domain.attributes)) or 'none declared'})")
                self.report(entry.key_line, where, f"unknown key or attribute {entry.key!r}{more}")
                continue
            if attribute.name in lines:
                first_line, first_key = lines[attribute.name]
                self.report(entry.key_line, where, f"{attribute.name} given twice (as "
                            f"{first_key!r} at line {first_line})")
                continue
            value = self._attribute_value(attribute, entry.value, where)
            if value is not None:
                values[attribute.name] = value
                lines[attribute.name] = (entry.key_line, entry.key)
        individual = domain.individuals.get(thing_id) if thing_id else None
        for name, declared in (individual.attributes.items() if individual else ()):
            if name in values and values[name] != declared:
                line, key = lines[name]
                self.report(line, child(path, key), f"{values[name]} conflicts with the ontology, "
                            f"which gives {thing_id} {_label(domain, name)} {declared}")
            values.setdefault(name, declared)
        return values

    def _attribute_value(self, attribute: Attribute, node: YNode, path: str) -> str | None:
        text = self.checker.string(node, path, f"a {attribute.words.label} (one value)")
        if text is None:
            return None
        try:
            return attribute.value(text).name
        except UnknownNameError:
            names = [v.name for v in attribute.values]
            words = [w for v in attribute.values for w in v.words.all()]
            hint = did_you_mean(text, [*names, *words])
            more = f"did you mean {hint}?" if hint else f"expected one of {', '.join(names)}"
            self.report(node.line, path, f"unknown {attribute.words.label} {text!r} ({more})")
            return None

    # ------------------------------------------------------------ shapes

    def shape(self, node: YNode | None, path: str) -> ShapeDef | None:
        """``{box: [x, y, z]}``, ``{cylinder: {radius: r, height: h}}`` or ``{mesh: file}``."""
        what = "a shape ({box: [x, y, z]}, {cylinder: {radius: r, height: h}} or {mesh: FILE})"
        shape = self.checker.mapping(node, path, what)
        if shape is None:
            return None
        self.checker.unknown_keys(shape, path, SHAPE_KINDS)
        given = [k for k in shape.keys() if k in SHAPE_KINDS]
        if len(given) != 1:
            if len(given) > 1:
                self.report(shape.line, path, f"one shape only, got {' and '.join(given)}")
            elif len(shape.entries) == 0:
                self.checker.expected(shape, path, what)
            return None
        kind = given[0]
        value = shape.get(kind)
        where = child(path, kind)
        if kind == "box":
            size = self.checker.vector(value, where, 3, positive=True,
                                       limit=self.max_length)
            return ShapeDef.box(size) if size else None
        if kind == "cylinder":
            cylinder = self.checker.mapping(value, where, "{radius: r, height: h}")
            if cylinder is None:
                return None
            self.checker.keys(cylinder, where, ("radius", "height"), ("radius", "height"))
            radius = self.checker.number(cylinder.get("radius"), child(where, "radius"),
                                         positive=True, limit=self.max_length)
            height = self.checker.number(cylinder.get("height"), child(where, "height"),
                                         positive=True, limit=self.max_length)
            return ShapeDef.cylinder(radius, height) if radius and height else None
        return self._mesh(value, where)

    def _mesh(self, node: YNode | None, path: str) -> ShapeDef | None:
        text = self.checker.string(node, path, "a mesh file path")
        if text is None or node is None:
            return None
        file = Path(text).expanduser()
        if not file.is_absolute():
            file = self.base_dir / file
        if file.suffix.lower() not in MESH_SUFFIXES:
            self.report(node.line, path, f"unsupported mesh file {text!r} (expected "
                        f"{', '.join(MESH_SUFFIXES)})")
            return None
        if not file.is_file():
            self.report(node.line, path, f"no such mesh file {text!r} (paths are relative to "
                        "the scenario file)")
            return None
        return ShapeDef.mesh(file.resolve())

    def default_shape(self, cls: str | None) -> ShapeDef | None:
        """The ``shapes:`` entry of a class or of its closest ancestor that has one."""
        if cls is None or self.domain is None or not self.shapes:
            return None
        if cls in self.shapes:
            return self.shapes[cls]
        domain = self.domain
        above = [name for name in self.shapes if domain.is_subclass(cls, name)]
        if not above:
            return None
        closest = max(above, key=lambda name: len(domain.classes[name].ancestors))
        return self.shapes[closest]


_KIND_HINT = {Kind.SUPPORT: ": nothing can be on it", Kind.CONTAINER: ": nothing can be in it"}


def _a(what: str) -> str:
    if what in ("furniture",):
        return what
    return f"an {what}" if what[:1] in "aeiou" else f"a {what}"


def _label(domain: Domain, attribute: str) -> str:
    return domain.attributes[attribute].words.label


def _find_class(name: str, classes: Iterable[DomainClass]) -> DomainClass | None:
    classes = list(classes)
    for cls in classes:
        if cls.name == name:
            return cls
    key = name.strip().lower()
    for cls in classes:
        if cls.name.lower() == key or key in (w.lower() for w in cls.words.all()):
            return cls
    return None


def _find_attribute(domain: Domain, key: str) -> Attribute | None:
    try:
        return domain.attribute(key)
    except UnknownNameError:
        return None


__all__ = ["CATEGORY_KINDS", "Context", "LoaderConfig", "Thing"]
