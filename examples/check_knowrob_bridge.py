"""Check the KnowRob/SOMA bridge with the real SOMA files and HermiT: is a domain, with its
individuals and one agent's facts after a scenario, consistent with SOMA-OBJ + DUL + the bridge,
and is every class of the domain satisfiable there?

bahis never imports SOMA (it runs offline), so its bridge (ontology/data/alignment-knowrob.ttl)
only names SOMA's terms; whether those mappings agree with SOMA's own axioms (domains, ranges,
disjoint classes) only a reasoner that reads both can tell. This script puts them together:

1. copies ``SOMA-OBJ.owl``, ``SOMA.owl`` and ``DUL.owl`` from a clone of SOMA (its ``owl/``
   folder) into a temporary directory, pointing their imports at the copies (no download)
   and dropping their comment lines (HermiT's OWL API predates them);
2. writes the domain (core vocabulary, bridge, domain file), its individuals and one agent's
   graph after the scenario's events (the robot's, or a human's with ``--agent``), as RDF/XML
   importing them, with one fresh *witness* individual of every class the domain and the core
   vocabulary declare: consistent then also means that no bahis class is unsatisfiable (a
   class nothing belongs to yet would otherwise go unnoticed);
3. runs HermiT (the jar owlready2 ships, on Java) for consistency.

Usage::

    git clone https://github.com/ease-crc/soma
    python examples/check_knowrob_bridge.py soma/owl --scenario flat
    python examples/check_knowrob_bridge.py soma/owl --scenario examples/kitchen.yaml
    python examples/check_knowrob_bridge.py soma/owl --scenario flat --agent ALICE
    python examples/check_knowrob_bridge.py soma/owl --scenario flat --bridge old.ttl

Prints ``consistent ...`` or ``INCONSISTENT ...`` and exits with 0 or 1 (2 on a usage error).
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from rdflib import OWL, RDF, Dataset, Graph, URIRef
from rdflib.term import Node

from ontology.parsing import ALIGNMENT_FILES

SOMA_FILES = ("SOMA-OBJ.owl", "SOMA.owl", "DUL.owl")
IMPORT = re.compile(r"Import\(<http://www\.ease-crc\.org/ont/([\w-]+\.owl)>\)")
COMMENT = re.compile(r"^#.*$", re.MULTILINE)
CHECK = URIRef("urn:bahis:check-knowrob-bridge")
WITNESS = "urn:bahis:check-knowrob-bridge:witness:"
# The vocabularies the bridge maps to: their classes are SOMA's business, not the domain's.
FOREIGN = (
    "http://www.ease-crc.org/ont/",
    "http://www.ontologydesignpatterns.org/ont/dul/",
    "http://knowrob.org/kb/",
    str(OWL),
)


def local_soma(source: Path, target: Path) -> Path:
    """SOMA's files copied into ``target`` with their imports pointing at the copies."""
    for name in SOMA_FILES:
        if not (source / name).is_file():
            raise FileNotFoundError(f"{source}: no {name} (give the owl/ folder of a SOMA clone)")
    for name in SOMA_FILES:
        text = (source / name).read_text(encoding="utf-8")
        text = IMPORT.sub(lambda m: f"Import(<{(target / m[1]).as_uri()}>)", text)
        # the OWL API inside HermiT's jar predates comments in functional syntax
        text = COMMENT.sub("", text)
        (target / name).write_text(text, encoding="utf-8")
    return target / "SOMA-OBJ.owl"


def bahis_graph(scenario: str, agent: str | None, bridge: Path | None, tmp: Path) -> Graph:
    """The static graph of the scenario's knowledge base (ontology, individuals) and one
    agent's graph after its events (through an export), with ``bridge`` instead of the
    bundled one. One agent at a time: a human's graph is never merged with the robot's (two
    values of a functional isOn are inconsistent together by design)."""
    from scenarios.world.situation import Situation, load_scenario

    situation = Situation(load_scenario(scenario))
    situation.play()
    kb = situation.kb
    agent = agent or kb.robot
    if agent != kb.robot and agent not in kb.humans:
        raise ValueError(f"--agent {agent}: not an agent of {scenario} "
                         f"(agents: {', '.join((kb.robot, *kb.humans))})")
    exported = tmp / "kb.trig"
    kb.export(exported)
    dataset = Dataset()
    dataset.parse(exported, format="trig")
    agent_graph = "robot" if agent == kb.robot else f"agent:{agent}"
    graph = Graph()
    for name in ("urn:bahis:graph:static", f"urn:bahis:graph:{agent_graph}"):
        graph += dataset.graph(URIRef(name))
    if bridge is not None:
        bundled = Graph()
        for path in ALIGNMENT_FILES:
            bundled.parse(path)
        graph -= bundled
        graph.parse(bridge)
    return graph


def add_witnesses(graph: Graph) -> int:
    """One fresh individual of every class of the domain and the core vocabulary; returns how
    many. Together consistent, each of those classes is satisfiable."""
    classes: list[Node] = sorted(
        c for c in set(graph.subjects(RDF.type, OWL.Class))
        if isinstance(c, URIRef) and not str(c).startswith(FOREIGN)
    )
    for number, cls in enumerate(classes):
        graph.add((URIRef(f"{WITNESS}{number}"), RDF.type, cls))
    return len(classes)


def hermit_jar() -> Path:
    import owlready2

    return Path(owlready2.__file__).parent / "hermit" / "HermiT.jar"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("soma", type=Path, help="the owl/ folder of a SOMA clone")
    parser.add_argument("--scenario", default="flat",
                        help="a bundled scenario or a scenario file (default flat)")
    parser.add_argument("--agent",
                        help="whose graph to check with the static one (default: the robot's)")
    parser.add_argument("--bridge", type=Path, help="a bridge to check instead of the bundled")
    args = parser.parse_args(argv)
    if shutil.which("java") is None:
        print("HermiT needs Java: install a Java runtime (e.g. default-jre-headless)",
              file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory(prefix="bahis-soma-") as tmp:
        try:
            soma = local_soma(args.soma, Path(tmp))
        except FileNotFoundError as error:
            print(error, file=sys.stderr)
            return 2
        try:
            graph = bahis_graph(args.scenario, args.agent, args.bridge, Path(tmp))
        except ValueError as error:
            print(error, file=sys.stderr)
            return 2
        witnesses = add_witnesses(graph)
        graph.remove((None, OWL.imports, None))
        for ontology in list(graph.subjects(RDF.type, OWL.Ontology)):
            graph.remove((ontology, RDF.type, OWL.Ontology))
        graph.add((CHECK, RDF.type, OWL.Ontology))
        graph.add((CHECK, OWL.imports, URIRef(soma.as_uri())))
        check = Path(tmp) / "check.owl"
        graph.serialize(check, format="xml")
        run = subprocess.run(
            ["java", "-cp", str(hermit_jar()), "org.semanticweb.HermiT.cli.CommandLine",
             "-k", check.as_uri()],
            capture_output=True, text=True, check=False,
        )
    answer = run.stdout + run.stderr
    consistent = "is satisfiable" in answer and "not satisfiable" not in answer
    if not consistent and "satisfiable" not in answer and "nconsistent" not in answer:
        print("HermiT did not answer:", *answer.strip().splitlines()[:3], sep="\n",
              file=sys.stderr)
        return 2
    whose = f"{args.agent}'s graph" if args.agent else "the robot's graph"
    checked = f"{args.scenario}, {whose}, {witnesses} classes with a witness each"
    print(f"consistent ({checked}: none unsatisfiable)" if consistent
          else f"INCONSISTENT ({checked})")
    return 0 if consistent else 1


if __name__ == "__main__":
    raise SystemExit(main())
