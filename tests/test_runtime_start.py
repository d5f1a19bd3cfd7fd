"""A run's first state on a robot (issue 22): a spec that allows several start regions starts where the robot stands,
with the symbolic strategy, a .ctrl file and an explicit machine; a region its start forbids is a clear error."""

from __future__ import annotations

import json
import textwrap

import pytest
from click.testing import CliRunner

import toyrobot
from semplan.cli import main

#: three rooms in a row, a | b | c, joined where they touch
ROW = """\
name: row
units: m
robot:
  radius: 0.2
  speed: 1.0
  start: [1.0, 1.0]
regions:
  a: {box: [0, 0, 2, 2]}
  b: {box: [2, 0, 4, 2]}
  c: {box: [4, 0, 6, 2]}
walls:
  - name: outer
    points: [[0, 0], [6, 0], [6, 2], [0, 2]]
    thickness: 0.1
    closed: true
"""

#: the middle of each room, where the robot stands or ``drive`` puts it
MIDDLE = {"a": (1.0, 1.0), "b": (3.0, 1.0), "c": (5.0, 1.0)}


@pytest.fixture(autouse=True)
def robot_at_rest():
    toyrobot.POINTS.clear()
    toyrobot.POINTS.update(MIDDLE)
    toyrobot.FAILING_DRIVES[0] = 0
    yield
    toyrobot.POSE[0] = toyrobot.START
    toyrobot.POINTS.clear()


def project(tmp_path, start: str):
    """The map, a spec starting the robot as ``start`` says that visits a and c, and a robot file of toy handlers."""
    (tmp_path / "row.yaml").write_text(ROW)
    spec = tmp_path / "task.spec"
    spec.write_text(f'map "row.yaml"\n{start}\nvisit a\nvisit c\n')
    robot = tmp_path / "robot.yaml"
    robot.write_text(textwrap.dedent(f"""\
        format: 1
        name: toy
        map: {tmp_path / 'row.yaml'}
        pose: toyrobot:pose
        stop: toyrobot:stop
        actions:
          move: toyrobot:drive
        """))
    return str(spec), str(robot)


def run_in(region: str, spec: str, robot: str, *options: str):
    toyrobot.POSE[0] = MIDDLE[region]
    return CliRunner().invoke(main, ["run", spec, "--robot", robot, "--json", "--max-steps", "8", *options])


def controllers(tmp_path, spec: str) -> dict[str, tuple[str, ...]]:
    """The controller forms a run may follow: the symbolic strategy, a .ctrl file and an explicit machine."""
    ctrl, explicit = str(tmp_path / "c.ctrl"), str(tmp_path / "c.json")
    made = CliRunner().invoke(main, ["synth", spec, "-o", ctrl, "--explicit", explicit])
    assert made.exit_code == 0, made.output
    return {"symbolic": (), "ctrl": ("--controller", ctrl), "explicit": ("--controller", explicit)}


@pytest.mark.parametrize("start, regions", [("the robot starts anywhere", "abc"),
                                            ("the robot starts in any of (b, c)", "bc")])
def test_a_robot_in_each_allowed_start_region_starts_there_and_reaches_its_goals(tmp_path, start, regions):
    spec, robot = project(tmp_path, start)
    for form, options in controllers(tmp_path, spec).items():
        for region in regions:
            result = run_in(region, spec, robot, *options)
            assert result.exit_code == 0, (form, region, result.output)
            trace = json.loads(result.output)["trace"]
            steps = trace["steps"]
            assert steps[0]["location"] == steps[0]["actual_region"] == region, (form, region)
            visited = [s["actual_region"] for s in steps]
            assert {"a", "c"} <= set(visited), (form, region, visited)
            assert trace["stop"] != "blocked" and trace["outcome"]["task"] == "done", (form, region, trace["stop_message"])


def test_a_robot_in_a_region_the_start_forbids_is_an_error_naming_the_allowed_regions(tmp_path):
    spec, robot = project(tmp_path, "the robot starts in any of (b, c)")
    for form, options in controllers(tmp_path, spec).items():
        result = run_in("a", spec, robot, *options)
        assert result.exit_code == 2, (form, result.output)
        message = json.loads(result.output)["diagnostics"][0]["message"]
        assert "the robot stands, in a (start (1.0, 1.0)" in message and "it may start in b, c" in message, (form, message)
        assert "Traceback" not in result.output


def test_simulate_places_the_robot_in_the_first_allowed_region_of_the_map_whatever_the_controllers_form(tmp_path):
    """The map starts the robot in a, which the spec's start leaves out: every form starts in b, the map's first of (c, b)."""
    spec, _ = project(tmp_path, "the robot starts in any of (c, b)")
    for form, options in controllers(tmp_path, spec).items():
        result = CliRunner().invoke(main, ["simulate", spec, "--json", "--steps", "8", *options])
        assert result.exit_code == 0, (form, result.output)
        trace = json.loads(result.output)["trace"]
        assert trace["initial_world"]["region"] == trace["steps"][0]["actual_region"] == "b", form


def test_simulate_starts_where_the_map_puts_the_robot_when_the_spec_allows_it(tmp_path):
    """The map starts the robot in b, one of the spec's (b, c): it starts there, not in the controller's own pick."""
    spec, _ = project(tmp_path, "the robot starts in any of (b, c)")
    (tmp_path / "row.yaml").write_text(ROW.replace("start: [1.0, 1.0]", "start: [3.0, 1.0]"))
    for form, options in controllers(tmp_path, spec).items():
        result = CliRunner().invoke(main, ["simulate", spec, "--json", "--steps", "8", *options])
        assert result.exit_code == 0, (form, result.output)
        assert json.loads(result.output)["trace"]["steps"][0]["actual_region"] == "b", form
