"""Writing and reading the whole dataset as TriG or N-Quads.

An export is atomic: the dataset is written to a temporary file in the target's directory and
moved over the target with `os.replace`, so a crash or a full disk never leaves half a file
where a good one was (`ontology.files`: the usual permissions, and a killed writer's temporary
file removed by the next export to the same target). A corrupt file on import is a one-line
`KnowledgeBaseError` naming it.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from kb.backend import FORMATS, Backend
from kb.errors import KnowledgeBaseError, UnknownNameError
from ontology.files import atomic_target

_SUFFIXES = {".trig": "trig", ".nq": "nquads", ".nquads": "nquads"}


def check_format(fmt: str | None, path: Path, default: str | None = None) -> str:
    """The format to use: the one given, else the one the file's suffix says, else
    ``default`` (None: an unknown suffix is an error)."""
    if fmt is None:
        fmt = _SUFFIXES.get(path.suffix.lower(), default)
        if fmt is None:
            raise KnowledgeBaseError(
                f"{path}: cannot tell the format from the suffix {path.suffix!r}: "
                "use .trig or .nq, or pass format='trig'|'nquads'"
            )
    if fmt not in FORMATS:
        raise UnknownNameError("dataset format", fmt, FORMATS)
    return fmt


def write_atomically(backend: Backend, path: Path, fmt: str, prefixes: Mapping[str, str]) -> None:
    """Dumps the dataset to ``path`` through a temporary file and `os.replace`."""
    directory = path.parent if str(path.parent) else Path(".")
    if not directory.is_dir():
        raise KnowledgeBaseError(f"{path}: directory {directory} does not exist")
    try:
        with atomic_target(path) as temporary:
            backend.dump(temporary, fmt, prefixes)
    except OSError as error:
        raise KnowledgeBaseError(f"{path}: cannot write the dataset: {error.strerror}") from None


def read_into(backend: Backend, path: Path, fmt: str) -> None:
    """Loads a dataset file into an empty backend."""
    if not path.is_file():
        raise KnowledgeBaseError(f"{path}: no such dataset file")
    backend.load(path, fmt)
