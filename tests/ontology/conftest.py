"""Shared helpers for the ontology tests: small domain files written on the fly."""

from __future__ import annotations

from pathlib import Path

import pytest
from ontology_samples import PREFIXES


@pytest.fixture
def write_ttl(tmp_path: Path):
    """Write a Turtle domain (the prefixes above are prepended) and return its path."""

    def write(body: str, name: str = "domain.ttl", prefixes: bool = True) -> Path:
        path = tmp_path / name
        path.write_text((PREFIXES if prefixes else "") + body, encoding="utf-8")
        return path

    return write
