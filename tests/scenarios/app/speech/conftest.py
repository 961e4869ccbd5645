"""Session fixtures of the speech tests: the flat's and the kitchen's managers, a small corpus."""

from __future__ import annotations

import pytest
from speech_world import KITCHEN, manager


@pytest.fixture(scope="session")
def flat_manager():
    return manager("flat")


@pytest.fixture(scope="session")
def kitchen_manager():
    return manager(KITCHEN)


@pytest.fixture(scope="session")
def small_corpus(tmp_path_factory):
    """Four utterances in one voice and speed, clean and at 10 dB: 8 recordings in tmp."""
    import shutil

    if shutil.which("espeak-ng") is None:
        pytest.skip("espeak-ng is not installed (apt-get install espeak-ng)")
    from scenarios.app.speech.corpus import CorpusConfig, Utterance, render

    utterances = [Utterance("flat", "bring me the book on my bedside table"),
                  Utterance("flat", "ok, bring it to me"),
                  Utterance(KITCHEN, "bring me the blue cup"),
                  Utterance(KITCHEN, "yes")]
    config = CorpusConfig(voices=("en-us",), speeds=(160,), snr_db=(None, 10.0))
    return render(utterances, config, tmp_path_factory.mktemp("corpus"))
