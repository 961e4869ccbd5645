"""Restorable state, declared once: dataclasses whose every field says how it is saved.

Every part of the reasoner whose values change while a scenario plays is a *restorable*
class (`FactModel`, `BelievedWorld`, `RayCaster`, `Sight`, `AgentState`, and `ReasonerState`,
which holds the reasoner's own bookkeeping and all those parts): a slotted dataclass whose every
attribute is a field declared with the `CopyRule` that saves it and puts it back, e.g.
``pose: np.ndarray = saved_as(ARRAY)``. `save_state` and `restore_state` walk the fields, so

- a field added to a part is in every snapshot by construction (a field declared without a
  rule is refused when the class is defined, and slots refuse an attribute that is no field);
- what is *not* saved says so: `CONSTANT` (set at construction, never changed) and `COUNTER`
  (work done, which keeps counting across restores so a benchmark sees every run).

Saved values are never changed afterwards (arrays are read-only copies, sets frozen), so one
snapshot can be restored any number of times; a restore gives the live part fresh copies.
Nested parts (`STATE`, `STATE_MAP`) are restored *in place*: whoever holds a part keeps
holding the live object.

>>> @restorable
... class Tally:
...     name: str = saved_as(CONSTANT)
...     seen: set[int] = saved_as(SET)
...     total: int = saved_as(KEEP, default=0)
>>> live = Tally("marbles", {1})
>>> saved = save_state(live)
>>> live.seen.add(2); live.total = 5
>>> restore_state(live, saved)
>>> live.seen, live.total
({1}, 0)
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, TypeVar, cast, dataclass_transform

import numpy as np

Saved = tuple[Any, ...]
"""A part's saved field values, in field order (opaque outside this module)."""

_RULE = "bahis.copy_rule"
_T = TypeVar("_T")


@dataclass(frozen=True)
class CopyRule:
    """How one field of a restorable part is saved and put back.

    Attributes:
        saved: whether a snapshot holds the field at all (False: `CONSTANT`, `COUNTER`).
        save: the live value -> a value nobody changes afterwards (None: the value itself).
        thaw: the saved value -> the live value after a restore (None: the saved value itself).
        restore_into: for nested parts, instead of `thaw`: puts the saved value back into the
            live one, in place.
    """

    saved: bool = True
    save: Callable[[Any], Any] | None = None
    thaw: Callable[[Any], Any] | None = None
    restore_into: Callable[[Any, Any], None] | None = None


def frozen_copy(array: np.ndarray) -> np.ndarray:
    """A read-only copy: a snapshot's arrays are restored from many times and must never be
    changed by the reasoner they were restored into (restores copy them back)."""
    copy = np.array(array, copy=True)
    copy.flags.writeable = False
    return copy


CONSTANT = CopyRule(saved=False)
"""Set at construction and never changed (configuration, layout, built geometry): not saved."""
COUNTER = CopyRule(saved=False)
"""A count of work done (rays cast, scenes built): not saved, keeps counting across restores."""
KEEP = CopyRule()
"""Immutable values (numbers, strings, tuples, frozen dataclasses) and built objects that are
only ever queried (the ray soups): the same object is saved and given back."""
ARRAY = CopyRule(save=frozen_copy, thaw=np.ndarray.copy)
"""A numpy array: a read-only copy is saved, a writable copy given back."""
ARRAY_MAP = CopyRule(save=lambda value: {k: frozen_copy(v) for k, v in value.items()},
                     thaw=lambda saved: {k: v.copy() for k, v in saved.items()})
"""A dict of numpy arrays (one per agent), in the same order."""
SET = CopyRule(save=frozenset, thaw=set)
"""A set of immutable values."""
OPTIONAL_SET = CopyRule(save=lambda value: None if value is None else frozenset(value),
                        thaw=lambda saved: None if saved is None else set(saved))
"""A set of immutable values, or None."""
SET_MAP = CopyRule(save=lambda value: {k: frozenset(v) for k, v in value.items()},
                   thaw=lambda saved: {k: set(v) for k, v in saved.items()})
"""A dict of sets of immutable values (a body's neighbours, what each human was told)."""
LIST = CopyRule(save=tuple, thaw=list)
"""A list of immutable values."""
MAPPING = CopyRule(save=dict, thaw=dict)
"""A dict of immutable values."""


def saved_as(rule: CopyRule, *, default: Any = dataclasses.MISSING,
             default_factory: Any = dataclasses.MISSING, init: bool = True) -> Any:
    """A field of a restorable part, saved and put back by ``rule`` (the keyword options are
    those of `dataclasses.field`)."""
    return dataclasses.field(default=default, default_factory=default_factory, init=init,
                             metadata={_RULE: rule})


def copy_rule(item: dataclasses.Field[Any]) -> CopyRule | None:
    """The rule a field was declared with (`saved_as`), None for a plain dataclass field."""
    rule = item.metadata.get(_RULE)
    return rule if isinstance(rule, CopyRule) else None


_COMPILED: dict[type, tuple[Callable[[Any], Saved], Callable[[Any, Saved], None]]] = {}
"""Per restorable class, its save and restore functions (`_compile`)."""


@dataclass_transform(eq_default=False, field_specifiers=(saved_as,))
def restorable(cls: type[_T]) -> type[_T]:
    """Make ``cls`` a restorable part: a slotted dataclass (no generated equality or repr:
    parts hold arrays) whose every field is declared with `saved_as`. A class that defines its
    own ``__init__`` keeps it.

    Raises:
        TypeError: a field has no copy rule.
    """
    part = dataclasses.dataclass(eq=False, repr=False, slots=True)(cls)
    rules = {}
    for item in dataclasses.fields(cast(Any, part)):
        rule = copy_rule(item)
        if rule is None:
            raise TypeError(f"{cls.__name__}.{item.name}: a field of a restorable part needs a "
                            "copy rule: declare it with saved_as(CONSTANT | KEEP | ARRAY | ...)")
        if rule.saved:
            rules[item.name] = rule
    _COMPILED[part] = _compile(rules)
    return part


def _compile(rules: dict[str, CopyRule]
             ) -> tuple[Callable[[Any], Saved], Callable[[Any, Saved], None]]:
    """Straight-line save and restore functions for one class's saved fields: what a loop over
    the rules would do, without its per-field lookups and calls. Measured on the flat (81
    saved fields): a restore took 40 us more as a loop; it runs before every simulated
    dialogue. The generated code reads ``part.f = thaw_f(saved_f)`` per field."""
    env: dict[str, Any] = {}
    saves, restores = [], []
    for name, rule in rules.items():
        live, saved = f"part.{name}", f"saved_{name}"
        if rule.save is None:
            saves.append(live)
        else:
            env[f"save_{name}"] = rule.save
            saves.append(f"save_{name}({live})")
        if rule.restore_into is not None:
            env[f"into_{name}"] = rule.restore_into
            restores.append(f"into_{name}({live}, {saved})")
        elif rule.thaw is None:
            restores.append(f"{live} = {saved}")
        else:
            env[f"thaw_{name}"] = rule.thaw
            restores.append(f"{live} = thaw_{name}({saved})")
    unpack = ", ".join(f"saved_{name}" for name in rules)
    source = (f"def save(part):\n    return ({''.join(s + ', ' for s in saves)})\n"
              f"def restore(part, saved):\n    [{unpack}] = saved\n"
              + "".join(f"    {line}\n" for line in restores))
    exec(source, env)  # the source is built above from field names only
    return env["save"], env["restore"]


def save_state(part: Any) -> Saved:
    """Every saved field of a restorable part, by its rule."""
    return _COMPILED[type(part)][0](part)


def restore_state(part: Any, saved: Saved) -> None:
    """Put back every saved field of ``part`` from `save_state`'s result (which stays as it
    was: it can be restored again)."""
    _COMPILED[type(part)][1](part, saved)


def _restore_each(live: dict[str, Any], saved: dict[str, Saved]) -> None:
    for key, part in live.items():
        restore_state(part, saved[key])


STATE = CopyRule(save=save_state, restore_into=restore_state)
"""A nested restorable part, restored in place (whoever holds it keeps holding it)."""
STATE_MAP = CopyRule(save=lambda value: {k: save_state(v) for k, v in value.items()},
                     restore_into=_restore_each)
"""A dict of restorable parts under fixed keys (one per agent), each restored in place."""


__all__ = [
    "ARRAY", "ARRAY_MAP", "CONSTANT", "COUNTER", "KEEP", "LIST", "MAPPING", "OPTIONAL_SET",
    "SET", "SET_MAP", "STATE", "STATE_MAP", "CopyRule", "Saved", "copy_rule",
    "frozen_copy", "restorable", "restore_state", "save_state", "saved_as",
]
