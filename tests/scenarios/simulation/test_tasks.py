"""Task sampling: classic tasks, false-belief tasks from divergences and by injection."""

from __future__ import annotations

import pytest
from sim_world import played_flat, rng

from scenarios.simulation.tasks import (
    Task,
    TaskConfig,
    TaskError,
    TaskSampler,
    classify,
    is_fb_index,
    prepare,
    scenario_tasks,
    task_counts,
)
from scenarios.world.snapshot import WorldSnapshot


@pytest.fixture(scope="module")
def world():
    situation = played_flat()
    return situation, TaskSampler(situation), WorldSnapshot(situation)


def test_exact_fb_ratio():
    for ratio in (0.0, 0.3, 0.5, 1.0):
        assert sum(is_fb_index(i, ratio) for i in range(100)) == round(100 * ratio)


def test_pools_come_from_the_world(world):
    situation, sampler, _ = world
    assert ("ALICE", "BROWN_BOOK") in sampler.pools.divergence
    assert ("ALICE", "BROWN_BOOK") not in sampler.pools.classic
    known = situation.kb.known_subjects("BOB")
    assert all(obj in known for user, obj in sampler.pools.classic if user == "BOB")
    assert sampler.pools.injectable


def test_sampled_tasks_are_what_they_claim_at_dialogue_start(world):
    situation, sampler, snapshot = world
    generator = rng(1)
    origins = set()
    for i in range(40):
        task = sampler.sample(generator, fb=is_fb_index(i, 0.5))
        observed = prepare(situation, task)
        assert observed.kind == task.kind, task
        origins.add(task.origin)
        if task.action == "move":
            assert task.to in sampler.places
            assert ("isOn", task.to) not in situation.kb.facts_about(None, task.object)
        snapshot.restore()
    assert {"classic", "divergence", "injected"} <= origins


def test_an_injected_false_belief_diverges_and_is_reset(world):
    situation, sampler, snapshot = world
    generator = rng(2)
    task = next(t for t in (sampler.sample(generator, fb=True) for _ in range(50))
                if t.origin == "injected")
    before = situation.kb.facts_about(task.user, task.object)
    assert prepare(situation, task).kind == "fb"
    assert situation.kb.facts_about(task.user, task.object) != before
    snapshot.restore()
    assert situation.kb.facts_about(task.user, task.object) == before
    assert classify(situation.kb, task).kind == "classic"


def test_same_seed_same_tasks(world):
    _, sampler, _ = world
    first = sampler.tasks(rng(3), 30)
    assert first == sampler.tasks(rng(3), 30)
    assert first != sampler.tasks(rng(4), 30)
    assert task_counts(first) == {"classic": 21, "fb": 9}


def test_scenario_tasks_and_round_trip(world):
    situation, _, _ = world
    tasks = scenario_tasks(situation)
    assert [t.id for t in tasks][:1] == ["fetch-brown-book"]
    assert classify(situation.kb, tasks[0]).kind == "fb"
    for task in tasks:
        assert Task.from_dict(task.as_dict()) == task


def test_bad_configs(world):
    situation, _, _ = world
    with pytest.raises(TaskError, match="fb_ratio"):
        TaskConfig(fb_ratio=1.5)
    with pytest.raises(TaskError, match="CAROL"):
        TaskSampler(situation, TaskConfig(users=("CAROL",)))
    with pytest.raises(TaskError, match="destination"):
        Task("t", "ALICE", "move", "BROWN_BOOK")
