"""Audio devices are asked for before use: none is a one-line error saying what to use."""

from __future__ import annotations

import pytest

from scenarios.app.speech.devices import AudioDevices
from scenarios.app.speech.errors import SpeechUnavailable


def test_alsa_devices_are_read_from_proc(tmp_path):
    pcm = tmp_path / "pcm"
    pcm.write_text("00-00: ALC892 Analog : ALC892 Analog : playback 1 : capture 1\n"
                   "00-01: ALC892 Digital : ALC892 Digital : playback 1\n")
    found = AudioDevices.detect(pcm, environ={})
    assert found.playback == ("00-00", "00-01") and found.capture == ("00-00",)


def test_a_sound_server_offers_both(tmp_path):
    found = AudioDevices.detect(tmp_path / "missing", environ={"PULSE_SERVER": "unix:/x"})
    assert found.playback and found.capture


def test_no_device_is_a_one_line_error_with_what_to_use_instead(tmp_path):
    none = AudioDevices.detect(tmp_path / "missing", environ={})
    with pytest.raises(SpeechUnavailable, match="no audio output device.*--speak-to DIR"):
        none.require_output()
    with pytest.raises(SpeechUnavailable, match="no audio input device.*--speech-in"):
        none.require_input()
