"""Fixtures shared by every test package: a real SPARQL server.

`oxigraph_server` starts Oxigraph's own server (``oxigraph serve``) once per session, in memory,
on a free loopback port, and stops it at the end; `sparql_url` hands a test that server emptied;
`closed_url` is a loopback URL where nothing listens, `not_sparql` three loopback servers that
are not SPARQL endpoints. The tests of the ``"sparql"`` store skip,
with the reason, when the ``oxigraph`` command is not installed.

Tests that need a tool of the machine (Chromium, espeak-ng) skip with the reason where it is
missing. ``BAHIS_REQUIRED_TOOLS=chromium,espeak-ng`` (what ``.ci/run`` sets once it has installed
them) turns such a skip into a failed run: a machine that should run the browser and speech
tests cannot pass by skipping them.
"""

from __future__ import annotations

import os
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



class RequiredTools:
    """Fails the run when a test skipped for a tool named in ``BAHIS_REQUIRED_TOOLS`` (its
    skip reason names the missing tool)."""

    def __init__(self, tools: list[str]) -> None:
        self.tools = tools
        self.skipped: list[str] = []

    def pytest_runtest_logreport(self, report: pytest.TestReport) -> None:
        if report.skipped and isinstance(report.longrepr, tuple):
            reason = str(report.longrepr[2])
            if any(tool in reason.lower() for tool in self.tools):
                self.skipped.append(f"{report.nodeid}: {reason}")

    def pytest_sessionfinish(self, session: pytest.Session) -> None:
        if not self.skipped:
            return
        reporter = session.config.pluginmanager.get_plugin("terminalreporter")
        if reporter is not None:
            reporter.write_line(f"BAHIS_REQUIRED_TOOLS: {len(self.skipped)} tests skipped for "
                                "a required tool:", red=True)
            for line in self.skipped:
                reporter.write_line("  " + line)
        session.exitstatus = pytest.ExitCode.TESTS_FAILED


def pytest_configure(config: pytest.Config) -> None:
    tools = [t.strip().lower() for t in os.environ.get("BAHIS_REQUIRED_TOOLS", "").split(",")
             if t.strip()]
    if tools:
        config.pluginmanager.register(RequiredTools(tools), "bahis-required-tools")

# The test folders are not packages, so pytest imports every conftest.py under the one name
# "conftest"; collecting them again as doctest modules (--doctest-modules) then fails with
# "import file mismatch" whenever pytest is given several folders. They hold no doctests.
collect_ignore_glob = ["**/conftest.py"]
