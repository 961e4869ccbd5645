"""The tutorial (docs/getting-started.md) runs as written: every file it shows is written, every
command it shows is run in that directory, and what each prints is what the page says. The
ontology page's examples (docs/ontology.md) run after it, in the same directory: they use the
tutorial's playroom.

The pages' convention is in `markdown_blocks`. ``bahis`` and ``python`` are this interpreter
and this checkout (PYTHONPATH), whatever is installed, so the test checks the code beside it.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from markdown_blocks import DOCS, ROOT, Block, blocks, commands, output_matches

TUTORIAL = DOCS / "getting-started.md"
RUN_IN_ORDER = (TUTORIAL, DOCS / "ontology.md")
"""Pages whose files and console sessions run, in this order, in one directory."""
TIMEOUT_S = 120


def _shims(bin_dir: Path) -> None:
    """``bahis`` and ``python`` on PATH, both this interpreter."""
    bin_dir.mkdir()
    for name, args in (("bahis", '-m scenarios.app.cli "$@"'), ("python", '"$@"')):
        shim = bin_dir / name
        shim.write_text(f'#!/bin/sh\nexec "{sys.executable}" {args}\n', encoding="utf-8")
        shim.chmod(0o755)


def _environment(bin_dir: Path) -> dict[str, str]:
    env = dict(os.environ)
    env["PATH"] = f"{bin_dir}{os.pathsep}{env.get('PATH', '')}"
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), env.get("PYTHONPATH")]))
    env["MPLBACKEND"] = "Agg"
    env["PYTHONUNBUFFERED"] = "1"  # stdout and stderr interleave as in a terminal
    env.pop("COLUMNS", None)
    return env


def test_every_block_of_the_tutorial_is_a_file_or_a_console_session():
    """Nothing on the page escapes the test: a block is either written or run."""
    found = blocks(TUTORIAL)
    assert found, "no fenced block in the tutorial"
    loose = [b.line for b in found if b.title is None and b.lang != "console"]
    assert not loose, f"getting-started.md: blocks neither a file nor a console at lines {loose}"
    names = [b.title for b in found if b.title]
    assert len(names) == len(set(names)), f"a file is written twice: {names}"


def test_the_tutorial_runs_as_written(tmp_path):
    work = tmp_path / "work"
    work.mkdir()
    _shims(tmp_path / "bin")
    env = _environment(tmp_path / "bin")
    ran = 0
    for page in RUN_IN_ORDER:
        for block in blocks(page):
            if block.title:
                (work / block.title).write_text(block.body, encoding="utf-8")
            elif block.lang == "console":
                ran += _run_session(page, block, work, env)
    assert ran >= 15
    assert (work / "playroom.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (work / "playroom.trig").stat().st_size > 0
    assert (DOCS / "playroom.png").is_file(), "the page shows docs/playroom.png: keep it"


def _run_session(page: Path, block: Block, work: Path, env: dict[str, str]) -> int:
    ran = 0
    for command in commands(block):
        result = subprocess.run(
            ["bash", "-o", "pipefail", "-c", command.command], cwd=work, env=env,
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=TIMEOUT_S,
            check=False,
        )
        where = f"{page.name}:{command.line}: $ {command.command}"
        if result.returncode != 0:
            pytest.fail(f"{where}\nexit code {result.returncode}\n{result.stdout}")
        output = result.stdout
        if not output_matches(command.expected, output):
            expected = "\n".join(command.expected)
            pytest.fail(f"{where}\n--- the page says:\n{expected}\n--- bahis printed:\n{output}")
        ran += 1
    return ran
