"""The error channel: what the robot's speech and gesture recognition make of a user's turn.

A simulated user's true act goes through a noisy channel that returns what a recogniser and a
semantic parser would: an N-best list of user acts with normalised confidences (after
PyDial's benchmarks). At semantic error rate ``e``:

- the list has 1 to ``max_nbest`` (<= 5) entries, their number drawn uniformly;
- with probability ``1 − e`` the top entry is the true act; otherwise it is a confusion of it
  and the true act is still somewhere in the list with probability ``keep_true``;
- a confusion changes one thing: the act **type** (affirm ↔ negate, inform → deny, ...), a
  **slot** (hasColor → another attribute with one of its values, isOn → isIn with the same
  landmark when that is a value of it) or a **value** (brown → red, BEDSIDE_TABLE → SHELF,
  Book → Mug); alternatives come from the dialogue manager's task model, i.e. the ontology;
- confidences are a sorted Dirichlet draw, so the top entry is the most confident one, then
  normalised by `NBest`. At ``e = 0`` the N-best list is the true act alone (confidence 1).

Pointing has its own noise: with probability ``pointing_error_rate`` (the speech rate unless
set) the gesture is seen on a neighbour of the pointed thing (its ``isNextTo``-style facts in the
robot's graph: the domain's symmetric spatial relation). The observed gesture is fused into the
hypotheses as the item the user's gesture stands for (``object=X``, or the location relation for a
landmark), with some belief left on the neighbours of the observed target when ``e > 0``, as
the parser's own gesture fusion does for typed input.

With ``error_model="asr"`` the speech confusions are not uniform but drawn from a model measured
on bahis's own recogniser (`scenarios.simulation.asr_model`, `scenarios.simulation.asr_channel`):
the error rate, the kinds of confusion, the value confusions, N-best shapes and confidences are
the corpus's, of one noise condition, and ``error_rate`` only sets the pointing noise.

Every draw comes from the generator handed in, so a channel is reproducible.
"""

from __future__ import annotations

import bisect
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from his.acts import DialogueAct, Item, NBest
from his.taskmodel import OBJECT, TaskModel
from ontology.errors import BahisError, UnknownNameError
from scenarios.simulation.asr_channel import MeasuredConfusions, distinct_confusions
from scenarios.simulation.asr_model import load_asr_model
from scenarios.simulation.user import UserTurn

ITEM_TYPES = ("inform", "affirm", "negate", "deny")
"""Act types a recogniser confuses an act that carries items with."""
BARE_TYPES = ("affirm", "negate", "null")
"""Act types a recogniser confuses an act without items with."""
ERROR_MODELS = ("uniform", "asr")
"""How speech confusions are drawn: at a chosen rate, or as measured on real recognition."""


class ChannelError(BahisError, ValueError):
    """A channel parameter is out of range."""


@dataclass(frozen=True)
class ChannelConfig:
    """Noise of the speech and gesture channel.

    Attributes:
        error_rate: the semantic error rate ``e``: P(top hypothesis is not the true act).
        max_nbest: the longest N-best list (at most 5, as the study's recogniser).
        keep_true: when the top is wrong, P(the true act is further down the list).
        confusion_weights: relative weights of type, slot and value confusions.
        concentration: the Dirichlet concentration of the confidences (1: flat; higher:
            more even lists).
        pointing_error_rate: P(the gesture is seen on a neighbour); None: ``error_rate``.
        gesture_doubt: with ``e > 0``, the share of a hypothesis's confidence moved from the
            observed gesture target to its neighbours.
        error_model: ``"uniform"`` (confusions at ``error_rate``) or ``"asr"`` (measured).
        error_model_file: the asr model's file; None: the one shipped with bahis.
        asr_condition: which measured noise condition (``clean``, ``snr20``, ``snr10``, or
            ``all`` pooled).
    """

    error_rate: float = 0.15
    max_nbest: int = 5
    keep_true: float = 0.7
    confusion_weights: tuple[float, float, float] = (1.0, 1.0, 2.0)
    concentration: float = 1.0
    pointing_error_rate: float | None = None
    gesture_doubt: float = 0.2
    error_model: str = "uniform"
    error_model_file: str | None = None
    asr_condition: str = "all"

    def __post_init__(self) -> None:
        probabilities = {"error_rate": self.error_rate, "keep_true": self.keep_true,
                         "gesture_doubt": self.gesture_doubt}
        if self.pointing_error_rate is not None:
            probabilities["pointing_error_rate"] = self.pointing_error_rate
        for name, value in probabilities.items():
            if not isinstance(value, (int, float)) or not 0.0 <= value <= 1.0:
                raise ChannelError(f"ChannelConfig.{name} must be in [0, 1], got {value!r}")
        if not isinstance(self.max_nbest, int) or not 1 <= self.max_nbest <= 5:
            raise ChannelError(f"ChannelConfig.max_nbest must be 1..5, got {self.max_nbest!r}")
        weights = tuple(self.confusion_weights)
        if len(weights) != 3 or any(w < 0 for w in weights) or sum(weights) <= 0:
            raise ChannelError("ChannelConfig.confusion_weights: three weights >= 0, not all 0, "
                               f"got {self.confusion_weights!r}")
        if not self.concentration > 0:
            raise ChannelError(f"ChannelConfig.concentration must be > 0, got {self.concentration}")
        if self.error_model not in ERROR_MODELS:
            raise UnknownNameError("error model", str(self.error_model), ERROR_MODELS)

    @property
    def pointing_rate(self) -> float:
        """The gesture's error rate in force."""
        return self.error_rate if self.pointing_error_rate is None else self.pointing_error_rate


@dataclass(frozen=True)
class Observation:
    """What the robot perceived of one user turn.

    Attributes:
        nbest: the recognised hypotheses (gesture fused).
        pointing: where the gesture was seen (None: no gesture).
        true_act: what the user meant (her act with the pointed item).
    """

    nbest: NBest
    pointing: str | None
    true_act: DialogueAct


class Channel:
    """The noisy channel of one knowledge base and task model.

    Args:
        model: the dialogue manager's task model (slots and their values).
        kb: the knowledge base (the robot's neighbour facts, for gesture noise).
        config: the noise parameters.

    Raises:
        AsrModelError: the asr error model's file is missing or corrupt.
    """

    def __init__(self, model: TaskModel, kb: object, config: ChannelConfig | None = None) -> None:
        self.model = model
        self.kb = kb
        self.config = config or ChannelConfig()
        domain = kb.domain  # type: ignore[attr-defined]
        symmetric = [r.name for r in domain.spatial_relations if r.symmetric]
        self._next_to = symmetric[0] if symmetric else None
        self._kinds = {s.name: s.kind for s in model.slots.values()}
        weights = np.array(self.config.confusion_weights, dtype=float)
        self._weights = weights / weights.sum()
        # the cumulative distribution `numpy.random.Generator.choice` builds from them, so
        # that a draw is one uniform number and a bisection (the same draw, without the
        # validation and array set-up choice repeats at every call)
        cdf = self._weights.cumsum()
        cdf /= cdf[-1]
        self._cdf = [float(x) for x in cdf]
        self._neighbours: dict[str, tuple[str, ...]] = {}
        self._measured: MeasuredConfusions | None = None
        if self.config.error_model == "asr":
            measured = load_asr_model(self.config.error_model_file)
            self._measured = MeasuredConfusions(measured.condition(self.config.asr_condition),
                                                self)

    def neighbours(self, thing: str) -> tuple[str, ...]:
        """What the robot sees next to a thing (cached per channel: call `forget` when the
        world changed)."""
        if thing not in self._neighbours:
            if self._next_to is None:
                self._neighbours[thing] = ()
            else:
                self._neighbours[thing] = tuple(sorted(
                    o for r, o in self.kb.facts_about(None, thing)  # type: ignore[attr-defined]
                    if r == self._next_to))
        return self._neighbours[thing]

    def forget(self) -> None:
        """Drop cached neighbour facts (the world moved)."""
        self._neighbours.clear()

    # ------------------------------------------------------------------ one turn
    def observe(self, turn: UserTurn, rng: np.random.Generator) -> Observation:
        """The N-best list and the seen gesture of one user turn."""
        pointing = self.point(turn.pointing, rng) if turn.pointing else None
        hypotheses = self.speech(turn.act, rng)
        if pointing is not None and turn.gesture_slot:
            hypotheses = self._fuse(hypotheses, turn.gesture_slot, pointing)
        return Observation(NBest(hypotheses), pointing, turn.meant)

    def point(self, target: str, rng: np.random.Generator) -> str:
        """Where a gesture at ``target`` is seen: the target, or one of its neighbours."""
        rate = self.config.pointing_rate
        if rate <= 0.0 or rng.random() >= rate:
            return target
        options = self.neighbours(target)
        return options[int(rng.integers(len(options)))] if options else target

    def speech(self, act: DialogueAct, rng: np.random.Generator) -> list[tuple[DialogueAct, float]]:
        """Hypotheses ``(act, confidence)`` of the recognised words, best first."""
        if self._measured is not None:
            return self._measured.speech(act, rng)
        c = self.config
        if c.error_rate <= 0.0:
            return [(act, 1.0)]
        n = int(rng.integers(1, c.max_nbest + 1))
        confusions = distinct_confusions(act, n, self.confuse, rng)
        if confusions and rng.random() < c.error_rate:
            order = [confusions[0]]
            if n > 1 and rng.random() < c.keep_true:
                order.append(act)
            order += confusions[1:]
        else:
            order = [act, *confusions]
        order = order[:n]
        scores = np.sort(rng.dirichlet(np.full(len(order), c.concentration)))[::-1]
        return [(a, float(s)) for a, s in zip(order, scores, strict=True)]

    def confuse(self, act: DialogueAct, rng: np.random.Generator) -> DialogueAct | None:
        """One confusion of an act (type, slot or value), None when none applies."""
        valued = [i for i in act.items if i.value is not None and i.slot in self._kinds]
        kind = bisect.bisect_right(self._cdf, rng.random()) if valued else 0
        return self.apply_confusion(act, kind, rng)

    def apply_confusion(self, act: DialogueAct, kind: int, rng: np.random.Generator
                        ) -> DialogueAct | None:
        """Change one thing of an act: 0 its type, 1 a slot, 2 a value (a slot or value change
        that does not apply falls through to the next kind); None when nothing applies."""
        valued = [i for i in act.items if i.value is not None and i.slot in self._kinds]
        if kind == 1:
            changed = self._other_slot(valued, rng)
            if changed is not None:
                return _replace(act, *changed)
            kind = 2
        if kind == 2:
            changed = self._other_value(valued, rng)
            if changed is not None:
                return _replace(act, *changed)
        types = [t for t in (ITEM_TYPES if act.items else BARE_TYPES) if t != act.type]
        if not types:
            return None
        new_type = types[int(rng.integers(len(types)))]
        items = () if new_type == "null" else act.items
        return DialogueAct(new_type, items)

    def _other_value(self, valued: Sequence[Item], rng: np.random.Generator
                     ) -> tuple[Item, Item] | None:
        order = rng.permutation(len(valued))
        for k in order:
            item = valued[int(k)]
            values = self.slot_values(item.slot)
            options = [v for v in values if v != item.value]
            if options:
                value = options[int(rng.integers(len(options)))]
                return item, Item(item.slot, value, item.negated)
        return None

    def _other_slot(self, valued: Sequence[Item], rng: np.random.Generator
                    ) -> tuple[Item, Item] | None:
        order = rng.permutation(len(valued))
        for k in order:
            item = valued[int(k)]
            kind = self._kinds.get(item.slot)
            if kind not in ("attribute", "relation"):
                continue
            others = [s.name for s in self.model.of_kind(kind) if s.name != item.slot]  # type: ignore[arg-type]
            if not others:
                continue
            slot = others[int(rng.integers(len(others)))]
            target = self.model.slot(slot)
            if target is None:
                continue
            if kind == "relation" and item.value is not None and target.accepts(item.value):
                return item, Item(slot, item.value, item.negated)
            values = self.slot_values(slot)
            if values:
                return item, Item(slot, values[int(rng.integers(len(values)))], item.negated)
        return None

    def slot_values(self, slot: str) -> tuple[str, ...]:
        """The values a slot takes in the task model (the objects for ``object``)."""
        if slot == OBJECT:
            return self.model.objects
        found = self.model.slot(slot)
        return found.values if found is not None else ()

    def _fuse(self, hypotheses: list[tuple[DialogueAct, float]], slot: str, seen: str
              ) -> list[tuple[DialogueAct, float]]:
        doubt = self.config.gesture_doubt if self.config.error_rate > 0 else 0.0
        near = self.neighbours(seen) if doubt > 0 else ()
        fused: list[tuple[DialogueAct, float]] = []
        for act, confidence in hypotheses:
            kept = confidence * (1 - doubt) if near else confidence
            fused.append((act.with_items(Item(slot, seen)), kept))
            for other in near:
                fused.append((act.with_items(Item(slot, other)), confidence * doubt / len(near)))
        fused.sort(key=lambda h: -h[1])
        return fused[: self.config.max_nbest]


def _replace(act: DialogueAct, old: Item, new: Item) -> DialogueAct:
    return DialogueAct(act.type, tuple(new if i == old else i for i in act.items))


__all__ = ["BARE_TYPES", "ERROR_MODELS", "ITEM_TYPES", "Channel", "ChannelConfig", "ChannelError",
           "Observation"]
