"""Run output that fits: the trace table on an 80-column terminal, long legends, the mark of a broken rule."""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from rich.console import Console

from semplan.execution import parse_scenario, simulate
from semplan.motion.roadmap import Roadmap
from semplan.render.animate import render_animation_html
from semplan.render.svg import render_trace_svg
from semplan.render.table import trace_table
from semplan.spec import compile_file
from semplan.synthesis.solver import synthesize
from semplan.world.loader import load_floorplan
from test_execution_support import RuleStrategy, beer_rule, beer_spec, beer_start
from test_execution_sync import ThroughThePorch, compiled

SVG = "{http://www.w3.org/2000/svg}"
ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def beer_trace(house, roadmap):
    scenario = parse_scenario("events:\n  - when: {after_passing: bedroom_door}\n    close: bedroom_door\n", "s.yaml")
    return simulate(RuleStrategy(beer_spec(house.region_names), beer_start(), beer_rule), house, roadmap, scenario)


def printed(table, width: int = 80) -> list[str]:
    console = Console(width=width, record=True, color_system=None)
    console.print(table)
    return console.export_text().splitlines()


def test_the_trace_table_fits_80_columns_without_splitting_names(house, beer_trace):
    lines = printed(trace_table(beer_trace))
    assert max(len(line) for line in lines) <= 80
    names = {v.name for v in beer_spec(house.region_names).variables} | set(house.region_names) | set(house.openables)
    words = {w.strip("+-,()") for line in lines for w in re.split(r"[\s│]+", line)}
    # a name that rich had to fold would leave a piece with an underscore that is no name
    assert {w for w in words if "_" in w} <= names
    assert any("+bedroom_door_open" in line for line in lines)


def test_a_long_run_keeps_every_step_in_the_picture():
    """40 steps: the legend grows the picture (or merges repeats) instead of dropping the last rows."""
    spec = compile_file(str(ROOT / "specs" / "avoid-kitchen.spec"))
    floorplan = load_floorplan(spec.metadata["map"])
    strategy = synthesize(spec, counterstrategy=False).strategy
    trace = simulate(strategy, floorplan, Roadmap.build(floorplan, samples=400, seed=0), None, max_steps=40)
    assert len(trace.steps) == 40
    root = ET.fromstring(render_trace_svg(floorplan, trace))
    legend = root.find(f".//{SVG}g[@id='legend']")
    labels = [t.text for t in legend.iter(SVG + "text") if t.text and t.text[0].isdigit()]
    last = labels[-1].split(":")[0]
    assert last.split("-")[-1] == "39"
    height = float(root.get("height"))
    assert all(float(t.get("y")) < height for t in legend.iter(SVG + "text"))


def test_a_broken_guarantee_is_marked_in_the_table_and_the_pictures(tmp_path):
    strategy, floorplan, _ = compiled(tmp_path)
    trace = simulate(strategy, floorplan, ThroughThePorch(floorplan), None, max_steps=8)
    assert trace.stop == "guarantee-violated"
    text = "\n".join(printed(trace_table(trace), 120))
    assert "!! step 1: the robot broke 'always avoid porch'" in text
    root = ET.fromstring(render_trace_svg(floorplan, trace))
    marker = root.find(f".//{SVG}g[@id='violation']")
    assert marker is not None and "always avoid porch" in marker.find(SVG + "title").text
    page = render_animation_html(floorplan, trace)
    assert 'id="violation"' in page and "the robot broke &#x27;always avoid porch&#x27;" in page
    assert trace.to_json()["outcome"]["violation"]["text"] == "always avoid porch"
