"""Files written atomically: a temporary file in the same directory, fsynced, then
``os.replace``d over the target, so an interrupted run never leaves half a file where a whole
one was (reports, plots, pictures, recordings). Files get the usual permissions (``0o666``
less the umask); a killed writer's temporary file is removed by the next write of the same
target (`ontology.files`, shared by every layer)."""

from __future__ import annotations

from pathlib import Path

from ontology.files import atomic_write_bytes as _atomic_write_bytes


def atomic_write_bytes(path: Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` through a temporary file and ``os.replace``."""
    return _atomic_write_bytes(Path(path), data)


def atomic_write_text(path: Path, text: str) -> Path:
    """`atomic_write_bytes` for UTF-8 text."""
    return atomic_write_bytes(path, text.encode("utf-8"))


__all__ = ["atomic_write_bytes", "atomic_write_text"]
