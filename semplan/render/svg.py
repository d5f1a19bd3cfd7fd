"""Pictures of a floorplan and of a run, as SVG written by hand (no drawing library needed).

Layers, bottom to top: regions (rooms filled, nested areas dashed), walls and
furniture, the roadmap (optional), doors (red when closed, green when open),
containers and objects, the robot's path coloured by step with start and end
markers, labels, and a legend of the steps.
"""

from __future__ import annotations

import colorsys
from collections.abc import Callable, Iterable, Mapping
from html import escape

from shapely.geometry import LineString, MultiPolygon, Point, Polygon
from shapely.ops import polylabel

from semplan.world.model import Floorplan

OPEN_COLOUR = "#2ca02c"
CLOSED_COLOUR = "#d62728"
ROOM_FILLS = ("#eef3fb", "#fbf3e6", "#eefaf0", "#f8eefb", "#fbfbe8", "#e9f7f7")
MARGIN = 0.4
LEGEND_WIDTH = 5.2
#: legend entries longer than this are cut, the full words are in the tooltip
LEGEND_CHARS = 48


def step_colour(index: int, count: int) -> str:
    """Colours run from blue (first step) through green to red (last step)."""
    hue = 0.66 * (1.0 - index / max(count - 1, 1))
    r, g, b = colorsys.hsv_to_rgb(hue, 0.85, 0.8)
    return f"#{int(r * 255):02x}{int(g * 255):02x}{int(b * 255):02x}"


#: legend rows are this many pixels apart; the first starts at LEGEND_TOP, the stop lines need LEGEND_FOOT
LEGEND_ROW, LEGEND_TOP, LEGEND_FOOT = 16, 56, 56


class Canvas:
    """Map coordinates (metres, y up) to SVG pixels (y down); ``legend_rows`` makes room for a legend that long."""

    def __init__(self, floorplan: Floorplan, scale: float = 60.0, legend: bool = False, legend_rows: int = 0):
        shapes = [r.polygon for r in floorplan.regions] + [o.polygon for o in floorplan.obstacles]
        xs = [c for s in shapes for c in (s.bounds[0], s.bounds[2])]
        ys = [c for s in shapes for c in (s.bounds[1], s.bounds[3])]
        self.xmin, self.xmax = min(xs) - MARGIN, max(xs) + MARGIN
        self.ymin, self.ymax = min(ys) - MARGIN, max(ys) + MARGIN
        self.scale = scale
        self.legend_x = (self.xmax - self.xmin) * scale
        self.width = self.legend_x + (LEGEND_WIDTH * scale if legend else 0.0)
        self.map_height = (self.ymax - self.ymin) * scale
        self.height = max(self.map_height, LEGEND_TOP + LEGEND_ROW * legend_rows + LEGEND_FOOT if legend else 0.0)

    def xy(self, x: float, y: float) -> tuple[float, float]:
        """Pixels of a map point; a legend taller than the map leaves the map at the top."""
        return ((x - self.xmin) * self.scale, (self.ymax - y) * self.scale)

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
        out.append(f'<path d="{canvas.polygon_path(region.polygon)}" fill="{ROOM_FILLS[i % len(ROOM_FILLS)]}" fill-rule="evenodd" stroke="none"/>')
    for region in floorplan.regions:
        if region.kind != "room":
            out.append(
                f'<path d="{canvas.polygon_path(region.polygon)}" fill="#fff7d6" fill-opacity="0.7" stroke="#b59b3b"'
                ' stroke-width="1.2" stroke-dasharray="5,3"/>'
            )
    out.append("</g>")
    return out


def obstacle_layer(canvas: Canvas, floorplan: Floorplan) -> list[str]:
    out = ['<g id="obstacles">']
    for obstacle in floorplan.obstacles:
        wall = obstacle.kind == "wall"
        fill, stroke = ("#3b3b3b", "none") if wall else ("#d9c7a7", "#8c7650")
        out.append(f'<path d="{canvas.polygon_path(obstacle.polygon)}" fill="{fill}" stroke="{stroke}" fill-rule="evenodd"><title>{escape(obstacle.name)}</title></path>')
        if not wall:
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


def container_layer(
    canvas: Canvas, floorplan: Floorplan, open_state: Mapping[str, bool], inner: Callable[[str], str] | None = None
) -> list[str]:
    """Containers as small boxes, red or green; ``inner(name)`` goes inside each box (animations)."""
    out = ['<g id="containers">']
    for container in floorplan.containers:
        x, y = floorplan.free_point_in_region(container.region)
        is_open = open_state.get(container.name, container.initially_open)
        colour = OPEN_COLOUR if is_open else CLOSED_COLOUR
        px, py = canvas.xy(x, y - 0.45)
        s = 0.22 * canvas.scale
        out.append(
            f'<rect x="{px - s / 2:.1f}" y="{py - s / 2:.1f}" width="{s:.1f}" height="{s:.1f}"'
            f' fill="white" stroke="{colour}" stroke-width="3"><title>{escape(container.name)}</title>'
            f"{inner(container.name) if inner else ''}</rect>"
        )
        if inner is None:
            out.append(text(canvas, x, y - 0.8, f"{container.name} ({'open' if is_open else 'closed'})", 9, colour))
        else:
            out.append(text(canvas, x, y - 0.8, container.name, 9, "#444"))
    out.append("</g>")
    return out


def object_point(floorplan: Floorplan, name: str, place: str, robot_pose=None) -> tuple[float, float]:
    """Where to draw an object: its own position, in its container, or on the robot."""
    if place == "robot" and robot_pose is not None:
        return (robot_pose[0] + 0.18, robot_pose[1] + 0.18)
    for obj in floorplan.objects:
        if obj.name == name and obj.position is not None and obj.location == place:
            return obj.position
    for container in floorplan.containers:
        if container.name == place:
            x, y = floorplan.free_point_in_region(container.region)
            return (x, y - 0.45)
    x, y = floorplan.free_point_in_region(place)
    return (x + 0.35, y - 0.3)


def object_layer(canvas: Canvas, floorplan: Floorplan, places: Mapping[str, str], robot_pose=None) -> list[str]:
    out = ['<g id="objects">']
    for name, place in sorted(places.items()):
        x, y = object_point(floorplan, name, place, robot_pose)
        px, py = canvas.xy(x, y)
        out.append(f'<circle cx="{px:.1f}" cy="{py:.1f}" r="5" fill="#f2b01e" stroke="#7a5600"><title>{escape(name)}: {escape(place)}</title></circle>')
        out.append(text(canvas, x + 0.12, y, name, 10, "#7a5600", "start"))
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


def person_marker(canvas: Canvas, floorplan: Floorplan, region: str, inner: str = "") -> str:
    """A small figure standing in ``region``; ``inner`` goes inside it (animations)."""
    x, y = canvas.xy(*person_point(floorplan, region))
    hidden = ' visibility="hidden"' if inner else ""
    return (
        f'<g class="person"{hidden}><title>the person</title>{inner}'
        f'<circle cx="{x:.1f}" cy="{y - 9:.1f}" r="4.5" fill="#8e44ad"/>'
        f'<path d="M {x - 6:.1f},{y + 9:.1f} L {x:.1f},{y - 4:.1f} L {x + 6:.1f},{y + 9:.1f} Z" fill="#8e44ad"/>'
        f'<text x="{x + 9:.1f}" y="{y:.1f}" font-size="9" fill="#8e44ad">person</text></g>'
    )


def region_labels(canvas: Canvas, floorplan: Floorplan) -> list[str]:
    out = []
    for region in floorplan.regions:
        x, y = floorplan.free_point_in_region(region.name)
        size = 15 if region.kind == "room" else 11
        out.append(text(canvas, x, y + 0.45, region.name.replace("_", " "), size, "#334", font_weight="bold"))
    return out


def floorplan_layers(canvas: Canvas, floorplan: Floorplan, roadmap=None) -> list[str]:
    """Everything that does not change during a run."""
    layers = region_layer(canvas, floorplan) + obstacle_layer(canvas, floorplan)
    if roadmap is not None:
        layers += roadmap_layer(canvas, roadmap.nodes, roadmap.edges)
    return layers


def path_layer(canvas: Canvas, trace) -> list[str]:
    out = ['<g id="path" fill="none" stroke-linejoin="round" stroke-linecap="round">']
    count = len(trace.steps)
    for step in trace.steps:
        if step.moved:
            # earlier steps are drawn wider and underneath, so a way back over the same ground leaves them visible
            width = 2.5 + 5.0 * (1.0 - step.index / max(count - 1, 1))
            out.append(
                f'<polyline points="{canvas.points(step.path)}" stroke="{step_colour(step.index, count)}" stroke-width="{width:.1f}">'
                f"<title>step {step.index}: {escape(step.words)}</title></polyline>"
            )
    out.append("</g>")
    return out


def markers(canvas: Canvas, start, end) -> list[str]:
    (sx, sy), (ex, ey) = canvas.xy(*start), canvas.xy(*end)
    return [
        f'<circle cx="{sx:.1f}" cy="{sy:.1f}" r="8" fill="none" stroke="#111" stroke-width="2.5"/>',
        text(canvas, start[0], start[1] - 0.35, "start", 10, "#111"),
        f'<rect x="{ex - 6:.1f}" y="{ey - 6:.1f}" width="12" height="12" fill="#111"/>',
        text(canvas, end[0], end[1] + 0.35, "end", 10, "#111"),
    ]


def legend_rows(trace) -> list[tuple[int, int, str]]:
    """(first step, last step, words) with runs of steps that did the same thing merged into one row."""
    rows: list[tuple[int, int, str]] = []
    for step in trace.steps:
        if rows and rows[-1][2] == step.words and rows[-1][1] == step.index - 1:
            rows[-1] = (rows[-1][0], step.index, step.words)
        else:
            rows.append((step.index, step.index, step.words))
    return rows


def _short(words: str) -> str:
    return words if len(words) <= LEGEND_CHARS else words[: LEGEND_CHARS - 1] + "…"


def legend(canvas: Canvas, trace) -> list[str]:
    x0 = canvas.legend_x + 12
    out = [
        f'<g id="legend" font-size="11"><text x="{x0}" y="20" font-size="13" font-weight="bold">steps</text>',
        f'<text x="{x0}" y="36" fill="#555">{escape(trace.scenario[:LEGEND_CHARS])}</text>',
    ]
    count = len(trace.steps)
    y = LEGEND_TOP
    for first, last, words in legend_rows(trace):
        colour = step_colour(first, count)
        out.append(f'<rect x="{x0}" y="{y - 8}" width="12" height="10" fill="{colour}"/>')
        label = f"{first}{f'-{last}' if last > first else ''}: {words}"
        out.append(f'<text x="{x0 + 18}" y="{y}">{escape(_short(label))}<title>{escape(label)}</title></text>')
        y += LEGEND_ROW
    outcome = getattr(trace, "outcome", None)
    task = f", task {outcome.task}" if outcome is not None else ""
    out.append(f'<text x="{x0}" y="{canvas.height - 36:.0f}" fill="#555">stop: {escape(trace.stop)}{task}</text>')
    if outcome is not None:
        out.append(f'<text x="{x0}" y="{canvas.height - 18:.0f}" fill="#555">{escape(_short(outcome.message))}'
                   f"<title>{escape(outcome.message)}</title></text>")
    out.append("</g>")
    return out


def violation_marker(canvas: Canvas, trace) -> list[str]:
    """A red cross where the robot broke a guarantee, labelled with the rule; nothing when it broke none."""
    outcome = getattr(trace, "outcome", None)
    violation = outcome.violation if outcome is not None else None
    if violation is None:
        return []
    x, y = canvas.xy(*violation.point)
    words = violation.describe()
    return [
        f'<g id="violation" stroke="{CLOSED_COLOUR}" stroke-width="4" stroke-linecap="round"><title>{escape(words)}</title>'
        f'<line x1="{x - 9:.1f}" y1="{y - 9:.1f}" x2="{x + 9:.1f}" y2="{y + 9:.1f}"/>'
        f'<line x1="{x - 9:.1f}" y1="{y + 9:.1f}" x2="{x + 9:.1f}" y2="{y - 9:.1f}"/></g>',
        text(canvas, violation.point[0], violation.point[1] + 0.4, f"broke: {_short(violation.clause.text)}", 11,
             CLOSED_COLOUR, font_weight="bold"),
    ]


def render_floorplan_svg(floorplan: Floorplan, roadmap=None) -> str:
    """The map alone, in its initial state."""
    canvas = Canvas(floorplan)
    initial = {d.name: d.initially_open for d in floorplan.doors} | {c.name: c.initially_open for c in floorplan.containers}
    places = {o.name: o.location for o in floorplan.objects}
    parts = [canvas.header()] + floorplan_layers(canvas, floorplan, roadmap)
    parts += [door_element(canvas, d, initial[d.name]) for d in floorplan.doors]
    parts += container_layer(canvas, floorplan, initial) + object_layer(canvas, floorplan, places)
    parts += region_labels(canvas, floorplan) + door_labels(canvas, floorplan)
    parts.append(markers(canvas, floorplan.robot.start, floorplan.robot.start)[0])
    return "\n".join(parts + ["</svg>"])


def render_trace_svg(floorplan: Floorplan, trace, roadmap=None) -> str:
    """The run: the map with doors as they ended, the path coloured by step, start/end markers, a legend."""
    canvas = Canvas(floorplan, legend=True, legend_rows=len(legend_rows(trace)))
    final = trace.final_world
    pose = tuple(final["pose"])
    parts = [canvas.header()] + floorplan_layers(canvas, floorplan, roadmap)
    parts += [door_element(canvas, d, final["open"][d.name]) for d in floorplan.doors]
    parts += container_layer(canvas, floorplan, final["open"])
    parts += path_layer(canvas, trace)
    parts += object_layer(canvas, floorplan, final["objects"], pose)
    if final.get("person"):
        parts.append(person_marker(canvas, floorplan, final["person"]))
    parts += region_labels(canvas, floorplan) + door_labels(canvas, floorplan)
    parts += markers(canvas, tuple(trace.initial_world["pose"]), pose)
    parts += violation_marker(canvas, trace)
    parts += legend(canvas, trace)
    return "\n".join(parts + ["</svg>"])


def svg_to_png(svg: str) -> bytes:
    """PNG bytes of an SVG document, through cairosvg (an optional dependency)."""
    try:
        import cairosvg
    except ImportError:
        from semplan.errors import SemplanError

        raise SemplanError("PNG output needs the cairosvg package (pip install cairosvg); SVG works without it") from None
    return cairosvg.svg2png(bytestring=svg.encode("utf-8"))
