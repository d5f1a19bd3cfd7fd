"""Action delays and late sensor reports in scenarios: the format and its errors, the clock under a delay,
what the controller is told against what the world holds, and how the run monitor judges a late report."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from semplan.campaign.evaluate import evaluate_run
from semplan.errors import SemplanError
from semplan.execution import check_scenario, load_scenario, parse_scenario, simulate
from semplan.execution.scenario import (
    Delay, Effect, Event, Fault, LateReport, LateReports, Scenario, ScenarioRuntime, Trigger,
)
from semplan.motion.roadmap import Roadmap
from semplan.runtime.monitor import check_trace
from semplan.spec import compile_file
from semplan.synthesis.solver import synthesize

ROOT = Path(__file__).resolve().parents[1]
SLOW_AND_LATE = ROOT / "scenarios" / "beer-slow-and-late.yaml"


@pytest.fixture(scope="module")
def beer(house):
    spec = compile_file(str(ROOT / "specs" / "beer.spec"))
    result = synthesize(spec, counterstrategy=False)
    assert result.realizable
    return spec, result.strategy, Roadmap.build(house, samples=1000, k=12, seed=0)


def run(beer, house, scenario: Scenario):
    spec, strategy, roadmap = beer
    return simulate(strategy, house, roadmap, scenario, seed=0)


def test_the_format_parses(beer, house):
    text = """\
delays:
  - {grab: beer, seconds: 5}
  - {open: fridge_door, seconds: 2.5, attempts: [1, 3]}
  - {move: any, seconds: 3, at_steps: [0, 4]}
  - {move: kitchen, seconds: 1}
late_reports:
  - {sensor: fridge_door_open, steps_late: 2}
  - {sensor: has_beer, steps_late: 1, changes: [1]}
"""
    scenario = parse_scenario(text, "late.yaml")
    check_scenario(scenario, beer[0], house)
    assert [(d.verb, d.target, d.seconds, d.attempts, d.at_steps) for d in scenario.delays] == [
        ("grab", "beer", 5.0, None, None), ("open", "fridge_door", 2.5, (1, 3), None),
        ("move", "any", 3.0, None, (0, 4)), ("move", "kitchen", 1.0, None, None),
    ]
    assert [(r.sensor, r.steps_late, r.changes) for r in scenario.late_reports] == [
        ("fridge_door_open", 2, None), ("has_beer", 1, (1,)),
    ]


@pytest.mark.parametrize("text, close", [
    ("delays:\n  - {grab: bear, seconds: 1}\n", "beer"),
    ("delays:\n  - {grab: beer, secnds: 1}\n", "seconds"),
    ("late_reports:\n  - {sensor: has_bear, steps_late: 1}\n", "has_beer"),
])
def test_did_you_mean_on_names(beer, house, text, close):
    with pytest.raises(SemplanError) as caught:
        check_scenario(parse_scenario(text, "s.yaml"), beer[0], house)
    assert caught.value.diagnostics[0].hint.startswith(f"did you mean '{close}'?")


def test_a_left_out_input_cannot_be_reported_late(house, tmp_path):
    spec_path = tmp_path / "bell.spec"
    spec_path.write_text(f'map "{ROOT}/maps/house.yaml"\nsensor doorbell\ninfinitely often in bedroom\n')
    spec = compile_file(str(spec_path))
    with pytest.raises(SemplanError, match="left out"):
        check_scenario(parse_scenario("late_reports:\n  - {sensor: doorbell, steps_late: 1}\n"), spec, house)


# -- delays ----------------------------------------------------------------------------------------------------------


def test_delays_count_attempts_and_steps_and_add_up():
    scenario = Scenario(delays=(
        Delay("grab", "beer", 2.0, attempts=(2,)), Delay("grab", "beer", 0.5),
        Delay("move", "any", 3.0, at_steps=(4,)), Delay("move", "kitchen", 1.0, attempts=(1,)),
    ))
    runtime = ScenarioRuntime(scenario, 0)
    assert [runtime.delay("grab", "beer", s) for s in (0, 1, 2)] == [0.5, 2.5, 0.5]
    assert runtime.delay("open", "fridge_door", 4) == 0.0
    assert runtime.delay("move", "kitchen", 3) == 1.0       # the first move into the kitchen
    assert runtime.delay("move", "fridge", 4) == 3.0        # any move made in step 4
    assert runtime.delay("move", "kitchen", 5) == 0.0
    assert ScenarioRuntime(Scenario(), 0).delay("grab", "beer", 0) == 0.0


def test_the_clock_runs_on_during_a_delay_and_timed_events_happen_in_it(beer, house):
    """The shipped scenario holds the first grab up 6 s; the person's close at t=25 s falls inside it."""
    scenario = load_scenario(str(SLOW_AND_LATE))
    check_scenario(scenario, beer[0], house)
    trace = run(beer, house, scenario)
    prompt = run(beer, house, replace(scenario, delays=()))
    grab = next(s for s in trace.steps if any(o.verb == "grab" for o in s.outcomes))
    same = prompt.steps[grab.index]
    assert [o.delay for o in grab.outcomes if o.verb == "grab"] == [6.0]
    assert grab.end_time - same.end_time == pytest.approx(6.0)
    closed = next(t for t, name, is_open in trace.openings if name == "bedroom_door" and not is_open)
    assert closed == pytest.approx(25.0) and grab.start_time < closed < grab.end_time
    assert any("held up 6 s" in e for e in grab.events) and any("closes bedroom_door" in e for e in grab.events)
    # without the delay the robot has left the fridge by t=25 s: the close falls in a later step
    assert not any("closes bedroom_door" in e for e in same.events)
    assert trace.stop == "settled" and trace.outcome.task == "done"
    assert trace.to_json()["steps"][grab.index]["outcomes"][-1]["delay"] == 6.0


def test_a_delayed_move_waits_before_it_sets_off(beer, house):
    scenario = Scenario(delays=(Delay("move", "any", 4.0, attempts=(1,)),))
    trace, prompt = run(beer, house, scenario), run(beer, house, Scenario())
    first = next(s for s in trace.steps if any(o.verb == "move" for o in s.outcomes))
    path = first.path
    assert first.times[1] - first.times[0] == pytest.approx(4.0) and path[0] == path[1]  # stood still, then drove
    assert trace.steps[-1].end_time - prompt.steps[-1].end_time == pytest.approx(4.0)


# -- late reports ----------------------------------------------------------------------------------------------------


def test_a_late_report_reaches_the_controller_after_the_world_changed(beer, house):
    scenario = load_scenario(str(SLOW_AND_LATE))
    trace = run(beer, house, scenario)
    prompt = run(beer, house, replace(scenario, late_reports=()))
    closed = next(t for t, name, is_open in trace.openings if name == "fridge_door" and not is_open)
    # the first step chosen after the close: the world has the fridge shut
    first = next(s.index for s in trace.steps if s.start_time >= closed)
    told = [s.sensors["fridge_door_open"] for s in trace.steps[first:first + 3]]
    assert told == [True, True, False]  # two samplings late
    assert [s.late for s in trace.steps[first:first + 3]] == [{"fridge_door_open": False}] * 2 + [{}]
    assert prompt.steps[first].sensors["fridge_door_open"] is False and not prompt.steps[first].late
    assert trace.final_world["open"]["fridge_door"] is False


def test_reports_keep_their_order_and_a_sampling_can_be_read_twice():
    reports = LateReports((LateReport("s", 3, (1,)),))
    assert reports.report({"s": False}, 0) == {"s": False}
    assert reports.report({"s": True}, 1) == {"s": False}     # change 1: three samplings late
    assert reports.stale == {"s": True} and reports.pending()
    assert reports.report({"s": False}, 2) == {"s": False}    # change 2 is on time but waits behind change 1
    assert reports.report({"s": True}, 3) == {"s": False}     # change 3 waits too
    assert reports.report({"s": True}, 3) == {"s": False}     # read again in the same sampling: the same
    assert reports.report({"s": True}, 4) == {"s": True}      # all three arrive; the last one stands
    assert not reports.pending() and reports.stale == {}


def test_a_late_report_can_break_an_assumption_and_the_stop_says_so(beer, house):
    """The robot opens the fridge; the controller hears of it a sampling late, so its readings break
    'after the robot opens each container, it is open': the environment (its sensor) broke the assumption."""
    trace = run(beer, house, Scenario(late_reports=(LateReport("fridge_door_open", 1, (1,)),)))
    assert trace.stop == "assumption-violated"
    assert [v["text"] for v in trace.violated] == ["after the robot opens each container, it is open [fridge_door]"]
    assert "reported fridge_door_open late (in the world fridge_door_open=True)" in trace.stop_message
    assert trace.violated[0]["late"] == ["fridge_door_open"]  # in the world the fridge was open: the report broke it
    verdict = evaluate_run(beer[0], trace)
    assert verdict.excused and verdict.late_steps == 0  # the stop came at the sampling itself
    assert verdict.late_assumptions == verdict.assumptions == [
        ("after the robot opens each container, it is open [fridge_door]", trace.violated[0]["origin"])]


def test_an_assumption_the_world_broke_is_not_put_on_a_late_report(beer, house):
    """The open of the fridge fails (a fault) while the controller has not yet heard that the person shut the
    bedroom door: a report is late, but the fridge is shut in the world too, so the world broke the assumption."""
    shut = Event(Trigger("robot_enters", "fridge"), (Effect("close", "bedroom_door"),))
    trace = run(beer, house, Scenario(events=(shut,), faults=(Fault("open", "fridge_door", times=1),),
                                      late_reports=(LateReport("bedroom_door_open", 3, (2,)),)))
    assert trace.stop == "assumption-violated" and "reported bedroom_door_open late" in trace.stop_message
    assert [v["text"] for v in trace.violated] == ["after the robot opens each container, it is open [fridge_door]"]
    assert "late" not in trace.violated[0]
    verdict = evaluate_run(beer[0], trace)
    assert verdict.excused and verdict.late_assumptions == [] and verdict.late_steps > 0


def test_a_rule_broken_only_on_a_late_report_is_named_and_excused(beer, house):
    """has_beer a sampling late: the controller grabs again, holding the beer. In the world the robot broke
    'if has_beer then never grab beer'; on what it was told it did not. The monitor says both."""
    trace = run(beer, house, Scenario(late_reports=(LateReport("has_beer", 1),)))
    assert trace.stop == "guarantee-violated"
    violation = trace.outcome.violation
    assert violation.clause.text == "if has_beer then never grab beer" and violation.late == ("has_beer",)
    assert "it held on what the controller was told: the robot reported has_beer late" in trace.stop_message
    step = trace.steps[violation.step]
    assert step.sensors["has_beer"] is False and step.late == {"has_beer": True}
    again = check_trace(beer[0], trace)
    assert again.violation.late == ("has_beer",)
    verdict = evaluate_run(beer[0], trace)
    assert verdict.excused and verdict.violations == [] and verdict.late_steps == 1
    assert verdict.late_violations == [("if has_beer then never grab beer", str(violation.clause.origin))]
    assert trace.to_json()["outcome"]["violation"]["late"] == ["has_beer"]


def test_same_scenario_same_run_with_delays_and_late_reports(beer, house):
    scenario = load_scenario(str(SLOW_AND_LATE))
    assert run(beer, house, scenario).to_json() == run(beer, house, scenario).to_json()


def test_a_recording_keeps_the_delays_and_late_reports(beer, house):
    """semplan replay reads a run back from its MCAP file: the held-up attempts and late reports come back too."""
    from semplan.runtime.record import trace_from_json

    trace = run(beer, house, load_scenario(str(SLOW_AND_LATE)))
    again = trace_from_json(trace.to_json())
    assert [s.late for s in again.steps] == [s.late for s in trace.steps] and any(s.late for s in again.steps)
    assert [o.delay for s in again.steps for o in s.outcomes] == [o.delay for s in trace.steps for o in s.outcomes]
    broken = run(beer, house, Scenario(late_reports=(LateReport("has_beer", 1),)))
    assert trace_from_json(broken.to_json()).outcome.violation.late == ("has_beer",)


def test_a_run_does_not_settle_while_a_report_is_under_way(beer, house):
    """The robot idles at home with the beer; the fridge close is still on its way to the controller, so
    the run goes on until the controller has heard of it."""
    scenario = load_scenario(str(SLOW_AND_LATE))
    trace = run(beer, house, replace(scenario, late_reports=(LateReport("fridge_door_open", 6, (2,)),)))
    assert trace.stop == "settled"
    assert trace.steps[-1].sensors["fridge_door_open"] is False and not trace.steps[-1].late
    assert sum(1 for s in trace.steps if s.late) == 6
