"""The generator: system acts to English whose words come from the ontology's labels."""

from __future__ import annotations

import pytest
from language_world import flat_kb, gadget_domain, kitchen_kb

from his.acts import ACT_TYPES, DialogueAct
from his.generator import GenerationContext, Generator
from his.lexicon import Lexicon

ALICE = GenerationContext(user="ALICE")


@pytest.fixture(scope="module")
def flat():
    kb = flat_kb()
    return Generator(kb.domain, kb)


def say(generator: Generator, act: str, context: GenerationContext = ALICE) -> str:
    return generator.text(DialogueAct.parse(act), context)


@pytest.mark.parametrize(
    ("act", "text"),
    [
        ("hello()", "Hello! What can I do for you?"),
        ("bye()", "Goodbye!"),
        ("null()", "Sorry, I did not understand."),
        ("repeat()", "Sorry, could you say that again?"),
        ("request(task)", "What can I do for you?"),
        ("request(isOn,type=Book)", "Where is the book?"),
        ("request(isIn,isOn,type=Book,hasColor=brown)", "Where is the brown book?"),
        ("request(hasColor,type=Mug)", "What colour is the mug?"),
        ("request(type)", "Which one do you mean?"),
        ("request(to,task=MoveTask,object=RED_BOOK)", "Where should I move the red book?"),
        ("confirm(type=Book,hasColor=red)", "Do you want the red book?"),
        ("confirm(type=Book,isOn=Table)", "Do you want the book on the table?"),
        ("confirm(type=Book,hasColor!=red)", "Do you want the book that is not red?"),
        ("confirm(isOn=LIVING_ROOM_TABLE)", "Do you want the one on the coffee table?"),
        ("confirm(task=BringTask,object=RED_BOOK)", "Do you want me to bring the red book?"),
        ("confirm(task=MoveTask,object=RED_BOOK,to=SHELF)",
         "Do you want me to move the red book to the shelf?"),
        ("confreq(type=Book,isOn)", "The book, right? Where is it?"),
        ("select(hasColor=red,hasColor=brown,type=Book)",
         "Which book do you mean: the red book or the brown book?"),
        ("select(object=RED_BOOK,object=BROWN_BOOK)",
         "Which book do you mean: the red book or the brown book?"),
        ("select(object=RED_BOOK,object=BLUE_MUG,object=RED_BALL)",
         "Which one do you mean: the red book, the blue mug or the red ball?"),
        ("select(isOn=BEDSIDE_TABLE,isOn=KITCHEN_TABLE,type=Book)",
         "Which book do you mean: the book on the bedside table or the book on the table in "
         "the kitchen?"),
        ("offer(object=RED_BOOK)", "Do you want the red book?"),
        ("execute(task=BringTask,object=BROWN_BOOK,to=ALICE)", "I will bring you the brown book."),
        ("execute(task=BringTask,object=BROWN_BOOK)", "I will bring you the brown book."),
        ("execute(task=MoveTask,object=BROWN_BOOK,to=SHELF)",
         "I will move the brown book to the shelf."),
        ("inform(object=BROWN_BOOK)", "The brown book is on the table in the kitchen."),
        ("inform(object=BROWN_BOOK,isOn=KITCHEN_TABLE)",
         "The brown book is on the table in the kitchen."),
        ("inform(object=BROWN_BOOK,isOn=KITCHEN_TABLE,isIn=KITCHEN)",
         "The brown book is on the table in the kitchen."),
        ("inform(object=BROWN_BOOK,isOn!=BEDSIDE_TABLE)",
         "The brown book is not on the bedside table."),
        ("inform(object=RED_MUG)", "The red mug is in the cupboard."),
        ("inform(object=YELLOW_BALL)", "I do not know where the yellow ball is."),
        ("inform(object=none,type=Mug,hasColor=green)", "Sorry, I cannot find the green mug."),
        ("affirm()", "Yes."),
        ("negate()", "No."),
    ],
)
def test_templates(flat, act, text):
    assert say(flat, act) == text


DIVERGENCE = "The brown book is not on the bedside table, it has been moved to the kitchen."


@pytest.mark.parametrize(
    "act",
    [
        "deny(object=BROWN_BOOK,isOn=BEDSIDE_TABLE)",  # the user's false belief as items
        "deny(object=BROWN_BOOK,isOn!=BEDSIDE_TABLE)",
        "deny(object=BROWN_BOOK,isOn=KITCHEN_TABLE,isIn=KITCHEN)",  # the true facts as items
        # what the manager's inform-divergent-belief mapping produces: both
        "deny(object=BROWN_BOOK,isOn!=BEDSIDE_TABLE,isIn=KITCHEN,isOn=KITCHEN_TABLE)",
        "deny(object=BROWN_BOOK)",  # nothing: her beliefs say what is false
        "deny(type=Book,hasColor=brown,isOn=BEDSIDE_TABLE)",  # the object by description
    ],
)
def test_the_divergence_sentence(flat, act):
    assert say(flat, act) == DIVERGENCE


def test_a_divergence_within_one_room_names_the_furniture(flat):
    assert say(flat, "deny(object=BLUE_BOOK,isOn=LIVING_ROOM_TABLE)") == \
        "The blue book is not on the coffee table, it has been moved to the shelf."


def test_a_divergence_about_an_object_the_robot_has_not_located(flat):
    assert say(flat, "deny(object=YELLOW_BALL,isOn=BED)") == \
        "The yellow ball is not on the bed."


def test_descriptions_use_labels_then_attributes_then_location(flat):
    assert flat.describe("BROWN_BOOK") == "the brown book"
    assert flat.describe("KITCHEN") == "the kitchen"
    assert flat.describe("LIVING_ROOM_TABLE") == "the coffee table"  # its own label
    assert flat.describe("KITCHEN_TABLE") == "the table in the kitchen"  # two plain tables
    assert flat.describe("BEDSIDE_TABLE") == "the bedside table"  # only one of its class
    assert flat.describe("ALICE", ALICE) == "you"


def test_every_act_type_gets_a_sentence(flat):
    for act_type in ACT_TYPES:
        for act in (DialogueAct(act_type), DialogueAct.parse(f"{act_type}(type=Book,isOn)")):
            text = flat.text(act)
            assert text and text[0].isupper(), (act, text)


def test_acts_with_unknown_names_still_render(flat):
    assert say(flat, "inform(object=NO_SUCH_THING)").startswith("I do not know where")
    assert say(flat, "confirm(type=Spaceship,hasColor=mauve)") == \
        "Do you want the mauve spaceship?"
    assert say(flat, "deny(type=Spaceship)") == "That is not right."


def test_kitchen_words_come_from_the_kitchen_ontology():
    kb = kitchen_kb()
    generator = Generator(kb.domain, kb)
    assert generator.describe("GLASS_CUP") == "the glass cup"
    assert generator.describe("BLUE_CUP") == "the blue cup"
    assert say(generator, "select(object=GLASS_CUP,object=STEEL_CUP)") == \
        "Which cup do you mean: the glass cup or the steel cup?"
    assert say(generator, "inform(object=GLASS_CUP)") == "The glass cup is in the cupboard."
    assert say(generator, "request(hasMaterial,type=Cup)") == "What material is the cup?"


def test_a_hand_built_domain_without_a_knowledge_base():
    domain = gadget_domain()
    generator = Generator(domain, None, Lexicon.from_domain(domain))
    assert generator.describe("BIG_GIZMO") == "the big gizmo"
    assert say(generator, "execute(task=MoveTask,object=TINY_GIZMO,to=CRATE)",
               GenerationContext()) == "I will stow the tiny gizmo to the crate."
    assert say(generator, "confirm(type=Widget,isUnder=BENCH)") == \
        "Do you want the widget under the work bench?"
