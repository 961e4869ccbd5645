"""The README's divergence snippet runs against a server with one line changed (the
construction line), and prints and writes what it does in process."""

from __future__ import annotations

import contextlib
import importlib.util
import io
import sys
from pathlib import Path

from serve_support import TOKEN  # the served flat's

ROOT = Path(__file__).resolve().parents[4]
CONSTRUCTION = 'situation = Situation(load_scenario("flat"))'


def _readme_snippet() -> str:
    spec = importlib.util.spec_from_file_location("markdown_blocks",
                                                  ROOT / "tests" / "docs" / "markdown_blocks.py")
    assert spec is not None and spec.loader is not None
    blocks = sys.modules.get("markdown_blocks") or importlib.util.module_from_spec(spec)
    if "markdown_blocks" not in sys.modules:
        sys.modules["markdown_blocks"] = blocks  # its dataclasses look their module up
        spec.loader.exec_module(blocks)
    found = [b.body for b in blocks.blocks(blocks.README)
             if b.lang == "python" and CONSTRUCTION in b.body and "divergences" in b.body]
    assert len(found) == 1, "the README's divergence snippet"
    return str(found[0])


def _run(code: str, where: Path) -> tuple[str, bytes]:
    where.mkdir()
    out = io.StringIO()
    with contextlib.chdir(where), contextlib.redirect_stdout(out):
        exec(compile(code, "README.md", "exec"), {"__name__": "__readme__"})  # noqa: S102
    return out.getvalue(), (where / "flat.trig").read_bytes()


def test_the_readme_snippet_runs_against_a_server(live, tmp_path):
    snippet = _readme_snippet()
    lines = snippet.splitlines()
    assert len([line for line in lines if line.startswith(CONSTRUCTION)]) == 1
    remote = "\n".join(
        f'from scenarios.app.client import Client; situation = Client("{live.url}", '
        f'token="{TOKEN}")' if line.startswith(CONSTRUCTION) else line for line in lines)
    printed, exported = _run(remote, tmp_path / "remote")
    expected_printed, expected_exported = _run(snippet, tmp_path / "in_process")
    assert "BROWN_BOOK" in printed and "BeliefRecord(" in printed
    assert printed == expected_printed
    assert exported == expected_exported


def test_provenance_export_and_play_answer_one_line_errors(client):
    records = client.get("/api/provenance", params={"agent": "ALICE", "subject": "BROWN_BOOK"})
    assert [r["how"] for r in records.json()][:1] == ["perceived"]
    assert client.get("/api/provenance", params={"agent": "ALICE", "inferred": "true"}).json()[
        -1]["how"] == "inferred"
    for params, status, words in [
            ({"agent": "ALICEE"}, 404, "did you mean ALICE"),
            ({"agent": "ALICE", "subject": "BROWN_BOK"}, 404, "BROWN_BOOK"),
            ({"agent": "ALICE", "inferred": "maybe"}, 400, "inferred: expected true or false"),
            ({}, 400, "missing the agent parameter")]:
        answer = client.get("/api/provenance", params=params)
        assert answer.status_code == status and words in answer.json()["error"], params
    trig = client.get("/api/export")
    assert trig.headers["content-type"].startswith("application/trig")
    assert b"BROWN_BOOK" in trig.content
    nquads = client.get("/api/export", params={"format": "nquads"}).text
    assert nquads.count("\n") > 100 and "BROWN_BOOK" in nquads
    refused = client.get("/api/export", params={"format": "xml"})
    assert refused.status_code == 400 and "format must be one of trig, nquads" in refused.json()[
        "error"]
    assert client.post("/api/play", json={}).json()["played"] == []  # played at start
    extra = client.post("/api/play", json={"events": 3})
    assert extra.status_code == 400 and "play.events: unknown field" in extra.json()["error"]
