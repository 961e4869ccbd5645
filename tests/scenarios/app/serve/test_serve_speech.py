"""Push-to-talk in the page: a recording posted to a dialogue session is recognised with the
domain's recogniser, answered like a typed turn, and the answer is spoken back as a WAV file.

The browser test feeds Chromium's fake microphone an espeak-ng rendering of ALICE's request
(``--use-file-for-fake-audio-capture``): the page shows what was heard, the robot's
inform-divergent-belief answer, and fetches the answer's audio. Skipped, with the reason,
without espeak-ng, pocketsphinx, Playwright or a Chromium.
"""

from __future__ import annotations

import importlib.util
import io
import itertools
import os
import shutil
import subprocess
import sys
import wave
from pathlib import Path

import pytest
from serve_support import TOKEN, LiveServer

REQUEST = "bring me the book on my bedside table"
ROOT = Path(__file__).resolve().parents[4]
SHOTS = Path(os.environ.get("BAHIS_SCREENSHOTS", ROOT / "build" / "screenshots"))

needs_espeak = pytest.mark.skipif(shutil.which("espeak-ng") is None,
                                  reason="espeak-ng is not installed (apt-get install espeak-ng)")
needs_pocketsphinx = pytest.mark.skipif(
    importlib.util.find_spec("pocketsphinx") is None,
    reason="pocketsphinx is not installed (pip install 'bahis[speech]')")


@pytest.fixture(scope="module")
def request_wav(tmp_path_factory) -> Path:
    """ALICE's request, spoken by espeak-ng (16-bit PCM WAV)."""
    if shutil.which("espeak-ng") is None:
        pytest.skip("espeak-ng is not installed (apt-get install espeak-ng)")
    import numpy as np

    from scenarios.app.speech.audio import Audio, read_wav, write_wav

    path = tmp_path_factory.mktemp("speech") / "request.wav"
    subprocess.run(["espeak-ng", "-v", "en-us", "-w", str(path), REQUEST], check=True,
                   timeout=60)
    said = read_wav(path)  # she presses the button, then speaks: half a second of silence
    pause = np.zeros(said.rate // 2, dtype=np.int16)
    return write_wav(path, Audio(np.concatenate([pause, said.samples]), said.rate))


def _seconds(path: Path) -> float:
    with wave.open(str(path)) as reader:
        return reader.getnframes() / reader.getframerate()


def _open(client, user: str = "ALICE") -> str:
    return client.post("/api/dialogues", json={"user": user}).json()["id"]


def _post(client, sid: str, data: bytes, kind: str = "audio/wav", **headers: str):
    return client.post(f"/api/dialogues/{sid}/speech", content=data,
                       headers={"Content-Type": kind, **headers})


@needs_pocketsphinx
def test_a_recording_is_heard_answered_and_the_answer_spoken(client, request_wav):
    sid = _open(client)
    answer = _post(client, sid, request_wav.read_bytes())
    assert answer.status_code == 200, answer.text
    body = answer.json()
    assert body["heard"]["words"][0]["text"] == REQUEST
    assert body["heard"]["nbest"][0]["act"].startswith("inform(task=BringTask,type=Book")
    assert body["turn"]["summary_action"] == "inform-divergent-belief"
    assert "kitchen" in body["turn"]["text"]
    kept = client.get(f"/api/dialogues/{sid}").json()["turns"][-1]
    assert kept["user"] == REQUEST and kept["heard"] == body["heard"]
    spoken = client.get(body["speech"])
    assert spoken.status_code == 200 and spoken.headers["content-type"] == "audio/wav"
    with wave.open(io.BytesIO(spoken.content)) as reader:
        assert reader.getnframes() / reader.getframerate() > 1.5  # a sentence, not a click
    # her next dialogue in the same world is heard by the same recogniser (no rebuild)
    again = _post(client, _open(client), request_wav.read_bytes()).json()
    assert again["turn"]["summary_action"] == "inform-divergent-belief"
    step = client.app.state.service.situation.step
    assert list(client.app.state.web.speech._recognisers) == [("ALICE", step)]


@needs_pocketsphinx
def test_bad_recordings_are_one_line_errors(client, request_wav):
    sid = _open(client)
    cases = [
        (b"", "audio/wav", 400, "empty body"),
        (b"RIFFnonsense", "audio/wav", 400, "not a PCM WAV file"),
        (request_wav.read_bytes(), "text/plain", 415, "audio/wav"),
    ]
    for data, kind, status, needle in cases:
        answer = _post(client, sid, data, kind)
        assert answer.status_code == status, (needle, answer.text)
        message = answer.json()["error"]
        assert needle in message and "\n" not in message
    assert client.get(f"/api/dialogues/{sid}/turns/9/audio").status_code == 404
    assert _post(client, "d999", request_wav.read_bytes()).status_code == 404
    anonymous = _post(client, sid, request_wav.read_bytes(), Authorization="")
    assert anonymous.status_code == 401
    assert len(client.get(f"/api/dialogues/{sid}").json()["turns"]) == 1  # only the greeting


def test_without_the_speech_tools_the_server_says_what_to_install(client, monkeypatch):
    monkeypatch.setitem(sys.modules, "pocketsphinx", None)  # import fails as if not installed
    monkeypatch.setenv("PATH", "")  # no espeak-ng on the path
    status = client.get("/api/speech").json()
    assert not status["recognition"]["available"] and not status["synthesis"]["available"]
    assert "pip install 'bahis[speech]'" in status["recognition"]["reason"]
    assert "apt-get install espeak-ng" in status["synthesis"]["reason"]
    sid = _open(client)
    refused = _post(client, sid, b"RIFF....")
    assert refused.status_code == 503 and "pocketsphinx" in refused.json()["error"]
    silent = client.get(f"/api/dialogues/{sid}/turns/1/audio")
    assert silent.status_code == 503 and "espeak-ng" in silent.json()["error"]


# ---------------------------------------------------------------------- in Chromium
@pytest.fixture(scope="module")
def fake_mic_browser(request_wav):
    """Chromium whose microphone plays the request once, from when the page opens it."""
    from test_serve_page import _chromium  # the same browser lookup and skip reasons

    sync_api = pytest.importorskip("playwright.sync_api",
                                   reason="Playwright for Python is not installed")
    executable = _chromium()
    if executable is None:
        pytest.skip("no Chromium found (apt-get install chromium, or set BAHIS_CHROMIUM)")
    with sync_api.sync_playwright() as playwright:
        try:
            browser = playwright.chromium.launch(executable_path=executable, args=[
                "--no-sandbox", "--use-fake-ui-for-media-stream",
                "--use-fake-device-for-media-stream", "--autoplay-policy=no-user-gesture-required",
                f"--use-file-for-fake-audio-capture={request_wav}%noloop"])
        except sync_api.Error as error:
            pytest.skip(f"Chromium at {executable} does not start: {str(error).splitlines()[0]}")
        yield browser
        browser.close()


@pytest.fixture(scope="module")
def served(flat_scenario):
    """One server for the browser tests (they open dialogues, execute nothing)."""
    from scenarios.app.serve import Service
    from scenarios.world.situation import Situation

    situation = Situation(flat_scenario)
    situation.play()
    service = Service(situation)
    with LiveServer(service, TOKEN) as server:
        yield server
    service.close()


@pytest.fixture
def alice_page(fake_mic_browser, served):
    page = fake_mic_browser.new_page(viewport={"width": 1300, "height": 900})
    errors: list[str] = []
    page.on("pageerror", lambda error: errors.append(str(error)))
    page.goto(f"{served.url}/?token={TOKEN}&human=ALICE")
    page.wait_for_selector("#chat .turn-robot")
    page.wait_for_selector("[data-label=BROWN_BOOK].label-belief")
    yield page
    page.close()
    assert errors == []


DRAWN_LABELS = """() => [...document.querySelectorAll('#plan g.label')].map((g) => {
  const boxes = [...g.querySelectorAll('text')].map((t) => t.getBBox());
  return [g.dataset.label, Math.min(...boxes.map((b) => b.x)), Math.min(...boxes.map((b) => b.y)),
          Math.max(...boxes.map((b) => b.x + b.width)),
          Math.max(...boxes.map((b) => b.y + b.height))];
})"""


def _overlapping(drawn: list[list]) -> list[tuple[str, str]]:
    slack = 0.01  # glyphs' ink may touch: a centimetre of the plan
    return [(a[0], b[0]) for a, b in itertools.combinations(drawn, 2)
            if a[1] + slack < b[3] and b[1] + slack < a[3]
            and a[2] + slack < b[4] and b[2] + slack < a[4]]


def test_the_drawn_labels_do_not_overlap_and_humans_differ_in_colour(alice_page):
    page = alice_page
    for human in ("ALICE", "BOB"):
        if human != "ALICE":
            page.select_option("#human", human)
            page.wait_for_selector("[data-label=BROWN_BOOK].label-belief", state="detached")
        drawn = page.evaluate(DRAWN_LABELS)  # as the browser laid the texts out, in metres
        assert len(drawn) >= 12 + 3 + 3
        assert _overlapping(drawn) == [], human
    fills = page.eval_on_selector_all("circle[data-agent]",
                                      "cs => cs.map((c) => c.getAttribute('fill'))")
    assert len(set(fills)) == 3


@needs_pocketsphinx
def test_push_to_talk_in_chromium_with_a_fake_microphone(alice_page, request_wav):
    page = alice_page
    page.wait_for_selector("#talk[data-ready=yes]")
    page.hover("#talk")
    page.mouse.down()
    # held until the whole file has been captured, then released
    page.wait_for_function(f"Number(document.querySelector('#talk').dataset.seconds) "
                           f"> {_seconds(request_wav) + 0.4}", timeout=15_000)
    with page.expect_response(lambda r: r.url.endswith("/audio"), timeout=30_000) as audio:
        page.mouse.up()
    assert audio.value.status == 200
    assert audio.value.headers["content-type"] == "audio/wav"
    page.wait_for_selector("#chat .turn-robot[data-audio]", timeout=10_000)
    assert page.get_attribute("#chat .turn-user.spoken", "data-heard") == REQUEST
    answer = page.locator("#chat .turn-robot").last.inner_text()
    assert "inform-divergent-belief" in answer and "kitchen" in answer
    SHOTS.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(SHOTS / "alice-spoken-turn.png"))


def test_a_denied_microphone_is_one_clear_line(alice_page):
    page = alice_page
    page.evaluate("""() => { navigator.mediaDevices.getUserMedia = () =>
        Promise.reject(new DOMException('Permission denied', 'NotAllowedError')); }""")
    page.wait_for_selector("#talk:not([disabled])")
    page.hover("#talk")
    page.mouse.down()
    page.wait_for_function("document.querySelector('#speech-hint').textContent !== ''")
    page.mouse.up()
    hint = page.inner_text("#speech-hint")
    assert "denied the microphone" in hint and "allow it" in hint
    assert page.locator("#chat .turn-user").count() == 0  # nothing was sent
