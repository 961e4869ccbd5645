"""Fusion of speech with pointing gestures (``@ID`` in chat)."""

from __future__ import annotations

import pytest
from language_world import flat_kb

from his.acts import DialogueAct
from his.gesture import GestureConfig, GestureConfigError, GestureFusion, extract_pointing
from his.lexicon import Lexicon
from his.parser import Parser, ParserConfig


@pytest.fixture(scope="module")
def parser():
    kb = flat_kb()
    return Parser(Lexicon.from_kb(kb, kb.domain))


def acts(nbest) -> list[tuple[str, float]]:
    return [(str(h.act), round(h.confidence, 3)) for h in nbest]


def test_extract_pointing():
    assert extract_pointing("bring me that @RED_BOOK.") == ("bring me that .", ("RED_BOOK",))
    assert extract_pointing("move @RED_BOOK to @SHELF") == ("move  to ", ("RED_BOOK", "SHELF"))
    assert extract_pointing("mail me at a@b") == ("mail me at a", ("b",))
    assert extract_pointing("no gesture") == ("no gesture", ())


def test_that_one_is_the_pointed_object_or_less_likely_its_neighbour(parser):
    # the robot's graph: RED_BOOK isNextTo BLUE_MUG
    assert acts(parser.parse("bring me that one @RED_BOOK")) == [
        ("inform(task=BringTask,object=RED_BOOK,type=Book,hasColor=red)", 0.8),
        ("inform(task=BringTask,object=BLUE_MUG,type=Mug,hasColor=blue)", 0.2),
    ]


def test_a_pointed_object_without_neighbours_is_certain(parser):
    assert acts(parser.parse("this @GREEN_BOOK")) == [
        ("inform(object=GREEN_BOOK,type=Book,hasColor=green)", 1.0)
    ]


def test_the_pointing_argument_replaces_chat_tokens(parser):
    assert parser.parse("that one", pointing="GREEN_BOOK").best.value("object") == "GREEN_BOOK"
    assert parser.parse("that one @RED_BOOK", pointing="green_book").best.value("object") == \
        "GREEN_BOOK"  # ids are matched case-insensitively


def test_speech_selects_among_the_pointed_object_and_its_neighbours(parser):
    # pointing is imprecise: "the mug" while pointing at the book next to the blue mug
    assert acts(parser.parse("the mug @RED_BOOK")) == [
        ("inform(type=Mug,object=BLUE_MUG,hasColor=blue)", 1.0)
    ]


def test_speech_contradicting_the_gesture_gives_two_hypotheses(parser):
    # either the words or the gesture are right, never a mix of both
    assert acts(parser.parse("bring the green bottle @RED_BOOK")) == [
        ("inform(task=BringTask,type=Bottle,hasColor=green)", 0.6),
        ("inform(task=BringTask,object=RED_BOOK,type=Book,hasColor=red)", 0.4),
    ]


def test_not_that_one_rules_the_pointed_object_out(parser):
    assert acts(parser.parse("not that one @RED_BOOK")) == [("deny(object=RED_BOOK)", 1.0)]
    assert parser.parse("not that one").best == DialogueAct.parse("negate()")


def test_pointing_at_furniture_while_describing_an_object(parser):
    assert acts(parser.parse("bring me the book @BEDSIDE_TABLE")) == [
        ("inform(task=BringTask,type=Book,isOn=BEDSIDE_TABLE)", 1.0)
    ]
    assert acts(parser.parse("bring me that @KITCHEN_CUPBOARD")) == [
        ("inform(task=BringTask,isIn=KITCHEN_CUPBOARD)", 1.0)
    ]
    assert acts(parser.parse("the ball from there @TOY_BOX")) == [
        ("inform(type=Ball,isIn=TOY_BOX)", 1.0)
    ]


def test_a_landmark_phrase_waiting_for_the_gesture_takes_it(parser):
    assert acts(parser.parse("the book on that @BEDSIDE_TABLE")) == [
        ("inform(type=Book,isOn=BEDSIDE_TABLE)", 1.0)
    ]
    assert acts(parser.parse("the book on the table @LIVING_ROOM_TABLE")) == [
        ("inform(type=Book,isOn=LIVING_ROOM_TABLE)", 1.0)
    ]
    assert acts(parser.parse("the book next to this @RED_BALL")) == [
        ("inform(type=Book,isNextTo=RED_BALL)", 1.0)
    ]


def test_destinations_of_a_move(parser):
    assert acts(parser.parse("put it there @SHELF")) == [("inform(task=MoveTask,to=SHELF)", 1.0)]
    assert acts(parser.parse("move the red book to @SHELF")) == [
        ("inform(task=MoveTask,type=Book,hasColor=red,to=SHELF)", 1.0)
    ]
    assert acts(parser.parse("move @GREEN_BOOK to @SHELF")) == [
        ("inform(task=MoveTask,object=GREEN_BOOK,type=Book,hasColor=green,to=SHELF)", 1.0)
    ]
    # a move and a pointed place with nothing saying how: destination first
    assert acts(parser.parse("move the green book @SHELF")) == [
        ("inform(task=MoveTask,type=Book,hasColor=green,to=SHELF)", 0.7),
        ("inform(task=MoveTask,type=Book,hasColor=green,isOn=SHELF)", 0.3),
    ]


def test_gestures_fill_the_phrases_said_before_them(parser):
    # the book is pointed before "on": it is the object, the shelf (after "on") the place
    assert acts(parser.parse("put @GREEN_BOOK on @SHELF")) == [
        ("inform(task=MoveTask,object=GREEN_BOOK,type=Book,hasColor=green,to=SHELF)", 1.0)
    ]
    assert acts(parser.parse("the ball next to @RED_BOOK")) == [
        ("inform(type=Ball,isNextTo=RED_BOOK)", 1.0)
    ]


def test_unknown_pointed_ids_are_ignored(parser):
    assert parser.parse("hello @NOTHING_HERE").best == DialogueAct.parse("hello()")
    assert parser.parse("@NOTHING_HERE").best == DialogueAct.null()


def test_gesture_weights_are_configurable():
    kb = flat_kb()
    config = ParserConfig(gesture=GestureConfig(pointed_weight=1.0))
    parser = Parser(Lexicon.from_kb(kb, kb.domain), config)
    assert len(parser.parse("that one @RED_BOOK")) == 1


def test_gesture_config_is_validated():
    with pytest.raises(GestureConfigError, match="pointed_weight"):
        GestureConfig(pointed_weight=1.5)
    with pytest.raises(GestureConfigError, match="max_neighbours"):
        GestureConfig(max_neighbours=-1)


def test_identify_gives_the_shared_static_description():
    kb = flat_kb()
    fusion = GestureFusion(Lexicon.from_kb(kb, kb.domain), kb)
    assert [str(i) for i in fusion.identify("BROWN_BOOK")] == ["type=Book", "hasColor=brown"]
    assert [str(i) for i in fusion.identify("SHELF")] == ["type=Shelf"]
