"""Atomic files and folders, their permissions, stale temporaries and locks (`ontology.files`)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from ontology.files import (
    FileLockedError,
    atomic_write_bytes,
    locked,
    remove_stale,
    replace_folder,
    temporary_path,
)


def dead_pid() -> int:
    """The pid of a process that has exited (and been reaped)."""
    child = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                           capture_output=True, text=True, check=True)
    return int(child.stdout)


@pytest.fixture
def umask_022():
    old = os.umask(0o022)
    yield
    os.umask(old)


def test_written_files_get_the_umask_permissions_not_0600(tmp_path: Path, umask_022) -> None:
    path = atomic_write_bytes(tmp_path / "a" / "report.md", b"hello")
    assert path.read_bytes() == b"hello"
    assert path.stat().st_mode & 0o777 == 0o644
    os.umask(0o077)
    assert atomic_write_bytes(tmp_path / "private.md", b"x").stat().st_mode & 0o777 == 0o600


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path: Path) -> None:
    from ontology.files import atomic_write

    target = atomic_write_bytes(tmp_path / "x.json", b"old")

    def crash(handle) -> None:
        handle.write(b"half")
        raise OSError(28, "No space left on device")

    with pytest.raises(OSError, match="No space"):
        atomic_write(target, crash)
    assert target.read_bytes() == b"old"
    assert os.listdir(tmp_path) == ["x.json"]


def test_stale_temporaries_of_dead_writers_are_removed_live_ones_kept(tmp_path: Path) -> None:
    target = tmp_path / "policy.npz"
    dead = dead_pid()
    stale_file = tmp_path / f".policy.npz.{dead}-00ff.tmp"
    stale_file.write_bytes(b"half")
    stale_folder = tmp_path / f".policy.npz.{dead}-0aff.tmp"
    (stale_folder / "policies").mkdir(parents=True)
    live = temporary_path(target)  # this process: still writing
    live.write_bytes(b"going on")
    other = tmp_path / f".other.npz.{dead}-00ff.tmp"  # another target's
    other.write_bytes(b"")
    assert sorted(p.name for p in remove_stale(target)) == sorted(
        [stale_file.name, stale_folder.name])
    assert sorted(os.listdir(tmp_path)) == sorted([live.name, other.name])
    atomic_write_bytes(tmp_path / "other.npz", b"new")  # the next write of its target
    assert sorted(os.listdir(tmp_path)) == sorted([live.name, "other.npz"])


def test_a_folder_is_replaced_as_a_whole(tmp_path: Path, umask_022) -> None:
    out = tmp_path / "results"
    out.mkdir()
    (out / "report.md").write_text("old")
    (out / "evaluation.json").write_text("old")
    staging = temporary_path(out)
    staging.mkdir()
    assert staging.stat().st_mode & 0o777 == 0o755
    (staging / "evaluation.json").write_text("new")
    replace_folder(staging, out)
    assert sorted(os.listdir(out)) == ["evaluation.json"]
    assert (out / "evaluation.json").read_text() == "new"
    assert os.listdir(tmp_path) == ["results"]
    fresh = temporary_path(tmp_path / "new")
    fresh.mkdir()
    replace_folder(fresh, tmp_path / "new")
    assert sorted(os.listdir(tmp_path)) == ["new", "results"]


def test_a_locked_target_refuses_a_second_writer_at_once(tmp_path: Path) -> None:
    target = tmp_path / "policy.npz"
    holder = subprocess.Popen(
        [sys.executable, "-c",
         "import sys, time; from pathlib import Path; from ontology.files import locked\n"
         f"with locked(Path({str(target)!r})):\n"
         "    print('held', flush=True); sys.stdin.read()"],
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
        env={**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[2])})
    try:
        assert holder.stdout is not None and holder.stdout.readline().strip() == "held"
        with pytest.raises(FileLockedError, match=f"process {holder.pid}"), locked(target):
            pass
    finally:
        holder.kill()
        holder.wait()
    with locked(target):  # the kernel released the killed holder's lock
        with pytest.raises(FileLockedError, match="another bahis process is writing it"), \
                locked(target):
            pass
