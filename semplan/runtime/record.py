"""Runs recorded as MCAP (the log format of ROS 2 bags and Foxglove), and read back for ``semplan replay``.

Two sets of channels. semplan's own, which ``replay`` reads: one JSON
channel each (with its JSON schema) for the controller's states, the actions
and their outcomes, the sensors the controller saw, the robot's pose, the
floorplan (the map file's text, so a replay needs nothing else), whole steps,
and the run's summary. And channels under Foxglove's well-known schemas
(semplan.runtime.foxglove), so Foxglove and Lichtblick show the run as it is:
the floorplan as a 3D scene, the robot's frame, pose and path, each step's
words as a log line, and the controller's state as flat JSON for the Plot
and State Transitions panels. A metadata record says which semplan wrote it,
how, from which files (with their SHA-256) and on which clock; the spec, its
includes, the floorplan and the controller are attached.

Log and publish times are Unix-epoch nanoseconds: the run's clock from the
recorder's epoch (the wall clock when ``run``'s clock started; for
``simulate`` its ``--epoch``, docs/robots.md).

The recording is streamed: each step ends a compressed chunk that goes to the
file at once, so a run that is killed (even by SIGKILL) leaves every step
before the one it was in, which ``replay`` shows as a recording cut off.

A recording is read like every other input (``read_user_bytes``: a regular
file under the size cap), and what its chunks decompress to counts against
the same cap, checked before anything is decompressed. Records are parsed
within their stated lengths and every checksum is checked, so a damaged or
foreign file is an error that says where, never a traceback.
"""

from __future__ import annotations

import dataclasses
import io
import json
import math
import signal
import struct
import types
import typing
import zlib
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import BinaryIO, NamedTuple

from semplan.errors import SemplanError, SourceSpan, max_input_bytes, read_user_bytes, read_user_file
from semplan.logic.expr import TRUE
from semplan.logic.gr1 import Clause
from semplan.runtime.monitor import RunOutcome, Tally, Violation
from semplan.runtime.trace import Outcome, Reentry, StepRecord, Trace
from semplan.synthesis.controller import ControllerState

PROFILE = "semplan"

_STEP_REF = {"type": "integer", "description": "the controller step"}
CHANNELS: dict[str, dict] = {
    "/semplan/run": {
        "title": "semplan.run", "type": "object", "required": ["kind"],
        "description": "kind 'start': spec, map, scenario, seed, sync; kind 'end': the trace without its steps",
        "properties": {"kind": {"enum": ["start", "end"]}},
    },
    "/semplan/floorplan": {
        "title": "semplan.floorplan", "type": "object", "required": ["path", "yaml"],
        "properties": {"path": {"type": "string"}, "yaml": {"type": "string", "description": "the map file's text"}},
    },
    "/semplan/controller": {
        "title": "semplan.controller_state", "type": "object", "required": ["step", "state", "goal", "values"],
        "properties": {"step": _STEP_REF, "state": {"type": "integer"}, "goal": {"type": "integer"}, "values": {"type": "object"}},
    },
    "/semplan/actions": {
        "title": "semplan.action", "type": "object", "required": ["step", "verb", "success", "words"],
        "description": "one action and its outcome (note, blocked_by, interrupted_in, no_effect when they apply)",
        "properties": {"step": _STEP_REF, "verb": {"type": "string"}, "success": {"type": "boolean"}, "words": {"type": "string"}},
    },
    "/semplan/sensors": {
        "title": "semplan.sensors", "type": "object", "required": ["step", "values"],
        "properties": {"step": _STEP_REF, "values": {"type": "object", "description": "the inputs the controller saw"}},
    },
    "/semplan/pose": {
        "title": "semplan.pose", "type": "object", "required": ["step", "x", "y"],
        "properties": {"step": _STEP_REF, "x": {"type": "number"}, "y": {"type": "number"}},
    },
    "/semplan/steps": {
        "title": "semplan.step", "type": "object", "required": ["step"],
        "description": "a whole step as in the trace of --json",
        "properties": {"step": _STEP_REF},
    },
}

#: the signals that would stop a write half-way through a chunk; held back until the chunk is in the file
_HELD_SIGNALS = {signal.SIGINT, signal.SIGTERM}


#: the flat JSON of the controller's state for Foxglove's Plot and State Transitions panels (one message a step)
STATE_TOPIC = "/controller/state"
STATE_SCHEMA = {
    "title": "semplan.state", "type": "object", "required": ["step", "state", "goal"],
    "description": "the step, the controller state's id, the goal it pursues, and each variable's value under its name"
                   " (a variable called step, state or goal under variable_<name>)",
    "properties": {"step": _STEP_REF, "state": {"type": "integer"}, "goal": {"type": "integer"}},
    "additionalProperties": {"type": ["boolean", "integer", "string", "null"]},
}

#: run-clock seconds between two poses on Foxglove's channels, at most, while the robot moves and while it stands
POSE_PERIOD, STILL_PERIOD = 0.05, 1.0

#: the name of the metadata record semplan writes, and of the attachments' roles in it
METADATA_NAME = "semplan"

#: media types of the attached files, by suffix
_MEDIA_TYPES = {".spec": "text/x-semplan-spec; charset=utf-8", ".yaml": "application/yaml", ".yml": "application/yaml",
                ".json": "application/json", ".ctrl": "text/x-semplan-ctrl; charset=utf-8",
                ".slugsin": "text/x-slugsin; charset=utf-8"}


def _ns(seconds: float) -> int:
    return max(0, int(round(seconds * 1e9)))


@dataclasses.dataclass
class Provenance:
    """Where a run came from: the metadata record's fields and the files attached (name, media type, bytes)."""

    metadata: dict[str, str]
    attachments: list[tuple[str, str, bytes]]


def provenance(spec_metadata: dict, map_path: str, *, command: str, seed: int | None = None,
               controller: str | None = None, robot: str | None = None, clock: str) -> Provenance:
    """The metadata and attachments of a recording: semplan's version, the command line, each file and its SHA-256.

    ``spec_metadata`` is a compiled spec's (its file and includes); every
    file is read as inputs are (``read_user_bytes``: a regular file under
    the size cap), and it was read already by the command that records.
    """
    import hashlib
    from importlib.metadata import PackageNotFoundError, version

    try:
        semplan_version = version("semplan")
    except PackageNotFoundError:
        semplan_version = "unknown"
    metadata = {"semplan_version": semplan_version, "command": command, "clock": clock}
    attachments = []
    spec_file = spec_metadata.get("spec_file") or spec_metadata.get("source")
    files = [("spec", spec_file), *(("include", path) for path in spec_metadata.get("includes", ())),
             ("map", map_path), ("controller", controller), ("robot", robot)]
    for role, path in files:
        if not path or str(path).startswith("<"):
            continue
        data = read_user_bytes(str(path), kind=role)
        digest = hashlib.sha256(data).hexdigest()
        if role == "include":
            metadata[f"include:{path}"] = digest
        else:
            metadata[role], metadata[f"{role}_sha256"] = str(path), digest
        if role != "robot":  # a robot file is code and may hold what is not the recording's to carry
            attachments.append((str(path), _MEDIA_TYPES.get(Path(str(path)).suffix.lower(), "text/plain"), data))
    if seed is not None:
        metadata["seed"] = str(seed)
    return Provenance(metadata, attachments)


def recording_epoch(given: str | None) -> int:
    """The Unix time in nanoseconds at which a simulated run's clock reads 0.

    ``given`` (``simulate --epoch``) is Unix seconds or an ISO 8601 date and
    time (UTC unless it says otherwise); without it $SOURCE_DATE_EPOCH (the
    reproducible-builds convention), so the same seed gives the same file;
    without that, now.
    """
    import datetime
    import os
    import time

    where = "--epoch"
    if given is None:
        given, where = os.environ.get("SOURCE_DATE_EPOCH"), "$SOURCE_DATE_EPOCH"
        if given is None:
            return time.time_ns()
    text = given.strip()
    try:
        seconds = float(text)
    except ValueError:
        try:
            moment = datetime.datetime.fromisoformat(text)
        except ValueError:
            raise SemplanError(f"{where} {given[:60]!r}: expected Unix seconds or an ISO 8601 date and time"
                               " (2026-12-24T06:00:00Z)") from None
        if moment.tzinfo is None:
            moment = moment.replace(tzinfo=datetime.timezone.utc)
        seconds = moment.timestamp()
    if not math.isfinite(seconds) or not 0 <= seconds < 2 ** 63 / 1e9 - 1e7:
        raise SemplanError(f"{where} {given[:60]!r}: a time between 1970 and 2262 (what nanoseconds in 64 bits hold)")
    return round(seconds * 1e9)


class SensedWorld:
    """Doors, containers and objects as the controller's inputs reported them, from the floorplan's start on.

    A robot that reports no world of its own (a handler robot) is drawn and
    shown with this world: ``<name>_open`` opens or closes a door or
    container, ``has_<object>`` puts an object on the robot, and
    ``<object>_in_<place>`` puts it in a place (the names a compiled spec
    gives these inputs, docs/architecture.md). What no input reports stays
    as the floorplan has it.
    """

    def __init__(self, floorplan):
        self.floorplan = floorplan
        self.open = {thing.name: thing.initially_open for thing in (*floorplan.doors, *floorplan.containers)}
        #: object -> its region or container, or "robot"
        self.places = {o.name: o.location for o in floorplan.objects}
        self._place_names = [*floorplan.region_names, *(c.name for c in floorplan.containers)]

    def see(self, sensors: dict, region: str | None) -> tuple[dict[str, bool], dict[str, str]]:
        """Take one step's inputs; the doors and containers that changed, and the objects that moved (to their place)."""
        opened = {name: bool(sensors[f"{name}_open"]) for name in self.open
                  if f"{name}_open" in sensors and bool(sensors[f"{name}_open"]) != self.open[name]}
        moved = {}
        for name, place in self.places.items():
            held = sensors.get(f"has_{name}")
            now = next((p for p in self._place_names if sensors.get(f"{name}_in_{p}") is True), None)
            if held is True:
                now = "robot"
            elif held is False and place == "robot" and now is None:
                now = region  # put down where the robot stands
            if now is not None and now != place:
                moved[name] = now
        self.open.update(opened)
        self.places.update(moved)
        return opened, moved

    def world(self, pose, region: str | None = None) -> dict:
        """The world as a trace's ``initial_world`` or ``final_world`` holds it."""
        return {"pose": list(pose), "region": region, "open": dict(self.open), "objects": dict(self.places), "person": None}


def with_sensed_world(trace: Trace, floorplan) -> Trace:
    """``trace`` with the world its inputs reported (SensedWorld), for a robot that recorded no world to draw.

    Step 0's inputs are the world at the start; each later step's inputs
    change it at the step's start time.
    """
    world = SensedWorld(floorplan)
    pose = tuple(trace.initial_world.get("pose") or floorplan.robot.start)
    region = trace.initial_world.get("region")
    initial, openings, object_moves = None, [], []
    for position, step in enumerate(trace.steps):
        opened, moved = world.see(step.sensors, step.actual_region or region)
        if position == 0:
            initial = world.world(pose, region)
        else:
            openings += [(step.start_time, name, is_open) for name, is_open in opened.items()]
            object_moves += [(step.start_time, name, place) for name, place in moved.items()]
        pose, region = tuple(step.path[-1]) if step.path else pose, step.actual_region or region
    return dataclasses.replace(trace, initial_world=initial or world.world(pose, region), final_world=world.world(pose, region),
                               openings=openings, object_moves=object_moves, person_moves=[])


class McapRecorder:
    """Streams a run as MCAP into the file ``open_stream`` opens, one chunk per step.

    The file is opened when the run's first step is recorded (or its end), so
    a run that never starts (no robot at the endpoint) leaves no file. A write
    that fails (a full disk) stops the recording, not the run: ``finish``
    reports it once the robot is stopped, and the file keeps what was written.
    ``epoch_ns`` is the Unix time in nanoseconds at which the run's clock
    reads 0; set it before the first step (``run`` sets it as the robot's
    clock starts).
    """

    def __init__(self, header: dict, map_path: str, open_stream: Callable[[], BinaryIO], name: str = "the recording",
                 epoch_ns: int = 0, sources: Provenance | None = None):
        self.header = header
        self.name = name
        self.open_stream = open_stream
        self.map_path = str(map_path)
        self.map_text = read_user_file(map_path, kind="floorplan") if map_path and Path(map_path).is_file() else ""
        self.epoch_ns = epoch_ns
        self.sources = sources or Provenance({}, [])
        self.stream: BinaryIO | None = None
        self.writer = None
        self.channels: dict[str, int] = {}
        self.sequence = 0
        self.failure: str | None = None
        #: the steps that are in the file
        self.steps_written = 0
        #: the floorplan's scene and the world the inputs report, when the recording has a floorplan
        self.scene = self.world = None
        #: object -> the point where the robot put it down in a region
        self.put_down: dict[str, tuple[float, float]] = {}
        #: the robot's heading, carried from step to step
        self.yaw = 0.0
        #: (time, point) of the last pose the Foxglove channels were given
        self.last_pose: tuple[float, tuple] | None = None

    def _start(self) -> None:
        from mcap.writer import IndexType, Writer

        from semplan.runtime import foxglove
        from semplan.world.loader import parse_floorplan

        if self.map_text:
            floorplan = parse_floorplan(self.map_text, self.map_path)
            self.scene, self.world = foxglove.SceneBuilder(floorplan), SensedWorld(floorplan)
        self.stream = self.open_stream()
        # no message indexes (optional in MCAP; readers find a chunk's messages in it): a step is then one chunk
        # record, so a write that fails part-way leaves the steps before it whole, and no index of a step not counted
        self.writer = Writer(self.stream, enable_data_crcs=True, index_types=IndexType.ALL & ~IndexType.MESSAGE)
        self.writer.start(profile=PROFILE, library="semplan")
        self.writer.add_metadata(METADATA_NAME, {**self.sources.metadata, "epoch_ns": str(self.epoch_ns)})
        for name, media_type, data in self.sources.attachments:
            self.writer.add_attachment(self.epoch_ns, self.epoch_ns, name, media_type, data)
        for topic, schema in {**CHANNELS, STATE_TOPIC: STATE_SCHEMA}.items():
            schema_id = self.writer.register_schema(schema["title"], "jsonschema", json.dumps(schema).encode())
            self.channels[topic] = self.writer.register_channel(topic, "json", schema_id)
        for topic, schema in foxglove.TOPICS.items():
            if topic == "/floorplan" and self.scene is None:
                continue
            schema_id = self.writer.register_schema(schema, "protobuf", foxglove.descriptor_set(schema))
            self.channels[topic] = self.writer.register_channel(topic, "protobuf", schema_id)
        self._write("/semplan/run", 0.0, {"kind": "start", **self.header})
        self._write("/semplan/floorplan", 0.0, {"path": self.map_path, "yaml": self.map_text})
        if self.scene is not None:
            self._floorplan(0.0)

    def _floorplan(self, seconds: float) -> None:
        """The whole scene, as the inputs reported the world so far."""
        self._put("/floorplan", seconds, lambda ns: self.scene.scene(ns, self.world.open, self.world.places, self.put_down))

    def _write(self, topic: str, seconds: float, data: dict) -> None:
        self._put(topic, seconds, lambda ns: json.dumps(data, default=str).encode())

    def _put(self, topic: str, seconds: float, encode: Callable[[int], bytes]) -> None:
        """One message on ``topic`` at ``seconds`` of the run's clock; ``encode`` makes it from its epoch stamp."""
        self.sequence += 1
        stamp = self.epoch_ns + _ns(seconds)
        self.writer.add_message(self.channels[topic], stamp, encode(stamp), stamp, self.sequence)

    def _recorded(self, write: Callable[[], None], last: bool = False) -> None:
        """Run ``write`` and put what it wrote into the file as a whole chunk (the whole file when ``last``)."""
        if self.failure is not None:
            return
        held = signal.pthread_sigmask(signal.SIG_BLOCK, _HELD_SIGNALS)
        try:
            if self.writer is None:
                self._start()
            write()
            if last:
                self.writer.finish()
            self.writer.flush()
        except OSError as exc:
            self.failure = exc.strerror or exc.__class__.__name__
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, held)

    def step(self, record: StepRecord, state: ControllerState) -> None:
        data = record.to_json()
        index = record.index

        def write() -> None:
            self._write("/semplan/controller", record.start_time,
                        {"step": index, "state": state.id, "goal": state.goal, "values": dict(state.values)})
            self._write(STATE_TOPIC, record.start_time, state_fields(index, state))
            self._write("/semplan/sensors", record.start_time, {"step": index, "values": data["sensors"]})
            self._foxglove_step(record)
            for t, (x, y) in zip(record.times, record.path):
                self._write("/semplan/pose", t, {"step": index, "x": x, "y": y})
            for outcome in data["outcomes"]:
                self._write("/semplan/actions", record.end_time, {"step": index, **outcome})
            self._write("/semplan/steps", record.end_time, data)

        self._recorded(write)
        self.steps_written += self.failure is None

    def _foxglove_step(self, record: StepRecord) -> None:
        """The step in Foxglove's schemas: what the inputs changed in the scene, the path, the robot's frame and pose, the log line."""
        from semplan.runtime import foxglove

        if self.world is not None:
            opened, moved = self.world.see(record.sensors, record.actual_region or record.location)
            if opened or moved:  # an object put down in a region lies where the robot stood (where this step starts)
                regions = set(self.scene.floorplan.region_names)
                for name, place in moved.items():
                    self.put_down.pop(name, None)
                    if place in regions and record.path:
                        self.put_down[name] = tuple(record.path[0])
                self._floorplan(record.start_time)
        yaws = foxglove.headings(record.path, self.yaw)
        self.yaw = yaws[-1] if yaws else self.yaw
        self._put("/robot/path", record.start_time, lambda ns: foxglove.poses_in_frame(ns, record.path, yaws))
        for i in self._pose_samples(record):
            (x, y), yaw = record.path[i], yaws[i]
            self._put("/tf", record.times[i], lambda ns: foxglove.frame_transform(ns, x, y, yaw))
            self._put("/robot/pose", record.times[i], lambda ns: foxglove.pose_in_frame(ns, x, y, yaw))
        trouble = any(not o.success for o in record.outcomes) or record.reentry is not None
        words = "; ".join([record.words or "(nothing to do)", *record.events])
        self._put("/log", record.end_time, lambda ns: foxglove.log(ns, foxglove.WARNING if trouble else foxglove.INFO,
                                                               "semplan.step", f"step {record.index}: {words}"))

    def _pose_samples(self, record: StepRecord) -> list[int]:
        """The samples of the step's path the robot's frame and pose are given at: at most one every POSE_PERIOD
        while it moves, one every STILL_PERIOD while it stands (a robot polled 50 times a second for an hour
        would write millions), and the step's last."""
        chosen = []
        for i, (t, point) in enumerate(zip(record.times, record.path)):
            last = self.last_pose
            period = STILL_PERIOD if last is not None and tuple(point) == last[1] else POSE_PERIOD
            if last is None or t - last[0] >= period or i == len(record.path) - 1:
                chosen.append(i)
                self.last_pose = (t, tuple(point))
        return chosen

    def finish(self, trace: Trace) -> None:
        summary = trace.to_json()
        summary.pop("steps")
        end = trace.steps[-1].end_time if trace.steps else 0.0

        def write() -> None:
            self._final_log(trace, end)
            self._write("/semplan/run", end, {"kind": "end", **summary})

        self._recorded(write, last=True)
        if self.stream is not None:
            try:
                self.stream.close()
            except OSError as exc:
                self.failure = self.failure or exc.strerror
        if self.failure is not None:
            raise SemplanError(f"cannot write {self.name}: {self.failure}; it holds the first {self.steps_written} steps"
                               f" of the {len(trace.steps)} the run took (semplan replay shows them)")

    def _final_log(self, trace: Trace, end: float) -> None:
        """How the run ended, as the last log line: an error naming the broken rule's file and line, if one was."""
        from semplan.runtime import foxglove

        outcome = trace.outcome
        done = outcome is not None and outcome.exit_code == 0
        verdict = f"task {outcome.task}: {outcome.message}; " if outcome is not None else ""
        message = f"{verdict}the run stopped {trace.stop}: {trace.stop_message}"
        origin = outcome.violation.clause.origin if outcome is not None and outcome.violation is not None else None
        level = foxglove.INFO if done else foxglove.ERROR if origin is not None else foxglove.WARNING
        self._put("/log", end, lambda ns: foxglove.log(ns, level, "semplan.run", message, origin.file if origin else "",
                                                       origin.line if origin else 0))


def state_fields(step: int, state: ControllerState) -> dict:
    """The controller's state as flat JSON: step, state id, goal, and each variable's value under its name."""
    fields = {"step": step, "state": state.id, "goal": state.goal}
    for name, value in state.values.items():
        fields[f"variable_{name}" if name in ("step", "state", "goal") else name] = value
    return fields


class Recording(NamedTuple):
    """What ``replay`` needs from a recording; ``cut_off`` says why it ends early (None when it is whole)."""

    trace: Trace
    map_path: str
    #: the floorplan's text: from the floorplan channel, else the attached map file, else empty
    map_text: str
    cut_off: str | None = None
    #: the fields of the metadata record semplan writes (empty in a recording made before it wrote one)
    metadata: dict[str, str] = {}


class _Damaged(Exception):
    """A record that cannot be what an MCAP writer wrote; ``offset`` is where it starts in the file."""

    def __init__(self, offset: int, why: str):
        super().__init__(why)
        self.offset = offset


class _CutOff(Exception):
    """The file ends inside the record at ``offset``."""

    def __init__(self, offset: int):
        self.offset = offset


_MAGIC = b"\x89MCAP0\r\n"
_RECORD_HEAD = struct.Struct("<BQ")
#: MCAP opcodes (mcap.opcode.Opcode), the ones a replay reads
_HEADER, _FOOTER, _SCHEMA, _CHANNEL, _MESSAGE, _CHUNK = 0x01, 0x02, 0x03, 0x04, 0x05, 0x06
_ATTACHMENT, _METADATA, _DATA_END = 0x09, 0x0C, 0x0F


def _records(data: bytes, start: int, base: int) -> Iterator[tuple[int, int, bytes]]:
    """``(offset, opcode, body)`` of each record in ``data`` from ``start``; ``base`` is ``data``'s place in the file."""
    offset = start
    while offset < len(data):
        if offset + _RECORD_HEAD.size > len(data):
            raise _CutOff(base + offset)
        opcode, length = _RECORD_HEAD.unpack_from(data, offset)
        body_start = offset + _RECORD_HEAD.size
        if length > len(data) - body_start:
            raise _CutOff(base + offset)
        yield base + offset, opcode, data[body_start:body_start + length]
        offset = body_start + length


def _parsed(record_type, body: bytes, offset: int, *extra):
    """``record_type.read`` (mcap.records) confined to ``body``: whatever it trips on is damage at ``offset``."""
    from mcap.data_stream import ReadDataStream
    from mcap.exceptions import McapError

    try:
        return record_type.read(ReadDataStream(io.BytesIO(body)), *extra)
    except (McapError, struct.error, ValueError, OverflowError) as exc:
        raise _Damaged(offset, f"a {record_type.__name__.lower()} record that cannot be read ({exc or 'too short'})") from None


def _decompressed(chunk, offset: int, budget: int) -> bytes:
    """A chunk's records, decompressed without ever holding more than it says it holds (and at most ``budget``)."""
    declared = chunk.uncompressed_size
    if declared > budget:
        raise _Damaged(offset, f"a chunk that decompresses to {declared:,} bytes, beyond the limit of what a recording"
                               f" may hold ({max_input_bytes() / 2 ** 20:g} MB; raise it with semplan --max-input-mb)")
    if chunk.compression == "":
        data = chunk.data
    elif chunk.compression == "zstd":
        import zstandard

        try:
            with zstandard.ZstdDecompressor().stream_reader(chunk.data, read_across_frames=True) as reader:
                data = reader.read(declared + 1)
        except zstandard.ZstdError as exc:
            raise _Damaged(offset, f"a chunk whose zstd data is damaged ({exc})") from None
    elif chunk.compression == "lz4":
        import lz4.frame

        try:
            data = lz4.frame.LZ4FrameDecompressor().decompress(chunk.data, max_length=declared + 1)
        except (RuntimeError, ValueError) as exc:
            raise _Damaged(offset, f"a chunk whose lz4 data is damaged ({exc})") from None
    else:
        raise _Damaged(offset, f"a chunk compressed as {chunk.compression!r}, which MCAP does not define")
    if len(data) != declared:
        raise _Damaged(offset, f"a chunk that says it holds {declared:,} bytes but decompresses to"
                               f" {'more' if len(data) > declared else f'{len(data):,}'}")
    if chunk.uncompressed_crc and zlib.crc32(data) != chunk.uncompressed_crc:
        raise _Damaged(offset, "a chunk whose checksum does not match its contents")
    return data


class _Messages:
    """The JSON messages of a semplan recording, record by record, with the checks of the module docstring."""

    def __init__(self, path: str):
        self.path = path
        self.channels: dict[int, str] = {}
        self.budget = max_input_bytes()
        self.start: dict = {}
        self.end: dict | None = None
        self.steps: list[dict] = []
        self.floorplan: dict = {}
        self.metadata: dict[str, str] = {}
        #: attachment name -> its bytes
        self.attachments: dict[str, bytes] = {}

    def read(self, raw: bytes) -> None:
        """Every record of the file; raises _CutOff or _Damaged where the file stops being a whole recording."""
        from mcap.records import Chunk, DataEnd, Footer, Header

        if not raw.startswith(_MAGIC):
            if _MAGIC.startswith(raw):
                raise _CutOff(0)
            raise SemplanError(f"{self.path}: not an MCAP file (it does not start as one)")
        seen_header = False
        for offset, opcode, body in _records(raw, len(_MAGIC), 0):
            if not seen_header:
                if opcode != _HEADER:
                    raise _Damaged(offset, "the first record is not the MCAP header")
                profile = _parsed(Header, body, offset).profile
                if profile != PROFILE:
                    raise SemplanError(f"{self.path}: an MCAP file, but not a semplan run (profile {profile[:80]!r})")
                seen_header = True
            elif opcode == _CHUNK:
                chunk = _parsed(Chunk, body, offset)
                data = _decompressed(chunk, offset, self.budget)
                self.budget -= len(data)
                for inner_offset, inner_opcode, inner_body in self._inside(data, offset):
                    self._take(inner_opcode, inner_body, inner_offset)
            elif opcode == _DATA_END:
                crc = _parsed(DataEnd, body, offset).data_section_crc
                if crc and crc != zlib.crc32(raw[:offset]):
                    raise _Damaged(offset, "the checksum of the data does not match it")
            elif opcode == _FOOTER:
                footer = _parsed(Footer, body, offset)
                self._check_summary(raw, offset, footer)
                end = offset + _RECORD_HEAD.size + len(body)
                if raw[end:] != _MAGIC:
                    if _MAGIC.startswith(raw[end:]):
                        raise _CutOff(end)
                    raise _Damaged(end, "something follows the footer where the closing magic belongs")
                return
            else:
                self._take(opcode, body, offset)
        raise _CutOff(len(raw))

    def _inside(self, data: bytes, offset: int) -> Iterator[tuple[int, int, bytes]]:
        try:
            yield from _records(data, 0, 0)
        except _CutOff:
            raise _Damaged(offset, "a chunk whose records do not fit in it") from None

    @staticmethod
    def _check_summary(raw: bytes, offset: int, footer) -> None:
        if not footer.summary_crc:
            return
        start = footer.summary_start or offset
        if not 0 < start <= offset:
            raise _Damaged(offset, "a footer that points outside the file")
        fields = struct.pack("<BQQQ", _FOOTER, 20, footer.summary_start, footer.summary_offset_start)
        if zlib.crc32(fields, zlib.crc32(raw[start:offset])) != footer.summary_crc:
            raise _Damaged(start, "the checksum of the summary does not match it")

    def _take(self, opcode: int, body: bytes, offset: int) -> None:
        from mcap.records import Attachment, Channel, Message, Metadata

        if opcode == _ATTACHMENT:
            if len(body) < 4 or (struct.unpack_from("<I", body, len(body) - 4)[0] not in (0, zlib.crc32(body[:-4]))):
                raise _Damaged(offset, "an attachment whose checksum does not match it")
            attachment = _parsed(Attachment, body, offset)
            self.attachments[attachment.name] = attachment.data
        elif opcode == _METADATA:
            metadata = _parsed(Metadata, body, offset)
            if metadata.name == METADATA_NAME:
                self.metadata = metadata.metadata
        elif opcode == _CHANNEL:
            channel = _parsed(Channel, body, offset)
            if channel.topic in CHANNELS and channel.message_encoding != "json":
                raise _Damaged(offset, f"channel {channel.topic[:80]} holds {channel.message_encoding[:40]!r} messages,"
                                       " not semplan's JSON")
            self.channels[channel.id] = channel.topic
        elif opcode == _MESSAGE:
            message = _parsed(Message, body, offset, len(body))
            if message.channel_id not in self.channels:
                raise _Damaged(offset, f"a message on channel {message.channel_id}, which the recording never declared")
            topic = self.channels[message.channel_id]
            if topic in CHANNELS:
                self._message(topic, message.data, offset)

    def _message(self, topic: str, data: bytes, offset: int) -> None:
        try:
            value = json.loads(data)
        except (ValueError, RecursionError) as exc:
            raise _Damaged(offset, f"a message on {topic} that is not JSON ({str(exc)[:80]})") from None
        if not isinstance(value, dict):
            raise _Damaged(offset, f"a message on {topic} that is not a JSON object")
        if topic == "/semplan/steps":
            self.steps.append(value)
        elif topic == "/semplan/floorplan":
            self.floorplan = value
        elif topic == "/semplan/run":
            if value.get("kind") == "end":
                self.end = value
            elif value.get("kind") == "start":
                self.start = value


def read_recording(path: str) -> Recording:
    """The trace, the map's path and the map's text, from a recording alone; a cut-off recording's steps so far.

    A recording cut off (its run killed, or the file truncated) gives the
    steps it holds and ``cut_off`` saying where it ends; a damaged or foreign
    file is a SemplanError that says what is wrong and where.
    """
    raw = read_user_bytes(path, kind="recording")
    messages = _Messages(path)
    cut_off = None
    try:
        messages.read(raw)
    except _Damaged as damage:
        raise SemplanError(f"{path}: a damaged recording: at byte {damage.offset:,}, {damage}") from None
    except _CutOff as cut:
        if not messages.start and not messages.steps:
            raise SemplanError(f"{path}: the recording is cut off at byte {cut.offset:,}, before its first step"
                               " (the run was killed as it started, or the file was truncated)") from None
        cut_off = (f"the recording is cut off at byte {cut.offset:,}, after {len(messages.steps)} whole steps (the run"
                   " was killed, its disk was full, or the file was truncated): the end of the run is not in it")
    if cut_off is None and messages.end is None:
        raise SemplanError(f"{path}: the recording has no end of run")
    floorplan = messages.floorplan
    map_path, map_text = floorplan.get("path", ""), floorplan.get("yaml", "")
    if not isinstance(map_path, str) or not isinstance(map_text, str):
        raise SemplanError(f"{path}: the recorded floorplan is not a path and a text")
    attached = messages.attachments.get(messages.metadata.get("map", ""))
    if not map_text and attached is not None:
        map_path = map_path or messages.metadata["map"]
        try:
            map_text = attached.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise SemplanError(f"{path}: the attached floorplan {map_path[:80]} is not UTF-8 text ({exc.reason}"
                               f" at byte {exc.start})") from None
    try:
        if cut_off is not None:
            trace = _trace_so_far(messages.start, messages.steps, cut_off)
        else:
            trace = trace_from_json({**messages.end, "steps": messages.steps})
    except (KeyError, TypeError, ValueError, AttributeError, IndexError) as exc:
        raise SemplanError(f"{path}: a recording whose run is not what semplan records ({type(exc).__name__}:"
                           f" {str(exc)[:80]})") from None
    wrong = _misfit(trace, Trace, "the run")
    if wrong is None and cut_off is None and trace.outcome is None:
        wrong = "its end has no verdict on the run"
    if wrong is not None:
        raise SemplanError(f"{path}: a recording whose run is not what semplan records: {wrong}")
    return Recording(trace, map_path, map_text, cut_off, messages.metadata)


def _misfit(value, hint, where: str) -> str | None:
    """Where ``value`` (read back from a file) does not have the type its dataclass field declares, or None.

    The trace's own annotations are the schema, so a recording is held to
    whatever the trace holds today: a number that is a list, or a path point
    of one coordinate, is stopped here, not in the table or the picture.
    """
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin in (typing.Union, types.UnionType):
        misfits = [_misfit(value, option, where) for option in args]
        return None if None in misfits else misfits[0]
    if hint is type(None):
        return None if value is None else f"{where} is {type(value).__name__}, not empty"
    if hint is float:
        fits = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
        return None if fits else f"{where} is {_shown(value)}, not a finite number"
    if origin in (list, tuple, dict) or hint in (list, tuple, dict):
        kind = origin or hint
        if not isinstance(value, kind):
            return f"{where} is {type(value).__name__}, not a {kind.__name__}"
        if not args:
            return None
        if kind is dict:
            items = [(key, args[0], f"{where}: a key") for key in value]
            items += [(item, args[1], f"{where}[{str(key)[:40]!r}]") for key, item in value.items()]
        elif kind is tuple and args[-1] is not Ellipsis:
            if len(value) != len(args):
                return f"{where} has {len(value)} parts, not {len(args)}"
            items = [(item, arg, f"{where}[{i}]") for i, (item, arg) in enumerate(zip(value, args))]
        else:
            items = [(item, args[0], f"{where}[{i}]") for i, item in enumerate(value)]
        return next((wrong for item, arg, at in items if (wrong := _misfit(item, arg, at)) is not None), None)
    if dataclasses.is_dataclass(hint):
        if not isinstance(value, hint):
            return f"{where} is {type(value).__name__}, not a {hint.__name__}"
        hints = typing.get_type_hints(hint)
        return next((wrong for f in dataclasses.fields(hint)
                     if (wrong := _misfit(getattr(value, f.name), hints[f.name], f"{where}: {f.name}")) is not None), None)
    if isinstance(hint, type):
        return None if isinstance(value, hint) else f"{where} is {_shown(value)}, not {hint.__name__}"
    return None


def drawing_problem(trace: Trace, floorplan) -> str | None:
    """Why the recorded world cannot be drawn on the recorded floorplan (a name it does not have), or None."""
    regions = {r.name for r in floorplan.regions}
    openable = set(floorplan.openables)
    places = regions | {c.name for c in floorplan.containers} | {"robot"}
    for when, world in (("start", trace.initial_world), ("end", trace.final_world)):
        for key, hint in (("pose", tuple[float, float]), ("open", dict[str, bool]), ("objects", dict[str, str]),
                          ("person", str | None)):
            value = world.get(key) if key != "pose" else tuple(world.get(key) or ())
            wrong = _misfit(value, hint, f"the world at the {when}: {key}")
            if wrong is not None:
                return wrong
        if not openable <= set(world["open"]):
            return f"the world at the {when} does not say whether {sorted(openable - set(world['open']))[0]} is open"
        named = [*world["objects"].values(), *([world["person"]] if world["person"] else [])]
        if not set(named) <= places:
            return f"the world at the {when} names {sorted(set(named) - places)[0][:60]!r}, which the floorplan has not"
    changes = [(t[1], openable) for t in trace.openings] + [(t[2], places) for t in trace.object_moves]
    changes += [(t[1], regions) for t in trace.person_moves]
    unknown = next((name for name, known in changes if name not in known), None)
    return None if unknown is None else f"a change of the run names {unknown[:60]!r}, which the floorplan has not"


def _shown(value) -> str:
    return repr(value)[:40] if isinstance(value, (int, float, str)) else type(value).__name__


def _trace_so_far(start: dict, steps: list[dict], why: str) -> Trace:
    """The trace of a run whose recording was cut off: its steps, and no verdict (the run's end is not known)."""
    text = {key: str(start.get(key, "")) for key in ("spec", "map", "scenario", "sync")}
    return trace_from_json({**text, "seed": 0, "stop": "cut-off", "stop_message": why, "violated": [], "initial_world": {},
                            "final_world": {}, "openings": [], "object_moves": [], "person_moves": [], "outcome": None,
                            "steps": steps})


def trace_from_json(data: dict) -> Trace:
    """The inverse of ``Trace.to_json`` (up to its rounding)."""
    steps = [
        StepRecord(
            index=s["step"], start_time=s["time"][0], end_time=s["time"][1], controller_state=s["controller_state"],
            goal=s["goal"], location=s["location"], actual_region=s["actual_region"], actions=s["actions"],
            sensors=s["sensors"], words=s["words"], outcomes=[_outcome(o) for o in s["outcomes"]],
            path=[tuple(p) for p in s["path"]], times=s["times"], regions_crossed=s["regions_crossed"],
            crossed_at=s["crossed_at"], events=s["events"], memory=s["memory"], late=s.get("late", {}),
            reentry=Reentry.from_json(s["reentry"]) if s.get("reentry") else None,
            waiting_for=s.get("waiting_for"),
        )
        for s in data["steps"]
    ]
    return Trace(
        data["spec"], data["map"], data["scenario"], data["seed"], data["sync"], steps, data["stop"], data["stop_message"],
        data["violated"], data["initial_world"], data["final_world"],
        [tuple(o) for o in data["openings"]], [tuple(o) for o in data["object_moves"]], [tuple(o) for o in data["person_moves"]],
        _run_outcome(data["outcome"]) if data.get("outcome") else None,
        data.get("loop_from"),
    )


def _clause(data: dict) -> Clause:
    """A rule as a recording names it: its text and place; its formula is not recorded and not needed."""
    origin = None
    if data.get("origin"):
        file, line, col = data["origin"].rsplit(":", 2)
        origin = SourceSpan(file, int(line), int(col))
    return Clause(TRUE, origin, data["text"])


def _tally(data: dict) -> Tally:
    # recordings made before conditional goals were told apart have no "met"
    return Tally(_clause(data), data["times"], data["first_step"], data["first_time"], data.get("met"),
                 data.get("first_met_step"), data.get("first_met_time"), data.get("last_step"),
                 data.get("condition_step"), data.get("condition_time"), data.get("status", ""), data.get("owed_from"))


def _run_outcome(data: dict) -> RunOutcome:
    violation = data.get("violation")
    if violation is not None:
        violation = Violation(_clause(violation), violation["step"], tuple(violation["point"]), violation["time"],
                              violation["region"], tuple(violation.get("late", ())))
    return RunOutcome(data["task"], data["message"], [_tally(g) for g in data["goals"]],
                      [_tally(w) for w in data["waiting_for"]], violation, data.get("stopped_early", False))


def _outcome(data: dict) -> Outcome:
    return Outcome(
        data["success"], data["words"], data.get("note", ""), data.get("blocked_by"), data.get("interrupted_in"),
        data.get("no_effect", False), data["verb"], data.get("target"), data.get("delay", 0.0),
    )
