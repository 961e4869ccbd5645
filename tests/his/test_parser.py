"""The parser: free text to N-best user acts, with words only from the ontology and the KB."""

from __future__ import annotations

import pytest
from language_world import flat_kb, gadget_domain, kitchen_kb

from his.acts import DialogueAct
from his.lexicon import EnglishWords, Lexicon, LexiconError, normalise
from his.parser import Parser, ParserConfig, ParserConfigError
from ontology import load_domain


@pytest.fixture(scope="module")
def flat():
    kb = flat_kb()
    return Parser(Lexicon.from_kb(kb, kb.domain))


@pytest.fixture(scope="module")
def kitchen():
    kb = kitchen_kb()
    return Parser(Lexicon.from_kb(kb, kb.domain))


def best(parser: Parser, text: str) -> str:
    return str(parser.parse(text).best)


@pytest.mark.parametrize(
    ("text", "act"),
    [
        ("bring me the book on my bedside table",
         "inform(task=BringTask,type=Book,isOn=BEDSIDE_TABLE)"),
        ("yes", "affirm()"),
        ("ok, bring it to me", "affirm(task=BringTask)"),
        ("no", "negate()"),
        ("no, the red one", "negate(hasColor=red)"),
        ("nope, the brown one", "negate(hasColor=brown)"),
        ("not the red one", "deny(hasColor=red)"),
        ("the blue one, not the red one", "inform(hasColor=blue,hasColor!=red)"),
        ("where is the brown book?", "request(isIn,isOn,type=Book,hasColor=brown)"),
        ("what colour is the mug", "request(hasColor,type=Mug)"),
        ("something else", "reqalts()"),
        ("hello", "hello()"),
        ("good morning robot", "hello()"),
        ("thanks, bye", "bye()"),
        ("sorry, say that again", "repeat()"),
        ("move the book from the shelf to the bedside table",
         "inform(task=MoveTask,type=Book,isOn=SHELF,to=BEDSIDE_TABLE)"),
        ("bring me the cup from the kitchen", "inform(task=BringTask,type=Mug,isIn=KITCHEN)"),
        ("the mug from the cupboard", "inform(type=Mug,isIn=KITCHEN_CUPBOARD)"),
        ("the ball in the toy box", "inform(type=Ball,isIn=TOY_BOX)"),
        ("the book next to the red ball", "inform(type=Book,isNextTo=RED_BALL)"),
        ("give me the coffee table book",
         "inform(task=BringTask,type=Book,isOn=LIVING_ROOM_TABLE)"),
        ("fetch the book in the lounge", "inform(task=BringTask,type=Book,isIn=LIVING_ROOM)"),
    ],
)
def test_flat_utterances(flat, text, act):
    assert best(flat, text) == act


def test_word_order_fillers_and_possessives_do_not_matter(flat):
    expected = DialogueAct.parse("inform(task=BringTask,type=Book,hasColor=red)")
    for text in ["bring me the red book", "the red book, bring it to me please",
                 "um could you please bring me my red book", "red book bring",
                 "BRING ME THE RED BOOK!!!"]:
        assert flat.parse(text).best == expected, text


@pytest.mark.parametrize(
    ("text", "act"),
    [
        ("brnig me the red book", "inform(task=BringTask,type=Book,hasColor=red)"),  # swap
        ("bring me the red boook", "inform(task=BringTask,type=Book,hasColor=red)"),  # insert
        ("bring me the bedside tabel book", "inform(task=BringTask,type=Book,isOn=BEDSIDE_TABLE)"),
        ("the yelow ball", "inform(type=Ball,hasColor=yellow)"),  # deletion
        ("the bottle in the kitcken", "inform(type=Bottle,isIn=KITCHEN)"),  # substitution
    ],
)
def test_typos_within_one_edit(flat, text, act):
    assert best(flat, text) == act


def test_common_words_are_not_corrected_into_domain_words(flat):
    # "look" is one edit from "book", "call" from "ball": they are English, not typos
    assert "type" not in flat.parse("look at the table").best
    assert flat.parse("call me").best == DialogueAct.null()


@pytest.mark.parametrize("domain", ["flat", "kitchen"])
def test_the_language_file_holds_no_domain_word(domain):
    # the domain's words come from its labels; those are never corrected because they are
    # the vocabulary, so the English file needs none of them (prepositions aside)
    words = Lexicon.from_domain(load_domain(domain), EnglishWords.load({})).vocabulary
    assert EnglishWords.load().known & words <= {"on", "near"}
    lexicon = Lexicon.from_domain(load_domain(domain))
    assert not any(lexicon.corrections(word) for word in words)


def test_a_class_with_several_landmarks_gives_the_class(flat):
    assert best(flat, "the book on the table") == "inform(type=Book,isOn=Table)"


def test_a_class_with_several_landmarks_can_give_one_hypothesis_each():
    kb = flat_kb()
    parser = Parser(Lexicon.from_kb(kb, kb.domain), ParserConfig(landmark_classes=False))
    nbest = parser.parse("the book on the table")
    landmarks = sorted(h.act.value("isOn") for h in nbest)
    assert landmarks == ["BEDSIDE_TABLE", "KITCHEN_TABLE", "LIVING_ROOM_TABLE"]
    assert [h.confidence for h in nbest] == pytest.approx([1 / 3] * 3)


def test_a_room_word_before_a_furniture_word_picks_the_furniture_in_that_room(flat):
    # the robot's graph says KITCHEN_TABLE isIn KITCHEN
    assert best(flat, "the book on the kitchen table") == "inform(type=Book,isOn=KITCHEN_TABLE)"
    assert best(flat, "the book on the table in the kitchen") == \
        "inform(type=Book,isOn=Table,isIn=KITCHEN)"


def test_without_robot_facts_a_room_modifier_becomes_the_room_of_the_object():
    domain = flat_kb().domain
    parser = Parser(Lexicon.from_domain(domain))
    assert best(parser, "the book on the kitchen table") == \
        "inform(type=Book,isOn=Table,isIn=KITCHEN)"


def test_a_relation_word_whose_landmark_does_not_fit_keeps_a_second_reading(flat):
    nbest = flat.parse("the book in the bedside table")
    assert [str(a) for a in nbest.acts()] == ["inform(type=Book,isIn=BEDSIDE_TABLE)",
                                              "inform(type=Book,isOn=BEDSIDE_TABLE)"]
    assert nbest[0].confidence > nbest[1].confidence


def test_a_move_without_to_reads_its_last_place_as_destination_first(flat):
    nbest = flat.parse("put the blue mug in the cupboard")
    assert [str(a) for a in nbest.acts()] == [
        "inform(task=MoveTask,type=Mug,hasColor=blue,to=KITCHEN_CUPBOARD)",
        "inform(task=MoveTask,type=Mug,hasColor=blue,isIn=KITCHEN_CUPBOARD)",
    ]
    assert nbest[0].confidence == pytest.approx(0.6)


@pytest.mark.parametrize("text", ["", "   ", "xyzzy qwerty", "!!!???", "@@@", "\x00\n\t",
                                  "the the a an", "look at the cat", "12345"])
def test_nothing_understood_is_the_null_act(flat, text):
    nbest = flat.parse(text)
    assert nbest.acts() == (DialogueAct.null(),)
    assert nbest[0].confidence == 1.0


def test_unknown_words_leave_some_belief_to_null(flat):
    nbest = flat.parse("bring me the pizza")
    assert nbest.best == DialogueAct.parse("inform(task=BringTask)")
    assert DialogueAct.null() in nbest.acts()
    assert sum(h.confidence for h in nbest) == pytest.approx(1.0)


def test_very_long_lines_are_truncated_not_rejected(flat):
    text = "bring me the red book " + "blah " * 100_000
    nbest = flat.parse(text)
    assert nbest.acts()[0] == DialogueAct.parse("inform(task=BringTask,type=Book,hasColor=red)")
    assert flat.parse("x" * 1_000_000).best == DialogueAct.null()


def test_non_text_input_is_the_null_act(flat):
    assert flat.parse(None).best == DialogueAct.null()  # type: ignore[arg-type]


def test_ambiguous_yes_and_no_give_two_hypotheses(flat):
    nbest = flat.parse("yes no")
    assert [str(a) for a in nbest.acts()] == ["affirm()", "negate()"]


def test_kitchen_domain_needs_no_code_change(kitchen):
    assert best(kitchen, "bring me the glass cup from the cupboard") == \
        "inform(task=BringTask,type=Cup,hasMaterial=glass,isIn=CUPBOARD)"
    assert best(kitchen, "the metal mug") == "inform(type=Cup,hasMaterial=steel)"
    assert best(kitchen, "what material is the cup") == "request(hasMaterial,type=Cup)"
    assert best(kitchen, "the plate on the dining table") == "inform(type=Plate,isOn=TABLE)"
    assert best(kitchen, "the cup made of glass") == "inform(type=Cup,hasMaterial=glass)"


def test_a_hand_built_domain_with_its_own_words():
    parser = Parser(Lexicon.from_domain(gadget_domain()))
    assert best(parser, "grab me the large doohickey from the crate") == \
        "inform(task=BringTask,type=Gizmo,hasSize=big,isIn=CRATE)"
    assert best(parser, "put away the widget under the work bench") == \
        "inform(task=MoveTask,type=Widget,isUnder=BENCH)"
    assert best(parser, "the tiny gizmo from the bench") == \
        "inform(type=Gizmo,hasSize=tiny,isOn=BENCH)"
    assert best(parser, "stow the widget in the workshop") == \
        "inform(task=MoveTask,type=Widget,to=LAB)"
    # the flat's words mean nothing here
    assert best(parser, "bring me the red book") == "null()"


def test_normalise_is_shared_by_labels_and_input():
    assert normalise("That's Alice's  cup, isn't it?") == ["that", "alice", "cup", ",", "isnt",
                                                          "it", "?"]
    assert normalise("Bedside\u2019s TABLE") == ["bedside", "table"]


def test_parser_config_is_validated():
    with pytest.raises(ParserConfigError, match="typo_penalty"):
        ParserConfig(typo_penalty=0)
    with pytest.raises(ParserConfigError, match="max_tokens"):
        ParserConfig(max_tokens=0)


def test_a_malformed_language_file_is_reported():
    with pytest.raises(LexiconError, match="acts.affirm"):
        EnglishWords.load({"acts": {"affirm": [True]}})
