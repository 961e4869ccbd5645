"""YAML with lines: libyaml's composer and PyYAML's give the same trees and the same problems,
and a PyYAML without libyaml still reads every file."""

from __future__ import annotations

from dataclasses import fields
from pathlib import Path
from typing import cast

import pytest
import yaml

from scenarios.errors import ScenarioError
from scenarios.format.loader import DATA_DIR, LoaderConfig, load_scenario
from scenarios.format.yaml_lines import YamlParser, parse_yaml, yaml_loader

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"

TRICKY = {
    "anchors and merge keys": "base: &b {x: 1, y: [a, 'b', \"c\"]}\nuse: {<<: *b, y: 2}\n",
    "words YAML 1.1 reads as booleans": "a: on\nb: 'on'\nc: NO\nd: ~\ne: 2026-12-16\n",
    "block scalars and collections": "a: |\n  two\n  lines\nb: >\n  folded\nc:\n  - 1\n"
                                     "  - [2.5, .inf]\n  - {k: v}\n",
    "duplicate keys": "a: 1\nb: 2\na: 3\n",
    "a list as a key": "? [a, b]\n: 1\n",
    "a recursive alias": "loop: &l [*l]\n",
    "an unknown tag": "a: !thing 1\n",
    "an unclosed mapping": "a: {b: 1\nc: 2\n",
    "a tab": "a:\n\t- b\n",
    "an undefined alias": "a: *nowhere\n",
    "empty": "# nothing\n",
}


@pytest.mark.skipif(not yaml.__with_libyaml__, reason="PyYAML without libyaml")
@pytest.mark.parametrize("text", list(TRICKY.values()), ids=list(TRICKY))
def test_libyaml_and_pyyaml_give_the_same_tree_and_problems(text):
    assert parse_yaml(text, "f.yaml", "libyaml") == parse_yaml(text, "f.yaml", "python")


@pytest.mark.skipif(not yaml.__with_libyaml__, reason="PyYAML without libyaml")
@pytest.mark.parametrize("path", [*sorted(DATA_DIR.glob("*.yaml")),
                                  *sorted(EXAMPLES.glob("*.yaml"))], ids=lambda p: p.name)
def test_the_bundled_files_read_the_same_with_either(path):
    text = path.read_text(encoding="utf-8")
    assert parse_yaml(text, path.name, "libyaml") == parse_yaml(text, path.name, "python")
    scenario = load_scenario(path)
    python = load_scenario(path, domain=scenario.domain, config=LoaderConfig(yaml_parser="python"))
    assert all(getattr(python, f.name) == getattr(scenario, f.name) for f in fields(scenario))


def test_a_syntax_error_is_located_in_pyyaml_words():
    root, problems = parse_yaml("a: {b: 1\nc: 2\n", "f.yaml")
    assert root is None
    assert [str(p) for p in problems] == [
        "f.yaml:2: invalid YAML: expected ',' or '}', but got ':'"]  # libyaml: "did not find
    # expected ',' or '}'", without what it found


def test_without_libyaml_auto_reads_with_pyyaml_and_libyaml_is_refused(monkeypatch):
    monkeypatch.setattr(yaml, "__with_libyaml__", False)
    assert yaml_loader("auto") is yaml.SafeLoader
    root, problems = parse_yaml("a: [1, 2]\n", "f.yaml")
    assert root is not None and root.get("a").line == 1 and problems == []
    with pytest.raises(ScenarioError, match="built without libyaml"):
        yaml_loader("libyaml")
    with pytest.raises(ScenarioError, match="expected one of auto, libyaml, python"):
        yaml_loader(cast(YamlParser, "c"))
