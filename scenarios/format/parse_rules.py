"""``rules:``: the SPARQL CONSTRUCT rule files a scenario adds to its ontology's rules.

Each item is a path relative to the scenario file; each file holds CONSTRUCT queries
(`ontology.rules.construct`). A file that cannot be read, a query that does not parse or is no
Horn rule, a template variable the WHERE clause does not bind, and a property or class the
ontology does not declare are problems of the ``rules:`` entry, whose message names the rule
file, the line and the rule (``rules[0]: areas.rq:3: rule NAME: unknown property ...``).
"""

from __future__ import annotations

from pathlib import Path

from kb.queries import user_prefixes
from ontology.errors import RuleError
from ontology.rules import Rule, declared_terms, read_rule_file, undeclared
from scenarios.format.context import Context
from scenarios.format.fields import child
from scenarios.format.yaml_lines import YNode


def read_rules(ctx: Context, node: YNode | None, namespace: str | None) -> list[Rule]:
    """The rules of every file listed under ``rules:``, in order."""
    items = ctx.checker.items(node, "rules", "a list of rule files (SPARQL CONSTRUCT)")
    if not items or ctx.domain is None:
        return []
    prefixes = user_prefixes(namespace or ctx.domain.namespace)
    properties, classes = declared_terms(ctx.domain.graph)
    rules: list[Rule] = []
    for i, item in enumerate(items):
        path_text = ctx.checker.string(item, child("rules", i), "a rule file path (.rq)")
        if path_text is None:
            continue
        path = Path(path_text).expanduser()
        if not path.is_absolute():
            path = ctx.base_dir / path
        try:
            found = read_rule_file(path, path_text, prefixes)
        except RuleError as error:
            ctx.report(item.line, child("rules", i), str(error))
            continue
        for rule in found:
            problem = undeclared(rule, properties, classes)
            if problem:
                ctx.report(item.line, child("rules", i),
                           str(RuleError(path_text, rule.name, problem)))
            else:
                rules.append(rule)
    return rules
