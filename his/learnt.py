"""The learnt policies LEARNT and BA-LEARNT: KTD-SARSA with Bonus-Greedy exploration.

The policy learns online, from scratch, from the dialogues it takes part in (docs/experiment.md):
a linear Q-function over the summary space (`his.features`), whose weights are a Gaussian
belief updated by KTD (`his.ktd`). While training it picks

    a = argmax_{b admissible} Q̄(s,b) + β·σ_Q(s,b) / (β₀ + σ_Q(s,b)),

an exploration bonus that is ≈ β for an action nothing is known about and fades as KTD's
uncertainty σ_Q shrinks, so untried actions are tried first and exploration dies out by itself
(Geist & Pietquin 2010). At test time (``training=False``) it is greedy on Q̄ and learns
nothing. Only admissible actions are ever scored: the compatibility test, not the learner,
rules out what the belief cannot support.

Learning follows the dialogue (SARSA):

1. ``begin_dialogue()`` (optional: the first `act` of a fresh policy begins one);
2. ``act(state, admissible)``: chooses a′ in s′ and, when training, absorbs the previous
   transition (s, a, r, s′, a′) with h = φ(s,a) − γφ(s′,a′);
3. ``observe(reward)`` after each system turn (−1 a turn, +20 on success...; several calls add
   up), ``observe(reward, done=True)`` on the last one, which absorbs the terminal transition
   (h = φ(s,a), no γ term);
4. ``end_dialogue()`` does the same if ``done`` was not given; ``begin_dialogue()`` ends a
   dialogue still open.

Reward that arrives before the first action of a dialogue has no action to be credited to and
is ignored. Ties (e.g. between actions never tried) are broken by the policy's own seeded
generator, so a run is reproducible from its seed. A policy is saved between dialogues (the
transition in flight is not part of the file).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from types import MappingProxyType

import numpy as np

from his.errors import PolicyError, UnknownNameError
from his.features import FeatureMap
from his.ktd import KTDSarsa, KTDStats
from his.learning_config import KTDConfig
from his.policy import Policy
from his.policy_file import PolicyFileError, PolicyRecord, load_policy, save_policy
from his.summary import SUMMARY_SIGNATURE, SummaryState

LEARNT_POLICIES: Mapping[str, tuple[str, str, Mapping[str, object]]] = MappingProxyType(
    {
        "learnt": ("his.learnt", "build_learnt_policy", MappingProxyType({"belief_aware": False})),
        "ba-learnt": (
            "his.learnt", "build_learnt_policy", MappingProxyType({"belief_aware": True})
        ),
    }
)
"""The entries the policy registry (`his.policy.POLICIES`) needs for the learnt policies."""


class LearntPolicy(Policy):
    """LEARNT (``belief_aware=False``) or BA-LEARNT (``belief_aware=True``).

    Args:
        belief_aware: the policy runs with a belief-aware manager (d-status and
            inform-divergent-belief in its summary space); it only changes the name and the
            flag the manager checks: the features and the learning are the same.
        config: the learning hyperparameters (the literature's defaults when None).
        rng: the generator that breaks ties; ``np.random.default_rng(0)`` when None.
        training: explore (Bonus-Greedy) and learn; False is greedy and frozen.
        signature: the summary space the policy works on.

    >>> from his.summary import SummaryState
    >>> policy = LearntPolicy(rng=np.random.default_rng(1))
    >>> state = SummaryState(0.9, 0.05, "inform", "unique", "informed", turn=1)
    >>> policy.act(state, ["offer", "execute"]) in ("offer", "execute")
    True
    """

    def __init__(
        self,
        belief_aware: bool = False,
        config: KTDConfig | None = None,
        rng: np.random.Generator | None = None,
        training: bool = True,
        signature: Mapping[str, object] = SUMMARY_SIGNATURE,
    ) -> None:
        if rng is not None and not isinstance(rng, np.random.Generator):
            raise PolicyError(
                f"LearntPolicy: rng must be a numpy Generator, got {type(rng).__name__}"
            )
        self.belief_aware = bool(belief_aware)
        self.name = "ba-learnt" if self.belief_aware else "learnt"
        self.config = config or KTDConfig()
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self.training = bool(training)
        self.signature = signature
        self.features = FeatureMap.from_signature(signature, self.config)
        self.ktd = KTDSarsa(self.features.dimension, self.config)
        self.dialogues = 0
        self._open = False
        self._pending: np.ndarray | None = None  # φ(s,a) of the last action taken
        self._reward = 0.0  # reward received since that action

    # -- acting -----------------------------------------------------------------------------

    def scores(
        self, state: SummaryState, admissible: Sequence[str]
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Q̄(s,b), σ_Q(s,b) and the Bonus-Greedy score of each admissible action b.

        The score is Q̄ plus the bonus while training, Q̄ alone at test time.
        """
        return self._scores(self.features.state_features(state), admissible)

    def _scores(
        self, psi: np.ndarray, admissible: Sequence[str]
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        blocks = np.fromiter((self.features.action_index(a) for a in admissible), np.intp)
        means, sigmas = self.ktd.block_values(psi, blocks, self.features.block_size)
        if self.training:
            bonus = self.config.bonus_beta * sigmas / (self.config.bonus_beta0 + sigmas)
            return means, sigmas, means + bonus
        return means, sigmas, means

    def _act(self, state: SummaryState, admissible: tuple[str, ...]) -> str:
        if not self._open:
            self.begin_dialogue()
        psi = self.features.state_features(state)
        _, _, score = self._scores(psi, admissible)
        best = score.max()
        ties = np.flatnonzero(score >= best - 1e-9 * max(1.0, abs(best)))
        choice = int(ties[0] if ties.size == 1 else self.rng.choice(ties))
        action = admissible[choice]
        if self.training:
            phi = self.features.place(psi, action)
            if self._pending is not None:
                self.ktd.update(self._pending, self._reward, phi)
            self._pending = phi
            self._reward = 0.0
        return action

    # -- learning ---------------------------------------------------------------------------

    def begin_dialogue(self) -> None:
        """Start a dialogue; a dialogue still open is ended first (as terminal)."""
        if self._open:
            self.end_dialogue()
        self._open = True
        self._pending = None
        self._reward = 0.0

    def observe(self, reward: float, done: bool = False) -> None:
        """The reward of the last action; ``done`` when the dialogue ended after it."""
        reward = float(reward)
        if not np.isfinite(reward):
            raise PolicyError(f"policy {self.name!r}: reward must be finite, got {reward!r}")
        self._reward += reward
        if done:
            self.end_dialogue()

    def end_dialogue(self) -> None:
        """End the dialogue: absorb the terminal transition (when training)."""
        if not self._open:
            return
        if self.training and self._pending is not None:  # a dialogue it acted in
            self.ktd.update(self._pending, self._reward)
            self.dialogues += 1
        self._open = False
        self._pending = None
        self._reward = 0.0

    @property
    def stats(self) -> dict[str, int]:
        """Training counters: dialogues learnt from, KTD updates, covariance repairs."""
        ktd = self.ktd.stats
        return {"dialogues": self.dialogues, "updates": ktd.updates, "repairs": ktd.repairs}

    # -- persistence ------------------------------------------------------------------------

    def save(self, path: Path | str) -> Path:
        """Save the policy (atomically; see `his.policy_file`)."""
        return save_policy(
            path,
            PolicyRecord(
                policy=self.name,
                signature=dict(self.signature),
                config=self.config,
                mean=np.array(self.ktd.mean),
                covariance=np.array(self.ktd.covariance),
                stats=dict(self.stats),
            ),
        )

    @classmethod
    def load(
        cls,
        path: Path | str,
        rng: np.random.Generator | None = None,
        training: bool = False,
        signature: Mapping[str, object] = SUMMARY_SIGNATURE,
        belief_aware: bool | None = None,
    ) -> LearntPolicy:
        """Rebuild a saved policy, greedy by default (``training=True`` resumes learning).

        Args:
            path: the policy file.
            rng: the tie-breaking generator (a file stores no random state).
            training: explore and learn, or act greedily.
            signature: the summary space of the manager that will run the policy.
            belief_aware: when given, the file must hold that kind of policy (a BA-LEARNT
                file is refused where LEARNT is asked for, and conversely).

        Raises:
            PolicyFileError: unreadable, corrupt or foreign file, another summary space, or
                another kind of policy than asked for.
        """
        record = load_policy(path, expected_signature=signature)
        if record.policy not in LEARNT_POLICIES:
            raise PolicyFileError(
                f"{path}: holds a {record.policy!r} policy, not one of "
                f"{', '.join(LEARNT_POLICIES)}"
            )
        aware = record.policy == "ba-learnt"
        if belief_aware is not None and bool(belief_aware) != aware:
            wanted = "ba-learnt" if belief_aware else "learnt"
            raise PolicyFileError(f"{path}: holds a {record.policy!r} policy, {wanted!r} was asked")
        policy = cls(aware, record.config, rng, training, signature)
        if policy.features.dimension != record.mean.shape[0]:
            raise PolicyFileError(
                f"{path}: corrupt policy file ({record.mean.shape[0]} weights, its config and "
                f"summary space give {policy.features.dimension})"
            )
        stats = record.stats
        policy.ktd = KTDSarsa(
            policy.features.dimension,
            record.config,
            mean=record.mean,
            covariance=record.covariance,
            stats=KTDStats(_count(stats, "updates"), _count(stats, "repairs")),
        )
        policy.dialogues = _count(stats, "dialogues")
        return policy


def _count(stats: Mapping[str, object], key: str) -> int:
    value = stats.get(key, 0)
    return value if isinstance(value, int) and not isinstance(value, bool) and value >= 0 else 0


def build_learnt_policy(
    belief_aware: bool = False,
    path: Path | str | None = None,
    *,
    config: KTDConfig | None = None,
    rng: np.random.Generator | None = None,
    training: bool | None = None,
    signature: Mapping[str, object] = SUMMARY_SIGNATURE,
) -> LearntPolicy:
    """The registry's factory: a fresh learnt policy, or a saved one when ``path`` is given.

    ``make_policy("ba-learnt", rng=rng)`` starts from scratch (training unless
    ``training=False``); ``make_policy("ba-learnt", path="policy.npz")`` loads one (greedy
    unless ``training=True``) and refuses a LEARNT file. The other arguments are
    `LearntPolicy`'s.
    """
    if path is not None:
        if config is not None:
            raise PolicyError(f"{path}: a saved policy brings its own config; do not pass one")
        return LearntPolicy.load(
            path, rng, training=bool(training), signature=signature, belief_aware=belief_aware
        )
    return LearntPolicy(
        belief_aware, config, rng, training=True if training is None else training,
        signature=signature,
    )


def make_learnt_policy(
    name: str,
    path: Path | str | None = None,
    *,
    config: KTDConfig | None = None,
    rng: np.random.Generator | None = None,
    training: bool | None = None,
    signature: Mapping[str, object] = SUMMARY_SIGNATURE,
) -> LearntPolicy:
    """``"learnt"``/``"ba-learnt"`` by name (`build_learnt_policy` with its registry entry)."""
    key = name.strip().lower()
    if key not in LEARNT_POLICIES:
        raise UnknownNameError("learnt policy", name, LEARNT_POLICIES)
    _, _, defaults = LEARNT_POLICIES[key]
    return build_learnt_policy(
        defaults["belief_aware"] is True, path, config=config, rng=rng, training=training,
        signature=signature,
    )


__all__ = ["LEARNT_POLICIES", "LearntPolicy", "build_learnt_policy", "make_learnt_policy"]
