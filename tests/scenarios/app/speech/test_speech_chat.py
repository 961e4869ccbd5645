"""``bahis chat`` by voice: the false-belief dialogue from audio, the kitchen, the errors."""

from __future__ import annotations

import json

import pytest
from speech_world import KITCHEN, needs_espeak, needs_speech

from scenarios.app.cli import main


def run(capsys, *argv: str) -> tuple[int, list[dict], str]:
    code = main(list(argv))
    captured = capsys.readouterr()
    lines = [json.loads(line) for line in captured.out.splitlines() if line.startswith("{")]
    return code, lines, captured.err


def spoken(tmp_path, *texts: str) -> list[str]:
    from scenarios.app.speech.synthesis import Synthesiser

    speaker = Synthesiser()
    return [str(speaker.to_wav(text, tmp_path / f"u{i}.wav")) for i, text in enumerate(texts, 1)]


pytestmark = needs_speech


def test_the_false_belief_dialogue_from_audio_is_the_typed_one(capsys, monkeypatch, tmp_path):
    u1, u2 = spoken(tmp_path, "bring me the book on my bedside table", "ok, bring it to me")
    code, lines, _ = run(capsys, "chat", "flat", "--policy", "ba-hdc", "--speech-in", u1,
                         "--speech-in", u2, "--json")
    assert code == 0
    system = [line for line in lines if "turn" in line]
    users = [line["user"] for line in lines if "user" in line]
    assert [t["summary_action"] for t in system] == ["greet", "inform-divergent-belief",
                                                     "execute"]
    assert system[-1]["executed"] == {"action": "bring", "object": "BROWN_BOOK", "to": "ALICE"}
    assert [u["audio"] for u in users] == [u1, u2]
    for user in users:
        assert user["words"] and user["nbest"]
        assert sum(h["confidence"] for h in user["nbest"]) == pytest.approx(1.0, abs=1e-3)
    assert users[0]["nbest"][0]["act"] == "inform(task=BringTask,type=Book,isOn=BEDSIDE_TABLE)"
    import io
    import sys

    monkeypatch.setattr(sys, "stdin", io.StringIO("bring me the book on my bedside table\n"
                                                  "ok, bring it to me\n"))
    _, typed, _ = run(capsys, "chat", "flat", "--policy", "ba-hdc", "--json")
    assert system == typed


def test_a_kitchen_request_by_colour_and_type_is_recognised_and_executed(capsys, tmp_path):
    files = spoken(tmp_path, "bring me the blue cup", "yes")
    code, lines, _ = run(capsys, "chat", KITCHEN, "--speech-in", str(tmp_path), "--json")
    executed = [line["executed"] for line in lines if line.get("executed")]
    assert code == 0 and len(files) == 2
    assert executed == [{"action": "bring", "object": "BLUE_CUP", "to": "ALICE"}]


def test_speak_to_writes_one_wav_per_robot_turn(capsys, monkeypatch, tmp_path):
    import io
    import sys

    monkeypatch.setattr(sys, "stdin", io.StringIO("bring me the red book\nyes\n"))
    code, lines, _ = run(capsys, "chat", "flat", "--json", "--speak-to", str(tmp_path / "out"))
    written = sorted(p.name for p in (tmp_path / "out").iterdir())
    assert code == 0 and written == [f"turn-{t['turn']:02d}.wav" for t in lines]


@needs_espeak
def test_no_device_for_speak_or_mic_is_a_one_line_error(capsys):
    from scenarios.app.speech.devices import AudioDevices

    if AudioDevices.detect().playback:
        pytest.skip("this machine has an audio output device")
    code, _, err = run(capsys, "chat", "flat", "--speak")
    assert code == 2 and err.count("\n") == 1 and "no audio output device" in err
    code, _, err = run(capsys, "chat", "flat", "--mic")
    assert code == 2 and err.count("\n") == 1 and "no audio input device" in err


def test_bad_recordings_are_one_line_errors(capsys, tmp_path):
    code, _, err = run(capsys, "chat", "flat", "--speech-in", str(tmp_path / "nope.wav"))
    assert code == 2 and "no such recording" in err and err.count("\n") == 1
    code, _, err = run(capsys, "chat", "flat", "--speech-in", str(tmp_path))
    assert code == 2 and "no .wav file" in err
    (tmp_path / "x.wav").write_text("text")
    code, _, err = run(capsys, "chat", "flat", "--speech-in", str(tmp_path / "x.wav"))
    assert code == 2 and "not a PCM WAV file" in err
    code, _, err = run(capsys, "chat", "flat", "--speech-in", str(tmp_path / "x.wav"), "--mic")
    assert code == 2 and "choose one" in err
