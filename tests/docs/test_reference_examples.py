"""The examples of the scenario format's page are valid: every titled ``yaml`` block of
docs/scenario-format.md loads as a scenario (docs/ontology.md's examples run with the tutorial,
in test_tutorial.py)."""

from __future__ import annotations

from pathlib import Path

import pytest
from markdown_blocks import DOCS, blocks

from scenarios import load_scenario, validate_scenario

PAGE = DOCS / "scenario-format.md"


def _examples() -> list[str]:
    return [block.title for block in blocks(PAGE) if block.title]


def test_the_page_has_a_minimal_and_a_full_example():
    assert {"minimal.yaml", "full.yaml"} <= set(_examples())


@pytest.mark.parametrize("title", _examples())
def test_example_is_valid(tmp_path: Path, title: str):
    for block in blocks(PAGE):
        if block.title:
            (tmp_path / block.title).write_text(block.body, encoding="utf-8")
    path = tmp_path / title
    assert [str(p) for p in validate_scenario(path)] == []
    load_scenario(path)
