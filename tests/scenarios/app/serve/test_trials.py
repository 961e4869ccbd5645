"""Trials with people on the server: the balanced hidden schedule, the false belief set up as
the simulation does, the end question, the log (the ``simulate --log`` record and the trial's
fields) and its append-safety. One played world for the module; each test's trials reset it."""

from __future__ import annotations

import json
from collections import Counter

import pytest
from serve_support import TOKEN
from starlette.testclient import TestClient

from scenarios.app.serve import Service
from scenarios.app.serve.trials import TrialConfig, Trials, assignment, learnt_policies
from scenarios.app.serve.web import make_app
from scenarios.app.trial_logs import append_record
from scenarios.experiment.evaluation import CONFIGS
from scenarios.world.situation import Situation


@pytest.fixture(scope="module")
def served(flat_scenario):
    situation = Situation(flat_scenario)
    situation.play()
    service = Service(situation)
    yield service
    service.close()


@pytest.fixture
def make(served, tmp_path):
    """Trials on the module's world; the world is put back as found afterwards."""
    made: list[Trials] = []

    def build(seed: int = 0, fb_ratio: float = 1.0, log: str = "logs") -> tuple[Trials,
                                                                                 TestClient]:
        trials = Trials(served, TrialConfig(tmp_path / log, seed=seed, fb_ratio=fb_ratio))
        made.append(trials)
        client = TestClient(make_app(served, TOKEN, trials),
                            headers={"Authorization": f"Bearer {TOKEN}"})
        return trials, client

    yield build
    for trials in reversed(made):
        trials.snapshot.restore()
        trials.snapshot.close()


def _play(client: TestClient, texts: list[str], completed: bool = True) -> dict:
    opened = client.post("/api/trials", json={"participant": "P1"}).json()
    for text in texts:
        answer = client.post(f"/api/trials/{opened['id']}/turns", json={"text": text}).json()
        if answer["done"]:
            break
    client.post(f"/api/trials/{opened['id']}/answer", json={"completed": completed})
    return opened


def _records(trials: Trials) -> list[dict]:
    return [json.loads(line) for line in trials.log_path.read_text().splitlines()]


# ---------------------------------------------------------------------- the schedule
@pytest.mark.parametrize("seed", [0, 1, 5])
def test_every_four_trials_give_each_configuration_once_and_the_same_fb_share(seed):
    schedule = [assignment(seed, i) for i in range(40)]
    for block in range(10):
        assert sorted(c for c, _ in schedule[block * 4:block * 4 + 4]) == sorted(CONFIGS)
    fb = Counter(c for c, is_fb in schedule if is_fb)
    assert fb == dict.fromkeys(CONFIGS, 3)  # 30% of each configuration's 10 trials


def test_the_order_is_seeded_random_not_fixed():
    orders = {tuple(assignment(seed, i)[0] for i in range(8)) for seed in range(6)}
    assert len(orders) > 3
    assert [assignment(3, i) for i in range(8)] == [assignment(3, i) for i in range(8)]


# ---------------------------------------------------------------------- one trial
def test_the_false_belief_is_set_up_and_the_card_tells_her_belief(make, served):
    trials, client = make()
    for _ in range(2):  # trials 0 and 1 of seed 0: the event script's swapped brown book
        _play(client, ["bring me the brown book", "yes"])
    opened = client.post("/api/trials", json={}).json()  # trial 2: a belief injected for BOB
    task = trials.current.task
    assert (task.user, task.object, task.origin, task.kind) == ("BOB", "RED_BOOK", "injected",
                                                                "fb")
    kb = served.situation.kb
    believed = {d.property: d.agent_value for d in kb.divergences("BOB")
                if d.subject == "RED_BOOK"}
    assert believed["isOn"] == "KITCHEN_TABLE"  # where the robot sees its namesake
    assert ("isOn", "BEDSIDE_TABLE") in kb.facts_about(None, "RED_BOOK")  # the robot's view
    assert opened["card"] == {"user": "BOB", "request": "Ask the robot to bring you the red book.",
                              "object": "the red book",
                              "where": "You last saw it on the table in the kitchen."}


def test_the_world_is_reset_before_each_trial(make, served):
    trials, client = make()
    _play(client, ["bring me the book on my bedside table", "yes"])  # BA-HDC brings it
    assert _records(trials)[0]["success"] is True
    kb = served.situation.kb
    assert ("isOn", "BEDSIDE_TABLE") not in kb.facts_about(None, "BROWN_BOOK")
    client.post("/api/trials", json={})
    assert ("isOn", "KITCHEN_TABLE") in kb.facts_about(None, "BROWN_BOOK")
    assert {(d.subject, d.agent_value) for d in kb.divergences("ALICE") if d.property == "isOn"
            } == {("BROWN_BOOK", "BEDSIDE_TABLE")}


def test_the_configuration_is_hidden_from_the_page(make):
    _, client = make()
    opened = client.post("/api/trials", json={"participant": "P1"}).json()
    turn = client.post(f"/api/trials/{opened['id']}/turns", json={"text": "hello"}).json()
    status = client.get("/api/trials").json()
    del status["log"]  # the log's path, which names this test's folder
    shown = json.dumps([opened, turn, status]).lower()
    assert not any(name.lower() in shown for name in ("hdc", "learnt", "configuration"))


def test_a_logged_trial_is_a_simulate_log_record_with_the_trials_fields(make):
    trials, client = make()
    _play(client, ["bring me the book on my bedside table", "yes"], completed=False)
    [record] = _records(trials)
    simulate_keys = {"index", "seed", "policy", "profile", "error_rate", "task", "turns",
                     "execution", "success", "length", "reward", "end", "repaired"}
    assert simulate_keys <= set(record)
    assert (record["configuration"], record["policy"], record["participant"]) == (
        "BA-HDC", "ba-hdc", "P1")
    assert (record["answer"], record["perceived_success"], record["success"]) == (
        "no", False, True)  # she answered no; the right command was executed
    assert (record["length"], record["reward"], record["end"]) == (3, 17.0, "executed")
    assert record["task"]["kind"] == "fb" and record["repaired"] is True
    assert [t["system"]["summary_action"] for t in record["turns"]] == [
        "greet", "inform-divergent-belief", "execute"]
    assert [t["user"] and t["user"]["text"] for t in record["turns"]] == [
        "bring me the book on my bedside table", "yes", None]
    assert "d_status" in record["turns"][1]["system"]["state"]
    assert record["execution"]["command"] == ["bring", "BROWN_BOOK", "ALICE"]


def test_answering_before_the_end_is_giving_up(make):
    trials, client = make()
    opened = client.post("/api/trials", json={}).json()
    client.post(f"/api/trials/{opened['id']}/turns", json={"text": "hello"})
    response = client.post(f"/api/trials/{opened['id']}/answer", json={"completed": True})
    assert response.status_code == 200
    [record] = _records(trials)
    assert (record["end"], record["success"], record["perceived_success"]) == (
        "gave-up", False, True)
    assert record["reward"] == -record["length"]


def test_refusals_are_one_line(make, served):
    _, client = make()
    opened = client.post("/api/trials", json={}).json()
    tid = opened["id"]
    bad = client.post(f"/api/trials/{tid}/answer", json={"completed": "yes"})
    assert bad.status_code == 400
    assert bad.json() == {"error": 'answer.completed: expected true or false, got "yes"'}
    assert client.post("/api/trials/t99/turns", json={"text": "hi"}).status_code == 404
    assert client.post("/api/trials", json={"who": 1}).status_code == 400
    anonymous = TestClient(client.app)
    assert anonymous.post("/api/trials", json={}).status_code == 401
    client.post(f"/api/trials/{tid}/turns", json={"text": "bring me the book on my bedside table"})
    done = client.post(f"/api/trials/{tid}/turns", json={"text": "yes"}).json()
    assert done["done"] and done["turn"]["executed"] is not None
    over = client.post(f"/api/trials/{tid}/turns", json={"text": "yes"})
    assert over.status_code == 409
    assert over.json() == {"error": f"trial {tid}: the dialogue is over: answer the end question"}


def test_a_new_trial_abandons_the_one_under_way_and_takes_its_place(make):
    trials, client = make()
    first = client.post("/api/trials", json={}).json()
    second = client.post("/api/trials", json={}).json()
    assert (first["index"], second["index"]) == (0, 0)
    assert client.post(f"/api/trials/{first['id']}/turns", json={"text": "hi"}
                       ).status_code == 404
    assert not trials.log_path.exists()  # nothing logged for the abandoned one


def test_a_restarted_server_goes_on_with_the_schedule(make):
    trials, client = make(seed=4)
    _play(client, ["hello"])
    again, client = make(seed=4)
    assert client.get("/api/trials").json()["logged"] == 1
    assert client.post("/api/trials", json={}).json()["index"] == 1
    assert again.current.configuration == assignment(4, 1, fb_ratio=1.0)[0]
    with pytest.raises(Exception, match="--seed 4"):
        make(seed=5)


def test_a_torn_last_line_is_cut_off_and_earlier_lines_are_kept(tmp_path):
    log = tmp_path / "trials.jsonl"
    append_record(log, {"index": 0})
    append_record(log, {"index": 1})
    intact = log.read_bytes()
    with log.open("ab") as torn:  # a crash in the middle of a write
        torn.write(b'{"index": 2, "tur')
    append_record(log, {"index": 2})
    assert log.read_bytes() == intact + b'{"index": 2}\n'


def test_learnt_policies_come_from_the_files_without_training(tmp_path, monkeypatch):
    from his.learnt import LearntPolicy
    from scenarios.experiment import training

    files = {"learnt": str(LearntPolicy(False).save(tmp_path / "a.npz")),
             "ba-learnt": str(LearntPolicy(True).save(tmp_path / "b.npz"))}
    monkeypatch.setattr(training, "train", lambda *a, **k: pytest.fail("trained"))
    policies = learnt_policies("flat", files)
    assert {c: p().belief_aware for c, p in policies.items()} == {"LEARNT": False,
                                                                  "BA-LEARNT": True}
