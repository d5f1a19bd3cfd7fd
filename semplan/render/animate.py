"""An animation of a run: a self-contained HTML page whose map a small inline script draws at any moment.

The page carries the run as data (the robot's track, when each door and
container opened or closed, where each object and the person were from when to
when, the steps in words) and one function that draws the map at a time ``t``.
A timeline scrubber, step forward/back (buttons and the arrow keys) and
play/pause all only choose ``t`` (and the step shown), so whatever the reader
does, the map and the step's words and sensor changes beside it agree. The page
fetches nothing: no network, no external script.
"""

from __future__ import annotations

import json
from html import escape

from semplan.render.svg import (
    CLOSED_COLOUR,
    OPEN_COLOUR,
    Canvas,
    container_layer,
    door_element,
    door_labels,
    drawn_path,
    floorplan_layers,
    object_point,
    path_layer,
    person_marker,
    put_down_point,
    region_labels,
    text,
    violation_marker,
)
from semplan.render.table import late_reports, run_title, sensor_changes, where
from semplan.world.model import Floorplan

#: simulated seconds per second of playback
DEFAULT_SPEEDUP = 4.0


def _track(canvas: Canvas, trace) -> list[list[float]]:
    """``[t, x, y]`` (pixels) at every point of the run in time order; the page puts the robot between two by the clock."""
    track = []
    for step in trace.steps:
        driven = drawn_path(trace, step)  # a placement at the start is not driven
        times = step.times[len(step.path) - len(driven):]
        track += [[round(t, 3), round(px, 1), round(py, 1)] for (x, y), t in zip(driven, times)
                  for px, py in [canvas.xy(x, y)]]
    return track or [[0.0, *(round(c, 1) for c in canvas.xy(*trace.initial_world["pose"]))]]


def _openings(trace) -> dict[str, list[list]]:
    """For each door and container: ``[t, open]`` from its state at the start, in time order."""
    changes = {name: [[0.0, is_open]] for name, is_open in trace.initial_world["open"].items()}
    for t, name, is_open in trace.openings:
        changes.setdefault(name, []).append([round(t, 3), is_open])
    return changes


def _openable(name: str) -> str:
    """Marks its parent element as the door or container ``name``: the page colours it by its state at ``t``."""
    return f'<metadata data-openable="{escape(name)}"/>'


def _shown(start: float, end: float | None) -> str:
    """Marks its parent element as shown from ``start`` until ``end`` (for good when None) and hidden otherwise."""
    until = f' data-until="{end:.3f}"' if end is not None else ""
    return f'<metadata data-from="{start:.3f}"{until}/>'


def _stays(first, moves) -> list[tuple[object, float, float | None]]:
    """``(place, since, until)`` for something that starts at ``first`` and moves by ``(t, place)`` in ``moves``."""
    stays, place, since = [], first, 0.0
    for t, where_to in moves:
        stays.append((place, since, t))
        place, since = where_to, t
    return stays + [(place, since, None)]


def _objects(canvas: Canvas, floorplan: Floorplan, trace) -> tuple[list[str], list[str]]:
    """Object markers in the world (shown while the object lies there) and carried by the robot."""
    placed, carried = [], []
    for name, first_place in sorted(trace.initial_world["objects"].items()):
        moves = [(t, where_to) for t, moved, where_to in trace.object_moves if moved == name]
        for place, start, end in _stays(first_place, moves):
            if place == "robot":
                carried.append(
                    f'<g class="carried" visibility="hidden">{_shown(start, end)}<circle cx="7" cy="-7" r="5" fill="#f2b01e" stroke="#7a5600"/>'
                    f'<text x="14" y="-10" font-size="10" fill="#7a5600">{escape(name)}</text></g>'
                )
                continue
            put_down = put_down_point(floorplan, trace, place, start) if start > 0 else None
            x, y = put_down or object_point(floorplan, name, place)
            px, py = canvas.xy(x, y)
            placed.append(
                f'<g class="object" visibility="hidden">{_shown(start, end)}<circle cx="{px:.1f}" cy="{py:.1f}" r="5" fill="#f2b01e" stroke="#7a5600"/>'
                f"{text(canvas, x + 0.12, y, name, 10, '#7a5600', 'start')}</g>"
            )
    return placed, carried


def _person(canvas: Canvas, floorplan: Floorplan, trace) -> list[str]:
    """The person in each region they stand in, shown while they are there."""
    return [person_marker(canvas, floorplan, region, _shown(start, end))
            for region, start, end in _stays(trace.initial_world.get("person"), trace.person_moves) if region is not None]


def _steps(trace) -> list[dict]:
    """What the side panel says about each step: its words, where, actions, what the sensors changed, events."""
    violation = trace.outcome.violation if trace.outcome is not None else None
    out, previous = [], None
    for step in trace.steps:
        events = list(step.events) + late_reports(step)
        out.append({
            "index": step.index, "start": round(step.start_time, 3), "end": round(step.end_time, 3),
            "words": step.words, "where": where(step), "actions": ", ".join(step.actions) or "-",
            "sensors": sensor_changes(previous, step.sensors), "events": events,
            "broke": violation.describe() if violation is not None and violation.step == step.index else None,
        })
        previous = step.sensors
    return out


def render_animation_html(floorplan: Floorplan, trace, roadmap=None, speedup: float = DEFAULT_SPEEDUP) -> str:
    """A page that plays the run at ``speedup`` times real time and steps through it, with a table of the steps below."""
    canvas = Canvas(floorplan)
    initial = trace.initial_world["open"]
    parts = [canvas.header()] + floorplan_layers(canvas, floorplan, roadmap)
    parts.append('<g opacity="0.35">' + "".join(path_layer(canvas, trace)) + "</g>")
    parts += [door_element(canvas, d, initial[d.name], _openable(d.name)) for d in floorplan.doors]
    parts += container_layer(canvas, floorplan, initial, _openable)
    placed, carried = _objects(canvas, floorplan, trace)
    parts += placed + _person(canvas, floorplan, trace)
    parts += region_labels(canvas, floorplan) + door_labels(canvas, floorplan)
    track = _track(canvas, trace)
    radius = floorplan.robot.radius * canvas.scale
    parts.append(
        f'<g id="robot" transform="translate({track[0][1]:.1f},{track[0][2]:.1f})">'
        f'<circle r="{radius:.1f}" fill="#1f77b4" stroke="#0b3d63" stroke-width="2"/>' + "".join(carried) + "</g>"
    )
    parts += violation_marker(canvas, trace)
    svg = "\n".join(parts + ["</svg>"])
    steps = _steps(trace)
    rows = "\n".join(
        f'<tr data-step="{i}"><td>{s.index}</td><td>{s.start_time:.1f}</td><td>{escape(str(s.location))}</td><td>{escape(str(s.actual_region))}</td>'
        f"<td>{escape(s.words)}</td><td>{escape('; '.join(said['events']))}"
        + (f'{"<br>" if said["events"] else ""}<b style="color:#d62728">{escape(said["broke"])}</b>' if said["broke"] else "")
        + "</td></tr>"
        for i, (s, said) in enumerate(zip(trace.steps, steps))
    )
    stop = f"{trace.stop}: {trace.stop_message}" + (f" (task {trace.outcome.task}: {trace.outcome.message})"
                                                     if trace.outcome is not None else "")
    title = escape(run_title(trace))
    total = max(trace.steps[-1].end_time, track[-1][0]) if trace.steps else 0.0
    run = {
        "speedup": speedup, "total": round(total, 3), "open": OPEN_COLOUR, "closed": CLOSED_COLOUR,
        "track": track, "openings": _openings(trace), "steps": steps,
    }
    ticks = "".join(f'<option value="{s.start_time:.3f}"></option>' for s in trace.steps)
    return _PAGE.format(
        title=title,
        svg=svg,
        rows=rows,
        stop=escape(stop),
        speedup=f"{speedup:g}",
        total=f"{total:.3f}",
        total_shown=f"{total:.1f}",
        ticks=ticks,
        # "<" as \u003c: no "</script>" or "<!--" in a name can end the data early
        run=json.dumps(run, ensure_ascii=False).replace("<", "\\u003c"),
        script=_SCRIPT,
    )


_SCRIPT = """
const run = JSON.parse(document.getElementById("run").textContent);
const svg = document.querySelector("#map svg"), robot = document.getElementById("robot");
const scrubber = document.getElementById("scrubber"), clock = document.getElementById("clock");
const play = document.getElementById("play"), rows = [...document.querySelectorAll("#steps tr[data-step]")];
const openables = [...svg.querySelectorAll("metadata[data-openable]")]
  .map(m => [m.parentElement, run.openings[m.dataset.openable] || []]);
const spans = [...svg.querySelectorAll("metadata[data-from]")]
  .map(m => [m.parentElement, +m.dataset.from, m.dataset.until === undefined ? Infinity : +m.dataset.until]);
let time = 0, current = 0, playing = false, frame = null, last = null;

// the value of the last change at or before t
function valueAt(changes, t) {
  let value = null;
  for (const [when, v] of changes) { if (when <= t) value = v; else break; }
  return value;
}
// the robot's pixel position at t: between the two track points around t, in proportion to the time
function poseAt(t) {
  const track = run.track;
  let lo = 0, hi = track.length - 1;
  if (t <= track[0][0]) return [track[0][1], track[0][2]];
  if (t >= track[hi][0]) return [track[hi][1], track[hi][2]];
  while (hi - lo > 1) { const mid = (lo + hi) >> 1; if (track[mid][0] <= t) lo = mid; else hi = mid; }
  const [t0, x0, y0] = track[lo], [t1, x1, y1] = track[hi], f = t1 > t0 ? (t - t0) / (t1 - t0) : 1;
  return [x0 + f * (x1 - x0), y0 + f * (y1 - y0)];
}
// the last step begun at or before t
function stepAt(t) {
  let index = 0;
  run.steps.forEach((s, i) => { if (s.start <= t) index = i; });
  return index;
}
function fill(id, value) { document.getElementById(id).textContent = value; }
function describe(index) {
  const s = run.steps[index];
  if (!s) { fill("step-number", "no steps"); return; }
  fill("step-number", `step ${s.index}`);
  fill("step-time", `${s.start.toFixed(1)}\u2013${s.end.toFixed(1)} s`);
  fill("step-words", s.words); fill("step-where", s.where);
  fill("step-actions", s.actions); fill("step-sensors", s.sensors);
  const events = document.getElementById("step-events");
  events.replaceChildren(...s.events.map(e => { const li = document.createElement("li"); li.textContent = e; return li; }));
  fill("step-broke", s.broke || "");
  rows.forEach((row, i) => row.classList.toggle("current", i === index));
}
// the map, the clock, the scrubber and the panel as at time t, with step `index` (by default the one under way at t)
function show(t, index) {
  time = Math.min(Math.max(t, 0), run.total);
  current = index === undefined ? stepAt(time) : index;
  const [x, y] = poseAt(time);
  robot.setAttribute("transform", `translate(${x.toFixed(1)},${y.toFixed(1)})`);
  for (const [element, changes] of openables) element.setAttribute("stroke", valueAt(changes, time) ? run.open : run.closed);
  for (const [element, from, until] of spans) element.setAttribute("visibility", from <= time && time < until ? "visible" : "hidden");
  scrubber.value = time;
  clock.textContent = time.toFixed(1);
  describe(current);
}
function tick(now) {
  if (last !== null) show(time + (now - last) / 1000 * run.speedup);
  last = now;
  if (time >= run.total) setPlaying(false); else frame = requestAnimationFrame(tick);
}
function setPlaying(on) {
  cancelAnimationFrame(frame);
  playing = on && run.total > 0;
  play.textContent = playing ? "pause" : "play";
  if (!playing) return;
  if (time >= run.total) show(0);
  last = null;
  frame = requestAnimationFrame(tick);
}
function stepBy(delta) {
  setPlaying(false);
  if (!run.steps.length) return;
  const index = Math.min(Math.max(current + delta, 0), run.steps.length - 1);
  show(run.steps[index].start, index);
}
play.onclick = () => setPlaying(!playing);
document.getElementById("back").onclick = () => stepBy(-1);
document.getElementById("forward").onclick = () => stepBy(1);
scrubber.oninput = () => { setPlaying(false); show(+scrubber.value); };
rows.forEach((row, i) => { row.onclick = () => { setPlaying(false); show(run.steps[i].start, i); }; });
document.addEventListener("keydown", event => {
  if (event.key === "ArrowRight" || event.key === "ArrowLeft") {
    event.preventDefault();
    stepBy(event.key === "ArrowRight" ? 1 : -1);
  } else if (event.key === " " && event.target.tagName !== "BUTTON") {
    event.preventDefault();
    setPlaying(!playing);
  }
});
show(0);
setPlaying(true);
"""

_PAGE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{title}</title>
<style>
body {{ font-family: Helvetica, Arial, sans-serif; margin: 1.5em; color: #222; }}
table {{ border-collapse: collapse; font-size: 13px; }}
td, th {{ border: 1px solid #ccc; padding: 2px 8px; text-align: left; vertical-align: top; }}
#controls {{ display: flex; align-items: center; gap: .5em; margin-bottom: .8em; }}
#scrubber {{ flex: 1; max-width: 40em; }}
#clock {{ font-variant-numeric: tabular-nums; }}
#stage {{ display: flex; flex-wrap: wrap; align-items: flex-start; gap: 1.5em; }}
#panel {{ width: 22em; flex: none; }}
#panel th {{ font-weight: normal; color: #666; }}
#step-number {{ font-weight: bold; }}
#step-words {{ font-size: 1.3em; font-weight: bold; margin: .3em 0 .6em; }}
#step-events {{ padding-left: 1.2em; color: #8a5a00; }}
#step-broke {{ color: #d62728; font-weight: bold; }}
#steps {{ margin-top: 1em; }}
#steps tr[data-step] {{ cursor: pointer; }}
#steps tr.current {{ background: #fff3c4; }}
.keys {{ color: #666; font-size: 12px; }}
</style></head>
<body>
<h2>{title}</h2>
<div id="controls">
<button id="play">play</button>
<button id="back" title="previous step (left arrow)">&#9664; step</button>
<button id="forward" title="next step (right arrow)">step &#9654;</button>
<input type="range" id="scrubber" min="0" max="{total}" step="any" value="0" list="step-starts" aria-label="time in the run">
<datalist id="step-starts">{ticks}</datalist>
<span>t = <span id="clock">0.0</span> s of {total_shown} s</span>
</div>
<div id="stage">
<div id="map">
{svg}
</div>
<aside id="panel">
<div><span id="step-number"></span> &middot; <span id="step-time"></span></div>
<div id="step-words"></div>
<table>
<tr><th>where</th><td id="step-where"></td></tr>
<tr><th>actions</th><td id="step-actions"></td></tr>
<tr><th>sensors</th><td id="step-sensors"></td></tr>
</table>
<ul id="step-events"></ul>
<p id="step-broke"></p>
<p class="keys">plays at {speedup}&times; real time; &larr; &rarr; step, space plays or pauses</p>
</aside>
</div>
<p>{stop}</p>
<table id="steps"><tr><th>step</th><th>t (s)</th><th>controller</th><th>A(x,y)</th><th>what the robot did</th><th>events</th></tr>
{rows}
</table>
<script type="application/json" id="run">{run}</script>
<script>{script}</script>
</body></html>
"""
