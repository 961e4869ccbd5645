"""The ``bahis`` command: a thin shell over the public Python API.

Every command that reports data prints human-readable text, or exactly one JSON document with
``--json`` (spec/interfaces.md). Errors a user can cause are `BahisError`s: they are printed as one
line on stderr with exit code 2, never as a traceback. Heavy libraries are imported inside the
command that needs them, so ``bahis --help`` starts fast.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from collections.abc import Callable, Sequence
from typing import Any

from ontology.errors import BahisError

EXIT_BAD_INPUT = 2


def _print_json(document: Any) -> None:
    json.dump(document, sys.stdout, indent=2, ensure_ascii=False)
    sys.stdout.write("\n")


def _situation(args: argparse.Namespace, *, play_events: bool = True):
    from scenarios.world.situation import Situation, load_scenario

    situation = Situation(load_scenario(args.scenario))
    if play_events:
        situation.play()
    return situation


def cmd_facts(args: argparse.Namespace) -> int:
    from scenarios.app.tables import facts_table, marked_facts

    situation = _situation(args, play_events=not args.no_events)
    facts = marked_facts(situation.kb, args.agent)
    if args.json:
        _print_json(facts)
    else:
        print(facts_table(facts))
    return 0


def cmd_divergence(args: argparse.Namespace) -> int:
    from scenarios.app.tables import divergence_table

    situation = _situation(args)
    divergences = situation.kb.divergences(args.agent)
    if args.json:
        _print_json([d.as_dict() for d in divergences])
    else:
        print(divergence_table(divergences))
    return 0


def cmd_sparql(args: argparse.Namespace) -> int:
    from pathlib import Path

    from scenarios.app.tables import rows_table

    query = args.query
    candidate = Path(query)
    if len(query) < 4096 and candidate.suffix in {".rq", ".sparql"}:
        if not candidate.is_file():
            raise BahisError(f"{query}: no such query file")
        query = candidate.read_text(encoding="utf-8")
    situation = _situation(args)
    result = situation.kb.sparql(query)
    if args.json:
        _print_json(result)
    elif isinstance(result, bool):
        print("yes" if result else "no")
    else:
        print(rows_table(result))
    return 0


def cmd_watch(args: argparse.Namespace) -> int:
    from scenarios.app.watch import watch

    situation = _situation(args, play_events=False)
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

    situation = _situation(args, play_events=args.after_events)
    path = render_floor_plan(situation, args.out, agent=args.agent)
    print(path)
    return 0


def cmd_chat(args: argparse.Namespace) -> int:
    from scenarios.app.chat import make_manager, run_chat

    speech = None
    if args.speech_in or args.mic or args.speak or args.speak_to:
        from scenarios.app.speech.options import ChatSpeech

        # checked before the world is built: a missing tool or device fails at once
        speech = ChatSpeech.from_options(speech_in=args.speech_in or (), mic=args.mic,
                                         speak=args.speak, speak_to=args.speak_to,
                                         voice=args.voice)
    situation = _situation(args)
    manager = make_manager(situation, args.policy, args.user, args.policy_file)
    spoken = speech.user_turns(manager) if speech else None
    interactive = sys.stdin.isatty() and not args.json and spoken is None
    run_chat(manager, spoken if spoken is not None else sys.stdin, sys.stdout,
             as_json=args.json, interactive=interactive,
             voice=speech.voice if speech else None)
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
                            config=config)
    if args.json:
        _print_json(result.as_json())
    else:
        print(study_table({args.policy.upper(): result.metrics}))
        print(f"{result.dialogues} dialogues in {result.elapsed_s:.1f} s "
              f"({result.dialogues_per_s:.0f}/s)")
    return 0


def cmd_serve(args: argparse.Namespace) -> int:
    from scenarios.app.serve.run import serve

    situation = _situation(args, play_events=not args.no_events)
    return serve(situation, host=args.host, port=args.port, token=args.token,
                 policy_file=args.policy_file, out=sys.stderr)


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
                      config=EvaluationConfig(curve_dialogues=args.curve_dialogues),
                      progress=not args.json)
    if args.json:
        _print_json(evaluation_json(result))
    else:
        print(text_summary(result))
    return 0


def cmd_demo(args: argparse.Namespace) -> int:
    from scenarios.app.demo import run_demo

    return run_demo(args.scenario, out=sys.stdout)


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="bahis",
        description="Belief-aware situated human-robot dialogue: per-agent beliefs from "
        "perspective taking, divergence queries, and an HIS dialogue manager.",
    )
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def command(name: str, handler: Callable[[argparse.Namespace], int], help_text: str,
                *, scenario: bool = True, json_flag: bool = True) -> argparse.ArgumentParser:
        sub = commands.add_parser(name, help=help_text, description=help_text)
        if scenario:
            sub.add_argument("scenario", metavar="SCENARIO",
                             help="a bundled scenario name (flat) or a path to a scenario YAML")
        if json_flag:
            sub.add_argument("--json", action="store_true", help="print one JSON document")
        sub.set_defaults(handler=handler)
        return sub

    demo = command("demo", cmd_demo, "the main job: events, divergent beliefs, dialogues",
                   scenario=False, json_flag=False)
    demo.add_argument("scenario", nargs="?", default="flat", metavar="SCENARIO")

    facts = command("facts", cmd_facts, "the facts of each agent's graph after the event script")
    facts.add_argument("--agent", help="only this agent's graph (e.g. ROBOT, ALICE)")
    facts.add_argument("--no-events", action="store_true", help="before the event script")

    divergence = command("divergence", cmd_divergence,
                         "where a human's beliefs differ from the robot's, after the events")
    divergence.add_argument("--agent", help="only this human")

    sparql = command("sparql", cmd_sparql, "run a SPARQL 1.1 query over the dataset")
    sparql.add_argument("query", metavar="QUERY_OR_FILE", help="a query, or a .rq/.sparql file")

    watch = command("watch", cmd_watch, "play the event script and print every solution of a "
                    "pattern as it appears (+) or vanishes (-), in order", json_flag=False)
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
                   "'@ID' in a line is a pointing gesture)")
    chat.add_argument("--policy", default="ba-hdc",
                      help="hdc, ba-hdc, learnt or ba-learnt (default: ba-hdc)")
    chat.add_argument("--user", help="the human who talks (default: the first one)")
    chat.add_argument("--policy-file", help="a trained policy for learnt / ba-learnt")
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
                    "sessions over HTTP, with a live page", json_flag=False)
    serve.add_argument("--host", default="127.0.0.1",
                       help="the address to bind (default 127.0.0.1: this machine only)")
    serve.add_argument("--port", type=_port, default=8000, help="the port (default 8000)")
    serve.add_argument("--token", help="the bearer token every state-changing request needs "
                       "(default: none)")
    serve.add_argument("--no-events", action="store_true",
                       help="start before the event script (default: after it)")
    serve.add_argument("--policy-file", help="a trained policy for learnt / ba-learnt sessions")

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

    render = command("render", cmd_render, "a PNG of the floor plan", json_flag=False)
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
