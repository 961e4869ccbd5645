"""Running one risky call in a forked child process, with a deadline and a memory ceiling.

A SPARQL query can be short and still run for hours, allocate gigabytes (an ``ORDER BY`` over
a cross product), wait forever on a silent ``SERVICE`` endpoint, or crash the store's parser
with a stack overflow: in-process, none of that can be stopped once the store's native code
runs. The child is a fork of the caller (the knowledge base already built, nothing to rebuild
or send), limited to ``memory_mb`` more than the caller's data segment, killed at the deadline,
and whatever way it ends becomes one `BahisError` line: the result comes back pickled through a
pipe. POSIX only (``os.fork``), like the rest of the command line's worker handling.
"""

from __future__ import annotations

import faulthandler
import os
import pickle
import resource
import select
import signal
import time
from collections.abc import Callable
from typing import TypeVar

from ontology.errors import BahisError

T = TypeVar("T")

_CHUNK = 1 << 20


def run_isolated(work: Callable[[], T], *, timeout_s: float, memory_mb: int, what: str) -> T:
    """``work()``, computed in a child process and returned here.

    Args:
        work: the call; it may raise `BahisError` (its message is raised here).
        timeout_s: the child is killed when it has not answered by then.
        memory_mb: how much more memory than this process's data segment the child may take.
        what: what the call does, for messages (``"the query"``).

    Raises:
        BahisError: the call's own error, the deadline passed, the memory ceiling reached, or
            the child crashed (each one line naming the limit and how to change it).
    """
    read_fd, write_fd = os.pipe()
    ceiling = _data_segment() + memory_mb * 1024 * 1024
    pid = os.fork()
    if pid == 0:  # the child: never returns
        _child(work, read_fd, write_fd, ceiling)
    os.close(write_fd)
    try:
        data = _read_until(read_fd, time.monotonic() + timeout_s)
    finally:
        os.close(read_fd)
    if data is None:
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
        raise BahisError(f"{what} took longer than {timeout_s:g} s and was stopped "
                         "(--timeout SECONDS to allow more)")
    _, status = os.waitpid(pid, 0)
    if not data:
        raise _crashed(what, status, memory_mb)
    kind, value = pickle.loads(data)
    if kind == "ok":
        return value  # type: ignore[no-any-return]
    if kind == "memory":
        raise _out_of_memory(what, memory_mb)
    raise BahisError(value)


def _child(work: Callable[[], object], read_fd: int, write_fd: int, ceiling: int) -> None:
    code = 0
    try:
        os.close(read_fd)
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, 1)  # a native crash's message must not reach the user's terminal:
        os.dup2(devnull, 2)  # the parent says what happened, in one line
        faulthandler.disable()  # (it may hold its own copy of the terminal's descriptor)
        soft, hard = resource.getrlimit(resource.RLIMIT_DATA)
        if hard == resource.RLIM_INFINITY or ceiling < hard:
            resource.setrlimit(resource.RLIMIT_DATA, (ceiling, hard))
        try:
            answer: tuple[str, object] = ("ok", work())
        except BahisError as error:
            answer = ("error", str(error))
        except MemoryError:
            answer = ("memory", None)
        data = pickle.dumps(answer)
        view = memoryview(data)
        while view:
            view = view[os.write(write_fd, view[:_CHUNK]):]
    except BaseException:  # anything else: the parent reports a crash, never a traceback here
        code = 1
    finally:
        os._exit(code)


def _read_until(fd: int, deadline: float) -> bytes | None:
    """Everything the child writes until it closes the pipe; None when the deadline passes."""
    chunks: list[bytes] = []
    while True:
        remaining = deadline - time.monotonic()
        if remaining <= 0:
            return None
        ready, _, _ = select.select([fd], [], [], remaining)
        if not ready:
            continue
        chunk = os.read(fd, _CHUNK)
        if not chunk:
            return b"".join(chunks)
        chunks.append(chunk)


def _data_segment() -> int:
    """This process's data segment (heap and private mappings) in bytes, from /proc."""
    try:
        with open("/proc/self/status", encoding="ascii") as status:
            for line in status:
                if line.startswith("VmData:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return 0


def _out_of_memory(what: str, memory_mb: int) -> BahisError:
    return BahisError(f"{what} needed more than {memory_mb:,} MB and was stopped "
                      "(--max-memory MB to allow more; a LIMIT or a narrower pattern helps)")


def _crashed(what: str, status: int, memory_mb: int) -> BahisError:
    if os.WIFSIGNALED(status):
        number = os.WTERMSIG(status)
        if number in (signal.SIGABRT, signal.SIGKILL):  # a native allocation failed
            return _out_of_memory(what, memory_mb)
        name = signal.Signals(number).name
        return BahisError(f"{what} crashed the query engine ({name}); it is probably too "
                          "deeply nested or too long: simplify it")
    code = os.waitstatus_to_exitcode(status)
    return BahisError(f"{what} failed in its worker process (exit {code})")


__all__ = ["run_isolated"]
