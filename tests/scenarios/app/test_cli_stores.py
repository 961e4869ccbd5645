"""``--store``/``--kb`` and ``bahis export`` as a user drives them: an on-disk store kept between
runs, a shared SPARQL server, exported files other tools read."""

from __future__ import annotations

import json
from pathlib import Path

import pyoxigraph as ox
import pytest
from rdflib import Dataset

from scenarios.app.cli import main

ROOT = Path(__file__).resolve().parents[3]


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_divergence_on_a_sparql_server_gives_the_embedded_rows(capsys, sparql_url: str) -> None:
    _, embedded, _ = run(capsys, "divergence", "flat", "--json")
    code, served, _ = run(capsys, "divergence", "flat", "--store", "sparql", "--kb", sparql_url,
                          "--json")
    assert code == 0 and json.loads(served) == json.loads(embedded) != []
    # the server now holds the played scenario: asked again, it is read as it is
    code, again, err = run(capsys, "divergence", "flat", "--kb", sparql_url, "--json")
    assert code == 0 and json.loads(again) == json.loads(embedded)
    assert "reading the knowledge base stored in" in err


def test_an_on_disk_store_is_kept_between_runs(capsys, tmp_path: Path) -> None:
    location = str(tmp_path / "kb")
    code, first, _ = run(capsys, "facts", "flat", "--kb", location, "--json")
    assert code == 0
    code, second, err = run(capsys, "facts", "flat", "--kb", location, "--json")
    assert code == 0 and second == first and "not played again" in err
    code, out, _ = run(capsys, "sparql", "flat", "--kb", location, "--json",
                       "SELECT ?how WHERE { GRAPH graph:provenance { ?r bahis:how ?how } }")
    assert code == 0 and len(json.loads(out)) > 0  # the provenance came back too
    code, _, err = run(capsys, "chat", "flat", "--kb", location)
    assert code == 2 and "already holds a knowledge base" in err and err.count("\n") == 1
    # another domain's scenario does not read the flat's knowledge base as its own
    code, out, err = run(capsys, "facts", str(ROOT / "examples" / "kitchen.yaml"), "--kb",
                         location)
    assert code == 2 and out == "" and err.count("\n") == 1
    assert "holds the knowledge base of another domain" in err


@pytest.mark.parametrize("suffix", [".trig", ".nq"])
def test_export_writes_what_pyoxigraph_and_rdflib_read(
    capsys, tmp_path: Path, suffix: str
) -> None:
    path = tmp_path / f"flat{suffix}"
    code, out, _ = run(capsys, "export", "flat", "--out", str(path))
    assert code == 0 and out.strip() == str(path)
    assert [p.name for p in tmp_path.iterdir()] == [path.name]  # written atomically
    fmt = ox.RdfFormat.TRIG if suffix == ".trig" else ox.RdfFormat.N_QUADS
    quads = list(ox.parse(path=str(path), format=fmt))
    graphs = {q.graph_name.value for q in quads if isinstance(q.graph_name, ox.NamedNode)}
    assert {"urn:bahis:graph:static", "urn:bahis:graph:robot", "urn:bahis:graph:agent:ALICE",
            "urn:bahis:graph:provenance"} <= graphs
    dataset = Dataset()
    dataset.parse(str(path), format="trig" if suffix == ".trig" else "nquads")
    assert len(list(dataset.quads((None, None, None, None)))) == len(quads)
    from scenarios.world.situation import Situation, load_scenario

    situation = Situation(load_scenario("flat"))
    situation.play()
    assert len(quads) == len(situation.kb.quads())  # whatever is in the dataset


def test_export_before_the_events_and_from_a_stored_kb(capsys, tmp_path: Path) -> None:
    before, after, stored = (tmp_path / name for name in ("before.nq", "after.nq", "stored.nq"))
    assert run(capsys, "export", "flat", "--no-events", "--out", str(before))[0] == 0
    assert run(capsys, "export", "flat", "--out", str(after))[0] == 0
    assert before.read_text() != after.read_text()
    location = str(tmp_path / "kb")
    assert run(capsys, "divergence", "flat", "--kb", location)[0] == 0
    assert run(capsys, "export", "flat", "--kb", location, "--out", str(stored))[0] == 0
    assert len(stored.read_text().splitlines()) == len(after.read_text().splitlines())


@pytest.mark.parametrize(("argv", "expected"), [
    (("export", "flat", "--out", "flat.ttl"), "use .trig (TriG) or .nq (N-Quads)"),
    (("divergence", "flat", "--store", "oxygraph"), "did you mean oxigraph"),
    (("divergence", "flat", "--store", "sparql"), "--store sparql needs --kb URL"),
])
def test_bad_store_options_are_one_line(capsys, argv: tuple[str, ...], expected: str) -> None:
    code, _, err = run(capsys, *argv)
    assert code == 2 and expected in err and err.count("\n") == 1


def test_an_unreachable_server_is_one_line_naming_it(capsys, closed_url: str) -> None:
    code, _, err = run(capsys, "divergence", "flat", "--kb", closed_url)
    assert code == 2 and f"{closed_url}/query: cannot reach" in err and err.count("\n") == 1


@pytest.mark.parametrize("kind", ["web_page", "no_post", "not_http"])
def test_a_server_that_is_not_sparql_is_one_line(
    capsys, not_sparql: dict[str, str], kind: str
) -> None:
    code, out, err = run(capsys, "divergence", "flat", "--kb", not_sparql[kind])
    assert code == 2 and out == "" and err.count("\n") == 1
    assert f"{not_sparql[kind]}/query: not a" in err and "Traceback" not in err
