"""Online training: the protocol's schedule, determinism, policy files across scenarios."""

from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np
import pytest

from his.learnt import LearntPolicy
from his.policy import make_policy
from his.policy_file import IncompatiblePolicyError, PolicyFileError
from his.summary import SUMMARY_ACTIONS, SUMMARY_SIGNATURE
from scenarios.experiment.gym_env import DialogueEnv, DialogueEnvConfig, SimulatedWorld, play
from scenarios.experiment.training import (
    FBSchedule,
    FrozenPolicy,
    TrainingError,
    experiment_ktd_config,
    greedy_copy,
    moving_average,
    policy_factory,
    train,
)
from scenarios.simulation.runner import run_simulation

# A second scenario of the flat ontology: another layout, other objects, other people, and a
# false belief of its own (DAN saw the mug on the desk-side table before it was moved).
STUDIO = """
name: studio
ontology: flat
rooms:
  - {id: STUDIO, type: LivingRoom, min: [0, 0], max: [6, 5], height: 2.5}
  - {id: NOOK, type: Bedroom, min: [6, 0], max: [9, 5], height: 2.5}
doors:
  - {between: [STUDIO, NOOK], at: [6, 0.7], width: 0.9}
furniture:
  - {id: DESK, type: Table, room: STUDIO, position: [1.5, 4.2], shape: {box: [1.2, 0.7, 0.75]}}
  - {id: RACK, type: Shelf, room: STUDIO, position: [4.5, 4.6], shape: {box: [1.2, 0.35, 1.6]}}
  - {id: SIDE_TABLE, type: BedsideTable, room: NOOK, position: [8.2, 4.3],
     shape: {box: [0.5, 0.4, 0.55]}}
objects:
  - {id: GREY_MUG, type: Mug, colour: white, on: SIDE_TABLE}
  - {id: TEAL_MUG, type: Mug, colour: blue, on: DESK, offset: [-0.3, 0]}
  - {id: OLD_BOOK, type: Book, colour: brown, on: RACK, offset: [-0.3, 0]}
  - {id: NEW_BOOK, type: Book, colour: red, on: DESK, offset: [0.3, 0]}
agents:
  robot: {id: ROBOT, position: [3, 1.5], yaw_deg: 90, head_height: 1.2}
  humans:
    - {id: DAN, position: [7.5, 1.5], yaw_deg: 70}
events:
  - {look: DAN, at: SIDE_TABLE}
  - {move: DAN, to: STUDIO, yaw_deg: -90}
  - {swap: [GREY_MUG, TEAL_MUG], by: ROBOT}
  - {move: DAN, to: [3.6, 1.5], yaw_deg: -90}
"""


@pytest.fixture(scope="module")
def world() -> SimulatedWorld:
    return SimulatedWorld("flat")


@pytest.fixture(scope="module")
def trained(world: SimulatedWorld, tmp_path_factory: pytest.TempPathFactory):
    path = tmp_path_factory.mktemp("policies") / "ba-learnt.npz"
    return train("flat", "ba-learnt", 12, seed=3, out=path, progress=False, world=world,
                 checkpoints=(0, 6, 12), fb_schedule=FBSchedule(8, 4))


def test_the_studys_schedule() -> None:
    aware, plain = FBSchedule.study("ba-learnt"), FBSchedule.study("learnt")
    assert [aware(i) for i in range(60)] == [False] * 40 + [True] * 20
    assert not any(plain(i) for i in range(60))
    assert sum(aware(i) for i in range(60, 160)) == sum(plain(i) for i in range(60, 160)) == 30
    assert aware.protocol_length == 60
    with pytest.raises(TrainingError, match="classic"):
        FBSchedule(classic=-1)


def test_training_follows_the_schedule_and_learns_from_rewards(trained) -> None:
    assert trained.dialogues == 12 and trained.fb == (False,) * 8 + (True,) * 4
    assert [o.kind for o in trained.outcomes[8:]] == ["fb"] * 4
    assert {o.profile for o in trained.outcomes} == {"expert-a", "expert-b"}
    assert trained.stats["dialogues"] == 12
    assert trained.stats["updates"] == sum(o.length for o in trained.outcomes)
    assert set(trained.snapshots) == {0, 6, 12}
    assert not np.any(trained.snapshots[0])  # from scratch
    assert np.array_equal(trained.snapshots[12], trained.policy.ktd.mean)
    assert trained.curve(4).shape == (12,)
    assert trained.as_json()["fb_dialogues"] == 4


def test_training_learns_what_its_dialogues_were_worth(trained, world: SimulatedWorld) -> None:
    env = DialogueEnv("flat", DialogueEnvConfig(belief_aware=True), world=world)
    _, info = env.reset(seed=3, options={"index": 0})
    means, sigmas, _ = trained.policy.scores(info["state"], ("greet",))
    fresh = LearntPolicy(belief_aware=True, config=trained.policy.config)
    prior_means, prior_sigmas, _ = fresh.scores(info["state"], ("greet",))
    returns = [o.reward for o in trained.outcomes]
    # From the prior (Q = 0, wide), the opening move's value moves to what the 12 dialogues
    # returned on average (γ = 1), and the learner grows sure of it.
    assert prior_means[0] == 0.0
    assert abs(means[0] - np.mean(returns)) < 5.0 < np.mean(returns)
    assert sigmas[0] < 0.2 * prior_sigmas[0]


def test_training_is_deterministic_per_seed(trained, world: SimulatedWorld) -> None:
    again = train("flat", "ba-learnt", 12, seed=3, progress=False, world=world,
                  checkpoints=(0, 6, 12), fb_schedule=FBSchedule(8, 4))
    assert again.outcomes == trained.outcomes
    assert np.array_equal(again.policy.ktd.mean, trained.policy.ktd.mean)
    other = train("flat", "ba-learnt", 6, seed=4, progress=False, world=world)
    assert [o.task for o in other.outcomes] != [o.task for o in trained.outcomes[:6]]


def test_the_saved_policy_loads_and_acts_greedily(trained) -> None:
    loaded = make_policy("ba-learnt", path=trained.path)
    assert isinstance(loaded, LearntPolicy) and not loaded.training
    assert np.array_equal(loaded.ktd.mean, trained.policy.ktd.mean)
    assert loaded.config == experiment_ktd_config()
    with pytest.raises(PolicyFileError, match="'learnt' was asked"):
        make_policy("learnt", path=trained.path)
    copy = greedy_copy(trained.policy)
    assert copy.features.dimension == trained.policy.features.dimension and not copy.training
    assert np.array_equal(copy.ktd.mean, trained.policy.ktd.mean)


def test_a_policy_trained_on_the_flat_runs_on_another_scenario_of_its_ontology(
        trained, tmp_path: Path) -> None:
    scenario = tmp_path / "studio.yaml"
    scenario.write_text(STUDIO, encoding="utf-8")
    env = DialogueEnv(scenario, DialogueEnvConfig(belief_aware=True))
    policy = LearntPolicy.load(trained.path)
    outcomes = [play(env, policy, seed=0, index=i) for i in range(6)]
    assert all(o.length >= 1 for o in outcomes)
    assert {o.task.split("-")[1] for o in outcomes} <= {"GREY_MUG", "TEAL_MUG", "OLD_BOOK",
                                                        "NEW_BOOK"}
    # and through the simulation loop, as ``bahis simulate --policy-file`` runs it
    factory = policy_factory(scenario, "ba-learnt", trained.path)
    result = run_simulation(scenario, "ba-learnt", 6, seed=0, progress=False,
                            policy_factory=factory)
    assert result.dialogues == 6


def test_frozen_policies_travel_to_worker_processes(trained) -> None:
    factory = pickle.loads(pickle.dumps(FrozenPolicy("ba-learnt", trained.policy.ktd.mean)))
    policy = factory()
    assert policy.belief_aware and not policy.training
    assert np.array_equal(policy.ktd.mean, trained.policy.ktd.mean)
    with pytest.raises(PolicyFileError):
        policy_factory("flat", "learnt", trained.path)


def test_a_policy_for_another_summary_space_is_refused(tmp_path: Path) -> None:
    other = dict(SUMMARY_SIGNATURE)
    other["actions"] = tuple(a for a in SUMMARY_ACTIONS if a != "inform-divergent-belief")
    path = LearntPolicy(belief_aware=True, signature=other).save(tmp_path / "other.npz")
    with pytest.raises(IncompatiblePolicyError, match="retrain") as info:
        make_policy("ba-learnt", path=path)
    assert "\n" not in str(info.value) and "summary space" in str(info.value)


def test_bad_training_parameters(world: SimulatedWorld) -> None:
    with pytest.raises(TrainingError, match="dialogues"):
        train("flat", "learnt", 0, progress=False, world=world)
    with pytest.raises(KeyError, match="did you mean"):
        train("flat", "ba-lernt", 1, progress=False, world=world)
    with pytest.raises(TrainingError, match="checkpoints"):
        train("flat", "learnt", 2, progress=False, world=world, checkpoints=(5,))
    assert moving_average([1.0, 3.0], 5).tolist() == [1.0, 2.0]
