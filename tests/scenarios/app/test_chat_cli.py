"""``bahis chat`` as a person drives it from a pipe: the transcript shows her lines, bad
gestures and bad names are reported, and no input bytes can make it crash."""

from __future__ import annotations

import contextlib
import io
import json
import os
import subprocess
import sys
from contextlib import redirect_stderr, redirect_stdout
from unittest import mock

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import scenarios.app.cli as cli
from scenarios.world.situation import Situation, load_scenario


@pytest.fixture(scope="module")
def played_flat() -> Situation:
    situation = Situation(load_scenario("flat"))
    situation.play()
    return situation


def chat(situation: Situation, stdin: bytes, *options: str) -> tuple[int, str, str]:
    """``bahis chat flat OPTIONS`` in process, on ``situation``, with ``stdin`` decoded as a
    UTF-8 terminal decodes it (strict, like ``PYTHONIOENCODING=utf-8``)."""
    out, err = io.StringIO(), io.StringIO()
    stream = io.TextIOWrapper(io.BytesIO(stdin), encoding="utf-8")
    with mock.patch.object(cli, "_world", lambda args, **_: contextlib.nullcontext(situation)), \
            mock.patch.object(sys, "stdin", stream), redirect_stdout(out), redirect_stderr(err):
        code = cli.main(["chat", "flat", *options])
    return code, out.getvalue(), err.getvalue()


def test_piped_lines_appear_in_the_text_transcript(played_flat):
    code, out, _ = chat(played_flat, b"bring me the book on my bedside table\nok, bring it to me\n")
    lines = out.splitlines()
    assert code == 0
    assert lines[0] == "robot> Hello! What can I do for you?"
    assert lines[1] == "ALICE: bring me the book on my bedside table"
    assert lines[2].startswith("robot> ")
    assert lines[3] == "ALICE: ok, bring it to me"
    assert lines[4].startswith("robot> ") and "[executes bring BROWN_BOOK to ALICE]" in lines[4]


def test_the_other_user_is_named_in_the_transcript(played_flat):
    _, out, _ = chat(played_flat, b"hello\n", "--user", "BOB")
    assert "BOB: hello" in out.splitlines()


def test_json_prints_one_object_per_system_turn_only(played_flat):
    code, out, err = chat(played_flat, b"bring me that @BEDSIDE_TABEL\nhello\n", "--json")
    turns = [json.loads(line) for line in out.splitlines()]
    assert code == 0 and [t["turn"] for t in turns] == [1, 2, 3]
    assert "ALICE:" not in out
    assert "@BEDSIDE_TABEL" in err and "did you mean @BEDSIDE_TABLE?" in err


def test_a_gesture_at_an_unknown_id_is_reported_with_a_suggestion(played_flat):
    _, out, _ = chat(played_flat, b"bring me that @BROWN_BOK\n")
    notes = [line for line in out.splitlines() if line.startswith("note:")]
    assert notes == ["note: unknown pointing target @BROWN_BOK (did you mean @BROWN_BOOK?): "
                     "the gesture is ignored"]


def test_a_gesture_at_a_known_id_is_not_reported(played_flat):
    _, out, _ = chat(played_flat, b"bring me that @BROWN_BOOK\n")
    assert "note:" not in out


def test_help_says_what_json_prints(capsys):
    with pytest.raises(SystemExit):
        cli.main(["chat", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "one JSON object per line for each system turn" in text


@pytest.mark.parametrize(("option", "value", "choices"), [
    ("--user", "ZED", "choose from ALICE, BOB"),
    ("--policy", "lernt", "choose from hdc, ba-hdc, learnt, ba-learnt"),
])
def test_unknown_user_or_policy_lists_the_choices(played_flat, option, value, choices):
    code, _, err = chat(played_flat, b"hello\n", option, value)
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert f"'{value}'" in err and choices in err


def test_learnt_without_a_policy_file_says_it_trains_one_first(played_flat):
    from his import make_policy

    trained = []

    def factory(scenario, name, policy_file=None, **_):
        trained.append((name, policy_file))
        return lambda: make_policy("hdc")

    with mock.patch("scenarios.experiment.training.policy_factory", factory):
        code, _, err = chat(played_flat, b"hello\n", "--policy", "learnt")
    assert code == 0 and trained == [("learnt", None)]
    assert "no --policy-file: training a learnt policy first" in err


def test_a_non_utf8_byte_is_replaced_and_the_turn_answered(played_flat):
    code, out, _ = chat(played_flat, b"bring me the \xff book\n", "--json")
    turns = [json.loads(line) for line in out.splitlines()]
    assert code == 0 and len(turns) == 2 and turns[1]["text"]


def test_the_bahis_command_survives_a_non_utf8_line():
    """The command a user runs, in a UTF-8 terminal: no UnicodeDecodeError."""
    env = {**os.environ, "PYTHONIOENCODING": "utf-8", "LC_ALL": "C.UTF-8"}
    done = subprocess.run([sys.executable, "-m", "scenarios.app.cli", "chat", "flat", "--json"],
                          input=b"bring me the \xff book\n", capture_output=True, env=env,
                          timeout=120, check=False)
    assert done.returncode == 0, done.stderr.decode(errors="replace")
    assert len(done.stdout.decode("utf-8").splitlines()) == 2


@settings(max_examples=40, deadline=None, derandomize=True)
@given(st.lists(st.binary(max_size=80), max_size=4))
def test_arbitrary_bytes_never_crash_chat(played_flat, lines):
    stdin = b"\n".join(lines) + b"\n"
    for options in ((), ("--json",)):
        code, out, _ = chat(played_flat, stdin, *options)
        assert code == 0 and out.startswith(("robot> ", "{"))
