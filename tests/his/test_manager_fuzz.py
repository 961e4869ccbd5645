"""Fuzzing the manager: no utterance, gesture or N-best list ever crashes it."""

from __future__ import annotations

import pytest
from dialogue_world import flat_world, manager
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from his import NBest
from his.acts import ACT_TYPES, DialogueAct, Hypothesis, Item
from his.summary import SUMMARY_ACTIONS

KB = flat_world()
WORDS = ["bring", "me", "the", "book", "red", "brown", "mug", "on", "my", "bedside", "table",
         "no", "yes", "ok", "not", "that", "one", "move", "to", "shelf", "kitchen", "in", "it",
         "where", "is", "ball", "bottle", "blue", "bye", "hello", "@RED_BOOK", "@SHELF",
         "@NOWHERE", "xyzzy", ",", "?", "fetch", "cupboard", "box", "next"]

texts = st.one_of(
    st.text(max_size=200),
    st.lists(st.sampled_from(WORDS), max_size=25).map(" ".join),
)
SLOTS = ["task", "type", "hasColor", "isOn", "isIn", "isNextTo", "to", "object", "nonsense"]
VALUES = ["BringTask", "MoveTask", "Book", "Mug", "red", "brown", "BEDSIDE_TABLE", "KITCHEN",
          "SHELF", "RED_BOOK", "BROWN_BOOK", "Table", "none", "UNKNOWN_THING", "ALICE"]
items = st.builds(
    Item,
    st.sampled_from(SLOTS),
    st.one_of(st.none(), st.sampled_from(VALUES)),
    st.just(False),
)
acts = st.builds(DialogueAct, st.sampled_from(ACT_TYPES), st.lists(items, max_size=5).map(tuple))
nbests = st.lists(
    st.builds(Hypothesis, acts, st.floats(0.0, 1.0, allow_nan=False)), max_size=6
).map(NBest)
turns = st.lists(st.one_of(texts, nbests), min_size=1, max_size=8)


@pytest.mark.parametrize("policy", ["hdc", "ba-hdc"])
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(inputs=turns, pointing=st.one_of(st.none(), st.sampled_from(["RED_BOOK", "SHELF", "X"])))
def test_random_turns_never_crash_the_manager(policy, inputs, pointing) -> None:
    m = manager(KB, policy)
    m.start()
    for user_input in inputs:
        if m.done:
            m.start()
        turn = m.respond(user_input, pointing)
        assert turn.text and turn.summary_action in SUMMARY_ACTIONS
        assert 0.0 <= turn.state.b_top <= 1.0 + 1e-9
        assert m.belief.n_partitions <= m.config.max_partitions
        assert (turn.executed is not None) <= m.done
