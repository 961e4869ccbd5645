"""A real SPARQL server for the tests: Oxigraph's own (``oxigraph serve``, from the
``oxigraph`` package of the test extra), on a free loopback port (fixtures in conftest.py)."""

from __future__ import annotations

import contextlib
import http.server
import shutil
import socket
import socketserver
import subprocess
import sys
import threading
import urllib.request
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import pytest

READY = "Listening for requests at"


def oxigraph_command() -> str | None:
    """The ``oxigraph`` executable: on PATH, or beside this interpreter (a venv not activated)."""
    beside = Path(sys.executable).parent / "oxigraph"
    return shutil.which("oxigraph") or (str(beside) if beside.is_file() else None)


def free_port() -> int:
    """A loopback port nobody listens on now (the server binds it a moment later)."""
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


@dataclass
class OxigraphServer:
    """A running ``oxigraph serve`` and what it printed."""

    url: str
    process: subprocess.Popen[str]
    output: list[str] = field(default_factory=list)

    def update(self, text: str) -> None:
        request = urllib.request.Request(
            f"{self.url}/update", data=text.encode(),
            headers={"Content-Type": "application/sparql-update"},
        )
        with urllib.request.urlopen(request, timeout=10):
            pass

    def clear(self) -> None:
        """Drops every graph (a fresh store for the next test)."""
        self.update("DROP ALL")

    def stop(self) -> None:
        self.process.terminate()
        try:
            self.process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()


def _drain(server: OxigraphServer) -> None:
    if server.process.stdout is not None:
        for line in server.process.stdout:
            server.output.append(line)


def start_oxigraph(location: Path | None = None, attempts: int = 3) -> OxigraphServer:
    """Starts ``oxigraph serve`` on a free loopback port and returns once it listens.

    Readiness is its "Listening for requests at" line, not a sleep; another process taking the
    port between the probe and the bind gives a new port.
    """
    command = oxigraph_command()
    if command is None:
        pytest.skip("the `oxigraph` command is not installed (pip install oxigraph: the test "
                    "extra has it)")
    for _ in range(attempts):
        port = free_port()
        argv = [command, "serve", "--bind", f"127.0.0.1:{port}"]
        if location is not None:
            argv += ["--location", str(location)]
        process = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                   text=True)
        assert process.stdout is not None
        first = process.stdout.readline()
        if READY in first:
            server = OxigraphServer(f"http://127.0.0.1:{port}", process, [first])
            # a full pipe would block the server's logging
            threading.Thread(target=_drain, args=(server,), daemon=True).start()
            return server
        process.kill()
        process.wait()
    pytest.fail(f"oxigraph serve did not start: {first.strip()}")


class _WebPage(http.server.BaseHTTPRequestHandler):
    """A web server that is no SPARQL endpoint: a home page for every GET and POST."""

    def do_POST(self) -> None:
        self.rfile.read(int(self.headers.get("Content-Length", 0)))
        body = b"<html><body><h1>Welcome</h1></body></html>"
        self.send_response(200)
        self.send_header("Content-Type", "text/html; charset=utf-8")
        self.send_header("Content-Length", str(len(body)))
        self.end_headers()
        self.wfile.write(body)

    do_GET = do_POST

    def log_message(self, format: str, *args: object) -> None:
        pass  # quiet


class _NoPost(_WebPage):
    """A static file server: POST is not allowed (Python's own answers 501, an HTML page)."""

    def do_POST(self) -> None:
        self.send_error(501, "Unsupported method ('POST')")


class _NotHttp(socketserver.BaseRequestHandler):
    """Something listening that does not speak HTTP (an SSH daemon's greeting)."""

    def handle(self) -> None:
        self.request.recv(65536)
        self.request.sendall(b"SSH-2.0-OpenSSH_9.2\r\n")


@contextlib.contextmanager
def not_sparql_servers() -> Iterator[dict[str, str]]:
    """Three loopback servers that are not SPARQL endpoints, by kind: ``web_page`` (200 and
    an HTML page), ``no_post`` (501 and an HTML error page), ``not_http``. Each is listening
    when this returns (bound and listening before its thread starts)."""
    servers: dict[str, socketserver.TCPServer] = {
        "web_page": http.server.ThreadingHTTPServer(("127.0.0.1", 0), _WebPage),
        "no_post": http.server.ThreadingHTTPServer(("127.0.0.1", 0), _NoPost),
        "not_http": socketserver.ThreadingTCPServer(("127.0.0.1", 0), _NotHttp),
    }
    for server in servers.values():
        threading.Thread(target=server.serve_forever, daemon=True).start()
    try:
        yield {kind: f"http://127.0.0.1:{s.server_address[1]}" for kind, s in servers.items()}
    finally:
        for server in servers.values():
            server.shutdown()
            server.server_close()
