"""``bahis sparql`` on hostile queries: each answers in one line, exit 2, within its timeout,
and never crashes (exit 139) or hangs.

The queries that used to crash or hang the process run as real processes (a crash must not
take pytest down), three at a time, once per module; each test reads its own outcome. The
refusals that happen before any query runs, and the formatting, run in-process.
"""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import pytest

from scenarios.app.cli import main

REPO = Path(__file__).resolve().parents[3]
CROSS = "GRAPH ?a { ?s ?p ?o } GRAPH ?b { ?s2 ?p2 ?o2 } GRAPH ?c { ?s3 ?p3 ?o3 }"
"""Three graphs joined on nothing: about a billion rows on the flat."""
WALL_S = 60.0
"""What a whole process may take here (start-up and the world's build included, on a loaded
machine); the query's own deadline is the --timeout of each case."""


@dataclass(frozen=True)
class Outcome:
    code: int
    stdout: str
    stderr: str
    seconds: float


def _bahis(*args: str) -> Outcome:
    env = {**os.environ, "PYTHONPATH": str(REPO), "PYTHONIOENCODING": "utf-8"}
    started = time.monotonic()
    try:
        done = subprocess.run([sys.executable, "-m", "scenarios.app.cli", *args], env=env,
                              capture_output=True, timeout=WALL_S, cwd=REPO, check=False)
    except subprocess.TimeoutExpired:
        return Outcome(-999, "", "(killed at the wall-clock limit)", WALL_S)
    return Outcome(done.returncode, done.stdout.decode("utf-8", "replace"),
                   done.stderr.decode("utf-8", "replace"), time.monotonic() - started)


@pytest.fixture(scope="module")
def silent_endpoint() -> Iterator[str]:
    """An HTTP endpoint that accepts connections and never answers."""
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(16)
    try:
        yield f"http://127.0.0.1:{server.getsockname()[1]}/sparql"
    finally:
        server.close()


def _files(folder: Path) -> dict[str, Path]:
    def write(name: str, text: str | bytes) -> Path:
        path = folder / name
        if isinstance(text, bytes):
            path.write_bytes(text)
        else:
            path.write_text(text, encoding="utf-8")
        return path

    triple = "{ ?s ?p ?o }"
    return {
        "braces": write("braces.rq", "SELECT * WHERE " + "{ " * 2500 + "?s ?p ?o" + " }" * 2500),
        "parens": write("parens.rq", "SELECT * WHERE { ?s ?p ?o FILTER(" + "(" * 5000 + "?o"
                        + ")" * 5000 + ") }"),
        "unions": write("unions.rq", "SELECT * WHERE { " + " UNION ".join([triple] * 7000)
                        + " }"),
        "minus": write("minus.rq", "SELECT * WHERE { ?s ?p ?o "
                       + " ".join(["MINUS { ?s ?p ?o }"] * 3000) + " }"),
    }


@pytest.fixture(scope="module")
def outcomes(tmp_path_factory: pytest.TempPathFactory, silent_endpoint: str
             ) -> dict[str, Outcome]:
    files = _files(tmp_path_factory.mktemp("queries"))
    cases = {
        "braces": ["sparql", "flat", str(files["braces"])],
        "parens": ["sparql", "flat", str(files["parens"])],
        "unions": ["sparql", "flat", str(files["unions"])],
        "minus": ["sparql", "flat", str(files["minus"])],
        "service_allowed": ["sparql", "flat", "--allow-service", "--timeout", "3",
                            f"SELECT * WHERE {{ SERVICE <{silent_endpoint}> {{ ?s ?p ?o }} }}"],
        "cross_product": ["sparql", "flat", f"SELECT * WHERE {{ {CROSS} }}"],
        "slow": ["sparql", "flat", "--timeout", "3",
                 f"SELECT (COUNT(*) AS ?n) WHERE {{ {CROSS} }}"],
        "memory": ["sparql", "flat", "--max-memory", "100", "--timeout", "60",
                   f"SELECT * WHERE {{ {CROSS} }} ORDER BY ?o ?o2 ?o3 LIMIT 1"],
    }
    with ThreadPoolExecutor(max_workers=3) as pool:
        futures = {name: pool.submit(_bahis, *args) for name, args in cases.items()}
        return {name: future.result() for name, future in futures.items()}


def _refused(outcome: Outcome, *words: str) -> str:
    assert outcome.code == 2, (outcome.code, outcome.stderr[-500:])
    lines = outcome.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("bahis: error: "), outcome.stderr[-500:]
    for word in words:
        assert word in lines[0], lines[0]
    return lines[0]


def _in_process(capsys: pytest.CaptureFixture[str], *args: str) -> Outcome:
    started = time.monotonic()
    code = main(list(args))
    captured = capsys.readouterr()
    return Outcome(code, captured.out, captured.err, time.monotonic() - started)


@pytest.mark.parametrize("case", ["braces", "parens", "unions", "minus"])
def test_deep_or_long_queries_are_refused_before_the_parser_crashes(
    outcomes: dict[str, Outcome], case: str
) -> None:
    line = _refused(outcomes[case])
    assert "nested deeper than 100 levels" in line or "more than 1,000 operators" in line


def test_an_allowed_service_on_a_silent_endpoint_stops_at_the_timeout(
    outcomes: dict[str, Outcome],
) -> None:
    _refused(outcomes["service_allowed"], "longer than 3 s", "--timeout")


def test_a_cross_product_stops_at_the_row_cap(outcomes: dict[str, Outcome]) -> None:
    _refused(outcomes["cross_product"], "more than 10,000 rows", "--max-rows")


def test_a_slow_query_stops_at_its_timeout(outcomes: dict[str, Outcome]) -> None:
    _refused(outcomes["slow"], "longer than 3 s")


def test_a_query_that_needs_too_much_memory_is_stopped(outcomes: dict[str, Outcome]) -> None:
    _refused(outcomes["memory"], "more than 100 MB", "--max-memory")


def test_no_case_crashes_the_process(outcomes: dict[str, Outcome]) -> None:
    crashed = {name: o.code for name, o in outcomes.items() if o.code != 2}
    assert not crashed


def test_a_query_file_that_is_not_utf8_is_one_line(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    path = tmp_path / "latin1.rq"
    path.write_bytes("SELECT * WHERE { ?s rdfs:label 'caf\xe9' }".encode("latin-1"))
    assert "latin1.rq: not UTF-8 text (byte 35)" in _refused(_in_process(capsys, "sparql",
                                                                           "flat", str(path)))


def test_service_and_updates_are_refused_before_the_world_is_built(
    capsys: pytest.CaptureFixture[str], silent_endpoint: str
) -> None:
    service = f"SELECT * WHERE {{ SERVICE <{silent_endpoint}> {{ ?s ?p ?o }} }}"
    outcome = _in_process(capsys, "sparql", "no-such-scenario", service)
    _refused(outcome, "SERVICE is refused", "--allow-service")
    update = "INSERT DATA { GRAPH graph:robot { ex:A ex:b ex:C } }"
    _refused(_in_process(capsys, "sparql", "flat", update), "SPARQL updates are refused (INSERT")


def test_the_row_cap_is_configurable(capsys: pytest.CaptureFixture[str]) -> None:
    query = "SELECT ?o WHERE { GRAPH agent:ALICE { ?o oro:isOn ?w } }"
    _refused(_in_process(capsys, "sparql", "flat", "--max-rows", "3", query), "more than 3 rows")


def test_syntax_errors_are_one_readable_line(capsys: pytest.CaptureFixture[str]) -> None:
    bad_prefix = _in_process(capsys, "sparql", "flat", "SELECT * WHERE { ?s nope:p ?o }")
    line = _refused(bad_prefix, "unknown prefix 'nope:'", "column 21")
    assert "ex" in line.split("preset:")[1]
    bad_token = _in_process(capsys, "sparql", "flat", "SELECT * WHERE { ?s ?p ?o FILTER(?o = ) }")
    line = _refused(bad_token, "line 1, column", "expected one of")
    assert "\\u{" not in line and "..=" not in line and "[_]" not in line


def test_results_use_the_preset_prefixes_and_json_keeps_full_iris(
    capsys: pytest.CaptureFixture[str],
) -> None:
    query = "SELECT ?o ?w WHERE { GRAPH agent:ALICE { ?o oro:isOn ?w } }"
    text = _in_process(capsys, "sparql", "flat", query)
    as_json = _in_process(capsys, "sparql", "flat", query, "--json")
    assert text.code == 0 and as_json.code == 0, (text.stderr, as_json.stderr)
    assert "ex:BLUE_BOTTLE" in text.stdout and "ex:SHELF" in text.stdout
    assert "http://example.org/flat#" not in text.stdout
    assert '"http://example.org/flat#BLUE_BOTTLE"' in as_json.stdout
