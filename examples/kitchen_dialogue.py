"""Plug a new ontology into the dialogue manager with no code change.

The kitchen domain (ontology/data/kitchen.ttl: cups, plates, a ``hasMaterial`` attribute, counters
and cupboards) and a small scenario of its own (examples/kitchen.yaml) go through exactly the code
the flat uses: its words become the parser's lexicon, its attributes become slots, and ALICE's
false belief about the glass cup (it was put in the cupboard while she was in the hall) is found
by the same SPARQL divergence query.

    python examples/kitchen_dialogue.py
"""

from __future__ import annotations

from pathlib import Path

from his import DialogueConfig, DialogueManager, make_policy
from scenarios import load_scenario
from scenarios.world.situation import Situation

SCENARIO = Path(__file__).with_name("kitchen.yaml")
UTTERANCES = ("bring me the glass cup from the counter", "ok, bring it to me")


def main() -> None:
    situation = Situation(load_scenario(SCENARIO))
    situation.play()
    kb = situation.kb
    print("ALICE's divergent beliefs:", [d.as_dict() for d in kb.divergences("ALICE")])
    for policy in ("hdc", "ba-hdc"):
        fresh = Situation(load_scenario(SCENARIO))
        fresh.play()
        manager = DialogueManager(fresh.kb, fresh.kb.domain, "ALICE", make_policy(policy),
                                  DialogueConfig.for_policy(policy), step=fresh.step)
        print(f"\n--- {policy.upper()} ---")
        print("robot:", manager.start().text)
        for utterance in UTTERANCES:
            if manager.done:
                break
            print("ALICE:", utterance)
            turn = manager.respond(utterance)
            print("robot:", turn.text, f"[{turn.summary_action}]")
            if turn.executed:
                print("       executes", turn.executed.as_dict())


if __name__ == "__main__":
    main()
