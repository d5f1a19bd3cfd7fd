"""A ``Robot`` put together from the handlers of a robot file, on the wall clock.

Handlers are called the same way whether they are functions or a plugin's
methods (docs/robots.md): a sensor ``read(name)``, an action
``start(verb, target)``, ``pose()`` and ``stop()``. Every call runs under a time
limit in a daemon thread, so a handler that raises or hangs ends the run with
a message naming it (:class:`RobotFault`) instead of a traceback or a hang.
"""

from __future__ import annotations

import reprlib
import threading
from collections.abc import Sequence

from semplan.logic.expr import Value
from semplan.logic.gr1 import Variable, in_domain
from semplan.runtime.config import Handler, RobotConfig
from semplan.runtime.robot import (
    ACTION_STATES,
    CANCELLED,
    FAILED,
    RUNNING,
    STAY_SECONDS,
    SUCCEEDED,
    ActionHandle,
    ActionStatus,
    Observation,
    Pose,
    RobotFault,
    TimerHandle,
    WallClock,
    guarded,
)
from semplan.runtime.zenoh_link import ZenohLink
from semplan.world.model import Floorplan


def _in_domain(variable: Variable, value) -> bool:
    """Whether a handler's answer is a value of the input; an answer whose comparison raises is not."""
    try:
        return in_domain(variable, value)
    except Exception:  # the handler's own object: its __eq__ may do anything
        return False


class HandlerRobot:
    """The robot a robot file describes; ``floorplan`` gives A(x, y) when the pose handler reports no region."""

    def __init__(self, config: RobotConfig, floorplan: Floorplan | None = None, speedup: float = 1.0):
        self.config = config
        self.floorplan = floorplan
        self.clock = WallClock(speedup)
        self.limit = config.call_timeout
        handlers = [config.pose, config.stop, *config.sensors.values(), *config.actions.values()]
        kinds = {h.kind for h in handlers if h is not None}
        self.link = ZenohLink(config.zenoh, self.clock, self.limit) if "zenoh" in kinds else None
        self.ros2 = None
        if "ros2" in kinds:
            from semplan.runtime.ros2 import Ros2Link

            self.ros2 = Ros2Link(config.ros2, [h.ros2 for h in handlers if h is not None and h.kind == "ros2"],
                                 floorplan, self.limit, config.zenoh)
            if config.ros2.use_sim_time:
                self.clock = self.ros2
        self.plugin = None
        if "plugin" in kinds:
            self.plugin = guarded(lambda: config.plugin(**config.options), f"robot plugin {config.plugin_name}", self.limit)
        self._last_region: str | None = None
        #: every action is answered by the robot process, which then knows when its world is quiet
        self._zenoh_only = kinds <= {"zenoh"}

    def _call(self, handler: Handler, method: str, *args):
        """Call a function handler or the plugin's method under the time limit."""
        target = handler.function if handler.kind == "python" else getattr(self.plugin, method)
        return guarded(lambda: target(*args), handler.label, self.limit)

    # -- Robot -----------------------------------------------------------

    def now(self) -> float:
        return self.clock.now()

    def begin_step(self, index: int, believed: str | None = None) -> None:
        if self.link is not None:
            self.link.step, self.link.believed = index, believed

    def sense(self, inputs: Sequence[Variable]) -> dict[str, Value]:
        values = {}
        for variable in inputs:
            handler = self.config.sensors[variable.name]
            if handler.kind == "ros2":
                value = self.ros2.read(handler.ros2)
            else:
                value = self.link.read(variable.name) if handler.kind == "zenoh" else self._call(handler, "read", variable.name)
            if not _in_domain(variable, value):
                raise RobotFault(f"{handler.label} read {reprlib.repr(value)} for the input '{variable.name}', which is not one of its values")
            values[variable.name] = value
        return values

    def start(self, verb: str, target: str | None) -> ActionHandle:
        handler = self.config.action_handler(verb, target)
        if handler is None:
            if verb == "stay":
                return TimerHandle(self.clock, STAY_SECONDS, f"stay in {self.region()}")
            action = f"{verb} {target}" if target else verb
            raise RobotFault(f"the robot file {self.config.path} has no handler for '{action}'")
        if handler.kind == "zenoh":
            return self.link.start(verb, target)
        if handler.kind == "ros2":
            return self.ros2.start(handler.ros2, verb, target, self._pose())
        function = handler.function if handler.kind == "python" else self.plugin.start
        return CallHandle(lambda: function(verb, target), handler.label, self.limit)

    def pose(self) -> Pose:
        return self._pose()[0]

    def region(self) -> str | None:
        return self._pose()[1]

    def _pose(self) -> tuple[Pose, str | None]:
        handler = self.config.pose
        if handler.kind == "zenoh":
            pose, region, reported = self.link.pose()
        elif handler.kind == "ros2":
            pose, region, reported = self.ros2.pose(handler.ros2)[:2], None, False
        else:
            pose, region, reported = self._checked_pose(self._call(handler, "pose"), handler)
        return pose, region if reported else self._abstraction(pose, handler)

    def _checked_pose(self, value, handler: Handler) -> tuple[Pose, str | None, bool]:
        ok = isinstance(value, (tuple, list)) and len(value) in (2, 3)
        ok = ok and all(isinstance(c, (int, float)) and not isinstance(c, bool) for c in value[:2])
        if not ok or (len(value) == 3 and value[2] is not None and not isinstance(value[2], str)):
            raise RobotFault(f"{handler.label} returned {reprlib.repr(value)}; a pose is (x, y) or (x, y, region)")
        return (float(value[0]), float(value[1])), (value[2] if len(value) == 3 else None), len(value) == 3

    def _abstraction(self, pose: Pose, handler: Handler) -> str | None:
        if self.floorplan is None:
            raise RobotFault(f"{handler.label} reports no region and the robot file names no map to compute it from")
        return self.floorplan.abstraction(*pose)

    def observe(self) -> Observation:
        if self.link is not None and self.config.pose.kind == "zenoh":
            seen, has_path = self.link.drain()
            if has_path:
                self._last_region = self.region()
                return seen
        else:
            seen = Observation([(self.clock.now(), self.pose())])
            if self.link is not None:
                seen.events.extend(self.link.drain()[0].events)
        for at, (_, pose) in enumerate(seen.samples):
            region = self.floorplan.abstraction(*pose) if self.floorplan is not None else self.region()
            if region is not None and region != self._last_region:
                if self._last_region is not None:
                    seen.regions_entered.append(region)
                    seen.entered_at.append(at)
                self._last_region = region
        return seen

    def quiet(self) -> bool:
        return self._zenoh_only and self.link.quiet

    def _world(self) -> dict | None:
        return self.link.world() if self.link is not None else None

    def world_record(self) -> dict:
        remote = self._world()
        if remote is not None and isinstance(remote.get("world"), dict):
            return remote["world"]
        (x, y), region = self._pose()
        return {"time": round(self.now(), 3), "pose": [round(x, 4), round(y, 4)], "region": region}

    def history(self) -> dict:
        remote = self._world() or {}
        return {key: [tuple(item) for item in remote.get(key, [])] for key in ("openings", "object_moves", "person_moves")}

    def stop(self) -> None:
        handler = self.config.stop
        if handler is None:
            return
        if handler.kind == "zenoh":
            self.link.stop()
        elif handler.kind == "ros2":
            self.ros2.stop(handler.ros2)
        else:
            self._call(handler, "stop")

    def close(self) -> None:
        if self.link is not None:
            self.link.close()
        if self.ros2 is not None:
            self.ros2.close()
        if self.plugin is not None and callable(getattr(self.plugin, "close", None)):
            guarded(self.plugin.close, f"robot plugin {self.config.plugin_name} close()", self.limit)


class CallHandle:
    """An action started by calling a handler: it may answer with a handle to poll, or block until done.

    A blocking handler runs in a daemon thread; cancelling it can only stop
    waiting for it (docs/robots.md: long actions should return a handle).
    """

    def __init__(self, call, label: str, limit: float):
        self.label, self.limit = label, limit
        self.result: dict = {}
        self.cancelled = False
        self.inner: ActionHandle | None = None
        self.thread = threading.Thread(target=self._run, args=(call,), name=f"semplan {label}", daemon=True)
        self.thread.start()

    def _run(self, call) -> None:
        try:
            self.result["value"] = call()
        except BaseException as exc:  # the handler's own error is the robot's fault, whatever it is
            self.result["error"] = exc

    def poll(self) -> ActionStatus:
        if self.inner is not None:
            return self._status(guarded(self.inner.poll, f"{self.label} poll()", self.limit))
        if self.cancelled:
            return ActionStatus(CANCELLED, "cancelled")
        if self.thread.is_alive():
            return ActionStatus(RUNNING)
        if "error" in self.result:
            error = self.result["error"]
            raise RobotFault(f"{self.label} raised {type(error).__name__}: {error}")
        value = self.result.get("value")
        if callable(getattr(value, "poll", None)) and callable(getattr(value, "cancel", None)):
            self.inner = value
            return self.poll()
        return self._status(value)

    def _status(self, value) -> ActionStatus:
        """What a handler answered, as a status: None/True done, False failed, a (state, note) pair, or a status."""
        if isinstance(value, ActionStatus):
            return value
        if value is None or value is True:
            return ActionStatus(SUCCEEDED)
        if value is False:
            return ActionStatus(FAILED, f"{self.label} reported failure")
        if isinstance(value, tuple) and len(value) == 2 and value[0] in ACTION_STATES and isinstance(value[1], str):
            return ActionStatus(value[0], value[1])
        raise RobotFault(f"{self.label} answered {reprlib.repr(value)}; expected None, True, False, (state, note) or a handle")

    def cancel(self) -> None:
        if self.inner is not None:
            guarded(self.inner.cancel, f"{self.label} cancel()", self.limit)
        else:
            self.cancelled = True
