"""Public value types of the reasoner: a body's pose, an agent's pose, an update's report."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Pose:
    """Where a body is: its footprint centre at its bottom (x, y, z) and its yaw in degrees.

    >>> Pose(1.0, 2.0, 0.75, 90.0).xyz
    (1.0, 2.0, 0.75)
    """

    x: float
    y: float
    z: float
    yaw_deg: float = 0.0

    @property
    def xyz(self) -> tuple[float, float, float]:
        """The position as a tuple."""
        return (self.x, self.y, self.z)

    def array(self) -> np.ndarray:
        """``[x, y, z, yaw_rad]``, the reasoner's internal form."""
        return np.array([self.x, self.y, self.z, math.radians(self.yaw_deg)])

    @classmethod
    def from_array(cls, values: np.ndarray) -> Pose:
        """The inverse of `array`."""
        return cls(float(values[0]), float(values[1]), float(values[2]),
                   float(math.degrees(values[3])))


@dataclass(frozen=True)
class AgentPose:
    """An agent's position, heading and perception parameters (what a renderer draws)."""

    name: str
    is_robot: bool
    x: float
    y: float
    yaw_deg: float
    pitch_deg: float
    head_height: float
    fov_deg: float
    view_range_m: float
    reach_m: float
    room: str | None


@dataclass(frozen=True)
class UpdateReport:
    """What one `GeometricReasoner.update` changed.

    Attributes:
        step, cause: as passed to `update` (they are the provenance written to the KB).
        robot_changed: subjects whose facts in the robot's graph were rewritten (bodies whose
            isOn/isIn/isNextTo changed, agents whose sees/reaches changed).
        perceived: per human, the subjects whose facts were written to her graph by perception.
        withdrawn: per human, the objects whose belief was withdrawn.
        rays: rays cast in this update.
        backend: the ray backend in use ("embree" or "python").
        elapsed_s: wall time of the update, knowledge base writes included.
    """

    step: int
    cause: str
    robot_changed: tuple[str, ...] = ()
    perceived: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    withdrawn: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    rays: int = 0
    backend: str = ""
    elapsed_s: float = 0.0

    @property
    def changed(self) -> bool:
        """Whether anything was written to the knowledge base."""
        return bool(self.robot_changed or any(self.perceived.values())
                    or any(self.withdrawn.values()))
