"""Delays and late reports in fault models: the file, the draws, the replay of a drawn run, the summary's counts."""

from __future__ import annotations

from pathlib import Path

import pytest
from rich.console import Console

from semplan.campaign.controller import campaign_controller
from semplan.campaign.driver import prepare
from semplan.campaign.faults import check_faults, load_faults
from semplan.campaign.generate import run_seed, scenario_data, scenario_of, scenario_yaml
from semplan.campaign.runner import WorkerContext, plan_chunks, run_chunk
from semplan.campaign.report import html_report, summary_tables
from semplan.campaign.summary import summarize
from semplan.execution import parse_scenario
from test_campaign_cluster import replayed
from test_campaign_faults import _plain, beer, checked  # noqa: F401 (beer is a fixture)

ROOT = Path(__file__).resolve().parent.parent
SLOW = ROOT / "scenarios" / "faults-household-slow.yaml"


def test_the_shipped_slow_household_is_valid_and_draws_both(beer, house):
    model = load_faults(str(SLOW))
    check_faults(model, beer, house)
    assert model.delays and model.late_reports
    drawn = [scenario_data(model, house, run_seed(0, i), 60) for i in range(20)]
    assert sum(1 for d in drawn if "delays" in d) >= 15 and sum(1 for d in drawn if "late_reports" in d) >= 10


def test_drawn_delays_and_late_reports_are_the_ones_their_file_replays(beer, house):
    model = load_faults(str(SLOW))
    for index in range(30):
        data = scenario_data(model, house, run_seed(5, index), 60)
        assert _plain(scenario_of(data)) == _plain(parse_scenario(scenario_yaml(data, "header"), "run.yaml"))


def test_what_each_entry_draws(beer, house):
    model = checked(
        "delays:\n  - {grab: beer, probability: 1, seconds: 2}\n  - {move: any, probability: 0, seconds: 5}\n"
        "  - {open: fridge_door, probability: 0.5, seconds: {uniform: [1, 3]}}\n"
        "late_reports:\n  has_beer: {probability: 1, steps_late: {uniform: [1, 3]}}\n"
        "  fridge_door_open: {probability: 0, steps_late: 1}\n", beer, house)
    data = scenario_data(model, house, 9, 20)
    grabs = [d for d in data["delays"] if "grab" in d]
    assert grabs == [{"grab": "beer", "seconds": 2.0, "attempts": [a]} for a in range(1, 21)]  # every attempt
    assert not any("move" in d for d in data["delays"])
    opens = [d for d in data["delays"] if "open" in d]
    assert 3 <= len(opens) <= 17 and all(1 <= d["seconds"] <= 3 for d in opens)
    late = data["late_reports"]
    assert {r["sensor"] for r in late} == {"has_beer"} and {r["steps_late"] for r in late} <= {1, 2, 3}
    assert sorted(c for r in late for c in r["changes"]) == list(range(1, 21))  # every change, each once


def test_same_seed_same_draw_and_a_model_without_them_draws_none(house):
    model = load_faults(str(SLOW))
    assert scenario_data(model, house, 11, 60) == scenario_data(model, house, 11, 60)
    assert scenario_data(model, house, 11, 60) != scenario_data(model, house, 12, 60)
    plain = load_faults(str(ROOT / "scenarios" / "faults-household.yaml"))
    assert not any("delays" in scenario_data(plain, house, s, 60) or "late_reports" in scenario_data(plain, house, s, 60)
                   for s in range(20))


@pytest.fixture(scope="module")
def job(beer, house):
    return prepare(beer, campaign_controller(beer), house, load_faults(str(SLOW)), seed=2, steps=40,
                   sync="on-completion", samples=600)


def test_a_drawn_run_with_delays_and_late_reports_replays_exactly(job, tmp_path):
    """A run whose trace shows a held-up action and a step chosen on a late report, written as a scenario
    file and replayed by simulate with the campaign's controller, gives the very same trace."""
    context = WorkerContext.load(job)
    for index in range(60):
        original = context.trace(index)
        delayed = any(o.delay for s in original.steps for o in s.outcomes)
        if delayed and any(s.late for s in original.steps):
            break
    else:
        pytest.fail("no run of 60 had both a delay and a late report")
    record = {"run": index, "seed": run_seed(job.seed, index), "stop": original.stop, "task_time": None}
    assert replayed(job, record, tmp_path).to_json() == original.to_json()


def test_the_campaign_records_and_summary_count_delays_and_late_reports(job):
    chunks = plan_chunks(40, 20)
    records = [r for chunk in chunks for r in run_chunk(job, chunk).records]
    assert run_chunk(job, chunks[0]).records == records[:20]  # same seed, same runs
    summary = summarize(records)
    moved = summary.disturbances
    assert moved["delayed_runs"] == sum(1 for r in records if r["delays"]) > 0
    assert moved["delayed_attempts"] == sum(r["delays"] for r in records) >= moved["delayed_runs"]
    assert moved["delay_seconds"] == pytest.approx(sum(r["delay_seconds"] for r in records)) and moved["delay_seconds"] > 0
    assert moved["late_runs"] == sum(1 for r in records if r["late_steps"]) > 0
    late_broken = [r for r in records if r["late_violations"]]
    assert all(r["excused"] and not r["violations"] for r in late_broken)
    assert sum(v["runs"] for v in summary.late_violations) == len(late_broken)
    late_assumed = [r for r in records if r["late_assumptions"]]
    assert late_assumed and all(r["excused"] and r["stop"] == "assumption-violated" for r in late_assumed)
    assert sum(v["runs"] for v in summary.late_assumptions) == len(late_assumed)
    assert summary.counted == sum(1 for r in records if not r["excused"])
    assert summary.to_json([])["disturbances"] == moved
    page = html_report(summary, {"campaign": {}, "summary": summary.to_json([])}, {})
    assert "Rules broken only on a late sensor report" in page and "Delays and late reports" in page
    console = Console(record=True, width=100)
    console.print(summary_tables(summary, [], {}))
    assert "delays and late reports" in console.export_text()


def test_summary_of_records_without_the_new_fields_counts_none():
    """A results file written before delays existed still sums up (--resume reads it back)."""
    old = {"chunk": 0, "run": 0, "seed": 0, "stop": "max-steps", "task": "done", "steps": 10, "duration": 5.0,
           "goal_counts": [1], "task_time": 4.0, "violations": [], "assumptions": [], "success": True, "excused": False}
    summary = summarize([old])
    assert summary.disturbances == {"delayed_runs": 0, "delayed_attempts": 0, "delay_seconds": 0,
                                    "late_runs": 0, "late_steps": 0}
    assert summary.late_violations == []
