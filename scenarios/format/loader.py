"""`load_scenario` and `validate_scenario`: from a scenario YAML file to a validated `Scenario`.

The file is read with line numbers kept (`scenarios.format.yaml_lines`), its ontology is loaded
(``ontology:`` is a bundled name or a path relative to the file), and every section is checked
against the scenario format (docs/scenario-format.md) and the domain. Every problem is located as
``FILE:LINE: field.path: message``; `validate_scenario` returns them all, `load_scenario`
raises the first (in file order) as a `ScenarioError`.

>>> scenario = load_scenario("flat")
>>> scenario.robot.id, [h.id for h in scenario.humans]
('ROBOT', ['ALICE', 'BOB'])
>>> scenario.events[3].summary()
'swap BROWN_BOOK RED_BOOK by ROBOT'
"""

from __future__ import annotations

import re
from dataclasses import replace
from pathlib import Path
from types import MappingProxyType

from ontology import Problem as OntologyProblem
from ontology import load_domain, validate_ontology
from ontology.domain import Domain
from ontology.errors import BahisError, did_you_mean
from scenarios.errors import Problem, ScenarioError
from scenarios.format.context import Context, LoaderConfig
from scenarios.format.fields import Checker
from scenarios.format.layout import check_layout
from scenarios.format.model import Scenario
from scenarios.format.parse_rules import read_rules
from scenarios.format.parse_script import read_beliefs, read_events, read_tasks
from scenarios.format.parse_world import (
    read_agents,
    read_doors,
    read_furniture,
    read_objects,
    read_rooms,
    read_shapes,
)
from scenarios.format.yaml_lines import YEntry, YList, YMap, YNode, parse_yaml
from scenarios.heap import bulk_build

DATA_DIR = Path(__file__).resolve().parents[1] / "data"
SUFFIXES = (".yaml", ".yml")
TOP_KEYS = ("name", "ontology", "namespace", "rules", "shapes", "rooms", "doors", "furniture",
            "objects", "agents", "events", "beliefs", "tasks")
REQUIRED_KEYS = ("ontology", "rooms", "furniture", "objects", "agents")
_CANNOT_LOAD = "cannot load the ontology: "
_IRI = re.compile(r'^[A-Za-z][A-Za-z0-9+.-]*:[^\x00-\x20<>"{}|^`\\]*[#/:]$')
"""An absolute IRI ending in '#', '/' or ':', without the characters IRIs cannot hold."""


def bundled_scenarios() -> list[str]:
    """The scenarios that can be named by stem (``flat``)."""
    return sorted(p.stem for p in DATA_DIR.glob("*.yaml"))


def load_scenario(
    name_or_path: str | Path,
    *,
    domain: Domain | None = None,
    config: LoaderConfig | None = None,
) -> Scenario:
    """Read and validate a scenario file.

    Args:
        name_or_path: a bundled scenario name (``"flat"``) or a path to a ``.yaml`` file.
        domain: an already loaded domain to use instead of loading the file's ``ontology:``
            (to share one `Domain` across many loads; the file must still name its ontology).
        config: defaults for what files leave out (`LoaderConfig`).

    Returns:
        The validated scenario.

    Raises:
        ScenarioError: the first problem of the file, as ``FILE:LINE: field: message``;
            ``error.problems`` holds all of them.
    """
    with bulk_build():
        scenario, problems = _load(name_or_path, domain, config or LoaderConfig())
    if problems or scenario is None:
        if not problems:  # cannot happen: a missing part is always reported
            problems = [Problem(str(name_or_path), None, "", "incomplete scenario")]
        raise ScenarioError(problems[0], problems)
    return scenario


def validate_scenario(
    path: str | Path,
    *,
    domain: Domain | None = None,
    config: LoaderConfig | None = None,
) -> list[Problem]:
    """Every problem of a scenario file (empty when it loads), in file order.

    Args:
        path: a path to a ``.yaml`` file or a bundled name.
        domain: as in `load_scenario`.
        config: as in `load_scenario`.
    """
    with bulk_build():
        return _load(path, domain, config or LoaderConfig())[1]


def validate_with_ontology(
    path: str | Path, *, config: LoaderConfig | None = None
) -> list[Problem | OntologyProblem]:
    """Every problem of a scenario file and of the ontology files it names (what ``bahis
    validate`` prints).

    The ontology's problems come first (warnings included, with their own file and line), then
    the scenario's in file order; a scenario whose ontology has errors also says, at its
    ``ontology:`` line, that it cannot load it.

    Args:
        path: a path to a ``.yaml`` file or a bundled scenario name.
        config: as in `load_scenario`.
    """
    sources: list[str | Path] = []
    problems = _load(path, None, config or LoaderConfig(), sources)[1]
    found: list[Problem | OntologyProblem] = []
    if sources:
        try:
            found.extend(validate_ontology(*sources))
        except BahisError:
            pass  # an unknown bundled name: the scenario's ontology: line says so
    if any(p.is_error for p in found):  # listed: the scenario only says where it names them
        problems = [replace(p, message="cannot load the ontology: its errors are listed above")
                    if p.field == "ontology" and p.message.startswith(_CANNOT_LOAD) else p
                    for p in problems]
    return [*found, *problems]


def _load(name_or_path: str | Path, domain: Domain | None, config: LoaderConfig,
          sources: list[str | Path] | None = None) -> tuple[Scenario | None, list[Problem]]:
    try:
        path, display = _resolve(name_or_path)
    except ScenarioError as error:
        return None, list(error.problems)
    try:
        size = path.stat().st_size
        if size > config.limits.max_bytes:
            return None, [Problem(display, None, "", f"too large: {size:,} bytes, more than the "
                                  f"{config.limits.max_bytes:,} a scenario file may have "
                                  "(LoaderConfig.limits.max_bytes)")]
        text = path.read_bytes().decode("utf-8-sig")
    except FileNotFoundError:
        return None, [Problem(display, None, "", "no such scenario file")]
    except IsADirectoryError:
        return None, [Problem(display, None, "", "is a directory, not a scenario file")]
    except OSError as error:
        return None, [Problem(display, None, "", f"cannot read ({error.strerror})")]
    except UnicodeDecodeError as error:
        return None, [Problem(display, None, "", f"not UTF-8 text (byte {error.start})")]
    root, problems = parse_yaml(text, display, config.yaml_parser, config.limits)
    if root is None and not problems:
        problems = [Problem(display, None, "", "empty file: expected a mapping of scenario "
                            "keys (ontology, rooms, furniture, objects, agents, ...)")]
    if root is None:
        return None, problems
    checker = Checker(display)
    checker.problems.extend(problems)
    scenario = _build(checker, root, path, display, domain, config, sources)
    found = sorted(checker.problems, key=lambda p: p.line or 0)
    return (scenario if not found else None), found


def _resolve(name_or_path: str | Path) -> tuple[Path, str]:
    """The file to read and the name to give it in messages."""
    text = str(name_or_path)
    path = Path(name_or_path)
    if isinstance(name_or_path, Path) or path.suffix or "/" in text or "\\" in text:
        return path, text
    candidate = DATA_DIR / f"{text}.yaml"
    if candidate.is_file():
        return candidate, candidate.name
    known = bundled_scenarios()
    hint = did_you_mean(text, known)
    more = f" (did you mean {hint}?)" if hint else ""
    problem = Problem(text, None, "", f"unknown scenario {text!r}{more}: give a bundled name "
                      f"({', '.join(known)}) or a path to a .yaml file")
    raise ScenarioError(problem)


def _build(checker: Checker, root: YNode, path: Path, display: str, domain: Domain | None,
           config: LoaderConfig, sources: list[str | Path] | None = None) -> Scenario | None:
    top = checker.mapping(root, "", "a mapping of scenario keys (ontology, rooms, furniture, "
                          "objects, agents, ...)")
    if top is None:
        return None
    checker.keys(top, "", TOP_KEYS, REQUIRED_KEYS)
    top = _with_misspelt_sections(top)
    name = checker.string(top.get("name"), "name", "a name") if "name" in top else path.stem
    domain = _domain(checker, top, path, display, domain, sources)
    namespace = _namespace(checker, top, domain)
    ctx = Context(checker, domain, path.parent, config)
    rules = read_rules(ctx, top.get("rules"), namespace)
    shapes = read_shapes(ctx, top.get("shapes"))
    rooms = read_rooms(ctx, top.get("rooms"))
    by_id = {room.id: room for room in rooms}
    doors = read_doors(ctx, top.get("doors"), by_id)
    furniture = read_furniture(ctx, top.get("furniture"), by_id)
    objects = read_objects(ctx, top.get("objects"), by_id)
    robot, humans = read_agents(ctx, top.get("agents"), by_id)
    check_layout(ctx, rooms, furniture, objects, [*([robot] if robot else []), *humans])
    events = read_events(ctx, top.get("events"))
    beliefs, belief_lines = read_beliefs(ctx, top.get("beliefs"))
    tasks = read_tasks(ctx, top.get("tasks"))
    if checker.problems or domain is None or robot is None or name is None or namespace is None:
        return None
    return Scenario(
        name=name,
        path=path.resolve(),
        source=display,
        domain=domain,
        namespace=namespace,
        rooms=tuple(rooms),
        doors=tuple(doors),
        furniture=tuple(furniture),
        objects=tuple(objects),
        robot=robot,
        humans=tuple(humans),
        events=tuple(events),
        beliefs=MappingProxyType({a: MappingProxyType(o) for a, o in beliefs.items()}),
        tasks=tuple(tasks),
        shapes=MappingProxyType(shapes),
        belief_lines=MappingProxyType(belief_lines),
        rules=tuple(rules),
    )


def _with_misspelt_sections(top: YMap) -> YMap:
    """Read a misspelt section (``furnitur:``, already reported) as the one it suggests, so that
    one typo does not also make every reference to its ids unknown."""
    entries = list(top.entries)
    for entry in top.entries:
        if entry.key in TOP_KEYS:
            continue
        meant = did_you_mean(entry.key, TOP_KEYS)
        if meant is not None and meant not in top and meant not in (e.key for e in entries):
            entries.append(YEntry(meant, entry.key_line, entry.value))
    return YMap(tuple(entries), top.line)


def _domain(checker: Checker, top: YMap, path: Path, display: str, domain: Domain | None,
            resolved: list[str | Path] | None = None) -> Domain | None:
    """Load ``ontology:`` (a bundled name, a path relative to the file, or a list of them);
    the names and paths it gives are appended to ``resolved``."""
    node = top.get("ontology")
    if node is None:
        return domain
    items = node.items if isinstance(node, YList) else (node,)
    names = [checker.string(item, "ontology", "a bundled ontology name or a file path")
             for item in items]
    if any(n is None for n in names) or not names:
        if not names:
            checker.expected(node, "ontology", "a bundled ontology name or a file path")
        return None
    if domain is not None:
        return domain
    base = Path(display).parent if not path.is_relative_to(DATA_DIR) else path.parent
    sources: list[str | Path] = []
    for name in filter(None, names):
        as_path = Path(name).expanduser()
        if as_path.suffix or "/" in name or "\\" in name:
            sources.append(as_path if as_path.is_absolute() else base / as_path)
        else:
            sources.append(name)
    if resolved is not None:
        resolved.extend(sources)
    try:
        return load_domain(*sources)
    except BahisError as error:
        checker.report(node.line, "ontology", f"{_CANNOT_LOAD}{error}")
        return None


def _namespace(checker: Checker, top: YMap, domain: Domain | None) -> str | None:
    node = top.get("namespace")
    if node is None:
        return domain.namespace if domain is not None else None
    namespace = checker.string(node, "namespace", "a namespace IRI")
    if namespace is not None and not _IRI.match(namespace):
        checker.report(node.line, "namespace", f"{namespace!r} is not a namespace IRI (an "
                       "absolute IRI ending in '#' or '/', e.g. http://example.org/flat#)")
        return None
    return namespace


__all__ = ["DATA_DIR", "bundled_scenarios", "load_scenario", "validate_scenario",
           "validate_with_ontology"]
