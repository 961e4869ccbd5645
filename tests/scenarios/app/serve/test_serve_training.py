"""A learnt session without a policy file trains its policy outside the service's lock: the
other requests are answered meanwhile, and the policy is trained once."""

from __future__ import annotations

import threading

from his import make_policy


def test_a_divergence_read_is_answered_while_a_learnt_session_trains(service, monkeypatch):
    from scenarios.experiment import training

    started, finish = threading.Event(), threading.Event()
    trained: list[str] = []

    def slow_training(scenario, name, policy_file=None, **options):
        trained.append(name)
        started.set()
        assert finish.wait(30), "the test never let the training finish"
        return lambda: make_policy("hdc")  # stands for the trained policy

    monkeypatch.setattr(training, "policy_factory", slow_training)
    opened: list[dict] = []
    opener = threading.Thread(target=lambda: opened.append(
        service.open_dialogue({"user": "ALICE", "policy": "learnt"})))
    opener.start()
    try:
        assert started.wait(30)
        answers: list[list] = []
        reader = threading.Thread(target=lambda: answers.append(service.divergence("ALICE")))
        reader.start()
        reader.join(10)
        assert answers and {d["subject"] for d in answers[0]} == {"BROWN_BOOK"}, \
            "the read waited for the training"
    finally:
        finish.set()
        opener.join(30)
    assert opened and opened[0]["turn"]["summary_action"] == "greet"
    service.open_dialogue({"user": "BOB", "policy": "learnt"})
    assert trained == ["learnt"]  # the second session reuses the trained policy
