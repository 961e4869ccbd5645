"""The ``bahis`` command: a thin shell over the public Python API.

Every command that reports data prints human-readable text, or exactly one JSON document with
``--json`` (docs/cli.md). Errors a user can cause are `BahisError`s: they are printed as one
line on stderr with exit code 2, never as a traceback. Heavy libraries are imported inside the
command that needs them, so ``bahis --help`` starts fast.

Every command that builds a knowledge base takes ``--store NAME`` and ``--kb PATH_OR_URL``
(`_kb_config`): a directory is an on-disk Oxigraph store, an ``http(s)://`` URL a SPARQL server.
A store that already holds a knowledge base is read as it is by the commands that only read the
KB (facts, divergence, sparql, export); the commands that run the world (demo, chat, render)
build it from the scenario and need an empty store. The study's commands (simulate, train,
evaluate) take neither: each worker process builds and restores its own in-memory world before
every dialogue, which a shared or on-disk store would only slow down and make depend on the
other workers.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ontology.errors import BahisError

if TYPE_CHECKING:
    from kb import KBConfig, KnowledgeBase
    from scenarios.format.model import Scenario
    from scenarios.world.situation import Situation

EXIT_BAD_INPUT = 2


def _print_json(document: Any) -> None:
    json.dump(document, sys.stdout, indent=2, ensure_ascii=False)
    sys.stdout.write("\n")


def _kb_config(args: argparse.Namespace) -> KBConfig:
    """The store ``--store`` and ``--kb`` name: by default Oxigraph in memory; ``--kb DIR`` an
    on-disk Oxigraph store, ``--kb http(s)://...`` the SPARQL server there (its url/query and
    url/update endpoints); ``--store`` picks another registered store for the same target."""
    from kb import KBConfig

    store, target = args.store, args.kb
    if target is None:
        if store == "sparql":
            raise BahisError("--store sparql needs --kb URL, e.g. --kb http://127.0.0.1:7878")
        return KBConfig(store=store or KBConfig.store)
    if target.startswith(("http://", "https://")):
        return KBConfig(store=store or "sparql", url=target)
    return KBConfig(store=store or KBConfig.store, path=Path(target))


def _stored(scenario: Scenario, args: argparse.Namespace, config: KBConfig) -> KnowledgeBase | None:
    """The knowledge base the store ``--kb`` names already holds (its agents declared), opened
    as it is; None (and the store left as it was found) for a new store or without ``--kb``."""
    from kb import KnowledgeBase, KnowledgeBaseError

    if args.kb is None:
        return None
    kb = KnowledgeBase(scenario.domain, config)
    try:
        kb.robot  # noqa: B018 - raises when the store holds no scenario's agents
    except KnowledgeBaseError:
        if not kb.humans:
            kb.close()
            return None
    return kb


def _new_store(scenario: Scenario, args: argparse.Namespace) -> KBConfig:
    """The store to build the scenario's world into; an error when it holds a KB already."""
    config = _kb_config(args)
    existing = _stored(scenario, args, config)
    if existing is not None:
        existing.close()
        raise BahisError(
            f"{args.kb} already holds a knowledge base: `bahis {args.command}` builds its world "
            "from the scenario into an empty store (remove the directory or start a fresh "
            "server); facts, divergence, sparql and export read a stored one"
        )
    return config


@contextlib.contextmanager
def _world(args: argparse.Namespace, *, play_events: bool = True) -> Iterator[Situation]:
    """The scenario brought to life in the chosen store (events played unless told not to);
    its knowledge base is closed afterwards (a shared store's bookkeeping is cleaned)."""
    # the scenario is read before the world's heavy modules are imported: a bad file is
    # reported in a second, not after the geometry stack has loaded
    from scenarios.format.loader import load_scenario

    scenario = load_scenario(args.scenario)
    from scenarios.world.situation import Situation, SituationConfig

    situation = Situation(scenario, SituationConfig(kb=_new_store(scenario, args)))
    try:
        if play_events:
            situation.play()
        yield situation
    finally:
        situation.kb.close()


@contextlib.contextmanager
def _knowledge_base(
    args: argparse.Namespace, *, play_events: bool = True
) -> Iterator[KnowledgeBase]:
    """The knowledge base a store already holds (read as it is: the scenario only gives the
    domain), or the scenario's, built and played into the store; closed afterwards."""
    from scenarios.format.loader import load_scenario

    scenario = load_scenario(args.scenario)
    kb = _stored(scenario, args, _kb_config(args))
    if kb is None:
        with _world(args, play_events=play_events) as situation:
            yield situation.kb
        return
    print(f"bahis: reading the knowledge base stored in {args.kb} (the scenario's events are "
          "not played again)", file=sys.stderr)
    try:
        yield kb
    finally:
        kb.close()


def cmd_facts(args: argparse.Namespace) -> int:
    from scenarios.app.tables import facts_table, marked_facts

    with _knowledge_base(args, play_events=not args.no_events) as kb:
        facts = marked_facts(kb, args.agent)
    if args.json:
        _print_json(facts)
    else:
        print(facts_table(facts))
    return 0


def cmd_divergence(args: argparse.Namespace) -> int:
    from scenarios.app.tables import divergence_table

    with _knowledge_base(args) as kb:
        divergences = kb.divergences(args.agent)
    if args.json:
        _print_json([d.as_dict() for d in divergences])
    else:
        print(divergence_table(divergences))
    return 0


def cmd_export(args: argparse.Namespace) -> int:
    from kb import KnowledgeBaseError
    from kb.export import check_format

    out = Path(args.out)
    try:  # an unknown suffix fails before the world is built
        fmt = check_format(None, out)
    except KnowledgeBaseError:
        raise BahisError(f"--out {out}: the suffix gives the format: use .trig (TriG) or .nq "
                         "(N-Quads)") from None
    with _knowledge_base(args, play_events=not args.no_events) as kb:
        kb.export(out, format=fmt)
    print(out)
    return 0


def _query_text(query: str) -> str:
    """The query itself, or the text of the .rq/.sparql file it names."""
    from pathlib import Path

    candidate = Path(query)
    if len(query) >= 4096 or candidate.suffix not in {".rq", ".sparql"}:
        return query
    try:
        return candidate.read_bytes().decode("utf-8-sig")
    except FileNotFoundError:
        raise BahisError(f"{query}: no such query file") from None
    except IsADirectoryError:
        raise BahisError(f"{query}: is a directory, not a query file") from None
    except OSError as error:
        raise BahisError(f"{query}: cannot read ({error.strerror})") from None
    except UnicodeDecodeError as error:
        raise BahisError(f"{query}: not UTF-8 text (byte {error.start})") from None


def cmd_sparql(args: argparse.Namespace) -> int:
    from kb import QueryLimits
    from kb.query_check import check_query
    from scenarios.app.isolated import run_isolated
    from scenarios.app.tables import rows_table

    query = _query_text(args.query)
    limits = QueryLimits(allow_service=args.allow_service, max_rows=args.max_rows)
    check_query(query, limits)  # refused before the world is built
    with _knowledge_base(args) as kb:
        result = run_isolated(lambda: kb.sparql(query, limits=limits, prefixed=not args.json),
                              timeout_s=args.timeout, memory_mb=args.max_memory,
                              what="the query")
    if args.json:
        _print_json(result)
    elif isinstance(result, bool):
        print("yes" if result else "no")
    else:
        print(rows_table(result))
    return 0


def cmd_watch(args: argparse.Namespace) -> int:
    from scenarios.app.watch import watch

    with _world(args, play_events=False) as situation:
        watch(situation, args.pattern, sys.stdout, agent=args.agent, as_json=args.json)
    return 0


def cmd_validate(args: argparse.Namespace) -> int:
    from scenarios.app.validate import validate_file

    problems = validate_file(args.file)
    errors = [p for p in problems if getattr(p, "is_error", True)]
    if args.json:
        _print_json([{"severity": "error" if getattr(p, "is_error", True) else "warning",
                      "message": str(p)} for p in problems])
    else:
        for problem in problems:
            print(problem)
        if not problems:
            print(f"{args.file}: ok")
    if errors:
        if not args.json:
            print(f"{len(errors)} error(s) in {args.file}", file=sys.stderr)
        return EXIT_BAD_INPUT
    return 0


def cmd_render(args: argparse.Namespace) -> int:
    from scenarios.app.render import render_floor_plan

    with _world(args, play_events=args.after_events) as situation:
        path = render_floor_plan(situation, args.out, agent=args.agent)
    print(path)
    return 0


def cmd_chat(args: argparse.Namespace) -> int:
    from scenarios.app.chat import make_manager, run_chat, tolerant_input

    speech = None
    if args.speech_in or args.mic or args.speak or args.speak_to:
        from scenarios.app.speech.options import ChatSpeech

        # checked before the world is built: a missing tool or device fails at once
        speech = ChatSpeech.from_options(speech_in=args.speech_in or (), mic=args.mic,
                                         speak=args.speak, speak_to=args.speak_to,
                                         voice=args.voice)
    with _world(args) as situation:
        manager = make_manager(situation, args.policy, args.user, args.policy_file)
        spoken = speech.user_turns(manager) if speech else None
        interactive = sys.stdin.isatty() and not args.json and spoken is None
        run_chat(manager, spoken if spoken is not None else tolerant_input(sys.stdin), sys.stdout,
                 as_json=args.json, interactive=interactive,
                 voice=speech.voice if speech else None,
                 echo=not interactive and spoken is None,
                 notes=sys.stderr if args.json else sys.stdout)
    return 0


def cmd_simulate(args: argparse.Namespace) -> int:
    from scenarios.simulation.metrics import study_table
    from scenarios.simulation.runner import run_simulation

    factory = None
    if args.policy in ("learnt", "ba-learnt"):
        from scenarios.experiment.training import policy_factory

        factory = policy_factory(args.scenario, args.policy, args.policy_file, args.seed,
                                 progress=not args.json)
    config = None
    if args.error_model == "asr":
        from scenarios.simulation.channel import ChannelConfig
        from scenarios.simulation.runner import SimulationConfig

        config = SimulationConfig(channel=ChannelConfig(
            error_model=args.error_model, error_model_file=args.error_model_file,
            asr_condition=args.asr_condition))
    result = run_simulation(args.scenario, args.policy, args.dialogues, fb_ratio=args.fb_ratio,
                            error_rate=args.error_rate, seed=args.seed, workers=args.workers,
                            policy_factory=factory, log_path=args.log, progress=not args.json,
                            config=config, backend=_backend(args))
    if args.json:
        _print_json(result.as_json())
    else:
        print(study_table({args.policy.upper(): result.metrics}))
        print("belief repair (her belief about the task object agrees with the robot's at the "
              "end): " + ", ".join(
                  f"{kind.upper()} {m.belief_repair.mean:.2f} [{m.belief_repair.lo:.2f}, "
                  f"{m.belief_repair.hi:.2f}]" for kind, m in result.metrics.items()))
        print(f"{result.dialogues} dialogues in {result.elapsed_s:.1f} s "
              f"({result.dialogues_per_s:.0f}/s)")
    return 0


def _backend(args: argparse.Namespace):
    from scenarios.backends import Backend

    return Backend(args.backend, args.address)


def _backend_flags(sub: argparse.ArgumentParser) -> None:
    sub.add_argument("--backend", choices=["local", "ray"], default="local",
                     help="where the jobs run: local worker processes (default) or a Ray "
                     "cluster (pip install \"bahis[cluster]\"); the same numbers either way")
    sub.add_argument("--address", metavar="ADDR",
                     help="with --backend ray: the cluster (auto, HOST:6379, ray://HOST:10001; "
                     "default: RAY_ADDRESS, else a Ray started on this machine)")


def _list(kind: Callable[[str], Any], name: str) -> Callable[[str], tuple[Any, ...]]:
    def parse(text: str) -> tuple[Any, ...]:
        values = []
        for part in text.split(","):
            try:
                values.append(kind(part.strip()))
            except (ValueError, argparse.ArgumentTypeError):
                raise argparse.ArgumentTypeError(
                    f"{name}: expected a comma-separated list, got {part.strip()!r} in "
                    f"{text!r}") from None
        return tuple(values)

    return parse


def _seed(text: str) -> int:
    value = int(text)
    if value < 0:
        raise ValueError(text)
    return value


def cmd_serve(args: argparse.Namespace) -> int:
    # the scenario is read before the server's and the world's heavy modules are imported
    from scenarios.format.loader import load_scenario

    if args.trial != (args.log is not None):
        raise BahisError("--trial and --log DIR go together: the trials are logged to DIR"
                         if args.trial else "--log DIR logs trials: give --trial too")
    files = _policy_files(args.policy_file or [], trial=args.trial)
    scenario = load_scenario(args.scenario)
    from scenarios.app.serve.run import is_restart, open_world, serve

    trial = None
    if args.trial:
        if args.kb is not None:
            raise BahisError("--trial with --kb: a trial resets the world before each task, "
                             "so a trial server keeps no world to restore; its record is the "
                             "--log DIR")
        from scenarios.app.serve.trials import TrialConfig

        trial = TrialConfig(Path(args.log), seed=args.seed)
    # a store a server journaled is restored from its journal; any other must be empty
    config = _kb_config(args)
    if not is_restart(config):
        config = _new_store(scenario, args)
    situation, journal, replay = open_world(scenario, config, play_events=not args.no_events,
                                            out=sys.stderr)
    single = args.policy_file[0] if args.policy_file and not args.trial else None
    try:
        return serve(situation, host=args.host, port=args.port, token=args.token,
                     policy_file=single, out=sys.stderr, journal=journal, replay=replay,
                     trial=trial, policy_files=files)
    finally:
        situation.kb.close()


def _policy_files(paths: Sequence[str], trial: bool) -> dict[str, str]:
    """``--policy-file`` of serve: policy name -> file, as each file's header says."""
    if len(paths) > 1 and not trial:
        raise BahisError("--policy-file: give it once (the policy learnt / ba-learnt sessions "
                         "load); one file per learnt policy is for --trial")
    if not trial:
        return {}
    from his.policy_file import load_policy

    files: dict[str, str] = {}
    for path in paths:
        name = load_policy(path).policy
        if name in files:
            raise BahisError(f"--policy-file {path}: a second {name} policy (the first is "
                             f"{files[name]})")
        files[name] = path
    return files


def cmd_trials(args: argparse.Namespace) -> int:
    from scenarios.app.trial_logs import (
        log_files,
        read_trials,
        trials_document,
        trials_metrics,
        trials_table,
    )
    from scenarios.experiment.evaluation import CONFIGS

    files = log_files(args.directory)
    records = read_trials(args.directory)
    if not records:
        raise BahisError(f"{args.directory}: its logs hold no trial yet")
    metrics = trials_metrics(records, CONFIGS)
    if args.json:
        _print_json(trials_document(records, metrics, files))
        return 0
    fb = sum(1 for r in records if r.judged.kind == "fb")
    print(f"{len(records)} trials ({len(records) - fb} classic, {fb} false-belief) in "
          f"{len(files)} log(s) of {args.directory}")
    print("Avg.R / Length / SuccR (judged: the right command executed) / perc (perceived: "
          "the participant answered yes); 95% CIs below")
    print(trials_table(metrics))
    print("agreement of the answer with the judged success: " + ", ".join(
        f"{name} {m.agreement:.2f}" for name, m in metrics.items()))
    return 0


def _port(text: str) -> int:
    value = int(text)
    if not 0 < value < 65536:
        raise argparse.ArgumentTypeError(f"expected a port number in 1-65535, got {text}")
    return value


def _fraction(text: str) -> float:
    value = float(text)
    if not 0.0 <= value <= 1.0:
        raise argparse.ArgumentTypeError(f"expected a number in [0, 1], got {text}")
    return value


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text}") from None
    if not 0 < value < float("inf"):
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text}")
    return value


def _finite(text: str) -> float:
    value = float(text)
    if value != value or value in (float("inf"), float("-inf")):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text}")
    return value


def _positive(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text}")
    return value


def cmd_train(args: argparse.Namespace) -> int:
    from scenarios.experiment.training import train

    result = train(args.scenario, args.policy, dialogues=args.dialogues, seed=args.seed,
                   out=args.out, progress=not args.json)
    if args.json:
        _print_json(result.as_json())
    else:
        print(result.summary())
    return 0


def cmd_evaluate(args: argparse.Namespace) -> int:
    from scenarios.experiment.evaluation import EvaluationConfig
    from scenarios.experiment.report import evaluation_json, text_summary
    from scenarios.experiment.run import evaluate

    result = evaluate(args.scenario, seeds=args.seeds, test_dialogues=args.test_dialogues,
                      workers=args.workers, out_dir=args.out,
                      config=EvaluationConfig(curve_dialogues=args.curve_dialogues,
                                              repair_bonus=args.repair_bonus),
                      progress=not args.json, backend=_backend(args))
    if args.json:
        _print_json(evaluation_json(result))
    else:
        print(text_summary(result))
    return 0


def cmd_sweep(args: argparse.Namespace) -> int:
    from pathlib import Path

    from scenarios.experiment.sweep import SweepConfig, run_sweep, write_sweep

    config = SweepConfig(seeds=args.seeds, error_rates=args.error_rates, profiles=args.profiles,
                         configs=tuple(c.upper() for c in args.configs),
                         dialogues=args.dialogues, fb_ratio=args.fb_ratio, workers=args.workers)
    result = run_sweep(args.scenario, config, progress=not args.json, backend=_backend(args))
    paths = write_sweep(result, Path(args.out))
    if args.json:
        _print_json(result.as_json())
    else:
        print(f"{len(config.cells)} cells in {result.elapsed_s:.0f} s: "
              + ", ".join(str(p) for p in paths.values()))
    return 0


def cmd_demo(args: argparse.Namespace) -> int:
    from scenarios.format.loader import load_scenario

    load_scenario(args.scenario)  # a bad file fails here, before the demo's heavy imports
    from scenarios.app.demo import run_demo
    from scenarios.world.situation import SituationConfig

    config = _new_store(load_scenario(args.scenario), args)
    return run_demo(args.scenario, out=sys.stdout, log=sys.stderr,
                    config=SituationConfig(kb=config))


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="bahis",
        description="Belief-aware situated human-robot dialogue: per-agent beliefs from "
        "perspective taking, divergence queries, and an HIS dialogue manager.",
    )
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def command(name: str, handler: Callable[[argparse.Namespace], int], help_text: str,
                *, scenario: bool = True, json_flag: bool = True,
                json_help: str = "print one JSON document",
                store: bool = False) -> argparse.ArgumentParser:
        sub = commands.add_parser(name, help=help_text, description=help_text)
        if scenario:
            sub.add_argument("scenario", metavar="SCENARIO",
                             help="a bundled scenario name (flat) or a path to a scenario YAML")
        if json_flag:
            sub.add_argument("--json", action="store_true", help=json_help)
        if store:
            sub.add_argument("--store", metavar="NAME",
                             help="the knowledge base's store: oxigraph (default), memory, sparql "
                             "or a registered one")
            sub.add_argument("--kb", metavar="PATH_OR_URL",
                             help="where the knowledge base lives: a directory (on-disk "
                             "Oxigraph, kept) or a SPARQL server's URL (URL/query, URL/update, "
                             "shared); default: in memory")
        sub.set_defaults(handler=handler)
        return sub

    demo = command("demo", cmd_demo, "the main job: events, divergent beliefs, dialogues",
                   scenario=False, json_flag=False, store=True)
    demo.add_argument("scenario", nargs="?", default="flat", metavar="SCENARIO")

    facts = command("facts", cmd_facts, "the facts of each agent's graph after the event script",
                    store=True)
    facts.add_argument("--agent", help="only this agent's graph (e.g. ROBOT, ALICE)")
    facts.add_argument("--no-events", action="store_true", help="before the event script")

    divergence = command("divergence", cmd_divergence,
                         "where a human's beliefs differ from the robot's, after the events",
                         store=True)
    divergence.add_argument("--agent", help="only this human")

    sparql = command("sparql", cmd_sparql, "run a SPARQL 1.1 query over the dataset", store=True)
    sparql.add_argument("query", metavar="QUERY_OR_FILE", help="a query, or a .rq/.sparql file")
    sparql.add_argument("--timeout", type=_positive_float, default=10.0, metavar="SECONDS",
                        help="stop the query after this long (default 10)")
    sparql.add_argument("--max-rows", type=_positive, default=10_000, metavar="N",
                        help="refuse a result of more rows than this (default 10000)")
    sparql.add_argument("--max-memory", type=_positive, default=1024, metavar="MB",
                        help="stop the query when it needs more memory than this (default 1024)")
    sparql.add_argument("--allow-service", action="store_true",
                        help="run SERVICE clauses (federated queries over the network, within "
                        "--timeout); refused by default")

    export = command("export", cmd_export, "write the whole dataset (every graph, provenance "
                     "included) as TriG or N-Quads", json_flag=False, store=True)
    export.add_argument("--out", required=True, metavar="FILE.trig|FILE.nq",
                        help="the file to write (atomically); its suffix gives the format")
    export.add_argument("--no-events", action="store_true", help="before the event script")

    watch = command("watch", cmd_watch, "play the event script and print every solution of a "
                    "pattern as it appears (+) or vanishes (-), in order", json_flag=False,
                    store=True)
    watch.add_argument("pattern", metavar="PATTERN",
                       help='a SPARQL basic graph pattern over one agent\'s graph, e.g. '
                       '"?x oro:isOn ?t", or "divergence"')
    watch.add_argument("--agent", help="only this agent's graph (default: every agent)")
    watch.add_argument("--json", action="store_true",
                       help='one JSON object per event: {"time", "agent", "added", "removed"}')

    validate = command("validate", cmd_validate,
                       "check an ontology or scenario file and report every problem",
                       scenario=False)
    validate.add_argument("file", metavar="FILE")

    chat = command("chat", cmd_chat, "talk to the robot (one utterance per line on stdin; "
                   "'@ID' in a line is a pointing gesture)",
                   json_help="print one JSON object per line for each system turn (turn, "
                   "text, act, summary_action, executed, ...), nothing else on stdout",
                   store=True)
    chat.add_argument("--policy", default="ba-hdc",
                      help="hdc, ba-hdc, learnt or ba-learnt (default: ba-hdc)")
    chat.add_argument("--user", help="the human who talks (default: the first one)")
    chat.add_argument("--policy-file", help="a trained policy for learnt / ba-learnt "
                      "(without one, chat trains one first: 60 dialogues)")
    chat.add_argument("--speech-in", action="append", metavar="FILE.wav|DIR",
                      help="the user's turns as recordings, one utterance per file, in order "
                      "(repeatable; a directory gives its .wav files in name order)")
    chat.add_argument("--mic", action="store_true",
                      help="the user speaks into the input device (one turn per utterance)")
    chat.add_argument("--speak", action="store_true",
                      help="say the robot's turns on the output device (espeak-ng)")
    chat.add_argument("--speak-to", metavar="DIR",
                      help="write the robot's turns as DIR/turn-NN.wav (espeak-ng)")
    chat.add_argument("--voice", default="en-us", help="espeak-ng voice of the robot "
                      "(default en-us)")

    serve = command("serve", cmd_serve, "serve the world, the knowledge base and dialogue "
                    "sessions over HTTP, with a live page (--kb DIR: kept on disk, restored "
                    "at a restart)", json_flag=False, store=True)
    serve.add_argument("--host", default="127.0.0.1",
                       help="the address to bind (default 127.0.0.1: this machine only)")
    serve.add_argument("--port", type=_port, default=8000, help="the port (default 8000)")
    serve.add_argument("--token", help="the bearer token every state-changing request needs "
                       "(default: none)")
    serve.add_argument("--no-events", action="store_true",
                       help="start before the event script (default: after it)")
    serve.add_argument("--policy-file", action="append", metavar="FILE",
                       help="a trained policy for learnt / ba-learnt sessions (with --trial: "
                       "one file per learnt policy, repeatable; a missing one is trained first)")
    serve.add_argument("--trial", action="store_true",
                       help="run trials with people: task cards, the four configurations in "
                       "a balanced hidden order, the end question (needs --log)")
    serve.add_argument("--log", metavar="DIR",
                       help="with --trial: append each trial to DIR/trials.jsonl")
    serve.add_argument("--seed", type=_seed, default=0,
                       help="with --trial: seeds the schedule and the tasks (default 0)")

    trials = command("trials", cmd_trials, "the table of trials with people from their logs",
                     scenario=False)
    trials.add_argument("directory", metavar="DIR",
                        help="the log directory of a trial server (its *.jsonl files)")

    simulate = command("simulate", cmd_simulate, "simulated dialogues with metrics")
    simulate.add_argument("--policy", required=True,
                          choices=["hdc", "ba-hdc", "learnt", "ba-learnt", "oracle", "random"])
    simulate.add_argument("--dialogues", type=_positive, default=1000)
    simulate.add_argument("--fb-ratio", type=_fraction, default=0.3,
                          help="share of false-belief tasks (default 0.3)")
    simulate.add_argument("--error-rate", type=_fraction, default=0.15,
                          help="semantic error rate of the simulated channel (default 0.15)")
    simulate.add_argument("--seed", type=int, default=0)
    simulate.add_argument("--workers", type=_positive, default=min(2, os.cpu_count() or 1),
                          help="worker processes (default: up to 2)")
    simulate.add_argument("--policy-file", help="a trained policy for learnt / ba-learnt")
    simulate.add_argument("--log", help="write every dialogue as a JSON line to this file")
    simulate.add_argument("--error-model", choices=["uniform", "asr"], default="uniform",
                          help="speech confusions at --error-rate (uniform, the default) or "
                          "as measured on bahis's recogniser (asr; --error-rate then only sets "
                          "the pointing noise)")
    simulate.add_argument("--error-model-file", metavar="FILE",
                          help="the asr error model (default: the one shipped with bahis)")
    simulate.add_argument("--asr-condition", default="all",
                          help="the asr model's noise condition: clean, snr20, snr10 or all "
                          "(pooled, the default)")
    _backend_flags(simulate)

    train = command("train", cmd_train, "learn a policy online from scratch (KTD-SARSA)")
    train.add_argument("--policy", required=True, choices=["learnt", "ba-learnt"])
    train.add_argument("--dialogues", type=_positive, default=60,
                       help="training dialogues (default 60: the study's 40 + 20)")
    train.add_argument("--seed", type=int, default=0)
    train.add_argument("--out", required=True, metavar="FILE", help="where to save the policy")

    evaluate = command("evaluate", cmd_evaluate,
                       "the experiment: train, test all configurations, table, plots, report")
    evaluate.add_argument("--seeds", type=_positive, default=5, help="training seeds (default 5)")
    evaluate.add_argument("--test-dialogues", type=_positive, default=500,
                          help="test dialogues per configuration (default 500)")
    evaluate.add_argument("--workers", type=_positive, default=min(2, os.cpu_count() or 1))
    evaluate.add_argument("--curve-dialogues", type=_positive, default=150,
                          help="length of the learning curves (default 150)")
    evaluate.add_argument("--out", metavar="DIR", help="write report.md, evaluation.json, PNGs")
    evaluate.add_argument("--repair-bonus", type=_finite, default=0.0, metavar="B",
                          help="also train the learnt configurations with this reward bonus "
                          "for a repaired false belief and report them beside the others "
                          "(default 0: not run)")
    _backend_flags(evaluate)

    sweep = command("sweep", cmd_sweep, "the configurations over seeds x error rates x user "
                    "profiles: one table and plots over all cells")
    sweep.add_argument("--seeds", type=_list(_seed, "--seeds"), default=(0, 1, 2),
                       help="comma-separated seeds (default 0,1,2)")
    sweep.add_argument("--error-rates", type=_list(_fraction, "--error-rates"),
                       default=(0.0, 0.15, 0.3, 0.45),
                       help="comma-separated semantic error rates (default 0,0.15,0.3,0.45)")
    sweep.add_argument("--profiles", type=_list(str, "--profiles"),
                       default=("terse", "verbose", "pointer", "impatient", "patient", "mixed"),
                       help="comma-separated user profiles (default: the six test users)")
    sweep.add_argument("--configs", type=_list(str, "--configs"),
                       default=("HDC", "BA-HDC", "LEARNT", "BA-LEARNT"),
                       help="comma-separated configurations: HDC, BA-HDC, LEARNT, BA-LEARNT, "
                       "ORACLE, RANDOM (default: the four of the study)")
    sweep.add_argument("--dialogues", type=_positive, default=60,
                       help="test dialogues per cell (default 60)")
    sweep.add_argument("--fb-ratio", type=_fraction, default=0.3,
                       help="share of false-belief tasks (default 0.3)")
    sweep.add_argument("--workers", type=_positive, default=min(2, os.cpu_count() or 1))
    sweep.add_argument("--out", required=True, metavar="DIR",
                       help="write sweep.md, sweep.json and sweep.png there")
    _backend_flags(sweep)

    render = command("render", cmd_render, "a PNG of the floor plan", json_flag=False,
                     store=True)
    render.add_argument("--out", required=True, metavar="FILE.png")
    render.add_argument("--agent", help="draw this human's believed positions beside the true ones")
    render.add_argument("--after-events", action="store_true", help="after the event script")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``bahis`` console script."""
    args = _parser().parse_args(argv)
    try:
        return args.handler(args)
    except BahisError as error:
        print(f"bahis: error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("bahis: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0


if __name__ == "__main__":
    sys.exit(main())
