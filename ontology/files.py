"""Files and folders written atomically, with the usual permissions; targets locked.

Every file bahis writes (reports, plots, pictures, datasets, policy files, models, recordings)
goes through a temporary sibling that is moved over the target with `os.replace` once it is
complete, so an interrupted run never leaves half a file where a whole one was. This module is
the one place that does it, for every layer.

- **Permissions**: the temporary file is created the way `open` creates files (mode ``0o666``
  less the process umask, so normally ``0o644``), not ``0o600`` as `tempfile.mkstemp` would.
- **Names**: a temporary sibling of ``dir/name`` is ``dir/.name.<pid>-<random>.tmp``. A process
  killed while writing (``kill -9``) cannot remove it; the next write of the same target
  removes the temporary siblings whose process is gone (`remove_stale`).
- **Sets of files**: `replace_folder` moves a completed folder over the target folder in one
  step (an atomic exchange on Linux), so readers see the old set or the new one, never a mix.
- **Locks**: `locked` takes an exclusive lock on a target (a ``.name.lock`` file beside it,
  ``flock``), so two processes never both write the same target believing they succeeded.
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import errno
import os
import re
import secrets
import shutil
import sys
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import BinaryIO

from ontology.errors import BahisError

_STALE = re.compile(r"\.(?P<name>.+)\.(?P<pid>\d+)-[0-9a-f]+(?:-old)?\.tmp")


class FileLockedError(BahisError, OSError):
    """Another process holds the lock on a target."""


def temporary_path(path: Path, suffix: str = "") -> Path:
    """A fresh temporary sibling of ``path``, named so `remove_stale` recognises it."""
    return path.parent / f".{path.name}.{os.getpid()}-{secrets.token_hex(4)}{suffix}.tmp"


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # EPERM: another user's live process
        return True
    return True


def remove_stale(path: Path) -> list[Path]:
    """Remove the temporary siblings of ``path`` left by processes that no longer exist
    (files or folders); returns what was removed. A live writer's siblings are kept."""
    removed: list[Path] = []
    directory = path.parent if str(path.parent) else Path(".")
    try:
        entries = list(os.scandir(directory))
    except OSError:
        return removed
    for entry in entries:
        match = _STALE.fullmatch(entry.name)
        if match is None or match["name"] != path.name or _alive(int(match["pid"])):
            continue
        stale = Path(entry.path)
        with contextlib.suppress(OSError):
            if entry.is_dir(follow_symlinks=False):
                shutil.rmtree(stale)
            else:
                stale.unlink()
            removed.append(stale)
    return removed


def sync_directory(directory: Path) -> None:
    """Make a rename in ``directory`` durable (POSIX); harmless where directories cannot be
    opened."""
    with contextlib.suppress(OSError, AttributeError):
        descriptor = os.open(directory, os.O_RDONLY)
        try:
            os.fsync(descriptor)
        finally:
            os.close(descriptor)


@contextlib.contextmanager
def atomic_target(path: Path) -> Iterator[Path]:
    """The temporary sibling to write ``path``'s new content to (by whatever writes files by
    name); on a normal exit it replaces ``path``, on an error it is removed.

    The writer creates the file itself, so it gets the usual permissions.
    """
    path = Path(path)
    directory = path.parent if str(path.parent) else Path(".")
    remove_stale(path)
    temporary = temporary_path(path)
    try:
        yield temporary
        os.replace(temporary, path)
    except BaseException:
        with contextlib.suppress(OSError):
            temporary.unlink()
        raise
    sync_directory(directory)


def atomic_write(path: Path, write: Callable[[BinaryIO], object]) -> Path:
    """Write ``path`` through a temporary file: ``write(handle)`` fills it, it is fsynced,
    then moved over ``path``. Returns ``path``."""
    path = Path(path)
    with atomic_target(path) as temporary:
        descriptor = os.open(temporary, os.O_WRONLY | os.O_CREAT | os.O_EXCL
                             | getattr(os, "O_BINARY", 0), 0o666)
        with os.fdopen(descriptor, "wb") as handle:
            write(handle)
            handle.flush()
            os.fsync(handle.fileno())
    return path


def atomic_write_bytes(path: Path, data: bytes) -> Path:
    """`atomic_write` of ``data``, creating the parent folders."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return atomic_write(path, lambda handle: handle.write(data))


# ---------------------------------------------------------------------- folders


def _exchange(source: Path, target: Path) -> bool:
    """Swap two folders atomically (Linux ``renameat2(RENAME_EXCHANGE)``); False where the
    system cannot."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        renameat2 = libc.renameat2
    except (OSError, AttributeError):
        return False
    at_fdcwd, rename_exchange = -100, 2
    result = renameat2(at_fdcwd, os.fsencode(source), at_fdcwd, os.fsencode(target),
                       rename_exchange)
    if result == 0:
        return True
    code = ctypes.get_errno()
    if code in (errno.EINVAL, errno.ENOSYS, errno.EPERM):  # file system cannot exchange
        return False
    raise OSError(code, os.strerror(code), str(target))


def replace_folder(staging: Path, target: Path) -> Path:
    """Move the completed folder ``staging`` (a `temporary_path` of ``target``) over the
    folder ``target``, so that ``target`` holds either its old content or the new one.

    On Linux the two folders are exchanged atomically and the old content removed; elsewhere
    the old folder is first renamed aside (a kill between the two renames leaves ``target``
    missing and its old content in a temporary sibling, which the next run removes).
    """
    staging, target = Path(staging), Path(target)
    if not target.exists():
        os.rename(staging, target)
    elif _exchange(staging, target):
        shutil.rmtree(staging, ignore_errors=True)
    else:
        old = target.parent / f".{target.name}.{os.getpid()}-{secrets.token_hex(4)}-old.tmp"
        os.rename(target, old)
        os.rename(staging, target)
        shutil.rmtree(old, ignore_errors=True)
    sync_directory(target.parent if str(target.parent) else Path("."))
    return target


# ---------------------------------------------------------------------- locks


def lock_path(path: Path) -> Path:
    """The lock file of a target: ``.name.lock`` beside it."""
    path = Path(path)
    return path.parent / f".{path.name}.lock"


@contextlib.contextmanager
def locked(path: Path, what: str = "write") -> Iterator[None]:
    """Hold an exclusive lock on ``path`` while the block runs; fail at once if another
    process holds it (the kernel releases the lock of a killed process).

    The lock is a ``flock`` on ``.name.lock`` beside the target (left in place: removing it
    would race with the next locker). Where ``fcntl`` does not exist the block runs unlocked.

    Raises:
        FileLockedError: another process is writing ``path``.
    """
    try:
        import fcntl
    except ImportError:  # not POSIX
        yield
        return
    path = Path(path)
    lock = lock_path(path)
    lock.parent.mkdir(parents=True, exist_ok=True)
    descriptor = os.open(lock, os.O_RDWR | os.O_CREAT, 0o666)
    try:
        try:
            fcntl.flock(descriptor, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(descriptor, 32, 0).decode("ascii", "replace").strip()
            by = f" (process {holder})" if holder.isdigit() else ""
            raise FileLockedError(
                f"{path}: another bahis process is writing it{by}; wait for it to finish "
                f"or {what} somewhere else"
            ) from None
        os.ftruncate(descriptor, 0)
        os.pwrite(descriptor, str(os.getpid()).encode("ascii"), 0)
        yield
    finally:
        os.close(descriptor)  # releases the lock


__all__ = [
    "FileLockedError",
    "atomic_target",
    "atomic_write",
    "atomic_write_bytes",
    "lock_path",
    "locked",
    "remove_stale",
    "replace_folder",
    "sync_directory",
    "temporary_path",
]
