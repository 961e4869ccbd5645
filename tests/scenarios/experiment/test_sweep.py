"""``bahis sweep``: every cell of seeds × error rates × profiles, written as one table and a
plot; a cell's numbers are those of ``bahis simulate`` with the same parameters."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from scenarios.app.cli import main
from scenarios.experiment.evaluation import EvaluationError
from scenarios.experiment.sweep import SweepConfig, run_sweep, write_sweep
from scenarios.simulation.profiles import profile
from scenarios.simulation.runner import SimulationConfig, run_simulation

GRID = SweepConfig(seeds=(0, 1), error_rates=(0.0, 0.3), profiles=("terse", "verbose"),
                   configs=("HDC", "BA-HDC"), dialogues=6, workers=1)


@pytest.fixture(scope="module")
def swept():
    return run_sweep("flat", GRID, progress=False)


def test_every_cell_is_run(swept):
    assert sorted(swept.cells) == sorted(GRID.cells)
    assert len(GRID.cells) == 16
    assert all(len(outcomes) == 6 for outcomes in swept.cells.values())


def test_a_cell_is_bahis_simulate_with_the_same_parameters(swept):
    theirs = run_simulation("flat", "ba-hdc", 6, error_rate=0.3, seed=1 + GRID.test_seed_offset,
                            progress=False,
                            config=SimulationConfig(profiles=(profile("verbose"),)))
    assert swept.cells[("BA-HDC", 1, 0.3, "verbose")] == theirs.outcomes


def test_outputs_table_json_and_plot(swept, tmp_path: Path):
    paths = write_sweep(swept, tmp_path)
    document = json.loads(paths["json"].read_text(encoding="utf-8"))
    assert len(document["cells"]) == 16
    row = document["cells"][0]
    assert {"config", "seed", "error_rate", "profile", "avg_reward", "success_rate",
            "fb_belief_repair"} <= set(row)
    table = paths["markdown"].read_text(encoding="utf-8")
    assert table.count("\n| HDC |") + table.count("\n| BA-HDC |") == 16
    assert paths["plot"].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_bad_grids_are_refused():
    with pytest.raises(KeyError, match="did you mean"):
        SweepConfig(profiles=("tersee",))
    with pytest.raises(EvaluationError, match="unknown configuration"):
        SweepConfig(configs=("HDCX",))
    with pytest.raises(EvaluationError, match="rates must be in"):
        SweepConfig(error_rates=(1.5,))


def test_cli_sweep_bad_profile_is_one_line(capsys, tmp_path: Path):
    assert main(["sweep", "flat", "--profiles", "terse,nobody", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "nobody" in err[0]
