"""The Gymnasium environment: the API checker, masks, rewards, and the same dialogues as
`scenarios.simulation.runner`."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from his.policy import make_policy
from his.summary import SUMMARY_ACTIONS
from scenarios.experiment.gym_env import (
    ENV_ID,
    DialogueEnv,
    DialogueEnvConfig,
    DialogueEnvError,
    SimulatedWorld,
    play,
)
from scenarios.simulation.bounds import OraclePolicy, RandomPolicy
from scenarios.simulation.runner import run_simulation


@pytest.fixture(scope="module")
def world() -> SimulatedWorld:
    return SimulatedWorld("flat")


@pytest.fixture()
def env(world: SimulatedWorld) -> DialogueEnv:
    return DialogueEnv("flat", DialogueEnvConfig(belief_aware=True), world=world)


def test_registered_and_passes_the_gymnasium_checker() -> None:
    assert ENV_ID in gymnasium.registry
    made = gymnasium.make(ENV_ID, scenario="flat")
    check_env(made.unwrapped)
    made.close()


def test_spaces_and_the_first_observation(env: DialogueEnv) -> None:
    assert env.action_space.n == len(SUMMARY_ACTIONS)
    obs, info = env.reset(seed=3)
    assert obs.dtype == np.float32 and obs in env.observation_space
    assert info["admissible"] == ("greet",)
    assert info["action_mask"].tolist() == [a == "greet" for a in SUMMARY_ACTIONS]


def test_masks_match_the_managers_compatibility_test(env: DialogueEnv) -> None:
    policy = make_policy("ba-hdc")
    for index in range(4):
        _, info = env.reset(seed=2, options={"index": index})
        done = False
        while not done:
            assert env.admissible == tuple(env.manager.admissible())
            mask = env.action_masks()
            assert mask.dtype == bool
            assert [SUMMARY_ACTIONS[i] for i in np.flatnonzero(mask)] == list(env.admissible)
            assert np.array_equal(info["action_mask"], mask.astype(np.int8))
            choice = policy.act(info["state"], info["admissible"])
            _, _, done, truncated, info = env.step(SUMMARY_ACTIONS.index(choice))
            assert not truncated
        assert not env.action_masks().any()


def test_an_episode_returns_the_dialogues_reward(env: DialogueEnv) -> None:
    policy = OraclePolicy()
    for index in range(3):
        _, info = env.reset(seed=4, options={"index": index})
        policy.begin(env.task, env.manager, np.random.default_rng(index))
        rewards, done = [], False
        while not done:
            action = SUMMARY_ACTIONS.index(policy.act(info["state"], info["admissible"]))
            _, reward, done, _, info = env.step(action)
            rewards.append(reward)
        outcome = info["outcome"]
        assert sum(rewards) == outcome.reward == 20 * outcome.success - outcome.length
        assert rewards[:-1] == [-1.0] * (len(rewards) - 1)
        assert rewards[-1] == (19.0 if outcome.success else -1.0)
        assert len(rewards) == outcome.length
    with pytest.raises(DialogueEnvError, match="dialogue is over"):
        env.step(0)


def test_the_same_dialogues_as_the_simulation(world: SimulatedWorld) -> None:
    for name, policy in (("hdc", make_policy("hdc")), ("ba-hdc", make_policy("ba-hdc")),
                         ("random", RandomPolicy())):
        env = DialogueEnv("flat", DialogueEnvConfig(belief_aware=name != "hdc"), world=world)
        ours = [play(env, policy, seed=5, index=i) for i in range(8)]
        theirs = run_simulation("flat", name, 8, seed=5, progress=False).outcomes
        assert ours == theirs


def test_forced_task_kinds_and_the_index(env: DialogueEnv) -> None:
    _, info = env.reset(seed=1, options={"index": 7, "fb": True})
    assert info["kind"] == "fb" and env.index == 7
    _, info = env.reset(options={"fb": False})
    assert info["kind"] == "classic" and env.index == 8
    with pytest.raises(DialogueEnvError, match="unknown option"):
        env.reset(options={"indx": 1})


def test_inadmissible_actions(world: SimulatedWorld) -> None:
    env = DialogueEnv("flat", DialogueEnvConfig(belief_aware=False), world=world)
    env.reset(seed=0)
    _, _, _, _, info = env.step(SUMMARY_ACTIONS.index("execute"))
    assert info["substituted"] == "execute"
    assert env.manager.turns[0].summary_action == "greet"
    strict = DialogueEnv("flat", DialogueEnvConfig(invalid_action="raise"), world=world)
    strict.reset(seed=0)
    with pytest.raises(DialogueEnvError, match="not admissible"):
        strict.step(SUMMARY_ACTIONS.index("execute"))
    with pytest.raises(DialogueEnvError, match="integer in"):
        strict.step(99)
    with pytest.raises(DialogueEnvError, match="invalid_action"):
        DialogueEnvConfig(invalid_action="ignore")


def test_render_ansi(world: SimulatedWorld) -> None:
    env = DialogueEnv("flat", render_mode="ansi", world=world)
    env.reset(seed=0)
    env.step(SUMMARY_ACTIONS.index("greet"))
    text = env.render()
    assert "ROBOT [greet]" in text and "USER" in text


def test_a_restarted_manager_plays_what_a_new_one_would(world: SimulatedWorld) -> None:
    # one manager per user, restarted every episode: after any earlier episodes (other users,
    # false beliefs told and injected), an episode is the one a fresh environment plays
    policy = make_policy("ba-hdc")
    env = DialogueEnv("flat", DialogueEnvConfig(belief_aware=True), render_mode="ansi",
                      world=world)
    managers: dict[str, list[object]] = {}
    for index in range(14):
        ours = play(env, policy, seed=3, index=index)
        assert env.task is not None
        managers.setdefault(env.task.user, []).append(env.manager)
        fresh = DialogueEnv("flat", DialogueEnvConfig(belief_aware=True), render_mode="ansi",
                            world=world)
        theirs = play(fresh, policy, seed=3, index=index)
        assert (ours, env.render()) == (theirs, fresh.render())
    assert any(len(ms) > 1 for ms in managers.values())
    assert all(len(set(map(id, ms))) == 1 for ms in managers.values())  # reused, not rebuilt
