"""A robot file's ROS 2 handlers: Nav2 moves, sensor topics, Trigger services, the pose, over rmw_zenoh.

A robot file with a ``ros2:`` section maps handlers to ROS 2 (docs/robots.md, "ROS 2 and Nav2"):

- ``move: ros2 navigate /navigate_to_pose``: a move to R is a NavigateToPose goal
  at a pose in R (the robot file's ``goals:`` pose for R, else the point of R
  the simulated house's moves aim at, from the floorplan), cancelled with the
  action's cancel service;
- ``open: ros2 service /doors/{target}/open``: a std_srvs/Trigger call,
  ``{target}`` replaced by the action's target; success or failure as it answers;
- ``has_beer: ros2 topic /has_beer``: the last std_msgs message (Bool by default) on the topic;
- ``pose: ros2 topic /amcl_pose``: the last PoseWithCovarianceStamped (or a
  PoseStamped, an Odometry) in the robot file's frame; or ``pose: ros2 tf
  base_link``: the robot's frame in the map's, through the transforms of /tf
  and /tf_static;
- ``stop: ros2 cancel /navigate_to_pose``: cancel the goals this run sent.

The session is the robot file's ``zenoh:`` one (semplan.runtime.zenoh_link):
without it, a peer that connects to the rmw_zenoh router on this machine
(semplan.runtime.config gives it) and listens on nothing, with rmw_zenoh's
scouting. With ``use_sim_time: true`` the run's clock is ``/clock``.
"""

from __future__ import annotations

import math
import re
import threading
import time
import uuid
from dataclasses import dataclass, field

from yaml.nodes import Node as YamlNode

from semplan.errors import Diagnostic, SemplanError
from semplan.runtime.robot import CANCELLED, FAILED, RUNNING, SUCCEEDED, ActionStatus, Pose, RobotFault, WallClock
from semplan.runtime.zenoh_link import (
    ZenohSettings,
    connected_to,
    described,
    open_session,
    session_config,
    wait_for_anyone,
)
from semplan.world.yamlnodes import YamlSource, suggest

#: where the ROS 2 session connects when the robot file has no zenoh: settings: rmw_zenoh's router on this machine
DEFAULT_ROUTER = "tcp/127.0.0.1:7447"
NAVIGATE_ACTION = "nav2_msgs/action/NavigateToPose"
TRIGGER = "std_srvs/srv/Trigger"
CANCEL_GOAL = "action_msgs/srv/CancelGoal"
CLOCK = "rosgraph_msgs/msg/Clock"
POSE_TYPES = ("geometry_msgs/msg/PoseWithCovarianceStamped", "geometry_msgs/msg/PoseStamped", "nav_msgs/msg/Odometry")
SENSOR_TYPES = tuple(f"std_msgs/msg/{name}" for name in (
    "Bool", "Int8", "Int16", "Int32", "Int64", "UInt8", "UInt16", "UInt32", "UInt64", "String"))
TF_TYPE = "tf2_msgs/msg/TFMessage"
TF_TOPICS = ("/tf", "/tf_static")
#: the most transforms chained from the robot's frame to the map's (a cycle in a broken tree ends there)
MAX_TF_DEPTH = 32
#: a TF frame id, as tf2 takes them
FRAME_ID = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_/.-]*")
#: what each place of a robot file may map to ROS 2, and the default type of its topic
BINDINGS = {
    "pose": (("topic", "tf"), POSE_TYPES),
    "stop": (("cancel",), ()),
    "sensor": (("topic",), SENSOR_TYPES),
    "move": (("navigate",), ()),
    "action": (("service",), ()),
}
ROS2_KEYS = ("domain_id", "namespace", "node", "use_sim_time", "frame", "goals")
#: seconds one get_result query waits before it is asked again (Nav2 answers it when the goal ends)
RESULT_WAIT = 5.0


@dataclass(frozen=True)
class Ros2Settings:
    domain_id: int = 0
    namespace: str = "/"
    node: str = "semplan"
    use_sim_time: bool = False
    #: the frame of goals and of the pose: the map's
    frame: str = "map"
    #: region -> (x, y, yaw) goal of a move into it, instead of the floorplan's point
    goals: dict = field(default_factory=dict)
    #: region -> (the span of its name, the span of its pose) in the robot file, for check_goals
    goal_spans: dict = field(default_factory=dict, compare=False, repr=False)


@dataclass(frozen=True)
class Ros2Binding:
    """One handler mapped to ROS 2: ``how`` is topic, navigate, service or cancel; ``name`` may hold ``{target}``."""

    how: str
    name: str
    type_name: str | None = None

    def resolved(self, target: str | None) -> str:
        return self.name.replace("{target}", target or "")


def parse_ros2_section(src: YamlSource, node: YamlNode) -> Ros2Settings:
    """The ``ros2:`` section of a robot file, every mistake at its line."""
    from semplan.runtime.ros2_wire import NAME_TOKEN, name_problem

    entries = src.mapping(node, "ros2", ROS2_KEYS)
    values: dict = {}
    if "domain_id" in entries:
        domain = src.number(entries["domain_id"], "domain_id")
        if domain != int(domain) or not 0 <= domain <= 232:
            raise src.error(entries["domain_id"], "domain_id is a whole number from 0 to 232, as ROS_DOMAIN_ID")
        values["domain_id"] = int(domain)
    if "namespace" in entries:
        namespace = src.string(entries["namespace"], "namespace")
        if namespace != "/" and (not namespace.startswith("/") or name_problem(namespace)):
            raise src.error(entries["namespace"], f"'{namespace}' is not a ROS 2 namespace", hint="e.g. / or /robot1")
        values["namespace"] = namespace
    if "node" in entries:
        values["node"] = src.string(entries["node"], "node")
        if not NAME_TOKEN.fullmatch(values["node"]):
            raise src.error(entries["node"], f"'{values['node']}' is not a ROS 2 node name", hint="e.g. semplan")
    if "use_sim_time" in entries:
        values["use_sim_time"] = src.boolean(entries["use_sim_time"], "use_sim_time")
    if "frame" in entries:
        values["frame"] = src.string(entries["frame"], "frame")
    if "goals" in entries:
        goals = list(src.entries(entries["goals"], "goals"))
        values["goals"] = {region: _goal_pose(src, item, region) for region, _, item in goals}
        values["goal_spans"] = {region: (src.span(key), src.span(item)) for region, key, item in goals}
    return Ros2Settings(**values)


def check_goals(settings: Ros2Settings, floorplan, robot_text: str) -> None:
    """Each ``goals:`` pose names a region of the floorplan and lies in it (A(x, y) is that region).

    Else a typo would be a goal no move ever uses, and a misplaced pose a move
    that always ends in the wrong region; both are refused before anything moves.
    """
    if floorplan is None:
        return
    names = [region.name for region in floorplan.regions]
    problems = []
    for region, (x, y, _) in settings.goals.items():
        name_span, pose_span = settings.goal_spans[region]
        if region not in names:
            problems.append(Diagnostic(f"a goal for '{region}', which is no region of the map", name_span,
                                       hint=suggest(region, names, "the map has"), source_text=robot_text))
        elif (where := floorplan.abstraction(x, y)) != region:
            lies = f"in {where}" if where else "outside every region"
            problems.append(Diagnostic(f"the goal of {region} at ({x:g}, {y:g}) lies {lies}, so a move there would end "
                                       f"outside {region}", pose_span, source_text=robot_text,
                                       hint=f"a point of {region} that is in no smaller region inside it"))
    if problems:
        raise SemplanError(problems)


def _goal_pose(src: YamlSource, node: YamlNode, region: str) -> tuple[float, float, float]:
    items = src.sequence(node, f"the goal of {region}")
    if len(items) != 3:
        raise src.error(node, f"the goal of {region} is [x, y, yaw] in the map frame (metres, radians)")
    x, y, yaw = (float(src.number(item, f"the goal of {region}")) for item in items)
    return (x, y, yaw)


def parse_binding(src: YamlSource, node: YamlNode, text: str, place: str) -> Ros2Binding:
    """``ros2 <how> <name> [<type>]`` of a handler at ``place`` (pose, stop, sensor, move or action)."""
    from semplan.runtime.ros2_wire import name_problem

    words = text.split()
    allowed, types = BINDINGS[place]
    example = {"pose": "ros2 topic /amcl_pose, or ros2 tf base_link", "stop": "ros2 cancel /navigate_to_pose",
               "sensor": "ros2 topic /has_beer", "move": "ros2 navigate /navigate_to_pose",
               "action": "ros2 service /doors/{target}/open"}[place]
    if len(words) not in (3, 4) or words[1] not in allowed or (len(words) == 4 and words[1] != "topic"):
        raise src.error(node, f"'{text}' is not a ROS 2 handler for a {place}",
                        hint=f"write {example} ({' or '.join(allowed)})")
    how, name = words[1], words[2]
    if how == "tf":
        if not FRAME_ID.fullmatch(name.lstrip("/")):
            raise src.error(node, f"'{name}' is not a TF frame id", hint="the robot's frame, e.g. base_link")
        return Ros2Binding(how, name.lstrip("/"))
    problem = name_problem(name.replace("{target}", "target"))
    if problem:
        raise src.error(node, problem)
    type_name = words[3] if len(words) == 4 else (types[0] if types else None)
    if types and type_name not in types:
        raise src.error(node, f"a {place} topic of type '{type_name}' cannot be read", hint=f"one of {', '.join(types)}")
    return Ros2Binding(how, name, type_name)


def _quaternion_yaw(q) -> float:
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def compose(first: tuple[float, float, float], then: tuple[float, float, float]) -> tuple[float, float, float]:
    """The planar transform ``first`` followed by ``then`` (each x, y, yaw of a child frame in its parent's)."""
    x, y, yaw = first
    return (x + math.cos(yaw) * then[0] - math.sin(yaw) * then[1],
            y + math.sin(yaw) * then[0] + math.cos(yaw) * then[1], yaw + then[2])


def pose_of(msg) -> tuple[float, float, float, str]:
    """(x, y, yaw, frame) of a PoseWithCovarianceStamped, PoseStamped or Odometry."""
    pose = msg.pose.pose if hasattr(msg.pose, "pose") else msg.pose
    return float(pose.position.x), float(pose.position.y), _quaternion_yaw(pose.orientation), msg.header.frame_id


def pose_stamped(x: float, y: float, yaw: float, frame: str, seconds: float):
    from semplan.runtime.ros2_wire import message, stamp

    return message("geometry_msgs/msg/PoseStamped",
                   header=message("std_msgs/msg/Header", stamp=stamp(seconds), frame_id=frame),
                   pose=message("geometry_msgs/msg/Pose",
                                position=message("geometry_msgs/msg/Point", x=x, y=y, z=0.0),
                                orientation=message("geometry_msgs/msg/Quaternion", x=0.0, y=0.0,
                                                    z=math.sin(yaw / 2), w=math.cos(yaw / 2))))


def goal_uuid(goal_id: bytes):
    import numpy as np

    from semplan.runtime.ros2_wire import message

    return message("unique_identifier_msgs/msg/UUID", uuid=np.frombuffer(goal_id, dtype=np.uint8).copy())


class Ros2Link:
    """The runtime's side of a ROS 2 robot: one node on one Zenoh session, the last message of every topic it reads."""

    def __init__(self, settings: Ros2Settings, bindings: list[Ros2Binding], floorplan, call_timeout: float,
                 session: ZenohSettings):
        from semplan.runtime.ros2_wire import Node, typestore

        typestore()  # the type definitions, before any message arrives
        self.settings, self.floorplan, self.call_timeout = settings, floorplan, call_timeout
        self.wall = WallClock()
        self._latest: dict[str, object] = {}
        self._arrived = threading.Condition()
        self._wire_errors: list[str] = []
        self._clock_origin: float | None = None
        self._goals: list[NavigateHandle] = []
        self._clients: dict[tuple[str, str], object] = {}
        #: child frame -> (parent frame, x, y, yaw of the child in the parent), from /tf and /tf_static
        self._transforms: dict[str, tuple[str, tuple[float, float, float]]] = {}
        self.geometry = None
        self.session = open_session(session)
        # no router and no node at the endpoints is said before the run, not as a silent first topic
        config = session_config(session)
        wait_for_anyone(self.session, ", ".join(connected_to(config)) or described(config), call_timeout,
                        "is the rmw_zenoh router running (ros2 run rmw_zenoh_cpp rmw_zenohd), or the robot's nodes")
        self.node = Node(self.session, settings.domain_id, settings.namespace, settings.node)
        topics = {(b.name, b.type_name) for b in bindings if b.how == "topic"}
        if settings.use_sim_time:
            topics.add(("/clock", CLOCK))
        for name, type_name in sorted(topics):
            self.node.subscribe(name, type_name, lambda msg, key=self.qualified(name): self._keep(key, msg),
                                self._wire_error)
        if any(b.how == "tf" for b in bindings):
            for name in TF_TOPICS:
                self.node.subscribe(name, TF_TYPE, self._keep_transforms, self._wire_error)

    # -- topics ------------------------------------------------------------------

    def _keep(self, name: str, msg) -> None:
        with self._arrived:
            self._latest[name] = msg
            self._arrived.notify_all()

    def _keep_transforms(self, msg) -> None:
        with self._arrived:
            for stamped in msg.transforms:
                t = stamped.transform
                self._transforms[stamped.child_frame_id.lstrip("/")] = (
                    stamped.header.frame_id.lstrip("/"), (t.translation.x, t.translation.y, _quaternion_yaw(t.rotation)))
            self._arrived.notify_all()

    def _chained(self, child: str) -> tuple[float, float, float] | None:
        """``child``'s pose in the robot file's frame through the transforms known, or None while a link is missing."""
        target, frame, pose = self.settings.frame.lstrip("/"), child, (0.0, 0.0, 0.0)
        for _ in range(MAX_TF_DEPTH):
            if frame == target:
                return pose
            if frame not in self._transforms:
                return None
            frame, step = self._transforms[frame]
            pose = compose(step, pose)
        return None

    def _wire_error(self, what: str) -> None:
        with self._arrived:
            self._wire_errors.append(what)
            self._arrived.notify_all()

    def qualified(self, name: str) -> str:
        from semplan.runtime.ros2_wire import qualified

        return qualified(name, self.settings.namespace)

    def latest(self, name: str):
        """The last message on ``name``; waits for the first up to the call time limit."""
        name = self.qualified(name)
        with self._arrived:
            self._arrived.wait_for(lambda: name in self._latest or self._wire_errors, self.call_timeout)
            if self._wire_errors:
                raise RobotFault(f"a message that is not what the robot file says: {self._wire_errors[0]}")
            if name not in self._latest:
                raise RobotFault(f"no message on {name} within {self.call_timeout:g} s: is the robot running, and are "
                                 f"the domain id ({self.settings.domain_id}), the namespace and the name right?")
            return self._latest[name]

    def now(self) -> float:
        """Seconds since the run began: on ``/clock`` under use_sim_time, else on the wall clock."""
        if not self.settings.use_sim_time:
            return self.wall.now()
        clock = self.latest("/clock").clock
        seconds = clock.sec + clock.nanosec * 1e-9
        if self._clock_origin is None:
            self._clock_origin = seconds
        return seconds - self._clock_origin

    def read(self, binding: Ros2Binding):
        data = self.latest(binding.name).data
        return bool(data) if binding.type_name == "std_msgs/msg/Bool" else data

    def pose(self, binding: Ros2Binding) -> tuple[float, float, float]:
        if binding.how == "tf":
            return self.tf_pose(binding.name)
        x, y, yaw, frame = pose_of(self.latest(binding.name))
        if frame.lstrip("/") != self.settings.frame.lstrip("/"):
            raise RobotFault(f"the pose on {binding.name} is in the frame '{frame}'; the robot file's frame is "
                             f"'{self.settings.frame}' (give 'frame:' under ros2:, or a pose topic in that frame)")
        return x, y, yaw

    def tf_pose(self, child: str) -> tuple[float, float, float]:
        """The frame ``child`` in the robot file's frame; waits for the transforms up to the call time limit."""
        with self._arrived:
            self._arrived.wait_for(lambda: self._chained(child) is not None or self._wire_errors, self.call_timeout)
            if self._wire_errors:
                raise RobotFault(f"a message that is not what the robot file says: {self._wire_errors[0]}")
            pose = self._chained(child)
            if pose is None:
                known = ", ".join(sorted(f"{parent} -> {frame}" for frame, (parent, _) in self._transforms.items()))
                raise RobotFault(f"no transform from {self.settings.frame} to {child} on /tf or /tf_static within "
                                 f"{self.call_timeout:g} s (transforms heard: {known or 'none'})")
            return pose

    # -- actions -------------------------------------------------------------------

    def unreachable(self, failed: Exception) -> RobotFault:
        """The robot fault of a service that did not answer, or answered what is not its response."""
        return RobotFault(f"{failed}: is the node that serves it running, and are the domain id "
                          f"({self.settings.domain_id}), the namespace and the name right?")

    def client(self, name: str, service_type: str):
        key = (self.qualified(name), service_type)
        if key not in self._clients:
            self._clients[key] = self.node.client(*key)
        return self._clients[key]

    def start(self, binding: Ros2Binding, verb: str, target: str | None, where: tuple[Pose, str | None]):
        if binding.how == "navigate":
            handle = NavigateHandle(self, binding.name, self.goal_pose(str(target), *where), f"go to {target}")
            self._goals.append(handle)
            return handle
        return TriggerHandle(self, binding.resolved(target))

    def goal_pose(self, target: str, pose: Pose, region: str | None) -> tuple[float, float, float]:
        """The robot file's goal for ``target``, else the point of it the simulated house's moves aim at."""
        if target in self.settings.goals:
            return self.settings.goals[target]
        if self.floorplan is None:
            raise RobotFault(f"no goal for a move to {target}: the robot file names no map and no 'goals:' pose for it")
        if self.geometry is None:
            from semplan.motion.regions import PASS_CLEARANCE, MoveGeometry

            self.geometry = MoveGeometry(self.floorplan, PASS_CLEARANCE)
        points = self.geometry.arrival_points(region, target, pose)
        if points:
            x, y = points[0]
        else:
            spot = self.geometry.arrival_space(target).representative_point()
            x, y = float(spot.x), float(spot.y)
        return x, y, math.atan2(y - pose[1], x - pose[0])

    def stop(self, binding: Ros2Binding) -> None:
        """Cancel the goals this run sent to the action of ``binding`` that have not ended."""
        action = self.qualified(binding.name)
        for handle in self._goals:
            if self.qualified(handle.action) == action and not handle.poll().done:
                handle.cancel()

    def close(self) -> None:
        self.node.close()
        self.session.close()


class TriggerHandle:
    """A std_srvs/Trigger call under way; it succeeds or fails as the service answers, and a service that does not
    answer is a robot fault (the robot, or the part of it that serves the call, is not there)."""

    def __init__(self, link: Ros2Link, name: str):
        from semplan.runtime.ros2_wire import WireError, message

        self.status = ActionStatus(RUNNING)
        self.fault: RobotFault | None = None
        self.cancelled = False
        call = link.client(name, TRIGGER)

        def run() -> None:
            try:
                response = call(message(f"{TRIGGER}_Request"), link.call_timeout)
            except (OSError, WireError) as failed:  # OSError: TimeoutError, ConnectionError
                self.fault = link.unreachable(failed)
                return
            note = str(response.message)
            self.status = ActionStatus(SUCCEEDED, note) if response.success else ActionStatus(FAILED, note or f"{name} failed")

        threading.Thread(target=run, name=f"semplan ros2 {name}", daemon=True).start()

    def poll(self) -> ActionStatus:
        if self.cancelled:
            return ActionStatus(CANCELLED, "cancelled")
        if self.fault is not None:
            raise self.fault
        return self.status

    def cancel(self) -> None:
        """A Trigger cannot be taken back: the run stops waiting for it."""
        self.cancelled = True


class NavigateHandle:
    """A NavigateToPose goal: sent, then its result asked for until Nav2 gives it; cancelled through cancel_goal."""

    def __init__(self, link: Ros2Link, action: str, goal: tuple[float, float, float], words: str):
        self.link, self.action, self.goal, self.words = link, action, goal, words
        self.goal_id = uuid.uuid4().bytes
        self.status = ActionStatus(RUNNING, words=words)
        self.fault: RobotFault | None = None
        self._cancel_asked = threading.Event()
        #: set once Nav2 has answered send_goal (or did not): a cancel before then would find no goal to cancel
        self._sent = threading.Event()
        threading.Thread(target=self._run, name=f"semplan ros2 {action}", daemon=True).start()

    def _service(self, part: str, service_type: str):
        return self.link.client(f"{self.action}/_action/{part}", service_type)

    def _run(self) -> None:
        from semplan.runtime.ros2_wire import (
            STATUS_CANCELED,
            STATUS_SUCCEEDED,
            TERMINAL_STATUSES,
            WireError,
            message,
        )

        link = self.link
        x, y, yaw = self.goal
        goal = message(f"{NAVIGATE_ACTION}_Goal", pose=pose_stamped(x, y, yaw, link.settings.frame, time.time()),
                       behavior_tree="")
        request = message(f"{NAVIGATE_ACTION}_SendGoal_Request", goal_id=goal_uuid(self.goal_id), goal=goal)
        try:
            try:
                accepted = self._service("send_goal", f"{NAVIGATE_ACTION}_SendGoal")(request, link.call_timeout).accepted
            finally:
                self._sent.set()
            if not accepted:
                self._end(FAILED, f"{self.action} rejected the goal ({x:.2f}, {y:.2f})")
                return
            asking = message(f"{NAVIGATE_ACTION}_GetResult_Request", goal_id=goal_uuid(self.goal_id))
            get_result = self._service("get_result", f"{NAVIGATE_ACTION}_GetResult")
            response = None
            while response is None or response.status not in TERMINAL_STATUSES:
                if self.fault is not None:  # a cancel Nav2 did not answer: the run ends on that fault
                    return
                try:
                    response = get_result(asking, RESULT_WAIT)
                except TimeoutError:
                    continue  # still navigating: Nav2 answers when the goal ends
        except (OSError, WireError) as failed:  # OSError: TimeoutError, ConnectionError
            self.fault = link.unreachable(failed)
            return
        if response.status == STATUS_SUCCEEDED:
            self._end(SUCCEEDED, "")
        elif response.status == STATUS_CANCELED:
            self._end(CANCELLED, "cancelled")
        else:  # STATUS_ABORTED, the one terminal status left
            result = response.result
            self._end(FAILED, f"Nav2 aborted the goal (error {result.error_code}{': ' + result.error_msg if result.error_msg else ''})")

    def _end(self, state: str, note: str) -> None:
        self.status = ActionStatus(state, note, words=self.words)

    def poll(self) -> ActionStatus:
        if self.fault is not None:
            raise self.fault
        return self.status

    def cancel(self) -> None:
        """Ask Nav2 to cancel the goal and wait for its answer, so that a run that ends next has been heard;
        the result then says CANCELED (or that the goal had ended anyway)."""
        if self._cancel_asked.is_set():
            return
        self._cancel_asked.set()
        self._sent.wait(self.link.call_timeout)
        if self.status.done or self.fault is not None:  # rejected, or Nav2 never answered: nothing runs
            return
        from semplan.runtime.ros2_wire import WireError, message, stamp

        info = message("action_msgs/msg/GoalInfo", goal_id=goal_uuid(self.goal_id), stamp=stamp(0.0))
        try:
            self._service("cancel_goal", CANCEL_GOAL)(message(f"{CANCEL_GOAL}_Request", goal_info=info), self.link.call_timeout)
        except (OSError, WireError) as failed:  # OSError: TimeoutError, ConnectionError
            self.fault = self.link.unreachable(failed)
            raise self.fault from None
