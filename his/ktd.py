"""Kalman Temporal Differences for a linear Q-function (KTD-SARSA, Geist & Pietquin 2010).

The value function is linear, Q_θ(s,a) = θᵀφ(s,a), and θ is not a point estimate but a
Gaussian belief θ ~ N(θ̄, P). Each SARSA transition (s, a, r, s′, a′) is an observation of θ:

    r = θᵀh + noise,   h = φ(s,a) − γφ(s′,a′)   (h = φ(s,a) when the dialogue ended),

and a Kalman filter updates the belief. For a linear Q the unscented transform of KTD is exact,
so the update is in closed form:

    r̂ = θ̄ᵀh,  P_r = hᵀPh + P_n,  K = Ph / P_r,  θ̄ ← θ̄ + K(r − r̂),  P ← P − P_r KKᵀ,

after a random-walk prediction step P ← P + ηI. Keeping P is what makes KTD worth its O(n²)
cost over plain TD: it gives sample efficiency (each observation is weighed by what is already
known) and the variance σ²_Q(s,a) = φᵀPφ that Bonus-Greedy exploration needs.

Numerics. P − P_r KKᵀ is computed as P − vvᵀ with v = Ph/√P_r, an outer product of one vector
with itself, so P stays *exactly* symmetric (floating-point products commute) with no explicit
symmetrisation. The update is positive semi-definite in exact arithmetic (its variance along h
is hᵀPh·P_n/P_r > 0), and the additive process noise lifts every eigenvalue by η each step, so
rounding cannot make it indefinite in ordinary use. Should it happen anyway (a corrupted P, an
extreme feature scale), two guards repair it by eigenvalue clipping: a per-update check of the
diagonal and of hᵀPh (O(n)), and a Cholesky factorisation every ``pd_check_every`` updates.
Joseph form would not help here: for a rank-one observation it reduces algebraically to the
same P − uuᵀ/P_r, only at O(n³) if written as the matrix sandwich.

The update exploits the sparsity of h: with one feature block per summary action, h is non-zero
on at most two blocks, so Ph costs O(n·k) for k non-zeros instead of O(n²); the rank-one
downdate is O(n²), memory-bound, and dominates (benchmarks/bench_ktd.py).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from his.errors import PolicyError
from his.learning_config import KTDConfig


@dataclass(frozen=True)
class KTDStats:
    """Counters of a filter's life, saved with a policy so training can be audited.

    Attributes:
        updates: observations absorbed.
        repairs: times P had to be repaired back to positive-definite (should stay 0).
    """

    updates: int = 0
    repairs: int = 0


class KTDSarsa:
    """A Gaussian belief N(θ̄, P) over the weights of a linear Q-function, updated by KTD.

    Args:
        dimension: the number of weights n (the length of φ(s,a)).
        config: the hyperparameters (σ₀², η, P_n, γ and the PD guard's).
        mean: θ̄ to start from (a loaded policy); default zeros.
        covariance: P to start from; default σ₀²I. It must be symmetric (it is symmetrised
            and repaired if it is not positive-definite).
        stats: the counters to continue from.

    >>> ktd = KTDSarsa(2, KTDConfig())
    >>> _ = ktd.update(np.array([1.0, 0.0]), reward=5.0)
    >>> round(ktd.value(np.array([1.0, 0.0])), 2)  # 10/11 of the way from 0 to 5
    4.55
    """

    def __init__(
        self,
        dimension: int,
        config: KTDConfig,
        *,
        mean: np.ndarray | None = None,
        covariance: np.ndarray | None = None,
        stats: KTDStats | None = None,
    ) -> None:
        if not isinstance(dimension, int) or isinstance(dimension, bool) or dimension < 1:
            raise PolicyError(f"KTDSarsa: dimension must be an integer >= 1, got {dimension!r}")
        self.config = config
        self.dimension = dimension
        if mean is None:
            self._mean = np.zeros(dimension)
        else:
            self._mean = np.array(mean, dtype=float).reshape(-1)
            if self._mean.shape != (dimension,):
                raise PolicyError(
                    f"KTDSarsa: mean has shape {self._mean.shape}, expected ({dimension},)"
                )
        if covariance is None:
            self._cov = np.eye(dimension) * config.prior_variance
        else:
            self._cov = np.array(covariance, dtype=float)
            if self._cov.shape != (dimension, dimension):
                raise PolicyError(
                    f"KTDSarsa: covariance has shape {self._cov.shape}, "
                    f"expected ({dimension}, {dimension})"
                )
        if not (np.all(np.isfinite(self._mean)) and np.all(np.isfinite(self._cov))):
            raise PolicyError("KTDSarsa: mean or covariance holds NaN or infinite values")
        stats = stats or KTDStats()
        self._updates = stats.updates
        self._repairs = stats.repairs
        # The rank-one downdate runs over row chunks whose temporary stays in cache (~256 kB):
        # one pass over P instead of two (it is memory-bound: P is 2.6 MB at n = 572).
        self._chunk = max(8, (1 << 15) // dimension)
        self._buffer = np.empty((min(self._chunk, dimension), dimension))
        self._diagonal = np.einsum("ii->i", self._cov)  # a writable view of P's diagonal
        if covariance is not None:
            self._cov += self._cov.T
            self._cov *= 0.5
            if not self.is_positive_definite():
                self.repair()

    # -- the belief -------------------------------------------------------------------------

    @property
    def mean(self) -> np.ndarray:
        """θ̄ (a read-only view: update the filter through `update`/`observe` only)."""
        view = self._mean.view()
        view.flags.writeable = False
        return view

    @property
    def covariance(self) -> np.ndarray:
        """P (a read-only view)."""
        view = self._cov.view()
        view.flags.writeable = False
        return view

    @property
    def stats(self) -> KTDStats:
        """How many updates the filter absorbed and how many repairs P needed."""
        return KTDStats(self._updates, self._repairs)

    def value(self, phi: np.ndarray) -> float:
        """Q̄ = θ̄ᵀφ, the mean value of one feature vector."""
        return float(self._mean @ phi)

    def values(self, phis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Mean values θ̄ᵀφ and standard deviations √(φᵀPφ) of the rows of ``phis``.

        The general (dense) form; `block_values` is the fast one for block features.
        """
        phis = np.atleast_2d(phis)
        means = phis @ self._mean
        variances = np.einsum("ki,ij,kj->k", phis, self._cov, phis)
        return means, np.sqrt(np.maximum(variances, 0.0))

    def block_values(
        self, psi: np.ndarray, blocks: np.ndarray, block_size: int
    ) -> tuple[np.ndarray, np.ndarray]:
        """Mean values and standard deviations of φ(s,b) for the action blocks ``blocks``.

        With φ(s,b) = ψ(s) placed in block b and zeros elsewhere, Q̄(s,b) = θ̄_bᵀψ and
        σ²_Q(s,b) = ψᵀP_bbψ read one block of θ̄ and one diagonal block of P each: O(k·d²)
        for k actions of block size d, instead of O(k·n²) for dense vectors.
        """
        blocks = np.asarray(blocks, dtype=np.intp)
        count = self.dimension // block_size
        means = self._mean.reshape(count, block_size)[blocks] @ psi
        grid = self._cov.reshape(count, block_size, count, block_size)
        diagonal_blocks = grid[blocks, :, blocks, :]  # (k, d, d)
        variances = np.einsum("kij,i,j->k", diagonal_blocks, psi, psi)
        return means, np.sqrt(np.maximum(variances, 0.0))

    # -- learning ---------------------------------------------------------------------------

    def update(self, phi: np.ndarray, reward: float, next_phi: np.ndarray | None = None) -> float:
        """Absorb one SARSA transition; returns the temporal-difference error r − r̂.

        Args:
            phi: φ(s,a), the features of the state and the action taken.
            reward: r, the reward received for that action.
            next_phi: φ(s′,a′), the features of the next state and the action chosen there;
                None when the dialogue ended after a (no γ term at the end).
        """
        if next_phi is None:
            h = np.asarray(phi, dtype=float)
        else:
            h = np.asarray(phi, dtype=float) - self.config.gamma * np.asarray(next_phi, dtype=float)
        return self.observe(h, reward)

    def observe(self, h: np.ndarray, reward: float) -> float:
        """The Kalman update for one linear observation r = θᵀh + noise (returns r − r̂)."""
        if h.shape != (self.dimension,):
            raise PolicyError(
                f"KTDSarsa: observation vector has shape {h.shape}, expected ({self.dimension},)"
            )
        reward = float(reward)
        if not np.isfinite(reward):
            raise PolicyError(f"KTDSarsa: reward must be finite, got {reward!r}")
        self._predict()
        index = np.flatnonzero(h)
        if index.size == 0:
            self._updates += 1
            return reward
        h_nz = h[index]
        u = h_nz @ self._cov[index]  # P h (= hᵀP: P is exactly symmetric; rows gather fast)
        spread = float(h_nz @ u[index])  # hᵀ P h
        if not np.isfinite(spread) or spread < 0.0:
            self.repair()
            u = h_nz @ self._cov[index]
            spread = float(h_nz @ u[index])
        innovation_variance = spread + self.config.observation_noise  # P_r
        error = reward - float(self._mean[index] @ h_nz)  # r − r̂
        self._mean += u * (error / innovation_variance)  # θ̄ + K(r − r̂), K = Ph/P_r
        self._downdate(u / np.sqrt(innovation_variance))  # P − P_r KKᵀ = P − vvᵀ
        self._updates += 1
        if self._diagonal.min() <= 0.0 or (
            self.config.pd_check_every and self._updates % self.config.pd_check_every == 0
            and not self.is_positive_definite()
        ):
            self.repair()
        return error

    def _downdate(self, v: np.ndarray) -> None:
        """P ← P − vvᵀ, exactly symmetric (v_i·v_j == v_j·v_i in floating point)."""
        n, chunk = self.dimension, self._chunk
        for start in range(0, n, chunk):
            stop = min(start + chunk, n)
            rows = self._buffer[: stop - start]
            np.multiply(v[start:stop, None], v, out=rows)
            np.subtract(self._cov[start:stop], rows, out=self._cov[start:stop])

    def _predict(self) -> None:
        """The random-walk prediction step: P ← P + ηI (or (1 + η)P)."""
        eta = self.config.process_noise
        if eta == 0.0:
            return
        if self.config.process_noise_kind == "additive":
            self._diagonal += eta
        else:
            self._cov *= 1.0 + eta

    # -- the positive-definiteness guard ----------------------------------------------------

    def is_positive_definite(self) -> bool:
        """Whether P is (numerically) positive-definite: a Cholesky factorisation succeeds."""
        try:
            np.linalg.cholesky(self._cov)
        except np.linalg.LinAlgError:
            return False
        return True

    def repair(self) -> None:
        """Restore P to symmetric positive-definite by clipping its eigenvalues at the floor.

        Eigen-clipping gives the nearest symmetric matrix (in Frobenius norm) with eigenvalues
        ≥ ``pd_floor``: it keeps every direction the filter learnt and only undoes the
        rounding that pushed some variance below zero.
        """
        symmetric = (self._cov + self._cov.T) * 0.5
        if not np.all(np.isfinite(symmetric)):
            raise PolicyError("KTDSarsa: the covariance diverged to NaN or infinity")
        eigenvalues, vectors = np.linalg.eigh(symmetric)
        np.maximum(eigenvalues, self.config.pd_floor, out=eigenvalues)
        repaired = (vectors * eigenvalues) @ vectors.T
        repaired += repaired.T
        repaired *= 0.5
        self._cov[...] = repaired
        self._repairs += 1


__all__ = ["KTDSarsa", "KTDStats"]
