"""Fixtures of the reasoner tests (the scene builders live in reasoner_world.py)."""

from __future__ import annotations

import pytest

from ontology import Domain, load_domain


@pytest.fixture(scope="session")
def flat() -> Domain:
    """The bundled flat domain (loaded once)."""
    return load_domain("flat")
