"""Fault model files, the scenarios drawn from them, the results file and the statistics (no cluster needed)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from semplan.campaign.faults import check_faults, load_faults, parse_faults
from semplan.campaign.generate import run_seed, scenario_data, scenario_of, scenario_yaml
from semplan.campaign.results import ResultStore
from semplan.campaign.runner import plan_chunks
from semplan.campaign.summary import summarize, wilson_interval
from semplan.errors import SemplanError
from semplan.execution.scenario import parse_scenario
from semplan.spec import compile_file

ROOT = Path(__file__).resolve().parent.parent
HOUSEHOLD = ROOT / "scenarios" / "faults-household.yaml"


@pytest.fixture(scope="module")
def beer():
    return compile_file(str(ROOT / "specs" / "beer.spec"))


def checked(text: str, spec, floorplan):
    model = parse_faults(text, "faults.yaml")
    check_faults(model, spec, floorplan)
    return model


@pytest.mark.parametrize(
    "text, where, message",
    [
        ("doors:\n  bedroom_door: {close: 1.5}\n", "faults.yaml:2:25", "close of bedroom_door is a probability"),
        ("doors:\n  bedrom_door: {close: 0.1}\n", "faults.yaml:2:3", "unknown door or container 'bedrom_door'"),
        ("person:\n  start: kitchen\n  walks: 0.2\n", "faults.yaml:3:3", "unknown key 'walks' in person"),
        ("doors:\n  fridge_door: {close: 0.1, near_person: true}\n", "faults.yaml:2:3", "no person"),
        ("doors:\n  fridge_door: {close: {per_second: 0.1}, near_person: true}\n", "faults.yaml:2:56",
         "near_person needs changes given per_step"),
        ("sensors:\n  has_beer: {becomes_true: 0.1}\n", "faults.yaml:2:3", "computed by the simulated world"),
        ("actions:\n  - {grab: bear, probability: 0.2}\n", "faults.yaml:2:12", "unknown object 'bear'"),
        ("actions:\n  - {grab: beer}\n", "faults.yaml:2:5", "needs the key 'probability'"),
        ("person:\n  start: {kitchen: 0}\n", "faults.yaml:2:10", "positive weight"),
        ("doors: [bedroom_door]\n", "faults.yaml:1:8", "doors must be a mapping"),
        # delays and late reports
        ("delays:\n  - {grab: beer, probability: 0.2}\n", "faults.yaml:2:5", "needs the key 'seconds'"),
        ("delays:\n  - {grab: beer, probability: 2, seconds: 1}\n", "faults.yaml:2:31", "is a probability"),
        ("delays:\n  - {grab: beer, probability: 0.2, seconds: 0}\n", "faults.yaml:2:45", "must be positive"),
        ("delays:\n  - {grab: beer, probability: 0.2, seconds: {uniform: [5, 1]}}\n", "faults.yaml:2:55",
         "low <= high"),
        ("delays:\n  - {grab: beer, probability: 0.2, seconds: {normal: 3}}\n", "faults.yaml:2:46",
         "unknown key 'normal'"),
        ("delays:\n  - {grab: beer, probability: 0.2, seconds: {exponential: 0}}\n", "faults.yaml:2:59",
         "must be positive"),
        ("delays:\n  - {move: kichen, probability: 0.2, seconds: 1}\n", "faults.yaml:2:12", "unknown region 'kichen'"),
        ("delays:\n  - {drop: beer, probability: 0.2, seconds: 1}\n", "faults.yaml:2:12",
         "the spec has no action 'drop beer'"),
        ("late_reports:\n  has_bear: {probability: 0.1, steps_late: 1}\n", "faults.yaml:2:3", "unknown sensor 'has_bear'"),
        ("late_reports:\n  has_beer: {probability: 0.1, steps_late: 1.5}\n", "faults.yaml:2:44", "whole number >= 1"),
        ("late_reports:\n  has_beer: {probability: 0.1, steps_late: {exponential: 2}}\n", "faults.yaml:2:45",
         "unknown key 'exponential'"),
        ("late_reports:\n  has_beer: {probability: 0.1}\n", "faults.yaml:2:13", "needs the key 'steps_late'"),
    ],
)
def test_bad_fault_files_point_at_the_offending_node(text, where, message, beer, house):
    with pytest.raises(SemplanError) as caught:
        checked(text, beer, house)
    rendered = caught.value.render()
    assert rendered.startswith(f"{where}: error:"), rendered
    assert message in rendered
    assert "^" in rendered  # the offending line is shown with a caret


def test_a_suggestion_for_a_misspelt_door(beer, house):
    with pytest.raises(SemplanError) as caught:
        checked("doors:\n  bedrom_door: {close: 0.1}\n", beer, house)
    assert "did you mean 'bedroom_door'" in caught.value.render()


def test_the_shipped_household_model_is_valid(beer, house):
    model = load_faults(str(HOUSEHOLD))
    check_faults(model, beer, house)
    assert model.person is not None and model.openables and model.actions


def _plain(scenario):
    """A scenario without the source positions that only a parsed file has."""
    return (
        scenario.person, dict(scenario.sensors),
        [(e.trigger.kind, e.trigger.value, [(f.kind, f.name, f.value) for f in e.effects]) for e in scenario.events],
        [(f.verb, f.target, f.times, f.always, f.probability) for f in scenario.faults],
        [(d.verb, d.target, d.seconds, d.attempts, d.at_steps) for d in scenario.delays],
        [(r.sensor, r.steps_late, r.changes) for r in scenario.late_reports],
    )


def test_the_direct_scenario_is_the_one_its_file_replays(beer, house):
    """Runs use scenario_of (no YAML round trip); the written file must parse to the very same scenario."""
    model = load_faults(str(HOUSEHOLD))
    seen_kinds = set()
    for index in range(40):
        data = scenario_data(model, house, run_seed(7, index), 60)
        direct, parsed = scenario_of(data), parse_scenario(scenario_yaml(data, "header\nline"), "run.yaml")
        assert _plain(direct) == _plain(parsed)
        seen_kinds |= {e.trigger.kind for e in direct.events} | {f.kind for e in direct.events for f in e.effects}
    assert {"at_step", "at_time", "move_person", "close", "open"} <= seen_kinds


def test_sensor_flips_and_certain_failures_are_drawn(beer, house, tmp_path):
    spec_path = tmp_path / "bell.spec"
    spec_path.write_text(f'map "{ROOT}/maps/house.yaml"\nsensor doorbell\naction grab beer\ninfinitely often in bedroom\nwhen doorbell, go to kitchen\n')
    spec = compile_file(str(spec_path))
    model = checked("sensors:\n  doorbell: {becomes_true: 0.5, becomes_false: 0.5}\n"
                    "actions:\n  - {grab: beer, probability: 1}\n  - {open: fridge_door, probability: 0}\n", spec, house)
    data = scenario_data(model, house, 3, 30)
    flips = [e for e in data["events"] if "set" in e]
    assert len(flips) > 5 and {e["set"]["doorbell"] for e in flips} == {True, False}
    assert data["faults"] == [{"grab": "beer", "fails": "always"}]  # probability 0 adds no fault
    assert _plain(scenario_of(data)) == _plain(parse_scenario(scenario_yaml(data)))


def test_same_seed_same_scenario_other_seed_other_scenario(house):
    model = load_faults(str(HOUSEHOLD))
    assert scenario_data(model, house, 11, 60) == scenario_data(model, house, 11, 60)
    assert scenario_data(model, house, 11, 60) != scenario_data(model, house, 12, 60)
    assert run_seed(0, 1) != run_seed(1, 0)


def test_near_person_doors_change_only_beside_the_person(house):
    model = parse_faults("person:\n  start: bathroom\ndoors:\n  bedroom_door: {close: 1, near_person: true}\n")
    assert "events" not in scenario_data(model, house, 5, 30)  # the person never leaves the bathroom
    model = parse_faults("person:\n  start: bedroom\ndoors:\n  bedroom_door: {close: 1, near_person: true}\n")
    assert len(scenario_data(model, house, 5, 30)["events"]) == 29


# -- statistics -----------------------------------------------------------------------------------------------------


def test_rates_near_certainty_are_not_rounded_to_it():
    """8,125 successes of 8,125 runs: the interval's lower end is 99.95 %, and the page must not say 100.0 %."""
    from semplan.campaign.report import _percent

    low, high = wilson_interval(8125, 8125)
    assert _percent(low) == "99.95 %" and _percent(high) == "100.0 %"
    assert _percent(0.908) == "90.8 %" and _percent(0.0) == "0.0 %" and _percent(None) == "-"


def test_wilson_interval_matches_known_values():
    low, high = wilson_interval(50, 100)
    assert (round(low, 4), round(high, 4)) == (0.4038, 0.5962)
    low, high = wilson_interval(0, 10)
    assert low == 0.0 and round(high, 4) == 0.2775
    low, high = wilson_interval(10, 10)
    assert round(low, 4) == 0.7225 and high == pytest.approx(1.0)


def _record(run, success=True, task_time=40.0, violations=(), excused=False, chunk=0):
    return {"chunk": chunk, "run": run, "seed": run, "stop": "max-steps", "task": "done" if success else "not-done",
            "steps": 10, "duration": 50.0, "goal_counts": [1 if success else 0], "task_time": task_time if success else None,
            "violations": [list(v) for v in violations], "assumptions": [["a", "x:1:1"]] if excused else [],
            "success": success, "excused": excused}


def test_summary_counts_excused_runs_apart_and_ranks_the_worst_first():
    records = [_record(0), _record(1, task_time=90.0), _record(2, success=False), _record(3, excused=True, success=False),
               _record(4, violations=[("never x", "s.spec:3:1")], success=False)]
    summary = summarize(records, worst=3)
    assert (summary.runs, summary.counted, summary.successes) == (5, 4, 2)
    assert summary.violations == [{"rule": "never x", "origin": "s.spec:3:1", "runs": 1}]
    assert summary.assumptions == [{"rule": "a", "origin": "x:1:1", "runs": 1}]
    assert [r["run"] for r in summary.worst] == [4, 2, 1]
    assert sorted(summary.task_times) == [40.0, 90.0]
    assert summary.goals_reached == [2] and summary.goals_mean == [0.5]


# -- the results file -----------------------------------------------------------------------------------------------


def test_results_file_keeps_a_chunk_once_and_resumes_after_a_torn_write(tmp_path):
    out = tmp_path / "r.jsonl"
    chunks = plan_chunks(6, 2)
    store = ResultStore({"key": "k"}, chunks, str(out))
    assert store.add(chunks[0], [_record(0), _record(1)])
    assert not store.add(chunks[0], [_record(0), _record(1)])  # computed twice: written once
    assert store.add(chunks[1], [_record(2, chunk=1), _record(3, chunk=1)])
    store.close()
    with open(out, "a") as fh:  # a crash in the middle of chunk 2's write
        fh.write(json.dumps(_record(4, chunk=2)) + "\n" + '{"chunk": 2, "ru')
    with pytest.raises(SemplanError, match="already exists; pass --resume"):
        ResultStore({"key": "k"}, chunks, str(out))
    with pytest.raises(SemplanError, match="another campaign"):
        ResultStore({"key": "other"}, chunks, str(out), resume=True)
    resumed = ResultStore({"key": "k"}, chunks, str(out), resume=True)
    assert resumed.done == {0, 1} and [r["run"] for r in resumed.records] == [0, 1, 2, 3]
    assert resumed.add(chunks[2], [_record(4, chunk=2), _record(5, chunk=2)])
    lines = out.read_text().splitlines()
    runs = [json.loads(line)["run"] for line in lines[1:]]
    assert runs == [0, 1, 2, 3, 4, 5]


def test_results_file_of_something_else_is_not_touched(tmp_path):
    out = tmp_path / "notes.jsonl"
    out.write_text('{"mine": true}\n')
    with pytest.raises(SemplanError, match="not a campaign results file"):
        ResultStore({"key": "k"}, plan_chunks(2, 1), str(out), resume=True)
    assert out.read_text() == '{"mine": true}\n'


def test_the_campaign_key_is_stable_and_follows_the_map_and_the_model(beer, house, tmp_path):
    """--resume trusts the key: the same inputs give the same key, a changed map or fault model another."""
    from dataclasses import replace

    from semplan.campaign.controller import campaign_controller
    from semplan.campaign.runner import CampaignJob

    model = load_faults(str(HOUSEHOLD))

    def key(spec, floorplan, faults):
        return CampaignJob.create(spec, campaign_controller(spec), floorplan, faults, seed=0, steps=60,
                                  sync="on-completion", samples=2000).key

    first = key(beer, house, model)
    assert key(compile_file(str(ROOT / "specs" / "beer.spec")), house, model) == first  # solved again
    edited = tmp_path / "house.yaml"
    edited.write_text((ROOT / "maps" / "house.yaml").read_text() + "# edited\n")
    assert key(beer, replace(house, path=str(edited)), model) != first
    assert key(beer, house, replace(model, text=model.text + "# edited\n")) != first
