"""A whole trial with people through the browser, then ``bahis trials`` on its log.

The trial server of `scenarios.app.serve.trials` runs on a real uvicorn; Playwright drives
Chromium as a participant would: she starts a trial, reads the task card, types her request in
the words of the card (what she believes), answers the robot until the dialogue is over, and
answers the end question; then a second trial. The seed and an all-false-belief schedule make
the first trial BA-HDC and the second HDC, on the swapped brown book: BA-HDC tells her the book
was moved and brings it, HDC brings the red book (the one on her bedside table in its model).
The screenshot of the task card is saved beside the page tests' ones.
"""

from __future__ import annotations

import json

import pytest
from serve_support import TOKEN, LiveServer
from test_serve_page import _shot, browser  # noqa: F401  (the browser fixture)

from scenarios.app.cli import main
from scenarios.app.serve.trials import TrialConfig, Trials

sync_api = pytest.importorskip("playwright.sync_api")


@pytest.fixture
def trial_server(service, tmp_path):
    trials = Trials(service, TrialConfig(tmp_path / "logs", seed=0, fb_ratio=1.0))
    with LiveServer(service, TOKEN, trials) as server:
        yield server, tmp_path / "logs"


def _play(page, answers: list[str]) -> str:
    """One trial as a participant: the card, her words, the robot's last answer."""
    page.wait_for_selector("body[data-phase=dialogue]")
    page.wait_for_function("document.querySelectorAll('#chat .turn-robot').length == 1")
    noun = page.inner_text("#card-request").rstrip(".").split()[-1]   # "... the brown book."
    where = page.inner_text("#card-where").removeprefix("You last saw it ").rstrip(".")
    for number, text in enumerate([f"bring me the {noun} {where}", *answers], 2):
        if page.get_attribute("body", "data-phase") != "dialogue":
            break
        page.fill("#text", text)
        page.press("#text", "Enter")
        page.wait_for_function(
            f"document.querySelectorAll('#chat .turn-robot').length == {number}")
    page.wait_for_selector("body[data-phase=question]")
    return page.locator("#chat .turn-robot").last.inner_text()


def test_a_participant_plays_two_trials_and_bahis_trials_prints_the_table(
        browser, trial_server, capsys):  # noqa: F811
    server, logs = trial_server
    context = browser.new_context(viewport={"width": 1000, "height": 800})
    page = context.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda error: errors.append(str(error)))
    page.goto(f"{server.url}/?token={TOKEN}&participant=P7")
    page.click("#start")
    page.wait_for_selector("body[data-phase=dialogue]")
    assert page.inner_text("#card-user") == "ALICE"
    assert page.inner_text("#card-request") == "Ask the robot to bring you the brown book."
    assert page.inner_text("#card-where") == "You last saw it on the bedside table."
    assert "HDC" not in page.content()  # the configuration stays hidden
    _shot(page, "trial-task-card")
    last = _play(page, ["yes", "yes"])
    assert "bring you the brown book" in last
    _shot(page, "trial-end-question")
    page.click("#answer-yes")
    page.wait_for_selector("body[data-phase=logged]")
    page.click("#next")
    page.wait_for_function("document.body.dataset.trial == 't2'")
    last = _play(page, ["yes", "yes"])
    assert "bring you the red book" in last  # HDC: the wrong book
    page.click("#answer-no")
    page.wait_for_selector("body[data-phase=logged]")
    context.close()
    assert errors == []

    lines = (logs / "trials.jsonl").read_text().splitlines()
    records = [json.loads(line) for line in lines]
    assert [(r["configuration"], r["task"]["kind"], r["success"], r["answer"], r["participant"])
            for r in records] == [("BA-HDC", "fb", True, "yes", "P7"),
                                  ("HDC", "fb", False, "no", "P7")]
    assert records[0]["turns"][1]["system"]["summary_action"] == "inform-divergent-belief"
    assert records[0]["turns"][0]["user"]["text"] == "bring me the book on the bedside table"
    assert records[1]["end"] == "wrong-execution"

    capsys.readouterr()
    assert main(["trials", str(logs)]) == 0
    out = capsys.readouterr().out
    rows = {line.split()[0]: line for line in out.splitlines()
            if line.split() and line.split()[0] in ("CLASSIC", "FB", "ALL")}
    # the study's column order; HDC: 3 turns, the wrong book (-3); BA-HDC: 3 turns, success
    # (17 = 20 - 3); perceived as judged (her answers)
    assert rows["FB"].split()[1:] == ["-3.00", "/", "3.00", "/", "0.00", "/", "0.00",
                                      "17.00", "/", "3.00", "/", "1.00", "/", "1.00"]
    assert rows["CLASSIC"].split()[1:] == ["-", "/", "-", "/", "-", "/", "-"] * 2
    assert "BA-HDC R / len / succ / perc" in out and "HDC R / len / succ / perc" in out
