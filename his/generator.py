"""System dialogue acts to English, with words taken from the ontology's labels.

Sentence frames come from the language file (``templates`` in his/data/english.yaml); the
words filling them come from the domain: class labels ("book"), attribute value labels
("brown"), relation labels ("on", "next to"), task labels ("bring") and individuals' own
labels ("kitchen", "coffee table"). An individual without a label is named by its class plus
what tells it apart from the others of its class: its attribute values first ("the brown
book"), then where the robot sees it ("the table in the kitchen").

The system acts it renders (the notation of his/acts.py; ``object`` names an individual):

- ``hello()``, ``bye()``, ``null()``, ``repeat()``, ``reqalts()``, ``affirm()``, ``negate()``
- ``request(isOn,type=Book)`` "Where is the book?"; ``request(hasColor,type=Book)``;
  ``request(type)``; ``request(task)``; ``request(to,task=MoveTask,object=RED_BOOK)``
- ``confirm(type=Book,hasColor=red)`` "Do you want the red book?";
  ``confirm(task=BringTask,object=RED_BOOK)`` "Do you want me to bring the red book?"
- ``confreq(type=Book,isOn)`` "The book, right? Where is it?"
- ``select(hasColor=red,hasColor=brown,type=Book)`` or ``select(object=RED_BOOK,object=BROWN_BOOK)``
  "Which book do you mean: the red book or the brown book?"
- ``offer(object=RED_BOOK)`` "Do you want the red book?"
- ``execute(task=BringTask,object=BROWN_BOOK,to=ALICE)`` "I will bring you the brown book."
- ``inform(object=BROWN_BOOK[,isOn=KITCHEN_TABLE])`` "The brown book is on the table in the
  kitchen." (location from the items, else from the robot's facts); ``inform(object=none,...)``
  "Sorry, I cannot find the green mug."
- ``deny(object=BROWN_BOOK,isOn=BEDSIDE_TABLE)`` "The brown book is not on the bedside table,
  it has been moved to the kitchen.": the relation items the robot's graph does not hold (or
  ``!=`` items) are the user's false belief; where the object is now comes from the robot's
  facts (its room when it changed rooms, else the furniture it is on or in). Without false
  items, the user's own divergent facts are used (``GenerationContext.user``).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from his.acts import DialogueAct, Item
from his.kb_protocol import LanguageKB
from his.lexicon import EnglishWords, Lexicon, Thing, agent_facts, robot_facts
from ontology.domain import Domain
from ontology.vocabulary import ORO

OBJECT = "object"
DESTINATION = "to"
TASK = "task"
TYPE = "type"
NONE = "none"  # inform(object=none): nothing matches
_STATIC = 2  # description depth at which no location is added ("the table", not "... in ...")


@dataclass(frozen=True)
class GenerationContext:
    """What the generator needs to know about the conversation.

    Attributes:
        user: the human the robot talks to: a destination equal to her is "you", and her
            beliefs give the false location a ``deny`` corrects when its items do not say it.
    """

    user: str | None = None


class Generator:
    """Renders system acts as English sentences (see the module docstring).

    Args:
        domain: the domain (labels of classes, attributes, relations, tasks).
        kb: the knowledge base (individuals, their labels, the robot's facts).
        lexicon: a lexicon built for the same knowledge base, to share its precomputed
            individuals; built when omitted.
        english: the templates; the bundled English by default.

    >>> from ontology import load_domain
    >>> generator = Generator(load_domain("flat"), None)  # no KB: the ontology's individuals
    >>> generator.text(DialogueAct.parse("offer(object=RED_BOOK)"))
    'Do you want the red book?'
    """

    def __init__(
        self,
        domain: Domain,
        kb: LanguageKB | None,
        lexicon: Lexicon | None = None,
        english: EnglishWords | None = None,
    ) -> None:
        self.domain = domain
        self.kb = kb
        if lexicon is None:
            lexicon = Lexicon.from_kb(kb, domain, english) if kb is not None \
                else Lexicon.from_domain(domain, english)
        self.lexicon = lexicon
        self.templates = dict(english.templates if english else lexicon.templates)
        self._static: dict[str, tuple[str, list[str], bool]] = {}
        # English puts colour before most other adjectives ("the blue ceramic cup"): the core
        # colour attribute first, the domain's own in their declared order
        colour = [a.name for a in domain.attributes.values() if a.iri == ORO.hasColor]
        self._attribute_order = colour + [a for a in domain.attributes if a not in colour]

    # public -----------------------------------------------------------------------------------
    def text(self, act: DialogueAct, context: GenerationContext | None = None) -> str:
        """The sentence for a system act; never empty (an act it cannot render gets the
        generic sentence of its type)."""
        context = context or GenerationContext()
        handler = getattr(self, f"_{act.type}", None)
        sentence = handler(act, context) if handler else self._say(act.type)
        return _capitalise(sentence.strip() or self._say("null") or str(act))

    def describe(self, name: str, context: GenerationContext | None = None) -> str:
        """A definite noun phrase for an individual: "the brown book", "the kitchen", "you"."""
        return self._describe(name, context or GenerationContext(), depth=0)

    def noun_phrase(self, items: Iterable[Item], context: GenerationContext | None = None) -> str:
        """A noun phrase for a description given as act items: "the red book on the shelf"."""
        return self._np(list(items), context or GenerationContext())

    # acts -------------------------------------------------------------------------------------
    def _hello(self, act: DialogueAct, ctx: GenerationContext) -> str:
        return self._say("hello")

    def _bye(self, act: DialogueAct, ctx: GenerationContext) -> str:
        return self._say("bye")

    def _null(self, act: DialogueAct, ctx: GenerationContext) -> str:
        return self._say("null")

    def _repeat(self, act: DialogueAct, ctx: GenerationContext) -> str:
        return self._say("repeat")

    def _reqalts(self, act: DialogueAct, ctx: GenerationContext) -> str:
        return self._say("reqalts")

    def _affirm(self, act: DialogueAct, ctx: GenerationContext) -> str:
        return self._say("affirm")

    def _negate(self, act: DialogueAct, ctx: GenerationContext) -> str:
        return self._say("negate")

    def _request(self, act: DialogueAct, ctx: GenerationContext) -> str:
        asked = [i.slot for i in act.items if i.value is None]
        given = [i for i in act.items if i.value is not None]
        return self._question(asked[0] if asked else "", given, ctx)

    def _confirm(self, act: DialogueAct, ctx: GenerationContext) -> str:
        return self._proposal(list(act.items), ctx, "confirm")

    def _offer(self, act: DialogueAct, ctx: GenerationContext) -> str:
        return self._proposal(list(act.items), ctx, "offer")

    def _confreq(self, act: DialogueAct, ctx: GenerationContext) -> str:
        given = [i for i in act.items if i.value is not None]
        asked = [i.slot for i in act.items if i.value is None]
        question = self._question(asked[0], [], ctx, pronoun=True) if asked else ""
        return self._say("confreq", object=self._np(given, ctx), question=question).strip()

    def _select(self, act: DialogueAct, ctx: GenerationContext) -> str:
        by_slot: dict[str, list[Item]] = {}
        for item in act.items:
            if item.value is not None and not item.negated:
                by_slot.setdefault(item.slot, []).append(item)
        varying = next((s for s, items in by_slot.items() if len(items) > 1), None)
        if varying is None:
            return self._proposal(list(act.items), ctx, "confirm")
        shared = [i for s, items in by_slot.items() if s != varying for i in items]
        options = [self._np([*shared, alt], ctx) for alt in by_slot[varying]]
        noun = self._noun(shared, [a.value for a in by_slot[varying]] if varying == OBJECT else ())
        return self._say("select", noun=noun, alternatives=self._or(options))

    def _execute(self, act: DialogueAct, ctx: GenerationContext) -> str:
        task = act.value(TASK)
        verb = self._task_word(task)
        described = [i for i in act.items if i.slot not in (TASK, DESTINATION)]
        obj = self._np(described, ctx) if described else self._say("something")
        to = act.value(DESTINATION)
        if to is None:  # a bring goes to the user; a move without destination just moves
            brings = task is not None and task not in self.lexicon.destination_tasks
            return self._say("execute_to_user" if brings else "execute", verb=verb, object=obj)
        if to == ctx.user or (ctx.user is None and self._is_agent(to)):
            return self._say("execute_to_user", verb=verb, object=obj)
        return self._say("execute_to_place", verb=verb, object=obj,
                         destination=self._landmark(to, ctx))

    def _inform(self, act: DialogueAct, ctx: GenerationContext) -> str:
        name = act.value(OBJECT)
        rest = [i for i in act.items if i.slot != OBJECT]
        if name == NONE or (name is None and not rest):
            return self._say("inform_none", object=self._np(rest, ctx) if rest else
                             self._say("something"))
        relations = [
            (i.slot, i.value, i.negated)
            for i in rest if i.slot in self.domain.relations and i.value
        ]
        if name is None:
            return self._say("inform", object=self._np(rest, ctx))
        subject = self._describe(name, ctx, _STATIC)  # the location follows anyway
        positive = [(slot, value) for slot, value, negated in relations if not negated]
        if positive:  # "on the kitchen table" says more than "in the kitchen"
            location = self._location_phrase(self._most_specific(positive), ctx)
        elif relations:
            location = self._location_phrase([(slot, value) for slot, value, _ in relations], ctx,
                                              negated=[True] * len(relations))
        else:
            location = self._where(name, ctx)
        if not location:
            return self._say("inform_unknown_location", object=subject)
        return self._say("inform_location", object=subject, location=location)

    def _deny(self, act: DialogueAct, ctx: GenerationContext) -> str:
        name = act.value(OBJECT)
        description = [i for i in act.items
                       if i.slot not in self.domain.relations and i.slot != OBJECT]
        if name is None:
            matches = self._matching(description)
            name = matches[0] if len(matches) == 1 else None
        if name is None:
            return self._say("deny_generic")
        now = robot_facts(self.kb, name)
        false = [(i.slot, i.value) for i in act.items
                 if i.slot in self.domain.relations and i.value
                 and (i.negated or (i.slot, i.value) not in now)]
        if not false and ctx.user is not None:
            believed = agent_facts(self.kb, ctx.user, name)
            false = [f for f in believed if f not in now and f[0] in self.domain.relations]
        subject = self._describe(name, ctx, _STATIC)
        if not false:
            where = self._where(name, ctx)
            return self._say("inform_location", object=subject, location=where) if where \
                else self._say("deny_generic")
        believed_phrase = self._location_phrase(self._most_specific(false), ctx)
        place = self._moved_to(name, false, now, ctx)
        if place:
            return self._say("deny_moved", object=subject, believed=believed_phrase, place=place)
        return self._say("deny_unknown", object=subject, believed=believed_phrase)

    # pieces -----------------------------------------------------------------------------------
    def _question(self, slot: str, given: list[Item], ctx: GenerationContext,
                  pronoun: bool = False) -> str:
        obj = "it" if pronoun else self._np(given, ctx)
        if slot == TASK:
            return self._say("request_task")
        if slot in (TYPE, OBJECT):
            return self._say("request_type", noun=self._noun(given, ()))
        if slot in self.domain.attributes:
            attribute = self.domain.attributes[slot].words.label
            return self._say("request_attribute", attribute=attribute, object=obj)
        if slot in self.domain.relations:
            return self._say("request_location", object=obj)
        if slot == DESTINATION:
            task = next((i.value for i in given if i.slot == TASK), None)
            if task is None and self.lexicon.destination_tasks:
                task = sorted(self.lexicon.destination_tasks)[0]
            described = [i for i in given if i.slot != TASK]
            obj = "it" if pronoun or not described else self._np(described, ctx)
            return self._say("request_destination", verb=self._task_word(task), object=obj)
        return self._say("request_generic", object=obj)

    def _proposal(self, items: list[Item], ctx: GenerationContext, kind: str) -> str:
        task = next((i.value for i in items if i.slot == TASK and not i.negated), None)
        to = next((i.value for i in items if i.slot == DESTINATION and not i.negated), None)
        described = [i for i in items if i.slot not in (TASK, DESTINATION)]
        obj = self._np(described, ctx) if described else self._say("something")
        if task is not None:
            verb = self._task_word(task)
            if to is not None and not (to == ctx.user or self._is_agent(to)):
                return self._say("confirm_task_destination", verb=verb, object=obj,
                                 destination=self._landmark(to, ctx))
            return self._say("confirm_task", verb=verb, object=obj)
        return self._say(kind, object=obj)

    def _np(self, items: Sequence[Item], ctx: GenerationContext) -> str:
        """A noun phrase from description items (an ``object`` item wins: it is named)."""
        for item in items:
            if item.slot == OBJECT and item.value and item.value != NONE and not item.negated:
                if item.value in self.lexicon.things:
                    return self._describe(item.value, ctx, 0)
        noun = None
        for item in items:
            if item.slot == TYPE and item.value and not item.negated:
                noun = self._class_word(item.value)
        adjectives: list[str] = []
        negated: list[str] = []
        relations: list[tuple[str, str, bool]] = []
        for slot in self._attribute_order:
            for item in items:
                if item.slot == slot and item.value:
                    word = self._value_word(slot, item.value)
                    (negated if item.negated else adjectives).append(word)
        for item in items:
            if item.slot in self.domain.relations and item.value:
                relations.append((item.slot, item.value, item.negated))
        if noun is None and not adjectives and not relations and not negated:
            return "it"
        words = [self._say("article"), *adjectives, noun or self._say("one")]
        phrase = " ".join(w for w in words if w)
        if negated:
            phrase += " " + self._say("that_is_not", value=self._or(negated))
        for rel, value, neg in relations:
            phrase += " " + self._relation_phrase(rel, value, ctx, neg)
        return phrase

    def _describe(self, name: str, ctx: GenerationContext, depth: int) -> str:
        if ctx.user is not None and name == ctx.user:
            return self._say("you")
        thing = self.lexicon.things.get(name)
        if thing is None:
            return name.replace("_", " ").title() if self._is_agent(name) else \
                name.replace("_", " ").lower()
        if thing.words is not None:
            label = thing.words.label
            return label if label[:1].isupper() else f"{self._say('article')} {label}"
        noun, adjectives, ambiguous = self._static_description(thing)
        phrase = " ".join([self._say("article"), *adjectives, noun])
        if ambiguous and depth < _STATIC:
            where = self._where(name, ctx, depth + 1, prefer_room=True)
            if where:
                phrase += " " + where
        return phrase

    def _static_description(self, thing: Thing) -> tuple[str, list[str], bool]:
        """Class word, the attribute values that tell it apart, and whether others remain."""
        cached = self._static.get(thing.name)
        if cached is not None:
            return cached
        peers = [t for t in self.lexicon.things.values()
                 if t.cls == thing.cls and t.name != thing.name]
        chosen: list[str] = []
        remaining = [a for a in self._attribute_order if thing.attributes.get(a)]
        while peers and remaining:
            best = max(remaining, key=lambda a: sum(
                1 for p in peers if p.attributes.get(a) != thing.attributes.get(a)))
            if not any(p.attributes.get(best) != thing.attributes.get(best) for p in peers):
                break
            chosen.append(best)
            remaining.remove(best)
            peers = [p for p in peers if p.attributes.get(best) == thing.attributes.get(best)]
        adjectives = [self._value_word(a, v) for a in self._attribute_order if a in chosen
                      for v in thing.attributes[a]]
        result = (self._class_word(thing.cls), adjectives, bool(peers))
        self._static[thing.name] = result
        return result

    def _where(self, name: str, ctx: GenerationContext, depth: int = 0,
               prefer_room: bool = False) -> str:
        """Where the robot sees a thing: "on the shelf" (or "in the kitchen" for a room)."""
        facts = self._location_facts(robot_facts(self.kb, name))
        if not facts:
            return ""
        rooms = [f for f in facts if self._is_room(f[1])]
        others = [f for f in facts if not self._is_room(f[1])]
        chosen = (rooms or others) if prefer_room else (others or rooms)
        rel, value = chosen[0]
        return self._relation_phrase(rel, value, ctx, False, depth)

    def _location_facts(self, facts: Iterable[tuple[str, str]]) -> list[tuple[str, str]]:
        order = {r: i for i, r in enumerate(self.lexicon.location_relations)}
        located = [f for f in facts if f[0] in order]
        return sorted(located, key=lambda f: (self._is_room(f[1]), order[f[0]], f[1]))

    def _most_specific(self, facts: list[tuple[str, str]]) -> list[tuple[str, str]]:
        """The furniture a thing was on/in rather than its room, when both are given."""
        ordered = self._location_facts(facts) or facts
        not_rooms = [f for f in ordered if not self._is_room(f[1])]
        return (not_rooms or ordered)[:1]

    def _moved_to(self, name: str, false: list[tuple[str, str]], now: list[tuple[str, str]],
                  ctx: GenerationContext) -> str:
        """Where the object is now: its room when it changed rooms, else its furniture."""
        located = self._location_facts(now)
        if not located:
            return ""
        room_now = next((v for _, v in located if self._is_room(v)), None)
        room_before = next((v for _, v in false if self._is_room(v)), None)
        if room_before is None:
            for _, landmark in false:
                room_before = next((v for r, v in robot_facts(self.kb, landmark)
                                    if self._is_room(v)), None)
                if room_before:
                    break
        if room_now is not None and room_now != room_before:
            return self._describe(room_now, ctx, 1)
        furniture = next((v for _, v in located if not self._is_room(v)), None)
        return self._describe(furniture, ctx, 1) if furniture else ""

    def _location_phrase(self, facts: list[tuple[str, str]], ctx: GenerationContext,
                         negated: list[bool] | None = None) -> str:
        flags = negated or [False] * len(facts)
        pairs = zip(facts, flags, strict=False)
        return " ".join(self._relation_phrase(r, v, ctx, n) for (r, v), n in pairs)

    def _relation_phrase(self, relation: str, value: str, ctx: GenerationContext,
                         negated: bool, depth: int = 0) -> str:
        word = self.domain.relations[relation].words.label if relation in self.domain.relations \
            else relation
        landmark = self._landmark(value, ctx, depth)
        phrase = f"{word} {landmark}"
        return f"{self._say('not')} {phrase}" if negated else phrase

    def _landmark(self, value: str, ctx: GenerationContext, depth: int = 0) -> str:
        if value in self.lexicon.things or self._is_agent(value) or value == ctx.user:
            return self._describe(value, ctx, depth)
        if value in self.domain.classes:  # a class as landmark: "on the table"
            return f"{self._say('article')} {self._class_word(value)}"
        return value.replace("_", " ").lower()

    def _noun(self, items: Sequence[Item], objects: Sequence[str | None]) -> str:
        for item in items:
            if item.slot == TYPE and item.value and not item.negated:
                return self._class_word(item.value)
        things = self.lexicon.things
        classes = {things[o].cls for o in objects if o is not None and o in things}
        if len(classes) == 1:
            return self._class_word(classes.pop())
        return self._say("one")

    def _matching(self, items: Sequence[Item]) -> list[str]:
        found = []
        for thing in self.lexicon.things.values():
            ok = True
            for item in items:
                if item.value is None or item.negated:
                    continue
                if item.slot == TYPE:
                    ok = item.value in thing.classes
                elif item.slot in self.domain.attributes:
                    ok = item.value in thing.attributes.get(item.slot, ())
                if not ok:
                    break
            if ok and thing.movable:
                found.append(thing.name)
        return found

    # words ------------------------------------------------------------------------------------
    def _class_word(self, name: str) -> str:
        dclass = self.domain.classes.get(name)
        return dclass.words.label if dclass is not None else name.lower()

    def _value_word(self, attribute: str, value: str) -> str:
        definition = self.domain.attributes.get(attribute)
        if definition is not None:
            for v in definition.values:
                if v.name == value:
                    return v.words.label
        return value.replace("_", " ")

    def _task_word(self, task: str | None) -> str:
        tasks = self.domain.tasks
        if task is not None and task in tasks:
            return tasks[task].words.label
        return self._say("do")

    def _is_room(self, name: str) -> bool:
        thing = self.lexicon.things.get(name)
        return thing is not None and thing.room

    def _is_agent(self, name: str) -> bool:
        if self.kb is None:
            return False
        return name in self.kb.humans

    def _or(self, phrases: Sequence[str]) -> str:
        if len(phrases) <= 1:
            return "".join(phrases)
        return ", ".join(phrases[:-1]) + self._say("select_or") + phrases[-1]

    def _say(self, key: str, **slots: str) -> str:
        template = self.templates.get(key, "")
        if not slots:
            return template
        filled = {**slots, **{k[:1].upper() + k[1:]: _capitalise(v) for k, v in slots.items()}}
        try:
            return template.format(**filled)
        except (KeyError, IndexError, ValueError):
            return " ".join(v for v in slots.values() if v)


def _capitalise(text: str) -> str:
    return text[:1].upper() + text[1:] if text else text
