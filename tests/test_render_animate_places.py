"""The animation page draws what the picture draws: a placed start is no drive, a put-down object lies where the robot
put it (docs/simulation.md, "Output"). Read from the page's embedded data and markers, no browser needed."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

from semplan.execution import simulate
from semplan.render.animate import render_animation_html
from semplan.render.svg import Canvas, put_down_point
from solved_tasks import solved_task

ROOT = Path(__file__).resolve().parents[1]


def page_and_trace(name: str):
    spec, strategy, floorplan, roadmap = solved_task(ROOT / "specs" / name)
    trace = simulate(strategy, floorplan, roadmap, max_steps=40)
    page = render_animation_html(floorplan, trace)
    run = json.loads(re.search(r'<script type="application/json" id="run">(.*?)</script>', page, re.S).group(1))
    return page, run, trace, floorplan


def test_a_start_placed_away_from_the_maps_start_is_not_animated_as_a_drive():
    page, run, trace, floorplan = page_and_trace("patrol.spec")  # starts in living_room, the map in the bedroom
    canvas = Canvas(floorplan)
    assert tuple(trace.steps[0].path[0]) == tuple(floorplan.robot.start)  # the record holds the jump
    map_start = canvas.xy(*floorplan.robot.start)
    assert min(math.dist((x, y), map_start) for _, x, y in run["track"]) > 30


def test_an_object_put_down_is_animated_where_the_robot_put_it():
    page, run, trace, floorplan = page_and_trace("fetch-two.spec")
    canvas = Canvas(floorplan)
    t, _, place = next(m for m in trace.object_moves if m[1] == "cup" and m[2] == "living_room")
    spot = canvas.xy(*put_down_point(floorplan, trace, place, t))
    circles = [(float(x), float(y)) for x, y in re.findall(r'<g class="object"[^>]*>.*?<circle cx="([\d.]+)" cy="([\d.]+)"', page)]
    assert any(math.dist(c, spot) < 1.0 for c in circles), (spot, circles)
