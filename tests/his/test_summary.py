"""The summary space: states, features, signature, statuses, and the compatibility test."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from dialogue_world import flat_world, manager

from his.acts import NBest
from his.belief import BeliefState
from his.config import DialogueConfig
from his.features import FeatureMap
from his.learning_config import KTDConfig
from his.matching import Matcher, Views
from his.summary import SUMMARY_SIGNATURE, SummaryState, d_status_of, summarise_belief
from his.taskmodel import TaskModel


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


def test_the_signature_is_the_layout_learnt_policies_read() -> None:
    # a learnt policy's features are laid out from the signature (his.features): each
    # discrete field's one-hot block must sit where SummaryState.vector puts it
    names = SummaryState.feature_names()
    assert tuple(SUMMARY_SIGNATURE["continuous"]) == names[:2]
    offset = 2
    for field, values in SUMMARY_SIGNATURE.items():
        if field in ("version", "continuous", "actions"):
            continue
        for i, value in enumerate(values):
            state = SummaryState(0.5, 0.2, "none", "none", "none", "none")
            state = replace(state, **{field: value})
            vector = state.vector()
            assert names[offset + i] == f"{field}={value}"
            assert vector[offset + i] == 1.0
        offset += len(values)
    assert offset == len(names)
    assert FeatureMap.from_signature(SUMMARY_SIGNATURE, KTDConfig()).vector_size == len(names)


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
    assert "greet" not in m.admissible() and "request" in m.admissible()  # greeted once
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


def summary_after(kb, said: str):
    """The belief-aware summary once the user said ``said`` (one certain reading)."""
    model = TaskModel.from_kb(kb, kb.domain)
    matcher = Matcher(kb, model, "ALICE")
    belief = BeliefState(model, matcher, DialogueConfig(belief_aware=True))
    belief.update(NBest.of(said), None)
    return summarise_belief(belief, matcher, True, 1)


def moved_blue_book():
    """The flat without the false belief, then the robot sees the blue book moved from the
    shelf to the living-room table, where ALICE still sees only the green one."""
    kb = flat_world(false_belief=False)
    kb.update_robot({"BLUE_BOOK": [("isOn", "LIVING_ROOM_TABLE"), ("isIn", "LIVING_ROOM")]},
                    step=4, cause="moved while she was away")
    return kb


def test_an_object_only_the_robot_sees_there_is_no_divergence() -> None:
    # robot: green and blue book on the table; she: the green one (she believes the blue
    # one is on the shelf). She means the green one: consistent, not divergent.
    state, analysis = summary_after(moved_blue_book(), "inform(type=Book,isOn=LIVING_ROOM_TABLE)")
    assert analysis.robot == {"BLUE_BOOK", "GREEN_BOOK"} and analysis.user == {"GREEN_BOOK"}
    assert state.d_status == "consistent" and analysis.divergent is None


def test_an_object_only_she_believes_there_is_a_divergence() -> None:
    state, analysis = summary_after(moved_blue_book(), "inform(type=Book,isOn=SHELF)")
    assert analysis.robot == set() and analysis.user == {"BLUE_BOOK"}
    assert state.d_status == "divergent" and analysis.divergent == "BLUE_BOOK"
    assert state.p_status == "unique"  # her view: the one she can mean


def test_the_robots_match_alone_is_consistent() -> None:
    # the robot sees the blue book on the table, she believes it on the shelf: in her view
    # nothing fits, in the robot's it does; no divergence (nothing of hers differs)
    state, analysis = summary_after(
        moved_blue_book(), "inform(type=Book,hasColor=blue,isOn=LIVING_ROOM_TABLE)"
    )
    assert analysis.robot == {"BLUE_BOOK"} and analysis.user == set()
    assert state.d_status == "consistent"


def test_d_status_is_none_when_nothing_matches_in_either_view() -> None:
    state, analysis = summary_after(flat_world(), "inform(type=Mug,isOn=BED)")
    assert analysis.robot == set() and analysis.user == set()
    assert state.d_status == "none" and state.p_status == "none"


def test_d_status_from_the_views() -> None:
    nothing = frozenset()
    assert d_status_of(Views(nothing, nothing, nothing)) == "none"
    assert d_status_of(Views(frozenset({"A"}), nothing, nothing)) == "consistent"
    assert d_status_of(Views(nothing, frozenset({"A"}), nothing)) == "consistent"
    assert d_status_of(Views(frozenset({"A"}), frozenset({"A"}), nothing)) == "consistent"
    assert d_status_of(Views(nothing, frozenset({"B"}), frozenset({"B"}))) == "divergent"
