"""The mutable state of an agent: where she stands, where she looks, what she can perceive."""

from __future__ import annotations

import math

import numpy as np

from reasoner.config import GeometryConfig
from reasoner.errors import ReasonerError
from reasoner.restorable import ARRAY, CONSTANT, KEEP, restorable, saved_as
from reasoner.spec import AgentSpec
from reasoner.visibility import Viewer, gaze_vector


@restorable
class AgentState:
    """One agent now (angles in radians); unset perception parameters come from the config."""

    name: str = saved_as(CONSTANT)
    is_robot: bool = saved_as(CONSTANT)
    xy: np.ndarray = saved_as(ARRAY)  # (2,) where she stands
    yaw: float = saved_as(KEEP)  # where she looks
    pitch: float = saved_as(KEEP)
    head: float = saved_as(CONSTANT)  # the height of her eyes
    fov_deg: float = saved_as(CONSTANT)
    view_range: float = saved_as(CONSTANT)
    reach: float = saved_as(CONSTANT)

    @classmethod
    def from_spec(cls, spec: AgentSpec, config: GeometryConfig) -> AgentState:
        """The agent as a scenario describes it.

        Raises:
            ReasonerError: a perception parameter is out of range.
        """
        agent = cls(
            name=spec.name, is_robot=spec.is_robot,
            xy=np.array(spec.position_xy, dtype=float),
            yaw=math.radians(spec.yaw_deg), pitch=math.radians(spec.pitch_deg),
            head=spec.head_height if spec.head_height is not None else config.head_height_m,
            fov_deg=spec.fov_deg if spec.fov_deg is not None else config.fov_deg,
            view_range=(spec.view_range_m if spec.view_range_m is not None
                        else config.view_range_m),
            reach=spec.reach_m if spec.reach_m is not None else config.reach_m,
        )
        if len(agent.xy) != 2:
            raise ReasonerError(
                f"agents.{spec.name}.position: expected [x, y], got {list(agent.xy)}"
            )
        if not (agent.head > 0 and 0 < agent.fov_deg <= 360 and agent.view_range > 0
                and agent.reach >= 0):
            raise ReasonerError(
                f"agents.{spec.name}: head_height, fov_deg (0-360], view_range_m must be > 0 "
                f"and reach_m >= 0"
            )
        return agent

    @property
    def eye(self) -> np.ndarray:
        """The head's position."""
        return np.array([self.xy[0], self.xy[1], self.head])

    def viewer(self) -> Viewer:
        """Her eye for the visibility code."""
        return Viewer(self.eye, gaze_vector(self.yaw, self.pitch),
                      math.radians(self.fov_deg) / 2, self.view_range)
