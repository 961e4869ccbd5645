"""Benchmark of the rule engines: full closure and one perception update, per agent graph.

Four engines close the same inputs (the domain's OWL 2 RL axioms and SWRL rules plus a
scenario's CONSTRUCT rules; the static graph; each agent's asserted facts), each agent's graph
on its own with the static graph (merged, the robot's and a human's facts are inconsistent):

- ``incremental``: bahis's engine (`kb.rules`): semi-naive insertion and DRed deletion over
  per-graph hash indexes, in Python;
- ``sparql-update``: the same rules compiled to SPARQL ``INSERT { GRAPH g {head} } WHERE
  {body}`` updates executed by Oxigraph until nothing new follows; an update deletes the
  graph's derived triples and runs them again (SPARQL has no incremental deletion);
- ``reasonable``: the Rust OWL 2 RL reasoner (``reasonable`` on the package index), on the
  TBox, the static triples and the graph's triples; an update replaces the base triples, which
  its incremental mode cannot do for a removal: it re-materialises;
- ``owlrl``: RDFLib's OWL 2 RL closure (pure Python); an update recomputes.

(``reasonable`` and ``owlrl`` implement all of OWL 2 RL, so they derive more than the rules
bahis reads, e.g. ``owl:sameAs`` reflexivity; that only favours the others.) Plus
``incremental+store``: the update through a real `KnowledgeBase` on Oxigraph, closure and
store write together, as the simulation and the reasoner pay it.

Worlds: ``flat`` (the bundled scenario after its event script) and generated kitchens of 100
and 1000 objects with 3 humans (objects on counters and tables or in cupboards, in rooms,
next to a neighbour; each human believes 10% of them elsewhere). One update: an object moves
to another support; the robot's graph and one human's change.

Prints one JSON line per (world, engine, case)::

    {"name": "rules", "engine": "incremental", "world": "kitchen", "objects": 100,
     "humans": 3, "case": "update", "median_s": ..., "runs": ..., "triples": ...}

then one acceptance line: the incremental update at 100 objects x 3 humans within 2 ms, and
at 1000 objects not more than twice that (the cost does not grow with what did not change).

Usage: ``python benchmarks/bench_rules.py [--quick] [--owlrl-upto N]`` (``--quick``: 100
objects, fewer runs, owlrl on the flat only; ``--owlrl-upto N``: owlrl only on worlds of at most
N objects).
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np
from rdflib import Graph, URIRef
from rdflib.term import Node

from kb import KBConfig, KnowledgeBase
from kb.graphs import individual_triples
from kb.queries import user_prefixes
from kb.rules import Program, RuleEngine, domain_rules
from kb.rules.index import Triple
from ontology import load_domain
from ontology.domain import Domain
from ontology.rules import Rule, Var
from ontology.rules.construct import _chunks, _rules
from ontology.vocabulary import GRAPH_ROBOT, GRAPH_STATIC, ORO, agent_graph

HUMANS = ("H0", "H1", "H2")
KITCHEN_RULES = """
# rule: things on a counter are in the preparation area
CONSTRUCT { ?x ex:inArea ex:PREPARATION_AREA } WHERE { ?x oro:isOn ?f . ?f a ex:Counter }
#---
# rule: things in a cupboard are in storage
CONSTRUCT { ?x ex:inArea ex:STORAGE_AREA } WHERE { ?x oro:isIn ?f . ?f a ex:Cupboard }
"""


@dataclass
class World:
    """The inputs every engine closes: rules, TBox, static ABox, each graph's asserted facts,
    and one update (the triples it adds and removes in two graphs)."""

    name: str
    objects: int
    domain: Domain
    rules: tuple[Rule, ...]
    static: list[Triple]
    graphs: dict[URIRef, set[Triple]]
    update: dict[URIRef, tuple[list[Triple], list[Triple]]] = field(default_factory=dict)
    kb_factory: Callable[[], tuple[KnowledgeBase, Callable[[], None]]] | None = None


# ---------------------------------------------------------------------- worlds
def _static_of(kb: KnowledgeBase, domain: Domain) -> list[Triple]:
    """The static ABox: every individual's materialised types (as the KB writes them)."""
    triples: list[Triple] = []
    for name in kb.individuals():
        cls = domain.cls(kb.class_of(name))
        triples += [t for t in individual_triples(domain.iri(name), cls, (), ())]
    triples += [(s, p, o) for s, p, o in domain.graph if isinstance(s, URIRef)]
    return triples


def _facts(kb: KnowledgeBase, agent: str, domain: Domain) -> set[Triple]:
    return {(domain.iri(f.subject), domain.relation(f.relation).iri, domain.iri(f.object))
            for f in kb.facts(agent)[agent]}


def flat_world() -> World:
    from scenarios.world.situation import Situation, load_scenario

    scenario = load_scenario("flat")
    situation = Situation(scenario)
    situation.play()
    kb, domain = situation.kb, scenario.domain
    graphs = {GRAPH_ROBOT: _facts(kb, kb.robot, domain)}
    graphs.update({agent_graph(h): _facts(kb, h, domain) for h in kb.humans})
    world = World("flat", len(kb.individuals()), domain, domain_rules(domain),
                  _static_of(kb, domain), graphs)
    moved = URIRef(domain.iri("BLUE_MUG"))
    _move(world, moved, domain.iri("KITCHEN_COUNTER"), agent_graph("BOB"))

    def factory() -> tuple[KnowledgeBase, Callable[[], None]]:
        fresh = Situation(scenario)
        fresh.play()
        k = fresh.kb
        toggle = [False]

        def update() -> None:
            toggle[0] = not toggle[0]
            where = "KITCHEN_COUNTER" if toggle[0] else "LIVING_ROOM_TABLE"
            room = "KITCHEN" if toggle[0] else "LIVING_ROOM"
            facts = {"BLUE_MUG": [("isOn", where), ("isIn", room)]}
            k.update_robot(facts, step=9)
            k.perceive("BOB", facts, step=9)

        return k, update

    world.kb_factory = factory
    return world


def kitchen_world(objects: int, seed: int = 0) -> World:
    """A generated kitchen: ``objects`` cups, plates and bowls over rooms of four pieces of
    furniture each (one per 25 objects), 3 humans."""
    rng = np.random.default_rng(seed)
    domain = load_domain("kitchen")
    prefixes = user_prefixes(domain.namespace)
    extra = tuple(r for chunk in _chunks(KITCHEN_RULES) for r in _rules(chunk, "bench", prefixes))
    kb = KnowledgeBase(domain, KBConfig(), rules=extra)
    rooms = max(1, objects // 25)
    supports: list[tuple[str, str]] = []
    containers: list[tuple[str, str]] = []
    for r in range(rooms):
        room = f"ROOM_{r}"
        kb.add_individual(room, "KitchenRoom")
        for kind, cls in (("C", "Counter"), ("T", "DiningTable"), ("K", "Cupboard"),
                          ("D", "Drawer")):
            name = f"{kind}{r}"
            kb.add_individual(name, cls)
            (containers if cls in ("Cupboard", "Drawer") else supports).append((name, room))
    furniture = supports + containers
    places: dict[str, tuple[str, str]] = {}
    for i in range(objects):
        name = f"OBJ_{i}"
        kb.add_individual(name, ("Cup", "Plate", "Bowl")[i % 3])
        places[name] = furniture[int(rng.integers(len(furniture)))]
    kb.add_robot("ROBOT")
    for human in HUMANS:
        kb.add_human(human)

    def facts_of(where: dict[str, tuple[str, str]]) -> dict[str, list[tuple[str, str]]]:
        by_place: dict[str, list[str]] = {}
        for obj, (place, _) in where.items():
            by_place.setdefault(place, []).append(obj)
        facts: dict[str, list[tuple[str, str]]] = {}
        for obj, (place, room) in where.items():
            relation = "isIn" if (place, room) in containers else "isOn"
            rows = [(relation, place), ("isIn", room)]
            neighbours = sorted(by_place[place])
            k = neighbours.index(obj)
            rows += [("isNextTo", n) for n in neighbours[max(0, k - 1):k + 2] if n != obj]
            facts[obj] = rows
        facts.update({f: [("isIn", room)] for f, room in furniture})
        return facts

    kb.update_robot(facts_of(places), step=1)
    for human in HUMANS:
        believed = dict(places)
        for obj in rng.choice(sorted(places), size=max(1, objects // 10), replace=False):
            believed[str(obj)] = furniture[int(rng.integers(len(furniture)))]
        kb.inject(human, facts_of(believed), step=1)
    graphs = {GRAPH_ROBOT: _facts(kb, "ROBOT", domain)}
    graphs.update({agent_graph(h): _facts(kb, h, domain) for h in HUMANS})
    world = World("kitchen", objects, domain, domain_rules(domain, extra), _static_of(kb, domain),
                  graphs)
    moved = domain.iri("OBJ_0")
    target = next(f for f, _ in supports if (moved, ORO.isOn, domain.iri(f)) not in
                  graphs[GRAPH_ROBOT])
    _move(world, moved, domain.iri(target), agent_graph("H0"))

    def factory() -> tuple[KnowledgeBase, Callable[[], None]]:
        toggle = [False]
        original = [(p, o) for p, o in facts_of(places)["OBJ_0"]]

        def update() -> None:
            toggle[0] = not toggle[0]
            rows = [("isOn", target), ("isIn", places["OBJ_0"][1])] if toggle[0] else original
            kb.update_robot({"OBJ_0": rows}, step=9)
            kb.perceive("H0", {"OBJ_0": rows}, step=9)

        return kb, update

    world.kb_factory = factory
    return world


def _move(world: World, obj: URIRef, support: URIRef, human: URIRef) -> None:
    """The update: ``obj`` is now on ``support`` only (its isOn/isIn-container/isNextTo
    facts go), in the robot's graph and ``human``'s."""
    for graph in (GRAPH_ROBOT, human):
        old = [t for t in world.graphs[graph] if t[0] == obj and t[1] != ORO.isIn]
        old += [t for t in world.graphs[graph] if t[0] == obj and t[1] == ORO.isIn
                and "ROOM" not in str(t[2]) and not str(t[2]).endswith(("KITCHEN", "ROOM"))]
        world.update[graph] = ([(obj, ORO.isOn, support)], old)


# ---------------------------------------------------------------------- engines
def run_incremental(world: World) -> tuple[Callable[[], int], Callable[[], None]]:
    program = Program(world.rules)
    state: dict[str, RuleEngine] = {}

    def full() -> int:
        engine = RuleEngine(program)
        derived = len(engine.load_static(world.static))
        for graph, triples in world.graphs.items():
            derived += len(engine.load_graph(graph, ((t, 1) for t in triples)))
        state["engine"] = engine
        return derived

    toggle = [False]

    def update() -> None:
        engine = state["engine"]
        toggle[0] = not toggle[0]
        for graph, (added, removed) in world.update.items():
            if toggle[0]:
                engine.update(graph, added, removed, 9)
            else:
                engine.update(graph, removed, added, 9)

    return full, update


def _sparql_term(term: Node | Var) -> str:
    if isinstance(term, Var):
        return f"?{term.name}"
    return term.n3()


def _atom_text(s: Node | Var, p: Node, o: Node | Var) -> str:
    return f"{_sparql_term(s)} {_sparql_term(p)} {_sparql_term(o)}"


def sparql_rules(rules: Sequence[Rule], graph: URIRef) -> list[str]:
    """Each rule as one SPARQL update inserting its new conclusions into ``graph`` (and into
    a companion graph of derived triples, so that an update can delete them)."""
    g, static, derived = graph.n3(), GRAPH_STATIC.n3(), URIRef(f"{graph}:derived").n3()
    texts = []
    ops = {"equal": "=", "notEqual": "!=", "lessThan": "<", "greaterThan": ">",
           "lessThanOrEqual": "<=", "greaterThanOrEqual": ">="}
    for rule in rules:
        body = " ".join(
            f"{{ GRAPH {g} {{ {_atom_text(a.subject, a.predicate, a.object)} }} }} UNION "
            f"{{ GRAPH {static} {{ {_atom_text(a.subject, a.predicate, a.object)} }} }}"
            for a in rule.body)
        tests = " ".join(f"FILTER({_sparql_term(t.left)} {ops[t.op]} {_sparql_term(t.right)})"
                         for t in rule.tests)
        for head in rule.head:
            h = _atom_text(head.subject, head.predicate, head.object)
            texts.append(
                f"INSERT {{ GRAPH {g} {{ {h} }} GRAPH {derived} {{ {h} }} }} WHERE {{ {body} "
                f"{tests} FILTER NOT EXISTS {{ GRAPH {g} {{ {h} }} }} "
                f"FILTER NOT EXISTS {{ GRAPH {static} {{ {h} }} }} }}")
    return texts


def run_sparql(world: World) -> tuple[Callable[[], int], Callable[[], None]]:
    import pyoxigraph as ox

    def quad(t: Triple, g: URIRef) -> ox.Quad:
        s, p, o = (ox.NamedNode(str(x)) if isinstance(x, URIRef) else ox.Literal(str(x))
                   for x in t)
        return ox.Quad(s, p, o, ox.NamedNode(str(g)))

    updates = {g: sparql_rules(world.rules, g) for g in world.graphs}
    static_updates = sparql_rules(world.rules, GRAPH_STATIC)
    state: dict[str, ox.Store] = {}

    def close(store: ox.Store, texts: list[str], graph: URIRef) -> None:
        count = f"SELECT (COUNT(*) AS ?n) WHERE {{ GRAPH <{graph}> {{ ?s ?p ?o }} }}"
        before = -1
        while True:
            for text in texts:
                store.update(text)
            now = int(next(iter(store.query(count)))["n"].value)
            if now == before:
                return
            before = now

    def full() -> int:
        store = ox.Store()
        store.extend([quad(t, GRAPH_STATIC) for t in world.static])
        for graph, triples in world.graphs.items():
            store.extend([quad(t, graph) for t in triples])
        close(store, [t.replace(f"<{GRAPH_STATIC}:derived>", f"<{GRAPH_STATIC}:d>")
                      for t in static_updates], GRAPH_STATIC)
        for graph in world.graphs:
            close(store, updates[graph], graph)
        state["store"] = store
        return len(store)

    toggle = [False]

    def update() -> None:
        store = state["store"]
        toggle[0] = not toggle[0]
        for graph, (added, removed) in world.update.items():
            add, remove = (added, removed) if toggle[0] else (removed, added)
            derived = f"<{graph}:derived>"
            store.update(f"DELETE {{ GRAPH <{graph}> {{ ?s ?p ?o }} }} WHERE {{ GRAPH {derived} "
                         f"{{ ?s ?p ?o }} }} ; CLEAR GRAPH {derived}")
            for t in remove:
                store.remove(quad(t, graph))
            store.extend([quad(t, graph) for t in add])
            close(store, updates[graph], graph)

    return full, update


def _graph_of(world: World, triples: Iterable[Triple]) -> Graph:
    g = Graph()
    for t in world.domain.graph:
        g.add(t)
    for t in world.static:
        g.add(t)
    for t in triples:
        g.add(t)
    return g


def _current(world: World, toggle: bool) -> dict[URIRef, set[Triple]]:
    """Each graph's asserted triples after the update (toggle) or before it."""
    found = {g: set(t) for g, t in world.graphs.items()}
    if toggle:
        for graph, (added, removed) in world.update.items():
            found[graph] = (found[graph] - set(removed)) | set(added)
    return found


def run_reasonable(world: World) -> tuple[Callable[[], int], Callable[[], None]]:
    import reasonable

    state: dict[URIRef, reasonable.PyReasoner] = {}

    def full() -> int:
        total = 0
        for graph, triples in world.graphs.items():
            reasoner = reasonable.PyReasoner()
            reasoner.from_graph(_graph_of(world, triples))
            total += len(reasoner.reason())
            state[graph] = reasoner
        return total

    toggle = [False]

    def update() -> None:
        toggle[0] = not toggle[0]
        current = _current(world, toggle[0])
        for graph in world.update:
            state[graph].update_graph(_graph_of(world, current[graph]))
            state[graph].reason()

    return full, update


def run_owlrl(world: World) -> tuple[Callable[[], int], Callable[[], None]]:
    import owlrl

    def close(triples: Iterable[Triple]) -> int:
        g = _graph_of(world, triples)
        owlrl.DeductiveClosure(owlrl.OWLRL_Semantics).expand(g)
        return len(g)

    def full() -> int:
        return sum(close(t) for t in world.graphs.values())

    toggle = [False]

    def update() -> None:
        toggle[0] = not toggle[0]
        current = _current(world, toggle[0])
        for graph in world.update:
            close(current[graph])

    return full, update


ENGINES: dict[str, Callable[[World], tuple[Callable[[], int], Callable[[], None]]]] = {
    "incremental": run_incremental,
    "sparql-update": run_sparql,
    "reasonable": run_reasonable,
    "owlrl": run_owlrl,
}


def timed(fn: Callable[[], object], runs: int) -> tuple[float, object]:
    times, result = [], None
    for _ in range(runs):
        start = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times), result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--owlrl-upto", type=int, default=None, metavar="N",
                        help="run owlrl only on worlds of at most N objects (it takes minutes "
                             "on the larger kitchens)")
    args = parser.parse_args()
    sizes = [100] if args.quick else [100, 1000]
    worlds: list[World] = [flat_world(), *(kitchen_world(n) for n in sizes)]
    results: dict[tuple[str, int, str, str], float] = {}
    for world in worlds:
        for engine, make in ENGINES.items():
            slow = engine == "owlrl" and world.name != "flat"  # one run: seconds each
            skipped = engine == "owlrl" and args.owlrl_upto is not None \
                and world.objects > args.owlrl_upto
            if (slow and args.quick) or skipped:
                continue
            full, update = make(world)
            full_runs = 1 if slow or world.objects >= 1000 else (3 if args.quick else 5)
            full_s, triples = timed(full, full_runs)
            update_runs = 1 if slow else (20 if engine == "incremental" else
                                          (3 if world.objects >= 1000 else 10))
            update_s, _ = timed(update, update_runs)
            for case, median, runs in (("full", full_s, full_runs),
                                       ("update", update_s, update_runs)):
                results[(world.name, world.objects, engine, case)] = median
                print(json.dumps({"name": "rules", "engine": engine, "world": world.name,
                                  "objects": world.objects, "humans": len(world.graphs) - 1,
                                  "case": case, "median_s": round(median, 6), "runs": runs,
                                  "triples": triples}), flush=True)
        if world.kb_factory is not None:
            kb, write = world.kb_factory()
            update_s, _ = timed(write, 41)
            results[(world.name, world.objects, "incremental+store", "update")] = update_s
            print(json.dumps({"name": "rules", "engine": "incremental+store",
                              "world": world.name, "objects": world.objects,
                              "humans": len(world.graphs) - 1, "case": "update",
                              "median_s": round(update_s, 6), "runs": 41}), flush=True)
    small = results[("kitchen", 100, "incremental", "update")]
    large = results.get(("kitchen", 1000, "incremental", "update"))
    print(json.dumps({
        "name": "acceptance", "engine": "incremental", "target_update_s": 0.002,
        "update_s_100x3": round(small, 6),
        "update_s_1000x3": round(large, 6) if large is not None else None,
        "meets_target": small <= 0.002 and (large is None or large <= 2 * max(small, 0.001)),
    }))


if __name__ == "__main__":
    main()
