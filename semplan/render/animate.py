"""An animation of a run: a self-contained HTML page around an SVG animated with SMIL.

No script drives the motion: the robot follows its path through
``<animateMotion>`` timed by the simulation clock, doors and containers change
colour and objects appear and disappear through ``<set>`` at the moments the
world changed. A few lines of script only offer pause, restart and a clock.
"""

from __future__ import annotations

import json
from html import escape

import numpy as np

from semplan.render.svg import (
    CLOSED_COLOUR,
    OPEN_COLOUR,
    Canvas,
    container_layer,
    door_element,
    door_labels,
    floorplan_layers,
    object_point,
    path_layer,
    person_marker,
    region_labels,
    text,
    violation_marker,
)
from semplan.world.model import Floorplan

#: simulated seconds per second of playback
DEFAULT_SPEEDUP = 4.0


def _at(t: float, speedup: float) -> str:
    return f"{t / speedup:.3f}s"


def _motion(canvas: Canvas, trace, speedup: float) -> str:
    """``<animateMotion>`` through every point of the run, paced by the clock at each point."""
    points, times = [], []
    for step in trace.steps:
        points.extend(canvas.xy(x, y) for x, y in step.path)
        times.extend(step.times)
    total = times[-1] - times[0] if times else 0.0
    if len(points) < 2 or total <= 0:
        return ""
    xy = np.array(points)
    travelled = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(xy, axis=0), axis=1))])
    length = travelled[-1]
    key_points = travelled / length if length > 0 else np.zeros(len(xy))
    key_times = (np.array(times) - times[0]) / total
    path = "M " + " L ".join(f"{x:.1f},{y:.1f}" for x, y in xy)
    return (
        f'<animateMotion dur="{total / speedup:.3f}s" fill="freeze" calcMode="linear" path="{path}"'
        f' keyPoints="{";".join(f"{k:.5f}" for k in key_points)}" keyTimes="{";".join(f"{k:.5f}" for k in key_times)}"/>'
    )


def _door_changes(trace, name: str, speedup: float, attribute: str = "stroke") -> str:
    return "".join(
        f'<set attributeName="{attribute}" to="{OPEN_COLOUR if is_open else CLOSED_COLOUR}" begin="{_at(t, speedup)}" fill="freeze"/>'
        for t, changed, is_open in trace.openings
        if changed == name
    )


def _objects(canvas: Canvas, floorplan: Floorplan, trace, speedup: float) -> tuple[list[str], list[str]]:
    """Object markers in the world (shown while the object lies there) and carried by the robot."""
    placed, carried = [], []
    for name, first_place in sorted(trace.initial_world["objects"].items()):
        spans, place, since = [], first_place, 0.0
        for t, moved, where in trace.object_moves:
            if moved == name:
                spans.append((place, since, t))
                place, since = where, t
        spans.append((place, since, None))
        for place, start, end in spans:
            timing = f'<set attributeName="visibility" to="visible" begin="{_at(start, speedup)}"' + (
                f' end="{_at(end, speedup)}"/>' if end is not None else ' fill="freeze"/>'
            )
            if place == "robot":
                carried.append(
                    f'<g visibility="hidden">{timing}<circle cx="7" cy="-7" r="5" fill="#f2b01e" stroke="#7a5600"/>'
                    f'<text x="14" y="-10" font-size="10" fill="#7a5600">{escape(name)}</text></g>'
                )
                continue
            x, y = object_point(floorplan, name, place)
            px, py = canvas.xy(x, y)
            placed.append(
                f'<g visibility="hidden">{timing}<circle cx="{px:.1f}" cy="{py:.1f}" r="5" fill="#f2b01e" stroke="#7a5600"/>'
                f"{text(canvas, x + 0.12, y, name, 10, '#7a5600', 'start')}</g>"
            )
    return placed, carried


def _person(canvas: Canvas, floorplan: Floorplan, trace, speedup: float) -> list[str]:
    """The person in each region they stand in, visible while they are there."""
    stays, region, since = [], trace.initial_world.get("person"), 0.0
    for t, where in trace.person_moves:
        stays.append((region, since, t))
        region, since = where, t
    stays.append((region, since, None))
    out = []
    for region, start, end in stays:
        if region is None:
            continue
        timing = f'<set attributeName="visibility" to="visible" begin="{_at(start, speedup)}"' + (
            f' end="{_at(end, speedup)}"/>' if end is not None else ' fill="freeze"/>'
        )
        out.append(person_marker(canvas, floorplan, region, timing))
    return out


def _captions(canvas: Canvas, trace, speedup: float) -> list[str]:
    out = []
    for i, step in enumerate(trace.steps):
        end = f' end="{_at(trace.steps[i + 1].start_time, speedup)}"' if i + 1 < len(trace.steps) else ' fill="freeze"'
        out.append(
            f'<text x="12" y="{canvas.height - 12:.0f}" font-size="15" font-weight="bold" fill="#111" visibility="hidden">'
            f'<set attributeName="visibility" to="visible" begin="{_at(step.start_time, speedup)}"{end}/>'
            f"step {step.index}: {escape(step.words)}</text>"
        )
    return out


def render_animation_html(floorplan: Floorplan, trace, roadmap=None, speedup: float = DEFAULT_SPEEDUP) -> str:
    """A page that plays the run at ``speedup`` times real time, with a table of the steps below."""
    canvas = Canvas(floorplan)
    initial = trace.initial_world["open"]
    parts = [canvas.header()] + floorplan_layers(canvas, floorplan, roadmap)
    parts.append('<g opacity="0.35">' + "".join(path_layer(canvas, trace)) + "</g>")
    parts += [door_element(canvas, d, initial[d.name], _door_changes(trace, d.name, speedup)) for d in floorplan.doors]
    parts += container_layer(canvas, floorplan, initial, lambda name: _door_changes(trace, name, speedup))
    placed, carried = _objects(canvas, floorplan, trace, speedup)
    parts += placed + _person(canvas, floorplan, trace, speedup)
    parts += region_labels(canvas, floorplan) + door_labels(canvas, floorplan)
    motion = _motion(canvas, trace, speedup)
    start = canvas.xy(*trace.initial_world["pose"])
    placement = "" if motion else f' transform="translate({start[0]:.1f},{start[1]:.1f})"'
    radius = floorplan.robot.radius * canvas.scale
    parts.append(
        f'<g id="robot"{placement}>{motion}<circle r="{radius:.1f}" fill="#1f77b4" stroke="#0b3d63" stroke-width="2"/>'
        + "".join(carried)
        + "</g>"
    )
    parts += violation_marker(canvas, trace) + _captions(canvas, trace, speedup)
    svg = "\n".join(parts + ["</svg>"])
    violation = trace.outcome.violation if trace.outcome is not None else None
    rows = "\n".join(
        f"<tr><td>{s.index}</td><td>{s.start_time:.1f}</td><td>{escape(str(s.location))}</td><td>{escape(str(s.actual_region))}</td>"
        f"<td>{escape(s.words)}</td><td>{escape('; '.join(s.events))}"
        + (f'<br><b style="color:#d62728">{escape(violation.describe())}</b>'
           if violation is not None and violation.step == s.index else "")
        + "</td></tr>"
        for s in trace.steps
    )
    stop = f"{trace.stop}: {trace.stop_message}" + (f" (task {trace.outcome.task}: {trace.outcome.message})"
                                                     if trace.outcome is not None else "")
    title = escape(f"{trace.spec_name} — {trace.scenario}")
    total = trace.steps[-1].end_time if trace.steps else 0.0
    return _PAGE.format(
        title=title,
        svg=svg,
        rows=rows,
        stop=escape(stop),
        speedup=json.dumps(speedup),
        total=json.dumps(round(total, 3)),
    )


_PAGE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{title}</title>
<style>
body {{ font-family: Helvetica, Arial, sans-serif; margin: 1.5em; color: #222; }}
table {{ border-collapse: collapse; margin-top: 1em; font-size: 13px; }}
td, th {{ border: 1px solid #ccc; padding: 2px 8px; text-align: left; }}
button {{ margin-right: .5em; }}
</style></head>
<body>
<h2>{title}</h2>
<p><button id="play">pause</button><button id="restart">restart</button> t = <span id="clock">0.0</span> s
(playing at {speedup}&times;)</p>
{svg}
<p>{stop}</p>
<table><tr><th>step</th><th>t (s)</th><th>controller</th><th>A(x,y)</th><th>what the robot did</th><th>events</th></tr>
{rows}
</table>
<script>
const svg = document.querySelector("svg"), speedup = {speedup}, total = {total};
const play = document.getElementById("play"), clock = document.getElementById("clock");
play.onclick = () => {{
  if (svg.animationsPaused()) {{ svg.unpauseAnimations(); play.textContent = "pause"; }}
  else {{ svg.pauseAnimations(); play.textContent = "play"; }}
}};
document.getElementById("restart").onclick = () => {{ svg.setCurrentTime(0); svg.unpauseAnimations(); play.textContent = "pause"; }};
(function tick() {{ clock.textContent = Math.min(svg.getCurrentTime() * speedup, total).toFixed(1); requestAnimationFrame(tick); }})();
</script>
</body></html>
"""
