"""Reading the documentation's Markdown as the tests need it: fenced blocks, links, headings.

The tutorial's convention (docs/getting-started.md):

- a fenced block with a ``title="NAME"`` is a file the tutorial writes (``NAME`` in the working
  directory, its body as it is);
- a ``console`` block is commands and their output: a line starting with ``$ `` is a command,
  the lines after it, up to the next command, are what it prints (a line ``...`` stands for any
  number of lines).
"""

from __future__ import annotations

import re
import unicodedata
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"
README = ROOT / "README.md"

_FENCE = re.compile(r"^(?P<fence>`{3,}|~{3,})\s*(?P<info>.*)$")
_TITLE = re.compile(r'title="(?P<title>[^"]+)"')
_LINK = re.compile(r"!?\[(?:[^\]\[]|\[[^\]]*\])*\]\((?P<target>[^)\s]+)(?:\s+\"[^\"]*\")?\)")
_HEADING = re.compile(r"^(#{1,6})\s+(?P<text>.+?)\s*#*\s*$")


@dataclass(frozen=True)
class Block:
    """One fenced block: its language, its ``title`` (a file name) if any, its text, its line."""

    lang: str
    title: str | None
    body: str
    line: int


@dataclass(frozen=True)
class Command:
    """One ``$ `` line of a console block and the output lines written under it."""

    command: str
    expected: tuple[str, ...]
    line: int


def documents() -> list[Path]:
    """The shipped Markdown: README.md and every page under docs/."""
    return [README, *sorted(DOCS.rglob("*.md"))]


def blocks(path: Path) -> list[Block]:
    """The fenced blocks of a Markdown file, in order (nested fences are not used)."""
    found: list[Block] = []
    fence: str | None = None
    info = ""
    start = 0
    body: list[str] = []
    for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        match = _FENCE.match(line)
        if fence is None and match:
            fence, info, start, body = match.group("fence"), match.group("info"), number, []
        elif fence is not None and line.strip() == fence:
            lang = info.split()[0] if info.split() else ""
            title = _TITLE.search(info)
            found.append(Block(lang, title.group("title") if title else None,
                               "\n".join(body) + "\n", start))
            fence = None
        elif fence is not None:
            body.append(line)
    return found


def commands(block: Block) -> list[Command]:
    """The commands of a console block with their expected output."""
    result: list[Command] = []
    current: str | None = None
    expected: list[str] = []
    line = block.line
    for offset, text in enumerate(block.body.splitlines(), 1):
        if text.startswith("$ "):
            if current is not None:
                result.append(Command(current, tuple(expected), line))
            current, expected, line = text[2:], [], block.line + offset
        elif current is not None:
            expected.append(text)
    if current is not None:
        result.append(Command(current, tuple(expected), line))
    return result


def output_matches(expected: tuple[str, ...], actual: str) -> bool:
    """Whether the output is the expected lines (trailing spaces aside), where a line ``...``
    stands for any number of lines."""
    pattern = []
    for line in expected:
        if line.strip() == "...":
            pattern.append(r"(?:.*\n)*?")
        else:
            pattern.append(re.escape(line.rstrip()) + r"[ \t]*\n")
    text = "".join(line.rstrip() + "\n" for line in actual.splitlines())
    return re.fullmatch("".join(pattern), text) is not None


def without_code(text: str) -> str:
    """The Markdown with fenced blocks blanked (lines kept, so line numbers stay right)."""
    lines = text.splitlines()
    fence: str | None = None
    for i, line in enumerate(lines):
        match = _FENCE.match(line)
        if fence is None and match:
            fence = match.group("fence")
            lines[i] = ""
        elif fence is not None:
            if line.strip() == fence:
                fence = None
            lines[i] = ""
    return "\n".join(lines)


def links(path: Path) -> list[tuple[int, str]]:
    """``(line, target)`` of every Markdown link and image outside code."""
    found = []
    for number, line in enumerate(without_code(path.read_text(encoding="utf-8")).splitlines(), 1):
        line = re.sub(r"`[^`]*`", "", line)
        found += [(number, m.group("target")) for m in _LINK.finditer(line)]
    return found


def slug(text: str) -> str:
    """The anchor MkDocs (Python-Markdown's ``toc``) gives a heading."""
    text = re.sub(r"`([^`]*)`", r"\1", text)
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", text)
    text = unicodedata.normalize("NFKD", text).encode("ascii", "ignore").decode("ascii")
    text = re.sub(r"[^\w\s-]", "", text).strip().lower()
    return re.sub(r"[-\s]+", "-", text)


def anchors(path: Path) -> set[str]:
    """The heading anchors of a Markdown file."""
    found = set()
    for line in without_code(path.read_text(encoding="utf-8")).splitlines():
        match = _HEADING.match(line)
        if match:
            found.add(slug(match.group("text")))
    return found
