"""Which audio devices the machine has, asked without opening one.

ALSA lists every PCM device in ``/proc/asound/pcm`` with ``playback`` and ``capture``
capabilities; a PulseAudio or PipeWire server (its socket, or ``PULSE_SERVER``) offers both.
Asking first matters: ``espeak-ng`` exits 0 after failing to open a missing device, so without
this check ``--speak`` would say nothing and report success.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from scenarios.app.speech.errors import SpeechUnavailable


@dataclass(frozen=True)
class AudioDevices:
    """The machine's sound devices.

    Attributes:
        playback: names of the devices that can play sound.
        capture: names of the devices that can record.
    """

    playback: tuple[str, ...]
    capture: tuple[str, ...]

    @classmethod
    def detect(cls, proc: Path = Path("/proc/asound/pcm"),
               environ: Mapping[str, str] | None = None) -> AudioDevices:
        """The devices ALSA lists, plus a sound server's when one is running."""
        playback: list[str] = []
        capture: list[str] = []
        try:
            lines = proc.read_text(encoding="utf-8", errors="replace").splitlines()
        except OSError:
            lines = []
        for line in lines:
            name = line.split(":")[0].strip()
            if "playback" in line:
                playback.append(name)
            if "capture" in line:
                capture.append(name)
        server = _sound_server(os.environ if environ is None else environ)
        if server:
            playback.append(server)
            capture.append(server)
        return cls(tuple(playback), tuple(capture))

    def require_output(self) -> None:
        """Raise unless something can play sound.

        Raises:
            SpeechUnavailable: no output device (with what to use instead).
        """
        if not self.playback:
            raise SpeechUnavailable("no audio output device on this machine (ALSA lists none, "
                                    "no sound server): use --speak-to DIR to write WAV files")

    def require_input(self) -> None:
        """Raise unless something can record.

        Raises:
            SpeechUnavailable: no input device (with what to use instead).
        """
        if not self.capture:
            raise SpeechUnavailable("no audio input device on this machine (ALSA lists none, "
                                    "no sound server): use --speech-in FILE.wav or DIR")


def _sound_server(environ: Mapping[str, str]) -> str | None:
    if environ.get("PULSE_SERVER"):
        return f"sound server {environ['PULSE_SERVER']}"
    runtime = environ.get("XDG_RUNTIME_DIR")
    if runtime:
        for socket in ("pulse/native", "pipewire-0"):
            if Path(runtime, socket).exists():
                return f"sound server {socket}"
    return None


__all__ = ["AudioDevices"]
