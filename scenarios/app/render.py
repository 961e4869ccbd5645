"""``bahis render``: a floor plan of the place, and optionally one human's believed world.

A picture says at once what a table of facts hides: who can see what (the view cones), what is
where, and, with ``agent=``, where that human *believes* each object is — a hollow marker at the
believed place, joined by a dashed line to the true one when they differ.
"""

from __future__ import annotations

import io
import math
from pathlib import Path

from ontology import Kind
from scenarios.errors import ScenarioError
from scenarios.files import atomic_write_bytes
from scenarios.world.situation import Situation

FALLBACK_COLOUR = "0.55"
ROBOT_COLOUR = "tab:purple"
HUMAN_COLOUR = "tab:orange"


def _colour(situation: Situation, name: str) -> str:
    """The object's colour attribute when its word is a colour matplotlib knows, else grey."""
    from matplotlib.colors import is_color_like

    domain = situation.scenario.domain
    for attribute, value in situation.kb.attributes_of(name).items():
        if domain.attributes[attribute].range != domain.attribute("hasColor").range:
            continue
        words = domain.attributes[attribute].value(value).words.all()
        for word in words:
            if is_color_like(word.replace(" ", "")):
                return word.replace(" ", "")
    return FALLBACK_COLOUR


def _footprint(ax, xy, half, yaw_deg, **style) -> None:
    from matplotlib.patches import Rectangle
    from matplotlib.transforms import Affine2D

    rect = Rectangle((-half[0], -half[1]), 2 * half[0], 2 * half[1], **style)
    rect.set_transform(Affine2D().rotate_deg(yaw_deg).translate(*xy) + ax.transData)
    ax.add_patch(rect)


def render_floor_plan(situation: Situation, out: str | Path, agent: str | None = None) -> Path:
    """Draw the situation to a PNG file (written atomically) and return its path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle, Wedge

    out = Path(out)
    if out.suffix.lower() != ".png":
        raise ScenarioError(f"--out {out}: expected a .png file name")
    if agent is not None and agent not in situation.humans:
        from ontology.errors import UnknownNameError

        raise UnknownNameError("human", agent, situation.humans)
    reasoner, kb = situation.reasoner, situation.kb
    half = {body.name: body.shape.half_extents for body in reasoner.spec.bodies}

    fig, ax = plt.subplots(figsize=(12, 5), dpi=110)
    for room in situation.scenario.rooms:
        (x0, y0), (x1, y1) = room.min_xy, room.max_xy
        _footprint(ax, ((x0 + x1) / 2, (y0 + y1) / 2), ((x1 - x0) / 2, (y1 - y0) / 2), 0,
                   facecolor="#f7f4ee", edgecolor="none", zorder=0)
        ax.text(x0 + 0.1, y1 - 0.25, room.id, fontsize=9, weight="bold", color="0.35")
    for wall in reasoner.walls:
        if wall.centre[2] - wall.size[2] / 2 > 0.5:
            continue  # a lintel above a door: the plan shows the door as a gap
        _footprint(ax, wall.centre[:2], (wall.size[0] / 2, wall.size[1] / 2), 0,
                   facecolor="0.25", edgecolor="none", zorder=1)
    for item in situation.scenario.furniture:
        pose = reasoner.pose_of(item.id)
        container = reasoner.is_open(item.id)
        _footprint(ax, (pose.x, pose.y), half[item.id], pose.yaw_deg, facecolor="#d9c7a7",
                   edgecolor="0.3", hatch=None if container is None else
                   ("" if container else "///"), zorder=2)
        ax.text(pose.x, pose.y, item.id.replace("_", "\n"), fontsize=5.5, ha="center",
                va="center", color="0.2", zorder=3)
    for name in kb.individuals(Kind.MOVABLE):
        pose = reasoner.pose_of(name)
        _footprint(ax, (pose.x, pose.y), half[name], pose.yaw_deg, facecolor=_colour(situation,
                   name), edgecolor="black", linewidth=0.5, zorder=4)
    for name in (situation.robot, *situation.humans):
        who = reasoner.agent_pose(name)
        colour = ROBOT_COLOUR if who.is_robot else HUMAN_COLOUR
        reach = min(who.view_range_m, 3.0)
        ax.add_patch(Wedge((who.x, who.y), reach, who.yaw_deg - who.fov_deg / 2,
                           who.yaw_deg + who.fov_deg / 2, color=colour, alpha=0.12, zorder=1.5))
        ax.add_patch(Circle((who.x, who.y), 0.2, color=colour, zorder=5))
        ax.plot([who.x, who.x + 0.4 * math.cos(math.radians(who.yaw_deg))],
                [who.y, who.y + 0.4 * math.sin(math.radians(who.yaw_deg))], color=colour,
                linewidth=2, zorder=5)
        ax.text(who.x, who.y - 0.38, name, fontsize=7, ha="center", color=colour, zorder=5)
    if agent is not None:
        for name in kb.individuals(Kind.MOVABLE):
            believed = reasoner.believed_pose(agent, name)
            if believed is None:
                continue
            true = reasoner.pose_of(name)
            _footprint(ax, (believed.x, believed.y), half[name], believed.yaw_deg,
                       facecolor="none", edgecolor=_colour(situation, name), linewidth=1.4,
                       linestyle="--", zorder=6)
            if math.dist((believed.x, believed.y), (true.x, true.y)) > 0.05:
                ax.annotate("", xy=(true.x, true.y), xytext=(believed.x, believed.y),
                            arrowprops={"arrowstyle": "->", "linestyle": "--", "color": "crimson"},
                            zorder=6)
                ax.text(believed.x, believed.y + 0.2, f"{agent}: {name}", fontsize=6,
                        color="crimson", ha="center", zorder=6)
    title = f"{situation.scenario.name} — step {situation.step}"
    if agent:
        title += f" — dashed: where {agent} believes objects are"
    ax.set_title(title, fontsize=10)
    ax.set_aspect("equal")
    rooms = situation.scenario.rooms
    ax.set_xlim(min(r.min_xy[0] for r in rooms) - 0.3, max(r.max_xy[0] for r in rooms) + 0.3)
    ax.set_ylim(min(r.min_xy[1] for r in rooms) - 0.3, max(r.max_xy[1] for r in rooms) + 0.5)
    ax.axis("off")
    picture = io.BytesIO()
    try:
        fig.savefig(picture, format="png", bbox_inches="tight")
    finally:
        plt.close(fig)
    return atomic_write_bytes(out, picture.getvalue())
