"""What makes ``bahis serve --kb DIR`` survive a restart: a journal of every committed write.

The knowledge base on disk holds each agent's facts, but not what the geometric reasoner
needs to go on: the true poses (metres and degrees, not facts), where each human believes
every object is (her believed world, from which her facts follow), and what each one saw
last. So the server keeps, next to the store (``DIR/bahis-serve.jsonl``), one JSON line per
write it committed, in the order it committed them:

- ``{"perception": {"objects": [...], "agents": [...]}}``: a perception post, as validated;
- ``{"event": {...}}``: a scenario event posted to ``/api/events``;
- ``{"play": N}``: the rest of the event script played (N events);
- ``{"tell": AGENT, "about": SUBJECT, "facts": [[relation, object], ...], "cause": "..."}``:
  a dialogue told a human where something is and she accepted it;
- ``{"execute": [action, object, to], "dialogue": ID}``: a dialogue's command executed;
- ``{"dialogue": ID}``: a dialogue opened (so ids are not reused after a restart).

Every line carries ``"step"``, the world's clock after it. A line is written (and flushed to
the disk with ``fsync``) after the write succeeded and before the request is answered: an
answered write is in the journal; a write interrupted by a crash was never answered and is
not. The first line says which scenario and whether its event script was played.

At a restart the store is rebuilt from the journal: the scenario's world is built into the
emptied store and every line is applied again, in order. The reasoner and the knowledge base
are deterministic, so the world comes back as it was after the last answered write: the true
poses, every agent's facts, divergences and provenance records. Dialogue sessions do not
survive (their executed commands and what they told do). A last line torn by the crash is
dropped.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

from ontology.errors import BahisError

JOURNAL_NAME = "bahis-serve.jsonl"
"""The journal's file name, inside the store's directory."""
FORMAT = "bahis serve journal"
VERSION = 1
_STORE_FILE = re.compile(
    r"^(\d+\.(sst|log|blob)|CURRENT|IDENTITY|LOCK|LOG(\.old\.\d+)?|MANIFEST-\d+|OPTIONS-\d+"
    r"(\.dbtmp)?|\d+\.dbtmp)$")
"""The files an on-disk Oxigraph (RocksDB) store is made of."""


class JournalError(BahisError):
    """A journal that cannot be used (one line naming the file and the line)."""


@dataclass(frozen=True)
class Header:
    """The journal's first line: the scenario served and whether its events were played."""

    scenario: str
    events_played: bool

    def as_json(self) -> dict[str, Any]:
        """The line as written."""
        return {"journal": FORMAT, "version": VERSION, "scenario": self.scenario,
                "events_played": self.events_played}


class Journal:
    """The open journal of a served store: `append` one committed write at a time.

    The file is locked (``flock``) while it is open, so a second server on the same directory
    is refused instead of rebuilding a store that is in use.
    """

    def __init__(self, path: Path, handle: IO[str]) -> None:
        self.path = path
        self._handle = handle
        self.entries = 0

    @staticmethod
    def path_in(directory: Path) -> Path:
        """Where the journal of a store directory is."""
        return directory / JOURNAL_NAME

    @classmethod
    def _lock(cls, path: Path, mode: str) -> IO[str]:
        import fcntl

        try:
            handle = open(path, mode, encoding="utf-8")  # noqa: SIM115 - kept open, closed by close()
        except OSError as error:
            raise JournalError(f"{path}: cannot open the journal ({error.strerror})") from None
        try:
            fcntl.flock(handle.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            handle.close()
            raise JournalError(f"{path.parent}: in use by another bahis serve (its journal "
                               "is locked)") from None
        return handle

    @classmethod
    def create(cls, directory: Path, header: Header) -> Journal:
        """A new journal in ``directory`` holding only its header (durable on return)."""
        directory.mkdir(parents=True, exist_ok=True)
        path = cls.path_in(directory)
        handle = cls._lock(path, "a+")
        handle.seek(0)
        handle.truncate()
        journal = cls(path, handle)
        journal._write(header.as_json())
        _sync_directory(directory)
        return journal

    @classmethod
    def reopen(cls, directory: Path) -> tuple[Journal, Header, list[dict[str, Any]]]:
        """The journal of ``directory``, its header and its entries, ready to append (a torn
        last line is cut off)."""
        path = cls.path_in(directory)
        handle = cls._lock(path, "r+")
        try:
            header, entries, good_size = _read(path, handle.read())
            handle.seek(good_size)
            handle.truncate()
        except BaseException:
            handle.close()
            raise
        journal = cls(path, handle)
        journal.entries = len(entries)
        return journal, header, entries

    def _write(self, line: dict[str, Any]) -> None:
        self._handle.write(json.dumps(line, ensure_ascii=False, separators=(",", ":")) + "\n")
        self._handle.flush()
        os.fsync(self._handle.fileno())

    def append(self, entry: dict[str, Any]) -> None:
        """Writes one committed write; durable on return."""
        self._write(entry)
        self.entries += 1

    def close(self) -> None:
        """Closes the file (and releases its lock)."""
        self._handle.close()


def _read(path: Path, text: str) -> tuple[Header, list[dict[str, Any]], int]:
    """Header, entries and the size of the well-formed part (a torn last line excluded)."""
    lines = text.split("\n")
    complete, torn = lines[:-1], lines[-1]  # after the last newline: a torn write, or ""
    good_size = len(text.encode("utf-8")) - len(torn.encode("utf-8"))
    documents: list[dict[str, Any]] = []
    for number, line in enumerate(complete, 1):
        try:
            document = json.loads(line)
        except json.JSONDecodeError as error:
            if number == len(complete) and not torn:
                # the last line, complete but undecodable: cut short by the crash
                good_size -= len(line.encode("utf-8")) + 1
                break
            raise JournalError(f"{path}:{number}: not a JSON line ({error.msg})") from None
        if not isinstance(document, dict):
            raise JournalError(f"{path}:{number}: expected a JSON object")
        documents.append(document)
    if not documents:
        raise JournalError(f"{path}: empty journal (no header line)")
    first = documents[0]
    if first.get("journal") != FORMAT or first.get("version") != VERSION:
        raise JournalError(f"{path}:1: not a {FORMAT} (version {VERSION}) header")
    scenario, played = first.get("scenario"), first.get("events_played")
    if not isinstance(scenario, str) or not isinstance(played, bool):
        raise JournalError(f"{path}:1: header: expected 'scenario' (a name) and "
                           "'events_played' (true or false)")
    return Header(scenario, played), documents[1:], good_size


def has_journal(directory: Path) -> bool:
    """Whether ``directory`` is a store ``bahis serve`` keeps a journal of."""
    return Journal.path_in(directory).is_file()


def empty_store(directory: Path) -> None:
    """Removes the on-disk store of ``directory``, keeping its journal (the store is rebuilt
    from it). Refuses when the directory holds anything else."""
    names = [p.name for p in directory.iterdir() if p.name != JOURNAL_NAME]
    strangers = sorted(n for n in names if not _STORE_FILE.match(n))
    if strangers:
        raise JournalError(f"{directory}: holds {strangers[0]}, which is neither the store's "
                           "nor the journal's: not rebuilding it")
    for name in names:
        (directory / name).unlink()
    _sync_directory(directory)


def _sync_directory(directory: Path) -> None:
    with contextlib.suppress(OSError):  # not every file system syncs directories
        descriptor = os.open(directory, os.O_RDONLY)
        try:
            os.fsync(descriptor)
        finally:
            os.close(descriptor)


def lines(path: Path) -> Iterator[dict[str, Any]]:
    """The entries of a journal (for tools and tests), header excluded."""
    _, entries, _ = _read(path, path.read_text(encoding="utf-8"))
    yield from entries


__all__ = ["JOURNAL_NAME", "Header", "Journal", "JournalError", "empty_store", "has_journal"]
