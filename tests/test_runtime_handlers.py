"""The runtime on a robot of Python handlers: faults, hangs and timeouts end in clear outcomes, never a traceback."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

import toyrobot
from semplan.errors import SemplanError
from semplan.runtime.config import check_against_spec, parse_robot
from semplan.runtime.handlers import HandlerRobot
from semplan.runtime.loop import Runtime
from semplan.spec import compile_file
from semplan.synthesis.solver import synthesize

ROOT = Path(__file__).resolve().parents[1]
BEER = str(ROOT / "specs" / "beer.spec")


@pytest.fixture(scope="module")
def beer():
    spec = compile_file(BEER)
    return spec, synthesize(spec, counterstrategy=False).strategy


@pytest.fixture(autouse=True)
def fresh_toy():
    reset_toy()


def reset_toy():
    """Every test starts with the toy robot's doors as the map has them, in the bedroom, and no stop seen."""
    toyrobot.OPENED.clear()
    toyrobot.OPENED.add("bathroom_door")
    toyrobot.STOPS.clear()
    toyrobot.POSE[0] = toyrobot.START
    toyrobot.FAILING_DRIVES[0] = 0


def robot_file(tmp_path, open_handler="toyrobot:open_door", sensor="toyrobot:read", extra="", timeouts="call: 0.5",
               move="toyrobot:open_door"):
    text = f"""format: 1
name: toy
map: {ROOT / 'maps' / 'house.yaml'}
pose: toyrobot:pose
stop: toyrobot:stop
sensors:
  has_beer: {sensor}
  bedroom_door_open: toyrobot:read
  bathroom_door_open: toyrobot:read
  fridge_door_open: toyrobot:read
actions:
  move: {move}
  open: {open_handler}
  grab beer: toyrobot:open_door
{extra}timeouts:
  {timeouts}
"""
    path = tmp_path / "toy.yaml"
    path.write_text(text)
    return str(path), text


def run(beer, path, text, **kwargs):
    from semplan.world.loader import load_floorplan

    spec, strategy = beer
    config = parse_robot(text, path)
    check_against_spec(config, spec)
    robot = HandlerRobot(config, load_floorplan(str(ROOT / "maps" / "house.yaml")))
    try:
        timeouts = {k: v for k, v in config.timeouts.items() if k != "call"}
        return Runtime(strategy, robot, timeouts=timeouts, **kwargs).run()
    finally:
        robot.close()


def test_a_handler_that_raises_stops_the_run_naming_it(beer, tmp_path):
    path, text = robot_file(tmp_path, open_handler="toyrobot:jammed")
    trace = run(beer, path, text, max_steps=6)
    assert trace.stop == "robot-fault"
    assert "toyrobot:jammed" in trace.stop_message and f"{path}:13:9" in trace.stop_message
    assert "RuntimeError: the gripper is jammed" in trace.stop_message
    assert toyrobot.STOPS, "the robot was not stopped"


def test_a_hanging_handler_is_a_fault_within_its_time_limit(beer, tmp_path):
    path, text = robot_file(tmp_path, sensor="toyrobot:hang_sensor")
    trace = run(beer, path, text, max_steps=3)
    assert trace.stop == "robot-fault"
    assert "toyrobot:hang_sensor" in trace.stop_message and "did not return within 0.5 s" in trace.stop_message


def test_an_action_that_outlasts_its_timeout_is_cancelled(beer, tmp_path):
    path, text = robot_file(tmp_path, open_handler="toyrobot:slow", timeouts="call: 0.5\n  open: 0.2")
    trace = run(beer, path, text, max_steps=3)
    opens = [o for s in trace.steps for o in s.outcomes if o.verb == "open"]
    assert opens and not opens[0].success
    assert opens[0].note == "timed out after 0.2 s and was cancelled"


def test_a_blocking_action_handler_that_hangs_times_out(beer, tmp_path):
    path, text = robot_file(tmp_path, open_handler="toyrobot:hang", timeouts="call: 0.5\n  open: 0.2")
    trace = run(beer, path, text, max_steps=3)
    opens = [o for s in trace.steps for o in s.outcomes if o.verb == "open"]
    assert opens and opens[0].note == "timed out after 0.2 s and was cancelled"


def test_handlers_that_work_drive_the_controller(beer, tmp_path):
    path, text = robot_file(tmp_path)
    trace = run(beer, path, text, max_steps=3)
    assert trace.stop == "max-steps", trace.stop_message
    assert [s.actions for s in trace.steps][:2] == [[], ["open bedroom_door"]]
    assert trace.steps[2].sensors["bedroom_door_open"] is True


def test_missing_and_extra_mappings_name_both_files(beer, tmp_path):
    spec, _ = beer
    path, text = robot_file(tmp_path, extra="  wave hand: toyrobot:open_door\n")
    text = text.replace("  has_beer: toyrobot:read\n", "")
    with pytest.raises(SemplanError) as caught:
        check_against_spec(parse_robot(text, path), spec)
    rendered = caught.value.render()
    assert f"{path}:6:1: error: the input 'has_beer' of the spec has no handler" in rendered
    assert "specs/beer.spec:11:8: note: the input 'has_beer' is declared here" in rendered
    assert f"{path}:14:14: error: action 'wave hand' is not in the spec" in rendered
    assert "beer.spec:1:1: note: the spec has no action 'wave hand'" in rendered


def test_a_sensor_of_the_map_the_spec_leaves_out_may_be_mapped(beer, tmp_path):
    """The robot file maps bathroom_door_open, which beer.spec never reads: the robot has it, so that is fine."""
    spec, _ = beer
    assert "bathroom_door_open" in {e["name"] for e in spec.metadata["left_out"]}
    path, text = robot_file(tmp_path)
    check_against_spec(parse_robot(text, path), spec)
    path, text = robot_file(tmp_path, sensor="toyrobot:read\n  laser_ready: toyrobot:read")
    with pytest.raises(SemplanError) as caught:
        check_against_spec(parse_robot(text, path), spec)
    assert "input 'laser_ready' is not in the spec" in caught.value.render()


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (("toyrobot:open_door\n  open", "toyrobot:nothing_here\n  open"), "module 'toyrobot' has no function 'nothing_here'"),
        (("move: toyrobot:open_door", "move: no_such_module_x:go"), "cannot import module 'no_such_module_x'"),
        (("move: toyrobot:open_door", "move: zenoh"), "mapped to zenoh, but the file has no 'zenoh:' settings"),
        (("move: toyrobot:open_door", "move: go"), "'go' is not a handler"),
        (("name: toy", "name: toy\nplugin: no-such-robot"), "no robot 'no-such-robot' is registered under the 'semplan.robots'"),
        (("call: 0.5", "call: -1"), "timeout call must be more than 0 seconds"),
        (("format: 1", "format: 2"), "semplan reads format 1"),
        (("pose: toyrobot:pose\n", ""), "the robot file needs a 'pose' handler"),
        (("  open: toyrobot:open_door", "  open door now: toyrobot:open_door"), "'open door now' is not an action"),
    ],
)
def test_bad_robot_files_are_reported_at_their_line(tmp_path, change, message):
    path, text = robot_file(tmp_path)
    assert change[0] in text
    with pytest.raises(SemplanError) as caught:
        parse_robot(text.replace(*change, 1), path)
    assert message in caught.value.render() and f"{path}:" in caught.value.render()


def test_run_command_reports_a_fault_without_a_traceback(tmp_path):
    from click.testing import CliRunner

    from semplan.cli import main

    path, _ = robot_file(tmp_path, open_handler="toyrobot:jammed")
    result = CliRunner().invoke(main, ["run", BEER, "--robot", path, "--json", "--max-steps", "5"])
    assert result.exit_code == 1, result.output
    data = json.loads(result.output)
    assert data["ok"] is False and data["trace"]["stop"] == "robot-fault"
    assert "Traceback" not in result.output


def test_a_world_that_breaks_an_assumption_stops_the_robot_naming_the_rule(beer, tmp_path):
    path, text = robot_file(tmp_path, open_handler="toyrobot:ignore")
    trace = run(beer, path, text, max_steps=6)
    assert trace.stop == "assumption-violated"
    assert "'after the robot opens each door, it is open [bedroom_door]'" in trace.stop_message
    assert "house-rules.spec:14:1" in trace.stop_message
    assert toyrobot.STOPS, "the robot was not stopped"
    assert trace.outcome.task == "derailed"


def test_an_assumption_broken_in_several_of_its_parts_is_named_once(beer, tmp_path, monkeypatch):
    """'initially bedroom_door is closed and fridge_door is closed and not has_beer' is three clauses of one sentence."""
    monkeypatch.setattr(toyrobot, "OPENED", {"bathroom_door", "bedroom_door", "fridge_door"})
    path, text = robot_file(tmp_path)
    trace = run(beer, path, text, max_steps=3)
    assert trace.stop == "assumption-violated" and trace.stop_message.startswith("at the start")
    assert trace.stop_message.count("'initially bedroom_door is closed") == 1, trace.stop_message


def test_a_robot_class_registered_under_the_entry_points_serves_plugin_handlers(beer, tmp_path, monkeypatch):
    import importlib.metadata

    registered = importlib.metadata.EntryPoint("toy", "toyrobot:ToyPlugin", "semplan.robots")
    monkeypatch.setattr(importlib.metadata, "entry_points",
                        lambda group=None: [registered] if group == "semplan.robots" else [])
    path, text = robot_file(tmp_path)
    text = text.replace("name: toy\n", "name: toy\nplugin: toy\noptions: {start: [2.5, 5.0]}\n")
    text = text.replace("toyrobot:open_door", "plugin").replace("pose: toyrobot:pose", "pose: plugin")
    text = text.replace("has_beer: toyrobot:read", "has_beer: plugin")
    trace = run(beer, path, text, max_steps=3)
    assert trace.stop == "max-steps", trace.stop_message
    assert trace.steps[1].actions == ["open bedroom_door"] and trace.steps[2].sensors["bedroom_door_open"] is True
    assert toyrobot.STOPS[-1] == -1.0  # closed after it was stopped


def test_a_move_the_robot_reports_failed_is_reentered_where_the_robot_says_it_is(beer, tmp_path):
    """The robot's handler says the move failed and its pose is still in the bedroom: the run carries on from there."""
    from semplan.world.loader import load_floorplan

    house = load_floorplan(str(ROOT / "maps" / "house.yaml"))
    toyrobot.POINTS.update({r: house.free_point_in_region(r) for r in house.region_names})
    toyrobot.FAILING_DRIVES[0] = 1
    path, text = robot_file(tmp_path, move="toyrobot:drive")
    trace = run(beer, path, text, max_steps=7)
    assert trace.stop == "max-steps", trace.stop_message
    [reentry] = trace.reentries
    assert (reentry.believed, reentry.actual) == ("kitchen", "bedroom") and "reported failure" in reentry.why
    assert any(s.location == s.actual_region == "kitchen" for s in trace.steps)  # the second try got there
    reset_toy()
    toyrobot.FAILING_DRIVES[0] = 1
    assert run(beer, path, text, max_steps=7, reenter=False).stop == "blocked"


def test_a_sensor_answer_whose_repr_raises_is_a_fault_not_a_traceback(beer, tmp_path):
    """The message names the answer by its type when its repr and comparison (the handler's own code) raise."""
    (tmp_path / "bad_repr_handlers.py").write_text(
        "class Reading:\n    def __repr__(self):\n        raise RuntimeError('no repr')\n"
        "    def __eq__(self, other):\n        raise RuntimeError('no eq')\n    __hash__ = None\n"
        "def read(name):\n    return Reading()\n", encoding="utf-8")
    path, text = robot_file(tmp_path, sensor="bad_repr_handlers:read")
    try:
        trace = run(beer, path, text, max_steps=3)
    finally:
        sys.modules.pop("bad_repr_handlers", None)
    assert trace.stop == "robot-fault"
    assert "read <Reading instance at 0x" in trace.stop_message and "for the input 'has_beer'" in trace.stop_message
