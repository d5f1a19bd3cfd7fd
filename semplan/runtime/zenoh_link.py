"""Zenoh, both ends: the runtime's side of a robot in another process, and a server that exposes a ``Robot``.

Key expressions under a prefix (docs/robots.md): the robot publishes
``<prefix>/sensors/<name>`` and ``<prefix>/pose``; actions are queries on
``<prefix>/actions/<verb>/<target>`` (start, status, cancel) answered with a
status; ``<prefix>/stop`` stops the robot; ``<prefix>/world`` answers the
world's state for the trace. Payloads are the JSON messages of
``semplan.runtime.schema``. Sessions are peers with multicast and gossip
scouting off unless asked for, so nothing leaves the endpoints named.
"""

from __future__ import annotations

import itertools
import json
import threading
import time
import uuid
from collections.abc import Callable
from dataclasses import dataclass, field

from semplan.logic.expr import Value
from semplan.runtime.robot import RUNNING, ActionStatus, Observation, Pose, RobotFault, WallClock
from semplan.runtime.schema import check_message, encode

DEFAULT_ENDPOINT = "tcp/127.0.0.1:7447"
DEFAULT_PREFIX = "semplan/robot"
#: seconds to wait for the optional world record of a robot
WORLD_TIMEOUT = 1.0


@dataclass(frozen=True)
class ZenohSettings:
    prefix: str = DEFAULT_PREFIX
    #: endpoints to connect to (the runtime) or listen on (a served robot)
    endpoints: tuple[str, ...] = (DEFAULT_ENDPOINT,)
    scouting: bool = False


def open_session(settings: ZenohSettings, *, listen: bool):
    """A peer session that listens on (a robot) or connects to (the runtime) the settings' endpoints."""
    import zenoh

    config = zenoh.Config()
    config.insert_json5("mode", json.dumps("peer"))
    scouting = json.dumps(settings.scouting)
    config.insert_json5("scouting/multicast/enabled", scouting)
    config.insert_json5("scouting/gossip/enabled", scouting)
    config.insert_json5("listen/endpoints", json.dumps(list(settings.endpoints) if listen else []))
    config.insert_json5("connect/endpoints", json.dumps([] if listen else list(settings.endpoints)))
    try:
        return zenoh.open(config)
    except zenoh.ZError as exc:
        where = ", ".join(settings.endpoints)
        raise RobotFault(f"cannot open a Zenoh session on {where}: {exc}") from None


def action_key(prefix: str, verb: str, target: str | None) -> str:
    return f"{prefix}/actions/{verb}" + (f"/{target}" if target else "")


# -- the runtime's side -----------------------------------------------------------


class ZenohLink:
    """The runtime's connection to a robot process: latest readings by subscription, actions by query."""

    def __init__(self, settings: ZenohSettings, clock: WallClock, call_timeout: float):
        self.settings, self.clock, self.call_timeout = settings, clock, call_timeout
        self.where = f"the robot at {', '.join(settings.endpoints)} (prefix {settings.prefix})"
        self._lock = threading.Lock()
        self.readings: dict[str, dict] = {}
        self.last_pose: dict | None = None
        self._poses: list[tuple[float, Pose]] = []
        self._extra = Observation()
        self._bad: str | None = None
        #: readings must be at least this fresh (the seq of the last finished action)
        self.fresh_seq = 0
        self.quiet = False
        #: the controller step, and where the controller put the robot the step before, sent with each request
        self.step = 0
        self.believed: str | None = None
        #: the run's clock when the action now running was started
        self.action_start = 0.0
        self.session = open_session(settings, listen=False)
        self._wait_for_peer()
        prefix = settings.prefix
        self._subscribers = [
            self.session.declare_subscriber(f"{prefix}/sensors/*", self._receiver("sensor", self._keep_reading)),
            self.session.declare_subscriber(f"{prefix}/pose", self._receiver("pose", self._keep_pose)),
        ]

    def _wait_for_peer(self) -> None:
        """Fail at once, clearly, when nothing answers at the endpoints (rather than at the first reading)."""
        deadline = time.monotonic() + self.call_timeout
        while not list(self.session.info.peers_zid()):
            if time.monotonic() > deadline:
                self.session.close()
                raise RobotFault(f"nothing answers at {', '.join(self.settings.endpoints)} within {self.call_timeout:g} s:"
                                 " is the robot process running?")
            time.sleep(0.01)

    def _receiver(self, kind: str, keep: Callable[[dict], None]):
        """A subscriber callback: a message that does not fit its schema is kept as the fault the next read raises."""

        def receive(sample) -> None:
            try:
                data = check_message(kind, sample.payload.to_bytes(), str(sample.key_expr))
            except RobotFault as fault:
                self._bad = str(fault)
                return
            with self._lock:
                keep(data)

        return receive

    def _keep_reading(self, data: dict) -> None:
        self.readings[data["name"]] = data

    def _keep_pose(self, data: dict) -> None:
        self.last_pose = data
        self._poses.append((self.clock.now(), (float(data["x"]), float(data["y"]))))

    def _wait_for(self, ready: Callable[[], bool], what: str) -> None:
        deadline = time.monotonic() + self.call_timeout
        while True:
            if self._bad:
                raise RobotFault(self._bad)
            with self._lock:
                if ready():
                    return
            if time.monotonic() > deadline:
                raise RobotFault(f"no {what} from {self.where} within {self.call_timeout:g} s: is the robot process running?")
            time.sleep(0.005)

    def read(self, name: str) -> Value:
        key = f"{self.settings.prefix}/sensors/{name}"

        def fresh() -> bool:
            reading = self.readings.get(name)
            return reading is not None and reading.get("seq", self.fresh_seq) >= self.fresh_seq

        self._wait_for(fresh, f"reading on {key}")
        return self.readings[name]["value"]

    def pose(self) -> tuple[Pose, str | None, bool]:
        """(x, y), the region the robot reports, and whether it reports one."""
        def fresh() -> bool:
            return self.last_pose is not None and self.last_pose.get("seq", self.fresh_seq) >= self.fresh_seq

        self._wait_for(fresh, f"pose on {self.settings.prefix}/pose")
        pose = self.last_pose
        return (float(pose["x"]), float(pose["y"])), pose.get("region"), "region" in pose

    def query(self, key: str, payload: str, kind: str = "status") -> dict:
        """One request, its first reply; silence or an error reply is a RobotFault."""
        try:
            replies = self.session.get(key, payload=payload, timeout=self.call_timeout)
            for reply in replies:
                if reply.ok is None:
                    raise RobotFault(f"{key}: the robot answered with an error: {reply.err.payload.to_string()}")
                return check_message(kind, reply.ok.payload.to_bytes(), key)
        except RobotFault:
            raise
        except Exception as exc:  # zenoh raises its own errors for a closed or broken session
            raise RobotFault(f"{key}: {type(exc).__name__}: {exc}") from None
        raise RobotFault(f"no answer on {key} from {self.where} within {self.call_timeout:g} s: is the robot process running?")

    def start(self, verb: str, target: str | None) -> ZenohAction:
        action = ZenohAction(self, action_key(self.settings.prefix, verb, target), uuid.uuid4().hex)
        action.request("start")
        return action

    def stop(self) -> None:
        self.query(f"{self.settings.prefix}/stop", encode("stop"), "stop")

    def world(self) -> dict | None:
        """The robot's own record of the world, if it keeps one (optional, so it gets a second at most)."""
        try:
            replies = list(self.session.get(f"{self.settings.prefix}/world", timeout=min(self.call_timeout, WORLD_TIMEOUT)))
        except Exception:
            return None
        for reply in replies:
            if reply.ok is not None:
                try:
                    return json.loads(reply.ok.payload.to_bytes())
                except ValueError:
                    return None
        return None

    def finished(self, status: dict) -> None:
        """An action ended: later readings must show its effect; keep what it says it saw."""
        with self._lock:
            self.fresh_seq = max(self.fresh_seq, int(status.get("seq", 0)))
            self.quiet = bool(status.get("quiet", False))
            path = status.get("path")
            if path:
                self._poses = []
                now = self.clock.now()
                first = path[0][0]
                self._extra.samples.extend((min(now, self.action_start + t - first), (x, y)) for t, x, y in path)
            offset = len(self._extra.samples) - len(path or [])
            self._extra.entered_at.extend(offset + at for at in status.get("entered_at", []))
            self._extra.regions_entered.extend(status.get("regions_entered", []))
            self._extra.events.extend(status.get("events", []))

    def drain(self) -> tuple[Observation, bool]:
        """What came in since the last call, and whether it has the robot's own path (then regions come with it)."""
        with self._lock:
            seen = self._extra
            has_path = bool(seen.samples)
            seen.samples = seen.samples + self._poses
            self._poses, self._extra = [], Observation()
        return seen, has_path

    def close(self) -> None:
        try:
            for subscriber in self._subscribers:
                subscriber.undeclare()
            self.session.close()
        except Exception:  # a session already broken has nothing left to close
            pass


@dataclass
class ZenohAction:
    link: ZenohLink
    key: str
    id: str
    status: ActionStatus | None = None

    def request(self, op: str) -> ActionStatus:
        if op == "start":
            self.link.action_start = self.link.clock.now()
        link = self.link
        data = link.query(self.key, encode("request", op=op, id=self.id, step=link.step, believed=link.believed))
        if data["id"] != self.id:
            raise RobotFault(f"{self.key}: the status is for action {data['id']}, not {self.id}")
        self.status = ActionStatus(
            data["state"], data.get("note", ""), bool(data.get("no_effect", False)), data.get("blocked_by"),
            data.get("interrupted_in"), data.get("words"),
        )
        if self.status.done:
            self.link.finished(data)
        return self.status

    def poll(self) -> ActionStatus:
        if self.status is not None and self.status.done:
            return self.status
        return self.request("status")

    def cancel(self) -> None:
        if self.status is None or not self.status.done:
            self.request("cancel")


# -- the robot's side -----------------------------------------------------------------


@dataclass
class _Served:
    """An action the server carried out, being played out on the wall clock."""

    id: str
    status: dict
    #: wall-clock time (monotonic) at which the final status is given
    done_at: float
    path: list = field(default_factory=list)
    started: float = 0.0


class RobotServer:
    """Serve ``robot`` (a SimRobot) over Zenoh; actions are played out ``speedup`` times faster than their duration.

    ``speedup=None`` answers at once. The simulated house carries out an action
    when it is started; playing it out only delays the answer and moves the
    published pose along the path, so a cancel ends the play-out but not the
    action (docs/robots.md).
    """

    #: wall-clock seconds between two publications of every sensor and the pose
    REPUBLISH = 0.1

    def __init__(self, robot, settings: ZenohSettings, speedup: float | None = None):
        self.robot, self.settings, self.speedup = robot, settings, speedup
        self.inputs = robot.published_inputs()
        self.seq = itertools.count(1)
        self.current_seq = 0
        self.step = 0
        self.actions: dict[str, _Served] = {}
        self._lock = threading.RLock()
        self._closing = threading.Event()
        self.session = open_session(settings, listen=True)
        prefix = settings.prefix
        self.publishers = {v.name: self.session.declare_publisher(f"{prefix}/sensors/{v.name}") for v in self.inputs}
        self.pose_publisher = self.session.declare_publisher(f"{prefix}/pose")
        self.queryables = [
            self.session.declare_queryable(f"{prefix}/actions/**", self._guard(self._on_action)),
            self.session.declare_queryable(f"{prefix}/stop", self._guard(self._on_stop)),
            self.session.declare_queryable(f"{prefix}/world", self._guard(self._on_world)),
        ]
        robot.begin_step(0)
        self._changed()
        self._ticker = threading.Thread(target=self._republish, name="semplan robot publisher", daemon=True)
        self._ticker.start()

    def _guard(self, handler):
        def answer(query) -> None:
            try:
                handler(query)
            except RobotFault as fault:
                query.reply_err(json.dumps({"error": str(fault)}))

        return answer

    def _changed(self) -> None:
        self.current_seq = next(self.seq)
        self._publish()

    def _publish(self) -> None:
        with self._lock:
            values = self.robot.sense(self.inputs)
            for name, value in values.items():
                self.publishers[name].put(encode("sensor", name=name, value=value, seq=self.current_seq, time=self.robot.now()))
            (x, y), region = self._shown_pose()
            self.pose_publisher.put(encode("pose", x=x, y=y, region=region, seq=self.current_seq, time=self.robot.now()))

    def _shown_pose(self) -> tuple[Pose, str | None]:
        """The pose to publish: along the path of an action still playing out, else where the robot is."""
        playing = [a for a in self.actions.values() if a.path and time.monotonic() < a.done_at]
        if not playing or not self.speedup:
            return self.robot.pose(), self.robot.region()
        action = playing[-1]
        t = action.path[0][0] + (time.monotonic() - action.started) * self.speedup
        point = next(((x, y) for pt, x, y in action.path if pt >= t), tuple(action.path[-1][1:]))
        return point, self.robot.floorplan.abstraction(*point)

    def _republish(self) -> None:
        while not self._closing.wait(self.REPUBLISH):
            try:
                self._publish()
            except Exception:  # the session closed under us at shutdown
                return

    def _on_action(self, query) -> None:
        key = str(query.key_expr)
        parts = key[len(self.settings.prefix) + 1:].split("/")
        if len(parts) not in (2, 3) or parts[0] != "actions":
            raise RobotFault(f"{key}: not an action key")
        verb, target = parts[1], (parts[2] if len(parts) == 3 else None)
        request = check_message("request", query.payload.to_bytes() if query.payload is not None else b"", key)
        with self._lock:
            if request["op"] == "start":
                served = self._start(request, verb, target)
            else:
                served = self.actions.get(request["id"])
                if served is None:
                    raise RobotFault(f"{key}: no action {request['id']}")
                if request["op"] == "cancel" and time.monotonic() < served.done_at:
                    served.done_at = time.monotonic()
                    served.status = {**served.status, "state": "cancelled", "note": "cancelled during its play-out"}
            query.reply(key, json.dumps(self._status(served)))

    def _start(self, request: dict, verb: str, target: str | None) -> _Served:
        from semplan.execution.primitives import primitive

        if primitive(verb) is None:
            raise RobotFault(f"the simulated house has no action '{verb}'")
        step = int(request.get("step", self.step))
        if step > self.step:
            self.step = step
            self.robot.begin_step(step, request.get("believed"))
        started_at = self.robot.now()
        status = self.robot.start(verb, target).poll()
        seen = self.robot.observe()
        duration = self.robot.now() - started_at
        final = {
            "id": request["id"], "state": status.state, "note": status.note, "no_effect": status.no_effect,
            "blocked_by": status.blocked_by, "interrupted_in": status.interrupted_in, "words": status.words,
            "events": seen.events, "regions_entered": seen.regions_entered, "entered_at": seen.entered_at,
            "path": [[t, x, y] for t, (x, y) in seen.samples],
        }
        now = time.monotonic()
        served = _Served(request["id"], final, now + (duration / self.speedup if self.speedup else 0.0), final["path"], now)
        self.actions[served.id] = served
        self._changed()
        return served

    def _status(self, served: _Served) -> dict:
        if time.monotonic() < served.done_at:
            return {"version": 1, "id": served.id, "state": RUNNING}
        return {"version": 1, **served.status, "seq": self.current_seq, "quiet": self.robot.quiet()}

    def _on_stop(self, query) -> None:
        with self._lock:
            for served in self.actions.values():
                served.done_at = min(served.done_at, time.monotonic())
        query.reply(str(query.key_expr), encode("stop"))

    def _on_world(self, query) -> None:
        with self._lock:
            history = {k: [list(item) for item in v] for k, v in self.robot.history().items()}
            query.reply(str(query.key_expr), json.dumps({"version": 1, "world": self.robot.world_record(), **history}))

    def close(self) -> None:
        self._closing.set()
        self._ticker.join(1.0)
        for queryable in self.queryables:
            queryable.undeclare()
        self.session.close()
