"""docs/cli.md documents every command of ``bahis`` and every flag each one takes, as
``bahis COMMAND --help`` lists them, so a new flag cannot go undocumented."""

from __future__ import annotations

import re

import pytest
from markdown_blocks import DOCS

from scenarios.app.cli import main

CLI_PAGE = (DOCS / "cli.md").read_text(encoding="utf-8")


def _help(capsys, *argv: str) -> str:
    with pytest.raises(SystemExit) as stop:
        main([*argv, "--help"])
    assert stop.value.code == 0
    return capsys.readouterr().out


def _commands(capsys) -> list[str]:
    text = _help(capsys)
    listed = re.search(r"\{([a-z,]+)\}", text)
    if listed:
        return listed.group(1).split(",")
    section = text.split("positional arguments:", 1)[1].split("options:", 1)[0]
    return re.findall(r"^    ([a-z]+)\b", section, flags=re.MULTILINE)


def test_every_command_has_a_section(capsys):
    commands = _commands(capsys)
    assert "chat" in commands and "evaluate" in commands
    missing = [c for c in commands if not re.search(rf"^## {c}$", CLI_PAGE, re.MULTILINE)]
    assert not missing, f"docs/cli.md has no section for: {missing}"


def test_every_flag_is_documented(capsys):
    undocumented = []
    for command in _commands(capsys):
        section = CLI_PAGE.split(f"\n## {command}\n", 1)[-1].split("\n## ", 1)[0]
        for flag in sorted(set(re.findall(r"(?<![\w-])--[a-z][a-z-]*", _help(capsys, command)))):
            if flag != "--help" and f"`{flag}" not in section and f"[{flag}" not in section:
                undocumented.append(f"{command} {flag}")
    assert not undocumented, f"docs/cli.md does not document: {undocumented}"
