"""Runs recorded as MCAP (the log format of ROS 2 bags and Foxglove), and read back for ``semplan replay``.

One JSON channel each (with its JSON schema) for the controller's states, the
actions and their outcomes, the sensors the controller saw, the robot's pose,
the floorplan (the map file's text, so a replay needs nothing else), whole
steps, and the run's summary. Log times are the run's clock in nanoseconds:
virtual seconds under ``simulate``, wall-clock seconds under ``run``. The file
is written beside its target and moved into place when the run ends, so an
interrupted run still leaves a complete log and never half a file.
"""

from __future__ import annotations

import io
import json
from collections.abc import Callable
from pathlib import Path

from semplan.errors import SemplanError, SourceSpan, read_user_file
from semplan.execution.monitor import RunOutcome, Tally, Violation
from semplan.execution.primitives import Outcome
from semplan.execution.trace import Reentry, StepRecord, Trace
from semplan.logic.expr import TRUE
from semplan.logic.gr1 import Clause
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


def _ns(seconds: float) -> int:
    return max(0, int(round(seconds * 1e9)))


class McapRecorder:
    """Keeps a run as MCAP as it happens; ``finish`` completes it and hands the bytes to ``deliver``.

    The recording is built in memory and written once, through the same
    output rules as every other file (semplan.cli.outputs: checked before the
    run, atomic, a device written through, never over an input).
    """

    def __init__(self, header: dict, map_path: str, deliver: Callable[[bytes], None]):
        from mcap.writer import Writer

        self.deliver = deliver
        self.stream = io.BytesIO()
        self.writer = Writer(self.stream)
        self.writer.start(profile=PROFILE, library="semplan")
        self.channels = {}
        for topic, schema in CHANNELS.items():
            schema_id = self.writer.register_schema(schema["title"], "jsonschema", json.dumps(schema).encode())
            self.channels[topic] = self.writer.register_channel(topic, "json", schema_id)
        self.sequence = 0
        self.finished = False
        self._write("/semplan/run", 0.0, {"kind": "start", **header})
        text = read_user_file(map_path, kind="floorplan") if map_path and Path(map_path).is_file() else ""
        self._write("/semplan/floorplan", 0.0, {"path": str(map_path), "yaml": text})

    def _write(self, topic: str, seconds: float, data: dict) -> None:
        self.sequence += 1
        stamp = _ns(seconds)
        self.writer.add_message(self.channels[topic], stamp, json.dumps(data, default=str).encode(), stamp, self.sequence)

    def step(self, record: StepRecord, state: ControllerState) -> None:
        data = record.to_json()
        index = record.index
        self._write("/semplan/controller", record.start_time,
                    {"step": index, "state": state.id, "goal": state.goal, "values": dict(state.values)})
        self._write("/semplan/sensors", record.start_time, {"step": index, "values": data["sensors"]})
        for t, (x, y) in zip(record.times, record.path):
            self._write("/semplan/pose", t, {"step": index, "x": x, "y": y})
        for outcome in data["outcomes"]:
            self._write("/semplan/actions", record.end_time, {"step": index, **outcome})
        self._write("/semplan/steps", record.end_time, data)

    def finish(self, trace: Trace) -> None:
        summary = trace.to_json()
        summary.pop("steps")
        end = trace.steps[-1].end_time if trace.steps else 0.0
        self._write("/semplan/run", end, {"kind": "end", **summary})
        self.writer.finish()
        self.finished = True
        self.deliver(self.stream.getvalue())


def read_recording(path: str) -> tuple[Trace, str, str]:
    """The trace, the map's path and the map's text, from a recording alone."""
    from mcap.exceptions import McapError
    from mcap.reader import make_reader

    try:
        stream = open(path, "rb")
    except OSError as exc:
        raise SemplanError(f"cannot read {path}: {exc.strerror}") from None
    end, steps, floorplan = None, [], {}
    with stream:
        try:
            reader = make_reader(stream)
            header = reader.get_header()
            if header.profile != PROFILE:
                raise SemplanError(f"{path}: an MCAP file, but not a semplan run (profile '{header.profile}')")
            for _schema, channel, message in reader.iter_messages():
                data = json.loads(message.data)
                if channel.topic == "/semplan/steps":
                    steps.append(data)
                elif channel.topic == "/semplan/run" and data.get("kind") == "end":
                    end = data
                elif channel.topic == "/semplan/floorplan":
                    floorplan = data
        except (McapError, ValueError, EOFError) as exc:
            raise SemplanError(f"{path}: not a readable MCAP file ({exc})") from None
    if end is None:
        raise SemplanError(f"{path}: the recording has no end of run (was it cut off?)")
    return trace_from_json({**end, "steps": steps}), floorplan.get("path", ""), floorplan.get("yaml", "")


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
