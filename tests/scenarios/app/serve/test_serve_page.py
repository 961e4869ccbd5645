"""The live page in a real browser: Playwright for Python driving Debian's Chromium.

The page draws the flat; choosing ALICE shows her false belief about BROWN_BOOK; a chat turn
through the page gets the inform-divergent-belief answer; an executed command, and a
perception post from another client, move the object on the plan within a second, without
reloading. Screenshots are saved to ``build/screenshots/`` (or ``$BAHIS_SCREENSHOTS``).

Skipped, with the reason, when Playwright or a Chromium cannot be found (``.ci/run`` installs
Debian's ``chromium``; ``$BAHIS_CHROMIUM`` names another executable).
"""

from __future__ import annotations

import os
import shutil
import time
from pathlib import Path

import httpx
import pytest
from serve_support import TOKEN

sync_api = pytest.importorskip("playwright.sync_api",
                               reason="Playwright for Python is not installed (the test extra)")

ROOT = Path(__file__).resolve().parents[4]
SHOTS = Path(os.environ.get("BAHIS_SCREENSHOTS", ROOT / "build" / "screenshots"))
LIVE_S = 1.0
"""How soon the page must show a change (the stream, then one refresh)."""


def _chromium() -> str | None:
    named = os.environ.get("BAHIS_CHROMIUM")
    if named:
        return named
    for name in ("chromium", "chromium-browser", "google-chrome"):
        found = shutil.which(name)
        if found:
            return found
    return None


@pytest.fixture(scope="module")
def browser():
    executable = _chromium()
    if executable is None:
        pytest.skip("no Chromium found (apt-get install chromium, or set BAHIS_CHROMIUM)")
    with sync_api.sync_playwright() as playwright:
        try:
            launched = playwright.chromium.launch(executable_path=executable,
                                                  args=["--no-sandbox"])
        except sync_api.Error as error:
            pytest.skip(f"Chromium at {executable} does not start: {str(error).splitlines()[0]}")
        yield launched
        launched.close()


@pytest.fixture
def page(browser, live):
    context = browser.new_context(viewport={"width": 1300, "height": 900})
    opened = context.new_page()
    errors: list[str] = []
    opened.on("pageerror", lambda error: errors.append(str(error)))
    opened.goto(f"{live.url}/?token={TOKEN}&human=BOB")
    opened.wait_for_selector("#chat .turn-robot")  # drawn, and a dialogue opened
    yield opened
    context.close()
    assert errors == []


def _shot(page, name: str) -> None:
    SHOTS.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(SHOTS / f"{name}.png"))


def _object_transform(page, name: str) -> str:
    return page.get_attribute(f"rect[data-id={name}]", "transform") or ""


def test_the_page_draws_the_flat_and_alices_false_belief(page):
    assert page.locator("rect.room").count() == 3
    assert page.locator("rect.object").count() == 12
    assert page.locator("circle[data-agent]").count() == 3
    assert page.locator("[data-believed]").count() == 0  # BOB knows where the books are
    page.select_option("#human", "ALICE")
    page.wait_for_selector("[data-believed=BROWN_BOOK]")
    assert page.locator("polygon[data-cone=ALICE]").count() == 1
    rows = page.locator("#divergences tbody tr").all_inner_texts()
    assert any("BROWN_BOOK" in r and "isOn" in r and "BEDSIDE_TABLE" in r for r in rows)
    _shot(page, "alice-false-belief")


def test_a_chat_turn_and_an_executed_command_through_the_page(page):
    page.select_option("#human", "ALICE")
    page.wait_for_selector("[data-believed=BROWN_BOOK]")
    page.wait_for_function("document.querySelectorAll('#chat .turn-robot').length == 1")
    page.fill("#text", "bring me the book on my bedside table")
    page.press("#text", "Enter")
    page.wait_for_function("document.querySelectorAll('#chat .turn-robot').length == 2")
    answer = page.locator("#chat .turn-robot").last.inner_text()
    assert "inform-divergent-belief" in answer and "kitchen" in answer
    before = _object_transform(page, "BROWN_BOOK")
    page.fill("#text", "ok, bring it to me")
    page.press("#text", "Enter")
    page.wait_for_function("document.querySelectorAll('#chat .turn-robot').length == 3")
    executed = page.locator("#chat .turn-robot").last.inner_text()
    assert "executes bring BROWN_BOOK to ALICE" in executed
    page.wait_for_function(
        f"document.querySelector('rect[data-id=BROWN_BOOK]').getAttribute('transform') "
        f"!= {before!r}", timeout=LIVE_S * 1000)
    page.wait_for_selector("[data-believed=BROWN_BOOK]", state="detached",
                           timeout=LIVE_S * 1000)
    _shot(page, "after-bring")


def test_pointing_at_a_thing_is_the_turns_gesture(page, live):
    page.click("rect[data-id=RED_MUG]")
    assert "RED_MUG" in page.inner_text("#pointing")
    page.fill("#text", "bring me that")
    page.press("#text", "Enter")
    page.wait_for_function("document.querySelectorAll('#chat .turn-robot').length == 2")
    session = live.service.dialogues()[-1]["id"]
    turns = live.service.session(session).turns
    assert turns[-1]["gesture"] == "RED_MUG" and "RED_MUG" in turns[-1]["system"]["act"]


def test_a_perception_post_moves_the_object_within_a_second(page, live):
    before = _object_transform(page, "GREEN_BOOK")
    start = time.monotonic()
    response = httpx.post(f"{live.url}/api/perception", timeout=30,
                          headers={"Authorization": f"Bearer {TOKEN}"},
                          json={"objects": [{"id": "GREEN_BOOK", "position": [2.3, 2.9, 0.75]}]})
    assert response.status_code == 200
    page.wait_for_function(
        f"document.querySelector('rect[data-id=GREEN_BOOK]').getAttribute('transform') "
        f"!= {before!r}", timeout=LIVE_S * 1000)
    assert time.monotonic() - start < 30
    assert page.evaluate("performance.getEntriesByType('navigation').length") == 1  # no reload
    _shot(page, "after-perception")
