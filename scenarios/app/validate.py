"""``bahis validate FILE``: every problem of a scenario (and its ontology) or an ontology, at once.

A ``.yaml``/``.yml`` path, or the name of a bundled scenario (``flat``), is a scenario: its own
problems and those of the ontology files it names are listed. Anything else is an ontology (a
``.ttl``/``.owl``/``.rdf``/``.nt`` path, or a bundled domain name such as ``kitchen``).
"""

from __future__ import annotations

from pathlib import Path

from ontology import Problem as OntologyProblem
from ontology import validate_ontology
from scenarios.errors import Problem
from scenarios.format.loader import bundled_scenarios, validate_with_ontology

SCENARIO_SUFFIXES = {".yaml", ".yml"}


def validate_file(path: str | Path) -> list[Problem | OntologyProblem]:
    """The problems of a file, chosen by its suffix or bundled name (see the module)."""
    if is_scenario(path):
        return validate_with_ontology(path)
    return list(validate_ontology(path))


def is_scenario(path: str | Path) -> bool:
    """Whether ``bahis validate`` reads ``path`` as a scenario: a YAML suffix, or a bare name
    that a bundled scenario has (a bundled scenario wins over the domain of the same name)."""
    text = str(path)
    as_path = Path(path)
    if as_path.suffix.lower() in SCENARIO_SUFFIXES:
        return True
    bare = not isinstance(path, Path) and not as_path.suffix and "/" not in text \
        and "\\" not in text
    return bare and text in bundled_scenarios()
