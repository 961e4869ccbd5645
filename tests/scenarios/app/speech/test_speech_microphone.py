"""A live stream is cut into utterances at the pauses; missing tools fail on use, in one line."""

from __future__ import annotations

import numpy as np
import pytest
from speech_world import needs_speech

from scenarios.app.speech import synthesis
from scenarios.app.speech.errors import SpeechUnavailable
from scenarios.app.speech.microphone import utterances


class FakeEndpointer:
    """Speech wherever a frame is not all zeros; the frame that ends speech is still handed
    back (as pocketsphinx's endpointer hands back the trailing frames of a segment)."""

    def __init__(self) -> None:
        self.in_speech = False

    def process(self, frame: bytes) -> bytes | None:
        was, self.in_speech = self.in_speech, any(frame)
        return frame if self.in_speech or was else None


def test_each_stretch_of_speech_is_one_utterance():
    silent, loud = bytes(4), b"\x10\x00" * 2
    stream = [silent, loud, loud, silent, silent, loud, silent]
    found = list(utterances(stream, FakeEndpointer(), rate=16000))
    assert [len(u.samples) for u in found] == [6, 4]  # samples, the closing silence included


@needs_speech[0]
@needs_speech[1]
def test_pocketsphinx_endpointer_finds_two_spoken_utterances():
    from pocketsphinx import Endpointer

    from scenarios.app.speech.audio import resample
    from scenarios.app.speech.synthesis import Synthesiser

    speaker = Synthesiser()
    one, two = (resample(speaker.audio(t), 16000).samples for t in ("yes", "bring me the ball"))
    pause = np.zeros(16000, np.int16)
    rng = np.random.default_rng(0)
    signal = np.concatenate([pause, one, pause, two, pause]).astype(float)
    signal = (signal + rng.normal(0, 30, len(signal))).astype(np.int16).tobytes()
    ends = Endpointer(sample_rate=16000)
    size = ends.frame_bytes
    frames = [signal[i:i + size] for i in range(0, len(signal) - size + 1, size)]
    assert len(list(utterances(frames, ends))) == 2


def test_no_espeak_is_a_clear_error_on_use(monkeypatch):
    monkeypatch.setattr(synthesis.shutil, "which", lambda name: None)
    with pytest.raises(SpeechUnavailable, match="needs espeak-ng: apt-get install espeak-ng"):
        synthesis.Synthesiser()
