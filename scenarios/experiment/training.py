"""Online training of the learnt policies (``bahis train``): KTD-SARSA from scratch.

The study's protocol (docs/experiment.md): a fresh LEARNT or BA-LEARNT policy learns online,
with Bonus-Greedy exploration, from **40 classic dialogues, then 20 adaptation dialogues**
(classic tasks for LEARNT, false-belief tasks for BA-LEARNT) with the two **expert** simulated
users (`scenarios.simulation.profiles.EXPERT_PROFILES`, used in turn). `FBSchedule` says which
dialogues are false-belief ones; beyond the protocol's 60 (longer learning curves) both policies
see the test mix, 30% false-belief tasks.

Each training dialogue is an episode of `scenarios.experiment.gym_env.DialogueEnv` with the policy
as the agent: after every system turn the policy is given the turn's reward (−1, and +20 on the turn
that executes the user's command) through ``observe(reward, done=...)``, which is where
KTD-SARSA learns (his/learnt.py). Dialogue ``i`` of seed ``s`` draws from
``SeedSequence(s, spawn_key=(i,))`` (task, user, channel, and the policy's tie-breaks), so a
training run is a function of its seed alone: the same seed gives the same weights, bit for
bit, on any machine with the same libraries.

The learning curve is the reward of each training dialogue (exploration included) and its
moving average; `scenarios.experiment.run` adds greedy test curves on the test users.

Example:

    result = train("flat", "ba-learnt", dialogues=60, seed=0, out="ba-learnt.npz")
    result.success_rate, result.curve()[-1], result.path
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from contextlib import nullcontext
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from his.ktd import KTDSarsa
from his.learning_config import KTDConfig
from his.learnt import LearntPolicy
from his.summary import SUMMARY_SIGNATURE
from ontology.errors import BahisError, UnknownNameError
from ontology.files import locked
from scenarios.experiment.gym_env import DialogueEnv, DialogueEnvConfig, SimulatedWorld, play
from scenarios.format.model import Scenario
from scenarios.progress import progress_bar
from scenarios.simulation.metrics import Outcome
from scenarios.simulation.profiles import EXPERT_PROFILES, UserProfile
from scenarios.simulation.runner import SimulationConfig
from scenarios.simulation.tasks import is_fb_index

LEARNT = ("learnt", "ba-learnt")
"""The policies `train` learns."""


class TrainingError(BahisError, ValueError):
    """Bad training parameters."""


@dataclass(frozen=True)
class FBSchedule:
    """Which training dialogues are false-belief ones.

    Attributes:
        classic: the first dialogues, all classic (the study: 40).
        adaptation: the next ones (the study: 20), all false-belief when ``adaptation_fb``,
            else classic.
        adaptation_fb: whether the adaptation dialogues are false-belief ones (BA-LEARNT: yes,
            LEARNT: no).
        after_fb_ratio: the share of false-belief dialogues after the protocol (longer
            training), stratified exactly as in a test run
            (`scenarios.simulation.tasks.is_fb_index`).

    >>> schedule = FBSchedule.study("ba-learnt")
    >>> [schedule(i) for i in (0, 39, 40, 59)]
    [False, False, True, True]
    >>> sum(schedule(i) for i in range(60, 160))
    30
    """

    classic: int = 40
    adaptation: int = 20
    adaptation_fb: bool = True
    after_fb_ratio: float = 0.3

    def __post_init__(self) -> None:
        for name in ("classic", "adaptation"):
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool) or value < 0:
                raise TrainingError(f"FBSchedule.{name}: expected an integer >= 0, got {value!r}")
        if not isinstance(self.after_fb_ratio, (int, float)) or \
                not 0.0 <= self.after_fb_ratio <= 1.0:
            raise TrainingError(f"FBSchedule.after_fb_ratio: expected a number in [0, 1], "
                                f"got {self.after_fb_ratio!r}")

    @classmethod
    def study(cls, policy_name: str) -> FBSchedule:
        """The study's schedule for ``learnt`` (classic adaptation) or ``ba-learnt`` (FB)."""
        return cls(adaptation_fb=_policy_key(policy_name) == "ba-learnt")

    @property
    def protocol_length(self) -> int:
        """The dialogues of the protocol proper (the study: 60)."""
        return self.classic + self.adaptation

    def __call__(self, index: int) -> bool:
        """Whether training dialogue ``index`` (from 0) is a false-belief one."""
        if index < self.classic:
            return False
        if index < self.protocol_length:
            return self.adaptation_fb
        return is_fb_index(index - self.protocol_length, self.after_fb_ratio)


@dataclass(frozen=True)
class TrainingResult:
    """What a training run did.

    Attributes:
        policy_name: ``learnt`` or ``ba-learnt``.
        seed: the run's seed.
        outcomes: one `Outcome` per training dialogue, in order.
        fb: which dialogues the schedule made false-belief ones.
        elapsed_s: wall time.
        stats: the policy's training counters (dialogues, KTD updates, covariance repairs).
        path: where the policy was saved (None when not saved).
        snapshots: the weights θ̄ after the dialogue counts asked for (``checkpoints``), for
            greedy test curves.
        policy: the trained policy itself (not part of `as_json`).
    """

    policy_name: str
    seed: int
    outcomes: tuple[Outcome, ...]
    fb: tuple[bool, ...]
    elapsed_s: float
    stats: dict[str, int]
    path: Path | None = None
    snapshots: dict[int, np.ndarray] = field(default_factory=dict)
    policy: LearntPolicy | None = field(default=None, compare=False, repr=False)

    @property
    def dialogues(self) -> int:
        """Training dialogues run."""
        return len(self.outcomes)

    @property
    def rewards(self) -> np.ndarray:
        """The reward of each training dialogue."""
        return np.array([o.reward for o in self.outcomes], dtype=float)

    @property
    def success_rate(self) -> float:
        """The share of successful training dialogues."""
        return float(np.mean([o.success for o in self.outcomes])) if self.outcomes else 0.0

    def curve(self, window: int = 10) -> np.ndarray:
        """The learning curve: the moving average of the training rewards over the last
        ``window`` dialogues (fewer at the start)."""
        return moving_average(self.rewards, window)

    def as_json(self, window: int = 10) -> dict[str, object]:
        """A plain summary (``bahis train --json``)."""
        rewards = self.rewards
        return {
            "policy": self.policy_name,
            "seed": self.seed,
            "dialogues": self.dialogues,
            "fb_dialogues": int(sum(self.fb)),
            "avg_reward": round(float(rewards.mean()), 4) if rewards.size else None,
            "success_rate": round(self.success_rate, 4),
            "last_window_avg_reward": round(float(self.curve(window)[-1]), 4)
            if rewards.size else None,
            "rewards": [round(float(r), 4) for r in rewards],
            "curve": [round(float(c), 4) for c in self.curve(window)],
            "window": window,
            "stats": dict(self.stats),
            "path": str(self.path) if self.path is not None else None,
            "elapsed_s": round(self.elapsed_s, 3),
        }

    def summary(self, window: int = 10) -> str:
        """Two lines for the terminal."""
        curve = self.curve(window)
        saved = f"; saved to {self.path}" if self.path is not None else ""
        return (f"{self.policy_name} seed {self.seed}: {self.dialogues} training dialogues "
                f"({sum(self.fb)} false-belief) in {self.elapsed_s:.1f} s, success "
                f"{self.success_rate:.2f}, avg reward {self.rewards.mean():.2f}\n"
                f"moving average (last {window}): {curve[-1]:.2f}{saved}")


def experiment_ktd_config(**changes: Any) -> KTDConfig:
    """The KTD-SARSA hyperparameters of our experiment: his/learning_config.py's literature
    defaults (σ₀² = 10, η = 1e-5, P_n = 1, 5×5 RBFs of width 1/4) with a stronger Bonus-Greedy
    exploration, β = 50 and β₀ = 10 (instead of 20 and 1), and no discount, γ = 1 (instead of
    0.95; the study's range is 0.95–1).

    Why: under the prior, an action never tried has Q̄ = 0 and σ_Q ≈ 9 (σ₀² = 10 and
    ‖ψ‖² ≈ 8), while tried ones reach Q̄ ≈ 15 within a few dialogues (a success is worth 20).
    With β = 20, β₀ = 1 the untried action scores at most 18 and a tried one 15 + 20·σ/(1 + σ),
    so after the first successes exploration stops: in 60 training dialogues request, confirm
    and select were never tried once, and the greedy policy then met the test users' states
    (terse users who say one thing at a time) with no idea of those actions. β₀ = 10, about
    σ_Q under the prior, keeps the bonus of a fresh action near β/2 and makes it fall off
    quickly (β·σ/β₀) once an action has been tried a few times; β = 50, 2.5 times the success
    reward, makes a fresh action worth trying against one known to succeed. Both stay within
    what KTD-SARSA's authors advise (β on the scale of the rewards; β₀ left to tuning by the KTD
    papers); nothing about the simulated users was changed.

    γ = 1: a dialogue is an episode of a few turns whose length the −1 per turn already
    charges, so discounting only shrinks the +20 of a success seen from the first turns and
    makes an early, risky execute look better than one more question. Chosen on validation
    seeds kept apart from the reported ones (training seeds 100–104, test offset 20000, 500
    test dialogues): ALL Avg.R of BA-LEARNT 14.96 → 15.65 and LEARNT 10.77 → 11.63 from
    γ = 0.95 to 1 (0.99 in between: 15.26, 11.66); ``python benchmarks/validate_ktd.py``
    reproduces them. ``changes`` override fields.
    """
    values: dict[str, Any] = {"bonus_beta": 50.0, "bonus_beta0": 10.0, "gamma": 1.0, **changes}
    return KTDConfig(**values)


def moving_average(values: Sequence[float] | np.ndarray, window: int) -> np.ndarray:
    """The trailing moving average (the mean of the available values at the start).

    >>> moving_average([0.0, 2.0, 4.0, 6.0], 2).tolist()
    [0.0, 1.0, 3.0, 5.0]
    """
    if not isinstance(window, int) or window < 1:
        raise TrainingError(f"window must be an integer >= 1, got {window!r}")
    data = np.asarray(values, dtype=float)
    if data.size == 0:
        return data
    sums = np.cumsum(np.concatenate([[0.0], data]))
    ends = np.arange(1, data.size + 1)
    starts = np.maximum(0, ends - window)
    return (sums[ends] - sums[starts]) / (ends - starts)


def _policy_key(name: str) -> str:
    key = name.strip().lower() if isinstance(name, str) else name
    if key not in LEARNT:
        raise UnknownNameError("learnt policy", str(name), LEARNT)
    return key


def training_env(scenario: str | Path | Scenario, belief_aware: bool,
                 profiles: Sequence[UserProfile] = EXPERT_PROFILES,
                 world: SimulatedWorld | None = None,
                 simulation: SimulationConfig | None = None) -> DialogueEnv:
    """The environment of a training run: the training users, the manager of the policy."""
    simulation = simulation or SimulationConfig()
    config = DialogueEnvConfig(belief_aware=belief_aware,
                               simulation=replace(simulation, profiles=tuple(profiles)))
    return DialogueEnv(scenario, config, world=world)


def train(
    scenario: str | Path | Scenario,
    policy_name: str,
    dialogues: int = 60,
    seed: int = 0,
    out: str | Path | None = None,
    user_profiles: Sequence[UserProfile] = EXPERT_PROFILES,
    fb_schedule: Callable[[int], bool] | None = None,
    *,
    config: KTDConfig | None = None,
    progress: bool = True,
    checkpoints: Sequence[int] = (),
    world: SimulatedWorld | None = None,
    simulation: SimulationConfig | None = None,
    policy: LearntPolicy | None = None,
    on_dialogue: Callable[[int, LearntPolicy], None] | None = None,
) -> TrainingResult:
    """Learn a LEARNT or BA-LEARNT policy online from scratch.

    Args:
        scenario: a bundled name (``"flat"``), a scenario file, or a loaded `Scenario`.
        policy_name: ``"learnt"`` or ``"ba-learnt"``.
        dialogues: training dialogues (the study: 60).
        seed: the run's seed (tasks, users, channel, tie-breaks).
        out: save the trained policy there (atomically, `his.policy_file`); None: not saved.
            The file is locked from the start of the run: another run writing it fails at
            once (`ontology.files.FileLockedError`).
        user_profiles: the training users, in turn (the study's two experts by default).
        fb_schedule: dialogue index -> whether it is a false-belief one;
            `FBSchedule.study(policy_name)` by default.
        config: KTD-SARSA's hyperparameters; `experiment_ktd_config()` when None.
        progress: a tqdm progress bar on stderr.
        checkpoints: dialogue counts after which to keep a copy of the weights (0 = before
            any training), for test curves.
        world: a `SimulatedWorld` of the scenario to reuse (one process, one run at a time).
        simulation: the simulation's other settings (channel, reward, tasks).
        policy: continue training this policy instead of a fresh one.
        on_dialogue: called with (dialogues done, policy) after each training dialogue (e.g.
            to save the policy at some point of a longer run).

    Raises:
        TrainingError: bad numbers; UnknownNameError: not a learnt policy's name.
    """
    key = _policy_key(policy_name)
    if not isinstance(dialogues, int) or isinstance(dialogues, bool) or dialogues < 1:
        raise TrainingError(f"dialogues must be a positive integer, got {dialogues!r}")
    if not user_profiles:
        raise TrainingError("at least one training user profile is needed")
    wanted = sorted({int(c) for c in checkpoints})
    if any(c < 0 or c > dialogues for c in wanted):
        raise TrainingError(f"checkpoints must lie in [0, {dialogues}], got {list(checkpoints)}")
    # the target is locked for the whole run: a second run writing it fails at once
    with locked(Path(out), "train into another file") if out is not None else nullcontext():
        aware = key == "ba-learnt"
        schedule = fb_schedule or FBSchedule.study(key)
        if policy is None:
            policy = LearntPolicy(belief_aware=aware, config=config or experiment_ktd_config(),
                                  training=True)
        elif policy.belief_aware != aware:
            raise TrainingError(f"train: a {policy.name!r} policy cannot be trained as {key!r}")
        policy.training = True
        env = training_env(scenario, aware, user_profiles, world, simulation)
        snapshots: dict[int, np.ndarray] = {}
        if 0 in wanted:
            snapshots[0] = np.array(policy.ktd.mean)
        outcomes: list[Outcome] = []
        fb: list[bool] = []
        bar = progress_bar(dialogues, f"train {key} (seed {seed})", progress)
        start = time.perf_counter()
        try:
            for index in range(dialogues):
                kind = bool(schedule(index))
                outcome = play(env, policy, seed=seed, index=index, fb=kind)
                outcomes.append(outcome)
                fb.append(kind)
                if index + 1 in wanted:
                    snapshots[index + 1] = np.array(policy.ktd.mean)
                if on_dialogue is not None:
                    on_dialogue(index + 1, policy)
                bar.update(1)
                if len(outcomes) % 5 == 0 or index + 1 == dialogues:
                    window = [o.reward for o in outcomes[-10:]]
                    bar.set_postfix(reward=f"{np.mean(window):.1f}", refresh=False)
        finally:
            bar.close()
            env.close()
        elapsed = time.perf_counter() - start
        path = None
        if out is not None:
            path = Path(out)
            path.parent.mkdir(parents=True, exist_ok=True)
            path = policy.save(path)
        return TrainingResult(key, seed, tuple(outcomes), tuple(fb), elapsed, dict(policy.stats),
                              path, snapshots, policy)


def greedy_copy(policy: LearntPolicy, mean: np.ndarray | None = None) -> LearntPolicy:
    """A greedy, frozen copy of a learnt policy (optionally with other weights θ̄, e.g. a
    training snapshot): what is tested. Acting greedily needs only θ̄."""
    weights = policy.ktd.mean if mean is None else mean
    signature = None if policy.signature is SUMMARY_SIGNATURE else dict(policy.signature)
    return FrozenPolicy(policy.name, np.array(weights, dtype=float), policy.config,
                        signature)()


@dataclass(frozen=True, eq=False)
class FrozenPolicy:
    """A picklable factory of a greedy learnt policy with fixed weights (for
    `scenarios.simulation.runner.run_simulation`'s ``policy_factory``, in worker processes too).
    ``signature`` None is the manager's summary space (`his.summary.SUMMARY_SIGNATURE`)."""

    policy_name: str
    weights: np.ndarray = field(repr=False)
    config: KTDConfig = field(default_factory=experiment_ktd_config)
    signature: Mapping[str, object] | None = field(default=None, repr=False)

    def __call__(self) -> LearntPolicy:
        policy = LearntPolicy(belief_aware=_policy_key(self.policy_name) == "ba-learnt",
                              config=self.config, training=False,
                              signature=self.signature or SUMMARY_SIGNATURE)
        policy.ktd = KTDSarsa(policy.features.dimension, self.config, mean=self.weights)
        return policy


def policy_factory(scenario: str | Path | Scenario, policy_name: str,
                   policy_file: str | Path | None = None, seed: int = 0,
                   dialogues: int = 60, progress: bool = True) -> Callable[[], LearntPolicy]:
    """A picklable factory of the greedy LEARNT/BA-LEARNT policy for ``bahis simulate`` and
    ``bahis chat``: loaded from ``policy_file`` (which must hold that policy and this summary
    space), or, without a file, trained first with the study's protocol (``dialogues``, seed).

    Raises:
        PolicyFileError: the file is unreadable, corrupt, another policy or summary space.
    """
    from functools import partial

    key = _policy_key(policy_name)
    if policy_file is not None:
        LearntPolicy.load(policy_file, belief_aware=key == "ba-learnt")  # fail early, clearly
        return partial(LearntPolicy.load, Path(policy_file), belief_aware=key == "ba-learnt")
    result = train(scenario, key, dialogues, seed, progress=progress)
    assert result.policy is not None  # train() always returns its policy
    return FrozenPolicy(key, np.array(result.policy.ktd.mean), result.policy.config)


__all__ = [
    "LEARNT",
    "FBSchedule",
    "FrozenPolicy",
    "TrainingError",
    "TrainingResult",
    "experiment_ktd_config",
    "greedy_copy",
    "moving_average",
    "policy_factory",
    "train",
    "training_env",
]
