"""Recognised word strings -> one N-best list of acts, confidences combined."""

from __future__ import annotations

import pytest

from his.acts import DialogueAct
from scenarios.app.speech.recognition import Recognition, Transcript, confidences
from scenarios.app.speech.understanding import understand


def heard(*pairs: tuple[str, float]) -> Recognition:
    return Recognition(tuple(Transcript(t, c) for t, c in pairs), 1.0, 0.1)


def test_the_same_act_from_two_word_strings_adds_up(flat_manager):
    nbest = understand(flat_manager.parser, heard(("yes", 0.5), ("ok", 0.3), ("no", 0.2)))
    assert nbest.best == DialogueAct("affirm")
    assert nbest[0].confidence == pytest.approx(0.8)
    assert sum(h.confidence for h in nbest) == pytest.approx(1.0)


def test_each_string_is_weighted_by_the_parsers_readings(flat_manager):
    parser = flat_manager.parser
    text = "bring me the book on my bedside table"
    alone = parser.parse(text)
    nbest = understand(parser, heard((text, 0.9), ("bring me the ball", 0.1)), max_hypotheses=50)
    combined = {h.act: h.confidence for h in nbest}
    for reading in alone:  # no reading of "the ball" names the book: nothing else adds up
        assert combined[reading.act] == pytest.approx(0.9 * reading.confidence, rel=1e-6)


def test_nothing_recognised_is_the_certain_null_act(flat_manager):
    nbest = understand(flat_manager.parser, heard())
    assert nbest.best == DialogueAct.null() and nbest[0].confidence == 1.0


def test_the_list_is_cut_to_max_hypotheses_and_renormalised(flat_manager):
    strings = [("yes", 0.3), ("no", 0.25), ("hello", 0.2), ("goodbye", 0.15), ("bring me the ball",
                                                                             0.1)]
    nbest = understand(flat_manager.parser, heard(*strings), max_hypotheses=2)
    assert len(nbest) == 2 and sum(h.confidence for h in nbest) == pytest.approx(1.0)


def test_path_scores_become_normalised_confidences():
    found = confidences({"a": -1.0, "b": -1.01, "c": float("-inf")}, 100.0)
    assert [t.text for t in found] == ["a", "b"]
    assert sum(t.confidence for t in found) == pytest.approx(1.0)
    assert found[0].confidence > found[1].confidence
    assert confidences({"only": float("-inf")}, 100.0)[0].confidence == 1.0
    assert confidences({}, 100.0) == ()
