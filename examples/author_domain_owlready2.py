"""Author a new bahis domain in Python with owlready2, save it as RDF/XML, and load it back.

A workshop: tools (hammers, screwdrivers, wrenches) on workbenches and in tool boxes, with a
material attribute the core does not have. Nothing in bahis knows these words: once the file
is saved, ``load_domain`` finds the classes, the new attribute, its values and the words, and
the knowledge base and the dialogue manager use them as they use the bundled flat.

Run it (no Java needed; owlready2 only writes the file)::

    python examples/author_domain_owlready2.py workshop.owl

Two owlready2 traps avoided here: ``save(format="turtle")`` writes an empty
file, so the domain is saved as RDF/XML; and a functional property gets a plain value, never a
list.
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import owlready2
from rdflib import Graph

import ontology

BAHIS, CORE_FILE, ORO, Kind, load_domain = (
    ontology.BAHIS, ontology.CORE_FILE, ontology.ORO, ontology.Kind, ontology.load_domain
)

NAMESPACE = "http://example.org/workshop#"
SKOS = "http://www.w3.org/2004/02/skos/core#"


def author(path: Path) -> Path:
    """Write the workshop domain to ``path`` (RDF/XML) and return the path."""
    world = owlready2.World()  # a private world: nothing leaks into owlready2's default one
    # owlready2 reads RDF/XML or N-Triples, not Turtle: hand it the core as N-Triples so that
    # bahis:MovableObject & co. are real entities to subclass.
    with tempfile.TemporaryDirectory() as tmp:
        core_nt = Path(tmp) / "core.nt"
        Graph().parse(CORE_FILE).serialize(core_nt, format="nt", encoding="utf-8")
        world.get_ontology(core_nt.as_uri()).load()
    bahis = world.get_namespace(str(BAHIS._NS))
    skos = world.get_namespace(SKOS)

    onto = world.get_ontology(NAMESPACE)
    with onto:
        class altLabel(owlready2.AnnotationProperty):  # noqa: N801 (the SKOS name)
            namespace = skos

        class Garage(bahis.Room):
            label = ["garage"]
            altLabel = ["workshop"]

        class Workbench(bahis.Support):
            label = ["workbench"]
            altLabel = ["bench"]

        class ToolBox(bahis.Container, bahis.Furniture):
            label = ["tool box"]
            altLabel = ["toolbox"]

        class Tool(bahis.MovableObject):
            label = ["tool"]

        class Hammer(Tool):
            label = ["hammer"]

        class Screwdriver(Tool):
            label = ["screwdriver"]

        class Wrench(Tool):
            label = ["wrench"]
            altLabel = ["spanner"]

        class Material(owlready2.Thing):
            label = ["material"]

        class hasMaterial(bahis.staticAttribute, owlready2.FunctionalProperty):  # noqa: N801
            label = ["material"]
            altLabel = ["made of"]
            domain = [bahis.MovableObject]
            range = [Material]

        steel = Material("steel", label=["steel"], altLabel=["metal"])
        wood = Material("wood", label=["wood"], altLabel=["wooden"])
        plastic = Material("plastic", label=["plastic"])
        red = bahis.Colour("red", namespace=onto, label=["red"])
        yellow = bahis.Colour("yellow", namespace=onto, label=["yellow"])

        Garage("GARAGE", label=["garage"])
        Workbench("WORKBENCH")
        ToolBox("TOOL_BOX")
        for name, cls, material, colour in [
            ("STEEL_HAMMER", Hammer, steel, None),
            ("WOODEN_HAMMER", Hammer, wood, None),
            ("RED_SCREWDRIVER", Screwdriver, plastic, red),
            ("YELLOW_SCREWDRIVER", Screwdriver, plastic, yellow),
            ("WRENCH", Wrench, steel, None),
        ]:
            tool = cls(name)
            tool.hasMaterial = material  # functional: a plain value, not a list
            if colour is not None:
                tool.hasColor = colour  # oro:hasColor, known from the core loaded above
    path.parent.mkdir(parents=True, exist_ok=True)
    onto.save(file=str(path), format="rdfxml")
    return path


def main(argv: list[str] | None = None) -> int:
    """Author the domain, save it, load it with bahis and print what bahis found."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", nargs="?", type=Path,
                        help="where to save the RDF/XML file (default: a temporary directory)")
    args = parser.parse_args(argv)
    out = args.out or Path(tempfile.mkdtemp(prefix="bahis-workshop-")) / "workshop.owl"
    author(out)
    domain = load_domain(out)
    print(f"saved {out} ({out.stat().st_size} bytes); namespace {domain.namespace}")
    print("classes:")
    for kind in Kind:
        for cls in domain.classes_of(kind):
            if cls.iri.startswith(domain.namespace):
                print(f"  {kind.value:<14} {cls.name:<12} words: {', '.join(cls.words.all())}")
    print("attributes:")
    for attribute in domain.attributes.values():
        values = "; ".join(f"{v.name} ({', '.join(v.words.all())})" for v in attribute.values)
        print(f"  {attribute.name:<12} words: {', '.join(attribute.words.all())}; values: {values}")
    print("individuals:")
    for individual in domain.individuals.values():
        attrs = ", ".join(f"{k}={v}" for k, v in individual.attributes.items())
        print(f"  {individual.name:<18} {'/'.join(individual.classes):<12} {attrs}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
