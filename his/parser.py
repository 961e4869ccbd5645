"""From free text (and a pointing gesture) to an N-best list of user dialogue acts.

The parser is a robust semantic tagger in the spirit of the phrase-spotting parsers of
spoken dialogue systems: it looks for the lexicon's phrases anywhere in the utterance (word
order is free, fillers and unknown words are skipped), corrects typos within one edit, and
groups the words it knows into an object description, location phrases ("on my bedside
table" -> ``isOn=BEDSIDE_TABLE``), a destination and act cues. Every ambiguity (a word with
two senses, two spellings, "on the shelf" as location or destination of a move, speech that
contradicts a gesture) becomes another hypothesis; confidences are normalised.

Notation of the user acts it produces (see also his/acts.py):

- ``inform(task=BringTask,type=Book,isOn=BEDSIDE_TABLE)``: a request for a command.
- ``affirm()`` "yes"; ``affirm(task=BringTask)`` "ok, bring it to me": a yes that carries more
  information keeps it as items of the affirm (CUED/HIS usage, the same as negate).
- ``negate()`` "no"; ``negate(hasColor=red)`` "no, the red one": the correction rides on the
  negate.
- ``deny(hasColor=red)`` "not the red one": the user only rules values out; when she also
  gives positive values the exclusions are ``!=`` items: ``inform(hasColor=brown,hasColor!=red)``.
- ``request(isIn,isOn,type=Book)`` "where is the book?"; ``request(hasColor,type=Book)``.
- ``reqalts()``, ``hello()``, ``bye()``, ``repeat()``; ``null()`` when nothing was understood.

A landmark word naming a class with several individuals ("the table") gives the class as the
value (``isOn=Table``: `kb.Description` accepts a class as landmark), or with
``ParserConfig(landmark_classes=False)`` one hypothesis per individual.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

from his.acts import DialogueAct, DialogueActError, Item, NBest
from his.frames import Location, Phrase, Reading
from his.gesture import GestureConfig, GestureFusion, locate_pointing
from his.kb_protocol import LanguageKB
from his.lexicon import Entry, Lexicon, Sense, Thing, normalise, robot_facts
from ontology.errors import BahisError

_OBJECT, _LANDMARK, _DESTINATION = range(3)
OBJECT = "object"  # the slot naming the object itself (a pointed or labelled individual)
DESTINATION = "to"  # the slot of a command's destination
_CACHE_LIMIT = 4096


class ParserConfigError(BahisError, ValueError):
    """A parser parameter is out of range."""


@dataclass(frozen=True)
class ParserConfig:
    """Tunable parts of the parser (frozen: one config, many parsers).

    Attributes:
        max_chars: longer inputs are cut at the last word boundary before this many characters.
        max_tokens: words considered at most (the rest of a very long line is ignored).
        max_hypotheses: length of the N-best list (the null act included).
        max_readings: spelling and word-sense combinations explored per utterance.
        max_gestures: pointing gestures fused per utterance (in order: "move @A to @B").
        typo_penalty: weight of a reading per word corrected by the one-edit rule.
        conflict_penalty: weight of a reading that says two different types, two values of
            one functional attribute, or two commands (another reading usually explains it).
        mismatch_penalty: weight of re-reading a relation word whose landmark class does not
            fit ("in the table" -> ``isOn``), relative to the literal reading.
        destination_weight: for a command with a destination (a move) and no "to" phrase,
            weight of reading its last location phrase as the destination.
        null_weight: weight of the null act relative to the rest, times the share of words
            not understood.
        landmark_classes: a landmark word shared by several individuals gives the class
            (``isOn=Table``); False gives one hypothesis per individual.
        destination_tasks: commands whose destination is a place; None: every task under
            ``bahis:MoveTask`` in the domain.
        gesture: the pointing fusion parameters.
    """

    max_chars: int = 500
    max_tokens: int = 60
    max_hypotheses: int = 5
    max_readings: int = 16
    max_gestures: int = 3
    typo_penalty: float = 0.5
    conflict_penalty: float = 0.2
    mismatch_penalty: float = 0.5
    destination_weight: float = 0.6
    null_weight: float = 0.5
    landmark_classes: bool = True
    destination_tasks: tuple[str, ...] | None = None
    gesture: GestureConfig = field(default_factory=GestureConfig)

    def __post_init__(self) -> None:
        for name in ("max_chars", "max_tokens", "max_hypotheses", "max_readings",
                     "max_gestures"):
            if getattr(self, name) < 1:
                raise ParserConfigError(f"ParserConfig.{name} must be >= 1, got "
                                        f"{getattr(self, name)!r}")
        for name in ("typo_penalty", "conflict_penalty", "mismatch_penalty",
                     "destination_weight"):
            if not 0.0 < getattr(self, name) <= 1.0:
                raise ParserConfigError(f"ParserConfig.{name} must be in (0, 1], got "
                                        f"{getattr(self, name)!r}")
        if self.null_weight < 0:
            raise ParserConfigError(f"ParserConfig.null_weight must be >= 0, got "
                                    f"{self.null_weight!r}")


class Parser:
    """Parses user utterances of one domain (see the module docstring for the act notation).

    Args:
        lexicon: the words of the domain and the knowledge base (`Lexicon.from_kb`).
        config: parser parameters.
        kb: the knowledge base, read for the robot's facts (neighbours of a pointed object,
            "the kitchen table" as the table in the kitchen); defaults to the lexicon's.

    >>> from ontology import load_domain
    >>> parser = Parser(Lexicon.from_domain(load_domain("flat")))
    >>> print(parser.parse("bring me the book on my bedside table"))
    inform(task=BringTask,type=Book,isOn=BEDSIDE_TABLE) 1.000
    >>> print(parser.parse("put the blue mug in the cupboard"))  # doctest: +NORMALIZE_WHITESPACE
    inform(task=MoveTask,type=Mug,hasColor=blue,to=KITCHEN_CUPBOARD) 0.600 |
    inform(task=MoveTask,type=Mug,hasColor=blue,isIn=KITCHEN_CUPBOARD) 0.400
    """

    def __init__(
        self, lexicon: Lexicon, config: ParserConfig | None = None, kb: LanguageKB | None = None
    ) -> None:
        self.lexicon = lexicon
        self.config = config or ParserConfig()
        self.kb = kb if kb is not None else lexicon.kb
        tasks = self.config.destination_tasks
        self.destination_tasks = frozenset(lexicon.destination_tasks if tasks is None else tasks)
        self.fusion = GestureFusion(lexicon, self.kb, self.config.gesture, self.destination_tasks)
        self._corrections: dict[str, tuple[str, ...]] = {}

    # public -----------------------------------------------------------------------------------
    def parse(self, text: str, pointing: str | None = None) -> NBest:
        """The N-best user acts of an utterance; never raises on text.

        Args:
            text: what the user said or typed; ``@ID`` tokens are pointing gestures.
            pointing: an individual the user points at (replaces the ``@ID`` tokens; unknown
                ids are ignored).

        Returns:
            Hypotheses best first, confidences summing to 1; ``null()`` when nothing was
            understood (empty, garbage, out-of-domain).
        """
        if not isinstance(text, str):
            return NBest()
        cfg = self.config
        if len(text) > cfg.max_chars:
            text = _truncate(text, cfg.max_chars)
        text, located = locate_pointing(text)
        gestures: tuple[tuple[str, int | None], ...] = located
        if pointing is not None:
            gestures = ((pointing, None),) if isinstance(pointing, str) else ()
        gestures = tuple(g for g in gestures if self.lexicon.individual(g[0]) is not None)
        gestures = gestures[: cfg.max_gestures]
        tokens = normalise(text)[: cfg.max_tokens]
        if not tokens and not gestures:
            return NBest()
        readings = []
        for spelling, weight in self._spellings(tokens):
            segments, starts = self._segment(spelling)
            for senses, sense_weight in self._senses(segments):
                reading = self._read(senses, starts)
                reading.weight = weight * sense_weight
                readings.append(reading)
                if len(readings) >= cfg.max_readings:
                    break
            if len(readings) >= cfg.max_readings:
                break
        for gesture, position in gestures:  # in the order the user pointed
            fused = [
                (reading, variant, reading.weight * share)
                for reading in readings
                for variant, share in self.fusion.fuse(reading, gesture, position)
            ][: cfg.max_readings]
            readings = [self._weighted(v if v is not r else r.copy(), w) for r, v, w in fused]
        scores: dict[DialogueAct, float] = {}
        for reading in readings:
            try:
                found = self._acts(reading)
            except DialogueActError:  # a name the act notation cannot carry: skip the reading
                continue
            for act, weight in found:
                scores[act] = scores.get(act, 0.0) + weight
        total = sum(scores.values())
        if total <= 0:
            return NBest()
        first = readings[0]  # the unknown words are the same in every reading
        said = first.unknown + first.content
        if said and first.unknown and cfg.null_weight:
            null = DialogueAct.null()
            scores[null] = scores.get(null, 0.0) + total * cfg.null_weight * first.unknown / said
        ranked = sorted(scores.items(), key=lambda kv: (-kv[1], str(kv[0])))
        return NBest(ranked[: cfg.max_hypotheses])

    # words ------------------------------------------------------------------------------------
    def _spellings(self, tokens: list[str]) -> list[tuple[list[str], float]]:
        """The token sequence with unknown words replaced by their one-edit corrections."""
        options = []
        for token in tokens:
            fixed = self._corrections.get(token)
            if fixed is None:
                fixed = self.lexicon.corrections(token)
                if len(self._corrections) >= _CACHE_LIMIT:
                    self._corrections.clear()
                self._corrections[token] = fixed
            options.append([(w, self.config.typo_penalty) for w in fixed[:2]] or [(token, 1.0)])
        budget = self.config.max_readings
        for i, choice in enumerate(options):  # keep the product bounded
            if len(choice) > 1:
                if budget < len(choice):
                    options[i] = choice[:1]
                else:
                    budget //= len(choice)
        spellings = []
        for combo in itertools.product(*options):
            weight = 1.0
            for _, w in combo:
                weight *= w
            spellings.append(([w for w, _ in combo], weight))
        return spellings

    def _segment(self, tokens: list[str]) -> tuple[list[tuple[Entry, ...] | None], list[int]]:
        """Greedy longest match of the lexicon's phrases (None for an unknown word), with the
        index of each phrase's first word."""
        phrases, longest = self.lexicon.phrases, self.lexicon.max_phrase
        segments: list[tuple[Entry, ...] | None] = []
        starts: list[int] = []
        i, n = 0, len(tokens)
        while i < n:
            starts.append(i)
            for length in range(min(longest, n - i), 0, -1):
                entries = phrases.get(tuple(tokens[i : i + length]))
                if entries:
                    segments.append(entries)
                    i += length
                    break
            else:
                segments.append(None)
                i += 1
        return segments, starts

    def _senses(
        self, segments: list[tuple[Entry, ...] | None]
    ) -> list[tuple[list[Entry | None], float]]:
        """Every choice of one sense per phrase (bounded), with its weight."""
        options: list[tuple[Entry | None, ...]] = [s if s else (None,) for s in segments]
        budget = self.config.max_readings
        for i, choice in enumerate(options):
            if len(choice) > 1:
                if budget < len(choice):
                    options[i] = choice[:1]
                else:
                    budget //= len(choice)
        result = []
        for combo in itertools.product(*options):
            weight = 1.0
            for entry in combo:
                if entry is not None:
                    weight *= entry.weight
            result.append((list(combo), weight))
        return result

    # meaning ----------------------------------------------------------------------------------
    def _read(self, senses: Sequence[Entry | None], starts: Sequence[int]) -> Reading:
        """One reading of a sequence of word senses (the phrase grammar of the module doc)."""
        r = Reading()
        mode, current, negation = _OBJECT, None, False
        for e, start in zip(senses, starts, strict=True):
            if e is None:
                r.unknown += 1
                continue
            s = e.sense
            if s is Sense.FILLER:
                continue
            if s is Sense.SEPARATOR:
                mode, current = _OBJECT, None
                if negation:
                    r.bare_negation, negation = True, False
                continue
            r.content += 1
            if s is Sense.CUE:
                mode, current = _OBJECT, None
                r.cues.append(e.value)
            elif s is Sense.TASK:
                mode, current = _OBJECT, None
                r.tasks.append(e.value)
            elif s is Sense.NEGATION:
                negation = True
            elif s is Sense.WHERE:
                r.where = True
            elif s is Sense.WHAT:
                r.what = True
            elif s is Sense.ATTRIBUTE:
                r.attributes.append(e.slot)
            elif s is Sense.SPEAKER:
                if mode == _DESTINATION and current is not None and current.is_open():
                    r.to_speaker, r.destination = True, None
                    mode, current = _OBJECT, None
            elif s is Sense.DEICTIC:
                if current is not None and current.is_open():
                    current.deictic = True
                else:
                    r.deictic = True
                    if negation:
                        r.deictic_negated, negation = True, False
            elif s is Sense.PLACE:
                if current is not None and current.is_open():
                    current.deictic = True
                else:
                    r.place = True
            elif s is Sense.RELATION:
                current = Phrase()
                r.locations.append(Location(e.relations, current, negation, start))
                mode, negation = _LANDMARK, False
            elif s is Sense.DESTINATION:
                current = Phrase()
                r.destination, r.destination_start = current, start
                mode = _DESTINATION
            else:  # a noun-phrase word: CLASS, INDIVIDUAL or VALUE
                if current is not None:
                    if not current.heads:
                        if s is Sense.VALUE:
                            current.values.append((e.slot, e.value))
                        else:
                            current.heads.append(e)
                        continue
                    if self._is_landmark(e) and not self._is_object(e):
                        current.heads.append(e)  # "kitchen table": the head moves right
                        continue
                    mode, current = _OBJECT, None
                if s is Sense.VALUE:
                    r.values.append((e.slot, e.value, negation))
                elif self._is_object(e) or not self._is_landmark(e):
                    if s is Sense.CLASS:
                        r.types.append((e.value, negation))
                    else:
                        r.individuals.append((e.value, negation))
                else:  # a landmark named without a relation word
                    current = Phrase([e])
                    r.locations.append(Location((), current, negation, start))
                    mode = _LANDMARK
                negation = False
        if negation:
            r.bare_negation = True
        return r

    def _is_landmark(self, e: Entry) -> bool:
        if e.sense is Sense.CLASS:
            return self.lexicon.is_landmark_class(e.value)
        if e.sense is Sense.INDIVIDUAL:
            return self.lexicon.things[e.value].landmark
        return False

    def _is_object(self, e: Entry) -> bool:
        if e.sense is Sense.CLASS:
            return self.lexicon.is_movable_class(e.value)
        if e.sense is Sense.INDIVIDUAL:
            return self.lexicon.things[e.value].movable
        return False

    @staticmethod
    def _weighted(reading: Reading, weight: float) -> Reading:
        reading.weight = weight
        return reading

    # acts -------------------------------------------------------------------------------------
    def _acts(self, r: Reading) -> list[tuple[DialogueAct, float]]:
        """The acts of one reading: landmarks resolved, act type from the cues."""
        lex, cfg = self.lexicon, self.config
        weight = r.weight
        base: list[Item] = []
        tasks = list(dict.fromkeys(r.tasks))
        if len(tasks) > 1:
            weight *= cfg.conflict_penalty
        base += [Item("task", t) for t in tasks]

        types = [(c, n) for c, n in dict.fromkeys(r.types) if c not in lex.generic_classes]
        positive = [c for c, n in types if not n]
        for a, b in itertools.combinations(positive, 2):
            if a not in lex.class_closure(b) and b not in lex.class_closure(a):
                weight *= cfg.conflict_penalty
        base += [Item("type", c, n) for c, n in types]
        values = list(dict.fromkeys(r.values))
        for attribute in {a for a, _, n in values if not n}:
            said = {v for a, v, n in values if a == attribute and not n}
            definition = lex.domain.attributes.get(attribute)
            if len(said) > 1 and (definition is None or definition.functional):
                weight *= cfg.conflict_penalty
        base += [Item(a, v, n) for a, v, n in values]
        for name, negated in dict.fromkeys(r.individuals):  # a pointed or labelled object
            if negated:
                base.append(Item(OBJECT, name, True))
            else:
                base.append(Item(OBJECT, name))
                base += [item for item in self.fusion.identify(name) if item not in base]

        options: list[tuple[list[Item], float]] = [([], 1.0)]
        locations = list(r.locations)
        moving = any(t in self.destination_tasks for t in tasks)
        last = locations[-1] if locations else None
        split = (  # "put the book on the shelf": on the shelf is where it goes, or where it is
            moving and r.destination is None and not r.to_speaker and last is not None
            and bool(last.relations) and not last.negated
            and any(lex.relation_landmarks.get(rel) for rel in last.relations)
        )
        for loc in locations[:-1] if split else locations:
            options = _product(options, self._location(loc))
        if split and last is not None:
            as_destination = self._destination(last.landmark)
            as_location = self._location(last)
            # a pointed or named object needs no location: the place is where it goes
            identified = any(not negated for _, negated in r.individuals)
            if as_destination:
                w = 1.0 if identified else cfg.destination_weight
                combined = [(i, x * w) for i, x in as_destination]
                combined += [(i, x * (1 - w)) for i, x in as_location if i and w < 1]
                options = _product(options, combined)
            else:
                options = _product(options, as_location)
        if r.destination is not None:
            options = _product(options, self._destination(r.destination) or [([], 1.0)])

        said_attributes = {a for a, _, _ in values}
        asked = [a for a in dict.fromkeys(r.attributes) if a not in said_attributes]
        requests: list[Item] = []
        if r.where:
            requests += [Item(rel) for rel in lex.location_relations]
        acts = []
        for extra, x in options:
            items = base + extra
            wanted = requests + ([Item(a) for a in asked] if asked and (
                r.what or r.where or not items) else [])
            for act_type, act_items, y in self._act_types(r, items, wanted):
                acts.append((DialogueAct(act_type, tuple(act_items)), weight * x * y))
        return acts

    @staticmethod
    def _act_types(
        r: Reading, items: list[Item], requests: list[Item]
    ) -> list[tuple[str, list[Item], float]]:
        cues = list(dict.fromkeys(r.cues))
        if requests:
            return [("request", requests + items, 1.0)]
        if "reqalts" in cues:
            return [("reqalts", items, 1.0)]
        yes_no = [c for c in cues if c in ("affirm", "negate")]
        if len(yes_no) == 2:
            return [(yes_no[0], items, 0.6), (yes_no[1], items, 0.4)]
        if yes_no:
            return [(yes_no[0], items, 1.0)]
        if r.bare_negation or r.deictic_negated:
            return [("negate", items, 1.0)]
        if items:
            if all(item.negated for item in items):
                return [("deny", [Item(i.slot, i.value) for i in items], 1.0)]
            if "bye" in cues:
                return [("inform", items, 0.6), ("bye", [], 0.4)]
            return [("inform", items, 1.0)]
        for cue in ("bye", "hello", "repeat"):
            if cue in cues:
                return [(cue, [], 1.0)]
        if r.what:  # "what?"
            return [("repeat", [], 1.0)]
        return []

    # landmarks --------------------------------------------------------------------------------
    def _location(self, loc: Location) -> list[tuple[list[Item], float]]:
        """The items of a location phrase: one option per relation/landmark reading."""
        lex, cfg = self.lexicon, self.config
        phrase = loc.landmark
        if not phrase.heads and phrase.pointed is None and phrase.values:
            matching = self._with_values(lex.things, phrase.values)
            if len(matching) != 1:  # "on the red" - the colour is the object's
                return [([Item(a, v, loc.negated) for a, v in phrase.values], 1.0)]
            phrase = Phrase(pointed=matching[0])
        options = []
        for name, classes, extra, w in self._landmarks(phrase):
            if loc.relations:
                fitting = [rel for rel in loc.relations if lex.fits(rel, classes)]
                if fitting:
                    choices = [(rel, 1.0 / len(fitting)) for rel in fitting]
                else:
                    others = [rel for rel in lex.location_relations
                              if rel not in loc.relations and lex.fits(rel, classes)]
                    choices = [(loc.relations[0], 1.0)]
                    choices += [(rel, cfg.mismatch_penalty / len(others)) for rel in others]
            else:
                fitting = [rel for rel in lex.location_relations
                           if lex.relation_landmarks.get(rel) and lex.fits(rel, classes)]
                choices = [(rel, 1.0 / len(fitting)) for rel in fitting]
            for rel, x in choices:
                options.append(([Item(rel, name, loc.negated), *extra], w * x))
        return options or [([], 1.0)]

    def _destination(self, phrase: Phrase) -> list[tuple[list[Item], float]]:
        readings = self._landmarks(phrase)
        return [([Item(DESTINATION, name), *extra], w) for name, _, extra, w in readings]

    def _landmarks(self, phrase: Phrase) -> list[tuple[str, frozenset[str], list[Item], float]]:
        """What a landmark phrase names: ``(individual or class, its classes, extra items,
        weight)`` readings; empty when it names nothing (an unresolved "that")."""
        lex = self.lexicon
        if phrase.pointed is not None:
            return [(phrase.pointed, lex.things[phrase.pointed].classes, [], 1.0)]
        if not phrase.heads:
            return []
        head, modifiers = phrase.heads[-1], phrase.heads[:-1]
        if head.sense is Sense.INDIVIDUAL:
            candidates = [head.value]
        elif head.sense is Sense.CLASS:
            candidates = lex.instances(head.value)
            narrowed = self._with_values({c: lex.things[c] for c in candidates}, phrase.values)
            candidates = narrowed or candidates
        else:
            return []
        extra: list[Item] = []
        for modifier in modifiers:
            kept = [c for c in candidates if self._located(c, modifier)]
            if kept and len(candidates) > 1:
                candidates = kept
                continue
            implicit = self._location(Location((), Phrase([modifier])))
            extra += max(implicit, key=lambda o: o[1])[0]
        if len(candidates) == 1:
            return [(candidates[0], lex.things[candidates[0]].classes, extra, 1.0)]
        if not candidates or self.config.landmark_classes:
            return [(head.value, lex.class_closure(head.value), extra, 1.0)]
        share = 1.0 / len(candidates)
        return [(c, lex.things[c].classes, extra, share) for c in candidates]

    def _located(self, candidate: str, modifier: Entry) -> bool:
        """Whether the robot knows a landmark to be in/on what the modifier names."""
        for relation, other in robot_facts(self.kb, candidate):
            if relation not in self.lexicon.location_relations:
                continue
            if modifier.sense is Sense.INDIVIDUAL and other == modifier.value:
                return True
            thing = self.lexicon.things.get(other)
            if modifier.sense is Sense.CLASS and thing and modifier.value in thing.classes:
                return True
        return False

    @staticmethod
    def _with_values(things: Mapping[str, Thing], values: list[tuple[str, str]]) -> list[str]:
        if not values:
            return []
        return sorted(
            name for name, t in things.items()
            if not t.agent and all(v in t.attributes.get(a, ()) for a, v in values)
        )


def _product(
    left: list[tuple[list[Item], float]], right: list[tuple[list[Item], float]]
) -> list[tuple[list[Item], float]]:
    return [(a + b, x * y) for a, x in left for b, y in right] if right else left


def _truncate(text: str, limit: int) -> str:
    """The text cut before ``limit`` characters, at a word boundary when there is one."""
    cut = text[:limit]
    if text[limit].isspace():
        return cut
    head, _, _ = cut.rpartition(" ")
    return head or cut
