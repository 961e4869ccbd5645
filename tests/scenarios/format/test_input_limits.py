"""The loader's limits on what a scenario file may hold: each crossed limit is one located
problem, found before anything is composed, and each limit is configurable."""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from scenarios.format.loader import LoaderConfig, load_scenario, validate_scenario
from scenarios.format.yaml_lines import YamlLimits, parse_yaml


@pytest.mark.parametrize("parser", ["libyaml", "python"])
def test_deep_nesting_is_refused_at_its_line(parser: str) -> None:
    text = "a: 1\nb: " + "[" * 150 + "]" * 150 + "\n"
    root, problems = parse_yaml(text, "f.yaml", parser)  # type: ignore[arg-type]
    assert root is None and len(problems) == 1
    assert str(problems[0]) == ("f.yaml:2: YAML document beyond the loader's limits: nested "
                                "deeper than 100 levels (max_depth)")
    root, problems = parse_yaml(text, "f.yaml", parser, YamlLimits(max_depth=200))  # type: ignore[arg-type]
    assert root is not None and not problems


@pytest.mark.parametrize("parser", ["libyaml", "python"])
def test_a_merge_bomb_is_refused_without_being_expanded(parser: str) -> None:
    lines = ["m0: &m0 {a: 1, b: 2}"]
    lines += [f"m{i}: &m{i} {{<<: [*m{i - 1}, *m{i - 1}], k{i}: {i}}}" for i in range(1, 40)]
    started = time.perf_counter()
    root, problems = parse_yaml("\n".join(lines) + "\n", "f.yaml", parser)  # type: ignore[arg-type]
    assert time.perf_counter() - started < 2.0  # 2**39 values if it were expanded
    assert root is None and "more than 1,000,000 values" in problems[0].message
    assert problems[0].line is not None and problems[0].line < 40


def test_aliases_are_counted_and_shared_anchors_still_work() -> None:
    text = "base: &b {x: 1}\nitems: [" + ", ".join(["*b"] * 20) + "]\n"
    root, problems = parse_yaml(text, "f.yaml")
    assert root is not None and not problems
    _, problems = parse_yaml(text, "f.yaml", limits=YamlLimits(max_aliases=19))
    assert "more than 19 aliases (max_aliases)" in problems[0].message
    _, problems = parse_yaml(text, "f.yaml", limits=YamlLimits(max_nodes=50))
    assert "more than 50 values" in problems[0].message


def test_a_nul_byte_is_a_located_problem_with_either_composer() -> None:
    for parser in ("libyaml", "python"):
        root, problems = parse_yaml("a: 1\nb: x\x00y\n", "f.yaml", parser)  # type: ignore[arg-type]
        assert root is None and problems[0].line == 2
        assert "0x0000 is not allowed" in problems[0].message


def test_an_oversized_file_is_refused_before_it_is_read(tmp_path: Path) -> None:
    path = tmp_path / "big.yaml"
    path.write_text("ontology: flat\n" + "# padding\n" * 2000, encoding="utf-8")
    problems = validate_scenario(path, config=LoaderConfig(limits=YamlLimits(max_bytes=10_000)))
    assert [p.message for p in problems] == [
        "too large: 20,015 bytes, more than the 10,000 a scenario file may have "
        "(LoaderConfig.limits.max_bytes)"]


def test_huge_numbers_are_a_problem_not_a_crash(tmp_path: Path) -> None:
    flat = (Path(__file__).resolve().parents[3] / "scenarios" / "data" / "flat.yaml")
    text = flat.read_text(encoding="utf-8")
    path = tmp_path / "huge.yaml"
    path.write_text(text.replace("position: [2.0, 3.0]", "position: [1" + "0" * 320 + ", 3.0]")
                    .replace("yaw_deg: 0", "yaw_deg: " + "7" * 5000), encoding="utf-8")
    messages = [str(p) for p in validate_scenario(path)]
    assert any("furniture[0].position: expected a list of 2 numbers, got 1000" in m
               and "(321 characters)" in m for m in messages)
    assert any("agents.robot.yaw_deg: invalid value: Exceeds the limit" in m for m in messages)
    assert all(len(m) < 300 for m in messages)


def test_the_bundled_scenario_is_far_inside_the_limits() -> None:
    tight = LoaderConfig(limits=YamlLimits(max_depth=8, max_aliases=0, max_nodes=2_000))
    assert load_scenario("flat", config=tight).name == "flat-swap"
