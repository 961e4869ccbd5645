"""``bahis chat``'s speech options, checked before the world is built.

``--speech-in FILE.wav|DIR`` (repeatable) and ``--mic`` give the user's turns, ``--speak`` and
``--speak-to DIR`` the robot's voice. Every tool and device they need is checked first, so a
missing recogniser, synthesiser or device is a one-line error before anything else runs.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

from his.manager import DialogueManager
from scenarios.app.speech.devices import AudioDevices
from scenarios.app.speech.errors import SpeechError
from scenarios.app.speech.recognition import pocketsphinx
from scenarios.app.speech.synthesis import SynthesisConfig, Synthesiser
from scenarios.app.speech.turns import Listener, SpokenTurn, Voice, wav_files


@dataclass(frozen=True)
class ChatSpeech:
    """Where a chat's spoken turns come from and go to.

    Attributes:
        recordings: the user's turns as WAV files (empty: typed, or the microphone).
        mic: the user speaks into the input device.
        voice: speaks the robot's turns (None: silent).
        devices: the machine's sound devices.
    """

    recordings: tuple[Path, ...]
    mic: bool
    voice: Voice | None
    devices: AudioDevices

    @classmethod
    def from_options(cls, speech_in: Sequence[str] = (), mic: bool = False, speak: bool = False,
                     speak_to: str | None = None, voice: str = "en-us",
                     devices: AudioDevices | None = None) -> ChatSpeech:
        """Check the options and what they need.

        Raises:
            SpeechError: both --speech-in and --mic, or a recording that does not exist.
            SpeechUnavailable: pocketsphinx or espeak-ng missing, or no input / output device.
        """
        devices = devices or AudioDevices.detect()
        if speech_in and mic:
            raise SpeechError("--speech-in and --mic both give the user's turns: choose one")
        recordings = tuple(wav_files(speech_in)) if speech_in else ()
        if mic:
            devices.require_input()
        if recordings or mic:
            pocketsphinx()
        spoken = None
        if speak or speak_to:
            out_dir = Path(speak_to) if speak_to else None
            spoken = Voice(Synthesiser(SynthesisConfig(voice=voice)), out_dir, speak, devices)
        return cls(recordings, mic, spoken, devices)

    def user_turns(self, manager: DialogueManager) -> Iterator[SpokenTurn] | None:
        """The user's spoken turns for this manager's domain (None: she types)."""
        if self.recordings:
            return Listener(manager).files(self.recordings)
        if self.mic:
            from scenarios.app.speech.microphone import listen

            return Listener(manager).live(listen(self.devices))
        return None


__all__ = ["ChatSpeech"]
