"""Worker pools whose workers never outlive the process that started them.

``bahis simulate`` and ``bahis evaluate`` run their dialogues in a
`concurrent.futures.ProcessPoolExecutor`. If the parent is killed (``kill -9``, the OOM killer,
a closed terminal), nothing tells an idle worker: it would wait on its queue for good,
re-parented to PID 1, holding its whole world in memory, and the multiprocessing resource
tracker (which lives as long as any worker holds its pipe) with it. `worker_pool` gives every
worker two ways to notice and exit:

- on Linux, ``prctl(PR_SET_PDEATHSIG, SIGKILL)``: the kernel kills the worker when its parent
  dies;
- everywhere, a watchdog thread that checks the parent's pid once a second and exits when it
  changes (the worker has been re-parented).

Once every worker is gone, the resource tracker sees its pipe close and exits too.
"""

from __future__ import annotations

import ctypes
import os
import pickle
import signal
import sys
import threading
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from multiprocessing.context import BaseContext
from typing import Any

_PR_SET_PDEATHSIG = 1
WATCHDOG_PERIOD_S = 1.0
"""How often a worker's watchdog checks that its parent is still there (seconds)."""


def exit_with_parent(parent: int) -> None:
    """Make this process exit when process ``parent`` (its parent) dies: the kernel's
    parent-death signal on Linux, and a watchdog thread everywhere. Exits at once if the
    parent is already gone."""
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
        except (OSError, AttributeError):  # no prctl: the watchdog alone
            pass
    if os.getppid() != parent:  # the parent died before the signal was armed
        os._exit(1)

    def watch() -> None:
        while True:
            time.sleep(WATCHDOG_PERIOD_S)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=watch, name="bahis-parent-watchdog", daemon=True).start()


def _initialise(parent: int, payload: bytes) -> None:
    exit_with_parent(parent)
    initializer, initargs = pickle.loads(payload)  # the heavy imports: after the binding
    initializer(*initargs)


def worker_pool(workers: int, context: BaseContext, initializer: Callable[..., object],
                initargs: tuple[Any, ...]) -> ProcessPoolExecutor:
    """A `ProcessPoolExecutor` of ``workers`` processes, each bound to this process
    (`exit_with_parent`) before it runs ``initializer(*initargs)``.

    The initializer and its arguments travel pickled as bytes, so a starting worker imports
    them (the whole dialogue stack: seconds on a busy machine) only once it is bound: a parent
    killed during that time does not leave it behind."""
    payload = pickle.dumps((initializer, initargs))
    return ProcessPoolExecutor(max_workers=workers, mp_context=context,
                               initializer=_initialise, initargs=(os.getpid(), payload))


__all__ = ["WATCHDOG_PERIOD_S", "exit_with_parent", "worker_pool"]
