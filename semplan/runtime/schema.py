"""The JSON payloads robots and the runtime exchange over Zenoh, with their version (docs/robots.md).

Each message is a JSON object with ``"version": 1``. The schemas below are
JSON Schema documents: docs/robots.md prints them and the MCAP recording
stores its own beside its channels. :func:`check_message` holds an incoming
payload to its schema's required keys and types, so a robot that speaks
another version or sends nonsense is a clear fault, not a KeyError.
"""

from __future__ import annotations

import json
import math
import re
from itertools import accumulate

from semplan.runtime.robot import ACTION_STATES, RobotFault

SCHEMA_VERSION = 1
#: the largest payload either side accepts (Zenoh is told the same cap, so a larger one is never reassembled)
MAX_MESSAGE_BYTES = 8 * 1024 * 1024
#: the deepest nesting of arrays and objects in a payload: the schemas need 3, the world record a few more
MAX_DEPTH = 16
#: the most points of a path in one status (a move sampled at 50 Hz for half an hour)
MAX_PATH_POINTS = 100_000

_VERSION = {"const": SCHEMA_VERSION}
_NUMBER = {"type": "number"}
_RUN = {"type": "string", "maxLength": 64, "description": "the run holding the robot's lease (docs/robots.md, Security)"}
_VALUE = {"type": ["boolean", "integer", "string"]}


def _run_only(title: str, description: str) -> dict:
    """The schema of a request that says nothing but which run sends it."""
    return {"title": title, "description": description, "type": "object", "required": ["version", "run"],
            "properties": {"version": _VERSION, "run": _RUN}}


SCHEMAS: dict[str, dict] = {
    "sensor": {
        "title": "semplan.sensor",
        "description": "published on <prefix>/sensors/<name> whenever the value may have changed, and periodically",
        "type": "object",
        "required": ["version", "name", "value"],
        "properties": {
            "version": _VERSION,
            "name": {"type": "string"},
            "value": _VALUE,
            "seq": {"type": "integer", "description": "the robot's state counter when the value was read"},
            "time": _NUMBER,
        },
    },
    "pose": {
        "title": "semplan.pose",
        "description": "published on <prefix>/pose",
        "type": "object",
        "required": ["version", "x", "y"],
        "properties": {
            "version": _VERSION, "x": _NUMBER, "y": _NUMBER,
            "region": {"type": ["string", "null"], "description": "A(x, y); omitted: the runtime computes it from the map"},
            "seq": {"type": "integer", "description": "as for sensors"},
            "time": _NUMBER,
        },
    },
    "request": {
        "title": "semplan.action_request",
        "description": "query payload on <prefix>/actions/<verb>/<target> (or <prefix>/actions/<verb> without a target)",
        "type": "object",
        "required": ["version", "op", "id", "run"],
        "properties": {
            "version": _VERSION,
            "op": {"enum": ["start", "status", "cancel"]},
            "run": _RUN,
            "id": {"type": "string", "description": "chosen by the runtime at start, the same for status and cancel"},
            "step": {"type": "integer", "description": "the controller step the action belongs to"},
            "believed": {"type": ["string", "null"],
                         "description": "where the controller put the robot the step before: a move may pass it"},
        },
    },
    "status": {
        "title": "semplan.action_status",
        "description": "the reply to every request",
        "type": "object",
        "required": ["version", "id", "state"],
        "properties": {
            "version": _VERSION,
            "id": {"type": "string"},
            "state": {"enum": list(ACTION_STATES)},
            "note": {"type": "string", "description": "why it failed, or what it found"},
            "no_effect": {"type": "boolean"},
            "blocked_by": {"type": ["string", "null"]},
            "interrupted_in": {"type": ["string", "null"]},
            "words": {"type": "string"},
            "seq": {"type": "integer", "description": "sensor readings at least this fresh show the action's effect"},
            "quiet": {"type": "boolean", "description": "nothing is scheduled to change the world by itself"},
            "events": {"type": "array", "items": {"type": "string"}},
            "path": {"type": "array", "maxItems": MAX_PATH_POINTS, "description": "[time, x, y] driven",
                     "items": {"type": "array", "items": _NUMBER, "minItems": 3, "maxItems": 3}},
            "regions_entered": {"type": "array", "items": {"type": "string"}},
            "entered_at": {"type": "array", "items": {"type": "integer"}, "description": "index in path of each entry"},
        },
    },
    "stop": _run_only("semplan.stop", "query payload on <prefix>/stop: stop moving now; the reply is the same object"),
    "lease": {
        "title": "semplan.lease",
        "description": "query payload on <prefix>/lease: a run takes the robot, keeps it (renew) and gives it back",
        "type": "object",
        "required": ["version", "op", "run"],
        "properties": {"version": _VERSION, "op": {"enum": ["acquire", "renew", "release"]}, "run": _RUN},
    },
    "lease_status": {
        "title": "semplan.lease_status",
        "description": "the reply to a lease request that was granted (a refusal is an error reply)",
        "type": "object",
        "required": ["version", "run", "expires_in"],
        "properties": {
            "version": _VERSION, "run": _RUN,
            "expires_in": {"type": "number", "description": "seconds of silence after which the robot ends the lease"},
            "reset": {"type": "boolean", "description": "the robot was put back in its initial state for this run"},
            "seq": {"type": "integer", "description": "readings at least this fresh show the robot as the run finds it"},
        },
    },
    "world_request": _run_only("semplan.world_request", "query payload on <prefix>/world"),
    "world": {
        "title": "semplan.world",
        "description": "the reply on <prefix>/world: the world's state and its timed changes, for the trace's pictures",
        "type": "object",
        "required": ["version", "world"],
        "properties": {
            "version": _VERSION, "world": {"type": "object"},
            "openings": {"type": "array", "items": {"type": "array"}},
            "object_moves": {"type": "array", "items": {"type": "array"}},
            "person_moves": {"type": "array", "items": {"type": "array"}},
        },
    },
}

_TYPES = {"object": dict, "array": list, "string": str, "number": (int, float), "integer": int, "boolean": bool, "null": type(None)}


def _fits(value, rule: dict) -> bool:
    if "const" in rule:
        return value == rule["const"] and not isinstance(value, bool)
    if "enum" in rule:
        return value in rule["enum"]
    kinds = rule.get("type")
    kinds = [kinds] if isinstance(kinds, str) else kinds
    if kinds is not None and not any(isinstance(value, _TYPES[kind]) and (kind == "boolean" or not isinstance(value, bool))
                                     for kind in kinds):
        return False
    if isinstance(value, str):
        return len(value) <= rule.get("maxLength", len(value))
    if isinstance(value, list):
        items = rule.get("items")
        return (rule.get("minItems", 0) <= len(value) <= rule.get("maxItems", len(value))
                and (items is None or all(_fits(item, items) for item in value)))
    return True


#: a JSON string (so that brackets inside strings are not counted as nesting)
_JSON_STRING = re.compile(rb'"[^"\\]*(?:\\.[^"\\]*)*"')
#: every byte but the four brackets, to be deleted; then an opener is +1 and a closer -1
_NOT_BRACKETS = bytes(b for b in range(256) if b not in b"[]{}")
_NESTING = bytes.maketrans(b"[{]}", b"\x02\x02\x00\x00")


def nesting_depth(payload: bytes) -> int:
    """How deeply arrays and objects nest in a JSON text, counted without parsing it (so it cannot recurse)."""
    brackets = _JSON_STRING.sub(b"", payload).translate(_NESTING, _NOT_BRACKETS)
    return max(accumulate(b - 1 for b in brackets), default=0)


def parse_payload(payload: bytes | str, where: str, title: str) -> object:
    """The JSON of a payload, within the size and nesting caps; a RobotFault naming ``where`` otherwise."""
    raw = payload.encode() if isinstance(payload, str) else bytes(payload)
    if len(raw) > MAX_MESSAGE_BYTES:
        raise RobotFault(f"{where}: the {title} message has {len(raw):,} bytes; semplan takes at most {MAX_MESSAGE_BYTES:,}")
    if nesting_depth(raw) > MAX_DEPTH:
        raise RobotFault(f"{where}: the {title} message nests arrays and objects more than {MAX_DEPTH} deep")
    try:
        return json.loads(raw, parse_float=_finite, parse_constant=_finite)
    except (ValueError, UnicodeDecodeError) as exc:
        raise RobotFault(f"{where}: the payload is not JSON ({exc})") from None


def _finite(text: str) -> float:
    """A JSON number as a float; NaN, Infinity and 1e400 are no positions or times."""
    number = float(text)
    if not math.isfinite(number):
        raise ValueError(f"{text} is not a finite number")
    return number


def check_message(kind: str, payload: bytes | str, where: str) -> dict:
    """The payload as a dict, or a RobotFault naming ``where`` and what is wrong with it."""
    schema = SCHEMAS[kind]
    data = parse_payload(payload, where, schema["title"])
    if not isinstance(data, dict):
        raise RobotFault(f"{where}: expected a JSON object ({schema['title']}), got {type(data).__name__}")
    if data.get("version") != SCHEMA_VERSION:
        raise RobotFault(f"{where}: schema version {_shown(data.get('version'))}, but semplan speaks version {SCHEMA_VERSION}")
    for key in schema["required"]:
        if key not in data:
            raise RobotFault(f"{where}: {schema['title']} lacks '{key}'")
    for key, rule in schema["properties"].items():
        if key in data and not _fits(data[key], rule):
            raise RobotFault(f"{where}: '{key}' = {_shown(data[key])} does not fit {schema['title']}")
    return data


def _shown(value, limit: int = 80) -> str:
    """A value for a message: its repr, cut short (a hostile peer's value may be megabytes long)."""
    text = repr(value)
    return text if len(text) <= limit else text[:limit] + "..."


def encode(kind: str, **fields) -> str:
    """A message of ``kind`` with the version field, as JSON text."""
    assert kind in SCHEMAS
    return json.dumps({"version": SCHEMA_VERSION, **fields})
