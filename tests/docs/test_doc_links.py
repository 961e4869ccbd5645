"""The shipped text stands on its own: README.md and docs/ link only to files of the repository,
name only files that exist, refer to nothing outside it (contract notes, design notes, issue
numbers), and every API page documents names that exist.

The same references in the code's docstrings and comments are reported (a warning in the test
summary), not failed on yet.
"""

from __future__ import annotations

import importlib
import re
import warnings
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

DATED_TIMING = re.compile(r"\b20\d\d-\d\d-\d\d\b|\b\d+(?:\.\d+)?\s?(?:ms|µs)\b")
"""A date, or a duration in ms/µs: measurements belong to the benchmarks' output."""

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
    """``file:line: text`` of the code's references outside the repository, and of its dated
    timing figures (for the report below)."""
    outside, timings = [], []
    for package in SHIPPED_CODE:
        for path in sorted((ROOT / package).rglob("*.py")):
            for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
                where = f"{_relative(path)}:{n}: {line.strip()}"
                if OUTSIDE.search(line):
                    outside.append(where)
                if DATED_TIMING.search(line) and package not in MEASURING_CODE:
                    timings.append(where)
    for path in sorted((ROOT / "ontology" / "data").glob("*.ttl")) + sorted(
            (ROOT / "scenarios" / "data").glob("*.yaml")) + sorted(
            (ROOT / "examples").glob("*.yaml")):
        for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            if OUTSIDE.search(line):
                outside.append(f"{_relative(path)}:{n}: {line.strip()}")
    return outside, timings


def test_report_references_in_the_code():
    """Not a failure yet: the code's docstrings and comments still cite the team's notes."""
    outside, timings = shipped_code_references()
    if outside:
        warnings.warn(f"{len(outside)} lines of shipped code refer outside the repository or to "
                      "issue numbers:\n" + "\n".join(outside), stacklevel=1)
    if timings:
        warnings.warn(f"{len(timings)} lines of shipped code carry dates or timings:\n"
                      + "\n".join(timings), stacklevel=1)
