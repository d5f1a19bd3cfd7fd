"""What a campaign counts as success: the task done, or the event --success-when names (issue 20, item 4).

An "on request" task holds every goal at step 0 when nothing is ever
requested, so a campaign of it reports 100 % success that measures nothing:
it must say so, and let the user name the event that counts.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from semplan.campaign.evaluate import evaluate_run, success_event
from semplan.campaign.summary import summarize
from semplan.cli import main
from semplan.errors import SemplanError
from semplan.spec import compile_file
from test_execution_outcomes import SPEC, step, trace_of

ROOT = Path(__file__).resolve().parents[1]

ON_REQUEST = f"""\
map "{ROOT / 'maps' / 'flat.yaml'}"

sensor requested
memory served

the robot starts in corridor
initially not served

if in kitchen and requested then next served
if not requested then next not served

when not requested, go to corridor
infinitely often (not requested or served)
"""
NOBODY_ASKS = "name: nobody asks\nperson:\n  start: {living_room: 1}\n"
SOMEONE_ASKS = "name: someone asks\nsensors:\n  requested: {becomes_true: 0.3, becomes_false: 0.02, start: false}\n"


@pytest.fixture
def on_request(tmp_path) -> Path:
    spec = tmp_path / "request.spec"
    spec.write_text(ON_REQUEST)
    return spec


def campaign(spec: Path, faults: str, tmp_path: Path, *extra: str):
    model = tmp_path / "faults.yaml"
    model.write_text(faults)
    out = tmp_path / "r.jsonl"
    args = ["campaign", str(spec), "--faults", str(model), "--runs", "4", "--steps", "20", "--samples", "300",
            "--workers", "1", "--worst", "0", "--out", str(out), *extra]
    return CliRunner().invoke(main, args), out


def records_of(out: Path) -> tuple[dict, list[dict]]:
    lines = [json.loads(line) for line in out.read_text().splitlines()]
    return lines[0], lines[1:]


def test_a_campaign_whose_goals_all_hold_at_step_0_says_it_measured_nothing(on_request, tmp_path):
    result, out = campaign(on_request, NOBODY_ASKS, tmp_path, "--json")
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    summary = data["summary"]
    assert summary["success_rate"] == 1.0 and summary["done_at_start"] == 4 and summary["measures_nothing"]
    assert len(data["warnings"]) == 1 and "measured nothing" in data["warnings"][0]
    assert "--success-when" in data["warnings"][0]
    _, records = records_of(out)
    assert all(r["success"] and r["done_at_start"] and not r["excused"] for r in records)


def test_the_terminal_report_warns_on_stderr(on_request, tmp_path):
    result, _ = campaign(on_request, NOBODY_ASKS, tmp_path)
    assert result.exit_code == 0, result.output
    assert "warning: every goal held at step 0" in " ".join(result.stderr.split())


def test_success_when_counts_the_event_the_user_names(on_request, tmp_path):
    """With nobody asking, 'served' never happens: every run fails, and the warning is gone."""
    result, out = campaign(on_request, NOBODY_ASKS, tmp_path, "--success-when", "served", "--json")
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["summary"]["successes"] == 0 and data["summary"]["success_when"] == "served"
    assert not data["warnings"] and data["campaign"]["success_when"] == "served"
    header, records = records_of(out)
    assert header["campaign"]["success_when"] == "served"
    assert not any(r["success"] for r in records)


def test_success_when_is_met_when_someone_asks_and_the_robot_serves(on_request, tmp_path):
    result, out = campaign(on_request, SOMEONE_ASKS, tmp_path, "--success-when", "served", "--json")
    assert result.exit_code == 0, result.output
    summary = json.loads(result.stdout)["summary"]
    _, records = records_of(out)
    assert summary["successes"] == sum(r["success"] for r in records) > 0
    assert all(r["task_time"] > 0 and not r["done_at_start"] for r in records if r["success"])


def test_a_campaign_of_another_success_event_is_another_campaign(on_request, tmp_path):
    """--resume must not mix runs judged by different events: the key and the header differ."""
    result, out = campaign(on_request, NOBODY_ASKS, tmp_path)
    assert result.exit_code == 0, result.output
    again, _ = campaign(on_request, NOBODY_ASKS, tmp_path, "--success-when", "served", "--resume")
    assert again.exit_code == 2 and "another campaign" in again.output


@pytest.mark.parametrize("event, where, message", [
    ("servd", "--success-when:1:1: error: unknown name 'servd'", "did you mean 'served'?"),
    ("served and (", "--success-when:1:13: error: syntax error", "served and ("),
    ("in kitchn", "--success-when:1:4: error: unknown region 'kitchn'", "did you mean 'kitchen'?"),
    ("   ", "--success-when:1:1: error: the event is empty", "--success-when \"served\""),
])
def test_a_bad_success_event_is_an_input_error_with_its_place_and_a_caret(on_request, tmp_path, event, where, message):
    result, out = campaign(on_request, NOBODY_ASKS, tmp_path, "--success-when", event)
    assert result.exit_code == 2
    assert where in result.output and message in result.output and "^" in result.output
    assert "Traceback" not in result.output and not out.exists()


def test_an_event_on_an_input_the_spec_leaves_out_is_refused(tmp_path):
    spec = tmp_path / "s.spec"
    spec.write_text(ON_REQUEST + "sensor doorbell\n")
    gr1 = compile_file(str(spec))
    with pytest.raises(SemplanError, match="'doorbell' is not a variable of the spec .*no rule reads it"):
        success_event("doorbell", gr1, spec.read_text(), str(spec))


def test_an_event_after_a_broken_rule_is_no_success_and_a_success_is_never_excused():
    clean = success_event_of("clean kitchen")
    steps = [step(0, "corridor", dirty=True), step(1, "kitchen", dirty=True, moved=True),
             step(2, "kitchen", dirty=True, clean=True)]
    done = evaluate_run(SPEC, trace_of(steps, "max-steps"), clean)
    assert done.success and done.task_time == 2.0 and not done.done_at_start
    assert not evaluate_run(SPEC, trace_of(steps, "guarantee-violated"), clean).success
    # the world broke an assumption after the event: the run was judged, it is a success and not excused
    late = evaluate_run(SPEC, trace_of(steps, "assumption-violated"), clean)
    assert late.success and not late.excused
    assert not evaluate_run(SPEC, trace_of(steps[:2], "assumption-violated"), clean).success


def success_event_of(text: str):
    from semplan.logic.expr import Var
    from semplan.logic.gr1 import Clause

    return Clause(Var(text.replace(" ", "_")), None, text)


def test_the_headline_counts_what_the_records_say():
    """JSONL ``success`` and the headline agree: a record that is a success counts as one, excused or not."""
    base = {"chunk": 0, "seed": 0, "steps": 5, "duration": 5.0, "goal_counts": [1], "violations": [],
            "assumptions": [], "task": "done"}
    records = [{**base, "run": 0, "stop": "settled", "success": True, "excused": False, "task_time": 2.0},
               {**base, "run": 1, "stop": "assumption-violated", "success": True, "excused": True, "task_time": 3.0},
               {**base, "run": 2, "stop": "assumption-violated", "success": False, "excused": True, "task_time": None}]
    summary = summarize(records)
    assert summary.successes == sum(r["success"] for r in records) == 2
    assert (summary.counted, summary.runs) == (2, 3)


def test_the_page_and_the_headline_carry_the_warning_and_the_event():
    from semplan.campaign.report import headline, html_report, warnings

    base = {"chunk": 0, "seed": 0, "steps": 5, "duration": 5.0, "goal_counts": [1], "violations": [],
            "assumptions": [], "task": "done", "stop": "settled", "excused": False}
    at_start = [{**base, "run": i, "success": True, "task_time": 1.0, "done_at_start": True} for i in range(3)]
    summary = summarize(at_start)
    assert summary.measures_nothing and "measured nothing" in warnings(summary)[0]
    page = html_report(summary, {"campaign": {}, "summary": summary.to_json([])}, {})
    assert 'class="warning"' in page and "measured nothing" in page
    # one run that had to do something: the rate measures that run, no warning
    later = summarize(at_start + [{**base, "run": 3, "success": True, "task_time": 9.0, "done_at_start": False}])
    assert not later.measures_nothing and not warnings(later)
    named = summarize(at_start, success_when="served")
    assert headline(named).startswith("success ('served' held) 100.0 %") and "'served' held at step 0" in warnings(named)[0]


def test_a_goal_whose_condition_never_arose_is_counted_as_not_needed_not_as_missed():
    from rich.console import Console

    from semplan.campaign.report import summary_tables

    quiet = evaluate_run(SPEC, trace_of([step(0, "corridor"), step(1, "corridor")], loop_from=0))
    assert quiet.success and quiet.goals_not_needed == [True] and quiet.goal_counts == [0]
    record = {"chunk": 0, "run": 0, "seed": 0, **quiet.to_json()}
    summary = summarize([record, {**record, "run": 1, "goals_not_needed": [False], "goal_counts": [1]}])
    goals = [{"rule": "when kitchen_dirty, clean kitchen", "origin": "t.spec:9:1"}]
    assert summary.to_json(goals)["goals"][0]["runs_not_needed"] == 1
    console = Console(width=200, record=True)
    console.print(summary_tables(summary, goals, {}))
    assert "runs it was not needed" in console.export_text()
