"""A served flat: the scenario loaded once, a fresh world per test."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

pytest.importorskip("starlette", reason="the serve extra (starlette, uvicorn) is not installed")
pytest.importorskip("httpx", reason="the test client needs httpx (the test extra)")

from starlette.testclient import TestClient  # noqa: E402

from scenarios.app.serve import Service  # noqa: E402
from scenarios.app.serve.web import make_app  # noqa: E402
from scenarios.world.situation import Situation, load_scenario  # noqa: E402

TOKEN = "s3cret"


@pytest.fixture(scope="session")
def flat_scenario():
    return load_scenario("flat")


@pytest.fixture
def service(flat_scenario) -> Iterator[Service]:
    situation = Situation(flat_scenario)
    situation.play()
    served = Service(situation)
    yield served
    served.close()


@pytest.fixture
def client(service) -> Iterator[TestClient]:
    with TestClient(make_app(service, TOKEN), headers={"Authorization": f"Bearer {TOKEN}"}
                    ) as test_client:
        yield test_client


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


@pytest.fixture
def live(service) -> Iterator[LiveServer]:
    with LiveServer(service, TOKEN) as server:
        yield server
