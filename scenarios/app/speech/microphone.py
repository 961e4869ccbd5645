"""Utterances from the microphone: a live stream cut at the pauses by pocketsphinx's endpointer.

The stream is read with sounddevice (PortAudio) at the recogniser's 16 kHz; pocketsphinx's
`Endpointer` (voice activity detection over a 0.3 s window) says where speech starts and ends,
and every stretch of speech becomes one `Audio`. `utterances` works on any stream of frames, so
the cutting is tested on a synthesised one; only `listen` needs a device.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from typing import Protocol

import numpy as np

from scenarios.app.speech.audio import Audio
from scenarios.app.speech.devices import AudioDevices
from scenarios.app.speech.errors import SpeechUnavailable
from scenarios.app.speech.recognition import SAMPLE_RATE, pocketsphinx


class Endpoints(Protocol):
    """What `utterances` needs of pocketsphinx's `Endpointer`."""

    @property
    def in_speech(self) -> bool: ...

    def process(self, frame: bytes) -> bytes | None: ...


def utterances(frames: Iterable[bytes], endpointer: Endpoints, rate: int = SAMPLE_RATE
               ) -> Iterator[Audio]:
    """The speech segments of a stream of frames (each exactly the endpointer's frame size)."""
    pieces: list[bytes] = []
    for frame in frames:
        speech = endpointer.process(frame)
        if speech is None:
            continue
        pieces.append(speech)
        if not endpointer.in_speech:
            yield Audio(np.frombuffer(b"".join(pieces), "<i2").copy(), rate)
            pieces = []
    if pieces:
        yield Audio(np.frombuffer(b"".join(pieces), "<i2").copy(), rate)


def listen(devices: AudioDevices | None = None) -> Iterator[Audio]:
    """Utterances from the default input device, until the stream ends or Ctrl-C.

    Raises:
        SpeechUnavailable: no input device, or PortAudio (sounddevice's library) is missing.
    """
    (devices or AudioDevices.detect()).require_input()
    endpointer = pocketsphinx().Endpointer(sample_rate=SAMPLE_RATE)
    try:
        import sounddevice
    except (ImportError, OSError):
        raise SpeechUnavailable("recording needs PortAudio: apt-get install libportaudio2 "
                                "(and pip install sounddevice)") from None
    size = endpointer.frame_bytes // 2
    with sounddevice.RawInputStream(samplerate=endpointer.sample_rate, blocksize=size,
                                    dtype="int16", channels=1) as stream:
        def frames() -> Iterator[bytes]:
            while True:
                data, _ = stream.read(size)
                yield bytes(data)

        yield from utterances(frames(), endpointer, int(endpointer.sample_rate))


__all__ = ["Endpoints", "listen", "utterances"]
