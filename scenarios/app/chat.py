"""``bahis chat``: talk to the robot in text, interactively or with utterances piped on stdin.

One utterance per line; a line may carry a pointing gesture as ``@ID`` ("bring me that
@KITCHEN_TABLE"). The dialogue runs on the scenario's state after its event script, so the
user's false beliefs are there to be discovered. The user's turns may also be spoken
(`scenarios.app.speech.turns.SpokenTurn`: recognised N-best lists, whose records ``--json``
prints before the system's answer), and the system's turns spoken by a ``voice``.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterable
from typing import TYPE_CHECKING, TextIO

from his import DialogueConfig, DialogueManager, SystemTurn, make_policy
from ontology.errors import UnknownNameError
from scenarios.world.situation import Situation

if TYPE_CHECKING:
    from scenarios.app.speech.turns import SpokenTurn

PROMPT = "you> "


def make_manager(situation: Situation, policy: str, user: str | None = None,
                 policy_file: str | None = None) -> DialogueManager:
    """A dialogue manager for one user of a played situation (default: the first human)."""
    user = user or situation.humans[0]
    if user not in situation.humans:
        raise UnknownNameError("user", user, situation.humans)
    if policy in ("learnt", "ba-learnt"):
        from scenarios.experiment.training import policy_factory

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


def run_chat(manager: DialogueManager, lines: Iterable[str | SpokenTurn], out: TextIO, *,
             as_json: bool = False, interactive: bool = False,
             voice: Callable[[SystemTurn], None] | None = None) -> list[SystemTurn]:
    """Play a dialogue: the greeting, then one system turn per input line or spoken turn,
    until it ends; ``voice`` speaks each system turn."""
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
            turns.append(manager.respond(line.rstrip("\n")))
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
