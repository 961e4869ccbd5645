"""`reasoner.restorable`: every field of a part declares how it is saved, and nothing else can
be set on a part, so a snapshot cannot forget state."""

from __future__ import annotations

import numpy as np
import pytest

from reasoner.restorable import (
    ARRAY,
    CONSTANT,
    COUNTER,
    SET,
    STATE,
    restorable,
    restore_state,
    save_state,
    saved_as,
)


@restorable
class _Inner:
    values: np.ndarray = saved_as(ARRAY)


@restorable
class _Outer:
    name: str = saved_as(CONSTANT)
    seen: set[int] = saved_as(SET)
    inner: _Inner = saved_as(STATE)
    work: int = saved_as(COUNTER, default=0)


def test_a_field_without_a_copy_rule_is_refused():
    with pytest.raises(TypeError, match="Broken.count: a field of a restorable part needs"):
        @restorable
        class Broken:
            count: int = 0


def test_an_attribute_that_is_no_field_cannot_be_set():
    part = _Outer("a", set(), _Inner(np.zeros(2)))
    undeclared = "cache"
    with pytest.raises(AttributeError):
        setattr(part, undeclared, {})


def test_restore_puts_back_saved_fields_in_place_and_leaves_the_others():
    inner = _Inner(np.zeros(2))
    part = _Outer("a", {1}, inner)
    saved = save_state(part)
    part.seen.add(2)
    part.inner.values[0] = 5.0
    part.work = 3
    for _ in range(2):  # a snapshot is restored any number of times
        restore_state(part, saved)
        assert part.seen == {1} and part.inner is inner and part.work == 3
        assert part.inner.values.tolist() == [0.0, 0.0] and part.inner.values.flags.writeable
        part.inner.values[1] = 7.0
