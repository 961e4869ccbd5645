"""The owlready2 authoring example runs (without Java) and its output is a valid domain."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from ontology import Kind, load_domain, validate_ontology

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "author_domain_owlready2.py"


def test_example_authors_a_domain_that_loads(tmp_path: Path):
    out = tmp_path / "workshop.owl"
    run = subprocess.run([sys.executable, str(EXAMPLE), str(out)], capture_output=True,
                         text=True, timeout=60, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    assert "hasMaterial" in run.stdout and "Workbench" in run.stdout
    assert out.read_text(encoding="utf-8").startswith("<?xml")
    assert validate_ontology(out) == []
    domain = load_domain(out)
    assert domain.namespace == "http://example.org/workshop#"
    assert domain.is_a("Hammer", Kind.MOVABLE) and domain.is_subclass("Hammer", "Tool")
    assert domain.is_a("Workbench", Kind.SUPPORT)
    assert domain.is_a("ToolBox", Kind.CONTAINER) and domain.is_a("ToolBox", Kind.FURNITURE)
    assert domain.cls("spanner").name == "Wrench"
    material = domain.attribute("made of")
    assert [v.name for v in material.values] == ["plastic", "steel", "wood"]
    assert domain.individuals["STEEL_HAMMER"].attributes == {"hasMaterial": "steel"}
    assert domain.individuals["RED_SCREWDRIVER"].attributes == {"hasMaterial": "plastic",
                                                               "hasColor": "red"}
