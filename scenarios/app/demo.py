"""``bahis demo``: the main job, in the order a newcomer wants to see it.

1. The scenario's event script, one line per event, with what each human perceived.
2. Where each agent believes the movable objects are (isOn / isIn), side by side.
3. The divergent beliefs, from the SPARQL divergence query.
4. One false-belief task, belief-aware and non-aware dialogues side by side.
5. HDC vs BA-HDC on simulated dialogues, and a short evaluation of the four configurations.

The long stages (building the world, the dialogues, the simulations, the evaluation) announce
themselves on stderr as they start and say how long they took, so a person watching knows what
is running; stdout holds only the report.
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from typing import TextIO

from ontology import Kind
from scenarios.app.demo_dialogue import false_belief_task, run_transcript, side_by_side
from scenarios.app.tables import divergence_table, table
from scenarios.experiment.report import text_summary
from scenarios.experiment.run import quick_evaluation
from scenarios.simulation.metrics import study_table
from scenarios.simulation.runner import compare
from scenarios.world.situation import Situation, SituationConfig, load_scenario

LOCATION_RELATIONS = ("isOn", "isIn")
DEMO_DIALOGUES = 200
QUICK_EVALUATION_S = 90.0


def _heading(out: TextIO, text: str) -> None:
    out.write(f"\n{text}\n{'=' * len(text)}\n")


def locations_table(situation: Situation) -> str:
    """Where every agent believes each movable object is ("?" when a human holds no belief)."""
    kb = situation.kb
    agents = [situation.robot, *situation.humans]
    known_by = {human: kb.known_subjects(human) for human in situation.humans}
    rows = []
    for obj in kb.individuals(Kind.MOVABLE):
        row = [obj]
        for agent in agents:
            facts = kb.facts_about(agent, obj)
            where = [f"{rel} {value}" for rel, value in facts if rel in LOCATION_RELATIONS]
            known = agent == situation.robot or obj in known_by[agent]
            row.append(", ".join(where) if where else ("(withdrawn)" if known else "?"))
        rows.append(row)
    return table(["object", *agents], rows)


@contextmanager
def stage(log: TextIO | None, what: str) -> Iterator[None]:
    """``demo: WHAT ...`` on ``log`` when the stage starts, ``demo: WHAT: done in N s`` when it
    ends (nothing when ``log`` is None)."""
    if log is None:
        yield
        return
    log.write(f"demo: {what} ...\n")
    log.flush()
    start = time.monotonic()
    yield
    log.write(f"demo: {what}: done in {time.monotonic() - start:.1f} s\n")
    log.flush()


def run_demo(scenario: str = "flat", out: TextIO | None = None,
             log: TextIO | None = None, config: SituationConfig | None = None) -> int:
    """Play the scenario and print the belief state; returns the exit code.

    Args:
        scenario: a bundled name or a scenario file.
        out: where the report goes (default stdout).
        log: where the stage lines go (`stage`); None: none. Progress bars of the simulations
            are shown there too when it is a terminal.
        config: the store of the played world's knowledge base (``bahis demo --kb``: kept
            there for inspection); the transcripts and simulated dialogues run on their own
            worlds.
    """
    out = out or sys.stdout
    bars = bool(log is not None and getattr(log, "isatty", lambda: False)())
    with stage(log, f"loading {scenario} and building the world"):
        situation = Situation(load_scenario(scenario), config)
    try:
        return _demo(scenario, situation, out, log, bars)
    finally:
        situation.kb.close()


def _demo(scenario: str, situation: Situation, out: TextIO, log: TextIO | None,
          bars: bool) -> int:
    _heading(out, f"Scenario {situation.scenario.name!r}: events")
    for event in situation.scenario.events:
        report = situation.apply(event)
        out.write(f"{situation.step:>3}. {event.summary()}\n")
        for human in situation.humans:
            seen, lost = report.perceived.get(human, ()), report.withdrawn.get(human, ())
            if seen:
                out.write(f"       {human} perceives {', '.join(seen)}\n")
            if lost:
                out.write(f"       {human} no longer knows where {', '.join(lost)} is\n")
    _heading(out, "Where each agent believes the objects are")
    out.write(locations_table(situation) + "\n")
    _heading(out, "Divergent beliefs (SPARQL across the robot's and each human's graph)")
    out.write(divergence_table(situation.kb.divergences()) + "\n")

    task = false_belief_task(situation)
    if task is None:
        out.write("\n(no false-belief task in this scenario: no dialogue to compare)\n")
        return 0
    _heading(out, f"One false-belief task ({task.id}): belief-aware vs non-aware dialogue")
    with stage(log, "playing the task's dialogue with each policy"):
        aware = run_transcript(scenario, "ba-hdc", task.id)
        unaware = run_transcript(scenario, "hdc", task.id)
    out.write(side_by_side(aware, unaware) + "\n")

    _heading(out, f"HDC vs BA-HDC on {DEMO_DIALOGUES} simulated dialogues "
                  f"(30% false-belief tasks, error rate 0.15, seed 0)")
    out.flush()
    with stage(log, f"simulating {DEMO_DIALOGUES} dialogues with each of HDC and BA-HDC"):
        results = compare(scenario, ("hdc", "ba-hdc"), dialogues=DEMO_DIALOGUES, seed=0,
                          workers=min(2, os.cpu_count() or 1), progress=bars)
    out.write(study_table({name.upper(): r.metrics for name, r in results.items()}) + "\n")
    out.write("R = average reward (-1 per system turn, +20 for the right command), len = system "
              "turns, succ = success rate; 95% confidence intervals below each row.\n")

    _heading(out, "A short evaluation of the four configurations (learnt ones trained from "
                  "scratch; `bahis evaluate` runs the full protocol)")
    out.flush()
    with stage(log, f"training and evaluating the four configurations (a budget of about "
                    f"{QUICK_EVALUATION_S:.0f} s of dialogues)"):
        evaluation = quick_evaluation(scenario, QUICK_EVALUATION_S, progress=bars)
    out.write(text_summary(evaluation) + "\n")
    return 0
