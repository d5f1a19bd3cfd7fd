"""The worked example end to end: specs/beer.spec compiled, synthesized and run on maps/house.yaml
under the three shipped scenarios (scenarios/beer-*.yaml)."""

from __future__ import annotations

from pathlib import Path

import pytest

from semplan.execution import load_scenario, simulate
from semplan.motion.roadmap import Roadmap
from semplan.spec import compile_file
from semplan.synthesis.solver import synthesize
from semplan.world.loader import load_floorplan

ROOT = Path(__file__).resolve().parents[1]
ERRAND = ["open bedroom_door", "go to kitchen", "go to fridge", "open fridge_door", "grab beer", "go to kitchen", "go to bedroom"]


@pytest.fixture(scope="module")
def setup():
    spec = compile_file(str(ROOT / "specs" / "beer.spec"))
    result = synthesize(spec, counterstrategy=False)
    assert result.realizable, "specs/beer.spec must be realizable"
    floorplan = load_floorplan(spec.metadata["map"])
    return result.strategy, floorplan, Roadmap.build(floorplan, samples=1000, k=12, seed=0)


def run(setup, scenario: str, seed: int = 0):
    strategy, floorplan, roadmap = setup
    return simulate(strategy, floorplan, roadmap, load_scenario(str(ROOT / "scenarios" / scenario)), seed=seed)


def effective(trace) -> list[str]:
    """What the robot did that changed something, in order (waiting and no-op actions left out)."""
    return [o.words for s in trace.steps for o in s.outcomes if o.success and not o.no_effect and o.verb != "stay"]


def ends_home_with_beer(trace) -> bool:
    return trace.stop == "settled" and trace.final_world["region"] == "bedroom" and trace.final_world["objects"]["beer"] == "robot"


def test_a_beer_task_in_order(setup):
    trace = run(setup, "beer-basic.yaml")
    assert effective(trace) == ERRAND
    assert ends_home_with_beer(trace)
    assert trace.steps[-1].sensors["has_beer"] is True


def test_b_door_closed_behind_the_robot_is_opened_again(setup):
    trace = run(setup, "beer-door-closed.yaml")
    done = effective(trace)
    assert done == ERRAND[:6] + ["open bedroom_door", "go to bedroom"]
    closed = next(s.index for s in trace.steps if any("closes bedroom_door" in e for e in s.events))
    assert trace.steps[closed].words == "go to kitchen"
    assert ends_home_with_beer(trace)


def test_c_first_grab_fails_then_succeeds(setup):
    trace = run(setup, "beer-grab-fails.yaml")
    grabs = [(s.index, o.success) for s in trace.steps for o in s.outcomes if o.verb == "grab"]
    assert [ok for _, ok in grabs] == [False, True]
    failed_at, retried_at = grabs[0][0], grabs[1][0]
    # the controller learns of the slip through has_beer, which stayed false, and grabs again
    assert all(trace.steps[i].sensors["has_beer"] is False for i in range(failed_at, retried_at + 1))
    assert effective(trace) == ERRAND
    assert ends_home_with_beer(trace)


def test_same_seed_same_run(setup):
    assert run(setup, "beer-door-closed.yaml", seed=7).to_json() == run(setup, "beer-door-closed.yaml", seed=7).to_json()


def test_periodic_sampling_breaks_the_beer_run(setup):
    """Consulted every second, the controller takes an unfinished move for an arrival and asks to open
    the fridge from afar; the open cannot happen, and the run names the assumption that broke."""
    strategy, floorplan, roadmap = setup
    trace = simulate(strategy, floorplan, roadmap, sync="periodic")
    assert trace.stop == "assumption-violated"
    assert [v["text"] for v in trace.violated] == ["after the robot opens each container, it is open [fridge_door]"]


def test_conditional_goals_count_when_they_were_carried_out_not_when_their_condition_was_false(setup):
    """GR(1) holds "when C, grab beer" while C is false (from step 0); the run says when the grab was done."""
    from rich.console import Console

    from semplan.render.table import print_outcome
    from semplan.runtime.record import trace_from_json

    trace = run(setup, "beer-basic.yaml")
    go, grab, home = trace.outcome.goals
    grabbed = next(s.index for s in trace.steps if any(o.words == "grab beer" and o.success for o in s.outcomes))
    assert grab.first_step == 0 and grab.met == 1 and grab.first_met_step == grabbed
    assert go.met == 1 and go.first_met_step > 0 and home.met is None
    console = Console(width=200, record=True)
    print_outcome(console, trace)
    text = console.export_text()
    assert f"carried out 1 time when its condition held, first at step {grabbed}" in text
    again = trace_from_json(trace.to_json()).outcome.goals[1]
    assert (again.met, again.first_met_step) == (1, grabbed)
