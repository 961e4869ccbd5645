"""The error channel: N-best lists with confusions, normalised confidences, gesture noise."""

from __future__ import annotations

import math

import pytest
from sim_world import Language, played_flat, rng

from his.acts import DialogueAct, Item
from scenarios.simulation.channel import Channel, ChannelConfig, ChannelError
from scenarios.simulation.user import UserTurn

ACTS = [
    "inform(task=BringTask,type=Book,isOn=BEDSIDE_TABLE)",
    "inform(task=MoveTask,to=SHELF,type=Mug,hasColor=blue)",
    "negate(hasColor=brown)",
    "affirm()",
    "negate()",
    "affirm(task=BringTask)",
    "bye()",
]


@pytest.fixture(scope="module")
def world():
    situation = played_flat()
    return situation, Language(situation)


def channel(world, **config) -> Channel:
    situation, language = world
    return Channel(language.model, situation.kb, ChannelConfig(**config))


@pytest.mark.parametrize("text", ACTS)
def test_no_errors_gives_the_true_act(world, text):
    act = DialogueAct.parse(text)
    observed = channel(world, error_rate=0.0).observe(UserTurn(act), rng(1))
    assert len(observed.nbest) == 1
    assert observed.nbest.best == act and observed.nbest[0].confidence == 1.0
    assert observed.true_act == act


@pytest.mark.parametrize("error_rate", [0.15, 0.3, 0.6, 1.0])
def test_nbest_is_normalised_short_and_distinct(world, error_rate):
    noisy = channel(world, error_rate=error_rate)
    generator = rng(2)
    for _ in range(200):
        act = DialogueAct.parse(ACTS[int(generator.integers(len(ACTS)))])
        nbest = noisy.observe(UserTurn(act), generator).nbest
        assert 1 <= len(nbest) <= 5
        assert math.isclose(sum(h.confidence for h in nbest), 1.0)
        assert len({h.act for h in nbest}) == len(nbest)
        assert [h.confidence for h in nbest] == sorted((h.confidence for h in nbest), reverse=True)


def test_semantic_error_rate_is_the_rate_of_wrong_top_hypotheses(world):
    noisy = channel(world, error_rate=0.3)
    generator = rng(3)
    act = DialogueAct.parse(ACTS[0])
    wrong = sum(noisy.observe(UserTurn(act), generator).nbest.best != act for _ in range(3000))
    assert 0.26 < wrong / 3000 < 0.34


def test_confusions_stay_within_the_task_model(world):
    _, language = world
    noisy = channel(world, error_rate=1.0)
    generator = rng(4)
    act = DialogueAct.parse(ACTS[0])
    for _ in range(300):
        other = noisy.confuse(act, generator)
        assert other is not None and other != act
        for item in other.items:
            assert language.model.accepts(item.slot, item.value)


def test_same_seed_same_lists(world):
    act = DialogueAct.parse(ACTS[1])
    lists = [[str(channel(world, error_rate=0.3).observe(UserTurn(act), g).nbest)
              for _ in range(20)] for g in (rng(5), rng(5))]
    assert lists[0] == lists[1]
    other = [str(channel(world, error_rate=0.3).observe(UserTurn(act), rng(6)).nbest)
             for _ in range(20)]
    assert other != lists[0]


def test_pointing_noise_picks_a_neighbour():
    situation = played_flat()
    kb = situation.kb
    facts = kb.facts_about(None, "BLUE_BOTTLE")
    kb.update_robot({"BLUE_BOTTLE": [*facts, ("isNextTo", "BLUE_BOOK")]})
    noisy = channel((situation, Language(situation)), error_rate=0.0, pointing_error_rate=1.0)
    generator = rng(7)
    assert {noisy.point("BLUE_BOTTLE", generator) for _ in range(10)} == {"BLUE_BOOK"}
    assert noisy.point("SHELF", generator) == "SHELF"  # nothing next to it: the target
    exact = channel((situation, Language(situation)), error_rate=0.0)
    assert exact.point("BLUE_BOTTLE", generator) == "BLUE_BOTTLE"


def test_the_gesture_is_fused_into_the_hypotheses(world):
    situation, _ = world
    turn = UserTurn(DialogueAct.parse("inform(task=BringTask,type=Bottle)"), "BLUE_BOTTLE",
                    "object")
    clean = channel(world, error_rate=0.0).observe(turn, rng(8))
    assert clean.nbest.best == turn.meant
    assert Item("object", "BLUE_BOTTLE") in clean.nbest.best.items
    noisy = channel(world, error_rate=0.3).observe(turn, rng(8))
    assert all(h.act.value("object") is not None for h in noisy.nbest)


def test_bad_config():
    with pytest.raises(ChannelError, match="max_nbest"):
        ChannelConfig(max_nbest=7)
    with pytest.raises(ChannelError, match="error_rate"):
        ChannelConfig(error_rate=-0.1)


def test_the_confusion_kind_is_the_draw_of_numpy_choice(world, monkeypatch):
    """The channel draws the kind of a confusion by bisecting choice's cumulative
    distribution: the same kind as ``Generator.choice(3, p=...)`` and the same stream after it,
    so a run's numbers do not depend on which of the two draws."""
    import numpy as np

    weights = (1.0, 3.0, 2.5)  # no exact binary fractions: the cumulative sums round
    noisy = channel(world, error_rate=0.5, confusion_weights=weights)
    kinds: list[int] = []
    monkeypatch.setattr(noisy, "apply_confusion", lambda act, kind, generator: kinds.append(kind))
    w = np.array(weights, dtype=float)
    p = w / w.sum()
    act = DialogueAct.parse(ACTS[0])
    for seed in range(3000):
        drawn, expected = np.random.default_rng(seed), np.random.default_rng(seed)
        noisy.confuse(act, drawn)
        assert kinds[-1] == int(expected.choice(3, p=p))
        assert drawn.random() == expected.random()
