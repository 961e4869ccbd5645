"""Running the server: the application on uvicorn, until interrupted."""

from __future__ import annotations

import ipaddress
from typing import TextIO

from scenarios.app.serve.service import Service, ServiceConfig
from scenarios.world.situation import Situation


def _is_loopback(host: str) -> bool:
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return host == "localhost"


def _check_free(host: str, port: int) -> None:
    """A one-line error now rather than uvicorn's log line when the port is taken."""
    import socket

    from ontology.errors import BahisError

    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)
    except OSError as error:
        raise BahisError(f"--host {host}: unknown address ({error})") from None
    family, kind, proto, _, address = infos[0]
    with socket.socket(family, kind, proto) as probe:
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            probe.bind(address)
        except OSError as error:
            raise BahisError(f"--port {port}: cannot listen on {host}:{port} "
                             f"({error.strerror})") from None


def serve(situation: Situation, host: str = "127.0.0.1", port: int = 8000,
          token: str | None = None, policy_file: str | None = None,
          out: TextIO | None = None) -> int:
    """Serves a situation on ``host:port`` until Ctrl-C; returns the exit code."""
    from ontology.errors import BahisError

    try:
        import uvicorn

        from scenarios.app.serve.web import make_app
    except ImportError as error:
        raise BahisError(f"bahis serve needs the 'serve' extra ({error.name} is missing): "
                         "pip install 'bahis[serve]'") from None
    _check_free(host, port)
    service = Service(situation, ServiceConfig(policy_file=policy_file))
    app = make_app(service, token)
    if out is not None:
        if not _is_loopback(host) and token is None:
            out.write(f"bahis serve: warning: {host} is reachable from other machines and no "
                      "--token protects the writes\n")
        out.write(f"bahis serve: {situation.scenario.name} on http://{host}:{port}/ "
                  "(Ctrl-C stops)\n")
        out.flush()
    config = uvicorn.Config(app, host=host, port=port, log_level="warning",
                            timeout_graceful_shutdown=5, access_log=False)

    class Server(uvicorn.Server):
        """Ends the event streams as soon as it is told to stop (they never end by
        themselves, and uvicorn waits for open responses)."""

        def handle_exit(self, sig: int, frame: object) -> None:
            app.state.web.end_streams()
            super().handle_exit(sig, frame)  # type: ignore[arg-type]

    Server(config).run()
    service.close()
    return 0
