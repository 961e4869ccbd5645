"""``bahis render``: a floor plan of the place, and optionally one human's believed world.

A picture says at once what a table of facts hides: who can see what, what is where, and, with
``agent=``, where that human *believes* each object is — a dashed outline at the believed place,
joined by an arrow to the true one when they differ. Made to be read at a glance:

- a legend (outside the plan) names every kind of mark;
- every human has her own colour (the robot purple), used for her marker, name, view and beliefs;
- a view is what she can actually see: the view cone cut where rays from her head meet a wall
  (`visible_polygon`), so it stops at walls and goes through doors;
- every object is labelled; labels are placed one by one (room names, furniture, agents, then
  objects) at the first of a ring of positions whose box overlaps no label placed before, with
  a thin leader line when a label had to move away from its object (the colours, the labels
  and their placement are `scenarios.app.layout`'s, shared with the page of ``bahis serve``);
- objects smaller than `MIN_MARK_FRACTION` of the plan are drawn at that size, so a cup stays
  visible beside a bed.

`draw_floor_plan` returns the figure with what was drawn (`FloorPlan`: legend entries, colours,
view polygons, label boxes), for tests and for callers who want to draw more on it.
"""

from __future__ import annotations

import io
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from scenarios.app.layout import (
    HUMAN_COLOURS,
    LINE_SPACING,
    ROBOT_COLOUR,
    Box,
    LabelPlacer,
    LabelRequest,
    Offset,
    agent_colours,
    drawn_objects,
    human_colours,
    leader_end,
    needs_leader,
    plan_labels,
)
from scenarios.errors import ScenarioError
from scenarios.files import atomic_write_bytes
from scenarios.world.situation import Situation

FALLBACK_COLOUR = "0.55"
FURNITURE_COLOUR = "#d9c7a7"
MIN_MARK_FRACTION = 0.012
"""The smallest side an object is drawn with, as a share of the plan's larger side."""
VIEW_RAYS = 241
"""Rays cast across a view cone to find where walls cut it."""


def _colour(situation: Situation, name: str) -> str:
    """The object's colour attribute when its word is a colour matplotlib knows, else grey."""
    from matplotlib.colors import is_color_like

    domain = situation.scenario.domain
    colour_range = domain.attribute("hasColor").range
    for attribute, value in situation.kb.attributes_of(name).items():
        if domain.attributes[attribute].range != colour_range:
            continue
        for word in domain.attributes[attribute].value(value).words.all():
            if is_color_like(word.replace(" ", "")):
                return word.replace(" ", "")
    return FALLBACK_COLOUR


# -- what she can see -------------------------------------------------------------------------
def wall_segments(walls: Iterable[Any], eye_height: float) -> np.ndarray:
    """``(M, 2, 2)`` floor-plan edges of the wall boxes that stand at ``eye_height`` (a lintel
    above a door does not: one sees through the door)."""
    segments = []
    for wall in walls:
        (cx, cy, cz), (sx, sy, sz) = wall.centre, wall.size
        if not cz - sz / 2 <= eye_height <= cz + sz / 2:
            continue
        x0, x1, y0, y1 = cx - sx / 2, cx + sx / 2, cy - sy / 2, cy + sy / 2
        corners = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
        segments += [(corners[i], corners[(i + 1) % 4]) for i in range(4)]
    return np.asarray(segments, dtype=float).reshape(-1, 2, 2)


def visible_polygon(x: float, y: float, yaw_deg: float, fov_deg: float, range_m: float,
                    segments: np.ndarray, rays: int = VIEW_RAYS) -> np.ndarray:
    """The part of a view cone an eye at ``(x, y)`` sees past the wall ``segments``: rays cast
    across the cone, each stopped at its first wall (or at ``range_m``); ``(rays + 1, 2)``
    polygon, the eye first.

    >>> wall = np.array([[[1.0, -5.0], [1.0, 5.0]]])
    >>> round(float(visible_polygon(0, 0, 0, 90, 8, wall)[:, 0].max()), 6)
    1.0
    """
    angles = np.radians(yaw_deg + np.linspace(-fov_deg / 2, fov_deg / 2, rays))
    d = np.stack([np.cos(angles), np.sin(angles)], axis=1)  # (N, 2)
    reach = np.full(rays, float(range_m))
    if len(segments):
        p, e = segments[:, 0, :], segments[:, 1, :] - segments[:, 0, :]  # (M, 2)
        w = p - np.array([x, y])
        den = d[:, None, 0] * e[None, :, 1] - d[:, None, 1] * e[None, :, 0]  # (N, M)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (w[None, :, 0] * e[None, :, 1] - w[None, :, 1] * e[None, :, 0]) / den
            u = (w[None, :, 0] * d[:, None, 1] - w[None, :, 1] * d[:, None, 0]) / den
        hit = (np.abs(den) > 1e-12) & (t > 1e-9) & (u >= -1e-9) & (u <= 1 + 1e-9)
        reach = np.minimum(reach, np.where(hit, t, np.inf).min(axis=1))
    points = np.array([x, y]) + d * reach[:, None]
    return np.vstack([[x, y], points])


# -- labels that do not overlap (the placement shared with the served page: layout) ----------
STYLES: dict[str, dict[str, Any]] = {
    "room": {"weight": "bold", "color": "0.35"},
    "furniture": {"color": "0.2", "bbox": {"boxstyle": "square,pad=0.1", "facecolor":
                                           FURNITURE_COLOUR, "alpha": 0.8, "edgecolor": "none"}},
    "agent": {"weight": "bold"},
    "object": {"color": "black", "bbox": {"boxstyle": "square,pad=0.1", "facecolor": "white",
                                          "alpha": 0.75, "edgecolor": "none"}},
}
STYLES["belief"] = STYLES["object"]
"""matplotlib's text style of each kind of label (`layout.FONT_PT` gives the sizes)."""


def _box(bbox: Any) -> Box:
    return Box(float(bbox.x0), float(bbox.y0), float(bbox.x1), float(bbox.y1))


@dataclass
class _Placer:
    """Places the plan's labels (`layout.plan_labels`) with `layout.LabelPlacer`, measuring
    each text with matplotlib's renderer (display units)."""

    ax: Any
    renderer: Any
    placer: LabelPlacer = field(default_factory=LabelPlacer)

    def place(self, request: LabelRequest) -> Any:
        from matplotlib.transforms import ScaledTranslation

        fig = self.ax.figure
        style = {**STYLES[request.kind], "fontsize": request.size_pt}
        if request.kind in LINE_SPACING:  # matplotlib's own spacing otherwise
            style["linespacing"] = request.line_spacing
        if request.colour is not None:
            style["color"] = request.colour
        artist = self.ax.text(request.anchor[0], request.anchor[1], request.text,
                              **{"ha": request.align, "va": "center", "zorder": 8, **style})

        def moved(offset: Offset) -> None:
            artist.set_transform(self.ax.transData + ScaledTranslation(
                offset[0] / 72, offset[1] / 72, fig.dpi_scale_trans))

        def box_at(offset: Offset) -> Box:
            moved(offset)
            return _box(artist.get_window_extent(self.renderer).padded(1.5))

        offset, box = self.placer.place(request.text, box_at, request.offsets)
        moved(offset)
        if needs_leader(request, offset):  # a line from the anchor to the box's edge
            anchor = self.ax.transData.transform(request.anchor)
            edge = self.ax.transData.inverted().transform(leader_end(tuple(anchor), box))
            self.ax.plot([request.anchor[0], edge[0]], [request.anchor[1], edge[1]],
                         color="0.45", linewidth=0.5, zorder=7)
        return artist


@dataclass
class FloorPlan:
    """A drawn floor plan: the matplotlib figure and what is on it.

    Attributes:
        figure: the figure (close it with ``matplotlib.pyplot.close`` when done).
        legend: the legend's entries, in order.
        colours: each agent's colour (the robot's and every human's).
        views: each agent's visible polygon, in metres (`visible_polygon`).
        labels: every text label with its box in display units, in the order placed.
        marks: each drawn object's box in display units.
    """

    figure: Any
    legend: tuple[str, ...]
    colours: dict[str, str]
    views: dict[str, np.ndarray]
    labels: list[tuple[str, Any]]
    marks: dict[str, Any]


def _footprint(ax: Any, xy: Sequence[float], half: Sequence[float], yaw_deg: float,
               **style: Any) -> Any:
    """A rectangle of half-sides ``half`` centred at ``xy``, turned by ``yaw_deg``."""
    from matplotlib.patches import Rectangle
    from matplotlib.transforms import Affine2D

    rect = Rectangle((-half[0], -half[1]), 2 * half[0], 2 * half[1], **style)
    rect.set_transform(Affine2D().rotate_deg(yaw_deg).translate(xy[0], xy[1]) + ax.transData)
    return ax.add_patch(rect)


def draw_floor_plan(situation: Situation, agent: str | None = None) -> FloorPlan:
    """Draw the situation (see the module docstring); ``agent`` adds her believed world.

    Raises:
        UnknownNameError: ``agent`` is not a human of the scenario.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle, Patch, Polygon

    if agent is not None and agent not in situation.humans:
        from ontology.errors import UnknownNameError

        raise UnknownNameError("human", agent, situation.humans, list_known=True)
    reasoner, scenario = situation.reasoner, situation.scenario
    half = {body.name: body.shape.half_extents for body in reasoner.spec.bodies}
    rooms = scenario.rooms
    x_lo, x_hi = min(r.min_xy[0] for r in rooms), max(r.max_xy[0] for r in rooms)
    y_lo, y_hi = min(r.min_xy[1] for r in rooms), max(r.max_xy[1] for r in rooms)
    span = max(x_hi - x_lo, y_hi - y_lo)
    min_half = MIN_MARK_FRACTION * span / 2
    width_in = 14.0
    height_in = max(3.5, min(9.0, width_in * (y_hi - y_lo + 0.8) / (x_hi - x_lo + 0.6)))
    fig, ax = plt.subplots(figsize=(width_in, height_in), dpi=120)
    ax.set_aspect("equal")
    ax.set_xlim(x_lo - 0.3, x_hi + 0.3)
    ax.set_ylim(y_lo - 0.4, y_hi + 0.4)
    ax.axis("off")
    title = f"{scenario.name}: step {situation.step}"
    if agent:
        title += f"; dashed: where {agent} believes objects are"
    ax.set_title(title, fontsize=10)

    colours = agent_colours(situation)
    for room in rooms:
        (x0, y0), (x1, y1) = room.min_xy, room.max_xy
        _footprint(ax, ((x0 + x1) / 2, (y0 + y1) / 2), ((x1 - x0) / 2, (y1 - y0) / 2), 0,
                            facecolor="#f7f4ee", edgecolor="none", zorder=0)
    for wall in reasoner.walls:
        if wall.centre[2] - wall.size[2] / 2 > 0.5:
            continue  # a lintel above a door: the plan shows the door as a gap
        _footprint(ax, wall.centre[:2], (wall.size[0] / 2, wall.size[1] / 2), 0,
                            facecolor="0.25", edgecolor="none", zorder=1)
    for item in scenario.furniture:
        pose = reasoner.pose_of(item.id)
        container = reasoner.is_open(item.id)
        _footprint(ax, (pose.x, pose.y), half[item.id], pose.yaw_deg,
                            facecolor=FURNITURE_COLOUR, edgecolor="0.3",
                            hatch="///" if container is False else None, zorder=2)

    views: dict[str, np.ndarray] = {}
    agent_marks = []
    for name in (situation.robot, *situation.humans):
        who = reasoner.agent_pose(name)
        colour = colours[name]
        segments = wall_segments(reasoner.walls, who.head_height)
        views[name] = visible_polygon(who.x, who.y, who.yaw_deg, who.fov_deg, who.view_range_m,
                                      segments)
        ax.add_patch(Polygon(views[name], closed=True, facecolor=colour, alpha=0.16,
                             edgecolor=colour, linewidth=0.8, zorder=1.5))
        agent_marks.append(ax.add_patch(Circle((who.x, who.y), 0.2, color=colour, zorder=5)))
        ax.plot([who.x, who.x + 0.4 * math.cos(math.radians(who.yaw_deg))],
                [who.y, who.y + 0.4 * math.sin(math.radians(who.yaw_deg))], color=colour,
                linewidth=2, zorder=5)

    objects = drawn_objects(situation)
    object_marks = {}
    for name in objects:
        pose = reasoner.pose_of(name)
        size = [max(h, min_half) for h in half[name][:2]]
        object_marks[name] = _footprint(ax, (pose.x, pose.y), size, pose.yaw_deg,
                                                 facecolor=_colour(situation, name),
                                                 edgecolor="black", linewidth=0.5, zorder=4)
    if agent is not None:
        for name in objects:
            believed = reasoner.believed_pose(agent, name)
            if believed is None:
                continue
            true = reasoner.pose_of(name)
            size = [max(h, min_half) for h in half[name][:2]]
            _footprint(ax, (believed.x, believed.y), size, believed.yaw_deg,
                                facecolor="none", edgecolor=colours[agent], linewidth=1.4,
                                linestyle="--", zorder=6)
            if math.dist((believed.x, believed.y), (true.x, true.y)) > 0.05:
                ax.annotate("", xy=(true.x, true.y), xytext=(believed.x, believed.y),
                            arrowprops={"arrowstyle": "->", "linestyle": "--",
                                        "color": colours[agent]}, zorder=6)

    fig.canvas.draw()  # lays out the axes, so text boxes are measured where they will be
    renderer = fig.canvas.get_renderer()
    placer = _Placer(ax, renderer)
    placer.placer.obstacles = [_box(m.get_window_extent(renderer)) for m in agent_marks]
    placer.placer.obstacles += [_box(m.get_window_extent(renderer))
                                for m in object_marks.values()]
    for request in plan_labels(situation, agent):
        placer.place(request)

    handles: list[Any] = [Line2D([], [], marker="o", linestyle="none", markersize=8,
                                 color=colours[situation.robot], label=f"{situation.robot} "
                                 "(the robot) and what it sees")]
    handles += [Patch(facecolor=colours[h], alpha=0.5, edgecolor=colours[h],
                      label=f"{h}: what this human can see (the view cone, cut at walls)")
                for h in situation.humans]
    handles += [Patch(facecolor=FURNITURE_COLOUR, edgecolor="0.3", label="furniture"),
                Patch(facecolor=FURNITURE_COLOUR, edgecolor="0.3", hatch="///",
                      label="closed container"),
                Patch(facecolor="tab:red", edgecolor="black", label="movable object, in its "
                      "colour (grey: none)"),
                Patch(facecolor="0.25", label="wall (a gap is a door)")]
    if agent is not None:
        handles += [Patch(facecolor="none", edgecolor=colours[agent], linestyle="--",
                          label=f"where {agent} believes an object is"),
                    Line2D([], [], color=colours[agent], linestyle="--", marker=">",
                           markersize=4, label="arrow: to where it really is")]
    legend = ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0),
                       fontsize=7, frameon=False, borderaxespad=0.0)
    entries = tuple(t.get_text() for t in legend.get_texts())
    marks = {name: patch.get_window_extent(renderer) for name, patch in object_marks.items()}
    return FloorPlan(fig, entries, colours, views, placer.placer.boxes, marks)


def render_floor_plan(situation: Situation, out: str | Path, agent: str | None = None) -> Path:
    """Draw the situation (`draw_floor_plan`) to a PNG file, written atomically; returns its
    path."""
    import matplotlib.pyplot as plt

    out = Path(out)
    if out.suffix.lower() != ".png":
        raise ScenarioError(f"--out {out}: expected a .png file name")
    plan = draw_floor_plan(situation, agent)
    picture = io.BytesIO()
    try:
        plan.figure.savefig(picture, format="png", bbox_inches="tight")
    finally:
        plt.close(plan.figure)
    return atomic_write_bytes(out, picture.getvalue())


__all__ = ["HUMAN_COLOURS", "ROBOT_COLOUR", "FloorPlan", "draw_floor_plan", "human_colours",
           "render_floor_plan", "visible_polygon", "wall_segments"]
