"""The README's Python snippets run as written (from a directory where ``examples/`` is the
repository's), so a renamed API cannot leave the README behind."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest
from markdown_blocks import README, ROOT, blocks

SNIPPETS = [block for block in blocks(README) if block.lang == "python"]


def test_the_readme_has_python_snippets():
    assert len(SNIPPETS) >= 2


@pytest.mark.parametrize("snippet", SNIPPETS, ids=lambda b: f"README.md:{b.line}")
def test_snippet_runs(tmp_path, snippet):
    (tmp_path / "examples").symlink_to(ROOT / "examples")
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), env.get("PYTHONPATH")]))
    result = subprocess.run([sys.executable, "-c", snippet.body], cwd=tmp_path, env=env,
                            capture_output=True, text=True, timeout=120, check=False)
    assert result.returncode == 0, f"README.md:{snippet.line}\n{result.stdout}{result.stderr}"
