"""A knowledge base on a store other processes write too: refresh on entry, retry on conflict.

A `KnowledgeBase` runs every public method under one re-entrant lock. On a shared store
(`kb.backend.Backend.shared`: the ``"sparql"`` store) that lock is a `RefreshingLock`:
entering it at the outermost level first asks the store whether anyone else wrote since this
process last looked (`Backend.changed_elsewhere`, one small query) and, if so, rebuilds what
the knowledge base mirrors (names, dynamic graphs, cached divergences, the provenance counter)
before the method runs. So a reader process sees every write committed before its call, and
a writer computes its diff against the store as it is.

A write can still race another process's between that check and the update; the store then
refuses it (`kb.errors.StoreConflict`, nothing written), and `retry_on_conflict` runs the
public method again from the top, refreshed. Only the outermost method retries: an inner one
re-raises so that its caller recomputes everything it derived from the stale state.
"""

from __future__ import annotations

import functools
import threading
from collections.abc import Callable
from types import TracebackType
from typing import Concatenate, ParamSpec, Protocol, TypeVar

from kb.errors import KnowledgeBaseError, StoreConflict

P = ParamSpec("P")
R = TypeVar("R")

CONFLICT_ATTEMPTS = 20
"""How often a write is tried before giving up: a safety stop against two processes forever
overwriting each other, not a tuning knob (one retry resolves an ordinary race)."""


class Lock(Protocol):
    """What the knowledge base needs of its lock (`threading.RLock` has it)."""

    def acquire(self, blocking: bool = ..., timeout: float = ...) -> bool:
        """Takes the lock without refreshing (closing must work with the server gone)."""

    def release(self) -> None:
        """Releases one level."""

    def __enter__(self) -> bool:
        """Takes the lock."""

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        """Releases it."""


class RefreshingLock:
    """A re-entrant lock whose outermost ``with`` first calls ``refresh`` (see the module).

    ``acquire``/``release`` take and release it without refreshing.
    """

    def __init__(self, refresh: Callable[[], None]) -> None:
        self._lock = threading.RLock()
        self._refresh = refresh
        self._depth = 0
        self._owner: int | None = None

    def acquire(self, blocking: bool = True, timeout: float = -1) -> bool:
        if not self._lock.acquire(blocking, timeout):
            return False
        self._depth += 1
        self._owner = threading.get_ident()
        return True

    def release(self) -> None:
        self._depth -= 1
        if self._depth == 0:
            self._owner = None
        self._lock.release()

    def __enter__(self) -> bool:
        self.acquire()
        if self._depth == 1:
            try:
                self._refresh()
            except BaseException:
                self.release()
                raise
        return True

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.release()

    @property
    def nested(self) -> bool:
        """Whether the calling thread already holds the lock (inside another method)."""
        return self._owner == threading.get_ident()


class _HasLock(Protocol):
    @property
    def _lock(self) -> Lock: ...


S = TypeVar("S", bound=_HasLock)


def retry_on_conflict(method: Callable[Concatenate[S, P], R]) -> Callable[Concatenate[S, P], R]:
    """Runs a knowledge base's write method again when a shared store refused its write.

    Raises:
        KnowledgeBaseError: the store refused every one of `CONFLICT_ATTEMPTS` attempts.
    """

    @functools.wraps(method)
    def retried(self: S, /, *args: P.args, **kwargs: P.kwargs) -> R:
        lock = self._lock
        for _ in range(CONFLICT_ATTEMPTS):
            try:
                return method(self, *args, **kwargs)
            except StoreConflict:
                if isinstance(lock, RefreshingLock) and lock.nested:
                    raise  # the outermost method recomputes from the fresh state
        raise KnowledgeBaseError(
            f"{method.__name__}: the shared store changed under each of {CONFLICT_ATTEMPTS} "
            "attempts to write: other processes keep writing the same knowledge base"
        )

    return retried
