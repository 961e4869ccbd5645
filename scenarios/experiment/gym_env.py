"""The dialogue task as a Gymnasium environment: one simulated dialogue per episode.

So that any reinforcement-learning library can be tried on the same task as KTD-SARSA, the
simulated dialogue of `scenarios.simulation.runner` is exposed through Gymnasium's contract
(``reset``/``step``, two spaces):

- **observation**: the summary state of the belief (`his.summary.SummaryState.vector`): b(top),
  b(second), then one-hot codes of the last user act, p-, h- and d-status; a ``Box`` in [0, 1];
- **action**: a summary action, ``Discrete(len(SUMMARY_ACTIONS))`` in `SUMMARY_ACTIONS` order;
- **action mask**: the compatibility test (`DialogueManager.admissible`), as ``action_masks()``
  (booleans, the sb3-contrib convention) and ``info["action_mask"]`` (int8, the form
  ``Discrete.sample(mask=...)`` takes);
- **reward**: −1 per system turn, +20 on the step that ends the dialogue
  with exactly the user's command executed (and, with ``RewardConfig(repair_bonus=...)``, the
  bonus when a false-belief dialogue ends with her belief repaired), so an episode's return is
  the dialogue's reward of `scenarios.simulation.metrics.RewardConfig`.

An episode is the dialogue loop of `scenarios.simulation.runner.DialogueRunner` with the policy
taken out: the same world reset, the same task, user profile and random streams for a given seed and
dialogue index (``SeedSequence(seed, spawn_key=(index,))``), the same end conditions (the
command executed, a goodbye, the user out of patience, her turn cap). Driving the environment
with a policy's choices therefore gives exactly the outcomes of `run_simulation`
(tests/scenarios/experiment/test_gym_env.py checks it). ``reset(seed=s)`` starts dialogue 0 of seed
``s``, a plain ``reset()`` the next index; ``options`` can name the index (``{"index": i}``) and
force the task kind (``{"fb": True}``), which is how `scenarios.experiment.training` follows the
study's schedule of classic then false-belief dialogues.

The first decision of every episode is the greeting (the only admissible action at the start),
so that every system turn is an action and is charged. An inadmissible action is replaced by
the first admissible one of the handcrafted fallback order (request, confirm, offer, ...),
as the HIS compatibility test replaces a rejected action by the next one, and the step's
``info["substituted"]`` names the action that was asked; ``invalid_action="raise"`` raises
instead.

Example:

    import gymnasium
    import scenarios.gym_env  # registers bahis/Dialogue-v0

    env = gymnasium.make("bahis/Dialogue-v0", scenario="flat")
    obs, info = env.reset(seed=0)
    done = False
    while not done:
        action = env.action_space.sample(mask=info["action_mask"])
        obs, reward, terminated, truncated, info = env.step(action)
        done = terminated or truncated
    info["outcome"]  # the dialogue's scenarios.simulation.metrics.Outcome

Gymnasium's wrappers do not forward attributes: a masking learner reads the mask as
``env.unwrapped.action_masks()`` (or ``env.get_wrapper_attr("action_masks")()``), or from
``info["action_mask"]``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces

from his.handcrafted import FALLBACK
from his.learnt import LearntPolicy
from his.manager import DialogueManager
from his.policy import Policy
from his.summary import SUMMARY_ACTIONS, SummaryState
from ontology.errors import BahisError
from scenarios.format.model import Scenario
from scenarios.simulation.bounds import begin_dialogue
from scenarios.simulation.metrics import Outcome
from scenarios.simulation.profiles import UserProfile
from scenarios.simulation.runner import (
    DialogueRunner,
    RunnerSpec,
    SimulationConfig,
    dialogue_end,
    judge,
    streams,
)
from scenarios.simulation.tasks import Task, belief_agrees, is_fb_index, prepare
from scenarios.simulation.user import SimulatedUser

ENV_ID = "bahis/Dialogue-v0"
"""The id under which `register` makes the environment known to ``gymnasium.make``."""

INVALID_ACTIONS = ("fallback", "raise")
OBSERVATION_SIZE = len(SummaryState.feature_names())


class DialogueEnvError(BahisError, ValueError):
    """Misuse of the dialogue environment (bad config, a step after the episode ended...)."""


@dataclass(frozen=True)
class DialogueEnvConfig:
    """What shapes the episodes besides the seed.

    Attributes:
        belief_aware: a belief-aware manager (d-status in the observation,
            inform-divergent-belief admissible): the BA configurations.
        simulation: the users, tasks, channel and reward of the simulation
            (`scenarios.simulation.runner.SimulationConfig`; its ``fb_ratio`` decides the task kind
            of dialogue ``index`` unless ``options["fb"]`` forces it, its ``profiles`` are used
            round-robin by index, its ``execute`` and ``text`` are not used: an episode's outcome
            is decided when the command is issued, and users hand the manager N-best lists).
        invalid_action: ``"fallback"`` (replace an inadmissible action, see the module
            docstring) or ``"raise"``.
    """

    belief_aware: bool = True
    simulation: SimulationConfig = field(default_factory=SimulationConfig)
    invalid_action: str = "fallback"

    def __post_init__(self) -> None:
        if self.invalid_action not in INVALID_ACTIONS:
            raise DialogueEnvError(
                f"DialogueEnvConfig.invalid_action: expected one of {', '.join(INVALID_ACTIONS)}, "
                f"got {self.invalid_action!r}")
        if not isinstance(self.simulation, SimulationConfig):
            raise DialogueEnvError(
                f"DialogueEnvConfig.simulation: expected a SimulationConfig, got "
                f"{type(self.simulation).__name__}")

    def with_profiles(self, profiles: Sequence[UserProfile]) -> DialogueEnvConfig:
        """The same config with other simulated users."""
        return replace(self, simulation=replace(self.simulation, profiles=tuple(profiles)))

    def with_error_rate(self, error_rate: float) -> DialogueEnvConfig:
        """The same config at another semantic error rate."""
        return replace(self, simulation=replace(self.simulation, error_rate=error_rate))


class SimulatedWorld:
    """A played scenario with its task sampler, world snapshot, channels and language, shared
    by the environments of one process (building one costs a fifth of a second, a reset a
    millisecond). It serves one episode at a time.

    Args:
        scenario: a bundled name, a scenario file, or a loaded `Scenario`.
        simulation: its task and channel configs are the world's (the error rate and the users
            are each environment's own).
    """

    def __init__(self, scenario: str | Path | Scenario,
                 simulation: SimulationConfig | None = None) -> None:
        self.simulation = simulation or SimulationConfig()
        # the runner's policy is never asked: environments drive their own managers
        self.runner = DialogueRunner(RunnerSpec(scenario, "hdc", self.simulation, seed=0))
        self.dirty = False

    def restore(self) -> None:
        """Put the world back as it was after the event script (when an episode changed it)."""
        if self.dirty:
            self.runner.snapshot.restore()
            self.dirty = False


class _NotChosen(DialogueEnvError):
    """What `_Driven` answers when asked to choose: the agent chooses through step()."""


class _Driven(Policy):
    """The managers' policy placeholder: the environment's agent chooses every action (through
    `DialogueManager.perform`), so this is never asked (see `_restart`)."""

    def __init__(self, belief_aware: bool) -> None:
        self.belief_aware = belief_aware
        self.name = "gym-agent"

    def _act(self, state: SummaryState, admissible: tuple[str, ...]) -> str:
        raise _NotChosen("the environment's manager is driven by step(), not by a policy")


def _restart(manager: DialogueManager) -> None:
    """Begin a new dialogue on a manager driven by `_Driven`, before its first turn.

    `DialogueManager.start` sees what the KB changed since the manager's last dialogue, resets
    the belief, the memory and the summary state, and only then asks the policy for the
    greeting: the driven policy declines, which leaves the manager exactly where a manager
    built now would stand (the runner of ``bahis simulate`` restarts its managers the same way
    and plays the same dialogues, tests/scenarios/experiment/test_gym_env.py). Building a
    manager per episode would read the task model and every match from the KB again.
    """
    try:
        manager.start()
    except _NotChosen:
        return
    raise DialogueEnvError("the environment's manager performed a turn on its own")


class DialogueEnv(gymnasium.Env[np.ndarray, np.int64]):
    """One simulated dialogue per episode (see the module docstring).

    Args:
        scenario: a bundled scenario name (``"flat"``), a scenario file, or a loaded `Scenario`.
        config: belief awareness, users, tasks, channel, reward.
        render_mode: None or ``"ansi"`` (the dialogue so far as text).
        world: a `SimulatedWorld` of the same scenario to share (several environments in one
            process, used one episode at a time); built when None.

    Attributes beyond Gymnasium's: ``task``, ``user`` and ``manager`` of the current episode
    (the environment keeps one manager per user and restarts it for each of her episodes: keep
    what you need of an episode, e.g. ``manager.turns``, before the next `reset`),
    ``policy_rng`` (the episode's ``policy`` stream, for policies that draw: ties, random
    choices), ``outcome`` once it ended.
    """

    metadata = {"render_modes": ["ansi"], "render_fps": 1}

    def __init__(self, scenario: str | Path | Scenario = "flat",
                 config: DialogueEnvConfig | None = None, render_mode: str | None = None,
                 world: SimulatedWorld | None = None) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise DialogueEnvError(
                f"render_mode must be None or one of {', '.join(self.metadata['render_modes'])}, "
                f"got {render_mode!r}")
        self.config = config or DialogueEnvConfig()
        self.render_mode = render_mode
        self.world = world or SimulatedWorld(scenario, self.config.simulation)
        runner = self.world.runner
        self._dialogue = replace(runner.dialogue_config, belief_aware=self.config.belief_aware)
        self._driver = _Driven(self.config.belief_aware)
        self.observation_space = spaces.Box(0.0, 1.0, (OBSERVATION_SIZE,), np.float32)
        self.action_space = spaces.Discrete(len(SUMMARY_ACTIONS))
        self.actions = SUMMARY_ACTIONS
        self._seed: int | None = None
        self._index = -1
        self.task: Task | None = None
        self.user: SimulatedUser | None = None
        self.manager: DialogueManager | None = None
        self.profile: UserProfile | None = None
        self.policy_rng: np.random.Generator | None = None
        self.outcome: Outcome | None = None
        self._rngs: dict[str, np.random.Generator] = {}
        self._admissible: tuple[str, ...] = ()
        self._gave_up = False
        self._reward = 0.0
        self._transcript: list[str] = []
        # one manager per user (and world step), restarted each episode (`_restart`)
        self._managers: dict[tuple[str, int], DialogueManager] = {}

    # ------------------------------------------------------------------ Gymnasium API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[np.ndarray, dict[str, Any]]:
        """Start a dialogue: dialogue 0 of ``seed`` when given, else the next index.

        Options: ``index`` (the dialogue index), ``fb`` (force a false-belief or a classic
        task instead of the run's ratio).
        """
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = sorted(set(options) - {"index", "fb"})
        if unknown:
            raise DialogueEnvError(f"reset: unknown option(s) {', '.join(unknown)} "
                                   f"(known: index, fb)")
        if seed is not None:
            self._seed, self._index = int(seed), -1
        elif self._seed is None:
            self._seed = int(self.np_random.integers(2**31 - 1))
        index = options.get("index", self._index + 1)
        if not isinstance(index, (int, np.integer)) or isinstance(index, bool) or index < 0:
            raise DialogueEnvError(f"reset: options['index'] must be an integer >= 0, "
                                   f"got {index!r}")
        self._index = int(index)
        simulation = self.config.simulation
        fb = options.get("fb")
        if fb is None:
            fb = is_fb_index(self._index, simulation.fb_ratio)
        world = self.world
        world.restore()
        runner = world.runner
        rngs = streams(self._seed, self._index)
        self._rngs = rngs
        world.dirty = True
        task = prepare(runner.situation, runner.sampler.sample(rngs["task"], bool(fb)))
        profile = simulation.profiles[self._index % len(simulation.profiles)]
        self.task, self.profile = task, profile
        self.user = SimulatedUser(runner.kb, task, profile, rngs["user"], runner.model, None)
        self.policy_rng = rngs["policy"]
        key = (task.user, runner.situation.step)
        manager = self._managers.get(key)
        if manager is None:
            manager = self._managers[key] = DialogueManager(
                runner.kb, runner.kb.domain, task.user, self._driver, self._dialogue,
                parser=runner.parser, generator=runner.generator, step=runner.situation.step)
        else:
            _restart(manager)
        self.manager = manager
        self.outcome = None
        self._gave_up = False
        self._reward = 0.0
        self._transcript = [f"[{task.kind}] {task.id} ({profile.name})"]
        self._admissible = tuple(self.manager.admissible())
        return self._observation(), self._info()

    def step(self, action: int | np.integer) -> tuple[np.ndarray, float, bool, bool,
                                                        dict[str, Any]]:
        """One system turn and the user's answer to it."""
        manager, user, task, profile = self.manager, self.user, self.task, self.profile
        if manager is None or user is None or task is None or profile is None:
            raise DialogueEnvError("step() before reset(): start an episode first")
        if self.outcome is not None:
            raise DialogueEnvError("the dialogue is over: call reset() to start the next one")
        name, substituted = self._choose(action)
        turn = manager.perform(name)
        self._transcript.append(f"ROBOT [{name}] {turn.text}")
        end = dialogue_end(turn, manager, profile, self._gave_up)
        if end is None:
            said = user.respond(turn.act)
            if said is None:
                end = "gave-up" if self._gave_up else "system-bye"
            else:
                self._gave_up = self._gave_up or said.gave_up
                error_rate = profile.channel_error_rate(self.config.simulation.error_rate)
                channel = self.world.runner.channel(error_rate, self.config.simulation.channel)
                observation = channel.observe(said, self._rngs["channel"])
                top = observation.nbest[0]
                heard = "" if top.act == said.meant else \
                    f"   (heard: {top.act} {top.confidence:.2f})"
                self._transcript.append(f"USER  {said.meant}{heard}")
                manager.observe(observation.nbest)
        length = len(manager.turns)
        reward_config = self.config.simulation.reward
        success = agrees = False
        if end is not None:
            _, success, end = judge(turn, end, task)
            agrees = belief_agrees(self.world.runner.kb, task)
        total = reward_config.reward(length, success, repaired=agrees and task.kind == "fb")
        reward, self._reward = total - self._reward, total
        if end is not None:
            self.outcome = Outcome(self._index, task.kind, success, length, total, end,
                                   profile.name, task.id, agrees)
            self._admissible = ()
        elif manager.memory.turn >= self._dialogue.max_turns:
            self._admissible = ("bye",)  # the manager's own turn cap (DialogueManager.respond)
        else:
            self._admissible = tuple(manager.admissible())
        info = self._info()
        if substituted is not None:
            info["substituted"] = substituted
        return self._observation(), float(reward), end is not None, False, info

    def render(self) -> str | None:
        """The dialogue so far as text (``render_mode="ansi"``)."""
        if self.render_mode != "ansi":
            return None
        return "\n".join(self._transcript) + "\n"

    def close(self) -> None:
        """Put the world back (closing twice is allowed)."""
        self.world.restore()

    # ------------------------------------------------------------------ masks
    def action_masks(self) -> np.ndarray:
        """The admissible actions as booleans, in `SUMMARY_ACTIONS` order (all False once the
        dialogue ended)."""
        return np.array([a in self._admissible for a in SUMMARY_ACTIONS], dtype=bool)

    @property
    def admissible(self) -> tuple[str, ...]:
        """The admissible summary actions now, by name."""
        return self._admissible

    @property
    def state(self) -> SummaryState:
        """The current summary state (what the observation encodes)."""
        if self.manager is None:
            raise DialogueEnvError("no episode yet: call reset() first")
        return self.manager.state

    @property
    def index(self) -> int:
        """The current dialogue's index."""
        return self._index

    # ------------------------------------------------------------------ helpers
    def _choose(self, action: int | np.integer) -> tuple[str, str | None]:
        if not isinstance(action, (int, np.integer)) or isinstance(action, bool) \
                or not 0 <= int(action) < len(SUMMARY_ACTIONS):
            raise DialogueEnvError(
                f"action must be an integer in [0, {len(SUMMARY_ACTIONS)}), got {action!r}")
        name = SUMMARY_ACTIONS[int(action)]
        if name in self._admissible:
            return name, None
        if self.config.invalid_action == "raise":
            raise DialogueEnvError(f"summary action {name!r} is not admissible now "
                                   f"(admissible: {', '.join(self._admissible)})")
        fallback = next(a for a in (*FALLBACK, *self._admissible) if a in self._admissible)
        return fallback, name

    def _observation(self) -> np.ndarray:
        assert self.manager is not None  # set by reset()
        vector = self.manager.state.vector()
        return np.clip(vector, 0.0, 1.0).astype(np.float32)

    def _info(self) -> dict[str, Any]:
        assert self.manager is not None and self.task is not None  # set by reset()
        info: dict[str, Any] = {
            "action_mask": self.action_masks().astype(np.int8),
            "admissible": self._admissible,
            "state": self.manager.state,
            "index": self._index,
            "task": self.task.id,
            "kind": self.task.kind,
        }
        if self.outcome is not None:
            info["outcome"] = self.outcome
        return info


def play(env: DialogueEnv, policy: Policy, *, seed: int, index: int,
         fb: bool | None = None) -> Outcome:
    """One dialogue of ``env`` driven by ``policy`` (handcrafted, learnt, oracle or random).

    The policy's per-dialogue randomness comes from the episode's ``policy`` stream (the random
    bound is reseeded with it, a learnt policy breaks ties with it), so a dialogue depends only
    on the seed, its index and the policy, not on which process ran it or in which order.
    Learnt policies that are training also learn from it (rewards through ``observe``).
    """
    options: dict[str, Any] = {"index": index}
    if fb is not None:
        options["fb"] = fb
    _, info = env.reset(seed=seed, options=options)
    if env.policy_rng is None:
        raise DialogueEnvError("the episode has no policy stream after reset")
    begin_dialogue(policy, env.task, env.manager, env.policy_rng)
    learner = policy if isinstance(policy, LearntPolicy) else None
    while True:
        choice = policy.act(info["state"], info["admissible"])
        _, reward, terminated, truncated, info = env.step(SUMMARY_ACTIONS.index(choice))
        if learner is not None:
            learner.observe(reward, done=terminated or truncated)
        if terminated or truncated:
            assert env.outcome is not None  # set when the episode terminates
            return env.outcome


def register() -> None:
    """Make ``bahis/Dialogue-v0`` known to ``gymnasium.make`` (idempotent)."""
    if ENV_ID not in gymnasium.registry:
        gymnasium.register(id=ENV_ID, entry_point="scenarios.experiment.gym_env:DialogueEnv",
                           nondeterministic=False)


register()

__all__ = [
    "ENV_ID",
    "DialogueEnv",
    "DialogueEnvConfig",
    "DialogueEnvError",
    "SimulatedWorld",
    "play",
    "register",
    "streams",
]
