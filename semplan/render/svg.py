"""Pictures of a floorplan and of a run, as SVG written by hand (no drawing library needed).

Layers, bottom to top: regions (rooms filled, nested areas dashed), walls and
furniture, the roadmap (optional), doors (red when closed, green when open),
containers and objects, the robot's path coloured by step with start and end
markers, numbered marks where something happened to the run, the labels (placed
by semplan.render.labels so that none overlaps another or crosses a wall), a
scale bar, and beside the map a key of the symbols drawn and the list of steps.
"""

from __future__ import annotations

import colorsys
import math
import re
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from html import escape

from shapely.affinity import affine_transform
from shapely.geometry import LineString, MultiPolygon, Point, Polygon
from shapely.ops import polylabel, unary_union

from semplan.render.labels import Label, Placed, Scene, place_labels, text_width, wrap
from semplan.render.table import scenario_words
from semplan.world.model import Floorplan

OPEN_COLOUR = "#2ca02c"
CLOSED_COLOUR = "#d62728"
EVENT_COLOUR = "#e8590c"
OBJECT_FILL, OBJECT_STROKE = "#f2b01e", "#7a5600"
PERSON_COLOUR = "#8e44ad"
ROOM_FILLS = ("#eef3fb", "#fbf3e6", "#eefaf0", "#f8eefb", "#fbfbe8", "#e9f7f7")
MARGIN = 0.4
LEGEND_WIDTH = 5.2
#: pixels below the map for the scale bar
FOOTER = 34.0
#: a broken rule longer than this is not written out on the map
BROKEN_RULE_CHARS = 48
#: the legend's lines are this many pixels apart; its text is this big
LEGEND_LINE, LEGEND_SIZE = 15, 11


def step_colour(index: int, count: int) -> str:
    """Colours run from blue (first step) through green to red (last step)."""
    hue = 0.66 * (1.0 - index / max(count - 1, 1))
    r, g, b = colorsys.hsv_to_rgb(hue, 0.85, 0.8)
    return f"#{int(r * 255):02x}{int(g * 255):02x}{int(b * 255):02x}"


class Canvas:
    """Map coordinates (metres, y up) to SVG pixels (y down); ``legend_height`` makes room for a legend beside the map."""

    def __init__(self, floorplan: Floorplan, scale: float = 60.0, legend_height: float | None = None, footer: float = 0.0):
        shapes = [r.polygon for r in floorplan.regions] + [o.polygon for o in floorplan.obstacles]
        xs = [c for s in shapes for c in (s.bounds[0], s.bounds[2])]
        ys = [c for s in shapes for c in (s.bounds[1], s.bounds[3])]
        self.xmin, self.xmax = min(xs) - MARGIN, max(xs) + MARGIN
        self.ymin, self.ymax = min(ys) - MARGIN, max(ys) + MARGIN
        self.scale = scale
        self.legend_x = (self.xmax - self.xmin) * scale
        self.legend_width = LEGEND_WIDTH * scale if legend_height is not None else 0.0
        self.width = self.legend_x + self.legend_width
        self.map_height = (self.ymax - self.ymin) * scale
        self.height = max(self.map_height + footer, legend_height or 0.0)

    def xy(self, x: float, y: float) -> tuple[float, float]:
        """Pixels of a map point; a legend taller than the map leaves the map at the top."""
        return ((x - self.xmin) * self.scale, (self.ymax - y) * self.scale)

    def to_pixels(self, shape):
        """A shapely shape in pixels."""
        s = self.scale
        return affine_transform(shape, [s, 0, 0, -s, -self.xmin * s, self.ymax * s])

    def points(self, coords: Iterable) -> str:
        return " ".join("{:.1f},{:.1f}".format(*self.xy(x, y)) for x, y, *_ in coords)

    def polygon_path(self, shape: Polygon | MultiPolygon) -> str:
        """An SVG path (even-odd, so holes stay holes) for a polygon or multipolygon."""
        polygons = shape.geoms if isinstance(shape, MultiPolygon) else [shape]
        rings = [ring for p in polygons for ring in (p.exterior, *p.interiors)]
        return " ".join("M " + self.points(ring.coords) + " Z" for ring in rings)

    def header(self) -> str:
        return (
            f'<svg xmlns="http://www.w3.org/2000/svg" width="{self.width:.0f}" height="{self.height:.0f}"'
            f' viewBox="0 0 {self.width:.0f} {self.height:.0f}" font-family="Helvetica, Arial, sans-serif">'
            f'<rect width="100%" height="100%" fill="white"/>'
        )


def text(canvas: Canvas, x: float, y: float, label: str, size: float = 12, colour: str = "#222", anchor: str = "middle", **attrs: str) -> str:
    px, py = canvas.xy(x, y)
    extra = "".join(f' {k.replace("_", "-")}="{v}"' for k, v in attrs.items())
    return (
        f'<text x="{px:.1f}" y="{py:.1f}" font-size="{size}" fill="{colour}" text-anchor="{anchor}"'
        f' dominant-baseline="middle"{extra}>{escape(label)}</text>'
    )


def region_layer(canvas: Canvas, floorplan: Floorplan) -> list[str]:
    out = ['<g id="regions">']
    rooms = [r for r in floorplan.regions if r.kind == "room"]
    for i, region in enumerate(rooms):
        out.append(f'<path d="{canvas.polygon_path(region.polygon)}" fill="{ROOM_FILLS[i % len(ROOM_FILLS)]}" fill-rule="evenodd"'
                   f' stroke="none"><title>{escape(region.name)}</title></path>')
    for region in floorplan.regions:
        if region.kind != "room":
            out.append(
                f'<path d="{canvas.polygon_path(region.polygon)}" fill="#fff7d6" fill-opacity="0.7" stroke="#b59b3b"'
                f' stroke-width="1.2" stroke-dasharray="5,3"><title>{escape(region.name)}</title></path>'
            )
    out.append("</g>")
    return out


def obstacle_layer(canvas: Canvas, floorplan: Floorplan, labelled: bool = True) -> list[str]:
    """Walls and furniture; ``labelled`` writes furniture names in the middle (the placer writes them otherwise)."""
    out = ['<g id="obstacles">']
    for obstacle in floorplan.obstacles:
        wall = obstacle.kind == "wall"
        fill, stroke = ("#3b3b3b", "none") if wall else ("#d9c7a7", "#8c7650")
        out.append(f'<path d="{canvas.polygon_path(obstacle.polygon)}" fill="{fill}" stroke="{stroke}" fill-rule="evenodd"><title>{escape(obstacle.name)}</title></path>')
        if labelled and not wall:
            c = obstacle.polygon.representative_point()
            out.append(text(canvas, c.x, c.y, obstacle.name.replace("_", " "), 9, "#6b5836"))
    out.append("</g>")
    return out


def roadmap_layer(canvas: Canvas, nodes, edges) -> list[str]:
    out = ['<g id="roadmap" opacity="0.5">']
    for a, b in edges:
        (x1, y1), (x2, y2) = canvas.xy(*nodes[a]), canvas.xy(*nodes[b])
        out.append(f'<line x1="{x1:.1f}" y1="{y1:.1f}" x2="{x2:.1f}" y2="{y2:.1f}" stroke="#9aa7b8" stroke-width="0.4"/>')
    for x, y in nodes:
        px, py = canvas.xy(x, y)
        out.append(f'<circle cx="{px:.1f}" cy="{py:.1f}" r="1.2" fill="#6b7a90"/>')
    out.append("</g>")
    return out


def door_element(canvas: Canvas, door, is_open: bool, inner: str = "") -> str:
    """A door's opening, red or green; ``inner`` goes inside the element (animations)."""
    opening = door.opening if isinstance(door.opening, LineString) else door.opening.exterior
    colour = OPEN_COLOUR if is_open else CLOSED_COLOUR
    return (
        f'<polyline points="{canvas.points(opening.coords)}" fill="none" stroke="{colour}"'
        f' stroke-width="{0.12 * canvas.scale:.1f}" stroke-linecap="butt"><title>{escape(door.name)}</title>{inner}</polyline>'
    )


def door_labels(canvas: Canvas, floorplan: Floorplan) -> list[str]:
    out = []
    for door in floorplan.doors:
        c = door.opening.centroid
        out.append(text(canvas, c.x + 0.12, c.y + 0.62, door.name, 10, "#444", "start"))
    return out


def container_point(floorplan: Floorplan, name: str) -> tuple[float, float]:
    """Where a container's box is drawn: a little below the free point of its region."""
    x, y = floorplan.free_point_in_region(next(c for c in floorplan.containers if c.name == name).region)
    return (x, y - 0.45)


def container_layer(
    canvas: Canvas, floorplan: Floorplan, open_state: Mapping[str, bool], inner: Callable[[str], str] | None = None,
    labelled: bool = True,
) -> list[str]:
    """Containers as small boxes, red or green; ``inner(name)`` goes inside each box (animations)."""
    out = ['<g id="containers">']
    for container in floorplan.containers:
        x, y = container_point(floorplan, container.name)
        is_open = open_state.get(container.name, container.initially_open)
        colour = OPEN_COLOUR if is_open else CLOSED_COLOUR
        px, py = canvas.xy(x, y)
        s = 0.22 * canvas.scale
        out.append(
            f'<rect x="{px - s / 2:.1f}" y="{py - s / 2:.1f}" width="{s:.1f}" height="{s:.1f}"'
            f' fill="white" stroke="{colour}" stroke-width="3"><title>{escape(container.name)}</title>'
            f"{inner(container.name) if inner else ''}</rect>"
        )
        if not labelled:
            continue
        if inner is None:
            out.append(text(canvas, x, y - 0.35, f"{container.name} ({'open' if is_open else 'closed'})", 9, colour))
        else:
            out.append(text(canvas, x, y - 0.35, container.name, 9, "#444"))
    out.append("</g>")
    return out


def object_point(floorplan: Floorplan, name: str, place: str, robot_pose=None) -> tuple[float, float]:
    """Where to draw an object: its own position, in its container, or on the robot."""
    if place == "robot" and robot_pose is not None:
        return (robot_pose[0] + 0.18, robot_pose[1] + 0.18)
    for obj in floorplan.objects:
        if obj.name == name and obj.position is not None and obj.location == place:
            return obj.position
    if any(c.name == place for c in floorplan.containers):
        return container_point(floorplan, place)
    x, y = floorplan.free_point_in_region(place)
    return (x + 0.35, y - 0.3)


def pose_at(trace, t: float) -> tuple[float, float]:
    """The robot's pose at time ``t`` of the run: the last point of its path reached by then."""
    pose = tuple(trace.initial_world["pose"])
    for step in trace.steps:
        for point, when in zip(step.path, step.times):
            if when > t + 1e-9:
                return pose
            pose = tuple(point)
    return pose


def put_down_points(floorplan: Floorplan, trace) -> dict[str, tuple[float, float]]:
    """Where the robot stood when it last put each object down in a region (not in a container): the object lies there."""
    points: dict[str, tuple[float, float]] = {}
    for t, name, place in trace.object_moves:
        points.pop(name, None)
        spot = put_down_point(floorplan, trace, place, t)
        if spot is not None:
            points[name] = spot
    return points


def put_down_point(floorplan: Floorplan, trace, place: str, t: float) -> tuple[float, float] | None:
    """Where an object put down in region ``place`` at time ``t`` lies: beside the robot; None in a container or hand."""
    if place == "robot" or place in {c.name for c in floorplan.containers}:
        return None
    x, y = pose_at(trace, t)
    return (x + 0.18, y - 0.18)


def object_layer(canvas: Canvas, places: Mapping[str, str], points: Mapping[str, tuple[float, float]]) -> list[str]:
    """Objects as yellow dots at their ``points`` (map metres), each with where it is as tooltip."""
    out = ['<g id="objects">']
    for name, place in sorted(places.items()):
        px, py = canvas.xy(*points[name])
        out.append(f'<circle cx="{px:.1f}" cy="{py:.1f}" r="5" fill="{OBJECT_FILL}" stroke="{OBJECT_STROKE}"><title>{escape(name)}: {escape(place)}</title></circle>')
    out.append("</g>")
    return out


def person_point(floorplan: Floorplan, region: str) -> tuple[float, float]:
    """Where the person stands in a region: the roomiest spot away from furniture and the robot's own spot."""
    space = floorplan.region(region).polygon
    for child in floorplan.regions:
        if child.parent == region:
            space = space.difference(child.polygon)
    space = space.difference(Point(floorplan.free_point_in_region(region)).buffer(1.0))
    for obstacle in floorplan.obstacles:
        space = space.difference(obstacle.polygon.buffer(0.3))
    pieces = [g for g in getattr(space, "geoms", [space]) if isinstance(g, Polygon) and not g.is_empty]
    if not pieces:
        return floorplan.free_point_in_region(region)
    spot = polylabel(max(pieces, key=lambda g: g.area), tolerance=0.05)
    return (spot.x, spot.y)


def person_figure(x: float, y: float) -> str:
    """A small standing figure with its feet near (x, y + 9) pixels."""
    return (
        f'<circle cx="{x:.1f}" cy="{y - 9:.1f}" r="4.5" fill="{PERSON_COLOUR}"/>'
        f'<path d="M {x - 6:.1f},{y + 9:.1f} L {x:.1f},{y - 4:.1f} L {x + 6:.1f},{y + 9:.1f} Z" fill="{PERSON_COLOUR}"/>'
    )


def person_marker(canvas: Canvas, floorplan: Floorplan, region: str, inner: str = "", labelled: bool = True) -> str:
    """A small figure standing in ``region``; ``inner`` goes inside it (animations)."""
    x, y = canvas.xy(*person_point(floorplan, region))
    hidden = ' visibility="hidden"' if inner else ""
    words = f'<text x="{x + 9:.1f}" y="{y:.1f}" font-size="9" fill="{PERSON_COLOUR}">person</text>' if labelled else ""
    return f'<g class="person"{hidden}><title>the person</title>{inner}{person_figure(x, y)}{words}</g>'


def region_labels(canvas: Canvas, floorplan: Floorplan) -> list[str]:
    out = []
    for region in floorplan.regions:
        x, y = floorplan.free_point_in_region(region.name)
        size = 15 if region.kind == "room" else 11
        out.append(text(canvas, x, y + 0.45, region.name.replace("_", " "), size, "#334", font_weight="bold"))
    return out


def floorplan_layers(canvas: Canvas, floorplan: Floorplan, roadmap=None, labelled: bool = True) -> list[str]:
    """Everything that does not change during a run."""
    layers = region_layer(canvas, floorplan) + obstacle_layer(canvas, floorplan, labelled)
    if roadmap is not None:
        layers += roadmap_layer(canvas, roadmap.nodes, roadmap.edges)
    return layers


def drawn_path(trace, step) -> list[tuple[float, float]]:
    """The points of a step the robot drove: a first step that begins by placing the robot away from
    the map's start (the controller starts elsewhere) drops the jump there, which no drive made."""
    path = [tuple(p) for p in step.path]
    if step.index == 0 and trace.initial_world.get("pose"):
        sx, sy = trace.initial_world["pose"]  # rounded to 0.1 mm in the record
        placed = [i for i, (x, y) in enumerate(path) if math.hypot(x - sx, y - sy) < 1e-3]
        if placed:
            path = path[placed[0]:]
    return path


def path_layer(canvas: Canvas, trace) -> list[str]:
    out = ['<g id="path" fill="none" stroke-linejoin="round" stroke-linecap="round">']
    count = len(trace.steps)
    for step in trace.steps:
        points = drawn_path(trace, step)
        if len(set(points)) > 1:
            # earlier steps are drawn wider and underneath, so a way back over the same ground leaves them visible
            width = 2.5 + 5.0 * (1.0 - step.index / max(count - 1, 1))
            out.append(
                f'<polyline points="{canvas.points(points)}" stroke="{step_colour(step.index, count)}" stroke-width="{width:.1f}">'
                f"<title>step {step.index}: {escape(step.words)}</title></polyline>"
            )
    out.append("</g>")
    return out


def start_symbol(x: float, y: float) -> str:
    return f'<circle cx="{x:.1f}" cy="{y:.1f}" r="8" fill="none" stroke="#111" stroke-width="2.5"/>'


def end_symbol(x: float, y: float) -> str:
    return f'<rect x="{x - 6:.1f}" y="{y - 6:.1f}" width="12" height="12" fill="#111"/>'


def markers(canvas: Canvas, start, end) -> list[str]:
    """The start ring and the end square (their words come from the label placer)."""
    return [start_symbol(*canvas.xy(*start)), end_symbol(*canvas.xy(*end))]


def violation_marker(canvas: Canvas, trace, labelled: bool = True) -> list[str]:
    """A red cross where the robot broke a guarantee, labelled with the rule; nothing when it broke none."""
    violation = _violation(trace)
    if violation is None:
        return []
    x, y = canvas.xy(*violation.point)
    words = violation.describe()
    out = [
        f'<g id="violation" stroke="{CLOSED_COLOUR}" stroke-width="4" stroke-linecap="round"><title>{escape(words)}</title>'
        f'<line x1="{x - 9:.1f}" y1="{y - 9:.1f}" x2="{x + 9:.1f}" y2="{y + 9:.1f}"/>'
        f'<line x1="{x - 9:.1f}" y1="{y + 9:.1f}" x2="{x + 9:.1f}" y2="{y - 9:.1f}"/></g>',
    ]
    if labelled:
        out.append(text(canvas, violation.point[0], violation.point[1] + 0.4, f"broke: {violation.clause.text}", 11,
                        CLOSED_COLOUR, font_weight="bold"))
    return out


def _violation(trace):
    outcome = getattr(trace, "outcome", None)
    return outcome.violation if outcome is not None else None


# --- what happened where: the numbered marks ---------------------------------------------------------------


@dataclass(frozen=True)
class RunEvent:
    """Something that happened to the run at a place: the step it happened in, where (map metres), in words."""

    step: int
    point: tuple[float, float]
    words: str


def _names(words: str, name: str) -> bool:
    """Whether the words name ``name`` as a whole word ("kitchen" is not in "kitchen_door")."""
    return re.search(rf"(?<!\w){re.escape(name)}(?!\w)", words) is not None


def _step_at(trace, t: float, mentioning: str):
    """The step an event at time ``t`` belongs to: the one whose events name it, else the last begun by then."""
    begun = [s for s in trace.steps if s.start_time <= t + 1e-9] or trace.steps[:1]
    near = [s for s in begun if s.end_time >= t - 1e-9]
    for step in near:
        if any(_names(e, mentioning) for e in step.events):
            return step
    return begun[-1] if begun else None


def _robot_did(step, name: str, is_open: bool) -> bool:
    return any(o.success and o.target == name and o.verb == ("open" if is_open else "close") for o in step.outcomes)


def _event_words(step, name: str, fallback: str) -> str:
    return next((e for e in step.events if _names(e, name)), fallback)


def run_events(floorplan: Floorplan, trace) -> list[RunEvent]:
    """Doors and containers worked by someone else, the person's moves, failed actions and re-entries, where they happened."""
    events: list[RunEvent] = []
    doors = {d.name: d for d in floorplan.doors}
    for t, name, is_open in trace.openings:
        step = _step_at(trace, t, name)
        if step is None or any(_robot_did(s, name, is_open) for s in trace.steps if s.start_time - 1e-9 <= t <= s.end_time + 1e-9):
            continue
        c = doors[name].opening.centroid if name in doors else Point(container_point(floorplan, name))
        events.append(RunEvent(step.index, (c.x, c.y), _event_words(step, name, f"{name} {'opened' if is_open else 'closed'}")))
    for t, region in trace.person_moves:
        step = _step_at(trace, t, region)
        if step is not None:
            x, y = person_point(floorplan, region)  # the mark beside the figure, not on it
            events.append(RunEvent(step.index, (x - 0.3, y), _event_words(step, region, f"the person goes to {region}")))
    for step in trace.steps:
        if step.path and (step.reentry is not None or any(not o.success for o in step.outcomes)):
            failed = "; ".join(o.describe() for o in step.outcomes if not o.success)
            events.append(RunEvent(step.index, tuple(step.path[-1]), failed or step.words))
    return events


def event_mark(x: float, y: float, number: int) -> tuple[str, float]:
    """A numbered disc (SVG, radius in pixels)."""
    r = max(8.0, text_width(str(number), 9, True) / 2 + 3)
    return (
        f'<circle cx="{x:.1f}" cy="{y:.1f}" r="{r:.1f}" fill="{EVENT_COLOUR}" stroke="white" stroke-width="1.5"/>'
        f'<text x="{x:.1f}" y="{y:.1f}" font-size="9" font-weight="bold" fill="white" text-anchor="middle"'
        f' dominant-baseline="central">{number}</text>',
        r,
    )


def event_discs(canvas: Canvas, events: list[RunEvent]) -> list[tuple[float, float, float, int]]:
    """(x, y, radius, step) of the numbered marks: one per step and spot, nudged apart where two would cover each other."""
    discs: list[tuple[float, float, float, int]] = []
    seen = set()
    for event in events:
        x, y = canvas.xy(*event.point)
        key = (event.step, round(x), round(y))
        if key in seen:
            continue
        seen.add(key)
        r = event_mark(x, y, event.step)[1]
        while any(math.hypot(x - dx, y - dy) < r + dr for dx, dy, dr, _ in discs):
            x += 2 * r + 1
        discs.append((x, y, r, event.step))
    return discs


def event_layer(canvas: Canvas, events: list[RunEvent]) -> list[str]:
    """The numbered marks, each with the words of its step's events as tooltip."""
    out = ['<g id="events">']
    for x, y, _, step in event_discs(canvas, events):
        words = "; ".join(e.words for e in events if e.step == step)
        out.append(f'<g class="event"><title>step {step}: {escape(words)}</title>{event_mark(x, y, step)[0]}</g>')
    out.append("</g>")
    return out


# --- labels ----------------------------------------------------------------------------------------------


def _circle_box(x: float, y: float, r: float) -> tuple[float, float, float, float]:
    return (x - r, y - r, x + r, y + r)


@dataclass
class Drawn:
    """What a picture shows (points in map metres), for the label placer and the key."""

    start: tuple[float, float] | None = None
    end: tuple[float, float] | None = None
    placed_start: bool = False
    person: tuple[float, float] | None = None
    objects: Mapping[str, tuple[float, float]] = field(default_factory=dict)
    events: list[RunEvent] = field(default_factory=list)
    roadmap: bool = False


def _middle(shape) -> Point:
    """The centroid of a shape when it lies inside, else the point deepest inside."""
    c = shape.centroid
    return c if shape.contains(c) else polylabel(shape, tolerance=1.0) if isinstance(shape, Polygon) else shape.representative_point()


def map_labels(canvas: Canvas, floorplan: Floorplan, drawn: Drawn, open_state: Mapping[str, bool], trace=None) -> tuple[list[Label], Scene]:
    """Every label of the picture, the most tied to a small symbol first, and what they must keep clear of."""
    labels: list[Label] = []
    symbols: list = []
    if drawn.start is not None:
        x, y = canvas.xy(*drawn.start)
        symbols.append(_circle_box(x, y, 9.5))
        labels.append(Label("start (placed)" if drawn.placed_start else "start", 10, "#111", (x, y), 9.5, backed=True))
    if drawn.end is not None:
        x, y = canvas.xy(*drawn.end)
        symbols.append(_circle_box(x, y, 7))
        labels.append(Label("end", 10, "#111", (x, y), 7, backed=True))
    for x, y, r, _ in event_discs(canvas, drawn.events):
        symbols.append(_circle_box(x, y, r))
    violation = _violation(trace) if trace is not None else None
    if violation is not None:
        x, y = canvas.xy(*violation.point)
        symbols.append(_circle_box(x, y, 11))
        rule = violation.clause.text
        # a rule too long for one label is named in full in the cross's tooltip and the legend's last lines
        words = f"broke: {rule}" if len(rule) <= BROKEN_RULE_CHARS else "broke a rule (named below the steps)"
        labels.append(Label(words, 11, CLOSED_COLOUR, (x, y), 11, bold=True, backed=True))
    if drawn.person is not None:
        x, y = canvas.xy(*drawn.person)
        symbols.append((x - 6, y - 14, x + 6, y + 9))
        labels.append(Label("person", 9, PERSON_COLOUR, (x, y - 2), 9, backed=True))
    for name, point in sorted(drawn.objects.items()):
        x, y = canvas.xy(*point)
        symbols.append(_circle_box(x, y, 5.5))
        labels.append(Label(name, 10, OBJECT_STROKE, (x, y), 5.5, backed=True))
    s = 0.22 * canvas.scale
    for container in floorplan.containers:
        x, y = canvas.xy(*container_point(floorplan, container.name))
        symbols.append(_circle_box(x, y, s / 2 + 1.5))
        is_open = open_state.get(container.name, container.initially_open)
        labels.append(Label(f"{container.name} ({'open' if is_open else 'closed'})", 9,
                            OPEN_COLOUR if is_open else CLOSED_COLOUR, (x, y), s / 2 + 1.5, backed=True))
    door_width = 0.12 * canvas.scale
    for door in floorplan.doors:
        line = canvas.to_pixels(door.opening)
        symbols.append(tuple(line.buffer(door_width / 2, cap_style="flat").bounds))
        c = line.centroid
        labels.append(Label(door.name, 10, "#444", (c.x, c.y), door_width / 2, backed=True))
    for obstacle in floorplan.obstacles:
        if obstacle.kind != "wall":
            shape = canvas.to_pixels(obstacle.polygon)
            c = _middle(shape)
            labels.append(Label(obstacle.name.replace("_", " "), 9, "#6b5836", (c.x, c.y), home=shape, preferred=(c.x, c.y),
                                avoid_furniture=False))
    for kind, size in (("area", 11), ("room", 15)):
        for region in (r for r in floorplan.regions if (r.kind == "room") == (kind == "room")):
            shape = region.polygon
            children = [r.polygon for r in floorplan.regions if r.parent == region.name]
            if children:
                shape = shape.difference(unary_union(children))
            pieces = [g for g in getattr(shape, "geoms", [shape]) if isinstance(g, Polygon) and not g.is_empty]
            home = canvas.to_pixels(max(pieces, key=lambda g: g.area) if pieces else region.polygon)
            c = _middle(home)
            labels.append(Label(region.name.replace("_", " "), size, "#334", (c.x, c.y), bold=True,
                                home=home, preferred=(c.x, c.y)))
    walls = [canvas.to_pixels(o.polygon) for o in floorplan.obstacles if o.kind == "wall"]
    furniture = [tuple(canvas.to_pixels(o.polygon).bounds) for o in floorplan.obstacles if o.kind != "wall"]
    driven = [drawn_path(trace, s) for s in trace.steps] if trace is not None else []
    lines = [LineString([canvas.xy(*p) for p in points]) for points in driven if len(set(points)) > 1]
    path = unary_union(lines).buffer(3.0) if lines else None
    inside = canvas.to_pixels(unary_union([r.polygon for r in floorplan.regions]))
    scene = Scene((0.0, 0.0, canvas.legend_x, canvas.map_height), walls, symbols, furniture, path, inside)
    return labels, scene


def label_layer(placed: list[Placed]) -> list[str]:
    """Leader lines, then the words, each centred in its box."""
    out = ['<g id="labels">']
    for p in placed:
        if p.leader is not None:
            (ax, ay), (lx, ly) = p.label.anchor, p.leader
            out.append(f'<line x1="{ax:.1f}" y1="{ay:.1f}" x2="{lx:.1f}" y2="{ly:.1f}" stroke="#888" stroke-width="0.8"/>')
    for p in placed:
        if p.label.backed or p.on_path:
            x0, y0, x1, y1 = p.box
            out.append(f'<rect x="{x0:.1f}" y="{y0:.1f}" width="{x1 - x0:.1f}" height="{y1 - y0:.1f}" fill="white" fill-opacity="0.75"/>')
    for p in placed:
        cx, cy = p.centre
        bold = ' font-weight="bold"' if p.label.bold else ""
        out.append(
            f'<text class="label" x="{cx:.1f}" y="{cy:.1f}" font-size="{p.label.size}" fill="{p.label.colour}"'
            f' text-anchor="middle" dominant-baseline="central"{bold}>{escape(p.label.words)}</text>'
        )
    out.append("</g>")
    return out


# --- scale bar and legend --------------------------------------------------------------------------------


def scale_bar(canvas: Canvas) -> list[str]:
    """A bar of a round number of metres, about a quarter of the map wide, under the map's left corner."""
    span = (canvas.xmax - canvas.xmin) / 4
    metres = max((m for m in (0.5, 1, 2, 5, 10, 20, 50, 100, 200, 500, 1000) if m <= span), default=0.5)
    x0, y = MARGIN * canvas.scale, canvas.map_height + 14
    x1 = x0 + metres * canvas.scale
    half = (x0 + x1) / 2
    return [
        '<g id="scale">',
        f'<rect x="{x0:.1f}" y="{y - 3:.1f}" width="{half - x0:.1f}" height="6" fill="#222"/>',
        f'<rect x="{half:.1f}" y="{y - 3:.1f}" width="{x1 - half:.1f}" height="6" fill="white" stroke="#222"/>',
        f'<text x="{x0:.1f}" y="{y + 14:.1f}" font-size="10" fill="#222" text-anchor="middle">0</text>',
        f'<text x="{x1:.1f}" y="{y + 14:.1f}" font-size="10" fill="#222" text-anchor="middle">{metres:g} m</text>',
        "</g>",
    ]


class LegendWriter:
    """Lines of the panel beside the map, laid out top to bottom; ``height`` is how far they reach."""

    def __init__(self, canvas: Canvas):
        self.x0 = canvas.legend_x + 12
        self.width = canvas.legend_width - 24
        self.y = 20.0
        self.out: list[str] = []

    def heading(self, words: str) -> None:
        self.out.append(f'<text x="{self.x0:.0f}" y="{self.y:.0f}" font-size="13" font-weight="bold">{escape(words)}</text>')
        self.y += LEGEND_LINE + 5

    def row(self, words: str, symbol: str = "", indent: float = 0.0, colour: str = "#222", tall: bool = False,
            under_symbols: bool = False) -> None:
        """Words wrapped to the panel (never cut), after a symbol drawn in the row's first 22 pixels (``under_symbols``:
        where the words of rows with a symbol begin, without one); a ``tall`` row leaves room for a symbol taller than a line."""
        x = self.x0 + indent + (24 if symbol or under_symbols else 0)
        lines = wrap(words, self.x0 + self.width - x, LEGEND_SIZE)
        self.out.append(symbol.format(x=self.x0 + indent, y=self.y))
        spans = "".join(f'<tspan x="{x:.0f}" dy="{LEGEND_LINE}">{escape(line)}</tspan>' for line in lines[1:])
        self.out.append(f'<text x="{x:.0f}" y="{self.y:.0f}" font-size="{LEGEND_SIZE}" fill="{colour}">{escape(lines[0])}{spans}</text>')
        self.y += LEGEND_LINE * len(lines) + (6 if tall else 0)

    def gap(self) -> None:
        self.y += 8

    @property
    def height(self) -> float:
        return self.y + 8


def _key_symbol(svg: str) -> str:
    """A symbol drawn around (11, -4) of a legend row, as a template for LegendWriter.row."""
    return '<g transform="translate({x:.1f},{y:.1f})">' + svg.replace("{", "{{").replace("}", "}}") + "</g>"


#: the red cross of a broken rule, small, for the legend
BROKEN_CROSS = (f'<g stroke="{CLOSED_COLOUR}" stroke-width="3"><line x1="5" y1="-10" x2="17" y2="2"/>'
                '<line x1="5" y1="2" x2="17" y2="-10"/></g>')


def key_rows(drawn: Drawn, open_state: Mapping[str, bool], floorplan: Floorplan, trace=None) -> list[tuple[str, str]]:
    """(symbol, words) for each kind of thing the picture shows, and only those."""
    rows = []
    if drawn.start is not None:
        rows.append((_key_symbol(start_symbol(11, -4)), ("where the robot started" if trace is not None else "where the robot starts") + (
            " (placed there: the controller starts in another region than the map's start)" if drawn.placed_start else "")))
    if drawn.end is not None:
        rows.append((_key_symbol(end_symbol(11, -4)), "where the robot ended"))
    if trace is not None and any(drawn_path(trace, s)[1:] for s in trace.steps):
        rows.append((_key_symbol(f'<line x1="0" y1="-4" x2="10" y2="-4" stroke="{step_colour(0, 2)}" stroke-width="4"/>'
                                 f'<line x1="11" y1="-4" x2="22" y2="-4" stroke="{step_colour(1, 2)}" stroke-width="4"/>'),
                     "the robot's path, first step blue to last step red"))
    if drawn.person is not None:
        rows.append((_key_symbol(person_figure(11, -6)), "the person" + (" at the end of the run" if trace is not None else "")))
    doors = [open_state.get(d.name, d.initially_open) for d in floorplan.doors]
    boxes = [open_state.get(c.name, c.initially_open) for c in floorplan.containers]
    when = " at the end of the run" if trace is not None else ""
    for is_open, colour, words in ((True, OPEN_COLOUR, "open"), (False, CLOSED_COLOUR, "closed")):
        if is_open in doors:
            rows.append((_key_symbol(f'<line x1="2" y1="-4" x2="20" y2="-4" stroke="{colour}" stroke-width="6"/>'), f"a door, {words}{when}"))
        if is_open in boxes:
            rows.append((_key_symbol(f'<rect x="5" y="-10" width="12" height="12" fill="white" stroke="{colour}" stroke-width="3"/>'),
                         f"a container, {words}{when}"))
    if drawn.objects:
        rows.append((_key_symbol(f'<circle cx="11" cy="-4" r="5" fill="{OBJECT_FILL}" stroke="{OBJECT_STROKE}"/>'),
                     "an object" + (" where it was at the end of the run" if trace is not None else "")))
    if drawn.events:
        rows.append((_key_symbol(event_mark(11, -4, 3)[0]), "something happened here in the step of that number"))
    if trace is not None and _violation(trace) is not None:
        rows.append((_key_symbol(BROKEN_CROSS), "where the robot broke a rule"))
    if drawn.roadmap:
        rows.append((_key_symbol('<g opacity="0.7"><line x1="3" y1="-1" x2="19" y2="-8" stroke="#9aa7b8"/>'
                                 '<circle cx="3" cy="-1" r="1.6" fill="#6b7a90"/><circle cx="19" cy="-8" r="1.6" fill="#6b7a90"/></g>'),
                     "the roadmap: its samples and edges"))
    return rows


def legend_rows(trace) -> list[tuple[int, int, str]]:
    """(first step, last step, words) with runs of steps that did the same thing, and nothing else, merged into one row."""
    rows: list[tuple[int, int, str]] = []
    for step in trace.steps:
        previous = trace.steps[step.index - 1] if step.index > 0 else None
        alone = step.events or step.reentry is not None or (previous is not None and (previous.events or previous.reentry))
        if rows and not alone and rows[-1][2] == step.words and rows[-1][1] == step.index - 1:
            rows[-1] = (rows[-1][0], step.index, step.words)
        else:
            rows.append((step.index, step.index, step.words))
    return rows


def legend(writer: LegendWriter, key: list[tuple[str, str]], trace=None, marked: Mapping[int, set[str]] | None = None) -> list[str]:
    """The key, then for a run its steps (with their events, the one the map marks under its numbered mark) and the stop;
    ``marked`` holds the words of the marked events of each step."""
    marked = marked or {}
    if key:
        writer.heading("key")
        for symbol, words in key:
            writer.row(words, symbol, tall=True)
        writer.gap()
    if trace is not None:
        writer.heading("steps")
        writer.row(scenario_words(trace), colour="#555")
        count = len(trace.steps)
        for first, last, words in legend_rows(trace):
            swatch = f'<rect x="{{x:.0f}}" y="{{y:.0f}}" width="12" height="10" fill="{step_colour(first, count)}" transform="translate(0,-8)"/>'
            label = f"{first}{f'-{last}' if last > first else ''}: {words}"
            writer.row(label, swatch)
            step = trace.steps[first]
            mark = _key_symbol(event_mark(11, -4, first)[0]) if first in marked else ""
            for event in step.events if first == last else ():
                here = mark and event in marked[first]
                writer.row(event, mark if here else "", indent=18, colour=EVENT_COLOUR, under_symbols=True)
                mark = "" if here else mark
            if mark:
                writer.row("marked on the map", mark, indent=18, colour=EVENT_COLOUR)
        writer.gap()
        outcome = getattr(trace, "outcome", None)
        writer.row(f"stop: {trace.stop}" + (f", task {outcome.task}" if outcome is not None else ""), colour="#555")
        if outcome is not None:
            writer.row(outcome.message, colour="#555")
        if _violation(trace) is not None:
            writer.row(_violation(trace).describe(), _key_symbol(BROKEN_CROSS), colour=CLOSED_COLOUR, tall=True)
    return ['<g id="legend">'] + writer.out + ["</g>"]


# --- the pictures ---------------------------------------------------------------------------------------


def _picture(floorplan: Floorplan, drawn: Drawn, open_state: Mapping[str, bool], body: Callable[[Canvas], list[str]],
             trace=None, marked: Mapping[int, set[str]] | None = None) -> tuple[str, list[Placed]]:
    """The map, its labels, the scale bar and the legend; the picture is as tall as the longer of map and legend."""
    canvas = Canvas(floorplan, legend_height=0.0, footer=FOOTER)
    writer = LegendWriter(canvas)
    panel = legend(writer, key_rows(drawn, open_state, floorplan, trace), trace, marked)
    canvas.height = max(canvas.height, writer.height)
    parts = [canvas.header()] + body(canvas)
    labels, scene = map_labels(canvas, floorplan, drawn, open_state, trace)
    placed = place_labels(labels, scene)
    parts += label_layer(placed) + scale_bar(canvas) + panel
    return "\n".join(parts + ["</svg>"]), placed


def floorplan_picture(floorplan: Floorplan, roadmap=None) -> tuple[str, list[Placed]]:
    """The map alone in its initial state, and where its labels went."""
    initial = {d.name: d.initially_open for d in floorplan.doors} | {c.name: c.initially_open for c in floorplan.containers}
    places = {o.name: o.location for o in floorplan.objects}
    drawn = Drawn(start=tuple(floorplan.robot.start), objects={n: object_point(floorplan, n, p) for n, p in places.items()},
                  roadmap=roadmap is not None)

    def body(canvas: Canvas) -> list[str]:
        parts = floorplan_layers(canvas, floorplan, roadmap, labelled=False)
        parts += [door_element(canvas, d, initial[d.name]) for d in floorplan.doors]
        parts += container_layer(canvas, floorplan, initial, labelled=False) + object_layer(canvas, places, drawn.objects)
        return parts + [start_symbol(*canvas.xy(*drawn.start))]

    return _picture(floorplan, drawn, initial, body)


def trace_picture(floorplan: Floorplan, trace, roadmap=None) -> tuple[str, list[Placed]]:
    """The run, and where its labels went: doors as they ended, the path coloured by step, marks where things happened."""
    final = trace.final_world
    pose = tuple(final["pose"])
    start = tuple(trace.initial_world["pose"])
    put_down = put_down_points(floorplan, trace)
    objects = {n: put_down.get(n) or object_point(floorplan, n, p, pose) for n, p in final["objects"].items()}
    person = person_point(floorplan, final["person"]) if final.get("person") else None
    drawn = Drawn(start, pose, start != tuple(floorplan.robot.start), person, objects, run_events(floorplan, trace),
                  roadmap is not None)

    def body(canvas: Canvas) -> list[str]:
        parts = floorplan_layers(canvas, floorplan, roadmap, labelled=False)
        parts += [door_element(canvas, d, final["open"][d.name]) for d in floorplan.doors]
        parts += container_layer(canvas, floorplan, final["open"], labelled=False)
        parts += path_layer(canvas, trace)
        parts += object_layer(canvas, final["objects"], objects)
        if person is not None:
            parts.append(person_marker(canvas, floorplan, final["person"], labelled=False))
        parts += markers(canvas, start, pose)
        parts += violation_marker(canvas, trace, labelled=False)
        return parts + event_layer(canvas, drawn.events)

    marked: dict[int, set[str]] = {}
    for event in drawn.events:
        marked.setdefault(event.step, set()).add(event.words)
    return _picture(floorplan, drawn, final["open"], body, trace, marked)


def render_floorplan_svg(floorplan: Floorplan, roadmap=None) -> str:
    """The map alone, in its initial state."""
    return floorplan_picture(floorplan, roadmap)[0]


def render_trace_svg(floorplan: Floorplan, trace, roadmap=None) -> str:
    """The run: the map with doors as they ended, the path coloured by step, start/end markers, a legend."""
    return trace_picture(floorplan, trace, roadmap)[0]


#: what needs cairosvg, in the message when it is missing (semplan.extras)
PNG_FEATURE = "a .png picture (an .svg one needs nothing more)"


def svg_to_png(svg: str) -> bytes:
    """PNG bytes of an SVG document, through cairosvg (the 'render' extra)."""
    from semplan.extras import require

    return require("cairosvg", PNG_FEATURE).svg2png(bytestring=svg.encode("utf-8"))
