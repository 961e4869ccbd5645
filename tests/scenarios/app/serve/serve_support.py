"""What the serve tests share beyond fixtures: the served flat's token and a live server.

A module of its own, not the conftest: a test module that imported ``conftest`` would bind
whichever conftest pytest imported first under that name when it is given several folders.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytest.importorskip("uvicorn", reason="the serve extra (starlette, uvicorn) is not installed")

from scenarios.app.client import Client, ClientError  # noqa: E402
from scenarios.app.serve import Service  # noqa: E402
from scenarios.app.serve.web import make_app  # noqa: E402

TOKEN = "s3cret"
ROOT = Path(__file__).resolve().parents[4]
START_TIMEOUT_S = 120.0
"""How long a ``bahis serve`` process may take to answer (it loads the scenario first)."""


def free_port() -> int:
    """A loopback port nobody listens on now."""
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def start_server(*args: str, token: str | None = None
                 ) -> tuple[subprocess.Popen[str], Client]:
    """``bahis serve flat ARGS`` as a process of its own on a free port, and a client of it,
    once it answers; the test fails with the server's stderr if it exits or never answers."""
    port = free_port()
    command = [sys.executable, "-m", "scenarios.app.cli", "serve", "flat", "--port", str(port),
               *args]
    if token is not None:
        command += ["--token", token]
    process = subprocess.Popen(
        command, cwd=ROOT, env={**os.environ, "PYTHONPATH": str(ROOT)},
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    client = Client(f"http://127.0.0.1:{port}", token=token, timeout=60)
    deadline = time.monotonic() + START_TIMEOUT_S
    while True:
        try:
            client.agents()
            return process, client
        except ClientError:
            if process.poll() is not None or time.monotonic() > deadline:
                process.kill()
                pytest.fail(f"the server did not start: {process.communicate()[1][-2000:]}")
            time.sleep(0.1)


def stop_server(process: subprocess.Popen[str]) -> None:
    """Stops a server as Ctrl-C does, killing it if it does not end within 30 s."""
    if process.poll() is not None:
        return
    process.send_signal(signal.SIGINT)
    try:
        process.wait(timeout=30)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait()


class LiveServer:
    """A real uvicorn serving a service on a free loopback port, in a thread of the test."""

    def __init__(self, service: Service, token: str | None, trials: object = None) -> None:
        import threading

        import uvicorn

        self.port = free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        self.service = service
        self.app = make_app(service, token, trials)  # type: ignore[arg-type]
        self.server = uvicorn.Server(uvicorn.Config(
            self.app, host="127.0.0.1", port=self.port, log_level="warning",
            timeout_graceful_shutdown=2))
        self.thread = threading.Thread(target=self.server.run, daemon=True)

    def __enter__(self) -> LiveServer:
        self.thread.start()
        deadline = time.monotonic() + 30
        while not self.server.started:
            if not self.thread.is_alive() or time.monotonic() > deadline:
                raise RuntimeError("uvicorn did not start")
            time.sleep(0.05)
        return self

    def __exit__(self, *exc: object) -> None:
        self.app.state.web.end_streams()
        self.server.should_exit = True
        self.thread.join(timeout=30)
