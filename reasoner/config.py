"""Every threshold of the geometric reasoner, in one frozen, serialisable dataclass.

The defaults are the reference values of SPARK/TOASTER: a 5 cm tolerance
for isOn, a 120 degree view cone reaching 8 m, reachability within 1 m. Making them fields rather
than module constants lets an experiment sweep them and a saved run record them.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any, Literal

from reasoner.errors import ReasonerError

RayBackend = Literal["auto", "embree", "python"]
_BACKENDS = ("auto", "embree", "python")


@dataclass(frozen=True)
class GeometryConfig:
    """Thresholds and switches of the geometry (metres, degrees).

    Attributes:
        on_tolerance_m: isOn holds when A's centre is over B's top footprint and
            ``|A.zmin - B.zmax|`` is below this.
        next_to_factor: isNextTo holds between two things on the same level when their horizontal
            centre distance is below ``(e_A + e_B) / 2 + next_to_factor * min(e_A, e_B)``, ``e``
            being the larger side of a footprint: neighbours a fraction of their own size apart,
            so two mugs must be closer than two tables.
        next_to_level_m: "same level" means bottoms less than this apart.
        fov_deg: default full angle of an agent's view cone (circular, around the gaze).
        view_range_m: default distance beyond which an agent sees nothing.
        reach_m: default reach, measured from the agent's body axis (FCL distance).
        visible_fraction: a thing is seen when at least this fraction of its sample points is in
            the cone, in range and in line of sight.
        samples_per_object: sample points per thing (centre, face centres, corners, then
            deterministic interior points).
        sample_shrink: sample points sit at this fraction of the half-extents, inside the surface,
            so that a point never lies exactly on a face it shares with its support.
        occlusion_epsilon_m: a hit less than this before the target's bounding box still counts as
            the target (faces shared with a support, float32 rounding in embree).
        head_height_m: default head height of an agent.
        reach_probe_radius_m: radius of the vertical capsule that stands for the body axis in FCL.
        wall_thickness: thickness of generated walls (centred on the room boundary).
        wall_height_m: height of generated walls; None: each room's own height.
        floor_thickness_m: thickness of each room's floor slab, below z = 0.
        door_height_m: default door height (a lintel closes the wall above).
        same_place_m: a believed pose within this distance of the true one is "there" (no
            withdrawal, no perception needed).
        carry_contents: moving a support or container moves what rests on / in it, in the true
            world and in a human's believed world.
        open_container_reveals: what is in an open container is seen whenever the container is
            (an open container hides nothing that can be seen when it can).
        humans_know_furniture: every human perceives every piece of furniture at the first update
            (furniture does not move, people know their home); otherwise only when she sees it.
        agent_room_facts: the robot's graph also says which room each agent is in.
        ray_backend: "embree" (embreex, fast), "python" (trimesh's ray_triangle, slow, for the
            benchmark) or "auto" (embree when importable).
        cold_rebuild_fraction: bodies that moved since the ray scene was built go into a small
            scene of their own; when it holds more than this fraction of the big one's
            triangles, everything is rebuilt (a speed knob: results do not depend on it).
        transition_memo_mb: the memory (roughly, in MiB) each part of the reasoner (the sight,
            the true facts, every believed world's facts) may use to remember the refreshes it
            computed, so that a refresh from a state it was in before, with the same poses, is
            restored instead of computed (a simulation replays the same commands from the same
            world: `reasoner.memo`); 0 remembers nothing (a speed knob: results do not depend
            on it).
    """

    on_tolerance_m: float = 0.05
    next_to_factor: float = 1.0
    next_to_level_m: float = 0.1
    fov_deg: float = 120.0
    view_range_m: float = 8.0
    reach_m: float = 1.0
    visible_fraction: float = 0.2
    samples_per_object: int = 16
    sample_shrink: float = 0.85
    occlusion_epsilon_m: float = 0.02
    head_height_m: float = 1.6
    reach_probe_radius_m: float = 0.05
    wall_thickness: float = 0.1
    wall_height_m: float | None = None
    floor_thickness_m: float = 0.02
    door_height_m: float = 2.0
    same_place_m: float = 0.05
    carry_contents: bool = True
    open_container_reveals: bool = True
    humans_know_furniture: bool = True
    agent_room_facts: bool = True
    ray_backend: RayBackend = "auto"
    cold_rebuild_fraction: float = 0.1
    transition_memo_mb: float = 8.0

    def __post_init__(self) -> None:
        if self.ray_backend not in _BACKENDS:
            raise ReasonerError(
                f"GeometryConfig.ray_backend: expected one of {', '.join(_BACKENDS)}, "
                f"got {self.ray_backend!r}"
            )
        positive = ("on_tolerance_m", "view_range_m", "reach_m", "wall_thickness",
                    "head_height_m", "floor_thickness_m", "door_height_m")
        for name in positive:
            if not getattr(self, name) > 0:
                raise ReasonerError(
                    f"GeometryConfig.{name}: expected > 0, got {getattr(self, name)}"
                )
        if self.wall_height_m is not None and not self.wall_height_m > 0:
            raise ReasonerError(
                f"GeometryConfig.wall_height_m: expected > 0 or None, got {self.wall_height_m}"
            )
        if not 0 < self.fov_deg <= 360:
            raise ReasonerError(f"GeometryConfig.fov_deg: expected in (0, 360], got {self.fov_deg}")
        if not 0 < self.visible_fraction <= 1:
            raise ReasonerError(
                f"GeometryConfig.visible_fraction: expected in (0, 1], got {self.visible_fraction}"
            )
        if not 0 < self.sample_shrink <= 1:
            raise ReasonerError(
                f"GeometryConfig.sample_shrink: expected in (0, 1], got {self.sample_shrink}"
            )
        if not self.transition_memo_mb >= 0:
            raise ReasonerError(
                f"GeometryConfig.transition_memo_mb: expected >= 0, got {self.transition_memo_mb}"
            )
        if self.samples_per_object < 1:
            raise ReasonerError(
                f"GeometryConfig.samples_per_object: expected >= 1, got {self.samples_per_object}"
            )

    def as_dict(self) -> dict[str, Any]:
        """The fields as a JSON-ready dict (to record a run's geometry)."""
        return asdict(self)
