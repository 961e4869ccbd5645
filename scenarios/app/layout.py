"""What a floor plan shows and where its labels go, whatever draws it.

Two drawings of the same plan share this module: ``bahis render`` (matplotlib, a PNG) and the
page of ``bahis serve`` (SVG drawn by the browser from the server's JSON). What they share:

- **colours**: the robot purple, every human her own (`agent_colours`); hex strings, which
  matplotlib and CSS both read;
- **labels**: which texts a plan carries and in which order they are placed (`plan_labels`:
  room names, furniture, agents, objects, then the chosen human's believed places), the
  offsets tried around each anchor, and the placement rule (`LabelPlacer`): a label goes to
  the first offset whose box overlaps no label placed before and no obstacle (agents, object
  marks), else to the least bad one; one moved far from its anchor gets a leader line.

The drawing says how big a text is: matplotlib measures it with its renderer; the server
estimates it from the font size (`text_extent`) and the page stretches each text to exactly
that width (SVG ``textLength``), so the boxes the server placed are the boxes drawn. Offsets and
font sizes are in typographic points; a drawing maps them to its own units.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

from ontology import Kind
from scenarios.world.situation import Situation

ROBOT_COLOUR = "#9467bd"
HUMAN_COLOURS = ("#ff7f0e", "#1f77b4", "#2ca02c", "#d62728", "#8c564b", "#e377c2", "#bcbd22",
                 "#17becf", "#ffd700", "#000000")
"""One per human, in the scenario's order (cycled beyond ten): orange, blue, green, red, brown,
pink, olive, cyan, gold, black."""

Offset = tuple[float, float]

RING: tuple[Offset, ...] = ((0.0, 0.0),) + tuple(
    (r * math.cos(math.radians(a)), r * math.sin(math.radians(a)))
    for r in (7, 13, 21, 31, 44) for a in range(90, 450, 30))
"""Label offsets in points tried in order: on the anchor, then rings around it."""
ROOM_OFFSETS: tuple[Offset, ...] = ((0.0, 0.0),) + tuple(
    (dx, dy) for dx in (0, 40, 80, 120, 160) for dy in (0, -12))
"""A room's name: at its top-left corner, else further along its top wall."""
AGENT_OFFSETS: tuple[Offset, ...] = ((0.0, -17.0), *RING[1:])
"""An agent's name: below her marker first."""
LEADER_PT = 10.0
"""A label further than this from its anchor gets a leader line."""

FONT_PT = {"room": 9.0, "furniture": 5.5, "agent": 7.0, "object": 5.5, "belief": 5.5}
"""Each kind of label's font size."""
LINE_SPACING = {"furniture": 0.9}
"""Line spacing of multi-line labels (in font sizes; 1.2 when not listed)."""


def human_colours(humans: Sequence[str]) -> dict[str, str]:
    """Each human's colour, distinct for up to ten humans."""
    return {h: HUMAN_COLOURS[i % len(HUMAN_COLOURS)] for i, h in enumerate(humans)}


def agent_colours(situation: Situation) -> dict[str, str]:
    """The robot's colour and every human's."""
    return {situation.robot: ROBOT_COLOUR, **human_colours(situation.humans)}


@dataclass(frozen=True)
class Box:
    """An axis-aligned box, in the units of the drawing that measured it."""

    x0: float
    y0: float
    x1: float
    y1: float

    def overlaps(self, other: Box) -> bool:
        """Whether the two boxes share a point (touching counts, as in matplotlib)."""
        return (self.x0 <= other.x1 and other.x0 <= self.x1 and self.y0 <= other.y1
                and other.y0 <= self.y1)

    def padded(self, pad: float) -> Box:
        """The box grown by ``pad`` on every side."""
        return Box(self.x0 - pad, self.y0 - pad, self.x1 + pad, self.y1 + pad)

    @property
    def width(self) -> float:
        """Its width."""
        return self.x1 - self.x0

    @property
    def height(self) -> float:
        """Its height."""
        return self.y1 - self.y0


@dataclass(frozen=True)
class LabelRequest:
    """One text a plan carries, before it is placed.

    Attributes:
        kind: ``room``, ``furniture``, ``agent``, ``object`` or ``belief``.
        of: the id of what it names.
        text: the text (``\\n`` between lines).
        anchor: the point it names, in metres.
        offsets: where it may go, in points from the anchor, in order of preference.
        align: ``center``: the text is centred on the anchor; ``left``: it starts there.
        leader: whether a label moved far from its anchor is joined to it by a line.
        colour: its colour (None: the drawing's default for the kind).
    """

    kind: str
    of: str
    text: str
    anchor: tuple[float, float]
    offsets: tuple[Offset, ...]
    align: str = "center"
    leader: bool = False
    colour: str | None = None

    @property
    def size_pt(self) -> float:
        """The font size."""
        return FONT_PT[self.kind]

    @property
    def line_spacing(self) -> float:
        """The distance between baselines, in font sizes."""
        return LINE_SPACING.get(self.kind, 1.2)


def plan_labels(situation: Situation, agent: str | None = None) -> list[LabelRequest]:
    """The labels of a plan of the situation, in the order they are placed; ``agent`` adds
    where that human believes objects are when she is wrong."""
    reasoner, scenario = situation.reasoner, situation.scenario
    colours = agent_colours(situation)
    labels = [LabelRequest("room", room.id, room.id, (room.min_xy[0] + 0.1, room.max_xy[1] - 0.2),
                           ROOM_OFFSETS, align="left")
              for room in scenario.rooms]
    for item in scenario.furniture:
        pose = reasoner.pose_of(item.id)
        labels.append(LabelRequest("furniture", item.id, item.id.replace("_", "\n"),
                                   (pose.x, pose.y), RING))
    for name in (situation.robot, *situation.humans):
        who = reasoner.agent_pose(name)
        labels.append(LabelRequest("agent", name, name, (who.x, who.y), AGENT_OFFSETS,
                                   colour=colours[name]))
    for name in drawn_objects(situation):
        pose = reasoner.pose_of(name)
        labels.append(LabelRequest("object", name, name, (pose.x, pose.y), RING[1:],
                                   leader=True))
    if agent is not None:
        for name, believed in misplaced(situation, agent):
            labels.append(LabelRequest("belief", name, f"{agent} believes: {name}", believed,
                                       RING[1:], leader=True, colour=colours[agent]))
    return labels


def drawn_objects(situation: Situation) -> list[str]:
    """The movable objects a plan draws: the scenario's, in its order (not every movable the
    ontology declares is placed)."""
    bodies = {body.name for body in situation.reasoner.spec.bodies}
    movable = set(situation.kb.individuals(Kind.MOVABLE)) & bodies
    return [o.id for o in situation.scenario.objects if o.id in movable]


def misplaced(situation: Situation, agent: str) -> list[tuple[str, tuple[float, float]]]:
    """The objects a human believes elsewhere than they are, with where she believes them."""
    reasoner = situation.reasoner
    result = []
    for name in drawn_objects(situation):
        believed = reasoner.believed_pose(agent, name)
        if believed is None:
            continue
        true = reasoner.pose_of(name)
        if math.dist((believed.x, believed.y), (true.x, true.y)) > 0.05:
            result.append((name, (believed.x, believed.y)))
    return result


@dataclass
class LabelPlacer:
    """Places labels one at a time where their box overlaps no box placed before and, if it
    can, no obstacle.

    Attributes:
        boxes: the labels placed so far, with their boxes.
        obstacles: boxes labels should keep off (markers of agents and objects).
        frame: the drawing's edges, when labels past them would be cut off (a box outside
            counts as much as one overlapping label); None: the drawing grows to fit them.
    """

    boxes: list[tuple[str, Box]] = field(default_factory=list)
    obstacles: list[Box] = field(default_factory=list)
    frame: Box | None = None

    def _outside(self, box: Box) -> int:
        frame = self.frame
        if frame is None:
            return 0
        inside = (frame.x0 <= box.x0 and box.x1 <= frame.x1 and frame.y0 <= box.y0
                  and box.y1 <= frame.y1)
        return 0 if inside else 1

    def place(self, text: str, box_at: Callable[[Offset], Box],
              offsets: Sequence[Offset]) -> tuple[Offset, Box]:
        """The chosen offset and its box: the first with no overlap, else the one with the
        fewest overlapping labels, then obstacles. ``box_at`` gives the label's box at an
        offset, in the drawing's units."""
        best: tuple[tuple[int, int], Offset, Box] | None = None
        for offset in offsets:
            box = box_at(offset)
            score = (sum(box.overlaps(b) for _, b in self.boxes) + self._outside(box),
                     sum(box.overlaps(b) for b in self.obstacles))
            if best is None or score < best[0]:
                best = (score, offset, box)
            if score == (0, 0):
                break
        if best is None:
            raise ValueError(f"label {text!r}: no offset to try")
        _, offset, box = best
        self.boxes.append((text, box))
        return offset, box


def needs_leader(request: LabelRequest, offset: Offset) -> bool:
    """Whether a placed label is far enough from its anchor to be joined to it by a line."""
    return request.leader and math.hypot(*offset) > LEADER_PT


def leader_end(anchor: tuple[float, float], box: Box) -> tuple[float, float]:
    """Where a leader line from ``anchor`` meets the label's box (its nearest point)."""
    return (min(max(anchor[0], box.x0), box.x1), min(max(anchor[1], box.y0), box.y1))


# -- estimated text sizes (for drawings that cannot measure text) ------------------------------
_NARROW = set("iljtfr.,:;'!|I ")
_WIDE = set("mwMW")


def text_width_em(line: str, bold: bool = False) -> float:
    """A line's width in font sizes, estimated for a sans-serif font (DejaVu Sans, Arial):
    capitals and digits about 0.68 em, lower case 0.55, narrow letters 0.3, m and w 0.85.

    >>> round(text_width_em("ROBOT"), 2)
    3.4
    """
    width = 0.0
    for char in line:
        if char in _NARROW:
            width += 0.3
        elif char in _WIDE:
            width += 0.85
        elif char.isupper() or char.isdigit() or char == "_":
            width += 0.68
        else:
            width += 0.55
    return width * (1.08 if bold else 1.0)


def text_extent(request: LabelRequest, bold: bool = False) -> tuple[float, float]:
    """The estimated ``(width, height)`` of a label, in points."""
    lines = request.text.split("\n")
    size = request.size_pt
    width = max(text_width_em(line, bold) for line in lines) * size
    height = size * (1.0 + request.line_spacing * (len(lines) - 1))
    return width, height


__all__ = ["AGENT_OFFSETS", "Box", "FONT_PT", "HUMAN_COLOURS", "LEADER_PT", "LINE_SPACING",
           "LabelPlacer",
           "LabelRequest", "RING", "ROBOT_COLOUR", "ROOM_OFFSETS", "agent_colours",
           "drawn_objects", "human_colours", "leader_end", "misplaced", "needs_leader",
           "plan_labels", "text_extent", "text_width_em"]
