"""Which goal next (semplan.synthesis.scheduler): urgent goals first, no idling, the cheapest order, never a goal starved.

The scheduler only chooses among winning moves, so the runs below check what a
user sees (what the robot does, and when) and that every goal is still served
over and over whatever the environment does within its assumptions.
"""

from __future__ import annotations

import itertools
import random
from pathlib import Path

import pytest

from semplan.execution import load_scenario, simulate
from semplan.spec import compile_file
from semplan.synthesis.scheduler import GoalScheduler
from semplan.synthesis.solver import synthesize
from solved_tasks import solved_task

ROOT = Path(__file__).resolve().parents[1]


def prepared(name: str):
    return solved_task(ROOT / "specs" / name)


@pytest.fixture(scope="module")
def guard():
    return prepared("guard.spec")


@pytest.fixture(scope="module")
def busy():
    return prepared("patrol-busy.spec")


def run(setup, scenario: str, steps: int, goal_order: str = "shortest"):
    spec, strategy, floorplan, roadmap = setup
    strategy.forget_states()
    return simulate(strategy, floorplan, roadmap, load_scenario(str(ROOT / "scenarios" / scenario)), max_steps=steps,
                    goal_order=goal_order)


def closed_at(trace) -> list[int]:
    return [s.index for s in trace.steps for o in s.outcomes if o.verb == "close" and o.success and not o.no_effect]


def test_an_open_door_next_to_the_robot_is_closed_first(guard):
    """The door is open at the start, the robot next to it: it closes it before its round."""
    trace = run(guard, "guard-door-opened.yaml", 6)
    assert closed_at(trace)[0] == 1, [s.words for s in trace.steps]
    # the goal counter alone does the round first (the door goal is listed last)
    assert closed_at(run(guard, "guard-door-opened.yaml", 6, "counter"))[0] > 2


def test_a_door_opened_during_the_round_is_closed_at_once(guard):
    """Opened again at step 12 while the robot is in the hallway: the next step goes back and closes it."""
    trace = run(guard, "guard-door-opened.yaml", 18)
    opened = 12
    later = [i for i in closed_at(trace) if i > opened]
    assert later and later[0] <= opened + 2, [s.words for s in trace.steps]


def test_the_robot_moves_on_instead_of_waiting_for_the_bathroom(busy):
    """The bathroom is occupied from step 1 to 30: kitchen and bedroom are patrolled meanwhile, then it waits
    next to the bathroom and the trace names the assumption it waits for."""
    trace = run(busy, "patrol-bathroom-busy.yaml", 36)
    entered = [s.location for s in trace.steps[1:30]]
    assert "kitchen" in entered and "bedroom" in entered
    waiting = [s for s in trace.steps if s.waiting_for is not None]
    assert waiting and all("bathroom_occupied" in s.waiting_for["text"] for s in waiting)
    assert all("patrol-busy.spec:14:1" in s.waiting_for["origin"] for s in waiting)
    # it waits where the bathroom is one step away, and goes in once it is free
    assert {s.location for s in waiting[2:]} == {"living_room"}
    assert "bathroom" in [s.location for s in trace.steps[30:]]
    assert "waiting for 'assume infinitely often not bathroom_occupied'" in waiting[-1].words


def fair_inputs(strategy, state, rng: random.Random):
    """Next inputs the environment's safety allows: at random, or (every other step, at random) ones the strategy
    need not wait on, so the environment keeps its liveness assumptions (with probability one) and nothing more."""
    if rng.random() < 0.5:
        return strategy.expected_inputs(state, {v.name: state.values[v.name] for v in strategy.spec.inputs})
    allowed = strategy.allowed_inputs(strategy._encode(state.values))
    options = list(itertools.islice(strategy.bdd.pick_iter(allowed, care_vars=set(strategy.game.inputs_next)), 64))
    assert options
    return strategy.encoding.decode({k[:-1]: v for k, v in rng.choice(options).items()})


class NamesTravel:
    """A travel model for tests: a move costs the length of the target's name; the pose is the region."""

    pose = None

    def start(self):
        return (0.0, 0.0)

    def step(self, pose, before, after):
        if before.get("location") == after.get("location"):
            return 0.0, pose
        return 1.0 + len(str(after.get("location"))), pose


@pytest.mark.parametrize("spec_name", ["patrol-busy.spec", "guard.spec", "clean.spec", "office-delivery.spec"])
@pytest.mark.parametrize("metric", [False, True])
def test_every_goal_is_still_served_over_and_over(spec_name, metric):
    """Under a random environment that keeps its assumptions, the scheduled strategy meets every goal again and again."""
    spec = compile_file(str(ROOT / "specs" / spec_name))
    strategy = synthesize(spec, counterstrategy=False).strategy
    rng = random.Random(7)
    scheduler = GoalScheduler(strategy, NamesTravel() if metric else None)
    bdd, game = strategy.bdd, strategy.game
    start = bdd.pick(bdd.exist(set(game.outputs), strategy.initial_states), care_vars=set(game.inputs))
    state = scheduler.initial(strategy.encoding.decode(start))
    assert state is not None
    met_at: dict[int, list[int]] = {k: [] for k in range(len(strategy.goals))}
    for step in range(1, 241):
        nxt = fair_inputs(strategy, state, rng)
        following = scheduler.successor(state, nxt)
        assert following is not None, f"no move at step {step}"
        for k in strategy.goals_met(state, following):
            met_at[k].append(step)
        state = following
    assert len(scheduler.round_ends) >= 4, scheduler.round_ends
    for k, steps in met_at.items():
        assert steps and steps[-1] > 160, (k, spec.sys_liveness[k].text, steps[-5:])


def test_look_aheads_kept_stay_within_the_cap_and_a_run_with_fewer_chooses_the_same(busy, monkeypatch):
    """Look-aheads are dropped least recently asked first (a 225-room building's run asks thousands, 30 KB each);
    one dropped is played out again when asked, so the run with two kept is the run with the default cap."""
    import semplan.runtime.loop as loop
    import semplan.synthesis.scheduler as scheduler

    made: list[GoalScheduler] = []

    class Kept(GoalScheduler):
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            made.append(self)

    monkeypatch.setattr(loop, "GoalScheduler", Kept)
    steps = lambda trace: [(s.location, s.actions, s.goal, s.words) for s in trace.steps]  # noqa: E731
    default = steps(run(busy, "patrol-bathroom-busy.yaml", 36))
    assert 2 < len(made[-1]._legs) <= scheduler.LEG_CACHE
    monkeypatch.setattr(scheduler, "LEG_CACHE", 2)
    assert steps(run(busy, "patrol-bathroom-busy.yaml", 36)) == default
    assert len(made[-1]._legs) == 2


READY_SPEC = """map "{map}"
sensor requested, kitchen_ready
the robot starts in corridor
assume infinitely often kitchen_ready
infinitely often (not requested or (in kitchen and kitchen_ready))
"""
READY_SCENARIO = "sensors: {requested: true, kitchen_ready: false}\nevents:\n  - when: {at_step: 12}\n    set: {kitchen_ready: true}\n"


def test_while_only_waiting_is_left_the_robot_waits_where_the_goal_is(tmp_path):
    """Needed: the kitchen, once the world has made it ready. One GR(1) step does both from the corridor too, but
    the robot drives to the kitchen while it waits, not after."""
    (tmp_path / "ready.spec").write_text(READY_SPEC.format(map=ROOT / "maps" / "flat.yaml"))
    (tmp_path / "ready.yaml").write_text(READY_SCENARIO)
    setup = solved_task(tmp_path / "ready.spec")
    trace = run(setup, str(tmp_path / "ready.yaml"), 14)
    assert [s.location for s in trace.steps[1:12]] == ["kitchen"] * 11, [s.words for s in trace.steps]
    assert all(s.waiting_for is not None for s in trace.steps[1:12])
    counter = run(setup, str(tmp_path / "ready.yaml"), 14, "counter")
    assert counter.steps[5].location == "corridor"  # the counter strategy waits where it stands
