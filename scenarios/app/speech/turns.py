"""Spoken turns for ``bahis chat``: recordings in as N-best lists of acts, system turns out loud.

`Listener` recognises one recording per user turn with the domain's recogniser and understands
it with the manager's parser (`scenarios.app.speech.understanding`); the `SpokenTurn` it returns
carries the N-best list the manager receives and the record ``chat --json`` prints for the
user's turn: the recording, the recognised word strings and the acts, each with its confidence.
`Voice` speaks the system's turns on the output device and/or into numbered WAV files.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

from his.acts import NBest
from his.manager import DialogueManager, SystemTurn
from scenarios.app.speech.audio import Audio, read_wav
from scenarios.app.speech.devices import AudioDevices
from scenarios.app.speech.errors import SpeechError
from scenarios.app.speech.language import DomainLanguage
from scenarios.app.speech.recognition import Recogniser, Recognition, RecognitionConfig
from scenarios.app.speech.synthesis import Synthesiser
from scenarios.app.speech.understanding import understand


@dataclass(frozen=True)
class SpokenTurn:
    """One user turn heard.

    Attributes:
        source: where the recording came from (a file, ``microphone``).
        text: the best recognised word string.
        nbest: the N-best list of acts for the dialogue manager.
        record: the user turn of ``chat --json``.
    """

    source: str
    text: str
    nbest: NBest
    record: dict[str, object]


class Listener:
    """The recogniser of one dialogue manager's domain.

    Args:
        manager: the dialogue manager (its domain's words, its parser).
        config: the recogniser's parameters.
        recogniser: one already built for this manager's language (the same user in the same
            world: managers may share it); None: built here, with ``config``.
    """

    def __init__(self, manager: DialogueManager, config: RecognitionConfig | None = None,
                 recogniser: Recogniser | None = None) -> None:
        self.parser = manager.parser
        self.recogniser = recogniser or Recogniser(DomainLanguage.of(manager), config)

    def hear(self, audio: Audio, source: str, pointing: str | None = None) -> SpokenTurn:
        """One recording as a user turn (``pointing``: the individual she points at)."""
        return self.understood(self.recogniser.recognise(audio), source, pointing)

    def understood(self, recognition: Recognition, source: str,
                   pointing: str | None = None) -> SpokenTurn:
        """A recording already recognised as a user turn: each word string parsed (with the
        pointing gesture), the readings combined into the N-best list of acts.

        `hear` is `Recogniser.recognise` then this; a caller that holds a lock around the
        dialogue manager recognises outside it and understands inside.
        """
        nbest = understand(self.parser, recognition, pointing,
                           max_hypotheses=self.recogniser.config.max_nbest)
        record: dict[str, object] = {
            "audio": source,
            "words": [t.as_json() for t in recognition.hypotheses],
            "nbest": [{"act": str(h.act), "confidence": round(h.confidence, 4)} for h in nbest],
            "rtf": round(recognition.rtf, 4),
        }
        return SpokenTurn(source, recognition.best, nbest, {"user": record})

    def files(self, paths: Iterable[Path]) -> Iterator[SpokenTurn]:
        """One user turn per WAV file, in order."""
        for path in paths:
            yield self.hear(read_wav(path), str(path))

    def live(self, recordings: Iterable[Audio]) -> Iterator[SpokenTurn]:
        """One user turn per utterance of a live stream."""
        for audio in recordings:
            yield self.hear(audio, "microphone")


def wav_files(sources: Sequence[str | Path]) -> list[Path]:
    """The recordings named: files as given, directories as their ``*.wav`` files in name
    order.

    Raises:
        SpeechError: a source does not exist or a directory holds no WAV file.
    """
    found: list[Path] = []
    for source in sources:
        path = Path(source)
        if path.is_dir():
            inside = sorted(p for p in path.iterdir() if p.suffix.lower() == ".wav")
            if not inside:
                raise SpeechError(f"{path}: no .wav file in this directory")
            found += inside
        elif path.is_file():
            found.append(path)
        else:
            raise SpeechError(f"{path}: no such recording (expected a .wav file or a "
                              f"directory of them)")
    return found


class Voice:
    """Speaks system turns.

    Args:
        synthesiser: espeak-ng with its voice.
        out_dir: write ``turn-NN.wav`` files there (None: not written).
        device: also play them on the output device.
        devices: the machine's devices (detected when None).

    Raises:
        SpeechUnavailable: ``device`` but no output device.
    """

    def __init__(self, synthesiser: Synthesiser, out_dir: Path | None = None,
                 device: bool = False, devices: AudioDevices | None = None) -> None:
        self.synthesiser = synthesiser
        self.out_dir = out_dir
        self.device = device
        self._devices = devices or AudioDevices.detect()
        if device:
            self._devices.require_output()

    def __call__(self, turn: SystemTurn) -> None:
        if self.out_dir is not None:
            self.synthesiser.to_wav(turn.text, self.out_dir / f"turn-{turn.turn:02d}.wav")
        if self.device:
            self.synthesiser.speak(turn.text, self._devices)


__all__ = ["Listener", "SpokenTurn", "Voice", "wav_files"]
