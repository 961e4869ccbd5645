"""Features of the linear Q-function: one block per summary action.

φ(s,a) puts a state feature vector ψ(s) in the block of action a and zeros in the others, so
Q(s,a) = θ_aᵀψ(s): each summary action has its own weights over the same description of the
state. ψ(s) is

* a bias (1), the value of the action whatever the state;
* a grid of Gaussian radial basis functions exp(−‖(b_top, b_second) − c‖² / 2σ²) on the two
  continuous summary values (5×5 centres on [0, 1]², σ = 1/4 by default), so Q can bend with
  the belief (execute is good at b_top = 0.95 and bad at 0.4) without a hand-chosen threshold;
* the one-hot codes of the discrete summary values (last user act, p-, h-, d-status).

The layout is derived from `his.summary.SUMMARY_SIGNATURE` and read through
`SummaryState.vector()` (the two beliefs, then the one-hot codes, in the signature's order),
which is the summary space's contract with learnt policies: nothing here names a field.
With the default signature ψ has 52 entries and θ 11 × 52 = 572.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Protocol

import numpy as np

from his.errors import PolicyError
from his.learning_config import KTDConfig

_NOT_DISCRETE = frozenset({"version", "continuous", "actions"})


class SummaryVector(Protocol):
    """What the features read of a summary state (`his.summary.SummaryState` is one)."""

    def vector(self) -> np.ndarray:
        """The two beliefs, then the one-hot codes of the discrete values."""
        ...


class FeatureMap:
    """ψ(s) and φ(s,a) for one summary space, vectorised with numpy.

    Args:
        actions: the summary actions, in the order of their blocks.
        discrete_sizes: the number of values of each discrete summary field, in the order
            `SummaryState.vector` lays them out.
        config: the RBF grid and width (``rbf_grid``, ``rbf_sigma``).

    >>> fm = FeatureMap(("ask", "stop"), (3,), KTDConfig())
    >>> fm.block_size, fm.dimension
    (29, 58)
    """

    def __init__(
        self, actions: Sequence[str], discrete_sizes: Sequence[int], config: KTDConfig
    ) -> None:
        if not actions or len(set(actions)) != len(actions):
            raise PolicyError(
                f"FeatureMap: actions must be distinct and non-empty, got {actions!r}"
            )
        self.actions = tuple(actions)
        self.discrete_sizes = tuple(int(n) for n in discrete_sizes)
        self.rbf_grid = config.rbf_grid
        self.rbf_sigma = config.rbf_sigma
        centres = np.linspace(0.0, 1.0, config.rbf_grid) if config.rbf_grid > 1 else np.zeros(1)
        top, second = np.meshgrid(centres, centres, indexing="ij")
        self._centres = np.stack([top.ravel(), second.ravel()], axis=1)  # (g², 2)
        self._inv_two_sigma2 = 1.0 / (2.0 * config.rbf_sigma**2)
        self.vector_size = 2 + sum(self.discrete_sizes)
        self.block_size = 1 + len(self._centres) + sum(self.discrete_sizes)
        self.dimension = self.block_size * len(self.actions)
        self._index = {name: i for i, name in enumerate(self.actions)}

    @classmethod
    def from_signature(cls, signature: Mapping[str, object], config: KTDConfig) -> FeatureMap:
        """The feature map of a summary space described by its signature.

        The signature must name two continuous values and list the summary actions; every
        other entry but ``version`` is a discrete field with its tuple of values.
        """
        continuous = signature.get("continuous")
        if not isinstance(continuous, Sequence) or len(continuous) != 2:
            raise PolicyError(
                f"FeatureMap: the summary signature must name 2 continuous values, "
                f"got {continuous!r}"
            )
        actions = signature.get("actions")
        if not isinstance(actions, Sequence) or isinstance(actions, str):
            raise PolicyError(f"FeatureMap: the summary signature lists no actions: {actions!r}")
        sizes = []
        for key, values in signature.items():
            if key in _NOT_DISCRETE:
                continue
            if not isinstance(values, Sequence) or isinstance(values, str):
                raise PolicyError(
                    f"FeatureMap: summary field {key!r} must list its values, got {values!r}"
                )
            sizes.append(len(values))
        return cls(tuple(actions), sizes, config)

    # -- state features ---------------------------------------------------------------------

    def rbf(self, b_top: np.ndarray | float, b_second: np.ndarray | float) -> np.ndarray:
        """The RBF activations of one or many (b_top, b_second) points, shape (..., g²)."""
        points = np.stack([np.asarray(b_top, float), np.asarray(b_second, float)], axis=-1)
        squared = ((points[..., None, :] - self._centres) ** 2).sum(axis=-1)
        activations: np.ndarray = np.exp(-squared * self._inv_two_sigma2)
        return activations

    def encode_vectors(self, vectors: np.ndarray) -> np.ndarray:
        """ψ of many summary vectors at once: (m, vector_size) → (m, block_size)."""
        vectors = np.atleast_2d(np.asarray(vectors, dtype=float))
        if vectors.shape[1] != self.vector_size:
            raise PolicyError(
                f"FeatureMap: a summary vector has {vectors.shape[1]} entries, this summary "
                f"space has {self.vector_size}"
            )
        out = np.empty((vectors.shape[0], self.block_size))
        out[:, 0] = 1.0
        grid = len(self._centres)
        out[:, 1 : 1 + grid] = self.rbf(vectors[:, 0], vectors[:, 1])
        out[:, 1 + grid :] = vectors[:, 2:]
        return out

    def state_features(self, state: SummaryVector) -> np.ndarray:
        """ψ(s), the block every action shares."""
        psi: np.ndarray = self.encode_vectors(state.vector())[0]
        return psi

    # -- state-action features --------------------------------------------------------------

    def action_index(self, action: str) -> int:
        """The block of a summary action."""
        try:
            return self._index[action]
        except KeyError:
            raise PolicyError(
                f"FeatureMap: unknown summary action {action!r} (known: {', '.join(self.actions)})"
            ) from None

    def place(self, psi: np.ndarray, action: str) -> np.ndarray:
        """φ(s,a) from ψ(s): ψ in the block of ``action``, zeros elsewhere."""
        phi = np.zeros(self.dimension)
        start = self.action_index(action) * self.block_size
        phi[start : start + self.block_size] = psi
        return phi

    def features(self, state: SummaryVector, action: str) -> np.ndarray:
        """φ(s,a)."""
        return self.place(self.state_features(state), action)

    def describe(self) -> dict[str, object]:
        """The layout as plain values (saved with a policy, checked on load)."""
        return {
            "actions": list(self.actions),
            "discrete_sizes": list(self.discrete_sizes),
            "rbf_grid": self.rbf_grid,
            "rbf_sigma": self.rbf_sigma,
            "block_size": self.block_size,
            "dimension": self.dimension,
        }


__all__ = ["FeatureMap", "SummaryVector"]
