"""Speech synthesis with espeak-ng: the system's turns spoken, to a device or to WAV files.

espeak-ng is a command-line program (Debian's ``espeak-ng`` package), run once per sentence:
``--stdout`` gives the WAV bytes (read with `scenarios.app.speech.audio.wav_audio`), no output
option plays to the default device. A missing program or an unknown voice is a one-line
`SpeechUnavailable` / `SpeechError`.
"""

from __future__ import annotations

import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

from scenarios.app.speech.audio import Audio, wav_audio, write_wav
from scenarios.app.speech.devices import AudioDevices
from scenarios.app.speech.errors import SpeechError, SpeechUnavailable

PROGRAM = "espeak-ng"


@dataclass(frozen=True)
class SynthesisConfig:
    """How the robot (or a simulated speaker) sounds.

    Attributes:
        voice: an espeak-ng voice (``espeak-ng --voices=en`` lists them; ``+f3`` and the like
            select a variant, e.g. ``en-us+f3``).
        speed: words per minute.
    """

    voice: str = "en-us"
    speed: int = 160

    def __post_init__(self) -> None:
        if not isinstance(self.speed, int) or not 80 <= self.speed <= 450:
            raise SpeechError(f"SynthesisConfig.speed must be 80..450 words per minute, got "
                              f"{self.speed!r}")
        if not self.voice or any(c.isspace() for c in self.voice):
            raise SpeechError(f"SynthesisConfig.voice must be a voice name, got {self.voice!r}")


class Synthesiser:
    """espeak-ng with one voice and speed.

    Raises:
        SpeechUnavailable: espeak-ng is not installed.
    """

    def __init__(self, config: SynthesisConfig | None = None) -> None:
        self.config = config or SynthesisConfig()
        program = shutil.which(PROGRAM)
        if program is None:
            raise SpeechUnavailable("speech synthesis needs espeak-ng: apt-get install espeak-ng")
        self._program = program

    def audio(self, text: str) -> Audio:
        """The spoken text as a recording (espeak-ng's rate, 22.05 kHz)."""
        return wav_audio(self._run(text, "--stdout"), f"{PROGRAM} output")

    def to_wav(self, text: str, path: str | Path) -> Path:
        """Speak the text into a WAV file (written atomically)."""
        return write_wav(path, self.audio(text))

    def speak(self, text: str, devices: AudioDevices | None = None) -> None:
        """Speak the text on the default output device.

        Raises:
            SpeechUnavailable: the machine has no output device.
        """
        (devices or AudioDevices.detect()).require_output()
        self._run(text)

    def _run(self, text: str, *options: str) -> bytes:
        command = [self._program, "-v", self.config.voice, "-s", str(self.config.speed),
                   *options, "--", text]
        try:
            done = subprocess.run(command, capture_output=True, check=False, timeout=60)
        except (OSError, subprocess.TimeoutExpired) as error:
            raise SpeechError(f"{PROGRAM} did not run: {error}") from None
        if done.returncode != 0:
            message = done.stderr.decode("utf-8", "replace").strip().splitlines()
            raise SpeechError(f"{PROGRAM} -v {self.config.voice}: "
                              f"{message[-1] if message else f'exit code {done.returncode}'}")
        return done.stdout


__all__ = ["PROGRAM", "SynthesisConfig", "Synthesiser"]
