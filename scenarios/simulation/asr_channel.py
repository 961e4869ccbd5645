"""Confusions drawn from the measured ``asr`` error model instead of the uniform channel's.

For one meant act: the best hypothesis is right with the measured probability of its act class;
the N-best length is drawn from the measured lengths (when right, when wrong); the confusions
are drawn by the measured kinds, a substituted value by the measured value confusions (Book is
heard as Ball as often as it was), an inserted item by the measured slots; when the best is
wrong, the meant act stands at the measured rank (or is missing); the confidences are a
measured confidence vector of that length. What a confusion does to an act that the
measurements cannot say (another slot for a value, another act type never observed) is left to
the uniform channel's own rules (`Confusing`), so both channels change acts the same way.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Protocol

import numpy as np

from his.acts import DialogueAct, Item
from scenarios.simulation.asr_model import KINDS, ConditionModel


class Confusing(Protocol):
    """What the measured draws need of the channel: its own way of changing an act, and the
    values of a slot."""

    def apply_confusion(self, act: DialogueAct, kind: int, rng: np.random.Generator
                        ) -> DialogueAct | None: ...

    def slot_values(self, slot: str) -> tuple[str, ...]: ...


_UNIFORM_KIND = {"type": 0, "slot": 1, "value": 2}
"""The uniform channel's code of the confusion kinds it knows (`Channel.apply_confusion`)."""


class MeasuredConfusions:
    """Draws N-best lists as the measured channel made them.

    Args:
        model: one condition of the error model.
        channel: the channel whose rules apply a confusion the measurements do not detail.
    """

    def __init__(self, model: ConditionModel, channel: Confusing) -> None:
        self.model = model
        self.channel = channel

    def speech(self, act: DialogueAct, rng: np.random.Generator
               ) -> list[tuple[DialogueAct, float]]:
        """Hypotheses ``(act, confidence)``, best first."""
        m = self.model
        right = rng.random() < m.p_correct(act)
        n = _draw(m.lengths_right if right else m.lengths_wrong, rng) + 1
        confusions = distinct_confusions(act, n, self.confuse, rng)
        if right or not confusions:
            order = [act, *confusions]
        else:
            rank = _draw(m.rank, rng)  # its index in the list; 0: not in the list
            order = list(confusions)
            if rank:
                order.insert(min(rank, len(order)), act)
        order = order[:n]
        return list(zip(order, self._confidences(len(order), rng), strict=True))

    def confuse(self, act: DialogueAct, rng: np.random.Generator) -> DialogueAct | None:
        """One confusion of a kind drawn from the measured kinds."""
        counts = [self.model.kinds.get(k, 0) for k in KINDS]
        kind = KINDS[_draw(counts, rng)] if sum(counts) else "value"
        if kind == "null":
            return DialogueAct.null()
        if kind == "drop":
            if not act.items:
                return DialogueAct.null()
            drop = int(rng.integers(len(act.items)))
            return DialogueAct(act.type, tuple(i for k, i in enumerate(act.items) if k != drop))
        if kind == "insert":
            return self._insert(act, rng)
        if kind == "type":
            heard = self._measured(self.model.types.get(act.type, {}), rng)
            if heard is not None and heard != act.type:
                return DialogueAct(heard, () if heard == "null" else act.items)
        if kind == "value":
            changed = self._value(act, rng)
            if changed is not None:
                return changed
        return self.channel.apply_confusion(act, _UNIFORM_KIND[kind], rng)

    def _value(self, act: DialogueAct, rng: np.random.Generator) -> DialogueAct | None:
        """A measured substitution of one item's value, among the values the slot takes here."""
        measured = self.model.values
        options = [i for i in act.items if i.value and measured.get(i.slot, {}).get(i.value)]
        if not options:
            return None
        item = options[int(rng.integers(len(options)))]
        allowed = set(self.channel.slot_values(item.slot))
        row = {v: c for v, c in self.model.values[item.slot][item.value].items() if v in allowed}
        heard = self._measured(row, rng)
        if heard is None:
            return None
        new = Item(item.slot, heard, item.negated)
        return DialogueAct(act.type, tuple(new if i == item else i for i in act.items))

    def _insert(self, act: DialogueAct, rng: np.random.Generator) -> DialogueAct | None:
        said = {i.slot for i in act.items}
        row = {s: c for s, c in self.model.inserted.items()
               if s not in said and self.channel.slot_values(s)}
        slot = self._measured(row, rng)
        if slot is None:
            return None
        values = self.channel.slot_values(slot)
        return act.with_items(Item(slot, values[int(rng.integers(len(values)))]))

    def _confidences(self, n: int, rng: np.random.Generator) -> list[float]:
        measured = self.model.confidences.get(n, ())
        if measured:
            vector = measured[int(rng.integers(len(measured)))]
            total = sum(vector)
            if total > 0:
                return [c / total for c in vector]
        return [float(c) for c in np.sort(rng.dirichlet(np.ones(n)))[::-1]]

    @staticmethod
    def _measured(counts: Mapping[str, int], rng: np.random.Generator) -> str | None:
        names = sorted(counts)
        if not names or not sum(counts.values()):
            return None
        return names[_draw([counts[n] for n in names], rng)]


def _draw(counts: Sequence[int], rng: np.random.Generator) -> int:
    """An index drawn with probability proportional to its count (uniform when all are 0)."""
    weights = np.asarray(counts, dtype=float)
    total = weights.sum()
    if total <= 0:
        return int(rng.integers(len(weights)))
    return int(rng.choice(len(weights), p=weights / total))



def distinct_confusions(act: DialogueAct, n: int,
                        confuse: Callable[[DialogueAct, np.random.Generator], DialogueAct | None],
                        rng: np.random.Generator) -> list[DialogueAct]:
    """Up to ``n`` distinct acts other than ``act`` drawn from ``confuse``, in the order drawn,
    within ``3 n`` draws (a confusion model may offer few alternatives): the wrong entries of
    an N-best list, for the uniform channel and the measured one alike."""
    confusions: list[DialogueAct] = []
    for _ in range(3 * n):
        if len(confusions) >= n:
            break
        other = confuse(act, rng)
        if other is not None and other != act and other not in confusions:
            confusions.append(other)
    return confusions


__all__ = ["Confusing", "MeasuredConfusions", "distinct_confusions"]
