"""Recordings as numbers: WAV in and out, resampling, and noise mixed at a signal-to-noise ratio.

A recording is an `Audio`: mono 16-bit samples and their rate. WAV files of any rate, 8/16/32-bit
PCM and any number of channels are read (channels are averaged); the recogniser resamples to its
own rate. Noise is white and Gaussian, scaled so that the ratio of the speech's power to the
noise's is the asked one, the speech's power taken over its non-silent samples (a synthesiser's
pauses are exact zeros and would otherwise lower the measured power and flatter the ratio).
"""

from __future__ import annotations

import io
import math
import wave
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from scenarios.app.speech.errors import SpeechError
from scenarios.files import atomic_write_bytes

_SILENT = 1.0
"""Samples with a magnitude at or below this (in 16-bit units) count as silence when measuring
the speech's power."""


@dataclass(frozen=True, eq=False)
class Audio:
    """A mono recording.

    Attributes:
        samples: 16-bit signed samples (``numpy.int16``).
        rate: samples per second.
    """

    samples: np.ndarray
    rate: int

    @property
    def seconds(self) -> float:
        """The recording's length."""
        return len(self.samples) / self.rate if self.rate else 0.0


def read_wav(path: str | Path) -> Audio:
    """A WAV file as mono 16-bit audio.

    Raises:
        SpeechError: the file is missing or not a PCM WAV file.
    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as error:
        raise SpeechError(f"{path}: cannot read the recording ({error.strerror})") from None
    return wav_audio(data, str(path))


def wav_audio(data: bytes, source: str = "<audio>") -> Audio:
    """WAV bytes as mono 16-bit audio (also a stream whose header has no length, as
    ``espeak-ng --stdout`` writes: the frames are read to the end)."""
    try:
        with wave.open(io.BytesIO(data)) as reader:
            width, channels, rate = (reader.getsampwidth(), reader.getnchannels(),
                                     reader.getframerate())
            frames = reader.readframes(reader.getnframes())
    except (wave.Error, EOFError) as error:
        raise SpeechError(f"{source}: not a PCM WAV file ({error})") from None
    if width not in (1, 2, 4) or channels < 1 or rate < 1:
        raise SpeechError(f"{source}: unsupported WAV format ({8 * width}-bit, {channels} "
                          f"channel(s), {rate} Hz): expected 8, 16 or 32-bit PCM")
    usable = len(frames) - len(frames) % (width * channels)
    if width == 1:
        values = (np.frombuffer(frames[:usable], np.uint8).astype(np.float64) - 128.0) * 256.0
    elif width == 2:
        values = np.frombuffer(frames[:usable], "<i2").astype(np.float64)
    else:
        values = np.frombuffer(frames[:usable], "<i4").astype(np.float64) / 65536.0
    mono = values.reshape(-1, channels).mean(axis=1) if channels > 1 else values
    return Audio(_to_int16(mono), rate)


def wav_bytes(audio: Audio) -> bytes:
    """The recording as a 16-bit mono WAV file."""
    buffer = io.BytesIO()
    with wave.open(buffer, "wb") as writer:
        writer.setnchannels(1)
        writer.setsampwidth(2)
        writer.setframerate(audio.rate)
        writer.writeframes(audio.samples.astype("<i2").tobytes())
    return buffer.getvalue()


def write_wav(path: str | Path, audio: Audio) -> Path:
    """Write a recording as a WAV file (atomically: never half a file)."""
    return atomic_write_bytes(Path(path), wav_bytes(audio))


def resample(audio: Audio, rate: int) -> Audio:
    """The recording at another sample rate (polyphase filtering, exact rational ratio)."""
    if audio.rate == rate:
        return audio
    from scipy.signal import resample_poly

    common = math.gcd(rate, audio.rate)
    values = resample_poly(audio.samples.astype(np.float64), rate // common,
                           audio.rate // common)
    return Audio(_to_int16(values), rate)


def speech_power(audio: Audio) -> float:
    """Mean power of the non-silent samples (0 for a silent recording)."""
    values = audio.samples.astype(np.float64)
    active = values[np.abs(values) > _SILENT]
    return float(np.mean(active ** 2)) if active.size else 0.0


def mix_noise(audio: Audio, snr_db: float, rng: np.random.Generator) -> Audio:
    """The recording with white Gaussian noise at ``snr_db`` dB below the speech's power.

    Raises:
        SpeechError: the recording is silent (no power to measure the ratio against).
    """
    power = speech_power(audio)
    if power <= 0.0:
        raise SpeechError("cannot mix noise at a signal-to-noise ratio into a silent recording")
    sigma = math.sqrt(power / 10.0 ** (snr_db / 10.0))
    noisy = audio.samples.astype(np.float64) + rng.normal(0.0, sigma, len(audio.samples))
    return Audio(_to_int16(noisy), audio.rate)


def _to_int16(values: np.ndarray) -> np.ndarray:
    return np.clip(np.rint(values), -32768, 32767).astype(np.int16)


__all__ = ["Audio", "mix_noise", "read_wav", "resample", "speech_power", "wav_audio",
           "wav_bytes", "write_wav"]
