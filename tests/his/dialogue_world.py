"""Worlds for the dialogue-manager tests, built directly in the knowledge base.

- `flat_world()`: the bundled flat with every object placed, ALICE knowing where everything is
  except the two books of the study's false-belief situation: she believes the brown book is on
  her bedside table and the red one on the kitchen table, the robot sees them swapped.
  ``false_belief=False`` gives the same flat where she knows the truth (only classic tasks).
- `kitchen_world()`: the kitchen domain of spec/ontology.md (cups of several materials), to
  show that nothing in the manager is specific to the flat.
- `big_world(n)`: a generated flat with ``n`` objects (for latency).
"""

from __future__ import annotations

from his import DialogueConfig, DialogueManager, make_policy
from kb import KBConfig, KnowledgeBase
from ontology import load_domain

FLAT_FURNITURE = {
    "KITCHEN_TABLE": "KITCHEN", "KITCHEN_COUNTER": "KITCHEN", "KITCHEN_CUPBOARD": "KITCHEN",
    "LIVING_ROOM_TABLE": "LIVING_ROOM", "SHELF": "LIVING_ROOM", "TOY_BOX": "BEDROOM",
    "BEDSIDE_TABLE": "BEDROOM", "BED": "BEDROOM",
}
FLAT_OBJECTS = {
    "BROWN_BOOK": [("isOn", "KITCHEN_TABLE"), ("isIn", "KITCHEN")],
    "RED_BOOK": [("isOn", "BEDSIDE_TABLE"), ("isIn", "BEDROOM")],
    "BLUE_BOOK": [("isOn", "SHELF"), ("isIn", "LIVING_ROOM")],
    "GREEN_BOOK": [("isOn", "LIVING_ROOM_TABLE"), ("isIn", "LIVING_ROOM")],
    "RED_MUG": [("isOn", "KITCHEN_COUNTER"), ("isIn", "KITCHEN")],
    "BLUE_MUG": [("isOn", "KITCHEN_TABLE"), ("isIn", "KITCHEN")],
    "WHITE_MUG": [("isIn", "KITCHEN_CUPBOARD"), ("isIn", "KITCHEN")],
    "GREEN_BOTTLE": [("isOn", "KITCHEN_COUNTER"), ("isIn", "KITCHEN")],
    "BLUE_BOTTLE": [("isOn", "LIVING_ROOM_TABLE"), ("isIn", "LIVING_ROOM")],
    "RED_BALL": [("isIn", "TOY_BOX"), ("isIn", "BEDROOM")],
    "YELLOW_BALL": [("isOn", "BED"), ("isIn", "BEDROOM")],
    "BLUE_BALL": [("isOn", "SHELF"), ("isIn", "LIVING_ROOM")],
}
FALSE_BELIEFS = {
    "BROWN_BOOK": [("isOn", "BEDSIDE_TABLE"), ("isIn", "BEDROOM")],
    "RED_BOOK": [("isOn", "KITCHEN_TABLE"), ("isIn", "KITCHEN")],
}


def flat_world(store: str = "oxigraph", false_belief: bool = True,
               unseen: tuple[str, ...] = ()) -> KnowledgeBase:
    """The flat after the swap of the two books (see the module docstring); ALICE holds no
    belief at all about the ``unseen`` objects (the bundled scenario: she never saw the red
    book)."""
    domain = load_domain("flat")
    kb = KnowledgeBase(domain, KBConfig(store=store))
    for individual in domain.individuals.values():
        kb.add_individual(individual.name, individual.classes[0], dict(individual.attributes))
    kb.add_robot("ROBOT")
    kb.add_human("ALICE")
    furniture = {name: [("isIn", room)] for name, room in FLAT_FURNITURE.items()}
    kb.update_robot({**furniture, **FLAT_OBJECTS}, step=3, cause="event 3: the swap")
    seen = {k: v for k, v in FLAT_OBJECTS.items() if k not in unseen}
    kb.perceive("ALICE", seen, step=1, cause="she looked around")
    if false_belief:
        believed = {k: v for k, v in FALSE_BELIEFS.items() if k not in unseen}
        kb.inject("ALICE", believed, step=1, cause="she saw the books before the swap")
    return kb


def kitchen_world() -> KnowledgeBase:
    """The kitchen: a glass cup in the cupboard, a steel one and a ceramic one elsewhere."""
    domain = load_domain("kitchen")
    kb = KnowledgeBase(domain)
    kb.add_robot("ROBOT")
    kb.add_human("ALICE")
    facts = {
        "GLASS_CUP": [("isIn", "CUPBOARD"), ("isIn", "KITCHEN")],
        "STEEL_CUP": [("isOn", "COUNTER"), ("isIn", "KITCHEN")],
        "BLUE_CUP": [("isOn", "TABLE"), ("isIn", "KITCHEN")],
        "WHITE_PLATE": [("isIn", "CUPBOARD"), ("isIn", "KITCHEN")],
        "BLUE_PLATE": [("isOn", "TABLE"), ("isIn", "KITCHEN")],
        "GREEN_BOWL": [("isIn", "DRAWER"), ("isIn", "KITCHEN")],
    }
    kb.update_robot(facts, step=1, cause="setup")
    kb.perceive("ALICE", facts, step=1, cause="she looked around")
    return kb


def big_world(objects: int = 200, store: str = "oxigraph") -> KnowledgeBase:
    """The flat's furniture with ``objects`` generated objects spread over it; ALICE saw them
    all, and believes the first book is where the robot no longer sees it."""
    domain = load_domain("flat")
    kb = KnowledgeBase(domain, KBConfig(store=store))
    kb.add_robot("ROBOT")
    kb.add_human("ALICE")
    types = ["Book", "Mug", "Bottle", "Ball"]
    colours = ["red", "brown", "blue", "green", "white", "yellow", "black"]
    supports = ["KITCHEN_TABLE", "KITCHEN_COUNTER", "LIVING_ROOM_TABLE", "SHELF",
                "BEDSIDE_TABLE", "BED"]
    facts: dict[str, list[tuple[str, str]]] = {
        name: [("isIn", room)] for name, room in FLAT_FURNITURE.items()
    }
    for i in range(objects):
        name = f"OBJ_{i:03d}"
        kb.add_individual(name, types[i % 4], {"hasColor": colours[(i // 4) % 7]})
        support = supports[(i // 28) % len(supports)]
        facts[name] = [("isOn", support), ("isIn", FLAT_FURNITURE[support])]
    kb.update_robot(facts, step=2, cause="setup")
    kb.perceive("ALICE", {k: v for k, v in facts.items() if k.startswith("OBJ_")}, step=1)
    kb.inject("ALICE", {"OBJ_000": [("isOn", "BED"), ("isIn", "BEDROOM")]}, step=1)
    return kb


def manager(kb: KnowledgeBase, policy: str = "hdc", user: str = "ALICE", **config: object
            ) -> DialogueManager:
    """A dialogue manager with a named policy and its config."""
    return DialogueManager(
        kb, kb.domain, user, make_policy(policy), DialogueConfig.for_policy(policy, **config)
    )


def run(manager: DialogueManager, utterances: list[str]) -> list[tuple[str, str]]:
    """Plays a dialogue; returns (user, system) text pairs ('' as the user for the greeting)."""
    lines = [("", manager.start().text)]
    for utterance in utterances:
        if manager.done:
            break
        lines.append((utterance, manager.respond(utterance).text))
    return lines


class ScriptedUser:
    """A rule-based user for tests: she wants ``goal`` and answers from her own beliefs.

    Words come from the domain's labels (no word of a domain is written here either): the
    object is "the <colour> <type>", a place is its label, or its class label. She answers
    offers and confirmations truthfully for her goal, selections and requests with the value
    asked for, and accepts what the robot tells her about the object she wants.

    Args:
        kb: the knowledge base (her beliefs are read from it).
        goal: ``(action, object, destination)``; the destination is None for a bring.
        describe_by: "colour" ("the red mug") or "location" ("the mug on the shelf").
        user: her id.
    """

    def __init__(self, kb: KnowledgeBase, goal: tuple[str, str, str | None],
                 describe_by: str = "colour", user: str = "ALICE") -> None:
        self.kb = kb
        self.domain = kb.domain
        self.action, self.object, self.to = goal
        self.describe_by = describe_by
        self.user = user
        self.last = ""

    # words ------------------------------------------------------------------------------
    def _class_word(self, name: str) -> str:
        return self.domain.cls(self.kb.class_of(name)).words.label

    def _place(self, name: str) -> str:
        """Its own label, else its class label, with its room when others share the class
        ("kitchen table")."""
        words = self.kb.words_of(name)
        if words is not None:
            return words.label
        cls = self.kb.class_of(name)
        same = [n for n in self.kb.individuals() if self.kb.class_of(n) == cls]
        room = next((o for r, o in self.kb.facts_about(None, name) if r == "isIn"), None)
        if len(same) > 1 and room is not None:
            return f"{self._place(room)} {self._class_word(name)}"
        return self._class_word(name)

    def _colour(self) -> str:
        value = self.kb.attributes_of(self.object).get("hasColor")
        if value is None:
            return ""
        return self.domain.attribute("hasColor").value(str(value)).words.label

    def _believed(self) -> list[tuple[str, str]]:
        return [(r, o) for r, o in self.kb.facts_about(self.user, self.object)
                if self.domain.relation(r).spatial]

    def noun_phrase(self) -> str:
        noun = self._class_word(self.object)
        if self.describe_by == "location":
            on = [o for r, o in self._believed() if r == "isOn"]
            if on:
                return f"the {noun} on the {self._place(on[0])}"
        colour = self._colour()
        return f"the {colour} {noun}" if colour else f"the {noun}"

    def request(self) -> str:
        verb = self.domain.task("BringTask" if self.action == "bring" else "MoveTask").words.label
        if self.action == "bring":
            return f"{verb} me {self.noun_phrase()}"
        return f"{verb} {self.noun_phrase()} to the {self._place(self.to or '')}"

    # answers ----------------------------------------------------------------------------
    def answer(self, act) -> str:  # noqa: C901 - one branch per act type
        kind = act.type
        target = act.value("object")
        if kind in ("hello",):
            text = self.request()
        elif kind == "request":
            asked = next((i.slot for i in act.items if i.value is None), "task")
            if asked == "task":
                text = self.request()
            elif asked == "to":
                text = f"to the {self._place(self.to or '')}"
            elif asked == "type":
                text = f"the {self._class_word(self.object)}"
            elif asked in ("isOn", "isIn", "isNextTo"):
                place = next((o for r, o in self._believed() if r == asked), None)
                text = f"on the {self._place(place)}" if place else self.noun_phrase()
            else:
                text = f"the {self._colour()} one"
        elif kind == "offer":
            right = target == self.object and act.value("to") in (None, self.to, self.user)
            text = "yes" if right else f"no, {self.noun_phrase()}"
        elif kind in ("confirm", "confreq"):
            text = "yes" if self._holds(act) else f"no, {self.noun_phrase()}"
        elif kind == "select":
            text = f"the {self._colour()} one" if self._colour() else self.noun_phrase()
        elif kind in ("inform", "deny"):
            accept = "ok, bring it to me" if self.action == "bring" else "ok"
            text = accept if target == self.object else f"no, {self.noun_phrase()}"
        elif kind == "null":
            text = self.last or self.request()
        else:
            text = self.last or self.request()
        self.last = text
        return text

    def _holds(self, act) -> bool:
        cls = self.kb.class_of(self.object)
        attributes = self.kb.attributes_of(self.object)
        believed = set(self._believed())
        for item in act.items:
            if item.value is None:
                continue
            if item.slot == "type":
                ok = self.domain.is_subclass(cls, item.value)
            elif item.slot == "task":
                ok = (self.domain.tasks[item.value].name == "BringTask") == (self.action == "bring")
            elif item.slot == "to":
                ok = item.value in (self.to, self.user)
            elif item.slot == "object":
                ok = item.value == self.object
            elif item.slot in attributes:
                ok = attributes[item.slot] == item.value
            else:
                ok = (item.slot, item.value) in believed
            if ok == item.negated:
                return False
        return True


def play(manager: DialogueManager, user: ScriptedUser, max_turns: int = 15) -> list:
    """A whole dialogue between a manager and a scripted user; the system turns."""
    turns = [manager.start()]
    while not manager.done and len(turns) < max_turns:
        turns.append(manager.respond(user.answer(turns[-1].act)))
    return turns
