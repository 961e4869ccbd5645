"""Running the server: the application on uvicorn, until interrupted."""

from __future__ import annotations

import ipaddress
from collections.abc import Mapping
from typing import TYPE_CHECKING, TextIO

from scenarios.app.serve.service import Service, ServiceConfig
from scenarios.world.situation import Situation

if TYPE_CHECKING:
    from scenarios.app.serve.trials import TrialConfig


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
          out: TextIO | None = None, trial: TrialConfig | None = None,
          policy_files: Mapping[str, str] | None = None) -> int:
    """Serves a situation on ``host:port`` until Ctrl-C; returns the exit code. With
    ``trial``, the page runs trials with people (`scenarios.app.serve.trials`), their learnt
    policies loaded from ``policy_files`` (policy name -> file) or trained first."""
    from ontology.errors import BahisError

    try:
        import uvicorn

        from scenarios.app.serve.web import make_app
    except ImportError as error:
        raise BahisError(f"bahis serve needs the 'serve' extra ({error.name} is missing): "
                         "pip install 'bahis[serve]'") from None
    _check_free(host, port)
    service = Service(situation, ServiceConfig(policy_file=policy_file))
    trials = None
    if trial is not None:
        from scenarios.app.serve.trials import Trials, learnt_policies

        def announce(line: str) -> None:
            if out is not None:
                out.write(line + "\n")
                out.flush()

        policies = learnt_policies(situation.scenario, policy_files or {}, trial.seed,
                                   announce if out is not None else None)
        trials = Trials(service, trial, policies)
    app = make_app(service, token, trials)
    if out is not None:
        if not _is_loopback(host) and token is None:
            out.write(f"bahis serve: warning: {host} is reachable from other machines and no "
                      "--token protects the writes\n")
        out.write(f"bahis serve: {situation.scenario.name} on http://{host}:{port}/ "
                  "(Ctrl-C stops)\n")
        if trials is not None:
            out.write(f"bahis serve: trials with people; each trial is logged to "
                      f"{trials.log_path} ({trials.logged} so far)\n")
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
