"""Faults leave a clean state: ``kill -9`` at a chosen moment, then the folder and the process
table are checked (no orphaned worker or resource tracker, no mixed or half-written outputs, no
temporary file the next run does not remove), and two runs never write one target."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from ontology.files import locked
from scenarios.app.cli import main

ROOT = Path(__file__).resolve().parents[2]
ENV = {**os.environ, "PYTHONPATH": str(ROOT), "PYTHONHASHSEED": "0"}
LINUX = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")


def state(pid: int) -> str | None:
    """The process's state letter, or None when it no longer exists."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    return text.rpartition(")")[2].split()[0]


def alive(pid: int) -> bool:
    return state(pid) not in (None, "Z", "X")


def descendants(pid: int) -> set[int]:
    """Every live process below ``pid``."""
    parents: dict[int, int] = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rpartition(")")[2].split()
            except OSError:
                continue
            parents[int(entry.name)] = int(fields[1])
    found, frontier = set(), {pid}
    while frontier:
        frontier = {child for child, parent in parents.items() if parent in frontier} - found
        found |= frontier
    return {p for p in found if alive(p)}


def wait_for(condition, timeout: float, what: str) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.2)


def kill_and_check_no_orphans(process: subprocess.Popen, at_least: int) -> None:
    """Kill -9 ``process`` once it has ``at_least`` descendants (workers, resource tracker);
    every one of them must be gone soon after (not re-parented and left running)."""
    wait_for(lambda: len(descendants(process.pid)) >= at_least, 240, "the workers")
    children = descendants(process.pid)
    process.send_signal(signal.SIGKILL)
    process.wait()
    wait_for(lambda: not any(alive(p) for p in children), 90,
             f"the orphans {sorted(p for p in children if alive(p))} to exit")


@LINUX
def test_a_killed_simulation_keeps_its_log_and_leaves_no_worker(tmp_path: Path) -> None:
    log = tmp_path / "log.jsonl"
    process = subprocess.Popen(
        [sys.executable, "-m", "scenarios.app.cli", "simulate", "flat", "--policy", "hdc",
         "--dialogues", "100000", "--workers", "2", "--log", str(log), "--json"],
        env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        # the log is streamed: dialogues show up while the run goes on
        wait_for(lambda: log.exists() and log.read_text().count("\n") >= 3, 240, "log lines")
        kill_and_check_no_orphans(process, at_least=3)  # two workers and the resource tracker
    finally:
        process.kill()
    lines = log.read_text(encoding="utf-8").splitlines()
    complete = [json.loads(line) for line in lines if line.endswith("}")]
    assert len(complete) >= 3
    assert [r["index"] for r in complete] == list(range(len(complete)))  # in order, no gap


@LINUX
def test_a_killed_evaluation_leaves_no_worker(tmp_path: Path) -> None:
    process = subprocess.Popen(
        [sys.executable, "-m", "scenarios.app.cli", "evaluate", "flat", "--workers", "2",
         "--seeds", "2", "--test-dialogues", "600", "--out", str(tmp_path / "out"), "--json"],
        env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        kill_and_check_no_orphans(process, at_least=3)
    finally:
        process.kill()
    assert not (tmp_path / "out").exists()  # nothing half-written where the results go


KILL_AFTER_THE_JSON = """
import os, signal, sys
from pathlib import Path
import scenarios.experiment.report as report
from scenarios.experiment.evaluation import EvaluationConfig
from scenarios.experiment.run import evaluate

def killed(*args, **kwargs):  # the plot is drawn once evaluation.json is written
    os.kill(os.getpid(), signal.SIGKILL)

report.plot_png = killed
config = EvaluationConfig(seeds=1, test_dialogues=6, error_rates=(), sweep_dialogues=0,
                          asr_conditions=(), curve_dialogues=60, curve_points=(0, 60),
                          curve_test_dialogues=6, workers=1)
evaluate("flat", out_dir=sys.argv[1], config=config, progress=False)
"""


def test_a_killed_evaluation_never_mixes_new_outputs_with_old_ones(tmp_path: Path) -> None:
    out = tmp_path / "results"
    out.mkdir()
    old = {"report.md": "old report", "evaluation.json": "{}", "learning_curves.png": "old"}
    for name, text in old.items():
        (out / name).write_text(text)
    run = subprocess.run([sys.executable, "-c", KILL_AFTER_THE_JSON, str(out)], env=ENV,
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == -signal.SIGKILL, run.stderr
    assert {p.name: p.read_text() for p in out.iterdir()} == old  # the old set, whole
    leftovers = [p.name for p in tmp_path.iterdir() if p.name.endswith(".tmp")]
    assert len(leftovers) == 1  # the killed run's temporary folder, named for cleanup
    from ontology.files import remove_stale

    assert [p.name for p in remove_stale(out)] == leftovers  # what the next run removes


KILL_WHILE_SAVING = """
import os, signal, sys
import his.policy_file as policy_file
from scenarios.experiment.training import train

def killed(handle, **arrays):
    handle.write(b"PK\\x03\\x04 half a zip")
    handle.flush()
    os.kill(os.getpid(), signal.SIGKILL)

policy_file._write_archive = killed
train("flat", "learnt", dialogues=1, seed=0, out=sys.argv[1], progress=False)
"""


def test_a_train_killed_while_saving_leaves_a_temporary_the_next_run_removes(
    tmp_path: Path, capsys
) -> None:
    target = tmp_path / "learnt.npz"
    run = subprocess.run([sys.executable, "-c", KILL_WHILE_SAVING, str(target)], env=ENV,
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == -signal.SIGKILL, run.stderr
    stale = [p.name for p in tmp_path.iterdir() if p.name.endswith(".tmp")]
    assert len(stale) == 1 and not target.exists()
    assert main(["train", "flat", "--policy", "learnt", "--dialogues", "1", "--out",
                 str(target), "--json"]) == 0
    assert target.exists()
    assert not [p.name for p in tmp_path.iterdir() if p.name.endswith(".tmp")]


def test_a_second_train_into_the_same_file_fails_at_once(tmp_path: Path, capsys) -> None:
    target = tmp_path / "learnt.npz"
    with locked(target):  # as a first `bahis train --out learnt.npz` holds it
        start = time.monotonic()
        code = main(["train", "flat", "--policy", "learnt", "--dialogues", "1", "--out",
                     str(target), "--json"])
        waited = time.monotonic() - start
    captured = capsys.readouterr()
    assert code == 2 and captured.out == ""
    assert f"{target}: another bahis process is writing it" in captured.err
    assert len(captured.err.strip().splitlines()) == 1
    assert not target.exists() and waited < 10  # refused before training, nothing "saved"
