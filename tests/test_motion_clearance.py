"""One clearance model for the map checks and the planner (issue 9, item 13).

A gap that ``check map`` accepts is one the planner passes, a gap it rejects is
one the planner cannot pass, and every "no path" says why.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
import shapely
from click.testing import CliRunner

from semplan.cli import main
from semplan.errors import SemplanError
from semplan.motion import ProblemDefinition, Roadmap
from semplan.world import parse_floorplan
from semplan.world.adjacency import derive_adjacency
from semplan.world.clearance import grown_radius, needed_width
from semplan.world.model import Door, Floorplan, Obstacle, Region, Robot

RADIUS = 0.25


def door_map(width: float, door: bool = True) -> str:
    """Two 3 m rooms; the wall between them has a gap ``width`` wide, a door in it when ``door``."""
    low, high = 1.0, 1.0 + width
    text = f"""robot: {{radius: {RADIUS}, start: [1, 1.5]}}
regions:
  left:  {{box: [0, 0, 3, 3]}}
  right: {{box: [3, 0, 6, 3]}}
walls:
  - {{points: [[3, 0], [3, {low}]], thickness: 0.1}}
  - {{points: [[3, {high}], [3, 3]], thickness: 0.1}}
"""
    if door:
        text += f"doors:\n  gate: {{joins: [left, right], opening: [[3, {low}], [3, {high}]]}}\n"
    return text


def hand_built(width: float) -> Floorplan:
    """The same two rooms and door, bypassing the loader's checks."""
    low, high = 1.0, 1.0 + width
    walls = [shapely.LineString([(3, 0), (3, low)]), shapely.LineString([(3, high), (3, 3)])]
    obstacles = tuple(Obstacle(f"w{i}", w.buffer(0.05, cap_style="flat"), "wall") for i, w in enumerate(walls))
    regions = (Region("left", shapely.box(0, 0, 3, 3), "room"), Region("right", shapely.box(3, 0, 6, 3), "room"))
    doors = (Door("gate", ("left", "right"), shapely.LineString([(3, low), (3, high)])),)
    plan = Floorplan("<hand>", regions, doors, obstacles=obstacles, robot=Robot(RADIUS, (1.0, 1.5)))
    plan.adjacency = derive_adjacency(regions, doors, obstacles, RADIUS)
    return plan


def truly_clear(plan: Floorplan, points: np.ndarray) -> bool:
    """Every point of the polyline keeps the exact radius from every obstacle."""
    line = shapely.LineString(points)
    return all(o.polygon.distance(line) >= plan.robot.radius - 1e-9 for o in plan.obstacles)


def test_a_door_two_and_a_half_millimetres_wider_each_side_passes_check_and_planner(tmp_path):
    # the case of the issue: 0.505 m for r = 0.25 passed check map, then the planner said "no path"
    path = tmp_path / "door.yaml"
    path.write_text(door_map(0.505))
    runner = CliRunner()
    assert runner.invoke(main, ["check", "map", str(path)]).exit_code == 0
    result = runner.invoke(main, ["path", str(path), "--from", "left", "--to", "right", "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert data["found"] and truly_clear(parse_floorplan(path.read_text()), np.array(data["path"]["points"]))


@pytest.mark.parametrize("width", [0.45, 0.5, 0.502, 0.503, 0.5035, 0.504, 0.505, 0.52, 0.6])
@pytest.mark.parametrize("door", [True, False], ids=["door", "open-gap"])
def test_every_gap_check_map_accepts_is_passable_and_no_gap_the_planner_cannot_pass_is_accepted(width, door):
    try:
        plan = parse_floorplan(door_map(width, door))
    except SemplanError:
        accepted = False
        plan = hand_built(width)
    else:
        accepted = True
    roadmap = Roadmap.build(plan, samples=300, seed=0)
    found = roadmap.plan_to_region((1.0, 1.5), "right")
    assert accepted == (width >= needed_width(RADIUS))
    if accepted:
        assert found is not None
    if width < 2 * grown_radius(RADIUS):  # the planner's own model has no room at all
        assert found is None
    # in between (1 mm wide) the checker is the stricter one: it keeps room for the planner's nodes
    if found is not None:
        assert truly_clear(plan, found.points)


def test_a_too_narrow_door_is_named_with_its_shortfall():
    plan = hand_built(0.5)
    roadmap = Roadmap.build(plan, samples=300, seed=0)
    problem = ProblemDefinition((1.0, 1.5), goal_region="right")
    assert roadmap.solve(problem) is None
    why = roadmap.why_no_path(problem)
    assert why.kind == "too-narrow" and why.gaps[0].where == "gate"
    assert why.gaps[0].short_by == pytest.approx(needed_width(RADIUS) - 0.5)
    assert "door 'gate' is 0.5 m wide" in why.message and "m more" in why.message


def test_the_check_map_message_says_how_much_wider_the_door_must_be():
    with pytest.raises(SemplanError) as caught:
        parse_floorplan(door_map(0.5))
    message = caught.value.diagnostics[0].message
    assert f"needs {needed_width(RADIUS):.4g} m" in message and "m more" in message


def test_a_region_whose_free_space_is_a_5_mm_strip_is_reachable_when_accepted():
    text = f"""robot: {{radius: {RADIUS}, start: [1, 1.5]}}
regions:
  left:  {{box: [0, 0, 3, 3]}}
  right: {{box: [3, 0, 6, 3]}}
furniture:
  shelf: {{box: [3.255, 0, 6, 3]}}
"""
    plan = parse_floorplan(text)
    found = Roadmap.build(plan, samples=300, seed=0).plan_to_region((1.0, 1.5), "right")
    assert found is not None and plan.abstraction(*found.end) == "right" and truly_clear(plan, found.points)


def test_every_no_path_of_the_cli_has_a_reason_in_text_and_json(tmp_path):
    path = tmp_path / "door.yaml"
    path.write_text(door_map(0.6))
    runner = CliRunner()
    closed = runner.invoke(main, ["path", str(path), "--from", "left", "--to", "right", "--closed", "gate", "--json"])
    assert closed.exit_code == 1
    why = json.loads(closed.output)["why"]
    assert why["kind"] == "closed-doors" and why["doors"] == ["gate"]
    text = runner.invoke(main, ["path", str(path), "--from", "left", "--to", "right", "--closed", "gate"])
    assert text.exit_code == 1 and "gate" in text.output and "cut every route" in text.output
    blocked = runner.invoke(main, ["path", str(path), "--from", "3,0.5", "--to", "right", "--json"])
    assert blocked.exit_code == 1
    data = json.loads(blocked.output)
    assert data["why"]["kind"] == "start-blocked" and "wall" in data["reason"]
