"""The study's Table 7.2 for ``bahis demo``: one false-belief task, two dialogue managers.

Each dialogue runs on its own copy of the played scenario (a belief-aware dialogue *tells* the
user where the object is, which would remove the false belief for the next one). The user is the
agenda-based simulated user speaking words, with a perfect channel, so what differs between the
two columns is only the dialogue manager.
"""

from __future__ import annotations

import unicodedata
from dataclasses import dataclass

import numpy as np

from his import DialogueConfig, DialogueManager, make_policy
from scenarios.simulation.profiles import profile
from scenarios.simulation.tasks import Task, classify, scenario_tasks
from scenarios.simulation.user import SimulatedUser
from scenarios.simulation.utterances import UserRealiser
from scenarios.world.situation import Situation, load_scenario

DEMO_PROFILE = "patient"


@dataclass(frozen=True)
class Transcript:
    """One dialogue: the lines said, and how it ended."""

    policy: str
    lines: tuple[tuple[str, str], ...]
    executed: str | None
    success: bool


def false_belief_task(situation: Situation) -> Task | None:
    """The scenario's first task that is false-belief once the events are played."""
    for task in scenario_tasks(situation):
        observed = classify(situation.kb, task)
        if observed.kind == "fb":
            return observed
    return None


def run_transcript(scenario: str, policy: str, task_id: str, seed: int = 0) -> Transcript:
    """Play one dialogue of the scenario's task ``task_id`` with a fresh world."""
    situation = Situation(load_scenario(scenario))
    situation.play()
    task = next(classify(situation.kb, t) for t in scenario_tasks(situation) if t.id == task_id)
    manager = DialogueManager(situation.kb, situation.kb.domain, task.user, make_policy(policy),
                              DialogueConfig.for_policy(policy), step=situation.step)
    realiser = UserRealiser(manager.generator, task.user)
    user = SimulatedUser(situation.kb, task, profile(DEMO_PROFILE), np.random.default_rng(seed),
                         manager.model, realiser)
    turn = manager.start()
    lines = [("robot", turn.text)]
    while turn.executed is None and not manager.done:
        said = user.respond(turn.act)
        if said is None:
            break
        text = said.text or realiser.text(said.act, said.pointing)
        lines.append((task.user, text))
        turn = manager.respond(text, pointing=said.pointing)
        lines.append(("robot", turn.text))
    executed = None
    success = False
    if turn.executed is not None:
        command = turn.executed
        executed = f"{command.action} {command.object} to {command.to}"
        success = (command.action, command.object, command.to) == task.command
    return Transcript(policy, tuple(lines), executed, success)


def display_width(text: str) -> int:
    """Columns ``text`` takes in a terminal: wide (CJK) characters 2, combining marks 0."""
    width = 0
    for char in text:
        if unicodedata.combining(char) or unicodedata.category(char) in ("Cc", "Cf"):
            continue
        width += 2 if unicodedata.east_asian_width(char) in ("W", "F") else 1
    return width


def wrap_cell(text: str, width: int) -> list[str]:
    """``text`` as lines of at most ``width`` display columns: broken at spaces, a word longer
    than a line broken inside it; control characters (tabs, newlines) become spaces."""
    text = "".join(" " if unicodedata.category(c) == "Cc" else c for c in text)
    lines: list[str] = []
    line = ""
    for word in text.split():
        candidate = f"{line} {word}" if line else word
        if display_width(candidate) <= width:
            line = candidate
            continue
        if line:
            lines.append(line)
        line = ""
        for char in word:  # a word that fits alone starts the line; a longer one is cut
            if display_width(line + char) > width:
                lines.append(line)
                line = ""
            line += char
    if line or not lines:
        lines.append(line)
    return lines


def _pad(cell: str, width: int) -> str:
    return cell + " " * (width - display_width(cell))


def side_by_side(left: Transcript, right: Transcript, width: int = 58) -> str:
    """Two transcripts in columns, turn by turn: every cell is wrapped inside its column of
    ``width`` display columns, so however long an utterance or an id, the ``|`` separator
    stays in one column."""
    def cells(transcript: Transcript) -> list[str]:
        out = []
        for speaker, text in transcript.lines:
            out.extend(wrap_cell(f"{speaker}: {text}", width))
        verdict = "success" if transcript.success else "failure"
        turns = sum(1 for s, _ in transcript.lines if s == "robot")
        out.extend(wrap_cell(f"=> {transcript.executed or 'nothing executed'} ({verdict}, "
                             f"{turns} system turns)", width))
        return out

    a, b = cells(left), cells(right)
    header = f"{_pad(left.policy.upper()[:width], width)}  |  {right.policy.upper()}"
    rows = [header, "-" * (width + 5 + display_width(right.policy.upper()))]
    for i in range(max(len(a), len(b))):
        rows.append(f"{_pad(a[i] if i < len(a) else '', width)}  |  {b[i] if i < len(b) else ''}"
                    .rstrip())
    return "\n".join(rows)
