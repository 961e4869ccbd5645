"""The summary space: states, features, signature, statuses, and the compatibility test."""

from __future__ import annotations

import numpy as np
import pytest
from dialogue_world import flat_world, manager

from his.acts import NBest
from his.summary import SUMMARY_ACTIONS, SUMMARY_SIGNATURE, USER_ACT_TYPES, SummaryState


def test_vector_is_the_beliefs_then_one_hot_codes() -> None:
    state = SummaryState(0.8, 0.1, "negate", "non-unique", "grounded", "divergent", turn=4)
    vector = state.vector()
    names = SummaryState.feature_names()
    assert vector.shape == (len(names),) == (28,)
    assert vector[0] == 0.8 and vector[1] == 0.1
    hot = {names[i] for i in np.flatnonzero(vector[2:]) + 2}
    assert hot == {"last_user_act=negate", "p_status=non-unique", "h_status=grounded",
                   "d_status=divergent"}
    assert vector[2:].sum() == 4


def test_signature_lists_the_space_and_the_actions() -> None:
    assert SUMMARY_SIGNATURE["actions"] == SUMMARY_ACTIONS
    assert "inform-divergent-belief" in SUMMARY_ACTIONS and len(SUMMARY_ACTIONS) == 11
    assert SUMMARY_SIGNATURE["last_user_act"] == USER_ACT_TYPES
    assert SUMMARY_SIGNATURE["version"] == 1


@pytest.fixture(scope="module")
def kb():
    return flat_world()


@pytest.mark.parametrize("policy", ["hdc", "ba-hdc"])
def test_statuses_on_the_false_belief_request(kb, policy) -> None:
    m = manager(kb, policy)
    m.start()
    state = m.observe("bring me the book on my bedside table")
    assert state.p_status == "unique" and state.last_user_act == "inform"
    assert state.h_status == "informed" and state.b_top > 0.9
    if policy == "ba-hdc":
        assert state.d_status == "divergent"
        assert m.analysis.robot == {"RED_BOOK"} and m.analysis.user == {"BROWN_BOOK"}
        assert m.analysis.divergent == "BROWN_BOOK"
        assert "inform-divergent-belief" in m.admissible()
    else:
        assert state.d_status == "none"
        assert "inform-divergent-belief" not in m.admissible()


def test_d_status_is_consistent_without_a_divergence(kb) -> None:
    m = manager(kb, "ba-hdc")
    m.start()
    state = m.observe("bring me the blue mug")
    assert state.d_status == "consistent" and state.p_status == "unique"


def test_admissible_actions_follow_the_top_hypotheses(kb) -> None:
    m = manager(kb, "hdc")
    m.start()
    assert m.admissible() == ["greet"] or m.memory.started
    m.observe("bring me a book")  # four books
    admissible = m.admissible()
    assert "select" not in admissible  # four candidates: ask what tells them apart
    assert "request" in admissible and "offer" not in admissible and "execute" not in admissible
    m.perform("request")
    m.observe("the red one")
    admissible = m.admissible()
    assert {"offer", "execute", "confirm"} <= set(admissible)
    assert "inform-divergent-belief" not in admissible


def test_only_greet_before_the_dialogue_starts(kb) -> None:
    m = manager(kb, "hdc")
    assert m.admissible() == ["greet"]
    assert m.start().summary_action == "greet"


def test_no_question_twice_in_a_row(kb) -> None:
    m = manager(kb, "hdc")
    m.start()
    turn = m.respond("bring me a book")  # four books: what colour?
    assert str(turn.act) == "request(hasColor,task=BringTask,type=Book)"
    m.observe(NBest())  # not understood: the belief is unchanged
    admissible = m.admissible()
    assert "request" not in admissible and "repeat" in admissible
    assert m.policy.act(m.state, admissible) == "repeat"
