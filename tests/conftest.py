"""Fixtures shared by every test package: a real SPARQL server.

`oxigraph_server` starts Oxigraph's own server (``oxigraph serve``) once per session, in memory,
on a free loopback port, and stops it at the end; `sparql_url` hands a test that server emptied;
`closed_url` is a loopback URL where nothing listens, `not_sparql` three loopback servers that
are not SPARQL endpoints. The tests of the ``"sparql"`` store skip,
with the reason, when the ``oxigraph`` command is not installed.
"""

from __future__ import annotations

from collections.abc import Iterator

import pytest
from sparql_server import OxigraphServer, free_port, not_sparql_servers, start_oxigraph


@pytest.fixture(scope="session")
def oxigraph_server() -> Iterator[OxigraphServer]:
    """One in-memory Oxigraph server for the session."""
    server = start_oxigraph()
    yield server
    server.stop()


@pytest.fixture
def sparql_url(oxigraph_server: OxigraphServer) -> Iterator[str]:
    """The session's server, empty, for one test."""
    oxigraph_server.clear()
    yield oxigraph_server.url
    oxigraph_server.clear()


@pytest.fixture
def closed_url() -> str:
    """A loopback URL where no server listens."""
    return f"http://127.0.0.1:{free_port()}"


@pytest.fixture(scope="session")
def not_sparql() -> Iterator[dict[str, str]]:
    """URLs of servers that are no SPARQL endpoint: ``web_page``, ``no_post``, ``not_http``."""
    with not_sparql_servers() as urls:
        yield urls
