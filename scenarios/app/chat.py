"""``bahis chat``: talk to the robot in text, interactively or with utterances piped on stdin.

One utterance per line; a line may carry a pointing gesture as ``@ID`` ("bring me that
@KITCHEN_TABLE"): an id the scenario does not know is reported (with the closest known id) and
the gesture ignored. Piped lines are shown in the text transcript as the user's turns
(``ALICE: ...``), so it reads like an interactive session; bytes that are not valid in the input
encoding become U+FFFD and the turn is answered. With ``--json`` stdout carries exactly one JSON
object per system turn (notes go to stderr). The dialogue runs on the scenario's state after
its event script, so the user's false beliefs are there to be discovered. The user's turns may
also be spoken (`scenarios.app.speech.turns.SpokenTurn`: recognised N-best lists, whose records
``--json`` prints before the system's answer), and the system's turns spoken by a ``voice``.
"""

from __future__ import annotations

import io
import json
import sys
from collections.abc import Callable, Iterable
from typing import TYPE_CHECKING, TextIO

from his import DialogueConfig, DialogueManager, SystemTurn, make_policy
from his.gesture import extract_pointing
from his.policy import policy_names
from ontology.errors import UnknownNameError, did_you_mean
from scenarios.world.situation import Situation

if TYPE_CHECKING:
    from scenarios.app.speech.turns import SpokenTurn

PROMPT = "you> "


def make_manager(situation: Situation, policy: str, user: str | None = None,
                 policy_file: str | None = None) -> DialogueManager:
    """A dialogue manager for one user of a played situation (default: the first human)."""
    user = user or situation.humans[0]
    if user not in situation.humans:
        raise UnknownNameError("user", user, situation.humans, list_known=True)
    policy = policy.strip().lower()
    if policy not in policy_names():
        raise UnknownNameError("policy", policy, policy_names(), list_known=True)
    if policy in ("learnt", "ba-learnt"):
        from scenarios.experiment.training import policy_factory

        if policy_file is None:
            print(f"chat: no --policy-file: training a {policy} policy first, with the study's "
                  "protocol (60 dialogues, seed 0); save one with 'bahis train' and pass it "
                  "with --policy-file to start at once", file=sys.stderr, flush=True)
        chosen = policy_factory(situation.scenario, policy, policy_file)()
    else:
        chosen = make_policy(policy)
    return DialogueManager(situation.kb, situation.kb.domain, user, chosen,
                           DialogueConfig.for_policy(policy), step=situation.step)


def _show(turn: SystemTurn, out: TextIO, as_json: bool) -> None:
    if as_json:
        out.write(json.dumps(turn.as_json(), ensure_ascii=False) + "\n")
    else:
        line = f"robot> {turn.text}"
        if turn.executed:
            command = turn.executed
            line += f"   [executes {command.action} {command.object} to {command.to}]"
        out.write(line + "\n")
    out.flush()


def _heard(spoken: SpokenTurn, out: TextIO, as_json: bool) -> None:
    if as_json:
        out.write(json.dumps(spoken.record, ensure_ascii=False) + "\n")
    else:
        out.write(f"you (heard)> {spoken.text}\n")


def tolerant_input(stream: TextIO) -> TextIO:
    """``stream`` with undecodable bytes read as U+FFFD instead of raising
    ``UnicodeDecodeError`` (a text stream that cannot be reconfigured is returned as is)."""
    reconfigure = getattr(stream, "reconfigure", None)
    if reconfigure is not None:
        try:
            reconfigure(errors="replace")
        except (io.UnsupportedOperation, ValueError):  # already detached or closed
            pass
    return stream


def unknown_pointing(manager: DialogueManager, line: str) -> list[str]:
    """One note per ``@ID`` of ``line`` that names no individual the robot knows."""
    known = manager.parser.lexicon
    notes = []
    for target in extract_pointing(line)[1]:
        if known.individual(target) is None:
            note = f"note: unknown pointing target @{target}"
            suggestion = did_you_mean(target, known.things)
            if suggestion:
                note += f" (did you mean @{suggestion}?)"
            notes.append(note + ": the gesture is ignored")
    return notes


def run_chat(manager: DialogueManager, lines: Iterable[str | SpokenTurn], out: TextIO, *,
             as_json: bool = False, interactive: bool = False,
             voice: Callable[[SystemTurn], None] | None = None,
             echo: bool = False, notes: TextIO | None = None) -> list[SystemTurn]:
    """Play a dialogue: the greeting, then one system turn per input line or spoken turn,
    until it ends; ``voice`` speaks each system turn.

    Args:
        echo: show each typed line as the user's turn (``ALICE: ...``) in the text transcript,
            for lines that were piped rather than typed at the prompt.
        notes: where notes about the input go (an unknown pointing target); default ``out`` in
            text mode, nowhere with ``as_json`` (stdout holds only the turns' objects).
    """
    if notes is None and not as_json:
        notes = out
    turns = [manager.start()]
    _show(turns[-1], out, as_json)
    if voice is not None:
        voice(turns[-1])
    if interactive:
        out.write(PROMPT)
        out.flush()
    for line in lines:
        if manager.done:
            break
        if isinstance(line, str):
            text = line.rstrip("\r\n")
            if echo and not as_json:
                out.write(f"{manager.user}: {text}\n")
            if notes is not None:
                for note in unknown_pointing(manager, text):
                    notes.write(note + "\n")
            turns.append(manager.respond(text))
        else:
            _heard(line, out, as_json)
            turns.append(manager.respond(line.nbest))
        _show(turns[-1], out, as_json)
        if voice is not None:
            voice(turns[-1])
        if interactive and not manager.done:
            out.write(PROMPT)
            out.flush()
    return turns
