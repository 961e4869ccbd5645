"""``bahis trials DIR``: the Table 7.1 shape from trial logs, judged and perceived success side
by side, with the experiment's intervals; malformed logs are one line naming file:line."""

from __future__ import annotations

import json

import pytest

from scenarios.app.cli import main
from scenarios.app.trial_logs import read_trials, trials_metrics
from scenarios.simulation.metrics import Outcome, summarise


def _record(index: int, configuration: str, kind: str, success: bool, answer: str,
            length: int) -> dict:
    return {"index": index, "seed": 0, "policy": configuration.lower(), "profile": "person",
            "error_rate": None, "task": {"id": f"task-{index}", "kind": kind}, "turns": [],
            "execution": None, "success": success, "length": length,
            "reward": (20.0 if success else 0.0) - length, "end": "executed",
            "repaired": True, "configuration": configuration, "participant": "P1",
            "answer": answer, "perceived_success": answer == "yes"}


RECORDS = [
    _record(0, "BA-HDC", "fb", True, "yes", 3),
    _record(1, "HDC", "fb", False, "yes", 5),     # the wrong book, and she did not notice
    _record(2, "HDC", "classic", True, "yes", 3),
    _record(3, "BA-HDC", "classic", True, "no", 4),  # she thought it failed
    _record(4, "HDC", "classic", True, "yes", 4),
]


@pytest.fixture
def logs(tmp_path):
    folder = tmp_path / "logs"
    folder.mkdir()
    (folder / "trials.jsonl").write_text("".join(json.dumps(r) + "\n" for r in RECORDS[:3]))
    (folder / "more.jsonl").write_text("\n".join(json.dumps(r) for r in RECORDS[3:]) + "\n")
    return folder


def test_the_metrics_are_the_experiments_with_the_answers_as_perceived_success(logs):
    metrics = trials_metrics(read_trials(logs), ("HDC", "BA-HDC"))
    assert list(metrics) == ["HDC", "BA-HDC"]
    hdc = metrics["HDC"]
    judged = [Outcome(1, "fb", False, 5, -5.0, "executed", repaired=True),
              Outcome(2, "classic", True, 3, 17.0, "executed", repaired=True),
              Outcome(4, "classic", True, 4, 16.0, "executed", repaired=True)]
    expected = summarise(judged)
    assert {k: m.as_json() for k, m in hdc.judged.items()} == {
        k: m.as_json() for k, m in expected.items()}  # rounded: the files are read by name
    assert hdc.perceived["fb"].success_rate.mean == 1.0
    assert hdc.perceived["fb"].avg_reward.mean == 15.0  # the same turns, scored with her yes
    assert hdc.judged["all"].success_rate.mean == pytest.approx(2 / 3)
    assert hdc.agreement == pytest.approx(2 / 3)
    assert metrics["BA-HDC"].perceived["classic"].success_rate.mean == 0.0


def test_bahis_trials_prints_the_table(logs, capsys):
    assert main(["trials", str(logs)]) == 0
    out = capsys.readouterr().out
    assert "5 trials (3 classic, 2 false-belief) in 2 log(s)" in out
    rows = {line.split()[0]: line.split()[1:] for line in out.splitlines()
            if line.split() and line.split()[0] in ("CLASSIC", "FB", "ALL")}
    assert rows["FB"] == ["-5.00", "/", "5.00", "/", "0.00", "/", "1.00",
                          "17.00", "/", "3.00", "/", "1.00", "/", "1.00"]
    assert rows["CLASSIC"] == ["16.50", "/", "3.50", "/", "1.00", "/", "1.00",
                               "16.00", "/", "4.00", "/", "1.00", "/", "0.00"]
    assert "agreement of the answer with the judged success: HDC 0.67, BA-HDC 0.50" in out


def test_bahis_trials_json(logs, capsys):
    assert main(["trials", str(logs), "--json"]) == 0
    document = json.loads(capsys.readouterr().out)
    assert document["trials"] == 5 and document["by_task"] == {"classic": 3, "fb": 2}
    hdc = document["configurations"]["HDC"]
    assert hdc["classic"]["dialogues"] == 2
    assert hdc["fb"]["success_rate"] == [0.0, 0.0, 0.0]
    assert hdc["fb"]["perceived_success_rate"] == [1.0, 1.0, 1.0]
    assert hdc["all"]["success_rate"][0] == pytest.approx(0.6667)
    low, high = hdc["all"]["success_rate"][1:]
    assert 0 < low < 0.6667 < high < 1  # the Wilson interval of 2 out of 3
    assert hdc["agreement"] == pytest.approx(0.6667)


@pytest.mark.parametrize(("line", "message"), [
    ("{not json", "more.jsonl:2: not a JSON line"),
    ("[1, 2]", "more.jsonl:2: expected a JSON object, got list"),
    (json.dumps({**RECORDS[0], "answer": "maybe"}),
     "more.jsonl:2: field 'answer': expected yes or no, got 'maybe'"),
    (json.dumps({k: v for k, v in RECORDS[0].items() if k != "configuration"}),
     "more.jsonl:2: field 'configuration': expected a configuration name, got nothing"),
    (json.dumps({**RECORDS[0], "success": 1}),
     "more.jsonl:2: field 'success': expected true or false (judged success), got 1"),
])
def test_a_malformed_line_is_one_line_naming_file_and_line(logs, capsys, line, message):
    (logs / "more.jsonl").write_text(json.dumps(RECORDS[3]) + "\n" + line + "\n")
    assert main(["trials", str(logs)]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and message in err


def test_a_directory_without_logs_is_one_line(tmp_path, capsys):
    assert main(["trials", str(tmp_path)]) == 2
    assert "no trial logs in it (*.jsonl files)" in capsys.readouterr().err
    assert main(["trials", str(tmp_path / "missing")]) == 2
    assert "no such directory" in capsys.readouterr().err


@pytest.mark.parametrize(("argv", "message"), [
    (["serve", "flat", "--trial"], "--trial and --log DIR go together"),
    (["serve", "flat", "--log", "x"], "--log DIR logs trials: give --trial too"),
    (["serve", "flat", "--policy-file", "a", "--policy-file", "b"],
     "--policy-file: give it once"),
])
def test_serve_trial_flags_are_checked_first(argv, message, capsys):
    assert main(argv) == 2
    assert message in capsys.readouterr().err
