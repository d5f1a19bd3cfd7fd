"""Python handlers for the runtime tests: a robot standing in the bedroom of maps/house.yaml.

Each action handler shows one way a handler may behave (docs/robots.md): done
at once, raising, hanging, or handing back a handle that never finishes.
"""

import os
import time
from pathlib import Path

#: what the stop handler was asked, for the tests to see
STOPS: list[float] = []
#: doors open so far (the map's bathroom door starts open): the door sensors read them
OPENED: set[str] = {"bathroom_door"}


#: where the robot stands (the bedroom), and where ``drive`` puts it in each region (filled in by a test)
START = (2.5, 5.0)
POSE = [START]
POINTS: dict[str, tuple[float, float]] = {}
#: how many more calls of ``drive`` fail, leaving the robot where it is
FAILING_DRIVES = [0]


def pose():
    return POSE[0]


def drive(verb, target):
    """A move that fails (the robot stays put) while FAILING_DRIVES lasts, else arrives at POINTS[target]."""
    if FAILING_DRIVES[0] > 0:
        FAILING_DRIVES[0] -= 1
        return False
    POSE[0] = POINTS[target]


def read(name):
    return name.endswith("_open") and name[: -len("_open")] in OPENED


def open_door(verb, target):
    OPENED.add(target)


def jammed(verb, target):
    raise RuntimeError("the gripper is jammed")


def hang(verb, target):
    time.sleep(3600)


def hang_sensor(name):
    time.sleep(3600)


class NeverDone:
    def __init__(self):
        self.cancelled = False

    def poll(self):
        return ("cancelled", "stopped as asked") if self.cancelled else ("running", "")

    def cancel(self):
        self.cancelled = True


def slow(verb, target):
    """Never finishes; touches $TOYROBOT_MARK so that a test knows the run is under way."""
    if os.environ.get("TOYROBOT_MARK"):
        Path(os.environ["TOYROBOT_MARK"]).touch()
    return NeverDone()


def stop():
    STOPS.append(time.monotonic())
    if os.environ.get("TOYROBOT_MARK"):
        Path(os.environ["TOYROBOT_MARK"] + ".stopped").touch()


def ignore(verb, target):
    """Says it did the action and changes nothing (a door that never opens)."""


class ToyPlugin:
    """The same toy robot as a plugin class, as a package registers it under the semplan.robots entry points."""

    def __init__(self, start=(2.5, 5.0)):
        self.start_pose = tuple(start)

    def read(self, name):
        return read(name)

    def start(self, verb, target):
        return open_door(verb, target)

    def pose(self):
        return (*self.start_pose, "bedroom")

    def stop(self):
        stop()

    def close(self):
        STOPS.append(-1.0)
