"""A spec that puts an object somewhere, and starts elsewhere than the map: compiled, synthesized, simulated."""

from __future__ import annotations

from pathlib import Path

from semplan.execution import simulate
from semplan.spec import compile_text
from semplan.synthesis.solver import synthesize

ROOT = Path(__file__).resolve().parents[1]

#: the cup from the kitchen into the fridge, then back to the bedroom; the map starts the robot in the bedroom
TIDY = """\
map "../maps/house.yaml"
include "house-rules.spec"
action grab cup, put cup in fridge_door
sensor has_cup
the robot starts in kitchen
initially not has_cup
after the robot grabs cup, has_cup
assume if has_cup and not put cup in fridge_door then next has_cup
assume if not has_cup and not grab cup then next not has_cup
after the robot puts cup in fridge_door, cup is in fridge_door and not has_cup
assume if cup is in fridge_door then next cup is in fridge_door
never grab cup unless next to cup and cup is not in fridge_door
never put cup in fridge_door unless has_cup and next to fridge_door and fridge_door is open
infinitely often (cup is in fridge_door and in bedroom)
"""


def test_the_cup_is_put_in_the_fridge_by_a_robot_placed_at_the_specs_start(house, roadmap):
    spec = compile_text(TIDY, str(ROOT / "specs" / "tidy.spec"))
    result = synthesize(spec, counterstrategy=False)
    assert result.realizable
    trace = simulate(result.strategy, house, roadmap, max_steps=30)
    assert trace.initial_world["region"] == "kitchen"
    done = [o.words for s in trace.steps for o in s.outcomes if o.success and not o.no_effect and o.verb != "stay"]
    assert "put cup in fridge_door" in done and done.index("grab cup") < done.index("put cup in fridge_door")
    assert trace.final_world["objects"]["cup"] == "fridge_door"
    placed = [s.sensors["cup_in_fridge_door"] for s in trace.steps]
    assert not placed[0] and placed[-1]
    assert trace.final_world["region"] == "bedroom"
