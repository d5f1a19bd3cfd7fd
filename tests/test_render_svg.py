"""Pictures of runs: well-formed SVG with the right colours, paths and layers; the animation page."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET

import pytest

from semplan.execution import parse_scenario, simulate
from semplan.motion.roadmap import Roadmap
from semplan.render.animate import render_animation_html
from semplan.render.svg import CLOSED_COLOUR, OPEN_COLOUR, render_floorplan_svg, render_trace_svg, step_colour, svg_to_png
from semplan.render.table import format_sensors, sensor_changes, trace_table
from test_execution_support import RuleStrategy, beer_rule, beer_spec, beer_start

SVG = "{http://www.w3.org/2000/svg}"


@pytest.fixture(scope="module")
def roadmap(house):
    return Roadmap.build(house, samples=300, k=10, seed=0)


@pytest.fixture(scope="module")
def trace(house, roadmap):
    scenario = parse_scenario("events:\n  - when: {after_passing: bedroom_door}\n    close: bedroom_door\n", "s.yaml")
    return simulate(RuleStrategy(beer_spec(house.region_names), beer_start(), beer_rule), house, roadmap, scenario)


def door_colours(root) -> dict[str, str]:
    return {
        e.find(SVG + "title").text: e.get("stroke")
        for e in root.iter(SVG + "polyline")
        if e.find(SVG + "title") is not None and e.find(SVG + "title").text in ("bedroom_door", "bathroom_door")
    }


def test_trace_picture(house, trace):
    root = ET.fromstring(render_trace_svg(house, trace))
    # at the end the robot has reopened bedroom_door; bathroom_door was never touched
    assert door_colours(root) == {"bedroom_door": OPEN_COLOUR, "bathroom_door": OPEN_COLOUR}
    path_group = next(g for g in root.iter(SVG + "g") if g.get("id") == "path")
    moving = [s for s in trace.steps if s.moved]
    strokes = [p.get("stroke") for p in path_group.iter(SVG + "polyline")]
    assert strokes == [step_colour(s.index, len(trace.steps)) for s in moving]
    labels = {t.text for t in root.iter(SVG + "text")}
    assert {"bedroom", "kitchen", "fridge", "start", "end", "bedroom_door"} <= labels
    assert not any(g.get("id") == "roadmap" for g in root.iter(SVG + "g"))


def test_initial_map_picture_and_roadmap_layer(house, roadmap):
    root = ET.fromstring(render_floorplan_svg(house, roadmap))
    assert door_colours(root) == {"bedroom_door": CLOSED_COLOUR, "bathroom_door": OPEN_COLOUR}
    layer = next(g for g in root.iter(SVG + "g") if g.get("id") == "roadmap")
    assert len(list(layer.iter(SVG + "circle"))) == len(roadmap.nodes)
    assert len(list(layer.iter(SVG + "line"))) == len(roadmap.edges)


def test_step_colours_run_blue_to_red():
    assert step_colour(0, 10) != step_colour(9, 10)
    assert step_colour(0, 1) == step_colour(0, 10)


def test_animation_page(house, trace):
    """The page carries the run as data its script draws from (tests/test_animation_page.py drives it in a browser)."""
    page = render_animation_html(house, trace)
    svg = page[page.index("<svg"): page.index("</svg>") + len("</svg>")]
    root = ET.fromstring(svg)
    opening = '<script type="application/json" id="run">'
    run = json.loads(page[page.index(opening) + len(opening): page.index("</script>")])
    times = [t for t, _, _ in run["track"]]
    assert times[0] == 0.0 and times == sorted(times) and times[-1] == run["total"]
    # bedroom_door: closed, opened, closed by the person, opened again; fridge_door opens once
    assert [is_open for _, is_open in run["openings"]["bedroom_door"]] == [False, True, False, True]
    assert [is_open for _, is_open in run["openings"]["fridge_door"]] == [False, True]
    marked = {m.get("data-openable") for m in root.iter(SVG + "metadata")} - {None}
    assert marked == set(trace.initial_world["open"])
    assert "<table" in page and "go to kitchen" in page and "animateMotion" not in page


def test_png(house, trace):
    pytest.importorskip("cairosvg", reason="PNG output is optional and needs cairosvg")
    assert svg_to_png(render_trace_svg(house, trace)).startswith(b"\x89PNG")


def test_table(trace):
    table = trace_table(trace)
    assert table.row_count == len(trace.steps)
    assert format_sensors({"has_beer": True, "door_open": False, "mode": "idle"}) == "has_beer, mode=idle"


def test_table_rows_show_what_the_sensors_changed():
    first = {"has_beer": False, "door_open": True, "mode": "idle"}
    assert sensor_changes(None, first) == "door_open, mode=idle"
    assert sensor_changes(first, first) == "(same)"
    later = {"has_beer": True, "door_open": False, "mode": "busy"}
    assert sensor_changes(first, later) == "+has_beer, -door_open, mode=busy"


def test_the_person_is_drawn_where_they_are(house, roadmap):
    scenario = parse_scenario("person: bedroom\nevents:\n  - when: {robot_enters: fridge}\n    move_person: living_room\n", "p.yaml")
    trace = simulate(RuleStrategy(beer_spec(house.region_names), beer_start(), beer_rule), house, roadmap, scenario)
    assert trace.final_world["person"] == "living_room" and [r for _, r in trace.person_moves] == ["living_room"]
    root = ET.fromstring(render_trace_svg(house, trace))
    assert len([g for g in root.iter(SVG + "g") if g.get("class") == "person"]) == 1
    page = render_animation_html(house, trace)
    animated = ET.fromstring(page[page.index("<svg"): page.index("</svg>") + len("</svg>")])
    people = [g for g in animated.iter(SVG + "g") if g.get("class") == "person"]
    assert len(people) == 2 and all(g.get("visibility") == "hidden" for g in people)
