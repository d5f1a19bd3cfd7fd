"""Only the inputs a spec uses: what no rule reads is left out of the compiled spec, and
`check syntax` says what and why."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml
from click.testing import CliRunner

from semplan.cli import main
from semplan.spec import compile_file, compile_text
from semplan.synthesis.explicit import extract_explicit
from semplan.synthesis.solver import synthesize

ROOT = Path(__file__).resolve().parents[1]


def house_map(tmp_path: Path, name: str, containers: bool) -> Path:
    """maps/house.yaml without its doors (the wall gaps become passages), with or without its containers."""
    plan = yaml.safe_load((ROOT / "maps" / "house.yaml").read_text(encoding="utf-8"))
    del plan["doors"]
    if not containers:
        held = {o for c in plan.pop("containers").values() for o in c.get("holds", [])}
        plan["objects"] = {n: o for n, o in plan["objects"].items() if n not in held and "fridge_door" != o.get("in")}
    path = tmp_path / name
    path.write_text(yaml.safe_dump(plan), encoding="utf-8")
    return path


def visit_each_room(tmp_path: Path, plan: Path):
    spec = tmp_path / f"{plan.stem}.spec"
    spec.write_text(f'map "{plan.name}"\nvisit each room\n', encoding="utf-8")
    return compile_file(str(spec))


def test_visit_each_room_gets_the_controller_of_the_map_without_containers(tmp_path):
    with_containers = visit_each_room(tmp_path, house_map(tmp_path, "with.yaml", containers=True))
    without = visit_each_room(tmp_path, house_map(tmp_path, "without.yaml", containers=False))
    assert [v.name for v in with_containers.variables] == [v.name for v in without.variables]
    assert with_containers.metadata["left_out"] == [
        {"name": "fridge_door_open", "role": "openable", "why": "no rule reads it"}
    ]
    sizes = []
    for spec in (with_containers, without):
        result = synthesize(spec, counterstrategy=False)
        assert result.realizable
        sizes.append(len(extract_explicit(result.strategy).states))
    assert sizes[0] == sizes[1]


def test_a_door_into_a_forbidden_room_is_left_out_and_one_the_robot_passes_is_not():
    spec = compile_text(
        'map "../maps/house.yaml"\nalways avoid bathroom\nvisit bedroom\n', str(ROOT / "specs" / "t.spec")
    )
    names = [v.name for v in spec.inputs]
    assert names == ["bedroom_door_open"]
    assert not any("bathroom_door" in c.text for c in spec.sys_safety)
    left = {v["name"]: v["why"] for v in spec.metadata["left_out"]}
    assert left["bathroom_door_open"] == "no rule reads it (it leads into bathroom, where the robot never goes)"


def test_an_assumption_that_ties_an_input_to_another_keeps_both():
    spec = compile_text(
        "regions a, b\na connects to b\nsensor s, t\nassume s iff t\nwhen t, visit b\n", "t.spec"
    )
    assert [v.name for v in spec.inputs] == ["s", "t"]


def test_an_assumption_the_environment_cannot_always_keep_keeps_its_input():
    # 'assume never s' after 'initially s' is a contradiction, so the spec holds vacuously;
    # left out, the robot would have to visit b while staying in a
    spec = compile_text(
        "regions a, b\na connects to b\nsensor s\ninitially s\nassume never s\nalways in a\nvisit b\n", "t.spec"
    )
    assert [v.name for v in spec.inputs] == ["s"]
    assert synthesize(spec, counterstrategy=False).realizable


def test_an_assumption_the_maps_start_breaks_keeps_its_input():
    # the map has fridge_door closed: with the assumption that it is open the initial assumptions
    # contradict each other, so the spec holds only vacuously, and leaving the door out would hide that
    spec = compile_text('map "../maps/house.yaml"\nassume fridge_door is open\nvisit kitchen\n',
                        str(ROOT / "specs" / "t.spec"))
    assert "fridge_door_open" in [v.name for v in spec.inputs]
    assert {c.text for c in spec.env_init} >= {"initially fridge_door is closed (from the map)",
                                                 "assume fridge_door is open"}


def test_check_syntax_lists_what_was_left_out(tmp_path):
    runner = CliRunner()
    patrol = str(ROOT / "specs" / "patrol.spec")
    text = runner.invoke(main, ["check", "syntax", patrol])
    assert text.exit_code == 0, text.output
    assert "left out" in text.output and "fridge_door_open: read only by assumptions" in text.output
    data = json.loads(runner.invoke(main, ["check", "syntax", "--json", patrol]).output)
    assert {v["name"] for v in data["left_out"]} == {"bedroom_door_open", "bathroom_door_open", "fridge_door_open"}


def test_check_syntax_refuses_put_without_a_place(tmp_path):
    spec = tmp_path / "put.spec"
    spec.write_text(f'map "{ROOT / "maps" / "house.yaml"}"\naction put cup\n', encoding="utf-8")
    result = CliRunner().invoke(main, ["check", "syntax", str(spec)])
    assert result.exit_code == 2
    assert "put.spec:2:8" in result.output and "'put' needs the place it puts cup in" in result.output


def test_check_syntax_notes_actions_without_a_primitive(tmp_path):
    spec = tmp_path / "wave.spec"
    spec.write_text("regions a, b\na connects to b\naction wave, put\nvisit b\n", encoding="utf-8")
    runner = CliRunner()
    result = runner.invoke(main, ["check", "syntax", str(spec)])
    # 'put' alone has no place: refused outright; a verb the simulator does not know is noted
    assert result.exit_code == 2 and "'put' needs the place" in result.output
    spec.write_text("regions a, b\na connects to b\naction wave\nvisit b\n", encoding="utf-8")
    result = runner.invoke(main, ["check", "syntax", str(spec)])
    assert result.exit_code == 0 and "no built-in primitive for wave" in result.output
    data = json.loads(runner.invoke(main, ["check", "syntax", "--json", str(spec)]).output)
    assert data["no_primitive"] == ["wave"]


def test_a_scenario_that_sets_a_left_out_sensor_is_told_why(house):
    from semplan.errors import SemplanError
    from semplan.execution import check_scenario, parse_scenario

    spec = compile_text(f'map "{ROOT / "maps" / "house.yaml"}"\nsensor doorbell\nvisit living_room\n', "t.spec")
    scenario = parse_scenario("sensors: {doorbell: true}\n", "s.yaml")
    with pytest.raises(SemplanError) as caught:
        check_scenario(scenario, spec, house)
    message = str(caught.value)
    assert "s.yaml:1:11" in message and "'doorbell' is not an input of the compiled spec" in message
    assert "no rule reads it" in message


def test_a_region_is_excluded_only_when_a_rule_is_false_there_whatever_the_rest():
    from semplan.logic.expr import Compare, Iff, Implies, Not, Var, Xor, disj
    from semplan.spec.relevance import excluded

    def at(r):
        return Compare("loc", "==", r, True)

    regions = ("a", "b", "c")
    assert excluded([Not(disj([at("a"), at("b")]))], "loc", True, regions) == {"a", "b"}
    assert excluded([Implies(Var("s"), Not(at("a")))], "loc", True, regions) == set()  # only while s
    assert excluded([Implies(at("a"), Var("s"))], "loc", True, regions) == set()
    assert excluded([Iff(at("a"), at("b"))], "loc", True, regions) == {"a", "b"}
    assert excluded([Xor(at("a"), at("b"))], "loc", True, regions) == {"c"}
    assert excluded([Compare("loc", "!=", "c", True), Not(at("a"))], "loc", True, regions) == {"a", "c"}
    assert excluded([Not(at("a"))], "loc", False, regions) == set()  # the other state
