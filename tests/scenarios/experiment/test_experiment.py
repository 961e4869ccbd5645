"""A tiny evaluation: the JSON shape of docs/cli.md, the report, reproducibility."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from scenarios.experiment import (
    BOUNDS,
    CONFIGS,
    EvaluationConfig,
    EvaluationError,
    default_curve_points,
    evaluate,
    quick_config,
)
from scenarios.experiment.evaluation import CONTROL
from scenarios.experiment.findings import STATUSES, STUDY
from scenarios.experiment.report import evaluation_json, text_summary

TINY = EvaluationConfig(seeds=1, test_dialogues=12, error_rates=(0.0, 0.15), sweep_dialogues=6,
                        curve_dialogues=60, curve_points=(0, 30), curve_test_dialogues=6,
                        workers=1)


@pytest.fixture(scope="module")
def tiny(tmp_path_factory: pytest.TempPathFactory):
    out = tmp_path_factory.mktemp("evaluation")
    return evaluate("flat", config=TINY, out_dir=out, progress=False), out


def test_the_json_has_the_interface_shape(tiny) -> None:
    result, _ = tiny
    document = evaluation_json(result)
    assert list(document["configs"]) == list(CONFIGS)
    assert list(document["bounds"]) == list(BOUNDS)
    for table in (*document["configs"].values(), *document["bounds"].values()):
        assert list(table) == ["classic", "fb", "all"]
        for cell in table.values():
            assert list(cell) == ["avg_reward", "length", "success_rate", "belief_repair"]
            for mean, lo, hi in cell.values():
                assert lo <= mean <= hi
    assert document["study"]["BA-LEARNT"]["fb"]["avg_reward"] == STUDY["BA-LEARNT"]["fb"][0]
    assert set(document["error_rates"]) == {"0", "0.15"}
    assert set(document["error_rates"]["0"]) == set(CONFIGS) | set(BOUNDS)
    assert [f["status"] in STATUSES for f in document["findings"]] == [True] * 3
    curves = document["learning_curves"]["curves"]
    assert curves["BA-LEARNT"]["points"] == [0, 30, 60]
    assert len(curves["LEARNT"]["training_reward_moving_average"]["0"]) == 60
    json.dumps(document, allow_nan=False)


def test_every_configuration_met_the_same_dialogues(tiny) -> None:
    result, _ = tiny
    tasks = {name: [o.task for o in result.outcomes(name)] for name in result.names}
    assert len({tuple(t) for t in tasks.values()}) == 1
    assert sum(o.kind == "fb" for o in result.outcomes("HDC")) == 3  # floor(30% of 12)
    assert result.training["BA-LEARNT"][0].dialogues == 60
    assert [o.task for o in result.outcomes(CONTROL)] == tasks["HDC"]


def test_the_control_is_learnt_trained_on_ba_learnts_schedule(tiny) -> None:
    result, _ = tiny
    control, learnt = result.training[CONTROL][0], result.training["LEARNT"][0]
    assert control.dialogues == 60 and sum(control.fb) == 20 and not any(control.fb[:40])
    assert sum(learnt.fb[:60]) == 0
    assert control.outcomes[:40] == learnt.outcomes[:40]  # the same first 40 dialogues
    document = evaluation_json(result)
    assert document["control"]["config"] == CONTROL
    assert CONTROL not in document["configs"]
    assert "LEARNT-FB - HDC" in document["control"]["paired_avg_reward"]


def test_the_report_and_the_plot_are_written(tiny) -> None:
    result, out = tiny
    report = (out / "report.md").read_text(encoding="utf-8")
    for heading in ("## The table (ours)", "## Beside the study's Table 7.1",
                    "## The study's findings", "## Across semantic error rates",
                    "## Learning curves", "## A control: LEARNT with false-belief adaptation"):
        assert heading in report
    assert "17.69" in report  # the study's BA-LEARNT CLASSIC Avg.R beside ours
    assert (out / "learning_curves.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    saved = json.loads((out / "evaluation.json").read_text(encoding="utf-8"))
    assert saved["configs"] == evaluation_json(result)["configs"]
    assert not list(Path(out).glob(".*"))  # no temporary file left behind
    assert "Findings:" in text_summary(result)


def test_the_same_seeds_give_the_same_table_with_any_number_of_workers(tiny) -> None:
    result, _ = tiny
    small = EvaluationConfig(seeds=1, test_dialogues=6, error_rates=(), sweep_dialogues=0,
                             curve_dialogues=60, curve_points=(0,), curve_test_dialogues=0,
                             workers=2)
    parallel = evaluate("flat", config=small, progress=False, mp_context="fork")
    serial = {name: [o for o in result.outcomes(name) if o.index < 6] for name in result.names}
    assert {n: parallel.outcomes(n) for n in parallel.names} == serial
    assert parallel.outcomes(CONTROL) == [o for o in result.outcomes(CONTROL) if o.index < 6]


def test_parameters() -> None:
    assert default_curve_points(300) == (0, 10, 20, 30, 40, 50, 60, 80, 100, 150, 200, 300)
    assert EvaluationConfig().per_seed * EvaluationConfig().seeds >= 500
    quick = quick_config(90)
    assert quick.seeds == 3 and quick.curve_dialogues == 60 and not quick.error_rates
    assert quick_config(30).test_dialogues < quick.test_dialogues
    with pytest.raises(EvaluationError, match="curve-dialogues"):
        EvaluationConfig(curve_dialogues=10)
    with pytest.raises(EvaluationError, match="seeds"):
        evaluate("flat", seeds=0, progress=False)


def test_the_measured_speech_channel_is_reported_beside_the_uniform_rates(tiny) -> None:
    result, out = tiny
    asr = evaluation_json(result)["asr_channel"]
    assert list(asr["conditions"]) == ["clean", "snr20", "snr10"]
    for condition in asr["conditions"].values():
        assert 0.0 < condition["measured_error_rate"] < 1.0
        assert set(condition["table"]) == set(CONFIGS) | set(BOUNDS)
    assert "| asr snr10 (measured " in (out / "report.md").read_text(encoding="utf-8")
    clean = result.asr["clean"]
    assert [o.task for o in clean["HDC"][0]] == [o.task for o in clean["BA-LEARNT"][0]]


def test_the_report_explains_the_over_seeds_interval_with_one_seed(tiny) -> None:
    _, out = tiny
    report = (out / "report.md").read_text(encoding="utf-8")
    seeds_section = report.split("## Means over seeds (Avg.R)", 1)[1].split("\n## ", 1)[0]
    assert "no spread to measure" in seeds_section and "`--seeds 5`" in seeds_section
    assert "spec/" not in report and "issue" not in report.lower()


@pytest.mark.parametrize(("seeds", "warned"), [(1, True), (2, True), (3, True), (4, True),
                                               (5, False), (8, False)])
def test_few_seeds_get_a_recommendation_of_at_least_five(seeds: int, warned: bool) -> None:
    from scenarios.experiment.report import seed_interval_note

    note = seed_interval_note(seeds)
    assert "Student's t interval over those means" in note
    assert ("at least 5 seeds" in note) is warned


def test_the_outputs_are_one_set_with_the_usual_permissions(tiny) -> None:
    _, out = tiny
    mask = os.umask(0)
    os.umask(mask)
    names = sorted(p.relative_to(out).as_posix() for p in out.rglob("*"))
    assert names == ["evaluation.json", "learning_curves.png", "report.md"]
    for path in out.rglob("*"):  # the umask's, not mkstemp's 0600 / mkdtemp's 0700
        wanted = (0o777 if path.is_dir() else 0o666) & ~mask
        assert path.stat().st_mode & 0o777 == wanted, path
    assert not [p.name for p in out.parent.iterdir() if p.name.startswith(f".{out.name}.")
                and p.name.endswith(".tmp")]  # no temporary folder left beside it


def test_an_output_folder_holding_other_files_is_refused_before_running(tmp_path) -> None:
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("keep me")
    with pytest.raises(EvaluationError, match=r"holds files an evaluation did not write "
                                              r"\(notes.txt\)"):
        evaluate("flat", config=TINY, out_dir=out, progress=False)
    assert [p.name for p in out.iterdir()] == ["notes.txt"]
