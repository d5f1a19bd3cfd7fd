"""Properties of every run, whatever the scenario does: time goes forward, the robot never passes
through furniture, walls or a closed door, and the trace agrees with the world."""

from __future__ import annotations


import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString

from semplan.execution import parse_scenario, simulate
from semplan.motion.roadmap import Roadmap
from test_execution_support import RuleStrategy, beer_rule, beer_spec, beer_start



@pytest.fixture(scope="module")
def roadmap(house):
    return Roadmap.build(house, samples=600, k=12, seed=2)


TRIGGERS = st.one_of(
    st.builds(lambda t: f"{{at_time: {t}}}", st.integers(0, 60)),
    st.builds(lambda k: f"{{at_step: {k}}}", st.integers(0, 15)),
    st.sampled_from(["{after_passing: bedroom_door}", "{robot_enters: kitchen}", "{robot_leaves: fridge}", "{robot_enters: bedroom}"]),
)
EFFECTS = st.sampled_from([
    "close: bedroom_door", "open: bedroom_door", "close: fridge_door", "move_person: kitchen", "move_object: {beer: kitchen}",
])


@st.composite
def scenarios(draw):
    events = draw(st.lists(st.tuples(TRIGGERS, EFFECTS), max_size=4))
    lines = ["events:"] + [f"  - when: {t}\n    {e}" for t, e in events] if events else []
    if draw(st.booleans()):
        lines += ["faults:", f"  - {{grab: beer, probability: {draw(st.sampled_from([0.2, 0.5, 0.9]))}}}"]
    return "\n".join(lines) + "\n"


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(text=scenarios(), seed=st.integers(0, 3))
def test_every_run_is_physically_sound(house, roadmap, text, seed):
    trace = simulate(
        RuleStrategy(beer_spec(house.region_names), beer_start(), beer_rule), house, roadmap,
        parse_scenario(text, "random.yaml"), seed=seed, max_steps=40,
    )
    assert trace.stop in ("settled", "max-steps", "blocked", "assumption-violated")
    obstacles = shapely.union_all([o.polygon for o in house.obstacles])
    changes = sorted(trace.openings)
    for step in trace.steps:
        assert step.times == sorted(step.times) and step.start_time <= step.end_time
        assert all(house.abstraction(x, y) is not None for x, y in step.path)
        if step.moved:
            # polygonal grown obstacles let corners come a few millimetres closer than the radius
            assert LineString(step.path).distance(obstacles) >= house.robot.radius - 5e-3
        # no segment crosses a door while it is closed
        for (a, ta), (b, tb) in zip(zip(step.path, step.times), zip(step.path[1:], step.times[1:])):
            segment = LineString([a, b])
            for door in house.doors:
                if door.opening.intersects(segment):
                    assert _open_at(trace, door.name, tb, changes), f"crossed closed {door.name} at t={tb}"
    assert trace.final_world["region"] == house.abstraction(*trace.final_world["pose"])


def _open_at(trace, name: str, t: float, changes) -> bool:
    state = trace.initial_world["open"][name]
    for when, changed, is_open in changes:
        if changed == name and when < t:
            state = is_open
    return state
