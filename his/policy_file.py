"""Saved learnt policies: a versioned, self-describing, atomically written file.

A policy file is a NumPy ``.npz`` archive (a zip, no pickle anywhere, so loading a file from
elsewhere cannot run code) with three members:

* ``header``: UTF-8 JSON, ``{"format": "bahis-policy", "version": 1, "policy": "ba-learnt",
  "summary_signature": {...}, "config": {...KTDConfig...}, "features": {...layout...},
  "stats": {...}, "sha256": "..."}``;
* ``mean``: θ̄, float64, shape (n,);
* ``covariance``: P, float64, shape (n, n).

It stores what rebuilds the policy: the learning config, from which the
feature map is rebuilt, and the weights with their uncertainty, so that training can even be
resumed; and the summary-space signature it was trained on, because weights are meaningless
on another summary space: a policy trained on one scenario runs on any scenario of the same
summary space, and one trained for another is refused with both spaces named.

Every way a file can be wrong (missing, truncated, corrupt, not ours, from a newer bahis, for
another summary space) is one `PolicyFileError` with a one-line message naming the file.
Writing goes to a temporary file in the same directory, fsynced, then `os.replace`d over the
target, so a crash or a full disk never leaves a half-written policy where a good one was.
"""

from __future__ import annotations

import hashlib
import json
import zipfile
import zlib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import BinaryIO, TypeVar

import numpy as np

from his.errors import PolicyError
from his.features import FeatureMap
from his.learning_config import KTDConfig
from ontology.files import atomic_write

FORMAT = "bahis-policy"
FORMAT_VERSION = 1
"""The version this bahis writes; it reads every version up to this one."""

_ZIP_MAGIC = b"PK\x03\x04"
_MEMBERS = ("header", "mean", "covariance")
_HEADER_LIMIT = 1 << 20
"""The largest header a policy file may declare (bytes); real headers are a few KB."""

Field = TypeVar("Field")


class PolicyFileError(PolicyError):
    """A policy file that cannot be read or written: the message names the file and why."""


class IncompatiblePolicyError(PolicyFileError):
    """A well-formed policy file trained on another summary space than the manager's."""


@dataclass(frozen=True)
class PolicyRecord:
    """Everything a policy file holds.

    Attributes:
        policy: the registry name the policy was built under (``"learnt"``, ``"ba-learnt"``).
        signature: the summary-space signature it was trained on (plain JSON values).
        config: the learning configuration.
        mean: θ̄.
        covariance: P.
        stats: training counters (dialogues, updates, repairs...), plain JSON values.
    """

    policy: str
    signature: dict[str, object]
    config: KTDConfig
    mean: np.ndarray
    covariance: np.ndarray
    stats: dict[str, object] = field(default_factory=dict)


def plain_signature(signature: Mapping[str, object]) -> dict[str, object]:
    """A signature as plain JSON values (tuples become lists), for storing and comparing."""
    plain: dict[str, object] = json.loads(json.dumps(dict(signature)))
    return plain


def describe_signature(signature: Mapping[str, object]) -> str:
    """A one-line summary of a summary space: its fields, their sizes and a short digest.

    >>> describe_signature({"version": 1, "continuous": ["b_top"], "actions": ["a", "b"]})
    'v1 [b_top; 2 actions] #e8ca530d'
    """
    plain = plain_signature(signature)
    parts = []
    for key, value in plain.items():
        if key == "version":
            continue
        if key == "continuous" and isinstance(value, list):
            parts.append("/".join(map(str, value)))
        elif key == "actions" and isinstance(value, list):
            parts.append(f"{len(value)} actions")
        elif isinstance(value, list):
            parts.append(f"{key}x{len(value)}")
        else:
            parts.append(f"{key}={value}")
    digest = hashlib.sha256(json.dumps(plain).encode()).hexdigest()[:8]
    return f"v{plain.get('version', '?')} [{'; '.join(parts)}] #{digest}"


def _first_difference(found: dict[str, object], expected: dict[str, object]) -> str:
    if found == expected:
        return "the same fields in another order"
    for key in sorted(set(found) | set(expected)):
        if found.get(key) != expected.get(key):
            a, b = found.get(key), expected.get(key)
            if isinstance(a, list) and isinstance(b, list):
                extra = [v for v in a if v not in b]
                missing = [v for v in b if v not in a]
                if extra or missing:
                    said = [f"the file has extra {extra}"] if extra else []
                    said += [f"the file lacks {missing}"] if missing else []
                    return f"{key}: {' and '.join(said)}"
                return f"{key}: same values in another order"
            return f"{key}: {a!r} vs {b!r}"
    return "no difference"  # pragma: no cover - only called when they differ


def check_signature(path: Path | str, found: Mapping[str, object], expected: Mapping[str, object]
                    ) -> None:
    """Raise `IncompatiblePolicyError` unless the two summary spaces are the same.

    The comparison is order-sensitive: the order of the fields is the feature layout.
    """
    found_plain, expected_plain = plain_signature(found), plain_signature(expected)
    if list(found_plain.items()) != list(expected_plain.items()):
        raise IncompatiblePolicyError(
            f"{path}: trained on summary space {describe_signature(found_plain)}, this dialogue "
            f"manager uses {describe_signature(expected_plain)} "
            f"({_first_difference(found_plain, expected_plain)}); retrain the policy"
        )


def _checksum(mean: np.ndarray, covariance: np.ndarray) -> str:
    digest = hashlib.sha256()
    digest.update(np.ascontiguousarray(mean, dtype="<f8").tobytes())
    digest.update(np.ascontiguousarray(covariance, dtype="<f8").tobytes())
    return digest.hexdigest()


# -- writing ---------------------------------------------------------------------------------


def save_policy(path: Path | str, record: PolicyRecord) -> Path:
    """Write a policy file atomically; returns its path.

    Raises:
        PolicyFileError: the file cannot be written (missing directory, no permission, full
            disk); the previous file at ``path``, if any, is left untouched.
    """
    path = Path(path)
    mean = np.ascontiguousarray(record.mean, dtype="<f8")
    covariance = np.ascontiguousarray(record.covariance, dtype="<f8")
    header = {
        "format": FORMAT,
        "version": FORMAT_VERSION,
        "policy": record.policy,
        "summary_signature": plain_signature(record.signature),
        "config": record.config.as_dict(),
        "stats": record.stats,
        "dimension": int(mean.shape[0]),
        "sha256": _checksum(mean, covariance),
    }
    # Key order is kept: the order of the signature's fields is the layout of the features.
    header_bytes = np.frombuffer(json.dumps(header).encode("utf-8"), np.uint8)
    try:
        atomic_write(
            path,
            lambda handle: _write_archive(
                handle, header=header_bytes, mean=mean, covariance=covariance
            ),
        )
    except OSError as error:
        raise PolicyFileError(f"{path}: cannot write ({error.strerror or error})") from None
    return path


def _write_archive(
    handle: BinaryIO, *, header: np.ndarray, mean: np.ndarray, covariance: np.ndarray
) -> None:
    """The archive itself (a seam the tests use to simulate a crash mid-write)."""
    np.savez(handle, header=header, mean=mean, covariance=covariance)


# -- reading ---------------------------------------------------------------------------------


def load_policy(
    path: Path | str, expected_signature: Mapping[str, object] | None = None
) -> PolicyRecord:
    """Read and verify a policy file.

    Args:
        path: the file.
        expected_signature: the summary space of the manager that will run the policy; when
            given, a file trained on another one raises `IncompatiblePolicyError`.

    Raises:
        PolicyFileError: the file is missing, unreadable, truncated, corrupt, not a bahis
            policy, or from a newer format version.
    """
    path = Path(path)
    try:
        with open(path, "rb") as handle:
            magic = handle.read(4)
    except FileNotFoundError:
        raise PolicyFileError(f"{path}: no such policy file") from None
    except OSError as error:
        raise PolicyFileError(f"{path}: cannot read ({error.strerror or error})") from None
    if magic != _ZIP_MAGIC:
        what = "empty" if not magic else "not an .npz archive"
        raise PolicyFileError(f"{path}: not a bahis policy file ({what})")
    try:
        with zipfile.ZipFile(path) as archive:
            members = {info.filename.removesuffix(".npy"): info for info in archive.infolist()}
            if "header" not in members:
                raise PolicyFileError(
                    f"{path}: not a bahis policy file (an .npz archive without a bahis header)"
                )
            missing = [m for m in _MEMBERS if m not in members]
            if missing:
                raise PolicyFileError(f"{path}: corrupt policy file (missing {', '.join(missing)})")
            header_bytes = _read_member(path, archive, members["header"], None, np.uint8)
            header = _parse_header(path, header_bytes)
            _check_version(path, header)
            dimension = _declared_dimension(path, header)
            if expected_signature is not None:
                check_signature(path, _field(path, header, "summary_signature", dict),
                                expected_signature)
            mean = _read_member(path, archive, members["mean"], (dimension,))
            covariance = _read_member(path, archive, members["covariance"],
                                      (dimension, dimension))
    except PolicyFileError:
        raise
    except (zipfile.BadZipFile, zlib.error, EOFError, ValueError, OSError, KeyError) as error:
        raise PolicyFileError(
            f"{path}: truncated or corrupt policy file ({type(error).__name__}: {error})"
        ) from None
    return _record_from(path, header, mean, covariance)


def _check_version(path: Path, header: Mapping[str, object]) -> None:
    version = header.get("version")
    if not isinstance(version, int) or isinstance(version, bool) or version < 1:
        raise PolicyFileError(f"{path}: corrupt policy file (format version {version!r})")
    if version > FORMAT_VERSION:
        raise PolicyFileError(
            f"{path}: written by a newer bahis (policy format version {version}, this one reads "
            f"up to {FORMAT_VERSION}); upgrade bahis"
        )


def _declared_dimension(path: Path, header: Mapping[str, object]) -> int:
    """The weights' dimension the header declares, checked against the feature map its
    summary space and learning config give (before any weight is read, so a crafted header
    cannot make the reader allocate more than the summary space needs)."""
    dimension = _field(path, header, "dimension", int)
    signature = _field(path, header, "summary_signature", dict)
    try:
        config = KTDConfig.from_dict(_field(path, header, "config", dict))
        expected = FeatureMap.from_signature(signature, config).dimension
    except (PolicyError, TypeError, ValueError, KeyError, AttributeError) as error:
        raise PolicyFileError(f"{path}: corrupt policy file (summary space: {error})") from None
    if isinstance(dimension, bool) or dimension != expected:
        raise PolicyFileError(
            f"{path}: corrupt policy file (header declares {dimension!r} weights, its summary "
            f"space has {expected})"
        )
    return dimension


def _read_member(
    path: Path,
    archive: zipfile.ZipFile,
    info: zipfile.ZipInfo,
    shape: tuple[int, ...] | None,
    dtype: type[np.generic] = np.float64,
) -> np.ndarray:
    """One array of the archive, its declared shape and type checked before it is read
    (``shape`` None: any 1-d array of at most the header limit)."""
    name = info.filename.removesuffix(".npy")
    with archive.open(info) as member:
        version = np.lib.format.read_magic(member)
        if version == (1, 0):
            declared, fortran, kind = np.lib.format.read_array_header_1_0(member)
        elif version == (2, 0):
            declared, fortran, kind = np.lib.format.read_array_header_2_0(member)
        else:
            raise PolicyFileError(f"{path}: corrupt policy file ({name}: .npy version {version})")
    wanted = np.dtype(dtype).newbyteorder("<") if np.dtype(dtype).itemsize > 1 else np.dtype(dtype)
    size = int(np.prod(declared, dtype=np.int64)) * kind.itemsize if declared else kind.itemsize
    fits = len(declared) == 1 and size <= _HEADER_LIMIT if shape is None else declared == shape
    if kind != wanted or fortran or not fits or size > info.file_size:
        expected = f"{shape}" if shape is not None else f"at most {_HEADER_LIMIT} bytes"
        raise PolicyFileError(
            f"{path}: corrupt policy file ({name} declared as {kind.str} {declared}, expected "
            f"{wanted.str} {expected})"
        )
    with archive.open(info) as member:
        array: np.ndarray = np.lib.format.read_array(member, allow_pickle=False)
    return array


def _parse_header(path: Path, header_bytes: np.ndarray) -> dict[str, object]:
    if header_bytes.dtype != np.uint8 or header_bytes.ndim != 1:
        raise PolicyFileError(f"{path}: not a bahis policy file (its header is not JSON text)")
    try:
        header = json.loads(header_bytes.tobytes().decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as error:
        raise PolicyFileError(f"{path}: corrupt policy file (header: {error})") from None
    if not isinstance(header, dict) or header.get("format") != FORMAT:
        found = header.get("format") if isinstance(header, dict) else type(header).__name__
        raise PolicyFileError(
            f"{path}: not a bahis policy file (format {found!r}, expected {FORMAT!r})"
        )
    return header


def _record_from(
    path: Path, header: dict[str, object], mean: np.ndarray, covariance: np.ndarray
) -> PolicyRecord:
    policy = _field(path, header, "policy", str)
    signature = _field(path, header, "summary_signature", dict)
    config_data = _field(path, header, "config", dict)
    stats = _field(path, header, "stats", dict)
    dimension = _field(path, header, "dimension", int)
    checksum = _field(path, header, "sha256", str)
    if mean.shape != (dimension,) or covariance.shape != (dimension, dimension):
        raise PolicyFileError(
            f"{path}: corrupt policy file (weights of shape {mean.shape} and {covariance.shape}, "
            f"header says {dimension})"
        )
    if mean.dtype != np.dtype("<f8") or covariance.dtype != np.dtype("<f8"):
        raise PolicyFileError(f"{path}: corrupt policy file (weights are not float64)")
    if _checksum(mean, covariance) != checksum:
        raise PolicyFileError(f"{path}: corrupt policy file (checksum mismatch)")
    try:
        config = KTDConfig.from_dict(config_data)
    except (PolicyError, TypeError) as error:
        raise PolicyFileError(f"{path}: corrupt policy file (config: {error})") from None
    return PolicyRecord(
        policy=policy,
        signature=signature,
        config=config,
        mean=mean,
        covariance=covariance,
        stats=stats,
    )


def _field(path: Path, header: Mapping[str, object], key: str, kind: type[Field]) -> Field:
    """A header field, checked to be of its JSON type."""
    value = header.get(key)
    if not isinstance(value, kind):
        raise PolicyFileError(
            f"{path}: corrupt policy file (header field {key!r} missing or not a "
            f"{kind.__name__})"
        )
    return value


__all__ = [
    "FORMAT",
    "FORMAT_VERSION",
    "IncompatiblePolicyError",
    "PolicyFileError",
    "PolicyRecord",
    "check_signature",
    "describe_signature",
    "load_policy",
    "plain_signature",
    "save_policy",
]
