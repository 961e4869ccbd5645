"""Simulated dialogues end to end: reproducibility, workers, logs and replay, the findings."""

from __future__ import annotations

import gc
import json
import os
from dataclasses import replace

import pytest

from scenarios.simulation.metrics import (
    RewardConfig,
    confidence_interval,
    study_table,
    wilson_interval,
)
from scenarios.simulation.runner import (
    SimulationConfig,
    SimulationError,
    read_log,
    replay,
    run_simulation,
)


def run(policy="hdc", dialogues=12, scenario="flat", **kwargs):
    kwargs.setdefault("seed", 5)
    kwargs.setdefault("progress", False)
    return run_simulation(scenario, policy, dialogues, **kwargs)


@pytest.fixture(scope="module")
def logged(tmp_path_factory):
    path = tmp_path_factory.mktemp("logs") / "hdc.jsonl"
    return run(log_path=path), path


def test_the_json_has_the_interface_shape(logged):
    result, _ = logged
    document = result.as_json()
    assert list(document) == ["policy", "dialogues", "avg_reward", "avg_length",
                              "success_rate", "by_task", "belief_repair"]
    assert document["policy"] == "hdc" and document["dialogues"] == 12
    assert set(document["by_task"]) == {"classic", "fb"}
    assert document["by_task"]["fb"]["dialogues"] + document["by_task"]["classic"][
        "dialogues"] == 12
    assert {"avg_reward", "avg_length", "success_rate", "ci"} <= set(document["by_task"]["fb"])
    json.dumps(result.as_json(extended=True))


def test_reward_is_counted_as_documented(logged):
    result, _ = logged
    for outcome in result.outcomes:
        assert outcome.reward == 20 * outcome.success - outcome.length
    assert RewardConfig(uncharged_turns=2).reward(5, True) == 17


def test_same_seed_same_numbers_different_seed_different_dialogues(logged):
    result, path = logged
    assert run().outcomes == result.outcomes
    other = run(seed=6)
    assert [o.task for o in other.outcomes] != [o.task for o in result.outcomes]


def test_worker_count_does_not_change_the_numbers(logged):
    result, _ = logged
    assert run(workers=2).outcomes == result.outcomes


def test_logs_hold_every_turn_and_replay(logged):
    result, path = logged
    records = list(read_log(path))
    assert [r["index"] for r in records] == list(range(12))
    first = records[0]
    assert first["turns"][0]["system"]["summary_action"] == "greet"
    assert {"act", "text", "nbest"} <= set(first["turns"][0]["user"])
    assert {"b_top", "p_status", "d_status"} <= set(first["turns"][0]["system"]["state"])
    assert [r["length"] for r in records] == [o.length for o in result.outcomes]
    replays = replay(path, "flat")
    assert len(replays) == 12 and all(r.matches for r in replays)


def test_users_can_speak_through_the_parser():
    config = SimulationConfig(text=True)
    result = run("ba-hdc", dialogues=6, error_rate=0.0, config=config)
    assert result.metrics["all"].success_rate.mean >= 0.5


def test_belief_awareness_helps_on_false_belief_tasks():
    hdc = run("hdc", dialogues=24, fb_ratio=1.0, error_rate=0.0, seed=11)
    aware = run("ba-hdc", dialogues=24, fb_ratio=1.0, error_rate=0.0, seed=11)
    assert all(o.kind == "fb" for o in hdc.outcomes + aware.outcomes)
    assert aware.metrics["fb"].length.mean < hdc.metrics["fb"].length.mean
    assert aware.metrics["fb"].success_rate.mean >= hdc.metrics["fb"].success_rate.mean
    assert aware.metrics["fb"].avg_reward.mean > hdc.metrics["fb"].avg_reward.mean


@pytest.mark.parametrize("error_rate", [0.0, 0.3])
def test_belief_awareness_costs_nothing_on_classic_tasks(error_rate):
    # On a classic task her graph agrees with the robot's, so the d-status is never divergent
    # and BA-HDC's extra rule never fires: the very same dialogues as HDC, even when the channel
    # garbles what she says.
    hdc, aware = (run(p, dialogues=24, fb_ratio=0.0, error_rate=error_rate, seed=11)
                  for p in ("hdc", "ba-hdc"))
    assert all(o.kind == "classic" for o in hdc.outcomes)
    assert hdc.outcomes == aware.outcomes


def test_the_bounds():
    hdc = run("hdc", dialogues=18, seed=11)
    oracle = run("oracle", dialogues=18, seed=11)
    chance = run("random", dialogues=18, seed=11)
    assert oracle.metrics["all"].avg_reward.mean > hdc.metrics["all"].avg_reward.mean
    assert chance.metrics["all"].avg_reward.mean < hdc.metrics["all"].avg_reward.mean
    assert run("random", dialogues=18, seed=11).outcomes == chance.outcomes


def test_confidence_intervals():
    estimate = confidence_interval([0.0, 1.0] * 50)
    assert estimate.mean == 0.5 and 0.39 < estimate.lo < 0.41 and 0.59 < estimate.hi < 0.61
    boot = confidence_interval([0.0, 1.0] * 50, method="bootstrap")
    assert abs(boot.lo - estimate.lo) < 0.03
    assert confidence_interval([3.0]).as_list() == [3.0, 3.0, 3.0]
    perfect = wilson_interval(10, 10)
    assert perfect.hi == 1.0 and 0.6 < perfect.lo < 0.75


UNSEEN = """
name: kitchen-unseen
ontology: kitchen
rooms:
  - {id: KITCHEN, min: [0, 0], max: [6, 5], height: 2.5}
  - {id: PANTRY, type: KitchenRoom, min: [6, 0], max: [9, 5], height: 2.5}
doors:
  - {between: [KITCHEN, PANTRY], at: [6, 0.6], width: 0.9}
furniture:
  - {id: TABLE, type: DiningTable, room: KITCHEN, position: [2, 4], shape: {box: [1.2, 0.8, 0.75]}}
  - {id: COUNTER, type: Counter, room: KITCHEN, position: [5, 4.5], shape: {box: [1.5, 0.6, 0.9]}}
  - {id: SHELF_TOP, type: Counter, room: PANTRY, position: [8, 4.5], shape: {box: [1, 0.5, 1]}}
  - {id: CUPBOARD, type: Cupboard, room: PANTRY, position: [8.5, 1.5],
     shape: {box: [0.8, 0.5, 1.0]}, container: {open: false}}
objects:
  - {id: CUP_1, type: Cup, colour: blue, material: ceramic, on: TABLE, offset: [-0.3, 0]}
  - {id: CUP_2, type: Cup, colour: white, material: glass, on: COUNTER}
  - {id: BOWL_1, type: Bowl, colour: green, on: TABLE, offset: [0.3, 0]}
  - {id: PLATE_1, type: Plate, colour: white, on: SHELF_TOP}
agents:
  robot: {id: ROBOT, position: [3, 1], yaw_deg: 90}
  humans:
    - {id: CAROL, position: [1, 2], yaw_deg: 45}
events:
  - {look: CAROL, at: TABLE}
  - {move: CAROL, to: PANTRY, yaw_deg: 0}
  - {swap: [CUP_1, CUP_2], by: ROBOT}
  - {move: CAROL, to: [4, 1], yaw_deg: -90}
beliefs:
  CAROL: {PLATE_1: {isOn: COUNTER}}
"""


def test_an_unseen_scenario_runs_unchanged(tmp_path):
    path = tmp_path / "kitchen.yaml"
    path.write_text(UNSEEN, encoding="utf-8")
    results = {p: run(p, dialogues=8, scenario=path) for p in ("hdc", "ba-hdc")}
    for result in results.values():
        assert result.dialogues == 8 and result.metrics["fb"].dialogues > 0
    assert "BA-HDC" in study_table({p.upper(): r.metrics for p, r in results.items()})


def test_bad_parameters():
    with pytest.raises(SimulationError, match="dialogues"):
        run(dialogues=0)
    with pytest.raises(SimulationError, match="error-rate"):
        run(error_rate=1.5)
    with pytest.raises(KeyError, match="did you mean"):
        run("ba-hdcc", dialogues=1)
    assert replace(SimulationConfig(), fb_ratio=0.5).fb_ratio == 0.5


def _resident_mb() -> float:
    with open("/proc/self/statm", encoding="ascii") as statm:
        return int(statm.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


def test_a_run_in_this_process_gives_its_world_back_to_the_collector():
    frozen = gc.get_freeze_count()
    run(dialogues=2)
    assert gc.get_freeze_count() == frozen


@pytest.mark.skipif(not os.path.exists("/proc/self/statm"), reason="needs Linux's /proc")
def test_memory_stays_flat_over_many_runs_in_one_process():
    # A runner that froze its world out of the collector for good kept ~1.6 MB per run.
    rss = []
    for _ in range(10):
        run(dialogues=1)
        gc.collect()
        rss.append(_resident_mb())
    assert rss[-1] - rss[1] < 4.0, rss


def test_the_provenance_after_300_dialogues_is_what_it_was_after_the_first():
    """The world reset rewinds the provenance graph: a long run neither grows the dataset nor
    answers `provenance` with every past dialogue's records."""
    from scenarios.simulation.runner import DialogueRunner, RunnerSpec

    # logged: the commands are carried out, and what people perceive of them is recorded too
    runner = DialogueRunner(RunnerSpec("flat", "oracle", SimulationConfig(fb_ratio=1.0), 3,
                                       log=True))
    kb = runner.kb
    before = len(kb.quads())
    runner.run(0)
    first = {(h, s): kb.provenance(h, s) for h in kb.humans for s in ("BROWN_BOOK", "RED_BOOK")}
    assert len(kb.quads()) == before
    for index in range(1, 300):
        runner.run(index)
    assert {(h, s): kb.provenance(h, s) for h, s in first} == first
    assert len(kb.quads()) == before


def test_compacting_the_store_changes_no_number(monkeypatch):
    """Long runs compact the in-memory store now and then (`kb.KnowledgeBase.rewind_provenance`):
    here at every reset, and every dialogue still comes out the same."""
    import kb.knowledge_base

    normal = run(dialogues=12, workers=1)
    monkeypatch.setattr(kb.knowledge_base, "_COMPACT_AFTER", -1)
    compacted = run(dialogues=12, workers=1)
    assert compacted.outcomes == normal.outcomes


def test_commands_are_carried_out_only_for_the_log_and_change_no_outcome(monkeypatch):
    """An unlogged run does not carry the robot's commands out (the reset would undo them and
    no outcome reads them); a logged one does, and the dialogues after each are the same."""
    from scenarios.simulation import runner as module
    from scenarios.simulation.runner import DialogueRunner, RunnerSpec

    executed: list[object] = []
    real = module.execute
    monkeypatch.setattr(module, "execute",
                        lambda *args, **kwargs: executed.append(args[1]) or real(*args, **kwargs))
    spec = RunnerSpec("flat", "ba-hdc", SimulationConfig(fb_ratio=0.5), 4)
    plain = DialogueRunner(spec)
    outcomes = [plain.run(i)[0] for i in range(16)]
    assert executed == []
    logged = DialogueRunner(replace(spec, log=True))
    records = [logged.run(i) for i in range(16)]
    carried_out = [r["execution"] for _, r in records if r["execution"] is not None]
    assert len(executed) == len(carried_out) > 4
    assert any(e.get("perceived") for e in carried_out)  # someone saw the world change
    assert [o for o, _ in records] == outcomes
