"""Recognition: pronunciations from the shipped dictionary, the ontology model, the N-best list."""

from __future__ import annotations

import numpy as np
import pytest
from speech_world import needs_pocketsphinx, needs_speech

from scenarios.app.speech.audio import Audio
from scenarios.app.speech.errors import SpeechError
from scenarios.app.speech.language import DomainLanguage
from scenarios.app.speech.recognition import Recogniser, RecognitionConfig, pronunciations


def test_missing_words_get_an_apostrophe_or_are_split_into_two(tmp_path):
    dictionary = tmp_path / "d.dict"
    dictionary.write_text("don't D OW N T\nwork W ER K\ntop T AA P\nbook B UH K\n"
                          "book(2) B UW K\n")
    found, missing = pronunciations(["dont", "worktop", "book", "zzxq"], dictionary)
    assert found == {"dont": ("D OW N T",), "worktop": ("W ER K T AA P",),
                     "book": ("B UH K", "B UW K")}
    assert missing == ("zzxq",)


def test_bad_configs_are_refused():
    with pytest.raises(KeyError, match="did you mean ontology"):
        RecognitionConfig(language_model="ontolgy")
    with pytest.raises(SpeechError, match="max_nbest"):
        RecognitionConfig(max_nbest=0)


@needs_pocketsphinx
def test_the_ontology_model_needs_the_domains_language():
    with pytest.raises(SpeechError, match="needs the domain's language"):
        Recogniser(None)


@needs_pocketsphinx
def test_the_kitchen_recogniser_knows_its_words(kitchen_manager):
    recogniser = Recogniser(DomainLanguage.of(kitchen_manager))
    assert "worktop" not in recogniser.unpronounceable  # work + top
    silence = recogniser.recognise(Audio(np.zeros(8000, np.int16), 16000))
    assert silence.audio_s == pytest.approx(0.5)
    assert all(0.0 <= t.confidence <= 1.0 for t in silence.hypotheses)


@needs_speech[0]
@needs_speech[1]
def test_the_study_request_is_recognised_exactly_with_confidences(flat_manager):
    from scenarios.app.speech.synthesis import Synthesiser

    audio = Synthesiser().audio("bring me the book on my bedside table")
    result = Recogniser(DomainLanguage.of(flat_manager)).recognise(audio)
    assert result.best == "bring me the book on my bedside table"
    assert 1 < len(result.hypotheses) <= 5
    assert sum(t.confidence for t in result.hypotheses) == pytest.approx(1.0)
