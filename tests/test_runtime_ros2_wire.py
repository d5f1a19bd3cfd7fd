"""ROS 2 over Zenoh: CDR against the ROS 2 type definitions, rmw_zenoh's keys, attachments and liveliness tokens.

The expected values come from outside semplan: a key expression and an
attachment recorded from a ROS 2 talker on rmw_zenoh ("Hello World: 399" on
/chatter; as another public project's tests hold them, not recorded here),
rmw_zenoh's documented key and token layouts, and the CDR layout of the OMG
spec (a 4-byte encapsulation header, then the fields aligned to their size).
"""

from __future__ import annotations

import struct

import numpy as np
import pytest

from semplan.runtime import ros2_wire as wire
from semplan.runtime.ros2 import NAVIGATE_ACTION, goal_uuid, pose_of, pose_stamped

#: recorded from a ROS 2 talker on rmw_zenoh (by another project): the key of /chatter and the attachment of message 399
TALKER_KEY = "0/chatter/std_msgs::msg::dds_::String_/RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18"
TALKER_ATTACHMENT = bytes.fromhex("8f01000000000000a9cc3bc22c36e0181069af54f7e43519b8448d201c2359967c")


def test_a_topic_key_is_rmw_zenohs():
    assert wire.entity_key(0, "/chatter", "std_msgs/msg/String") == TALKER_KEY
    assert wire.entity_key(7, "/robot1/amcl_pose/", "geometry_msgs/msg/PoseWithCovarianceStamped", "*") == (
        "7/robot1/amcl_pose/geometry_msgs::msg::dds_::PoseWithCovarianceStamped_/*")
    assert wire.dds_type_name(f"{NAVIGATE_ACTION}_SendGoal") == "nav2_msgs::action::dds_::NavigateToPose_SendGoal_"


def test_the_attachment_of_a_real_talker_reads_and_writes_back():
    sequence, stamp_ns, gid = wire.decode_attachment(TALKER_ATTACHMENT)
    assert sequence == 399 and len(gid) == 16 and stamp_ns > 1_700_000_000 * 10**9
    assert wire.encode_attachment(sequence, stamp_ns, gid) == TALKER_ATTACHMENT


@pytest.mark.parametrize("data", [TALKER_ATTACHMENT[:-1], TALKER_ATTACHMENT[:16] + b"\x0f" + TALKER_ATTACHMENT[17:]])
def test_an_attachment_of_another_shape_is_a_wire_error(data):
    with pytest.raises(wire.WireError):
        wire.decode_attachment(data)


def test_liveliness_tokens_have_rmw_zenohs_parts():
    node = wire.liveliness_key(0, "9aa0e28b80becd1ebd89d9110038ec5f", 0, 0, "NN", "/", "semplan")
    assert node == "@ros2_lv/0/9aa0e28b80becd1ebd89d9110038ec5f/0/0/NN/%/%/semplan"
    publisher = wire.liveliness_key(123, "9aa0e28b80becd1ebd89d9110038ec5f", 0, 10, "MP", "/e2e_s3", "ref_node",
                                    "/e2e_s3/chatter", "std_msgs/msg/String")
    # admin space, domain, zid, node id, entity id, kind, enclave, namespace, node, topic, type, hash, QoS
    assert publisher.split("/") == ["@ros2_lv", "123", "9aa0e28b80becd1ebd89d9110038ec5f", "0", "10", "MP", "%", "%e2e_s3",
                                    "ref_node", "%e2e_s3%chatter", "std_msgs::msg::dds_::String_",
                                    TALKER_KEY.rsplit("/", 1)[1], "::,10:,:,:,,"]
    latched = wire.liveliness_key(0, "9aa0", 0, 3, "MS", "/", "semplan", "/amcl_pose",
                                  "geometry_msgs/msg/PoseWithCovarianceStamped", wire.LATCHED_QOS)
    # reliability as the default, durability 1 (transient local), keep last 1, the rest as the default
    assert latched.rsplit("/", 1)[1] == ":1:,1:,:,:,,"


def test_std_msgs_bool_is_the_cdr_of_the_spec():
    data = wire.encode(wire.message("std_msgs/msg/Bool", data=True), "std_msgs/msg/Bool")
    assert data == b"\x00\x01\x00\x00\x01"  # little-endian CDR header, then one byte
    assert wire.decode(data, "std_msgs/msg/Bool").data is True


def test_a_pose_is_laid_out_as_cdr_aligns_it():
    data = wire.encode(pose_stamped(1.5, -2.0, 0.0, "map", 12.25), "geometry_msgs/msg/PoseStamped")
    header = b"\x00\x01\x00\x00" + struct.pack("<iI", 12, 250_000_000) + struct.pack("<I", 4) + b"map\x00"
    assert data[:len(header)] == header
    # the header's 16 bytes end on a multiple of 8: x, y, z, then the quaternion (0, 0, 0, 1), with no padding
    assert struct.unpack("<7d", data[20:76]) == (1.5, -2.0, 0.0, 0.0, 0.0, 0.0, 1.0) and len(data) == 76


def test_every_type_of_the_route_round_trips():
    goal_id = goal_uuid(bytes(range(16)))
    stamped = pose_stamped(3.0, 4.0, 1.0, "map", 5.5)
    messages = {
        f"{NAVIGATE_ACTION}_SendGoal_Request": wire.message(
            f"{NAVIGATE_ACTION}_SendGoal_Request", goal_id=goal_id,
            goal=wire.message(f"{NAVIGATE_ACTION}_Goal", pose=stamped, behavior_tree="")),
        f"{NAVIGATE_ACTION}_SendGoal_Response": wire.message(
            f"{NAVIGATE_ACTION}_SendGoal_Response", accepted=True, stamp=wire.stamp(2.0)),
        f"{NAVIGATE_ACTION}_GetResult_Response": wire.message(
            f"{NAVIGATE_ACTION}_GetResult_Response", status=wire.STATUS_ABORTED,
            result=wire.message(f"{NAVIGATE_ACTION}_Result", error_code=999, error_msg="no path")),
        "action_msgs/srv/CancelGoal_Response": wire.message(
            "action_msgs/srv/CancelGoal_Response", return_code=0,
            goals_canceling=[wire.message("action_msgs/msg/GoalInfo", goal_id=goal_id, stamp=wire.stamp(1.0))]),
        "std_srvs/srv/Trigger_Response": wire.message("std_srvs/srv/Trigger_Response", success=False, message="stuck"),
        "rosgraph_msgs/msg/Clock": wire.message("rosgraph_msgs/msg/Clock", clock=wire.stamp(1042.5)),
    }
    for type_name, msg in messages.items():
        again = wire.decode(wire.encode(msg, type_name), type_name)
        assert wire.encode(again, type_name) == wire.encode(msg, type_name), type_name
    request = wire.decode(wire.encode(messages[f"{NAVIGATE_ACTION}_SendGoal_Request"], f"{NAVIGATE_ACTION}_SendGoal_Request"),
                          f"{NAVIGATE_ACTION}_SendGoal_Request")
    assert bytes(request.goal_id.uuid) == bytes(range(16))
    x, y, yaw, frame = pose_of(request.goal.pose)
    assert (x, y, frame) == (3.0, 4.0, "map") and yaw == pytest.approx(1.0)


def test_the_registered_definitions_are_the_ros_ones():
    """NavigateToPose, Trigger and CancelGoal are registered with the fields of their .action/.srv files."""
    fields = {name: [f for f, _ in wire.typestore().fielddefs[name][1]] for name in (
        f"{NAVIGATE_ACTION}_Goal", f"{NAVIGATE_ACTION}_Result", f"{NAVIGATE_ACTION}_Feedback",
        f"{NAVIGATE_ACTION}_SendGoal_Request", f"{NAVIGATE_ACTION}_GetResult_Response",
        "std_srvs/srv/Trigger_Response", "action_msgs/srv/CancelGoal_Request", "std_srvs/srv/Trigger_Event")}
    assert fields[f"{NAVIGATE_ACTION}_Goal"] == ["pose", "behavior_tree"]
    assert fields[f"{NAVIGATE_ACTION}_Result"] == ["error_code", "error_msg"]
    assert fields[f"{NAVIGATE_ACTION}_Feedback"] == ["current_pose", "navigation_time", "estimated_time_remaining",
                                                     "number_of_recoveries", "distance_remaining"]
    assert fields[f"{NAVIGATE_ACTION}_SendGoal_Request"] == ["goal_id", "goal"]
    assert fields[f"{NAVIGATE_ACTION}_GetResult_Response"] == ["status", "result"]
    assert fields["std_srvs/srv/Trigger_Response"] == ["success", "message"]
    assert fields["action_msgs/srv/CancelGoal_Request"] == ["goal_info"]
    assert fields["std_srvs/srv/Trigger_Event"] == ["info", "request", "response"]
    assert wire.type_hash("std_msgs/msg/String") == TALKER_KEY.rsplit("/", 1)[1]
    assert wire.type_hash("std_srvs/srv/Trigger").startswith("RIHS01_") and len(wire.type_hash("std_srvs/srv/Trigger")) == 71


def test_a_payload_that_is_not_the_type_is_a_wire_error_naming_it():
    with pytest.raises(wire.WireError, match="not a CDR geometry_msgs/msg/PoseStamped"):
        wire.decode(b"\x00\x01\x00\x00\x01", "geometry_msgs/msg/PoseStamped")


@pytest.mark.parametrize("name", ["", "/", "a//b", "1abc", "/a b", "/a*"])
def test_a_name_that_is_not_ros_is_refused(name):
    assert wire.name_problem(name)


def test_names_are_qualified_in_the_namespace():
    assert wire.qualified("navigate_to_pose", "/robot1") == "/robot1/navigate_to_pose"
    assert wire.qualified("/clock", "/robot1") == "/clock"
    assert wire.qualified("amcl_pose", "/") == "/amcl_pose"
    assert np.frombuffer(bytes(goal_uuid(b"\x01" * 16).uuid), dtype=np.uint8).sum() == 16


def test_without_rosbags_the_route_names_the_extra_to_install(monkeypatch):
    from semplan.extras import MissingExtra

    monkeypatch.setitem(__import__("sys").modules, "rosbags", None)
    wire.typestore.cache_clear()
    try:
        with pytest.raises(MissingExtra, match=r"a robot file's ros2 handlers needs rosbags.*pip install 'semplan\[robot\]'"):
            wire.typestore()
    finally:
        monkeypatch.undo()
        wire.typestore.cache_clear()


def test_each_publisher_and_client_numbers_its_own_messages_from_one():
    class Session:  # what Node asks of a Zenoh session to be made
        def zid(self):
            return "9aa0"

        def liveliness(self):
            return self

        def declare_token(self, key):
            return key

    node = wire.Node(Session(), 0, "/", "semplan")
    first, second = node._token("@ros2_lv/0/9aa0/0/1/MP"), node._token("@ros2_lv/0/9aa0/0/2/SC")
    numbers = [wire.decode_attachment(node.attachment(gid))[0] for gid in (first, first, second, first)]
    assert numbers == [1, 2, 1, 3]
    assert wire.decode_attachment(node.attachment(second, 41))[0] == 41  # a reply carries its request's number
