"""The shipped text stands on its own: README.md and docs/ link only to files of the repository,
name only files that exist, refer to nothing outside it (contract notes, design notes, issue
numbers), and every API page documents names that exist. The shipped code (docstrings,
comments, the texts it writes such as report.md) and data files do not either, and carry no
timing figures outside the benchmarks: those belong to the benchmarks' output and to
docs/performance.md.
"""

from __future__ import annotations

import importlib
import re
from pathlib import Path

import pytest
import yaml
from markdown_blocks import DOCS, README, ROOT, anchors, documents, links, without_code

OUTSIDE = re.compile(
    r"\.\./shared|\bspec/\w+\.md|\bDESIGN\.md|\bLIBRARIES\.md|\bSTYLE\.md|/tmp/bahis"
    r"|\bissues? #?\d+|\bissue \d+",
    re.IGNORECASE,
)
"""What only the team's own notes outside the repository (or its tracker) could explain."""

DATED_TIMING = re.compile(
    r"\b20\d\d-\d\d-\d\d\b|\b\d+(?:\.\d+)?\s?(?:ms|µs|us)\b"
    r"|\b(?:took|takes|take|costs?|about|~)\s*~?\d+(?:\.\d+)?\s?(?:s|seconds|min|minutes)\b"
    r"|\b\d+(?:\.\d+)?\s?s (?:wall|on (?:this|two|a|the)\b)",
    re.IGNORECASE,
)
"""A date, or a duration (in ms/µs, or seconds something took): measurements belong to the
benchmarks' output and docs/performance.md. Durations that are parameters ("a 0.3 s window",
"a 90 s budget") do not match."""

REPO_PATH = re.compile(r"`((?:[\w.-]+/)+[\w.-]+\.(?:py|md|ttl|yaml|yml|toml|rq))`")
"""A path in backticks (``examples/kitchen.yaml``): it must exist in the repository."""

SHIPPED_CODE = ("ontology", "kb", "reasoner", "his", "scenarios", "examples", "benchmarks")
MEASURING_CODE = ("benchmarks",)
"""Where timings belong: the benchmarks print them."""


def _relative(path: Path) -> str:
    return str(path.relative_to(ROOT))


@pytest.mark.parametrize("document", documents(), ids=_relative)
def test_links_resolve_inside_the_repository(document: Path):
    broken = []
    for line, target in links(document):
        if re.match(r"^[a-z][a-z0-9+.-]*:", target):  # http:, https:, mailto:
            continue
        path_part, _, anchor = target.partition("#")
        resolved = (document.parent / path_part).resolve() if path_part else document
        where = f"{_relative(document)}:{line}: {target}"
        if not resolved.is_relative_to(ROOT):
            broken.append(f"{where}: outside the repository")
        elif not resolved.exists():
            broken.append(f"{where}: no such file")
        elif document.is_relative_to(DOCS) and not resolved.is_relative_to(DOCS):
            broken.append(f"{where}: a docs page may only link inside docs/ (the site has no "
                          "other files)")
        elif anchor and resolved.suffix == ".md" and anchor not in anchors(resolved):
            broken.append(f"{where}: no heading #{anchor} there")
    assert not broken, "\n".join(broken)


@pytest.mark.parametrize("document", documents(), ids=_relative)
def test_named_files_exist(document: Path):
    text = document.read_text(encoding="utf-8")
    missing = [name for name in REPO_PATH.findall(without_code(text))
               if not (ROOT / name).exists()]
    assert not missing, f"{_relative(document)} names files that do not exist: {missing}"


@pytest.mark.parametrize("document", [*documents(), ROOT / "mkdocs.yml"], ids=_relative)
def test_no_reference_outside_the_repository(document: Path):
    found = [f"{_relative(document)}:{n}: {line.strip()}"
             for n, line in enumerate(document.read_text(encoding="utf-8").splitlines(), 1)
             if OUTSIDE.search(line)]
    assert not found, "\n".join(found)


def test_readme_points_into_the_docs():
    targets = {target.partition("#")[0] for _, target in links(README)}
    for page in ("docs/getting-started.md", "docs/scenario-format.md", "docs/ontology.md",
                 "docs/cli.md", "docs/beliefs.md", "docs/experiment.md"):
        assert page in targets, f"README.md does not link to {page}"


def _nav_pages(nav: list) -> list[str]:
    pages = []
    for entry in nav:
        value = next(iter(entry.values())) if isinstance(entry, dict) else entry
        pages += _nav_pages(value) if isinstance(value, list) else [value]
    return pages


def test_every_page_is_in_the_navigation():
    config = yaml.safe_load((ROOT / "mkdocs.yml").read_text(encoding="utf-8"))
    nav = set(_nav_pages(config["nav"]))
    pages = {str(p.relative_to(DOCS)) for p in DOCS.rglob("*.md")}
    assert pages == nav, f"pages not in nav: {pages - nav}; nav entries without page: {nav - pages}"


def _api_identifiers() -> list[tuple[str, str]]:
    found = []
    for page in sorted((DOCS / "api").glob("*.md")):
        for line in page.read_text(encoding="utf-8").splitlines():
            if line.startswith("::: "):
                found.append((page.name, line[4:].strip()))
    return found


@pytest.mark.parametrize("page, identifier", _api_identifiers())
def test_api_pages_document_names_that_exist(page: str, identifier: str):
    """After a rename, the API page must follow (mkdocstrings would fail the strict build)."""
    parts = identifier.split(".")
    for cut in range(len(parts), 0, -1):
        try:
            target = importlib.import_module(".".join(parts[:cut]))
        except ModuleNotFoundError:
            continue
        for attribute in parts[cut:]:
            assert hasattr(target, attribute), f"{page}: {identifier}: no {attribute}"
            target = getattr(target, attribute)
        return
    pytest.fail(f"{page}: {identifier}: no such module")


def shipped_code_references() -> tuple[list[str], list[str]]:
    """``file:line: text`` of the shipped code's and data's references outside the repository,
    and of its timing figures outside the benchmarks."""
    outside, timings = [], []
    for package in SHIPPED_CODE:
        for path in sorted((ROOT / package).rglob("*")):
            if path.suffix not in (".py", ".ttl", ".yaml", ".yml", ".json", ".rq", ".html"):
                continue
            for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
                where = f"{_relative(path)}:{n}: {line.strip()}"
                if OUTSIDE.search(line):
                    outside.append(where)
                if DATED_TIMING.search(line) and package not in MEASURING_CODE:
                    timings.append(where)
    return outside, timings


def test_shipped_code_refers_to_nothing_outside_the_repository():
    """Docstrings, comments, generated texts (report.md) and data-file headers say the thing
    itself or point to a page of docs/, never to the team's notes or an issue number."""
    outside, _ = shipped_code_references()
    assert not outside, (f"{len(outside)} lines of shipped code refer outside the repository "
                         "or to issue numbers:\n" + "\n".join(outside))


def test_shipped_code_carries_no_timing_figures():
    """A figure in a docstring goes stale silently; the benchmarks print theirs and
    docs/performance.md records why the code is shaped as it is."""
    _, timings = shipped_code_references()
    assert not timings, (f"{len(timings)} lines of shipped code carry dates or timings:\n"
                         + "\n".join(timings))


@pytest.mark.parametrize("line, expected", [
    ("see spec/scenario.md", True), ("(issue 5)", True), ("issues #12", True),
    ("DESIGN.md, Geometry", True), ("the ../shared notes", True),
    ("see docs/scenario-format.md", False), ("tissue 5 boxes", False),
])
def test_outside_pattern(line: str, expected: bool):
    assert bool(OUTSIDE.search(line)) is expected


@pytest.mark.parametrize("line, expected", [
    ("a restore took 40 us more", True), ("it takes 41 s on two cores", True),
    ("1.07 ms on this machine", True), ("(CPU time, 2026-12-12)", True),
    ("about 25 s on two idle cores", True), ("a 0.3 s window", False),
    ("240 per configuration at 90 s", False), ("within 1 m", False),
])
def test_timing_pattern(line: str, expected: bool):
    assert bool(DATED_TIMING.search(line)) is expected
