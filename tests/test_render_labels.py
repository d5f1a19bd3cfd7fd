"""Floorplan pictures a person reads at a glance: labels that never overlap nor cross a wall or the edge (measured
in the SVG written, on every shipped map and run), a scale bar, a key of what is drawn, events on the map, the legend
never cut, a placed start drawn as a placement, objects drawn where they were put down."""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from itertools import combinations
from pathlib import Path

import pytest
from click.testing import CliRunner
from shapely.geometry import box
from shapely.ops import unary_union

from semplan.cli import main
from semplan.render.labels import LINE_HEIGHT, overlap, text_box, text_width
from semplan.render.svg import LEGEND_SIZE, Canvas, render_floorplan_svg
from semplan.world.loader import load_floorplan

SVG = "{http://www.w3.org/2000/svg}"
ROOT = Path(__file__).resolve().parents[1]
MAPS = sorted((ROOT / "maps").glob("*.yaml"))
RUNS = [("beer.spec", s.name) for s in sorted((ROOT / "scenarios").glob("beer-*.yaml"))] + [
    ("office-delivery.spec", "office-door-closed.yaml"),
    ("clean.spec", "clean-person-stays.yaml"),
    ("guard.spec", "guard-door-opened.yaml"),
    ("patrol-busy.spec", "patrol-bathroom-busy.yaml"),
    ("patrol.spec", None),
    ("fetch-two.spec", None),
]


def simulated(tmp_path_factory, spec: str, scenario: str | None) -> tuple[ET.Element, dict]:
    """The picture and the --json trace of a shipped run, as the README's command makes them."""
    out = tmp_path_factory.mktemp("run") / "run.svg"
    args = ["simulate", str(ROOT / "specs" / spec), "--render", str(out), "--json"]
    if scenario:
        args[2:2] = ["--scenario", str(ROOT / "scenarios" / scenario)]
    result = CliRunner().invoke(main, args)
    assert result.exit_code in (0, 1), result.output
    import json

    return ET.fromstring(out.read_text()), json.loads(result.output)["trace"]


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    return {(spec, scenario): simulated(tmp_path_factory, spec, scenario) for spec, scenario in RUNS}


def label_boxes(root: ET.Element) -> list[tuple[str, tuple[float, float, float, float]]]:
    """The box each map label of the picture takes, measured from its text, size and position."""
    out = []
    for t in root.iter(SVG + "text"):
        if t.get("class") == "label":
            assert t.get("text-anchor") == "middle" and t.get("dominant-baseline") == "central"
            out.append((t.text, text_box(t.text, float(t.get("font-size")), float(t.get("x")), float(t.get("y")),
                                         t.get("font-weight") == "bold")))
    return out


def expected_labels(floorplan) -> int:
    """One label per region, piece of furniture, door, container and object, and the start."""
    furniture = [o for o in floorplan.obstacles if o.kind != "wall"]
    return len(floorplan.regions) + len(furniture) + len(floorplan.doors) + len(floorplan.containers) + len(floorplan.objects) + 1


def check_labels(root: ET.Element, floorplan) -> list[str]:
    """Every label free of the others, of the walls and inside the map; the words that were placed."""
    canvas = Canvas(floorplan)
    boxes = label_boxes(root)
    for (a, ba), (b, bb) in combinations(boxes, 2):
        assert overlap(ba, bb) == 0, f"{a!r} overlaps {b!r}"
    walls = unary_union([canvas.to_pixels(o.polygon) for o in floorplan.obstacles if o.kind == "wall"])
    for words, (x0, y0, x1, y1) in boxes:
        assert 0 <= x0 and x1 <= canvas.legend_x and 0 <= y0 and y1 <= canvas.map_height, f"{words!r} is cut at the edge"
        assert not walls.intersects(box(x0, y0, x1, y1)), f"{words!r} crosses a wall"
    return [w for w, _ in boxes]


@pytest.mark.parametrize("map_path", MAPS, ids=lambda p: p.name)
def test_labels_of_every_shipped_map_are_free_of_each_other_and_the_walls(map_path):
    floorplan = load_floorplan(str(map_path))
    words = check_labels(ET.fromstring(render_floorplan_svg(floorplan)), floorplan)
    assert len(words) == expected_labels(floorplan)


@pytest.mark.parametrize("spec, scenario", RUNS)
def test_labels_of_every_shipped_run_are_free_of_each_other_and_the_walls(runs, spec, scenario):
    root, trace = runs[(spec, scenario)]
    floorplan = load_floorplan(trace["map"])
    words = check_labels(root, floorplan)
    person = 1 if trace["final_world"].get("person") else 0
    assert len(words) == expected_labels(floorplan) + 1 + person  # and the end
    assert {"start", "end"} & set(words) or "start (placed)" in words


def legend_lines(root: ET.Element) -> list[str]:
    legend = root.find(f".//{SVG}g[@id='legend']")
    return [" ".join([t.text] + [s.text for s in t.iter(SVG + "tspan")]) for t in legend.iter(SVG + "text")]


def test_the_legend_is_never_cut_and_its_lines_fit_the_panel(runs):
    for root, trace in runs.values():
        legend = root.find(f".//{SVG}g[@id='legend']")
        panel = float(root.get("width")) - Canvas(load_floorplan(trace["map"])).legend_x
        for t in legend.iter(SVG + "text"):
            lines = [t.text] + [s.text for s in t.iter(SVG + "tspan")]
            assert not any("…" in (line or "") or "..." in (line or "") for line in lines)
            size = float(t.get("font-size", LEGEND_SIZE))
            if size == LEGEND_SIZE:
                x = float(t.get("x")) - (float(root.get("width")) - panel)
                assert all(x + text_width(line, size) <= panel - 10 for line in lines if " " in line), lines
        assert float(legend.findall(f"{SVG}text")[-1].get("y")) + LEGEND_SIZE * LINE_HEIGHT <= float(root.get("height"))


def test_a_door_shut_in_front_of_the_robot_is_a_numbered_mark_on_the_map_and_a_whole_legend_row(runs):
    root, trace = runs[("beer.spec", "beer-door-shut-in-front.yaml")]
    floorplan = load_floorplan(trace["map"])
    canvas = Canvas(floorplan)
    marks = [g for g in root.iter(SVG + "g") if g.get("class") == "event"]
    numbers = [g.find(SVG + "text").text for g in marks]
    assert numbers == ["3", "3"]  # the person shuts the door; the move fails and the controller is re-entered
    spots = [(float(g.find(SVG + "circle").get("cx")), float(g.find(SVG + "circle").get("cy"))) for g in marks]
    door = canvas.xy(*floorplan.door("bedroom_door").opening.centroid.coords[0])
    assert math.dist(spots[0], door) < 1 and "closes bedroom_door" in marks[0].find(SVG + "title").text
    stopped = canvas.xy(*trace["steps"][3]["path"][-1])
    assert math.dist(spots[1], stopped) < 1 and "failed: bedroom_door closed in the way" in marks[1].find(SVG + "title").text
    lines = legend_lines(root)
    assert "3: go to kitchen (failed: bedroom_door closed in the way); re-entered in bedroom" in lines
    assert "the person closes bedroom_door (at t=6.0s)" in lines
    assert "something happened here in the step of that number" in lines


def test_a_failed_grab_is_marked_where_the_robot_stood(runs):
    root, trace = runs[("beer.spec", "beer-grab-fails.yaml")]
    failed = next(s for s in trace["steps"] if any(not o["success"] for o in s["outcomes"]))
    marks = [g for g in root.iter(SVG + "g") if g.get("class") == "event"]
    assert [g.find(SVG + "text").text for g in marks] == [str(failed["step"])]
    assert "grab beer (failed" in marks[0].find(SVG + "title").text


def test_a_start_away_from_the_maps_start_is_a_placement_not_a_drive(runs):
    root, trace = runs[("guard.spec", "guard-door-opened.yaml")]
    floorplan = load_floorplan(trace["map"])
    canvas = Canvas(floorplan)
    assert trace["steps"][0]["path"][0] == list(floorplan.robot.start)  # the record holds the jump to the spec's start
    drawn = [tuple(map(float, p.split(","))) for line in root.find(f".//{SVG}g[@id='path']").iter(SVG + "polyline")
             for p in line.get("points").split()]
    map_start = canvas.xy(*floorplan.robot.start)
    assert min(math.dist(p, map_start) for p in drawn) > 30
    assert "start (placed)" in [w for w, _ in label_boxes(root)]
    assert any("placed there" in line for line in legend_lines(root))


def test_an_object_put_down_is_drawn_where_the_robot_put_it(runs):
    root, trace = runs[("fetch-two.spec", None)]
    floorplan = load_floorplan(trace["map"])
    canvas = Canvas(floorplan)
    drop = next(s for s in trace["steps"] if "drop cup" in s["actions"])
    cup = next(c for c in root.find(f".//{SVG}g[@id='objects']").iter(SVG + "circle") if c.find(SVG + "title").text.startswith("cup:"))
    where = (float(cup.get("cx")), float(cup.get("cy")))
    assert math.dist(where, canvas.xy(*drop["path"][-1])) < 0.3 * canvas.scale
    assert trace["final_world"]["objects"]["cup"] == "living_room"
    assert math.dist(where, canvas.xy(*floorplan.free_point_in_region("living_room"))) > 1.0 * canvas.scale


def test_a_scale_bar_and_a_key_of_only_what_is_drawn(runs):
    basic, _ = runs[("beer.spec", "beer-basic.yaml")]
    closed, _ = runs[("beer.spec", "beer-door-closed.yaml")]
    for root in (basic, closed):
        scale = root.find(f".//{SVG}g[@id='scale']")
        assert scale is not None and re.fullmatch(r"\d+(\.\d+)? m", [t.text for t in scale.iter(SVG + "text")][-1])
    basic_key, closed_key = legend_lines(basic), legend_lines(closed)
    assert "the person at the end of the run" in closed_key and "the person at the end of the run" not in basic_key
    assert "a door, open at the end of the run" in basic_key and "a door, closed at the end of the run" not in basic_key
    assert not any("happened here" in line for line in basic_key)
    assert not any("placed there" in line for line in basic_key)
    assert not any("roadmap" in line for line in basic_key)


def test_the_key_names_the_roadmap_when_it_is_drawn(house, roadmap):
    assert "the roadmap: its samples and edges" in legend_lines(ET.fromstring(render_floorplan_svg(house, roadmap)))
    assert "the roadmap: its samples and edges" not in legend_lines(ET.fromstring(render_floorplan_svg(house)))


def test_a_map_of_a_thousand_small_rooms_is_labelled_within_the_spot_budget(tmp_path, monkeypatch):
    """More names than fit: the placer tries a bounded number of spots, leaves out what finds none, overlaps nothing."""
    from semplan.render import labels

    side, n = 1.2, 32
    rooms = "".join(f"  a_rather_long_room_name_{i}_{j}: {{box: [{i * side}, {j * side}, {(i + 1) * side}, {(j + 1) * side}]}}\n"
                    for i in range(n) for j in range(n))
    edge = n * side
    path = tmp_path / "many.yaml"
    path.write_text(f"name: many\nunits: m\nrobot: {{radius: 0.1, speed: 0.5, start: [0.5, 0.5]}}\nregions:\n{rooms}"
                    f"walls:\n  - {{name: outline, points: [[0, 0], [{edge}, 0], [{edge}, {edge}], [0, {edge}], [0, 0]], thickness: 0.1}}\n")
    floorplan = load_floorplan(str(path))
    tried = []
    original = labels._Grid.hits
    monkeypatch.setattr(labels._Grid, "hits", lambda self, b: tried.append(1) or original(self, b))
    words = check_labels(ET.fromstring(render_floorplan_svg(floorplan)), floorplan)
    assert 100 < len(words) < expected_labels(floorplan)
    assert len(tried) <= 2 * labels.SPOT_BUDGET + 2 * 60 * expected_labels(floorplan)


def test_a_broken_rule_is_named_on_the_map_and_in_full_under_the_steps(tmp_path, monkeypatch):
    from semplan.execution import simulate
    from semplan.render import svg
    from test_execution_sync import ThroughThePorch, compiled

    strategy, floorplan, _ = compiled(tmp_path)
    trace = simulate(strategy, floorplan, ThroughThePorch(floorplan), None, max_steps=8)
    root = ET.fromstring(svg.render_trace_svg(floorplan, trace))
    assert "broke: always avoid porch" in check_labels(root, floorplan)
    assert any(line.startswith("step 1: the robot broke 'always avoid porch'") for line in legend_lines(root))
    monkeypatch.setattr(svg, "BROKEN_RULE_CHARS", 5)  # a rule too long for a label on the map
    root = ET.fromstring(svg.render_trace_svg(floorplan, trace))
    assert "broke a rule (named below the steps)" in check_labels(root, floorplan)


def test_the_person_walking_off_is_marked_where_they_went(house, roadmap):
    from semplan.execution import parse_scenario, simulate
    from semplan.render.svg import person_point, render_trace_svg
    from test_execution_support import RuleStrategy, beer_rule, beer_spec, beer_start

    scenario = parse_scenario("person: bedroom\nevents:\n  - when: {robot_enters: fridge}\n    move_person: living_room\n", "p.yaml")
    trace = simulate(RuleStrategy(beer_spec(house.region_names), beer_start(), beer_rule), house, roadmap, scenario)
    root = ET.fromstring(render_trace_svg(house, trace))
    step = next(s for s in trace.steps if any("living_room" in e for e in s.events))
    mark = next(g for g in root.iter(SVG + "g") if g.get("class") == "event")
    assert mark.find(SVG + "text").text == str(step.index)
    centre = (float(mark.find(SVG + "circle").get("cx")), float(mark.find(SVG + "circle").get("cy")))
    assert math.dist(centre, Canvas(house).xy(*person_point(house, "living_room"))) < 0.35 * Canvas(house).scale
    assert check_labels(root, house)


def test_a_door_the_person_opened_is_marked_on_the_door_with_its_step(runs):
    root, trace = runs[("guard.spec", "guard-door-opened.yaml")]
    floorplan = load_floorplan(trace["map"])
    door = Canvas(floorplan).xy(*floorplan.door("bathroom_door").opening.centroid.coords[0])
    marks = {g.find(SVG + "text").text: (float(g.find(SVG + "circle").get("cx")), float(g.find(SVG + "circle").get("cy")))
             for g in root.iter(SVG + "g") if g.get("class") == "event"}
    # at step 1 the door was open already (nothing changed, so nothing is marked); at step 12 the robot had closed it
    assert list(marks) == ["12"] and math.dist(marks["12"], door) < 1


def test_each_mark_takes_the_words_of_its_own_event(house):
    """'fridge' is in 'fridge_door': the person's walk to the fridge area takes its own words, not the door's."""
    from types import SimpleNamespace

    from semplan.render.svg import run_events

    events = ["the person closes fridge_door (at t=1.0s)", "the person goes to fridge (at t=2.0s)"]
    step = SimpleNamespace(index=0, start_time=0.0, end_time=5.0, events=events, outcomes=[], path=[(2.5, 5.0)], reentry=None)
    trace = SimpleNamespace(steps=[step], openings=[(1.0, "fridge_door", False)], person_moves=[(2.0, "fridge")])
    assert [e.words for e in run_events(house, trace)] == events
