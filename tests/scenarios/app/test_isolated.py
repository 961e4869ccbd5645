"""`run_isolated`: whatever way the child ends, the caller gets a value or one BahisError line."""

from __future__ import annotations

import os
import signal
import time

import pytest

from ontology.errors import BahisError
from scenarios.app.isolated import run_isolated


def test_the_value_comes_back() -> None:
    assert run_isolated(lambda: {"rows": list(range(100_000))}, timeout_s=30, memory_mb=500,
                        what="the call") == {"rows": list(range(100_000))}


def test_the_childs_error_is_raised_here() -> None:
    def fail() -> None:
        raise BahisError("SPARQL syntax error at line 1")

    with pytest.raises(BahisError, match="^SPARQL syntax error at line 1$"):
        run_isolated(fail, timeout_s=30, memory_mb=500, what="the call")


def test_a_hang_is_stopped_at_the_deadline() -> None:
    started = time.monotonic()
    with pytest.raises(BahisError, match=r"the call took longer than 0\.5 s .*--timeout"):
        run_isolated(lambda: time.sleep(60), timeout_s=0.5, memory_mb=500, what="the call")
    assert time.monotonic() - started < 5


def test_a_crash_is_reported_not_inherited() -> None:
    def crash() -> None:
        os.kill(os.getpid(), signal.SIGSEGV)

    with pytest.raises(BahisError, match=r"crashed the query engine \(SIGSEGV\)"):
        run_isolated(crash, timeout_s=30, memory_mb=500, what="the call")


def test_memory_beyond_the_ceiling_is_stopped() -> None:
    with pytest.raises(BahisError, match=r"needed more than 50 MB .*--max-memory"):
        run_isolated(lambda: bytearray(400 * 1024 * 1024), timeout_s=30, memory_mb=50,
                     what="the call")
