"""A stand-in for a Nav2 robot on rmw_zenoh, for tests: what `semplan run` meets on the ROS 2 side.

It plays, on one Zenoh session in rmw_zenoh's wire conventions and CDR
(semplan.runtime.ros2_wire):

- Nav2's NavigateToPose action server on /navigate_to_pose (send_goal,
  get_result held until the goal ends, cancel_goal, feedback and status
  topics), driving a simulated pose along a roadmap path at the map's robot
  speed; a goal no path reaches (a closed door) is aborted;
- /amcl_pose (PoseWithCovarianceStamped in the map frame), latched and sent
  only when the pose changes, as AMCL sends it, and, with --sim-time, /clock
  running --speedup times faster than the wall clock;
- /tf_static (map -> odom, latched) and /tf (odom -> base_link, every tick):
  base_link in the map frame is the pose of /amcl_pose;
- /house/<door>_open and /house/has_beer (std_msgs/Bool), latched and sent when they change;
- /house/open_<door> and /house/grab_<object> (std_srvs/Trigger), which work
  only where the robot can reach the door or the object.

    python tests/ros2_peer.py MAP (--endpoint tcp/127.0.0.1:PORT | --router tcp/127.0.0.1:PORT) [--sim-time] [--speedup K]

It listens on --endpoint, or, as rmw_zenoh's sessions do, connects to the
router at --router and listens on a loopback port the system picks; it
prints "ready" once everything is declared.
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

from semplan.motion.roadmap import Roadmap
from semplan.runtime.ros2 import NAVIGATE_ACTION, TRIGGER, goal_uuid, pose_of, pose_stamped
from semplan.runtime.ros2_wire import (
    STATUS_ABORTED,
    STATUS_CANCELED,
    STATUS_EXECUTING,
    STATUS_SUCCEEDED,
    Node,
    message,
    stamp,
)
from semplan.runtime.zenoh_link import ZenohSettings, open_session
from semplan.world.loader import load_floorplan

TICK = 0.05  # simulated seconds per step of the simulation
#: odom in the map frame (x, y, yaw): where the odometry began, away from the map's origin
MAP_TO_ODOM = (0.5, -0.3, 0.2)


class House:
    """The simulated robot and its world, one lock for all of it."""

    def __init__(self, floorplan, node: Node, speedup: float, sim_time: bool):
        self.floorplan, self.node, self.speedup, self.sim_time = floorplan, node, speedup, sim_time
        self.roadmap = Roadmap.build(floorplan, samples=800, k=12, seed=0)
        self.lock = threading.Lock()
        self.clock = 1000.0  # simulated seconds: a /clock that does not start at 0
        self.x, self.y = floorplan.robot.start
        self.yaw = 0.0
        self.open = {d.name: d.initially_open for d in floorplan.doors} | {
            c.name: c.initially_open for c in floorplan.containers}
        self.held: set[str] = set()
        self.goal = None  # (goal id, the path's points still ahead, or None when no path reaches the goal)
        #: goal id -> (status, the get_result requests waiting for the end)
        self.results: dict[bytes, tuple[int, list]] = {}
        self.publish_pose = node.publisher("/amcl_pose", "geometry_msgs/msg/PoseWithCovarianceStamped", latched=True)
        self.publish_clock = node.publisher("/clock", "rosgraph_msgs/msg/Clock")
        self.publish_tf = node.publisher("/tf", "tf2_msgs/msg/TFMessage")
        self.publish_tf_static = node.publisher("/tf_static", "tf2_msgs/msg/TFMessage", latched=True)
        self.publish_feedback = node.publisher("/navigate_to_pose/_action/feedback", f"{NAVIGATE_ACTION}_FeedbackMessage")
        self.publish_status = node.publisher("/navigate_to_pose/_action/status", "action_msgs/msg/GoalStatusArray")
        self.sensors = {f"{name}_open": node.publisher(f"/house/{name}_open", "std_msgs/msg/Bool", latched=True)
                        for name in self.open}
        self.sensors |= {f"has_{o.name}": node.publisher(f"/house/has_{o.name}", "std_msgs/msg/Bool", latched=True)
                         for o in floorplan.objects}
        base = "/navigate_to_pose/_action"
        node.service(f"{base}/send_goal", f"{NAVIGATE_ACTION}_SendGoal", self.send_goal)
        node.service(f"{base}/get_result", f"{NAVIGATE_ACTION}_GetResult", self.get_result)
        node.service(f"{base}/cancel_goal", "action_msgs/srv/CancelGoal", self.cancel_goal)
        for name in self.open:
            node.service(f"/house/open_{name}", TRIGGER, lambda _, respond, n=name: respond(self.open_thing(n)))
        for thing in floorplan.objects:
            node.service(f"/house/grab_{thing.name}", TRIGGER, lambda _, respond, o=thing: respond(self.grab(o)))

    # -- the action server ----------------------------------------------------------

    def send_goal(self, request, respond) -> None:
        x, y, _, frame = pose_of(request.goal.pose)
        goal_id = bytes(request.goal_id.uuid)
        with self.lock:
            closed = [name for name, is_open in self.open.items() if not is_open]
            path = self.roadmap.plan((self.x, self.y), (x, y), closed) if frame == "map" else None
            accepted = frame == "map"
            if accepted:
                if self.goal is not None:  # a new goal preempts the old one, as Nav2's does
                    self._finish(STATUS_ABORTED)
                self.results[goal_id] = (STATUS_EXECUTING, [])
                self.goal = (goal_id, None if path is None else list(map(tuple, path.points[1:])))
            respond(message(f"{NAVIGATE_ACTION}_SendGoal_Response", accepted=accepted, stamp=stamp(self.clock)))
            self._status()

    def get_result(self, request, respond) -> None:
        goal_id = bytes(request.goal_id.uuid)
        with self.lock:
            state, waiting = self.results.get(goal_id, (STATUS_ABORTED, []))
            if state in (STATUS_SUCCEEDED, STATUS_CANCELED, STATUS_ABORTED):
                respond(self._result(state))
            else:
                waiting.append(respond)

    def cancel_goal(self, request, respond) -> None:
        goal_id = bytes(request.goal_info.goal_id.uuid)
        with self.lock:
            running = self.goal is not None and (goal_id == self.goal[0] or not any(goal_id))
            code = 0 if running else 3  # ERROR_NONE, or ERROR_GOAL_TERMINATED
            info = [message("action_msgs/msg/GoalInfo", goal_id=goal_uuid(self.goal[0]), stamp=stamp(self.clock))] if code == 0 else []
            respond(message("action_msgs/srv/CancelGoal_Response", return_code=code, goals_canceling=info))
            if code == 0:
                self._finish(STATUS_CANCELED)

    def _result(self, state: int):
        error = 0 if state != STATUS_ABORTED else 999
        result = message(f"{NAVIGATE_ACTION}_Result", error_code=error, error_msg="no path" if error else "")
        return message(f"{NAVIGATE_ACTION}_GetResult_Response", status=state, result=result)

    def _finish(self, state: int) -> None:
        goal_id = self.goal[0]
        self.goal = None
        self._publish_pose()  # where it stopped, before the result says so
        waiting = self.results[goal_id][1]
        self.results[goal_id] = (state, [])
        for respond in waiting:
            respond(self._result(state))
        self._status()

    def _status(self) -> None:
        statuses = [message("action_msgs/msg/GoalStatus",
                            goal_info=message("action_msgs/msg/GoalInfo", goal_id=goal_uuid(goal_id), stamp=stamp(self.clock)),
                            status=state) for goal_id, (state, _) in self.results.items()]
        self.publish_status(message("action_msgs/msg/GoalStatusArray", status_list=statuses))

    # -- doors and objects -----------------------------------------------------------

    def _here(self) -> str | None:
        return self.floorplan.abstraction(self.x, self.y)

    def open_thing(self, name: str):
        with self.lock:
            door = next((d for d in self.floorplan.doors if d.name == name), None)
            reach = door.joins if door is not None else (self.floorplan.container(name).region,)
            ok = self._here() in reach
            if ok:
                self.open[name] = True
                self.sensors[f"{name}_open"](message("std_msgs/msg/Bool", data=True))
            return message(f"{TRIGGER}_Response", success=ok, message="" if ok else f"{name} is out of reach")

    def grab(self, thing):
        with self.lock:
            container = next((c for c in self.floorplan.containers if thing.name in c.holds), None)
            region = container.region if container is not None else thing.location
            ok = self._here() == region and (container is None or self.open[container.name])
            if ok:
                self.held.add(thing.name)
                self.sensors[f"has_{thing.name}"](message("std_msgs/msg/Bool", data=True))
            return message(f"{TRIGGER}_Response", success=ok, message="" if ok else f"the {thing.name} is out of reach")

    # -- the simulation ----------------------------------------------------------------

    def _publish_pose(self) -> None:
        stamped = pose_stamped(self.x, self.y, self.yaw, "map", self.clock)
        covariance = message("geometry_msgs/msg/PoseWithCovariance", pose=stamped.pose, covariance=np.zeros(36))
        self.publish_pose(message("geometry_msgs/msg/PoseWithCovarianceStamped", header=stamped.header, pose=covariance))

    def _publish_odometry(self) -> None:
        ox, oy, oyaw = MAP_TO_ODOM  # base_link in odom: the pose seen from where the odometry began
        dx, dy = self.x - ox, self.y - oy
        in_odom = (math.cos(oyaw) * dx + math.sin(oyaw) * dy, -math.sin(oyaw) * dx + math.cos(oyaw) * dy, self.yaw - oyaw)
        self.publish_tf(message("tf2_msgs/msg/TFMessage", transforms=[transform("odom", "base_link", in_odom, self.clock)]))

    def announce(self) -> None:
        """The pose and every sensor once, at the start: latched, so a run that comes later still reads them."""
        with self.lock:
            self.publish_tf_static(message("tf2_msgs/msg/TFMessage", transforms=[transform("map", "odom", MAP_TO_ODOM, self.clock)]))
            self._publish_pose()
            for name, publish in self.sensors.items():
                value = self.open[name[:-5]] if name.endswith("_open") else name[4:] in self.held
                publish(message("std_msgs/msg/Bool", data=value))

    def tick(self) -> None:
        with self.lock:
            self.clock += TICK
            if self.sim_time:
                self.publish_clock(message("rosgraph_msgs/msg/Clock", clock=stamp(self.clock)))
            if self.goal is not None:
                self._drive()
            self._publish_odometry()  # /tf all the time, as an odometry node sends it

    def _drive(self) -> None:
        goal_id, path = self.goal
        if path is None:
            self._finish(STATUS_ABORTED)
            return
        step = self.floorplan.robot.speed * TICK
        while path and step > 0:
            tx, ty = path[0]
            distance = math.hypot(tx - self.x, ty - self.y)
            if distance > 1e-9:
                self.yaw = math.atan2(ty - self.y, tx - self.x)
            if distance <= step:
                self.x, self.y, step = tx, ty, step - distance
                path.pop(0)
            else:
                self.x += (tx - self.x) * step / distance
                self.y += (ty - self.y) * step / distance
                step = 0
        self._publish_pose()
        remaining = sum(math.dist(a, b) for a, b in zip([(self.x, self.y), *path], path))
        feedback = message(f"{NAVIGATE_ACTION}_Feedback", current_pose=pose_stamped(self.x, self.y, self.yaw, "map", self.clock),
                           navigation_time=message("builtin_interfaces/msg/Duration", sec=0, nanosec=0),
                           estimated_time_remaining=message("builtin_interfaces/msg/Duration", sec=0, nanosec=0),
                           number_of_recoveries=0, distance_remaining=remaining)
        self.publish_feedback(message(f"{NAVIGATE_ACTION}_FeedbackMessage", goal_id=goal_uuid(goal_id), feedback=feedback))
        if not path:
            self._finish(STATUS_SUCCEEDED)


def transform(parent: str, child: str, pose: tuple[float, float, float], seconds: float):
    x, y, yaw = pose
    return message("geometry_msgs/msg/TransformStamped",
                   header=message("std_msgs/msg/Header", stamp=stamp(seconds), frame_id=parent), child_frame_id=child,
                   transform=message("geometry_msgs/msg/Transform",
                                     translation=message("geometry_msgs/msg/Vector3", x=x, y=y, z=0.0),
                                     rotation=message("geometry_msgs/msg/Quaternion", x=0.0, y=0.0,
                                                      z=math.sin(yaw / 2), w=math.cos(yaw / 2))))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("map")
    where = parser.add_mutually_exclusive_group(required=True)
    where.add_argument("--endpoint", help="listen here, for a run that connects to it")
    where.add_argument("--router", help="connect to this router, as rmw_zenoh's sessions do")
    parser.add_argument("--domain-id", type=int, default=0)
    parser.add_argument("--sim-time", action="store_true")
    parser.add_argument("--speedup", type=float, default=1.0)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:  # latched publishers need timestamps, as rmw_zenoh's session file sets
        timestamped = Path(folder) / "timestamping.json5"
        timestamped.write_text("{timestamping: {enabled: true}}")
        if args.router:
            where = ZenohSettings(connect=(args.router,), listen=("tcp/127.0.0.1:0",), config_file=str(timestamped))
        else:
            where = ZenohSettings(connect=(), listen=(args.endpoint,), serves=True, config_file=str(timestamped))
        session = open_session(where)
    node = Node(session, args.domain_id, "/", "bt_navigator")
    house = House(load_floorplan(args.map), node, args.speedup, args.sim_time)
    house.announce()
    print("ready", flush=True)
    while True:
        time.sleep(TICK / args.speedup)
        house.tick()


if __name__ == "__main__":
    sys.exit(main())
