"""The ROS 2 / Nav2 route: `semplan run` against a process that plays Nav2 over rmw_zenoh's wire, on loopback.

The peer (tests/ros2_peer.py) listens on a free loopback port; every process
has a timeout and is killed when its test ends.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import pytest
from click.testing import CliRunner
from test_runtime_zenoh import BEER, ENV, HOUSE, ROOT, Process, free_endpoint, processes  # noqa: F401
from test_runtime_zenoh_network import no_session_file_of_the_shell, router  # noqa: F401 (an autouse fixture)

from semplan.cli import main
from semplan.runtime.robot import CANCELLED, RUNNING, SUCCEEDED

NAV2_ROBOT = ROOT / "robots" / "house-nav2.yaml"


@pytest.fixture
def peer(processes):  # noqa: F811 (a fixture)
    """Start the Nav2 stand-in: ``peer(*options)`` on a free loopback port, ``peer(*options, through=router)``
    connected to a router as rmw_zenoh's sessions are; either way the endpoint a run connects to."""

    def start(*options: str, through: str | None = None) -> str:
        endpoint = through or free_endpoint()
        where = ("--router", through) if through else ("--endpoint", endpoint)
        processes.append(Process([sys.executable, str(ROOT / "tests" / "ros2_peer.py"), HOUSE, *where, *options]))
        return endpoint

    return start


def nav2_robot_file(tmp_path: Path, endpoint: str, *replacements: tuple[str, str]) -> str:
    text = NAV2_ROBOT.read_text().replace("tcp/127.0.0.1:7447", endpoint).replace("../maps/house.yaml", HOUSE)
    for old, new in replacements:
        assert old in text
        text = text.replace(old, new)
    path = tmp_path / "nav2.yaml"
    path.write_text(text)
    return str(path)


def test_the_beer_task_runs_end_to_end_against_the_nav2_peer_through_a_router(peer, processes, tmp_path):  # noqa: F811
    from test_runtime_record_foxglove import read_all

    endpoint = peer("--sim-time", "--speedup", "4", through=router(processes))
    record = tmp_path / "nav2.mcap"
    before = time.time_ns()
    result = subprocess.run([sys.executable, "-m", "semplan", "run", BEER, "--robot", nav2_robot_file(tmp_path, endpoint),
                             "--max-steps", "12", "--json", "--record", str(record)],
                            capture_output=True, text=True, env=ENV, cwd=ROOT, timeout=240)
    assert result.returncode == 0, result.stdout + result.stderr
    trace = json.loads(result.stdout)["trace"]
    words = [o["words"] for s in trace["steps"] for o in s["outcomes"] if o["success"]]
    for done in ("open bedroom_door", "go to kitchen", "go to fridge", "open fridge_door", "grab beer", "go to bedroom"):
        assert done in words, words
    assert trace["steps"][-1]["actual_region"] == "bedroom" and trace["steps"][-1]["sensors"]["has_beer"] is True
    # the recording says its clock is /clock (use_sim_time), laid from the wall clock when the run began
    _, metadata, _, messages = read_all(record)
    assert metadata["semplan"]["clock"] == "/clock" and before <= int(metadata["semplan"]["epoch_ns"]) <= time.time_ns()
    assert {"/floorplan", "/robot/pose", "/robot/path", "/log"} <= {topic for topic, *_ in messages}
    # the path is what the peer drove: every point of the move to the fridge lies in the kitchen or the fridge
    from semplan.world.loader import load_floorplan

    house = load_floorplan(HOUSE)
    to_fridge = next(s for s in trace["steps"] if any(o["words"] == "go to fridge" for o in s["outcomes"]))
    assert len(to_fridge["path"]) > 3 and {house.abstraction(x, y) for x, y in to_fridge["path"]} <= {"kitchen", "fridge"}

    fresh = peer("--sim-time", "--speedup", "4")  # the first run left the beer in the bedroom
    table = subprocess.run([sys.executable, "-m", "semplan", "run", BEER, "--robot", nav2_robot_file(tmp_path, fresh),
                            "--max-steps", "12"], capture_output=True, text=True, env=ENV, cwd=ROOT, timeout=240)
    assert table.returncode == 0 and "task done" in table.stdout, table.stdout + table.stderr


def link_to(endpoint: str, **settings):
    from semplan.runtime.ros2 import Ros2Binding, Ros2Link, Ros2Settings
    from semplan.runtime.zenoh_link import ZenohSettings
    from semplan.world.loader import load_floorplan

    pose = Ros2Binding("topic", "/amcl_pose", "geometry_msgs/msg/PoseWithCovarianceStamped")
    link = Ros2Link(Ros2Settings(**settings), [pose], load_floorplan(HOUSE), 10.0, ZenohSettings(connect=(endpoint,)))
    return link, pose


def wait_until_done(handle, limit: float = 60.0):
    deadline = time.monotonic() + limit
    while (status := handle.poll()).state == RUNNING and time.monotonic() < deadline:
        time.sleep(0.02)
    return status


#: a goal in the bedroom, 2.2 m from the start: 4.4 s at the map's speed
FAR_CORNER = (0.4, 4.4, 0.0)


def wait_until_moved(link, pose, start) -> None:
    deadline = time.monotonic() + 30
    while link.pose(pose)[:2] == start and time.monotonic() < deadline:
        time.sleep(0.02)


def under_way(link, pose, watcher=None):
    """A goal to FAR_CORNER sent through ``link``, once the pose (as ``watcher`` sees it) has begun to move."""
    from semplan.runtime.ros2 import Ros2Binding

    start = link.pose(pose)[:2]
    handle = link.start(Ros2Binding("navigate", "/navigate_to_pose"), "move", "bedroom", (start, "bedroom"))
    wait_until_moved(watcher or link, pose, start)
    return handle, start


def test_a_navigation_goal_is_cancelled_through_cancel_goal(peer):
    link, pose = link_to(peer(), goals={"bedroom": FAR_CORNER})
    try:
        handle, start = under_way(link, pose)
        assert handle.poll().state == RUNNING
        handle.cancel()
        status = wait_until_done(handle)
        assert status.state == CANCELLED, status
        stopped = link.pose(pose)[:2]
        assert stopped != start and stopped != FAR_CORNER[:2]
    finally:
        link.close()


def test_a_goal_nav2_aborts_is_a_failed_move_that_says_why_and_no_navigator_is_a_robot_fault(peer):
    from semplan.runtime.robot import RobotFault
    from semplan.runtime.ros2 import Ros2Binding

    link, pose = link_to(peer())  # the bedroom door is closed: no path to the kitchen
    try:
        handle = link.start(Ros2Binding("navigate", "/navigate_to_pose"), "move", "kitchen", (link.pose(pose)[:2], "bedroom"))
        status = wait_until_done(handle)
        assert status.state == "failed" and "Nav2 aborted the goal (error 999: no path)" in status.note
        absent = link.start(Ros2Binding("navigate", "/no_navigator"), "move", "kitchen", (link.pose(pose)[:2], "bedroom"))
        with pytest.raises(RobotFault, match="/no_navigator/_action/send_goal did not answer within 10 s"):
            wait_until_done(absent)
    finally:
        link.close()


def test_use_sim_time_reads_the_clock_topic(peer):
    """The run's clock is /clock: the peer's starts at 1000 s, the run's at 0, and the two advance together."""
    from semplan.runtime.ros2 import CLOCK

    link, _ = link_to(peer("--sim-time"), use_sim_time=True)
    try:
        first = link.now()
        peer_first = link.latest("/clock").clock
        assert first == 0.0 and peer_first.sec >= 1000
        deadline = time.monotonic() + 30
        while link.latest("/clock").clock == peer_first and time.monotonic() < deadline:
            time.sleep(0.02)
        later = link.latest("/clock").clock
        assert link.now() == pytest.approx((later.sec + later.nanosec * 1e-9) - (peer_first.sec + peer_first.nanosec * 1e-9))
        assert CLOCK == "rosgraph_msgs/msg/Clock"
    finally:
        link.close()


def test_a_trigger_service_succeeds_or_fails_as_it_answers_and_one_that_never_answers_is_a_robot_fault(peer):
    from semplan.runtime.robot import RobotFault
    from semplan.runtime.ros2 import Ros2Binding

    link, pose = link_to(peer())
    try:
        here = (link.pose(pose)[:2], "bedroom")
        service = Ros2Binding("service", "/house/open_{target}")
        assert wait_until_done(link.start(service, "open", "bedroom_door", here)).state == SUCCEEDED
        failed = wait_until_done(link.start(service, "open", "fridge_door", here))
        assert failed.state == "failed" and failed.note == "fridge_door is out of reach"
        missing = link.start(Ros2Binding("service", "/house/no_such"), "open", "x", here)
        with pytest.raises(RobotFault, match="/house/no_such did not answer within 10 s: is the node that serves it "
                                             r"running, and are the domain id \(0\)"):
            wait_until_done(missing, 30)
    finally:
        link.close()


def test_no_pose_on_the_topic_is_a_robot_fault_naming_it(processes, tmp_path):  # noqa: F811
    """A router answers but no node publishes: the run ends at once, naming the topic, the domain id and what to check."""
    robot = nav2_robot_file(tmp_path, router(processes), ("call: 5", "call: 1"))
    result = subprocess.run([sys.executable, "-m", "semplan", "run", BEER, "--robot", robot, "--max-steps", "3"],
                            capture_output=True, text=True, env=ENV, cwd=ROOT, timeout=120)
    assert result.returncode != 0
    assert "no message on" in result.stdout + result.stderr and "domain id (0)" in result.stdout + result.stderr
    assert "Traceback" not in result.stderr


@pytest.mark.parametrize("old, new, message", [
    ("pose: ros2 topic /amcl_pose", "pose: ros2 topic /amcl_pose std_msgs/msg/Bool", "cannot be read"),
    ("pose: ros2 topic /amcl_pose", "pose: ros2 tf base*link", "is not a TF frame id"),
    ("pose: ros2 topic /amcl_pose", "pose: ros2 tf base_link tf2_msgs/msg/TFMessage", "is not a ROS 2 handler for a pose"),
    ("  move: ros2 navigate /navigate_to_pose", "  move: ros2 navigat /navigate_to_pose", "is not a ROS 2 handler for a move"),
    ("  move: ros2 navigate /navigate_to_pose", "  move: ros2 service /go_{target}", "is not a ROS 2 handler for a move"),
    ("  open: ros2 service /house/open_{target}", "  open: ros2 navigate /house/open", "is not a ROS 2 handler for a action"),
    ("  has_beer: ros2 topic /house/has_beer", "  has_beer: ros2 topic /house//has_beer", "is not a ROS 2 name"),
    ("  domain_id: 0", "  domain_id: 300", "domain_id is a whole number from 0 to 232"),
    ("  namespace: /", "  namespace: robot1", "is not a ROS 2 namespace"),
    ("    fridge: [8.3, 6.9, 1.5708]", "    fridge: [8.3, 6.9]", "is [x, y, yaw]"),
    ("    fridge: [8.3, 6.9, 1.5708]", "    frige: [8.3, 6.9, 1.5708]", "did you mean 'fridge'?"),
    ("    fridge: [8.3, 6.9, 1.5708]", "    fridge: [7.0, 6.0, 0]", "lies in kitchen, so a move there would end outside fridge"),
    ("  frame: map", "  fram: map", "fram"),
])
def test_a_mistake_in_the_ros2_parts_is_an_input_error_at_its_line(tmp_path, old, new, message):
    robot = nav2_robot_file(tmp_path, "tcp/127.0.0.1:7447", (old, new))
    result = CliRunner().invoke(main, ["run", BEER, "--robot", robot])
    assert result.exit_code == 2, result.output
    line = next(n for n, text in enumerate(Path(robot).read_text().splitlines(), 1) if text.startswith(new))
    assert message in result.output and f"nav2.yaml:{line}:" in result.output


def test_no_router_at_the_endpoint_is_an_input_error_before_the_run_that_says_to_start_one(tmp_path):
    nowhere = free_endpoint()
    result = CliRunner().invoke(main, ["run", BEER, "--robot", nav2_robot_file(tmp_path, nowhere), "--json"])
    assert result.exit_code == 2, result.output
    message = json.loads(result.output)["diagnostics"][0]["message"]
    assert f"nothing answers at {nowhere} within 5 s" in message and "ros2 run rmw_zenoh_cpp rmw_zenohd" in message


def test_a_ros2_handler_needs_the_ros2_section(tmp_path):
    text = NAV2_ROBOT.read_text()
    start, end = text.index("ros2:\n"), text.index("pose: ros2")
    path = tmp_path / "nav2.yaml"
    path.write_text(text[:start] + text[end:])
    result = CliRunner().invoke(main, ["run", BEER, "--robot", str(path)])
    assert result.exit_code == 2 and "the file has no 'ros2:' settings" in result.output


def test_the_run_announces_its_node_as_rmw_zenoh_does_and_listens_on_nothing(peer):
    """`ros2 node list` would show it: its node and subscription tokens are where rmw_zenoh's are, beside the peer's."""
    from semplan.runtime.ros2 import DEFAULT_ROUTER
    from semplan.runtime.zenoh_link import ZenohSettings, connected_to, listened_on, session_config

    link, _ = link_to(peer())
    try:
        tokens: set[str] = set()
        deadline = time.monotonic() + 30
        while not any("/SS/" in t for t in tokens) and time.monotonic() < deadline:
            tokens = {str(reply.ok.key_expr) for reply in link.session.liveliness().get("@ros2_lv/0/**", timeout=2)}
        ours = {t for t in tokens if t.split("/")[2] == link.node.zid}
        assert f"@ros2_lv/0/{link.node.zid}/0/0/NN/%/%/semplan" in ours
        assert any(t.split("/")[5:10] == ["MS", "%", "%", "semplan", "%amcl_pose"] for t in ours)
        assert any(t.split("/")[5] == "SS" and t.split("/")[9] == "%navigate_to_pose%_action%send_goal" for t in tokens - ours)
    finally:
        link.close()
    default = session_config(ZenohSettings(connect=(DEFAULT_ROUTER,)))
    assert listened_on(default) == [] and connected_to(default) == [DEFAULT_ROUTER]


def test_sensor_topics_of_other_std_msgs_types_and_a_pose_in_another_frame():
    """An Int32 and a String sensor read as their data; a pose outside the robot file's frame is a robot fault."""
    from semplan.runtime.robot import RobotFault
    from semplan.runtime.ros2 import Ros2Binding, Ros2Link, Ros2Settings, pose_stamped
    from semplan.runtime.ros2_wire import Node, message
    from semplan.runtime.zenoh_link import ZenohSettings, open_session

    endpoint = free_endpoint()
    robot_side = open_session(ZenohSettings(connect=(), listen=(endpoint,), serves=True))
    node = Node(robot_side, 0, "/robot1", "fake")
    count, word = Ros2Binding("topic", "cups", "std_msgs/msg/Int32"), Ros2Binding("topic", "mood", "std_msgs/msg/String")
    odom = Ros2Binding("topic", "odom", "geometry_msgs/msg/PoseStamped")
    publish = {"cups": node.publisher("cups", "std_msgs/msg/Int32"), "mood": node.publisher("mood", "std_msgs/msg/String"),
               "odom": node.publisher("odom", "geometry_msgs/msg/PoseStamped")}
    link = Ros2Link(Ros2Settings(namespace="/robot1"), [count, word, odom], None, 10.0, ZenohSettings(connect=(endpoint,)))
    try:
        deadline = time.monotonic() + 30
        while len(link._latest) < 3 and time.monotonic() < deadline:  # until the subscriptions reach the publishers
            publish["cups"](message("std_msgs/msg/Int32", data=3))
            publish["mood"](message("std_msgs/msg/String", data="busy"))
            publish["odom"](pose_stamped(1.0, 2.0, 0.0, "odom", 0.0))
            time.sleep(0.05)
        assert link.read(count) == 3  # a relative name, in the namespace
        assert link.read(Ros2Binding("topic", "/robot1/mood", "std_msgs/msg/String")) == "busy"  # the same, absolute
        with pytest.raises(RobotFault, match="in the frame 'odom'; the robot file's frame is 'map'"):
            link.pose(Ros2Binding("topic", "/robot1/odom", "geometry_msgs/msg/PoseStamped"))
    finally:
        link.close()
        node.close()
        robot_side.close()


def test_a_move_that_outlasts_its_timeout_is_cancelled_on_nav2(peer, tmp_path):
    """The runtime's timeout (on /clock) cancels the goal through cancel_goal; the move fails saying so."""
    endpoint = peer("--sim-time")
    robot = nav2_robot_file(tmp_path, endpoint, ("  action: 120", "  action: 120\n  move: 0.5"))
    result = subprocess.run([sys.executable, "-m", "semplan", "run", BEER, "--robot", robot, "--max-steps", "5", "--json"],
                            capture_output=True, text=True, env=ENV, cwd=ROOT, timeout=240)
    trace = json.loads(result.stdout)["trace"]
    moves = [o for s in trace["steps"] for o in s["outcomes"] if o["verb"] == "move"]
    assert moves and not moves[0]["success"] and moves[0]["note"] == "timed out after 0.5 s and was cancelled", moves


def test_a_run_ended_by_sigterm_mid_move_leaves_the_robot_standing(peer, tmp_path):
    """The running goal is cancelled on Nav2 before the run's session closes: the robot stops where it was."""
    import signal

    endpoint = peer()
    robot = nav2_robot_file(tmp_path, endpoint, ("  use_sim_time: true", "  use_sim_time: false"))
    watcher, pose = link_to(endpoint)
    try:
        start = watcher.pose(pose)[:2]
        run = subprocess.Popen([sys.executable, "-m", "semplan", "run", BEER, "--robot", robot], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, env=ENV, cwd=ROOT)
        try:
            wait_until_moved(watcher, pose, start)  # the first move is under way
            run.send_signal(signal.SIGTERM)
            out, err = run.communicate(timeout=60)
        finally:
            run.kill()
        assert run.returncode == 143, (run.returncode, out, err)
        assert "the running action was cancelled" in out, out + err
        stopped = watcher.pose(pose)[:2]
        time.sleep(1.0)  # the peer drives 0.5 m in a second: a goal still under way would show
        assert watcher.pose(pose)[:2] == stopped != start
    finally:
        watcher.close()


def test_a_cancel_is_heard_by_nav2_before_cancel_returns(peer):
    """A session closed right after a cancel (the end of a run) has delivered it: the robot stands still."""
    endpoint = peer()
    link, pose = link_to(endpoint, goals={"bedroom": FAR_CORNER})
    watcher, _ = link_to(endpoint)
    try:
        handle, _ = under_way(link, pose, watcher)
        handle.cancel()
        link.close()
        stopped = watcher.pose(pose)[:2]
        time.sleep(1.0)  # the peer drives 0.5 m in a second: a goal still under way would show
        assert watcher.pose(pose)[:2] == stopped != FAR_CORNER[:2]
    finally:
        watcher.close()


def test_the_pose_from_tf_chains_map_odom_base_link(peer):
    """base_link through /tf_static (map -> odom) and /tf (odom -> base_link) is the pose AMCL reports, also mid-move."""
    from semplan.runtime.robot import RobotFault
    from semplan.runtime.ros2 import Ros2Binding, Ros2Link, Ros2Settings
    from semplan.runtime.zenoh_link import ZenohSettings

    endpoint = peer()
    link, pose = link_to(endpoint, goals={"bedroom": FAR_CORNER})
    tf = Ros2Binding("tf", "base_link")
    by_tf = Ros2Link(Ros2Settings(), [tf], None, 10.0, ZenohSettings(connect=(endpoint,)))
    try:
        assert by_tf.pose(tf) == pytest.approx(link.pose(pose), abs=1e-9)
        handle, _ = under_way(link, pose)
        handle.cancel()
        assert wait_until_done(handle).state == CANCELLED
        time.sleep(0.5)  # the last /tf and /amcl_pose of the stop have arrived
        assert by_tf.pose(tf) == pytest.approx(link.pose(pose), abs=1e-9)
        with pytest.raises(RobotFault, match=r"no transform from map to gripper .* \(transforms heard: map -> odom, "
                                             r"odom -> base_link\)"):
            by_tf.call_timeout = 0.5
            by_tf.pose(Ros2Binding("tf", "gripper"))
    finally:
        by_tf.close()
        link.close()


def test_without_zenoh_settings_the_ros2_session_goes_to_rmw_zenohs_router_and_takes_a_configuration_file(tmp_path):
    """The zenoh: section is optional for ROS 2: the session then connects to 7447 and listens on nothing, and
    --zenoh-config (authentication, TLS) applies to it as to every session."""
    from semplan.runtime.config import load_robot
    from semplan.runtime.ros2 import DEFAULT_ROUTER
    from semplan.runtime.zenoh_link import connected_to, listened_on, session_config

    text = NAV2_ROBOT.read_text()
    start, end = text.index("\nzenoh:") + 1, text.index("\nros2:") + 1
    path = tmp_path / "nav2.yaml"
    path.write_text(text[:start] + text[end:])
    config = load_robot(str(path))
    session = session_config(config.zenoh)
    assert connected_to(session) == [DEFAULT_ROUTER] and listened_on(session) == []
    bad = tmp_path / "session.json5"
    bad.write_text('{mode: "router"}')
    result = CliRunner().invoke(main, ["run", BEER, "--robot", str(path), "--zenoh-config", str(bad)])
    assert result.exit_code == 2 and "has no 'zenoh:' settings" not in result.output and "router" in result.output, result.output


def test_stop_cancels_the_goals_of_its_action_only(peer):
    from semplan.runtime.ros2 import Ros2Binding

    link, pose = link_to(peer(), goals={"bedroom": FAR_CORNER})
    try:
        handle, _ = under_way(link, pose)
        link.stop(Ros2Binding("cancel", "/dock"))  # another action: the goal runs on
        assert handle.poll().state == RUNNING
        link.stop(Ros2Binding("cancel", "navigate_to_pose"))  # the same action, by its relative name
        assert wait_until_done(handle).state == CANCELLED
    finally:
        link.close()


def test_a_run_in_client_mode_reaches_the_robot_through_its_router(peer, processes):  # noqa: F811
    """As from another machine, where the robot's nodes listen on its loopback only: the router routes it all."""
    from semplan.runtime.ros2 import Ros2Binding, Ros2Link, Ros2Settings
    from semplan.runtime.zenoh_link import ZenohSettings

    endpoint = peer(through=router(processes))
    pose = Ros2Binding("topic", "/amcl_pose", "geometry_msgs/msg/PoseWithCovarianceStamped")
    link = Ros2Link(Ros2Settings(), [pose], None, 10.0, ZenohSettings(mode="client", connect=(endpoint,)))
    try:
        assert link.pose(pose)[:2] == (2.5, 5.0)
        opened = wait_until_done(link.start(Ros2Binding("service", "/house/open_{target}"), "open", "bedroom_door",
                                            ((2.5, 5.0), "bedroom")))
        assert opened.state == SUCCEEDED, opened
    finally:
        link.close()
