"""Where independent jobs run: the local process pool, or a Ray cluster.

`bahis simulate` (blocks of dialogues) and `bahis evaluate` / `bahis sweep` (training runs and
blocks of test dialogues) describe their work once, as jobs that are functions of their
parameters only (seeded streams per dialogue, the world reset before each one), run by a
per-process worker built once by an initializer. `executor` runs those jobs either in local
worker processes (`concurrent.futures.ProcessPoolExecutor`, the default) or as tasks on a Ray
cluster (`Backend("ray")`): the same job, the same initializer, the same result, so the
numbers are identical for the same seeds whatever the backend, the number of workers or the
order in which jobs finish.

On Ray every task is ``_ray_call(token, setup, fn, job)``: a Ray worker process builds its
per-process state with ``setup``'s initializer the first time it meets the run (``token``), then
only runs jobs, exactly like a pool worker. Both executors hand back
`concurrent.futures.Future` objects (Ray's ``ObjectRef.future()``), so the caller's loop
(``wait``/``as_completed``, follow-up jobs) is the same for both.

Ray is an optional dependency (``pip install "bahis[cluster]"``), imported only when the ray
backend is used. Without an address a Ray instance is started on this machine with ``workers``
CPUs (loopback only, no dashboard) and stopped at the end; with one (``auto``, ``HOST:6379``,
``ray://HOST:10001``; or the ``RAY_ADDRESS`` environment variable) the jobs go to that cluster,
every node of which needs bahis installed (the same version) and the scenario reachable: a
bundled name, or a path that exists on every node.
"""

from __future__ import annotations

import difflib
import uuid
from collections.abc import Callable, Iterator
from concurrent.futures import Future
from contextlib import contextmanager
from dataclasses import dataclass
from multiprocessing import get_context
from typing import Any, Protocol

from ontology.errors import BahisError
from scenarios.processes import worker_pool

BACKENDS = ("local", "ray")
"""The executors: local worker processes, or a Ray cluster."""


class BackendError(BahisError, ValueError):
    """A bad backend, Ray missing, or a cluster that cannot be reached."""


@dataclass(frozen=True)
class Backend:
    """Where the jobs run.

    Attributes:
        name: ``"local"`` (worker processes on this machine) or ``"ray"``.
        address: the Ray cluster to connect to (``auto``, ``HOST:6379``, ``ray://HOST:10001``);
            None: ``RAY_ADDRESS`` if set, else a Ray instance started here for the run.
    """

    name: str = "local"
    address: str | None = None

    def __post_init__(self) -> None:
        if self.name not in BACKENDS:
            close = difflib.get_close_matches(str(self.name), BACKENDS, n=1)
            hint = f" (did you mean {close[0]}?)" if close else ""
            raise BackendError(f"backend must be one of {', '.join(BACKENDS)}, "
                               f"got {self.name!r}{hint}")
        if self.address is not None and self.name != "ray":
            raise BackendError(f"an address ({self.address!r}) needs the ray backend")

    @property
    def local(self) -> bool:
        """Whether the jobs run in local worker processes."""
        return self.name == "local"


LOCAL = Backend()


class Submitter(Protocol):
    """What both executors offer: submit one job, get a future of its result."""

    def submit(self, fn: Callable[[Any], Any], job: Any, /) -> Future[Any]: ...


@contextmanager
def executor(backend: Backend, workers: int, initializer: Callable[..., None],
             initargs: tuple[Any, ...], mp_context: str = "spawn") -> Iterator[Submitter]:
    """Run jobs ``fn(job)`` in worker processes set up by ``initializer(*initargs)``.

    Args:
        backend: local processes or Ray.
        workers: local worker processes (on Ray started here: its CPUs; on a cluster: unused,
            Ray schedules on every CPU of the cluster).
        initializer, initargs: build a worker's state, once per worker process (picklable).
        mp_context: the local pool's start method (``spawn`` or ``fork``).
    """
    if backend.local:
        # each worker exits with this process (`scenarios.processes.worker_pool`)
        with worker_pool(workers, get_context(mp_context), initializer, initargs) as pool:
            yield pool
        return
    ray_executor = _RayExecutor(backend.address, workers, initializer, initargs)
    try:
        yield ray_executor
    finally:
        ray_executor.shutdown()


def _import_ray() -> Any:
    try:
        import ray
    except ImportError:
        raise BackendError('the ray backend needs Ray: pip install "bahis[cluster]"') from None
    return ray


class _RayExecutor:
    """Jobs as Ray tasks; each Ray worker process sets itself up once per run."""

    def __init__(self, address: str | None, workers: int, initializer: Callable[..., None],
                 initargs: tuple[Any, ...]) -> None:
        ray = _import_ray()
        self._ray = ray
        self._started = False
        if not ray.is_initialized():
            options: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False,
                                       "configure_logging": False}
            if address is None and not _env_address():
                options.update(num_cpus=workers, _node_ip_address="127.0.0.1")
            try:
                ray.init(address=address, **options)
            except (ConnectionError, ValueError, RuntimeError, TimeoutError) as error:
                first = str(error).strip().splitlines()[0] if str(error).strip() else ""
                raise BackendError(f"cannot start or reach the Ray cluster "
                                   f"{address or _env_address() or '(local)'}: "
                                   f"{first or type(error).__name__}") from None
            self._started = True
        self._token = uuid.uuid4().hex
        self._setup = ray.put((initializer, initargs))
        self._call = ray.remote(num_cpus=1)(_ray_call)

    def submit(self, fn: Callable[[Any], Any], job: Any, /) -> Future[Any]:
        """Queue one job; its result as a `concurrent.futures.Future`."""
        future: Future[Any] = self._call.remote(self._token, self._setup, fn, job).future()
        return future

    def shutdown(self) -> None:
        """Stop the Ray instance this executor started (a cluster it joined keeps running)."""
        if self._started:
            self._ray.shutdown()
            self._started = False


def _env_address() -> str | None:
    import os

    return os.environ.get("RAY_ADDRESS") or None


_READY: str | None = None
"""The run whose worker state this (Ray worker) process holds."""


def _ray_call(token: str, setup: tuple[Callable[..., None], tuple[Any, ...]],
              fn: Callable[[Any], Any], job: Any) -> Any:
    global _READY  # the per-process worker state, as a pool initializer builds it
    if _READY != token:
        initializer, initargs = setup
        initializer(*initargs)
        _READY = token
    return fn(job)


__all__ = ["BACKENDS", "LOCAL", "Backend", "BackendError", "Submitter", "executor"]
