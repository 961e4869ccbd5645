"""Dialogue acts: notation, parsing, comparison, N-best lists."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from his.acts import ACT_TYPES, DialogueAct, DialogueActError, Hypothesis, Item, NBest
from ontology.errors import BahisError


@pytest.mark.parametrize(
    "text",
    [
        "inform(task=BringTask,type=Book,isOn=BEDSIDE_TABLE)",
        "request(isOn)",
        "affirm()",
        "negate(hasColor=red)",
        "inform(hasColor=brown,hasColor!=red)",
        "request(isIn,isOn,type=Book)",
        "deny(object=BROWN_BOOK,isOn=BEDSIDE_TABLE)",
        "null()",
    ],
)
def test_text_form_round_trips(text):
    assert str(DialogueAct.parse(text)) == text


def test_parse_tolerates_spaces_and_missing_parentheses():
    assert DialogueAct.parse("  inform( type = Book , hasColor=red )") == DialogueAct.make(
        "inform", type="Book", hasColor="red"
    )
    assert DialogueAct.parse("bye") == DialogueAct("bye")


def test_items_keep_their_order_but_compare_as_sets():
    a = DialogueAct.parse("inform(type=Book,hasColor=red)")
    b = DialogueAct.parse("inform(hasColor=red,type=Book)")
    assert a == b and hash(a) == hash(b)
    assert str(a) == "inform(type=Book,hasColor=red)"
    assert a != DialogueAct.parse("negate(type=Book,hasColor=red)")
    assert a != DialogueAct.parse("inform(type=Book,hasColor!=red)")
    assert len({a, b}) == 1


def test_duplicate_items_are_dropped():
    act = DialogueAct("inform", (Item("type", "Book"), Item("type", "Book")))
    assert act.items == (Item("type", "Book"),)


def test_queries():
    act = DialogueAct.parse("request(isIn,isOn,type=Book,hasColor=brown,hasColor!=red)")
    assert act.value("type") == "Book"
    assert act.value("isOn") is None
    assert act.values("hasColor") == ("brown",)
    assert act.excluded("hasColor") == ("red",)
    assert act.slots() == ("isIn", "isOn", "type", "hasColor")
    assert "type" in act and "to" not in act
    assert act.with_items(Item("to", "SHELF")).value("to") == "SHELF"


@pytest.mark.parametrize(
    "text",
    ["shout(a=b)", "inform(type=)", "inform(=Book)", "inform(type=Bo ok)", "inform(a=b", "",
     "inform(type!=)", "request(is On)"],
)
def test_malformed_text_raises_a_one_line_bahis_error(text):
    with pytest.raises(DialogueActError) as err:
        DialogueAct.parse(text)
    assert isinstance(err.value, BahisError) and isinstance(err.value, ValueError)
    assert "\n" not in str(err.value)


def test_invalid_construction_raises():
    with pytest.raises(DialogueActError, match="unknown dialogue act type 'shout'"):
        DialogueAct("shout")
    with pytest.raises(DialogueActError):
        Item("has colour", "red")
    with pytest.raises(DialogueActError):
        Item("hasColor", None, negated=True)
    with pytest.raises(DialogueActError):
        DialogueAct("inform", ("type=Book",))  # type: ignore[arg-type]
    with pytest.raises(DialogueActError):
        DialogueAct.parse(42)  # type: ignore[arg-type]


def test_nbest_normalises_merges_and_sorts():
    red = DialogueAct.parse("inform(hasColor=red)")
    brown = DialogueAct.parse("inform(hasColor=brown)")
    nbest = NBest([(red, 1.0), (brown, 2.0), (DialogueAct.parse("inform(hasColor=red)"), 1.0),
                   Hypothesis(DialogueAct.null(), 0.0)])
    assert nbest.acts() == (brown, red)  # equal weights: ties broken by text; zero dropped
    assert [h.confidence for h in nbest] == pytest.approx([0.5, 0.5])
    assert nbest.best == brown
    assert math.isclose(sum(h.confidence for h in nbest), 1.0)
    assert "inform(hasColor=brown) 0.500" in str(nbest)


def test_empty_nbest_is_the_certain_null_act():
    assert NBest().acts() == (DialogueAct.null(),)
    assert NBest([(DialogueAct.parse("affirm()"), 0.0)]).best == DialogueAct.null()
    assert NBest.of("affirm()")[0] == Hypothesis(DialogueAct("affirm"), 1.0)


@pytest.mark.parametrize("bad", [-0.1, float("nan"), float("inf")])
def test_nbest_rejects_invalid_confidences(bad):
    with pytest.raises(DialogueActError):
        NBest([(DialogueAct.null(), bad)])


_names = st.from_regex(r"[A-Za-z_][A-Za-z0-9_]{0,8}", fullmatch=True)
_items = st.builds(
    lambda slot, value, neg: Item(slot, value, neg and value is not None),
    _names, st.none() | _names, st.booleans(),
)


@given(st.sampled_from(ACT_TYPES), st.lists(_items, max_size=5))
def test_any_act_round_trips_through_its_text(act_type, items):
    act = DialogueAct(act_type, tuple(items))
    assert DialogueAct.parse(str(act)) == act
    assert str(DialogueAct.parse(str(act))) == str(act)
