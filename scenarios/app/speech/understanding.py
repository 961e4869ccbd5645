"""From recognised word strings to the dialogue manager's N-best list of acts.

The recogniser gives P(words | audio) over its N-best word strings; the parser gives, for each
string, P(act | words) over its readings. The act's confidence is the sum over the strings of
the product, ``P(act) = Σ_w P(w | audio) · P(act | w)``: the same act reached from two strings
adds up (NBest merges equal acts and normalises to sum 1), which is the P(o|u) the HIS belief
update expects of its N-best input.
"""

from __future__ import annotations

from typing import Protocol

from his.acts import DialogueAct, NBest
from scenarios.app.speech.recognition import Recognition


class Parses(Protocol):
    """What understanding needs of the dialogue manager's parser."""

    def parse(self, text: str, pointing: str | None = None) -> NBest: ...


def understand(parser: Parses, recognition: Recognition, pointing: str | None = None,
               max_hypotheses: int = 5) -> NBest:
    """The N-best list of user acts of one recognised utterance (at most ``max_hypotheses``,
    renormalised); the certain ``null()`` act when nothing was recognised.

    >>> from ontology import load_domain
    >>> from his.lexicon import Lexicon
    >>> from his.parser import Parser
    >>> from scenarios.app.speech.recognition import Transcript
    >>> parser = Parser(Lexicon.from_domain(load_domain("flat")))
    >>> heard = Recognition((Transcript("yes", 0.6), Transcript("yeah", 0.3),
    ...                      Transcript("no", 0.1)), 1.0, 0.1)
    >>> print(understand(parser, heard))
    affirm() 0.900 | negate() 0.100
    """
    combined: list[tuple[DialogueAct, float]] = []
    for heard in recognition.hypotheses:
        for reading in parser.parse(heard.text, pointing):
            combined.append((reading.act, heard.confidence * reading.confidence))
    return NBest(list(NBest(combined))[:max_hypotheses])


__all__ = ["Parses", "understand"]
