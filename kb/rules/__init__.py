"""The rule engine of the knowledge base: every agent's closure, incrementally, per graph.

- `kb.rules.program`: rules (`ontology.rules`) compiled for incremental evaluation, indexed by
  the predicates they read and write; which properties are dynamic.
- `kb.rules.engine`: the closures of the static graph and of each agent graph, semi-naive
  insertion and DRed deletion (truth maintenance), one derivation kept per derived triple.
- `kb.rules.derivations`: asserted vs derived per subject, for the knowledge base's writes.
- `kb.rules.subscriptions`: patterns watched over an agent's graph, fired by what changed.

The engine was chosen by measurement (``benchmarks/bench_rules.py``, docs/rules.md): rules
compiled to SPARQL updates on Oxigraph, ``reasonable`` and ``owlrl`` recompute the closure and
cannot delete incrementally; this engine updates only one moved object's consequences, whatever
the number of objects that did not move.
"""

from kb.rules.derivations import Derivations, Plan
from kb.rules.engine import Change, RuleEngine, Support
from kb.rules.program import Program, domain_rules

__all__ = ["Change", "Derivations", "Plan", "Program", "RuleEngine", "Support", "domain_rules"]
