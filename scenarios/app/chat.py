"""``bahis chat``: talk to the robot in text, interactively or with utterances piped on stdin.

One utterance per line; a line may carry a pointing gesture as ``@ID`` ("bring me that
@KITCHEN_TABLE"). The dialogue runs on the scenario's state after its event script, so the
user's false beliefs are there to be discovered.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from typing import TextIO

from his import DialogueConfig, DialogueManager, SystemTurn, make_policy
from ontology.errors import UnknownNameError
from scenarios.world.situation import Situation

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


def run_chat(manager: DialogueManager, lines: Iterable[str], out: TextIO, *,
             as_json: bool = False, interactive: bool = False) -> list[SystemTurn]:
    """Play a dialogue: the greeting, then one system turn per input line, until it ends."""
    turns = [manager.start()]
    _show(turns[-1], out, as_json)
    if interactive:
        out.write(PROMPT)
        out.flush()
    for line in lines:
        if manager.done:
            break
        turns.append(manager.respond(line.rstrip("\n")))
        _show(turns[-1], out, as_json)
        if interactive and not manager.done:
            out.write(PROMPT)
            out.flush()
    return turns
