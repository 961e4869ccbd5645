"""The dialogue manager end to end: the study's false-belief dialogue, classic tasks, another
ontology, robustness, bounded cost."""

from __future__ import annotations

import json

import numpy as np
import pytest
from dialogue_world import (
    FALSE_BELIEFS,
    FLAT_OBJECTS,
    ScriptedUser,
    flat_world,
    kitchen_world,
    manager,
    play,
)

from his import Command, DialogueConfig, DialogueManager, NBest, make_policy
from his.acts import DialogueAct, Hypothesis
from his.errors import DialogueError, PolicyError, UnknownNameError

FB_REQUEST = "bring me the book on my bedside table"


def test_ba_hdc_states_the_divergence_and_brings_the_brown_book() -> None:
    kb = flat_world()
    m = manager(kb, "ba-hdc")
    greeting = m.start()
    assert greeting.turn == 1 and greeting.summary_action == "greet"
    deny = m.respond(FB_REQUEST)
    assert deny.turn == 2 and deny.summary_action == "inform-divergent-belief"
    assert deny.act.type == "deny" and deny.act.value("object") == "BROWN_BOOK"
    assert deny.text == ("The brown book is not on the bedside table, it has been moved to the "
                         "kitchen.")
    assert kb.value("ALICE", "BROWN_BOOK", "isOn") == "BEDSIDE_TABLE"  # not told yet
    done = m.respond("ok, bring it to me")
    assert done.summary_action == "execute" and done.turn == 3
    assert done.executed == Command("bring", "BROWN_BOOK", "ALICE")
    assert m.done and done.done
    # she accepted: her graph now holds the robot's facts, with provenance "told"
    assert kb.value("ALICE", "BROWN_BOOK", "isOn") == "KITCHEN_TABLE"
    assert kb.provenance("ALICE", "BROWN_BOOK")[-1].how == "told"
    assert done.as_json() == {
        "turn": 3, "summary_action": "execute",
        "act": "execute(task=BringTask,object=BROWN_BOOK,to=ALICE)",
        "text": "I will bring you the brown book.",
        "executed": {"action": "bring", "object": "BROWN_BOOK", "to": "ALICE"},
    }
    json.dumps([t.as_json() for t in m.turns])  # the chat --json lines


def test_she_means_the_book_she_saw_not_one_she_never_saw() -> None:
    kb = flat_world(unseen=("RED_BOOK",))  # the bundled scenario: she never saw the red book
    m = manager(kb, "ba-hdc")
    m.start()
    deny = m.respond(FB_REQUEST)
    assert deny.summary_action == "inform-divergent-belief"
    assert deny.act.value("object") == "BROWN_BOOK"
    assert m.respond("ok, bring it to me").executed == Command("bring", "BROWN_BOOK", "ALICE")


def test_an_object_she_never_saw_is_no_divergence() -> None:
    kb = flat_world(false_belief=False, unseen=("GREEN_BOOK",))
    m = manager(kb, "ba-hdc")
    m.start()
    state = m.observe("bring me a book")
    assert state.d_status == "consistent" and len(m.analysis.candidates) == 4


def test_a_new_dialogue_reads_only_what_changed_in_the_knowledge_base() -> None:
    kb = flat_world()
    m = manager(kb, "ba-hdc")
    m.start()
    m.observe(FB_REQUEST)
    read = m.matcher.queries
    m.start()  # nothing changed: what was read still holds, no query at all
    m.observe(FB_REQUEST)
    assert m.matcher.queries == read
    kb.update_robot({"BLUE_BALL": [("isOn", "BED"), ("isIn", "BEDROOM")]}, step=4, cause="moved")
    m.start()  # the robot's graph changed: read again, and the new fact is seen
    m.observe("bring me the ball on the bed")
    assert m.matcher.queries > read
    assert set(m.analysis.robot) == {"BLUE_BALL", "YELLOW_BALL"}
    kb.update_robot({"BLUE_BALL": [("isOn", "SHELF"), ("isIn", "LIVING_ROOM")]}, step=5)
    read = m.matcher.queries
    m.start()  # back as it was (a world reset): what was read in that state is reused
    m.observe(FB_REQUEST)
    assert m.matcher.queries == read
    assert m.state.d_status == "divergent" and m.analysis.divergent == "BROWN_BOOK"


def test_hdc_offers_the_red_book_first_and_needs_more_turns() -> None:
    kb = flat_world()
    m = manager(kb, "hdc")
    m.start()
    offer = m.respond(FB_REQUEST)
    assert offer.summary_action == "offer" and offer.act.value("object") == "RED_BOOK"
    assert offer.text == "Do you want me to bring the red book?"
    inform = m.respond("no, the brown one")
    assert inform.summary_action == "inform" and inform.act.value("object") == "BROWN_BOOK"
    done = m.respond("ok, bring it to me")
    assert done.executed == Command("bring", "BROWN_BOOK", "ALICE")
    assert len(m.turns) == 4  # one more than BA-HDC, and a wrong offer on the way


def test_ba_hdc_offers_the_object_she_means_when_she_insists() -> None:
    kb = flat_world()
    m = manager(kb, "ba-hdc")
    m.start()
    m.respond(FB_REQUEST)
    insist = m.respond("no, it is on my bedside table")
    assert insist.summary_action == "offer" and insist.act.value("object") == "BROWN_BOOK"
    assert kb.value("ALICE", "BROWN_BOOK", "isOn") == "BEDSIDE_TABLE"  # she did not accept
    assert m.respond("yes").executed == Command("bring", "BROWN_BOOK", "ALICE")


CLASSIC = sorted(set(FLAT_OBJECTS) - set(FALSE_BELIEFS))


@pytest.mark.parametrize("describe_by", ["colour", "location"])
def test_on_classic_tasks_hdc_and_ba_hdc_act_identically(describe_by) -> None:
    kb = flat_world()  # the books' false beliefs are there, the tasks are about other objects
    for obj in CLASSIC:
        for goal in (("bring", obj, None), ("move", obj, "SHELF"), ("move", obj, "BED")):
            dialogues = {}
            for policy in ("hdc", "ba-hdc"):
                turns = play(manager(kb, policy), ScriptedUser(kb, goal, describe_by))
                dialogues[policy] = [(t.summary_action, str(t.act), t.text) for t in turns]
                assert turns[-1].executed == Command(goal[0], obj, goal[2] or "ALICE"), turns
                assert len(turns) <= 5
            assert dialogues["hdc"] == dialogues["ba-hdc"]


def noisy(parser, text: str, rng: np.random.Generator, kb) -> NBest:
    """The parse of ``text`` with a confusable reading added (another colour)."""
    nbest = parser.parse(text)
    best = nbest.best
    colours = ["red", "blue", "green", "white", "yellow"]
    items = tuple(
        type(i)(i.slot, str(rng.choice(colours)), i.negated) if i.slot == "hasColor" else i
        for i in best.items
    )
    confusion = DialogueAct(best.type, items)
    share = float(rng.uniform(0.1, 0.45))
    return NBest([Hypothesis(best, 1.0 - share), Hypothesis(confusion, share)])


def test_classic_tasks_with_noisy_readings_are_identical_too() -> None:
    kb = flat_world()
    rng_seeds = range(3)
    for seed in rng_seeds:
        for obj in CLASSIC:
            goal = ("bring", obj, None)
            dialogues = {}
            for policy in ("hdc", "ba-hdc"):
                rng = np.random.default_rng(seed)
                m = manager(kb, policy)
                user = ScriptedUser(kb, goal)
                turns = [m.start()]
                while not m.done and len(turns) < 12:
                    turns.append(m.respond(noisy(m.parser, user.answer(turns[-1].act), rng, kb)))
                dialogues[policy] = [(t.summary_action, str(t.act)) for t in turns]
            assert dialogues["hdc"] == dialogues["ba-hdc"]


def test_false_belief_tasks_succeed_with_both_policies_and_ba_is_shorter() -> None:
    kb = flat_world()
    lengths = {"hdc": 0, "ba-hdc": 0}
    for obj in FALSE_BELIEFS:
        for goal in (("bring", obj, None), ("move", obj, "SHELF")):
            for policy in lengths:
                turns = play(manager(flat_world(), policy), ScriptedUser(kb, goal, "location"))
                assert turns[-1].executed == Command(goal[0], obj, goal[2] or "ALICE")
                lengths[policy] += len(turns)
    assert lengths["ba-hdc"] < lengths["hdc"]


def test_another_ontology_works_unchanged_and_asks_to_resolve_ambiguity() -> None:
    kb = kitchen_world()
    m = manager(kb, "ba-hdc")
    m.start()
    select = m.respond("bring me a cup")
    assert select.summary_action == "select"
    assert {i.value for i in select.act.items if i.slot == "hasMaterial"} == {
        "ceramic", "glass", "steel"}
    assert select.text == ("Which cup do you mean: the ceramic cup, the glass cup or the steel "
                           "cup?")
    offer = m.respond("the metal one")
    assert offer.act.value("object") == "STEEL_CUP"
    assert m.respond("yes").executed == Command("bring", "STEEL_CUP", "ALICE")
    m.start()
    m.respond("bring me the glass cup from the cupboard")
    assert m.respond("yes").executed == Command("bring", "GLASS_CUP", "ALICE")


def test_move_asks_for_the_destination() -> None:
    m = manager(flat_world(), "hdc")
    m.start()
    ask = m.respond("move the white mug")
    assert str(ask.act) == "request(to,task=MoveTask,object=WHITE_MUG)"
    assert ask.text == "Where should I move the white mug?"
    m.respond("to the shelf")
    assert m.respond("yes").executed == Command("move", "WHITE_MUG", "SHELF")


def test_pointing_names_the_object() -> None:
    m = manager(flat_world(), "hdc")
    m.start()
    offer = m.respond("bring me that one", pointing="GREEN_BOTTLE")
    assert offer.act.value("object") == "GREEN_BOTTLE"
    assert m.respond("yes @GREEN_BOTTLE").executed == Command("bring", "GREEN_BOTTLE", "ALICE")


@pytest.mark.parametrize("garbage", ["", "   ", "asdf qwerty zxcv", "what is the weather like",
                                     "x" * 5000, "🙂 ❤️ ??? !!!", "bring bring bring " * 300])
def test_garbage_gives_a_sensible_reply(garbage) -> None:
    m = manager(flat_world(), "ba-hdc")
    m.start()
    turn = m.respond(garbage)
    assert turn.text
    if turn.state.last_user_act == "null":
        assert turn.summary_action == "repeat"
        assert turn.text.startswith("Sorry, I did not understand.")
    assert not m.done or turn.executed is None


def test_a_fifty_turn_dialogue_stays_bounded() -> None:
    config = DialogueConfig(max_turns=100)
    kb = flat_world()
    m = DialogueManager(kb, kb.domain, "ALICE", make_policy("hdc", config=config), config)
    m.start()
    rng = np.random.default_rng(7)
    phrases = ["the red one", "no", "not the blue one", "the one on the shelf", "the mug",
               "the book", "in the kitchen", "no, the green one", "hmm", "the ball",
               "not on the table", "the bottle on the counter", "what?", "the yellow one"]
    for _ in range(50):
        turn = m.respond(str(rng.choice(phrases)))
        assert m.belief.n_partitions <= config.max_partitions
        assert m.belief.n_hypotheses <= config.max_hypotheses
        assert turn.text
        if m.done:
            m.start()


def test_turn_cap_says_goodbye() -> None:
    config = DialogueConfig(max_turns=3)
    kb = flat_world()
    m = DialogueManager(kb, kb.domain, "ALICE", make_policy("hdc", config=config), config)
    m.start()
    m.respond("hmm")
    m.respond("hmm")
    last = m.respond("hmm")
    assert last.summary_action == "bye" and m.done
    with pytest.raises(DialogueError, match="over"):
        m.respond("hello")
    assert m.start().turn == 1 and not m.done  # a new dialogue


def test_nbest_input_and_user_bye() -> None:
    m = manager(flat_world(), "hdc")
    m.start()
    turn = m.respond(NBest.of("inform(task=BringTask,type=Mug,hasColor=blue)"))
    assert turn.act.value("object") == "BLUE_MUG"
    assert m.respond(NBest.of("bye()")).summary_action == "bye" and m.done


def test_misuse_is_reported() -> None:
    kb = flat_world()
    with pytest.raises(UnknownNameError, match="did you mean ALICE"):
        DialogueManager(kb, kb.domain, "ALICE2", make_policy("hdc"))
    with pytest.raises(DialogueError, match="belief_aware=True"):
        DialogueManager(kb, kb.domain, "ALICE", make_policy("ba-hdc"), DialogueConfig())
    m = DialogueManager(kb, kb.domain, "ALICE", make_policy("ba-hdc"))
    assert m.config.belief_aware  # the default config follows the policy
    m.start()
    m.observe("bring me the blue mug")
    with pytest.raises(PolicyError, match="not admissible"):
        m.perform("greet")


def test_config_is_validated_and_round_trips() -> None:
    config = DialogueConfig.for_policy("ba-hdc", max_partitions=8, max_hypotheses=16)
    assert config.belief_aware and DialogueConfig.from_dict(config.as_dict()) == config
    with pytest.raises(DialogueError, match="epsilon"):
        DialogueConfig(epsilon=0.0)
    with pytest.raises(DialogueError, match="max_hypotheses"):
        DialogueConfig(max_partitions=10, max_hypotheses=5)
    with pytest.raises(DialogueError, match="unknown field"):
        DialogueConfig.from_dict({"max_partition": 3})
