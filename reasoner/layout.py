"""The fixed description of every body, as arrays indexed like the reasoner's body list.

Only poses change while a scenario plays (and whether a container is open), so everything else
about a body is computed once here and shared by the true world and every human's believed world.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from reasoner.spec import BodySpec, RoomSpec


@dataclass(frozen=True, eq=False)
class Layout:
    """Per-body constants (``N`` bodies, ``R`` rooms)."""

    names: tuple[str, ...]
    is_object: np.ndarray  # (N,) bool: movable object (else furniture)
    half: np.ndarray  # (N, 3) local half-extents
    round: np.ndarray  # (N,) bool: disc footprint
    container: np.ndarray  # (N,) bool
    fixed_room: np.ndarray  # (N,) int: furniture's room (spec), -1 for objects
    room_names: tuple[str, ...]
    room_min: np.ndarray  # (R, 2)
    room_max: np.ndarray  # (R, 2)

    @classmethod
    def build(cls, bodies: Sequence[BodySpec], rooms: Sequence[RoomSpec]) -> Layout:
        """Arrays of a scene's bodies and rooms."""
        room_names = tuple(room.name for room in rooms)
        room_index = {name: i for i, name in enumerate(room_names)}
        return cls(
            names=tuple(body.name for body in bodies),
            is_object=np.array([body.kind == "object" for body in bodies], dtype=bool),
            half=np.array([body.shape.half_extents for body in bodies], dtype=float).reshape(-1, 3),
            round=np.array([body.shape.round_footprint for body in bodies], dtype=bool),
            container=np.array([body.container_open is not None for body in bodies], dtype=bool),
            fixed_room=np.array(
                [room_index[body.room] if body.kind == "furniture" and body.room else -1
                 for body in bodies], dtype=int),
            room_names=room_names,
            room_min=np.array([room.min_xy for room in rooms], dtype=float).reshape(-1, 2),
            room_max=np.array([room.max_xy for room in rooms], dtype=float).reshape(-1, 2),
        )

    def __len__(self) -> int:
        return len(self.names)

    # cached: the relations read them at every refresh
    @cached_property
    def volume(self) -> np.ndarray:
        """Bounding-box volume of each body (innermost container = smallest)."""
        return 8.0 * self.half.prod(axis=1)

    @cached_property
    def extent(self) -> np.ndarray:
        """The larger side of each footprint (the size isNextTo's bound is relative to)."""
        return 2.0 * self.half[:, :2].max(axis=1)

    @cached_property
    def footprint_radius(self) -> np.ndarray:
        """The radius of each footprint's bounding circle, whatever the yaw."""
        return np.hypot(self.half[:, 0], self.half[:, 1])

    @cached_property
    def containers(self) -> np.ndarray:
        """The indices of the containers."""
        return np.flatnonzero(self.container)
