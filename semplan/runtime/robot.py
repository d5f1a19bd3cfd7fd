"""The ``Robot`` interface the runtime drives, and the few pieces every robot shares.

A robot is anything that can report its sensors, its pose and its region, and
carry out an action (verb, target) that the runtime can poll and cancel. The
simulated house is one (``semplan.execution.sim.SimRobot``, virtual clock); a
robot described by a YAML file of handlers is another
(``semplan.runtime.handlers.HandlerRobot``, wall clock); see docs/robots.md.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Protocol, TypeVar, runtime_checkable

from semplan.logic.expr import Value
from semplan.logic.gr1 import Variable

#: the states of an action; every state but RUNNING is final
RUNNING, SUCCEEDED, FAILED, CANCELLED = "running", "succeeded", "failed", "cancelled"
ACTION_STATES = (RUNNING, SUCCEEDED, FAILED, CANCELLED)

Pose = tuple[float, float]


class RobotFault(Exception):
    """The robot (or one of its handlers) failed in a way the run cannot go on from: it raised, hung or went away."""


class RobotBusy(RobotFault):
    """The robot refuses this run: another run holds its lease (docs/robots.md, Security)."""


@dataclass
class ActionStatus:
    """Where an action stands; once ``state`` is final it no longer changes."""

    state: str
    note: str = ""
    #: succeeded without changing anything (the door was already open)
    no_effect: bool = False
    #: a move stopped by this closed door
    blocked_by: str | None = None
    #: a move cut short here by the synchronisation policy
    interrupted_in: str | None = None
    #: the action in words, when the robot says it better than "verb target"
    words: str | None = None
    #: seconds the action was held up before it began (a scenario's delay)
    delay: float = 0.0

    @property
    def done(self) -> bool:
        return self.state != RUNNING


@runtime_checkable
class ActionHandle(Protocol):
    """An action under way: poll it until it is done, or cancel it."""

    def poll(self) -> ActionStatus: ...

    def cancel(self) -> None: ...


@dataclass
class Observation:
    """What the robot saw since the last observation: timed poses, regions entered, events in words."""

    samples: list[tuple[float, Pose]] = field(default_factory=list)
    regions_entered: list[str] = field(default_factory=list)
    #: for each region entered, the index in ``samples`` where the robot entered it
    entered_at: list[int] = field(default_factory=list)
    events: list[str] = field(default_factory=list)


@runtime_checkable
class Robot(Protocol):
    """What the runtime needs from a robot (docs/robots.md)."""

    def now(self) -> float:
        """The run's clock, in seconds since the run began."""

    def begin_step(self, index: int, believed: str | None = None) -> None:
        """A controller step begins; ``believed`` is where the controller put the robot the step before.

        A move in this step may pass only the robot's region, its target and
        ``believed`` (docs/simulation.md); the simulated house also fires the
        scenario's events of the step here.
        """

    def sense(self, inputs: Sequence[Variable]) -> dict[str, Value]:
        """The value of each of the spec's inputs, read now."""

    def start(self, verb: str, target: str | None) -> ActionHandle:
        """Begin the action; it runs until done or cancelled."""

    def pose(self) -> Pose: ...

    def region(self) -> str | None:
        """The region the robot is in, A(x, y) of its pose; None between regions."""

    def observe(self) -> Observation:
        """Poses, regions and events since the last call (the runtime calls it while it polls)."""

    def quiet(self) -> bool:
        """Nothing is scheduled to change the world by itself (no timed event is pending)."""

    def world_record(self) -> dict:
        """The state of the world as plain data, for traces and pictures."""

    def stop(self) -> None:
        """Stop moving at once: the safe stop at the end of a run."""

    def close(self) -> None: ...


class DoneHandle:
    """An action that was finished when it was started (a simulated one, on its virtual clock)."""

    def __init__(self, status: ActionStatus):
        self.status = status

    def poll(self) -> ActionStatus:
        return self.status

    def cancel(self) -> None:
        """Too late: the action is over."""


class WallClock:
    """Seconds since the run began, on the wall clock, ``speedup`` times faster (a simulated robot played fast)."""

    def __init__(self, speedup: float = 1.0):
        self.speedup = speedup
        self.origin = time.monotonic()

    def now(self) -> float:
        return (time.monotonic() - self.origin) * self.speedup

    def sleep(self, seconds: float) -> None:
        """Let ``seconds`` of the run's clock pass."""
        time.sleep(max(0.0, seconds) / self.speedup)


#: seconds a ``stay`` lasts on a robot that has no action for it (the simulated house's stay lasts as long)
STAY_SECONDS = 1.0


class TimerHandle:
    """Standing still for a while on a clock: the runtime's own ``stay`` when the robot has none."""

    def __init__(self, clock: WallClock, seconds: float, words: str):
        self.clock, self.end, self.words = clock, clock.now() + seconds, words
        self.cancelled = False

    def poll(self) -> ActionStatus:
        if self.cancelled:
            return ActionStatus(CANCELLED, "cancelled", words=self.words)
        return ActionStatus(SUCCEEDED if self.clock.now() >= self.end else RUNNING, words=self.words)

    def cancel(self) -> None:
        self.cancelled = True


T = TypeVar("T")


def guarded(call: Callable[[], T], what: str, limit: float) -> T:
    """``call()`` in a daemon thread; its exception or a hang longer than ``limit`` s becomes a RobotFault naming ``what``.

    A hung handler cannot be killed from Python; its daemon thread is left
    behind and dies with the process, which the run then ends.
    """
    box: dict[str, object] = {}

    def target() -> None:
        try:
            box["value"] = call()
        except BaseException as exc:  # a handler's own error, whatever it is, is the robot's fault
            box["error"] = exc

    worker = threading.Thread(target=target, name=f"semplan handler {what}", daemon=True)
    worker.start()
    worker.join(limit)
    if worker.is_alive():
        raise RobotFault(f"{what} did not return within {limit:g} s")
    if "error" in box:
        error = box["error"]
        if isinstance(error, RobotFault):
            raise error
        raise RobotFault(f"{what} raised {type(error).__name__}: {error}")
    return box["value"]  # type: ignore[return-value]
