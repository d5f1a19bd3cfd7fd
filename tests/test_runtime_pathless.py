"""A robot that reports no path (issue 21 item 10): a minimal adapter answers an action with an empty ``path``
and may publish no pose while a step lasts; the step then ends where the robot's pose says it is."""

from __future__ import annotations

from pathlib import Path

import pytest

from semplan.execution.sim import SimRobot
from semplan.motion.roadmap import Roadmap
from semplan.runtime.loop import Runtime
from semplan.runtime.robot import Observation
from semplan.world.loader import load_floorplan

ROOT = Path(__file__).resolve().parents[1]


class PathlessHouse(SimRobot):
    """The simulated house, reporting events but not one point of the robot's path."""

    def observe(self) -> Observation:
        return Observation(events=super().observe().events)


@pytest.fixture(scope="module")
def beer():
    from semplan.spec import compile_file
    from semplan.synthesis.solver import synthesize

    return synthesize(compile_file(str(ROOT / "specs" / "beer.spec")), counterstrategy=False).strategy


def _run(strategy, house_class):
    plan = load_floorplan(str(ROOT / "maps" / "house.yaml"))
    return Runtime(strategy, house_class(plan, Roadmap.build(plan, samples=800, k=12, seed=0))).run()


def test_a_run_on_a_robot_that_reports_no_path_ends_each_step_at_its_pose(beer):
    pathless, full = _run(beer, PathlessHouse), _run(beer, SimRobot)
    assert pathless.stop == full.stop == "settled"
    assert [s.actual_region for s in pathless.steps] == [s.actual_region for s in full.steps]
    assert [s.words for s in pathless.steps] == [s.words for s in full.steps]
    for step, reported in zip(pathless.steps, full.steps):
        assert step.path == [reported.path[-1]] and step.regions_crossed == []
