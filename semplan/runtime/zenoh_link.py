"""Zenoh, both ends: the runtime's side of a robot in another process, and a server that exposes a ``Robot``.

Key expressions under a prefix (docs/robots.md): the robot publishes
``<prefix>/sensors/<name>`` and ``<prefix>/pose``; actions are queries on
``<prefix>/actions/<verb>/<target>`` (start, status, cancel) answered with a
status; ``<prefix>/stop`` stops the robot; ``<prefix>/world`` answers the
world's state for the trace; ``<prefix>/lease`` gives the robot to one run at
a time. Payloads are the JSON messages of ``semplan.runtime.schema``, held to
its caps. A session is configured as Zenoh's own ``Config`` is (mode, connect
and listen endpoints, multicast and gossip scouting, a configuration file or
ZENOH_SESSION_CONFIG_URI as rmw_zenoh reads it: :func:`session_config`); by
default a peer with rmw_zenoh's scouting (gossip on, multicast off), so
nothing is announced on the local network and nothing listens beyond loopback. Who may connect is for a Zenoh configuration
file to say (docs/robots.md, Security).
"""

from __future__ import annotations

import collections
import dataclasses
import ipaddress
import itertools
import json
import os
import re
import threading
import time
import uuid
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from semplan.errors import Diagnostic, SemplanError, SourceSpan, read_user_file
from semplan.logic.expr import Value
from semplan.runtime.robot import RUNNING, ActionStatus, Observation, Pose, RobotBusy, RobotFault, WallClock
from semplan.runtime.schema import MAX_MESSAGE_BYTES, MAX_PATH_POINTS, check_message, encode, parse_payload

#: semplan's own port: not 7447, which the ROS 2 Zenoh router (rmw_zenohd) and zenohd listen on
DEFAULT_PORT = 7448
DEFAULT_ENDPOINT = f"tcp/127.0.0.1:{DEFAULT_PORT}"
DEFAULT_PREFIX = "semplan/robot"
#: the session modes a robot's or a run's session may take (a router is zenohd's or rmw_zenohd's job)
MODES = ("peer", "client")
#: the environment variable that names a session configuration file, as rmw_zenoh reads it
CONFIG_ENV = "ZENOH_SESSION_CONFIG_URI"
#: seconds to wait for the optional world record of a robot
WORLD_TIMEOUT = 1.0
#: seconds of silence from the run holding a served robot after which the robot ends its lease
DEFAULT_LEASE = 10.0
#: the shortest and the longest wait, in seconds, between two renewals of a lease
MIN_RENEWAL, MAX_RENEWAL = 0.05, 60.0
#: the most sensors a link keeps readings of (a robot publishing under ever new names cannot grow the run)
MAX_SENSORS = 10_000
#: the settings of :class:`ZenohSettings` as Zenoh's configuration keys
SESSION_KEYS = {"mode": "mode", "connect": "connect/endpoints", "listen": "listen/endpoints",
                "multicast": "scouting/multicast/enabled", "gossip": "scouting/gossip/enabled"}
#: the size of the largest message Zenoh reassembles: semplan's cap, or less if a configuration file says less
MESSAGE_SIZE_KEY = "transport/link/rx/max_message_size"
#: paths inside a Zenoh configuration, read relative to the configuration file's folder
PATH_KEYS = tuple(f"transport/link/tls/{key}" for key in (
    "root_ca_certificate", "listen_private_key", "listen_certificate", "connect_private_key", "connect_certificate",
)) + ("transport/auth/usrpwd/dictionary_file",)


@dataclass(frozen=True)
class ZenohSettings:
    """One Zenoh session as the robot file's ``zenoh:`` (or ``robot serve``'s options) says it (docs/robots.md, "Zenoh").

    A setting left None is not said here: the configuration file's value
    counts, else semplan's default (:func:`session_config`).
    """

    prefix: str = DEFAULT_PREFIX
    #: "peer" or "client"; peer by default
    mode: str | None = None
    #: endpoints to connect to; by default semplan's own endpoint for a run, none for a served robot
    connect: tuple[str, ...] | None = None
    #: endpoints to listen on; by default none for a run, semplan's own endpoint for a served robot
    listen: tuple[str, ...] | None = None
    #: multicast scouting (announces the session on the local network; off by default) and gossip scouting
    #: (learns the peers of the peers and routers it is connected to, as rmw_zenoh's sessions do; on by default)
    multicast: bool | None = None
    gossip: bool | None = None
    #: a Zenoh configuration file (JSON5): authentication, access control, TLS and any other Zenoh setting;
    #: without one, the file ZENOH_SESSION_CONFIG_URI names
    config_file: str | None = None
    #: a served robot's session: semplan's own endpoint is listened on rather than connected to
    serves: bool = False

    def defaults(self) -> dict[str, object]:
        """semplan's value of each setting nobody gave: rmw_zenoh's scouting (nothing announced on the local network,
        peers met through the sessions connected to), on semplan's own endpoint on loopback."""
        own = [DEFAULT_ENDPOINT]
        return {"mode": "peer", "connect": [] if self.serves else own, "listen": own if self.serves else [],
                "multicast": False, "gossip": True}

    def file(self) -> str | None:
        """The configuration file this session reads: the one given, else the one ZENOH_SESSION_CONFIG_URI names."""
        return self.config_file or os.environ.get(CONFIG_ENV) or None


def endpoint_host(endpoint: str) -> str | None:
    """The host of a Zenoh endpoint (None for a local socket), or a SemplanError when it is not an endpoint."""
    protocol, slash, address = endpoint.partition("/")
    address = address.split("?")[0].split("#")[0]
    if not slash or not protocol.replace("-", "").isalnum() or not address:
        raise SemplanError(f"'{endpoint}' is not a Zenoh endpoint: write <protocol>/<address>, e.g. {DEFAULT_ENDPOINT}")
    if protocol.startswith("unixsock"):
        return None
    host, colon, port = address.rpartition(":")
    if not colon or not port.isdigit() or int(port) > 65535 or not host:
        raise SemplanError(f"'{endpoint}' is not a Zenoh endpoint: the address needs a host and a port, e.g. {DEFAULT_ENDPOINT}")
    return host[1:-1] if host.startswith("[") and host.endswith("]") else host


def prefix_problem(prefix: str) -> str | None:
    """Why ``prefix`` cannot begin the robot's keys (written without its outer slashes), or None."""
    if not prefix or any(not chunk for chunk in prefix.split("/")):
        return f"'{prefix}' is not a key prefix: it needs words between its slashes"
    if any(c in prefix for c in "*$?#") or any(c.isspace() for c in prefix):
        return f"'{prefix}' is not a key prefix: it may not hold *, $, ?, # or spaces"
    return None


def beyond_loopback(endpoint: str) -> bool:
    """Whether listening on ``endpoint`` may accept connections from other machines."""
    host = endpoint_host(endpoint)
    if host is None or host == "localhost":
        return False
    try:
        return not ipaddress.ip_address(host).is_loopback
    except ValueError:  # a host name: it may resolve to any interface
        return True


def session_config(settings: ZenohSettings):
    """The Zenoh configuration of one session: each setting as ``settings`` gives it, else as its file does, else semplan's.

    The file is ``settings.config_file``, else the one ZENOH_SESSION_CONFIG_URI
    names (as rmw_zenoh reads it). A mistake in it is a SemplanError naming
    its place.
    """
    import zenoh

    for endpoint in (*(settings.connect or ()), *(settings.listen or ())):
        endpoint_host(endpoint)
    if settings.mode is not None and settings.mode not in MODES:
        raise SemplanError(f"'{settings.mode}' is not a Zenoh mode semplan's sessions take: write {' or '.join(MODES)}")
    path = settings.file()
    try:
        config = _user_config(path) if path else zenoh.Config()
    except SemplanError as wrong:
        if settings.config_file:
            raise
        raise SemplanError([*wrong.diagnostics, Diagnostic(f"{path} is the file {CONFIG_ENV} names (as for rmw_zenoh);"
                                                           " unset it, or give another with --zenoh-config or the robot file's zenoh 'config:'",
                                                           severity="note")]) from None
    default, fallback = zenoh.Config(), settings.defaults()
    own = {MESSAGE_SIZE_KEY: str(min(json.loads(config.get_json(MESSAGE_SIZE_KEY)), MAX_MESSAGE_BYTES))}
    for name, key in SESSION_KEYS.items():
        given = getattr(settings, name)
        if given is None and config.get_json(key) != default.get_json(key):
            continue  # the file says it
        value = fallback[name] if given is None else given
        own[key] = json.dumps(list(value) if isinstance(value, tuple) else value)
    for key, value in own.items():
        try:
            config.insert_json5(key, value)
        except zenoh.ZError as exc:  # an endpoint of a protocol this Zenoh does not have
            raise SemplanError(f"Zenoh refuses {key} = {value}: {_zenoh_message(exc)}") from None
    return config


def listened_on(config) -> list[str]:
    """The endpoints a session of ``config`` listens on."""
    return _of_its_mode(config, "listen/endpoints")


def connected_to(config) -> list[str]:
    """The endpoints a session of ``config`` connects to."""
    return _of_its_mode(config, "connect/endpoints")


def _of_its_mode(config, key: str) -> list:
    """A setting that Zenoh lets a file give as one value, or as one per mode: the session's mode's."""
    value = json.loads(config.get_json(key))
    if isinstance(value, dict):
        value = value.get(json.loads(config.get_json("mode")) or "peer") or []
    return list(value)


def exposure(settings: ZenohSettings, config) -> list[str]:
    """Warnings for what a session of ``config`` lets reach it beyond loopback, each saying what restricts it."""
    path = settings.file()
    who = (f"who may connect is what {path} allows" if path else
           "anyone who reaches it may connect and command the robot; restrict it with --zenoh-config")
    warnings = [f"{endpoint} listens beyond loopback: {who} (docs/robots.md, Security)"
                for endpoint in listened_on(config) if beyond_loopback(endpoint)]
    if json.loads(config.get_json("scouting/multicast/enabled")) is not False:
        warnings.append("multicast scouting is on: the session announces itself to the local network and answers"
                        f" its scouts; {who} (docs/robots.md, Security)")
    return warnings


def _user_config(path: str):
    """A Zenoh configuration file as a Zenoh configuration, its paths resolved against its folder."""
    import zenoh

    text = read_user_file(path, kind="Zenoh configuration")

    def error(message: str, at: tuple[int, int] | None, hint: str | None = None) -> SemplanError:
        if at is None:
            return SemplanError(Diagnostic(f"{path}: {message}", hint=hint))
        return SemplanError(Diagnostic(message, SourceSpan(path, *at), hint=hint, source_text=text))

    try:
        config = zenoh.Config.from_json5(text)
    except zenoh.ZError as exc:
        message = _zenoh_message(exc)
        at = re.search(r"--> (\d+):(\d+)", message)
        field_named = re.search(r"`([^`]+)`", message)
        where = (int(at[1]), int(at[2])) if at else _position(text, field_named[1]) if field_named else None
        reason = message.strip().splitlines()[-1].lstrip("= ").strip()
        raise error(f"not a Zenoh configuration: {reason}", where) from None
    size = json.loads(config.get_json(MESSAGE_SIZE_KEY))
    if size > MAX_MESSAGE_BYTES and config.get_json(MESSAGE_SIZE_KEY) != zenoh.Config().get_json(MESSAGE_SIZE_KEY):
        raise error(f"the file sets '{MESSAGE_SIZE_KEY}' to {size}, above semplan's cap", _position(text, "max_message_size"),
                    hint=f"semplan holds every message to {MAX_MESSAGE_BYTES} bytes; a file may only lower it")
    mode = json.loads(config.get_json("mode"))
    if mode is not None and mode not in MODES:
        raise error(f"mode '{mode}' is not one semplan's sessions take", _position(text, "mode"),
                    hint=f"write {' or '.join(MODES)}; a router is zenohd's (or rmw_zenohd's) job")
    folder = Path(path).parent
    for key in PATH_KEYS:
        named = json.loads(config.get_json(key))
        if isinstance(named, str):
            resolved = folder / named
            if not resolved.is_file():
                raise error(f"{key} names {resolved}, which is not a file", _position(text, named))
            config.insert_json5(key, json.dumps(str(resolved)))
    return config


def _position(text: str, word: str) -> tuple[int, int] | None:
    """Line and column of the first ``word`` in ``text`` (Zenoh names a wrong field but not where it is)."""
    found = re.search(rf"(?<![\w-]){re.escape(word)}(?![\w-])", text)
    if found is None:
        return None
    return text.count("\n", 0, found.start()) + 1, found.start() - text.rfind("\n", 0, found.start())


def _zenoh_message(exc: Exception) -> str:
    """Zenoh's message without the source location of its Rust code."""
    return str(exc).split(" at /")[0]


def open_session(settings: ZenohSettings):
    """A session as :func:`session_config` makes it; a port already taken names the option that moves it."""
    return _opened(session_config(settings))


def _opened(config):
    import zenoh

    try:
        return zenoh.open(config)
    except zenoh.ZError as exc:
        message = _zenoh_message(exc)
        if "Address already in use" in message:
            taken = re.search(r"bound to (\S+): \[", message)
            endpoint = taken[1] if taken else ", ".join(listened_on(config))
            raise RobotFault(f"cannot listen on {endpoint}: Address already in use (another robot serve, or a Zenoh router:"
                             f" ROS 2's rmw_zenohd takes 7447); listen on another port with --endpoint (robot serve),"
                             f" the robot file's zenoh 'listen:' or the configuration file's listen endpoints") from None
        raise RobotFault(f"cannot open a Zenoh session ({described(config)}): {message}") from None


def wait_for_anyone(session, reached_at: str, seconds: float, check: str) -> None:
    """Return once ``session`` is linked to a peer or a router; after ``seconds``, close it and fail, saying to ``check``."""
    deadline = time.monotonic() + seconds
    while not list(session.info.peers_zid()) and not list(session.info.routers_zid()):
        if time.monotonic() > deadline:
            session.close()
            raise RobotFault(f"nothing answers at {reached_at} within {seconds:g} s: {check},"
                             " and does it accept this session (docs/robots.md, Security)?")
        time.sleep(0.01)


def described(config) -> str:
    """Where a session of ``config`` connects and listens, for messages."""
    parts = [f"{json.loads(config.get_json('mode')) or 'peer'}"]
    if connected_to(config):
        parts.append(f"connecting to {', '.join(connected_to(config))}")
    if listened_on(config):
        parts.append(f"listening on {', '.join(listened_on(config))}")
    return ", ".join(parts)


def action_key(prefix: str, verb: str, target: str | None) -> str:
    return f"{prefix}/actions/{verb}" + (f"/{target}" if target else "")


# -- the runtime's side -----------------------------------------------------------


class ZenohLink:
    """The runtime's connection to a robot process: latest readings by subscription, actions by query.

    The link holds the robot's lease for as long as it is open: it takes it
    when it connects (a robot driven by another run refuses, :class:`RobotBusy`),
    renews it in the background and gives it back when it closes.
    """

    def __init__(self, settings: ZenohSettings, clock: WallClock, call_timeout: float):
        self.settings, self.clock, self.call_timeout = settings, clock, call_timeout
        config = session_config(settings)
        #: where the robot is looked for, for messages
        self.reached_at = ", ".join(connected_to(config)) or described(config)
        self.where = f"the robot at {self.reached_at} (prefix {settings.prefix})"
        self._lock = threading.Lock()
        self.readings: dict[str, dict] = {}
        self.last_pose: dict | None = None
        #: poses published since the last drain, the newest MAX_PATH_POINTS of them
        self._poses: collections.deque[tuple[float, Pose]] = collections.deque(maxlen=MAX_PATH_POINTS)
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
        #: this run, as the robot's lease names it
        self.run_id = uuid.uuid4().hex
        self._closing = threading.Event()
        self.session = _opened(config)
        self._wait_for_peer()
        prefix = settings.prefix
        self._subscribers = [
            self.session.declare_subscriber(f"{prefix}/sensors/*", self._receiver("sensor", self._keep_reading)),
            self.session.declare_subscriber(f"{prefix}/pose", self._receiver("pose", self._keep_pose)),
        ]
        try:
            lease = self._acquire()
        except RobotFault:
            self._close_session()
            raise
        self.fresh_seq = lease.get("seq", 0)  # no reading from before a reset of the robot for this run
        # renewed three times a lease, within bounds whatever the robot says its lease is
        period = min(max(lease["expires_in"] / 3, MIN_RENEWAL), MAX_RENEWAL)
        self._renewer = threading.Thread(target=self._renew, args=(period,), daemon=True, name="semplan lease renewal")
        self._renewer.start()

    def _wait_for_peer(self) -> None:
        """Fail at once, clearly, when no peer or router answers (rather than at the first reading)."""
        wait_for_anyone(self.session, self.reached_at, self.call_timeout, "is the robot process running")

    def _lease_key(self) -> str:
        return f"{self.settings.prefix}/lease"

    def _acquire(self) -> dict:
        """Take the robot's lease; a peer that has not yet declared its queryables is asked again until the call time limit."""
        key = self._lease_key()
        deadline = time.monotonic() + self.call_timeout
        while True:
            try:
                lease = self.query(key, encode("lease", op="acquire", run=self.run_id), "lease_status")
                if lease["run"] != self.run_id:
                    raise RobotBusy(f"{key}: the robot granted its lease to run {lease['run']}, not to this run")
                return lease
            except RobotBusy:
                raise
            except RobotFault as fault:
                if time.monotonic() > deadline:
                    raise RobotFault(f"{fault} (a robot over Zenoh answers {key}: docs/robots.md)") from None
            time.sleep(0.05)

    def _renew(self, period: float) -> None:
        """Renew the lease until the link closes; a robot that ended it is the fault the next call raises."""
        while not self._closing.wait(period):
            try:
                self.query(self._lease_key(), encode("lease", op="renew", run=self.run_id), "lease_status")
            except RobotBusy as lost:
                self._bad = f"the robot ended this run's lease: {lost}"
                return
            except RobotFault:  # silence: the next call of the run says so
                continue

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
        if data["name"] in self.readings or len(self.readings) < MAX_SENSORS:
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

    def query(self, key: str, payload: str, kind: str = "status", timeout: float | None = None) -> dict:
        """One request, its first reply; silence or an error reply is a RobotFault (RobotBusy: the lease is another run's)."""
        try:
            replies = self.session.get(key, payload=payload, timeout=timeout or self.call_timeout)
            for reply in replies:
                if reply.ok is None:
                    raise _refusal(key, reply.err.payload.to_bytes())
                return check_message(kind, reply.ok.payload.to_bytes(), key)
        except RobotFault:
            raise
        except Exception as exc:  # zenoh raises its own errors for a closed or broken session
            raise RobotFault(f"{key}: {type(exc).__name__}: {exc}") from None
        raise RobotFault(f"no answer on {key} from {self.where} within {timeout or self.call_timeout:g} s:"
                         " is the robot process running?")

    def start(self, verb: str, target: str | None) -> ZenohAction:
        action = ZenohAction(self, action_key(self.settings.prefix, verb, target), uuid.uuid4().hex)
        action.request("start")
        return action

    def stop(self) -> None:
        self.query(f"{self.settings.prefix}/stop", encode("stop", run=self.run_id), "stop")

    def world(self) -> dict | None:
        """The robot's own record of the world, if it keeps one (optional, so it gets a second at most)."""
        try:
            return self.query(f"{self.settings.prefix}/world", encode("world_request", run=self.run_id), "world",
                              timeout=min(self.call_timeout, WORLD_TIMEOUT))
        except RobotFault:
            return None

    def finished(self, status: dict) -> None:
        """An action ended: later readings must show its effect; keep what it says it saw."""
        path = status.get("path") or []
        entered_at = status.get("entered_at", [])
        if any(not 0 <= at < len(path) for at in entered_at) or len(entered_at) > len(status.get("regions_entered", [])):
            raise RobotFault(f"the status of action {status['id']} has entered_at {entered_at[:10]} that do not index its"
                             f" path of {len(path)} points, one for each region entered")
        with self._lock:
            self.fresh_seq = max(self.fresh_seq, int(status.get("seq", 0)))
            self.quiet = bool(status.get("quiet", False))
            if path:
                self._poses.clear()
                now = self.clock.now()
                first = path[0][0]
                self._extra.samples.extend((min(now, self.action_start + t - first), (x, y)) for t, x, y in path)
            offset = len(self._extra.samples) - len(path)
            self._extra.entered_at.extend(offset + at for at in entered_at)
            self._extra.regions_entered.extend(status.get("regions_entered", []))
            self._extra.events.extend(status.get("events", []))

    def drain(self) -> tuple[Observation, bool]:
        """What came in since the last call, and whether it has the robot's own path (then regions come with it)."""
        with self._lock:
            seen = self._extra
            has_path = bool(seen.samples)
            seen.samples = seen.samples + list(self._poses)
            self._poses.clear()
            self._extra = Observation()
        return seen, has_path

    def close(self) -> None:
        """Give the lease back (a robot that no longer answers lets it lapse) and close the session."""
        self._closing.set()
        self._renewer.join(self.call_timeout)
        try:
            self.query(self._lease_key(), encode("lease", op="release", run=self.run_id), "lease_status",
                       timeout=min(self.call_timeout, WORLD_TIMEOUT))
        except RobotFault:
            pass
        self._close_session()

    def _close_session(self) -> None:
        try:
            for subscriber in self._subscribers:
                subscriber.undeclare()
            self.session.close()
        except Exception:  # a session already broken has nothing left to close
            pass


def _refusal(key: str, payload: bytes) -> RobotFault:
    """An error reply as a fault: its "error" text, cut short; RobotBusy when the robot refuses this run its lease."""
    try:
        data = parse_payload(payload, key, "error")
    except RobotFault:
        data = None
    if isinstance(data, dict):
        text, busy = str(data.get("error", data)), data.get("busy") is True
    else:
        text, busy = bytes(payload[:500]).decode("utf-8", errors="replace"), False
    return (RobotBusy if busy else RobotFault)(f"{key}: the robot answered with an error: {text[:500]}")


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
        data = link.query(self.key, encode("request", op=op, id=self.id, run=link.run_id, step=link.step,
                                           believed=link.believed))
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
    """Serve ``robot`` (a SimRobot) over Zenoh to one run at a time; actions are played out ``speedup`` times faster.

    ``speedup=None`` answers at once. The simulated house carries out an action
    when it is started; playing it out only delays the answer and moves the
    published pose along the path, so a cancel ends the play-out but not the
    action (docs/robots.md).

    A run takes the house's lease before anything else and holds it while it
    is heard from at least every ``lease`` seconds; every request of another
    run, or of none, is refused with an error reply. A run that takes the
    lease after an earlier one finds the house reset to its initial state.
    """

    #: wall-clock seconds between two publications of every sensor and the pose
    REPUBLISH = 0.1

    def __init__(self, robot, settings: ZenohSettings, speedup: float | None = None, lease: float = DEFAULT_LEASE):
        self.robot, self.settings, self.speedup, self.lease = robot, settings, speedup, lease
        self.inputs = robot.published_inputs()
        self.seq = itertools.count(1)
        self.current_seq = 0
        self.step = 0
        self.actions: dict[str, _Served] = {}
        #: the run holding the lease, when it took it and when it was last heard from (monotonic seconds)
        self.holder: str | None = None
        self.taken_at = self.heard_at = 0.0
        #: runs that have taken the lease so far; after the first, each finds the house reset
        self.runs = 0
        self._lock = threading.RLock()
        self._closing = threading.Event()
        self.session = open_session(dataclasses.replace(settings, serves=True))
        prefix = settings.prefix
        self.publishers = {v.name: self.session.declare_publisher(f"{prefix}/sensors/{v.name}") for v in self.inputs}
        self.pose_publisher = self.session.declare_publisher(f"{prefix}/pose")
        self.queryables = [
            self.session.declare_queryable(f"{prefix}/lease", self._guard(self._on_lease)),
            self.session.declare_queryable(f"{prefix}/actions/**", self._guard(self._on_action)),
            self.session.declare_queryable(f"{prefix}/stop", self._guard(self._on_stop)),
            self.session.declare_queryable(f"{prefix}/world", self._guard(self._on_world)),
        ]
        robot.begin_step(0)
        self._changed()
        self._ticker = threading.Thread(target=self._republish, name="semplan robot publisher", daemon=True)
        self._ticker.start()

    def _guard(self, handler):
        """Every request gets an answer: a bad one an error reply saying why, never a traceback and silence."""

        def answer(query) -> None:
            if self._closing.is_set():
                return
            try:
                handler(query)
                return
            except RobotBusy as refused:
                error = {"error": str(refused), "busy": True}
            except RobotFault as fault:
                error = {"error": str(fault)}
            except Exception as exc:  # a request no check foresaw still gets an answer, not a traceback and silence
                error = {"error": f"{query.key_expr}: the robot could not carry out this request: {type(exc).__name__}: {exc}"}
            try:
                query.reply_err(json.dumps(error))
            except Exception:  # the session closed while answering (shutdown)
                pass

        return answer

    def _payload(self, query, kind: str) -> dict:
        return check_message(kind, query.payload.to_bytes() if query.payload is not None else b"", str(query.key_expr))

    # -- the lease --------------------------------------------------------------

    def _current_holder(self) -> str | None:
        """The run holding the lease, if it was heard from within the last ``lease`` seconds."""
        if self.holder is not None and time.monotonic() - self.heard_at > self.lease:
            self.holder = None
        return self.holder

    def _held_by(self, request: dict, key: str) -> None:
        """Only the lease's holder commands the house; hearing from it keeps its lease."""
        holder = self._current_holder()
        if request["run"] != holder:
            raise RobotBusy(f"{key}: " + (self._busy() if holder else
                                          f"run {request['run']} does not hold this robot's lease (a lease lapses"
                                          f" after {self.lease:g} s without word from its run)"))
        self.heard_at = time.monotonic()

    def _busy(self) -> str:
        now = time.monotonic()
        return (f"this robot is driven by another run (it took the lease {now - self.taken_at:.1f} s ago and was last heard"
                f" from {now - self.heard_at:.1f} s ago; a lease lapses after {self.lease:g} s without word from its run)")

    def _on_lease(self, query) -> None:
        key = str(query.key_expr)
        request = self._payload(query, "lease")
        reset = False
        with self._lock:
            if request["op"] == "acquire" and request["run"] != self._current_holder():
                if self.holder is not None:
                    raise RobotBusy(f"{key}: {self._busy()}")
                reset = self.runs > 0
                if reset:
                    self._reset()
                self.holder, self.runs = request["run"], self.runs + 1
                self.taken_at = self.heard_at = time.monotonic()
            self._held_by(request, key)
            if request["op"] == "release":
                self.holder = None
            query.reply(key, encode("lease_status", run=request["run"], expires_in=self.lease, reset=reset,
                                    seq=self.current_seq))

    def _reset(self) -> None:
        """The house as it was before the first run: a second run meets the world the first one did."""
        self.robot.reset()
        self.actions.clear()
        self.step = 0
        self.robot.begin_step(0)
        self._changed()

    # -- requests -----------------------------------------------------------------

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
            raise RobotFault(f"{key}: not an action key (<prefix>/actions/<verb> or <prefix>/actions/<verb>/<target>)")
        verb, target = parts[1], (parts[2] if len(parts) == 3 else None)
        request = self._payload(query, "request")
        with self._lock:
            self._held_by(request, key)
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
        self.robot.check_action(verb, target)
        if request["id"] in self.actions:
            raise RobotFault(f"action {request['id']} was started already")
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
        request = self._payload(query, "stop")
        with self._lock:
            self._held_by(request, str(query.key_expr))
            for served in self.actions.values():
                served.done_at = min(served.done_at, time.monotonic())
            query.reply(str(query.key_expr), encode("stop", run=request["run"]))

    def _on_world(self, query) -> None:
        request = self._payload(query, "world_request")
        with self._lock:
            self._held_by(request, str(query.key_expr))
            history = {k: [list(item) for item in v] for k, v in self.robot.history().items()}
            query.reply(str(query.key_expr), json.dumps({"version": 1, "world": self.robot.world_record(), **history}))

    def close(self) -> None:
        """Stop answering first, so that requests still queued at shutdown end quietly.

        The lock is not taken: closing may wait for the callbacks under way,
        and one of them may be waiting for the lock.
        """
        self._closing.set()
        self._ticker.join(1.0)
        for queryable in self.queryables:
            queryable.undeclare()
        self.session.close()
