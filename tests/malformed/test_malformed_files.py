"""Every malformed file of the corpus: one line on stderr and exit 2 from validate, facts and
demo, each within 10 s and 500 MB of peak memory, never a traceback, a hang or a bomb.

The commands run as real ``bahis`` processes (``python -m scenarios.app.cli``), three at a time;
each is killed at its deadline, its peak resident memory is read from the kernel
(``wait4``), and an address-space ceiling well above the budget keeps a bomb from taking the
machine down before the assertion can fail.
"""

from __future__ import annotations

import os
import resource
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import pytest
from malformed_corpus import CASES, Case, Written, write_corpus

REPO = Path(__file__).resolve().parents[2]
COMMANDS = ("validate", "facts", "demo")
DEADLINE_S = 10.0
BUDGET_MB = 500
CEILING_BYTES = 3 * 1024**3
"""The data-segment limit of each process: far above the budget, so the measured peak decides,
but low enough that a bomb fails fast instead of swapping the machine."""


@dataclass(frozen=True)
class Outcome:
    """How one command ended."""

    code: int | None
    """The exit code; None when killed at the deadline; -N when killed by signal N."""
    stderr: str
    seconds: float
    peak_mb: float


def _limit() -> None:  # in the child, before exec
    resource.setrlimit(resource.RLIMIT_DATA, (CEILING_BYTES, CEILING_BYTES))
    os.setsid()


def run_bahis(*args: str) -> Outcome:
    """One ``bahis`` command in its own process, with the deadline and the memory read."""
    env = {**os.environ, "PYTHONPATH": str(REPO), "PYTHONIOENCODING": "utf-8"}
    started = time.monotonic()
    process = subprocess.Popen(
        [sys.executable, "-m", "scenarios.app.cli", *args],
        stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
        env=env, cwd=REPO, preexec_fn=_limit,
    )
    timed_out = threading.Event()

    def kill() -> None:
        timed_out.set()
        os.killpg(process.pid, signal.SIGKILL)

    timer = threading.Timer(DEADLINE_S, kill)
    timer.start()
    assert process.stderr is not None
    stderr = process.stderr.read().decode("utf-8", "replace")
    _, status, usage = os.wait4(process.pid, 0)
    timer.cancel()
    process.returncode = os.waitstatus_to_exitcode(status)  # already reaped by wait4
    seconds = time.monotonic() - started
    code = None if timed_out.is_set() else process.returncode
    return Outcome(code, stderr, seconds, usage.ru_maxrss / 1024)


@pytest.fixture(scope="module")
def outcomes(tmp_path_factory: pytest.TempPathFactory) -> dict[tuple[str, str], Outcome]:
    """Every command on every case, run once, three processes at a time."""
    corpus = write_corpus(tmp_path_factory.mktemp("malformed"))

    def jobs() -> Iterator[tuple[Written, str]]:
        for written in corpus:
            for command in COMMANDS:
                yield written, command

    def one(job: tuple[Written, str]) -> tuple[tuple[str, str], Outcome]:
        written, command = job
        target = written.validate if command == "validate" else written.scenario
        return (written.case.name, command), run_bahis(command, str(target))

    with ThreadPoolExecutor(max_workers=3) as pool:
        return dict(pool.map(one, list(jobs())))


def _param(case: Case, command: str) -> object:
    return pytest.param(case.name, command, id=f"{case.name}-{command}")


@pytest.mark.parametrize(("case", "command"),
                         [_param(case, command) for case in CASES for command in COMMANDS])
def test_malformed_file_is_one_line_exit_2(
    outcomes: dict[tuple[str, str], Outcome], case: str, command: str
) -> None:
    outcome = outcomes[case, command]
    assert outcome.code is not None, f"still running after {DEADLINE_S:.0f} s"
    assert outcome.code == 2, f"exit {outcome.code}: {outcome.stderr[-600:]}"
    lines = outcome.stderr.strip().splitlines()
    assert len(lines) == 1, outcome.stderr[-600:]
    assert "Traceback" not in outcome.stderr and "Error:" not in lines[0].split(": error: ")[0]
    assert outcome.peak_mb <= BUDGET_MB, f"peak {outcome.peak_mb:.0f} MB"
    assert outcome.seconds <= DEADLINE_S


def test_the_corpus_covers_every_family() -> None:
    names = {case.name for case in CASES}
    families = ["nul", "deep", "huge", "truncated", "bomb", "laughs", "iri", "oversized", "cycle",
                "disjoint", "entity"]
    assert all(any(family in name for name in names) for family in families)
    assert len(names) == len(CASES)
