"""pytest can be pointed at several test folders at once, as a contributor does when working
on two packages, and collects what each gives alone."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _collected(*folders: str) -> tuple[int, str]:
    """The return code of ``pytest --collect-only`` over the folders, and its output."""
    done = subprocess.run(
        [sys.executable, "-m", "pytest", "--collect-only", "-q", "-p", "no:cacheprovider",
         *folders],
        cwd=ROOT, capture_output=True, text=True, timeout=120,
    )
    return done.returncode, done.stdout + done.stderr


def test_two_folders_with_their_own_conftest_collect_together() -> None:
    folders = ("tests/ontology", "tests/scenarios/app/speech")  # each has a conftest.py
    code, output = _collected(*folders)
    assert code == 0, output
    for folder in folders:
        assert f"{folder}/" in output
