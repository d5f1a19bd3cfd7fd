"""Recordings Foxglove and Lichtblick show as they are (issue 24, items 1 and 6).

The beer run's recording, read with the mcap reader, holds the floorplan as a
scene, the robot's frame, pose and path, a log line a step, the controller's
state as flat JSON, metadata and attachments, on Unix-epoch times; every
protobuf message decodes with Foxglove's own classes (foxglove-schemas-protobuf)
and with the schema the file itself carries. ``replay --render`` draws a run
made on a handler robot.
"""

from __future__ import annotations

import hashlib
import json
import math
import sys
import time
from pathlib import Path

import pytest
from click.testing import CliRunner

from semplan.cli import main

ROOT = Path(__file__).resolve().parents[1]
BEER = str(ROOT / "specs" / "beer.spec")
HOUSE = ROOT / "maps" / "house.yaml"
#: 2026-12-24T06:00:00Z, the simulated clock's start in these recordings
EPOCH = 1798092000
EPOCH_NS = EPOCH * 10 ** 9


def simulate(record: Path, *args: str):
    return CliRunner().invoke(main, ["simulate", BEER, "--samples", "600", "--json", "--record", str(record), *args])


def read_all(record: Path):
    """(summary, metadata by name, attachments by name, [(topic, schema, encoding, message)]) of a recording."""
    from mcap.reader import make_reader

    with open(record, "rb") as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
        attachments = {a.name: a for a in reader.iter_attachments()}
        messages = [(channel.topic, schema, channel.message_encoding, message)
                    for schema, channel, message in reader.iter_messages(log_time_order=False)]
    return summary, metadata, attachments, messages


@pytest.fixture(scope="module")
def beer(tmp_path_factory):
    record = tmp_path_factory.mktemp("foxglove") / "beer.mcap"
    result = simulate(record, "--epoch", str(EPOCH), "--scenario", str(ROOT / "scenarios" / "beer-door-closed.yaml"))
    assert result.exit_code == 0, result.output
    return record, json.loads(result.output)["trace"], read_all(record)


def near(a, b) -> bool:
    """Points equal up to the trace's rounding (to 0.1 mm)."""
    return all(abs(u - v) < 1e-4 for u, v in zip(a, b))


def decoded(schema, data: bytes):
    """The message decoded with foxglove-schemas-protobuf's class and with the file's own schema, checked to agree."""
    from google.protobuf import descriptor_pb2, descriptor_pool, message_factory

    from semplan.runtime.foxglove import message_class

    foxglove = message_class(schema.name).FromString(data)
    assert foxglove.SerializeToString() == data  # nothing in it that Foxglove's schema does not define
    files = descriptor_pb2.FileDescriptorSet.FromString(schema.data)
    pool = descriptor_pool.DescriptorPool()
    for file in files.file:
        pool.Add(file)
    carried = message_factory.GetMessageClass(pool.FindMessageTypeByName(schema.name)).FromString(data)
    assert carried.SerializeToString() == data
    own = descriptor_pb2.FileDescriptorProto()
    foxglove.DESCRIPTOR.file.CopyToProto(own)
    assert own in files.file  # the schema in the file is Foxglove's own
    return foxglove


def test_the_beer_recording_holds_foxglove_channels_that_validate_against_foxglove_schemas(beer):
    _, trace, (summary, metadata, attachments, messages) = beer
    steps = trace["steps"]
    schemas = {c.topic: (summary.schemas[c.schema_id].name, c.message_encoding) for c in summary.channels.values()}
    assert {topic: schemas[topic] for topic in ("/floorplan", "/tf", "/robot/pose", "/robot/path", "/log")} == {
        "/floorplan": ("foxglove.SceneUpdate", "protobuf"), "/tf": ("foxglove.FrameTransform", "protobuf"),
        "/robot/pose": ("foxglove.PoseInFrame", "protobuf"), "/robot/path": ("foxglove.PosesInFrame", "protobuf"),
        "/log": ("foxglove.Log", "protobuf")}
    assert all(schemas[topic] == (f"semplan.{kind}", "json") for topic, kind in
               (("/semplan/steps", "step"), ("/semplan/floorplan", "floorplan"), ("/controller/state", "state")))
    by_topic: dict[str, list] = {}
    for topic, schema, encoding, message in messages:
        if encoding == "protobuf":
            assert summary.schemas[schema.id].encoding == "protobuf"
            value = decoded(schema, message.data)
            stamp = value.timestamp.seconds * 10 ** 9 + value.timestamp.nanos if topic != "/floorplan" else None
            assert stamp in (None, message.log_time)  # the header's stamp is the log time
        else:
            value = json.loads(message.data)
        assert message.publish_time == message.log_time >= EPOCH_NS
        by_topic.setdefault(topic, []).append((message.log_time, value))

    # the floorplan: every region, wall, piece of furniture, door, container and object, in the map frame
    (start, scene), *changes = by_topic["/floorplan"]
    assert start == EPOCH_NS
    entities = {e.id: e for e in scene.entities}
    assert all(e.frame_id == "map" and e.timestamp.seconds == EPOCH for e in entities.values() if e.id.split("/")[0] != "object")
    expected = {"region": ["bedroom", "kitchen", "fridge", "living_room", "bathroom", "hallway"],
                "wall": ["outer", "west_1", "kitchen_hall"], "furniture": ["bed", "refrigerator", "tv"],
                "door": ["bedroom_door", "bathroom_door"], "container": ["fridge_door"], "object": ["beer", "cup", "book"]}
    for kind, names in expected.items():
        assert all(f"{kind}/{name}" in entities for name in names), (kind, sorted(entities))
    bedroom = entities["region/bedroom"]
    assert {(p.x, p.y) for p in bedroom.lines[0].points} == {(0, 4), (4, 4), (4, 8), (0, 8)} and bedroom.lines[0].type == 1
    assert len(bedroom.triangles[0].points) % 3 == 0 and bedroom.texts[0].text == "bedroom"
    outer = entities["wall/outer"]  # a ring with a hole: extruded triangles, not a cube
    assert outer.triangles and max(p.z for p in outer.triangles[0].points) > 0.5
    bed = entities["furniture/bed"].cubes[0]
    assert (round(bed.pose.position.x, 3), round(bed.pose.position.y, 3)) == (1.1, 6.7)
    assert sorted((round(bed.size.x, 3), round(bed.size.y, 3))) == [1.8, 2.2]
    assert entities["door/bedroom_door"].texts[0].text == "bedroom_door (closed)"
    assert entities["door/bathroom_door"].texts[0].text == "bathroom_door (open)"
    assert entities["container/fridge_door"].texts[0].text == "fridge_door (closed)"
    # doors open and close, and the beer is picked up, as the robot's inputs report it, at the step's start;
    # each update is the whole scene again, so a panel that seeks to it shows all of it
    assert changes and all({e.id for e in update.entities} == set(entities) for _, update in changes)
    shown = [(t, {e.id: (e.texts[0].text if e.texts else "", e.frame_id) for e in update.entities}) for t, update in changes]
    opened = next(s for s in steps if s["sensors"].get("bedroom_door_open"))
    assert any(abs(t - EPOCH_NS - opened["time"][0] * 1e9) < 1e6 and scene["door/bedroom_door"] == ("bedroom_door (open)", "map")
               for t, scene in shown)  # the trace rounds to milliseconds
    closed_again = [t for t, scene in shown if scene["door/bedroom_door"][0].endswith("(closed)")]  # the person closed it
    assert closed_again and closed_again[0] > EPOCH_NS + opened["time"][0] * 1e9
    held = next(s for s in steps if s["sensors"]["has_beer"])
    assert [scene["object/beer"][1] for t, scene in shown if abs(t - EPOCH_NS - held["time"][0] * 1e9) < 1e6] == ["base_link"]

    # the robot's frame and pose along its path, facing the way it moves: every point of a move (20 a second at
    # most), one a second while it stands, and each step's last
    points = [(x, y, t) for s in steps for (x, y), t in zip(s["path"], s["times"])]
    lasts = {(s["path"][-1][0], s["path"][-1][1], s["times"][-1]) for s in steps}
    transforms, poses = ([value for _, value in by_topic[topic]] for topic in ("/tf", "/robot/pose"))
    assert [t for t, _ in by_topic["/tf"]] == [t for t, _ in by_topic["/robot/pose"]]
    assert all((tf.parent_frame_id, tf.child_frame_id) == ("map", "base_link") for tf in transforms)
    assert all(p.frame_id == "map" for p in poses)
    written = []
    for (stamp, pose), tf in zip(by_topic["/robot/pose"], transforms):
        at = (pose.pose.position.x, pose.pose.position.y)
        i = next(i for i, (x, y, t) in enumerate(points)  # the next point of the path at that time and place
                 if i > (written[-1] if written else -1) and abs(stamp - EPOCH_NS - t * 1e9) < 1e6 and near(at, (x, y)))
        q = pose.pose.orientation
        assert math.isclose(q.x ** 2 + q.y ** 2 + q.z ** 2 + q.w ** 2, 1.0) and (q.z, q.w) == (tf.rotation.z, tf.rotation.w)
        assert near((tf.translation.x, tf.translation.y), at)
        written.append(i)
    assert lasts <= {points[i] for i in written}
    for i, j in zip(written, written[1:]):
        if points[j] not in lasts:
            assert points[j][2] - points[i][2] >= (1.0 if points[i][:2] == points[j][:2] else 0.05) - 1e-3
    assert len(written) > len(points) / 2
    step_of = [s["step"] for s in steps for _ in s["path"]]
    for k, i in enumerate(written[:40]):  # a point the robot leaves in its step faces the next one (the trace's rounding
        ahead = next((p for p, step in zip(points[i + 1:], step_of[i + 1:])  # shifts it a little)
                      if step == step_of[i] and p[:2] != points[i][:2]), None)
        if ahead is not None:
            yaw = 2 * math.atan2(poses[k].pose.orientation.z, poses[k].pose.orientation.w)
            assert abs(math.remainder(yaw - math.atan2(ahead[1] - points[i][1], ahead[0] - points[i][0]), math.tau)) < 0.05

    # the path of each step's move, published as the step starts
    paths = by_topic["/robot/path"]
    assert len(paths) == len(steps)
    for (stamp, path), step in zip(paths, steps):
        assert abs(stamp - EPOCH_NS - step["time"][0] * 1e9) < 1e6 and path.frame_id == "map"
        assert len(path.poses) == len(step["path"])
        assert all(near((p.position.x, p.position.y), point) for p, point in zip(path.poses, step["path"]))

    # a log line a step (its words), and how the run ended
    logs = [value for _, value in by_topic["/log"]]
    assert [log.message for log in logs[:-1]] == [f"step {s['step']}: {'; '.join([s['words'] or '(nothing to do)', *s['events']])}"
                                                  for s in steps]
    assert all(log.name == "semplan.step" and log.level in (2, 3) for log in logs[:-1])
    assert logs[-1].name == "semplan.run" and logs[-1].level == 2 and "task done" in logs[-1].message

    # the controller's state as flat JSON, for Plot and State Transitions
    states = [value for _, value in by_topic["/controller/state"]]
    controller = [value for _, value in by_topic["/semplan/controller"]]
    assert states == [{"step": c["step"], "state": c["state"], "goal": c["goal"], **c["values"]} for c in controller]
    assert all(not isinstance(v, (dict, list)) for state in states for v in state.values())
    assert states[0]["location"] == "bedroom"

    # metadata and attachments: what made the recording, from which files
    fields = metadata["semplan"]
    assert fields["epoch_ns"] == str(EPOCH_NS) and fields["clock"] == "simulated" and fields["seed"] == "0"
    assert fields["command"].startswith("semplan ") and fields["semplan_version"]
    assert fields["spec"] == BEER and fields["spec_sha256"] == hashlib.sha256(Path(BEER).read_bytes()).hexdigest()
    assert fields["map"] == str(HOUSE) and fields["map_sha256"] == hashlib.sha256(HOUSE.read_bytes()).hexdigest()
    rules = str(ROOT / "specs" / "house-rules.spec")
    assert fields[f"include:{rules}"] == hashlib.sha256(Path(rules).read_bytes()).hexdigest()
    assert {name: a.media_type for name, a in attachments.items()} == {
        BEER: "text/x-semplan-spec; charset=utf-8", rules: "text/x-semplan-spec; charset=utf-8", str(HOUSE): "application/yaml"}
    assert attachments[str(HOUSE)].data == HOUSE.read_bytes() and attachments[BEER].data == Path(BEER).read_bytes()
    assert all(a.log_time == EPOCH_NS for a in attachments.values())
    assert summary.statistics.message_start_time == EPOCH_NS


def test_the_controller_file_is_attached_and_the_same_seed_and_epoch_give_the_same_file(tmp_path, monkeypatch):
    controller = tmp_path / "beer.json"
    assert CliRunner().invoke(main, ["synth", BEER, "-o", str(controller)]).exit_code == 0
    recordings = {}
    for folder, epoch in (("first", str(EPOCH)), ("second", str(EPOCH)), ("iso", "2026-12-24T06:00:00Z")):
        (tmp_path / folder).mkdir()
        monkeypatch.chdir(tmp_path / folder)  # the same command line where the epoch is spelled alike
        assert simulate(Path("run.mcap"), "--epoch", epoch, "--controller", str(controller)).exit_code == 0
        recordings[folder] = tmp_path / folder / "run.mcap"
    _, metadata, attachments, _ = read_all(recordings["first"])
    assert attachments[str(controller)].media_type == "application/json"
    assert metadata["semplan"]["controller_sha256"] == hashlib.sha256(controller.read_bytes()).hexdigest()
    assert metadata["semplan"]["epoch_ns"] == str(EPOCH_NS)
    # the command as typed (click's test runner included), not the process's own argv
    assert metadata["semplan"]["command"] == f"semplan simulate {BEER} --samples 600 --json --record run.mcap --epoch {EPOCH} --controller {controller}"
    assert recordings["first"].read_bytes() == recordings["second"].read_bytes()
    assert read_all(recordings["iso"])[1]["semplan"]["epoch_ns"] == str(EPOCH_NS)


def test_the_simulated_clock_starts_at_source_date_epoch_else_now(tmp_path, monkeypatch):
    monkeypatch.setenv("SOURCE_DATE_EPOCH", str(EPOCH + 60))
    assert simulate(tmp_path / "a.mcap", "--steps", "2").exit_code == 1  # recorded, the task not yet done
    assert read_all(tmp_path / "a.mcap")[1]["semplan"]["epoch_ns"] == str(EPOCH_NS + 60 * 10 ** 9)
    monkeypatch.delenv("SOURCE_DATE_EPOCH")
    before = time.time_ns()
    assert simulate(tmp_path / "b.mcap", "--steps", "2").exit_code == 1
    assert before <= int(read_all(tmp_path / "b.mcap")[1]["semplan"]["epoch_ns"]) <= time.time_ns()


@pytest.mark.parametrize(("epoch", "why"), [("yesterday", "Unix seconds or an ISO 8601 date"), ("-5", "between 1970 and 2262"),
                                           ("1e30", "between 1970 and 2262"), ("nan", "between 1970 and 2262")])
def test_an_epoch_that_is_no_time_is_an_input_error(tmp_path, epoch, why):
    result = simulate(tmp_path / "x.mcap", "--steps", "2", "--epoch", epoch)
    assert result.exit_code == 2 and f"--epoch '{epoch}'" in result.output and why in result.output
    assert "Traceback" not in result.output
    assert not (tmp_path / "x.mcap").exists()


def test_the_robot_faces_where_it_goes_next_and_keeps_its_heading_when_it_stands():
    from semplan.runtime.foxglove import headings

    path = [(0, 0), (0, 0), (1, 0), (1, 0), (1, 1), (1, 1)]
    assert [round(math.degrees(yaw)) for yaw in headings(path, 0.5)] == [0, 0, 90, 90, 90, 90]
    assert headings([(2, 2), (2, 2)], 1.0) == [1.0, 1.0] and headings([], 1.0) == []
    assert round(math.degrees(headings([(1, 1), (0, 0)])[0])) == -135


def test_the_pose_channels_take_twenty_poses_a_second_at_most_and_one_while_the_robot_stands():
    """A robot polled 50 times a second: a second's wait is one pose, not fifty (the semplan channels keep every one)."""
    from semplan.runtime.record import McapRecorder
    from semplan.runtime.trace import StepRecord

    recorder = McapRecorder({}, "", lambda: None)
    times = [i / 50 for i in range(501)]
    still = StepRecord(0, 0.0, 10.0, 0, 0, "bedroom", "bedroom", [], {}, "", [], [(1.0, 1.0)] * 501, times)
    assert recorder._pose_samples(still) == list(range(0, 501, 50))
    moving = StepRecord(1, 10.0, 20.0, 1, 0, "kitchen", "kitchen", [], {}, "go to kitchen", [],
                        [(1.0 + i / 100, 1.0) for i in range(501)], [10 + t for t in times])
    chosen = recorder._pose_samples(moving)
    assert chosen[-1] == 500 and 150 < len(chosen) <= 200
    assert all(moving.times[j] - moving.times[i] >= 0.05 - 1e-9 for i, j in zip(chosen, chosen[1:-1]))


def test_the_sensed_world_follows_the_inputs_that_name_doors_and_objects(tmp_path):
    from semplan.runtime.record import SensedWorld
    from semplan.world.loader import load_floorplan

    world = SensedWorld(load_floorplan(str(HOUSE)))
    assert world.places == {"beer": "fridge_door", "cup": "kitchen", "book": "living_room"}
    assert world.see({"bedroom_door_open": True, "fridge_door_open": False, "location": "bedroom"}, "bedroom") == (
        {"bedroom_door": True}, {})
    assert world.see({"has_beer": True}, "fridge") == ({}, {"beer": "robot"})
    assert world.see({"has_beer": True, "cup_in_bedroom": True}, "fridge") == ({}, {"cup": "bedroom"})
    assert world.see({"has_beer": False}, "living_room") == ({}, {"beer": "living_room"})  # put down where it stands
    assert world.see({"has_beer": False, "bedroom_door_open": True}, "kitchen") == ({}, {})
    assert world.world((1.0, 2.0), "kitchen")["objects"] == {"beer": "living_room", "cup": "bedroom", "book": "living_room"}


HANDLERS = '''"""A robot of handlers in the house: moves arrive at once at a free point of the region, doors open, the beer is held."""
from semplan.world.loader import load_floorplan

HOUSE = load_floorplan(MAP)
POSE = [HOUSE.robot.start]
OPEN = {"bathroom_door"}
HELD = set()


def pose():
    return POSE[0]


def drive(verb, target):
    POSE[0] = HOUSE.free_point_in_region(target)


def open_it(verb, target):
    OPEN.add(target)


def grab(verb, target):
    HELD.add(target)


def read(name):
    if name.startswith("has_"):
        return name[4:] in HELD
    return name[:-5] in OPEN
'''


@pytest.fixture
def handler_robot(tmp_path):
    """A robot file of Python handlers (beside it) on maps/house.yaml; its module is forgotten afterwards."""
    (tmp_path / "foxglove_toy.py").write_text(HANDLERS.replace("MAP", repr(str(HOUSE))))
    robot = tmp_path / "toy.yaml"
    robot.write_text(f"""format: 1
name: toy
map: {HOUSE}
pose: foxglove_toy:pose
sensors:
  has_beer: foxglove_toy:read
  bedroom_door_open: foxglove_toy:read
  bathroom_door_open: foxglove_toy:read
  fridge_door_open: foxglove_toy:read
actions:
  move: foxglove_toy:drive
  open: foxglove_toy:open_it
  grab beer: foxglove_toy:grab
""")
    yield robot
    sys.modules.pop("foxglove_toy", None)


def test_a_run_on_a_handler_robot_is_on_the_wall_clock_and_replay_draws_it(handler_robot, tmp_path):
    record, picture = tmp_path / "run.mcap", tmp_path / "run.svg"
    before = time.time_ns()
    result = CliRunner().invoke(main, ["run", BEER, "--robot", str(handler_robot), "--record", str(record), "--json",
                                       "--max-steps", "30", "--speedup", "50"])
    after = time.time_ns()
    assert result.exit_code == 0, result.output
    trace = json.loads(result.output)["trace"]
    assert trace["outcome"]["task"] == "done" and trace["steps"][-1]["sensors"]["has_beer"] is True
    assert "open" not in trace["final_world"]  # the robot reports no world: the picture is drawn from its inputs
    summary, metadata, attachments, messages = read_all(record)
    fields = metadata["semplan"]
    assert fields["clock"] == "wall" and fields["robot"] == str(handler_robot) and str(handler_robot) not in attachments
    epoch = int(fields["epoch_ns"])
    assert before <= epoch <= after  # the wall clock when the run's clock started
    end = epoch + round(trace["steps"][-1]["time"][1] * 1e9)  # then the run's clock, 50 times faster here
    assert all(epoch <= m.log_time <= end + 10 ** 6 for _, _, _, m in messages)
    assert {"/floorplan", "/tf", "/robot/pose", "/robot/path", "/log"} <= {c.topic for c in summary.channels.values()}

    result = CliRunner().invoke(main, ["replay", str(record), "--render", str(picture)])
    assert result.exit_code == 0, result.output
    svg = picture.read_text()
    assert "bedroom_door" in svg and "kitchen" in svg
    # drawn with the world its inputs reported: the bedroom door opened, the beer on the robot at the end
    from semplan.runtime.record import read_recording, with_sensed_world
    from semplan.world.loader import load_floorplan

    drawn = with_sensed_world(read_recording(str(record)).trace, load_floorplan(str(HOUSE)))
    assert drawn.initial_world["open"] == {"bedroom_door": False, "bathroom_door": True, "fridge_door": False}
    assert drawn.final_world["open"]["bedroom_door"] is True and drawn.final_world["objects"]["beer"] == "robot"
    opened = next(s for s in trace["steps"] if s["sensors"]["bedroom_door_open"])
    assert (opened["time"][0], "bedroom_door", True) in drawn.openings
    assert [(name, place) for _, name, place in drawn.object_moves] == [("beer", "robot")]


def rerecorded(record: Path, out: Path, with_map: bool) -> Path:
    """``record``'s run recorded again without its floorplan channel's text, with or without the map attached."""
    from semplan.runtime.record import McapRecorder, Provenance, read_recording
    from semplan.synthesis.controller import ControllerState

    trace = read_recording(str(record)).trace
    sources = Provenance({"map": "house.yaml"}, [("house.yaml", "application/yaml", HOUSE.read_bytes())] if with_map else [])
    stream = open(out, "wb")
    recorder = McapRecorder({"spec": trace.spec_name, "map": "", "scenario": trace.scenario, "sync": trace.sync}, "",
                            lambda: stream, str(out), EPOCH_NS, sources)
    for step in trace.steps:
        recorder.step(step, ControllerState(step.controller_state, {}, step.goal))
    recorder.finish(trace)
    return out


def test_replay_draws_on_the_attached_map_or_on_map_and_says_what_to_pass_when_it_has_neither(handler_robot, tmp_path):
    record = tmp_path / "run.mcap"
    assert CliRunner().invoke(main, ["run", BEER, "--robot", str(handler_robot), "--record", str(record),
                                     "--max-steps", "30", "--speedup", "50"]).exit_code == 0
    attached = rerecorded(record, tmp_path / "attached.mcap", with_map=True)
    bare = rerecorded(record, tmp_path / "bare.mcap", with_map=False)
    assert "/floorplan" not in {c.topic for c in read_all(bare)[0].channels.values()}
    picture = tmp_path / "run.svg"
    result = CliRunner().invoke(main, ["replay", str(attached), "--render", str(picture)])
    assert result.exit_code == 0, result.output
    assert "bedroom_door" in picture.read_text()
    picture.unlink()
    result = CliRunner().invoke(main, ["replay", str(bare), "--render", str(picture)])
    assert result.exit_code == 2 and "holds no floorplan" in result.output and "--map" in result.output
    assert "Traceback" not in result.output and not picture.exists()
    result = CliRunner().invoke(main, ["replay", str(bare), "--render", str(picture), "--map", str(HOUSE)])
    assert result.exit_code == 0, result.output
    assert "bedroom_door" in picture.read_text()
