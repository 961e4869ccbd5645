"""``bahis demo`` as a person watches it: it says what it is doing during the long stages, and
its side-by-side dialogue keeps its columns whatever is said."""

from __future__ import annotations

import io
import re

import pytest

import scenarios.app.demo as demo
from scenarios.app.demo_dialogue import Transcript, display_width, side_by_side

LONG = ("bring me the " + "very " * 40 + "big book that I left on the bedside table this "
        "morning, " + "X" * 130 + " please")


def _separator_columns(text: str) -> set[int]:
    columns = set()
    for row in text.splitlines()[2:]:
        before = row.split("  |", 1)[0]
        columns.add(display_width(before))
    return columns


@pytest.mark.parametrize("utterance", [LONG, "書" * 70 + " moved", "tab\there\nnewline " * 9])
def test_long_lines_wrap_inside_their_column(utterance: str):
    left = Transcript("ba-hdc", (("user", utterance), ("robot", "I will bring you the book.")),
                      "bring BROWN_BOOK to ALICE", True)
    right = Transcript("hdc", (("robot", "What colour is the book?"), ("user", utterance)),
                       None, False)
    text = side_by_side(left, right, width=40)
    rows = text.splitlines()[2:]
    assert len(rows) > 4  # the long utterance took several lines
    assert _separator_columns(text) == {40}
    assert all(display_width(row.split("  |  ", 1)[-1]) <= 40 for row in rows)
    joined = "".join(row.split("  |", 1)[0].replace(" ", "") for row in rows)
    assert "X" * 130 in joined or "書" * 70 in joined or "tabhere" in joined  # nothing lost


def test_a_long_verdict_wraps_too():
    left = Transcript("ba-hdc", (("robot", "ok"),), "bring " + "A_VERY_LONG_OBJECT_ID_" * 4
                      + " to ALICE", True)
    right = Transcript("hdc", (("robot", "ok"),), None, False)
    assert _separator_columns(side_by_side(left, right, width=30)) == {30}


def test_the_long_stages_announce_themselves_with_their_time(monkeypatch):
    monkeypatch.setattr(demo, "DEMO_DIALOGUES", 4)
    monkeypatch.setattr(demo, "quick_evaluation", lambda *a, **k: "evaluation")
    monkeypatch.setattr(demo, "text_summary", lambda result: f"summary of {result}")
    out, log = io.StringIO(), io.StringIO()
    assert demo.run_demo("flat", out=out, log=log) == 0
    lines = log.getvalue().splitlines()
    started = [line for line in lines if line.endswith(" ...")]
    finished = [line for line in lines if re.search(r": done in \d+\.\d s$", line)]
    assert len(started) == len(finished) == 4
    assert any("simulating 4 dialogues" in line for line in started)
    assert any("evaluating the four configurations" in line for line in started)
    assert "demo:" not in out.getvalue() and "summary of evaluation" in out.getvalue()
