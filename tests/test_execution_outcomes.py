"""The run monitor's verdict on a trace: done, not-done, waiting or derailed, and why, per goal (issue 20, item 4).

The traces are built by hand, so the verdicts do not depend on what a
synthesized strategy chooses; the last tests run the simulator on specs where
every strategy must wait, or cannot be in time.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from semplan.campaign.evaluate import evaluate_run
from semplan.errors import SourceSpan
from semplan.logic.expr import And, Compare, Implies, Not, Var
from semplan.logic.gr1 import Clause, EnumDomain, GR1Spec, Variable
from semplan.runtime.monitor import check_trace
from semplan.runtime.trace import Outcome, StepRecord, Trace

ROOT = Path(__file__).resolve().parents[1]

CLEAN = Clause(Implies(Var("kitchen_dirty"), And((Compare("location", "==", "kitchen"), Var("clean_kitchen")))),
               SourceSpan("t.spec", 9, 1), "when kitchen_dirty, clean kitchen")
VISIT = Clause(Compare("location", "==", "corridor"), SourceSpan("t.spec", 10, 1), "visit corridor")
AWAY = Clause(Var("person_away"), SourceSpan("t.spec", 6, 1), "assume infinitely often person_away")
#: false whenever the kitchen is dirty, so false throughout a loop the dirty kitchen is owed in
QUIET = Clause(Not(Var("kitchen_dirty")), SourceSpan("t.spec", 7, 1), "assume infinitely often not kitchen_dirty")
SPEC = GR1Spec(
    (
        Variable("location", "sys", EnumDomain(("corridor", "kitchen", "living_room")), "location"),
        Variable("kitchen_dirty", "env", role="sensor"),
        Variable("person_away", "env", role="sensor"),
        Variable("clean_kitchen", "sys", role="action", verb="clean", target="kitchen"),
    ),
    env_liveness=(AWAY,),
    sys_liveness=(CLEAN,),
    name="t",
)


def step(index: int, where: str, dirty: bool = False, away: bool = True, clean: bool = False,
         moved: bool = False, blocked: bool = False) -> StepRecord:
    outcomes = [Outcome(not blocked, f"go to {where}", "door closed" if blocked else "", verb="move", target=where)] \
        if moved else []
    if clean:
        outcomes.append(Outcome(True, "clean kitchen", verb="clean", target="kitchen"))
    outcomes = outcomes or [Outcome(True, f"stay in {where}", verb="stay")]
    return StepRecord(
        index=index, start_time=float(index), end_time=index + 1.0, controller_state=index, goal=0, location=where,
        actual_region=where, actions=["clean kitchen"] if clean else [],
        sensors={"kitchen_dirty": dirty, "person_away": away}, words="", outcomes=outcomes,
        path=[(0.0, 0.0), (1.0, 0.0)] if moved else [(0.0, 0.0)], times=[float(index), index + 1.0][: 2 if moved else 1],
        regions_crossed=[where] if moved else [], crossed_at=[1] if moved else [],
    )


def trace_of(steps: list[StepRecord], stop: str = "settled", loop_from: int | None = None, spec: GR1Spec = SPEC) -> Trace:
    trace = Trace("t", "", "none", 0, "on-completion", steps, stop, "")
    trace.loop_from = loop_from
    trace.outcome = check_trace(spec, trace)
    return trace


def test_a_goal_carried_out_while_its_condition_held_is_done():
    trace = trace_of([step(0, "corridor"), step(1, "corridor", dirty=True), step(2, "kitchen", dirty=True, moved=True),
                      step(3, "kitchen", dirty=True, clean=True), step(4, "kitchen")], loop_from=4)
    outcome = trace.outcome
    assert outcome.task == "done" and outcome.exit_code == 0
    assert outcome.goals[0].status == "carried-out" and outcome.goals[0].condition_step == 1
    assert outcome.done_at == (3, 3.0)
    assert outcome.message == "every goal was reached"


def test_a_goal_whose_condition_never_arose_is_not_needed_and_the_task_says_so():
    outcome = trace_of([step(0, "corridor"), step(1, "corridor")], loop_from=0).outcome
    assert outcome.task == "done" and outcome.exit_code == 0
    assert outcome.goals[0].status == "not-needed" and outcome.goals[0].met == 0
    assert "condition of every goal never arose" in outcome.message
    assert outcome.to_json()["goals"][0]["status"] == "not-needed"


def test_a_run_that_settles_while_the_condition_holds_and_the_goal_was_never_done_is_not_done():
    """The world kept every assumption in the loop the run settled in: the controller, not the world, failed."""
    outcome = trace_of([step(0, "corridor"), step(1, "corridor", dirty=True), step(2, "corridor", dirty=True),
                        step(3, "corridor", dirty=True)], loop_from=2).outcome
    assert outcome.task == "not-done" and outcome.exit_code == 1
    assert outcome.goals[0].status == "owed" and outcome.goals[0].owed_from == 1
    assert "'when kitchen_dirty, clean kitchen' (t.spec:9:1) never carried out" in outcome.message
    assert "its condition held from step 1" in outcome.message


def test_a_run_stuck_on_an_assumption_the_world_stopped_keeping_is_waiting_and_names_it():
    """The person was away at step 0, then never again: false throughout the loop, so never again."""
    outcome = trace_of([step(0, "corridor"), step(1, "corridor", dirty=True, away=False),
                        step(2, "corridor", dirty=True, away=False)], loop_from=1).outcome
    assert outcome.task == "waiting" and outcome.exit_code == 1
    assert [w.clause.text for w in outcome.waiting_for] == ["assume infinitely often person_away"]
    assert "waiting for 'assume infinitely often person_away' (t.spec:6:1)" in outcome.message
    assert "has not made true since step 1" in outcome.message and "settled into a loop of idling from step 1" in outcome.message


def test_of_several_assumptions_never_kept_the_one_the_controller_says_it_waits_for_is_named():
    spec = GR1Spec(SPEC.variables, env_liveness=(AWAY, QUIET), sys_liveness=(CLEAN,), name="t")
    steps = [step(0, "corridor"), step(1, "corridor", dirty=True, away=False), step(2, "corridor", dirty=True, away=False)]
    both = trace_of(steps, loop_from=1, spec=spec).outcome
    assert both.task == "waiting" and [w.clause.text for w in both.waiting_for] == [AWAY.text, QUIET.text]
    steps[-1].waiting_for = {"text": QUIET.text, "origin": str(QUIET.origin)}  # what the strategy said (runtime)
    named = trace_of(steps, loop_from=1, spec=spec).outcome
    assert [w.clause.text for w in named.waiting_for] == [QUIET.text]
    assert "waiting for 'assume infinitely often not kitchen_dirty' (t.spec:7:1)" in named.message


def test_an_assumption_the_world_kept_before_the_goal_was_owed_is_not_what_a_cut_run_waits_for():
    """max-steps: an assumption counts as waited for when it did not hold since the goal was owed."""
    steps = [step(0, "corridor", away=False), step(1, "corridor", away=True), step(2, "corridor", dirty=True, away=False),
             step(3, "corridor", dirty=True, away=False)]
    waiting = trace_of(steps, "max-steps").outcome
    assert waiting.task == "waiting" and "since step 2" in waiting.message
    steps[3] = step(3, "corridor", dirty=True, away=True)
    assert trace_of(steps, "max-steps").outcome.task == "not-done"


def test_a_condition_that_ended_before_the_goal_was_carried_out_is_not_done():
    outcome = trace_of([step(0, "corridor"), step(1, "corridor", dirty=True), step(2, "corridor"),
                        step(3, "corridor")], loop_from=2).outcome
    assert outcome.task == "not-done" and outcome.goals[0].status == "owed"


def test_an_unconditional_goal_done_before_but_not_in_the_idle_loop_is_not_served():
    spec = GR1Spec(SPEC.variables, env_liveness=(AWAY,), sys_liveness=(VISIT,), name="t")
    steps = [step(0, "corridor"), step(1, "kitchen", moved=True, away=False), step(2, "kitchen", away=False),
             step(3, "kitchen", away=False)]
    outcome = trace_of(steps, loop_from=2, spec=spec).outcome
    assert outcome.goals[0].status == "not-served-in-loop" and outcome.goals[0].owed_from == 1
    assert outcome.task == "waiting" and "does not hold in the idle loop the run settled in (from step 2)" in outcome.message
    # the same run cut by --steps is done: each goal was reached, and nothing says the robot would not go on
    assert trace_of(steps, "max-steps", spec=spec).outcome.task == "done"


def test_a_run_blocked_after_the_task_was_done_is_done_but_exits_1_and_a_campaign_counts_it_a_success():
    """Carried over: runs blocked after the task was done counted as failures in campaigns."""
    steps = [step(0, "corridor", dirty=True), step(1, "kitchen", dirty=True, moved=True),
             step(2, "kitchen", dirty=True, clean=True), step(3, "corridor", moved=True, blocked=True)]
    trace = trace_of(steps, "blocked")
    outcome = trace.outcome
    assert outcome.task == "done" and outcome.stopped_early and outcome.exit_code == 1
    assert outcome.message == "every goal was reached, before the run stopped (blocked)"
    verdict = evaluate_run(SPEC, trace)
    assert verdict.success and not verdict.excused and verdict.task_time == 2.0
    # blocked before the goal was carried out: derailed, a failure
    before = trace_of(steps[:1] + [step(1, "kitchen", dirty=True, moved=True, blocked=True)], "blocked")
    assert before.outcome.task == "derailed" and not evaluate_run(SPEC, before).success


@pytest.mark.parametrize("stop", ["assumption-violated", "guarantee-violated"])
def test_a_run_that_broke_the_contract_is_derailed_even_after_the_task(stop):
    steps = [step(0, "corridor", dirty=True), step(1, "kitchen", dirty=True, moved=True),
             step(2, "kitchen", dirty=True, clean=True)]
    assert trace_of(steps, stop).outcome.task == "derailed"


def test_the_verdict_survives_the_trace_json_round_trip():
    from semplan.runtime.record import trace_from_json

    trace = trace_of([step(0, "corridor"), step(1, "corridor", dirty=True, away=False),
                      step(2, "corridor", dirty=True, away=False)], loop_from=1)
    again = trace_from_json(trace.to_json())
    assert again.loop_from == 1 and again.outcome.to_json() == trace.outcome.to_json()
    assert check_trace(SPEC, again).to_json() == trace.outcome.to_json()


# -- runs in the simulated flat, where every strategy must wait, or cannot be in time ---------------------------------

FLAT = ROOT / "maps" / "flat.yaml"
NEVER_READY = f"""\
map "{FLAT}"

sensor requested, kitchen_ready
initially not requested

assume infinitely often kitchen_ready
when requested, in kitchen and kitchen_ready
"""
ASKED_ONCE = "name: asked once\nevents:\n  - when: {at_step: 1}\n    set: {requested: true}\n"
TO_THE_HALLWAY = f"""\
map "{FLAT}"

sensor requested
initially not requested

when requested, go to hallway
"""
WITHDRAWN = ("name: asked and withdrawn\nevents:\n  - when: {at_step: 1}\n    set: {requested: true}\n"
             "  - when: {at_step: 2}\n    set: {requested: false}\n")


def simulate_cli(tmp_path, spec_text: str, scenario_text: str, *extra: str):
    from click.testing import CliRunner

    from semplan.cli import main

    spec, scenario = tmp_path / "task.spec", tmp_path / "world.yaml"
    spec.write_text(spec_text)
    scenario.write_text(scenario_text)
    return CliRunner().invoke(main, ["simulate", str(spec), "--scenario", str(scenario), "--samples", "400", *extra])


def test_a_request_the_world_never_lets_the_robot_serve_is_waiting_and_exits_1(tmp_path):
    """No strategy can make kitchen_ready true: the run waits, and says for which assumption, with its line."""
    import json

    result = simulate_cli(tmp_path, NEVER_READY, ASKED_ONCE, "--json")
    assert result.exit_code == 1, result.output
    data = json.loads(result.stdout)
    outcome = data["trace"]["outcome"]
    assert not data["ok"] and data["trace"]["stop"] == "settled" and outcome["task"] == "waiting"
    assert [w["text"] for w in outcome["waiting_for"]] == ["assume infinitely often kitchen_ready"]
    assert outcome["waiting_for"][0]["origin"].endswith("task.spec:6:1")
    assert outcome["goals"][0]["status"] == "owed" and outcome["goals"][0]["condition_step"] is not None
    table = simulate_cli(tmp_path, NEVER_READY, ASKED_ONCE)
    words = " ".join(table.output.split())
    assert table.exit_code == 1 and "task waiting: goal 'when requested, in kitchen and kitchen_ready'" in words
    assert "never carried out, though its condition held from step" in words
    assert "task done" not in words


def test_a_request_withdrawn_before_the_robot_could_get_there_is_not_done(tmp_path):
    """The hallway is two rooms away; the request lasts one step: whatever the strategy, it was never carried out."""
    result = simulate_cli(tmp_path, TO_THE_HALLWAY, WITHDRAWN)
    words = " ".join(result.output.split())
    assert result.exit_code == 1, result.output
    assert "task not-done: goal 'when requested, go to hallway'" in words and "never carried out" in words


def test_a_request_that_never_came_is_done_and_says_the_goal_was_not_needed(tmp_path):
    result = simulate_cli(tmp_path, TO_THE_HALLWAY, "name: quiet\n")
    words = " ".join(result.output.split())
    assert result.exit_code == 0, result.output
    assert "its condition never arose, so it was never needed" in words
    assert "task done: no goal was needed: the condition of every goal never arose" in words


LIVING_ROOM_DIRTY = """\
name: the living room is dirty and the person never leaves it
person: living_room
sensors: {kitchen_dirty: false, bathroom_dirty: false, living_room_dirty: false}
events:
  - when: {at_step: 1}
    set: {living_room_dirty: true}
  - when: {at_step: 2}
    set: {kitchen_dirty: true}
"""


def test_the_shipped_cleaning_task_waits_for_the_person_to_leave_the_room_it_may_not_clean(tmp_path):
    """specs/clean.spec forbids cleaning the living room while the person is in it, and the person never leaves:
    whatever else the robot does, that goal is owed and the run waits for the assumption, which it names."""
    import json

    from click.testing import CliRunner

    from semplan.cli import main

    scenario = tmp_path / "stays.yaml"
    scenario.write_text(LIVING_ROOM_DIRTY)
    result = CliRunner().invoke(main, ["simulate", str(ROOT / "specs" / "clean.spec"), "--scenario", str(scenario),
                                       "--steps", "20", "--samples", "800", "--json"])
    assert result.exit_code == 1, result.output
    outcome = json.loads(result.stdout)["trace"]["outcome"]
    assert outcome["task"] == "waiting"
    living_room = next(g for g in outcome["goals"] if g["text"] == "when living_room_dirty, clean living_room")
    assert living_room["status"] == "owed" and living_room["met"] == 0
    assert [(w["text"], w["origin"].rsplit("/", 1)[-1]) for w in outcome["waiting_for"]] == [
        ("assume infinitely often not person_in_living_room", "clean.spec:14:1")]
