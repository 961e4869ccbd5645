"""Running the server: the world opened (built, or restored from its journal), then the
application on uvicorn, until interrupted."""

from __future__ import annotations

import ipaddress
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any, TextIO

from scenarios.app.serve.journal import Header, Journal, JournalError, empty_store, has_journal
from scenarios.app.serve.service import Service, ServiceConfig
from scenarios.world.situation import Situation

if TYPE_CHECKING:
    from kb import KBConfig
    from scenarios.app.serve.trials import TrialConfig
    from scenarios.format.model import Scenario


def is_restart(config: KBConfig) -> bool:
    """Whether the store ``config`` names is one a server journaled (a restart on it
    restores it)."""
    return config.path is not None and has_journal(Path(config.path))


def open_world(scenario: Scenario, config: KBConfig, play_events: bool = True,
               out: TextIO | None = None) -> tuple[Situation, Journal | None,
                                                   list[dict[str, Any]]]:
    """The situation to serve in the store ``config`` names, its journal (on-disk stores
    only), and the journaled writes still to replay (`Service.replay`).

    A new on-disk store gets a journal before its world is built into it (a crash while
    building leaves a journal to restart from). A store that has one is rebuilt: emptied,
    the scenario's world built into it (with its events when they were played the first
    time; ``play_events`` is then ignored), and its journal handed back to be replayed.
    """
    from scenarios.world.situation import SituationConfig

    journal = None
    entries: list[dict[str, Any]] = []
    path = Path(config.path) if config.path is not None else None
    if path is not None and has_journal(path):
        journal, header, entries = Journal.reopen(path)
        try:
            if header.scenario != scenario.name:
                raise JournalError(f"{path}: holds the served world of scenario "
                                   f"{header.scenario!r}, not {scenario.name!r}")
            play_events = header.events_played
            empty_store(path)
            if out is not None:
                out.write(f"bahis serve: restoring {path} from its journal ({len(entries)} "
                          "writes)\n")
                out.flush()
        except BaseException:
            journal.close()
            raise
    elif path is not None:
        journal = Journal.create(path, Header(scenario.name, play_events))
    try:
        situation = Situation(scenario, SituationConfig(kb=config))
        if play_events:
            situation.play()
    except BaseException:
        if journal is not None:
            journal.close()
        raise
    return situation, journal, entries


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
          out: TextIO | None = None, journal: Journal | None = None,
          replay: list[dict[str, Any]] | None = None, trial: TrialConfig | None = None,
          policy_files: Mapping[str, str] | None = None) -> int:
    """Serves a situation on ``host:port`` until Ctrl-C; returns the exit code. With a
    ``journal`` every committed write is journaled, after ``replay`` is applied again. With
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
    service = Service(situation, ServiceConfig(policy_file=policy_file), journal)
    if replay:
        where = str(journal.path) if journal is not None else "journal"
        try:
            service.replay(replay, where)
        except BaseException:
            service.close()
            raise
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
