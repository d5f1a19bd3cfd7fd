"""The runtime applies the synchronisation policy itself on a robot that moves in wall time.

A robot drives straight from west to east on the passage map of
test_execution_sync, crossing the porch; the runtime polls it while it drives.
Under on-region-change it cancels the move on entering the porch, under
periodic when the sampling period is over, under on-completion never.
"""

from __future__ import annotations

import pytest

from semplan.logic.gr1 import EnumDomain, GR1Spec, Variable
from semplan.runtime.loop import Runtime
from semplan.runtime.policies import SAMPLING_PERIOD, SYNC_POLICIES
from semplan.runtime.robot import CANCELLED, RUNNING, SUCCEEDED, ActionStatus, Observation, WallClock
from semplan.world.loader import parse_floorplan
from test_execution_support import RuleStrategy
from test_execution_sync import MAP

#: the run's clock runs this much faster than the wall clock, so a 12 s drive takes 1.2 s and the 2.4 s in the porch are seen by many polls
SPEEDUP = 10.0


class Drive:
    """A straight drive at the robot's speed, on the robot's clock; cancel stops it where it is."""

    def __init__(self, robot, goal):
        self.robot, self.start, self.goal = robot, robot.pose(), goal
        self.t0 = robot.now()
        length = ((goal[0] - self.start[0]) ** 2 + (goal[1] - self.start[1]) ** 2) ** 0.5
        self.duration = length / robot.floorplan.robot.speed
        self.stopped_at: float | None = None

    def where(self):
        t = self.robot.now() if self.stopped_at is None else self.stopped_at
        f = min(1.0, (t - self.t0) / self.duration)
        return (self.start[0] + f * (self.goal[0] - self.start[0]), self.start[1] + f * (self.goal[1] - self.start[1]))

    def poll(self):
        if self.stopped_at is not None:
            return ActionStatus(CANCELLED, "cancelled")
        return ActionStatus(SUCCEEDED if self.robot.now() >= self.t0 + self.duration else RUNNING)

    def cancel(self):
        self.stopped_at = self.robot.now()


class DrivingRobot:
    GOALS = {"east": (7.0, 2.0), "west": (1.0, 2.0)}

    def __init__(self, floorplan):
        self.floorplan, self.clock = floorplan, WallClock(SPEEDUP)
        self.drive: Drive | None = None
        self.parked = tuple(floorplan.robot.start)
        self.last_region = self.region()

    def now(self):
        return self.clock.now()

    def begin_step(self, index, believed=None):
        if self.drive is not None:
            self.parked, self.drive = self.drive.where(), None

    def sense(self, inputs):
        return {v.name: False for v in inputs}

    def start(self, verb, target):
        if verb == "stay":
            return _Done()
        self.drive = Drive(self, self.GOALS[target])
        return self.drive

    def pose(self):
        return self.drive.where() if self.drive is not None else self.parked

    def region(self):
        return self.floorplan.abstraction(*self.pose())

    def observe(self):
        seen = Observation([(self.now(), self.pose())])
        region = self.region()
        if region is not None and region != self.last_region:
            seen.regions_entered.append(region)
            seen.entered_at.append(0)
            self.last_region = region
        return seen

    def quiet(self):
        return True

    def world_record(self):
        return {"pose": list(self.pose()), "region": self.region()}

    def stop(self):
        if self.drive is not None and self.drive.stopped_at is None:
            self.drive.cancel()

    def close(self):
        pass


class _Done:
    def poll(self):
        return ActionStatus(SUCCEEDED)

    def cancel(self):
        pass


def run(sync: str):
    floorplan = parse_floorplan(MAP, "passage.yaml")
    spec = GR1Spec((Variable("location", "sys", EnumDomain(("west", "east", "porch")), "location"),), name="go east")
    strategy = RuleStrategy(spec, {"location": "west"}, lambda values, inputs: {"location": "east"})
    return Runtime(strategy, DrivingRobot(floorplan), max_steps=3, sync=sync).run()


def test_on_completion_drives_through_the_porch_to_east():
    trace = run("on-completion")
    move = trace.steps[1].outcomes[0]
    assert move.success and trace.steps[1].actual_region == "east"
    assert trace.steps[1].regions_crossed == ["porch", "east"]


def test_on_region_change_cancels_the_move_in_the_porch():
    trace = run("on-region-change")
    move = trace.steps[1].outcomes[0]
    assert not move.success and move.interrupted_in == "porch" and move.note == "stopped on entering porch"
    assert trace.steps[1].actual_region == "porch"
    assert trace.steps[2].actual_region == "east"  # the next step goes on from the porch


def test_periodic_cancels_the_move_when_the_period_is_over():
    assert SYNC_POLICIES["periodic"].period == SAMPLING_PERIOD
    trace = run("periodic")
    step = trace.steps[1]
    move = step.outcomes[0]
    assert not move.success and move.interrupted_in == "west" and move.note.startswith("stopped at t=")
    assert step.end_time - step.start_time == pytest.approx(SAMPLING_PERIOD, abs=0.05 * SPEEDUP)
