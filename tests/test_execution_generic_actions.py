"""Any declared action runs (issue 22, item 3): a verb without a built-in primitive is a timed action in the
simulated house, whose time the map's ``actions:`` may give and which scenario faults and delays can fail or
hold up; a bare built-in verb that needs a target is an error at ``check``, at its declaration."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from semplan.cli import main
from semplan.errors import SemplanError
from semplan.execution.primitives import ACTION_SECONDS
from semplan.execution.scenario import action_entry, parse_scenario
from semplan.world.loader import parse_floorplan

MAP = """\
name: two rooms
robot: {radius: 0.2, start: [1, 1]}
regions:
  hall: {box: [0, 0, 4, 4]}
  study: {box: [4, 0, 8, 4]}
"""


def project(tmp_path: Path, rules: str, actions: str = "", scenario: str | None = None) -> list[str]:
    (tmp_path / "rooms.yaml").write_text(MAP + actions)
    (tmp_path / "task.spec").write_text('map "rooms.yaml"\n' + rules)
    args = ["simulate", str(tmp_path / "task.spec"), "--steps", "6", "--json"]
    if scenario is not None:
        (tmp_path / "scenario.yaml").write_text(scenario)
        args += ["--scenario", str(tmp_path / "scenario.yaml")]
    return args


def run(args: list[str]) -> dict:
    result = CliRunner().invoke(main, args)
    assert result.exit_code == 0, result.output
    return json.loads(result.output)["trace"]


def outcomes(trace: dict, verb: str) -> list[tuple[dict, dict]]:
    return [(step, o) for step in trace["steps"] for o in step["outcomes"] if o["verb"] == verb]


WAVE = "action wave\nthe robot starts in hall\ninfinitely often wave\ninfinitely often not wave\n"


def test_a_verb_without_primitive_runs_as_a_timed_action(tmp_path):
    trace = run(project(tmp_path, WAVE))
    waves = outcomes(trace, "wave")
    assert waves and all(o["success"] for _, o in waves)
    step, _ = waves[0]
    assert step["time"][1] - step["time"][0] == pytest.approx(ACTION_SECONDS)


def test_the_map_gives_a_timed_action_its_seconds(tmp_path):
    trace = run(project(tmp_path, WAVE, "actions:\n  wave: {seconds: 4.5}\n"))
    step, outcome = outcomes(trace, "wave")[0]
    assert outcome["success"] and step["time"][1] - step["time"][0] == pytest.approx(4.5)


def test_a_scenario_fault_fails_a_timed_action(tmp_path):
    trace = run(project(tmp_path, WAVE, scenario="faults:\n  - {action: wave, fails: 1}\n"))
    waves = [o for _, o in outcomes(trace, "wave")]
    assert not waves[0]["success"] and "scenario fault" in waves[0]["note"]
    assert any(o["success"] for o in waves[1:])


def test_a_scenario_delay_holds_up_a_timed_action(tmp_path):
    trace = run(project(tmp_path, WAVE, scenario="delays:\n  - {action: wave, seconds: 3, attempts: [1]}\n"))
    step, outcome = outcomes(trace, "wave")[0]
    assert outcome["success"] and step["time"][1] - step["time"][0] == pytest.approx(ACTION_SECONDS + 3)


def test_a_fault_on_an_action_the_spec_lacks_is_an_error(tmp_path):
    result = CliRunner().invoke(main, project(tmp_path, WAVE, scenario="faults:\n  - {action: whistle, fails: 1}\n"))
    assert result.exit_code == 2 and "the spec has no action 'whistle'" in result.output


def test_a_bare_built_in_verb_is_an_error_at_check(tmp_path):
    (tmp_path / "rooms.yaml").write_text(MAP)
    (tmp_path / "task.spec").write_text('map "rooms.yaml"\naction drop\ninfinitely often drop\n')
    for command in (["check", "syntax"], ["check", "realizability"]):
        result = CliRunner().invoke(main, [*command, str(tmp_path / "task.spec")])
        assert result.exit_code == 2, result.output
        assert "task.spec:2:" in result.output and "'action drop' names nothing to drop" in result.output
        assert "^" in result.output and "Traceback" not in result.output


def test_a_bare_verb_the_map_declares_is_a_timed_action(tmp_path):
    args = project(tmp_path, "action drop\nthe robot starts in hall\ninfinitely often drop\ninfinitely often not drop\n",
                   "actions:\n  drop: {seconds: 2}\n")
    drops = outcomes(run(args), "drop")
    assert drops and drops[0][1]["success"] and drops[0][1]["words"] == "drop"


def test_map_actions_are_checked():
    with pytest.raises(SemplanError, match="0 seconds or more"):
        parse_floorplan(MAP + "actions:\n  wave: {seconds: -1}\n")
    with pytest.raises(SemplanError, match="needs the key 'seconds'"):
        parse_floorplan(MAP + "actions:\n  wave: {}\n")


def test_scenarios_name_timed_actions_by_the_action_key():
    scenario = parse_scenario("faults:\n  - {action: wave hall, probability: 0.5}\ndelays:\n  - {action: radio, seconds: 1}\n")
    assert (scenario.faults[0].verb, scenario.faults[0].target) == ("wave", "hall")
    assert (scenario.delays[0].verb, scenario.delays[0].target) == ("radio", None)
    assert action_entry("radio", None) == {"action": "radio"}
    assert action_entry("grab", "beer") == {"grab": "beer"}


def test_a_fault_model_fails_and_delays_a_timed_action(tmp_path):
    """A campaign's fault model names a timed action with 'action:', is checked against the spec, and draws
    scenario entries that name it the same way."""
    from semplan.campaign.faults import check_faults, parse_faults
    from semplan.campaign.generate import scenario_data
    from semplan.spec import compile_file

    project(tmp_path, WAVE)
    spec = compile_file(str(tmp_path / "task.spec"))
    plan = parse_floorplan(MAP, str(tmp_path / "rooms.yaml"))
    model = parse_faults("actions:\n  - {action: wave, probability: 1}\ndelays:\n"
                         "  - {action: wave, probability: 1, seconds: 2}\n")
    check_faults(model, spec, plan)
    data = scenario_data(model, plan, seed=1, steps=3)
    assert data["faults"][0]["action"] == "wave" and data["delays"][0]["action"] == "wave"
    scenario = parse_scenario(json.dumps(data))
    assert (scenario.faults[0].verb, scenario.faults[0].target) == ("wave", None)
    with pytest.raises(SemplanError, match="the spec has no action 'whistle'"):
        check_faults(parse_faults("actions:\n  - {action: whistle, probability: 0.5}\n"), spec, plan)
