"""Benchmark of ``bahis serve`` over HTTP: requests/s and latency of a divergence read and of a
dialogue turn with 1, 10 and 50 concurrent clients on the loopback, beside the same calls
made in process (`scenarios.app.serve.Service`) in the same run.

The server is ``bahis serve flat`` in its own process (uvicorn, one worker: every request
that touches the world takes the service's one lock). Each client is a thread of this
process with its own keep-alive HTTP connection, sending its next request as soon as the
previous one is answered, for ``--seconds`` per case. A divergence read is
``GET /api/divergence?agent=ALICE``; a dialogue turn is ``POST /api/dialogues/ID/turns`` in a
session of the client's own (BOB, BA-HDC), alternately "I want a mug" and "no", which never
makes the robot execute anything (the world stays as it is); a session that ends is replaced
by a new one, outside the timings. The in-process cases call `Service.divergence` and
`Service.turn` the same way, from one thread.

Prints one JSON line per case::

    {"name": "divergence_http", "clients": 10, "requests": ..., "rps": ...,
     "median_s": ..., "p50_s": ..., "p99_s": ...}

(``name`` ``divergence_in_process`` / ``turn_in_process`` for the in-process calls), then a
table of them. The clients share this process's interpreter, so past a few clients the figures
include the clients' own cost; on a shared machine they are noisy.

Usage: ``python benchmarks/bench_serve.py [--seconds S] [--clients 1,10,50]``
"""

from __future__ import annotations

import argparse
import http.client
import json
import os
import socket
import statistics
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TEXTS = ("I want a mug", "no")
USER = "BOB"


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def _summary(name: str, clients: int, times: list[float], elapsed: float) -> dict[str, object]:
    ordered = sorted(times)
    p99 = ordered[min(len(ordered) - 1, int(round(0.99 * (len(ordered) - 1))))]
    median = statistics.median(ordered)
    return {"name": name, "clients": clients, "requests": len(ordered),
            "rps": round(len(ordered) / elapsed, 1), "median_s": round(median, 6),
            "p50_s": round(median, 6), "p99_s": round(p99, 6)}


class Connection:
    """One client: a keep-alive connection and its dialogue session."""

    def __init__(self, port: int) -> None:
        self.http = http.client.HTTPConnection("127.0.0.1", port, timeout=120)
        self.session: str | None = None
        self.turn = 0

    def call(self, method: str, path: str, body: object = None) -> object:
        data = None if body is None else json.dumps(body).encode()
        headers = {"Content-Type": "application/json"} if data is not None else {}
        self.http.request(method, path, body=data, headers=headers)
        response = self.http.getresponse()
        payload = response.read()
        if response.status != 200:
            raise RuntimeError(f"{method} {path}: {response.status} {payload[:200]!r}")
        return json.loads(payload)

    def divergence(self) -> None:
        self.call("GET", "/api/divergence?agent=ALICE")

    def open(self) -> None:
        answer = self.call("POST", "/api/dialogues", {"user": USER, "policy": "ba-hdc"})
        assert isinstance(answer, dict)
        self.session, self.turn = str(answer["id"]), 0

    def say(self) -> None:
        text = TEXTS[self.turn % len(TEXTS)]
        self.turn += 1
        answer = self.call("POST", f"/api/dialogues/{self.session}/turns", {"text": text})
        assert isinstance(answer, dict)
        if answer.get("executed"):
            raise RuntimeError("the benchmark's turns made the robot execute a command")
        if answer.get("summary_action") == "bye":
            self.session = None


def _http_case(port: int, kind: str, clients: int, seconds: float) -> dict[str, object]:
    connections = [Connection(port) for _ in range(clients)]
    if kind == "turn":
        for connection in connections:
            connection.open()
    times: list[float] = []
    lock = threading.Lock()
    errors: list[BaseException] = []
    barrier = threading.Barrier(clients + 1)
    deadline = [0.0]

    def client(connection: Connection) -> None:
        mine: list[float] = []
        try:
            barrier.wait()
            while time.perf_counter() < deadline[0]:
                if kind == "turn" and connection.session is None:
                    connection.open()  # outside the timings
                start = time.perf_counter()
                connection.divergence() if kind == "divergence" else connection.say()
                mine.append(time.perf_counter() - start)
        except BaseException as error:  # noqa: BLE001 - reported below
            errors.append(error)
        with lock:
            times.extend(mine)

    threads = [threading.Thread(target=client, args=(c,)) for c in connections]
    for thread in threads:
        thread.start()
    deadline[0] = time.perf_counter() + seconds
    started = time.perf_counter()
    barrier.wait()
    for thread in threads:
        thread.join()
    elapsed = time.perf_counter() - started
    for connection in connections:
        connection.http.close()
    if errors:
        raise SystemExit(f"bench_serve: {kind} with {clients} clients: {errors[0]}")
    return _summary(f"{kind}_http", clients, times, elapsed)


def _in_process_case(kind: str, seconds: float) -> dict[str, object]:
    from scenarios.app.serve import Service
    from scenarios.world.situation import Situation, load_scenario

    situation = Situation(load_scenario("flat"))
    situation.play()
    service = Service(situation)
    state = {"session": None, "turn": 0}

    def turn() -> None:
        text = TEXTS[state["turn"] % len(TEXTS)]  # type: ignore[operator]
        state["turn"] += 1  # type: ignore[operator]
        answer = service.turn(str(state["session"]), {"text": text})
        if answer.get("summary_action") == "bye":
            state["session"] = None

    call: Callable[[], object] = (lambda: service.divergence("ALICE")) if kind == "divergence" \
        else turn
    times: list[float] = []
    started = time.perf_counter()
    while time.perf_counter() - started < seconds:
        if kind == "turn" and state["session"] is None:
            state["session"], state["turn"] = service.open_dialogue(
                {"user": USER, "policy": "ba-hdc"})["id"], 0
        start = time.perf_counter()
        call()
        times.append(time.perf_counter() - start)
    elapsed = time.perf_counter() - started
    service.close()
    return _summary(f"{kind}_in_process", 1, times, elapsed)


def _start_server() -> tuple[subprocess.Popen[bytes], int]:
    port = _free_port()
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))}
    process = subprocess.Popen([sys.executable, "-m", "scenarios.app.cli", "serve", "flat",
                                "--port", str(port)], cwd=ROOT, env=env,
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 180
    while True:
        try:
            probe = http.client.HTTPConnection("127.0.0.1", port, timeout=5)
            probe.request("GET", "/api/agents")
            probe.getresponse().read()
            probe.close()
            return process, port
        except OSError:
            if process.poll() is not None or time.monotonic() > deadline:
                process.kill()
                raise SystemExit("bench_serve: the server did not start") from None
            time.sleep(0.2)


def _table(rows: list[dict[str, object]]) -> str:
    head = f"{'case':<22}{'clients':>8}{'requests':>10}{'req/s':>9}{'p50 ms':>9}{'p99 ms':>9}"
    lines = [head, "-" * len(head)]
    for row in rows:
        lines.append(f"{row['name']!s:<22}{row['clients']!s:>8}{row['requests']!s:>10}"
                     f"{row['rps']!s:>9}{float(row['p50_s']) * 1e3:>9.2f}"  # type: ignore[arg-type]
                     f"{float(row['p99_s']) * 1e3:>9.2f}")  # type: ignore[arg-type]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=5.0, help="per case (default 5)")
    parser.add_argument("--clients", default="1,10,50",
                        help="comma-separated numbers of concurrent clients (default 1,10,50)")
    args = parser.parse_args(argv)
    levels = [int(n) for n in args.clients.split(",")]
    rows: list[dict[str, object]] = []

    def emit(row: dict[str, object]) -> None:
        rows.append(row)
        print(json.dumps(row), flush=True)

    for kind in ("divergence", "turn"):
        emit(_in_process_case(kind, args.seconds))
    process, port = _start_server()
    try:
        for kind in ("divergence", "turn"):
            for clients in levels:
                emit(_http_case(port, kind, clients, args.seconds))
    finally:
        process.terminate()
        process.wait(timeout=30)
    print(_table(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
