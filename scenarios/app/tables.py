"""Plain-text tables for the command line (the ``--json`` forms are built in
`scenarios.app.cli`)."""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any


def table(headers: Sequence[str], rows: Iterable[Sequence[Any]]) -> str:
    """Left-aligned columns separated by two spaces, with a header rule.

    >>> print(table(["a", "bb"], [["x", None]]))
    a  bb
    -  --
    x  -
    """
    cells = [[("-" if value is None else str(value)) for value in row] for row in rows]
    widths = [len(h) for h in headers]
    for row in cells:
        widths = [max(w, len(c)) for w, c in zip(widths, row, strict=True)]

    def line(values: Sequence[str]) -> str:
        return "  ".join(v.ljust(w) for v, w in zip(values, widths, strict=True)).rstrip()

    return "\n".join([line(headers), line(["-" * w for w in widths]), *map(line, cells)])


def facts_table(facts: Mapping[str, Sequence[Sequence[str]]]) -> str:
    """One section per agent graph; a derived fact (four elements) names its rule."""
    sections = []
    for agent, rows in facts.items():
        if any(len(row) > 3 for row in rows):
            body = table(["subject", "relation", "object", "derived by"],
                         [[*row[:3], row[3] if len(row) > 3 else None] for row in rows])
        else:
            body = table(["subject", "relation", "object"], rows) if rows else "(no facts)"
        sections.append(f"{agent}\n{body}")
    return "\n\n".join(sections)


def marked_facts(kb: Any, agent: str | None) -> dict[str, list[list[str]]]:
    """Every fact of the agents' graphs for ``bahis facts``: the domain's relations
    (`KnowledgeBase.facts`) and the dynamic properties the rules derive, sorted; a derived fact
    nobody asserted has the rule's name as a fourth element (``["BROWN_BOOK", "inZone",
    "PRIVATE_ZONE", "things are in the zone of their room"]``), an asserted one has three."""
    facts = kb.facts(agent)
    inferred = kb.inferences(agent, dynamic=True)
    result: dict[str, list[list[str]]] = {}
    for name, rows in facts.items():
        rules = {(i.subject, i.relation, i.object): i.rule for i in inferred.get(name, [])}
        found = {tuple(fact): [*fact, *([rules[tuple(fact)]] if tuple(fact) in rules else [])]
                 for fact in rows}
        for key, rule in rules.items():
            found.setdefault(key, [*key, rule])
        result[name] = [found[key] for key in sorted(found)]
    return result


def divergence_table(divergences: Sequence[Any]) -> str:
    """One row per divergent fact; ``-`` where a side holds no value (a withdrawn belief)."""
    if not divergences:
        return "no divergent beliefs"
    return table(
        ["agent", "subject", "property", "robot believes", "agent believes"],
        [[d.agent, d.subject, d.property, d.robot_value, d.agent_value] for d in divergences],
    )


def rows_table(rows: Sequence[Mapping[str, Any]]) -> str:
    """SPARQL SELECT results."""
    if not rows:
        return "(no results)"
    headers = list(rows[0])
    return table(headers, [[row.get(h) for h in headers] for row in rows])
