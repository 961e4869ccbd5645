"""Configuration of online policy learning: one frozen dataclass, validated on construction.

Everything that shapes what a learnt policy learns lives here: the Kalman
Temporal Differences filter (Geist & Pietquin 2010), the Bonus-Greedy exploration that reads
its uncertainty, and the feature grid the linear value function is built on. A saved policy
stores this config (`as_dict`) so that `load` rebuilds exactly the learner that was trained.

The defaults are those of the literature where it gives one:

* ``prior_variance`` σ₀² = 10, the prior P₀ = σ₀²I of the reference KTD code: wide enough that
  the first rewards (−1 per turn, +20 on success) move θ̄ freely.
* ``process_noise`` η = 1e-5, a random walk on θ (P ← P + ηI): the user population and the
  policy change while learning, so old evidence must slowly lose weight. It also keeps P
  strictly positive-definite in directions the updates keep shrinking.
* ``observation_noise`` P_n = 1, the variance of a reward around θᵀh: one turn's cost.
* ``gamma`` 0.95, inside the study's 0.95–1: dialogues are episodic (no discount is needed for
  the returns to be finite) but a slight discount speeds the propagation of the final reward.
* ``bonus_beta`` β = 20, on the scale of the rewards (success = 20), as the spec asks: an action
  nothing is known about is worth trying once even if the best known one would succeed.
* ``bonus_beta0`` β₀ = 1: the bonus β·σ/(β₀ + σ) is ≈ β while σ_Q ≫ 1 (an untried action:
  σ_Q ≈ 8 under the prior with these features), halves at σ_Q = 1 (about one observation) and
  fades like β·σ_Q once σ_Q ≪ 1, so exploration dies out within tens of visits. The KTD papers
  leave β₀ to be tuned; 1 is the observation noise's standard deviation, the scale below which
  a difference in Q is not worth a turn.
* ``rbf_grid`` 5 and ``rbf_sigma`` 1/4: the 5×5 grid of Gaussian radial basis functions on
  (b(top), b(second)) with σ = 1/4, centres at 0, 1/4, …, 1.

``pd_floor`` and ``pd_check_every`` govern the guard that keeps P symmetric positive-definite
(see `his.ktd`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass

from his.config import strict_from_dict
from his.errors import PolicyError

PROCESS_NOISE_KINDS = ("additive", "multiplicative")


@dataclass(frozen=True)
class KTDConfig:
    """Hyperparameters of KTD-SARSA, Bonus-Greedy exploration and the RBF features.

    Attributes:
        prior_variance: σ₀², the prior covariance of θ is σ₀²I.
        process_noise: η, the random-walk noise added to P before each update.
        process_noise_kind: ``"additive"`` (P ← P + ηI, the default: it bounds P away from
            singular) or ``"multiplicative"`` (P ← (1 + η)P, a forgetting factor).
        observation_noise: P_n, the variance of a reward around θᵀh.
        gamma: the discount γ of the SARSA observation h = φ(s,a) − γφ(s′,a′).
        bonus_beta: β, the largest exploration bonus (reward units).
        bonus_beta0: β₀, the σ_Q at which the bonus is half of β.
        rbf_grid: the number of RBF centres per axis of (b(top), b(second)).
        rbf_sigma: the width σ of each Gaussian RBF exp(−‖b − c‖² / 2σ²).
        pd_floor: the smallest eigenvalue P is repaired to when it loses positive
            definiteness (relative to nothing: P is in squared reward units).
        pd_check_every: every this many updates a Cholesky factorisation checks that P is
            still positive-definite (0 = never; the per-update diagonal check always runs).
    """

    prior_variance: float = 10.0
    process_noise: float = 1e-5
    process_noise_kind: str = "additive"
    observation_noise: float = 1.0
    gamma: float = 0.95
    bonus_beta: float = 20.0
    bonus_beta0: float = 1.0
    rbf_grid: int = 5
    rbf_sigma: float = 0.25
    pd_floor: float = 1e-9
    pd_check_every: int = 1000

    def __post_init__(self) -> None:
        positive = ("prior_variance", "observation_noise", "bonus_beta0", "rbf_sigma", "pd_floor")
        for name in positive:
            value = getattr(self, name)
            if not _is_number(value) or value <= 0:
                raise PolicyError(f"KTDConfig.{name}: expected a number > 0, got {value!r}")
        for name in ("process_noise", "bonus_beta"):
            value = getattr(self, name)
            if not _is_number(value) or value < 0:
                raise PolicyError(f"KTDConfig.{name}: expected a number >= 0, got {value!r}")
        if not _is_number(self.gamma) or not 0.0 <= self.gamma <= 1.0:
            raise PolicyError(f"KTDConfig.gamma: expected a number in [0, 1], got {self.gamma!r}")
        if self.process_noise_kind not in PROCESS_NOISE_KINDS:
            raise PolicyError(
                f"KTDConfig.process_noise_kind: expected one of {', '.join(PROCESS_NOISE_KINDS)}, "
                f"got {self.process_noise_kind!r}"
            )
        if not _is_int(self.rbf_grid) or self.rbf_grid < 1:
            raise PolicyError(
                f"KTDConfig.rbf_grid: expected an integer >= 1, got {self.rbf_grid!r}"
            )
        if not _is_int(self.pd_check_every) or self.pd_check_every < 0:
            raise PolicyError(
                f"KTDConfig.pd_check_every: expected an integer >= 0, got {self.pd_check_every!r}"
            )

    def as_dict(self) -> dict[str, object]:
        """The fields as plain values (stored in a saved policy)."""
        return asdict(self)

    @classmethod
    def from_dict(cls, data: Mapping[str, object]) -> KTDConfig:
        """The inverse of `as_dict`; unknown keys are an error, not silently ignored."""
        return strict_from_dict(cls, data, PolicyError)


def _is_number(value: object) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _is_int(value: object) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


__all__ = ["KTDConfig", "PROCESS_NOISE_KINDS"]
