"""LearntPolicy: Bonus-Greedy over admissible actions, online SARSA, greedy at test time."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from his.errors import PolicyError, UnknownNameError
from his.ktd import KTDSarsa
from his.learning_config import KTDConfig
from his.learnt import LEARNT_POLICIES, LearntPolicy, make_learnt_policy
from his.policy import Policy
from his.summary import SUMMARY_ACTIONS, SummaryState

S0 = SummaryState(0.4, 0.3, "inform", "unique", "informed", turn=1)
S1 = SummaryState(0.95, 0.02, "affirm", "unique", "grounded", turn=2)
TOY_ACTIONS = ("request", "confirm", "execute", "bye")


def toy_step(state: SummaryState, action: str) -> tuple[SummaryState | None, float]:
    """A two-state dialogue: confirm grounds the object, execute succeeds only when grounded."""
    if action == "execute":
        return None, (19.0 if state is S1 else -1.0)
    if action == "bye":
        return None, -1.0
    if action == "confirm":
        return S1, -1.0
    return S0, -1.0


def run_toy_dialogue(policy: LearntPolicy, cap: int = 8) -> list[str]:
    policy.begin_dialogue()
    state: SummaryState | None = S0
    actions = []
    for turn in range(cap):
        assert state is not None
        action = policy.act(state, TOY_ACTIONS)
        actions.append(action)
        state, reward = toy_step(state, action)
        policy.observe(reward, done=state is None or turn == cap - 1)
        if state is None:
            break
    return actions


def random_state(rng: np.random.Generator) -> SummaryState:
    b_top = float(rng.random())
    return SummaryState(
        b_top, float(rng.random() * (1.0 - b_top)),
        str(rng.choice(["none", "inform", "affirm", "negate", "null"])),
        str(rng.choice(["none", "unique", "non-unique"])),
        str(rng.choice(["none", "informed", "grounded", "requested"])),
        str(rng.choice(["none", "consistent", "divergent"])),
        turn=int(rng.integers(20)),
    )


def test_is_a_policy_with_the_registry_names() -> None:
    learnt, aware = make_learnt_policy("learnt"), make_learnt_policy("BA-Learnt")
    assert isinstance(learnt, Policy)
    assert (learnt.name, learnt.belief_aware) == ("learnt", False)
    assert (aware.name, aware.belief_aware) == ("ba-learnt", True)
    assert set(LEARNT_POLICIES) == {"learnt", "ba-learnt"}
    with pytest.raises(UnknownNameError, match="did you mean learnt"):
        make_learnt_policy("lernt")


@pytest.mark.parametrize("training", [True, False])
def test_only_admissible_actions_are_chosen(training: bool) -> None:
    rng = np.random.default_rng(0)
    policy = LearntPolicy(rng=np.random.default_rng(1), training=training)
    for _ in range(300):
        size = int(rng.integers(1, len(SUMMARY_ACTIONS) + 1))
        admissible = tuple(rng.choice(SUMMARY_ACTIONS, size=size, replace=False))
        assert policy.act(random_state(rng), admissible) in admissible
        policy.observe(-1.0, done=bool(rng.random() < 0.2))


def test_a_valuable_inadmissible_action_is_never_chosen() -> None:
    policy = LearntPolicy(rng=np.random.default_rng(0))
    for _ in range(30):  # execute is worth +20 here...
        policy.act(S1, ("execute",))
        policy.observe(20.0, done=True)
    policy.training = False
    for _ in range(10):  # ...but not admissible now
        assert policy.act(S1, ("confirm", "bye")) in ("confirm", "bye")


def test_untried_actions_are_explored_first() -> None:
    policy = LearntPolicy(rng=np.random.default_rng(0))
    tried = []
    for _ in range(len(SUMMARY_ACTIONS)):
        tried.append(policy.act(S0, SUMMARY_ACTIONS))
        policy.observe(-1.0, done=True)
    assert sorted(tried) == sorted(SUMMARY_ACTIONS)


def test_greedy_at_test_time_and_frozen() -> None:
    policy = LearntPolicy(rng=np.random.default_rng(0))
    for _ in range(50):  # "confirm" is known to be worth 1; "offer" was never tried
        policy.act(S0, ("confirm",))
        policy.observe(1.0, done=True)
    assert policy.act(S0, ("confirm", "offer")) == "offer"  # the bonus of the unknown
    policy.end_dialogue()
    policy.training = False
    mean = np.array(policy.ktd.mean)
    updates = policy.ktd.stats.updates
    for _ in range(5):
        assert policy.act(S0, ("confirm", "offer")) == "confirm"  # greedy on Q̄
        policy.observe(-100.0, done=True)
    np.testing.assert_array_equal(policy.ktd.mean, mean)
    assert policy.ktd.stats.updates == updates


def test_learns_to_confirm_then_execute_online() -> None:
    policy = LearntPolicy(rng=np.random.default_rng(3))
    for _ in range(60):
        run_toy_dialogue(policy)
    policy.training = False
    assert run_toy_dialogue(policy) == ["confirm", "execute"]
    assert policy.stats["dialogues"] == 60
    q, _, _ = policy.scores(S1, ("execute",))
    assert q[0] == pytest.approx(19.0, abs=1.0)


def test_sarsa_transitions_are_the_ktd_observations() -> None:
    config = KTDConfig(gamma=0.9)
    policy = LearntPolicy(config=config, rng=np.random.default_rng(0))
    reference = KTDSarsa(policy.features.dimension, config)
    a0 = policy.act(S0, ("confirm",))
    policy.observe(-0.5)
    policy.observe(-0.5)  # rewards of one turn add up
    a1 = policy.act(S1, ("execute",))
    policy.observe(19.0, done=True)
    phi0, phi1 = policy.features.features(S0, a0), policy.features.features(S1, a1)
    reference.update(phi0, -1.0, phi1)
    reference.update(phi1, 19.0)
    np.testing.assert_allclose(policy.ktd.mean, reference.mean, rtol=1e-12)
    np.testing.assert_allclose(policy.ktd.covariance, reference.covariance, rtol=1e-12)


def test_begin_dialogue_ends_an_open_one_as_terminal() -> None:
    policy = LearntPolicy(rng=np.random.default_rng(0))
    policy.act(S0, ("confirm",))
    policy.observe(-1.0)
    policy.begin_dialogue()
    assert policy.stats == {"dialogues": 1, "updates": 1, "repairs": 0}
    policy.observe(5.0)  # before any action of the new dialogue: nothing to credit
    policy.end_dialogue()
    policy.begin_dialogue()
    policy.begin_dialogue()  # a dialogue without actions is no dialogue learnt from
    assert policy.stats == {"dialogues": 1, "updates": 1, "repairs": 0}


def test_deterministic_with_a_seed() -> None:
    def run(seed: int) -> tuple[list[list[str]], np.ndarray]:
        policy = LearntPolicy(rng=np.random.default_rng(seed))
        return [run_toy_dialogue(policy) for _ in range(20)], np.array(policy.ktd.mean)

    (first, mean1), (second, mean2) = run(5), run(5)
    assert first == second
    np.testing.assert_array_equal(mean1, mean2)


def test_ties_are_broken_by_the_generator() -> None:
    # Never-tried actions tie exactly; different seeds pick different ones.
    picks = {LearntPolicy(rng=np.random.default_rng(s)).act(S0, SUMMARY_ACTIONS)
             for s in range(20)}
    assert len(picks) > 1


def test_misuse_raises_policy_errors() -> None:
    policy = LearntPolicy()
    with pytest.raises(PolicyError, match="finite"):
        policy.observe(float("inf"))
    with pytest.raises(PolicyError, match="Generator"):
        LearntPolicy(rng=np.random.RandomState(0))  # type: ignore[arg-type]
    with pytest.raises(PolicyError, match="not admissible|unknown summary action"):
        policy.act(S0, ("dance",))


def test_learns_inside_the_dialogue_manager_and_runs_on_another_scenario(tmp_path: Path) -> None:
    from dialogue_world import flat_world, kitchen_world

    from his import DialogueConfig, DialogueManager

    kb = flat_world()
    policy = LearntPolicy(belief_aware=True, rng=np.random.default_rng(0))
    manager = DialogueManager(kb, kb.domain, "ALICE", policy, DialogueConfig(belief_aware=True))
    script = ["bring me the book on my bedside table", "ok, bring it to me", "yes", "yes"]
    for _ in range(5):
        policy.begin_dialogue()
        manager.start()
        policy.observe(-1.0)
        for utterance in script:
            if manager.done:
                break
            turn = manager.respond(utterance)
            success = turn.executed is not None and turn.executed.object == "BROWN_BOOK"
            policy.observe(-1.0 + 20.0 * success, done=manager.done)
        policy.end_dialogue()
    assert policy.stats["dialogues"] == 5 and policy.stats["updates"] >= 10

    path = policy.save(tmp_path / "flat.npz")
    kitchen = kitchen_world()
    loaded = LearntPolicy.load(path, rng=np.random.default_rng(0))
    other = DialogueManager(kitchen, kitchen.domain, "ALICE", loaded,
                            DialogueConfig(belief_aware=True))
    assert other.start().summary_action == "greet"
    turn = other.respond("bring me the glass cup")
    assert turn.summary_action in SUMMARY_ACTIONS
