"""Reading a request's JSON: each refusal is a `RequestError` whose one line names the field
(``turn.text: expected the user's words, got 3``), so every endpoint answers bad input alike."""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from typing import Any

from ontology.errors import BahisError


class RequestError(BahisError, ValueError):
    """A request the service refuses; ``status`` is the HTTP status (400, 401, 403, 404...)."""

    def __init__(self, message: str, status: int = 400) -> None:
        super().__init__(message)
        self.status = status



def read_field(document: Mapping[str, Any], key: str, where: str, kind: type | tuple[type, ...],
          what: str, required: bool = True) -> Any:
    """``document[key]``, checked to be a ``kind`` (``what`` says so in the error); None when
    absent and not ``required``."""
    value = document.get(key)
    if value is None:
        if required:
            raise RequestError(f"{where}.{key}: missing (expected {what})")
        return None
    if isinstance(value, bool) or not isinstance(value, kind):
        raise RequestError(f"{where}.{key}: expected {what}, got {json.dumps(value)[:60]}")
    return value


def read_vector(document: Mapping[str, Any], key: str, where: str, size: int,
           required: bool = True) -> tuple[float, ...] | None:
    """``document[key]`` as ``size`` finite numbers."""
    value = read_field(document, key, where, list, f"a list of {size} numbers", required)
    if value is None:
        return None
    if len(value) != size or not all(isinstance(v, int | float) and not isinstance(v, bool)
                                     and math.isfinite(v) for v in value):
        raise RequestError(f"{where}.{key}: expected a list of {size} finite numbers, got "
                           f"{json.dumps(value)[:60]}")
    return tuple(float(v) for v in value)


def read_object(document: Any, where: str, keys: tuple[str, ...]) -> Mapping[str, Any]:
    """A JSON object with no key but ``keys`` (an unknown one is named in the error)."""
    if not isinstance(document, dict):
        raise RequestError(f"{where}: expected a JSON object, got {json.dumps(document)[:60]}")
    unknown = sorted(set(document) - set(keys))
    if unknown:
        raise RequestError(f"{where}.{unknown[0]}: unknown field (expected one of "
                           f"{', '.join(keys)})")
    return document
