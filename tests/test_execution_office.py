"""The larger floorplan: specs/office-delivery.spec (rules quantified over 15 doors and 3 containers)
synthesized and simulated on maps/office.yaml, undisturbed and with doors closed by a person."""

from __future__ import annotations

from pathlib import Path

import pytest

from semplan.execution import load_scenario, simulate
from semplan.motion.roadmap import Roadmap
from semplan.spec import compile_file
from semplan.synthesis.solver import synthesize
from semplan.world.loader import load_floorplan

ROOT = Path(__file__).resolve().parents[1]
ROUNDS = {"meeting_room", "office_1", "office_8", "office_11"}


@pytest.fixture(scope="module")
def office():
    spec = compile_file(str(ROOT / "specs" / "office-delivery.spec"))
    result = synthesize(spec, counterstrategy=False)
    assert result.realizable
    floorplan = load_floorplan(spec.metadata["map"])
    return spec, result.strategy, floorplan, Roadmap.build(floorplan, samples=1500, k=12, seed=0)


def test_the_office_floor_is_large_and_its_rules_quantify_over_it(office):
    spec, _, floorplan, _ = office
    rooms = [r for r in floorplan.regions if r.kind == "room"]
    assert len(rooms) >= 20 and len(floorplan.doors) == 15 and len(floorplan.containers) == 3
    after = [c.text for c in spec.env_safety if c.text.startswith("after the robot opens each door")]
    # one clause per door the robot may need; the server room is avoided, so its door is left out
    assert len(after) == 14
    assert {v["name"] for v in spec.metadata["left_out"]} == {"server_room_door_open", "fridge_open"}


@pytest.mark.parametrize("scenario", [None, "office-door-closed.yaml"])
def test_the_parcel_reaches_the_out_tray_and_the_rounds_are_made(office, scenario):
    _, strategy, floorplan, roadmap = office
    loaded = load_scenario(str(ROOT / "scenarios" / scenario)) if scenario else None
    trace = simulate(strategy, floorplan, roadmap, loaded, max_steps=30)
    assert trace.stop == "max-steps", trace.stop_message
    assert trace.final_world["objects"]["parcel"] == "out_tray"
    visited = {s.actual_region for s in trace.steps}
    assert ROUNDS <= visited and "server_room" not in visited
    if scenario:
        assert any("closes mail_room_door" in e for s in trace.steps for e in s.events)
