"""Recordings: WAV in and out, resampling, noise at a measured signal-to-noise ratio."""

from __future__ import annotations

import math
import wave

import numpy as np
import pytest

from scenarios.app.speech.audio import (
    Audio,
    mix_noise,
    read_wav,
    resample,
    speech_power,
    wav_audio,
    wav_bytes,
    write_wav,
)
from scenarios.app.speech.errors import SpeechError


def tone(rate: int = 22050, seconds: float = 0.5) -> Audio:
    t = np.arange(int(rate * seconds)) / rate
    return Audio((8000 * np.sin(2 * math.pi * 440 * t)).astype(np.int16), rate)


def test_a_wav_file_round_trips(tmp_path):
    audio = tone()
    again = read_wav(write_wav(tmp_path / "a.wav", audio))
    assert again.rate == audio.rate and np.array_equal(again.samples, audio.samples)


def test_stereo_8_bit_is_read_as_mono_16_bit(tmp_path):
    path = tmp_path / "s.wav"
    with wave.open(str(path), "wb") as w:
        w.setnchannels(2)
        w.setsampwidth(1)
        w.setframerate(8000)
        w.writeframes(bytes([128, 255] * 100))
    audio = read_wav(path)
    assert audio.rate == 8000 and len(audio.samples) == 100
    assert audio.samples.dtype == np.int16 and int(audio.samples[0]) == (127 * 256) // 2


def test_a_header_without_length_is_read_to_the_end():
    data = bytearray(wav_bytes(tone(8000, 0.1)))
    data[40:44] = (0x7FFFFFFF).to_bytes(4, "little")  # as espeak-ng --stdout writes it
    assert len(wav_audio(bytes(data)).samples) == 800


def test_bad_recordings_are_one_line_errors(tmp_path):
    (tmp_path / "x.wav").write_text("not audio")
    with pytest.raises(SpeechError, match=r"x.wav: not a PCM WAV file"):
        read_wav(tmp_path / "x.wav")
    with pytest.raises(SpeechError, match=r"nope.wav: cannot read"):
        read_wav(tmp_path / "nope.wav")


def test_resampling_keeps_the_length_in_seconds():
    audio = resample(tone(22050, 1.0), 16000)
    assert audio.rate == 16000 and len(audio.samples) == 16000


def test_noise_is_mixed_at_the_asked_ratio():
    clean = tone(16000, 2.0)
    for snr in (20.0, 10.0):
        noisy = mix_noise(clean, snr, np.random.default_rng(0))
        noise = noisy.samples.astype(float) - clean.samples.astype(float)
        measured = 10 * math.log10(speech_power(clean) / np.mean(noise ** 2))
        assert measured == pytest.approx(snr, abs=0.2)
    with pytest.raises(SpeechError, match="silent"):
        mix_noise(Audio(np.zeros(100, np.int16), 16000), 10.0, np.random.default_rng(0))
