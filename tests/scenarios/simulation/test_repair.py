"""Belief repair: after every dialogue, whether the user's belief about the task object agrees
with the robot's, and the optional reward bonus for a repaired false belief."""

from __future__ import annotations

from dataclasses import replace

import pytest

from scenarios.simulation.metrics import Outcome, RewardConfig, summarise
from scenarios.simulation.runner import DialogueRunner, RunnerSpec, SimulationConfig, run_simulation
from scenarios.simulation.tasks import belief_agrees


def _run(policy: str, dialogues: int = 40, **config) -> list[Outcome]:
    return run_simulation("flat", policy, dialogues, seed=1, progress=False,
                          config=SimulationConfig(**config) if config else None).outcomes


@pytest.fixture(scope="module")
def ba_hdc() -> list[Outcome]:
    return _run("ba-hdc")


def test_classic_tasks_never_end_with_a_false_belief(ba_hdc):
    classic = [o for o in ba_hdc if o.kind == "classic"]
    assert classic and all(o.repaired is True for o in classic)


def _ended(execute: bool, dialogues: int = 40):
    """(outcome, whether her belief about the task object diverges once the run is over)."""
    runner = DialogueRunner(RunnerSpec("flat", "ba-hdc", SimulationConfig(execute=execute), 1,
                                       log=True))
    for index in range(dialogues):
        try:
            outcome, record = runner._run(index)
            task = record["task"]
            yield outcome, any(d.subject == task["object"]
                               for d in runner.kb.divergences(task["user"]))
        finally:
            runner.snapshot.restore()


def test_repair_is_what_her_graph_says_when_the_dialogue_ends():
    ended = list(_ended(execute=False))
    assert all(o.repaired == (not divergent) for o, divergent in ended)
    assert {o.repaired for o, _ in ended if o.kind == "fb"} == {True, False}


def test_repair_is_measured_before_the_command_is_carried_out():
    # bringing her the object lets her see where it is: that is perception, not the dialogue
    seen_afterwards = [o for o, divergent in _ended(execute=True)
                       if o.kind == "fb" and not o.repaired and not divergent]
    assert seen_afterwards


def test_the_oracle_seldom_repairs_and_ba_hdc_does(ba_hdc):
    # the oracle knows the goal and mostly brings it at once, without telling her where it is
    oracle = summarise(_run("oracle"))["fb"].belief_repair
    ours = summarise(ba_hdc)["fb"].belief_repair
    assert oracle.mean < 0.2 < ours.mean
    assert ours.lo < ours.mean < ours.hi


def test_the_bonus_is_paid_exactly_on_repaired_fb_dialogues(ba_hdc):
    bonus = _run("ba-hdc", reward=RewardConfig(repair_bonus=5))
    assert [replace(o, reward=0.0) for o in bonus] == [replace(o, reward=0.0) for o in ba_hdc]
    paid = [b.reward - o.reward for b, o in zip(bonus, ba_hdc, strict=True)]
    assert paid == [5.0 if o.kind == "fb" and o.repaired else 0.0 for o in ba_hdc]
    assert 5.0 in paid


def test_the_default_reward_has_no_bonus():
    assert RewardConfig().reward(4, True, repaired=True) == 16.0
    with pytest.raises(ValueError, match="repair_bonus"):
        RewardConfig(repair_bonus=float("nan"))


def test_simulate_json_reports_repair_with_ci(ba_hdc):
    result = run_simulation("flat", "ba-hdc", 40, seed=1, progress=False)
    document = result.as_json()
    fb = document["by_task"]["fb"]
    lo, hi = fb["ci"]["belief_repair"]
    assert lo <= fb["belief_repair"] <= hi
    repaired = [o.repaired for o in ba_hdc if o.kind == "fb"]
    assert fb["belief_repair"] == round(sum(repaired) / len(repaired), 4)
    assert document["belief_repair"] == round(sum(o.repaired for o in ba_hdc) / 40, 4)


def test_belief_agrees_follows_the_kb():
    runner = DialogueRunner(RunnerSpec("flat", "hdc", SimulationConfig(), 0))
    divergent = runner.kb.divergences("ALICE")
    assert divergent  # the flat's swapped book
    from scenarios.simulation.tasks import Task

    assert not belief_agrees(runner.kb, Task("t", "ALICE", "bring", divergent[0].subject))
    assert belief_agrees(runner.kb, Task("t", "BOB", "bring", divergent[0].subject))
