"""``bahis validate FILE``: every problem of an ontology or a scenario file, at once."""

from __future__ import annotations

from pathlib import Path

from ontology import validate_ontology
from scenarios.format.loader import validate_scenario

SCENARIO_SUFFIXES = {".yaml", ".yml"}


def validate_file(path: str | Path) -> list:
    """The problems of a file, chosen by its suffix (YAML: scenario; anything else: ontology)."""
    if Path(path).suffix.lower() in SCENARIO_SUFFIXES:
        return validate_scenario(path)
    return validate_ontology(path)
