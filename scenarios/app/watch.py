"""``bahis watch SCENARIO PATTERN``: a subscription's events, printed as the event script plays.

The pattern is subscribed before the first event (`kb.KnowledgeBase.subscribe`, added and
removed solutions, the ones holding already as a first event at time 0), then every event of
the script is applied; each knowledge-base update that changes the pattern's solutions in an
agent's graph prints one event, in order: as text, ``t=3 ALICE + x=BROWN_BOOK t=KITCHEN_TABLE``
per solution, or with ``--json`` one JSON object per line
(``{"time": 3, "agent": "ALICE", "added": [...], "removed": [...]}``).
"""

from __future__ import annotations

import json
from typing import IO, Any

from kb.rules.subscriptions import Event


def watch(situation: Any, pattern: str, out: IO[str], agent: str | None = None,
          as_json: bool = False) -> int:
    """Subscribes ``pattern`` in ``situation``'s knowledge base, plays its events and writes
    every event to ``out``; returns how many events were printed."""
    printed = 0

    def show(event: Event) -> None:
        nonlocal printed
        printed += 1
        if as_json:
            out.write(json.dumps(event.as_dict(), ensure_ascii=False) + "\n")
        else:
            for sign, rows in (("+", event.added), ("-", event.removed)):
                for row in rows:
                    cells = " ".join(f"{k}={'-' if v is None else v}" for k, v in row.items())
                    out.write(f"t={event.step} {event.agent} {sign} {cells}\n")
        out.flush()

    kb = situation.kb
    subscription = kb.subscribe(pattern, show, agents=agent, on="both", initial=True)
    try:
        situation.play()
    finally:
        kb.unsubscribe(subscription)
    return printed
