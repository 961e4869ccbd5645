"""The agenda-based simulated user: goals described from her own beliefs, answers to every act."""

from __future__ import annotations

from dataclasses import replace

import pytest
from sim_world import Language, played_flat, rng

from his.acts import DialogueAct, Item
from ontology.domain import Kind
from scenarios.simulation.profiles import (
    EXPERT_PROFILES,
    TEST_PROFILES,
    ProfileError,
    UserProfile,
    profile,
)
from scenarios.simulation.tasks import Task
from scenarios.simulation.user import SimulatedUser
from scenarios.simulation.utterances import UserRealiser

BROWN = Task("bring-BROWN_BOOK-ALICE", "ALICE", "bring", "BROWN_BOOK", kind="fb")
LOCATION = UserProfile("location-user", first_items=2, items_per_turn=2, reference="location")
ATTRIBUTES = UserProfile("attribute-user", first_items=2, items_per_turn=2,
                         reference="attributes")


@pytest.fixture(scope="module")
def world():
    situation = played_flat()
    return situation, Language(situation)


def user(world, task=BROWN, prof=LOCATION, seed=0, words=False):
    situation, language = world
    realiser = UserRealiser(language.generator, task.user) if words else None
    return SimulatedUser(situation.kb, task, prof, rng(seed), language.model, realiser)


def act(text: str) -> DialogueAct:
    return DialogueAct.parse(text)


def opened(u: SimulatedUser) -> DialogueAct:
    return u.respond(act("hello()")).act


def test_false_belief_user_names_the_object_by_where_she_believes_it_is(world):
    u = user(world, words=True)
    turn = u.respond(act("hello()"))
    assert turn.act == act("inform(task=BringTask,type=Book,isOn=BEDSIDE_TABLE)")
    assert turn.text == "bring me the book on the bedside table"
    situation, _ = world
    assert ("isOn", "KITCHEN_TABLE") in situation.kb.facts_about(None, "BROWN_BOOK")


def test_the_words_parse_back_to_the_act(world):
    _, language = world
    u = user(world, words=True)
    turn = u.respond(act("hello()"))
    assert language.parser.parse(turn.text).best == turn.act


def test_attribute_users_start_with_attributes(world):
    expected = act("inform(task=BringTask,type=Book,hasColor=brown)")
    assert opened(user(world, prof=ATTRIBUTES)) == expected


def test_a_move_always_says_its_destination(world):
    task = Task("move", "ALICE", "move", "GREEN_BOOK", to="SHELF")
    first = opened(user(world, task, replace(LOCATION, first_items=1)))
    assert first == act("inform(task=MoveTask,to=SHELF,type=Book)")


def test_request_is_answered_from_her_beliefs(world):
    u = user(world)
    opened(u)
    assert u.respond(act("request(hasColor,type=Book)")).act.value("hasColor") == "brown"
    answer = u.respond(act("request(isIn,type=Book)")).act
    assert answer.value("isIn") == "BEDROOM"


def test_a_request_is_answered_even_when_already_said(world):
    u = user(world, prof=ATTRIBUTES)
    opened(u)
    assert u.respond(act("request(hasColor,type=Book)")).act.value("hasColor") == "brown"


def test_confirmations_are_judged_against_her_goal(world):
    u = user(world)
    opened(u)
    assert u.respond(act("confirm(isOn=BEDSIDE_TABLE,type=Book)")).act.type == "affirm"
    wrong = u.respond(act("confirm(hasColor=red,type=Book)")).act
    assert wrong.type == "negate" and wrong.value("hasColor") == "brown"


def test_terse_users_say_a_bare_no(world):
    terse = replace(LOCATION, corrections=False, items_per_turn=1, first_items=4)
    u = user(world, prof=terse)
    opened(u)
    assert u.respond(act("confirm(hasColor=red,type=Book)")).act == act("negate()")


def test_an_offer_of_the_wrong_object_is_corrected(world):
    u = user(world)
    opened(u)
    answer = u.respond(act("offer(object=RED_BOOK)")).act
    assert answer.type == "negate" and Item("hasColor", "brown") in answer.items
    assert u.respond(act("offer(object=BROWN_BOOK)")).act.type == "affirm"


def test_select_picks_her_value(world):
    u = user(world)
    opened(u)
    answer = u.respond(act("select(type=Book,hasColor=red,hasColor=brown)")).act
    assert answer.type == "inform" and answer.value("hasColor") == "brown"


def test_divergent_belief_statement_revised_or_insisted(world):
    deny = act("deny(object=BROWN_BOOK,isOn!=BEDSIDE_TABLE,isOn=KITCHEN_TABLE,isIn=KITCHEN)")
    accepting = user(world, prof=replace(LOCATION, p_revise=1.0), words=True)
    opened(accepting)
    turn = accepting.respond(deny)
    assert turn.act.type == "affirm" and turn.act.value("task") == "BringTask"
    assert turn.text.startswith("ok, bring it to me")
    assert accepting.revised and ("isOn", "KITCHEN_TABLE") in accepting.beliefs()
    insisting = user(world, prof=replace(LOCATION, p_revise=0.0))
    opened(insisting)
    insisted = insisting.respond(deny).act
    assert insisted.type == "negate" and Item("isOn", "BEDSIDE_TABLE") in insisted.items


def test_an_inform_of_nothing_makes_her_rephrase(world):
    u = user(world)
    opened(u)
    answer = u.respond(act("inform(object=none,type=Book,isOn=BEDSIDE_TABLE)")).act
    assert answer.type == "inform" and answer.value("hasColor") == "brown"


def test_patience_runs_out_on_repeated_acts(world):
    u = user(world, prof=replace(LOCATION, patience=1))
    opened(u)
    question = act("request(hasColor,type=Book)")
    assert u.respond(question).act.type == "inform"
    assert not u.respond(question).gave_up  # first repetition: patience 1 -> 0
    last = u.respond(question)
    assert last.gave_up and last.act.type == "bye" and u.done


def test_bye_ends_the_dialogue(world):
    u = user(world)
    opened(u)
    assert u.respond(act("bye()")) is None and u.done


def test_she_points_at_what_she_sees(world):
    situation, _ = world
    movable = set(situation.kb.individuals(Kind.MOVABLE))
    seen = [o for r, o in situation.kb.facts_about(None, "ALICE") if r == "sees" and o in movable]
    assert seen, "ALICE sees some object after the script"
    task = Task("bring", "ALICE", "bring", seen[0])
    turn = user(world, task, replace(LOCATION, pointing=1.0)).respond(act("hello()"))
    assert turn.pointing == seen[0] and turn.gesture_slot == "object"
    assert turn.meant.value("object") == seen[0]
    assert all(i.slot in ("task", "type") for i in turn.act.items)


def test_same_seed_same_user(world):
    deny = act("deny(object=BROWN_BOOK,isOn!=BEDSIDE_TABLE)")
    runs = []
    for _ in range(2):
        answers = []
        for seed in range(8):
            u = user(world, prof=replace(LOCATION, p_revise=0.5), seed=seed)
            opened(u)
            answers.append(str(u.respond(deny).act))
        runs.append(answers)
    assert runs[0] == runs[1]
    assert len(set(runs[0])) == 2  # some revise, some insist


def test_profiles():
    assert len(TEST_PROFILES) == 6 and len({p.name for p in TEST_PROFILES}) == 6
    assert all(p.consistent for p in EXPERT_PROFILES)
    assert profile("terse").items_per_turn == 1
    with pytest.raises(KeyError, match="did you mean"):
        profile("tersee")
    with pytest.raises(ProfileError, match="pointing"):
        UserProfile("bad", pointing=2.0)
