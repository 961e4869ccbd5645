"""What the serve tests share beyond fixtures: the served flat's token and a live server.

A module of its own, not the conftest: a test module that imported ``conftest`` would bind
whichever conftest pytest imported first under that name when it is given several folders.
"""

from __future__ import annotations

import pytest

pytest.importorskip("uvicorn", reason="the serve extra (starlette, uvicorn) is not installed")

from scenarios.app.serve import Service  # noqa: E402
from scenarios.app.serve.web import make_app  # noqa: E402

TOKEN = "s3cret"


class LiveServer:
    """A real uvicorn serving a service on a free loopback port, in a thread of the test."""

    def __init__(self, service: Service, token: str | None, trials: object = None) -> None:
        import socket
        import threading

        import uvicorn

        with socket.socket() as probe:
            probe.bind(("127.0.0.1", 0))
            self.port = int(probe.getsockname()[1])
        self.url = f"http://127.0.0.1:{self.port}"
        self.service = service
        self.app = make_app(service, token, trials)  # type: ignore[arg-type]
        self.server = uvicorn.Server(uvicorn.Config(
            self.app, host="127.0.0.1", port=self.port, log_level="warning",
            timeout_graceful_shutdown=2))
        self.thread = threading.Thread(target=self.server.run, daemon=True)

    def __enter__(self) -> LiveServer:
        import time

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
