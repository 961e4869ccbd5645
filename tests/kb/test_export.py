"""Export and import of the whole dataset; the on-disk Oxigraph store."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from rdflib import Graph
from rdflib.compare import to_isomorphic

from kb import KBConfig, KnowledgeBase, KnowledgeBaseError, UnknownNameError
from ontology.domain import Domain


def canonical(quads: set[tuple[str, str, str, str]]) -> dict[str, object]:
    """Per named graph, a form that is equal for datasets equal up to blank node labels
    (a round trip through a file relabels the ontology's blank nodes)."""
    by_graph: dict[str, list[str]] = {}
    for s, p, o, g in quads:
        by_graph.setdefault(g, []).append(f"{s} {p} {o} .")
    return {
        g: to_isomorphic(Graph().parse(data="\n".join(lines), format="nt"))
        for g, lines in by_graph.items()
    }


def history(kb: KnowledgeBase) -> None:
    kb.perceive(
        "ALICE",
        {"BROWN_BOOK": [("isOn", "BEDSIDE_TABLE"), ("isIn", "BEDROOM")]},
        step=1,
        cause='saw "it"',
    )
    kb.update_robot({"BROWN_BOOK": [("isOn", "KITCHEN_TABLE"), ("isIn", "KITCHEN")]}, step=2)
    kb.withdraw("ALICE", "BROWN_BOOK", step=3, cause="looked")
    kb.tell("BOB", {"RED_BOOK": [("isOn", "KITCHEN_TABLE")]}, step=4, cause="told")


def same_state(a: KnowledgeBase, b: KnowledgeBase) -> None:
    assert len(b.quads()) == len(a.quads())
    assert canonical(b.quads()) == canonical(a.quads())
    assert b.facts() == a.facts()
    assert b.divergences() == a.divergences()
    assert b.provenance("ALICE") == a.provenance("ALICE")
    assert b.humans == a.humans and b.robot == a.robot
    assert b.individuals() == a.individuals()
    assert b.words_of("BEDSIDE_TABLE") == a.words_of("BEDSIDE_TABLE")
    assert b.attributes_of("BROWN_BOOK") == a.attributes_of("BROWN_BOOK")
    assert b.class_of("BEDSIDE_TABLE") == a.class_of("BEDSIDE_TABLE")
    assert b.withdrawn_relations("ALICE", "BROWN_BOOK") == ["isIn", "isOn"]


@pytest.mark.parametrize("suffix", [".trig", ".nq"])
@pytest.mark.parametrize("target", ["memory", "oxigraph"])
def test_round_trip(
    any_world: KnowledgeBase, domain: Domain, tmp_path: Path, suffix: str, target: str
) -> None:
    world = any_world
    history(world)
    path = tmp_path / f"dataset{suffix}"
    world.export(path)
    back = KnowledgeBase.import_(path, domain, KBConfig(store=target))
    same_state(world, back)
    # the imported knowledge base goes on working: numbering, updates, divergences
    back.tell("ALICE", {"BROWN_BOOK": [("isOn", "KITCHEN_TABLE"), ("isIn", "KITCHEN")]}, step=5)
    assert back.divergences("ALICE") == []
    assert [r.how for r in back.provenance("ALICE", "BROWN_BOOK")] == [
        "perceived",
        "withdrawn",
        "told",
    ]


def test_explicit_format_and_named_graphs(world: KnowledgeBase, tmp_path: Path) -> None:
    path = tmp_path / "dataset.data"
    world.export(path, format="nquads")
    text = path.read_text()
    for graph in ("urn:bahis:graph:static", "urn:bahis:graph:robot"):
        assert f"<{graph}>" in text
    with pytest.raises(KnowledgeBaseError, match="suffix"):
        KnowledgeBase.import_(path, world.domain)
    back = KnowledgeBase.import_(path, world.domain, KBConfig(store=world.store), format="nquads")
    assert canonical(back.quads()) == canonical(world.quads())
    with pytest.raises(UnknownNameError, match="did you mean trig"):
        world.export(tmp_path / "x.trig", format="trug")


def test_export_is_atomic(world: KnowledgeBase, tmp_path: Path) -> None:
    path = tmp_path / "dataset.trig"
    path.write_text("old content")
    world.export(path)
    assert "urn:bahis:graph:static" in path.read_text()
    assert [p.name for p in tmp_path.iterdir()] == ["dataset.trig"]  # no temporary left
    with pytest.raises(KnowledgeBaseError, match="does not exist"):
        world.export(tmp_path / "missing" / "dataset.trig")


def test_an_export_gets_the_usual_permissions(world: KnowledgeBase, tmp_path: Path) -> None:
    old = os.umask(0o022)
    try:
        world.export(tmp_path / "dataset.trig")
    finally:
        os.umask(old)
    assert (tmp_path / "dataset.trig").stat().st_mode & 0o777 == 0o644  # not mkstemp's 0600


@pytest.mark.parametrize(
    ("name", "content"),
    [
        ("broken.trig", "<urn:a> <urn:b> { oops"),
        ("broken.nq", "<urn:a> <urn:b> <urn:c> <urn:g> <urn:extra> .\n"),
        ("binary.trig", "\udcff\udcfe".encode("utf-8", "surrogateescape").decode("latin-1")),
    ],
)
def test_corrupt_file_is_one_line_error(
    hand: Domain, store: str, tmp_path: Path, name: str, content: str
) -> None:
    path = tmp_path / name
    path.write_text(content, encoding="latin-1")
    with pytest.raises(KnowledgeBaseError) as error:
        KnowledgeBase.import_(path, hand, KBConfig(store=store))
    assert str(error.value).startswith(str(path))
    assert "\n" not in str(error.value)


def test_missing_file(hand: Domain, tmp_path: Path) -> None:
    with pytest.raises(KnowledgeBaseError, match="no such dataset file"):
        KnowledgeBase.import_(tmp_path / "nothing.trig", hand)


def test_oxigraph_on_disk_persists(domain: Domain, tmp_path: Path, make_world) -> None:
    location = tmp_path / "store"
    memory = make_world(domain, "memory")
    history(memory)
    disk = make_world(domain, KBConfig(store="oxigraph", path=location))
    history(disk)
    expected = disk.quads()
    disk.close()
    with pytest.raises(KnowledgeBaseError, match="closed"):
        disk.facts()
    with KnowledgeBase(domain, KBConfig(store="oxigraph", path=location)) as reopened:
        assert reopened.quads() == expected  # same store: even blank nodes keep their labels
        same_state(memory, reopened)
        reopened.perceive("BOB", {"BROWN_BOOK": [("isOn", "KITCHEN_TABLE")]}, step=9)
    with KnowledgeBase(domain, KBConfig(store="oxigraph", path=location)) as again:
        assert again.value("BOB", "BROWN_BOOK", "isOn") == "KITCHEN_TABLE"
        assert again.provenance("BOB", "BROWN_BOOK")[-1].step == 9


def test_a_locked_or_bad_location_is_one_line(hand: Domain, tmp_path: Path) -> None:
    (tmp_path / "file").write_text("not a directory")
    with pytest.raises(KnowledgeBaseError, match="cannot open the Oxigraph store"):
        KnowledgeBase(hand, KBConfig(store="oxigraph", path=tmp_path / "file"))
    with KnowledgeBase(hand, KBConfig(store="oxigraph", path=tmp_path / "db")):
        with pytest.raises(KnowledgeBaseError, match="cannot open the Oxigraph store"):
            KnowledgeBase(hand, KBConfig(store="oxigraph", path=tmp_path / "db"))  # locked


def test_import_into_a_store_with_data_is_refused(world: KnowledgeBase, tmp_path: Path) -> None:
    domain = world.domain
    path = tmp_path / "dataset.trig"
    world.export(path)
    location = tmp_path / "store"
    KnowledgeBase(domain, KBConfig(store="oxigraph", path=location)).close()
    with pytest.raises(KnowledgeBaseError, match="holds data"):
        KnowledgeBase.import_(path, domain, KBConfig(store="oxigraph", path=location))
