"""A served flat: the scenario loaded once, a fresh world per test."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

pytest.importorskip("starlette", reason="the serve extra (starlette, uvicorn) is not installed")
pytest.importorskip("httpx", reason="the test client needs httpx (the test extra)")

from serve_support import TOKEN, LiveServer  # noqa: E402
from starlette.testclient import TestClient  # noqa: E402

from scenarios.app.serve import Service  # noqa: E402
from scenarios.app.serve.web import make_app  # noqa: E402
from scenarios.world.situation import Situation, load_scenario  # noqa: E402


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


@pytest.fixture
def live(service) -> Iterator[LiveServer]:
    with LiveServer(service, TOKEN) as server:
        yield server
