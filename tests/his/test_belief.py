"""The HIS belief update: splitting, observation, pruning and merging."""

from __future__ import annotations

import numpy as np
import pytest
from dialogue_world import flat_world

from his.acts import DialogueAct, Hypothesis, Item, NBest
from his.belief import BeliefState, GoalPrior
from his.config import DialogueConfig
from his.matching import Matcher
from his.taskmodel import TaskModel


@pytest.fixture(scope="module")
def kb():
    return flat_world()


def belief_for(kb, **config) -> BeliefState:
    model = TaskModel.from_kb(kb, kb.domain)
    return BeliefState(model, Matcher(kb, model, "ALICE"), DialogueConfig(**config))


def total(belief: BeliefState) -> float:
    return sum(b for _, b in belief.partitions())


FB_REQUEST = NBest.of("inform(task=BringTask,type=Book,isOn=BEDSIDE_TABLE)")


def test_the_first_request_makes_its_partition_the_top_one(kb) -> None:
    belief = belief_for(kb)
    belief.update(FB_REQUEST, DialogueAct("hello"))
    top, b = belief.partitions()[0]
    assert str(top) == "isOn=BEDSIDE_TABLE & task=BringTask & type=Book"
    assert b > 0.9
    assert total(belief) == pytest.approx(1.0)
    act, history, _ = belief.best_hypothesis(top)
    assert act.type == "inform"
    assert history.state("type") == "user-informed"


def test_splitting_adds_no_information(kb) -> None:
    belief = belief_for(kb)
    belief.update(NBest.of("inform(type=Book)"), None)
    before = dict(belief.partitions())
    belief._split_all("hasColor", "red")
    after = dict(belief.partitions())
    for partition, b in before.items():
        children = partition.split("hasColor", "red")
        if children is None:
            assert after[partition] == pytest.approx(b)
        else:
            assert after[children[0]] + after[children[1]] == pytest.approx(b)


def test_the_prior_follows_the_robots_objects(kb) -> None:
    belief = belief_for(kb)
    belief.update(NBest.of("inform(type=Book)"), None)
    book = belief.partitions()[0][0]
    red, not_red = book.split("hasColor", "red")
    # one red book out of four: about a quarter of the mass, plus the uniform part
    ratio = belief.prior.split_ratio(red, not_red, "hasColor")
    assert 0.15 < ratio < 0.35


def test_a_null_act_changes_no_partition_belief(kb) -> None:
    belief = belief_for(kb)
    belief.update(FB_REQUEST, DialogueAct("hello"))
    before = dict(belief.partitions())
    belief.update(NBest(), DialogueAct("request", (Item("hasColor"),)))
    after = dict(belief.partitions())
    assert after == pytest.approx(before)


def test_an_uncertain_reading_keeps_both_readings(kb) -> None:
    belief = belief_for(kb)
    nbest = NBest([
        Hypothesis(DialogueAct.parse("inform(task=BringTask,type=Mug)"), 0.6),
        Hypothesis(DialogueAct.parse("inform(task=BringTask,type=Ball)"), 0.4),
    ])
    belief.update(nbest, DialogueAct("hello"))
    (first, b1), (second, b2) = belief.partitions()[:2]
    assert first.value("type") == "Mug" and second.value("type") == "Ball"
    assert b1 > b2 > 0.2


def test_negating_an_offer_moves_the_belief_away_from_it(kb) -> None:
    belief = belief_for(kb)
    belief.update(FB_REQUEST, DialogueAct("hello"))
    offer = DialogueAct.parse("offer(object=RED_BOOK)")
    belief.update(NBest.of("negate(hasColor=brown)"), offer)
    top, _ = belief.partitions()[0]
    assert top.relation("object", "RED_BOOK") == "no"
    assert top.value("hasColor") == "brown"


def test_affirming_an_offer_grounds_the_object(kb) -> None:
    belief = belief_for(kb)
    belief.update(NBest.of("inform(task=BringTask,type=Mug,hasColor=blue)"), None)
    belief.update(NBest.of("affirm()"), DialogueAct.parse("offer(object=BLUE_MUG)"))
    top, b = belief.partitions()[0]
    _, history, _ = belief.best_hypothesis(top)
    assert top.value("object") == "BLUE_MUG" and b > 0.9
    assert history.state("object") == "grounded"
    assert history.status(top, "object") == "grounded"


def test_a_user_deny_rules_values_out(kb) -> None:
    belief = belief_for(kb)
    belief.update(NBest.of("inform(task=BringTask,type=Book)"), None)
    belief.update(NBest.of("deny(hasColor=red)"), None)
    top, _ = belief.partitions()[0]
    assert top.relation("hasColor", "red") == "no"


def test_accepting_a_deny_fixes_the_object_she_means(kb) -> None:
    belief = belief_for(kb)
    belief.update(FB_REQUEST, DialogueAct("hello"))
    deny = DialogueAct.parse(
        "deny(object=BROWN_BOOK,isOn!=BEDSIDE_TABLE,isOn=KITCHEN_TABLE,isIn=KITCHEN)"
    )
    assert belief.observation.accepts(DialogueAct.parse("affirm(task=BringTask)"), deny) == \
        "BROWN_BOOK"
    assert belief.observation.accepts(DialogueAct.parse("negate(hasColor=red)"), deny) is None
    belief.update(NBest.of("affirm(task=BringTask)"), deny)
    top, b = belief.partitions()[0]
    assert top.value("object") == "BROWN_BOOK" and b > 0.9
    # the location items of the deny are facts, not the user's goal: no split on them
    assert top.relation("isOn", "KITCHEN_TABLE") == "no"  # she said bedside table


def random_nbest(rng: np.random.Generator, slots: list, acts: list[str],
                 fewest_items: int) -> NBest:
    """One to five readings of random acts, each with ``fewest_items`` to three items (a
    fifth of them negated) and a random confidence."""
    hyps = []
    for _ in range(int(rng.integers(1, 6))):
        items = []
        for slot in rng.choice(len(slots), size=int(rng.integers(fewest_items, 4)),
                               replace=False):
            s = slots[int(slot)]
            items.append(Item(s.name, str(rng.choice(s.values)), bool(rng.random() < 0.2)))
        act = str(rng.choice(acts))
        hyps.append(Hypothesis(DialogueAct(act, tuple(items)), float(rng.random()) + 0.01))
    return NBest(hyps)


def test_fifty_noisy_turns_stay_under_the_caps(kb) -> None:
    config = {"max_partitions": 16, "max_hypotheses": 32}
    belief = belief_for(kb, **config)
    rng = np.random.default_rng(3)
    model = belief.model
    acts = ["inform", "negate", "affirm", "deny", "request", "null"]
    system = [None, DialogueAct.parse("offer(object=RED_BOOK)"),
              DialogueAct.parse("confirm(hasColor=blue,type=Mug)"),
              DialogueAct.parse("select(hasColor=red,hasColor=blue)")]
    slots = [s for s in model.slots.values() if s.values and s.kind != "object"]
    for _ in range(50):
        belief.update(random_nbest(rng, slots, acts, fewest_items=0),
                      system[int(rng.integers(len(system)))])
        assert belief.n_partitions <= config["max_partitions"]
        assert belief.n_hypotheses <= config["max_hypotheses"]
        assert total(belief) == pytest.approx(1.0)


def test_merging_keeps_the_goal_space_covered(kb) -> None:
    belief = belief_for(kb, max_partitions=2, max_hypotheses=4)
    belief.update(FB_REQUEST, None)
    partitions = [p for p, _ in belief.partitions()]
    assert len(partitions) == 2
    assert partitions[0].sibling() == partitions[1]  # a pair that covers its parent
    assert total(belief) == pytest.approx(1.0)


def test_each_hypothesis_gets_the_history_of_its_own_partition(kb) -> None:
    """The next history of a reading is shared among the partitions that relate alike to
    the items it reads, and only among those: a partition the reading's value does not fit
    keeps the history that partition had."""
    belief = belief_for(kb)
    nbest = NBest([
        Hypothesis(DialogueAct.parse("inform(type=Book)"), 0.5),
        Hypothesis(DialogueAct.parse("inform(type=Mug)"), 0.3),
        Hypothesis(DialogueAct.parse("inform(hasColor=red)"), 0.2),
    ])
    belief.update(nbest, DialogueAct("hello"))
    checked = 0
    for partition, act, history, _ in belief.hypotheses():
        item = act.items[0]
        fits = partition.relation(item.slot, item.value) == "yes"
        assert history.state(item.slot) == ("user-informed" if fits else "initial"), (
            partition, act)
        checked += fits
    assert 0 < checked < len(belief.hypotheses())


def noisy_belief(kb, turns: int, seed: int) -> BeliefState:
    """A belief-aware belief after noisy turns about every kind of slot (the false-belief
    flat: her view and the robot's differ)."""
    belief = belief_for(kb, belief_aware=True)
    rng = np.random.default_rng(seed)
    slots = [s for s in belief.model.slots.values() if s.values]
    system = [None, DialogueAct.parse("offer(object=RED_BOOK)"),
              DialogueAct.parse("confirm(task=BringTask,type=Book)"),
              DialogueAct.parse("select(hasColor=red,hasColor=brown)")]
    for _ in range(turns):
        belief.update(random_nbest(rng, slots, ["inform", "negate", "affirm", "deny"],
                                   fewest_items=1),
                      system[int(rng.integers(len(system)))])
    return belief


def test_a_pair_of_childrens_masks_is_what_each_child_matches(kb) -> None:
    """`Matcher.splitter` reads the parent once for both children: the same objects as
    matching each child on its own, in the robot's view and in either view."""
    belief = noisy_belief(kb, turns=12, seed=5)
    model = belief.model
    pairs = [(belief._parts[yes], belief._parts[yes + 1])
             for children in belief._children.values() for yes in children.values() if yes >= 0]
    assert len(pairs) > 100
    for either in (True, False):
        paired, single = Matcher(kb, model, "ALICE"), Matcher(kb, model, "ALICE")
        differ = 0
        for yes, no in pairs:
            last = yes.lineage[-1]
            found = paired.splitter(last.slot, last.value, either)(yes, no)
            if either:
                expected = single.either_mask(yes), single.either_mask(no)
                differ += expected != (single.mask(yes), single.mask(no))
            else:
                expected = single.mask(yes), single.mask(no)
            assert found == expected, (yes, no, either)
        assert not either or differ  # her false belief shows in some pair


def shares_checked(kb, belief: BeliefState) -> tuple[int, int]:
    """Every remembered share against the one a fresh prior gives each partition split on
    its item (to the last bit); how many were checked, how many were shared."""
    prior = GoalPrior(belief.model, Matcher(kb, belief.model, "ALICE"),
                      belief.config.prior_smoothing, belief_aware=True)
    checked = shared = 0
    for (slot, value), children in belief._children.items():
        group = belief._group[slot]
        users: dict[int, int] = {}
        for p, yes in children.items():
            if yes < 0:
                continue
            node = belief._nodes[p][group]
            share = belief._shares.get((slot, value), {}).get(node)
            if share is None:  # split before the matcher was last refreshed: forgotten
                continue
            expected = prior.split_ratio(belief._parts[yes], belief._parts[yes + 1], slot)
            assert share == expected, (belief._parts[p], slot, value)
            checked += 1
            users[node] = users.get(node, 0) + 1
        shared += sum(n - 1 for n in users.values())
    return checked, shared


def test_a_share_is_shared_only_by_partitions_that_agree_on_what_it_reads(kb) -> None:
    """A split's share is remembered per group node (partitions that differ only in
    constraints the share does not read): each partition split on an item gets, to the last
    bit, the share its own children's prior masses give."""
    checked, shared = shares_checked(kb, noisy_belief(kb, turns=12, seed=7))
    assert checked > 100 and shared > 0
    # a command split of partitions with one object description and other commands: the
    # book not to be moved, then the book again once merged back
    belief = belief_for(kb, belief_aware=True)
    belief._split_all("type", "Book")
    belief._split_all("task", "MoveTask")
    belief._split_all("task", "BringTask")
    belief._merge_down(2)
    belief._split_all("task", "BringTask")
    assert shares_checked(kb, belief)[0] >= 4


def test_shares_are_forgotten_when_her_beliefs_change() -> None:
    """A share read the matches: once the robot told her where the brown book is (her view
    changed, the matcher refreshed), the book on her bedside table is split anew."""
    kb = flat_world()
    belief = belief_for(kb, belief_aware=True)
    belief._split_all("type", "Book")
    belief._split_all("isOn", "BEDSIDE_TABLE")
    belief._merge_down(1)
    kb.tell("ALICE", {"BROWN_BOOK": [("isOn", "KITCHEN_TABLE"), ("isIn", "KITCHEN")]}, 3,
            "the robot told her")
    belief.prior.matcher.refresh()
    belief._split_all("type", "Book")
    belief._split_all("isOn", "BEDSIDE_TABLE")
    assert shares_checked(kb, belief)[0] >= 2
