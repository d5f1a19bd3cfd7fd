"""Re-entry: a move blocked half-way does not end the run when the state the robot is really in is winning.

The beer task under scenarios/beer-door-shut-in-front.yaml (the person shuts the bedroom door in front of the
robot as it sets off), with the symbolic strategy and the explicit controller, with re-entry on and off; a spec
whose actual state after the block is losing; the CLI, the recording and its replay; a small campaign.
"""

from __future__ import annotations

import io
import json
from pathlib import Path

import pytest
from click.testing import CliRunner
from rich.console import Console

from semplan.campaign import runner
from semplan.campaign.controller import campaign_controller
from semplan.campaign.driver import prepare
from semplan.campaign.faults import load_faults
from semplan.campaign.report import headline
from semplan.campaign.summary import summarize
from semplan.cli import main
from semplan.errors import SemplanError
from semplan.execution import load_scenario, parse_scenario, simulate
from semplan.motion.roadmap import Roadmap
from semplan.render.table import trace_table
from semplan.runtime.record import read_recording
from semplan.spec import compile_file
from semplan.synthesis import extract_explicit
from semplan.synthesis.solver import synthesize

ROOT = Path(__file__).resolve().parents[1]
BEER = str(ROOT / "specs" / "beer.spec")
SHUT_IN_FRONT = str(ROOT / "scenarios" / "beer-door-shut-in-front.yaml")


@pytest.fixture(scope="module")
def beer(house):
    spec = compile_file(BEER)
    strategy = synthesize(spec, counterstrategy=False).strategy
    return spec, strategy, extract_explicit(strategy), Roadmap.build(house, samples=1000, k=12, seed=0)


def shut_in_front(beer, house, which: int = 1, **options):
    _, symbolic, explicit, roadmap = beer
    return simulate((symbolic, explicit)[which - 1], house, roadmap, load_scenario(SHUT_IN_FRONT), **options)


def effective(trace) -> list[str]:
    return [o.words for s in trace.steps for o in s.outcomes if o.success and not o.no_effect and o.verb != "stay"]


def test_the_door_shut_in_front_is_opened_again_and_the_task_is_done(beer, house):
    trace = shut_in_front(beer, house)
    assert trace.stop == "settled" and trace.outcome.task == "done" and trace.outcome.exit_code == 0
    assert trace.final_world["region"] == "bedroom" and trace.final_world["objects"]["beer"] == "robot"
    [reentry] = trace.reentries
    blocked = next(s for s in trace.steps if s.reentry is not None)
    assert (reentry.believed, reentry.actual, reentry.why) == ("kitchen", "bedroom", "bedroom_door closed in the way")
    assert blocked.moved and blocked.location == "kitchen" and blocked.actual_region == "bedroom"  # stopped mid-move
    assert "re-entered in bedroom" in blocked.words
    # carried on from the state before the failed step: robot in bedroom, the door as it is now, nothing done, same goal
    before, after = trace.steps[blocked.index - 1], trace.steps[blocked.index + 1]
    assert after.controller_state == reentry.state and after.location == "bedroom" and after.actions == []
    assert after.sensors["bedroom_door_open"] is False and after.goal == before.goal
    assert effective(trace)[:2] == ["open bedroom_door", "open bedroom_door"]


def test_the_table_shows_the_reentry_whole_on_80_columns(beer, house):
    """The blocked step's location is wide ("kitchen (in bedroom)"): no column may be cropped for it."""
    trace = shut_in_front(beer, house)
    narrow = Console(width=80, record=True, file=io.StringIO())
    narrow.print(trace_table(trace))
    lines = narrow.export_text().splitlines()
    assert max(len(line) for line in lines) <= 80
    shown = {w for line in lines for w in line.split()}
    for step in trace.steps:
        assert set(step.words.split()) <= shown, step.words
    assert "re-entered" in shown


def test_with_reentry_off_the_run_ends_blocked(beer, house):
    trace = shut_in_front(beer, house, reenter=False)
    assert trace.stop == "blocked" and trace.outcome.task == "derailed"
    assert trace.stop_message.endswith("the robot is in bedroom but the controller believes it is in kitchen")
    assert trace.reentries == [] and trace.steps[-1].reentry is None


def test_symbolic_and_explicit_controllers_reenter_the_same_way(beer, house):
    spec, symbolic, explicit, _ = beer
    # the explicit machine holds only the goals its counter reaches, so both run under the counter
    runs = [shut_in_front(beer, house, which, goal_order="counter") for which in (1, 2)]
    seen = [[(s.location, s.actions, s.sensors, s.goal, s.reentry and s.reentry.actual) for s in t.steps] for t in runs]
    assert seen[0] == seen[1] and runs[0].stop == runs[1].stop == "settled"
    # the re-entered state itself, asked of both directly
    blocked = next(s for s in runs[0].steps if s.reentry)
    values = {**runs[0].steps[blocked.index + 1].sensors, "location": "bedroom",
              **{v.name: False for v in spec.outputs if v.role == "action"}}
    ours, theirs = symbolic.reenter(values, 0), explicit.reenter(values, 0)
    assert dict(ours.values) == dict(theirs.values) and ours.goal == theirs.goal == 0
    with pytest.raises(SemplanError, match="out of range"):
        symbolic.reenter(values, len(spec.sys_liveness))


LOSING_SPEC = """map "{map}"
the robot starts in bedroom
initially bedroom_door is open
assume if bedroom_door is open then next bedroom_door is open
visit kitchen
"""
#: the door opens before the first reading and shuts while the robot is on its way to the kitchen
LOSING_SCENARIO = "events:\n  - when: {at_step: 0}\n    open: bedroom_door\n  - when: {at_time: 1.5}\n    close: bedroom_door\n"


def test_a_losing_actual_state_stops_blocked_saying_the_controller_cannot_continue(tmp_path, house, roadmap):
    """No action opens the door and nothing says it opens again: in the bedroom behind it, every state is losing."""
    (tmp_path / "door.spec").write_text(LOSING_SPEC.format(map=ROOT / "maps" / "house.yaml"))
    spec = compile_file(str(tmp_path / "door.spec"))
    symbolic = synthesize(spec, counterstrategy=False).strategy
    for strategy in (symbolic, extract_explicit(symbolic)):
        trace = simulate(strategy, house, roadmap, parse_scenario(LOSING_SCENARIO, "door.yaml"))
        assert trace.stop == "blocked" and trace.outcome.task == "derailed"
        assert "the controller cannot continue from where the robot is" in trace.stop_message
        assert "robot in bedroom" in trace.stop_message and "bedroom_door_open=False" in trace.stop_message
        last = trace.steps[-1].reentry
        assert (last.believed, last.actual, last.state) == ("kitchen", "bedroom", None)
        assert trace.reentries == []
        values = {"location": "bedroom", "bedroom_door_open": False, "bathroom_door_open": True}
        assert strategy.reenter(values, 0) is None


def test_the_cli_reenters_by_default_records_the_reentry_and_replays_it(tmp_path):
    cli = CliRunner()
    record = tmp_path / "run.mcap"
    done = cli.invoke(main, ["simulate", BEER, "--scenario", SHUT_IN_FRONT, "--samples", "1000", "--json",
                             "--record", str(record), "--render", str(tmp_path / "run.svg")])
    assert done.exit_code == 0, done.output
    steps = json.loads(done.output)["trace"]["steps"]
    [reentry] = [s["reentry"] for s in steps if s["reentry"]]
    assert reentry["believed"] == "kitchen" and reentry["actual"] == "bedroom" and reentry["state"] is not None
    assert "re-entered in bedroom" in (tmp_path / "run.svg").read_text()
    replayed = cli.invoke(main, ["replay", str(record), "--json"])
    assert replayed.exit_code == 0, replayed.output
    assert json.loads(replayed.output)["trace"]["steps"] == steps
    drawn = cli.invoke(main, ["replay", str(record), "--render", str(tmp_path / "again.svg")])
    assert drawn.exit_code == 0 and "re-entered in bedroom" in (tmp_path / "again.svg").read_text()
    wide = Console(width=160, record=True, file=io.StringIO())
    wide.print(trace_table(read_recording(str(record))[0]))
    assert "re-entered in bedroom" in wide.export_text()
    strict = cli.invoke(main, ["simulate", BEER, "--scenario", SHUT_IN_FRONT, "--samples", "1000", "--no-reenter"])
    assert strict.exit_code == 1 and "blocked" in strict.output


def test_a_campaign_succeeds_more_often_with_reentry_and_counts_the_reentries(house):
    """The household fault model closes the bedroom door at random moments, also in front of the robot."""
    spec = compile_file(BEER)
    controller, faults = campaign_controller(spec), load_faults(str(ROOT / "scenarios" / "faults-household.yaml"))
    jobs = [prepare(spec, controller, house, faults, seed=3, steps=60, sync="on-completion", samples=600, reenter=reenter)
            for reenter in (True, False)]
    assert jobs[0].key != jobs[1].key  # --resume does not mix the two
    chunk = runner.plan_chunks(16, 16)[0]
    runner._CONTEXTS.clear()
    on, off = (summarize(runner.run_chunk(job, chunk).records) for job in jobs)
    runner._CONTEXTS.clear()
    assert off.stops.get("blocked", 0) >= 2 and "blocked" not in on.stops
    assert on.rate > off.rate
    assert on.runs_reentered == off.stops["blocked"] and on.reentries >= on.runs_reentered
    assert off.runs_reentered == off.reentries == 0
    assert f"{on.runs_reentered} runs carried on after a failed move" in headline(on)
    assert on.to_json([])["runs_reentered"] == on.runs_reentered


def test_a_controller_cut_to_the_inputs_of_a_run_with_a_reentry_can_still_reenter(tmp_path):
    """`synth --inputs-from` follows the whole run, the re-entry and what comes after it included."""
    cli = CliRunner()
    controller = str(tmp_path / "cut.json")
    made = cli.invoke(main, ["synth", BEER, "--inputs-from", SHUT_IN_FRONT, "-o", controller])
    assert made.exit_code == 0, made.output
    ran = cli.invoke(main, ["simulate", BEER, "--controller", controller, "--no-verify", "--scenario", SHUT_IN_FRONT, "--json"])
    trace = json.loads(ran.stdout)["trace"]
    assert ran.exit_code == 0 and trace["outcome"]["task"] == "done" and any(s["reentry"] for s in trace["steps"])


def test_a_controller_file_re_enters_as_the_strategy_it_was_written_from(beer, house, tmp_path):
    """A .ctrl file carries the winning region: `simulate --controller c.ctrl` re-enters like the solver's strategy."""
    controller = tmp_path / "beer.ctrl"
    written = CliRunner().invoke(main, ["synth", BEER, "-o", str(controller)])
    assert written.exit_code == 0, written.output
    result = CliRunner().invoke(main, ["simulate", BEER, "--scenario", SHUT_IN_FRONT, "--controller", str(controller),
                                       "--samples", "1000", "--json"])
    assert result.exit_code == 0, result.output
    from_file = json.loads(result.output)["trace"]
    direct = shut_in_front(beer, house, 1)
    assert [s["reentry"]["actual"] for s in from_file["steps"] if s["reentry"]] == ["bedroom"]
    assert [(s["location"], s["actions"]) for s in from_file["steps"]] == [(s.location, s.actions) for s in direct.steps]


def test_a_campaign_worker_re_enters_with_the_shipped_controller(house):
    """The workers step the shipped .ctrl through their remembered answers; those answer re-entries too."""
    spec = compile_file(BEER)
    shipped = campaign_controller(spec)
    strategy = shipped.load(spec)
    roadmap = Roadmap.build(house, samples=1000, k=12, seed=0)
    trace = simulate(strategy, house, roadmap, load_scenario(SHUT_IN_FRONT))
    assert trace.stop == "settled" and [r.actual for r in trace.reentries] == ["bedroom"]
