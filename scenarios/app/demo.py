"""``bahis demo``: the main job, in the order a newcomer wants to see it.

1. The scenario's event script, one line per event, with what each human perceived.
2. Where each agent believes the movable objects are (isOn / isIn), side by side.
3. The divergent beliefs, from the SPARQL divergence query.
Later sections (dialogues, evaluation) are added by `scenarios.demo_sections` as they exist.
"""

from __future__ import annotations

import os
import sys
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


def run_demo(scenario: str = "flat", out: TextIO | None = None,
             config: SituationConfig | None = None) -> int:
    """Play the scenario and print the belief state; returns the exit code.

    ``config`` holds the store of the played world's knowledge base (``bahis demo --kb``: kept
    there for inspection); the transcripts and simulated dialogues run on their own worlds.
    """
    out = out or sys.stdout
    situation = Situation(load_scenario(scenario), config)
    try:
        return _demo(scenario, situation, out)
    finally:
        situation.kb.close()


def _demo(scenario: str, situation: Situation, out: TextIO) -> int:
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
    aware = run_transcript(scenario, "ba-hdc", task.id)
    unaware = run_transcript(scenario, "hdc", task.id)
    out.write(side_by_side(aware, unaware) + "\n")

    _heading(out, f"HDC vs BA-HDC on {DEMO_DIALOGUES} simulated dialogues "
                  f"(30% false-belief tasks, error rate 0.15, seed 0)")
    results = compare(scenario, ("hdc", "ba-hdc"), dialogues=DEMO_DIALOGUES, seed=0,
                      workers=min(2, os.cpu_count() or 1))
    out.write(study_table({name.upper(): r.metrics for name, r in results.items()}) + "\n")
    out.write("R = average reward (-1 per system turn, +20 for the right command), len = system "
              "turns, succ = success rate; 95% confidence intervals below each row.\n")

    _heading(out, "A short evaluation of the four configurations (learnt ones trained from "
                  "scratch; `bahis evaluate` runs the full protocol)")
    out.flush()
    out.write(text_summary(quick_evaluation(scenario, QUICK_EVALUATION_S, progress=False)) + "\n")
    return 0
