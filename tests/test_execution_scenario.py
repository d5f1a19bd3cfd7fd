"""Scenario files: the format, and a clear file:line:col error for each kind of mistake."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from semplan.errors import SemplanError
from semplan.execution import check_scenario, load_scenario, parse_scenario
from semplan.logic.gr1 import GR1Spec, Variable
from semplan.spec import compile_file
from semplan.world.loader import load_floorplan
from test_execution_support import beer_spec

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def spec(house):
    base = beer_spec(house.region_names)
    return GR1Spec(base.variables + (Variable("doorbell", "env", role="sensor"),), name=base.name)


def test_full_format_parses(house, spec):
    text = """\
name: busy evening
description: everything a scenario can say
person: living_room
sensors: {doorbell: false}
events:
  - when: {at_time: 12.5}
    close: bedroom_door
  - when: {at_step: 3}
    set: {doorbell: true}
  - when: {after_passing: bedroom_door}
    move_person: kitchen
  - when: {robot_enters: kitchen}
    move_object: {cup: living_room}
  - when: {robot_leaves: kitchen}
    open: fridge_door
faults:
  - {grab: beer, fails: 2}
  - {grab: cup, fails: always}
  - {grab: book, probability: 0.25}
  - {open: fridge_door, fails: 1}
  - {drop: cup, fails: always}
"""
    scenario = parse_scenario(text, "busy.yaml")
    check_scenario(scenario, spec, house)
    assert scenario.name == "busy evening" and scenario.person == "living_room"
    assert [e.trigger.kind for e in scenario.events] == ["at_time", "at_step", "after_passing", "robot_enters", "robot_leaves"]
    assert [(f.target, f.times, f.always, f.probability) for f in scenario.faults] == [
        ("beer", 2, False, None), ("cup", None, True, None), ("book", None, False, 0.25),
        ("fridge_door", 1, False, None), ("cup", None, True, None),
    ]
    assert [f.verb for f in scenario.faults] == ["grab", "grab", "grab", "open", "drop"]


BAD = [
    ("name: quiet\n  person: kitchen\n", 2, 9, "invalid YAML"),
    ("name: x\nweather: rainy\n", 2, 1, "unknown key 'weather'"),
    ("events:\n  - close: bedroom_door\n", 2, 5, "needs the key 'when'"),
    ("events:\n  - when: {at_step: 1, at_time: 2}\n    close: bedroom_door\n", 2, 11, "exactly one of"),
    ("events:\n  - when: {at_step: 1}\n", 2, 5, "does nothing"),
    ("events:\n  - when: {at_step: -1}\n    close: bedroom_door\n", 2, 21, "at_step must be a whole number"),
    ("events:\n  - when: {at_step: 1}\n    close: bedroom_dor\n", 3, 12, "unknown door or container 'bedroom_dor'"),
    ("events:\n  - when: {after_passing: kitchen}\n    close: bedroom_door\n", 2, 27, "unknown door 'kitchen'"),
    ("events:\n  - when: {at_step: 1}\n    set: {has_beer: true}\n", 3, 11, "computed by the simulated world"),
    ("events:\n  - when: {at_step: 1}\n    set: {alarm: true}\n", 3, 11, "unknown sensor 'alarm'"),
    ("sensors:\n  doorbell: 3\n", 2, 3, "3 is not a value of 'doorbell'"),
    ("person: attic\n", 1, 9, "unknown region 'attic'"),
    ("events:\n  - when: {robot_enters: kitchen}\n    move_object: {beer: garden}\n", 3, 19, "unknown region or container 'garden'"),
    ("faults:\n  - {grab: beer, probability: 1.5}\n", 2, 31, "probability must be between 0 and 1"),
    ("faults:\n  - {grab: beer, fails: sometimes}\n", 2, 25, "fails must be 'always'"),
    ("faults:\n  - {grab: beer}\n", 2, 5, "either 'fails'"),
    ("faults:\n  - {grab: wine, fails: 1}\n", 2, 12, "unknown object 'wine'"),
    ("faults:\n  - {open: beer, fails: 1}\n", 2, 12, "unknown door or container 'beer'"),
    ("faults:\n  - {open: fridge_door, grab: beer, fails: 1}\n", 2, 5, "a fault names one action"),
    ("events: {when: {at_step: 1}}\n", 1, 9, "events must be a list"),
    # delays and late reports (docs/simulation.md)
    ("delays:\n  - {grab: beer}\n", 2, 5, "needs the key 'seconds'"),
    ("delays:\n  - {grab: beer, seconds: -1}\n", 2, 27, "must be positive"),
    ("delays:\n  - {grab: bear, seconds: 1}\n", 2, 12, "the spec has no action 'grab bear'"),
    ("delays:\n  - {close: fridge_door, seconds: 1}\n", 2, 13, "the spec has no action 'close fridge_door'"),
    ("delays:\n  - {move: kitchn, seconds: 1}\n", 2, 12, "unknown region 'kitchn'"),
    ("delays:\n  - {grab: beer, seconds: 1, attempts: [0]}\n", 2, 41, "whole numbers >= 1"),
    ("delays:\n  - {grab: beer, seconds: 1, attempts: [1], at_steps: [2]}\n", 2, 55, "either 'attempts' or 'at_steps'"),
    ("delays:\n  - {grab: beer, secnds: 1}\n", 2, 18, "unknown key 'secnds'"),
    ("delays:\n  - {seconds: 1}\n", 2, 5, "names one action"),
    ("delays: {grab: beer}\n", 1, 9, "delays must be a list"),
    ("late_reports:\n  - {sensor: has_bear, steps_late: 1}\n", 2, 14, "unknown sensor 'has_bear'"),
    ("late_reports:\n  - {sensor: has_beer, steps_late: 0}\n", 2, 36, "steps_late is a whole number"),
    ("late_reports:\n  - {sensor: has_beer}\n", 2, 5, "needs the key 'steps_late'"),
    ("late_reports:\n  - {sensor: has_beer, steps_late: 1, changes: []}\n", 2, 48, "changes must not be empty"),
]


@pytest.mark.parametrize("text, line, col, message", BAD, ids=[b[3] for b in BAD])
def test_bad_scenarios_point_at_the_mistake(tmp_path, house, spec, text, line, col, message):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(SemplanError) as caught:
        check_scenario(load_scenario(str(path)), spec, house)
    diagnostic = caught.value.diagnostics[0]
    assert message in diagnostic.message
    assert (diagnostic.span.file, diagnostic.span.line, diagnostic.span.col) == (str(path), line, col)
    rendered = diagnostic.render()
    assert rendered.startswith(f"{path}:{line}:{col}: error:") and "^" in rendered


def test_did_you_mean(house, spec):
    with pytest.raises(SemplanError) as caught:
        check_scenario(parse_scenario("events:\n  - when: {at_step: 1}\n    close: bedroom_dor\n", "s.yaml"), spec, house)
    assert caught.value.diagnostics[0].hint.startswith("did you mean 'bedroom_door'?")


def test_missing_file():
    with pytest.raises(SemplanError, match="cannot read scenario"):
        load_scenario("/nonexistent/scenario.yaml")


#: the scenario files of scenarios/; the fault models beside them (faults-*.yaml) are for campaigns (docs/campaigns.md)
SHIPPED = sorted(p for p in (ROOT / "scenarios").glob("*.yaml") if not p.name.startswith("faults-"))


def test_shipped_scenarios_parse(house, spec):
    """Each shipped scenario fits the spec its name starts with (beer-*, office-*, clean-*, guard-*, patrol-*)."""
    files = SHIPPED
    assert files, "scenarios/ ships example scenarios"
    specs = {"office": "office-delivery.spec", "clean": "clean.spec", "guard": "guard.spec", "patrol": "patrol-busy.spec"}
    for path in files:
        name = specs.get(path.name.split("-")[0])
        if name is None:
            check_scenario(load_scenario(str(path)), spec, house)
            continue
        other = compile_file(str(ROOT / "specs" / name))
        check_scenario(load_scenario(str(path)), other, load_floorplan(other.metadata["map"]))


SHIPPED_TEXT = "\n".join(p.read_text() for p in SHIPPED)
FULL_TEXT = """\
person: living_room
sensors: {doorbell: false}
events:
  - when: {at_time: 12.5}
    close: bedroom_door
  - when: {robot_enters: kitchen}
    move_object: {cup: living_room}
faults:
  - {grab: beer, fails: 2}
  - {grab: book, probability: 0.25}
delays:
  - {grab: beer, seconds: 2, attempts: [1, 3]}
  - {move: any, seconds: 1.5, at_steps: [2]}
late_reports:
  - {sensor: has_beer, steps_late: 2, changes: [1]}
"""


@st.composite
def mutated_scenarios(draw):
    """A scenario text with a few characters deleted, duplicated or replaced."""
    text = draw(st.sampled_from([SHIPPED_TEXT, FULL_TEXT]))
    for _ in range(draw(st.integers(1, 4))):
        if not text:
            break
        i = draw(st.integers(0, len(text) - 1))
        op = draw(st.sampled_from(["delete", "duplicate", "replace"]))
        if op == "delete":
            text = text[:i] + text[i + 1:]
        elif op == "duplicate":
            text = text[:i] + text[i] + text[i:]
        else:
            text = text[:i] + draw(st.sampled_from(list(":-{}[], \n#'\"&*!|>0.1az"))) + text[i + 1:]
    return text


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(text=mutated_scenarios())
def test_mutated_scenarios_fail_only_with_diagnostics(house, spec, text):
    try:
        check_scenario(parse_scenario(text, "fuzz.yaml"), spec, house)
    except SemplanError as exc:
        assert all(d.span is not None for d in exc.diagnostics)
